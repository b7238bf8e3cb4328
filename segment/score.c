/*
 * score.c - the describe and score stages: the 79-D descriptor of every candidate segment
 * (a union of patches, described from the patches' sums: tseg_describe_union) with the
 * query's describe context, then the L2 pruning and the L1
 * reconstruction energies of Eq. 1 against X (sparse.c); and the same for a segmentation the
 * caller gives (tseg_transfer_set_segmentation, for labeling it as it is).
 *
 * The whole-component segmentation (the first generated one) always survives the pruning:
 * it is the selection ILP's fallback cover.
 *
 * References: method paper Sec. 4.1 (Eq. 1, the 20% pruning); describe/tseg_describe.h.
 */
#include "segment_int.h"

#include <string.h>

tseg_status tseg_tx_group_faces(int32_t n_groups, int32_t n_faces, const int32_t *face_group,
                                int32_t **out_start, int32_t **out_faces)
{
    int32_t *start = tseg_calloc((size_t)n_groups + 1, sizeof(int32_t));
    int32_t *faces = tseg_malloc_array((size_t)(n_faces > 0 ? n_faces : 1), sizeof(int32_t));
    int32_t *fill = tseg_calloc((size_t)n_groups + 1, sizeof(int32_t));
    if (!start || !faces || !fill) {
        tseg_free(start);
        tseg_free(faces);
        tseg_free(fill);
        return TSEG_NOMEM;
    }
    for (int32_t f = 0; f < n_faces; f++)
        start[face_group[f] + 1]++;
    for (int32_t g = 0; g < n_groups; g++)
        start[g + 1] += start[g];
    for (int32_t f = 0; f < n_faces; f++) {
        int32_t g = face_group[f];
        faces[start[g] + fill[g]++] = f;
    }
    tseg_free(fill);
    *out_start = start;
    *out_faces = faces;
    return TSEG_OK;
}

/* The candidates' descriptors, a chunk of candidates per call (tseg_tx_chunk_fn); faces
   [n_workers][n_faces] is per-worker scratch. */
typedef struct describe_job {
    tseg_transfer *tx;
    const tseg_describe_parts *parts; /* the patches */
    int32_t offset; /* the call's items [begin, end) are candidates offset + [begin, end) */
} describe_job;

static tseg_status describe_chunk(void *user, int worker, int32_t begin, int32_t end,
                                  tseg_error *err)
{
    const describe_job *job = user;
    tseg_transfer *tx = job->tx;
    const tseg_candidates *cand = &tx->candidates;
    (void)worker;
    for (int32_t i = job->offset + begin; i < job->offset + end; i++) {
        int32_t first = cand->seg_start[i], n = cand->seg_start[i + 1] - first;
        tseg_status rc =
            tseg_describe_union(job->parts, cand->seg_patches + first, n,
                                tx->candidate_descriptors + (size_t)i * TSEG_DESCRIBE_DIMS);
        if (rc == TSEG_INVAL)
            return tseg_error_set(err, TSEG_SOLVER, "transfer: candidate %d has a patch out of "
                                  "range or twice", (int)i);
        if (rc != TSEG_OK)
            return tseg_error_set(err, rc, "transfer: describing candidate %d (%d patches): %s",
                                  (int)i, (int)n, tseg_status_str(rc));
    }
    return TSEG_OK;
}

/* Candidates per progress report (and cancellation check) of the describe and score stages,
   and per chunk handed to a worker. */
#define STAGE_BLOCK 256
#define STAGE_CHUNK 16

tseg_status tseg_transfer_describe(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_DESCRIBE, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_DESCRIBE]) return TSEG_OK;
    double t0 = tseg_time_now();
    const tseg_candidates *cand = &tx->candidates;
    tseg_describe_parts *parts = NULL;
    int n_threads = tx->params.threads > 0 ? tx->params.threads : 1;
    for (int32_t f = 0; f < tx->patches.n_faces; f++)
        if (tx->patches.face_patch[f] < 0 || tx->patches.face_patch[f] >= tx->patches.n_patches)
            return tseg_error_set(err, TSEG_SOLVER, "transfer: face %d has patch %d of %d", (int)f,
                                  (int)tx->patches.face_patch[f], (int)tx->patches.n_patches);
    /* Candidates are unions of patches: each one's descriptor from its patches' sums. */
    rc = tseg_describe_parts_create(tx->context, tx->patches.face_patch, tx->patches.n_patches,
                                    &parts);
    if (rc != TSEG_OK)
        return tseg_error_set(err, rc, "transfer: preparing the patches' descriptor sums: %s",
                              tseg_status_str(rc));
    tx->candidate_descriptors =
        tseg_malloc_array((size_t)cand->n_segments * TSEG_DESCRIBE_DIMS, sizeof(double));
    if (!tx->candidate_descriptors) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory (%d candidates)",
                            (int)cand->n_segments);
        goto done;
    }
    describe_job job = {tx, parts, 0};
    for (int32_t b = 0; b < cand->n_segments; b += STAGE_BLOCK) {
        int32_t m = cand->n_segments - b < STAGE_BLOCK ? cand->n_segments - b : STAGE_BLOCK;
        job.offset = b;
        rc = tseg_tx_parallel(n_threads, m, STAGE_CHUNK, describe_chunk, &job, err);
        if (rc != TSEG_OK) goto done;
        if (tseg_report_progress(rep, "describe", b + m, cand->n_segments)) {
            rc = tseg_error_set(err, TSEG_CANCELED, "transfer: canceled");
            goto done;
        }
    }
    tx->stage_done[TSEG_STAGE_DESCRIBE] = 1;
    tx->stage_seconds[TSEG_STAGE_DESCRIBE] = tseg_time_now() - t0;
done:
    tseg_describe_parts_destroy(parts);
    if (rc != TSEG_OK) {
        tseg_free(tx->candidate_descriptors);
        tx->candidate_descriptors = NULL;
    }
    return rc;
}

/* --------------------------------------------------------------- score */

/* The L1 codes of kept candidates offset + [begin, end) (tseg_tx_chunk_fn). */
typedef struct l1_job {
    const tseg_sparse_dictionary *dict;
    const double *y;
    tseg_sparse_code *codes;
    int32_t offset;
} l1_job;

static tseg_status l1_chunk(void *user, int worker, int32_t begin, int32_t end, tseg_error *err)
{
    const l1_job *job = user;
    (void)worker;
    int32_t first = job->offset + begin;
    return tseg_sparse_l1_solve(job->dict, job->y + (size_t)first * TSEG_DESCRIBE_DIMS,
                                end - begin, job->codes + first, err);
}

static tseg_status ensure_dictionary(tseg_transfer *tx, tseg_error *err)
{
    if (tx->dictionary) return TSEG_OK;
    return tseg_sparse_dictionary_create(tx->segments.descriptors, (int32_t)tx->segments.n,
                                         tx->segments.dims, &tx->params.sparse, &tx->dictionary,
                                         err);
}

tseg_status tseg_transfer_score(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_SCORE, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_SCORE]) return TSEG_OK;
    double t0 = tseg_time_now();
    const tseg_candidates *cand = &tx->candidates;
    int32_t n = cand->n_segments;
    double *y = NULL;
    int32_t *kept_index = NULL;
    tseg_sparse_code *kept_codes = NULL;
    rc = ensure_dictionary(tx, err);
    if (rc != TSEG_OK) return rc;
    tx->l2_errors = tseg_malloc_array((size_t)n, sizeof(double));
    tx->is_kept = tseg_calloc((size_t)n, 1);
    tx->codes = tseg_calloc((size_t)n, sizeof(tseg_sparse_code));
    if (!tx->l2_errors || !tx->is_kept || !tx->codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    rc = tseg_sparse_l2_errors(tx->dictionary, tx->candidate_descriptors, n, tx->l2_errors, err);
    if (rc != TSEG_OK) goto done;
    tx->n_kept =
        tseg_sparse_prefilter(tx->l2_errors, cand->is_forced, n, &tx->params.sparse, tx->is_kept);
    /* The whole-component segmentation (segmentation 0) must survive: it is the fallback
       cover of the selection ILP. */
    if (cand->n_segmentations > 0 && cand->segm_start)
        for (int32_t t = cand->segm_start[0]; t < cand->segm_start[1]; t++) {
            int32_t s = cand->segm_segments[t];
            if (s >= 0 && s < n && !tx->is_kept[s]) {
                tx->is_kept[s] = 1;
                tx->n_kept++;
            }
        }
    y = tseg_malloc_array((size_t)tx->n_kept * TSEG_DESCRIBE_DIMS, sizeof(double));
    kept_index = tseg_malloc_array((size_t)tx->n_kept, sizeof(int32_t));
    kept_codes = tseg_calloc((size_t)tx->n_kept, sizeof(tseg_sparse_code));
    if (!y || !kept_index || !kept_codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    int32_t k = 0;
    for (int32_t i = 0; i < n; i++)
        if (tx->is_kept[i]) {
            kept_index[k] = i;
            memcpy(y + (size_t)k * TSEG_DESCRIBE_DIMS,
                   tx->candidate_descriptors + (size_t)i * TSEG_DESCRIBE_DIMS,
                   TSEG_DESCRIBE_DIMS * sizeof(double));
            k++;
        }
    /* Solve in blocks so progress can be reported (and canceled). */
    l1_job job = {tx->dictionary, y, kept_codes, 0};
    for (int32_t s = 0; s < tx->n_kept; s += STAGE_BLOCK) {
        int32_t m = tx->n_kept - s < STAGE_BLOCK ? tx->n_kept - s : STAGE_BLOCK;
        job.offset = s;
        rc = tseg_tx_parallel(tx->params.threads, m, STAGE_CHUNK / 4, l1_chunk, &job, err);
        if (rc != TSEG_OK) goto done;
        if (tseg_report_progress(rep, "score", s + m, tx->n_kept)) {
            rc = tseg_error_set(err, TSEG_CANCELED, "transfer: canceled");
            goto done;
        }
    }
    for (int32_t t = 0; t < tx->n_kept; t++) {
        tx->codes[kept_index[t]] = kept_codes[t];
        memset(&kept_codes[t], 0, sizeof kept_codes[t]);
    }
    tx->stage_done[TSEG_STAGE_SCORE] = 1;
    tx->stage_seconds[TSEG_STAGE_SCORE] = tseg_time_now() - t0;
done:
    if (kept_codes) tseg_sparse_codes_free(kept_codes, tx->n_kept);
    tseg_free(kept_codes);
    tseg_free(y);
    tseg_free(kept_index);
    if (rc != TSEG_OK) {
        if (tx->codes) tseg_sparse_codes_free(tx->codes, n);
        tseg_free(tx->codes);
        tseg_free(tx->l2_errors);
        tseg_free(tx->is_kept);
        tx->codes = NULL;
        tx->l2_errors = NULL;
        tx->is_kept = NULL;
        tx->n_kept = 0;
    }
    return rc;
}

int32_t tseg_tx_renumber_by_first_face(int32_t n_faces, int32_t n_ids, int32_t *face_ids,
                                       int32_t *out_old_of_new)
{
    int32_t *map = tseg_malloc_array((size_t)(n_ids > 0 ? n_ids : 1), sizeof(int32_t));
    if (!map) return -1;
    for (int32_t i = 0; i < n_ids; i++)
        map[i] = -1;
    int32_t next = 0;
    for (int32_t f = 0; f < n_faces; f++) {
        int32_t old = face_ids[f];
        if (map[old] < 0) {
            map[old] = next;
            if (out_old_of_new) out_old_of_new[next] = old;
            next++;
        }
        face_ids[f] = map[old];
    }
    tseg_free(map);
    return next;
}

/* --------------------------------------------------------------- given segmentation */

tseg_status tseg_transfer_set_segmentation(tseg_transfer *tx, const int32_t *face_segment,
                                           int32_t n_segments, const tseg_reporter *rep,
                                           tseg_error *err)
{
    if (tx && tx->proxy_fine)
        return tseg_tx_proxy_set_segmentation(tx, face_segment, n_segments, rep, err);
    (void)rep;
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_PATCHES, err);
    if (rc != TSEG_OK) return rc;
    int32_t n_faces = tx->mesh->n_faces;
    double *desc = NULL;
    if (!face_segment || n_segments < 1)
        return tseg_error_set(err, TSEG_INVAL, "transfer: empty segmentation");
    for (int32_t f = 0; f < n_faces; f++)
        if (face_segment[f] < 0 || face_segment[f] >= n_segments)
            return tseg_error_set(err, TSEG_FORMAT, "segmentation: face %d has segment %d of %d",
                                  (int)f, (int)face_segment[f], (int)n_segments);
    tseg_tx_free_output(tx);
    double t0 = tseg_time_now();
    tx->face_segment = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    if (!tx->face_segment) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    memcpy(tx->face_segment, face_segment, (size_t)n_faces * sizeof(int32_t));
    /* compact ids (a .seg file may skip ids) */
    tx->n_segments = tseg_tx_renumber_by_first_face(n_faces, n_segments, tx->face_segment, NULL);
    if (tx->n_segments < 0) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    desc = tseg_malloc_array((size_t)tx->n_segments * TSEG_DESCRIBE_DIMS, sizeof(double));
    tx->segment_candidate = tseg_malloc_array((size_t)tx->n_segments, sizeof(int32_t));
    tx->segment_codes = tseg_calloc((size_t)tx->n_segments, sizeof(tseg_sparse_code));
    if (!desc || !tx->segment_candidate || !tx->segment_codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t s = 0; s < tx->n_segments; s++)
        tx->segment_candidate[s] = -1;
    rc = tseg_describe_segmentation(tx->context, tx->face_segment, tx->n_segments, desc);
    if (rc != TSEG_OK) {
        rc = tseg_error_set(err, rc, "transfer: describing the given segments: %s",
                            tseg_status_str(rc));
        goto done;
    }
    rc = ensure_dictionary(tx, err);
    if (rc != TSEG_OK) goto done;
    rc = tseg_sparse_l1_solve(tx->dictionary, desc, tx->n_segments, tx->segment_codes, err);
    if (rc != TSEG_OK) goto done;
    tx->stage_seconds[TSEG_STAGE_SCORE] = tseg_time_now() - t0;
done:
    tseg_free(desc);
    if (rc != TSEG_OK) tseg_tx_free_output(tx);
    return rc;
}
