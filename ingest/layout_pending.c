/*
 * layout_pending.c - the pass state of a layout: pending models keyed by name, the files
 * taken from entries, and delivery of complete models to the caller's callback.
 *
 * Invariants: `pending` holds every model seen so far, delivered or not (a delivered record
 * keeps only its key, so a late duplicate entry is recognised); `keys` maps a model key to its
 * index in `pending`.
 */
#include "layout_int.h"

#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- string -> index map */

static size_t strmap_slot(const strmap *m, const char *key)
{
    size_t h = (size_t)tseg_hash_bytes(TSEG_HASH_INIT, key, strlen(key));
    size_t i = h & (m->cap - 1);
    while (m->keys[i] && strcmp(m->keys[i], key) != 0) i = (i + 1) & (m->cap - 1);
    return i;
}

int32_t tseg_layout_int_map_get(const strmap *m, const char *key)
{
    if (!m->cap) return -1;
    size_t i = strmap_slot(m, key);
    return m->keys[i] ? m->vals[i] : -1;
}

tseg_status tseg_layout_int_map_put(strmap *m, const char *key, int32_t val)
{
    if ((m->n + 1) * 2 > m->cap) {
        size_t cap = m->cap ? m->cap * 2 : 64;
        strmap bigger = {tseg_calloc(cap, sizeof(char *)), tseg_calloc(cap, sizeof(int32_t)),
                         cap, m->n};
        if (!bigger.keys || !bigger.vals) {
            tseg_free(bigger.keys);
            tseg_free(bigger.vals);
            return TSEG_NOMEM;
        }
        for (size_t i = 0; i < m->cap; i++) {
            if (!m->keys[i]) continue;
            size_t j = strmap_slot(&bigger, m->keys[i]);
            bigger.keys[j] = m->keys[i];
            bigger.vals[j] = m->vals[i];
        }
        tseg_free(m->keys);
        tseg_free(m->vals);
        *m = bigger;
    }
    size_t i = strmap_slot(m, key);
    if (m->keys[i]) {
        m->vals[i] = val;
        return TSEG_OK;
    }
    char *copy = tseg_strdup(key);
    if (!copy) return TSEG_NOMEM;
    m->keys[i] = copy;
    m->vals[i] = val;
    m->n++;
    return TSEG_OK;
}

void tseg_layout_int_map_free(strmap *m)
{
    for (size_t i = 0; i < m->cap; i++) tseg_free(m->keys[i]);
    tseg_free(m->keys);
    tseg_free(m->vals);
    memset(m, 0, sizeof *m);
}

/* ---------------------------------------------------------------- pass state */

void tseg_layout_int_state_free(state *st)
{
    for (size_t i = 0; i < st->pending.size; i++) {
        pending *p = &TSEG_VEC_AT(&st->pending, pending, i);
        tseg_model_free(&p->model);
        for (size_t j = 0; j < p->segs.size; j++)
            tseg_layout_int_file_free(&TSEG_VEC_AT(&p->segs, tseg_file, j));
        tseg_vec_free(&p->segs);
        tseg_vec_free(&p->seg_k);
    }
    tseg_vec_free(&st->pending);
    tseg_layout_int_map_free(&st->keys);
    tseg_layout_int_map_free(&st->slot_of_path);
    tseg_vec_free(&st->slots);
    tseg_free(st->manifest_entry);
    for (size_t i = 0; i < st->early.size; i++) {
        early_entry *e = &TSEG_VEC_AT(&st->early, early_entry, i);
        tseg_free(e->name);
        tseg_free(e->data);
    }
    tseg_vec_free(&st->early);
    for (size_t i = 0; i < st->ranges.size; i++)
        tseg_free(TSEG_VEC_AT(&st->ranges, category_range, i).name);
    tseg_vec_free(&st->ranges);
}

tseg_status tseg_layout_int_nomem(state *st, tseg_error *err)
{
    return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory",
                          st->src ? tseg_source_path(st->src) : "collection layout");
}

/* Find or create the pending record for key; *out_index receives its index. */
tseg_status tseg_layout_int_get_pending(state *st, const char *key, size_t key_len,
                                        int32_t *out_index, int *out_created, tseg_error *err)
{
    char *k = tseg_text_dup(key, key_len);
    if (!k) return tseg_layout_int_nomem(st, err);
    int32_t idx = tseg_layout_int_map_get(&st->keys, k);
    *out_created = 0;
    if (idx < 0) {
        if (st->pending.size >= INT32_MAX) {
            tseg_free(k);
            return tseg_error_set(err, TSEG_FORMAT, "%s: too many models",
                                  tseg_source_path(st->src));
        }
        pending p;
        memset(&p, 0, sizeof p);
        tseg_vec_init(&p.segs, sizeof(tseg_file));
        tseg_vec_init(&p.seg_k, sizeof(int32_t));
        p.model.id = -1;
        idx = (int32_t)st->pending.size;
        if (tseg_vec_push(&st->pending, &p) != TSEG_OK ||
            tseg_layout_int_map_put(&st->keys, k, idx) != TSEG_OK) {
            if (st->pending.size > (size_t)idx) st->pending.size = (size_t)idx;
            tseg_free(k);
            return tseg_layout_int_nomem(st, err);
        }
        *out_created = 1;
    }
    tseg_free(k);
    *out_index = idx;
    return TSEG_OK;
}

pending *tseg_layout_int_pending_at(state *st, int32_t idx)
{
    return &TSEG_VEC_AT(&st->pending, pending, (size_t)idx);
}

/* Name the file after the current entry and, for archives, read it when load is set. */
tseg_status tseg_layout_int_take_entry(state *st, const tseg_source_entry *entry, int load,
                              tseg_file *out, tseg_error *err)
{
    out->name = tseg_strdup(entry->name);
    if (!out->name) return tseg_layout_int_nomem(st, err);
    if (st->is_archive && load) {
        tseg_status rc = tseg_source_read(st->src, &out->data, &out->size, err);
        if (rc != TSEG_OK) {
            if (rc == TSEG_FORMAT || rc == TSEG_IO) st->read_failed = 1;
            tseg_free(out->name);
            out->name = NULL;
            return rc;
        }
    }
    return TSEG_OK;
}

void tseg_layout_int_count_duplicate(state *st, const char *name)
{
    st->sum.n_duplicates++;
    tseg_report_log(st->rep, TSEG_LOG_WARN, "%s: '%s' repeats a file already seen; ignored",
                    tseg_source_path(st->src), name);
}

/* ---------------------------------------------------------------- delivery */

typedef struct seg_order {
    int32_t k;
    tseg_file file;
} seg_order;

static int cmp_seg_order(const void *a, const void *b)
{
    const seg_order *x = a, *y = b;
    if (x->k != y->k) return (x->k > y->k) - (x->k < y->k);
    return strcmp(x->file.name, y->file.name);
}

static tseg_status load_from_folder(state *st, tseg_file *f, int load, tseg_error *err)
{
    if (!load || !f->name || f->data) return TSEG_OK;
    return tseg_source_read_file(st->src, f->name, &f->data, &f->size, err);
}

/* Hand pending[idx] to the callback (or drop it when incomplete / excluded). */
tseg_status tseg_layout_int_deliver(state *st, int32_t idx, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    pending *p = tseg_layout_int_pending_at(st, idx);
    tseg_model model = p->model;
    memset(&p->model, 0, sizeof p->model);
    p->delivered = 1;
    seg_order *order = NULL;
    size_t n_segs = p->segs.size;
    tseg_file *segs = tseg_vec_release(&p->segs);
    int32_t *ks = tseg_vec_release(&p->seg_k);
    const char *path = tseg_source_path(st->src);

    if (st->kind == TSEG_LAYOUT_PSB) {
        int excluded = 0;
        const char *cat =
            model.id >= 0 ? tseg_layout_int_psb_category(st, model.id, &excluded) : NULL;
        if (excluded && !st->params->include_excluded) {
            st->sum.n_excluded++;
            tseg_report_log(st->rep, TSEG_LOG_INFO,
                            "%s: model %s is in the excluded category %s; skipped", path,
                            model.name, cat);
            goto done;
        }
        if (cat) {
            model.category = tseg_strdup(cat);
            if (!model.category) {
                rc = tseg_layout_int_nomem(st, err);
                goto done;
            }
        }
    }
    /* Manifest: drop listed files that never appeared (keep the order of the rest). */
    size_t kept = 0;
    for (size_t i = 0; i < n_segs; i++) {
        if (!segs[i].name) continue;
        segs[kept] = segs[i];
        ks[kept] = st->kind == TSEG_LAYOUT_PSB ? ks[i] : (int32_t)kept;
        kept++;
    }
    if (kept < n_segs)
        tseg_report_log(st->rep, TSEG_LOG_WARN,
                        "%s: model %s: %zu listed segmentation file(s) not found", path,
                        model.name, n_segs - kept);
    n_segs = kept;
    if (!model.mesh.name) {
        st->sum.n_incomplete++;
        tseg_report_log(st->rep, TSEG_LOG_WARN, "%s: model %s has no mesh entry; skipped",
                        path, model.name);
        goto done;
    }
    if (st->kind == TSEG_LAYOUT_PSB && n_segs > 1) {
        order = tseg_malloc_array(n_segs, sizeof *order);
        if (!order) {
            rc = tseg_layout_int_nomem(st, err);
            goto done;
        }
        for (size_t i = 0; i < n_segs; i++) {
            order[i].k = ks[i];
            order[i].file = segs[i];
        }
        qsort(order, n_segs, sizeof *order, cmp_seg_order);
        for (size_t i = 0; i < n_segs; i++) {
            ks[i] = order[i].k;
            segs[i] = order[i].file;
        }
    }
    model.n_segs = (int32_t)n_segs;
    model.segs = segs;
    model.seg_k = ks;
    segs = NULL;
    ks = NULL;
    n_segs = 0;
    if (!model.category) st->sum.n_uncategorized++;
    if (!st->is_archive) {
        rc = load_from_folder(st, &model.mesh, st->params->load_mesh, err);
        for (int32_t i = 0; rc == TSEG_OK && i < model.n_segs; i++)
            rc = load_from_folder(st, &model.segs[i], st->params->load_segs, err);
        if (rc == TSEG_OK) rc = load_from_folder(st, &model.labels, st->params->load_labels, err);
        if (rc != TSEG_OK) goto done;
    }
    st->sum.n_models++;
    rc = st->fn(st->user, &model, err);
done:
    tseg_free(order);
    for (size_t i = 0; segs && i < n_segs; i++) tseg_layout_int_file_free(&segs[i]);
    tseg_free(segs);
    tseg_free(ks);
    tseg_model_free(&model);
    return rc;
}

int tseg_layout_int_is_complete(const state *st, const pending *p)
{
    if (p->delivered) return 0;
    if (st->kind == TSEG_LAYOUT_LABELED) return p->model.mesh.name && p->model.labels.name;
    if (st->kind == TSEG_LAYOUT_MANIFEST) return p->n_expected > 0 && p->n_seen == p->n_expected;
    return 0;
}

typedef struct remaining {
    long id;
    const char *name;
    int32_t index;
} remaining;

static int cmp_remaining(const void *a, const void *b)
{
    const remaining *x = a, *y = b;
    /* Numeric ids first in ascending order, then the others by name. */
    if ((x->id < 0) != (y->id < 0)) return x->id < 0 ? 1 : -1;
    if (x->id != y->id) return (x->id > y->id) - (x->id < y->id);
    return strcmp(x->name ? x->name : "", y->name ? y->name : "");
}

tseg_status tseg_layout_int_deliver_remaining(state *st, tseg_error *err)
{
    size_t n = 0;
    for (size_t i = 0; i < st->pending.size; i++)
        if (!TSEG_VEC_AT(&st->pending, pending, i).delivered) n++;
    if (!n) return TSEG_OK;
    remaining *list = tseg_malloc_array(n, sizeof *list);
    if (!list) return tseg_layout_int_nomem(st, err);
    n = 0;
    for (size_t i = 0; i < st->pending.size; i++) {
        pending *p = &TSEG_VEC_AT(&st->pending, pending, i);
        if (p->delivered) continue;
        list[n].id = p->model.id;
        list[n].name = p->model.name;
        list[n].index = (int32_t)i;
        n++;
    }
    qsort(list, n, sizeof *list, cmp_remaining);
    tseg_status rc = TSEG_OK;
    for (size_t i = 0; i < n && rc == TSEG_OK; i++) {
        pending *p = tseg_layout_int_pending_at(st, list[i].index);
        if (st->kind == TSEG_LAYOUT_LABELED && !p->model.labels.name && p->model.mesh.name)
            tseg_report_log(st->rep, TSEG_LOG_WARN, "%s: model %s has no labels file",
                            tseg_source_path(st->src), p->model.name);
        rc = tseg_layout_int_deliver(st, list[i].index, err);
    }
    tseg_free(list);
    return rc;
}

/* ---------------------------------------------------------------- per-layout entry handling */

tseg_status tseg_layout_int_set_identity(state *st, pending *p, const char *name, size_t len,
                                      const char *category, size_t category_len,
                                      tseg_error *err)
{
    if (p->model.name) return TSEG_OK;
    p->model.name = tseg_text_dup(name, len);
    if (!p->model.name) return tseg_layout_int_nomem(st, err);
    p->model.id = tseg_layout_int_id_of(name, len);
    if (category) {
        char *raw = tseg_text_dup(category, category_len);
        if (!raw) return tseg_layout_int_nomem(st, err);
        const char *canon = tseg_category_canonical(raw);
        p->model.category = canon == raw ? raw : tseg_strdup(canon);
        if (canon != raw) tseg_free(raw);
        if (!p->model.category) return tseg_layout_int_nomem(st, err);
    }
    return TSEG_OK;
}

void tseg_layout_int_skip_entry(state *st, const char *name)
{
    st->sum.n_skipped++;
    tseg_report_log(st->rep, TSEG_LOG_DEBUG, "%s: '%s' is not part of the %s layout; skipped",
                    tseg_source_path(st->src), name, tseg_layout_kind_name(st->kind));
}
