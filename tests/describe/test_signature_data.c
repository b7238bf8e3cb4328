/*
 * test_signature_data.c - on benchmark meshes (PSB 5 and 233 from ../shared/data's
 * psb-full.tar.xz): one added zero-area face ("3 0 0 1") leaves the signature of the repaired
 * mesh (mesh/repair.c) exactly as it is without the face, so retrieval cannot move. Skipped
 * (exit 77) when the archive is absent.
 */
#include "check.h"
#include "tseg_describe.h"
#include "tseg_mesh.h"
#include "tseg_source.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static tseg_status signature_of(const tseg_mesh *mesh, double *sig)
{
    tseg_topology topo;
    tseg_error err;
    tseg_describe_context *ctx = NULL;
    memset(&topo, 0, sizeof topo);
    memset(&err, 0, sizeof err);
    tseg_status st = tseg_topology_build(mesh, &topo, &err);
    if (st == TSEG_OK) st = tseg_describe_context_create(mesh, &topo, NULL, NULL, &ctx, &err);
    if (st == TSEG_OK) st = tseg_describe_signature(ctx, sig);
    if (st != TSEG_OK) fprintf(stderr, "describe: %s\n", err.msg);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    return st;
}

/* The loaded mesh with "0 0 1" appended (and an unused vertex), as a file would give it. */
static void with_zero_area_face(const tseg_mesh *mesh, tseg_mesh *out)
{
    memset(out, 0, sizeof *out);
    out->n_vertices = mesh->n_vertices + 1;
    out->n_faces = mesh->n_faces + 1;
    out->vertices = tseg_malloc_array((size_t)out->n_vertices * 3, sizeof(double));
    out->faces = tseg_malloc_array((size_t)out->n_faces * 3, sizeof(int32_t));
    memcpy(out->vertices, mesh->vertices, (size_t)mesh->n_vertices * 3 * sizeof(double));
    memcpy(out->vertices + 3 * (size_t)mesh->n_vertices, mesh->vertices, 3 * sizeof(double));
    memcpy(out->faces, mesh->faces, (size_t)mesh->n_faces * 3 * sizeof(int32_t));
    int32_t *f = out->faces + 3 * (size_t)mesh->n_faces;
    f[0] = 0, f[1] = 0, f[2] = 1;
}

static double distance(const double *a, const double *b)
{
    double d = 0;
    for (int i = 0; i < TSEG_SIGNATURE_DIMS; i++)
        d += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(d);
}

static void check_model(const char *name, const unsigned char *data, size_t size)
{
    tseg_mesh loaded = {0}, clean = {0}, extra = {0}, repaired = {0};
    tseg_error err;
    CHECK_EQ(tseg_mesh_load_memory(name, data, size, NULL, &loaded, &err), TSEG_OK);
    CHECK_EQ(tseg_mesh_repair(&loaded, name, NULL, &clean, &err), TSEG_OK);
    with_zero_area_face(&loaded, &extra);
    CHECK_EQ(tseg_mesh_repair(&extra, name, NULL, &repaired, &err), TSEG_OK);
    CHECK_EQ(repaired.n_faces, clean.n_faces);
    CHECK_EQ(tseg_mesh_input_faces(&repaired), loaded.n_faces + 1);
    double a[TSEG_SIGNATURE_DIMS], b[TSEG_SIGNATURE_DIMS], raw[TSEG_SIGNATURE_DIMS];
    CHECK_EQ(signature_of(&clean, a), TSEG_OK);
    CHECK_EQ(signature_of(&repaired, b), TSEG_OK);
    CHECK(distance(a, b) == 0.0);
    /* Without the repair the face moves the signature (what the repair is for). */
    if (signature_of(&extra, raw) == TSEG_OK)
        fprintf(stderr, "%s: signature distance with the face kept %.4f, repaired %.4f\n", name,
                distance(a, raw), distance(a, b));
    tseg_mesh_free(&loaded);
    tseg_mesh_free(&clean);
    tseg_mesh_free(&extra);
    tseg_mesh_free(&repaired);
}

static void test_psb_models(void)
{
    const char *path = TSEG_DATA_DIR "/psb-full.tar.xz";
    tseg_source *src = NULL;
    tseg_error err;
    CHECK_EQ(tseg_source_open(path, NULL, &src, &err), TSEG_OK);
    const tseg_source_entry *e = NULL;
    int found = 0;
    while (src && tseg_source_next(src, &e, &err) == TSEG_OK && e) {
        size_t n = strlen(e->name);
        int is5 = n >= 10 && !strcmp(e->name + n - 10, "/off/5.off");
        int is233 = n >= 12 && !strcmp(e->name + n - 12, "/off/233.off");
        if (!is5 && !is233) continue;
        unsigned char *data = NULL;
        size_t size = 0;
        CHECK_EQ(tseg_source_read(src, &data, &size, &err), TSEG_OK);
        check_model(e->name, data, size);
        tseg_free(data);
        if (++found == 2) break;
    }
    CHECK_EQ(found, 2);
    tseg_source_close(src);
}

int main(void)
{
    struct stat sb;
    if (stat(TSEG_DATA_DIR "/psb-full.tar.xz", &sb) != 0)
        SKIP("psb-full.tar.xz not found in " TSEG_DATA_DIR);
    RUN(test_psb_models);
    return check_report();
}
