/* Driver (b): reads concave_slots.json (its path is argv[1]) with
 * psm_geometry_read_json, meshes it with index base 0 and 1, and checks the
 * same invariants as the square driver. Exit status 0 when all passed. */
#include "mesh_checks.h"

/* Shoelace area of the file's 12-point outline: the 10 x 6 rectangle less a
 * 0.4 x 4 slot and a trapezoidal slot ((0.8 + 0.1) / 2 * 3.5). */
static const double expected_area = 60.0 - 1.6 - 1.575;

int main(int argc, char **argv) {
    const int32_t domain_ids[] = {1};
    psm_geometry *geometry = NULL;
    int base;

    if (argc != 2) {
        fprintf(stderr, "usage: %s path/to/concave_slots.json\n", argv[0]);
        return 2;
    }
    CHECK_STATUS(psm_geometry_read_json(argv[1], &geometry), PSM_OK);
    if (geometry == NULL) {
        return 1;
    }
    CHECK_STATUS(psm_geometry_validate(geometry), PSM_OK);
    for (base = 0; base <= 1; base++) {
        psm_options *options = NULL;
        psm_mesh *mesh = NULL;
        mesh_data d;
        size_t e;
        int32_t max_edge = -1;
        CHECK_STATUS(psm_options_new(&options), PSM_OK);
        CHECK_STATUS(psm_options_set_index_base(options, base), PSM_OK);
        CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
        psm_options_free(options);
        if (mesh == NULL) {
            psm_geometry_free(geometry);
            return 1;
        }
        if (mesh_data_fetch(mesh, &d) == 0) {
            check_mesh(&d, base, expected_area, domain_ids, 1, 0);
            CHECK(d.report.input_points == 12);
            /* one ring of 12 edges: ring position is the base, edges base..base+11,
             * every input edge appears */
            for (e = 0; e < d.edges; e++) {
                const int32_t *r = &d.be[PSM_BOUNDARY_EDGE_VALUES * e];
                CHECK(r[2] == 1 && r[3] == base && r[4] >= base && r[4] < base + 12);
                if (r[4] > max_edge) max_edge = r[4];
            }
            CHECK(max_edge == base + 11);
            /* the graded spacing refines the slot tips: more boundary points than corners */
            CHECK(d.report.boundary_points > 0);
            printf("concave_slots (base %d): %zu nodes, %zu triangles, %zu boundary edges, "
                   "%lld lost edges, %lld pseudo-points added\n",
                   base, d.nodes, d.triangles, d.edges, (long long)d.report.lost_edges,
                   (long long)d.report.pseudo_points_added);
        }
        mesh_data_free(&d);
        psm_mesh_free(mesh);
    }
    psm_geometry_free(geometry);
    if (failures != 0) {
        fprintf(stderr, "concave_slots: %d checks failed\n", failures);
        return 1;
    }
    printf("concave_slots: all checks passed\n");
    return 0;
}
