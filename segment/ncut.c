/*
 * ncut.c - recursive two-way normalized cuts of a weighted graph (step 3 of patches.c).
 *
 * The region with the largest area is split at the best Ncut threshold of its Fiedler vector,
 * the second eigenvector of the normalized affinity D^-1/2 W D^-1/2 of the region's own
 * graph (in-region edges and the nodes' self loops), from eigen.c. Only thresholds leaving
 * both sides at least the minimum area count; each side is then split into its connected
 * pieces, and the next largest region is taken, until the target number of regions exists
 * or no region can be split. Self loops carry each coarse node's internal affinity, so the
 * volumes, hence the cuts, equal those of the fine graph the region stands for.
 *
 * References:
 *   Shi & Malik, "Normalized cuts and image segmentation", PAMI 2000 [SM00], Eq. 2 (Ncut),
 *   Sec. 2.1 (the generalised eigensystem, Eq. 6-7), Sec. 3.1 (the splitting point).
 *   Method paper Sec. 3 "Initial segmentation": about 50 patches with concavity affinity.
 */
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A region of the coarse graph as its own small CSR graph with in-region degrees. */
typedef struct region_graph {
    int32_t n;
    int32_t *xadj, *adj;
    double *w;
    double *self;
    double *deg;   /* self + in-region edge weights */
    double *area;  /* node areas */
    double *sqdeg; /* sqrt(deg) */
} region_graph;

static void region_graph_free(region_graph *r)
{
    tseg_free(r->xadj);
    tseg_free(r->adj);
    tseg_free(r->w);
    tseg_free(r->self);
    tseg_free(r->deg);
    tseg_free(r->sqdeg);
    tseg_free(r->area);
    memset(r, 0, sizeof *r);
}

/* loc [g->n]: local index of every node of the region, -1 elsewhere. */
static tseg_status region_graph_build(const tseg_segment_int_wgraph *g, const int32_t *nodes,
                                      int32_t nr, const int32_t *loc, region_graph *r)
{
    memset(r, 0, sizeof *r);
    int32_t nnz = 0;
    for (int32_t i = 0; i < nr; i++) {
        int32_t u = nodes[i];
        for (int32_t p = g->xadj[u]; p < g->xadj[u + 1]; p++)
            if (loc[g->adj[p]] >= 0) nnz++;
    }
    r->n = nr;
    r->xadj = tseg_malloc_array((size_t)nr + 1, sizeof *r->xadj);
    r->adj = tseg_malloc_array((size_t)nnz + 1, sizeof *r->adj);
    r->w = tseg_malloc_array((size_t)nnz + 1, sizeof *r->w);
    r->self = tseg_malloc_array((size_t)nr + 1, sizeof *r->self);
    r->deg = tseg_malloc_array((size_t)nr + 1, sizeof *r->deg);
    r->sqdeg = tseg_malloc_array((size_t)nr + 1, sizeof *r->sqdeg);
    r->area = tseg_malloc_array((size_t)nr + 1, sizeof *r->area);
    if (!r->xadj || !r->adj || !r->w || !r->self || !r->deg || !r->sqdeg || !r->area) {
        region_graph_free(r);
        return TSEG_NOMEM;
    }
    nnz = 0;
    r->xadj[0] = 0;
    for (int32_t i = 0; i < nr; i++) {
        int32_t u = nodes[i];
        double deg = g->self[u];
        for (int32_t p = g->xadj[u]; p < g->xadj[u + 1]; p++) {
            int32_t j = loc[g->adj[p]];
            if (j < 0) continue;
            r->adj[nnz] = j;
            r->w[nnz] = g->w[p];
            deg += g->w[p];
            nnz++;
        }
        r->xadj[i + 1] = nnz;
        r->self[i] = g->self[u];
        r->area[i] = g->area[u];
        if (!(deg > 1e-300)) deg = 1e-300;
        r->deg[i] = deg;
        r->sqdeg[i] = sqrt(deg);
    }
    return TSEG_OK;
}

/* The operator N = D^-1/2 W D^-1/2 of a region, W with the self loops; tmp [n] scratch. */
typedef struct normalized_op {
    const region_graph *r;
    double *tmp;
} normalized_op;

/* y = N x (tseg_segment_int_matvec). */
static void normalized_matvec(void *user, const double *x, double *y)
{
    const normalized_op *op = user;
    const region_graph *r = op->r;
    double *tmp = op->tmp;
    for (int32_t i = 0; i < r->n; i++)
        tmp[i] = x[i] / r->sqdeg[i];
    for (int32_t i = 0; i < r->n; i++) {
        double s = r->self[i] * tmp[i];
        for (int32_t p = r->xadj[i]; p < r->xadj[i + 1]; p++)
            s += r->w[p] * tmp[r->adj[p]];
        y[i] = s / r->sqdeg[i];
    }
}

/*
 * Second eigenvector of N = D^-1/2 W D^-1/2 (the first, D^1/2 1, has eigenvalue 1 and is
 * deflated), returned as the generalised eigenvector y = D^-1/2 v of (D - W) y = l D y
 * [SM00, Eq. 6-7]. out_y [r->n]. The eigenvector comes from eigen.c (restarted Lanczos).
 */
static tseg_status fiedler_vector(const region_graph *r, tseg_rng *rng, double *out_y)
{
    int32_t n = r->n;
    tseg_status rc = TSEG_OK;
    double *u0 = tseg_malloc_array((size_t)n, sizeof *u0);
    double *v = tseg_malloc_array((size_t)n, sizeof *v);
    normalized_op op = {r, tseg_malloc_array((size_t)n, sizeof *op.tmp)};
    if (!u0 || !v || !op.tmp) {
        rc = TSEG_NOMEM;
        goto done;
    }
    double sum_deg = 0.0;
    for (int32_t i = 0; i < n; i++)
        sum_deg += r->sqdeg[i] * r->sqdeg[i];
    double nu = sqrt(sum_deg);
    for (int32_t i = 0; i < n; i++)
        u0[i] = r->sqdeg[i] / nu;
    rc = tseg_segment_int_eigen_top(n, normalized_matvec, &op, u0, rng, v);
    if (rc != TSEG_OK) goto done;
    for (int32_t i = 0; i < n; i++)
        out_y[i] = v[i] / r->sqdeg[i];
done:
    tseg_free(u0);
    tseg_free(v);
    tseg_free(op.tmp);
    return rc;
}

typedef tseg_segment_int_keyed keyed;

int tseg_segment_int_keyed_cmp(const void *pa, const void *pb)
{
    const keyed *a = pa, *b = pb;
    if (a->key < b->key) return -1;
    if (a->key > b->key) return 1;
    return (a->index > b->index) - (a->index < b->index);
}

/*
 * Two-way normalized cut of a region: sweep the thresholds of the Fiedler vector and keep
 * the one with the least Ncut(A,B) = cut/vol(A) + cut/vol(B) [SM00, Eq. 2 and Sec. 3.1
 * "splitting point"] among those leaving at least min_side_area on both sides (a piece
 * smaller than that would only be merged back). out_side [r->n] gets 1 for A, 0 for B.
 * *out_ok = 0 when the region cannot be split.
 */
static tseg_status ncut_bipartition(const region_graph *r, tseg_rng *rng, double min_side_area,
                                    uint8_t *out_side, int *out_ok)
{
    int32_t n = r->n;
    *out_ok = 0;
    if (n < 2) return TSEG_OK;
    tseg_status rc = TSEG_OK;
    double *y = tseg_malloc_array((size_t)n, sizeof *y);
    keyed *order = tseg_malloc_array((size_t)n, sizeof *order);
    uint8_t *in_a = tseg_calloc((size_t)n, 1);
    if (!y || !order || !in_a) {
        rc = TSEG_NOMEM;
        goto done;
    }
    rc = fiedler_vector(r, rng, y);
    if (rc != TSEG_OK) goto done;
    for (int32_t i = 0; i < n; i++) {
        order[i].key = isfinite(y[i]) ? y[i] : 0.0;
        order[i].index = i;
    }
    qsort(order, (size_t)n, sizeof *order, tseg_segment_int_keyed_cmp);
    double vol = 0.0, area = 0.0;
    for (int32_t i = 0; i < n; i++) {
        vol += r->deg[i];
        area += r->area[i];
    }
    if (area < 2.0 * min_side_area) goto done;
    double cut = 0.0, vol_a = 0.0, area_a = 0.0, best = INFINITY;
    int32_t best_k = -1;
    for (int32_t k = 0; k + 1 < n; k++) {
        int32_t i = order[k].index;
        for (int32_t p = r->xadj[i]; p < r->xadj[i + 1]; p++)
            cut += in_a[r->adj[p]] ? -r->w[p] : r->w[p];
        in_a[i] = 1;
        vol_a += r->deg[i];
        area_a += r->area[i];
        if (area_a < min_side_area || area - area_a < min_side_area) continue;
        double vol_b = vol - vol_a;
        double ncut = cut / fmax(vol_a, 1e-300) + cut / fmax(vol_b, 1e-300);
        if (ncut < best) {
            best = ncut;
            best_k = k;
        }
    }
    if (best_k < 0) goto done;
    for (int32_t i = 0; i < n; i++)
        out_side[i] = 0;
    for (int32_t k = 0; k <= best_k; k++)
        out_side[order[k].index] = 1;
    *out_ok = 1;
done:
    tseg_free(y);
    tseg_free(order);
    tseg_free(in_a);
    return rc;
}

tseg_status tseg_segment_int_recursive_ncut(const tseg_segment_int_wgraph *g, int32_t target,
                                            double min_side_area, tseg_rng *rng,
                                            const tseg_reporter *rep, int32_t *region,
                                            int32_t *n_regions)
{
    int32_t n = g->n;
    int32_t nreg = *n_regions;
    tseg_status rc = TSEG_OK;
    int32_t cap = nreg + target + n + 1;
    double *reg_area = tseg_calloc((size_t)cap, sizeof *reg_area);
    uint8_t *done_split = tseg_calloc((size_t)cap, 1);
    int32_t *nodes = tseg_malloc_array((size_t)n + 1, sizeof *nodes);
    int32_t *loc = tseg_malloc_array((size_t)n + 1, sizeof *loc);
    uint8_t *side = tseg_malloc_array((size_t)n + 1, 1);
    int32_t *comp = tseg_malloc_array((size_t)n + 1, sizeof *comp);
    int32_t *stack = tseg_malloc_array((size_t)n + 1, sizeof *stack);
    region_graph rg = {0};
    if (!reg_area || !done_split || !nodes || !loc || !side || !comp || !stack) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t u = 0; u < n; u++) {
        reg_area[region[u]] += g->area[u];
        loc[u] = -1;
    }
    while (nreg < target) {
        int32_t pick = -1;
        for (int32_t r = 0; r < nreg; r++)
            if (!done_split[r] && (pick < 0 || reg_area[r] > reg_area[pick])) pick = r;
        if (pick < 0) break;
        int32_t nr = 0;
        for (int32_t u = 0; u < n; u++)
            if (region[u] == pick) {
                loc[u] = nr;
                nodes[nr++] = u;
            }
        int ok = 0;
        rc = region_graph_build(g, nodes, nr, loc, &rg);
        if (rc == TSEG_OK) rc = ncut_bipartition(&rg, rng, min_side_area, side, &ok);
        if (rc != TSEG_OK) goto done;
        if (!ok) {
            done_split[pick] = 1;
        } else {
            /* Connected pieces of each side; the first piece keeps the id `pick`. */
            for (int32_t i = 0; i < nr; i++)
                comp[i] = -1;
            int first = 1;
            reg_area[pick] = 0.0;
            for (int32_t s = 0; s < nr; s++) {
                if (comp[s] >= 0) continue;
                int32_t id = first ? pick : nreg++;
                first = 0;
                int32_t top = 0;
                stack[top++] = s;
                comp[s] = id;
                while (top > 0) {
                    int32_t i = stack[--top];
                    region[nodes[i]] = id;
                    reg_area[id] += g->area[nodes[i]];
                    for (int32_t p = rg.xadj[i]; p < rg.xadj[i + 1]; p++) {
                        int32_t j = rg.adj[p];
                        if (comp[j] < 0 && side[j] == side[i]) {
                            comp[j] = id;
                            stack[top++] = j;
                        }
                    }
                }
            }
        }
        for (int32_t i = 0; i < nr; i++)
            loc[nodes[i]] = -1;
        region_graph_free(&rg);
        if (tseg_report_progress(rep, "patches: normalized cuts", nreg, target)) {
            rc = TSEG_CANCELED;
            goto done;
        }
    }
    *n_regions = nreg;
done:
    region_graph_free(&rg);
    tseg_free(reg_area);
    tseg_free(done_split);
    tseg_free(nodes);
    tseg_free(loc);
    tseg_free(side);
    tseg_free(comp);
    tseg_free(stack);
    return rc;
}
