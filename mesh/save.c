/*
 * save.c - writers: OFF (exact face order, round-trip precision) and ASCII PLY with one colour
 * per face, for looking at segmentations in a viewer.
 *
 * Coordinates are written with %.17g, so loading a saved OFF gives back the same doubles.
 * Output is produced in the "C" locale on this thread whatever the process locale.
 */
#include "tseg_mesh.h"

#include <errno.h>
#include <locale.h>
#include <stdio.h>
#include <string.h>

static tseg_status check_mesh(const tseg_mesh *mesh, const char *path, tseg_error *err)
{
    if (!mesh || !path) return tseg_error_set(err, TSEG_INVAL, "save: NULL mesh or path");
    return tseg_mesh_validate(mesh, path, err);
}

static tseg_status finish(FILE *fp, const char *path, int write_failed, tseg_error *err)
{
    int close_failed = fclose(fp) != 0;
    if (write_failed || close_failed)
        return tseg_error_set(err, TSEG_IO, "%s: write failed: %s", path, strerror(errno));
    return TSEG_OK;
}

/* Switch this thread to the C locale for printf; returns the locale to free (or 0). */
static locale_t enter_c_locale(locale_t *old)
{
    locale_t c_locale = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    *old = c_locale ? uselocale(c_locale) : (locale_t)0;
    return c_locale;
}

static void leave_c_locale(locale_t c_locale, locale_t old)
{
    if (!c_locale) return;
    uselocale(old);
    freelocale(c_locale);
}

tseg_status tseg_mesh_save_off(const tseg_mesh *mesh, const char *path, tseg_error *err)
{
    tseg_status rc = check_mesh(mesh, path, err);
    if (rc != TSEG_OK) return rc;
    FILE *fp = fopen(path, "wb");
    if (!fp) return tseg_error_set(err, TSEG_IO, "%s: cannot create: %s", path, strerror(errno));
    locale_t old;
    locale_t c_locale = enter_c_locale(&old);
    int bad = fprintf(fp, "OFF\n%d %d 0\n", (int)mesh->n_vertices, (int)mesh->n_faces) < 0;
    for (int32_t v = 0; v < mesh->n_vertices && !bad; v++) {
        const double *p = mesh->vertices + 3 * (size_t)v;
        bad = fprintf(fp, "%.17g %.17g %.17g\n", p[0], p[1], p[2]) < 0;
    }
    for (int32_t f = 0; f < mesh->n_faces && !bad; f++) {
        const int32_t *t = mesh->faces + 3 * (size_t)f;
        bad = fprintf(fp, "3 %d %d %d\n", (int)t[0], (int)t[1], (int)t[2]) < 0;
    }
    leave_c_locale(c_locale, old);
    return finish(fp, path, bad, err);
}

tseg_status tseg_mesh_save_ply_colored(const tseg_mesh *mesh, const uint8_t *face_rgb,
                                       const char *path, tseg_error *err)
{
    tseg_status rc = check_mesh(mesh, path, err);
    if (rc != TSEG_OK) return rc;
    if (!face_rgb) return tseg_error_set(err, TSEG_INVAL, "%s: NULL face colours", path);
    /* With an origin, the input as read: its vertices and polygons. */
    const tseg_mesh_origin *o = mesh->origin;
    int32_t n_vertices = o ? o->n_vertices : mesh->n_vertices;
    int32_t n_faces = o ? o->n_faces : mesh->n_faces;
    const double *vertices = o ? o->vertices : mesh->vertices;
    FILE *fp = fopen(path, "wb");
    if (!fp) return tseg_error_set(err, TSEG_IO, "%s: cannot create: %s", path, strerror(errno));
    locale_t old;
    locale_t c_locale = enter_c_locale(&old);
    int bad = fprintf(fp,
                      "ply\nformat ascii 1.0\ncomment written by transeg\n"
                      "element vertex %d\nproperty double x\nproperty double y\n"
                      "property double z\nelement face %d\n"
                      "property list uchar int vertex_indices\nproperty uchar red\n"
                      "property uchar green\nproperty uchar blue\nend_header\n",
                      (int)n_vertices, (int)n_faces) < 0;
    for (int32_t v = 0; v < n_vertices && !bad; v++) {
        const double *p = vertices + 3 * (size_t)v;
        bad = fprintf(fp, "%.17g %.17g %.17g\n", p[0], p[1], p[2]) < 0;
    }
    for (int32_t f = 0; f < n_faces && !bad; f++) {
        const int32_t *t = o ? o->corners + o->face_start[f] : mesh->faces + 3 * (size_t)f;
        int32_t k = o ? o->face_start[f + 1] - o->face_start[f] : 3;
        if (k > 255) k = 255; /* the list count is a uchar */
        const uint8_t *c = face_rgb + 3 * (size_t)f;
        bad = fprintf(fp, "%d", (int)k) < 0;
        for (int32_t i = 0; i < k && !bad; i++) bad = fprintf(fp, " %d", (int)t[i]) < 0;
        if (!bad)
            bad = fprintf(fp, " %u %u %u\n", (unsigned)c[0], (unsigned)c[1], (unsigned)c[2]) < 0;
    }
    leave_c_locale(c_locale, old);
    return finish(fp, path, bad, err);
}
