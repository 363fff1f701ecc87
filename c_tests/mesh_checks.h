/* Checks shared by the C drivers: fetch every array of a mesh through the
 * public API and verify the invariants the header documents. C99, no
 * dependencies beyond psmesh.h and the C library. */
#ifndef PSMESH_C_TESTS_MESH_CHECKS_H
#define PSMESH_C_TESTS_MESH_CHECKS_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "psmesh.h"

static int failures = 0;

#define CHECK(cond)                                                            \
    do {                                                                       \
        if (!(cond)) {                                                         \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__,   \
                    #cond);                                                    \
            failures++;                                                        \
        }                                                                      \
    } while (0)

/* Calls `call`, which returns a psm_status, and checks it is `expected`. */
#define CHECK_STATUS(call, expected)                                           \
    do {                                                                       \
        psm_status got_ = (call);                                              \
        if (got_ != (expected)) {                                              \
            fprintf(stderr, "%s:%d: %s gave %d (%s), expected %d; last error: %s\n", \
                    __FILE__, __LINE__, #call, (int)got_,                      \
                    psm_status_message((int)got_), (int)(expected),            \
                    psm_last_error_message());                                 \
            failures++;                                                        \
        }                                                                      \
    } while (0)

/* Checks that the last error message contains `part`. */
#define CHECK_MESSAGE_HAS(part)                                                \
    do {                                                                       \
        const char *message_ = psm_last_error_message();                       \
        if (strstr(message_, (part)) == NULL) {                                \
            fprintf(stderr, "%s:%d: last error \"%s\" lacks \"%s\"\n",         \
                    __FILE__, __LINE__, message_, (part));                     \
            failures++;                                                        \
        }                                                                      \
    } while (0)

/* Every array of a mesh, copied out through the API (caller frees with
 * mesh_data_free). */
typedef struct mesh_data {
    size_t nodes, triangles, edges;
    double *xy;       /* 2 per node */
    double *spacing;  /* 1 per node */
    int32_t *tri;     /* 3 per triangle, index base applied */
    int32_t *domain;  /* 1 per triangle */
    int32_t *nb;      /* 3 per triangle, PSM_NO_NEIGHBOR on the boundary */
    int32_t *be;      /* PSM_BOUNDARY_EDGE_VALUES per boundary edge */
    psm_report report;
} mesh_data;

static inline void *checked_malloc(size_t count, size_t size) {
    void *p = malloc((count == 0 ? 1 : count) * size);
    if (p == NULL) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

static inline void mesh_data_free(mesh_data *d) {
    free(d->xy);
    free(d->spacing);
    free(d->tri);
    free(d->domain);
    free(d->nb);
    free(d->be);
    memset(d, 0, sizeof *d);
}

/* Queries every count and array of `mesh`; returns 0 when every call gave PSM_OK. */
static inline int mesh_data_fetch(const psm_mesh *mesh, mesh_data *d) {
    int before = failures;
    memset(d, 0, sizeof *d);
    CHECK_STATUS(psm_mesh_node_count(mesh, &d->nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_count(mesh, &d->triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_boundary_edge_count(mesh, &d->edges), PSM_OK);
    d->xy = checked_malloc(2 * d->nodes, sizeof(double));
    d->spacing = checked_malloc(d->nodes, sizeof(double));
    d->tri = checked_malloc(3 * d->triangles, sizeof(int32_t));
    d->domain = checked_malloc(d->triangles, sizeof(int32_t));
    d->nb = checked_malloc(3 * d->triangles, sizeof(int32_t));
    d->be = checked_malloc(PSM_BOUNDARY_EDGE_VALUES * d->edges, sizeof(int32_t));
    CHECK_STATUS(psm_mesh_node_xy(mesh, d->xy, 2 * d->nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_node_spacing(mesh, d->spacing, d->nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_triangles(mesh, d->tri, 3 * d->triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_domains(mesh, d->domain, d->triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_neighbors(mesh, d->nb, 3 * d->triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_boundary_edges(mesh, d->be, PSM_BOUNDARY_EDGE_VALUES * d->edges),
                 PSM_OK);
    CHECK_STATUS(psm_mesh_report(mesh, &d->report), PSM_OK);
    return failures != before;
}

static inline double triangle_area(const mesh_data *d, size_t t, int base) {
    const double *a = &d->xy[2 * (size_t)(d->tri[3 * t] - base)];
    const double *b = &d->xy[2 * (size_t)(d->tri[3 * t + 1] - base)];
    const double *c = &d->xy[2 * (size_t)(d->tri[3 * t + 2] - base)];
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

/* Finds the triangle (0-based) that has the directed edge a->b (indices with
 * base), or -1. Linear search: the test meshes are small. */
static inline long find_directed_edge(const mesh_data *d, int32_t a, int32_t b) {
    size_t t;
    int i;
    for (t = 0; t < d->triangles; t++) {
        for (i = 0; i < 3; i++) {
            if (d->tri[3 * t + i] == a && d->tri[3 * t + (i + 1) % 3] == b) {
                return (long)t;
            }
        }
    }
    return -1;
}

/* Checks the invariants of a mesh fetched with index base `base`:
 * - counts agree with the report; spacing > 0 and finite;
 * - triangle indices in range, counter-clockwise (area > 0), the area sum is
 *   `expected_area` within 1e-9 relative;
 * - domain ids are among `domain_ids`;
 * - neighbours are symmetric and share the opposite edge; no-neighbour edges
 *   are exactly the boundary edges (each, with its domain on the left);
 * - Euler: nodes - edges + triangles = 1 - holes for one connected mesh. */
static inline void check_mesh(const mesh_data *d, int base, double expected_area,
                              const int32_t *domain_ids, size_t domain_count, int holes) {
    size_t t, e;
    int i;
    double area_sum = 0.0;
    size_t open_half_edges = 0;
    int32_t lo = base, hi = base + (int32_t)d->nodes; /* valid node index range [lo, hi) */

    CHECK(d->nodes >= 3);
    CHECK(d->triangles >= 1);
    CHECK(d->report.nodes == (int64_t)d->nodes);
    CHECK(d->report.triangles == (int64_t)d->triangles);
    CHECK(d->report.budget_exhausted == 0);
    CHECK(d->report.time_total >= 0.0);

    for (i = 0; i < (int)d->nodes; i++) {
        CHECK(d->spacing[i] > 0.0 && isfinite(d->spacing[i]));
    }
    for (t = 0; t < d->triangles; t++) {
        int corners_ok = 1;
        size_t k;
        int known = 0;
        for (i = 0; i < 3; i++) {
            int32_t v = d->tri[3 * t + i];
            if (v < lo || v >= hi) {
                corners_ok = 0;
            }
        }
        CHECK(corners_ok);
        if (!corners_ok) {
            continue;
        }
        {
            double area = triangle_area(d, t, base);
            if (!(area > 0.0)) {
                fprintf(stderr, "triangle %zu has area %g (not counter-clockwise)\n", t, area);
                failures++;
            }
            area_sum += area;
        }
        for (k = 0; k < domain_count; k++) {
            known |= d->domain[t] == domain_ids[k];
        }
        CHECK(known);
        for (i = 0; i < 3; i++) {
            int32_t n = d->nb[3 * t + i];
            int32_t a = d->tri[3 * t + (i + 1) % 3];
            int32_t b = d->tri[3 * t + (i + 2) % 3];
            if (n == PSM_NO_NEIGHBOR) {
                open_half_edges++;
                /* the edge a->b (domain on its left) must be a boundary edge */
                {
                    int found = 0;
                    for (e = 0; e < d->edges; e++) {
                        const int32_t *r = &d->be[PSM_BOUNDARY_EDGE_VALUES * e];
                        found |= r[0] == a && r[1] == b;
                    }
                    if (!found) {
                        fprintf(stderr, "open edge %d->%d of triangle %zu is no boundary edge\n",
                                (int)a, (int)b, t);
                        failures++;
                    }
                }
                continue;
            }
            if (n < base || n >= base + (int32_t)d->triangles) {
                fprintf(stderr, "neighbour %d of triangle %zu out of range\n", (int)n, t);
                failures++;
                continue;
            }
            {
                /* the neighbour must run the shared edge b->a and point back */
                size_t m = (size_t)(n - base);
                int back = 0, j;
                for (j = 0; j < 3; j++) {
                    if (d->nb[3 * m + j] == (int32_t)t + base &&
                        d->tri[3 * m + (j + 1) % 3] == b && d->tri[3 * m + (j + 2) % 3] == a) {
                        back = 1;
                    }
                }
                if (!back) {
                    fprintf(stderr, "neighbour link %zu -> %zu is not symmetric\n", t, m);
                    failures++;
                }
            }
        }
    }
    if (fabs(area_sum - expected_area) > 1e-9 * fabs(expected_area)) {
        fprintf(stderr, "area sum %.17g, expected %.17g\n", area_sum, expected_area);
        failures++;
    }
    for (e = 0; e < d->edges; e++) {
        const int32_t *r = &d->be[PSM_BOUNDARY_EDGE_VALUES * e];
        CHECK(r[0] >= lo && r[0] < hi && r[1] >= lo && r[1] < hi && r[0] != r[1]);
        CHECK(r[3] >= base && r[4] >= base);
        if (r[2] != 0 && r[0] >= lo && r[0] < hi && r[1] >= lo && r[1] < hi) {
            long owner = find_directed_edge(d, r[0], r[1]);
            if (owner < 0 || d->domain[owner] != r[2]) {
                fprintf(stderr, "boundary edge %zu (%d->%d, domain %d) has no triangle of its "
                                "domain on its left\n",
                        e, (int)r[0], (int)r[1], (int)r[2]);
                failures++;
            }
        }
    }
    /* one domain, no embedded lines in these drivers: every boundary edge is open */
    CHECK(open_half_edges == d->edges);
    {
        /* Euler for a connected planar mesh with `holes` holes: V - E + T = 1 - holes */
        long interior_edges = (long)(3 * d->triangles - open_half_edges) / 2;
        long edges_total = interior_edges + (long)open_half_edges;
        long euler = (long)d->nodes - edges_total + (long)d->triangles;
        if (euler != 1 - holes) {
            fprintf(stderr, "Euler characteristic %ld, expected %d\n", euler, 1 - holes);
            failures++;
        }
    }
}

#endif
