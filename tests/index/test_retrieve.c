/*
 * Tests index/retrieve.c against the fixture's database: the category filter keeps the
 * nearest shape's category; a left-out shape's stored twins (the same mesh under another
 * name) are left out with it, from the ranking and from the label adjacency.
 */
#include "segment/transfer_fixture.h"

/* The category consensus of the retrieval: a new jack with n_retrieve 4 retrieves the 3
   stored jacks and a shape of another category; with category_retrieval only the 3 jacks,
   in the same order, with the same mode counts. */
static void test_category_retrieval(void)
{
    figure fig;
    make_figure(1, 4242, &fig);
    tseg_transfer tx[2];
    tseg_error err;
    tseg_status rc[2];
    for (int on = 0; on < 2; on++) {
        tseg_transfer_params params;
        tseg_transfer_params_init(&params, 5);
        params.n_retrieve = 4;
        params.category_retrieval = on;
        rc[on] = tseg_transfer_init(&tx[on], &fig.mesh, &params, &err);
        if (rc[on] == TSEG_OK) rc[on] = tseg_transfer_prepare(&tx[on], NULL, &err);
        if (rc[on] == TSEG_OK) rc[on] = fixture_retrieve(&tx[on], store, nn, 0, NULL, &err);
        CHECK_EQ(rc[on], TSEG_OK);
    }
    if (rc[0] == TSEG_OK && rc[1] == TSEG_OK) {
        CHECK_EQ(tx[0].n_retrieved, 4);
        CHECK(strncmp(tx[0].retrieval.shapes[3].name, "Jack", 4) != 0);
        CHECK_EQ(tx[1].n_retrieved, 3);
        for (int32_t r = 0; r < tx[1].n_retrieved && r < 3; r++) {
            CHECK(strncmp(tx[1].retrieval.shapes[r].name, "Jack", 4) == 0);
            CHECK_EQ(tx[1].retrieval.shapes[r].id, tx[0].retrieval.shapes[r].id);
            CHECK_EQ(tx[1].kq[r], tx[0].kq[r]);
        }
        for (int64_t c = 0; c < tx[1].segments.n; c++) {
            int from_kept = 0;
            for (int32_t r = 0; r < tx[1].n_retrieved; r++)
                from_kept |= tx[1].segments.shape_ids[c] == tx[1].retrieval.shapes[r].id;
            CHECK(from_kept);
        }
    }
    for (int on = 0; on < 2; on++) tseg_transfer_free(&tx[on]);
    free_figure(&fig);
}

/* A database holding a dumbbell twice (names D and D2, the same mesh) and a jack. Leaving D
   out must leave D2 out too, and the dumbbell's own label pair (bulb-neck) must then be
   missing from the label adjacency; without the exclusion D2 is the nearest shape. */
static void test_twins_left_out(void)
{
    tseg_error err;
    tseg_store *twins = open_new_store("twins_test.db", &err);
    if (!twins) return;
    int64_t coll = 0, d = 0, d2 = 0;
    CHECK_EQ(tseg_store_collection(twins, "twins", "test_retrieve", &coll, &err), TSEG_OK);
    figure dumbbell, jack;
    make_figure(2, 77, &dumbbell);
    make_figure(1, 78, &jack);
    CHECK_EQ(tseg_store_begin(twins, &err), TSEG_OK);
    d = store_figure(twins, coll, &dumbbell, "D");
    d2 = store_figure(twins, coll, &dumbbell, "D2");
    store_figure(twins, coll, &jack, "J");
    CHECK_EQ(tseg_store_commit(twins, &err), TSEG_OK);
    tseg_nn_index *index = NULL;
    CHECK_EQ(tseg_nn_index_open(twins, NULL, &index, &err), TSEG_OK);
    tseg_transfer tx;
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 3);
    tseg_transfer_params_for_labeling(&params);
    params.n_retrieve = 3;
    params.category_retrieval = 0;
    for (int exclude = 0; exclude < 2 && index; exclude++) {
        CHECK_EQ(tseg_transfer_init(&tx, &dumbbell.mesh, &params, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
        tseg_retrieval ret;
        CHECK_EQ(fixture_retrieval(&tx, twins, index, exclude ? d : 0, &ret, &err), TSEG_OK);
        int has_d = 0, has_d2 = 0;
        for (int32_t r = 0; r < ret.n_shapes; r++) {
            has_d |= ret.shapes[r].id == d;
            has_d2 |= ret.shapes[r].id == d2;
        }
        if (exclude) {
            CHECK(!has_d && !has_d2);
            CHECK_EQ(ret.n_twins, 1);
            CHECK_EQ(ret.n_shapes, 1); /* the jack alone */
        } else {
            CHECK(has_d && has_d2);
            CHECK_EQ(ret.n_twins, 0);
        }
        /* the dumbbell's labels ("bulb", "neck") touch only in the dumbbells */
        int32_t bulb = -1, neck = -1;
        for (int32_t l = 0; l < ret.segments.n_labels; l++) {
            if (!strcmp(ret.segments.label_names[l], "bulb")) bulb = l;
            if (!strcmp(ret.segments.label_names[l], "neck")) neck = l;
        }
        CHECK(ret.label_adjacent != NULL);
        if (bulb >= 0 && neck >= 0 && ret.label_adjacent && bulb < ret.n_adjacency_labels &&
            neck < ret.n_adjacency_labels)
            CHECK_EQ(ret.label_adjacent[bulb * ret.n_adjacency_labels + neck], exclude ? 0 : 1);
        tseg_retrieval_free(&ret);
        tseg_transfer_free(&tx);
    }
    tseg_nn_index_destroy(index);
    tseg_store_close(twins);
    free_figure(&dumbbell);
    free_figure(&jack);
}

int main(void)
{
    build_database("test_retrieve.db");
    RUN(test_category_retrieval);
    RUN(test_twins_left_out);
    fixture_close();
    return check_report();
}
