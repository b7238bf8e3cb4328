/*
 * transfer.c - the transfer's state and bookkeeping: init and free, the stage order, warnings
 * and timing, the prepare stage, the oracle switch and the run of every stage in order.
 *
 * Invariants: tx->face_segment is in the mesh's original face order (the caller's mesh, also
 * when the stages run on a proxy, proxy.c); candidate indices refer
 * to tx->candidates; selection indices are candidate indices; column indices refer to
 * tx->segments (X of Eq. 1) and column_labels maps them to local labels 0..n_labels-1 whose
 * store ids are label_global. Warnings raised by any stage are kept in tx->warnings (the
 * first TSEG_TRANSFER_MAX_WARNINGS) and forwarded to the caller's reporter.
 *
 * References: method paper Sec. 3 (the pipeline); docs/DESIGN.md (the data flow).
 */
#include "segment_int.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static const char *const stage_names[TSEG_STAGE_COUNT] = {
    "prepare", "retrieve", "patches", "candidates", "describe", "score", "select", "label"};

const char *tseg_transfer_stage_name(tseg_transfer_stage stage)
{
    if ((int)stage < 0 || stage >= TSEG_STAGE_COUNT) return "unknown";
    return stage_names[stage];
}

/* --------------------------------------------------------------- warnings */

static void add_warning(tseg_transfer *tx, const char *msg)
{
    if (tx->n_warnings >= TSEG_TRANSFER_MAX_WARNINGS) return;
    snprintf(tx->warnings[tx->n_warnings], TSEG_TRANSFER_WARNING_SIZE, "%s", msg);
    tx->n_warnings++;
}

static void stage_log(void *user, tseg_log_level level, const char *msg)
{
    tseg_tx_reporter *sr = user;
    if (level >= TSEG_LOG_WARN) add_warning(sr->tx, msg);
    if (sr->outer && sr->outer->log) sr->outer->log(sr->outer->user, level, msg);
}

static int stage_progress(void *user, const char *stage, long done, long total)
{
    tseg_tx_reporter *sr = user;
    return tseg_report_progress(sr->outer, stage, done, total);
}

void tseg_tx_reporter_init(tseg_tx_reporter *sr, tseg_transfer *tx, const tseg_reporter *outer)
{
    sr->tx = tx;
    sr->outer = outer;
    sr->rep.log = stage_log;
    sr->rep.progress = stage_progress;
    sr->rep.user = sr;
}

void tseg_tx_warnf(tseg_tx_reporter *sr, const char *fmt, ...)
{
    char buf[TSEG_TRANSFER_WARNING_SIZE * 2];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    stage_log(sr, TSEG_LOG_WARN, buf);
}

tseg_status tseg_tx_require(const tseg_transfer *tx, tseg_transfer_stage stage, tseg_error *err)
{
    if (!tx || !tx->mesh) return tseg_error_set(err, TSEG_INVAL, "transfer: not initialised");
    for (int s = 0; s < (int)stage; s++) {
        if (s == TSEG_STAGE_LABEL) continue;
        /* set_segmentation stands in for patches..select */
        if (tx->face_segment && s >= TSEG_STAGE_PATCHES && stage >= TSEG_STAGE_LABEL) continue;
        if (!tx->stage_done[s])
            return tseg_error_set(err, TSEG_INVAL, "transfer: stage '%s' needs '%s' first",
                                  stage_names[stage], stage_names[s]);
    }
    return TSEG_OK;
}

/* --------------------------------------------------------------- init / free */

tseg_status tseg_transfer_init(tseg_transfer *tx, const tseg_mesh *mesh,
                               const tseg_transfer_params *params, tseg_error *err)
{
    memset(tx, 0, sizeof *tx);
    if (!mesh || mesh->n_faces < 1 || mesh->n_vertices < 3)
        return tseg_error_set(err, TSEG_INVAL, "transfer: empty mesh");
    if (params)
        tx->params = *params;
    else
        tseg_transfer_params_init(&tx->params, 1);
    tseg_status rc = tseg_transfer_params_check(&tx->params, err);
    if (rc != TSEG_OK) return rc;
    return tseg_tx_proxy_init(tx, mesh, err);
}

void tseg_tx_free_output(tseg_transfer *tx)
{
    if (tx->segment_codes) tseg_sparse_codes_free(tx->segment_codes, tx->n_segments);
    tseg_free(tx->segment_codes);
    tseg_selection_free(&tx->selection);
    tseg_free(tx->face_segment);
    tseg_free(tx->segment_candidate);
    tseg_free(tx->boundary_weakness);
    tseg_free(tx->boundary_prior);
    tseg_free(tx->contrast);
    tseg_free(tx->segment_label);
    tseg_free(tx->face_label);
    tseg_tx_proxy_free_output(tx);
    tx->segment_codes = NULL;
    tx->boundary_weakness = tx->boundary_prior = tx->contrast = NULL;
    tx->face_segment = tx->segment_candidate = tx->segment_label = tx->face_label = NULL;
    tx->n_segments = 0;
    tx->stage_done[TSEG_STAGE_SELECT] = 0;
    tx->stage_done[TSEG_STAGE_LABEL] = 0;
}

void tseg_tx_free_spatial(tseg_transfer *tx)
{
    for (int32_t r = 0; tx->spatial && r < tx->n_spatial; r++)
        tseg_spatial_cloud_free(&tx->spatial[r]);
    tseg_free(tx->spatial);
    tx->spatial = NULL;
    tx->n_spatial = 0;
}

void tseg_transfer_free(tseg_transfer *tx)
{
    if (!tx) return;
    tseg_tx_free_output(tx);
    tseg_retrieval_free(&tx->retrieval);
    tseg_segment_set_free(&tx->segments);
    tseg_free(tx->column_position);
    tseg_free(tx->column_relation);
    tseg_tx_free_spatial(tx);
    tseg_free(tx->column_labels);
    tseg_free(tx->label_global);
    for (int32_t l = 0; tx->label_names && l < tx->n_labels; l++)
        tseg_free(tx->label_names[l]);
    tseg_free(tx->label_names);
    tseg_free(tx->ks);
    tseg_free(tx->kq);
    tseg_free(tx->boundary_ratio);
    /* Codes first: their count is the candidates' segment count, zeroed by candidates_free. */
    if (tx->codes) tseg_sparse_codes_free(tx->codes, tx->candidates.n_segments);
    tseg_free(tx->codes);
    tseg_patches_free(&tx->patches);
    tseg_candidates_free(&tx->candidates);
    tseg_free(tx->candidate_descriptors);
    tseg_sparse_dictionary_destroy(tx->dictionary);
    tseg_free(tx->l2_errors);
    tseg_free(tx->is_kept);
    tseg_topology_free(&tx->topology);
    tseg_describe_context_destroy(tx->context);
    tseg_tx_proxy_free(tx);
    memset(tx, 0, sizeof *tx);
}

/* --------------------------------------------------------------- prepare */

tseg_status tseg_transfer_prepare(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_PREPARE, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_PREPARE]) return TSEG_OK;
    double t0 = tseg_time_now();
    tseg_tx_reporter sr;
    tseg_tx_reporter_init(&sr, tx, rep);
    rc = tseg_topology_build(tx->mesh, &tx->topology, err);
    if (rc != TSEG_OK) return rc;
    if (tx->topology.n_components > 1)
        tseg_tx_warnf(&sr, "the mesh has %d connected components; each is segmented on its own",
                      (int)tx->topology.n_components);
    if (tx->topology.n_nonmanifold_edges > 0)
        tseg_tx_warnf(&sr, "the mesh has %d non-manifold edges (treated as boundary)",
                      (int)tx->topology.n_nonmanifold_edges);
    /* The shape diameter's rays run on the transfer's threads (the values do not depend on
       the number of threads). */
    tseg_describe_params describe = tx->params.describe;
    describe.sdf.n_threads = tx->params.threads < 1 ? 1 : tx->params.threads > 64 ? 64 : tx->params.threads;
    rc = tseg_describe_context_create(tx->mesh, &tx->topology, &describe, &sr.rep, &tx->context,
                                      err);
    if (rc != TSEG_OK) return rc;
    rc = tseg_describe_signature(tx->context, tx->signature);
    if (rc != TSEG_OK)
        return tseg_error_set(err, rc, "transfer: signature: %s", tseg_status_str(rc));
    tx->stage_done[TSEG_STAGE_PREPARE] = 1;
    tx->stage_seconds[TSEG_STAGE_PREPARE] = tseg_time_now() - t0;
    return TSEG_OK;
}

/* --------------------------------------------------------------- oracle, run */

tseg_status tseg_transfer_set_references(tseg_transfer *tx, int32_t n_references,
                                         const int32_t *const *references, tseg_error *err)
{
    if (!tx || n_references < 0 || (n_references > 0 && !references))
        return tseg_error_set(err, TSEG_INVAL, "transfer: bad references");
    tx->n_references = n_references;
    tx->references = n_references > 0 ? references : NULL;
    tseg_tx_free_output(tx);
    return TSEG_OK;
}

tseg_status tseg_transfer_run(tseg_transfer *tx, tseg_retrieval *retrieval, int with_labels,
                              const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_transfer_prepare(tx, rep, err);
    if (rc == TSEG_OK)
        rc = tseg_transfer_retrieve(tx, retrieval, rep, err);
    else
        tseg_retrieval_free(retrieval);
    if (rc == TSEG_OK) rc = tseg_transfer_patches(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_candidates(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_describe(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_score(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_select(tx, rep, err);
    if (rc == TSEG_OK && with_labels) rc = tseg_transfer_label(tx, rep, err);
    return rc;
}
