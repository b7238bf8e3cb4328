/*
 * patches.c - normalized-cut patches of a mesh (the over-segmentation of Sec. 3).
 *
 * Pipeline:
 *   1. Face dual graph with concavity affinity (Katz & Tal 2003 style): for the edge shared by
 *      faces f and g, d = 1 - cos(theta) with theta the dihedral angle (tseg_topology sign
 *      convention: positive = convex), d *= convex_weight on convex edges, and
 *      w = max(exp(-d / mean d), min_affinity) * edge length. Concave creases are cheap to
 *      cut; the floor keeps crease-locked faces from dominating the Fiedler vector.
 *   2. Multilevel coarsening (as in METIS): repeated matching of adjacent nodes, preferring
 *      the pair with the highest mean affinity per unit of shared boundary, until about
 *      decimate_faces nodes remain. Coarse edge weights are sums of fine ones and every coarse
 *      node keeps the fine degree sum as its volume (internal affinity as a self loop), so the
 *      normalized cut of any partition into whole coarse nodes equals the fine one exactly.
 *   3. Recursive two-way normalized cuts [SM00] (ncut.c): the region with the largest area is
 *      split at the best Ncut threshold of its Fiedler vector (second eigenvector of the
 *      normalized affinity D^-1/2 W D^-1/2, by restarted Lanczos in eigen.c; only thresholds
 *      leaving both sides at least the minimum patch area count), and each side is split into
 *      its connected pieces, until target_patches regions exist.
 *      tseg_mesh_decimate is deliberately not used: a geometric decimation needs a
 *      nearest-face map back, which can join faces of different components or parts, while
 *      graph coarsening keeps every boundary on an original edge.
 *   4. Back on the original faces: greedy boundary smoothing (a face moves to the patch it is
 *      most strongly attached to), then every patch is made connected and pieces smaller than
 *      min_patch_fraction of the mean patch area are merged into their strongest neighbour.
 *   5. Patch graph: summed affinity and boundary length between adjacent patches.
 *
 * Invariants of the result: every face has a patch; every patch is edge-connected; faces of
 * different connected components never share a patch; patch ids are ordered by their first
 * face in the canonical face order (tseg_mesh_canonical_order), in which all the processing
 * runs, so the output does not depend on how the faces and vertices are numbered.
 *
 * References:
 *   Shi & Malik, "Normalized cuts and image segmentation", PAMI 2000 [SM00], Sec. 2-3.
 *   Katz & Tal, "Hierarchical mesh decomposition using fuzzy clustering and cuts", SIGGRAPH
 *   2003 (concavity distance with the convex factor).
 *   Karypis & Kumar, "A fast and high quality multilevel scheme for partitioning irregular
 *   graphs", SISC 1998 (heavy-edge matching).
 *   Method paper Sec. 3 "Initial segmentation": about 50 patches with concavity affinity.
 */
#include "segment_int.h"
#include "tseg_oversegment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void tseg_patch_params_init(tseg_patch_params *params)
{
    params->target_patches = TSEG_PATCHES_TARGET;
    params->decimate_faces = 4000;   /* coarse dual graph size: bounds the spectral cuts' cost */
    params->convex_weight = 0.15;    /* Katz & Tal's eta for convex edges (0.1-0.2) */
    params->min_affinity = 0.05;
    params->min_patch_fraction = 0.1;
    params->refine_passes = 2;
    params->seed = 1;
    params->face_order = NULL;
}

/* ---------------------------------------------------------------- weighted graph */

typedef tseg_segment_int_wgraph wgraph;
typedef tseg_segment_int_keyed keyed;

static void wgraph_free(wgraph *g)
{
    if (!g) return;
    tseg_free(g->xadj);
    tseg_free(g->adj);
    tseg_free(g->w);
    tseg_free(g->len);
    tseg_free(g->self);
    tseg_free(g->area);
    tseg_free(g->count);
    memset(g, 0, sizeof *g);
}

static tseg_status wgraph_alloc(wgraph *g, int32_t n, int32_t nnz)
{
    memset(g, 0, sizeof *g);
    g->n = n;
    g->xadj = tseg_malloc_array((size_t)n + 1, sizeof *g->xadj);
    g->adj = tseg_malloc_array((size_t)nnz + 1, sizeof *g->adj);
    g->w = tseg_malloc_array((size_t)nnz + 1, sizeof *g->w);
    g->len = tseg_malloc_array((size_t)nnz + 1, sizeof *g->len);
    g->self = tseg_calloc((size_t)n + 1, sizeof *g->self);
    g->area = tseg_calloc((size_t)n + 1, sizeof *g->area);
    g->count = tseg_calloc((size_t)n + 1, sizeof *g->count);
    if (!g->xadj || !g->adj || !g->w || !g->len || !g->self || !g->area || !g->count) {
        wgraph_free(g);
        return TSEG_NOMEM;
    }
    return TSEG_OK;
}

/*
 * The graph's inputs on a fixed grid (multiples of 2^-24, about 6e-8). Edge lengths and face
 * areas are first divided by their mesh means, so every input is dimensionless. The same mesh
 * rotated, scaled or moved gives inputs that differ only by rounding (~1e-16 relative); on
 * the grid they are bit-identical except for the rare value that straddles a grid point, and
 * so are all the discrete decisions below (matching, Ncut thresholds, merges), which would
 * otherwise amplify the rounding into different patches (`transeg bench invariance` checks
 * it). Grid sums are exact, so the mean concavity does not depend on summation order.
 */
#define GRID_SCALE 16777216.0 /* 2^24 */
static double on_grid(double x)
{
    return isfinite(x) ? nearbyint(x * GRID_SCALE) / GRID_SCALE : 0.0;
}

/* Concavity distance of an edge with dihedral angle theta (file comment, step 1), on the grid. */
static double concavity(double theta, double convex_weight)
{
    double d = 1.0 - cos(theta);
    if (theta > 0.0) d *= convex_weight;
    if (!isfinite(d) || d < 0.0) d = 0.0;
    return on_grid(d);
}

/* Does face g list face f as a neighbour? */
static int lists_neighbor(const tseg_topology *topo, int32_t g, int32_t f)
{
    for (int e = 0; e < 3; e++)
        if (topo->face_neighbors[3 * (size_t)g + (size_t)e] == f) return 1;
    return 0;
}

/*
 * Dual graph of the original faces with concavity affinity. Node i is face order[i] (the
 * canonical order, tseg_mesh_canonical_order; rank is its inverse), so everything below runs
 * the same for the same mesh with its faces or vertices numbered differently; each node's
 * neighbours are sorted. The entry (f, e) -> g is used from the side of the lower node, or
 * from f when g does not list f back, so the graph is symmetric even if the topology is not.
 */
static void sort_row(wgraph *g, int32_t u)
{
    for (int32_t i = g->xadj[u] + 1; i < g->xadj[u + 1]; i++)
        for (int32_t j = i; j > g->xadj[u] && g->adj[j] < g->adj[j - 1]; j--) {
            int32_t ta = g->adj[j];
            g->adj[j] = g->adj[j - 1];
            g->adj[j - 1] = ta;
            double tw = g->w[j];
            g->w[j] = g->w[j - 1];
            g->w[j - 1] = tw;
            double tl = g->len[j];
            g->len[j] = g->len[j - 1];
            g->len[j - 1] = tl;
        }
}

static tseg_status build_fine_graph(const tseg_mesh *mesh, const tseg_topology *topo,
                                    const int32_t *order, const int32_t *rank,
                                    double convex_weight, double min_affinity, wgraph *out,
                                    tseg_error *err)
{
    int32_t nf = mesh->n_faces;
    tseg_status rc = TSEG_OK;
    int32_t *deg = tseg_calloc((size_t)nf + 1, sizeof *deg);
    uint8_t *use = tseg_calloc((size_t)nf * 3 + 1, 1);
    double *face_area = tseg_malloc_array((size_t)nf + 1, sizeof *face_area);
    if (!deg || !use || !face_area) {
        rc = tseg_error_set(err, TSEG_NOMEM, "patches: out of memory for the dual graph");
        goto done;
    }
    tseg_mesh_face_areas(mesh, face_area);
    for (int32_t f = 0; f < nf; f++)
        if (!isfinite(face_area[f])) face_area[f] = 0.0;
    double sum_d = 0.0, sum_len = 0.0, sum_area = 0.0;
    long n_edges = 0;
    for (int32_t i = 0; i < nf; i++) {
        int32_t f = order[i];
        sum_area += face_area[f];
        for (int e = 0; e < 3; e++) {
            size_t k = 3 * (size_t)f + (size_t)e;
            int32_t g = topo->face_neighbors[k];
            if (g < 0 || g == f || g >= nf) continue;
            int32_t j = rank[g];
            if (i > j && lists_neighbor(topo, g, f)) continue;
            use[k] = 1;
            deg[i]++;
            deg[j]++;
            double len = topo->edge_length[k];
            sum_len += isfinite(len) && len > 0.0 ? len : 0.0;
            n_edges++;
        }
    }
    double mean_len = n_edges ? sum_len / (double)n_edges : 1.0;
    if (!(mean_len > 0.0)) mean_len = 1.0;
    double mean_area = nf ? sum_area / (double)nf : 1.0;
    if (!(mean_area > 0.0)) mean_area = 1.0;
    /* The concavity distances, on the grid, and their mean (an exact sum of grid values). */
    for (int32_t f = 0; f < nf; f++)
        for (int e = 0; e < 3; e++) {
            size_t k = 3 * (size_t)f + (size_t)e;
            if (use[k]) sum_d += concavity(topo->dihedral[k], convex_weight);
        }
    double mean_d = n_edges ? sum_d / (double)n_edges : 0.0;
    if (!(mean_d > 1e-12)) mean_d = 1.0; /* flat mesh: every affinity is 1 */
    int32_t nnz = 0;
    for (int32_t i = 0; i < nf; i++) nnz += deg[i];
    rc = wgraph_alloc(out, nf, nnz);
    if (rc != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "patches: out of memory for the dual graph");
        goto done;
    }
    out->xadj[0] = 0;
    for (int32_t i = 0; i < nf; i++) out->xadj[i + 1] = out->xadj[i] + deg[i];
    for (int32_t i = 0; i < nf; i++) deg[i] = out->xadj[i]; /* fill cursor */
    for (int32_t i = 0; i < nf; i++) {
        int32_t f = order[i];
        out->area[i] = on_grid(face_area[f] / mean_area);
        out->count[i] = 1;
        for (int e = 0; e < 3; e++) {
            size_t k = 3 * (size_t)f + (size_t)e;
            if (!use[k]) continue;
            int32_t j = rank[topo->face_neighbors[k]];
            double d = concavity(topo->dihedral[k], convex_weight);
            double len = topo->edge_length[k];
            len = isfinite(len) && len > 0.0 ? on_grid(len / mean_len) : 0.0;
            double a = exp(-d / mean_d);
            if (a < min_affinity) a = min_affinity;
            double w = a * fmax(len, 1e-6);
            int32_t pi = deg[i]++, pj = deg[j]++;
            out->adj[pi] = j;
            out->w[pi] = w;
            out->len[pi] = len;
            out->adj[pj] = i;
            out->w[pj] = w;
            out->len[pj] = len;
        }
    }
    for (int32_t i = 0; i < nf; i++) sort_row(out, i);
done:
    tseg_free(deg);
    tseg_free(use);
    tseg_free(face_area);
    return rc;
}

/* ---------------------------------------------------------------- coarsening */

/*
 * One level of matching. Nodes are visited in a seeded random order; an unmatched node pairs
 * with the unmatched neighbour of highest mean affinity (w / len) whose combined face count
 * stays <= max_count. map [g->n] receives the coarse node of every node.
 */
static tseg_status coarsen_level(const wgraph *g, tseg_rng *rng, int32_t max_count,
                                 int32_t *map, wgraph *out)
{
    int32_t n = g->n;
    tseg_status rc = TSEG_OK;
    int32_t *order = tseg_malloc_array((size_t)n + 1, sizeof *order);
    int32_t *match = tseg_malloc_array((size_t)n + 1, sizeof *match);
    int32_t *members = tseg_malloc_array(2 * (size_t)n + 2, sizeof *members);
    int32_t *pos = tseg_malloc_array((size_t)n + 1, sizeof *pos);
    if (!order || !match || !members || !pos) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t i = 0; i < n; i++) {
        order[i] = i;
        match[i] = -1;
    }
    for (int32_t i = n - 1; i > 0; i--) {
        int32_t j = (int32_t)tseg_rng_below(rng, (uint64_t)i + 1);
        int32_t t = order[i];
        order[i] = order[j];
        order[j] = t;
    }
    for (int32_t k = 0; k < n; k++) {
        int32_t u = order[k];
        if (match[u] >= 0) continue;
        int32_t best = -1;
        double best_score = -1.0;
        for (int32_t p = g->xadj[u]; p < g->xadj[u + 1]; p++) {
            int32_t v = g->adj[p];
            if (v == u || match[v] >= 0) continue;
            if (g->count[u] + g->count[v] > max_count) continue;
            double score = g->w[p] / fmax(g->len[p], 1e-300);
            if (score > best_score || (score == best_score && v < best)) {
                best_score = score;
                best = v;
            }
        }
        if (best >= 0) {
            match[u] = best;
            match[best] = u;
        } else {
            match[u] = u;
        }
    }
    int32_t nc = 0;
    for (int32_t u = 0; u < n; u++) map[u] = -1;
    for (int32_t u = 0; u < n; u++) {
        if (map[u] >= 0) continue;
        map[u] = nc;
        members[2 * nc] = u;
        members[2 * nc + 1] = match[u];
        if (match[u] != u) map[match[u]] = nc;
        nc++;
    }
    rc = wgraph_alloc(out, nc, g->xadj[n]);
    if (rc != TSEG_OK) goto done;
    for (int32_t c = 0; c < nc; c++) pos[c] = -1;
    int32_t nnz = 0;
    out->xadj[0] = 0;
    for (int32_t c = 0; c < nc; c++) {
        int32_t start = nnz;
        for (int m = 0; m < 2; m++) {
            int32_t u = members[2 * c + m];
            if (m == 1 && u == members[2 * c]) break;
            out->self[c] += g->self[u];
            out->area[c] += g->area[u];
            out->count[c] += g->count[u];
            for (int32_t p = g->xadj[u]; p < g->xadj[u + 1]; p++) {
                int32_t cv = map[g->adj[p]];
                if (cv == c) {
                    out->self[c] += g->w[p]; /* seen once from each side: 2w in total */
                } else if (pos[cv] >= start && out->adj[pos[cv]] == cv) {
                    out->w[pos[cv]] += g->w[p];
                    out->len[pos[cv]] += g->len[p];
                } else {
                    pos[cv] = nnz;
                    out->adj[nnz] = cv;
                    out->w[nnz] = g->w[p];
                    out->len[nnz] = g->len[p];
                    nnz++;
                }
            }
        }
        out->xadj[c + 1] = nnz;
    }
done:
    tseg_free(order);
    tseg_free(match);
    tseg_free(members);
    tseg_free(pos);
    return rc;
}

/* Connected components of g into comp [g->n]; returns the count or -1 on NOMEM. */
static int32_t graph_components(const wgraph *g, int32_t *comp)
{
    int32_t *stack = tseg_malloc_array((size_t)g->n + 1, sizeof *stack);
    if (!stack) return -1;
    for (int32_t u = 0; u < g->n; u++) comp[u] = -1;
    int32_t nc = 0;
    for (int32_t s = 0; s < g->n; s++) {
        if (comp[s] >= 0) continue;
        int32_t top = 0;
        stack[top++] = s;
        comp[s] = nc;
        while (top > 0) {
            int32_t u = stack[--top];
            for (int32_t p = g->xadj[u]; p < g->xadj[u + 1]; p++) {
                int32_t v = g->adj[p];
                if (comp[v] < 0) {
                    comp[v] = nc;
                    stack[top++] = v;
                }
            }
        }
        nc++;
    }
    tseg_free(stack);
    return nc;
}

/* ---------------------------------------------------------------- fine-level clean-up */

/*
 * Greedy boundary smoothing on the original faces: a face moves to the neighbouring patch it
 * shares strictly more affinity with than with its own patch (at most 3 neighbours, so this
 * removes jagged single-face teeth left by the coarse boundaries). Patches never empty.
 */
static void smooth_boundaries(const wgraph *fine, int32_t *label, double *patch_area,
                              int passes)
{
    for (int pass = 0; pass < passes; pass++) {
        long moved = 0;
        for (int32_t f = 0; f < fine->n; f++) {
            int32_t own = label[f];
            double w_own = 0.0;
            int32_t cand[8];
            double cand_w[8];
            int nc = 0;
            for (int32_t p = fine->xadj[f]; p < fine->xadj[f + 1]; p++) {
                int32_t l = label[fine->adj[p]];
                if (l == own) {
                    w_own += fine->w[p];
                    continue;
                }
                int k;
                for (k = 0; k < nc; k++)
                    if (cand[k] == l) break;
                if (k == nc) {
                    if (nc == 8) continue;
                    cand[nc] = l;
                    cand_w[nc++] = 0.0;
                }
                cand_w[k] += fine->w[p];
            }
            int best = -1;
            for (int k = 0; k < nc; k++)
                if (cand_w[k] > w_own * (1.0 + 1e-9) &&
                    (best < 0 || cand_w[k] > cand_w[best] ||
                     (cand_w[k] == cand_w[best] && cand[k] < cand[best])))
                    best = k;
            if (best < 0 || patch_area[own] - fine->area[f] <= 0.0) continue;
            patch_area[own] -= fine->area[f];
            patch_area[cand[best]] += fine->area[f];
            label[f] = cand[best];
            moved++;
        }
        if (!moved) break;
    }
}

static int32_t uf_find(int32_t *parent, int32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

typedef struct pair_w {
    int32_t a, b;
    double w, len;
} pair_w;

static int pair_cmp(const void *pa, const void *pb)
{
    const pair_w *x = pa, *y = pb;
    if (x->a != y->a) return (x->a > y->a) - (x->a < y->a);
    return (x->b > y->b) - (x->b < y->b);
}

/*
 * Boundary pairs between different labels, aggregated: out [*out_n] sorted by (a, b) with
 * a < b, weights and lengths summed over the shared original edges.
 */
static tseg_status label_pairs(const wgraph *fine, const int32_t *label, pair_w **out,
                               int32_t *out_n)
{
    int32_t cnt = 0;
    for (int32_t f = 0; f < fine->n; f++)
        for (int32_t p = fine->xadj[f]; p < fine->xadj[f + 1]; p++)
            if (f < fine->adj[p] && label[f] != label[fine->adj[p]]) cnt++;
    pair_w *pw = tseg_malloc_array((size_t)cnt + 1, sizeof *pw);
    if (!pw) return TSEG_NOMEM;
    cnt = 0;
    for (int32_t f = 0; f < fine->n; f++)
        for (int32_t p = fine->xadj[f]; p < fine->xadj[f + 1]; p++) {
            int32_t g = fine->adj[p];
            if (f < g && label[f] != label[g]) {
                int32_t a = label[f], b = label[g];
                pw[cnt].a = a < b ? a : b;
                pw[cnt].b = a < b ? b : a;
                pw[cnt].w = fine->w[p];
                pw[cnt].len = fine->len[p];
                cnt++;
            }
        }
    qsort(pw, (size_t)cnt, sizeof *pw, pair_cmp);
    int32_t m = 0;
    for (int32_t i = 0; i < cnt; i++) {
        if (m > 0 && pw[m - 1].a == pw[i].a && pw[m - 1].b == pw[i].b) {
            pw[m - 1].w += pw[i].w;
            pw[m - 1].len += pw[i].len;
        } else {
            pw[m++] = pw[i];
        }
    }
    *out = pw;
    *out_n = m;
    return TSEG_OK;
}

/*
 * Make every patch connected and absorb small pieces: the connected pieces of each label
 * become candidates; pieces with area < min_area merge (smallest first) into the neighbour
 * sharing the most affinity. Pieces without neighbours (whole small components) stay.
 * On return label holds ids 0..*out_n-1 ordered by lowest face index.
 */
static tseg_status enforce_connected(const wgraph *fine, double min_area, int32_t *label,
                                     int32_t *out_n)
{
    int32_t n = fine->n;
    tseg_status rc = TSEG_OK;
    int32_t *piece = tseg_malloc_array((size_t)n + 1, sizeof *piece);
    int32_t *stack = tseg_malloc_array((size_t)n + 1, sizeof *stack);
    double *area = NULL;
    int32_t *parent = NULL, *order = NULL, *remap = NULL;
    double *acc = NULL;
    pair_w *pw = NULL;
    int32_t npw = 0;
    if (!piece || !stack) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t f = 0; f < n; f++) piece[f] = -1;
    int32_t np = 0;
    for (int32_t s = 0; s < n; s++) {
        if (piece[s] >= 0) continue;
        int32_t top = 0;
        stack[top++] = s;
        piece[s] = np;
        while (top > 0) {
            int32_t f = stack[--top];
            for (int32_t p = fine->xadj[f]; p < fine->xadj[f + 1]; p++) {
                int32_t g = fine->adj[p];
                if (piece[g] < 0 && label[g] == label[f]) {
                    piece[g] = np;
                    stack[top++] = g;
                }
            }
        }
        np++;
    }
    area = tseg_calloc((size_t)np + 1, sizeof *area);
    parent = tseg_malloc_array((size_t)np + 1, sizeof *parent);
    order = tseg_malloc_array((size_t)np + 1, sizeof *order);
    remap = tseg_malloc_array((size_t)np + 1, sizeof *remap);
    acc = tseg_calloc((size_t)np + 1, sizeof *acc);
    if (!area || !parent || !order || !remap || !acc) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t f = 0; f < n; f++) area[piece[f]] += fine->area[f];
    rc = label_pairs(fine, piece, &pw, &npw);
    if (rc != TSEG_OK) goto done;
    for (int32_t i = 0; i < np; i++) parent[i] = i;
    /* Smallest pieces first (ties by id), each merged into its strongest neighbour. */
    {
        keyed *ka = tseg_malloc_array((size_t)np + 1, sizeof *ka);
        if (!ka) {
            rc = TSEG_NOMEM;
            goto done;
        }
        for (int32_t i = 0; i < np; i++) {
            ka[i].key = area[i];
            ka[i].index = i;
        }
        qsort(ka, (size_t)np, sizeof *ka, tseg_segment_int_keyed_cmp);
        for (int32_t i = 0; i < np; i++) order[i] = ka[i].index;
        tseg_free(ka);
    }
    for (int changed = 1; changed;) {
        changed = 0;
        for (int32_t oi = 0; oi < np; oi++) {
            int32_t s = order[oi];
            if (uf_find(parent, s) != s || area[s] >= min_area) continue;
            int32_t best = -1;
            for (int32_t k = 0; k < npw; k++) {
                int32_t a = uf_find(parent, pw[k].a), b = uf_find(parent, pw[k].b);
                if (a == b || (a != s && b != s)) continue;
                int32_t o = a == s ? b : a;
                acc[o] += pw[k].w;
                if (best < 0 || acc[o] > acc[best] || (acc[o] == acc[best] && o < best))
                    best = o;
            }
            if (best < 0) continue;
            for (int32_t k = 0; k < npw; k++) {
                acc[uf_find(parent, pw[k].a)] = 0.0;
                acc[uf_find(parent, pw[k].b)] = 0.0;
            }
            parent[s] = best;
            area[best] += area[s];
            changed = 1;
        }
    }
    for (int32_t i = 0; i < np; i++) remap[i] = -1;
    int32_t nl = 0;
    for (int32_t f = 0; f < n; f++) {
        int32_t root = uf_find(parent, piece[f]);
        if (remap[root] < 0) remap[root] = nl++;
        label[f] = remap[root];
    }
    *out_n = nl;
done:
    tseg_free(piece);
    tseg_free(stack);
    tseg_free(area);
    tseg_free(parent);
    tseg_free(order);
    tseg_free(remap);
    tseg_free(acc);
    tseg_free(pw);
    return rc;
}

/* ---------------------------------------------------------------- public entry points */

void tseg_patches_free(tseg_patches *patches)
{
    if (!patches) return;
    tseg_free(patches->face_patch);
    tseg_free(patches->patch_area);
    tseg_free(patches->adj_start);
    tseg_free(patches->adj);
    tseg_free(patches->adj_weight);
    tseg_free(patches->adj_length);
    memset(patches, 0, sizeof *patches);
}

static tseg_status check_inputs(const tseg_mesh *mesh, const tseg_topology *topology,
                                const tseg_patch_params *params, tseg_error *err)
{
    if (mesh->n_faces <= 0 || topology->n_faces != mesh->n_faces || !topology->face_neighbors ||
        !topology->dihedral || !topology->edge_length)
        return tseg_error_set(err, TSEG_INVAL,
                              "patches: topology does not match the mesh (%d vs %d faces)",
                              (int)topology->n_faces, (int)mesh->n_faces);
    if (params->target_patches < 1 || params->decimate_faces < 0 ||
        !(params->convex_weight >= 0.0) || !(params->min_patch_fraction >= 0.0) ||
        !(params->min_affinity > 0.0 && params->min_affinity <= 1.0) ||
        params->refine_passes < 0)
        return tseg_error_set(err, TSEG_INVAL,
                              "patches: bad parameters (target_patches %d, decimate_faces %d, "
                              "convex_weight %g, min_patch_fraction %g, refine_passes %d)",
                              params->target_patches, params->decimate_faces,
                              params->convex_weight, params->min_patch_fraction,
                              params->refine_passes);
    return TSEG_OK;
}

/* The processing order of the faces (params->face_order, checked, or the canonical order)
   and its inverse: order [n_faces], rank [n_faces]. */
static tseg_status face_order(const tseg_mesh *mesh, const tseg_topology *topology,
                              const tseg_patch_params *params, int32_t *order, int32_t *rank,
                              tseg_error *err)
{
    int32_t nf = mesh->n_faces;
    if (!params->face_order) return tseg_mesh_canonical_order(mesh, topology, order, rank, err);
    for (int32_t f = 0; f < nf; f++) rank[f] = -1;
    for (int32_t i = 0; i < nf; i++) {
        int32_t f = params->face_order[i];
        if (f < 0 || f >= nf || rank[f] >= 0)
            return tseg_error_set(err, TSEG_INVAL,
                                  "patches: face_order[%d] = %d: not a permutation", (int)i,
                                  (int)f);
        order[i] = f;
        rank[f] = i;
    }
    return TSEG_OK;
}

/*
 * Multilevel coarsening of fine (file comment, step 2) until about target_nodes nodes remain
 * (0: none). f2c [n] maps every fine node to its node in the result, map [n] is scratch. The
 * result is *cur after *out_levels > 0 levels, fine itself otherwise.
 */
static tseg_status coarsen(const wgraph *fine, int32_t target_nodes, tseg_rng *rng, int32_t *f2c,
                           int32_t *map, wgraph *cur, int *out_levels)
{
    int32_t nf = fine->n;
    wgraph next = {0};
    const wgraph *g = fine;
    int levels = 0;
    for (int32_t f = 0; f < nf; f++) f2c[f] = f;
    while (target_nodes > 0 && g->n > target_nodes && levels < 40) {
        /* Bounded node size keeps coarse nodes of comparable area. */
        int32_t max_count = (int32_t)(4 * (int64_t)nf / target_nodes) + 1;
        tseg_status rc = coarsen_level(g, rng, max_count, map, &next);
        if (rc != TSEG_OK) {
            wgraph_free(&next);
            *out_levels = levels;
            return rc;
        }
        for (int32_t f = 0; f < nf; f++) f2c[f] = map[f2c[f]];
        int shrunk = next.n < g->n - g->n / 20;
        if (g == cur) wgraph_free(cur);
        *cur = next;
        memset(&next, 0, sizeof next);
        g = cur;
        levels++;
        if (!shrunk) break;
    }
    *out_levels = levels;
    return TSEG_OK;
}

/* Patch areas and the patch graph (file comment, step 5) of out->face_patch on fine. */
static tseg_status patch_graph(const wgraph *fine, tseg_patches *out)
{
    tseg_status rc = TSEG_OK;
    pair_w *pw = NULL;
    int32_t npw = 0;
    int32_t *cursor = NULL;
    out->patch_area = tseg_calloc((size_t)out->n_patches + 1, sizeof *out->patch_area);
    out->adj_start = tseg_calloc((size_t)out->n_patches + 1, sizeof *out->adj_start);
    if (!out->patch_area || !out->adj_start) return TSEG_NOMEM;
    for (int32_t f = 0; f < out->n_faces; f++)
        out->patch_area[out->face_patch[f]] += fine->area[f];
    rc = label_pairs(fine, out->face_patch, &pw, &npw);
    if (rc != TSEG_OK) return rc;
    out->adj = tseg_malloc_array(2 * (size_t)npw + 1, sizeof *out->adj);
    out->adj_weight = tseg_malloc_array(2 * (size_t)npw + 1, sizeof *out->adj_weight);
    out->adj_length = tseg_malloc_array(2 * (size_t)npw + 1, sizeof *out->adj_length);
    cursor = tseg_calloc((size_t)out->n_patches + 1, sizeof *cursor);
    if (!out->adj || !out->adj_weight || !out->adj_length || !cursor) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t k = 0; k < npw; k++) {
        cursor[pw[k].a]++;
        cursor[pw[k].b]++;
    }
    out->adj_start[0] = 0;
    for (int32_t p = 0; p < out->n_patches; p++) {
        out->adj_start[p + 1] = out->adj_start[p] + cursor[p];
        cursor[p] = out->adj_start[p];
    }
    /* pw is sorted by (a, b): rows fill in increasing neighbour order. */
    for (int32_t pass = 0; pass < 2; pass++)
        for (int32_t k = 0; k < npw; k++) {
            /* pass 0: entries (b -> a) with a < b; pass 1: (a -> b). Row b gets its
               smaller neighbours first, row a its larger ones after. */
            int32_t row = pass == 0 ? pw[k].b : pw[k].a;
            int32_t col = pass == 0 ? pw[k].a : pw[k].b;
            int32_t at = cursor[row]++;
            out->adj[at] = col;
            out->adj_weight[at] = pw[k].w;
            out->adj_length[at] = pw[k].len;
        }
done:
    tseg_free(cursor);
    tseg_free(pw);
    return rc;
}

tseg_status tseg_patches_compute(const tseg_mesh *mesh, const tseg_topology *topology,
                                 const tseg_patch_params *params, const tseg_reporter *rep,
                                 tseg_patches *out_patches, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    wgraph fine = {0}, cur = {0};
    int32_t *f2c = NULL, *map = NULL, *region = NULL, *order = NULL, *rank = NULL;
    double *parea = NULL;
    tseg_patches out = {0};
    if (!mesh || !topology || !params || !out_patches)
        return tseg_error_set(err, TSEG_INVAL, "patches: NULL argument");
    memset(out_patches, 0, sizeof *out_patches);
    rc = check_inputs(mesh, topology, params, err);
    if (rc != TSEG_OK) return rc;
    double t0 = tseg_time_now();
    int32_t nf = mesh->n_faces;
    tseg_rng rng;
    tseg_rng_seed(&rng, params->seed);

    order = tseg_malloc_array((size_t)nf, sizeof *order);
    rank = tseg_malloc_array((size_t)nf, sizeof *rank);
    if (!order || !rank) goto nomem;
    rc = face_order(mesh, topology, params, order, rank, err);
    if (rc != TSEG_OK) goto done;
    rc = build_fine_graph(mesh, topology, order, rank, params->convex_weight,
                          params->min_affinity, &fine, err);
    if (rc != TSEG_OK) goto done;

    /* Multilevel coarsening; f2c maps every original face to its node in g. */
    f2c = tseg_malloc_array((size_t)nf, sizeof *f2c);
    map = tseg_malloc_array((size_t)nf, sizeof *map);
    if (!f2c || !map) goto nomem;
    int32_t target_nodes = params->decimate_faces;
    if (target_nodes > 0 && target_nodes < 4 * params->target_patches)
        target_nodes = 4 * params->target_patches;
    int levels = 0;
    if (coarsen(&fine, target_nodes, &rng, f2c, map, &cur, &levels) != TSEG_OK) goto nomem;
    const wgraph *g = levels > 0 ? &cur : &fine;
    double t1 = tseg_time_now();

    /* Recursive normalized cuts, starting from the connected components. */
    region = tseg_malloc_array((size_t)g->n + 1, sizeof *region);
    if (!region) goto nomem;
    int32_t n_regions = graph_components(g, region);
    if (n_regions < 0) goto nomem;
    double total_area = 0.0;
    for (int32_t f = 0; f < nf; f++) total_area += fine.area[f];
    double min_area = params->min_patch_fraction * total_area / params->target_patches;
    rc = tseg_segment_int_recursive_ncut(g, params->target_patches, min_area, &rng, rep, region,
                                         &n_regions);
    if (rc == TSEG_NOMEM) goto nomem;
    if (rc == TSEG_CANCELED) {
        rc = tseg_error_set(err, TSEG_CANCELED, "patches: canceled");
        goto done;
    }
    if (rc != TSEG_OK) {
        rc = tseg_error_set(err, rc, "patches: eigen-solver failed (%s)", tseg_status_str(rc));
        goto done;
    }
    double t2 = tseg_time_now();

    /* Back to the original faces. */
    out.n_faces = nf;
    out.face_patch = tseg_malloc_array((size_t)nf, sizeof *out.face_patch);
    parea = tseg_calloc((size_t)n_regions + 1, sizeof *parea);
    if (!out.face_patch || !parea) goto nomem;
    for (int32_t f = 0; f < nf; f++) {
        out.face_patch[f] = region[f2c[f]];
        parea[out.face_patch[f]] += fine.area[f];
    }
    smooth_boundaries(&fine, out.face_patch, parea, params->refine_passes);
    rc = enforce_connected(&fine, min_area, out.face_patch, &out.n_patches);
    if (rc != TSEG_OK) goto nomem;
    if (patch_graph(&fine, &out) != TSEG_OK) goto nomem;
    double t3 = tseg_time_now();
    tseg_report_log(rep, TSEG_LOG_DEBUG,
                    "patches: %d faces -> %d coarse nodes (%d levels, %.3f s), %d regions "
                    "(%.3f s), %d patches (%.3f s total)",
                    (int)nf, (int)g->n, levels, t1 - t0, (int)n_regions, t2 - t1,
                    (int)out.n_patches, t3 - t0);
    /* Nodes back to faces: node i is face order[i]. */
    for (int32_t i = 0; i < nf; i++) map[order[i]] = out.face_patch[i];
    memcpy(out.face_patch, map, (size_t)nf * sizeof *map);
    *out_patches = out;
    memset(&out, 0, sizeof out);
    goto done;
nomem:
    rc = tseg_error_set(err, TSEG_NOMEM, "patches: out of memory (%d faces)", (int)mesh->n_faces);
done:
    tseg_patches_free(&out);
    wgraph_free(&fine);
    wgraph_free(&cur);
    tseg_free(f2c);
    tseg_free(map);
    tseg_free(region);
    tseg_free(order);
    tseg_free(rank);
    tseg_free(parea);
    return rc;
}
