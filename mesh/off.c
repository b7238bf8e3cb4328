/*
 * off.c - the strict OFF reader: the benchmark's format, with line-numbered errors.
 *
 * Accepted grammar (Princeton Shape Benchmark / geomview OFF, ASCII, triangles):
 *
 *     OFF                          (optionally followed on the same line by the 3 counts)
 *     n_vertices n_faces n_edges   (n_edges is read and ignored)
 *     x y z                        (n_vertices lines, exactly 3 finite numbers)
 *     k i_1 .. i_k                 (n_faces lines, k >= 3, 0-based indices, nothing after)
 *
 * '#' starts a comment up to the end of the line; blank lines are skipped anywhere; CRLF and
 * a UTF-8 byte-order mark are accepted. Everything else is an error naming the file and the
 * line: truncation, content after the last face, non-finite or malformed numbers,
 * out-of-range indices, polygons (unless params->triangulate), degenerate faces (unless
 * params->keep_degenerate), binary bytes, variants such as COFF/NOFF/"OFF BINARY".
 *
 * Numbers are parsed in the "C" locale whatever the process locale (uselocale is per
 * thread, so this stays reentrant).
 *
 * References: geomview OFF file format specification (http://www.geomview.org/docs/html/OFF.html);
 * the benchmark's data layout (../shared/data/README.md).
 */
#include "mesh_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef tseg_mesh_int_token token;

/*
 * Advance to the next line that has content (after comment stripping and trimming). On
 * success *ls and *le delimit the content and returns 1; returns 0 at end of buffer, -1 on a
 * bad byte (error already set).
 */
static int next_line(tseg_mesh_int_text *r, const char **ls, const char **le)
{
    const char *s, *e;
    int got;
    while ((got = tseg_mesh_int_text_raw_line(r, &s, &e)) > 0) {
        const char *hash = memchr(s, '#', (size_t)(e - s));
        if (hash) e = hash;
        while (s < e && tseg_mesh_int_is_blank(*s))
            s++;
        while (e > s && tseg_mesh_int_is_blank(e[-1]))
            e--;
        if (s < e) {
            *ls = s;
            *le = e;
            return 1;
        }
    }
    return got;
}

/* Split [s,e) into at most max tokens; returns the count, or max+1 when there are more. */
static int split(const char *s, const char *e, token *toks, int max)
{
    int n = 0;
    token t;
    while (tseg_mesh_int_next_token(&s, e, &t)) {
        if (n == max) return max + 1;
        toks[n++] = t;
    }
    return n;
}

/* Non-negative decimal integer (optional '+'); 0 on success, -1 malformed, -2 too large. */
static int parse_count(const token *t, long long limit, long long *out)
{
    if (t->n > 0 && t->s[0] == '-') return -1;
    return tseg_mesh_int_token_int(t, limit, out);
}

static tseg_status grow_faces(int32_t **faces, size_t *cap, size_t need)
{
    if (need <= *cap) return TSEG_OK;
    size_t new_cap = *cap * 2 > need ? *cap * 2 : need;
    int32_t *grown = tseg_realloc_array(*faces, new_cap, sizeof **faces);
    if (!grown) return TSEG_NOMEM;
    *faces = grown;
    *cap = new_cap;
    return TSEG_OK;
}

/* Largest vertex or face count accepted (3 indices per face must fit an int32_t). */
#define OFF_COUNT_LIMIT ((long long)(INT32_MAX / 3))

/* The "OFF" keyword and the counts line (or "OFF nv nf ne" on one line). */
static tseg_status read_header(tseg_mesh_int_text *r, long long *out_n_vertices,
                               long long *out_n_faces)
{
    const char *ls, *le;
    token toks[8];
    char shown[64];
    long long n_vertices = 0, n_faces_file = 0, n_edges = 0;
    const long long limit = OFF_COUNT_LIMIT;
    int got = next_line(r, &ls, &le);
    if (got < 0) return TSEG_FORMAT;
    if (got == 0)
        return tseg_error_set(r->err, TSEG_FORMAT, "%s: no content (empty OFF file)", r->name);
    int n = split(ls, le, toks, 5);
    if (toks[0].n != 3 || memcmp(toks[0].s, "OFF", 3) != 0) {
        tseg_mesh_int_token_show(&toks[0], shown, sizeof shown);
        if (toks[0].n >= 3 && memcmp(toks[0].s + toks[0].n - 3, "OFF", 3) == 0)
            return tseg_mesh_int_text_fail(
                r, "unsupported OFF variant '%s' (only plain 'OFF' is read)", shown);
        return tseg_mesh_int_text_fail(r, "expected the keyword 'OFF', found '%s'", shown);
    }
    if (n == 1) {
        got = next_line(r, &ls, &le);
        if (got < 0) return TSEG_FORMAT;
        if (got == 0)
            return tseg_mesh_int_text_fail(r, "truncated file: the counts line is missing");
        n = split(ls, le, toks, 3);
    } else {
        /* "OFF nv nf ne" on one line, or "OFF BINARY". */
        n = n - 1;
        memmove(toks, toks + 1, sizeof toks[0] * 4);
        if (n >= 1 && !(toks[0].s[0] >= '0' && toks[0].s[0] <= '9') && toks[0].s[0] != '+') {
            tseg_mesh_int_token_show(&toks[0], shown, sizeof shown);
            return tseg_mesh_int_text_fail(
                r, "unsupported OFF variant 'OFF %s' (only ASCII OFF is read)", shown);
        }
    }
    if (n != 3)
        return tseg_mesh_int_text_fail(
            r, "expected 3 counts 'n_vertices n_faces n_edges', found %s%d token(s)",
            n > 3 ? "more than " : "", n > 3 ? 3 : n);
    int e0 = parse_count(&toks[0], limit, &n_vertices);
    int e1 = parse_count(&toks[1], limit, &n_faces_file);
    int e2 = parse_count(&toks[2], INT64_MAX / 10, &n_edges);
    if (e0 || e1 || e2) {
        const token *bad = e0 ? &toks[0] : e1 ? &toks[1] : &toks[2];
        int code = e0 ? e0 : e1 ? e1 : e2;
        tseg_mesh_int_token_show(bad, shown, sizeof shown);
        if (code == -2)
            return tseg_mesh_int_text_fail(r, "count '%s' is too large (limit %lld)", shown, limit);
        return tseg_mesh_int_text_fail(r, "count '%s' is not a non-negative integer", shown);
    }
    (void)n_edges;
    if (n_vertices == 0 || n_faces_file == 0)
        return tseg_mesh_int_text_fail(
            r, "empty mesh: the header declares %lld vertices and %lld faces", n_vertices,
            n_faces_file);
    /* Each vertex line needs >= 6 bytes ("0 0 0\n"), each face line >= 8 ("3 0 1 2\n"):
       reject absurd counts before allocating for them. */
    unsigned long long need =
        (unsigned long long)n_vertices * 6 + (unsigned long long)n_faces_file * 8;
    unsigned long long left = (unsigned long long)(r->end - r->p) + 2;
    if (need > left)
        return tseg_mesh_int_text_fail(r,
                                       "truncated file: the header declares %lld vertices and "
                                       "%lld faces, more than the remaining %llu bytes can hold",
                                       n_vertices, n_faces_file, left - 2);
    *out_n_vertices = n_vertices;
    *out_n_faces = n_faces_file;
    return TSEG_OK;
}

/* n_vertices lines of exactly 3 finite coordinates into verts [n_vertices*3]. */
static tseg_status read_vertices(tseg_mesh_int_text *r, long long n_vertices, double *verts)
{
    const char *ls, *le;
    token toks[4];
    char shown[64];
    for (long long v = 0; v < n_vertices; v++) {
        int got = next_line(r, &ls, &le);
        if (got < 0) return TSEG_FORMAT;
        if (got == 0)
            return tseg_mesh_int_text_fail(r, "truncated file: expected %lld vertices, found %lld",
                                           n_vertices, v);
        int n = split(ls, le, toks, 3);
        if (n != 3)
            return tseg_mesh_int_text_fail(
                r, "vertex %lld: expected 3 coordinates, found %s%d token(s)", v,
                n > 3 ? "more than " : "", n > 3 ? 3 : n);
        for (int k = 0; k < 3; k++) {
            int e = tseg_mesh_int_token_real(&toks[k], &verts[3 * v + k]);
            if (e) {
                tseg_mesh_int_token_show(&toks[k], shown, sizeof shown);
                return tseg_mesh_int_text_fail(r, "vertex %lld: %s coordinate '%s'", v,
                                               e == -2 ? "non-finite" : "malformed", shown);
            }
        }
    }
    return TSEG_OK;
}

/* The growing triangle list and what the face lines repaired. */
typedef struct face_list {
    int32_t *faces; /* [cap] */
    size_t cap, len;
    int32_t n_degenerate, n_split;
    long first_degenerate_line;
} face_list;

/*
 * One face line "k i_1 .. i_k" (face f of the file, the current line of r): fan-triangulated
 * into out (first, prev, i) triangles; degenerate triangles are kept or refused per params.
 */
static tseg_status read_face(tseg_mesh_int_text *r, const char *ls, const char *le, long long f,
                             long long n_vertices, const tseg_mesh_load_params *params,
                             face_list *out)
{
    char shown[64];
    const long long limit = OFF_COUNT_LIMIT;
    const char *cur = ls;
    token t;
    long long corners = 0;
    tseg_mesh_int_next_token(&cur, le, &t);
    int e = parse_count(&t, limit, &corners);
    if (e) {
        tseg_mesh_int_token_show(&t, shown, sizeof shown);
        return tseg_mesh_int_text_fail(r, "face %lld: malformed corner count '%s'", f, shown);
    }
    if (corners < 3)
        return tseg_mesh_int_text_fail(r, "face %lld has %lld corner(s); a face needs at least 3",
                                       f, corners);
    if (corners > 3 && !params->triangulate)
        return tseg_mesh_int_text_fail(r,
                                       "face %lld is a polygon with %lld corners (only "
                                       "triangles are read unless triangulation is enabled)",
                                       f, corners);
    int32_t first = 0, prev = 0;
    for (long long k = 0; k < corners; k++) {
        long long idx = 0;
        if (!tseg_mesh_int_next_token(&cur, le, &t))
            return tseg_mesh_int_text_fail(r, "face %lld: expected %lld vertex indices, found %lld",
                                           f, corners, k);
        e = parse_count(&t, limit, &idx);
        if (e == -1 && t.n > 0 && t.s[0] == '-') e = -3;
        if (e || idx >= n_vertices) {
            tseg_mesh_int_token_show(&t, shown, sizeof shown);
            if (e == -1)
                return tseg_mesh_int_text_fail(r, "face %lld: malformed vertex index '%s'", f,
                                               shown);
            return tseg_mesh_int_text_fail(r,
                                           "face %lld: vertex index %s out of range (the file "
                                           "has %lld vertices, indices are 0-based)",
                                           f, shown, n_vertices);
        }
        int32_t vi = (int32_t)idx;
        if (k == 0) first = vi;
        if (k >= 2) {
            if (grow_faces(&out->faces, &out->cap, out->len + 3) != TSEG_OK)
                return tseg_error_set(r->err, TSEG_NOMEM, "%s: out of memory", r->name);
            int32_t *tri = out->faces + out->len;
            tri[0] = first;
            tri[1] = prev;
            tri[2] = vi;
            out->len += 3;
            if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
                if (!params->keep_degenerate)
                    return tseg_mesh_int_text_fail(
                        r, "face %lld is degenerate (repeated vertex index in %d %d %d)", f,
                        (int)tri[0], (int)tri[1], (int)tri[2]);
                if (out->n_degenerate++ == 0) out->first_degenerate_line = r->line;
            }
        }
        prev = vi;
    }
    if (tseg_mesh_int_next_token(&cur, le, &t)) {
        tseg_mesh_int_token_show(&t, shown, sizeof shown);
        return tseg_mesh_int_text_fail(r, "face %lld: unexpected token '%s' after %lld indices", f,
                                       shown, corners);
    }
    if (corners > 3) out->n_split++;
    return TSEG_OK;
}

/* The face lines, then nothing but blank lines and comments. */
static tseg_status read_faces(tseg_mesh_int_text *r, long long n_faces_file, long long n_vertices,
                              const tseg_mesh_load_params *params, face_list *out)
{
    const char *ls, *le;
    for (long long f = 0; f < n_faces_file; f++) {
        int got = next_line(r, &ls, &le);
        if (got < 0) return TSEG_FORMAT;
        if (got == 0)
            return tseg_mesh_int_text_fail(r, "truncated file: expected %lld faces, found %lld",
                                           n_faces_file, f);
        tseg_status rc = read_face(r, ls, le, f, n_vertices, params, out);
        if (rc != TSEG_OK) return rc;
    }
    int got = next_line(r, &ls, &le);
    if (got < 0) return TSEG_FORMAT;
    if (got > 0)
        return tseg_mesh_int_text_fail(r,
                                       "unexpected content after the last face (the header "
                                       "declares %lld vertices and %lld faces)",
                                       n_vertices, n_faces_file);
    if (out->len / 3 > (size_t)OFF_COUNT_LIMIT)
        return tseg_error_set(r->err, TSEG_FORMAT, "%s: too many faces after triangulation",
                              r->name);
    return TSEG_OK;
}

static tseg_status read_off(tseg_mesh_int_text *r, const tseg_mesh_load_params *params,
                            tseg_mesh *out_mesh)
{
    double *verts = NULL;
    face_list fl = {0};
    long long n_vertices = 0, n_faces_file = 0;

    if (r->end - r->p >= 3 && memcmp(r->p, "\xEF\xBB\xBF", 3) == 0) r->p += 3;
    tseg_status rc = read_header(r, &n_vertices, &n_faces_file);
    if (rc == TSEG_OK) rc = tseg_mesh_int_check_face_limit(r->name, n_faces_file, params, r->err);
    if (rc != TSEG_OK) return rc;

    verts = tseg_malloc_array((size_t)n_vertices * 3, sizeof *verts);
    fl.cap = (size_t)n_faces_file * 3;
    fl.faces = tseg_malloc_array(fl.cap, sizeof *fl.faces);
    if (!verts || !fl.faces) {
        rc = tseg_error_set(r->err, TSEG_NOMEM, "%s: out of memory for %lld vertices, %lld faces",
                            r->name, n_vertices, n_faces_file);
        goto done;
    }
    rc = read_vertices(r, n_vertices, verts);
    if (rc != TSEG_OK) goto done;
    rc = read_faces(r, n_faces_file, n_vertices, params, &fl);
    if (rc != TSEG_OK) goto done;

    if (fl.n_split > 0)
        tseg_report_log(params->reporter, TSEG_LOG_WARN,
                        "%s: fan-triangulated %d polygon(s): %lld file faces became %lld "
                        "triangles, so face indices no longer match the file",
                        r->name, (int)fl.n_split, n_faces_file, (long long)(fl.len / 3));
    if (fl.n_degenerate > 0)
        tseg_report_log(params->reporter, TSEG_LOG_WARN,
                        "%s: kept %d degenerate face(s) with a repeated vertex index in place "
                        "(zero area); the first is on line %ld",
                        r->name, (int)fl.n_degenerate, fl.first_degenerate_line);

    out_mesh->n_vertices = (int32_t)n_vertices;
    out_mesh->n_faces = (int32_t)(fl.len / 3);
    out_mesh->vertices = verts;
    out_mesh->faces = fl.faces;
    verts = NULL;
    fl.faces = NULL;
done:
    tseg_free(verts);
    tseg_free(fl.faces);
    return rc;
}

tseg_status tseg_mesh_int_read_off(const char *name, const char *data, size_t size,
                                   const tseg_mesh_load_params *params, tseg_mesh *out_mesh,
                                   tseg_error *err)
{
    tseg_mesh_int_text r = {name, data, data + size, 0, "not an ASCII OFF file?", err};
    memset(out_mesh, 0, sizeof *out_mesh);
    /* Parse numbers in the C locale on this thread only. */
    locale_t old;
    locale_t c_locale = tseg_mesh_int_c_locale_enter(&old);
    tseg_status rc = read_off(&r, params, out_mesh);
    tseg_mesh_int_c_locale_leave(c_locale, old);
    return rc;
}
