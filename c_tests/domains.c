/* Driver: domains in parallel, subsets of domains and per-domain meshes.
 * Reads nine_domains.json (its path is argv[1]), meshes it whole with 1 and
 * with 2 worker threads and checks every array is bitwise the same; then
 * meshes each domain alone (psm_options_set_domains with its one id) and
 * checks that its own mesh (psm_mesh_domain_*) is bitwise the whole-model
 * run's mesh of that domain, and that the nodes along its ring edges
 * (interfaces included) are the same, in the same order. Each domain's own
 * mesh is built once however many getters read it (psm_mesh_domain_builds),
 * or all at psm_generate when the options ask (eager); the geometry's
 * domain ids (psm_geometry_domain_ids) are the mesh's. Exit status 0 when
 * all passed. */
#include "domain_checks.h"

#define MAX_DOMAINS 64

/* One domain's own mesh, copied out through psm_mesh_domain_*. */
typedef struct domain_data {
    size_t nodes, triangles;
    double *xy;
    int32_t *tri;
    int32_t *map;
} domain_data;

static void domain_data_free(domain_data *p) {
    free(p->xy);
    free(p->tri);
    free(p->map);
    memset(p, 0, sizeof *p);
}

static void domain_data_fetch(const psm_mesh *mesh, int32_t domain, domain_data *p) {
    memset(p, 0, sizeof *p);
    CHECK_STATUS(psm_mesh_domain_node_count(mesh, domain, &p->nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_domain_triangle_count(mesh, domain, &p->triangles), PSM_OK);
    p->xy = checked_malloc(2 * p->nodes, sizeof(double));
    p->tri = checked_malloc(3 * p->triangles, sizeof(int32_t));
    p->map = checked_malloc(p->nodes, sizeof(int32_t));
    CHECK_STATUS(psm_mesh_domain_node_xy(mesh, domain, p->xy, 2 * p->nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_domain_triangles(mesh, domain, p->tri, 3 * p->triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_domain_node_map(mesh, domain, p->map, p->nodes), PSM_OK);
}

/* Meshes `geometry` with `threads` workers and the domain list `ids`
 * (`count` 0: all), every domain's own mesh built at once if `eager`; NULL
 * on failure (counted). */
static psm_mesh *mesh_with(const psm_geometry *geometry, int32_t threads, const int32_t *ids,
                           size_t count, int32_t eager) {
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    int32_t threads_back = -1;
    size_t count_back = 99;
    int32_t eager_back = -1;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    if (options == NULL) return NULL;
    CHECK_STATUS(psm_options_set_threads(options, threads), PSM_OK);
    CHECK_STATUS(psm_options_get_threads(options, &threads_back), PSM_OK);
    CHECK(threads_back == threads);
    CHECK_STATUS(psm_options_set_domains(options, ids, count), PSM_OK);
    CHECK_STATUS(psm_options_domain_count(options, &count_back), PSM_OK);
    CHECK(count_back == count);
    CHECK_STATUS(psm_options_get_domain_meshes_eager(options, &eager_back), PSM_OK);
    CHECK(eager_back == 0);
    CHECK_STATUS(psm_options_set_domain_meshes_eager(options, eager), PSM_OK);
    CHECK_STATUS(psm_options_get_domain_meshes_eager(options, &eager_back), PSM_OK);
    CHECK(eager_back == eager);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options);
    return mesh;
}

/* The number of per-domain meshes `mesh` has built so far. */
static size_t builds_of(const psm_mesh *mesh) {
    size_t builds = 12345;
    CHECK_STATUS(psm_mesh_domain_builds(mesh, &builds), PSM_OK);
    return builds;
}

/* The two meshes' arrays are bitwise the same. */
static void check_bitwise_equal(const mesh_data *a, const mesh_data *b) {
    CHECK(a->nodes == b->nodes && a->triangles == b->triangles && a->edges == b->edges);
    if (a->nodes != b->nodes || a->triangles != b->triangles || a->edges != b->edges) return;
    CHECK(memcmp(a->xy, b->xy, 2 * a->nodes * sizeof(double)) == 0);
    CHECK(memcmp(a->spacing, b->spacing, a->nodes * sizeof(double)) == 0);
    CHECK(memcmp(a->tri, b->tri, 3 * a->triangles * sizeof(int32_t)) == 0);
    CHECK(memcmp(a->domain, b->domain, a->triangles * sizeof(int32_t)) == 0);
    CHECK(memcmp(a->nb, b->nb, 3 * a->triangles * sizeof(int32_t)) == 0);
    CHECK(memcmp(a->be, b->be, PSM_BOUNDARY_EDGE_VALUES * a->edges * sizeof(int32_t)) == 0);
}

int main(int argc, char **argv) {
    psm_geometry *geometry = NULL;
    psm_mesh *one = NULL, *two = NULL;
    mesh_data whole, whole2;
    int32_t ids[MAX_DOMAINS];
    size_t domains, k, interface_edges = 0, geometry_domains = 0;
    int32_t geometry_ids[MAX_DOMAINS];

    if (argc != 2) {
        fprintf(stderr, "usage: %s path/to/nine_domains.json\n", argv[0]);
        return 2;
    }
    CHECK_STATUS(psm_geometry_read_json(argv[1], &geometry), PSM_OK);
    if (geometry == NULL) return 1;
    one = mesh_with(geometry, 1, NULL, 0, 0);
    two = mesh_with(geometry, 2, NULL, 0, 1);
    if (one == NULL || two == NULL) {
        psm_mesh_free(one);
        psm_mesh_free(two);
        psm_geometry_free(geometry);
        return 1;
    }
    if (mesh_data_fetch(one, &whole) != 0 || mesh_data_fetch(two, &whole2) != 0) return 1;
    check_bitwise_equal(&whole, &whole2);
    domains = mesh_domain_ids(&whole, ids, MAX_DOMAINS);
    CHECK(domains == 9);
    /* Built on first use (one), or all at psm_generate (two, eager). */
    CHECK(builds_of(one) == 0);
    CHECK(builds_of(two) == domains);

    /* The geometry's own domain ids: the mesh's (ascending there), in file order. */
    {
        int32_t small[2] = {-7, -7};
        size_t i, j;
        CHECK_STATUS(psm_geometry_domain_count(geometry, &geometry_domains), PSM_OK);
        CHECK(geometry_domains == domains);
        CHECK_STATUS(psm_geometry_domain_ids(geometry, small, 2), PSM_BUFFER_TOO_SMALL);
        CHECK_MESSAGE_HAS("geometry domain ids");
        CHECK(small[0] == -7 && small[1] == -7);
        if (geometry_domains == domains) {
            CHECK_STATUS(psm_geometry_domain_ids(geometry, geometry_ids, MAX_DOMAINS), PSM_OK);
            for (i = 0; i < domains; i++) {
                int found = 0;
                for (j = 0; j < domains; j++) found += geometry_ids[j] == ids[i];
                CHECK(found == 1);
            }
        }
    }

    /* Errors: an unknown domain, in a query and in the domain list. */
    {
        size_t count = 123;
        double small[2] = {-1.0, -1.0};
        psm_options *options = NULL;
        psm_mesh *none = NULL;
        const int32_t unknown = 42;
        CHECK_STATUS(psm_mesh_domain_node_count(one, unknown, &count), PSM_INVALID_INDEX);
        CHECK_MESSAGE_HAS("domain 42");
        CHECK(count == 123);
        CHECK_STATUS(psm_mesh_domain_node_xy(one, ids[0], small, 2), PSM_BUFFER_TOO_SMALL);
        CHECK(small[0] == -1.0 && small[1] == -1.0);
        /* the unknown id built nothing; the too-small copy built domain ids[0] */
        CHECK(builds_of(one) == 1);
        CHECK_STATUS(psm_options_new(&options), PSM_OK);
        CHECK_STATUS(psm_options_set_domains(options, &unknown, 1), PSM_OK);
        CHECK_STATUS(psm_generate(geometry, options, &none), PSM_INVALID_ARGUMENT);
        CHECK_MESSAGE_HAS("domains");
        CHECK(none == NULL);
        psm_options_free(options);
    }

    for (k = 0; k < domains; k++) {
        const int32_t id = ids[k];
        psm_mesh *alone = mesh_with(geometry, 2, &id, 1, 0);
        mesh_data part;
        domain_data mine, theirs;
        double *a_records, *w_records;
        size_t a_count, w_count, t, e;
        if (alone == NULL) continue;
        if (mesh_data_fetch(alone, &part) == 0) {
            for (t = 0; t < part.triangles; t++) CHECK(part.domain[t] == id);
            /* Its own mesh, bitwise the whole-model run's mesh of the domain. */
            domain_data_fetch(alone, id, &mine);
            domain_data_fetch(one, id, &theirs);
            /* five getters, one build (the first domain's was built by the
               PSM_BUFFER_TOO_SMALL query above) */
            CHECK(builds_of(alone) == 1);
            CHECK(builds_of(one) == k + 1);
            CHECK(mine.nodes == theirs.nodes && mine.triangles == theirs.triangles);
            if (mine.nodes == theirs.nodes && mine.triangles == theirs.triangles) {
                CHECK(memcmp(mine.xy, theirs.xy, 2 * mine.nodes * sizeof(double)) == 0);
                CHECK(memcmp(mine.tri, theirs.tri, 3 * mine.triangles * sizeof(int32_t)) == 0);
            }
            /* The node map leads back to the whole mesh's coordinates. */
            for (t = 0; t < theirs.nodes; t++) {
                size_t g = (size_t)theirs.map[t];
                CHECK(memcmp(&theirs.xy[2 * t], &whole.xy[2 * g], 2 * sizeof(double)) == 0);
            }
            /* The nodes along every ring edge, interfaces included: same, same order. */
            a_records = boundary_records(&part, 0, id, &a_count);
            w_records = boundary_records(&whole, 0, id, &w_count);
            CHECK(a_count == w_count && a_count > 0);
            if (a_count == w_count) {
                CHECK(memcmp(a_records, w_records, RECORD_VALUES * a_count * sizeof(double)) == 0);
            }
            /* Count the edges of this domain the whole model has twice (interfaces). */
            for (e = 0; e < whole.edges; e++) {
                const int32_t *r = &whole.be[PSM_BOUNDARY_EDGE_VALUES * e];
                if (r[2] == id && find_boundary_edge(&whole, r[1], r[0]) >= 0) interface_edges++;
            }
            printf("domains: domain %d alone: %zu nodes, %zu triangles, %zu boundary edges\n",
                   (int)id, mine.nodes, mine.triangles, a_count);
            free(a_records);
            free(w_records);
            domain_data_free(&mine);
            domain_data_free(&theirs);
        }
        mesh_data_free(&part);
        psm_mesh_free(alone);
    }
    CHECK(interface_edges > 0);
    /* Every domain read again through all five getters, from both meshes:
       no rebuild, and the eager mesh's copies are the lazy one's. */
    for (k = 0; k < domains; k++) {
        domain_data again, eager;
        domain_data_fetch(one, ids[k], &again);
        domain_data_fetch(two, ids[k], &eager);
        CHECK(again.nodes == eager.nodes && again.triangles == eager.triangles);
        if (again.nodes == eager.nodes && again.triangles == eager.triangles) {
            CHECK(memcmp(again.xy, eager.xy, 2 * again.nodes * sizeof(double)) == 0);
            CHECK(memcmp(again.tri, eager.tri, 3 * again.triangles * sizeof(int32_t)) == 0);
            CHECK(memcmp(again.map, eager.map, again.nodes * sizeof(int32_t)) == 0);
        }
        domain_data_free(&again);
        domain_data_free(&eager);
    }
    CHECK(builds_of(one) == domains);
    CHECK(builds_of(two) == domains);
    printf("domains: %zu domains, each read through the five getters twice: %zu builds "
           "(lazy), %zu (eager)\n",
           domains, builds_of(one), builds_of(two));
    printf("domains: whole model %zu nodes, %zu triangles; %zu interface edge uses\n", whole.nodes,
           whole.triangles, interface_edges);
    mesh_data_free(&whole);
    mesh_data_free(&whole2);
    psm_mesh_free(one);
    psm_mesh_free(two);
    psm_geometry_free(geometry);
    if (failures != 0) {
        fprintf(stderr, "domains: %d checks failed\n", failures);
        return 1;
    }
    printf("domains: all checks passed\n");
    return 0;
}
