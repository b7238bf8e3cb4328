/*
 * label_votes.c - the rigid-registration votes of the labeling (docs/DESIGN.md): every
 * retrieved labeled shape is registered onto the query (spatial.c: principal frames, 48 axis
 * orientations, ICP) and votes, weighted by how well it fits, for its nearest point's label at
 * each of the query's surface samples. A segment's share of each label joins its unary cost,
 * and after the ILP a patch of the initial segmentation whose votes go to another label by
 * at least spatial_refine takes it. The 79-D descriptors say what a part looks like, the
 * registration where it lies on the whole shape: an upper and a lower arm, a plier's jaw and
 * its handle, a chair's back and its seat look alike and lie apart.
 *
 * References: method paper Sec. 4.3 (the unary this extends); Besl & McKay 1992 (ICP).
 */
#include "segment_int.h"

#include <math.h>
#include <string.h>

/*
 * Rigid-registration votes (label.spatial_weight; spatial.c): every retrieved labeled shape
 * is registered onto the query's cloud (all of its surface samples, *out_query) and gives
 * each sample the label of its nearest point, with weight exp(-(fit_r / best fit - 1) / tau)
 * (tau <= 0: the best-fitting shape alone). out_votes [query n * n_labels] (owned): the
 * weight each sample gives each local label; NULL (TSEG_OK) when no retrieved shape has a
 * cloud.
 */
tseg_status tseg_tx_spatial_votes(const tseg_transfer *tx, tseg_spatial_cloud *out_query,
                                  double **out_votes, tseg_error *err)
{
    const tseg_label_params *lpar = &tx->params.label;
    int32_t L = tx->n_labels, R = tx->n_spatial, n_global = tx->segments.n_labels;
    *out_votes = NULL;
    memset(out_query, 0, sizeof *out_query);
    if (!tx->spatial || R < 1 || L < 1) return TSEG_OK;
    tseg_status rc = tseg_spatial_cloud_build(tx->context, NULL, 0, out_query, err);
    if (rc == TSEG_NUMERIC) { /* a query whose samples span no volume: no votes */
        tseg_error_clear(err);
        return TSEG_OK;
    }
    if (rc != TSEG_OK) return rc;
    size_t nq = (size_t)out_query->n;
    double *fit = tseg_malloc_array((size_t)R, sizeof(double));
    double *maps = tseg_malloc_array((size_t)R * 12, sizeof(double));
    int32_t *lab = tseg_malloc_array((size_t)R * nq, sizeof(int32_t));
    int32_t *to_local = tseg_malloc_array((size_t)(n_global > 0 ? n_global : 1), sizeof(int32_t));
    double *votes = tseg_calloc(nq * (size_t)L, sizeof(double));
    if (!fit || !maps || !lab || !to_local || !votes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t g = 0; g < n_global; g++)
        to_local[g] = -1;
    for (int32_t l = 0; l < L; l++)
        if (tx->label_global[l] >= 0 && tx->label_global[l] < n_global)
            to_local[tx->label_global[l]] = l;
    double best = INFINITY;
    for (int32_t r = 0; r < R; r++) {
        fit[r] = INFINITY;
        if (tx->spatial[r].n < 1 || !tx->spatial[r].labels) continue;
        rc = tseg_spatial_register(out_query, &tx->spatial[r], maps + 12 * (size_t)r, &fit[r], err);
        if (rc == TSEG_OK)
            rc = tseg_spatial_transfer(out_query, maps + 12 * (size_t)r, &tx->spatial[r],
                                       lab + (size_t)r * nq, err);
        if (rc != TSEG_OK) goto done;
        if (!isfinite(fit[r])) fit[r] = INFINITY;
        if (fit[r] < best) best = fit[r];
    }
    if (!isfinite(best)) goto done; /* no retrieved shape had a cloud: no votes */
    for (int32_t r = 0; r < R; r++) {
        if (!isfinite(fit[r])) continue;
        double w = lpar->spatial_tau > 0 ? (best > 0 ? exp(-(fit[r] / best - 1) / lpar->spatial_tau)
                                                     : (fit[r] == 0 ? 1.0 : 0.0))
                                         : (fit[r] == best ? 1.0 : 0.0);
        if (!(w > 0)) continue;
        for (size_t i = 0; i < nq; i++) {
            int32_t g = lab[(size_t)r * nq + i];
            if (g >= 0 && g < n_global && to_local[g] >= 0)
                votes[i * (size_t)L + (size_t)to_local[g]] += w;
        }
    }
    *out_votes = votes;
    votes = NULL;
done:
    tseg_free(fit);
    tseg_free(maps);
    tseg_free(lab);
    tseg_free(to_local);
    tseg_free(votes);
    if (rc != TSEG_OK) tseg_spatial_cloud_free(out_query);
    return rc;
}

/* share [n_groups * L] (zeroed by the caller): each group's fraction of its samples' votes
   per label, group_of_face [n_faces] -> 0..n_groups-1 (others skipped); a group without
   votes stays 0. */
static void spatial_group_shares(const tseg_transfer *tx, const tseg_spatial_cloud *query,
                                 const double *votes, const int32_t *group_of_face,
                                 int32_t n_groups, double *share, double *mass)
{
    size_t L = (size_t)tx->n_labels;
    for (int32_t i = 0; i < query->n; i++) {
        int32_t g = group_of_face[query->faces[i]];
        if (g < 0 || g >= n_groups) continue;
        for (size_t l = 0; l < L; l++) {
            share[(size_t)g * L + l] += votes[(size_t)i * L + l];
            mass[g] += votes[(size_t)i * L + l];
        }
    }
    for (int32_t g = 0; g < n_groups; g++)
        for (size_t l = 0; l < L && mass[g] > 0; l++)
            share[(size_t)g * L + l] /= mass[g];
}

/*
 * The votes in the unary: a segment's share s_l of label l is the weight its samples give l
 * over all the weight they got; a segment without votes keeps its costs. Costs:
 * (1 - w) * the cost so far (1 for a label outside the allowed ones) + w * (1 - s_l) for the
 * labels allowed so far and those with s_l >= spatial_floor.
 */
tseg_status tseg_tx_spatial_unary(const tseg_transfer *tx, const tseg_spatial_cloud *query,
                                  const double *votes, double *unary)
{
    const tseg_label_params *lpar = &tx->params.label;
    int32_t S = tx->n_segments, L = tx->n_labels;
    double *share = tseg_calloc((size_t)S * (size_t)L, sizeof(double));
    double *mass = tseg_calloc((size_t)S, sizeof(double));
    if (!share || !mass) {
        tseg_free(share);
        tseg_free(mass);
        return TSEG_NOMEM;
    }
    spatial_group_shares(tx, query, votes, tx->face_segment, S, share, mass);
    double wsp = lpar->spatial_weight, big = TSEG_LABEL_OTHER_COST;
    for (int32_t i = 0; i < S; i++) {
        if (!(mass[i] > 0)) continue;
        double *u = unary + (size_t)i * (size_t)L;
        const double *v = share + (size_t)i * (size_t)L;
        for (int32_t l = 0; l < L; l++) {
            int in_b = u[l]<big, in_s = v[l]> 0 && v[l] >= lpar->spatial_floor;
            if (in_b || in_s) u[l] = (1 - wsp) * (in_b ? u[l] : 1.0) + wsp * (1 - v[l]);
        }
    }
    tseg_free(share);
    tseg_free(mass);
    return TSEG_OK;
}

/*
 * Patch refinement (label.spatial_refine > 0): after the ILP, a patch of the initial
 * segmentation (tx->patches) whose votes give its current label (the one most of its area
 * carries) a share of at most 1 - spatial_refine and one other label a share of at least
 * spatial_refine takes that label (face labels only; the segment keeps its own). The patches follow
 * the surface's creases more closely than the selected segments, so a segment that swallowed part
 * of a neighbour gives it back. No patches (a given segmentation): nothing changes.
 */
tseg_status tseg_tx_spatial_refine(tseg_transfer *tx, const tseg_spatial_cloud *query,
                                   const double *votes, int32_t *out_n_changed)
{
    const tseg_patches *pt = &tx->patches;
    int32_t P = pt->n_patches, L = tx->n_labels;
    *out_n_changed = 0;
    if (!pt->face_patch || P < 1 || pt->n_faces != tx->mesh->n_faces) return TSEG_OK;
    double *share = tseg_calloc((size_t)P * (size_t)L, sizeof(double));
    double *mass = tseg_calloc((size_t)P, sizeof(double));
    int32_t *relabel = tseg_malloc_array((size_t)P, sizeof(int32_t));
    double *label_area = tseg_calloc((size_t)P * (size_t)L, sizeof(double));
    if (!share || !mass || !relabel || !label_area) {
        tseg_free(share);
        tseg_free(mass);
        tseg_free(relabel);
        tseg_free(label_area);
        return TSEG_NOMEM;
    }
    spatial_group_shares(tx, query, votes, pt->face_patch, P, share, mass);
    /* the label most of each patch's area carries now */
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        label_area[(size_t)pt->face_patch[f] * (size_t)L + (size_t)tx->face_label[f]] +=
            tx->context->face_areas[f];
    double hi = tx->params.label.spatial_refine;
    for (int32_t p = 0; p < P; p++) {
        const double *v = share + (size_t)p * (size_t)L;
        const double *a = label_area + (size_t)p * (size_t)L;
        int32_t now = 0, top = 0;
        for (int32_t l = 1; l < L; l++) {
            if (a[l] > a[now]) now = l;
            if (v[l] > v[top]) top = l;
        }
        relabel[p] = -1;
        if (mass[p] > 0 && top != now && v[top] >= hi && v[now] <= 1 - hi) relabel[p] = top;
    }
    for (int32_t f = 0; f < tx->mesh->n_faces; f++) {
        int32_t l = relabel[pt->face_patch[f]];
        if (l >= 0 && tx->face_label[f] != l) {
            tx->face_label[f] = l;
            (*out_n_changed)++;
        }
    }
    tseg_free(share);
    tseg_free(mass);
    tseg_free(relabel);
    tseg_free(label_area);
    return TSEG_OK;
}
