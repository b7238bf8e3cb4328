/*
 * Tests segment/select_terms.c and selection.c: the boundary term, the boundary prior and the thickness contrast reach the selection ILP.
 */
#include "transfer_fixture.h"

/* Sum of B_i over the selected candidates of tx. */
static double selected_weakness(const tseg_transfer *tx)
{
    double sum = 0;
    for (int32_t t = 0; t < tx->selection.n_selected; t++)
        sum += tx->boundary_weakness[tx->selection.selected[t]];
    return sum;
}

/*
 * The boundary term of the selection cost (boundary_weight, select_terms.c): not computed when
 * off; B_i in [0, 1], 0 for the whole mesh (no boundary), positive on average; and the cost
 * reaches the ILP: with the term dominating (huge weight), the k = 5 cover has no more
 * boundary weakness than the cover chosen by E alone (both are 5-covers of the same kept
 * candidates, and the first minimises exactly that sum). With the default weight the cross
 * still gets its parts.
 */
static void test_boundary_term(void)
{
    figure fig;
    make_figure(0, 4242, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 13);
    params.n_retrieve = 4;
    params.select.fixed_k = 5;
    double default_weight = params.boundary_weight;
    CHECK(default_weight > 0);
    params.boundary_weight = 0;
    tseg_transfer tx;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK(tx.boundary_weakness == NULL);
    /* E alone, its cover's weakness measured with the term switched on at a negligible weight */
    tx.params.boundary_weight = 1e-12;
    tx.stage_done[TSEG_STAGE_SELECT] = 0;
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
    CHECK(tx.boundary_weakness != NULL);
    if (!tx.boundary_weakness || !tx.face_segment) goto out;
    double b_energy = selected_weakness(&tx);
    const tseg_candidates *c = &tx.candidates;
    int ok = 1;
    double mean = 0;
    for (int32_t i = 0; i < c->n_segments; i++) {
        ok &= tx.boundary_weakness[i] >= 0 && tx.boundary_weakness[i] <= 1;
        mean += tx.boundary_weakness[i];
    }
    mean /= c->n_segments;
    CHECK(ok);
    CHECK(mean > 0);
    /* segmentation 0 is the whole mesh (one component): no boundary at all */
    CHECK_EQ(c->segm_start[1] - c->segm_start[0], 1);
    CHECK(tx.boundary_weakness[c->segm_segments[c->segm_start[0]]] == 0);
    /* the partition function deciding alone */
    tx.params.boundary_weight = 1e6;
    tx.stage_done[TSEG_STAGE_SELECT] = 0;
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
    if (!tx.face_segment) goto out;
    CHECK_EQ(tx.n_segments, 5);
    CHECK(is_partition(&tx));
    double b_boundary = selected_weakness(&tx);
    fprintf(stderr, "cross k=5: cover weakness %.4f (E alone) >= %.4f (boundary alone)\n",
            b_energy, b_boundary);
    CHECK(b_boundary <= b_energy + 1e-9);
    /* the default mix */
    tx.params.boundary_weight = default_weight;
    tx.stage_done[TSEG_STAGE_SELECT] = 0;
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
    if (tx.face_segment) {
        double ri = rand_error(fig.mesh.n_faces, tx.face_segment, fig.part);
        fprintf(stderr, "cross k=5, default boundary weight: 1-RI %.4f\n", ri);
        CHECK(ri < 0.12);
    }
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

static double selected_prior(const tseg_transfer *tx)
{
    double sum = 0;
    for (int32_t t = 0; t < tx->selection.n_selected; t++)
        sum += tx->boundary_prior[tx->selection.selected[t]];
    return sum;
}

/*
 * The boundary prior (boundary_prior_weight, select_terms.c): the retrieved shapes' statistics
 * are pooled (every retrieved shape has them here), the ratios are positive and finite, a
 * whole component scores 0, and the reward reaches the ILP: with it dominating, the k = 5
 * cover has at least the prior sum of the cover chosen without it. A database without
 * statistics warns and runs without the prior; weight 0 does not load it.
 */
static void test_boundary_prior(void)
{
    figure fig;
    make_figure(0, 5151, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 17);
    params.n_retrieve = 4;
    params.select.fixed_k = 5;
    CHECK(params.boundary_prior_weight > 0);
    tseg_transfer tx;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK(tx.boundary_ratio != NULL && tx.boundary_prior != NULL);
    CHECK_EQ(tx.n_prior_shapes, tx.n_retrieved);
    if (!tx.boundary_ratio || !tx.boundary_prior || !tx.face_segment) goto out;
    int ok = 1;
    for (int32_t c = 0; c < TSEG_BOUNDARY_CELLS; c++)
        ok &= isfinite(tx.boundary_ratio[c]) && tx.boundary_ratio[c] > 0;
    CHECK(ok);
    const tseg_candidates *c = &tx.candidates;
    double max_prior = 0;
    for (int32_t i = 0; i < c->n_segments; i++) {
        ok &= isfinite(tx.boundary_prior[i]) && tx.boundary_prior[i] >= 0;
        if (tx.boundary_prior[i] > max_prior) max_prior = tx.boundary_prior[i];
    }
    CHECK(ok);
    CHECK(max_prior > 1); /* some boundary runs where the figures' parts meet */
    CHECK(tx.boundary_prior[c->segm_segments[c->segm_start[0]]] == 0);
    /* the cover without the prior, then with the prior deciding alone */
    tx.params.boundary_prior_weight = 1e-9;
    tx.stage_done[TSEG_STAGE_SELECT] = 0;
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
    if (!tx.face_segment) goto out;
    double without = selected_prior(&tx);
    tx.params.boundary_prior_weight = 1e9;
    tx.stage_done[TSEG_STAGE_SELECT] = 0;
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
    if (!tx.face_segment) goto out;
    CHECK_EQ(tx.n_segments, 5);
    CHECK(is_partition(&tx));
    double with = selected_prior(&tx);
    fprintf(stderr, "cross k=5: cover prior %.4f (without) <= %.4f (prior alone)\n", without,
            with);
    CHECK(with >= without - 1e-9);
    /* weight 0: the ratios only for the cut prior, no reward; with the cut prior off too,
       nothing loaded */
    tseg_transfer_free(&tx);
    params.boundary_prior_weight = 0;
    CHECK(params.cut_prior_power > 0);
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK(tx.boundary_ratio != NULL && tx.boundary_prior == NULL);
    tseg_transfer_free(&tx);
    params.cut_prior_power = 0;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK(tx.boundary_ratio == NULL && tx.boundary_prior == NULL);
    params.cut_prior_power = 0.5;
    /* bad values are refused */
    tseg_transfer_free(&tx);
    params.boundary_prior_weight = -1;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "boundary_prior") != NULL);
    params.boundary_prior_weight = 0.4;
    params.boundary_prior_smoothing = NAN;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_INVAL);
    params.boundary_prior_smoothing = 0.002;
    /* a database without statistics: a warning, the prior off, a segmentation all the same */
    {
        with_boundary_stats = 0;
        tseg_store *bare = open_new_store("pipeline_nostats.db", &err);
        tseg_nn_index *bare_nn = NULL;
        if (bare) {
            int64_t coll = 0;
            CHECK_EQ(tseg_store_collection(bare, "bare", NULL, &coll, &err), TSEG_OK);
            for (int k = 0; k < 3; k++) {
                figure f2;
                make_figure(0, 600 + (uint64_t)k, &f2);
                char name[32];
                snprintf(name, sizeof name, "bare%d", k);
                store_figure(bare, coll, &f2, name);
                free_figure(&f2);
            }
            CHECK_EQ(tseg_nn_index_open(bare, NULL, &bare_nn, &err), TSEG_OK);
        }
        with_boundary_stats = 1;
        if (bare && bare_nn) {
            CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
            CHECK_EQ(fixture_run(&tx, bare, bare_nn, 0, 0, NULL, &err), TSEG_OK);
            CHECK(tx.boundary_ratio == NULL && tx.boundary_prior == NULL);
            int warned = 0;
            for (int32_t w = 0; w < tx.n_warnings; w++)
                warned += strstr(tx.warnings[w], "boundary statistics") != NULL;
            CHECK_EQ(warned, 1);
            CHECK(tx.face_segment != NULL && is_partition(&tx));
        }
        tseg_nn_index_destroy(bare_nn);
        tseg_store_close(bare);
    }
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/*
 * The thickness contrast (contrast_weight, select_terms.c): finite, >= 0, 0 for
 * the whole component, positive for some candidate (the figure's limbs are thinner than its
 * body), the same for the figure scaled by 3 (cut prior off, see below); with the contrast deciding alone the k = 5
 * cover has at least the contrast sum of the cover chosen without it; bad values refused.
 */
static void test_contrast(void)
{
    figure fig;
    make_figure(0, 8484, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 23);
    params.n_retrieve = 4;
    params.select.fixed_k = 5;
    /* The cut prior off: its edge cells bin this synthetic figure's exactly repeated values
       (flat sides, symmetric limbs) on bin edges, which rounding under scale can flip; the
       PSB models are checked by `transeg bench invariance`. */
    params.cut_prior_power = 0;
    CHECK(params.contrast_weight > 0);
    params.contrast_weight = 0;
    tseg_transfer tx;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK(tx.contrast == NULL);
    tx.params.contrast_weight = 1e-9;
    tx.stage_done[TSEG_STAGE_SELECT] = 0;
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
    if (!tx.contrast || !tx.face_segment) goto out;
    const tseg_candidates *c = &tx.candidates;
    int ok = 1;
    double max_c = 0;
    for (int32_t i = 0; i < c->n_segments; i++) {
        ok &= isfinite(tx.contrast[i]) && tx.contrast[i] >= 0;
        if (tx.contrast[i] > max_c) max_c = tx.contrast[i];
    }
    CHECK(ok);
    CHECK(max_c > 0.1);
    CHECK(tx.contrast[c->segm_segments[c->segm_start[0]]] == 0);
    double without = 0, with = 0;
    for (int32_t t = 0; t < tx.selection.n_selected; t++)
        without += tx.contrast[tx.selection.selected[t]];
    tx.params.contrast_weight = 1e9;
    tx.stage_done[TSEG_STAGE_SELECT] = 0;
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
    if (!tx.face_segment) goto out;
    CHECK_EQ(tx.n_segments, 5);
    CHECK(is_partition(&tx));
    for (int32_t t = 0; t < tx.selection.n_selected; t++)
        with += tx.contrast[tx.selection.selected[t]];
    fprintf(stderr, "cross k=5: cover contrast %.4f (without) <= %.4f (contrast alone)\n",
            without, with);
    CHECK(with >= without - 1e-9);
    /* scale: the same scores for the figure three times as large */
    {
        figure big;
        make_figure(0, 8484, &big);
        for (int32_t v = 0; v < 3 * big.mesh.n_vertices; v++) big.mesh.vertices[v] *= 3.0;
        tseg_transfer_params p2 = params;
        p2.contrast_weight = 1.0;
        tseg_transfer tb;
        CHECK_EQ(tseg_transfer_init(&tb, &big.mesh, &p2, &err), TSEG_OK);
        CHECK_EQ(fixture_run(&tb, store, nn, 0, 0, NULL, &err), TSEG_OK);
        if (tb.contrast && tb.candidates.n_segments == c->n_segments) {
            double worst = 0;
            for (int32_t i = 0; i < c->n_segments; i++) {
                double d = fabs(tb.contrast[i] - tx.contrast[i]);
                if (d > worst) worst = d;
            }
            CHECK(worst < 1e-6);
        } else {
            CHECK(tb.contrast != NULL);
            CHECK_EQ(tb.candidates.n_segments, c->n_segments);
        }
        tseg_transfer_free(&tb);
        free_figure(&big);
    }
    tseg_transfer bad;
    params.contrast_weight = -1;
    CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &params, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "contrast_weight") != NULL);
    params.contrast_weight = NAN;
    CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &params, &err), TSEG_INVAL);
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

int main(void)
{
    build_database("test_select_terms.db");
    RUN(test_boundary_term);
    RUN(test_boundary_prior);
    RUN(test_contrast);
    fixture_close();
    return check_report();
}
