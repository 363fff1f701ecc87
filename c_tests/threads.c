/* Driver (d): threads. Usage: threads [WORKERS] (worker threads per
 * psm_generate, psm_options_set_threads; default 0, one per core).
 *
 * 1. Eight host threads call psm_generate at the same time, three rounds,
 *    on three geometries (a square with a hole, an L-shaped outline, a 2 x 2
 *    grid of four domains), each call with WORKERS worker threads; every
 *    result must be bitwise the same as the same geometry meshed before,
 *    one job after the other, with one worker thread, and each thread's
 *    last error must be its own.
 * 2. Eight host threads query the per-domain meshes of one mesh handle at
 *    the same time (every psm_mesh_domain_* getter of every domain): each
 *    domain's mesh is built once (psm_mesh_domain_builds), and every
 *    thread's copies are bitwise the same as a sequential query's.
 *
 * Exit status 0 when every check passed. */
#include <pthread.h>

#include "mesh_checks.h"

#define HOST_THREADS 8
#define SHAPES 3
#define BLOCK_DOMAINS 4

typedef struct job {
    int shape;         /* 0: square with a hole, 1: L-shaped outline, 2: four blocks */
    int32_t workers;   /* psm_options_set_threads */
    int slot;          /* the job's own invalid alpha: slot / 64 */
    mesh_data result;  /* filled by run_job */
    int ok;
    int error_is_own;  /* the thread saw its own last error, not another's */
} job;

static psm_geometry *build(int shape) {
    static const double square_xy[] = {0, 0, 2, 0, 2, 2, 0, 2, 0.8, 0.8, 0.8, 1.2, 1.2, 1.2, 1.2, 0.8};
    static const double square_spacing[] = {0.12, 0.12, 0.12, 0.12, 0.05, 0.05, 0.05, 0.05};
    static const double l_xy[] = {0, 0, 3, 0, 3, 1, 1, 1, 1, 3, 0, 3};
    static const double l_spacing[] = {0.2, 0.2, 0.1, 0.03, 0.1, 0.2};
    /* a 3 x 3 grid of points, point 3 * row + column at (column, row) */
    static const double grid_xy[] = {0, 0, 1, 0, 2, 0, 0, 1, 1, 1, 2, 1, 0, 2, 1, 2, 2, 2};
    static const double grid_spacing[] = {0.2, 0.12, 0.2, 0.12, 0.05, 0.15, 0.2, 0.15, 0.25};
    static const int32_t blocks[BLOCK_DOMAINS][4] = {{0, 1, 4, 3}, {1, 2, 5, 4}, {3, 4, 7, 6}, {4, 5, 8, 7}};
    const int32_t outer[] = {0, 1, 2, 3}, hole[] = {4, 5, 6, 7}, l_ring[] = {0, 1, 2, 3, 4, 5};
    psm_geometry *geometry = NULL;
    int32_t first = -1;
    int d;
    if (psm_geometry_new(&geometry) != PSM_OK) return NULL;
    if (shape == 0) {
        psm_geometry_add_points(geometry, square_xy, square_spacing, 8, &first);
        psm_geometry_add_domain(geometry, 1);
        psm_geometry_add_ring(geometry, 1, outer, 4, NULL);
        psm_geometry_add_ring(geometry, 1, hole, 4, NULL);
    } else if (shape == 1) {
        psm_geometry_add_points(geometry, l_xy, l_spacing, 6, &first);
        psm_geometry_add_domain(geometry, 7);
        psm_geometry_add_ring(geometry, 7, l_ring, 6, NULL);
    } else {
        psm_geometry_add_points(geometry, grid_xy, grid_spacing, 9, &first);
        for (d = 0; d < BLOCK_DOMAINS; d++) {
            psm_geometry_add_domain(geometry, d + 1);
            psm_geometry_add_ring(geometry, d + 1, blocks[d], 4, NULL);
        }
    }
    return geometry;
}

/* Meshes `shape` with `workers` worker threads; NULL on failure (counted). */
static psm_mesh *mesh_shape(int shape, int32_t workers) {
    psm_geometry *geometry = build(shape);
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    CHECK(geometry != NULL);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_threads(options, workers), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options);
    psm_geometry_free(geometry);
    return mesh;
}

/* Runs in a host thread. The shared `failures` counter is only touched when
 * a check fails, and `ok` reports that back to the main thread anyway. */
static void *run_job(void *argument) {
    job *work = argument;
    psm_geometry *geometry = build(work->shape);
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    char expected[64];
    const double alpha = work->slot / 64.0;
    work->ok = 0;
    work->error_is_own = 0;
    if (geometry == NULL || psm_options_new(&options) != PSM_OK) {
        psm_geometry_free(geometry);
        return NULL;
    }
    /* a deliberate failure naming this job's own value (below 0.5) */
    psm_options_set_alpha(options, alpha);
    snprintf(expected, sizeof expected, "alpha = %g", alpha);
    if (psm_options_set_threads(options, work->workers) == PSM_OK &&
        psm_generate(geometry, options, &mesh) == PSM_OK && mesh_data_fetch(mesh, &work->result) == 0) {
        work->ok = 1;
    }
    work->error_is_own = strstr(psm_last_error_message(), expected) != NULL;
    psm_mesh_free(mesh);
    psm_options_free(options);
    psm_geometry_free(geometry);
    return NULL;
}

static int same_mesh(const mesh_data *a, const mesh_data *b) {
    return a->nodes == b->nodes && a->triangles == b->triangles && a->edges == b->edges &&
           memcmp(a->xy, b->xy, 2 * a->nodes * sizeof(double)) == 0 &&
           memcmp(a->spacing, b->spacing, a->nodes * sizeof(double)) == 0 &&
           memcmp(a->tri, b->tri, 3 * a->triangles * sizeof(int32_t)) == 0 &&
           memcmp(a->domain, b->domain, a->triangles * sizeof(int32_t)) == 0 &&
           memcmp(a->nb, b->nb, 3 * a->triangles * sizeof(int32_t)) == 0 &&
           memcmp(a->be, b->be, PSM_BOUNDARY_EDGE_VALUES * a->edges * sizeof(int32_t)) == 0;
}

/* One domain's own mesh, copied out through the five psm_mesh_domain_* getters. */
typedef struct domain_copy {
    size_t nodes, triangles;
    double *xy;
    int32_t *tri;
    int32_t *map;
} domain_copy;

/* The per-domain meshes of `mesh` as one host thread read them. */
typedef struct query {
    const psm_mesh *mesh;
    domain_copy domains[BLOCK_DOMAINS];
    int ok;
} query;

static int fetch_domain(const psm_mesh *mesh, int32_t id, domain_copy *p) {
    memset(p, 0, sizeof *p);
    if (psm_mesh_domain_node_count(mesh, id, &p->nodes) != PSM_OK ||
        psm_mesh_domain_triangle_count(mesh, id, &p->triangles) != PSM_OK) {
        return 1;
    }
    p->xy = checked_malloc(2 * p->nodes, sizeof(double));
    p->tri = checked_malloc(3 * p->triangles, sizeof(int32_t));
    p->map = checked_malloc(p->nodes, sizeof(int32_t));
    return psm_mesh_domain_node_xy(mesh, id, p->xy, 2 * p->nodes) != PSM_OK ||
           psm_mesh_domain_triangles(mesh, id, p->tri, 3 * p->triangles) != PSM_OK ||
           psm_mesh_domain_node_map(mesh, id, p->map, p->nodes) != PSM_OK;
}

static void *run_query(void *argument) {
    query *q = argument;
    int d, bad = 0;
    for (d = 0; d < BLOCK_DOMAINS; d++) bad |= fetch_domain(q->mesh, d + 1, &q->domains[d]);
    q->ok = !bad;
    return NULL;
}

static int same_domain(const domain_copy *a, const domain_copy *b) {
    return a->nodes == b->nodes && a->triangles == b->triangles && a->nodes > 0 &&
           memcmp(a->xy, b->xy, 2 * a->nodes * sizeof(double)) == 0 &&
           memcmp(a->tri, b->tri, 3 * a->triangles * sizeof(int32_t)) == 0 &&
           memcmp(a->map, b->map, a->nodes * sizeof(int32_t)) == 0;
}

static void free_query(query *q) {
    int d;
    for (d = 0; d < BLOCK_DOMAINS; d++) {
        free(q->domains[d].xy);
        free(q->domains[d].tri);
        free(q->domains[d].map);
    }
}

int main(int argc, char **argv) {
    job sequential[SHAPES], parallel[HOST_THREADS];
    query queries[HOST_THREADS], reference;
    pthread_t threads[HOST_THREADS];
    int shape, round, k, d;
    int32_t workers = 0;
    size_t builds = 99;
    psm_mesh *shared = NULL, *alone = NULL;
    const int32_t square_ids[] = {1}, l_ids[] = {7}, block_ids[] = {1, 2, 3, 4};

    if (argc > 2 || (argc == 2 && sscanf(argv[1], "%d", &workers) != 1)) {
        fprintf(stderr, "usage: %s [WORKERS]\n", argv[0]);
        return 2;
    }

    /* 1. The same jobs one after the other, one worker thread, then eight at once. */
    for (shape = 0; shape < SHAPES; shape++) {
        sequential[shape].shape = shape;
        sequential[shape].workers = 1;
        sequential[shape].slot = 1 + shape;
        run_job(&sequential[shape]);
        CHECK(sequential[shape].ok);
        CHECK(sequential[shape].error_is_own);
        if (!sequential[shape].ok) {
            fprintf(stderr, "threads: sequential meshing failed: %s\n", psm_last_error_message());
            return 1;
        }
    }
    check_mesh(&sequential[0].result, 0, 4.0 - 0.16, square_ids, 1, 1);
    check_mesh(&sequential[1].result, 0, 5.0, l_ids, 1, 0);
    {
        /* (check_mesh's boundary count is for one domain) every block has triangles */
        int seen[BLOCK_DOMAINS] = {0, 0, 0, 0};
        size_t t;
        for (t = 0; t < sequential[2].result.triangles; t++) {
            const int32_t id = sequential[2].result.domain[t];
            CHECK(id >= block_ids[0] && id <= block_ids[BLOCK_DOMAINS - 1]);
            if (id >= 1 && id <= BLOCK_DOMAINS) seen[id - 1] = 1;
        }
        for (d = 0; d < BLOCK_DOMAINS; d++) CHECK(seen[d]);
    }

    for (round = 0; round < 3; round++) {
        for (k = 0; k < HOST_THREADS; k++) {
            parallel[k].shape = (k + round) % SHAPES;
            parallel[k].workers = workers;
            parallel[k].slot = 1 + k;
            CHECK(pthread_create(&threads[k], NULL, run_job, &parallel[k]) == 0);
        }
        for (k = 0; k < HOST_THREADS; k++) {
            CHECK(pthread_join(threads[k], NULL) == 0);
            CHECK(parallel[k].ok);
            CHECK(parallel[k].error_is_own);
            if (parallel[k].ok) {
                if (!same_mesh(&parallel[k].result, &sequential[parallel[k].shape].result)) {
                    fprintf(stderr, "threads: round %d thread %d (shape %d) differs from the sequential mesh\n",
                            round, k, parallel[k].shape);
                    failures++;
                }
                mesh_data_free(&parallel[k].result);
            }
        }
    }
    printf("threads: %zu, %zu and %zu triangles; %d host threads x 3 rounds with %d worker threads "
           "compared bitwise with one worker\n",
           sequential[0].result.triangles, sequential[1].result.triangles, sequential[2].result.triangles,
           HOST_THREADS, (int)workers);

    /* 2. One mesh handle queried by eight threads at once. */
    shared = mesh_shape(2, workers);
    alone = mesh_shape(2, 1);
    if (shared == NULL || alone == NULL) return 1;
    CHECK_STATUS(psm_mesh_domain_builds(shared, &builds), PSM_OK);
    CHECK(builds == 0);
    for (k = 0; k < HOST_THREADS; k++) {
        queries[k].mesh = shared;
        CHECK(pthread_create(&threads[k], NULL, run_query, &queries[k]) == 0);
    }
    for (k = 0; k < HOST_THREADS; k++) CHECK(pthread_join(threads[k], NULL) == 0);
    CHECK_STATUS(psm_mesh_domain_builds(shared, &builds), PSM_OK);
    CHECK(builds == BLOCK_DOMAINS);
    reference.mesh = alone;
    run_query(&reference);
    CHECK(reference.ok);
    for (k = 0; k < HOST_THREADS; k++) {
        CHECK(queries[k].ok);
        for (d = 0; d < BLOCK_DOMAINS; d++) CHECK(same_domain(&queries[k].domains[d], &reference.domains[d]));
        free_query(&queries[k]);
    }
    free_query(&reference);
    printf("threads: %d host threads queried one mesh's %d domains: %zu builds\n", HOST_THREADS,
           BLOCK_DOMAINS, builds);
    psm_mesh_free(shared);
    psm_mesh_free(alone);

    for (shape = 0; shape < SHAPES; shape++) mesh_data_free(&sequential[shape].result);
    if (failures != 0) {
        fprintf(stderr, "threads: %d checks failed\n", failures);
        return 1;
    }
    printf("threads: all checks passed\n");
    return 0;
}
