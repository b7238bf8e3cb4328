/*
 * test_store_segmentations.c - index/store_segmentations.c: inserting a segmentation is
 * idempotent per (shape, source), bad face counts and segment ids are refused, and the
 * per-face segments read back equal what was stored.
 */
#include "check.h"
#include "store_fixture.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <string.h>

static void test_segmentations(void)
{
    tseg_error err;
    fixture fx;
    if (!fixture_shapes(&fx, "store_segmentations.db") || !fixture_segmentations(&fx)) {
        fixture_close(&fx);
        return;
    }
    tseg_store *store = fx.store;
    const tseg_mesh mesh = fx.mesh;
    int64_t id = fx.id, g1 = fx.g1, g2 = fx.g2, g1again = 0;
    int32_t *seg = fx.seg;
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_HUMAN, "12_0.seg",
                                            mesh.n_faces, seg, 2, fx.desc, NULL, &g1again, &err),
             TSEG_OK);
    CHECK_EQ(g1, g1again);
    /* Wrong face count and out-of-range ids are refused. */
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_HUMAN, "bad.seg",
                                            mesh.n_faces - 1, seg, 2, fx.desc, NULL, NULL, &err),
             TSEG_INVAL);
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_HUMAN, "bad.seg",
                                            mesh.n_faces, seg, 1, fx.desc, NULL, NULL, &err),
             TSEG_INVAL);

    int exists = -1;
    CHECK_EQ(tseg_store_has_segmentation(store, id, "12_0.seg", &exists, &err), TSEG_OK);
    CHECK_EQ(exists, 1);
    CHECK_EQ(tseg_store_has_segmentation(store, id, "bad.seg", &exists, &err), TSEG_OK);
    CHECK_EQ(exists, 0);

    tseg_segmentation_info *segs = NULL;
    int32_t n_segs = 0;
    CHECK_EQ(tseg_store_list_segmentations(store, id, &segs, &n_segs, &err), TSEG_OK);
    CHECK_EQ(n_segs, 2);
    if (n_segs == 2) {
        CHECK_EQ(segs[0].id, g1);
        CHECK_EQ(segs[0].kind, TSEG_SEGMENTATION_HUMAN);
        CHECK(!strcmp(segs[0].source, "12_0.seg"));
        CHECK_EQ(segs[1].kind, TSEG_SEGMENTATION_LABELS);
        CHECK_EQ(segs[1].n_segments, 2);
    }
    tseg_free(segs);

    int32_t *face_segment = NULL, nf = 0;
    CHECK_EQ(tseg_store_load_face_segments(store, g2, &face_segment, &nf, &err), TSEG_OK);
    CHECK_EQ(nf, mesh.n_faces);
    if (face_segment) CHECK(!memcmp(face_segment, seg, sizeof(int32_t) * (size_t)nf));
    tseg_free(face_segment);
    fixture_close(&fx);
}

int main(void)
{
    RUN(test_segmentations);
    return check_report();
}
