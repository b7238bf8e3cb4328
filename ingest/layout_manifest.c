/*
 * layout_manifest.c - the TSV manifest layout: parsing a manifest into pending models and a
 * path -> slot map, placing the entries it lists, and buffering entries that come before an
 * in-archive manifest.
 *
 * Manifest keys are normalised paths ("." and empty components dropped, ".." resolved and
 * never above the root), so "a/./b.off" and "a/b.off" name the same file.
 */
#include "layout_int.h"

#include <stdio.h>
#include <string.h>

/* Store an entry (or an early-buffered one) that the manifest lists. data may be NULL. */
static tseg_status place_manifest_file(state *st, const char *name, unsigned char **data,
                                       size_t size, const tseg_source_entry *entry,
                                       tseg_error *err)
{
    int32_t s = tseg_layout_int_map_get(&st->slot_of_path, name);
    if (s < 0) {
        tseg_layout_int_skip_entry(st, name);
        return TSEG_OK;
    }
    slot *sl = &TSEG_VEC_AT(&st->slots, slot, (size_t)s);
    pending *p = tseg_layout_int_pending_at(st, sl->model);
    if (sl->seen || p->delivered) {
        tseg_layout_int_count_duplicate(st, name);
        return TSEG_OK;
    }
    tseg_file *f = sl->role == ROLE_MESH     ? &p->model.mesh
                   : sl->role == ROLE_LABELS ? &p->model.labels
                                             : &TSEG_VEC_AT(&p->segs, tseg_file, (size_t)sl->index);
    int load = sl->role == ROLE_MESH     ? st->params->load_mesh
               : sl->role == ROLE_LABELS ? st->params->load_labels
                                         : st->params->load_segs;
    tseg_status rc;
    if (entry) {
        rc = tseg_layout_int_take_entry(st, entry, load, f, err);
        if (rc != TSEG_OK) return rc;
    } else {
        f->name = tseg_strdup(name);
        if (!f->name) return tseg_layout_int_nomem(st, err);
        if (load && data) {
            f->data = *data;
            f->size = size;
            *data = NULL;
        }
    }
    sl->seen = 1;
    p->n_seen++;
    if (tseg_layout_int_is_complete(st, p)) return tseg_layout_int_deliver(st, sl->model, err);
    return TSEG_OK;
}

/*
 * Normalise base + rel into an entry name: drop "." and empty components, resolve "..".
 * Returns NULL on allocation failure; *out_escapes is set when ".." leaves the root.
 */
static char *normalise_path(const char *base, const char *rel, size_t rel_len, int *out_escapes)
{
    size_t cap = strlen(base) + rel_len + 2;
    char *joined = tseg_malloc(cap);
    char *out = tseg_malloc(cap);
    *out_escapes = 0;
    if (!joined || !out) {
        tseg_free(joined);
        tseg_free(out);
        return NULL;
    }
    snprintf(joined, cap, "%s%.*s", base, (int)rel_len, rel);
    size_t n = 0;
    const char *p = joined, *s;
    size_t len;
    while (tseg_layout_int_next_component(&p, &s, &len)) {
        if (len == 1 && s[0] == '.') continue;
        if (len == 2 && s[0] == '.' && s[1] == '.') {
            if (n == 0) {
                *out_escapes = 1;
                continue;
            }
            while (n > 0 && out[n - 1] != '/') n--;
            if (n > 0) n--; /* the slash */
            continue;
        }
        if (n) out[n++] = '/';
        memcpy(out + n, s, len);
        n += len;
    }
    out[n] = 0;
    tseg_free(joined);
    return out;
}

static tseg_status add_slot(state *st, const char *manifest_name, long line, char *path,
                            int32_t model, role r, int32_t index, tseg_error *err)
{
    if (tseg_layout_int_map_get(&st->slot_of_path, path) >= 0)
        return tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: '%s' is listed twice",
                              manifest_name, line, path);
    slot s = {model, r, index, 0};
    if (tseg_vec_push(&st->slots, &s) != TSEG_OK) return tseg_layout_int_nomem(st, err);
    if (tseg_layout_int_map_put(&st->slot_of_path, path, (int32_t)(st->slots.size - 1)) != TSEG_OK)
        return tseg_layout_int_nomem(st, err);
    return TSEG_OK;
}

#define MAX_FIELDS 256

/* The TAB-separated fields of one manifest line. */
typedef struct manifest_fields {
    int n;
    const char *text[MAX_FIELDS];
    size_t len[MAX_FIELDS];
} manifest_fields;

/* Split [s, e) on TAB, trimming spaces around each field; trailing empty fields are dropped
   (down to two). */
static tseg_status split_fields(const char *manifest_name, long line, const char *s,
                                const char *e, manifest_fields *out, tseg_error *err)
{
    int nf = 0;
    const char *q = s;
    for (;;) {
        const char *tab = memchr(q, '\t', (size_t)(e - q));
        const char *fe = tab ? tab : e;
        if (nf == MAX_FIELDS)
            return tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: more than 256 fields",
                                  manifest_name, line);
        const char *fs = q;
        while (fs < fe && *fs == ' ') fs++;
        const char *fe2 = fe;
        while (fe2 > fs && fe2[-1] == ' ') fe2--;
        out->text[nf] = fs;
        out->len[nf] = (size_t)(fe2 - fs);
        nf++;
        if (!tab) break;
        q = tab + 1;
    }
    while (nf > 2 && out->len[nf - 1] == 0) nf--;
    out->n = nf;
    return TSEG_OK;
}

/* One listed file of model idx: a human segmentation (ending in .seg) or its labels file. */
static tseg_status add_listed_file(state *st, const char *manifest_name, long line,
                                   const char *base, int32_t idx, const char *field,
                                   size_t field_len, int *have_labels, tseg_error *err)
{
    int escapes = 0;
    char *path = normalise_path(base, field, field_len, &escapes);
    if (!path) return tseg_layout_int_nomem(st, err);
    tseg_status rc = TSEG_OK;
    if (escapes || !*path) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: path '%.*s' leaves the root",
                            manifest_name, line, (int)field_len, field);
    } else if (tseg_layout_int_ends_with_ci(path, strlen(path), ".seg")) {
        pending *pd = tseg_layout_int_pending_at(st, idx);
        tseg_file empty = {0};
        int32_t k = (int32_t)pd->segs.size;
        if (tseg_vec_push(&pd->segs, &empty) != TSEG_OK ||
            tseg_vec_push(&pd->seg_k, &k) != TSEG_OK)
            rc = tseg_layout_int_nomem(st, err);
        else
            rc = add_slot(st, manifest_name, line, path, idx, ROLE_SEG, k, err);
    } else if (*have_labels) {
        rc = tseg_error_set(err, TSEG_FORMAT,
                            "%s: line %ld: '%s': a second labels file (files not ending in "
                            ".seg are labels files; at most one)",
                            manifest_name, line, path);
    } else {
        *have_labels = 1;
        rc = add_slot(st, manifest_name, line, path, idx, ROLE_LABELS, 0, err);
    }
    tseg_free(path);
    return rc;
}

/* One model line [s, e): its pending record, the mesh slot and a slot per listed file. */
static tseg_status manifest_line(state *st, const char *manifest_name, long line,
                                 const char *s, const char *e, const char *base,
                                 tseg_error *err)
{
    manifest_fields fields;
    tseg_status rc = split_fields(manifest_name, line, s, e, &fields, err);
    if (rc != TSEG_OK) return rc;
    const char *const *field = fields.text;
    const size_t *flen = fields.len;
    if (fields.n < 2 || flen[0] == 0)
        return tseg_error_set(err, TSEG_FORMAT,
                              "%s: line %ld: expected '<mesh path> TAB <category> [TAB "
                              "<file>]...'",
                              manifest_name, line);
    int escapes = 0;
    char *path = normalise_path(base, field[0], flen[0], &escapes);
    if (!path) return tseg_layout_int_nomem(st, err);
    int32_t idx = -1;
    if (escapes || !*path) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: mesh path '%.*s' leaves the root",
                            manifest_name, line, (int)flen[0], field[0]);
    } else if (tseg_layout_int_map_get(&st->keys, path) >= 0) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: mesh '%s' is listed twice",
                            manifest_name, line, path);
    } else {
        int created;
        rc = tseg_layout_int_get_pending(st, path, strlen(path), &idx, &created, err);
    }
    if (rc == TSEG_OK) {
        /* Name = the mesh file's stem. */
        const char *stem = tseg_layout_int_base_name(path);
        const char *dot = strrchr(stem, '.');
        size_t stem_len = dot && dot != stem ? (size_t)(dot - stem) : strlen(stem);
        int unknown = flen[1] == 0 || (flen[1] == 1 && field[1][0] == '-');
        rc = tseg_layout_int_set_identity(st, tseg_layout_int_pending_at(st, idx), stem,
                                          stem_len, unknown ? NULL : field[1], flen[1], err);
        if (rc == TSEG_OK) rc = add_slot(st, manifest_name, line, path, idx, ROLE_MESH, 0, err);
    }
    tseg_free(path);
    if (rc != TSEG_OK) return rc;
    int n_listed = 1, have_labels = 0;
    for (int f = 2; f < fields.n && rc == TSEG_OK; f++) {
        if (flen[f] == 0) {
            rc = tseg_error_set(err, TSEG_FORMAT, "%s: line %ld: empty field %d", manifest_name,
                                line, f + 1);
            break;
        }
        rc = add_listed_file(st, manifest_name, line, base, idx, field[f], flen[f],
                             &have_labels, err);
        if (rc == TSEG_OK) n_listed++;
    }
    tseg_layout_int_pending_at(st, idx)->n_expected = n_listed;
    return rc;
}

tseg_status tseg_layout_int_parse_manifest(state *st, const char *manifest_name,
                                           const char *text, size_t size, const char *base,
                                           tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_text_lines cur = {text, size, 0, 0};
    const char *s, *e;
    while (rc == TSEG_OK && tseg_text_next_line(&cur, &s, &e)) {
        const char *t = s;
        while (t < e && (*t == ' ' || *t == '\t')) t++;
        if (t == e || *t == '#') continue;
        rc = manifest_line(st, manifest_name, cur.line, s, e, base, err);
    }
    return rc;
}

/* Parse the manifest found inside the source (entry `name`, contents text). */
tseg_status tseg_layout_int_manifest_from_source(state *st, const char *name,
                                                 const unsigned char *text, size_t size,
                                                 tseg_error *err)
{
    const char *slash = strrchr(name, '/');
    size_t base_len = slash ? (size_t)(slash - name) + 1 : 0;
    char *base = tseg_text_dup(name, base_len);
    if (!base) return tseg_layout_int_nomem(st, err);
    char shown[TSEG_ERROR_MSG_SIZE / 2];
    snprintf(shown, sizeof shown, "%s: %s", tseg_source_path(st->src), name);
    tseg_status rc = tseg_layout_int_parse_manifest(st, shown, (const char *)text, size, base, err);
    if (rc == TSEG_OK) {
        size_t n = base_len < sizeof st->sum.root ? base_len : sizeof st->sum.root - 1;
        memcpy(st->sum.root, name, n);
        st->sum.root[n] = 0;
    }
    tseg_free(base);
    st->manifest_ready = rc == TSEG_OK;
    if (rc == TSEG_OK) {
        st->manifest_entry = tseg_strdup(name);
        if (!st->manifest_entry) rc = tseg_layout_int_nomem(st, err);
    }
    return rc;
}

/* Replay the entries buffered before the in-archive manifest. */
static tseg_status replay_early(state *st, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    for (size_t i = 0; i < st->early.size && rc == TSEG_OK; i++) {
        early_entry *e = &TSEG_VEC_AT(&st->early, early_entry, i);
        rc = place_manifest_file(st, e->name, &e->data, e->size, NULL, err);
    }
    for (size_t i = 0; i < st->early.size; i++) {
        early_entry *e = &TSEG_VEC_AT(&st->early, early_entry, i);
        tseg_free(e->name);
        tseg_free(e->data);
    }
    st->early.size = 0;
    return rc;
}

tseg_status tseg_layout_int_handle_manifest(state *st, const tseg_source_entry *entry,
                                            tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    if (!st->manifest_ready) {
        if (tseg_layout_int_is_manifest(entry->name)) {
            unsigned char *text = NULL;
            size_t size = 0;
            rc = tseg_source_read(st->src, &text, &size, err);
            if (rc == TSEG_FORMAT || rc == TSEG_IO) st->read_failed = 1;
            if (rc != TSEG_OK) return rc;
            rc = tseg_layout_int_manifest_from_source(st, entry->name, text, size, err);
            tseg_free(text);
            if (rc != TSEG_OK) return rc;
            return replay_early(st, err);
        }
        /* Not known yet whether the manifest lists this file: keep it. */
        early_entry e = {tseg_strdup(entry->name), NULL, 0};
        if (!e.name) return tseg_layout_int_nomem(st, err);
        rc = tseg_source_read(st->src, &e.data, &e.size, err);
        if (rc == TSEG_FORMAT || rc == TSEG_IO) st->read_failed = 1;
        if (rc == TSEG_OK && tseg_vec_push(&st->early, &e) != TSEG_OK)
            rc = tseg_layout_int_nomem(st, err);
        if (rc != TSEG_OK) {
            tseg_free(e.name);
            tseg_free(e.data);
        }
        return rc;
    }
    if (st->manifest_entry && !strcmp(entry->name, st->manifest_entry)) return TSEG_OK;
    return place_manifest_file(st, entry->name, NULL, 0, entry, err);
}
