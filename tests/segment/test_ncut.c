/*
 * Tests segment/ncut.c: recursive normalized cuts on hand-made weighted graphs. Two cliques
 * joined by one weak edge split along that edge; a chain of three cliques splits into three;
 * a region whose sides would be too small is not split; the connected components given as
 * the initial regions are kept; the progress callback can cancel; allocation failures give
 * TSEG_NOMEM.
 */
#include "check.h"
#include "segment_int.h"

#include <stdlib.h>
#include <string.h>

/* n_cliques cliques of size k (weight 1 inside), clique c joined to c+1 by one edge of
   weight bridge (0: no edge). Unit areas, no self loops. */
static void make_cliques(int n_cliques, int k, double bridge, tseg_segment_int_wgraph *g)
{
    int32_t n = n_cliques * k;
    memset(g, 0, sizeof *g);
    g->n = n;
    g->xadj = calloc((size_t)n + 1, sizeof *g->xadj);
    g->adj = calloc((size_t)n * (size_t)k + 2, sizeof *g->adj);
    g->w = calloc((size_t)n * (size_t)k + 2, sizeof *g->w);
    g->len = calloc((size_t)n * (size_t)k + 2, sizeof *g->len);
    g->self = calloc((size_t)n, sizeof *g->self);
    g->area = calloc((size_t)n, sizeof *g->area);
    g->count = calloc((size_t)n, sizeof *g->count);
    int32_t nnz = 0;
    for (int32_t u = 0; u < n; u++) {
        int c = u / k;
        g->area[u] = 1.0;
        g->count[u] = 1;
        if (bridge > 0 && c > 0 && u == c * k) { /* first node of c <-> last node of c-1 */
            g->adj[nnz] = u - 1;
            g->w[nnz++] = bridge;
        }
        for (int32_t v = c * k; v < (c + 1) * k; v++)
            if (v != u) {
                g->adj[nnz] = v;
                g->w[nnz++] = 1.0;
            }
        if (bridge > 0 && c + 1 < n_cliques && u == (c + 1) * k - 1) {
            g->adj[nnz] = u + 1;
            g->w[nnz++] = bridge;
        }
        g->xadj[u + 1] = nnz;
    }
}

static void free_graph(tseg_segment_int_wgraph *g)
{
    free(g->xadj);
    free(g->adj);
    free(g->w);
    free(g->len);
    free(g->self);
    free(g->area);
    free(g->count);
}

/* Every clique of size k has one region, different cliques different regions. */
static int cliques_separated(const int32_t *region, int n_cliques, int k)
{
    for (int c = 0; c < n_cliques; c++) {
        for (int i = 1; i < k; i++)
            if (region[c * k + i] != region[c * k]) return 0;
        for (int d = 0; d < c; d++)
            if (region[d * k] == region[c * k]) return 0;
    }
    return 1;
}

static void test_two_cliques(void)
{
    tseg_segment_int_wgraph g;
    make_cliques(2, 8, 0.01, &g);
    int32_t region[16] = {0};
    int32_t n_regions = 1;
    tseg_rng rng;
    tseg_rng_seed(&rng, 1);
    CHECK_EQ(tseg_segment_int_recursive_ncut(&g, 2, 1.0, &rng, NULL, region, &n_regions), TSEG_OK);
    CHECK_EQ(n_regions, 2);
    CHECK(cliques_separated(region, 2, 8));
    /* target 1: nothing to do. */
    memset(region, 0, sizeof region);
    n_regions = 1;
    CHECK_EQ(tseg_segment_int_recursive_ncut(&g, 1, 1.0, &rng, NULL, region, &n_regions), TSEG_OK);
    CHECK_EQ(n_regions, 1);
    /* Each side would need more than half the area: no split. */
    n_regions = 1;
    CHECK_EQ(tseg_segment_int_recursive_ncut(&g, 2, 9.0, &rng, NULL, region, &n_regions), TSEG_OK);
    CHECK_EQ(n_regions, 1);
    for (int i = 0; i < 16; i++)
        CHECK_EQ(region[i], 0);
    free_graph(&g);
}

static void test_chain_of_three(void)
{
    tseg_segment_int_wgraph g;
    make_cliques(3, 6, 0.02, &g);
    int32_t region[18] = {0};
    int32_t n_regions = 1;
    tseg_rng rng;
    tseg_rng_seed(&rng, 5);
    CHECK_EQ(tseg_segment_int_recursive_ncut(&g, 3, 1.0, &rng, NULL, region, &n_regions), TSEG_OK);
    CHECK_EQ(n_regions, 3);
    CHECK(cliques_separated(region, 3, 6));
    free_graph(&g);
}

/* Two components given as two regions: target 2 exists already, target 4 splits neither
   clique into pieces below the minimum area. */
static void test_components_kept(void)
{
    tseg_segment_int_wgraph g;
    make_cliques(2, 5, 0.0, &g);
    int32_t region[10];
    for (int i = 0; i < 10; i++)
        region[i] = i / 5;
    int32_t n_regions = 2;
    tseg_rng rng;
    tseg_rng_seed(&rng, 2);
    CHECK_EQ(tseg_segment_int_recursive_ncut(&g, 4, 3.0, &rng, NULL, region, &n_regions), TSEG_OK);
    CHECK_EQ(n_regions, 2);
    CHECK(cliques_separated(region, 2, 5));
    free_graph(&g);
}

static int cancel_progress(void *user, const char *stage, long done, long total)
{
    (void)stage;
    (void)done;
    (void)total;
    ++*(int *)user;
    return 1;
}

static void test_cancel_and_nomem(void)
{
    tseg_segment_int_wgraph g;
    make_cliques(3, 6, 0.02, &g);
    int32_t region[18] = {0};
    int32_t n_regions = 1;
    int calls = 0;
    tseg_reporter rep = {NULL, cancel_progress, &calls};
    tseg_rng rng;
    tseg_rng_seed(&rng, 5);
    CHECK_EQ(tseg_segment_int_recursive_ncut(&g, 3, 1.0, &rng, &rep, region, &n_regions),
             TSEG_CANCELED);
    CHECK_EQ(calls, 1);
    int ok = 0;
    for (long k = 0; k < 60 && !ok; k++) {
        memset(region, 0, sizeof region);
        n_regions = 1;
        tseg_rng_seed(&rng, 5);
        tseg_alloc_fail_after(k);
        tseg_status rc =
            tseg_segment_int_recursive_ncut(&g, 3, 1.0, &rng, NULL, region, &n_regions);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK)
            ok = 1;
        else
            CHECK_EQ(rc, TSEG_NOMEM);
    }
    CHECK(ok);
    CHECK_EQ(n_regions, 3);
    free_graph(&g);
}

int main(void)
{
    RUN(test_two_cliques);
    RUN(test_chain_of_three);
    RUN(test_components_kept);
    RUN(test_cancel_and_nomem);
    return check_report();
}
