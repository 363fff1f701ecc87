/* Driver (topology): topology as users draw it, repaired by validation and
 * counted in psm_report. Domains 1 = [0,4]x[0,4] and 2 = [4,8]x[0,4] lie
 * below domain 3 = [0,8]x[4,8], whose bottom edge runs past the corner
 * (4, 4) (a T-junction); a well lies on the interface x = 4; a river
 * crosses that interface between its points; another leaves the model
 * through x = 8 and is clipped there. Then a ring touching itself is refused
 * with a message saying so. Exit status 0 when every check passed. */
#include "mesh_checks.h"

static const double xy[] = {
    0.0, 0.0, 4.0, 0.0, 8.0, 0.0, 8.0, 4.0, 4.0, 4.0, 0.0, 4.0, 8.0, 8.0, 0.0, 8.0,
    4.0, 1.5,            /* 8: the well on the interface */
    2.0, 1.3, 6.1, 2.7,  /* 9, 10: the river across the interface */
    6.0, 6.0, 10.0, 6.5, /* 11, 12: the river leaving through x = 8 */
};
static const double spacing[] = {0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7,
                                 0.2, 0.3, 0.3, 0.3, 0.3};

static int has_node(const mesh_data *d, double x, double y) {
    size_t n;
    int count = 0;
    for (n = 0; n < d->nodes; n++) {
        count += d->xy[2 * n] == x && d->xy[2 * n + 1] == y;
    }
    return count == 1;
}

static void repaired_model(void) {
    static const int32_t ring1[] = {0, 1, 4, 5}, ring2[] = {1, 2, 3, 4}, ring3[] = {5, 3, 6, 7};
    static const int32_t across[] = {9, 10}, leaving[] = {11, 12};
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    mesh_data d;
    int32_t first = -1;
    double area[4] = {0.0, 0.0, 0.0, 0.0};
    size_t t, n;
    int on_interface = 0, beyond = 0;

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_points(geometry, xy, spacing, 13, &first), PSM_OK);
    CHECK(first == 0);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, ring1, 4, NULL), PSM_OK);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 2), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 2, ring2, 4, NULL), PSM_OK);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 3), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 3, ring3, 4, NULL), PSM_OK);
    CHECK_STATUS(psm_geometry_add_embedded_point(geometry, 8), PSM_OK);
    CHECK_STATUS(psm_geometry_add_embedded_line(geometry, across, 2), PSM_OK);
    CHECK_STATUS(psm_geometry_add_embedded_line(geometry, leaving, 2), PSM_OK);
    CHECK_STATUS(psm_geometry_validate(geometry), PSM_OK);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    if (mesh == NULL || mesh_data_fetch(mesh, &d) != 0) {
        failures++;
        psm_mesh_free(mesh);
        psm_options_free(options);
        psm_geometry_free(geometry);
        return;
    }
    /* The T-junction at (4, 4) and the well on x = 4 split ring edges; the
     * two rivers cross ring edges; the leaving river loses its outer piece. */
    CHECK(d.report.ring_splits == 2);
    CHECK(d.report.crossing_nodes == 2);
    CHECK(d.report.clipped_pieces == 1);
    CHECK(d.report.line_splits == 0);
    CHECK(d.report.nodes == (int64_t)d.nodes);
    CHECK(has_node(&d, 4.0, 4.0));
    CHECK(has_node(&d, 4.0, 1.5));
    CHECK(has_node(&d, 8.0, 6.25)); /* where the leaving river meets x = 8 */
    for (t = 0; t < d.triangles; t++) {
        double a = triangle_area(&d, t, 0);
        CHECK(a > 0.0);
        CHECK(d.domain[t] >= 1 && d.domain[t] <= 3);
        if (d.domain[t] >= 1 && d.domain[t] <= 3) {
            area[d.domain[t]] += a;
        }
    }
    CHECK(fabs(area[1] - 16.0) < 1e-9 * 16.0);
    CHECK(fabs(area[2] - 16.0) < 1e-9 * 16.0);
    CHECK(fabs(area[3] - 32.0) < 1e-9 * 32.0);
    for (n = 0; n < d.nodes; n++) {
        beyond |= d.xy[2 * n] > 8.0;
        /* the crossing node of the first river on the interface */
        on_interface |= d.xy[2 * n] == 4.0 && fabs(d.xy[2 * n + 1] - (1.3 + 1.4 * 2.0 / 4.1)) < 1e-12;
    }
    CHECK(!beyond);
    CHECK(on_interface);
    mesh_data_free(&d);
    psm_mesh_free(mesh);
    psm_options_free(options);
    psm_geometry_free(geometry);
}

static void ring_touching_itself(void) {
    /* Point 3 = (2, 0) lies on the ring's own edge 0. */
    static const double touch_xy[] = {0.0, 0.0, 4.0, 0.0, 4.0, 4.0, 2.0, 0.0, 0.0, 4.0};
    static const double touch_spacing[] = {0.5, 0.5, 0.5, 0.5, 0.5};
    static const int32_t ring[] = {0, 1, 2, 3, 4};
    psm_geometry *geometry = NULL;
    int32_t first = -1;

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_points(geometry, touch_xy, touch_spacing, 5, &first), PSM_OK);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, ring, 5, NULL), PSM_OK);
    CHECK_STATUS(psm_geometry_validate(geometry), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("domain 1, ring 0: edge 0 touches edge 3");
    psm_geometry_free(geometry);
}

int main(void) {
    CHECK(psm_abi_version() == PSM_ABI_VERSION);
    CHECK(PSM_ABI_VERSION == 3);
    CHECK(sizeof(psm_report) == 26 * 8 + 2 * 4 + 8 * 8);
    repaired_model();
    ring_touching_itself();
    if (failures != 0) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("all checks passed\n");
    return 0;
}
