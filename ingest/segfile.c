/*
 * segfile.c - parsers for the benchmark's per-face files: `.seg` segmentations and
 * `_labels.txt` label files, the category-name table and the one label-normalisation table.
 *
 * A .seg file has one line per face of the .off, in face order, holding that face's segment
 * id. Ids are kept exactly as read: a segment is the set of faces sharing an id, whatever the
 * numbering (the benchmark's evaluation program never renumbers). A labels file lists, for
 * each label, its name on one line and the 1-based indices of its faces on the next; every
 * face carries exactly one label.
 *
 * Both parsers are strict about structure (every problem is TSEG_FORMAT naming the entry, the
 * line and, for labels, the label) and lenient about blanks: a CR before the LF, blanks around
 * numbers and trailing empty lines at the end of the file are accepted.
 *
 * References: Chen et al. 2009, data/seg/README.txt of the benchmark (the .seg format);
 * Kalogerakis et al. 2010 (the labeled PSB and its _labels.txt files).
 */
#include "tseg_source.h"

#include "text_int.h"

#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---------------------------------------------------------------- categories */

/* The PSB's categories and id ranges as stated in data/README.txt (Spring is excluded). */
static const struct {
    long first, last;
    const char *name;
    int excluded;
} psb_ranges[] = {
    {1, 20, "Human", 0},        {21, 40, "Cup", 0},        {41, 60, "Glasses", 0},
    {61, 80, "Airplane", 0},    {81, 100, "Ant", 0},       {101, 120, "Chair", 0},
    {121, 140, "Octopus", 0},   {141, 160, "Table", 0},    {161, 180, "Teddy", 0},
    {181, 200, "Hand", 0},      {201, 220, "Plier", 0},    {221, 240, "Fish", 0},
    {241, 260, "Bird", 0},      {261, 280, "Spring", 1},   {281, 300, "Armadillo", 0},
    {301, 320, "Bust", 0},      {321, 340, "Mech", 0},     {341, 360, "Bearing", 0},
    {361, 380, "Vase", 0},      {381, 400, "Fourleg", 0},
};

#define N_PSB_RANGES ((int)(sizeof psb_ranges / sizeof psb_ranges[0]))

const char *tseg_psb_category_of_id(long id, int *out_excluded)
{
    if (out_excluded) *out_excluded = 0;
    for (int i = 0; i < N_PSB_RANGES; i++) {
        if (id >= psb_ranges[i].first && id <= psb_ranges[i].last) {
            if (out_excluded) *out_excluded = psb_ranges[i].excluded;
            return psb_ranges[i].name;
        }
    }
    return NULL;
}

const char *tseg_psb_category_name(int index)
{
    int k = 0;
    for (int i = 0; i < N_PSB_RANGES; i++) {
        if (psb_ranges[i].excluded) continue;
        if (k == index) return psb_ranges[i].name;
        k++;
    }
    return NULL;
}

const char *tseg_category_canonical(const char *name)
{
    if (!name) return NULL;
    for (int i = 0; i < N_PSB_RANGES; i++)
        if (!strcasecmp(name, psb_ranges[i].name)) return psb_ranges[i].name;
    return name;
}

/* ---------------------------------------------------------------- label normalisation */

/*
 * THE label-normalisation table. The labeled PSB uses 59 label names over its 19 categories
 * (1 to 11 per mesh; listed below per category). Only four are spellings of another name:
 * Armadillo writes lowerArm, lowerLeg, upperArm, upperLeg where Human writes lowerarm,
 * lowerleg, upperarm, upperleg; they map to the lower-case form, leaving 55 canonical names.
 * Everything else is kept as written: same words in different categories (Armadillo/Teddy/
 * Bust "ear", Human/Armadillo/Teddy "hand") are the same string already, and different words
 * ("back" in Ant vs "backsupport" in Chair) are different parts.
 *
 *   Airplane: body engine rudder stabilizer wing
 *   Ant: antenna back head leg torso
 *   Armadillo: back ear foot hand head lowerArm lowerLeg tail torso upperArm upperLeg
 *   Bearing: base1 base2 bigroller mediumroller smallroller tinyroller
 *   Bird: body head leg tail wing            Bust: background ear eye face hair mouth neck nose
 *   Chair: arm backsupport leg support       Cup: body handle       Fish: body fin tail
 *   Fourleg: earhorn head leg neck tail torso                       Glasses: lens middle skeleton
 *   Hand: finger1 finger2 finger3 finger4 hand thumb
 *   Human: foot hand head lowerarm lowerleg torso upperarm upperleg
 *   Mech: bigbox bigcylinder mediumcylinder smallbox smallcylinder
 *   Octopus: body leg     Plier: center edge handle     Table: leg support
 *   Teddy: ear hand head leg torso            Vase: base body handle spout top
 *
 * category NULL in a row means "any category". Matching is exact on the raw name and
 * case-insensitive on the category.
 */
static const struct {
    const char *category;
    const char *raw;
    const char *canonical;
} label_table[] = {
    {"Armadillo", "lowerArm", "lowerarm"},
    {"Armadillo", "lowerLeg", "lowerleg"},
    {"Armadillo", "upperArm", "upperarm"},
    {"Armadillo", "upperLeg", "upperleg"},
};

const char *tseg_label_canonical(const char *category, const char *raw)
{
    if (!raw) return NULL;
    for (size_t i = 0; i < sizeof label_table / sizeof label_table[0]; i++) {
        if (strcmp(raw, label_table[i].raw) != 0) continue;
        if (label_table[i].category &&
            (!category || strcasecmp(category, label_table[i].category) != 0))
            continue;
        return label_table[i].canonical;
    }
    return raw;
}

/* ---------------------------------------------------------------- .seg */

tseg_status tseg_seg_parse(const char *name, const char *data, size_t size,
                           int32_t expected_faces, int32_t **out_ids, int32_t *out_n_faces,
                           tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    int32_t *ids = NULL;
    if (!name) name = "(seg)";
    if (!out_ids || !out_n_faces || (!data && size))
        return tseg_error_set(err, TSEG_INVAL, "%s: tseg_seg_parse: NULL argument", name);
    *out_ids = NULL;
    *out_n_faces = 0;

    /* Upper bound on the lines (one per LF, plus an unterminated last line). */
    size_t n_lines = 0;
    for (const char *p = data, *end = data + size; p < end;) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        n_lines++;
        if (!nl) break;
        p = nl + 1;
    }
    if (n_lines > INT32_MAX) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: too many lines (%zu)", name, n_lines);
        goto done;
    }
    if (n_lines == 0) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: empty file (expected one id per face)",
                            name);
        goto done;
    }
    ids = tseg_malloc_array(n_lines, sizeof *ids);
    if (!ids) {
        rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory for %zu ids", name, n_lines);
        goto done;
    }

    tseg_text_lines cur = {data, size, 0, 0};
    const char *s, *e;
    int32_t n = 0;
    while (tseg_text_next_line(&cur, &s, &e)) {
        const char *p = s;
        while (p < e && tseg_text_is_blank(*p)) p++;
        if (p == e) {
            /* Empty lines are fine only at the very end of the file. */
            long at = cur.line;
            if (tseg_text_rest_is_empty(&cur)) break;
            rc = tseg_error_set(err, TSEG_FORMAT,
                                "%s: line %ld: empty line (expected a segment id)", name, at);
            goto done;
        }
        char text[40];
        if (*p == '-') {
            tseg_text_excerpt(s, e, text, sizeof text);
            rc = tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: negative segment id '%s'", name,
                                cur.line, text);
            goto done;
        }
        int64_t v = 0;
        int ok = tseg_text_parse_uint(&p, e, &v);
        while (p < e && tseg_text_is_blank(*p)) p++;
        if (ok == -1) {
            tseg_text_excerpt(s, e, text, sizeof text);
            rc = tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: segment id '%s' is too large",
                                name, cur.line, text);
            goto done;
        }
        if (ok == 0 || p != e) {
            tseg_text_excerpt(s, e, text, sizeof text);
            rc = tseg_error_set(err, TSEG_FORMAT,
                                "%s: line %ld: '%s' is not a non-negative integer segment id",
                                name, cur.line, text);
            goto done;
        }
        if (expected_faces >= 0 && n >= expected_faces) {
            rc = tseg_error_set(err, TSEG_FORMAT,
                                "%s: line %ld: more lines than the mesh's %d faces", name,
                                cur.line, (int)expected_faces);
            goto done;
        }
        ids[n++] = (int32_t)v;
    }
    if (n == 0) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: no segment ids (empty file)", name);
        goto done;
    }
    if (expected_faces >= 0 && n != expected_faces) {
        rc = tseg_error_set(err, TSEG_FORMAT,
                            "%s: line %ld: file ends after %d ids, the mesh has %d faces", name,
                            (long)n + 1, (int)n, (int)expected_faces);
        goto done;
    }
    *out_ids = ids;
    *out_n_faces = n;
    ids = NULL;
done:
    tseg_free(ids);
    return rc;
}

static int cmp_int32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

tseg_status tseg_seg_compact(const int32_t *ids, int32_t n_faces, int32_t *out_compact,
                             int32_t *out_n_segments)
{
    if (n_faces < 0 || (n_faces > 0 && (!ids || !out_compact)) || !out_n_segments)
        return TSEG_INVAL;
    *out_n_segments = 0;
    if (n_faces == 0) return TSEG_OK;
    int32_t *sorted = tseg_malloc_array((size_t)n_faces, sizeof *sorted);
    if (!sorted) return TSEG_NOMEM;
    memcpy(sorted, ids, (size_t)n_faces * sizeof *sorted);
    qsort(sorted, (size_t)n_faces, sizeof *sorted, cmp_int32);
    int32_t m = 0;
    for (int32_t i = 0; i < n_faces; i++)
        if (i == 0 || sorted[i] != sorted[m - 1]) sorted[m++] = sorted[i];
    for (int32_t i = 0; i < n_faces; i++) {
        const int32_t *hit = bsearch(&ids[i], sorted, (size_t)m, sizeof *sorted, cmp_int32);
        out_compact[i] = (int32_t)(hit - sorted);
    }
    tseg_free(sorted);
    *out_n_segments = m;
    return TSEG_OK;
}

/* ---------------------------------------------------------------- labels */

void tseg_labels_free(tseg_labels *labels)
{
    if (!labels) return;
    for (int32_t i = 0; i < labels->n_labels; i++) {
        if (labels->names) tseg_free(labels->names[i]);
        if (labels->raw_names) tseg_free(labels->raw_names[i]);
    }
    tseg_free(labels->names);
    tseg_free(labels->raw_names);
    tseg_free(labels->face_label);
    memset(labels, 0, sizeof *labels);
}

/* A (face, label) assignment as read, before the face count is known. */
typedef struct face_assign {
    int32_t face;  /* 0-based */
    int32_t label; /* index into names */
    long line;     /* line of the index list */
} face_assign;

/* What the lines of a labels file hold, before faces are assigned. */
typedef struct label_lines {
    tseg_vec names;   /* char *: canonical names, file order */
    tseg_vec raws;    /* char *: the first spelling of each */
    tseg_vec assigns; /* face_assign */
} label_lines;

static void label_lines_free(label_lines *ll)
{
    for (size_t i = 0; i < ll->names.size; i++) tseg_free(TSEG_VEC_AT(&ll->names, char *, i));
    for (size_t i = 0; i < ll->raws.size; i++) tseg_free(TSEG_VEC_AT(&ll->raws, char *, i));
    tseg_vec_free(&ll->names);
    tseg_vec_free(&ll->raws);
    tseg_vec_free(&ll->assigns);
}

/* The label index of the name line [s, e), adding it to the vocabulary of the file. */
static tseg_status add_label_name(label_lines *ll, const char *category, const char *s,
                                  const char *e, int32_t *out_label)
{
    char *raw = tseg_text_dup(s, (size_t)(e - s));
    if (!raw) return TSEG_NOMEM;
    const char *canon = tseg_label_canonical(category, raw);
    for (size_t i = 0; i < ll->names.size; i++) {
        if (!strcmp(TSEG_VEC_AT(&ll->names, char *, i), canon)) {
            *out_label = (int32_t)i;
            tseg_free(raw);
            return TSEG_OK;
        }
    }
    char *canon_copy = tseg_strdup(canon);
    if (!canon_copy || tseg_vec_push(&ll->names, &canon_copy) != TSEG_OK) {
        tseg_free(canon_copy);
        tseg_free(raw);
        return TSEG_NOMEM;
    }
    if (tseg_vec_push(&ll->raws, &raw) != TSEG_OK) {
        tseg_free(raw);
        return TSEG_NOMEM;
    }
    *out_label = (int32_t)(ll->names.size - 1);
    return TSEG_OK;
}

/* The face indices of label `label` on the index line [s, e) (line number `line`). */
static tseg_status read_index_line(const char *name, const char *s, const char *e, long line,
                                   int32_t label, const char *label_name, int32_t n_faces,
                                   label_lines *ll, tseg_error *err)
{
    const char *p = s;
    for (;;) {
        while (p < e && tseg_text_is_blank(*p)) p++;
        if (p == e) return TSEG_OK;
        int64_t v = 0;
        const char *num = p;
        int ok = tseg_text_parse_uint(&p, e, &v);
        if (ok == 1 && p < e && !tseg_text_is_blank(*p)) ok = 0;
        if (ok != 1) {
            const char *q = num;
            while (q < e && !tseg_text_is_blank(*q)) q++;
            char text[40];
            tseg_text_excerpt(num, q, text, sizeof text);
            return tseg_error_set(err, TSEG_FORMAT,
                                  "%s: line %ld: label '%s': '%s' is not a face index", name,
                                  line, label_name, text);
        }
        if (v < 1 || (n_faces > 0 && v > n_faces))
            return tseg_error_set(err, TSEG_FORMAT,
                                  "%s: line %ld: label '%s': face %lld is outside 1..%d", name,
                                  line, label_name, (long long)v,
                                  n_faces > 0 ? (int)n_faces : INT32_MAX);
        face_assign fa = {(int32_t)(v - 1), label, line};
        if (tseg_vec_push(&ll->assigns, &fa) != TSEG_OK)
            return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", name);
    }
}

/* Read the (name line, index line) pairs of a labels file into ll. */
static tseg_status read_label_lines(const char *name, const char *data, size_t size,
                                    const char *category, int32_t n_faces, label_lines *ll,
                                    tseg_error *err)
{
    tseg_text_lines cur = {data, size, 0, 0};
    const char *s, *e;
    while (tseg_text_next_line(&cur, &s, &e)) {
        /* A name line. */
        while (s < e && tseg_text_is_blank(*s)) s++;
        while (e > s && tseg_text_is_blank(e[-1])) e--;
        if (s == e) {
            long at = cur.line;
            if (tseg_text_rest_is_empty(&cur)) break;
            return tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: empty label name", name, at);
        }
        long name_line = cur.line;
        int32_t label = -1;
        if (add_label_name(ll, category, s, e, &label) != TSEG_OK)
            return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", name);
        const char *label_name = TSEG_VEC_AT(&ll->names, char *, (size_t)label);

        /* Its index line. */
        if (!tseg_text_next_line(&cur, &s, &e))
            return tseg_error_set(err, TSEG_FORMAT,
                                  "%s: line %ld: label '%s' has no line of face indices", name,
                                  name_line, label_name);
        tseg_status rc =
            read_index_line(name, s, e, cur.line, label, label_name, n_faces, ll, err);
        if (rc != TSEG_OK) return rc;
    }
    if (ll->names.size == 0)
        return tseg_error_set(err, TSEG_FORMAT, "%s: no labels (empty file)", name);
    return TSEG_OK;
}

/* Give every face its label: face_label [nf] (owned), each face exactly once. */
static tseg_status assign_faces(const char *name, int32_t nf, const label_lines *ll,
                                int32_t *face_label, tseg_error *err)
{
    int32_t *first_line_of_face = tseg_malloc_array((size_t)nf, sizeof *first_line_of_face);
    if (!first_line_of_face) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", name);
    tseg_status rc = TSEG_OK;
    for (int32_t f = 0; f < nf; f++) face_label[f] = -1;
    for (size_t i = 0; i < ll->assigns.size; i++) {
        face_assign fa = TSEG_VEC_AT(&ll->assigns, face_assign, i);
        if (face_label[fa.face] >= 0) {
            int32_t other = face_label[fa.face];
            rc = tseg_error_set(err, TSEG_FORMAT,
                                "%s: line %ld: label '%s': face %d is listed twice (also under "
                                "'%s', line %d)",
                                name, fa.line, TSEG_VEC_AT(&ll->names, char *, (size_t)fa.label),
                                (int)fa.face + 1, TSEG_VEC_AT(&ll->names, char *, (size_t)other),
                                (int)first_line_of_face[fa.face]);
            goto done;
        }
        face_label[fa.face] = fa.label;
        first_line_of_face[fa.face] = (int32_t)(fa.line > INT32_MAX ? INT32_MAX : fa.line);
    }
    int32_t n_missing = 0, first_missing = -1;
    for (int32_t f = 0; f < nf; f++) {
        if (face_label[f] < 0) {
            if (first_missing < 0) first_missing = f;
            n_missing++;
        }
    }
    if (n_missing)
        rc = tseg_error_set(err, TSEG_FORMAT,
                            "%s: %d of %d faces carry no label (first: face %d); every face "
                            "needs exactly one",
                            name, (int)n_missing, (int)nf, (int)first_missing + 1);
done:
    tseg_free(first_line_of_face);
    return rc;
}

tseg_status tseg_labels_parse(const char *name, const char *data, size_t size,
                              const char *category, int32_t n_faces, tseg_labels *out,
                              tseg_error *err)
{
    tseg_labels res;
    memset(&res, 0, sizeof res);
    label_lines ll;
    tseg_vec_init(&ll.assigns, sizeof(face_assign));
    tseg_vec_init(&ll.names, sizeof(char *));
    tseg_vec_init(&ll.raws, sizeof(char *));

    if (!name) name = "(labels)";
    if (!out || (!data && size) || n_faces == 0 || n_faces < -1)
        return tseg_error_set(err, TSEG_INVAL, "%s: tseg_labels_parse: bad argument", name);
    memset(out, 0, sizeof *out);

    tseg_status rc = read_label_lines(name, data, size, category, n_faces, &ll, err);
    if (rc != TSEG_OK) goto done;
    int32_t nf = n_faces;
    if (nf < 0) {
        nf = 0;
        for (size_t i = 0; i < ll.assigns.size; i++) {
            int32_t f = TSEG_VEC_AT(&ll.assigns, face_assign, i).face;
            if (f + 1 > nf) nf = f + 1;
        }
        if (nf == 0) {
            rc = tseg_error_set(err, TSEG_FORMAT, "%s: no face indices at all", name);
            goto done;
        }
        /* Every face 1..nf must be listed once: with fewer indices than nf some face is left
           out, and the check before allocating keeps a huge index from costing its size. */
        if ((size_t)nf > ll.assigns.size) {
            rc = tseg_error_set(err, TSEG_FORMAT,
                                "%s: face %d is listed but only %zu face indices are, so faces "
                                "carry no label; every face needs exactly one",
                                name, (int)nf, ll.assigns.size);
            goto done;
        }
    }
    res.face_label = tseg_malloc_array((size_t)nf, sizeof *res.face_label);
    if (!res.face_label) {
        rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", name);
        goto done;
    }
    rc = assign_faces(name, nf, &ll, res.face_label, err);
    if (rc != TSEG_OK) goto done;

    res.n_faces = nf;
    res.n_labels = (int32_t)ll.names.size;
    res.names = tseg_vec_release(&ll.names);
    res.raw_names = tseg_vec_release(&ll.raws);
    *out = res;
    memset(&res, 0, sizeof res);
done:
    label_lines_free(&ll);
    tseg_labels_free(&res);
    return rc;
}
