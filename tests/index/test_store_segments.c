/*
 * test_store_segments.c - index/store_segments.c: the segment set of a shape (descriptors,
 * ids, labels in the store's vocabulary) and the selection by segmentation kind.
 */
#include "check.h"
#include "store_fixture.h"
#include "tseg_index.h"

#include <string.h>

static void test_load_segments(void)
{
    tseg_error err;
    fixture fx;
    if (!fixture_shapes(&fx, "store_segments.db") || !fixture_segmentations(&fx)) {
        fixture_close(&fx);
        return;
    }
    tseg_store *store = fx.store;
    int64_t id = fx.id;
    tseg_segment_set set;
    CHECK_EQ(tseg_store_load_segments(store, &id, 1, 0, &set, &err), TSEG_OK);
    CHECK_EQ(set.n, 4);
    CHECK_EQ(set.dims, TSEG_INDEX_DESCRIPTOR_DIMS);
    CHECK_EQ(set.n_labels, 2);
    if (set.n == 4 && set.n_labels == 2) {
        CHECK(!strcmp(set.label_names[0], "torso"));
        CHECK(!strcmp(set.label_names[1], "head"));
        CHECK_EQ(set.label_ids[0], -1);
        CHECK_EQ(set.label_ids[2], 0);
        CHECK_EQ(set.label_ids[3], 1);
        CHECK_EQ(set.segment_index[3], 1);
        CHECK_EQ(set.segmentation_ids[3], fx.g2);
        CHECK_EQ(set.shape_ids[0], id);
        CHECK(!memcmp(set.descriptors + 3 * TSEG_INDEX_DESCRIPTOR_DIMS,
                      fx.desc + TSEG_INDEX_DESCRIPTOR_DIMS, sizeof(double) * 79));
    }
    tseg_segment_set_free(&set);
    /* NULL: every shape; only the labels segmentations. */
    CHECK_EQ(tseg_store_load_segments(store, NULL, 0, 1u << TSEG_SEGMENTATION_LABELS, &set,
                                      &err),
             TSEG_OK);
    CHECK_EQ(set.n, 2);
    tseg_segment_set_free(&set);
    fixture_close(&fx);
}

int main(void)
{
    RUN(test_load_segments);
    return check_report();
}
