/* Driver (e): psm_mesh_write. Reads nested_three.json (argv[1]), meshes it,
 * writes every format into the scratch directory argv[2] with default and
 * with explicit write options, checks each file's first bytes, and checks
 * the errors: NULL arguments, unknown formats and extensions, out-of-range
 * options, and an unwritable path (PSM_IO naming the path and the reason,
 * no file left behind). Exit status 0 when all passed. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>

#include "mesh_checks.h"

/* True when the file `dir/name` exists and starts with `prefix`. */
static int starts_with(const char *dir, const char *name, const char *prefix) {
    char path[4096];
    char head[64] = {0};
    size_t length = strlen(prefix);
    FILE *file;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    file = fopen(path, "rb");
    if (file == NULL) {
        fprintf(stderr, "%s was not written\n", path);
        return 0;
    }
    if (length >= sizeof head || fread(head, 1, length, file) != length) {
        fclose(file);
        return 0;
    }
    fclose(file);
    if (memcmp(head, prefix, length) != 0) {
        fprintf(stderr, "%s starts with \"%.*s\", not \"%s\"\n", path, (int)length, head, prefix);
        return 0;
    }
    return 1;
}

/* Number of directory entries other than . and .. */
static int entries(const char *dir) {
    DIR *d = opendir(dir);
    struct dirent *e;
    int count = 0;
    if (d == NULL) {
        return -1;
    }
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            count++;
        }
    }
    closedir(d);
    return count;
}

static void remove_all(const char *dir) {
    DIR *d = opendir(dir);
    struct dirent *e;
    char path[4096];
    if (d == NULL) {
        return;
    }
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            remove(path);
        }
    }
    closedir(d);
}

int main(int argc, char **argv) {
    psm_geometry *geometry = NULL;
    psm_options *options = NULL;
    psm_mesh *mesh = NULL;
    psm_write_options *write_options = NULL;
    char path[4096];
    const char *dir;

    if (argc != 3) {
        fprintf(stderr, "usage: %s nested_three.json scratch-dir\n", argv[0]);
        return 2;
    }
    dir = argv[2];
    remove_all(dir);
    CHECK_STATUS(psm_geometry_read_json(argv[1], &geometry), PSM_OK);
    CHECK_STATUS(psm_options_new(&options), PSM_OK);
    CHECK_STATUS(psm_generate(geometry, options, &mesh), PSM_OK);
    if (mesh == NULL) {
        return 1;
    }

    /* Every format with the defaults (NULL options). */
    snprintf(path, sizeof path, "%s/mesh.vtu", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_BY_EXTENSION, NULL), PSM_OK);
    CHECK(starts_with(dir, "mesh.vtu", "<?xml"));
    snprintf(path, sizeof path, "%s/mesh.msh", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_BY_EXTENSION, NULL), PSM_OK);
    CHECK(starts_with(dir, "mesh.msh", "$MeshFormat\n4.1 0 8\n"));
    snprintf(path, sizeof path, "%s/legacy.msh", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_MSH22, NULL), PSM_OK);
    CHECK(starts_with(dir, "legacy.msh", "$MeshFormat\n2.2 0 8\n"));
    snprintf(path, sizeof path, "%s/mesh.node", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_TRIANGLE, NULL), PSM_OK);
    CHECK(starts_with(dir, "mesh.node", "# psmesh"));
    CHECK(starts_with(dir, "mesh.ele", "# psmesh"));
    CHECK(starts_with(dir, "mesh.poly", "# psmesh"));
    CHECK(starts_with(dir, "mesh.neigh", ""));
    snprintf(path, sizeof path, "%s/cells.disv", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_DISV, NULL), PSM_OK);
    CHECK(starts_with(dir, "cells.disv", "# MODFLOW 6 DISV"));
    snprintf(path, sizeof path, "%s/dual.disv", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_DISV_VORONOI, NULL), PSM_OK);
    CHECK(starts_with(dir, "dual.disv", "# MODFLOW 6 DISV"));
    snprintf(path, sizeof path, "%s/picture.svg", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_BY_EXTENSION, NULL), PSM_OK);
    CHECK(starts_with(dir, "picture.svg", "<svg"));
    CHECK(entries(dir) == 10);

    /* Explicit options. */
    CHECK_STATUS(psm_write_options_new(&write_options), PSM_OK);
    if (write_options == NULL) {
        return 1;
    }
    CHECK_STATUS(psm_write_options_set_vtu_encoding(write_options, PSM_VTU_RAW), PSM_OK);
    CHECK_STATUS(psm_write_options_set_vtu_quality(write_options, 1), PSM_OK);
    CHECK_STATUS(psm_write_options_set_vtu_boundary_lines(write_options, 0), PSM_OK);
    CHECK_STATUS(psm_write_options_set_index_base(write_options, 0), PSM_OK);
    CHECK_STATUS(psm_write_options_set_layer(write_options, 12.5, -30.0), PSM_OK);
    CHECK_STATUS(psm_write_options_set_svg_coloring(write_options, PSM_SVG_COLOR_QUALITY), PSM_OK);
    snprintf(path, sizeof path, "%s/raw.vtu", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_VTU, write_options), PSM_OK);
    CHECK(starts_with(dir, "raw.vtu", "<?xml"));
    snprintf(path, sizeof path, "%s/zero.node", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_TRIANGLE, write_options), PSM_OK);
    CHECK(starts_with(dir, "zero.node", "# psmesh"));
    snprintf(path, sizeof path, "%s/layer.disv", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_DISV, write_options), PSM_OK);
    snprintf(path, sizeof path, "%s/quality.svg", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_SVG, write_options), PSM_OK);
    {
        const double bottoms[3] = {-10.0, -15.0, -25.0};
        const int32_t active[1] = {1};
        CHECK_STATUS(psm_write_options_set_layers(write_options, 0.0, bottoms, 3), PSM_OK);
        CHECK_STATUS(psm_write_options_set_active_domains(write_options, active, 1), PSM_OK);
        snprintf(path, sizeof path, "%s/layers.disv", dir);
        CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_DISV_VORONOI, write_options), PSM_OK);
        CHECK(starts_with(dir, "layers.disv", "# MODFLOW 6 DISV"));
        /* Domain 1's own elevations: TOP and BOTM per cell. */
        const double domain_bottoms[3] = {-8.0, -15.0, -30.0};
        CHECK_STATUS(psm_write_options_set_domain_layers(write_options, 1, 2.0, domain_bottoms, 3), PSM_OK);
        snprintf(path, sizeof path, "%s/domains.disv", dir);
        CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_DISV, write_options), PSM_OK);
        CHECK(starts_with(dir, "domains.disv", "# MODFLOW 6 DISV"));
        CHECK_STATUS(psm_write_options_set_domain_layers(write_options, 1, 2.0, domain_bottoms, 2), PSM_INVALID_ARGUMENT);
        CHECK_MESSAGE_HAS("domain 1");
        CHECK_STATUS(psm_write_options_set_domain_layers(write_options, 1, -9.0, domain_bottoms, 3), PSM_INVALID_ARGUMENT);
        CHECK_MESSAGE_HAS("layer 1");
        CHECK_STATUS(psm_write_options_set_domain_layers(write_options, 1, 2.0, NULL, 3), PSM_NULL_ARGUMENT);
        CHECK_STATUS(psm_write_options_set_domain_layers(write_options, 77, 2.0, domain_bottoms, 3), PSM_OK);
        snprintf(path, sizeof path, "%s/unknown.disv", dir);
        CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_DISV, write_options), PSM_INVALID_ARGUMENT);
        CHECK_MESSAGE_HAS("domain 77");
        CHECK_STATUS(psm_write_options_set_domain_layers(write_options, 77, 0.0, NULL, 0), PSM_OK);
        CHECK_STATUS(psm_write_options_set_domain_layers(write_options, 1, 0.0, NULL, 0), PSM_OK);
        const double rising[2] = {-10.0, -5.0};
        CHECK_STATUS(psm_write_options_set_layers(write_options, 0.0, rising, 2), PSM_INVALID_ARGUMENT);
        CHECK_MESSAGE_HAS("layer 2");
        CHECK_STATUS(psm_write_options_set_layers(write_options, 0.0, NULL, 2), PSM_NULL_ARGUMENT);
        CHECK_STATUS(psm_write_options_set_active_domains(write_options, NULL, 1), PSM_NULL_ARGUMENT);
        CHECK_STATUS(psm_write_options_set_active_domains(write_options, NULL, 0), PSM_OK);
        CHECK_STATUS(psm_write_options_set_layers(write_options, 12.5, NULL, 0), PSM_OK);
    }
    CHECK(entries(dir) == 10 + 1 + 4 + 1 + 1 + 1 + 1);

    /* Refused option values leave the options as they were. */
    CHECK_STATUS(psm_write_options_set_vtu_encoding(write_options, 9), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_write_options_set_vtu_quality(write_options, 2), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_write_options_set_index_base(write_options, 2), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_write_options_set_index_base(write_options, -1), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_write_options_set_layer(write_options, 0.0, 1.0), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("bottom");
    CHECK_STATUS(psm_write_options_set_layer(write_options, NAN, 0.0), PSM_INVALID_ARGUMENT);
    CHECK_STATUS(psm_write_options_set_svg_coloring(write_options, 5), PSM_INVALID_ARGUMENT);

    /* Errors of psm_mesh_write. */
    snprintf(path, sizeof path, "%s/x.vtu", dir);
    CHECK_STATUS(psm_mesh_write(NULL, path, PSM_FORMAT_VTU, NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("mesh");
    CHECK_STATUS(psm_mesh_write(mesh, NULL, PSM_FORMAT_VTU, NULL), PSM_NULL_ARGUMENT);
    CHECK_MESSAGE_HAS("path");
    CHECK_STATUS(psm_mesh_write(mesh, path, 99, NULL), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("format 99");
    CHECK_STATUS(psm_mesh_write(mesh, path, -1, NULL), PSM_INVALID_ARGUMENT);
    snprintf(path, sizeof path, "%s/mesh.xyz", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_BY_EXTENSION, NULL), PSM_INVALID_ARGUMENT);
    CHECK_MESSAGE_HAS("mesh.xyz");
    snprintf(path, sizeof path, "%s/missing/mesh.vtu", dir);
    CHECK_STATUS(psm_mesh_write(mesh, path, PSM_FORMAT_VTU, write_options), PSM_IO);
    CHECK_MESSAGE_HAS("missing/mesh.vtu");
    CHECK_MESSAGE_HAS("No such file or directory");
    CHECK(entries(dir) == 19); /* nothing new: no partial or temporary file */
    CHECK_STATUS(psm_write_options_new(NULL), PSM_NULL_ARGUMENT);
    CHECK_STATUS(psm_write_options_set_vtu_quality(NULL, 1), PSM_NULL_ARGUMENT);

    psm_write_options_free(write_options);
    psm_write_options_free(NULL);
    psm_mesh_free(mesh);
    psm_options_free(options);
    psm_geometry_free(geometry);
    remove_all(dir);
    if (failures != 0) {
        fprintf(stderr, "write: %d checks failed\n", failures);
        return 1;
    }
    printf("write: all checks passed\n");
    return 0;
}
