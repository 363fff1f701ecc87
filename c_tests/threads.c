/* Driver (d): two threads mesh two different geometries at the same time,
 * three rounds, and must get bitwise the same arrays as when the same work
 * runs one job after the other; each thread's last error is its own.
 * Exit status 0 when every check passed. */
#include <pthread.h>

#include "mesh_checks.h"

typedef struct job {
    int shape;         /* 0: square with a hole, 1: L-shaped outline */
    mesh_data result;  /* filled by run_job */
    int ok;
    int error_is_own;  /* the thread saw its own last error, not the other's */
} job;

static psm_geometry *build(int shape) {
    static const double square_xy[] = {0, 0, 2, 0, 2, 2, 0, 2, 0.8, 0.8, 0.8, 1.2, 1.2, 1.2, 1.2, 0.8};
    static const double square_spacing[] = {0.12, 0.12, 0.12, 0.12, 0.05, 0.05, 0.05, 0.05};
    static const double l_xy[] = {0, 0, 3, 0, 3, 1, 1, 1, 1, 3, 0, 3};
    static const double l_spacing[] = {0.2, 0.2, 0.1, 0.03, 0.1, 0.2};
    const int32_t outer[] = {0, 1, 2, 3}, hole[] = {4, 5, 6, 7}, l_ring[] = {0, 1, 2, 3, 4, 5};
    psm_geometry *geometry = NULL;
    int32_t first = -1;
    if (psm_geometry_new(&geometry) != PSM_OK) return NULL;
    if (shape == 0) {
        psm_geometry_add_points(geometry, square_xy, square_spacing, 8, &first);
        psm_geometry_add_domain(geometry, 1);
        psm_geometry_add_ring(geometry, 1, outer, 4, NULL);
        psm_geometry_add_ring(geometry, 1, hole, 4, NULL);
    } else {
        psm_geometry_add_points(geometry, l_xy, l_spacing, 6, &first);
        psm_geometry_add_domain(geometry, 7);
        psm_geometry_add_ring(geometry, 7, l_ring, 6, NULL);
    }
    return geometry;
}

/* Runs in a worker thread. The shared `failures` counter is only touched
 * when a query fails (mesh_data_fetch's CHECK_STATUS), and `ok` reports that
 * back to the main thread anyway. */
static void *run_job(void *argument) {
    job *work = argument;
    psm_geometry *geometry = build(work->shape);
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    char expected[64];
    work->ok = 0;
    if (geometry == NULL || psm_options_new(&options) != PSM_OK) {
        psm_geometry_free(geometry);
        return NULL;
    }
    /* a deliberate failure naming this job's own value */
    psm_options_set_alpha(options, work->shape == 0 ? 0.25 : 0.375);
    if (psm_generate(geometry, options, &mesh) == PSM_OK && mesh_data_fetch(mesh, &work->result) == 0) {
        work->ok = 1;
    }
    snprintf(expected, sizeof expected, "alpha = %s", work->shape == 0 ? "0.25" : "0.375");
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

int main(void) {
    job sequential[2], parallel[2];
    pthread_t threads[2];
    int shape, round;
    const int32_t square_ids[] = {1}, l_ids[] = {7};

    for (shape = 0; shape < 2; shape++) {
        sequential[shape].shape = shape;
        run_job(&sequential[shape]);
        CHECK(sequential[shape].ok);
        CHECK(sequential[shape].error_is_own);
    }
    if (!sequential[0].ok || !sequential[1].ok) {
        fprintf(stderr, "threads: sequential meshing failed: %s\n", psm_last_error_message());
        return 1;
    }
    check_mesh(&sequential[0].result, 0, 4.0 - 0.16, square_ids, 1, 1);
    check_mesh(&sequential[1].result, 0, 5.0, l_ids, 1, 0);

    for (round = 0; round < 3; round++) {
        for (shape = 0; shape < 2; shape++) {
            parallel[shape].shape = shape;
            CHECK(pthread_create(&threads[shape], NULL, run_job, &parallel[shape]) == 0);
        }
        for (shape = 0; shape < 2; shape++) {
            CHECK(pthread_join(threads[shape], NULL) == 0);
            CHECK(parallel[shape].ok);
            CHECK(parallel[shape].error_is_own);
            if (parallel[shape].ok) {
                if (!same_mesh(&parallel[shape].result, &sequential[shape].result)) {
                    fprintf(stderr, "threads: round %d shape %d differs from the sequential mesh\n",
                            round, shape);
                    failures++;
                }
                mesh_data_free(&parallel[shape].result);
            }
        }
    }
    printf("threads: %zu + %zu triangles, 3 concurrent rounds compared bitwise\n",
           sequential[0].result.triangles, sequential[1].result.triangles);
    mesh_data_free(&sequential[0].result);
    mesh_data_free(&sequential[1].result);
    if (failures != 0) {
        fprintf(stderr, "threads: %d checks failed\n", failures);
        return 1;
    }
    printf("threads: all checks passed\n");
    return 0;
}
