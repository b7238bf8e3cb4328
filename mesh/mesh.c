/*
 * mesh.c - the tseg_mesh value: loading dispatch, copy, free, validation and hashing.
 *
 * Loading reads the whole file into memory and parses the buffer, so that a file and the same
 * bytes taken from an archive entry give bit-identical meshes. OFF (the benchmark's format)
 * has its own strict reader (off.c); OBJ, PLY and STL go through the OpenMesh bridge
 * (openmesh_bridge.cpp) and then through the same checks as OFF (tseg_mesh_int_check_arrays).
 *
 * Invariant kept by every loader: triangles are stored in file order, one tseg face per file
 * triangle; a polygon becomes consecutive triangles and the mesh's origin maps them back.
 */
#include "mesh_int.h"
#include "openmesh_bridge_int.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>

void tseg_mesh_load_params_init(tseg_mesh_load_params *params)
{
    params->format = TSEG_MESH_FORMAT_AUTO;
    params->triangulate = 1;     /* polygons become triangles; the origin maps them back */
    params->keep_degenerate = 1; /* zero-area faces stay in place (documented repair) */
    params->reporter = NULL;
    params->max_faces = TSEG_MESH_MAX_FACES;
}

tseg_status tseg_mesh_int_check_face_limit(const char *name, long long n_faces,
                                           const tseg_mesh_load_params *params, tseg_error *err)
{
    if (params->max_faces <= 0 || n_faces <= params->max_faces) return TSEG_OK;
    return tseg_error_set(err, TSEG_FORMAT,
                          "%s: %lld faces, more than the limit of %ld faces (raise it with "
                          "--max-faces, or tseg_mesh_load_params.max_faces)",
                          name, n_faces, (long)params->max_faces);
}

/* ---------------------------------------------------------------- format detection */

static int ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    if (n < k) return 0;
    for (size_t i = 0; i < k; i++)
        if (tolower((unsigned char)s[n - k + i]) != tolower((unsigned char)suffix[i])) return 0;
    return 1;
}

static tseg_mesh_format format_from_name(const char *name)
{
    if (!name) return TSEG_MESH_FORMAT_AUTO;
    if (ends_with_ci(name, ".off")) return TSEG_MESH_FORMAT_OFF;
    if (ends_with_ci(name, ".obj")) return TSEG_MESH_FORMAT_OBJ;
    if (ends_with_ci(name, ".ply")) return TSEG_MESH_FORMAT_PLY;
    if (ends_with_ci(name, ".stl")) return TSEG_MESH_FORMAT_STL;
    return TSEG_MESH_FORMAT_AUTO;
}

static int starts_with(const char *data, size_t size, const char *prefix)
{
    size_t k = strlen(prefix);
    return size >= k && memcmp(data, prefix, k) == 0;
}

/* Sniff the content when the name has no known extension. */
static tseg_mesh_format format_from_content(const char *data, size_t size)
{
    size_t i = 0;
    if (starts_with(data, size, "\xEF\xBB\xBF")) i = 3; /* UTF-8 byte order mark */
    while (i < size && isspace((unsigned char)data[i]))
        i++;
    const char *p = data + i;
    size_t n = size - i;
    if (starts_with(p, n, "OFF")) return TSEG_MESH_FORMAT_OFF;
    if (starts_with(p, n, "ply")) return TSEG_MESH_FORMAT_PLY;
    /* Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. */
    if (size >= 84) {
        const unsigned char *u = (const unsigned char *)data;
        uint32_t count =
            (uint32_t)u[80] | (uint32_t)u[81] << 8 | (uint32_t)u[82] << 16 | (uint32_t)u[83] << 24;
        if ((uint64_t)size == 84 + 50 * (uint64_t)count) return TSEG_MESH_FORMAT_STL;
    }
    if (starts_with(p, n, "solid")) return TSEG_MESH_FORMAT_STL;
    /* OBJ: any line starting with "v " or "f ". */
    for (size_t k = 0; k + 1 < size; k++) {
        if ((k == 0 || data[k - 1] == '\n') && (data[k] == 'v' || data[k] == 'f') &&
            (data[k + 1] == ' ' || data[k + 1] == '\t'))
            return TSEG_MESH_FORMAT_OBJ;
    }
    return TSEG_MESH_FORMAT_AUTO;
}

/* ---------------------------------------------------------------- loading */

tseg_status tseg_mesh_load_memory(const char *name, const void *data, size_t size,
                                  const tseg_mesh_load_params *params, tseg_mesh *out_mesh,
                                  tseg_error *err)
{
    tseg_mesh_load_params defaults;
    if (!name) name = "<memory>";
    if (!out_mesh) return tseg_error_set(err, TSEG_INVAL, "%s: no output mesh", name);
    memset(out_mesh, 0, sizeof *out_mesh);
    if (!params) {
        tseg_mesh_load_params_init(&defaults);
        params = &defaults;
    }
    if (!data && size > 0) return tseg_error_set(err, TSEG_INVAL, "%s: NULL buffer", name);
    if (size == 0) return tseg_error_set(err, TSEG_FORMAT, "%s: empty file (0 bytes)", name);

    tseg_mesh_format format = params->format;
    if (format == TSEG_MESH_FORMAT_AUTO) format = format_from_name(name);
    if (format == TSEG_MESH_FORMAT_AUTO) format = format_from_content(data, size);

    /* Refuse an oversized mesh from its header or a count before any reader allocates. */
    tseg_status rc = tseg_mesh_int_check_declared_faces(name, data, size, size, 0, format,
                                                        params, err);
    if (rc != TSEG_OK) return rc;
    switch (format) {
    case TSEG_MESH_FORMAT_OFF:
        rc = tseg_mesh_int_read_off(name, data, size, params, out_mesh, err);
        break;
    case TSEG_MESH_FORMAT_OBJ:
    case TSEG_MESH_FORMAT_PLY:
    case TSEG_MESH_FORMAT_STL:
        rc = tseg_mesh_int_bridge_read(name, data, size, format, params, out_mesh, err);
        if (rc == TSEG_OK) rc = tseg_mesh_int_check_arrays(name, out_mesh, params, err);
        break;
    case TSEG_MESH_FORMAT_AUTO: break;
    }
    if (format != TSEG_MESH_FORMAT_AUTO) {
        /* After any reader, so triangulated polygons count too (OFF also checks its header). */
        if (rc == TSEG_OK)
            rc = tseg_mesh_int_check_face_limit(name, out_mesh->n_faces, params, err);
        if (rc != TSEG_OK) tseg_mesh_free(out_mesh);
        return rc;
    }
    return tseg_error_set(err, TSEG_FORMAT,
                          "%s: unknown mesh format (expected .off, .obj, .ply or .stl content)",
                          name);
}

/* The face limit from the file's first block (header counts, binary STL's count against the
   file's size), before the rest is read. */
static tseg_status check_first_block(const char *path, const char *buf, size_t size, FILE *fp,
                                     const tseg_mesh_load_params *params, tseg_error *err)
{
    tseg_mesh_load_params defaults;
    if (!params) {
        tseg_mesh_load_params_init(&defaults);
        params = &defaults;
    }
    struct stat st;
    if (fstat(fileno(fp), &st) != 0 || !S_ISREG(st.st_mode) || (size_t)st.st_size <= size)
        return TSEG_OK; /* a pipe, or the whole file: tseg_mesh_load_memory checks it */
    tseg_mesh_format format = params->format;
    if (format == TSEG_MESH_FORMAT_AUTO) format = format_from_name(path);
    if (format == TSEG_MESH_FORMAT_AUTO) format = format_from_content(buf, size);
    tseg_status rc = tseg_mesh_int_check_declared_faces(path, buf, size, (size_t)st.st_size, 1,
                                                        format, params, err);
    if (rc != TSEG_OK || params->max_faces <= 0 ||
        (format != TSEG_MESH_FORMAT_OBJ && format != TSEG_MESH_FORMAT_STL))
        return rc;
    /* OBJ and ASCII STL: their statements counted over a read-only mapping of the file */
    void *map = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_PRIVATE, fileno(fp), 0);
    if (map == MAP_FAILED) return TSEG_OK; /* counted after reading, then */
    rc = tseg_mesh_int_check_declared_faces(path, map, (size_t)st.st_size, (size_t)st.st_size, 0,
                                            format, params, err);
    munmap(map, (size_t)st.st_size);
    return rc;
}

tseg_status tseg_mesh_load_file(const char *path, const tseg_mesh_load_params *params,
                                tseg_mesh *out_mesh, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    char *buf = NULL;
    size_t size = 0, cap = 0;
    FILE *fp = NULL;

    if (!path || !out_mesh) return tseg_error_set(err, TSEG_INVAL, "load: NULL path or mesh");
    memset(out_mesh, 0, sizeof *out_mesh);
    fp = fopen(path, "rb");
    if (!fp) {
        int e = errno;
        return tseg_error_set(err, e == ENOENT ? TSEG_NOTFOUND : TSEG_IO, "%s: cannot open: %s",
                              path, strerror(e));
    }
    /* Read in growing chunks: works for pipes and files whose size changes under us. */
    for (;;) {
        if (size == cap) {
            size_t new_cap = cap ? cap * 2 : (size_t)1 << 16;
            char *grown = tseg_realloc_array(buf, new_cap, 1);
            if (!grown) {
                rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory reading the file", path);
                goto done;
            }
            buf = grown;
            cap = new_cap;
        }
        size_t got = fread(buf + size, 1, cap - size, fp);
        size += got;
        if (size == got && got > 0) {
            rc = check_first_block(path, buf, size, fp, params, err);
            if (rc != TSEG_OK) goto done;
        }
        if (got == 0) {
            if (ferror(fp)) {
                rc = tseg_error_set(err, TSEG_IO, "%s: read error: %s", path, strerror(errno));
                goto done;
            }
            break;
        }
    }
    rc = tseg_mesh_load_memory(path, buf, size, params, out_mesh, err);
done:
    if (fp) fclose(fp);
    tseg_free(buf);
    return rc;
}

/* ---------------------------------------------------------------- checks shared by loaders */

static int face_is_degenerate(const int32_t *t)
{
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

tseg_status tseg_mesh_int_check_arrays(const char *name, const tseg_mesh *mesh,
                                       const tseg_mesh_load_params *params, tseg_error *err)
{
    if (mesh->n_vertices <= 0 || mesh->n_faces <= 0)
        return tseg_error_set(err, TSEG_FORMAT, "%s: empty mesh (%d vertices, %d faces)", name,
                              (int)mesh->n_vertices, (int)mesh->n_faces);
    for (int32_t v = 0; v < mesh->n_vertices; v++) {
        const double *p = mesh->vertices + 3 * (size_t)v;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
            return tseg_error_set(err, TSEG_FORMAT,
                                  "%s: vertex %d has a non-finite coordinate (%g %g %g)", name,
                                  (int)v, p[0], p[1], p[2]);
    }
    int32_t n_degenerate = 0, first_degenerate = -1;
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        const int32_t *t = mesh->faces + 3 * (size_t)f;
        for (int k = 0; k < 3; k++)
            if (t[k] < 0 || t[k] >= mesh->n_vertices)
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: face %d: vertex index %d out of range (%d vertices)",
                                      name, (int)f, (int)t[k], (int)mesh->n_vertices);
        if (face_is_degenerate(t)) {
            if (!params->keep_degenerate)
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: face %d is degenerate (vertex indices %d %d %d)", name,
                                      (int)f, (int)t[0], (int)t[1], (int)t[2]);
            if (n_degenerate++ == 0) first_degenerate = f;
        }
    }
    if (n_degenerate > 0)
        tseg_report_log(params->reporter, TSEG_LOG_WARN,
                        "%s: kept %d degenerate face(s) with a repeated vertex index in place "
                        "(zero area); the first is face %d",
                        name, (int)n_degenerate, (int)first_degenerate);
    return TSEG_OK;
}

/* ---------------------------------------------------------------- value operations */

tseg_status tseg_mesh_copy(const tseg_mesh *src, tseg_mesh *out_mesh)
{
    tseg_mesh m = {0};
    if (!src || !out_mesh) return TSEG_INVAL;
    m.n_vertices = src->n_vertices;
    m.n_faces = src->n_faces;
    m.vertices = tseg_malloc_array((size_t)(src->n_vertices > 0 ? src->n_vertices : 0) * 3,
                                   sizeof *m.vertices);
    m.faces = tseg_malloc_array((size_t)(src->n_faces > 0 ? src->n_faces : 0) * 3, sizeof *m.faces);
    if (!m.vertices || !m.faces) {
        tseg_mesh_free(&m);
        memset(out_mesh, 0, sizeof *out_mesh);
        return TSEG_NOMEM;
    }
    if (src->n_vertices > 0)
        memcpy(m.vertices, src->vertices, (size_t)src->n_vertices * 3 * sizeof *m.vertices);
    if (src->n_faces > 0) memcpy(m.faces, src->faces, (size_t)src->n_faces * 3 * sizeof *m.faces);
    int nomem = 0;
    m.origin = tseg_mesh_int_origin_copy(src->origin, src->n_faces, &nomem);
    if (nomem) {
        tseg_mesh_free(&m);
        memset(out_mesh, 0, sizeof *out_mesh);
        return TSEG_NOMEM;
    }
    *out_mesh = m;
    return TSEG_OK;
}

void tseg_mesh_free(tseg_mesh *mesh)
{
    if (!mesh) return;
    tseg_free(mesh->vertices);
    tseg_free(mesh->faces);
    tseg_mesh_int_origin_free(mesh->origin);
    memset(mesh, 0, sizeof *mesh);
}

tseg_status tseg_mesh_validate(const tseg_mesh *mesh, const char *name, tseg_error *err)
{
    if (!name) name = "mesh";
    if (!mesh) return tseg_error_set(err, TSEG_INVAL, "%s: NULL mesh", name);
    if (mesh->n_vertices <= 0 || mesh->n_faces <= 0)
        return tseg_error_set(err, TSEG_FORMAT, "%s: empty mesh (%d vertices, %d faces)", name,
                              (int)mesh->n_vertices, (int)mesh->n_faces);
    if (mesh->n_faces > INT32_MAX / 3 || mesh->n_vertices > INT32_MAX / 3)
        return tseg_error_set(err, TSEG_FORMAT, "%s: too many elements", name);
    if (!mesh->vertices || !mesh->faces)
        return tseg_error_set(err, TSEG_INVAL, "%s: NULL vertex or face array", name);
    tseg_mesh_load_params keep;
    tseg_mesh_load_params_init(&keep);
    keep.keep_degenerate = 1;
    return tseg_mesh_int_check_arrays(name, mesh, &keep, err);
}

uint64_t tseg_mesh_hash(const tseg_mesh *mesh)
{
    uint64_t h = TSEG_HASH_INIT;
    if (!mesh) return h;
    int32_t counts[2] = {mesh->n_vertices, mesh->n_faces};
    h = tseg_hash_bytes(h, counts, sizeof counts);
    /* Hash values, not raw bytes, where the representation is not unique (-0.0 == 0.0). */
    for (size_t i = 0;
         mesh->vertices && i < (size_t)(mesh->n_vertices > 0 ? mesh->n_vertices : 0) * 3; i++) {
        double x = mesh->vertices[i];
        if (x == 0.0) x = 0.0;
        h = tseg_hash_bytes(h, &x, sizeof x);
    }
    if (mesh->faces && mesh->n_faces > 0)
        h = tseg_hash_bytes(h, mesh->faces, (size_t)mesh->n_faces * 3 * sizeof *mesh->faces);
    return h;
}
