/* Driver (a): a unit square with a square hole, built through the API calls,
 * meshed with index base 0 and with index base 1; every array is queried and
 * checked (areas, orientation, counts, neighbours, boundary edges and the
 * input ring/edge they come from). Exit status 0 when every check passed. */
#include "mesh_checks.h"

/* The square [0,1]^2 with the hole [0.4,0.6]^2: area 1 - 0.04. */
static const double outer_xy[] = {0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0};
static const double outer_spacing[] = {0.1, 0.1, 0.1, 0.1};
static const double hole_xy[] = {0.4, 0.4, 0.4, 0.6, 0.6, 0.6, 0.6, 0.4}; /* clockwise */
static const double expected_area = 1.0 - 0.04;

static psm_geometry *build_square_with_hole(void) {
    psm_geometry *geometry = NULL;
    int32_t first_outer = -1, first_hole = -1;
    int32_t outer[4], hole[4];
    int k;

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_points(geometry, outer_xy, outer_spacing, 4, &first_outer),
                 PSM_OK);
    CHECK(first_outer == 0);
    /* the hole's points one at a time, finer spacing */
    for (k = 0; k < 4; k++) {
        int32_t index = -1;
        CHECK_STATUS(psm_geometry_add_point(geometry, hole_xy[2 * k], hole_xy[2 * k + 1], 0.05,
                                            &index),
                     PSM_OK);
        CHECK(index == 4 + k);
        if (k == 0) {
            first_hole = index;
        }
    }
    for (k = 0; k < 4; k++) {
        outer[k] = first_outer + k;
        hole[k] = first_hole + k;
    }
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, outer, 4, NULL), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, hole, 4, NULL), PSM_OK);
    CHECK_STATUS(psm_geometry_validate(geometry), PSM_OK);
    return geometry;
}

/* Distance from p to the segment a-b. */
static double distance_to_segment(const double *p, const double *a, const double *b) {
    double dx = b[0] - a[0], dy = b[1] - a[1];
    double s = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy);
    double qx, qy;
    if (s < 0.0) s = 0.0;
    if (s > 1.0) s = 1.0;
    qx = a[0] + s * dx - p[0];
    qy = a[1] + s * dy - p[1];
    return sqrt(qx * qx + qy * qy);
}

/* Every boundary edge lies on the input edge (ring, edge) it names, and every
 * input edge is covered: its mesh edges add up to its length. */
static void check_boundary_provenance(const mesh_data *d, int base) {
    const double *rings[2] = {outer_xy, hole_xy};
    double covered[2][4] = {{0.0}};
    size_t e;
    int ring, edge;
    for (e = 0; e < d->edges; e++) {
        const int32_t *r = &d->be[PSM_BOUNDARY_EDGE_VALUES * e];
        const double *a, *b;
        if (r[0] < base || r[1] < base || r[0] - base >= (int32_t)d->nodes ||
            r[1] - base >= (int32_t)d->nodes) {
            continue; /* reported by check_mesh */
        }
        a = &d->xy[2 * (size_t)(r[0] - base)];
        b = &d->xy[2 * (size_t)(r[1] - base)];
        ring = r[3] - base;
        edge = r[4] - base;
        CHECK(r[2] == 1);
        if (ring < 0 || ring > 1 || edge < 0 || edge > 3) {
            fprintf(stderr, "boundary edge %zu names ring %d edge %d\n", e, (int)r[3], (int)r[4]);
            failures++;
            continue;
        }
        {
            const double *p = &rings[ring][2 * edge];
            const double *q = &rings[ring][2 * ((edge + 1) % 4)];
            CHECK(distance_to_segment(a, p, q) < 1e-12);
            CHECK(distance_to_segment(b, p, q) < 1e-12);
            covered[ring][edge] += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]));
        }
    }
    for (ring = 0; ring < 2; ring++) {
        for (edge = 0; edge < 4; edge++) {
            double length = ring == 0 ? 1.0 : 0.2;
            if (fabs(covered[ring][edge] - length) > 1e-9) {
                fprintf(stderr, "ring %d edge %d covered %.17g of %.17g\n", ring, edge,
                        covered[ring][edge], length);
                failures++;
            }
        }
    }
}

/* A unit square with an embedded well (point) and river (two segments): the
 * well becomes a node at exactly its coordinates, the river a chain of
 * interior mesh edges reported as boundary edges of domain 0. */
static void check_embedded(int base) {
    static const double xy[] = {0, 0, 1, 0, 1, 1, 0, 1, 0.3, 0.7, 0.2, 0.2, 0.5, 0.35, 0.8, 0.3};
    static const double spacing[] = {0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05, 0.05};
    const int32_t ring[] = {0, 1, 2, 3}, river[] = {5, 6, 7}, bad_river[] = {5, 60};
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    mesh_data d;
    int32_t first = -1;
    size_t k, e;
    int well_found = 0;
    double river_length[2] = {0.0, 0.0};
    double area = 0.0;

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_points(geometry, xy, spacing, 8, &first), PSM_OK);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, ring, 4, NULL), PSM_OK);
    CHECK_STATUS(psm_geometry_add_embedded_point(geometry, 4), PSM_OK);
    CHECK_STATUS(psm_geometry_add_embedded_point(geometry, 8), PSM_INVALID_INDEX);
    CHECK_MESSAGE_HAS("embedded point");
    CHECK_STATUS(psm_geometry_add_embedded_point(geometry, -2), PSM_INVALID_INDEX);
    CHECK_STATUS(psm_geometry_add_embedded_line(geometry, bad_river, 2), PSM_INVALID_INDEX);
    CHECK_MESSAGE_HAS("embedded line 0");
    CHECK_STATUS(psm_geometry_add_embedded_line(geometry, river, 3), PSM_OK);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_index_base(options, base), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options);
    psm_geometry_free(geometry);
    if (mesh == NULL || mesh_data_fetch(mesh, &d) != 0) {
        psm_mesh_free(mesh);
        return;
    }
    for (k = 0; k < d.nodes; k++) {
        well_found |= d.xy[2 * k] == 0.3 && d.xy[2 * k + 1] == 0.7;
    }
    CHECK(well_found);
    for (k = 0; k < d.triangles; k++) {
        CHECK(triangle_area(&d, k, base) > 0.0);
        area += triangle_area(&d, k, base);
    }
    CHECK(fabs(area - 1.0) <= 1e-9);
    for (e = 0; e < d.edges; e++) {
        const int32_t *r = &d.be[PSM_BOUNDARY_EDGE_VALUES * e];
        const double *a = &d.xy[2 * (size_t)(r[0] - base)];
        const double *b = &d.xy[2 * (size_t)(r[1] - base)];
        int segment = r[4] - base;
        if (r[2] != 0) {
            CHECK(r[2] == 1 && r[3] == base);
            continue;
        }
        /* a river edge: line 0, segment 0 or 1, inside the mesh on both sides */
        CHECK(r[3] == base && (segment == 0 || segment == 1));
        if (segment != 0 && segment != 1) continue;
        CHECK(distance_to_segment(a, &xy[10 + 2 * segment], &xy[12 + 2 * segment]) < 1e-12);
        CHECK(distance_to_segment(b, &xy[10 + 2 * segment], &xy[12 + 2 * segment]) < 1e-12);
        CHECK(find_directed_edge(&d, r[0], r[1]) >= 0 && find_directed_edge(&d, r[1], r[0]) >= 0);
        river_length[segment] += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]));
    }
    CHECK(fabs(river_length[0] - sqrt(0.09 + 0.0225)) < 1e-9);
    CHECK(fabs(river_length[1] - sqrt(0.09 + 0.0025)) < 1e-9);
    printf("embedded (base %d): %zu nodes, %zu triangles, well and river in the mesh\n", base,
           d.nodes, d.triangles);
    mesh_data_free(&d);
    psm_mesh_free(mesh);
}

static psm_mesh *mesh_with_base(const psm_geometry *geometry, int base) {
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_index_base(options, base), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options); /* the mesh does not depend on the options */
    return mesh;
}

int main(void) {
    const int32_t domain_ids[] = {1};
    psm_geometry *geometry;
    psm_mesh *mesh0, *mesh1;
    mesh_data d0, d1;
    size_t k;

    CHECK(psm_abi_version() == PSM_ABI_VERSION);
    CHECK(strlen(psm_version()) > 0);
    CHECK(sizeof(psm_report) == 26 * 8 + 2 * 4 + 8 * 8); /* same layout as Rust and Fortran */

    geometry = build_square_with_hole();
    mesh0 = mesh_with_base(geometry, 0);
    mesh1 = mesh_with_base(geometry, 1);
    psm_geometry_free(geometry); /* meshes own their data */
    if (mesh0 == NULL || mesh1 == NULL) {
        fprintf(stderr, "square_hole: meshing failed\n");
        psm_mesh_free(mesh0);
        psm_mesh_free(mesh1);
        return 1;
    }
    if (mesh_data_fetch(mesh0, &d0) != 0 || mesh_data_fetch(mesh1, &d1) != 0) {
        fprintf(stderr, "square_hole: queries failed\n");
        return 1;
    }

    check_mesh(&d0, 0, expected_area, domain_ids, 1, 1);
    check_mesh(&d1, 1, expected_area, domain_ids, 1, 1);
    check_boundary_provenance(&d0, 0);
    check_boundary_provenance(&d1, 1);
    CHECK(d0.nodes > 8); /* boundary and interior points were added */
    CHECK(d0.report.input_points == 8);
    CHECK(d0.report.interior_points > 0);

    /* Same input, other base: identical mesh, every index shifted by one. */
    CHECK(d0.nodes == d1.nodes && d0.triangles == d1.triangles && d0.edges == d1.edges);
    if (d0.nodes == d1.nodes && d0.triangles == d1.triangles && d0.edges == d1.edges) {
        int shifted = 1;
        CHECK(memcmp(d0.xy, d1.xy, 2 * d0.nodes * sizeof(double)) == 0);
        CHECK(memcmp(d0.spacing, d1.spacing, d0.nodes * sizeof(double)) == 0);
        CHECK(memcmp(d0.domain, d1.domain, d0.triangles * sizeof(int32_t)) == 0);
        for (k = 0; k < 3 * d0.triangles; k++) {
            shifted &= d1.tri[k] == d0.tri[k] + 1;
            shifted &= d0.nb[k] == PSM_NO_NEIGHBOR ? d1.nb[k] == PSM_NO_NEIGHBOR
                                                   : d1.nb[k] == d0.nb[k] + 1;
        }
        for (k = 0; k < d0.edges; k++) {
            const int32_t *r0 = &d0.be[PSM_BOUNDARY_EDGE_VALUES * k];
            const int32_t *r1 = &d1.be[PSM_BOUNDARY_EDGE_VALUES * k];
            shifted &= r1[0] == r0[0] + 1 && r1[1] == r0[1] + 1 && r1[2] == r0[2] &&
                       r1[3] == r0[3] + 1 && r1[4] == r0[4] + 1;
        }
        CHECK(shifted);
    }

    check_embedded(0);
    check_embedded(1);

    printf("square_hole: %zu nodes, %zu triangles, %zu boundary edges, %.3g s meshing\n",
           d0.nodes, d0.triangles, d0.edges, d0.report.time_total);
    mesh_data_free(&d0);
    mesh_data_free(&d1);
    psm_mesh_free(mesh0);
    psm_mesh_free(mesh1);
    if (failures != 0) {
        fprintf(stderr, "square_hole: %d checks failed\n", failures);
        return 1;
    }
    printf("square_hole: all checks passed\n");
    return 0;
}
