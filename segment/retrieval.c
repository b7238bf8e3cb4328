/*
 * retrieval.c - the retrieve stage: from the retrieved shapes (tseg_retrieval) to the columns
 * of X, their local labels, the target segment counts of the randomized cuts and the boundary
 * prior's cut-likelihood ratios.
 *
 * What X holds. Segmentation: the segments of the retrieved shapes' human segmentations whose
 * segment count equals that shape's mode count. With all human segmentations of the top 10,
 * some annotator's segmentation contains nearly any plausible piece, every candidate
 * reconstructs almost exactly and the energies carry no information. Labeling: the connected
 * components of the retrieved shapes' labels (label_components.c): the stored labeled
 * segments are one per label (both arms together), which no connected candidate resembles.
 *
 * Target counts (Sec. 3): k_q is each retrieved shape's mode segment count (labeling: its
 * number of label components); the randomized cuts run for every integer in
 * [round(k_low k_q), round(k_high k_q)].
 *
 * Boundary prior (docs/DESIGN.md): pooled over the retrieved shapes, the length their humans
 * cut in each edge cell over the length the cell has there, P(c) = (B_c + m p0) / (L_c + m)
 * with m = boundary_prior_smoothing per shape (a cell the shapes barely have is pulled to the
 * overall rate p0 = sum B / sum L), stored as P(c) / p0.
 *
 * References: method paper Sec. 3, Sec. 4.1 (X); describe/boundary.c (the edge cells).
 */
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int compare_int32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

/* Mode of counts [n] (smallest on ties); sorts counts. */
static int32_t mode_of(int32_t *counts, int32_t n)
{
    if (n <= 0) return 0;
    qsort(counts, (size_t)n, sizeof *counts, compare_int32);
    int32_t best = counts[0], best_run = 0;
    for (int32_t i = 0; i < n;) {
        int32_t j = i;
        while (j < n && counts[j] == counts[i])
            j++;
        if (j - i > best_run) {
            best_run = j - i;
            best = counts[i];
        }
        i = j;
    }
    return best;
}

/* tx->kq: each retrieved shape's mode segment count over its segmentations of the kind. */
static tseg_status mode_counts(tseg_transfer *tx, tseg_error *err)
{
    const tseg_retrieval *ret = &tx->retrieval;
    tx->kq = tseg_malloc_array((size_t)(ret->n_shapes > 0 ? ret->n_shapes : 1), sizeof(int32_t));
    if (!tx->kq) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    for (int32_t r = 0; r < ret->n_shapes; r++) {
        const tseg_retrieved_shape *s = &ret->shapes[r];
        int32_t n = s->n_segmentations;
        int32_t *counts = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(int32_t));
        if (!counts) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        if (n > 0) memcpy(counts, s->segment_counts, (size_t)n * sizeof(int32_t));
        tx->kq[r] = mode_of(counts, n);
        tseg_free(counts);
    }
    return TSEG_OK;
}

/* Keep only the columns of segmentations whose segment count is their shape's mode (the
   annotators' consensus granularity). */
static void keep_mode_columns(tseg_transfer *tx)
{
    tseg_segment_set *set = &tx->segments;
    const tseg_retrieval *ret = &tx->retrieval;
    int64_t m = 0;
    for (int64_t c = 0; c < set->n; c++) {
        int keep = 0;
        for (int32_t r = 0; r < ret->n_shapes && !keep; r++) {
            const tseg_retrieved_shape *s = &ret->shapes[r];
            for (int32_t k = 0; k < s->n_segmentations && !keep; k++)
                keep = s->segmentation_ids[k] == set->segmentation_ids[c] &&
                       s->segment_counts[k] == tx->kq[r];
        }
        if (!keep) continue;
        if (m != c) {
            memmove(set->descriptors + (size_t)m * (size_t)set->dims,
                    set->descriptors + (size_t)c * (size_t)set->dims,
                    (size_t)set->dims * sizeof(double));
            set->segment_ids[m] = set->segment_ids[c];
            set->shape_ids[m] = set->shape_ids[c];
            set->segmentation_ids[m] = set->segmentation_ids[c];
            set->segment_index[m] = set->segment_index[c];
            set->label_ids[m] = set->label_ids[c];
        }
        m++;
    }
    set->n = m;
}

/* Local labels 0..n_labels-1 for the store labels the columns carry, in store id order. */
static tseg_status local_labels(tseg_transfer *tx, tseg_error *err)
{
    const tseg_segment_set *set = &tx->segments;
    size_t n_cols = (size_t)set->n;
    int32_t n_global = set->n_labels;
    int32_t *global_to_local =
        tseg_malloc_array((size_t)(n_global > 0 ? n_global : 1), sizeof(int32_t));
    tx->column_labels = tseg_malloc_array(n_cols, sizeof(int32_t));
    if (!global_to_local || !tx->column_labels) {
        tseg_free(global_to_local);
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    }
    for (int32_t l = 0; l < n_global; l++)
        global_to_local[l] = -1;
    int32_t n_local = 0;
    for (size_t c = 0; c < n_cols; c++) {
        int32_t g = set->label_ids[c];
        if (g >= 0 && g < n_global && global_to_local[g] < 0) global_to_local[g] = n_local++;
    }
    tx->n_labels = n_local;
    tx->label_global = tseg_malloc_array((size_t)(n_local > 0 ? n_local : 1), sizeof(int32_t));
    tx->label_names = tseg_calloc((size_t)(n_local > 0 ? n_local : 1), sizeof(char *));
    tseg_status rc = TSEG_OK;
    if (!tx->label_global || !tx->label_names) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t g = 0; g < n_global; g++) {
        int32_t l = global_to_local[g];
        if (l < 0) continue;
        tx->label_global[l] = g;
        tx->label_names[l] = tseg_strdup(set->label_names[g] ? set->label_names[g] : "?");
        if (!tx->label_names[l]) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
    for (size_t c = 0; c < n_cols; c++) {
        int32_t g = set->label_ids[c];
        tx->column_labels[c] = (g >= 0 && g < n_global) ? global_to_local[g] : -1;
    }
done:
    tseg_free(global_to_local);
    return rc;
}

/* tx->ks: round(k_low k_q)..round(k_high k_q) for every k_q, plus select.fixed_k, sorted and
   unique (at least {1}). */
static tseg_status target_counts(tseg_transfer *tx, tseg_error *err)
{
    const tseg_transfer_params *p = &tx->params;
    tseg_vec ks;
    tseg_vec_init(&ks, sizeof(int32_t));
    tseg_status rc = TSEG_OK;
    for (int32_t r = 0; r < tx->n_retrieved && rc == TSEG_OK; r++) {
        int32_t lo = (int32_t)lround(p->k_low * (double)tx->kq[r]);
        int32_t hi = (int32_t)lround(p->k_high * (double)tx->kq[r]);
        if (lo < 1) lo = 1;
        if (hi < lo) hi = lo;
        for (int32_t k = lo; k <= hi && rc == TSEG_OK; k++)
            rc = tseg_vec_push(&ks, &k);
    }
    if (rc == TSEG_OK && p->select.fixed_k > 0) rc = tseg_vec_push(&ks, &p->select.fixed_k);
    if (rc == TSEG_OK && ks.size == 0) {
        int32_t one = 1;
        rc = tseg_vec_push(&ks, &one);
    }
    if (rc != TSEG_OK) {
        tseg_vec_free(&ks);
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    }
    qsort(ks.data, ks.size, sizeof(int32_t), compare_int32);
    int32_t *k = ks.data;
    size_t u = 0;
    for (size_t i = 0; i < ks.size; i++)
        if (u == 0 || k[i] != k[u - 1]) k[u++] = k[i];
    tx->n_ks = (int32_t)u;
    tx->ks = tseg_vec_release(&ks);
    return TSEG_OK;
}

/* tx->boundary_ratio from the pooled statistics; left NULL (prior off, with a warning) when
   no retrieved shape has statistics or their humans never cut. */
static tseg_status boundary_ratios(tseg_transfer *tx, tseg_tx_reporter *sr, tseg_error *err)
{
    const tseg_retrieval *ret = &tx->retrieval;
    if (!(tx->params.boundary_prior_weight > 0) && !(tx->params.cut_prior_power > 0))
        return TSEG_OK;
    if (tx->n_retrieved < 1) return TSEG_OK;
    double sum_l = 0, sum_b = 0;
    for (int32_t c = 0; c < TSEG_BOUNDARY_CELLS; c++) {
        sum_l += ret->boundary_length[c];
        sum_b += ret->boundary_cut[c];
    }
    int32_t n_shapes = ret->n_boundary_shapes;
    if (n_shapes == 0 || !(sum_l > 0) || !(sum_b > 0)) {
        tseg_tx_warnf(sr, n_shapes == 0
                              ? "no retrieved shape has boundary statistics (a database written "
                                "before migration 003: run 'transeg ingest' on its sources "
                                "again to add them); the boundary prior is off"
                              : "the retrieved shapes' human segmentations never cut: the "
                                "boundary prior is off");
        return TSEG_OK;
    }
    tx->boundary_ratio = tseg_malloc_array(TSEG_BOUNDARY_CELLS, sizeof(double));
    if (!tx->boundary_ratio) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    double p0 = sum_b / sum_l, m = tx->params.boundary_prior_smoothing * (double)n_shapes;
    for (int32_t c = 0; c < TSEG_BOUNDARY_CELLS; c++) {
        double length = ret->boundary_length[c], cut = ret->boundary_cut[c];
        tx->boundary_ratio[c] = length + m > 0 ? (cut + m * p0) / (length + m) / p0 : 1.0;
    }
    tx->n_prior_shapes = n_shapes;
    return TSEG_OK;
}

/* The kind the task needs, and the warnings about what was retrieved. */
static tseg_status check_retrieval(tseg_transfer *tx, tseg_tx_reporter *sr, tseg_error *err)
{
    const tseg_retrieval *ret = &tx->retrieval;
    tseg_segmentation_kind want =
        tx->params.task == TSEG_TASK_LABEL ? TSEG_SEGMENTATION_LABELS : TSEG_SEGMENTATION_HUMAN;
    if (ret->kind != want)
        return tseg_error_set(err, TSEG_INVAL,
                              "transfer: the retrieval holds %s segmentations; "
                              "the %s needs %s ones",
                              ret->kind == TSEG_SEGMENTATION_LABELS ? "labeled" : "human",
                              tx->params.task == TSEG_TASK_LABEL ? "labeling" : "segmentation",
                              want == TSEG_SEGMENTATION_LABELS ? "labeled" : "human");
    if (ret->n_skipped > 0)
        tseg_tx_warnf(sr,
                      "%d retrieved shapes have no segmentation of the wanted kind and were "
                      "skipped",
                      (int)ret->n_skipped);
    if (ret->n_shapes < 1)
        return tseg_error_set(err, TSEG_NOTFOUND,
                              "transfer: no retrieved shape (of %d) has a segmentation of the "
                              "wanted kind",
                              (int)ret->n_considered);
    if (ret->n_usable < ret->n_wanted)
        tseg_tx_warnf(sr, "only %d shapes with segmentations could be retrieved (wanted %d)",
                      (int)ret->n_usable, (int)ret->n_wanted);
    double q = tx->params.unexplained_quantile;
    if (q > 0 && isfinite(ret->spread) && ret->shapes[0].distance > ret->spread)
        tseg_tx_warnf(sr,
                      "the nearest database shape is at signature distance %.3f, farther than "
                      "%.0f%% of the stored shapes are from their own nearest neighbour (%.3f): "
                      "the database may not explain this mesh, and the segmentation is a best "
                      "effort",
                      ret->shapes[0].distance, 100 * q, ret->spread);
    return TSEG_OK;
}

tseg_status tseg_transfer_retrieve(tseg_transfer *tx, tseg_retrieval *retrieval,
                                   const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_RETRIEVE, err);
    if (rc == TSEG_OK && !retrieval) rc = tseg_error_set(err, TSEG_INVAL, "transfer: no retrieval");
    if (rc == TSEG_OK && tx->stage_done[TSEG_STAGE_RETRIEVE])
        rc = tseg_error_set(err, TSEG_INVAL, "transfer: retrieve ran already");
    if (rc != TSEG_OK) {
        tseg_retrieval_free(retrieval);
        return rc;
    }
    double t0 = tseg_time_now();
    tseg_tx_reporter sr;
    tseg_tx_reporter_init(&sr, tx, rep);
    tx->retrieval = *retrieval;
    memset(retrieval, 0, sizeof *retrieval);
    tx->n_retrieved = tx->retrieval.n_shapes;
    rc = check_retrieval(tx, &sr, err);
    if (rc == TSEG_OK) rc = mode_counts(tx, err);
    if (rc != TSEG_OK) return rc;
    if (tx->params.task == TSEG_TASK_LABEL) {
        rc = tseg_tx_label_components(tx, err);
    } else {
        tx->segments = tx->retrieval.segments;
        memset(&tx->retrieval.segments, 0, sizeof tx->retrieval.segments);
        keep_mode_columns(tx);
    }
    if (rc != TSEG_OK) return rc;
    if (tx->segments.n < 1 || tx->segments.dims != TSEG_DESCRIBE_DIMS)
        return tseg_error_set(err, TSEG_NOTFOUND,
                              "transfer: the retrieved shapes hold %lld segments of %d dims",
                              (long long)tx->segments.n, (int)tx->segments.dims);
    rc = local_labels(tx, err);
    if (rc == TSEG_OK) rc = target_counts(tx, err);
    if (rc == TSEG_OK) rc = boundary_ratios(tx, &sr, err);
    if (rc != TSEG_OK) return rc;
    tx->stage_done[TSEG_STAGE_RETRIEVE] = 1;
    tx->stage_seconds[TSEG_STAGE_RETRIEVE] = tseg_time_now() - t0;
    return TSEG_OK;
}
