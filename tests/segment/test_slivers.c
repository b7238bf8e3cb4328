/* Tests segment/slivers.c on a hand-made patch graph: a sliver below sliver_fraction x A / k~
   goes to the neighbour across the weakest boundary (the largest affinity), smallest first;
   segments at or above the threshold, a lone sliver without neighbours, and
   sliver_fraction 0 leave the output alone; survivors keep their codes and candidates. */
#include "check.h"
#include "segment_int.h"

#include <string.h>

/* A row of 5 patches, one face each, areas 10, 1, 10, 2, 10 in segments 0..4; patch 1 touches
   0 (weight 1) and 2 (weight 5), patch 3 touches 2 (weight 1) and 4 (weight 0.5); a sixth patch
   (area 0.5) is its own component and segment 5. */
typedef struct fixture {
    tseg_mesh mesh;
    tseg_transfer tx;
    int32_t face_patch[6];
    double patch_area[6];
    int32_t adj_start[7], adj[8];
    double adj_weight[8], adj_length[8];
} fixture;

static void setup(fixture *fx, double fraction)
{
    memset(fx, 0, sizeof *fx);
    fx->mesh.n_faces = 6;
    static const double areas[6] = {10, 1, 10, 2, 10, 0.5};
    static const int32_t start[7] = {0, 1, 3, 5, 7, 8, 8};
    static const int32_t adj[8] = {1, 0, 2, 1, 3, 2, 4, 3};
    static const double w[8] = {1, 1, 5, 5, 1, 1, 0.5, 0.5};
    memcpy(fx->patch_area, areas, sizeof areas);
    memcpy(fx->adj_start, start, sizeof start);
    memcpy(fx->adj, adj, sizeof adj);
    memcpy(fx->adj_weight, w, sizeof w);
    tseg_transfer *tx = &fx->tx;
    tx->mesh = &fx->mesh;
    tx->params.sliver_fraction = fraction;
    tx->patches.n_faces = 6;
    tx->patches.n_patches = 6;
    tx->patches.face_patch = fx->face_patch;
    tx->patches.patch_area = fx->patch_area;
    tx->patches.adj_start = fx->adj_start;
    tx->patches.adj = fx->adj;
    tx->patches.adj_weight = fx->adj_weight;
    tx->patches.adj_length = fx->adj_length;
    tx->n_segments = 6;
    tx->k_retrieved = 3; /* A / k~ = 33.5 / 3 */
    tx->face_segment = tseg_malloc_array(6, sizeof(int32_t));
    tx->segment_candidate = tseg_malloc_array(6, sizeof(int32_t));
    tx->segment_codes = tseg_calloc(6, sizeof(tseg_sparse_code));
    for (int32_t f = 0; f < 6; f++) {
        fx->face_patch[f] = f;
        tx->face_segment[f] = f;
        tx->segment_candidate[f] = 100 + f;
        tx->segment_codes[f].n_nonzero = 1;
        tx->segment_codes[f].indices = tseg_malloc_array(1, sizeof(int32_t));
        tx->segment_codes[f].weights = tseg_malloc_array(1, sizeof(double));
        tx->segment_codes[f].indices[0] = 200 + f;
        tx->segment_codes[f].weights[0] = 1;
    }
}

static void teardown(fixture *fx)
{
    tseg_sparse_codes_free(fx->tx.segment_codes, fx->tx.n_segments);
    tseg_free(fx->tx.segment_codes);
    tseg_free(fx->tx.segment_candidate);
    tseg_free(fx->tx.face_segment);
}

static void test_merges(void)
{
    fixture fx;
    /* threshold 0.25 x 33.5 / 3 = 2.79: patches 1 (1), 3 (2) and the lone 5 (0.5) are slivers */
    setup(&fx, 0.25);
    int32_t n = -1;
    CHECK_EQ(tseg_tx_merge_slivers(&fx.tx, &n), TSEG_OK);
    CHECK_EQ(n, 2);
    CHECK_EQ(fx.tx.n_segments, 4);
    /* 1 joins 2 (weight 5 > 1), 3 joins 2 (weight 1 > 0.5 towards 4); 5 has no neighbour */
    static const int32_t want[6] = {0, 1, 1, 1, 2, 3};
    for (int32_t f = 0; f < 6; f++)
        CHECK_EQ(fx.tx.face_segment[f], want[f]);
    CHECK_EQ(fx.tx.segment_candidate[0], 100);
    CHECK_EQ(fx.tx.segment_candidate[1], -1); /* grew: no longer a candidate */
    CHECK_EQ(fx.tx.segment_candidate[2], 104);
    CHECK_EQ(fx.tx.segment_candidate[3], 105);
    CHECK_EQ(fx.tx.segment_codes[1].indices[0], 202); /* the survivor's own code */
    CHECK_EQ(fx.tx.segment_codes[2].indices[0], 204);
    teardown(&fx);

    /* threshold 0.15 x 11.17 = 1.68: only patch 1 */
    setup(&fx, 0.15);
    CHECK_EQ(tseg_tx_merge_slivers(&fx.tx, &n), TSEG_OK);
    CHECK_EQ(n, 1);
    CHECK_EQ(fx.tx.n_segments, 5);
    CHECK_EQ(fx.tx.face_segment[1], fx.tx.face_segment[2]);
    CHECK(fx.tx.face_segment[3] != fx.tx.face_segment[2]);
    teardown(&fx);

    setup(&fx, 0);
    CHECK_EQ(tseg_tx_merge_slivers(&fx.tx, &n), TSEG_OK);
    CHECK_EQ(n, 0);
    CHECK_EQ(fx.tx.n_segments, 6);
    for (int32_t f = 0; f < 6; f++)
        CHECK_EQ(fx.tx.face_segment[f], f);
    teardown(&fx);
}

int main(void)
{
    RUN(test_merges);
    return check_report();
}
