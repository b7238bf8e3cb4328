/*
 * off.c - the strict OFF reader: the benchmark's format, with line-numbered errors.
 *
 * Accepted grammar (Princeton Shape Benchmark / geomview OFF, ASCII, triangles):
 *
 *     [ST][C][N]OFF                (optionally followed on the same line by the 3 counts)
 *     n_vertices n_faces n_edges   (n_edges is read and ignored)
 *     x y z [nx ny nz] [r g b [a]] [s t]   (n_vertices lines; extras as the keyword says)
 *     k i_1 .. i_k [colour]        (n_faces lines, k >= 3, 0-based indices, then nothing or a
 *                                   colour: 1 colour-map index, or 3 or 4 numbers)
 *
 * '#' starts a comment up to the end of the line; blank lines are skipped anywhere; CRLF and
 * a UTF-8 byte-order mark are accepted. Everything else is an error naming the file and the
 * line: truncation, content after the last face, non-finite or malformed numbers,
 * out-of-range indices, polygons (only when params->triangulate is 0; else triangulated by
 * mesh/triangulate.c), degenerate faces (unless params->keep_degenerate), binary bytes,
 * variants 4OFF / nOFF / "OFF BINARY". Normals, colours and texture coordinates are read
 * (they must be numbers) and ignored.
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

/*
 * The keyword's prefix of per-vertex extras (geomview's [ST][C][N]OFF; 4 and n are not read):
 * the number of values a vertex line holds, *out_min .. *out_max (a colour is 3 or 4 values).
 * 0 for a known keyword, -1 otherwise.
 */
static int keyword_values(const token *k, int *out_min, int *out_max)
{
    const char *s = k->s;
    size_t n = k->n;
    if (n < 3 || memcmp(s + n - 3, "OFF", 3) != 0) return -1;
    n -= 3;
    int extra = 0, colour = 0;
    size_t i = 0;
    if (i + 2 <= n && memcmp(s + i, "ST", 2) == 0) extra += 2, i += 2;
    if (i < n && s[i] == 'C') colour = 1, i++;
    if (i < n && s[i] == 'N') extra += 3, i++;
    if (i != n) return -1;
    *out_min = 3 + extra + (colour ? 3 : 0);
    *out_max = 3 + extra + (colour ? 4 : 0);
    return 0;
}

/* The keyword ([ST][C][N]OFF) and the counts line (or "OFF nv nf ne" on one line). */
static tseg_status read_header(tseg_mesh_int_text *r, long long *out_n_vertices,
                               long long *out_n_faces, int *out_values)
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
    int min_values = 3, max_values = 3;
    if (keyword_values(&toks[0], &min_values, &max_values) != 0) {
        tseg_mesh_int_token_show(&toks[0], shown, sizeof shown);
        if (toks[0].n >= 3 && memcmp(toks[0].s + toks[0].n - 3, "OFF", 3) == 0)
            return tseg_mesh_int_text_fail(
                r, "unsupported OFF variant '%s' (OFF, COFF, NOFF, STOFF and their "
                   "combinations are read)", shown);
        return tseg_mesh_int_text_fail(r, "expected the keyword 'OFF', found '%s'", shown);
    }
    out_values[0] = min_values;
    out_values[1] = max_values;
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

/*
 * n_vertices lines of 3 finite coordinates into verts [n_vertices*3], each followed by what
 * the keyword declares (normals, a colour, texture coordinates: numbers, read and ignored);
 * values [2] is the range of numbers a line holds.
 */
static tseg_status read_vertices(tseg_mesh_int_text *r, long long n_vertices, const int *values,
                                 double *verts)
{
    const char *ls, *le;
    token toks[13];
    char shown[64];
    for (long long v = 0; v < n_vertices; v++) {
        int got = next_line(r, &ls, &le);
        if (got < 0) return TSEG_FORMAT;
        if (got == 0)
            return tseg_mesh_int_text_fail(r, "truncated file: expected %lld vertices, found %lld",
                                           n_vertices, v);
        int n = split(ls, le, toks, values[1]);
        if (n < values[0] || n > values[1]) {
            if (values[1] == 3)
                return tseg_mesh_int_text_fail(
                    r, "vertex %lld: expected 3 coordinates, found %s%d token(s)", v,
                    n > 3 ? "more than " : "", n > 3 ? 3 : n);
            return tseg_mesh_int_text_fail(r, "vertex %lld: expected %d to %d numbers, found %s%d",
                                           v, values[0], values[1],
                                           n > values[1] ? "more than " : "",
                                           n > values[1] ? values[1] : n);
        }
        for (int k = 3; k < n; k++)
            if (tseg_mesh_int_token_real(&toks[k], NULL) != 0) {
                tseg_mesh_int_token_show(&toks[k], shown, sizeof shown);
                return tseg_mesh_int_text_fail(r, "vertex %lld: malformed value '%s'", v, shown);
            }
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

static int compare_index(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

/* Does a face's index list [n] repeat an index? Pairwise for short lists, on a sorted copy for
   long polygons (so a face line of many corners stays O(n log n)); -1 without memory. */
static int has_repeat(const int32_t *idx, long long n)
{
    if (n <= 32) {
        for (long long k = 1; k < n; k++)
            for (long long j = 0; j < k; j++)
                if (idx[j] == idx[k]) return 1;
        return 0;
    }
    int32_t *sorted = tseg_malloc_array((size_t)n, sizeof *sorted);
    if (!sorted) return -1;
    memcpy(sorted, idx, (size_t)n * sizeof *sorted);
    qsort(sorted, (size_t)n, sizeof *sorted, compare_index);
    int repeated = 0;
    for (long long k = 1; k < n && !repeated; k++)
        repeated = sorted[k] == sorted[k - 1];
    tseg_free(sorted);
    return repeated;
}

/* The growing polygon list: face f's corners are corners[face_start[f] .. face_start[f+1]). */
typedef struct face_list {
    int32_t *corners; /* [cap] */
    size_t cap, len;
    int32_t *face_start; /* [n_faces_file+1] */
    int32_t n_degenerate;
    long first_degenerate_line;
} face_list;

/* Trailing numbers after a face's indices: none, a colour-map index, or r g b [a]. */
static int is_face_colour_count(int n)
{
    return n == 0 || n == 1 || n == 3 || n == 4;
}

/*
 * One face line "k i_1 .. i_k [colour]" (face f of the file, the current line of r) appended
 * to out; degenerate faces (a repeated index) are kept or refused per params.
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
    /* Each index takes a digit and a separator: a count the line cannot hold is refused
       before anything is allocated for it, with the count of what the line does hold. */
    if (corners > (long long)(le - cur + 1) / 2) {
        long long found = 0;
        const char *scan = cur;
        while (tseg_mesh_int_next_token(&scan, le, &t)) found++;
        return tseg_mesh_int_text_fail(r, "face %lld: expected %lld vertex indices, found %lld",
                                       f, corners, found);
    }
    if (grow_faces(&out->corners, &out->cap, out->len + (size_t)corners) != TSEG_OK)
        return tseg_error_set(r->err, TSEG_NOMEM, "%s: out of memory", r->name);
    int32_t *idx = out->corners + out->len;
    for (long long k = 0; k < corners; k++) {
        long long v = 0;
        if (!tseg_mesh_int_next_token(&cur, le, &t))
            return tseg_mesh_int_text_fail(r, "face %lld: expected %lld vertex indices, found %lld",
                                           f, corners, k);
        e = parse_count(&t, limit, &v);
        if (e == -1 && t.n > 0 && t.s[0] == '-') e = -3;
        if (e || v >= n_vertices) {
            tseg_mesh_int_token_show(&t, shown, sizeof shown);
            if (e == -1)
                return tseg_mesh_int_text_fail(r, "face %lld: malformed vertex index '%s'", f,
                                               shown);
            return tseg_mesh_int_text_fail(r,
                                           "face %lld: vertex index %s out of range (the file "
                                           "has %lld vertices, indices are 0-based)",
                                           f, shown, n_vertices);
        }
        idx[k] = (int32_t)v;
    }
    int repeated = has_repeat(idx, corners);
    if (repeated < 0) return tseg_error_set(r->err, TSEG_NOMEM, "%s: out of memory", r->name);
    /* A face colour (read and ignored): numbers only, 1, 3 or 4 of them. */
    int n_extra = 0;
    token first_extra = {0};
    while (tseg_mesh_int_next_token(&cur, le, &t)) {
        if (n_extra++ == 0) first_extra = t;
        if (tseg_mesh_int_token_real(&t, NULL) != 0 || n_extra > 4) {
            tseg_mesh_int_token_show(&first_extra, shown, sizeof shown);
            return tseg_mesh_int_text_fail(r,
                                           "face %lld: unexpected token '%s' after %lld indices "
                                           "(a face colour is 1, 3 or 4 numbers)",
                                           f, shown, corners);
        }
    }
    if (!is_face_colour_count(n_extra)) {
        tseg_mesh_int_token_show(&first_extra, shown, sizeof shown);
        return tseg_mesh_int_text_fail(r,
                                       "face %lld: unexpected token '%s' after %lld indices (a "
                                       "face colour is 1, 3 or 4 numbers, found %d)",
                                       f, shown, corners, n_extra);
    }
    if (repeated) {
        if (!params->keep_degenerate)
            return tseg_mesh_int_text_fail(r, "face %lld is degenerate (repeated vertex index)",
                                           f);
        if (out->n_degenerate++ == 0) out->first_degenerate_line = r->line;
    }
    out->len += (size_t)corners;
    out->face_start[f + 1] = (int32_t)out->len;
    return TSEG_OK;
}

/* The face lines, then nothing but blank lines and comments. */
static tseg_status read_faces(tseg_mesh_int_text *r, long long n_faces_file, long long n_vertices,
                              const tseg_mesh_load_params *params, face_list *out)
{
    const char *ls, *le;
    out->face_start[0] = 0;
    for (long long f = 0; f < n_faces_file; f++) {
        int got = next_line(r, &ls, &le);
        if (got < 0) return TSEG_FORMAT;
        if (got == 0)
            return tseg_mesh_int_text_fail(r, "truncated file: expected %lld faces, found %lld",
                                           n_faces_file, f);
        tseg_status rc = read_face(r, ls, le, f, n_vertices, params, out);
        if (rc != TSEG_OK) return rc;
        if (out->len > (size_t)INT32_MAX / 3)
            return tseg_error_set(r->err, TSEG_FORMAT, "%s: too many face corners", r->name);
    }
    int got = next_line(r, &ls, &le);
    if (got < 0) return TSEG_FORMAT;
    if (got > 0)
        return tseg_mesh_int_text_fail(r,
                                       "unexpected content after the last face (the header "
                                       "declares %lld vertices and %lld faces)",
                                       n_vertices, n_faces_file);
    return TSEG_OK;
}

static tseg_status read_off(tseg_mesh_int_text *r, const tseg_mesh_load_params *params,
                            tseg_mesh *out_mesh)
{
    double *verts = NULL;
    face_list fl = {0};
    long long n_vertices = 0, n_faces_file = 0;
    int values[2] = {3, 3};

    if (r->end - r->p >= 3 && memcmp(r->p, "\xEF\xBB\xBF", 3) == 0) r->p += 3;
    tseg_status rc = read_header(r, &n_vertices, &n_faces_file, values);
    if (rc == TSEG_OK) rc = tseg_mesh_int_check_face_limit(r->name, n_faces_file, params, r->err);
    if (rc != TSEG_OK) return rc;

    verts = tseg_malloc_array((size_t)n_vertices * 3, sizeof *verts);
    fl.cap = (size_t)n_faces_file * 3;
    fl.corners = tseg_malloc_array(fl.cap, sizeof *fl.corners);
    fl.face_start = tseg_malloc_array((size_t)n_faces_file + 1, sizeof *fl.face_start);
    if (!verts || !fl.corners || !fl.face_start) {
        rc = tseg_error_set(r->err, TSEG_NOMEM, "%s: out of memory for %lld vertices, %lld faces",
                            r->name, n_vertices, n_faces_file);
        goto done;
    }
    rc = read_vertices(r, n_vertices, values, verts);
    if (rc != TSEG_OK) goto done;
    rc = read_faces(r, n_faces_file, n_vertices, params, &fl);
    if (rc != TSEG_OK) goto done;

    if (fl.n_degenerate > 0)
        tseg_report_log(params->reporter, TSEG_LOG_WARN,
                        "%s: kept %d degenerate face(s) with a repeated vertex index in place "
                        "(zero area); the first is on line %ld",
                        r->name, (int)fl.n_degenerate, fl.first_degenerate_line);
    rc = tseg_mesh_int_from_polygons(r->name, (int32_t)n_vertices, verts, (int32_t)n_faces_file,
                                     fl.face_start, fl.corners, out_mesh, r->err);
    verts = NULL;
    fl.face_start = fl.corners = NULL;
    if (rc == TSEG_OK && out_mesh->origin)
        tseg_report_log(params->reporter, TSEG_LOG_INFO,
                        "%s: triangulated the polygons: %lld faces became %d triangles (results "
                        "are written per face of the file)",
                        r->name, n_faces_file, (int)out_mesh->n_faces);
done:
    tseg_free(verts);
    tseg_free(fl.corners);
    tseg_free(fl.face_start);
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
