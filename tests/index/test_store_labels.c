/*
 * test_store_labels.c - index/store_labels.c: label adjacency learned from the stored
 * labeled segmentations, with and without the shape being left out.
 */
#include "check.h"
#include "store_fixture.h"
#include "tseg_index.h"

static void test_label_adjacency(void)
{
    tseg_error err;
    fixture fx;
    if (!fixture_shapes(&fx, "store_labels.db") || !fixture_segmentations(&fx)) {
        fixture_close(&fx);
        return;
    }
    tseg_store *store = fx.store;
    uint8_t *adjacent = NULL;
    int32_t n_labels = 0;
    CHECK_EQ(tseg_store_label_adjacency(store, 0, &adjacent, &n_labels, &err), TSEG_OK);
    CHECK_EQ(n_labels, 2);
    if (adjacent && n_labels == 2) {
        CHECK_EQ(adjacent[0], 1);
        CHECK_EQ(adjacent[1], 1); /* the two halves of a sphere share the equator */
        CHECK_EQ(adjacent[2], 1);
        CHECK_EQ(adjacent[3], 1);
    }
    tseg_free(adjacent);
    /* Leaving out the only labeled shape: only the diagonal remains. */
    CHECK_EQ(tseg_store_label_adjacency(store, fx.id, &adjacent, &n_labels, &err), TSEG_OK);
    CHECK_EQ(n_labels, 2);
    if (adjacent && n_labels == 2) {
        CHECK_EQ(adjacent[0], 1);
        CHECK_EQ(adjacent[1], 0);
        CHECK_EQ(adjacent[2], 0);
        CHECK_EQ(adjacent[3], 1);
    }
    tseg_free(adjacent);
    fixture_close(&fx);
}

int main(void)
{
    RUN(test_label_adjacency);
    return check_report();
}
