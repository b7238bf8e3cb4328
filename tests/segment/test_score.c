/*
 * Tests segment/score.c: the describe and score stages on a fixture run (finite candidate
 * descriptors, the L2 pruning's kept set, the L1 codes of exactly the kept candidates), a
 * given segmentation (tseg_transfer_set_segmentation), the same results on one thread and on
 * several (the threads field), and the two helpers of the file (tseg_tx_renumber_by_first_face,
 * tseg_tx_group_faces) on small arrays.
 */
#include "transfer_fixture.h"

/* Whether code is the zeroed code of a candidate the pruning dropped. */
static int is_empty_code(const tseg_sparse_code *code)
{
    return code->energy == 0 && code->residual == 0 && code->n_nonzero == 0 &&
           code->indices == NULL && code->weights == NULL && code->sweeps == 0;
}

/* A filled code: Eq. 1's energy = residual + lambda * ||beta||_1, finite, columns of X in
   range, weights nonzero by decreasing magnitude. */
static int is_valid_code(const tseg_sparse_code *code, double lambda, int64_t n_columns)
{
    if (!isfinite(code->energy) || !(code->residual >= 0) || code->n_nonzero < 0) return 0;
    if (code->n_nonzero > 0 && (!code->indices || !code->weights)) return 0;
    double l1 = 0;
    for (int32_t e = 0; e < code->n_nonzero; e++) {
        if (code->indices[e] < 0 || code->indices[e] >= n_columns) return 0;
        if (!(code->weights[e] != 0) || !isfinite(code->weights[e])) return 0;
        if (e > 0 && fabs(code->weights[e]) > fabs(code->weights[e - 1])) return 0;
        l1 += fabs(code->weights[e]);
    }
    double want = code->residual + lambda * l1;
    return fabs(code->energy - want) <= 1e-12 * (1 + fabs(want));
}

/* The faces of candidate i of tx in score.c's order (patch by patch, ascending). */
static int32_t candidate_faces(const tseg_transfer *tx, int32_t i, int32_t *faces)
{
    const tseg_candidates *c = &tx->candidates;
    int32_t n = 0;
    for (int32_t t = c->seg_start[i]; t < c->seg_start[i + 1]; t++)
        for (int32_t f = 0; f < tx->mesh->n_faces; f++)
            if (tx->patches.face_patch[f] == c->seg_patches[t]) faces[n++] = f;
    return n;
}

/*
 * describe + score on a new cross: every candidate descriptor finite (and that of a few
 * candidates equal to a describe of its faces); l2_errors >= 0; is_kept holds the
 * ceil(keep_fraction n) (at least keep_min) best by L2 error, every forced candidate and the
 * whole-component segmentation's segments, n_kept its count; codes filled for exactly the kept
 * candidates, each with energy = residual + lambda * L1.
 */
static void test_describe_and_score(void)
{
    figure fig;
    make_figure(0, 321, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 17);
    params.n_retrieve = 4;
    tseg_transfer tx;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    /* score before describe is refused */
    CHECK_EQ(tseg_transfer_score(&tx, NULL, &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(fixture_retrieve(&tx, store, nn, 0, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_patches(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_candidates(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_score(&tx, NULL, &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_describe(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_score(&tx, NULL, &err), TSEG_OK);
    const tseg_candidates *c = &tx.candidates;
    int32_t n = c->n_segments;
    CHECK(n > 0);
    if (!tx.stage_done[TSEG_STAGE_SCORE] || n < 1) goto out;
    CHECK(tx.candidate_descriptors != NULL && tx.l2_errors != NULL && tx.is_kept != NULL &&
          tx.codes != NULL);
    int32_t n_bad = 0;
    for (size_t k = 0; k < (size_t)n * TSEG_DESCRIBE_DIMS; k++)
        n_bad += !isfinite(tx.candidate_descriptors[k]);
    CHECK_EQ(n_bad, 0);
    /* descriptor i is the describe of candidate i's faces */
    int32_t *faces = malloc(sizeof(int32_t) * (size_t)fig.mesh.n_faces);
    for (int32_t i = 0; i < n; i += n / 5 + 1) {
        int32_t nf = candidate_faces(&tx, i, faces);
        double d[TSEG_DESCRIBE_DIMS];
        CHECK_EQ(tseg_describe_segment(tx.context, faces, nf, d), TSEG_OK);
        double worst = 0;
        const double *stored = tx.candidate_descriptors + (size_t)i * TSEG_DESCRIBE_DIMS;
        for (int k = 0; k < TSEG_DESCRIBE_DIMS; k++) worst = fmax(worst, fabs(d[k] - stored[k]));
        CHECK(worst < 1e-9);
    }
    free(faces);
    /* the pruning */
    int32_t want = (int32_t)ceil(params.sparse.keep_fraction * n);
    if (want < params.sparse.keep_min) want = params.sparse.keep_min;
    if (want > n) want = n;
    int32_t n_kept = 0, n_neg = 0;
    for (int32_t i = 0; i < n; i++) {
        n_kept += tx.is_kept[i] != 0;
        n_neg += !(tx.l2_errors[i] >= 0);
        if (c->is_forced[i]) CHECK(tx.is_kept[i]);
    }
    CHECK_EQ(n_neg, 0);
    CHECK_EQ(n_kept, tx.n_kept);
    CHECK(n_kept >= want);
    CHECK(n_kept < n); /* the cross makes more candidates than the pruning keeps */
    CHECK(c->n_segmentations > 0);
    for (int32_t t = c->segm_start[0]; t < c->segm_start[1]; t++)
        CHECK(tx.is_kept[c->segm_segments[t]]);
    /* every dropped candidate has at least `want` kept ones at or below its L2 error */
    int32_t n_misranked = 0;
    for (int32_t j = 0; j < n; j++) {
        if (tx.is_kept[j]) continue;
        int32_t below = 0;
        for (int32_t i = 0; i < n; i++)
            below += tx.is_kept[i] && tx.l2_errors[i] <= tx.l2_errors[j];
        n_misranked += below < want;
    }
    CHECK_EQ(n_misranked, 0);
    /* codes: exactly the kept candidates */
    int32_t n_wrong = 0;
    for (int32_t i = 0; i < n; i++)
        n_wrong += tx.is_kept[i] ? !is_valid_code(&tx.codes[i], params.sparse.lambda, tx.segments.n)
                                 : !is_empty_code(&tx.codes[i]);
    CHECK_EQ(n_wrong, 0);
    /* a kept candidate's code reconstructs from X: some weight on some column */
    int32_t n_with_weight = 0;
    for (int32_t i = 0; i < n; i++) n_with_weight += tx.is_kept[i] && tx.codes[i].n_nonzero > 0;
    CHECK(n_with_weight > tx.n_kept / 2);
    /* the stages are done once: a second score keeps the same arrays */
    double *l2 = tx.l2_errors;
    CHECK_EQ(tseg_transfer_score(&tx, NULL, &err), TSEG_OK);
    CHECK(tx.l2_errors == l2);
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/*
 * tseg_transfer_set_segmentation: refused before retrieve and for an empty one (TSEG_INVAL),
 * TSEG_FORMAT for an id out of range; a valid one with gaps in its ids is renumbered compactly
 * by first face, each segment's descriptor reconstructed (a valid code, no candidate behind it).
 */
static void test_set_segmentation(void)
{
    figure fig;
    make_figure(1, 654, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 3);
    params.n_retrieve = 4;
    tseg_transfer tx;
    tseg_error err;
    int32_t nf = fig.mesh.n_faces;
    int32_t *seg = malloc(sizeof(int32_t) * (size_t)nf);
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, fig.part, fig.n_parts, NULL, &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(fixture_retrieve(&tx, store, nn, 0, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, NULL, 3, NULL, &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, fig.part, 0, NULL, &err), TSEG_INVAL);
    /* ids out of range: too large, negative */
    memcpy(seg, fig.part, sizeof(int32_t) * (size_t)nf);
    seg[nf / 2] = fig.n_parts;
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, seg, fig.n_parts, NULL, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "segment") != NULL);
    seg[nf / 2] = -1;
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, seg, fig.n_parts, NULL, &err), TSEG_FORMAT);
    CHECK(tx.face_segment == NULL);
    /* gaps: part p becomes id 2 (n_parts - p) + 1 of 2 n_parts + 2 */
    int32_t n_ids = 2 * fig.n_parts + 2;
    for (int32_t f = 0; f < nf; f++) seg[f] = 2 * (fig.n_parts - fig.part[f]) + 1;
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, seg, n_ids, NULL, &err), TSEG_OK);
    CHECK_EQ(tx.n_segments, fig.n_parts);
    if (tx.face_segment && tx.n_segments == fig.n_parts) {
        CHECK(is_partition(&tx));
        /* the same partition as the parts, ids in order of first appearance */
        int32_t next = 0, n_mismatch = 0;
        int32_t *part_of = malloc(sizeof(int32_t) * (size_t)fig.n_parts);
        for (int32_t s = 0; s < fig.n_parts; s++) part_of[s] = -1;
        for (int32_t f = 0; f < nf; f++) {
            int32_t s = tx.face_segment[f];
            if (s == next) part_of[next++] = fig.part[f];
            n_mismatch += s >= next || part_of[s] != fig.part[f];
        }
        CHECK_EQ(n_mismatch, 0);
        CHECK_EQ(next, fig.n_parts);
        free(part_of);
        int32_t n_bad = 0;
        for (int32_t s = 0; s < tx.n_segments; s++) {
            n_bad += tx.segment_candidate[s] != -1;
            n_bad += !is_valid_code(&tx.segment_codes[s], params.sparse.lambda, tx.segments.n);
            n_bad += tx.segment_codes[s].n_nonzero < 1;
        }
        CHECK_EQ(n_bad, 0);
        CHECK(tx.dictionary != NULL);
    }
    /* the input is not modified */
    CHECK_EQ(seg[0], 2 * (fig.n_parts - fig.part[0]) + 1);
    free(seg);
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/* tseg_tx_renumber_by_first_face: compact ids by first appearance, old ids listed. */
static void test_renumber(void)
{
    int32_t face_ids[6] = {5, 5, 2, 7, 2, 0};
    const int32_t want[6] = {0, 0, 1, 2, 1, 3}, want_old[4] = {5, 2, 7, 0};
    int32_t old[8] = {-9, -9, -9, -9, -9, -9, -9, -9};
    CHECK_EQ(tseg_tx_renumber_by_first_face(6, 8, face_ids, old), 4);
    CHECK(memcmp(face_ids, want, sizeof want) == 0);
    CHECK(memcmp(old, want_old, sizeof want_old) == 0);
    CHECK_EQ(old[4], -9); /* nothing written past the segments found */
    /* already compact: unchanged; no old_of_new */
    CHECK_EQ(tseg_tx_renumber_by_first_face(6, 4, face_ids, NULL), 4);
    CHECK(memcmp(face_ids, want, sizeof want) == 0);
    /* one id, no faces */
    int32_t one[3] = {1, 1, 1};
    CHECK_EQ(tseg_tx_renumber_by_first_face(3, 2, one, NULL), 1);
    CHECK(one[0] == 0 && one[1] == 0 && one[2] == 0);
    CHECK_EQ(tseg_tx_renumber_by_first_face(0, 0, one, NULL), 0);
}

/* tseg_tx_group_faces: CSR of faces per group, ascending, an empty group included. */
static void test_group_faces(void)
{
    const int32_t group[7] = {2, 0, 2, 1, 0, 2, 4};
    const int32_t want_start[6] = {0, 2, 3, 6, 6, 7}, want_faces[7] = {1, 4, 3, 0, 2, 5, 6};
    int32_t *start = NULL, *faces = NULL;
    CHECK_EQ(tseg_tx_group_faces(5, 7, group, &start, &faces), TSEG_OK);
    if (start && faces) {
        CHECK(memcmp(start, want_start, sizeof want_start) == 0);
        CHECK(memcmp(faces, want_faces, sizeof want_faces) == 0);
    }
    tseg_free(start);
    tseg_free(faces);
    /* no faces: every group empty */
    start = faces = NULL;
    CHECK_EQ(tseg_tx_group_faces(3, 0, group, &start, &faces), TSEG_OK);
    if (start) CHECK(start[0] == 0 && start[1] == 0 && start[2] == 0 && start[3] == 0);
    CHECK(faces != NULL);
    tseg_free(start);
    tseg_free(faces);
}

/* One run of prepare .. score on the fixture's cross with the given number of threads. */
static int run_to_score(const figure *fig, int32_t threads, tseg_transfer *tx)
{
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 23);
    params.n_retrieve = 4;
    params.threads = threads;
    tseg_error err;
    return tseg_transfer_init(tx, &fig->mesh, &params, &err) == TSEG_OK &&
           tseg_transfer_prepare(tx, NULL, &err) == TSEG_OK &&
           fixture_retrieve(tx, store, nn, 0, NULL, &err) == TSEG_OK &&
           tseg_transfer_patches(tx, NULL, &err) == TSEG_OK &&
           tseg_transfer_candidates(tx, NULL, &err) == TSEG_OK &&
           tseg_transfer_describe(tx, NULL, &err) == TSEG_OK &&
           tseg_transfer_score(tx, NULL, &err) == TSEG_OK;
}

/* The shape diameter, centricity, candidate descriptors, L2 errors and L1 codes are the same
   bits on one thread and on three (the describe and score chunks split unevenly then). */
static void test_threads_same_results(void)
{
    figure fig;
    make_figure(0, 654, &fig);
    tseg_transfer one, three;
    CHECK(run_to_score(&fig, 1, &one));
    CHECK(run_to_score(&fig, 3, &three));
    if (!one.stage_done[TSEG_STAGE_SCORE] || !three.stage_done[TSEG_STAGE_SCORE]) goto out;
    size_t nf = (size_t)fig.mesh.n_faces;
    CHECK(!memcmp(one.context->sdf, three.context->sdf, nf * sizeof(double)));
    CHECK(!memcmp(one.context->centricity, three.context->centricity, nf * sizeof(double)));
    CHECK(one.context->max_geodesic == three.context->max_geodesic);
    int32_t n = one.candidates.n_segments;
    CHECK_EQ(n, three.candidates.n_segments);
    if (n != three.candidates.n_segments) goto out;
    CHECK(!memcmp(one.candidate_descriptors, three.candidate_descriptors,
                  (size_t)n * TSEG_DESCRIBE_DIMS * sizeof(double)));
    CHECK(!memcmp(one.l2_errors, three.l2_errors, (size_t)n * sizeof(double)));
    int32_t n_differ = 0;
    for (int32_t i = 0; i < n; i++) {
        const tseg_sparse_code *a = &one.codes[i], *b = &three.codes[i];
        int same = a->energy == b->energy && a->n_nonzero == b->n_nonzero;
        for (int32_t e = 0; same && e < a->n_nonzero; e++)
            same = a->indices[e] == b->indices[e] && a->weights[e] == b->weights[e];
        n_differ += !same;
    }
    CHECK_EQ(n_differ, 0);
out:
    tseg_transfer_free(&one);
    tseg_transfer_free(&three);
    free_figure(&fig);
}

int main(void)
{
    RUN(test_renumber);
    RUN(test_group_faces);
    build_database("test_score.db");
    RUN(test_describe_and_score);
    RUN(test_set_segmentation);
    RUN(test_threads_same_results);
    fixture_close();
    return check_report();
}
