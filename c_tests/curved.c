/* Driver (e): an annulus with curved rings, built through the API: the outer
 * ring is 16 data points on the unit circle, the hole 12 on a circle of
 * radius 0.4, every edge flagged curved (psm_geometry_add_ring's `curved`
 * flags). The mesh follows the interpolating B-splines: boundary nodes on
 * the circles, the area inside the discretised boundary equal to the mesh's,
 * and both within a small fraction of the annulus's own area, pi (1 - 0.16).
 * Exit status 0 when every check passed. */
#include "mesh_checks.h"

#define OUTER 16
#define HOLE 12

static const double pi = 3.14159265358979323846;

/* Area inside the directed boundary edges (domain on the left). */
static double boundary_area(const mesh_data *d, int base) {
    double twice = 0.0;
    size_t e;
    for (e = 0; e < d->edges; e++) {
        const int32_t *r = &d->be[PSM_BOUNDARY_EDGE_VALUES * e];
        const double *a = &d->xy[2 * (r[0] - base)];
        const double *b = &d->xy[2 * (r[1] - base)];
        twice += a[0] * b[1] - b[0] * a[1];
    }
    return 0.5 * twice;
}

int main(void) {
    const int32_t domain_ids[] = {1};
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    int32_t outer[OUTER], hole[HOLE], curved_outer[OUTER], curved_hole[HOLE];
    mesh_data d;
    int k;
    size_t e;

    CHECK_STATUS(psm_geometry_new(&geometry), PSM_OK);
    for (k = 0; k < OUTER; k++) {
        double angle = 2.0 * pi * k / OUTER;
        CHECK_STATUS(psm_geometry_add_point(geometry, cos(angle), sin(angle), 0.05, &outer[k]),
                     PSM_OK);
        curved_outer[k] = 1;
    }
    for (k = 0; k < HOLE; k++) {
        double angle = -2.0 * pi * k / HOLE; /* clockwise */
        CHECK_STATUS(psm_geometry_add_point(geometry, 0.4 * cos(angle), 0.4 * sin(angle), 0.03,
                                            &hole[k]),
                     PSM_OK);
        curved_hole[k] = 1;
    }
    CHECK_STATUS(psm_geometry_add_domain(geometry, 1), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, outer, OUTER, curved_outer), PSM_OK);
    CHECK_STATUS(psm_geometry_add_ring(geometry, 1, hole, HOLE, curved_hole), PSM_OK);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options);
    psm_geometry_free(geometry);
    if (mesh == NULL) {
        return 1;
    }
    if (mesh_data_fetch(mesh, &d) == 0) {
        double inside = boundary_area(&d, 0);
        double annulus = pi * (1.0 - 0.16);
        double worst = 0.0;
        check_mesh(&d, 0, inside, domain_ids, 1, 1);
        CHECK(d.report.curved_segments == 2);
        /* the annulus meshed as the curves, not as the 16- and 12-gons (whose
         * area is 1.9 % smaller) */
        CHECK(fabs(inside - annulus) <= 2e-3 * annulus);
        for (e = 0; e < d.edges; e++) {
            const int32_t *r = &d.be[PSM_BOUNDARY_EDGE_VALUES * e];
            const double *p = &d.xy[2 * r[0]];
            double radius = sqrt(p[0] * p[0] + p[1] * p[1]);
            double off = r[3] == 0 ? fabs(radius - 1.0) : fabs(radius - 0.4);
            if (off > worst) worst = off;
        }
        CHECK(worst <= 1e-3);
        printf("curved annulus: %zu nodes, %zu triangles, %zu boundary edges; area %.9f "
               "(annulus %.9f), nodes at most %.2e off the circles\n",
               d.nodes, d.triangles, d.edges, inside, annulus, worst);
    }
    mesh_data_free(&d);
    psm_mesh_free(mesh);
    if (failures != 0) {
        fprintf(stderr, "curved: %d checks failed\n", failures);
        return 1;
    }
    printf("curved: all checks passed\n");
    return 0;
}
