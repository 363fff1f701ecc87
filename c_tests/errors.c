/* Driver (c): every failure gets its exact status, leaves the outputs
 * untouched and, where a rule is broken, a message that names the place.
 * argv[1] is a writable scratch directory (for a file that is not JSON).
 * Exit status 0 when every check passed. */
#include "mesh_checks.h"

static psm_geometry *unit_square(double spacing) {
    static const double xy[] = {0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0};
    const double spacings[] = {spacing, spacing, spacing, spacing};
    const int32_t ring[] = {0, 1, 2, 3};
    psm_geometry *geometry = NULL;
    int32_t first = -1;
    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_points(geometry, xy, spacings, 4, &first), PSM_OK);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, ring, 4, NULL), PSM_OK);
    return geometry;
}

static void null_arguments(void) {
    psm_geometry *geometry = unit_square(0.25);
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    const double xy[] = {0.0, 0.0};
    const double spacing[] = {0.1};
    int32_t index = -7;
    size_t count = 12345;
    int32_t out[4] = {-7, -7, -7, -7};
    psm_report report;

    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_geometry_new(NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("psm_geometry_new");
    CHECK_MESSAGE_HAS("out_geometry");
    CHECK_STATUS(psm_options_new(NULL), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_geometry_add_point(NULL, 0.0, 0.0, 0.1, &index), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("`geometry`");
    CHECK_STATUS(psm_geometry_add_point(geometry, 0.0, 0.0, 0.1, NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("`out_index`");
    CHECK_STATUS(psm_geometry_add_points(geometry, NULL, spacing, 1, &index), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("`xy`");
    CHECK_STATUS(psm_geometry_add_points(geometry, xy, NULL, 1, &index), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("`spacing`");
    CHECK(index == -7); /* outputs untouched on failure */
    CHECK_STATUS(psm_geometry_add_domain(NULL, 2), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, NULL, 3, NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("`points`");
    CHECK_STATUS(psm_geometry_validate(NULL), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_geometry_read_json(NULL, &geometry), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_options_set_alpha(NULL, 0.8), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_options_set_index_base(NULL, 1), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_generate(NULL, options, &mesh), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("psm_generate: argument `geometry` is NULL");
    CHECK_STATUS(psm_generate(geometry, NULL, &mesh), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_generate(geometry, options, NULL), PSM_NULL_ARGUMENT);
    CHECK(mesh == NULL);

    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    CHECK_STATUS(psm_mesh_node_count(NULL, &count), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_node_count(mesh, NULL), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_triangle_count(NULL, &count), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_boundary_edge_count(mesh, NULL), PSM_NULL_ARGUMENT);
    CHECK(count == 12345);
    CHECK_STATUS(psm_mesh_node_xy(mesh, NULL, 100), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_triangles(NULL, out, 4), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_neighbors(mesh, NULL, 4), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_boundary_edges(mesh, NULL, 4), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_report(mesh, NULL), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_report(NULL, &report), PSM_NULL_ARGUMENT);
    CHECK(out[0] == -7 && out[3] == -7);

    psm_mesh_free(mesh);
    psm_options_free(options);
    psm_geometry_free(geometry);
}

static void bad_indices(void) {
    psm_geometry *geometry = NULL;
    const int32_t out_of_range[] = {0, 1, 99};
    const int32_t negative[] = {0, 1, -1};
    int32_t first = -1;
    static const double xy[] = {0.0, 0.0, 1.0, 0.0, 0.0, 1.0};
    static const double spacing[] = {0.2, 0.2, 0.2};

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_points(geometry, xy, spacing, 3, &first), PSM_OK);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, out_of_range, 3, NULL), PSM_INVALID_INDEX);
    CHECK_MESSAGE_HAS("domain 1");
    CHECK_MESSAGE_HAS("point");
    CHECK_MESSAGE_HAS("99");
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, negative, 3, NULL), PSM_INVALID_INDEX);
    CHECK_MESSAGE_HAS("domain 1");
    CHECK_MESSAGE_HAS("point at position 2 is -1");
    psm_geometry_free(geometry);
}

static void negative_spacing(void) {
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    const int32_t ring[] = {0, 1, 2};
    int32_t index = -1;

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_point(geometry, 0.0, 0.0, 0.2, &index), PSM_OK);
    CHECK_STATUS(psm_geometry_add_point(geometry, 1.0, 0.0, 0.2, &index), PSM_OK);
    /* accepted here: values are checked when the geometry is validated */
    CHECK_STATUS(psm_geometry_add_point(geometry, 0.0, 1.0, -0.2, &index), PSM_OK);
    CHECK(index == 2);
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, ring, 3, NULL), PSM_OK);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_INVALID_GEOMETRY);
    CHECK(mesh == NULL);
    CHECK_MESSAGE_HAS("psm_generate");
    CHECK_MESSAGE_HAS("point 2");
    CHECK_MESSAGE_HAS("spacing");
    CHECK_STATUS(psm_geometry_validate(geometry), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("point 2");
    psm_options_free(options);
    psm_geometry_free(geometry);
}

static void bad_options(void) {
    psm_options *options = NULL;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_alpha(options, 2.5), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("alpha");
    CHECK_STATUS(psm_options_set_relaxation(options, -0.5), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("relaxation");
    CHECK_STATUS(psm_options_set_smoothing_iterations(options, -3), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_options_set_spacing_factor(options, 0.0), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_options_set_max_nodes(options, 0), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_options_set_method(options, 42), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_options_set_index_base(options, 2), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("index_base");
    psm_options_free(options);
}

/* Fills `n` ints with a marker, so an untouched array can be recognised. */
static void fill_marker(int32_t *values, size_t n) {
    size_t k;
    for (k = 0; k < n; k++) values[k] = -12345;
}

static int all_marker(const int32_t *values, size_t n) {
    size_t k;
    for (k = 0; k < n; k++) {
        if (values[k] != -12345) return 0;
    }
    return 1;
}

static void small_buffers(void) {
    psm_geometry *geometry = unit_square(0.2);
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    size_t nodes = 0, triangles = 0, edges = 0, k;
    double *xy;
    int32_t *ints;
    int untouched = 1;

    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    if (mesh == NULL) {
        psm_options_free(options);
        psm_geometry_free(geometry);
        return;
    }
    CHECK_STATUS(psm_mesh_node_count(mesh, &nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_count(mesh, &triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_boundary_edge_count(mesh, &edges), PSM_OK);
    xy = checked_malloc(2 * nodes, sizeof(double));
    for (k = 0; k < 2 * nodes; k++) xy[k] = -1.5;
    CHECK_STATUS(psm_mesh_node_xy(mesh, xy, 2 * nodes - 1), PSM_BUFFER_TOO_SMALL);
    CHECK_MESSAGE_HAS("psm_mesh_node_xy");
    for (k = 0; k < 2 * nodes; k++) untouched &= xy[k] == -1.5;
    CHECK_STATUS(psm_mesh_node_spacing(mesh, xy, nodes - 1), PSM_BUFFER_TOO_SMALL);
    for (k = 0; k < 2 * nodes; k++) untouched &= xy[k] == -1.5;
    CHECK(untouched);
    CHECK_STATUS(psm_mesh_node_xy(mesh, xy, 2 * nodes), PSM_OK);
    CHECK(xy[0] != -1.5 || xy[1] != -1.5);

    ints = checked_malloc(5 * edges + 3 * triangles, sizeof(int32_t));
    fill_marker(ints, 5 * edges + 3 * triangles);
    CHECK_STATUS(psm_mesh_triangles(mesh, ints, 3 * triangles - 1), PSM_BUFFER_TOO_SMALL);
    CHECK_STATUS(psm_mesh_neighbors(mesh, ints, 3 * triangles - 1), PSM_BUFFER_TOO_SMALL);
    CHECK_STATUS(psm_mesh_triangle_domains(mesh, ints, triangles - 1), PSM_BUFFER_TOO_SMALL);
    CHECK_STATUS(psm_mesh_boundary_edges(mesh, ints, 5 * edges - 1), PSM_BUFFER_TOO_SMALL);
    CHECK_STATUS(psm_mesh_triangles(mesh, ints, 0), PSM_BUFFER_TOO_SMALL);
    CHECK_MESSAGE_HAS("needs");
    CHECK(all_marker(ints, 5 * edges + 3 * triangles));
    /* a larger array than needed is fine; the tail stays as it was */
    CHECK_STATUS(psm_mesh_triangles(mesh, ints, 5 * edges + 3 * triangles), PSM_OK);
    CHECK(ints[3 * triangles] == -12345);

    free(xy);
    free(ints);
    psm_mesh_free(mesh);
    psm_options_free(options);
    psm_geometry_free(geometry);
}

static void files(const char *scratch_dir) {
    char path[4096];
    FILE *file;
    psm_geometry *geometry = NULL;

    snprintf(path, sizeof path, "%s/does-not-exist.json", scratch_dir);
    CHECK_STATUS(psm_geometry_read_json(path, &geometry), PSM_IO);
    CHECK_MESSAGE_HAS("does-not-exist.json");
    CHECK(geometry == NULL);

    snprintf(path, sizeof path, "%s/not-json.json", scratch_dir);
    file = fopen(path, "w");
    CHECK(file != NULL);
    if (file != NULL) {
        fputs("{ \"format\": \"psmesh-geometry\", \"version\": 1, \"points\": [[0, 0", file);
        fclose(file);
        CHECK_STATUS(psm_geometry_read_json(path, &geometry), PSM_PARSE);
        CHECK(geometry == NULL);
        remove(path);
    }
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s scratch-directory\n", argv[0]);
        return 2;
    }
    CHECK(strcmp(psm_last_error_message(), "") == 0);
    CHECK(strcmp(psm_status_message(PSM_OK), "ok") == 0);
    CHECK(strcmp(psm_status_message(PSM_BUFFER_TOO_SMALL), "the output array is too small") == 0);
    CHECK(strcmp(psm_status_message(1000), "unknown status") == 0);

    /* _free(NULL) does nothing */
    psm_geometry_free(NULL);
    psm_options_free(NULL);
    psm_mesh_free(NULL);

    null_arguments();
    bad_indices();
    negative_spacing();
    bad_options();
    small_buffers();
    files(argv[1]);

    if (failures != 0) {
        fprintf(stderr, "errors: %d checks failed\n", failures);
        return 1;
    }
    printf("errors: all checks passed\n");
    return 0;
}
