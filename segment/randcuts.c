/*
 * randcuts.c - candidate segments from randomized cuts over the patch graph (Sec. 3), with
 * one highest-min-cut segmentation per target k (Sec. 4.1, after [HKG11]).
 *
 * Our reading of [GF08] adapted to a graph of ~50 patches. GF08 builds a distribution of
 * segmentations by running segmentation algorithms with randomised parameters (random seeds,
 * random merge orders) and evaluates edges by how often they are cut. Here the segmentations
 * themselves are kept, so each randomized segmentation into k connected segments is one of:
 *   - randomized hierarchical clustering (even draws): patch-graph weights and patch areas
 *     are perturbed by log-normal noise exp(sigma * N(0,1)) with sigma drawn per segmentation
 *     from [noise_min, noise_max]; then adjacent clusters are merged greedily by the largest
 *     decrease of the area-normalized k-way cut J = sum_S cut(S) / area(S) until k remain;
 *   - randomized region growing (odd draws): k random seed patches (one per component
 *     first), grown by Dijkstra over perturbed costs (area / affinity), like GF08's
 *     random-seed min-cut and K-means variants;
 * and, with probability refine_probability, a boundary refinement: single boundary patches
 * move to an adjacent segment when that lowers J (on the true weights) and keeps both
 * segments connected and non-empty - the patch-level version of GF08's min-cut boundary
 * placement.
 *
 * The highest-min-cut segmentation of a k is the one with the least J among the
 * deterministic (noise-free, refined) clustering and all randomized segmentations of that k:
 * the best cut found for that segment count, deterministic given the seed. Its segments are
 * marked is_forced, as are the whole-component segments (so a cover always exists).
 *
 * Segments are deduplicated as sorted patch sets through a hash table; output order is the
 * order of first appearance (whole components first, then by k as given).
 *
 * References:
 *   Golovinskiy & Funkhouser, "Randomized cuts for 3D mesh analysis", TOG 2008 [GF08],
 *   Sec. 4 (randomized hierarchical clustering, K-means, min cuts).
 *   Huang, Koltun, Guibas, "Joint shape segmentation with linear programming", 2011 [HKG11].
 *   Method paper Sec. 3 (80 randomized segmentations per k), Sec. 4.1 (highest min-cut
 *   segmentations are always kept).
 */
#include "tseg_oversegment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void tseg_candidate_params_init(tseg_candidate_params *params)
{
    params->cuts_per_k = TSEG_CUTS_PER_K;
    params->noise_min = 0.2;
    params->noise_max = 1.2;
    params->refine_probability = 0.5;
    params->area_exponent = 0.75;
    params->seed = 1;
}

#define REFINE_MAX_PASSES 8

/* ---------------------------------------------------------------- shared state */

typedef struct cut_ctx {
    int32_t n;              /* patches */
    int32_t n_edges;        /* undirected patch-graph edges */
    int32_t *ea, *eb;       /* [n_edges] endpoints, ea < eb */
    int32_t *csr_edge;      /* [adj_start[n]] undirected edge of every CSR entry */
    double *ew;             /* [n_edges] true affinity */
    const tseg_patches *pt;
    double area_exponent;   /* J = sum_S cut(S) / area(S)^area_exponent */
    int32_t n_comp;
    int32_t *comp;          /* [n] component of every patch */
    /* scratch */
    double *pw;             /* [n_edges] perturbed weights */
    double *parea;          /* [n] perturbed areas */
    double *cw;             /* [n*n] cluster-pair weights (dense) */
    double *gain;           /* [n*n] cached merge gains (a < b), NAN = stale */
    double *ccut, *carea;   /* [n] */
    int32_t *clabel;        /* [n] */
    int32_t *active;        /* [n] */
    int32_t *queue;         /* [n] */
    int32_t *mark;          /* [n] */
    double *dist;           /* [n] */
    double *segw;           /* [n] weight from one patch to every segment */
} cut_ctx;

static void ctx_free(cut_ctx *c)
{
    tseg_free(c->ea);
    tseg_free(c->csr_edge);
    tseg_free(c->eb);
    tseg_free(c->ew);
    tseg_free(c->comp);
    tseg_free(c->pw);
    tseg_free(c->parea);
    tseg_free(c->cw);
    tseg_free(c->gain);
    tseg_free(c->ccut);
    tseg_free(c->carea);
    tseg_free(c->clabel);
    tseg_free(c->active);
    tseg_free(c->queue);
    tseg_free(c->mark);
    tseg_free(c->dist);
    tseg_free(c->segw);
}

static tseg_status ctx_init(cut_ctx *c, const tseg_patches *pt)
{
    memset(c, 0, sizeof *c);
    int32_t n = pt->n_patches;
    c->n = n;
    c->pt = pt;
    int32_t ne = 0;
    for (int32_t p = 0; p < n; p++)
        for (int32_t k = pt->adj_start[p]; k < pt->adj_start[p + 1]; k++)
            if (pt->adj[k] > p) ne++;
    c->n_edges = ne;
    size_t un = (size_t)n + 1, ue = (size_t)ne + 1;
    c->ea = tseg_malloc_array(ue, sizeof *c->ea);
    c->csr_edge = tseg_malloc_array((size_t)pt->adj_start[n] + 1, sizeof *c->csr_edge);
    c->eb = tseg_malloc_array(ue, sizeof *c->eb);
    c->ew = tseg_malloc_array(ue, sizeof *c->ew);
    c->pw = tseg_malloc_array(ue, sizeof *c->pw);
    c->comp = tseg_malloc_array(un, sizeof *c->comp);
    c->parea = tseg_malloc_array(un, sizeof *c->parea);
    c->cw = tseg_calloc((size_t)n * (size_t)n + 1, sizeof *c->cw);
    c->gain = tseg_malloc_array((size_t)n * (size_t)n + 1, sizeof *c->gain);
    c->ccut = tseg_malloc_array(un, sizeof *c->ccut);
    c->carea = tseg_malloc_array(un, sizeof *c->carea);
    c->clabel = tseg_malloc_array(un, sizeof *c->clabel);
    c->active = tseg_malloc_array(un, sizeof *c->active);
    c->queue = tseg_malloc_array(un, sizeof *c->queue);
    c->mark = tseg_malloc_array(un, sizeof *c->mark);
    c->dist = tseg_malloc_array(un, sizeof *c->dist);
    c->segw = tseg_calloc(un, sizeof *c->segw);
    if (!c->ea || !c->csr_edge || !c->eb || !c->ew || !c->pw || !c->comp || !c->parea ||
        !c->cw || !c->gain || !c->ccut || !c->carea || !c->clabel || !c->active || !c->queue || !c->mark || !c->dist || !c->segw) {
        ctx_free(c);
        return TSEG_NOMEM;
    }
    ne = 0;
    for (int32_t p = 0; p < n; p++)
        for (int32_t k = pt->adj_start[p]; k < pt->adj_start[p + 1]; k++)
            if (pt->adj[k] > p) {
                c->ea[ne] = p;
                c->eb[ne] = pt->adj[k];
                double w = pt->adj_weight[k];
                c->ew[ne] = isfinite(w) && w > 0.0 ? w : 0.0;
                c->csr_edge[k] = ne;
                ne++;
            }
    /* Entries seen from the larger endpoint share the edge of their mirror entry. */
    for (int32_t p = 0; p < n; p++)
        for (int32_t k = pt->adj_start[p]; k < pt->adj_start[p + 1]; k++) {
            int32_t o = pt->adj[k];
            if (o >= p) continue;
            c->csr_edge[k] = -1;
            for (int32_t r = pt->adj_start[o]; r < pt->adj_start[o + 1]; r++)
                if (pt->adj[r] == p) {
                    c->csr_edge[k] = c->csr_edge[r];
                    break;
                }
        }
    /* Components of the patch graph. */
    for (int32_t p = 0; p < n; p++) c->comp[p] = -1;
    int32_t nc = 0;
    for (int32_t s = 0; s < n; s++) {
        if (c->comp[s] >= 0) continue;
        int32_t head = 0, tail = 0;
        c->queue[tail++] = s;
        c->comp[s] = nc;
        while (head < tail) {
            int32_t p = c->queue[head++];
            for (int32_t k = pt->adj_start[p]; k < pt->adj_start[p + 1]; k++) {
                int32_t q = pt->adj[k];
                if (c->comp[q] < 0) {
                    c->comp[q] = nc;
                    c->queue[tail++] = q;
                }
            }
        }
        nc++;
    }
    c->n_comp = nc;
    return TSEG_OK;
}

static double safe_area(double a)
{
    return isfinite(a) && a > 1e-300 ? a : 1e-300;
}

/* One segment's term of J: cut / area^area_exponent. */
static double seg_term(const cut_ctx *c, double cut, double area)
{
    double a = safe_area(area);
    if (c->area_exponent == 1.0) return cut / a;
    if (c->area_exponent == 0.5) return cut / sqrt(a);
    return cut / pow(a, c->area_exponent);
}

/* Area-normalized k-way cut J = sum_S cut(S) / area(S) of a labelling (true weights). */
static double objective(cut_ctx *c, const int32_t *label, int32_t k)
{
    for (int32_t s = 0; s < k; s++) {
        c->ccut[s] = 0.0;
        c->carea[s] = 0.0;
    }
    for (int32_t p = 0; p < c->n; p++) c->carea[label[p]] += c->pt->patch_area[p];
    for (int32_t e = 0; e < c->n_edges; e++) {
        int32_t a = label[c->ea[e]], b = label[c->eb[e]];
        if (a != b) {
            c->ccut[a] += c->ew[e];
            c->ccut[b] += c->ew[e];
        }
    }
    double j = 0.0;
    for (int32_t s = 0; s < k; s++) j += seg_term(c, c->ccut[s], c->carea[s]);
    return j;
}

/* ---------------------------------------------------------------- generators */

/*
 * Greedy agglomerative clustering with weights c->pw and areas c->parea until k clusters
 * remain (or no adjacent pair is left). label [n] receives 0..*out_k-1.
 */
static void cluster_greedy(cut_ctx *c, int32_t k, int32_t *label, int32_t *out_k)
{
    int32_t n = c->n;
    double *cw = c->cw;
    for (int32_t p = 0; p < n; p++) {
        c->clabel[p] = p;
        c->active[p] = 1;
        c->ccut[p] = 0.0;
        c->carea[p] = safe_area(c->parea[p]);
    }
    for (int32_t e = 0; e < c->n_edges; e++) {
        int32_t a = c->ea[e], b = c->eb[e];
        c->gain[(size_t)a * (size_t)n + (size_t)b] = NAN;
        cw[(size_t)a * (size_t)n + (size_t)b] += c->pw[e];
        cw[(size_t)b * (size_t)n + (size_t)a] += c->pw[e];
        c->ccut[a] += c->pw[e];
        c->ccut[b] += c->pw[e];
    }
    int32_t nclusters = n;
    while (nclusters > k) {
        int32_t ba = -1, bb = -1;
        double best = -1.0;
        /* Scan the patch edges (cluster pairs through their representatives). */
        for (int32_t e = 0; e < c->n_edges; e++) {
            int32_t a = c->clabel[c->ea[e]], b = c->clabel[c->eb[e]];
            if (a == b) continue;
            if (a > b) {
                int32_t t = a;
                a = b;
                b = t;
            }
            /* Cached: a pair's gain changes only when a or b absorbs another cluster. */
            double gain = c->gain[(size_t)a * (size_t)n + (size_t)b];
            if (isnan(gain)) {
                double w = cw[(size_t)a * (size_t)n + (size_t)b];
                gain = seg_term(c, c->ccut[a], c->carea[a]) +
                       seg_term(c, c->ccut[b], c->carea[b]) -
                       seg_term(c, c->ccut[a] + c->ccut[b] - 2.0 * w, c->carea[a] + c->carea[b]);
                c->gain[(size_t)a * (size_t)n + (size_t)b] = gain;
            }
            if (gain > best || (gain == best && (a < ba || (a == ba && b < bb)))) {
                best = gain;
                ba = a;
                bb = b;
            }
        }
        if (ba < 0) break;
        /* Merge bb into ba. */
        for (int32_t p = 0; p < n; p++)
            if (c->clabel[p] == bb) c->clabel[p] = ba;
        double w_ab = cw[(size_t)ba * (size_t)n + (size_t)bb];
        for (int32_t x = 0; x < n; x++) {
            if (!c->active[x] || x == ba || x == bb) continue;
            double v = cw[(size_t)bb * (size_t)n + (size_t)x];
            if (v == 0.0) continue;
            cw[(size_t)ba * (size_t)n + (size_t)x] += v;
            cw[(size_t)x * (size_t)n + (size_t)ba] += v;
        }
        for (int32_t x = 0; x < n; x++) {
            cw[(size_t)bb * (size_t)n + (size_t)x] = 0.0;
            cw[(size_t)x * (size_t)n + (size_t)bb] = 0.0;
            c->gain[(size_t)ba * (size_t)n + (size_t)x] = NAN;
            c->gain[(size_t)x * (size_t)n + (size_t)ba] = NAN;
        }
        cw[(size_t)ba * (size_t)n + (size_t)ba] = 0.0;
        c->ccut[ba] = c->ccut[ba] + c->ccut[bb] - 2.0 * w_ab;
        if (c->ccut[ba] < 0.0) c->ccut[ba] = 0.0;
        c->carea[ba] += c->carea[bb];
        c->active[bb] = 0;
        nclusters--;
    }
    /* Compact labels in order of lowest patch; clear the dense matrix for the next use. */
    for (int32_t p = 0; p < n; p++) c->mark[p] = -1;
    int32_t nl = 0;
    for (int32_t p = 0; p < n; p++) {
        int32_t r = c->clabel[p];
        if (c->mark[r] < 0) c->mark[r] = nl++;
        label[p] = c->mark[r];
    }
    for (int32_t x = 0; x < n; x++)
        if (c->active[x])
            for (int32_t y = 0; y < n; y++) cw[(size_t)x * (size_t)n + (size_t)y] = 0.0;
    *out_k = nl;
}

/*
 * Randomized region growing: one random seed per component, the remaining k - n_comp seeds
 * uniformly among the other patches; multi-source Dijkstra with perturbed step cost
 * (area(p) + area(q)) / (2 w_pq). label [n] gets 0..*out_k-1.
 */
static void grow_regions(cut_ctx *c, tseg_rng *rng, int32_t k, int32_t *label, int32_t *out_k)
{
    int32_t n = c->n;
    const tseg_patches *pt = c->pt;
    for (int32_t p = 0; p < n; p++) {
        label[p] = -1;
        c->dist[p] = INFINITY;
        c->mark[p] = 0; /* settled */
    }
    int32_t ns = 0;
    /* One seed per component: a uniformly random patch of it (reservoir over patches). */
    for (int32_t comp = 0; comp < c->n_comp; comp++) {
        int32_t pick = -1, seen = 0;
        for (int32_t p = 0; p < n; p++)
            if (c->comp[p] == comp && tseg_rng_below(rng, (uint64_t)++seen) == 0) pick = p;
        label[pick] = ns++;
        c->dist[pick] = 0.0;
    }
    while (ns < k) {
        int32_t free_count = n - ns;
        if (free_count <= 0) break;
        int32_t r = (int32_t)tseg_rng_below(rng, (uint64_t)free_count);
        for (int32_t p = 0; p < n; p++) {
            if (label[p] >= 0) continue;
            if (r-- == 0) {
                label[p] = ns++;
                c->dist[p] = 0.0;
                break;
            }
        }
    }
    /* Dijkstra, O(n^2) on the small patch graph. */
    for (;;) {
        int32_t u = -1;
        for (int32_t p = 0; p < n; p++)
            if (!c->mark[p] && label[p] >= 0 && (u < 0 || c->dist[p] < c->dist[u])) u = p;
        if (u < 0) break;
        c->mark[u] = 1;
        for (int32_t q = pt->adj_start[u]; q < pt->adj_start[u + 1]; q++) {
            int32_t v = pt->adj[q];
            if (c->mark[v]) continue;
            if (c->csr_edge[q] < 0) continue;
            double w = c->pw[c->csr_edge[q]];
            double step = 0.5 * (c->parea[u] + c->parea[v]) / fmax(w, 1e-300);
            if (c->dist[u] + step < c->dist[v]) {
                c->dist[v] = c->dist[u] + step;
                label[v] = label[u];
            }
        }
    }
    /* Compact (every patch is reached: each component has a seed). */
    for (int32_t p = 0; p < n; p++) c->mark[p] = -1;
    int32_t nl = 0;
    for (int32_t p = 0; p < n; p++) {
        int32_t r = label[p];
        if (c->mark[r] < 0) c->mark[r] = nl++;
        label[p] = c->mark[r];
    }
    *out_k = nl;
}

/* Is segment s still connected (and non-empty) without patch `skip`? */
static int connected_without(cut_ctx *c, const int32_t *label, int32_t s, int32_t skip)
{
    const tseg_patches *pt = c->pt;
    int32_t n = c->n, start = -1, size = 0;
    for (int32_t p = 0; p < n; p++) {
        c->mark[p] = 0;
        if (label[p] == s && p != skip) {
            size++;
            if (start < 0) start = p;
        }
    }
    if (size == 0) return 0;
    int32_t head = 0, tail = 0, reached = 1;
    c->queue[tail++] = start;
    c->mark[start] = 1;
    while (head < tail) {
        int32_t p = c->queue[head++];
        for (int32_t q = pt->adj_start[p]; q < pt->adj_start[p + 1]; q++) {
            int32_t v = pt->adj[q];
            if (c->mark[v] || v == skip || label[v] != s) continue;
            c->mark[v] = 1;
            reached++;
            c->queue[tail++] = v;
        }
    }
    return reached == size;
}

/*
 * Local boundary refinement: move single patches between adjacent segments while J drops
 * (true weights), keeping segments connected and non-empty. Patches are visited in index
 * order; first-improvement moves.
 */
static void refine(cut_ctx *c, int32_t *label, int32_t k)
{
    const tseg_patches *pt = c->pt;
    int32_t n = c->n;
    (void)objective(c, label, k); /* fills ccut, carea per segment */
    for (int pass = 0; pass < REFINE_MAX_PASSES; pass++) {
        int moved = 0;
        for (int32_t p = 0; p < n; p++) {
            int32_t s = label[p];
            double ap = c->pt->patch_area[p];
            double w_total = 0.0;
            for (int32_t q = pt->adj_start[p]; q < pt->adj_start[p + 1]; q++) {
                double w = pt->adj_weight[q];
                c->segw[label[pt->adj[q]]] += w;
                w_total += w;
            }
            double w_s = c->segw[s];
            int32_t best_t = -1;
            double best_delta = -1e-12 * (1.0 + fabs(seg_term(c, c->ccut[s], c->carea[s])));
            for (int32_t q = pt->adj_start[p]; q < pt->adj_start[p + 1]; q++) {
                int32_t t = label[pt->adj[q]];
                if (t == s || c->segw[t] <= 0.0) continue;
                double w_t = c->segw[t];
                /* Moving p from s to t: s loses p's edges to outside s and gains its edges to
                   s; t the opposite. */
                double cut_s = c->ccut[s] - (w_total - w_s) + w_s;
                double cut_t = c->ccut[t] + (w_total - w_t) - w_t;
                double area_s = c->carea[s] - ap, area_t = c->carea[t] + ap;
                if (!(area_s > 0.0)) continue;
                double delta = seg_term(c, cut_s, area_s) + seg_term(c, cut_t, area_t) -
                               seg_term(c, c->ccut[s], c->carea[s]) -
                               seg_term(c, c->ccut[t], c->carea[t]);
                if (delta < best_delta) {
                    best_delta = delta;
                    best_t = t;
                }
            }
            if (best_t >= 0 && !connected_without(c, label, s, p)) best_t = -1;
            if (best_t >= 0) {
                double w_t = c->segw[best_t];
                c->ccut[s] = c->ccut[s] - (w_total - w_s) + w_s;
                c->ccut[best_t] = c->ccut[best_t] + (w_total - w_t) - w_t;
                if (c->ccut[s] < 0.0) c->ccut[s] = 0.0;
                if (c->ccut[best_t] < 0.0) c->ccut[best_t] = 0.0;
                c->carea[s] -= ap;
                c->carea[best_t] += ap;
                label[p] = best_t;
                moved = 1;
            }
            for (int32_t q = pt->adj_start[p]; q < pt->adj_start[p + 1]; q++)
                c->segw[label[pt->adj[q]]] = 0.0;
            c->segw[s] = 0.0;
        }
        if (!moved) break;
    }
}

/* ---------------------------------------------------------------- dedup store */

typedef struct seg_store {
    tseg_vec start;   /* int32_t offsets, one per segment (plus the end at output) */
    tseg_vec patches; /* int32_t */
    tseg_vec forced;  /* uint8_t */
    tseg_vec hashes;  /* uint64_t */
    tseg_vec segm_start, segm_segments, segm_k; /* int32_t: the segmentations */
    tseg_vec segm_forced;                       /* uint8_t */
    int32_t *table;   /* open addressing: segment id or -1 */
    size_t table_size;
} seg_store;

static void store_free(seg_store *st)
{
    tseg_vec_free(&st->start);
    tseg_vec_free(&st->patches);
    tseg_vec_free(&st->forced);
    tseg_vec_free(&st->hashes);
    tseg_vec_free(&st->segm_start);
    tseg_vec_free(&st->segm_segments);
    tseg_vec_free(&st->segm_k);
    tseg_vec_free(&st->segm_forced);
    tseg_free(st->table);
    st->table = NULL;
}

static tseg_status store_rehash(seg_store *st, size_t new_size)
{
    int32_t *t = tseg_malloc_array(new_size, sizeof *t);
    if (!t) return TSEG_NOMEM;
    for (size_t i = 0; i < new_size; i++) t[i] = -1;
    size_t ns = st->forced.size;
    for (size_t s = 0; s < ns; s++) {
        size_t h = (size_t)TSEG_VEC_AT(&st->hashes, uint64_t, s) & (new_size - 1);
        while (t[h] >= 0) h = (h + 1) & (new_size - 1);
        t[h] = (int32_t)s;
    }
    tseg_free(st->table);
    st->table = t;
    st->table_size = new_size;
    return TSEG_OK;
}

static size_t seg_len(const seg_store *st, size_t s)
{
    size_t a = (size_t)TSEG_VEC_AT(&st->start, int32_t, s);
    size_t b = s + 1 < st->forced.size ? (size_t)TSEG_VEC_AT(&st->start, int32_t, s + 1)
                                       : st->patches.size;
    return b - a;
}

/* Insert sorted patch set set[m]; forced ORs into an existing entry. */
static tseg_status store_insert(seg_store *st, const int32_t *set, int32_t m, int forced,
                                int32_t *out_id)
{
    tseg_status rc;
    if ((st->forced.size + 1) * 2 > st->table_size) {
        rc = store_rehash(st, st->table_size ? st->table_size * 2 : 1024);
        if (rc != TSEG_OK) return rc;
    }
    uint64_t hv = tseg_hash_bytes(TSEG_HASH_INIT, set, (size_t)m * sizeof *set);
    hv ^= hv >> 29;
    hv *= 0xbf58476d1ce4e5b9ULL;
    hv ^= hv >> 32;
    size_t h = (size_t)hv & (st->table_size - 1);
    while (st->table[h] >= 0) {
        size_t s = (size_t)st->table[h];
        if (TSEG_VEC_AT(&st->hashes, uint64_t, s) == hv && seg_len(st, s) == (size_t)m &&
            memcmp(&TSEG_VEC_AT(&st->patches, int32_t,
                                (size_t)TSEG_VEC_AT(&st->start, int32_t, s)),
                   set, (size_t)m * sizeof *set) == 0) {
            if (forced) TSEG_VEC_AT(&st->forced, uint8_t, s) = 1;
            *out_id = (int32_t)s;
            return TSEG_OK;
        }
        h = (h + 1) & (st->table_size - 1);
    }
    if (st->patches.size > (size_t)INT32_MAX - (size_t)m) return TSEG_NOMEM;
    int32_t off = (int32_t)st->patches.size;
    uint8_t fb = forced ? 1 : 0;
    if ((rc = tseg_vec_push(&st->start, &off)) != TSEG_OK) return rc;
    if ((rc = tseg_vec_append(&st->patches, set, (size_t)m)) != TSEG_OK) return rc;
    if ((rc = tseg_vec_push(&st->hashes, &hv)) != TSEG_OK) return rc;
    if ((rc = tseg_vec_push(&st->forced, &fb)) != TSEG_OK) return rc;
    st->table[h] = (int32_t)(st->forced.size - 1);
    *out_id = st->table[h];
    return TSEG_OK;
}

/*
 * Add every segment of a labelling (labels 0..k-1) and record the segmentation (its segment
 * ids) in st->segm_*. set [n], bucket_start [k+1] scratch.
 */
static tseg_status store_segmentation(seg_store *st, const int32_t *label, int32_t n, int32_t k,
                                      int forced, int32_t *set, int32_t *bucket_start)
{
    int32_t first = (int32_t)st->segm_segments.size;
    uint8_t fb = forced ? 1 : 0;
    tseg_status rc0;
    if ((rc0 = tseg_vec_push(&st->segm_start, &first)) != TSEG_OK) return rc0;
    if ((rc0 = tseg_vec_push(&st->segm_k, &k)) != TSEG_OK) return rc0;
    if ((rc0 = tseg_vec_push(&st->segm_forced, &fb)) != TSEG_OK) return rc0;
    /* Counting sort of patches by label: patches come out sorted within each segment. */
    for (int32_t s = 0; s <= k; s++) bucket_start[s] = 0;
    for (int32_t p = 0; p < n; p++) bucket_start[label[p] + 1]++;
    for (int32_t s = 0; s < k; s++) bucket_start[s + 1] += bucket_start[s];
    for (int32_t p = 0; p < n; p++) set[bucket_start[label[p]]++] = p;
    int32_t at = 0;
    for (int32_t s = 0; s < k; s++) {
        int32_t end = bucket_start[s];
        int32_t id = -1;
        tseg_status rc = store_insert(st, set + at, end - at, forced, &id);
        if (rc == TSEG_OK) rc = tseg_vec_push(&st->segm_segments, &id);
        if (rc != TSEG_OK) return rc;
        at = end;
    }
    return TSEG_OK;
}

/* ---------------------------------------------------------------- public entry points */

void tseg_candidates_free(tseg_candidates *candidates)
{
    if (!candidates) return;
    tseg_free(candidates->seg_start);
    tseg_free(candidates->seg_patches);
    tseg_free(candidates->is_forced);
    tseg_free(candidates->segm_start);
    tseg_free(candidates->segm_segments);
    tseg_free(candidates->segm_k);
    tseg_free(candidates->segm_forced);
    memset(candidates, 0, sizeof *candidates);
}

tseg_status tseg_candidates_generate(const tseg_patches *patches, const int32_t *ks,
                                     int32_t n_ks, const tseg_candidate_params *params,
                                     const tseg_reporter *rep, tseg_candidates *out_candidates,
                                     tseg_error *err)
{
    if (!patches || !params || !out_candidates || (n_ks > 0 && !ks) || n_ks < 0)
        return tseg_error_set(err, TSEG_INVAL, "candidates: NULL or bad argument");
    memset(out_candidates, 0, sizeof *out_candidates);
    int32_t n = patches->n_patches;
    if (n <= 0 || !patches->adj_start || !patches->patch_area)
        return tseg_error_set(err, TSEG_INVAL, "candidates: empty patch set");
    if (params->cuts_per_k < 0 || !(params->noise_min >= 0.0) ||
        !(params->noise_max >= params->noise_min) || !(params->refine_probability >= 0.0) ||
        !(params->area_exponent >= 0.0 && params->area_exponent <= 2.0))
        return tseg_error_set(err, TSEG_INVAL,
                              "candidates: bad parameters (cuts_per_k %d, noise [%g, %g], "
                              "refine_probability %g, area_exponent %g)",
                              params->cuts_per_k, params->noise_min, params->noise_max,
                              params->refine_probability, params->area_exponent);
    if ((size_t)n > 2048) /* two dense n*n matrices: 64 MiB at the cap */
        return tseg_error_set(err, TSEG_INVAL,
                              "candidates: %d patches is too many for the dense cluster matrix",
                              (int)n);
    tseg_status rc = TSEG_OK;
    cut_ctx c;
    seg_store st;
    memset(&st, 0, sizeof st);
    tseg_vec_init(&st.start, sizeof(int32_t));
    tseg_vec_init(&st.patches, sizeof(int32_t));
    tseg_vec_init(&st.forced, sizeof(uint8_t));
    tseg_vec_init(&st.hashes, sizeof(uint64_t));
    tseg_vec_init(&st.segm_start, sizeof(int32_t));
    tseg_vec_init(&st.segm_segments, sizeof(int32_t));
    tseg_vec_init(&st.segm_k, sizeof(int32_t));
    tseg_vec_init(&st.segm_forced, sizeof(uint8_t));
    int32_t *label = NULL, *best_label = NULL, *set = NULL, *bucket = NULL, *kk = NULL;
    tseg_candidates out = {0};
    if (ctx_init(&c, patches) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "candidates: out of memory (%d patches)", (int)n);
    c.area_exponent = params->area_exponent;
    label = tseg_malloc_array((size_t)n + 1, sizeof *label);
    best_label = tseg_malloc_array((size_t)n + 1, sizeof *best_label);
    set = tseg_malloc_array((size_t)n + 1, sizeof *set);
    bucket = tseg_malloc_array((size_t)n + 2, sizeof *bucket);
    kk = tseg_malloc_array((size_t)n_ks + 1, sizeof *kk);
    if (!label || !best_label || !set || !bucket || !kk) goto nomem;

    /* The whole components (the k = n_comp segmentation). */
    for (int32_t p = 0; p < n; p++) label[p] = c.comp[p];
    if (store_segmentation(&st, label, n, c.n_comp, 1, set, bucket) != TSEG_OK) goto nomem;

    /* Unique clamped ks, in the given order. */
    int32_t nk = 0;
    for (int32_t i = 0; i < n_ks; i++) {
        int32_t k = ks[i];
        if (k < c.n_comp) k = c.n_comp;
        if (k > n) k = n;
        int dup = 0;
        for (int32_t j = 0; j < nk; j++) dup |= kk[j] == k;
        if (!dup) kk[nk++] = k;
    }

    double t0 = tseg_time_now();
    for (int32_t ik = 0; ik < nk; ik++) {
        int32_t k = kk[ik];
        /* Per-k stream: the result for a k does not depend on the other ks requested. */
        tseg_rng rng;
        tseg_rng_seed(&rng, params->seed ^ ((uint64_t)0x9e3779b97f4a7c15ULL * (uint64_t)(k + 1)));

        /* Deterministic clustering on the true weights, refined. */
        for (int32_t e = 0; e < c.n_edges; e++) c.pw[e] = c.ew[e];
        for (int32_t p = 0; p < n; p++) c.parea[p] = patches->patch_area[p];
        int32_t got = 0;
        cluster_greedy(&c, k, best_label, &got);
        refine(&c, best_label, got);
        int32_t best_k = got;
        double best_j = objective(&c, best_label, got);

        for (int it = 0; it < params->cuts_per_k; it++) {
            double sigma = params->noise_min +
                           (params->noise_max - params->noise_min) * tseg_rng_uniform(&rng);
            int use_growing = it % 2 == 1;
            if (use_growing) {
                for (int32_t e = 0; e < c.n_edges; e++)
                    c.pw[e] = c.ew[e] * exp(sigma * tseg_rng_normal(&rng));
                for (int32_t p = 0; p < n; p++)
                    c.parea[p] = patches->patch_area[p] * exp(sigma * tseg_rng_normal(&rng));
                grow_regions(&c, &rng, k, label, &got);
            } else {
                for (int32_t e = 0; e < c.n_edges; e++)
                    c.pw[e] = c.ew[e] * exp(sigma * tseg_rng_normal(&rng));
                for (int32_t p = 0; p < n; p++)
                    c.parea[p] = patches->patch_area[p] * exp(sigma * tseg_rng_normal(&rng));
                cluster_greedy(&c, k, label, &got);
            }
            if (tseg_rng_uniform(&rng) < params->refine_probability) refine(&c, label, got);
                double j = objective(&c, label, got);
            if (got == k && (best_k != k || j < best_j)) {
                best_j = j;
                best_k = got;
                memcpy(best_label, label, (size_t)n * sizeof *label);
            }
            if (store_segmentation(&st, label, n, got, 0, set, bucket) != TSEG_OK) goto nomem;
        }
        if (store_segmentation(&st, best_label, n, best_k, 1, set, bucket) != TSEG_OK)
            goto nomem;
        if (tseg_report_progress(rep, "candidates: randomized cuts", ik + 1, nk)) {
            rc = tseg_error_set(err, TSEG_CANCELED, "candidates: canceled");
            goto done;
        }
    }

    /* Output. */
    int32_t ns = (int32_t)st.forced.size;
    int32_t nsg = (int32_t)st.segm_k.size;
    int32_t total_patches = (int32_t)st.patches.size;
    int32_t total_ids = (int32_t)st.segm_segments.size;
    if (tseg_vec_push(&st.start, &total_patches) != TSEG_OK ||
        tseg_vec_push(&st.segm_start, &total_ids) != TSEG_OK)
        goto nomem;
    out.n_segments = ns;
    out.n_segmentations = nsg;
    out.seg_start = tseg_vec_release(&st.start);
    out.seg_patches = tseg_vec_release(&st.patches);
    out.is_forced = tseg_vec_release(&st.forced);
    out.segm_start = tseg_vec_release(&st.segm_start);
    out.segm_segments = tseg_vec_release(&st.segm_segments);
    out.segm_k = tseg_vec_release(&st.segm_k);
    out.segm_forced = tseg_vec_release(&st.segm_forced);
    tseg_report_log(rep, TSEG_LOG_DEBUG,
                    "candidates: %d patches, %d ks, %d segmentations -> %d unique segments "
                    "(%.3f s)",
                    (int)n, (int)nk, (int)nsg, (int)ns, tseg_time_now() - t0);
    *out_candidates = out;
    memset(&out, 0, sizeof out);
    goto done;
nomem:
    rc = tseg_error_set(err, TSEG_NOMEM, "candidates: out of memory (%d patches)", (int)n);
done:
    tseg_candidates_free(&out);
    store_free(&st);
    ctx_free(&c);
    tseg_free(label);
    tseg_free(best_label);
    tseg_free(set);
    tseg_free(bucket);
    tseg_free(kk);
    return rc;
}
