/*
 * layout.c - collection layouts: turn one pass over a source into complete models.
 *
 * Three layouts (tseg_source.h states them in full): the PSB distribution (data/off,
 * data/seg/Benchmark, categories from data/README.txt or the built-in table), the labeled PSB
 * (<Category>/<id>.off + <id>_labels.txt) and a TSV manifest. This file runs the pass: it
 * decides the layout (folders: from all names first; archives: from the first entry that
 * matches a pattern, layout_classify.c), reads a manifest given on disk, hands each entry to
 * its layout's handler (layout_psb.c, layout_manifest.c) and delivers what is still pending
 * at the end (layout_pending.c).
 *
 * Model keys: PSB - the id text; labeled - the entry path without ".off" / "_labels.txt" (so
 * a mesh pairs with the labels file in its own folder); manifest - the normalised mesh path.
 *
 * References: Chen et al. 2009 (PSB data/README.txt: categories and the Spring exclusion);
 * Kalogerakis et al. 2010 (labeled PSB layout).
 */
#include "layout_int.h"

#include <string.h>

void tseg_layout_params_init(tseg_layout_params *params)
{
    memset(params, 0, sizeof *params);
    params->kind = TSEG_LAYOUT_AUTO;
    params->manifest_path = NULL;
    params->load_mesh = 1;
    params->load_segs = 1;
    params->load_labels = 1;
    params->include_excluded = 0;
    params->deliver_on_error = 1;
    tseg_source_params_init(&params->source);
    params->reporter = NULL;
}

const char *tseg_layout_kind_name(tseg_layout_kind kind)
{
    switch (kind) {
    case TSEG_LAYOUT_AUTO: return "auto";
    case TSEG_LAYOUT_PSB: return "psb";
    case TSEG_LAYOUT_LABELED: return "labeled";
    case TSEG_LAYOUT_MANIFEST: return "manifest";
    }
    return "unknown";
}

tseg_status tseg_layout_kind_parse(const char *text, tseg_layout_kind *out_kind)
{
    static const tseg_layout_kind kinds[] = {TSEG_LAYOUT_AUTO, TSEG_LAYOUT_PSB,
                                             TSEG_LAYOUT_LABELED, TSEG_LAYOUT_MANIFEST};
    if (!text || !out_kind) return TSEG_INVAL;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        if (!strcmp(text, tseg_layout_kind_name(kinds[i]))) {
            *out_kind = kinds[i];
            return TSEG_OK;
        }
    }
    return TSEG_INVAL;
}

void tseg_layout_int_file_free(tseg_file *f)
{
    tseg_free(f->name);
    tseg_free(f->data);
    memset(f, 0, sizeof *f);
}

void tseg_model_free(tseg_model *model)
{
    if (!model) return;
    tseg_free(model->name);
    tseg_free(model->category);
    tseg_layout_int_file_free(&model->mesh);
    for (int32_t i = 0; model->segs && i < model->n_segs; i++)
        tseg_layout_int_file_free(&model->segs[i]);
    tseg_free(model->segs);
    tseg_free(model->seg_k);
    tseg_layout_int_file_free(&model->labels);
    memset(model, 0, sizeof *model);
}

/* Folders: look at every name first; a manifest (shallowest) wins, then PSB, then labeled. */
static tseg_status detect_folder(state *st, char **out_manifest, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    int have_psb = 0, have_labeled = 0, best_depth = 1 << 30;
    *out_manifest = NULL;
    const tseg_source_entry *entry;
    while ((rc = tseg_source_next(st->src, &entry, err)) == TSEG_OK && entry) {
        match m;
        if (tseg_layout_int_is_manifest(entry->name)) {
            int depth = 0;
            for (const char *c = entry->name; *c; c++) depth += *c == '/';
            if (depth < best_depth) {
                char *copy = tseg_strdup(entry->name);
                if (!copy) {
                    rc = tseg_layout_int_nomem(st, err);
                    break;
                }
                tseg_free(*out_manifest);
                *out_manifest = copy;
                best_depth = depth;
            }
        } else if (tseg_layout_int_classify_psb(entry->name, &m) && m.role != ROLE_README) {
            have_psb = 1;
        } else if (tseg_layout_int_classify_labeled(entry->name, &m)) {
            have_labeled = 1;
        }
    }
    if (rc == TSEG_OK) rc = tseg_source_rewind(st->src, err);
    if (rc != TSEG_OK) {
        tseg_free(*out_manifest);
        *out_manifest = NULL;
        return rc;
    }
    if (st->kind == TSEG_LAYOUT_AUTO) {
        if (*out_manifest || st->params->manifest_path)
            st->kind = TSEG_LAYOUT_MANIFEST;
        else if (have_psb)
            st->kind = TSEG_LAYOUT_PSB;
        else if (have_labeled)
            st->kind = TSEG_LAYOUT_LABELED;
    }
    return TSEG_OK;
}

/* ---------------------------------------------------------------- the pass */

tseg_status tseg_layout_read(const char *path, const tseg_layout_params *params,
                             tseg_model_fn fn, void *user, tseg_layout_summary *out_summary,
                             tseg_error *err)
{
    tseg_layout_params defaults;
    if (!params) {
        tseg_layout_params_init(&defaults);
        params = &defaults;
    }
    if (!path || !fn) return tseg_error_set(err, TSEG_INVAL, "tseg_layout_read: NULL argument");
    state st;
    memset(&st, 0, sizeof st);
    st.params = params;
    st.rep = params->reporter;
    st.fn = fn;
    st.user = user;
    st.kind = params->kind;
    tseg_vec_init(&st.pending, sizeof(pending));
    tseg_vec_init(&st.slots, sizeof(slot));
    tseg_vec_init(&st.early, sizeof(early_entry));
    tseg_vec_init(&st.ranges, sizeof(category_range));
    tseg_status rc = TSEG_OK, pass_rc = TSEG_OK;
    char *folder_manifest = NULL;
    unsigned char *text = NULL;
    size_t text_size = 0;
    tseg_error pass_err;
    tseg_error_clear(&pass_err);

    tseg_source_params sp = params->source;
    if (!sp.reporter) sp.reporter = params->reporter;
    rc = tseg_source_open(path, &sp, &st.src, err);
    if (rc != TSEG_OK) goto done;
    st.is_archive = tseg_source_kind_of(st.src) == TSEG_SOURCE_ARCHIVE;

    if (!st.is_archive) {
        rc = detect_folder(&st, &folder_manifest, err);
        if (rc != TSEG_OK) goto done;
        if (st.kind == TSEG_LAYOUT_AUTO) {
            rc = tseg_error_set(err, TSEG_FORMAT,
                                "%s: no known collection layout (no manifest.tsv, no "
                                "data/off/<id>.off, no <Category>/<id>.off)",
                                path);
            goto done;
        }
    }
    if (params->manifest_path) {
        st.kind = TSEG_LAYOUT_MANIFEST;
        rc = tseg_file_read(params->manifest_path, 0, &text, &text_size, err);
        if (rc == TSEG_OK)
            rc = tseg_layout_int_parse_manifest(&st, params->manifest_path, (const char *)text,
                                                text_size, "", err);
        if (rc != TSEG_OK) goto done;
        st.manifest_ready = 1;
    } else if (st.kind == TSEG_LAYOUT_MANIFEST && !st.is_archive) {
        if (!folder_manifest) {
            rc = tseg_error_set(err, TSEG_NOTFOUND, "%s: no manifest.tsv in the folder", path);
            goto done;
        }
        rc = tseg_source_read_file(st.src, folder_manifest, &text, &text_size, err);
        if (rc == TSEG_OK)
            rc = tseg_layout_int_manifest_from_source(&st, folder_manifest, text, text_size, err);
        if (rc != TSEG_OK) goto done;
    }
    tseg_free(text);
    text = NULL;

    const tseg_source_entry *entry;
    for (;;) {
        pass_rc = tseg_source_next(st.src, &entry, &pass_err);
        if (pass_rc != TSEG_OK || !entry) break;
        st.sum.n_entries++;
        if (st.kind == TSEG_LAYOUT_AUTO && !tseg_layout_int_detect_entry(entry->name, &st.kind)) {
            st.sum.n_skipped++;
            continue;
        }
        switch (st.kind) {
        case TSEG_LAYOUT_PSB: rc = tseg_layout_int_handle_psb(&st, entry, err); break;
        case TSEG_LAYOUT_LABELED: rc = tseg_layout_int_handle_labeled(&st, entry, err); break;
        default: rc = tseg_layout_int_handle_manifest(&st, entry, err); break;
        }
        if (rc != TSEG_OK) {
            /* A read failure of the current entry is a source failure (keep what we have);
               anything else (callback, memory, manifest) stops right here. */
            if (st.read_failed) {
                pass_rc = rc;
                if (err) pass_err = *err;
                rc = TSEG_OK;
                break;
            }
            goto done;
        }
    }
    if (pass_rc == TSEG_OK && st.kind == TSEG_LAYOUT_AUTO) {
        rc = tseg_error_set(err, TSEG_FORMAT,
                            "%s: no known collection layout among %lld files (no manifest.tsv, "
                            "no data/off/<id>.off, no <Category>/<id>.off)",
                            path, (long long)st.sum.n_entries);
        goto done;
    }
    if (pass_rc == TSEG_OK && st.kind == TSEG_LAYOUT_MANIFEST && !st.manifest_ready) {
        rc = tseg_error_set(err, TSEG_NOTFOUND, "%s: no manifest.tsv", path);
        goto done;
    }
    if (pass_rc == TSEG_OK || params->deliver_on_error) {
        rc = tseg_layout_int_deliver_remaining(&st, err);
        if (rc != TSEG_OK) goto done;
    }
    if (pass_rc != TSEG_OK) {
        if (err) *err = pass_err;
        rc = pass_rc;
    }
done:
    st.sum.kind = st.kind;
    if (out_summary) *out_summary = st.sum;
    tseg_free(text);
    tseg_free(folder_manifest);
    tseg_layout_int_state_free(&st);
    tseg_source_close(st.src);
    return rc;
}

/* ---------------------------------------------------------------- collections */

static tseg_status collect_model(void *user, tseg_model *model, tseg_error *err)
{
    tseg_vec *models = user;
    if (tseg_vec_push(models, model) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "out of memory collecting model %s",
                              model->name ? model->name : "?");
    memset(model, 0, sizeof *model); /* ownership moved into the list */
    return TSEG_OK;
}

tseg_status tseg_collection_read(const char *path, const tseg_layout_params *params,
                                 tseg_collection *out, tseg_error *err)
{
    if (!out) return tseg_error_set(err, TSEG_INVAL, "tseg_collection_read: NULL out");
    memset(out, 0, sizeof *out);
    tseg_vec models;
    tseg_vec_init(&models, sizeof(tseg_model));
    tseg_status rc = tseg_layout_read(path, params, collect_model, &models, &out->summary, err);
    if (rc != TSEG_OK && rc != TSEG_IO && rc != TSEG_FORMAT) {
        for (size_t i = 0; i < models.size; i++)
            tseg_model_free(&TSEG_VEC_AT(&models, tseg_model, i));
        tseg_vec_free(&models);
        return rc;
    }
    out->n_models = (int32_t)models.size;
    out->models = tseg_vec_release(&models);
    return rc;
}

void tseg_collection_free(tseg_collection *collection)
{
    if (!collection) return;
    for (int32_t i = 0; i < collection->n_models; i++) tseg_model_free(&collection->models[i]);
    tseg_free(collection->models);
    memset(collection, 0, sizeof *collection);
}
