/* Driver: quadratic triangles for a finite-element code. Meshes the annulus
 * of argv[1] (curved rings through 16 and 12 data points) at element order
 * 2 with the reverse Cuthill-McKee numbering and 1-based indices, assembles
 * the P2 mass matrix into the CSR pattern psmesh gives, and checks:
 * - every element's Jacobian determinant is positive at every quadrature
 *   point, and every pair of an element's nodes is in the pattern;
 * - the sum of the mass matrix's entries (the integral of 1 over the mesh)
 *   equals the area bounded by the quadratic boundary edges (Green's
 *   theorem along them) to 1e-10;
 * - against argv[2], the area the B-splines enclose, the error falls by at
 *   least 8 x when the spacing halves (a linear mesh's falls by about 4 x).
 * Exit status 0 when every check passed. */
#include "mesh_checks.h"

/* 6-point Gauss rule of degree 4 on the reference triangle (weights sum to 1/2). */
static const double QX[6] = {0.445948490915965, 0.108103018168070, 0.445948490915965,
                             0.091576213509771, 0.816847572980459, 0.091576213509771};
static const double QY[6] = {0.445948490915965, 0.445948490915965, 0.108103018168070,
                             0.091576213509771, 0.091576213509771, 0.816847572980459};
static const double QW[6] = {0.111690794839005, 0.111690794839005, 0.111690794839005,
                             0.054975871827661, 0.054975871827661, 0.054975871827661};

/* P2 shape functions and their derivatives at (x, y): corners 0, 1, 2, then
 * the mid-edge nodes of 0-1, 1-2, 2-0. */
static void shape(double x, double y, double n[6], double dx[6], double dy[6]) {
    double l = 1.0 - x - y;
    n[0] = l * (2.0 * l - 1.0);
    n[1] = x * (2.0 * x - 1.0);
    n[2] = y * (2.0 * y - 1.0);
    n[3] = 4.0 * x * l;
    n[4] = 4.0 * x * y;
    n[5] = 4.0 * y * l;
    dx[0] = 1.0 - 4.0 * l;
    dx[1] = 4.0 * x - 1.0;
    dx[2] = 0.0;
    dx[3] = 4.0 * (l - x);
    dx[4] = 4.0 * y;
    dx[5] = -4.0 * y;
    dy[0] = 1.0 - 4.0 * l;
    dy[1] = 0.0;
    dy[2] = 4.0 * y - 1.0;
    dy[3] = -4.0 * x;
    dy[4] = 4.0 * x;
    dy[5] = 4.0 * (l - y);
}

/* Position of column `column` (1-based) in row `row` (1-based) of the
 * pattern, or -1. */
static int64_t find(const int64_t *ia, const int32_t *ja, int32_t row, int32_t column) {
    int64_t lo = ia[row - 1] - 1, hi = ia[row] - 1;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (ja[mid] < column) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return (lo < ia[row] - 1 && ja[lo] == column) ? lo : -1;
}

/* Meshes at `factor` x the spacing; writes the P2 and P1 area errors. */
static void run(const char *path, double factor, double exact, double *error2, double *error1) {
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    size_t nodes = 0, triangles = 0, nonzeros = 0, t, e;
    double *xy, *mass, total = 0.0, green = 0.0, linear = 0.0;
    int32_t *tri6, *nb, *ja;
    int64_t *ia;
    int32_t order = 0;
    long bad_jacobians = 0, missing = 0;
    int k, q, a, b;

    CHECK_STATUS(psm_geometry_read_json(path, &geometry), PSM_OK);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_element_order(options, 2), PSM_OK);
    CHECK_STATUS(psm_options_get_element_order(options, &order), PSM_OK);
    CHECK(order == 2);
    CHECK_STATUS(psm_options_set_element_order(options, 3), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("element_order");
    CHECK_STATUS(psm_options_set_renumber(options, PSM_RENUMBER_RCM), PSM_OK);
    CHECK_STATUS(psm_options_set_index_base(options, 1), PSM_OK);
    CHECK_STATUS(psm_options_set_spacing_factor(options, factor), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options);
    psm_geometry_free(geometry);
    if (mesh == NULL) {
        exit(1);
    }
    CHECK_STATUS(psm_mesh_node_count(mesh, &nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_count(mesh, &triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_node_adjacency_count(mesh, &nonzeros), PSM_OK);
    xy = checked_malloc(2 * nodes, sizeof *xy);
    tri6 = checked_malloc(6 * triangles, sizeof *tri6);
    nb = checked_malloc(3 * triangles, sizeof *nb);
    ia = checked_malloc(nodes + 1, sizeof *ia);
    ja = checked_malloc(nonzeros, sizeof *ja);
    mass = checked_malloc(nonzeros, sizeof *mass);
    CHECK_STATUS(psm_mesh_node_xy(mesh, xy, 2 * nodes), PSM_OK);
    CHECK_STATUS(psm_mesh_triangles6(mesh, tri6, 6 * triangles - 1), PSM_BUFFER_TOO_SMALL);
    CHECK_STATUS(psm_mesh_triangles6(mesh, tri6, 6 * triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_neighbors(mesh, nb, 3 * triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_node_adjacency_csr(mesh, ia, nodes + 1, ja, nonzeros), PSM_OK);
    CHECK(ia[0] == 1 && ia[nodes] == (int64_t)nonzeros + 1);
    for (e = 0; e < nonzeros; e++) {
        mass[e] = 0.0;
    }

    for (t = 0; t < triangles; t++) {
        const int32_t *v = &tri6[6 * t];
        double px[6], py[6];
        for (k = 0; k < 6; k++) {
            px[k] = xy[2 * (v[k] - 1)];
            py[k] = xy[2 * (v[k] - 1) + 1];
        }
        linear += 0.5 * ((px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]));
        for (q = 0; q < 6; q++) {
            double n[6], dx[6], dy[6], j11 = 0, j12 = 0, j21 = 0, j22 = 0, det;
            shape(QX[q], QY[q], n, dx, dy);
            for (k = 0; k < 6; k++) {
                j11 += (px[k] - px[0]) * dx[k];
                j12 += (px[k] - px[0]) * dy[k];
                j21 += (py[k] - py[0]) * dx[k];
                j22 += (py[k] - py[0]) * dy[k];
            }
            det = j11 * j22 - j12 * j21;
            if (!(det > 0.0)) {
                bad_jacobians++;
            }
            for (a = 0; a < 6; a++) {
                for (b = 0; b < 6; b++) {
                    int64_t at = find(ia, ja, v[a], v[b]);
                    if (at < 0) {
                        missing++;
                    } else {
                        mass[at] += QW[q] * det * n[a] * n[b];
                    }
                }
            }
        }
        /* Boundary edges: the side from corner k to k+1 faces corner k+2. */
        for (k = 0; k < 3; k++) {
            if (nb[3 * t + (k + 2) % 3] == PSM_NO_NEIGHBOR) {
                int i0 = v[k] - 1, i1 = v[(k + 1) % 3] - 1, im = v[3 + k] - 1;
                /* 3-point Gauss on s in [0, 1] of (x y' - y x') / 2 along the parabola. */
                static const double S[3] = {0.112701665379258, 0.5, 0.887298334620742};
                static const double W[3] = {0.277777777777778, 0.444444444444444,
                                            0.277777777777778};
                int s;
                for (s = 0; s < 3; s++) {
                    double u = S[s];
                    double fa = (1 - u) * (1 - 2 * u), fm = 4 * u * (1 - u), fb = u * (2 * u - 1);
                    double ga = 4 * u - 3, gm = 4 - 8 * u, gb = 4 * u - 1;
                    double x = fa * xy[2 * i0] + fm * xy[2 * im] + fb * xy[2 * i1];
                    double y = fa * xy[2 * i0 + 1] + fm * xy[2 * im + 1] + fb * xy[2 * i1 + 1];
                    double x1 = ga * xy[2 * i0] + gm * xy[2 * im] + gb * xy[2 * i1];
                    double y1 = ga * xy[2 * i0 + 1] + gm * xy[2 * im + 1] + gb * xy[2 * i1 + 1];
                    green += 0.5 * W[s] * (x * y1 - y * x1);
                }
            }
        }
    }
    for (e = 0; e < nonzeros; e++) {
        total += mass[e];
    }
    {
        double worst = 0.0;
        CHECK_STATUS(psm_mesh_min_scaled_jacobian(mesh, 0, &worst), PSM_OK);
        CHECK(worst >= 0.2 && worst <= 1.0);
        CHECK_STATUS(psm_mesh_min_scaled_jacobian(mesh, 7, &worst), PSM_INVALID_ARGUMENT);
    }
    CHECK(bad_jacobians == 0);
    CHECK(missing == 0);
    CHECK(fabs(total - green) <= 1e-10 * green);
    *error2 = fabs(total - exact) / exact;
    *error1 = fabs(linear - exact) / exact;
    printf("order2: spacing factor %.2f: %lu nodes, %lu triangles, %lu pattern entries, "
           "sum of M %.15f, boundary area %.15f, P2 error %.3e, P1 error %.3e\n",
           factor, (unsigned long)nodes, (unsigned long)triangles, (unsigned long)nonzeros, total,
           green, *error2, *error1);
    free(xy);
    free(tri6);
    free(nb);
    free(ia);
    free(ja);
    free(mass);
    psm_mesh_free(mesh);
}

int main(int argc, char **argv) {
    double exact, coarse2, coarse1, fine2, fine1;
    if (argc != 3) {
        fprintf(stderr, "usage: order2 ANNULUS.json ENCLOSED_AREA\n");
        return 2;
    }
    exact = strtod(argv[2], NULL);
    run(argv[1], 1.0, exact, &coarse2, &coarse1);
    run(argv[1], 0.5, exact, &fine2, &fine1);
    printf("order2: error ratio when the spacing halves: P2 %.1f, P1 %.1f\n", coarse2 / fine2,
           coarse1 / fine1);
    CHECK(coarse2 >= 8.0 * fine2);
    CHECK(fine2 < fine1);
    if (failures != 0) {
        fprintf(stderr, "order2: %d checks failed\n", failures);
        return 1;
    }
    printf("order2: all checks passed\n");
    return 0;
}
