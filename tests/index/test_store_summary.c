/*
 * test_store_summary.c - index/store_summary.c: counts per collection and category and per
 * label.
 */
#include "check.h"
#include "store_fixture.h"
#include "tseg_index.h"

#include <string.h>

static void test_summary(void)
{
    tseg_error err;
    fixture fx;
    if (!fixture_shapes(&fx, "store_summary.db") || !fixture_segmentations(&fx)) {
        fixture_close(&fx);
        return;
    }
    tseg_store_summary summary;
    CHECK_EQ(tseg_store_summarize(fx.store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.schema_version, 4);
    CHECK_EQ(summary.n_shapes, 2);
    CHECK_EQ(summary.n_segmentations, 2);
    CHECK_EQ(summary.n_segments, 4);
    CHECK_EQ(summary.n_categories, 1);
    CHECK_EQ(summary.n_labels, 2);
    if (summary.n_categories == 1) {
        CHECK_EQ(summary.categories[0].n_shapes, 2);
        CHECK(!strcmp(summary.categories[0].collection, "psb"));
        CHECK_EQ(summary.categories[0].n_human, 1);
        CHECK_EQ(summary.categories[0].n_labeled, 1);
    }
    if (summary.n_labels == 2) CHECK_EQ(summary.labels[1].n_shapes, 1);
    tseg_store_summary_free(&summary);
    fixture_close(&fx);
}

int main(void)
{
    RUN(test_summary);
    return check_report();
}
