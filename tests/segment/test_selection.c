/*
 * Tests segment/selection.c, the select stage on a fixture run: the target count of each
 * auto_k mode (set as `--param` does, tseg_transfer_param_assign) and select.fixed_k over
 * them, the benchmark oracle (tseg_transfer_set_references), and the output segmentation (a
 * partition numbered by first face, each segment one kept, selected candidate with its code),
 * deterministic.
 */
#include "transfer_fixture.h"

/* Whether tx's output is the selection's: a partition, ids by first face, selected
   candidates ascending and kept, segment s exactly the faces of candidate
   segment_candidate[s]'s patches, with a copy of its code. */
static int output_is_selection(const tseg_transfer *tx)
{
    if (!tx->face_segment || !is_partition(tx)) return 0;
    const tseg_candidates *c = &tx->candidates;
    int32_t next = 0;
    for (int32_t f = 0; f < tx->mesh->n_faces; f++) {
        if (tx->face_segment[f] > next) return 0;
        if (tx->face_segment[f] == next) next++;
    }
    if (tx->selection.n_selected != tx->n_segments) return 0;
    for (int32_t t = 0; t < tx->selection.n_selected; t++) {
        int32_t i = tx->selection.selected[t];
        if (i < 0 || i >= c->n_segments || !tx->is_kept[i]) return 0;
        if (t > 0 && i <= tx->selection.selected[t - 1]) return 0;
    }
    uint8_t *in_candidate = calloc((size_t)tx->patches.n_patches, 1);
    int ok = 1;
    for (int32_t s = 0; s < tx->n_segments && ok; s++) {
        int32_t i = tx->segment_candidate[s], found = 0;
        for (int32_t t = 0; t < tx->selection.n_selected; t++)
            found += tx->selection.selected[t] == i;
        ok = found == 1;
        memset(in_candidate, 0, (size_t)tx->patches.n_patches);
        for (int32_t q = c->seg_start[i]; ok && q < c->seg_start[i + 1]; q++)
            in_candidate[c->seg_patches[q]] = 1;
        for (int32_t f = 0; ok && f < tx->mesh->n_faces; f++)
            ok = (tx->face_segment[f] == s) == (in_candidate[tx->patches.face_patch[f]] != 0);
        const tseg_sparse_code *a = &tx->segment_codes[s], *b = &tx->codes[i];
        ok = ok && a->energy == b->energy && a->residual == b->residual &&
             a->n_nonzero == b->n_nonzero &&
             (a->n_nonzero == 0 ||
              (a->indices != b->indices &&
               !memcmp(a->indices, b->indices, sizeof(int32_t) * (size_t)a->n_nonzero) &&
               !memcmp(a->weights, b->weights, sizeof(double) * (size_t)a->n_nonzero)));
    }
    free(in_candidate);
    return ok;
}

/* k~ of the retrieved shapes: the mean of kq with weights 1 / (rank + 1), rounded, >= 1. */
static int32_t expected_k_retrieved(const tseg_transfer *tx)
{
    double sum = 0, wsum = 0;
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        sum += tx->kq[r] / (double)(r + 1);
        wsum += 1.0 / (double)(r + 1);
    }
    int32_t k = (int32_t)lround(sum / wsum);
    return k < 1 ? 1 : k;
}

/* Select again with the parameter assignments given (a NULL-terminated list). */
static tseg_status reselect(tseg_transfer *tx, const char *const *assignments, tseg_error *err)
{
    for (int a = 0; assignments && assignments[a]; a++) {
        tseg_status rc = tseg_transfer_param_assign(&tx->params, assignments[a], err);
        CHECK_EQ(rc, TSEG_OK);
        if (rc != TSEG_OK) return rc;
    }
    tx->stage_done[TSEG_STAGE_SELECT] = 0;
    return tseg_transfer_select(tx, NULL, err);
}

/* Whether tx holds the warning that the bounded count was left free. */
static int count_left_free(const tseg_transfer *tx)
{
    for (int32_t w = 0; w < tx->n_warnings; w++)
        if (strstr(tx->warnings[w], "count left free")) return 1;
    return 0;
}

static void test_auto_k_modes(void)
{
    figure fig;
    make_figure(0, 2468, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 23);
    params.n_retrieve = 4;
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 0);
    CHECK_EQ(rc, TSEG_OK);
    if (rc != TSEG_OK) goto out;
    CHECK(output_is_selection(&tx));
    int32_t kt = expected_k_retrieved(&tx);
    CHECK_EQ(tx.k_retrieved, kt);
    CHECK_EQ(kt, 5); /* crosses first: 5 parts */
    /* determinism: the same select again, the same segmentation */
    int32_t *first = malloc(sizeof(int32_t) * (size_t)fig.mesh.n_faces);
    memcpy(first, tx.face_segment, sizeof(int32_t) * (size_t)fig.mesh.n_faces);
    int32_t first_n = tx.n_segments;
    CHECK_EQ(reselect(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(tx.n_segments, first_n);
    if (tx.face_segment)
        CHECK(!memcmp(first, tx.face_segment, sizeof(int32_t) * (size_t)fig.mesh.n_faces));
    free(first);
    /* retrieved: Eq. 5 with k = max(1, round(k_scale k~)) */
    const double scales[3] = {0.4, 1.0, 0.01};
    for (int s = 0; s < 3; s++) {
        char a[64];
        snprintf(a, sizeof a, "k_scale=%g", scales[s]);
        const char *set[] = {"auto_k=retrieved", a, NULL};
        CHECK_EQ(reselect(&tx, set, &err), TSEG_OK);
        CHECK(output_is_selection(&tx));
        int32_t want = (int32_t)lround(scales[s] * kt);
        if (want < 1) want = 1;
        CHECK_EQ(tx.selection.k_requested, want);
        if (!tx.selection.k_adjusted) CHECK_EQ(tx.n_segments, want);
        else if (want < tx.selection.k_min) CHECK_EQ(tx.n_segments, tx.selection.k_min);
        else if (want > tx.selection.k_max) CHECK_EQ(tx.n_segments, tx.selection.k_max);
        else CHECK(tx.n_segments >= tx.selection.k_min && tx.n_segments <= tx.selection.k_max);
        fprintf(stderr, "retrieved, k_scale %g: %d segments (k %d, adjusted %d)\n", scales[s],
                (int)tx.n_segments, (int)want, tx.selection.k_adjusted);
    }
    CHECK(!tx.selection.k_adjusted); /* k = 1 is the whole component */
    /* select.fixed_k (an input, not a --param) overrides auto_k */
    CHECK_EQ(tseg_transfer_param_assign(&tx.params, "select.fixed_k=3", &err), TSEG_INVAL);
    {
        const char *set[] = {"auto_k=retrieved", "k_scale=1", NULL};
        tx.params.select.fixed_k = 3;
        CHECK_EQ(reselect(&tx, set, &err), TSEG_OK);
        CHECK_EQ(tx.selection.k_requested, 3);
        if (!tx.selection.k_adjusted) CHECK_EQ(tx.n_segments, 3);
        CHECK(output_is_selection(&tx));
    }
    /* bounded: Eq. 2 within [round(k_low k~), round(k_high k~)] */
    const char *bounds[3][3] = {{"k_low=0.5", "k_high=1.5", NULL},
                                {"k_low=0.8", "k_high=1.2", NULL},
                                {"k_low=0.2", "k_high=0.5", NULL}};
    for (int b = 0; b < 3; b++) {
        tx.params.select.fixed_k = 0;
        CHECK_EQ(tseg_transfer_param_assign(&tx.params, "auto_k=bounded", &err), TSEG_OK);
        CHECK_EQ(reselect(&tx, bounds[b], &err), TSEG_OK);
        CHECK(output_is_selection(&tx));
        CHECK_EQ(tx.selection.k_requested, 0);
        int32_t lo = (int32_t)lround(tx.params.k_low * kt);
        int32_t hi = (int32_t)lround(tx.params.k_high * kt);
        if (lo < 1) lo = 1;
        if (hi < lo) hi = lo;
        int in_range = tx.n_segments >= lo && tx.n_segments <= hi;
        fprintf(stderr, "bounded [%d, %d]: %d segments\n", (int)lo, (int)hi, (int)tx.n_segments);
        CHECK(in_range || tx.selection.used_fallback || count_left_free(&tx));
        if (b < 2) CHECK(in_range);
    }
    /* eq2: no bound at all; still a valid selection */
    {
        const char *set[] = {"auto_k=eq2", NULL};
        CHECK_EQ(reselect(&tx, set, &err), TSEG_OK);
        CHECK(output_is_selection(&tx));
        CHECK_EQ(tx.selection.k_requested, 0);
    }
    /* an out-of-range value is refused, the parameter left as it was */
    CHECK_EQ(tseg_transfer_param_assign(&tx.params, "k_scale=0", &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_param_assign(&tx.params, "auto_k=sometimes", &err), TSEG_INVAL);
    CHECK(tx.params.auto_k == TSEG_AUTO_K_EQ2);
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/*
 * The oracle: with the figure's own parts as the reference, the selection at a fixed k is at
 * least as close to them in Rand error as the Eq. 2 selection at that k (both are exact covers
 * of the same kept candidates with k segments, and the oracle's minimises exactly the face-pair
 * disagreement); switching it off gives the normal selection back.
 */
static void test_oracle(void)
{
    figure fig;
    make_figure(1, 1357, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 29);
    params.n_retrieve = 4;
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 0);
    CHECK_EQ(rc, TSEG_OK);
    if (rc != TSEG_OK) goto out;
    const int32_t *refs[1] = {fig.part};
    CHECK_EQ(tseg_transfer_set_references(&tx, 1, NULL, &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_set_references(&tx, -1, refs, &err), TSEG_INVAL);
    const int32_t ks[3] = {3, 5, 7};
    int32_t *eq2 = calloc((size_t)fig.mesh.n_faces, sizeof(int32_t));
    for (int t = 0; t < 3; t++) {
        double ri[2] = {1, 1};
        int32_t n_seg[2] = {0, 0};
        for (int oracle = 0; oracle < 2; oracle++) {
            CHECK_EQ(tseg_transfer_set_references(&tx, oracle, oracle ? refs : NULL, &err),
                     TSEG_OK);
            CHECK(tx.face_segment == NULL && !tx.stage_done[TSEG_STAGE_SELECT]);
            tx.params.select.fixed_k = ks[t];
            CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK);
            if (!tx.face_segment) continue;
            CHECK(output_is_selection(&tx));
            CHECK(tx.selection.is_optimal);
            ri[oracle] = rand_error(fig.mesh.n_faces, tx.face_segment, fig.part);
            if (!oracle) memcpy(eq2, tx.face_segment, sizeof(int32_t) * (size_t)fig.mesh.n_faces);
            n_seg[oracle] = tx.n_segments;
        }
        fprintf(stderr, "jack k=%d: 1-RI %.4f (Eq. 2), %.4f (oracle)\n", (int)ks[t], ri[0],
                ri[1]);
        CHECK_EQ(n_seg[0], n_seg[1]);
        CHECK(ri[1] <= ri[0] + 1e-12);
        if (ks[t] == fig.n_parts) CHECK(ri[1] < 0.05);
    }
    /* off again: the Eq. 2 selection, the same as before */
    CHECK_EQ(tseg_transfer_set_references(&tx, 0, NULL, &err), TSEG_OK);
    CHECK_EQ(tx.n_references, 0);
    CHECK(tx.references == NULL);
    CHECK_EQ(tseg_transfer_select(&tx, NULL, &err), TSEG_OK); /* fixed_k 7 still */
    if (tx.face_segment)
        CHECK(!memcmp(eq2, tx.face_segment, sizeof(int32_t) * (size_t)fig.mesh.n_faces));
    free(eq2);
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

int main(void)
{
    build_database("test_selection.db");
    RUN(test_auto_k_modes);
    RUN(test_oracle);
    fixture_close();
    return check_report();
}
