/*
 * Tests index/retrieve.c against the fixture's database: the category filter keeps the nearest shape's category.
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

int main(void)
{
    build_database("test_retrieve.db");
    RUN(test_category_retrieval);
    fixture_close();
    return check_report();
}
