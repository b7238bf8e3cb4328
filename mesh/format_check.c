/*
 * format_check.c - strict structural checks of OBJ, PLY and STL bytes before OpenMesh sees
 * them.
 *
 * Why: OpenMesh's readers trust their input. Its OBJ reader aborts on an assertion for a face
 * line without a usable index, its PLY reader loops forever on a format line whose version is
 * not "1.0", a truncated ASCII PLY body is "read" by repeating the last values, and its OBJ
 * and STL readers silently drop faces with a repeated vertex (breaking the face order that
 * .seg files rely on); the fuzz targets in tests/mesh reach all of these. So every byte is checked
 * here against a strict grammar first, with messages naming the file and the line (text) or
 * the element (binary); only input that passes goes to OpenMesh. For OBJ the check also
 * writes a sanitised copy in which every statement OpenMesh does not need (groups, materials,
 * comments, free-form geometry) is blanked out, so OpenMesh never tries to open a material
 * library and line numbers stay the same.
 *
 * Grammar accepted:
 *  OBJ  v x y z [w | r g b], vt u [v [w]], vn x y z, f with >= 3 corners i, i/t, i/t/n or
 *       i//n (1-based or negative relative indices, each in range), plus o g s usemtl
 *       mtllib l p and other ignorable statements; '#' comments.
 *  PLY  "ply", "format ascii|binary_little_endian|binary_big_endian 1.0", comment/obj_info,
 *       exactly the elements vertex (scalar properties including x y z) then face (one list
 *       property vertex_indices or vertex_index, other properties scalar); the body must hold
 *       exactly the declared elements, finite numbers, lists of >= 3 in-range indices.
 *  STL  binary: 80-byte header, uint32 n, exactly 50 n more bytes, finite floats; ASCII:
 *       solid [name] (facet normal x y z outer loop vertex x y z (x3) endloop endfacet)*
 *       endsolid [name]. No triangle may repeat a corner (OpenMesh would drop it).
 *
 * References: Wavefront OBJ (Appendix B1 of the Advanced Visualizer manual), PLY (G. Turk,
 * "The PLY polygon file format"), STL (3D Systems, "StereoLithography Interface
 * Specification", 1988).
 */
#include "format_check_int.h"
#include "mesh_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- text helpers */

/* The shared scanner of text.c under short names. */
typedef tseg_mesh_int_text text;
typedef tseg_mesh_int_token tok;

/* The next raw line (tseg_mesh_int_text_raw_line); -1 also sets *rc to TSEG_FORMAT. */
static int next_raw_line(text *t, const char **ls, const char **le, tseg_status *rc)
{
    int got = tseg_mesh_int_text_raw_line(t, ls, le);
    if (got < 0) *rc = TSEG_FORMAT;
    return got;
}

static int tok_is(const tok *t, const char *word)
{
    size_t n = strlen(word);
    return t->n == n && memcmp(t->s, word, n) == 0;
}

static int tok_is_ci(const tok *t, const char *word)
{
    size_t n = strlen(word);
    if (t->n != n) return 0;
    for (size_t i = 0; i < n; i++) {
        char c = t->s[i];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != word[i]) return 0;
    }
    return 1;
}

/* ---------------------------------------------------------------- OBJ */

static const char *const obj_ignored[] = {
    "o",      "g",          "s",         "usemtl",   "mtllib",   "l",    "p",
    "vp",     "cstype",     "deg",       "bmat",     "step",     "curv", "curv2",
    "surf",   "parm",       "trim",      "hole",     "scrv",     "sp",   "end",
    "con",    "mg",         "bevel",     "c_interp", "d_interp", "lod",  "maplib",
    "usemap", "shadow_obj", "trace_obj", "ctech",    "stech",    NULL};

static int obj_is_ignored(const tok *t)
{
    for (int i = 0; obj_ignored[i]; i++)
        if (tok_is(t, obj_ignored[i])) return 1;
    return 0;
}

/* One corner "i", "i/t", "i/t/n" or "i//n": resolve i (and check t, n) against the counts so
   far. Returns 0 and the 0-based vertex index, or sets the error. */
static tseg_status obj_corner(const text *tx, const tok *c, long long nv, long long nvt,
                              long long nvn, long long face, long long *out_vertex)
{
    char shown[64];
    long long idx[3] = {0, 0, 0}, count[3] = {nv, nvt, nvn};
    int present[3] = {0, 0, 0};
    const char *s = c->s, *e = c->s + c->n;
    for (int part = 0; part < 3; part++) {
        const char *slash = memchr(s, '/', (size_t)(e - s));
        const char *pe = slash ? slash : e;
        tok piece = {s, (size_t)(pe - s)};
        if (piece.n > 0) {
            if (tseg_mesh_int_token_int(&piece, 1000000000LL, &idx[part]) != 0 || idx[part] == 0) {
                tseg_mesh_int_token_show(c, shown, sizeof shown);
                return tseg_mesh_int_text_fail(tx, "face %lld: malformed corner '%s'", face, shown);
            }
            present[part] = 1;
        } else if (part == 0 || (part == 1 && !slash)) {
            tseg_mesh_int_token_show(c, shown, sizeof shown);
            return tseg_mesh_int_text_fail(tx, "face %lld: malformed corner '%s'", face, shown);
        }
        if (!slash) break;
        s = slash + 1;
        if (part == 2) {
            tseg_mesh_int_token_show(c, shown, sizeof shown);
            return tseg_mesh_int_text_fail(tx, "face %lld: malformed corner '%s'", face, shown);
        }
    }
    for (int part = 0; part < 3; part++) {
        if (!present[part]) continue;
        long long r = idx[part] < 0 ? count[part] + idx[part] + 1 : idx[part];
        if (r < 1 || r > count[part]) {
            static const char *what[3] = {"vertex", "texture coordinate", "normal"};
            tseg_mesh_int_token_show(c, shown, sizeof shown);
            return tseg_mesh_int_text_fail(
                tx, "face %lld: %s index in '%s' out of range (%lld defined so far)", face,
                what[part], shown, count[part]);
        }
        idx[part] = r;
    }
    *out_vertex = idx[0] - 1;
    return TSEG_OK;
}

tseg_status tseg_mesh_int_check_obj(const char *name, const char *data, size_t size,
                                    int triangulate, char **out_clean,
                                    tseg_mesh_int_format_info *info, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    text tx = {name, data, data + size, 0, NULL, err};
    char *clean = tseg_malloc(size + 1);
    long long nv = 0, nvt = 0, nvn = 0, nf = 0;
    long long corners[64];
    const char *ls, *le;
    char shown[64];
    int got;

    *out_clean = NULL;
    if (!clean) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", name);
    memcpy(clean, data, size);
    clean[size] = '\0';
    while ((got = next_raw_line(&tx, &ls, &le, &rc)) > 0) {
        const char *content_end = memchr(ls, '#', (size_t)(le - ls));
        if (!content_end) content_end = le;
        const char *cur = ls;
        tok kw;
        int keep = 0;
        if (content_end > ls && content_end[-1] == '\\') {
            rc = tseg_mesh_int_text_fail(&tx, "line continuation ('\\') is not supported");
            goto done;
        }
        if (tseg_mesh_int_next_token(&cur, content_end, &kw)) {
            tok t;
            if (tok_is(&kw, "v") || tok_is(&kw, "vn") || tok_is(&kw, "vt")) {
                int n = 0;
                while (tseg_mesh_int_next_token(&cur, content_end, &t)) {
                    int e = tseg_mesh_int_token_real(&t, NULL);
                    if (e) {
                        tseg_mesh_int_token_show(&t, shown, sizeof shown);
                        rc = tseg_mesh_int_text_fail(&tx, "%s coordinate '%s'",
                                                     e == -2 ? "non-finite" : "malformed", shown);
                        goto done;
                    }
                    n++;
                }
                int ok = tok_is(&kw, "v")    ? (n == 3 || n == 4 || n == 6)
                         : tok_is(&kw, "vn") ? n == 3
                                             : (n >= 1 && n <= 3);
                if (!ok) {
                    tseg_mesh_int_token_show(&kw, shown, sizeof shown);
                    rc = tseg_mesh_int_text_fail(&tx, "'%s' with %d number(s)", shown, n);
                    goto done;
                }
                if (tok_is(&kw, "v")) nv++;
                if (tok_is(&kw, "vt")) nvt++;
                if (tok_is(&kw, "vn")) nvn++;
                keep = 1;
            } else if (tok_is(&kw, "f")) {
                int n = 0;
                while (tseg_mesh_int_next_token(&cur, content_end, &t)) {
                    long long vertex = -1;
                    rc = obj_corner(&tx, &t, nv, nvt, nvn, nf, &vertex);
                    if (rc != TSEG_OK) goto done;
                    if (n >= 64) {
                        rc = tseg_mesh_int_text_fail(&tx, "face %lld has more than 64 corners", nf);
                        goto done;
                    }
                    for (int k = 0; k < n; k++)
                        if (corners[k] == vertex) {
                            rc = tseg_mesh_int_text_fail(
                                &tx,
                                "face %lld repeats vertex %lld (OpenMesh's OBJ reader "
                                "would drop it and break the face order)",
                                nf, vertex + 1);
                            goto done;
                        }
                    corners[n++] = vertex;
                }
                if (n < 3) {
                    rc = tseg_mesh_int_text_fail(
                        &tx, "face %lld has %d corner(s); a face needs at least 3", nf, n);
                    goto done;
                }
                if (n > 3 && !triangulate) {
                    rc = tseg_mesh_int_text_fail(
                        &tx,
                        "face %lld is a polygon with %d corners (only triangles are read "
                        "unless triangulation is enabled)",
                        nf, n);
                    goto done;
                }
                nf++;
                keep = 1;
            } else if (!obj_is_ignored(&kw)) {
                tseg_mesh_int_token_show(&kw, shown, sizeof shown);
                rc = tseg_mesh_int_text_fail(&tx, "unknown OBJ statement '%s'", shown);
                goto done;
            }
        }
        if (!keep)
            memset(clean + (ls - data), ' ', (size_t)(le - ls));
        else if (content_end < le)
            memset(clean + (content_end - data), ' ', (size_t)(le - content_end));
    }
    if (got < 0) goto done;
    if (nv == 0 || nf == 0) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: empty OBJ mesh (%lld vertices, %lld faces)",
                            name, nv, nf);
        goto done;
    }
    info->n_vertices = nv;
    info->n_faces = nf;
    *out_clean = clean;
    clean = NULL;
done:
    tseg_free(clean);
    return rc;
}

/* ---------------------------------------------------------------- PLY */

typedef struct ply_prop {
    int is_list;
    int size, count_size, count_signed, item_signed, item_float;
    int is_index_list; /* vertex_indices / vertex_index */
} ply_prop;

static int ply_type(const tok *t, int *is_signed, int *is_float)
{
    static const struct {
        const char *name;
        int size, is_signed, is_float;
    } types[] = {
        {"char", 1, 1, 0},  {"int8", 1, 1, 0},    {"uchar", 1, 0, 0},  {"uint8", 1, 0, 0},
        {"short", 2, 1, 0}, {"int16", 2, 1, 0},   {"ushort", 2, 0, 0}, {"uint16", 2, 0, 0},
        {"int", 4, 1, 0},   {"int32", 4, 1, 0},   {"uint", 4, 0, 0},   {"uint32", 4, 0, 0},
        {"float", 4, 1, 1}, {"float32", 4, 1, 1}, {"double", 8, 1, 1}, {"float64", 8, 1, 1}};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (tok_is(t, types[i].name)) {
            *is_signed = types[i].is_signed;
            *is_float = types[i].is_float;
            return types[i].size;
        }
    return 0;
}

#define PLY_MAX_PROPS 32

typedef struct ply_layout {
    int binary, big_endian;
    long long n_vertex, n_face;
    ply_prop vprops[PLY_MAX_PROPS], fprops[PLY_MAX_PROPS];
    int n_vprops, n_fprops;
    size_t body; /* offset of the first body byte */
} ply_layout;

static tseg_status ply_header(text *tx, ply_layout *L)
{
    const char *ls, *le;
    tseg_status rc = TSEG_OK;
    int got, have_format = 0, element = -1; /* 0 vertex, 1 face */
    int have_x = 0, have_y = 0, have_z = 0, have_list = 0;
    char shown[64];
    memset(L, 0, sizeof *L);
    L->n_vertex = L->n_face = -1;
    while ((got = next_raw_line(tx, &ls, &le, &rc)) > 0) {
        const char *cur = ls;
        tok w, a, b, c, extra;
        if (!tseg_mesh_int_next_token(&cur, le, &w))
            return tseg_mesh_int_text_fail(tx, "blank line in the PLY header");
        if (tx->line == 1) {
            if (!tok_is(&w, "ply") || tseg_mesh_int_next_token(&cur, le, &a))
                return tseg_mesh_int_text_fail(tx, "the first line must be 'ply'");
            continue;
        }
        if (tok_is(&w, "comment") || tok_is(&w, "obj_info")) continue;
        if (tok_is(&w, "end_header")) {
            if (tseg_mesh_int_next_token(&cur, le, &a))
                return tseg_mesh_int_text_fail(tx, "text after 'end_header'");
            break;
        }
        if (tok_is(&w, "format")) {
            if (!tseg_mesh_int_next_token(&cur, le, &a) ||
                !tseg_mesh_int_next_token(&cur, le, &b) || tseg_mesh_int_next_token(&cur, le, &c) ||
                !tok_is(&b, "1.0"))
                return tseg_mesh_int_text_fail(tx, "expected 'format <ascii|binary_little_endian|"
                                                   "binary_big_endian> 1.0'");
            if (tok_is(&a, "ascii"))
                L->binary = 0;
            else if (tok_is(&a, "binary_little_endian"))
                L->binary = 1;
            else if (tok_is(&a, "binary_big_endian"))
                L->binary = L->big_endian = 1;
            else {
                tseg_mesh_int_token_show(&a, shown, sizeof shown);
                return tseg_mesh_int_text_fail(tx, "unknown PLY format '%s'", shown);
            }
            have_format = 1;
            continue;
        }
        if (tok_is(&w, "element")) {
            long long count;
            if (!tseg_mesh_int_next_token(&cur, le, &a) ||
                !tseg_mesh_int_next_token(&cur, le, &b) || tseg_mesh_int_next_token(&cur, le, &c) ||
                tseg_mesh_int_token_int(&b, INT32_MAX / 3, &count) != 0 || count < 0)
                return tseg_mesh_int_text_fail(
                    tx, "expected 'element <name> <count>' with a count up to %d", INT32_MAX / 3);
            if (tok_is(&a, "vertex") && element == -1) {
                element = 0;
                L->n_vertex = count;
            } else if (tok_is(&a, "face") && element == 0) {
                element = 1;
                L->n_face = count;
            } else {
                tseg_mesh_int_token_show(&a, shown, sizeof shown);
                return tseg_mesh_int_text_fail(
                    tx, "unsupported element '%s' (expected 'vertex' then 'face')", shown);
            }
            continue;
        }
        if (tok_is(&w, "property")) {
            ply_prop p;
            memset(&p, 0, sizeof p);
            if (element < 0) return tseg_mesh_int_text_fail(tx, "property before any element");
            if (!tseg_mesh_int_next_token(&cur, le, &a))
                return tseg_mesh_int_text_fail(tx, "incomplete property line");
            int sgn, flt;
            tok pname;
            if (tok_is(&a, "list")) {
                if (!tseg_mesh_int_next_token(&cur, le, &b) ||
                    !tseg_mesh_int_next_token(&cur, le, &c) ||
                    !tseg_mesh_int_next_token(&cur, le, &pname) ||
                    tseg_mesh_int_next_token(&cur, le, &extra))
                    return tseg_mesh_int_text_fail(
                        tx, "expected 'property list <count type> <item type> <name>'");
                p.is_list = 1;
                p.count_size = ply_type(&b, &p.count_signed, &flt);
                if (!p.count_size || flt) return tseg_mesh_int_text_fail(tx, "bad list count type");
                p.size = ply_type(&c, &p.item_signed, &p.item_float);
                if (!p.size) return tseg_mesh_int_text_fail(tx, "bad list item type");
                p.is_index_list =
                    tok_is(&pname, "vertex_indices") || tok_is(&pname, "vertex_index");
                if (element != 1 || !p.is_index_list || p.item_float || have_list)
                    return tseg_mesh_int_text_fail(
                        tx, "only one list property is supported: the face's "
                            "vertex_indices with integer items");
                have_list = 1;
            } else {
                if (!tseg_mesh_int_next_token(&cur, le, &pname) ||
                    tseg_mesh_int_next_token(&cur, le, &extra))
                    return tseg_mesh_int_text_fail(tx, "expected 'property <type> <name>'");
                p.size = ply_type(&a, &sgn, &flt);
                p.item_signed = sgn;
                p.item_float = flt;
                if (!p.size) {
                    tseg_mesh_int_token_show(&a, shown, sizeof shown);
                    return tseg_mesh_int_text_fail(tx, "unknown property type '%s'", shown);
                }
                if (element == 0) {
                    if (tok_is(&pname, "x")) have_x = 1;
                    if (tok_is(&pname, "y")) have_y = 1;
                    if (tok_is(&pname, "z")) have_z = 1;
                }
            }
            if (element == 0) {
                if (L->n_vprops == PLY_MAX_PROPS)
                    return tseg_mesh_int_text_fail(tx, "too many properties");
                L->vprops[L->n_vprops++] = p;
            } else {
                if (L->n_fprops == PLY_MAX_PROPS)
                    return tseg_mesh_int_text_fail(tx, "too many properties");
                L->fprops[L->n_fprops++] = p;
            }
            continue;
        }
        tseg_mesh_int_token_show(&w, shown, sizeof shown);
        return tseg_mesh_int_text_fail(tx, "unexpected PLY header keyword '%s'", shown);
    }
    if (got < 0) return rc;
    if (got == 0) return tseg_mesh_int_text_fail(tx, "truncated header: no 'end_header' line");
    if (!have_format) return tseg_mesh_int_text_fail(tx, "the header has no 'format' line");
    if (element != 1 || !have_x || !have_y || !have_z || !have_list)
        return tseg_mesh_int_text_fail(
            tx, "the header must declare a vertex element with x, y, z and a face "
                "element with a vertex_indices list");
    return TSEG_OK;
}

static uint64_t read_uint(const unsigned char *u, int size, int big)
{
    uint64_t x = 0;
    for (int b = 0; b < size; b++)
        x = x << 8 | u[big ? b : size - 1 - b];
    return x;
}

static int64_t to_signed(uint64_t raw, int size)
{
    if (size < 8 && (raw >> (8 * size - 1)) & 1) return (int64_t)raw - ((int64_t)1 << (8 * size));
    return (int64_t)raw;
}

static int binary_value_finite(const unsigned char *u, int size, int big)
{
    uint64_t raw = read_uint(u, size, big);
    if (size == 4) {
        float f;
        uint32_t r32 = (uint32_t)raw;
        memcpy(&f, &r32, 4);
        return isfinite(f);
    }
    double d;
    memcpy(&d, &raw, 8);
    return isfinite(d);
}

static tseg_status ply_binary_body(const char *name, const char *data, size_t size,
                                   const ply_layout *L, int triangulate, tseg_error *err)
{
    size_t pos = L->body;
    const unsigned char *u = (const unsigned char *)data;
    for (long long i = 0; i < L->n_vertex; i++)
        for (int k = 0; k < L->n_vprops; k++) {
            const ply_prop *p = &L->vprops[k];
            if (size - pos < (size_t)p->size || pos > size)
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: truncated binary PLY: vertex %lld of %lld runs past the "
                                      "end of the file",
                                      name, i, L->n_vertex);
            if (p->item_float && !binary_value_finite(u + pos, p->size, L->big_endian))
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: binary PLY: vertex %lld has a non-finite value", name,
                                      i);
            pos += (size_t)p->size;
        }
    for (long long i = 0; i < L->n_face; i++)
        for (int k = 0; k < L->n_fprops; k++) {
            const ply_prop *p = &L->fprops[k];
            size_t need = (size_t)(p->is_list ? p->count_size : p->size);
            if (pos > size || size - pos < need)
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: truncated binary PLY: face %lld of %lld runs past the "
                                      "end of the file",
                                      name, i, L->n_face);
            if (!p->is_list) {
                pos += need;
                continue;
            }
            uint64_t raw = read_uint(u + pos, p->count_size, L->big_endian);
            int64_t n = p->count_signed ? to_signed(raw, p->count_size) : (int64_t)raw;
            pos += need;
            if (n < 3 || n > 64)
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: binary PLY: face %lld has %lld corners (3..64 read)",
                                      name, i, (long long)n);
            if (n > 3 && !triangulate)
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: binary PLY: face %lld is a polygon with %lld corners "
                                      "(only triangles are read unless triangulation is enabled)",
                                      name, i, (long long)n);
            if (size - pos < (size_t)n * (size_t)p->size)
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: truncated binary PLY: face %lld of %lld runs past the "
                                      "end of the file",
                                      name, i, L->n_face);
            for (int64_t c = 0; c < n; c++) {
                uint64_t r = read_uint(u + pos, p->size, L->big_endian);
                int64_t idx = p->item_signed ? to_signed(r, p->size) : (int64_t)r;
                if (idx < 0 || idx >= L->n_vertex)
                    return tseg_error_set(err, TSEG_FORMAT,
                                          "%s: binary PLY: face %lld: vertex index %lld out of "
                                          "range (%lld vertices)",
                                          name, i, (long long)idx, L->n_vertex);
                pos += (size_t)p->size;
            }
        }
    if (pos != size)
        return tseg_error_set(err, TSEG_FORMAT,
                              "%s: binary PLY: %zu unexpected byte(s) after the last face", name,
                              size - pos);
    return TSEG_OK;
}

/* ASCII body: one element per line, as every writer does and OpenMesh's reader expects. */
static tseg_status ply_ascii_body(text *tx, const ply_layout *L, int triangulate)
{
    const char *ls, *le;
    tseg_status rc = TSEG_OK;
    char shown[64];
    long long total = L->n_vertex + L->n_face, done = 0;
    int got = 0;
    while (done < total && (got = next_raw_line(tx, &ls, &le, &rc)) > 0) {
        const char *cur = ls;
        tok t;
        if (!tseg_mesh_int_next_token(&cur, le, &t)) continue; /* blank line */
        cur = ls;
        int is_face = done >= L->n_vertex;
        long long index = is_face ? done - L->n_vertex : done;
        const ply_prop *props = is_face ? L->fprops : L->vprops;
        int n_props = is_face ? L->n_fprops : L->n_vprops;
        for (int k = 0; k < n_props; k++) {
            if (!tseg_mesh_int_next_token(&cur, le, &t))
                return tseg_mesh_int_text_fail(tx, "%s %lld: expected more values",
                                               is_face ? "face" : "vertex", index);
            if (!props[k].is_list) {
                int e = tseg_mesh_int_token_real(&t, NULL);
                if (e) {
                    tseg_mesh_int_token_show(&t, shown, sizeof shown);
                    return tseg_mesh_int_text_fail(tx, "%s %lld: %s value '%s'",
                                                   is_face ? "face" : "vertex", index,
                                                   e == -2 ? "non-finite" : "malformed", shown);
                }
                continue;
            }
            long long n;
            if (tseg_mesh_int_token_int(&t, 1000, &n) != 0 || n < 3 || n > 64) {
                tseg_mesh_int_token_show(&t, shown, sizeof shown);
                return tseg_mesh_int_text_fail(tx, "face %lld: bad corner count '%s' (3..64 read)",
                                               index, shown);
            }
            if (n > 3 && !triangulate)
                return tseg_mesh_int_text_fail(
                    tx,
                    "face %lld is a polygon with %lld corners (only triangles are read "
                    "unless triangulation is enabled)",
                    index, n);
            for (long long c = 0; c < n; c++) {
                long long idx;
                if (!tseg_mesh_int_next_token(&cur, le, &t))
                    return tseg_mesh_int_text_fail(tx, "face %lld: expected %lld vertex indices",
                                                   index, n);
                if (tseg_mesh_int_token_int(&t, INT32_MAX, &idx) != 0) {
                    tseg_mesh_int_token_show(&t, shown, sizeof shown);
                    return tseg_mesh_int_text_fail(tx, "face %lld: malformed vertex index '%s'",
                                                   index, shown);
                }
                if (idx < 0 || idx >= L->n_vertex)
                    return tseg_mesh_int_text_fail(
                        tx, "face %lld: vertex index %lld out of range (%lld vertices)", index, idx,
                        L->n_vertex);
            }
        }
        if (tseg_mesh_int_next_token(&cur, le, &t)) {
            tseg_mesh_int_token_show(&t, shown, sizeof shown);
            return tseg_mesh_int_text_fail(tx,
                                           "%s %lld: unexpected value '%s' at the end of the line",
                                           is_face ? "face" : "vertex", index, shown);
        }
        done++;
    }
    if (rc != TSEG_OK) return rc;
    if (done < total)
        return tseg_mesh_int_text_fail(
            tx,
            "truncated file: the header declares %lld vertices and %lld faces, the "
            "body ends after %lld elements",
            L->n_vertex, L->n_face, done);
    while ((got = next_raw_line(tx, &ls, &le, &rc)) > 0) {
        const char *cur = ls;
        tok t;
        if (tseg_mesh_int_next_token(&cur, le, &t))
            return tseg_mesh_int_text_fail(tx, "unexpected data after the last face");
    }
    return rc;
}

tseg_status tseg_mesh_int_check_ply(const char *name, const char *data, size_t size,
                                    int triangulate, tseg_mesh_int_format_info *info,
                                    tseg_error *err)
{
    text tx = {name, data, data + size, 0, NULL, err};
    ply_layout L;
    tseg_status rc = ply_header(&tx, &L);
    if (rc != TSEG_OK) return rc;
    L.body = (size_t)(tx.p - data);
    if (L.n_vertex == 0 || L.n_face == 0)
        return tseg_error_set(err, TSEG_FORMAT, "%s: empty PLY mesh (%lld vertices, %lld faces)",
                              name, L.n_vertex, L.n_face);
    if (L.binary)
        rc = ply_binary_body(name, data, size, &L, triangulate, err);
    else
        rc = ply_ascii_body(&tx, &L, triangulate);
    if (rc != TSEG_OK) return rc;
    info->n_vertices = L.n_vertex;
    info->n_faces = L.n_face;
    info->binary = L.binary;
    info->big_endian = L.big_endian;
    return TSEG_OK;
}

/* ---------------------------------------------------------------- STL */

static int stl_binary_by_size(const char *data, size_t size)
{
    if (size < 84) return 0;
    const unsigned char *u = (const unsigned char *)data;
    uint64_t n = read_uint(u + 80, 4, 0);
    return 84 + 50 * n == (uint64_t)size;
}

/* ASCII STL: starts with "solid" and its first bytes are text (binary headers may start
   with "solid" too; their triangle data is not text). */
static int looks_ascii_stl(const char *data, size_t size)
{
    size_t i = 0;
    while (i < size && (tseg_mesh_int_is_blank(data[i]) || data[i] == '\n'))
        i++;
    tok t = {data + i, size - i < 5 ? size - i : 5};
    if (!tok_is_ci(&t, "solid")) return 0;
    for (size_t k = 0; k < size && k < 512; k++) {
        unsigned char c = (unsigned char)data[k];
        if (!((c >= 0x20 && c < 0x7f) || c == '\n' || tseg_mesh_int_is_blank((char)c))) return 0;
    }
    return 1;
}

static int same_corner(const float *a, const float *b)
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

static tseg_status stl_binary(const char *name, const char *data, size_t size,
                              tseg_mesh_int_format_info *info, tseg_error *err)
{
    if (size < 84)
        return tseg_error_set(err, TSEG_FORMAT,
                              "%s: truncated binary STL: %zu bytes, the header alone needs 84",
                              name, size);
    const unsigned char *u = (const unsigned char *)data;
    uint64_t n = read_uint(u + 80, 4, 0);
    if (84 + 50 * n != (uint64_t)size)
        return tseg_error_set(err, TSEG_FORMAT,
                              "%s: %s binary STL: the header declares %llu triangles (%llu "
                              "bytes), the file has %zu bytes",
                              name, 84 + 50 * n > (uint64_t)size ? "truncated" : "malformed",
                              (unsigned long long)n, (unsigned long long)(84 + 50 * n), size);
    if (n == 0) return tseg_error_set(err, TSEG_FORMAT, "%s: empty binary STL (0 triangles)", name);
    for (uint64_t t = 0; t < n; t++) {
        float v[12];
        for (int k = 0; k < 12; k++) {
            uint32_t r = (uint32_t)read_uint(u + 84 + 50 * t + 4 * (uint64_t)k, 4, 0);
            memcpy(&v[k], &r, 4);
            if (k >= 3 && !isfinite(v[k]))
                return tseg_error_set(err, TSEG_FORMAT,
                                      "%s: binary STL: triangle %llu has a non-finite coordinate",
                                      name, (unsigned long long)t);
        }
        if (same_corner(v + 3, v + 6) || same_corner(v + 6, v + 9) || same_corner(v + 3, v + 9))
            return tseg_error_set(err, TSEG_FORMAT,
                                  "%s: binary STL: triangle %llu repeats a corner (OpenMesh's "
                                  "STL reader would drop it and break the face order)",
                                  name, (unsigned long long)t);
    }
    if (n > (uint64_t)(INT32_MAX / 3))
        return tseg_error_set(err, TSEG_FORMAT, "%s: too many triangles", name);
    info->n_faces = (long long)n;
    info->n_vertices = -1; /* corners are merged by the reader */
    info->binary = 1;
    return TSEG_OK;
}

/* ASCII STL as a token stream with line numbers. */
typedef struct stl_stream {
    text tx;
    const char *ls, *le, *cur;
    int have_line;
} stl_stream;

static int stl_next(stl_stream *s, tok *t, tseg_status *rc)
{
    for (;;) {
        if (s->have_line && tseg_mesh_int_next_token(&s->cur, s->le, t)) return 1;
        int got = next_raw_line(&s->tx, &s->ls, &s->le, rc);
        if (got <= 0) return got;
        s->cur = s->ls;
        s->have_line = 1;
    }
}

static tseg_status stl_expect(stl_stream *s, const char *word)
{
    tok t;
    tseg_status rc = TSEG_OK;
    int got = stl_next(s, &t, &rc);
    if (got < 0) return rc;
    if (got == 0) return tseg_mesh_int_text_fail(&s->tx, "truncated file: expected '%s'", word);
    if (!tok_is_ci(&t, word)) {
        char shown[64];
        tseg_mesh_int_token_show(&t, shown, sizeof shown);
        return tseg_mesh_int_text_fail(&s->tx, "expected '%s', found '%s'", word, shown);
    }
    return TSEG_OK;
}

static tseg_status stl_numbers(stl_stream *s, int n, float *out)
{
    tok t;
    tseg_status rc = TSEG_OK;
    for (int k = 0; k < n; k++) {
        int got = stl_next(s, &t, &rc);
        if (got < 0) return rc;
        if (got == 0) return tseg_mesh_int_text_fail(&s->tx, "truncated file: expected a number");
        double v;
        int e = tseg_mesh_int_token_real(&t, &v);
        if (e) {
            char shown[64];
            tseg_mesh_int_token_show(&t, shown, sizeof shown);
            return tseg_mesh_int_text_fail(&s->tx, "%s number '%s'",
                                           e == -2 ? "non-finite" : "malformed", shown);
        }
        if (out) out[k] = (float)v;
    }
    return TSEG_OK;
}

static tseg_status stl_ascii(const char *name, const char *data, size_t size,
                             tseg_mesh_int_format_info *info, tseg_error *err)
{
    stl_stream s;
    memset(&s, 0, sizeof s);
    s.tx.name = name;
    s.tx.p = data;
    s.tx.end = data + size;
    s.tx.err = err;
    tseg_status rc = stl_expect(&s, "solid");
    if (rc != TSEG_OK) return rc;
    s.have_line = 0; /* the rest of the "solid" line is the name */
    long long n = 0;
    for (;;) {
        tok t;
        int got = stl_next(&s, &t, &rc);
        if (got < 0) return rc;
        if (got == 0)
            return tseg_mesh_int_text_fail(&s.tx, "truncated file: expected 'facet' or 'endsolid'");
        if (tok_is_ci(&t, "endsolid")) break;
        if (!tok_is_ci(&t, "facet")) {
            char shown[64];
            tseg_mesh_int_token_show(&t, shown, sizeof shown);
            return tseg_mesh_int_text_fail(&s.tx, "expected 'facet' or 'endsolid', found '%s'",
                                           shown);
        }
        float v[9];
        if ((rc = stl_expect(&s, "normal")) != TSEG_OK || (rc = stl_numbers(&s, 3, NULL)) ||
            (rc = stl_expect(&s, "outer")) || (rc = stl_expect(&s, "loop")))
            return rc;
        for (int c = 0; c < 3; c++)
            if ((rc = stl_expect(&s, "vertex")) != TSEG_OK || (rc = stl_numbers(&s, 3, v + 3 * c)))
                return rc;
        if ((rc = stl_expect(&s, "endloop")) != TSEG_OK || (rc = stl_expect(&s, "endfacet")))
            return rc;
        if (same_corner(v, v + 3) || same_corner(v + 3, v + 6) || same_corner(v, v + 6))
            return tseg_mesh_int_text_fail(
                &s.tx,
                "facet %lld repeats a corner (OpenMesh's STL reader would drop it and "
                "break the face order)",
                n);
        n++;
    }
    s.have_line = 0; /* the rest of the "endsolid" line is the name */
    tok t;
    int got = stl_next(&s, &t, &rc);
    if (got < 0) return rc;
    if (got > 0) return tseg_mesh_int_text_fail(&s.tx, "unexpected data after 'endsolid'");
    if (n == 0) return tseg_error_set(err, TSEG_FORMAT, "%s: empty ASCII STL (no facet)", name);
    if (n > INT32_MAX / 3) return tseg_error_set(err, TSEG_FORMAT, "%s: too many facets", name);
    info->n_faces = n;
    info->n_vertices = -1;
    info->binary = 0;
    return TSEG_OK;
}

tseg_status tseg_mesh_int_check_stl(const char *name, const char *data, size_t size,
                                    tseg_mesh_int_format_info *info, tseg_error *err)
{
    if (stl_binary_by_size(data, size) || !looks_ascii_stl(data, size))
        return stl_binary(name, data, size, info, err);
    return stl_ascii(name, data, size, info, err);
}

/* ---------------------------------------------------------------- dispatch */

tseg_status tseg_mesh_int_check_format(const char *name, const char *data, size_t size,
                                       tseg_mesh_format format, int triangulate, char **out_clean,
                                       tseg_mesh_int_format_info *info, tseg_error *err)
{
    memset(info, 0, sizeof *info);
    *out_clean = NULL;
    /* Numbers in the C locale on this thread only. */
    locale_t old;
    locale_t c_locale = tseg_mesh_int_c_locale_enter(&old);
    tseg_status rc;
    switch (format) {
    case TSEG_MESH_FORMAT_OBJ:
        rc = tseg_mesh_int_check_obj(name, data, size, triangulate, out_clean, info, err);
        break;
    case TSEG_MESH_FORMAT_PLY:
        rc = tseg_mesh_int_check_ply(name, data, size, triangulate, info, err);
        break;
    case TSEG_MESH_FORMAT_STL: rc = tseg_mesh_int_check_stl(name, data, size, info, err); break;
    default: rc = tseg_error_set(err, TSEG_INVAL, "%s: not an OBJ, PLY or STL format", name);
    }
    tseg_mesh_int_c_locale_leave(c_locale, old);
    return rc;
}
