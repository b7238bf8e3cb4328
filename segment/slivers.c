/*
 * slivers.c - after the selection ILP: output segments too small for the parts the retrieved
 * shapes have are merged into a neighbour (params.sliver_fraction).
 *
 * A segment is a sliver when its area is below sliver_fraction x A / k~ (A the mesh area, k~
 * the retrieved shapes' rank-weighted segment count, so A / k~ is the mean part area they
 * suggest). The smallest sliver is merged first, into the adjacent segment across the
 * weakest boundary: the one with the largest summed patch-graph affinity (adj_weight, the
 * concavity affinity times the shared length, high where a cut is unlikely) along their
 * shared boundary; ties go to the lower segment id. Areas are recomputed after each merge, and
 * merging stops when no sliver with a neighbour is left. A segment that absorbed a sliver is
 * no longer one of the candidates: its segment_candidate becomes -1, and it keeps its own
 * sparse code. Segments are renumbered by first face as select does.
 *
 * Segments are unions of patches, so everything runs on the patch graph; patch areas are in
 * units of the mean face area (patches.c), which the relative threshold does not need.
 */
#include "segment_int.h"

#include <string.h>

/* One merge: the smallest sliver below threshold that has a neighbour (slivers without one,
   whole components, are marked in lone and passed over) and the neighbour across its weakest
   boundary; returns 0 when there is none. affinity [n_seg] is scratch. */
static int pick_merge(const tseg_patches *pt, const int32_t *patch_seg, const double *seg_area,
                      int32_t n_seg, double threshold, uint8_t *lone, double *affinity,
                      int32_t *out_from, int32_t *out_to)
{
    for (;;) {
        int32_t s = -1;
        for (int32_t t = 0; t < n_seg; t++)
            if (!lone[t] && seg_area[t] > 0 && seg_area[t] < threshold &&
                (s < 0 || seg_area[t] < seg_area[s]))
                s = t;
        if (s < 0) return 0;
        for (int32_t t = 0; t < n_seg; t++)
            affinity[t] = 0;
        for (int32_t p = 0; p < pt->n_patches; p++) {
            if (patch_seg[p] != s) continue;
            for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++) {
                int32_t t = patch_seg[pt->adj[a]];
                if (t != s) affinity[t] += pt->adj_weight[a] > 0 ? pt->adj_weight[a] : 1e-12;
            }
        }
        int32_t best = -1;
        for (int32_t t = 0; t < n_seg; t++)
            if (affinity[t] > 0 && (best < 0 || affinity[t] > affinity[best])) best = t;
        if (best >= 0) {
            *out_from = s;
            *out_to = best;
            return 1;
        }
        lone[s] = 1;
    }
}

tseg_status tseg_tx_merge_slivers(tseg_transfer *tx, int32_t *out_n_merged)
{
    *out_n_merged = 0;
    double fraction = tx->params.sliver_fraction;
    if (fraction <= 0 || tx->n_segments < 2 || tx->k_retrieved < 1) return TSEG_OK;
    const tseg_patches *pt = &tx->patches;
    int32_t np = pt->n_patches, n_seg = tx->n_segments, n_faces = tx->mesh->n_faces;
    int32_t *patch_seg = tseg_malloc_array((size_t)np, sizeof(int32_t));
    double *seg_area = tseg_calloc((size_t)n_seg, sizeof(double));
    double *affinity = tseg_malloc_array((size_t)n_seg, sizeof(double));
    uint8_t *grew = tseg_calloc((size_t)n_seg, 1), *lone = tseg_calloc((size_t)n_seg, 1);
    int32_t *old_of_new = tseg_malloc_array((size_t)n_seg, sizeof(int32_t));
    int32_t *candidate = tseg_malloc_array((size_t)n_seg, sizeof(int32_t));
    tseg_sparse_code *codes = tseg_calloc((size_t)n_seg, sizeof(tseg_sparse_code));
    tseg_status rc = TSEG_OK;
    if (!patch_seg || !seg_area || !affinity || !grew || !lone || !old_of_new || !candidate ||
        !codes) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t f = 0; f < n_faces; f++)
        patch_seg[pt->face_patch[f]] = tx->face_segment[f];
    double total = 0;
    for (int32_t p = 0; p < np; p++) {
        seg_area[patch_seg[p]] += pt->patch_area[p];
        total += pt->patch_area[p];
    }
    double threshold = fraction * total / (double)tx->k_retrieved;
    int32_t from, to, alive = n_seg;
    while (alive > 1 &&
           pick_merge(pt, patch_seg, seg_area, n_seg, threshold, lone, affinity, &from, &to)) {
        for (int32_t p = 0; p < np; p++)
            if (patch_seg[p] == from) patch_seg[p] = to;
        seg_area[to] += seg_area[from];
        seg_area[from] = 0;
        grew[to] = 1;
        alive--;
        ++*out_n_merged;
    }
    if (*out_n_merged == 0) goto done;
    for (int32_t f = 0; f < n_faces; f++)
        tx->face_segment[f] = patch_seg[pt->face_patch[f]];
    int32_t n_new = tseg_tx_renumber_by_first_face(n_faces, n_seg, tx->face_segment, old_of_new);
    if (n_new < 0) {
        rc = TSEG_NOMEM;
        goto done;
    }
    /* the survivors' candidates and codes in the new order; the merged-away codes freed */
    for (int32_t s = 0; s < n_new; s++) {
        int32_t old = old_of_new[s];
        codes[s] = tx->segment_codes[old];
        memset(&tx->segment_codes[old], 0, sizeof codes[s]);
        candidate[s] = grew[old] ? -1 : tx->segment_candidate[old];
    }
    tseg_sparse_codes_free(tx->segment_codes, n_seg);
    tseg_free(tx->segment_codes);
    tseg_free(tx->segment_candidate);
    tx->segment_codes = codes;
    tx->segment_candidate = candidate;
    codes = NULL;
    candidate = NULL;
    tx->n_segments = n_new;
done:
    tseg_free(patch_seg);
    tseg_free(seg_area);
    tseg_free(affinity);
    tseg_free(grew);
    tseg_free(lone);
    tseg_free(old_of_new);
    tseg_free(candidate);
    tseg_free(codes);
    return rc;
}
