/*
 * labeling.c - the label stage: the labeling ILP (Eq. 8, label.c) over the output segments
 * with the unary and pair costs of label_terms.c, the registration votes of label_votes.c
 * and the label counts, then the face labels and the patch refinement.
 *
 * Label compatibility (Eq. 7's W_ij^pq): two labels are compatible when some labeled database
 * shape other than the query itself has faces of the two sharing an edge (the retrieval's
 * label adjacency, which leaves the excluded shape out).
 *
 * References: method paper Sec. 4.3, Eq. 7-8.
 */
#include "segment_int.h"

#include <string.h>

/* compat [L * L]: 1 where the local labels' store labels are adjacent in the database. */
static void label_compatibility(const tseg_transfer *tx, uint8_t *compat)
{
    int32_t L = tx->n_labels, n_global = tx->retrieval.n_adjacency_labels;
    const uint8_t *adj = tx->retrieval.label_adjacent;
    for (int32_t a = 0; a < L; a++)
        for (int32_t b = 0; b < L; b++) {
            int32_t ga = tx->label_global[a], gb = tx->label_global[b];
            uint8_t c = a == b;
            if (!c && ga < n_global && gb < n_global)
                c = adj[(size_t)ga * (size_t)n_global + (size_t)gb] ||
                    adj[(size_t)gb * (size_t)n_global + (size_t)ga];
            compat[(size_t)a * (size_t)L + (size_t)b] = c;
        }
}

/* What the stage holds while it runs. */
typedef struct label_work {
    uint8_t *compat;
    int32_t *edges;
    int32_t n_edges;
    double *unary, *edge_cost, *label_count, *spatial_vote;
    tseg_spatial_cloud spatial_query;
} label_work;

static void label_work_free(label_work *w)
{
    tseg_free(w->compat);
    tseg_free(w->edges);
    tseg_free(w->unary);
    tseg_free(w->edge_cost);
    tseg_free(w->label_count);
    tseg_free(w->spatial_vote);
    tseg_spatial_cloud_free(&w->spatial_query);
    memset(w, 0, sizeof *w);
}

/* Every cost of the ILP into w. */
static tseg_status label_costs(tseg_transfer *tx, tseg_tx_reporter *sr, label_work *w,
                               tseg_error *err)
{
    const tseg_label_params *lpar = &tx->params.label;
    int32_t L = tx->n_labels, S = tx->n_segments;
    w->compat = tseg_malloc_array((size_t)L * (size_t)L, 1);
    w->unary = tseg_malloc_array((size_t)S * (size_t)L, sizeof(double));
    if (!w->compat || !w->unary) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    label_compatibility(tx, w->compat);
    if (tseg_segment_adjacency(&tx->topology, tx->face_segment, S, &w->edges, &w->n_edges) !=
        TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    tseg_status rc =
        tseg_tx_label_pair_costs(tx, w->compat, &w->edges, &w->n_edges, &w->edge_cost, err);
    if (rc == TSEG_OK) rc = tseg_tx_label_unary(tx, sr, w->unary, err);
    if (rc == TSEG_OK && (lpar->spatial_weight > 0 || lpar->spatial_refine > 0))
        rc = tseg_tx_spatial_votes(tx, &w->spatial_query, &w->spatial_vote, err);
    if (rc != TSEG_OK) return rc;
    if (w->spatial_vote && lpar->spatial_weight > 0 &&
        tseg_tx_spatial_unary(tx, &w->spatial_query, w->spatial_vote, w->unary) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    if (tseg_tx_open_sibling_labels(tx, w->unary) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    if (lpar->count_penalty > 0) {
        w->label_count = tseg_calloc((size_t)(L > 0 ? L : 1), sizeof(double));
        if (!w->label_count || tseg_tx_label_counts(tx, w->label_count) != TSEG_OK)
            return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    }
    return TSEG_OK;
}

tseg_status tseg_transfer_label(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    if (tx && tx->proxy_fine) return tseg_tx_proxy_label(tx, rep, err);
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_LABEL, err);
    if (rc != TSEG_OK) return rc;
    if (!tx->face_segment || !tx->segment_codes)
        return tseg_error_set(err, TSEG_INVAL, "transfer: label needs a segmentation first");
    if (tx->params.task != TSEG_TASK_LABEL || !tx->retrieval.label_adjacent)
        return tseg_error_set(err, TSEG_INVAL,
                              "transfer: label needs the labeling parameters and a retrieval "
                              "with labels and label adjacency");
    if (tx->n_labels < 1)
        return tseg_error_set(err, TSEG_NOTFOUND,
                              "transfer: none of the %d retrieved shapes' segments carries a "
                              "label (ingest a labeled collection)",
                              (int)tx->n_retrieved);
    double t0 = tseg_time_now();
    tseg_tx_reporter sr;
    tseg_tx_reporter_init(&sr, tx, rep);
    int32_t L = tx->n_labels, S = tx->n_segments;
    label_work w;
    memset(&w, 0, sizeof w);
    tseg_free(tx->segment_label);
    tseg_free(tx->face_label);
    tx->segment_label = tseg_malloc_array((size_t)S, sizeof(int32_t));
    tx->face_label = tseg_malloc_array((size_t)tx->mesh->n_faces, sizeof(int32_t));
    if (!tx->segment_label || !tx->face_label) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    rc = label_costs(tx, &sr, &w, err);
    if (rc != TSEG_OK) goto done;
    double t_ilp = tseg_time_now();
    rc = tseg_label_solve_costs(S, L, w.unary, w.n_edges, w.edges, w.edge_cost, w.label_count,
                                &tx->params.label, &sr.rep, tx->segment_label, &tx->label_energy,
                                err);
    tx->label_ilp_seconds = tseg_time_now() - t_ilp;
    if (rc != TSEG_OK) goto done;
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        tx->face_label[f] = tx->segment_label[tx->face_segment[f]];
    if (w.spatial_vote && tx->params.label.spatial_refine > 0) {
        int32_t n_changed = 0;
        if (tseg_tx_spatial_refine(tx, &w.spatial_query, w.spatial_vote, &n_changed) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        if (n_changed > 0)
            tseg_report_log(&sr.rep, TSEG_LOG_INFO,
                            "label: %d faces relabeled by their patches' registration votes",
                            (int)n_changed);
    }
    tx->stage_done[TSEG_STAGE_LABEL] = 1;
    tx->stage_seconds[TSEG_STAGE_LABEL] = tseg_time_now() - t0;
done:
    label_work_free(&w);
    if (rc != TSEG_OK) {
        tseg_free(tx->segment_label);
        tseg_free(tx->face_label);
        tx->segment_label = NULL;
        tx->face_label = NULL;
    }
    return rc;
}
