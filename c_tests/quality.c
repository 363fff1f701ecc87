/* Driver: reads nested_three.json (its path is argv[1]), meshes it and reads
 * the quality through psm_mesh_quality_summary (whole mesh and each domain)
 * and the per-triangle arrays, checking that they agree with each other:
 * smallest and largest angles, radius ratios and areas of the summaries are
 * those of the arrays, histograms and per-domain triangle counts add up, and
 * every Jacobian is positive. Exit status 0 when all passed. */
#include <stddef.h>

#include "mesh_checks.h"

#define DOMAINS 3

/* The layout the Rust side asserts: 304 bytes, no hidden padding. */
static void check_layout(void) {
    CHECK(sizeof(psm_quality_summary) == 304);
    CHECK(offsetof(psm_quality_summary, triangles) == 8);
    CHECK(offsetof(psm_quality_summary, min_angle_deg) == 72);
    CHECK(offsetof(psm_quality_summary, min_angle_percentiles_deg) == 160);
    CHECK(offsetof(psm_quality_summary, min_angle_histogram) == 208);
    CHECK(PSM_QUALITY_HISTOGRAM_BINS == 12);
}

/* The summary `s` against the per-triangle arrays, over the triangles of
 * domain `domain` (all when 0). */
static void check_against_arrays(const psm_quality_summary *s, int32_t domain, size_t triangles,
                                 const int32_t *domains, const double *min_angles,
                                 const double *max_angles, const double *ratios,
                                 const double *jacobians) {
    double min_angle = 1000.0, max_angle = -1.0, min_ratio = 1000.0, area = 0.0, mean = 0.0;
    int64_t count = 0, below = 0, bins = 0;
    size_t t;
    int k;
    for (t = 0; t < triangles; t++) {
        if (domain != 0 && domains[t] != domain) {
            continue;
        }
        count++;
        if (min_angles[t] < min_angle) min_angle = min_angles[t];
        if (max_angles[t] > max_angle) max_angle = max_angles[t];
        if (ratios[t] < min_ratio) min_ratio = ratios[t];
        if (min_angles[t] < 30.0) below++;
        area += 0.5 * jacobians[t];
        mean += min_angles[t];
    }
    CHECK(count > 0);
    CHECK(s->domain == domain);
    CHECK(s->reserved == 0);
    CHECK(s->triangles == count);
    CHECK(s->min_angle_deg == min_angle);
    CHECK(s->max_angle_deg == max_angle);
    CHECK(s->min_radius_ratio == min_ratio);
    CHECK(s->triangles_below_30_deg == below);
    CHECK(fabs(s->total_area - area) <= 1e-9 * area);
    CHECK(fabs(s->mean_min_angle_deg - mean / (double)count) <= 1e-9 * s->mean_min_angle_deg);
    for (k = 0; k < PSM_QUALITY_HISTOGRAM_BINS; k++) {
        CHECK(s->min_angle_histogram[k] >= 0);
        bins += s->min_angle_histogram[k];
    }
    CHECK(bins == s->triangles);
    CHECK(s->degenerate_triangles == 0 && s->inverted_triangles == 0);
    CHECK(s->edges > s->triangles);
    CHECK(s->tau > 0.0 && s->tau <= 1.0);
    CHECK(s->edges_within_band > 0.0 && s->edges_within_band <= 1.0);
    CHECK(s->min_length_ratio > 0.0 && s->min_length_ratio <= s->max_length_ratio);
    CHECK(s->min_angle_percentiles_deg[0] >= s->min_angle_deg);
    CHECK(s->min_angle_percentiles_deg[0] <= s->min_angle_percentiles_deg[1]);
    CHECK(s->min_angle_percentiles_deg[1] <= s->min_angle_percentiles_deg[2]);
    CHECK(s->radius_ratio_percentiles[0] >= s->min_radius_ratio);
    CHECK(s->min_angle_away_from_sharp_corners_deg >= s->min_angle_deg);
}

int main(int argc, char **argv) {
    static const double expected_area[DOMAINS + 1] = {64.0, 48.0, 12.0, 4.0};
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    psm_quality_summary whole, part, untouched;
    size_t triangles = 0, t;
    double *min_angles, *max_angles, *ratios, *jacobians;
    int32_t *domains;
    int64_t sum = 0;
    int32_t d;

    if (argc != 2) {
        fprintf(stderr, "usage: %s path/to/nested_three.json\n", argv[0]);
        return 2;
    }
    check_layout();
    CHECK_STATUS(psm_geometry_read_json(argv[1], &geometry), PSM_OK);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_options_set_index_base(options, 1), PSM_OK);
    if (geometry == NULL || options == NULL) {
        return 1;
    }
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    psm_options_free(options);
    psm_geometry_free(geometry);
    if (mesh == NULL) {
        return 1;
    }
    CHECK_STATUS(psm_mesh_triangle_count(mesh, &triangles), PSM_OK);
    CHECK(triangles > 0);
    min_angles = checked_malloc(triangles, sizeof(double));
    max_angles = checked_malloc(triangles, sizeof(double));
    ratios = checked_malloc(triangles, sizeof(double));
    jacobians = checked_malloc(triangles, sizeof(double));
    domains = checked_malloc(triangles, sizeof(int32_t));
    CHECK_STATUS(psm_mesh_triangle_domains(mesh, domains, triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_min_angles(mesh, min_angles, triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_max_angles(mesh, max_angles, triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_radius_ratios(mesh, ratios, triangles), PSM_OK);
    CHECK_STATUS(psm_mesh_triangle_jacobians(mesh, jacobians, triangles), PSM_OK);
    for (t = 0; t < triangles; t++) {
        CHECK(jacobians[t] > 0.0);
        CHECK(min_angles[t] > 0.0 && min_angles[t] <= 60.0 + 1e-9);
        CHECK(max_angles[t] >= 60.0 - 1e-9 && max_angles[t] < 180.0);
        CHECK(ratios[t] > 0.0 && ratios[t] <= 1.0 + 1e-12);
    }

    CHECK_STATUS(psm_mesh_quality_summary(mesh, 0, &whole), PSM_OK);
    check_against_arrays(&whole, 0, triangles, domains, min_angles, max_angles, ratios, jacobians);
    CHECK((size_t)whole.triangles == triangles);
    CHECK(fabs(whole.total_area - expected_area[0]) < 1e-9);
    for (d = 1; d <= DOMAINS; d++) {
        CHECK_STATUS(psm_mesh_quality_summary(mesh, d, &part), PSM_OK);
        check_against_arrays(&part, d, triangles, domains, min_angles, max_angles, ratios,
                             jacobians);
        CHECK(fabs(part.total_area - expected_area[d]) < 1e-9);
        CHECK(part.min_angle_deg >= whole.min_angle_deg);
        sum += part.triangles;
        printf("domain %d: %lld triangles, min angle %.2f deg, tau %.3f, %.1f%% of edges in "
               "[0.7, 1.4] s, %lld below 30 deg\n",
               (int)d, (long long)part.triangles, part.min_angle_deg, part.tau,
               100.0 * part.edges_within_band, (long long)part.triangles_below_30_deg);
    }
    CHECK(sum == whole.triangles);

    /* Refusals leave the caller's memory as it was. */
    memset(&untouched, 0x5a, sizeof untouched);
    part = untouched;
    CHECK_STATUS(psm_mesh_quality_summary(mesh, DOMAINS + 1, &part), PSM_INVALID_INDEX);
    CHECK_MESSAGE_HAS("domain 4 ");
    CHECK(memcmp(&part, &untouched, sizeof part) == 0);
    CHECK_STATUS(psm_mesh_quality_summary(mesh, 0, NULL), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_mesh_quality_summary(NULL, 0, &part), PSM_NULL_ARGUMENT);
    CHECK(memcmp(&part, &untouched, sizeof part) == 0);
    jacobians[0] = -1.0;
    CHECK_STATUS(psm_mesh_triangle_jacobians(mesh, jacobians, triangles - 1), PSM_BUFFER_TOO_SMALL);
    CHECK(jacobians[0] == -1.0);
    CHECK_STATUS(psm_mesh_triangle_min_angles(mesh, NULL, triangles), PSM_NULL_ARGUMENT);

    printf("quality: %zu triangles, min angle %.2f deg (mean %.2f), tau %.3f\n", triangles,
           whole.min_angle_deg, whole.mean_min_angle_deg, whole.tau);
    free(min_angles);
    free(max_angles);
    free(ratios);
    free(jacobians);
    free(domains);
    psm_mesh_free(mesh);
    if (failures != 0) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("all checks passed\n");
    return 0;
}
