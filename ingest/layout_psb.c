/*
 * layout_psb.c - the PSB distribution and the labeled PSB: entry handling of both, and the
 * PSB's category table read from its data/README.txt.
 *
 * PSB models are delivered at the end of the pass (nothing says how many .seg files a model
 * has); a labeled model as soon as its mesh and its labels file have both been seen.
 *
 * References: Chen et al. 2009 (PSB data/README.txt: categories and the Spring exclusion);
 * Kalogerakis et al. 2010 (labeled PSB layout).
 */
#include "layout_int.h"

#include <ctype.h>
#include <string.h>

/* ---------------------------------------------------------------- PSB categories */

tseg_status tseg_layout_int_parse_readme(state *st, const char *text, size_t size,
                                         tseg_error *err)
{
    tseg_text_lines cur = {text, size, 0, 0};
    const char *q, *e;
    while (tseg_text_next_line(&cur, &q, &e)) {
        while (q < e && (*q == ' ' || *q == '\t')) q++;
        int paren = 0;
        if (q < e && *q == '(') {
            paren = 1;
            q++;
        }
        while (q < e && *q == ' ') q++;
        const char *a = q;
        while (q < e && isdigit((unsigned char)*q)) q++;
        long first = tseg_layout_int_id_of(a, (size_t)(q - a));
        while (q < e && *q == ' ') q++;
        if (first < 0 || q >= e || *q != '-') continue;
        q++;
        while (q < e && *q == ' ') q++;
        const char *b = q;
        while (q < e && isdigit((unsigned char)*q)) q++;
        long last = tseg_layout_int_id_of(b, (size_t)(q - b));
        while (q < e && *q == ' ') q++;
        if (last < first) continue;
        if (paren) {
            if (q >= e || *q != ')') continue;
            q++;
        }
        while (q < e && (*q == ' ' || *q == '\t')) q++;
        const char *w = q;
        while (q < e && isalpha((unsigned char)*q)) q++;
        if (q == w) continue;
        category_range r = {first, last, tseg_text_dup(w, (size_t)(q - w)), paren};
        if (!r.name) return tseg_layout_int_nomem(st, err);
        const char *canon = tseg_category_canonical(r.name);
        if (canon != r.name) {
            char *c = tseg_strdup(canon);
            tseg_free(r.name);
            r.name = c;
            if (!r.name) return tseg_layout_int_nomem(st, err);
        }
        if (tseg_vec_push(&st->ranges, &r) != TSEG_OK) {
            tseg_free(r.name);
            return tseg_layout_int_nomem(st, err);
        }
    }
    return TSEG_OK;
}

const char *tseg_layout_int_psb_category(const state *st, long id, int *out_excluded)
{
    *out_excluded = 0;
    if (st->ranges.size) {
        for (size_t i = 0; i < st->ranges.size; i++) {
            const category_range *r = &TSEG_VEC_AT(&st->ranges, category_range, i);
            if (id >= r->first && id <= r->last) {
                *out_excluded = r->excluded;
                return r->name;
            }
        }
        return NULL;
    }
    return tseg_psb_category_of_id(id, out_excluded);
}

/* ---------------------------------------------------------------- entry handling */

static int root_matches(state *st, const char *name, size_t root_len)
{
    if (!st->locked) return 1;
    return root_len == st->root_len && !strncmp(name, st->root, root_len);
}

static void lock_root(state *st, const char *name, size_t root_len)
{
    if (st->locked) return;
    if (root_len >= sizeof st->root) root_len = sizeof st->root - 1;
    memcpy(st->root, name, root_len);
    st->root[root_len] = 0;
    st->root_len = root_len;
    st->locked = 1;
    memcpy(st->sum.root, st->root, root_len + 1);
}

tseg_status tseg_layout_int_handle_psb(state *st, const tseg_source_entry *entry, tseg_error *err)
{
    match m;
    if (!tseg_layout_int_classify_psb(entry->name, &m) ||
        !root_matches(st, entry->name, m.root_len)) {
        tseg_layout_int_skip_entry(st, entry->name);
        return TSEG_OK;
    }
    lock_root(st, entry->name, m.root_len);
    tseg_status rc = TSEG_OK;
    if (m.role == ROLE_README) {
        if (st->sum.categories_from_readme) {
            tseg_layout_int_count_duplicate(st, entry->name);
            return TSEG_OK;
        }
        unsigned char *text = NULL;
        size_t size = 0;
        if (st->is_archive)
            rc = tseg_source_read(st->src, &text, &size, err);
        else
            rc = tseg_source_read_file(st->src, entry->name, &text, &size, err);
        if (rc == TSEG_FORMAT || rc == TSEG_IO) st->read_failed = 1;
        if (rc != TSEG_OK) return rc;
        rc = tseg_layout_int_parse_readme(st, (const char *)text, size, err);
        tseg_free(text);
        if (rc == TSEG_OK && st->ranges.size) st->sum.categories_from_readme = 1;
        return rc;
    }
    int32_t idx;
    int created;
    rc = tseg_layout_int_get_pending(st, m.key, m.key_len, &idx, &created, err);
    if (rc != TSEG_OK) return rc;
    pending *p = tseg_layout_int_pending_at(st, idx);
    rc = tseg_layout_int_set_identity(st, p, m.key, m.key_len, NULL, 0, err);
    if (rc != TSEG_OK) return rc;
    if (p->delivered) {
        tseg_layout_int_count_duplicate(st, entry->name);
        return TSEG_OK;
    }
    if (m.role == ROLE_MESH) {
        if (p->model.mesh.name) {
            tseg_layout_int_count_duplicate(st, entry->name);
            return TSEG_OK;
        }
        return tseg_layout_int_take_entry(st, entry, st->params->load_mesh, &p->model.mesh, err);
    }
    /* ROLE_SEG */
    for (size_t i = 0; i < p->seg_k.size; i++) {
        if (TSEG_VEC_AT(&p->seg_k, int32_t, i) == (int32_t)m.k) {
            tseg_layout_int_count_duplicate(st, entry->name);
            return TSEG_OK;
        }
    }
    tseg_file f = {0};
    rc = tseg_layout_int_take_entry(st, entry, st->params->load_segs, &f, err);
    if (rc != TSEG_OK) return rc;
    int32_t k = (int32_t)m.k;
    p = tseg_layout_int_pending_at(st, idx);
    if (tseg_vec_push(&p->segs, &f) != TSEG_OK) {
        tseg_layout_int_file_free(&f);
        return tseg_layout_int_nomem(st, err);
    }
    if (tseg_vec_push(&p->seg_k, &k) != TSEG_OK) {
        p->segs.size--;
        tseg_layout_int_file_free(&f);
        return tseg_layout_int_nomem(st, err);
    }
    return TSEG_OK;
}

tseg_status tseg_layout_int_handle_labeled(state *st, const tseg_source_entry *entry,
                                           tseg_error *err)
{
    match m;
    if (!tseg_layout_int_classify_labeled(entry->name, &m) ||
        !root_matches(st, entry->name, m.root_len)) {
        tseg_layout_int_skip_entry(st, entry->name);
        return TSEG_OK;
    }
    lock_root(st, entry->name, m.root_len);
    int32_t idx;
    int created;
    tseg_status rc = tseg_layout_int_get_pending(st, m.key, m.key_len, &idx, &created, err);
    if (rc != TSEG_OK) return rc;
    pending *p = tseg_layout_int_pending_at(st, idx);
    const char *stem = tseg_layout_int_base_name(entry->name);
    size_t stem_len = m.key_len - (size_t)(stem - entry->name);
    rc = tseg_layout_int_set_identity(st, p, stem, stem_len, m.category, m.category_len, err);
    if (rc != TSEG_OK) return rc;
    tseg_file *target = m.role == ROLE_MESH ? &p->model.mesh : &p->model.labels;
    if (p->delivered || target->name) {
        tseg_layout_int_count_duplicate(st, entry->name);
        return TSEG_OK;
    }
    int load = m.role == ROLE_MESH ? st->params->load_mesh : st->params->load_labels;
    rc = tseg_layout_int_take_entry(st, entry, load, target, err);
    if (rc != TSEG_OK) return rc;
    if (tseg_layout_int_is_complete(st, p)) return tseg_layout_int_deliver(st, idx, err);
    return TSEG_OK;
}
