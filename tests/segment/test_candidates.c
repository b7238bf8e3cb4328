/*
 * Tests segment/candidates.c: the cut prior steers the randomized cuts.
 */
#include "transfer_fixture.h"

/* Mean boundary-prior score r_i over all candidates of a finished run. */
static double mean_candidate_prior(const tseg_transfer *tx)
{
    double sum = 0;
    int32_t n = tx->candidates.n_segments;
    for (int32_t i = 0; i < n; i++) sum += tx->boundary_prior[i];
    return n > 0 ? sum / n : 0;
}

/*
 * The cut prior (cut_prior_power, candidates.c): with it the randomized
 * cuts follow the patch edges the retrieved humans cut, so the candidates' boundaries score
 * higher under the boundary prior than without it; the patch graph itself is left as it was;
 * the same seed gives the same candidates; bad values are refused.
 */
static void test_cut_prior(void)
{
    figure fig;
    make_figure(0, 7373, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 19);
    params.n_retrieve = 4;
    CHECK(params.cut_prior_power > 0);
    tseg_transfer tx, off;
    tseg_error err;
    params.cut_prior_power = 0;
    CHECK_EQ(tseg_transfer_init(&off, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&off, store, nn, 0, 0, NULL, &err), TSEG_OK);
    params.cut_prior_power = 2.0;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    if (!tx.boundary_prior || !off.boundary_prior || !tx.face_segment) goto out;
    CHECK(is_partition(&tx));
    /* same patches (the cut prior acts after them) and the same untouched patch graph */
    CHECK_EQ(tx.patches.n_patches, off.patches.n_patches);
    int32_t n_adj = tx.patches.adj_start[tx.patches.n_patches];
    CHECK(memcmp(tx.patches.adj_weight, off.patches.adj_weight,
                 (size_t)n_adj * sizeof(double)) == 0);
    double m_on = mean_candidate_prior(&tx), m_off = mean_candidate_prior(&off);
    fprintf(stderr, "cross: mean candidate prior %.4f without the cut prior, %.4f with\n",
            m_off, m_on);
    CHECK(m_on > m_off);
    /* determinism: a second run, same candidates */
    {
        tseg_transfer again;
        CHECK_EQ(tseg_transfer_init(&again, &fig.mesh, &params, &err), TSEG_OK);
        CHECK_EQ(fixture_run(&again, store, nn, 0, 0, NULL, &err), TSEG_OK);
        CHECK_EQ(again.candidates.n_segments, tx.candidates.n_segments);
        if (again.candidates.n_segments == tx.candidates.n_segments)
            CHECK(memcmp(again.candidates.seg_start, tx.candidates.seg_start,
                         (size_t)(tx.candidates.n_segments + 1) * sizeof(int32_t)) == 0);
        tseg_transfer_free(&again);
    }
    /* bad values are refused */
    tseg_transfer bad;
    params.cut_prior_power = -0.5;
    CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &params, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "cut_prior_power") != NULL);
    params.cut_prior_power = INFINITY;
    CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &params, &err), TSEG_INVAL);
out:
    tseg_transfer_free(&tx);
    tseg_transfer_free(&off);
    free_figure(&fig);
}

int main(void)
{
    build_database("test_candidates.db");
    RUN(test_cut_prior);
    fixture_close();
    return check_report();
}
