/* MPI driver: three ranks mesh the nine domains of nine_domains.json (its
 * path is argv[1]) between them, rank r the domains with (id - 1) % 3 == r,
 * each through psm_options_set_domains, without communicating while they
 * mesh. Each rank sends rank 0, per domain, the records of the domain's
 * boundary edges (ring, edge and the coordinates of both nodes, in the
 * mesh's order). Rank 0 meshes the whole model itself and checks with memcmp
 * that every domain's records are bitwise the whole-model run's, that every
 * domain arrived exactly once, and that along every interface (an edge the
 * whole model has in both directions) the two ranks' nodes coincide bitwise.
 * Rank 0 prints "mpi_domains: all checks passed"; any failure on any rank
 * gives a non-zero exit. */
#include <mpi.h>

#include "domain_checks.h"

#define MAX_DOMAINS 64
#define RANKS 3
#define TAG_HEADER 1
#define TAG_RECORDS 2

/* Meshes `geometry` with one worker thread (three ranks share the cores)
 * and the domain list `ids` (`count` 0: all); NULL on failure (counted). */
static psm_mesh *mesh_with(const psm_geometry *geometry, const int32_t *ids, size_t count) {
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    if (options == NULL) return NULL;
    CHECK_STATUS(psm_options_set_threads(options, 1), PSM_OK);
    CHECK_STATUS(psm_options_set_domains(options, ids, count), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options);
    return mesh;
}

/* What rank 0 holds of one domain: the records as a rank sent them. */
typedef struct received {
    int32_t domain;
    int rank;
    size_t count;
    double *records;
} received;

int main(int argc, char **argv) {
    int rank = 0, size = 0, total = 0;
    psm_geometry *geometry = NULL;
    psm_mesh *whole = NULL, *mine = NULL;
    mesh_data w, m;
    int32_t ids[MAX_DOMAINS], my_ids[MAX_DOMAINS];
    int domains = 0, my_count = 0, k;

    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (argc != 2 || size != RANKS) {
        if (rank == 0) fprintf(stderr, "usage: mpirun -np 3 %s path/to/nine_domains.json\n", argv[0]);
        MPI_Finalize();
        return 2;
    }
    CHECK_STATUS(psm_geometry_read_json(argv[1], &geometry), PSM_OK);
    if (geometry == NULL) MPI_Abort(MPI_COMM_WORLD, 1);

    /* Rank 0 meshes the whole model and tells every rank the domain ids. */
    if (rank == 0) {
        whole = mesh_with(geometry, NULL, 0);
        if (whole == NULL || mesh_data_fetch(whole, &w) != 0) MPI_Abort(MPI_COMM_WORLD, 1);
        domains = (int)mesh_domain_ids(&w, ids, MAX_DOMAINS);
        CHECK(domains == 9);
    }
    MPI_Bcast(&domains, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Bcast(ids, domains, MPI_INT32_T, 0, MPI_COMM_WORLD);

    /* Every rank meshes its own domains only. */
    for (k = 0; k < domains; k++) {
        if ((ids[k] - 1) % RANKS == rank) my_ids[my_count++] = ids[k];
    }
    mine = mesh_with(geometry, my_ids, (size_t)my_count);
    if (mine == NULL || mesh_data_fetch(mine, &m) != 0) MPI_Abort(MPI_COMM_WORLD, 1);
    {
        size_t t;
        for (t = 0; t < m.triangles; t++) {
            int own = 0;
            for (k = 0; k < my_count; k++) own |= m.domain[t] == my_ids[k];
            CHECK(own);
        }
    }

    if (rank != 0) {
        /* Header: domain id and record count; then the records. */
        MPI_Send(&my_count, 1, MPI_INT, 0, TAG_HEADER, MPI_COMM_WORLD);
        for (k = 0; k < my_count; k++) {
            size_t count;
            double *records = boundary_records(&m, 0, my_ids[k], &count);
            long header[2];
            header[0] = my_ids[k];
            header[1] = (long)count;
            MPI_Send(header, 2, MPI_LONG, 0, TAG_HEADER, MPI_COMM_WORLD);
            MPI_Send(records, (int)(RECORD_VALUES * count), MPI_DOUBLE, 0, TAG_RECORDS,
                     MPI_COMM_WORLD);
            free(records);
        }
    } else {
        received got[MAX_DOMAINS];
        int arrived = 0, source, d;
        size_t e, interfaces = 0, across = 0;
        /* Rank 0's own domains, then the other ranks' in rank order. */
        for (k = 0; k < my_count; k++) {
            got[arrived].domain = my_ids[k];
            got[arrived].rank = 0;
            got[arrived].records = boundary_records(&m, 0, my_ids[k], &got[arrived].count);
            arrived++;
        }
        for (source = 1; source < RANKS; source++) {
            int count = 0;
            MPI_Recv(&count, 1, MPI_INT, source, TAG_HEADER, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            for (k = 0; k < count && arrived < MAX_DOMAINS; k++) {
                long header[2];
                MPI_Recv(header, 2, MPI_LONG, source, TAG_HEADER, MPI_COMM_WORLD,
                         MPI_STATUS_IGNORE);
                got[arrived].domain = (int32_t)header[0];
                got[arrived].rank = source;
                got[arrived].count = (size_t)header[1];
                got[arrived].records = checked_malloc(RECORD_VALUES * got[arrived].count,
                                                      sizeof(double));
                MPI_Recv(got[arrived].records, (int)(RECORD_VALUES * got[arrived].count),
                         MPI_DOUBLE, source, TAG_RECORDS, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
                CHECK((got[arrived].domain - 1) % RANKS == source);
                arrived++;
            }
        }
        CHECK(arrived == domains);
        /* Every domain once, its records bitwise the whole-model run's. */
        for (d = 0; d < domains; d++) {
            int found = 0;
            size_t count;
            double *expected = boundary_records(&w, 0, ids[d], &count);
            for (k = 0; k < arrived; k++) {
                if (got[k].domain != ids[d]) continue;
                found++;
                CHECK(got[k].count == count && count > 0);
                if (got[k].count == count) {
                    CHECK(memcmp(got[k].records, expected, RECORD_VALUES * count * sizeof(double)) ==
                          0);
                }
            }
            CHECK(found == 1);
            free(expected);
        }
        /* Interfaces: edge a->b of domain p (from one rank) and b->a of
         * domain q (from another) carry the same two nodes, bitwise. The
         * whole-model run says which edges they are and where each lies in
         * its domain's records. */
        for (e = 0; e < w.edges; e++) {
            const int32_t *r = &w.be[PSM_BOUNDARY_EDGE_VALUES * e];
            long twin = find_boundary_edge(&w, r[1], r[0]);
            const double *here = NULL, *there = NULL;
            int here_rank = -1, there_rank = -1;
            size_t i, position;
            if (twin < 0 || r[2] == 0) continue;
            for (k = 0; k < arrived; k++) {
                /* position of edge e (or its twin) among its domain's edges */
                size_t target = got[k].domain == r[2] ? e : (size_t)twin;
                const int32_t owner = got[k].domain;
                if (owner != r[2] && owner != w.be[PSM_BOUNDARY_EDGE_VALUES * (size_t)twin + 2])
                    continue;
                position = 0;
                for (i = 0; i < target; i++) {
                    if (w.be[PSM_BOUNDARY_EDGE_VALUES * i + 2] == owner) position++;
                }
                if (position >= got[k].count) continue;
                if (owner == r[2]) {
                    here = &got[k].records[RECORD_VALUES * position];
                    here_rank = got[k].rank;
                } else {
                    there = &got[k].records[RECORD_VALUES * position];
                    there_rank = got[k].rank;
                }
            }
            CHECK(here != NULL && there != NULL);
            if (here != NULL && there != NULL) {
                CHECK(memcmp(&here[2], &there[4], 2 * sizeof(double)) == 0);
                CHECK(memcmp(&here[4], &there[2], 2 * sizeof(double)) == 0);
                interfaces++;
                across += here_rank != there_rank;
            }
        }
        CHECK(interfaces > 0 && across > 0);
        printf("mpi_domains: %d ranks, %d domains, whole model %zu nodes; %zu interface edge "
               "uses matched, %zu of them between two ranks\n",
               size, domains, w.nodes, interfaces, across);
        for (k = 0; k < arrived; k++) free(got[k].records);
        mesh_data_free(&w);
        psm_mesh_free(whole);
    }
    printf("mpi_domains: rank %d meshed %d domains: %zu nodes, %zu triangles\n", rank, my_count,
           m.nodes, m.triangles);
    mesh_data_free(&m);
    psm_mesh_free(mine);
    psm_geometry_free(geometry);

    MPI_Allreduce(&failures, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    MPI_Finalize();
    if (total != 0) {
        if (rank == 0) fprintf(stderr, "mpi_domains: %d checks failed\n", total);
        return 1;
    }
    if (rank == 0) printf("mpi_domains: all checks passed\n");
    return 0;
}
