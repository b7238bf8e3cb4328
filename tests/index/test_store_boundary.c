/*
 * test_store_boundary.c - index/store_boundary.c: boundary statistics are stored per
 * segmentation and pooled per shape as the mean over its human segmentations (labels never
 * count), refused when not finite, and ignored under another cell layout.
 */
#include "check.h"
#include "store_fixture.h"
#include "tseg_index.h"

#include <math.h>

static void test_boundary_stats(void)
{
    tseg_error err;
    fixture fx;
    if (!fixture_shapes(&fx, "store_boundary.db") || !fixture_segmentations(&fx)) {
        fixture_close(&fx);
        return;
    }
    tseg_store *store = fx.store;
    int64_t id = fx.id, g1 = fx.g1, g2 = fx.g2;
    enum { NC = 4 };
    double len[NC] = {0.5, 0.25, 0.25, 0}, b1[NC] = {0.1, 0, 0.05, 0},
           b2[NC] = {0.3, 0.1, 0.05, 0}, bad[NC] = {0, NAN, 0, 0};
    int has = -1;
    CHECK_EQ(tseg_store_has_boundary_stats(store, id, "12_0.seg", NC, &has, &err), TSEG_OK);
    CHECK_EQ(has, 0);
    CHECK_EQ(tseg_store_insert_boundary_stats(store, g1, NC, len, b1, &err), TSEG_OK);
    CHECK_EQ(tseg_store_has_boundary_stats(store, id, "12_0.seg", NC, &has, &err), TSEG_OK);
    CHECK_EQ(has, 1);
    CHECK_EQ(tseg_store_has_boundary_stats(store, id, "12_0.seg", NC + 1, &has, &err), TSEG_OK);
    CHECK_EQ(has, 0);
    CHECK_EQ(tseg_store_insert_boundary_stats(store, g2, NC, len, b2, &err), TSEG_OK);
    CHECK_EQ(tseg_store_insert_boundary_stats(store, g1, NC, len, bad, &err), TSEG_NUMERIC);
    double L[NC + 1], B[NC + 1]; /* room for the other-layout call below */
    int32_t n_with = -1;
    int64_t both[2] = {id, id + 1000};
    CHECK_EQ(tseg_store_load_boundary_stats(store, both, 2, NC, L, B, &n_with, &err), TSEG_OK);
    CHECK_EQ(n_with, 1); /* the second id has no shape */
    for (int c = 0; c < NC; c++) {
        CHECK_NEAR(L[c], len[c], 0.0);
        CHECK_NEAR(B[c], b1[c], 0.0); /* g2 is a labels segmentation: not pooled */
    }
    /* Another cell layout is not comparable: ignored. */
    CHECK_EQ(tseg_store_load_boundary_stats(store, both, 2, NC + 1, L, B, &n_with, &err),
             TSEG_OK);
    CHECK_EQ(n_with, 0);
    fixture_close(&fx);
}

int main(void)
{
    RUN(test_boundary_stats);
    return check_report();
}
