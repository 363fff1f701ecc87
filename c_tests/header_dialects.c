/* Compiled, not run, by tests/header_dialects.rs: as C89 and C++98 with
 * -pedantic -Werror, and as C99 with clang -Weverything -Werror, so that
 * psmesh.h stays usable from old and strict code. The file itself keeps to
 * C89 (declarations first, block comments only) for the same reason. It touches
 * every kind of item the header declares: the status enum, the opaque
 * handles, the report struct, the constants and a few functions. */
#include "psmesh.h"

int psmesh_header_check(void);

int psmesh_header_check(void) {
    psm_options *options = NULL;
    psm_geometry *geometry = NULL;
    psm_mesh *mesh = NULL;
    psm_report report;
    psm_status status = PSM_OK;
    int64_t budget = 0;
    int32_t base = PSM_NO_NEIGHBOR;
    double alpha = 0.0;
    size_t values = PSM_BOUNDARY_EDGE_VALUES;

    report.budget_exhausted = 0;
    report.nodes = 0;
    if (psm_abi_version() != PSM_ABI_VERSION) {
        return -1;
    }
    status = psm_options_new(&options);
    if (status == PSM_OK) {
        status = psm_options_set_method(options, PSM_METHOD_DIRECT);
        (void)psm_options_get_max_nodes(options, &budget);
        (void)psm_options_get_alpha(options, &alpha);
        (void)psm_options_get_index_base(options, &base);
    }
    if (psm_geometry_new(&geometry) == PSM_OK &&
        psm_generate(geometry, options, &mesh) == PSM_OK) {
        (void)psm_mesh_report(mesh, &report);
        (void)psm_mesh_index_base(mesh, &base);
    }
    if (status != PSM_OK) {
        (void)psm_set_last_error_message(psm_status_message((int32_t)status));
    }
    psm_mesh_free(mesh);
    psm_geometry_free(geometry);
    psm_options_free(options);
    return (int)status + (int)(budget > 0) + (int)(alpha > 0.0) + (int)base + (int)values +
           (int)report.budget_exhausted + (int)report.nodes;
}
