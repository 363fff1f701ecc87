/* Driver: the adaptive loop through the C ABI, and the caller fields'
 * errors. On the unit square, u = tanh((r - 0.5) / 0.01), r the distance
 * to the corner (0, 0): each round meshes, computes the P1 interpolation
 * error of u per element, sets every node's spacing to
 * h (target / error)^(1/2) clamped to [h / 4, 2 h] (the error the largest
 * of its elements') and remeshes with that as the background mesh
 * (psm_geometry_set_background_mesh). After the rounds, the L2 error is at
 * most a third of a uniform mesh's with the same node count, and the node
 * count of the last round is within 10 % of the round before.
 *
 * argv[1] "quick" (under valgrind): a coarser target and two rounds, the
 * error only checked to fall. Then every error case: a spacing function
 * returning NaN, 0 or a negative value, a raster with no valid cell, a
 * background mesh with an inverted triangle, NULL arguments; each with its
 * status and a message naming the place, and nothing leaked.
 * Exit status 0 when every check passed. */
#include "mesh_checks.h"

#define WIDTH 0.01

static double u_of(double x, double y) {
    return tanh((sqrt(x * x + y * y) - 0.5) / WIDTH);
}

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

/* A mesh's arrays (0-based). */
typedef struct {
    size_t nodes, triangles;
    double *xy, *spacing;
    int32_t *tri;
} arrays;

static arrays fetch(const psm_mesh *mesh) {
    arrays a;
    CHECK_STATUS(psm_mesh_node_count(mesh, &a.nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_count(mesh, &a.triangles), PSM_OK);
    a.xy = malloc(2 * a.nodes * sizeof(double));
    a.spacing = malloc(a.nodes * sizeof(double));
    a.tri = malloc(3 * a.triangles * sizeof(int32_t));
    CHECK(a.xy != NULL && a.spacing != NULL && a.tri != NULL);
    CHECK_STATUS(psm_mesh_node_xy(mesh, a.xy, 2 * a.nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_node_spacing(mesh, a.spacing, a.nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_triangles(mesh, a.tri, 3 * a.triangles), PSM_OK);
    return a;
}

static void release(arrays *a) {
    free(a->xy);
    free(a->spacing);
    free(a->tri);
}

/* Per element: the largest |u - I u| at the centroids of a 4 x 4
 * subdivision (into `max_error`, when not NULL); returns the L2 norm of
 * u - I u over the mesh. */
static double errors(const arrays *a, double *max_error) {
    const int n = 4;
    double total = 0.0;
    size_t t;
    for (t = 0; t < a->triangles; t++) {
        const int32_t *c = a->tri + 3 * t;
        double px[3], py[3], f[3], area, worst = 0.0, sum = 0.0;
        int i, j, k, samples = 0;
        for (k = 0; k < 3; k++) {
            px[k] = a->xy[2 * c[k]];
            py[k] = a->xy[2 * c[k] + 1];
            f[k] = u_of(px[k], py[k]);
        }
        area = 0.5 * ((px[1] - px[0]) * (py[2] - py[0]) - (py[1] - py[0]) * (px[2] - px[0]));
        for (i = 0; i < n; i++) {
            for (j = 0; j < n - i; j++) {
                int down;
                for (down = 0; down < 2; down++) {
                    double s, r, w0, x, y, e;
                    if (down && i + j + 1 >= n) continue;
                    s = (i + (down ? 2.0 : 1.0) / 3.0) / n;
                    r = (j + (down ? 2.0 : 1.0) / 3.0) / n;
                    w0 = 1.0 - s - r;
                    x = w0 * px[0] + s * px[1] + r * px[2];
                    y = w0 * py[0] + s * py[1] + r * py[2];
                    e = u_of(x, y) - (w0 * f[0] + s * f[1] + r * f[2]);
                    if (fabs(e) > worst) worst = fabs(e);
                    sum += e * e;
                    samples++;
                }
            }
        }
        if (max_error != NULL) max_error[t] = worst;
        total += sum * area / samples;
    }
    return sqrt(total);
}

/* Meshes the unit square (corner spacing `corner`) with the background
 * mesh made from `previous` for the error `target`; NULL `previous`: the
 * uniform mesh. */
static psm_mesh *mesh_round(const psm_options *options, const arrays *previous, double corner,
                            double target) {
    psm_geometry *geometry = unit_square(corner);
    psm_mesh *mesh = NULL;
    if (previous != NULL) {
        double *max_error = malloc(previous->triangles * sizeof(double));
        double *node_error = calloc(previous->nodes, sizeof(double));
        double *spacing = malloc(previous->nodes * sizeof(double));
        size_t t, v;
        int k;
        CHECK(max_error != NULL && node_error != NULL && spacing != NULL);
        errors(previous, max_error);
        for (t = 0; t < previous->triangles; t++) {
            for (k = 0; k < 3; k++) {
                int32_t n = previous->tri[3 * t + k];
                if (max_error[t] > node_error[n]) node_error[n] = max_error[t];
            }
        }
        for (v = 0; v < previous->nodes; v++) {
            double h = previous->spacing[v];
            double e = node_error[v] > 1e-300 ? node_error[v] : 1e-300;
            double wanted = h * sqrt(target / e);
            if (wanted < h / 4.0) wanted = h / 4.0;
            if (wanted > 2.0 * h) wanted = 2.0 * h;
            spacing[v] = wanted;
        }
        CHECK_STATUS(psm_geometry_set_background_mesh(geometry, previous->xy, spacing,
                                                      previous->nodes, previous->tri,
                                                      previous->triangles),
                     PSM_OK);
        free(max_error);
        free(node_error);
        free(spacing);
    }
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_geometry_free(geometry);
    return mesh;
}

static void adaptive_loop(int quick) {
    const double initial = 0.02, corner = 0.1, target = quick ? 2e-2 : 2e-3;
    const int rounds = quick ? 2 : 4;
    psm_options *options = NULL;
    psm_mesh *mesh;
    arrays current;
    double l2[8], uniform_l2, h;
    size_t nodes[8], uniform_nodes = 0;
    int r, k;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    mesh = mesh_round(options, NULL, initial, target);
    current = fetch(mesh);
    psm_mesh_free(mesh);
    nodes[0] = current.nodes;
    l2[0] = errors(&current, NULL);
    for (r = 1; r <= rounds; r++) {
        arrays next;
        mesh = mesh_round(options, &current, corner, target);
        next = fetch(mesh);
        psm_mesh_free(mesh);
        release(&current);
        current = next;
        nodes[r] = current.nodes;
        l2[r] = errors(&current, NULL);
    }
    release(&current);
    printf("round   nodes   L2 error\n");
    for (r = 0; r <= rounds; r++) {
        printf("%5d %7lu %10.3e\n", r, (unsigned long)nodes[r], l2[r]);
    }
    if (quick) {
        CHECK(l2[rounds] < l2[0]);
    } else {
        /* The uniform mesh with the node count of the last round. */
        h = sqrt(2.0 / (sqrt(3.0) * (double)nodes[rounds]));
        for (k = 0; k < 3; k++) {
            psm_geometry *square = unit_square(h);
            psm_mesh *uniform = NULL;
            arrays a;
            CHECK_STATUS(psm_generate(square, options, &uniform), PSM_OK);
            a = fetch(uniform);
            uniform_nodes = a.nodes;
            uniform_l2 = errors(&a, NULL);
            release(&a);
            psm_mesh_free(uniform);
            psm_geometry_free(square);
            h *= sqrt((double)uniform_nodes / (double)nodes[rounds]);
        }
        printf("uniform %7lu %10.3e\n", (unsigned long)uniform_nodes, uniform_l2);
        CHECK(fabs((double)uniform_nodes / (double)nodes[rounds] - 1.0) <= 0.03);
        CHECK(l2[rounds] <= uniform_l2 / 3.0);
        CHECK(fabs((double)nodes[rounds] / (double)nodes[rounds - 1] - 1.0) <= 0.1);
    }
    psm_options_free(options);
}

/* A spacing function through the user pointer: counts its calls; returns
 * `*bad` in the quadrant x > 0.5, y > 0.5 when `bad` is not NULL. */
typedef struct {
    long calls;
    const double *bad;
} function_state;

static double spacing_function(double x, double y, void *user) {
    function_state *state = (function_state *)user;
    state->calls++;
    if (state->bad != NULL && x > 0.5 && y > 0.5) return *state->bad;
    return 0.02 + 0.1 * fabs(x - 0.5);
}

static void functions(void) {
    static const double bad_values[] = {0.0, -1.0, 0.0};
    psm_options *options = NULL;
    psm_geometry *geometry = unit_square(0.2);
    psm_mesh *mesh = NULL;
    function_state state = {0, NULL};
    double nan_value = 0.0;
    size_t triangles = 0;
    int k;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_geometry_set_spacing_function(geometry, spacing_function, &state), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    CHECK(state.calls > 0);
    CHECK_STATUS(psm_mesh_triangle_count(mesh, &triangles), PSM_OK);
    CHECK(triangles > 1000);
    psm_mesh_free(mesh);
    /* NaN, 0, -1: PSM_INVALID_GEOMETRY, the point named, no mesh. */
    nan_value = nan("");
    for (k = 0; k < 3; k++) {
        psm_mesh *none = NULL;
        state.bad = k == 0 ? &nan_value : &bad_values[k];
        CHECK_STATUS(psm_generate(geometry, options, &none), PSM_INVALID_GEOMETRY);
        CHECK(none == NULL);
        CHECK_MESSAGE_HAS("the spacing function returned");
        CHECK_MESSAGE_HAS(" at (");
    }
    CHECK_STATUS(psm_geometry_set_spacing_function(geometry, NULL, NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("function");
    CHECK_STATUS(psm_geometry_set_spacing_function(NULL, spacing_function, &state),
                 PSM_NULL_ARGUMENT);
    psm_geometry_free(geometry);
    psm_options_free(options);
}

static void rasters_and_meshes(void) {
    psm_geometry *geometry = unit_square(0.2);
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    double values[4];
    static const double xy[] = {0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0};
    static const double spacing[] = {0.05, 0.05, 0.05, 0.05};
    static const int32_t inverted[] = {0, 1, 2, 0, 3, 2};
    static const int32_t negative[] = {0, 1, -2};
    static const int32_t good[] = {0, 1, 2, 0, 2, 3};
    size_t nodes = 0;
    int k;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    for (k = 0; k < 4; k++) values[k] = nan("");
    CHECK_STATUS(psm_geometry_set_spacing_raster(geometry, 0.0, 0.0, 0.5, 2, 2, values),
                 PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("no valid cell");
    values[2] = -0.1;
    CHECK_STATUS(psm_geometry_set_spacing_raster(geometry, 0.0, 0.0, 0.5, 2, 2, values),
                 PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("column 0, row 1");
    CHECK_STATUS(psm_geometry_set_spacing_raster(geometry, 0.0, 0.0, 0.0, 2, 2, values),
                 PSM_INVALID_GEOMETRY);
    CHECK_STATUS(psm_geometry_set_spacing_raster(geometry, 0.0, 0.0, 0.5, 2, 2, NULL),
                 PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_geometry_set_background_mesh(geometry, xy, spacing, 4, inverted, 2),
                 PSM_INVALID_GEOMETRY);
    CHECK_MESSAGE_HAS("triangle 1");
    CHECK_MESSAGE_HAS("inverted");
    CHECK_STATUS(psm_geometry_set_background_mesh(geometry, xy, spacing, 4, negative, 1),
                 PSM_INVALID_INDEX);
    CHECK_STATUS(psm_geometry_set_background_mesh(geometry, xy, NULL, 4, good, 2),
                 PSM_NULL_ARGUMENT);
    /* The refused fields left the geometry as it was: the data points'
     * spacing alone. */
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    CHECK_STATUS(psm_mesh_node_count(mesh, &nodes), PSM_OK);
    CHECK(nodes < 100);
    psm_mesh_free(mesh);
    /* A good raster and a good background mesh: both apply. */
    for (k = 0; k < 4; k++) values[k] = 0.05;
    CHECK_STATUS(psm_geometry_set_spacing_raster(geometry, 0.0, 0.0, 0.5, 2, 2, values),
                 PSM_OK);
    CHECK_STATUS(psm_geometry_set_background_mesh(geometry, xy, spacing, 4, good, 2), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    CHECK_STATUS(psm_mesh_node_count(mesh, &nodes), PSM_OK);
    CHECK(nodes > 300);
    psm_mesh_free(mesh);
    psm_geometry_free(geometry);
    psm_options_free(options);
}

int main(int argc, char **argv) {
    int quick = argc > 1 && strcmp(argv[1], "quick") == 0;
    adaptive_loop(quick);
    functions();
    rasters_and_meshes();
    if (failures != 0) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("adapt: all checks passed\n");
    return 0;
}
