/* Helpers shared by the domain drivers (domains.c, mpi_domains.c): the
 * boundary edges of one domain as a flat record array, so that two runs can
 * be compared with memcmp. C99, on top of mesh_checks.h. */
#ifndef PSMESH_C_TESTS_DOMAIN_CHECKS_H
#define PSMESH_C_TESTS_DOMAIN_CHECKS_H

#include "mesh_checks.h"

/* Doubles per record of boundary_records: ring, edge, xa, ya, xb, yb. */
#define RECORD_VALUES 6

/* The boundary edges of `domain` in the mesh's order, one record each: the
 * ring and edge position (exact as doubles) and the coordinates of the two
 * nodes (domain on the left of a->b). Writes the record count to *count;
 * the caller frees the array. */
static inline double *boundary_records(const mesh_data *d, int base, int32_t domain,
                                       size_t *count) {
    size_t e, n = 0;
    double *records;
    for (e = 0; e < d->edges; e++) {
        if (d->be[PSM_BOUNDARY_EDGE_VALUES * e + 2] == domain) n++;
    }
    records = checked_malloc(RECORD_VALUES * n, sizeof(double));
    n = 0;
    for (e = 0; e < d->edges; e++) {
        const int32_t *r = &d->be[PSM_BOUNDARY_EDGE_VALUES * e];
        double *out;
        if (r[2] != domain) continue;
        out = &records[RECORD_VALUES * n++];
        out[0] = (double)r[3];
        out[1] = (double)r[4];
        out[2] = d->xy[2 * (r[0] - base)];
        out[3] = d->xy[2 * (r[0] - base) + 1];
        out[4] = d->xy[2 * (r[1] - base)];
        out[5] = d->xy[2 * (r[1] - base) + 1];
    }
    *count = n;
    return records;
}

/* The position of boundary edge a->b (node indices with base) in the mesh's
 * boundary edges, or -1. An edge of two domains appears once for each, in
 * opposite directions. Linear search: the test meshes are small. */
static inline long find_boundary_edge(const mesh_data *d, int32_t a, int32_t b) {
    size_t e;
    for (e = 0; e < d->edges; e++) {
        const int32_t *r = &d->be[PSM_BOUNDARY_EDGE_VALUES * e];
        if (r[0] == a && r[1] == b) return (long)e;
    }
    return -1;
}

/* The distinct domain ids of the mesh's triangles, ascending, into ids (room
 * for `capacity`); returns how many there are. */
static inline size_t mesh_domain_ids(const mesh_data *d, int32_t *ids, size_t capacity) {
    size_t t, k, n = 0;
    for (t = 0; t < d->triangles; t++) {
        int32_t id = d->domain[t];
        int known = 0;
        for (k = 0; k < n; k++) known |= ids[k] == id;
        if (!known && n < capacity) {
            for (k = n++; k > 0 && ids[k - 1] > id; k--) ids[k] = ids[k - 1];
            ids[k] = id;
        }
    }
    return n;
}

#endif
