/*
 * select_terms.c - the selection's cost terms beyond Eq. 1's energies (docs/DESIGN.md):
 *
 *   boundary term     gamma B_i, B_i the length of candidate i's boundary that the generated
 *                     segmentations rarely cut (the partition function P(e));
 *   boundary prior    - beta r_i, r_i the mean cut-likelihood ratio along its boundary of
 *                     where the retrieved shapes' humans cut;
 *   thickness contrast - w_c c_i, c_i the |difference| of its mean log shape diameter and
 *                     that of the patches just outside it.
 *
 * Each is [n_candidates]; selection.c combines them into the Eq. 2 costs.
 *
 * References: method paper Sec. 4.2 (Eq. 2); Golovinskiy & Funkhouser 2008 (P(e)); Shapira,
 * Shamir, Cohen-Or 2008 (the shape diameter).
 */
#include "segment_int.h"

#include <math.h>
#include <string.h>

/* Sums over the patch-graph entries leaving candidate i (from one of its patches to a patch
   outside it) of values[k][a], for nv per-entry arrays; in [n_patches] is scratch, all 0 on
   entry and on return. */
static void candidate_boundary_sums(const tseg_patches *pt, const tseg_candidates *cand, int32_t i,
                                    uint8_t *in, int nv, const double *const *values,
                                    double *out_sums)
{
    for (int k = 0; k < nv; k++)
        out_sums[k] = 0;
    for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
        in[cand->seg_patches[q]] = 1;
    for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++) {
        int32_t p = cand->seg_patches[q];
        for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++)
            if (!in[pt->adj[a]])
                for (int k = 0; k < nv; k++)
                    out_sums[k] += values[k][a];
    }
    for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
        in[cand->seg_patches[q]] = 0;
}

/*
 * Boundary weakness of every candidate (boundary_weight): P(e) = the fraction of the
 * generated segmentations of at most k_max segments (0: all), the whole-component one
 * excepted, whose segments lie on different sides of patch-graph edge e - the partition
 * function of Golovinskiy & Funkhouser 2008 over our segmentations. Then out_b[i] = sum over
 * edges e leaving candidate i of length(e) (1 - P(e)) / L, L = the total patch-graph edge
 * length, so a cover's sum is twice the normalised length of its rarely-cut boundary. Only
 * for valid candidates (as the describe stage checked).
 */
tseg_status tseg_tx_boundary_weakness(const tseg_patches *pt, const tseg_candidates *cand,
                                      int32_t k_max, double *out_b)
{
    int32_t np = pt->n_patches, n = cand->n_segments;
    int32_t n_adj = pt->adj_start[np];
    double *cut = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    int32_t *label = tseg_malloc_array((size_t)np, sizeof(int32_t));
    uint8_t *in = tseg_calloc((size_t)np, 1);
    if (!cut || !label || !in) {
        tseg_free(cut);
        tseg_free(label);
        tseg_free(in);
        return TSEG_NOMEM;
    }
    int32_t n_used = 0;
    for (int32_t j = 1; j < cand->n_segmentations; j++) {
        if (k_max > 0 && cand->segm_k && cand->segm_k[j] > k_max) continue;
        for (int32_t p = 0; p < np; p++)
            label[p] = -1;
        for (int32_t t = cand->segm_start[j]; t < cand->segm_start[j + 1]; t++) {
            int32_t s = cand->segm_segments[t];
            for (int32_t q = cand->seg_start[s]; q < cand->seg_start[s + 1]; q++)
                label[cand->seg_patches[q]] = t;
        }
        for (int32_t p = 0; p < np; p++)
            for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++)
                if (label[p] != label[pt->adj[a]]) cut[a] += 1.0;
        n_used++;
    }
    double total_length = 0;
    for (int32_t a = 0; a < n_adj; a++) {
        cut[a] = n_used > 0 ? cut[a] / (double)n_used : 0.0;
        total_length += 0.5 * pt->adj_length[a]; /* each edge appears twice in the CSR */
    }
    /* cut[a] becomes the entry's weakness len(e) (1 - P(e)) */
    for (int32_t a = 0; a < n_adj; a++)
        cut[a] = pt->adj_length[a] * (1.0 - cut[a]);
    const double *values[1] = {cut};
    for (int32_t i = 0; i < n; i++) {
        double b = 0;
        candidate_boundary_sums(pt, cand, i, in, 1, values, &b);
        out_b[i] = total_length > 0 ? b / total_length : 0.0;
    }
    tseg_free(cut);
    tseg_free(label);
    tseg_free(in);
    return TSEG_OK;
}

/*
 * The boundary prior of every candidate (params.boundary_prior_weight): the length-weighted
 * mean, over the mesh edges on the candidate's boundary (between one of its patches and a
 * patch outside it), of the likelihood ratio P(c) / p0 of the edge's cell
 * (retrieval.c): above 1 where the retrieved shapes' humans cut more often than on
 * average. A candidate without boundary (a whole component) scores 0. out_score
 * [n_candidates].
 */
tseg_status tseg_tx_boundary_prior_scores(const tseg_transfer *tx, double *out_score)
{
    const tseg_patches *pt = &tx->patches;
    const tseg_candidates *cand = &tx->candidates;
    int32_t np = pt->n_patches, n_adj = pt->adj_start[np];
    double *len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    double *ratio_len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    uint8_t *in = tseg_calloc((size_t)np, 1);
    if (!len || !ratio_len || !in) {
        tseg_free(len);
        tseg_free(ratio_len);
        tseg_free(in);
        return TSEG_NOMEM;
    }
    tseg_tx_patch_edge_ratio_sums(tx, len, ratio_len);
    const double *values[2] = {len, ratio_len};
    for (int32_t i = 0; i < cand->n_segments; i++) {
        double sums[2];
        candidate_boundary_sums(pt, cand, i, in, 2, values, sums);
        out_score[i] = sums[0] > 0 ? sums[1] / sums[0] : 0.0;
    }
    tseg_free(len);
    tseg_free(ratio_len);
    tseg_free(in);
    return TSEG_OK;
}

/*
 * Thickness contrast of every candidate (params.contrast_weight): |mean log SDF of the
 * candidate - mean log SDF of the patches adjacent to it from outside|, both area-weighted
 * over the patches' faces (ctx->sdf, the filled shape diameter; faces without a positive
 * value are left out). A log ratio, so unchanged by scale; pose-oblivious as the SDF is. A
 * candidate without outside neighbours (a whole component) scores 0. out_c [n_candidates].
 */
tseg_status tseg_tx_contrast_scores(const tseg_transfer *tx, double *out_c)
{
    const tseg_patches *pt = &tx->patches;
    const tseg_candidates *cand = &tx->candidates;
    int32_t np = pt->n_patches;
    double *log_sdf = tseg_calloc((size_t)np, sizeof(double));
    double *area = tseg_calloc((size_t)np, sizeof(double));
    int32_t *mark = tseg_malloc_array((size_t)np, sizeof(int32_t));
    if (!log_sdf || !area || !mark) {
        tseg_free(log_sdf);
        tseg_free(area);
        tseg_free(mark);
        return TSEG_NOMEM;
    }
    for (int32_t f = 0; f < tx->mesh->n_faces; f++) {
        double v = tx->context->sdf[f], a = tx->context->face_areas[f];
        if (!(v > 0) || !isfinite(v) || !(a > 0) || !isfinite(a)) continue;
        int32_t p = pt->face_patch[f];
        log_sdf[p] += a * log(v);
        area[p] += a;
    }
    for (int32_t p = 0; p < np; p++) {
        if (area[p] > 0) log_sdf[p] /= area[p];
        mark[p] = -1;
    }
    /* mark[p] = i: patch p is inside candidate i (2 i) or already counted outside (2 i + 1). */
    for (int32_t i = 0; i < cand->n_segments; i++) {
        double in_sum = 0, in_area = 0, out_sum = 0, out_area = 0;
        for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
            mark[cand->seg_patches[q]] = 2 * i;
        for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++) {
            int32_t p = cand->seg_patches[q];
            in_sum += area[p] * log_sdf[p];
            in_area += area[p];
            for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++) {
                int32_t o = pt->adj[a];
                if (mark[o] == 2 * i || mark[o] == 2 * i + 1) continue;
                mark[o] = 2 * i + 1;
                out_sum += area[o] * log_sdf[o];
                out_area += area[o];
            }
        }
        out_c[i] = in_area > 0 && out_area > 0
                       ? tseg_tx_on_grid(fabs(in_sum / in_area - out_sum / out_area))
                       : 0.0;
    }
    tseg_free(log_sdf);
    tseg_free(area);
    tseg_free(mark);
    return TSEG_OK;
}
