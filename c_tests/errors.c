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

/* Checks done when points, rings and lines are added: each failure names
 * the place and leaves the geometry as it was (it still validates). */
static void add_time_checks(void) {
    psm_geometry *geometry = NULL;
    static const double xy[] = {0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.25, 0.5};
    static const double spacing[] = {0.2, 0.2, 0.2, 0.2, 0.2, 0.2};
    const double bad_xy[] = {2.0, 2.0, 3.0, 3.0};
    const double bad_spacing[] = {0.2, -0.2};
    const int32_t ring[] = {0, 1, 2, 3};
    const int32_t two[] = {0, 1};
    const int32_t repeated[] = {0, 1, 2, 1};
    const int32_t line_repeated[] = {4, 5, 4};
    const int32_t line[] = {4, 5};
    int32_t index = -7;
    int32_t first = -7;

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    CHECK_STATUS(psm_geometry_add_points(geometry, xy, spacing, 6, &first), PSM_OK);
    CHECK_STATUS(psm_geometry_add_point(geometry, 0.3, 0.3, -0.2, &index), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("psm_geometry_add_point: point 6: spacing -0.2");
    CHECK(index == -7);
    CHECK_STATUS(psm_geometry_add_point(geometry, 0.3, 0.3, 0.0, &index), PSM_INVALID_GEOMETRY);
    CHECK_STATUS(psm_geometry_add_point(geometry, HUGE_VAL, 0.3, 0.2, &index),
                 PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("not finite");
    /* the first point is fine, the second is not: neither is added */
    CHECK_STATUS(psm_geometry_add_points(geometry, bad_xy, bad_spacing, 2, &first), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("point 7");
    CHECK(first == 0 && index == -7);

    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, ring, 4, NULL), PSM_INVALID_INDEX);
    CHECK_MESSAGE_HAS("psm_geometry_add_ring: domain 1 does not exist");
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, two, 2, NULL), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("domain 1, ring 0: only 2 points");
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, two, 0, NULL), PSM_INVALID_GEOMETRY);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, repeated, 4, NULL), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("domain 1, ring 0: point 1 appears twice, at positions 1 and 3");
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, ring, 4, NULL), PSM_OK);

    CHECK_STATUS(psm_geometry_add_embedded_line(geometry, line, 1), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("embedded line 0: only 1 points");
    CHECK_STATUS(psm_geometry_add_embedded_line(geometry, line_repeated, 3), PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("embedded line 0: point 4 appears twice");
    CHECK_STATUS(psm_geometry_add_embedded_point(geometry, 6), PSM_INVALID_INDEX);
    CHECK_MESSAGE_HAS("embedded point 0 refers to point 6");
    CHECK_STATUS(psm_geometry_add_embedded_line(geometry, line, 2), PSM_OK);
    /* nothing refused above was kept */
    CHECK_STATUS(psm_geometry_validate(geometry), PSM_OK);
    psm_geometry_free(geometry);
}

/* A bad spacing that arrives in a file is reported by validation. */
static void negative_spacing_in_a_file(const char *scratch_dir) {
    char path[4096];
    FILE *file;
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;

    snprintf(path, sizeof path, "%s/negative-spacing.json", scratch_dir);
    file = fopen(path, "w");
    CHECK(file != NULL);
    if (file == NULL) return;
    fputs("{\"format\": \"psmesh-geometry\", \"version\": 1,\n"
          " \"points\": [[0, 0, 0.2], [1, 0, 0.2], [0, 1, -0.2]],\n"
          " \"domains\": [{\"id\": 1, \"rings\": [{\"points\": [0, 1, 2]}]}]}\n",
          file);
    fclose(file);
    CHECK_STATUS(psm_geometry_read_json(path, &geometry), PSM_OK);
    remove(path);
    if (geometry == NULL) return;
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

/* Every getter reads back its setter's value; refused values change nothing. */
static void option_getters(void) {
    psm_options *options = NULL;
    double real_value = -1.0;
    int32_t int_value = -1;
    int64_t budget = -1;

    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_get_method(options, &int_value), PSM_OK);
    CHECK(int_value == PSM_METHOD_QUALITY);
    CHECK_STATUS(psm_options_get_alpha(options, &real_value), PSM_OK);
    CHECK(real_value == 1.3);
    CHECK_STATUS(psm_options_get_smoothing_iterations(options, &int_value), PSM_OK);
    CHECK(int_value == 4);
    CHECK_STATUS(psm_options_get_relaxation(options, &real_value), PSM_OK);
    CHECK(real_value == 0.8);
    CHECK_STATUS(psm_options_get_spacing_factor(options, &real_value), PSM_OK);
    CHECK(real_value == 1.0);
    CHECK_STATUS(psm_options_get_max_nodes(options, &budget), PSM_OK);
    CHECK(budget == 50000000);
    CHECK_STATUS(psm_options_get_index_base(options, &int_value), PSM_OK);
    CHECK(int_value == 0);

    CHECK_STATUS(psm_options_set_alpha(options, 0.6), PSM_OK);
    CHECK_STATUS(psm_options_set_alpha(options, 2.01), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_options_get_alpha(options, &real_value), PSM_OK);
    CHECK(real_value == 0.6);
    CHECK_STATUS(psm_options_set_smoothing_iterations(options, 1000), PSM_OK);
    CHECK_STATUS(psm_options_set_smoothing_iterations(options, 1001), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_options_get_smoothing_iterations(options, &int_value), PSM_OK);
    CHECK(int_value == 1000);
    CHECK_STATUS(psm_options_set_relaxation(options, 0.25), PSM_OK);
    CHECK_STATUS(psm_options_get_relaxation(options, &real_value), PSM_OK);
    CHECK(real_value == 0.25);
    CHECK_STATUS(psm_options_set_spacing_factor(options, 3.5), PSM_OK);
    CHECK_STATUS(psm_options_get_spacing_factor(options, &real_value), PSM_OK);
    CHECK(real_value == 3.5);
    CHECK_STATUS(psm_options_set_max_nodes(options, 1073741823), PSM_OK);
    CHECK_STATUS(psm_options_set_max_nodes(options, 1073741824), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("[3, 1073741823]");
    CHECK_STATUS(psm_options_set_max_nodes(options, -5), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_options_get_max_nodes(options, &budget), PSM_OK);
    CHECK(budget == 1073741823);
    CHECK_STATUS(psm_options_set_index_base(options, 1), PSM_OK);
    CHECK_STATUS(psm_options_get_index_base(options, &int_value), PSM_OK);
    CHECK(int_value == 1);

    int_value = -9;
    CHECK_STATUS(psm_options_get_alpha(NULL, &real_value), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_options_get_index_base(options, NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("`out_index_base`");
    CHECK_STATUS(psm_options_get_method(NULL, &int_value), PSM_NULL_ARGUMENT);
    CHECK(int_value == -9);
    psm_options_free(options);
}

/* The budget fails generation when the expected node count exceeds it, and
 * stops interior insertion (with a valid mesh) when the count does. */
static void node_budget(void) {
    psm_geometry *geometry = unit_square(0.01);
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    psm_status status;
    psm_report report;
    size_t nodes = 0;
    int32_t base = -1;

    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_max_nodes(options, 100), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_LIMIT_REACHED);
    CHECK_MESSAGE_HAS("max_nodes");
    CHECK(mesh == NULL);
    /* The expected node count (about 11,800) is above 2000: refused at once. */
    CHECK_STATUS(psm_options_set_max_nodes(options, 2000), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_LIMIT_REACHED);
    CHECK_MESSAGE_HAS("max_nodes = 2000");
    CHECK(mesh == NULL);
    /* A budget above the prediction but below the count stops insertion. */
    CHECK_STATUS(psm_options_set_max_nodes(options, 50000000), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    CHECK_STATUS(psm_mesh_node_count(mesh, &nodes), PSM_OK);
    psm_mesh_free(mesh);
    mesh = NULL;
    CHECK_STATUS(psm_options_set_max_nodes(options, (int64_t)nodes - 1), PSM_OK);
    CHECK_STATUS(psm_options_set_index_base(options, 1), PSM_OK);
    status = psm_generate(geometry, options, &mesh);
    CHECK(status == PSM_OK || status == PSM_LIMIT_REACHED);
    if (mesh != NULL) {
        size_t full = nodes;
        CHECK_STATUS(psm_mesh_report(mesh, &report), PSM_OK);
        CHECK(report.budget_exhausted == 1);
        CHECK_STATUS(psm_mesh_node_count(mesh, &nodes), PSM_OK);
        CHECK(nodes <= full - 1);
        CHECK_STATUS(psm_mesh_index_base(mesh, &base), PSM_OK);
        CHECK(base == 1);
        CHECK_STATUS(psm_mesh_index_base(mesh, NULL), PSM_NULL_ARGUMENT);
    }
    psm_mesh_free(mesh);
    psm_options_free(options);
    psm_geometry_free(geometry);
}

/* A binding's own message becomes the thread's last error. */
static void binding_messages(void) {
    psm_options *options = NULL;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_alpha(options, 9.0), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("alpha");
    CHECK_STATUS(psm_set_last_error_message("my_binding: xy has 3 rows"), PSM_OK);
    CHECK(strcmp(psm_last_error_message(), "my_binding: xy has 3 rows") == 0);
    CHECK_STATUS(psm_set_last_error_message(NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("psm_set_last_error_message: argument `message` is NULL");
    psm_options_free(options);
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
    add_time_checks();
    negative_spacing_in_a_file(argv[1]);
    option_getters();
    node_budget();
    binding_messages();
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
