/*
 * selection.c - the select stage: the Eq. 2 cost of every kept candidate, the target count,
 * the selection ILP (select.c) and the output segmentation.
 *
 * Costs (docs/DESIGN.md for each departure): candidate i costs
 *     w ((area_i / area) E_i + gamma B_i) - alpha' - beta r_i - w_c c_i,
 * E_i of Eq. 1 weighted by the candidate's area fraction (with the paper's unweighted sum,
 * covers of small well-reconstructed pieces plus one big leftover win), B_i, r_i and c_i the
 * terms of select_terms.c, alpha' = boundary_prior_alpha while the boundary prior is on (else
 * Eq. 2's alpha). With oracle references the costs are instead the candidates' Rand
 * disagreement with them (oracle.c), without reward.
 *
 * Target count: k~ = round(sum_r w_r k_q(r) / sum_r w_r), w_r = 1 / (rank + 1). auto_k
 * bounded keeps Eq. 2 within [round(k_low k~), round(k_high k~)], the range the candidates
 * were generated for (Sec. 3); retrieved fixes k = round(k_scale k~) (Eq. 5); eq2 is the
 * paper's Eq. 2 alone. select.fixed_k > 0 overrides all three.
 *
 * References: method paper Sec. 4.2, Eq. 2-6.
 */
#include "segment_int.h"

#include <math.h>
#include <string.h>

static tseg_status copy_code(const tseg_sparse_code *src, tseg_sparse_code *dst)
{
    *dst = *src;
    dst->indices = NULL;
    dst->weights = NULL;
    if (src->n_nonzero > 0) {
        dst->indices = tseg_malloc_array((size_t)src->n_nonzero, sizeof(int32_t));
        dst->weights = tseg_malloc_array((size_t)src->n_nonzero, sizeof(double));
        if (!dst->indices || !dst->weights) {
            tseg_free(dst->indices);
            tseg_free(dst->weights);
            memset(dst, 0, sizeof *dst);
            return TSEG_NOMEM;
        }
        memcpy(dst->indices, src->indices, (size_t)src->n_nonzero * sizeof(int32_t));
        memcpy(dst->weights, src->weights, (size_t)src->n_nonzero * sizeof(double));
    }
    return TSEG_OK;
}

/* k~: the rank-weighted mean of the retrieved shapes' counts, rounded, at least 1. */
static int32_t retrieved_k(const tseg_transfer *tx)
{
    double sum = 0, wsum = 0;
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        double w = 1.0 / (double)(r + 1);
        sum += w * tx->kq[r];
        wsum += w;
    }
    int32_t k = wsum > 0 ? (int32_t)lround(sum / wsum) : 1;
    return k < 1 ? 1 : k;
}

/* The kept candidates' problem: kept [m] candidate indices, their costs, the CSR of their
   patches, the fallback cover in local indices. */
typedef struct select_problem {
    int32_t m;
    int32_t *kept, *local_of, *start, *patches, *fallback;
    int32_t n_fallback;
    double *energy;
} select_problem;

static void select_problem_free(select_problem *sp)
{
    tseg_free(sp->kept);
    tseg_free(sp->local_of);
    tseg_free(sp->start);
    tseg_free(sp->patches);
    tseg_free(sp->fallback);
    tseg_free(sp->energy);
    memset(sp, 0, sizeof *sp);
}

/* The kept candidates, their base costs (rand_cost, or the area-weighted E_i plus the
   boundary term), their patches and the fallback cover. */
static tseg_status build_problem(const tseg_transfer *tx, const double *rand_cost,
                                 select_problem *sp)
{
    const tseg_candidates *cand = &tx->candidates;
    int32_t n = cand->n_segments, m = tx->n_kept, np = tx->patches.n_patches;
    memset(sp, 0, sizeof *sp);
    sp->m = m;
    sp->kept = tseg_malloc_array((size_t)m, sizeof(int32_t));
    sp->local_of = tseg_malloc_array((size_t)n, sizeof(int32_t));
    sp->start = tseg_malloc_array((size_t)m + 1, sizeof(int32_t));
    sp->energy = tseg_malloc_array((size_t)m, sizeof(double));
    sp->fallback = tseg_malloc_array((size_t)np, sizeof(int32_t));
    if (!sp->kept || !sp->local_of || !sp->start || !sp->energy || !sp->fallback) return TSEG_NOMEM;
    double mesh_area = 0;
    for (int32_t q = 0; q < np; q++)
        mesh_area += tx->patches.patch_area[q];
    int32_t total = 0, k = 0;
    for (int32_t i = 0; i < n; i++) {
        sp->local_of[i] = -1;
        if (!tx->is_kept[i]) continue;
        sp->local_of[i] = k;
        sp->kept[k] = i;
        if (rand_cost) {
            sp->energy[k] = rand_cost[i];
        } else {
            sp->energy[k] = tx->codes[i].energy;
            if (mesh_area > 0) {
                double area = 0;
                for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
                    area += tx->patches.patch_area[cand->seg_patches[q]];
                sp->energy[k] *= area / mesh_area;
            }
            if (tx->boundary_weakness)
                sp->energy[k] += tx->params.boundary_weight * tx->boundary_weakness[i];
        }
        k++;
        total += cand->seg_start[i + 1] - cand->seg_start[i];
    }
    sp->patches = tseg_malloc_array((size_t)(total > 0 ? total : 1), sizeof(int32_t));
    if (!sp->patches) return TSEG_NOMEM;
    sp->start[0] = 0;
    for (int32_t t = 0; t < m; t++) {
        int32_t i = sp->kept[t], len = cand->seg_start[i + 1] - cand->seg_start[i];
        memcpy(sp->patches + sp->start[t], cand->seg_patches + cand->seg_start[i],
               (size_t)len * sizeof(int32_t));
        sp->start[t + 1] = sp->start[t] + len;
    }
    if (cand->n_segmentations > 0 && cand->segm_start)
        for (int32_t t = cand->segm_start[0]; t < cand->segm_start[1]; t++) {
            int32_t s = cand->segm_segments[t];
            if (s >= 0 && s < n && sp->local_of[s] >= 0 && sp->n_fallback < np)
                sp->fallback[sp->n_fallback++] = sp->local_of[s];
        }
    return TSEG_OK;
}

/* The rewards of the boundary prior and the thickness contrast, in the units of the costs
   (divided by the error weight); the boundary prior's alpha replaces Eq. 2's. */
static tseg_status add_rewards(tseg_transfer *tx, select_problem *sp, tseg_select_params *params)
{
    int32_t n = tx->candidates.n_segments;
    if (tx->boundary_ratio && tx->params.boundary_prior_weight > 0 && params->error_weight > 0) {
        tx->boundary_prior = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!tx->boundary_prior || tseg_tx_boundary_prior_scores(tx, tx->boundary_prior) != TSEG_OK)
            return TSEG_NOMEM;
        params->alpha = tx->params.boundary_prior_alpha;
        for (int32_t t = 0; t < sp->m; t++)
            sp->energy[t] -= tx->params.boundary_prior_weight * tx->boundary_prior[sp->kept[t]] /
                             params->error_weight;
    }
    if (tx->params.contrast_weight > 0 && params->error_weight > 0) {
        tx->contrast = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!tx->contrast || tseg_tx_contrast_scores(tx, tx->contrast) != TSEG_OK)
            return TSEG_NOMEM;
        for (int32_t t = 0; t < sp->m; t++)
            sp->energy[t] -=
                tx->params.contrast_weight * tx->contrast[sp->kept[t]] / params->error_weight;
    }
    return TSEG_OK;
}

/* The count constraint from auto_k (when select.fixed_k is not set). */
static void count_bounds(const tseg_transfer *tx, tseg_select_params *params)
{
    if (params->fixed_k > 0) return;
    if (tx->params.auto_k == TSEG_AUTO_K_RETRIEVED) {
        params->fixed_k = (int32_t)lround(tx->params.k_scale * (double)tx->k_retrieved);
        if (params->fixed_k < 1) params->fixed_k = 1;
    } else if (tx->params.auto_k == TSEG_AUTO_K_BOUNDED) {
        params->k_lower = (int32_t)lround(tx->params.k_low * (double)tx->k_retrieved);
        params->k_upper = (int32_t)lround(tx->params.k_high * (double)tx->k_retrieved);
        if (params->k_lower < 1) params->k_lower = 1;
        if (params->k_upper < params->k_lower) params->k_upper = params->k_lower;
    }
}

/* tx->face_segment, segment_candidate and segment_codes from tx->selection (candidate ids). */
static tseg_status output_segmentation(tseg_transfer *tx, tseg_error *err)
{
    const tseg_candidates *cand = &tx->candidates;
    int32_t np = tx->patches.n_patches, n_sel = tx->selection.n_selected;
    int32_t *patch_seg = tseg_malloc_array((size_t)np, sizeof(int32_t));
    int32_t *old_of_new = tseg_malloc_array((size_t)(n_sel + 1), sizeof(int32_t));
    tx->face_segment = tseg_malloc_array((size_t)tx->mesh->n_faces, sizeof(int32_t));
    tseg_status rc = TSEG_OK;
    if (!patch_seg || !old_of_new || !tx->face_segment) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t p = 0; p < np; p++)
        patch_seg[p] = -1;
    for (int32_t t = 0; t < n_sel; t++) {
        int32_t i = tx->selection.selected[t];
        for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
            patch_seg[cand->seg_patches[q]] = t;
    }
    for (int32_t f = 0; f < tx->mesh->n_faces; f++) {
        int32_t s = patch_seg[tx->patches.face_patch[f]];
        if (s < 0) {
            rc = tseg_error_set(err, TSEG_SOLVER, "transfer: face %d is in no selected segment",
                                (int)f);
            goto done;
        }
        tx->face_segment[f] = s;
    }
    tx->n_segments =
        tseg_tx_renumber_by_first_face(tx->mesh->n_faces, n_sel, tx->face_segment, old_of_new);
    if (tx->n_segments < 0) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    tx->segment_candidate = tseg_malloc_array((size_t)tx->n_segments, sizeof(int32_t));
    tx->segment_codes = tseg_calloc((size_t)tx->n_segments, sizeof(tseg_sparse_code));
    if (!tx->segment_candidate || !tx->segment_codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t s = 0; s < tx->n_segments; s++) {
        int32_t i = tx->selection.selected[old_of_new[s]];
        tx->segment_candidate[s] = i;
        if (copy_code(&tx->codes[i], &tx->segment_codes[s]) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
done:
    tseg_free(patch_seg);
    tseg_free(old_of_new);
    return rc;
}

tseg_status tseg_transfer_select(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    if (tx && tx->proxy_fine) return tseg_tx_proxy_select(tx, rep, err);
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_SELECT, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_SELECT]) return TSEG_OK;
    double t0 = tseg_time_now();
    tseg_tx_reporter sr;
    tseg_tx_reporter_init(&sr, tx, rep);
    const tseg_candidates *cand = &tx->candidates;
    int32_t n = cand->n_segments;
    double *rand_cost = NULL; /* [n] the oracle's costs */
    select_problem sp;
    memset(&sp, 0, sizeof sp);
    tseg_tx_free_output(tx);
    tx->k_retrieved = retrieved_k(tx);
    if (tx->n_references > 0) {
        rand_cost = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!rand_cost) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        rc =
            tseg_oracle_costs(&tx->patches, cand, tx->n_references, tx->references, rand_cost, err);
        if (rc != TSEG_OK) goto done;
    } else if (tx->params.boundary_weight != 0) {
        int32_t k_max =
            tx->params.boundary_k_factor > 0
                ? (int32_t)lround(tx->params.boundary_k_factor * (double)tx->k_retrieved)
                : 0;
        tx->boundary_weakness = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!tx->boundary_weakness || tseg_tx_boundary_weakness(&tx->patches, cand, k_max,
                                                                tx->boundary_weakness) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
    tseg_select_params params = tx->params.select;
    if (build_problem(tx, rand_cost, &sp) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    if (rand_cost) {
        /* The costs are Rand disagreements: no reward per segment (Eq. 2's alpha). */
        params.alpha = 0;
        params.error_weight = 1;
    } else if (add_rewards(tx, &sp, &params) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    count_bounds(tx, &params);
    rc = tseg_select_solve(tx->patches.n_patches, sp.m, sp.start, sp.patches, sp.energy,
                           sp.fallback, sp.n_fallback, &params, &sr.rep, &tx->selection, err);
    if (rc != TSEG_OK) goto done;
    /* selection -> candidate indices */
    for (int32_t t = 0; t < tx->selection.n_selected; t++)
        tx->selection.selected[t] = sp.kept[tx->selection.selected[t]];
    rc = output_segmentation(tx, err);
    if (rc != TSEG_OK) goto done;
    if (tx->n_segments == 1 && tx->params.select.fixed_k != 1)
        tseg_tx_warnf(&sr, "the selection kept the whole mesh as one segment");
    tx->stage_done[TSEG_STAGE_SELECT] = 1;
    tx->stage_seconds[TSEG_STAGE_SELECT] = tseg_time_now() - t0;
done:
    select_problem_free(&sp);
    tseg_free(rand_cost);
    if (rc != TSEG_OK) tseg_tx_free_output(tx);
    return rc;
}
