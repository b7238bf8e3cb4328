/*
 * candidates.c - the patches and candidates stages: the normalized-cut over-segmentation into
 * ~50 patches and the randomized cuts of the patch graph (patches.c, randcuts.c), the latter
 * under the cut prior.
 *
 * Cut prior (cut_prior_power gamma; docs/DESIGN.md): the randomized cuts run on the patch
 * graph with every edge's affinity weight times r^-gamma, r the length-weighted mean of the
 * boundary prior's likelihood ratios (retrieval.c) over the mesh edges between the two
 * patches, floored at 0.05 (1 where no edge has a cell), the two directions averaged so the
 * graph stays symmetric. Where the retrieved shapes' humans cut, the cuts become cheaper, so
 * the candidates follow them; everything after the cuts sees the original graph.
 *
 * References: method paper Sec. 3 (patches, randomized cuts, 80 per k); tseg_oversegment.h.
 */
#include "segment_int.h"

#include <math.h>
#include <string.h>

tseg_status tseg_transfer_patches(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_PATCHES, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_PATCHES]) return TSEG_OK;
    double t0 = tseg_time_now();
    tseg_tx_reporter sr;
    tseg_tx_reporter_init(&sr, tx, rep);
    /* The describe context already holds the canonical face order: reuse it. */
    tseg_patch_params pp = tx->params.patches;
    pp.face_order = tx->context->face_order;
    rc = tseg_patches_compute(tx->mesh, &tx->topology, &pp, &sr.rep, &tx->patches, err);
    if (rc != TSEG_OK) return rc;
    if (tx->patches.n_patches < 1 || tx->patches.n_faces != tx->mesh->n_faces)
        return tseg_error_set(err, TSEG_SOLVER, "transfer: patches: %d patches over %d faces",
                              (int)tx->patches.n_patches, (int)tx->patches.n_faces);
    tx->stage_done[TSEG_STAGE_PATCHES] = 1;
    tx->stage_seconds[TSEG_STAGE_PATCHES] = tseg_time_now() - t0;
    return TSEG_OK;
}

void tseg_tx_patch_edge_ratio_sums(const tseg_transfer *tx, double *len, double *ratio_len)
{
    /* Each interior mesh edge between two patches is seen once from each side and goes to
       the entry of that side. */
    const tseg_patches *pt = &tx->patches;
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = tx->topology.face_neighbors[3 * f + e];
            if (g < 0) continue;
            int32_t p = pt->face_patch[f], q = pt->face_patch[g];
            if (p == q) continue;
            int32_t cell = tseg_describe_edge_cell(tx->context, f, e);
            double l = tx->topology.edge_length[3 * f + e];
            if (cell < 0 || !(l > 0) || !isfinite(l)) continue;
            for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++)
                if (pt->adj[a] == q) {
                    len[a] += l;
                    ratio_len[a] += l * tx->boundary_ratio[cell];
                    break;
                }
        }
}

double tseg_tx_on_grid(double x)
{
    return nearbyint(x * 16777216.0) / 16777216.0;
}

/* The patch graph's weights under the cut prior, out_weight [n_adj]. */
static tseg_status cut_prior_weights(const tseg_transfer *tx, double *out_weight)
{
    const tseg_patches *pt = &tx->patches;
    int32_t np = pt->n_patches, n_adj = pt->adj_start[np];
    double *len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    double *ratio_len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    if (!len || !ratio_len) {
        tseg_free(len);
        tseg_free(ratio_len);
        return TSEG_NOMEM;
    }
    tseg_tx_patch_edge_ratio_sums(tx, len, ratio_len);
    for (int32_t a = 0; a < n_adj; a++) {
        double r = len[a] > 0 ? ratio_len[a] / len[a] : 1.0;
        if (r < 0.05) r = 0.05;
        r = tseg_tx_on_grid(r);
        out_weight[a] = pt->adj_weight[a] * pow(r, -tx->params.cut_prior_power);
    }
    for (int32_t p = 0; p < np; p++)
        for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++) {
            int32_t q = pt->adj[a];
            if (q < p) continue;
            for (int32_t b = pt->adj_start[q]; b < pt->adj_start[q + 1]; b++)
                if (pt->adj[b] == p) {
                    double v = 0.5 * (out_weight[a] + out_weight[b]);
                    out_weight[a] = out_weight[b] = v;
                    break;
                }
        }
    tseg_free(len);
    tseg_free(ratio_len);
    return TSEG_OK;
}

tseg_status tseg_transfer_candidates(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_CANDIDATES, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_CANDIDATES]) return TSEG_OK;
    double t0 = tseg_time_now();
    tseg_tx_reporter sr;
    tseg_tx_reporter_init(&sr, tx, rep);
    tseg_patches graph = tx->patches;
    double *weight = NULL;
    if (tx->params.cut_prior_power > 0 && tx->boundary_ratio) {
        int32_t n_adj = tx->patches.adj_start[tx->patches.n_patches];
        weight = tseg_malloc_array((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
        if (!weight || cut_prior_weights(tx, weight) != TSEG_OK) {
            tseg_free(weight);
            return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        }
        graph.adj_weight = weight;
    }
    rc = tseg_candidates_generate(&graph, tx->ks, tx->n_ks, &tx->params.candidates, &sr.rep,
                                  &tx->candidates, err);
    tseg_free(weight);
    if (rc != TSEG_OK) return rc;
    if (tx->candidates.n_segments < 1)
        return tseg_error_set(err, TSEG_SOLVER, "transfer: no candidate segments");
    tx->stage_done[TSEG_STAGE_CANDIDATES] = 1;
    tx->stage_seconds[TSEG_STAGE_CANDIDATES] = tseg_time_now() - t0;
    return TSEG_OK;
}
