/*
 * Tests segment/label_votes.c on a labeling run of the fixture (a new cross): the
 * registration votes per query sample (tseg_tx_spatial_votes), their shares in the unary
 * costs (tseg_tx_spatial_unary) and the patch refinement after the ILP
 * (tseg_tx_spatial_refine).
 */
#include "transfer_fixture.h"

static int32_t label_named(const tseg_transfer *tx, const char *name)
{
    for (int32_t l = 0; l < tx->n_labels; l++)
        if (!strcmp(tx->label_names[l], name)) return l;
    return -1;
}

/* The votes [q->n * L]: non-negative; every sample's total the same, between 1 (the best
   fitting shape's weight) and the number of clouds; with tau <= 0 one vote of weight 1 per
   sample. */
static void check_votes(const tseg_transfer *tx, const tseg_spatial_cloud *q, const double *votes,
                        int best_alone)
{
    size_t L = (size_t)tx->n_labels;
    int32_t n_bad = 0;
    double first = -1;
    for (int32_t i = 0; i < q->n; i++) {
        double sum = 0;
        int32_t n_voted = 0;
        for (size_t l = 0; l < L; l++) {
            double v = votes[(size_t)i * L + l];
            n_bad += !(v >= 0) || !isfinite(v);
            sum += v;
            n_voted += v > 0;
        }
        if (first < 0) first = sum;
        n_bad += !(sum >= 1 - 1e-12) || !(sum <= tx->n_spatial + 1e-12);
        n_bad += fabs(sum - first) > 1e-9 * first;
        if (best_alone) n_bad += sum != 1.0 || n_voted != 1;
        n_bad += q->faces[i] < 0 || q->faces[i] >= tx->mesh->n_faces;
    }
    CHECK_EQ(n_bad, 0);
}

/* share [n_parts * L] of each part of fig from the votes. */
static void part_shares(const tseg_transfer *tx, const figure *fig, const tseg_spatial_cloud *q,
                        const double *votes, double *share)
{
    size_t L = (size_t)tx->n_labels;
    memset(share, 0, sizeof(double) * (size_t)fig->n_parts * L);
    for (int32_t i = 0; i < q->n; i++)
        for (size_t l = 0; l < L; l++)
            share[(size_t)fig->part[q->faces[i]] * L + l] += votes[(size_t)i * L + l];
    for (int32_t p = 0; p < fig->n_parts; p++) {
        double sum = 0;
        for (size_t l = 0; l < L; l++) sum += share[(size_t)p * L + l];
        for (size_t l = 0; l < L && sum > 0; l++) share[(size_t)p * L + l] /= sum;
    }
}

/*
 * tseg_tx_spatial_votes on a new cross: a vote per sample of every face's cloud, each arm's
 * largest share on "arm" and the body's on "body"; the best-fitting shape alone with
 * spatial_tau 0; no clouds, no votes. tseg_tx_spatial_unary with the cross's parts as the
 * segments: each allowed cost becomes (1 - w) cost + w (1 - share).
 */
static void test_votes_and_unary(void)
{
    figure fig;
    make_figure(0, 1122, &fig);
    tseg_transfer_params params;
    labeling_params(&params, 9);
    tseg_transfer tx;
    tseg_error err;
    tseg_spatial_cloud q;
    double *votes = NULL;
    memset(&q, 0, sizeof q);
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc != TSEG_OK) goto out;
    int32_t L = tx.n_labels, arm = label_named(&tx, "arm"), body = label_named(&tx, "body");
    CHECK(arm >= 0 && body >= 0);
    CHECK(tx.spatial != NULL && tx.n_spatial == tx.n_retrieved);
    CHECK_EQ(tseg_tx_spatial_votes(&tx, &q, &votes, &err), TSEG_OK);
    CHECK(votes != NULL);
    CHECK(q.n > 100 && q.labels == NULL);
    if (!votes || arm < 0 || body < 0) goto out;
    check_votes(&tx, &q, votes, 0);
    double *share = malloc(sizeof(double) * (size_t)fig.n_parts * (size_t)L);
    part_shares(&tx, &fig, &q, votes, share);
    int32_t n_wrong = 0;
    for (int32_t p = 0; p < fig.n_parts; p++) {
        const double *v = share + (size_t)p * (size_t)L;
        int32_t top = 0;
        for (int32_t l = 1; l < L; l++)
            if (v[l] > v[top]) top = l;
        fprintf(stderr, "part %d (%s): largest share %.3f on %s\n", (int)p, fig.part_label[p],
                share[(size_t)p * (size_t)L + (size_t)top], tx.label_names[top]);
        n_wrong += top != label_named(&tx, fig.part_label[p]);
    }
    CHECK_EQ(n_wrong, 0);
    /* unary: the parts as the segmentation, every label allowed at cost 0.5 */
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, fig.part, fig.n_parts, NULL, &err), TSEG_OK);
    CHECK_EQ(tx.n_segments, fig.n_parts);
    double *unary = malloc(sizeof(double) * (size_t)fig.n_parts * (size_t)L);
    for (size_t t = 0; t < (size_t)fig.n_parts * (size_t)L; t++) unary[t] = 0.5;
    tx.params.label.spatial_weight = 0.6;
    CHECK_EQ(tseg_tx_spatial_unary(&tx, &q, votes, unary), TSEG_OK);
    /* segment s of the renumbered parts: the part of its first face */
    int32_t n_off = 0;
    for (int32_t s = 0; tx.face_segment && s < tx.n_segments; s++) {
        int32_t p = -1;
        for (int32_t f = 0; f < fig.mesh.n_faces && p < 0; f++)
            if (tx.face_segment[f] == s) p = fig.part[f];
        for (int32_t l = 0; l < L; l++) {
            double want = 0.4 * 0.5 + 0.6 * (1 - share[(size_t)p * (size_t)L + (size_t)l]);
            n_off += fabs(unary[(size_t)s * (size_t)L + (size_t)l] - want) > 1e-12;
        }
    }
    CHECK_EQ(n_off, 0);
    /* a label outside the allowed ones (TSEG_LABEL_OTHER_COST) opens only with a share of at
       least spatial_floor */
    for (size_t t = 0; t < (size_t)fig.n_parts * (size_t)L; t++) unary[t] = TSEG_LABEL_OTHER_COST;
    tx.params.label.spatial_floor = 0.5;
    CHECK_EQ(tseg_tx_spatial_unary(&tx, &q, votes, unary), TSEG_OK);
    int32_t n_open = 0;
    n_off = 0;
    for (int32_t s = 0; tx.face_segment && s < tx.n_segments; s++) {
        int32_t p = -1;
        for (int32_t f = 0; f < fig.mesh.n_faces && p < 0; f++)
            if (tx.face_segment[f] == s) p = fig.part[f];
        for (int32_t l = 0; l < L; l++) {
            double v = share[(size_t)p * (size_t)L + (size_t)l];
            double u = unary[(size_t)s * (size_t)L + (size_t)l];
            int open = v > 0 && v >= 0.5;
            n_open += open;
            n_off += open ? fabs(u - (0.4 + 0.6 * (1 - v))) > 1e-12 : u != TSEG_LABEL_OTHER_COST;
        }
    }
    CHECK_EQ(n_off, 0);
    CHECK(n_open >= fig.n_parts); /* each part has a majority label here */
    free(unary);
    free(share);
    /* the best-fitting shape alone */
    tseg_free(votes);
    tseg_spatial_cloud_free(&q);
    tx.params.label.spatial_tau = 0;
    CHECK_EQ(tseg_tx_spatial_votes(&tx, &q, &votes, &err), TSEG_OK);
    CHECK(votes != NULL);
    if (votes) check_votes(&tx, &q, votes, 1);
    tseg_free(votes);
    tseg_spatial_cloud_free(&q);
    /* no clouds: no votes, no query cloud */
    int32_t n_spatial = tx.n_spatial;
    tx.n_spatial = 0;
    votes = (double *)&err;
    CHECK_EQ(tseg_tx_spatial_votes(&tx, &q, &votes, &err), TSEG_OK);
    CHECK(votes == NULL);
    CHECK(q.n == 0 && q.points == NULL);
    votes = NULL;
    tx.n_spatial = n_spatial;
out:
    tseg_free(votes);
    tseg_spatial_cloud_free(&q);
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/*
 * The patch refinement (label.spatial_refine): one segment of the whole cross gets one label,
 * but with the refinement the arms' patches take "arm" back from the registration votes, and
 * only faces change, the segment keeps its label (moved from test_labeling.c). Called
 * directly, tseg_tx_spatial_refine changes whole patches, counts the faces it changed, and a
 * second call changes nothing.
 */
static void test_spatial_refine(void)
{
    figure fig;
    make_figure(0, 777, &fig);
    tseg_transfer_params params;
    labeling_params(&params, 9);
    params.label.position_weight = 0;
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc != TSEG_OK) goto out;
    int32_t nf = fig.mesh.n_faces;
    int32_t *one = calloc((size_t)nf, sizeof(int32_t));
    double acc_off = 0, acc_on = 0;
    for (int on = 0; on < 2; on++) {
        tx.params.label.spatial_refine = on ? 0.7 : 0.0;
        CHECK_EQ(tseg_transfer_set_segmentation(&tx, one, 1, NULL, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
        if (!tx.face_label) continue;
        int32_t differ = 0;
        for (int32_t f = 0; f < nf; f++) differ += tx.face_label[f] != tx.segment_label[0];
        CHECK(on ? differ > 0 : differ == 0);
        *(on ? &acc_on : &acc_off) = label_accuracy(&tx, &fig);
    }
    fprintf(stderr, "cross as one segment: label accuracy %.3f, %.3f with the patch "
                    "refinement\n", acc_off, acc_on);
    CHECK(acc_on > acc_off + 0.2);
    /* directly: the one-segment labeling without refinement, then the refinement */
    tx.params.label.spatial_refine = 0.0;
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, one, 1, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
    tseg_spatial_cloud q;
    double *votes = NULL;
    CHECK_EQ(tseg_tx_spatial_votes(&tx, &q, &votes, &err), TSEG_OK);
    if (tx.face_label && votes) {
        int32_t label0 = tx.segment_label[0], n_changed = -1;
        tx.params.label.spatial_refine = 0.7;
        CHECK_EQ(tseg_tx_spatial_refine(&tx, &q, votes, &n_changed), TSEG_OK);
        int32_t n_other = 0;
        for (int32_t f = 0; f < nf; f++) n_other += tx.face_label[f] != label0;
        CHECK(n_changed > 0);
        CHECK_EQ(n_changed, n_other);
        CHECK_EQ(tx.segment_label[0], label0);
        /* whole patches: every face of a patch carries one label */
        int32_t *patch_label = malloc(sizeof(int32_t) * (size_t)tx.patches.n_patches);
        for (int32_t p = 0; p < tx.patches.n_patches; p++) patch_label[p] = -1;
        int32_t n_split = 0;
        for (int32_t f = 0; f < nf; f++) {
            int32_t p = tx.patches.face_patch[f];
            if (patch_label[p] < 0) patch_label[p] = tx.face_label[f];
            n_split += patch_label[p] != tx.face_label[f];
        }
        CHECK_EQ(n_split, 0);
        free(patch_label);
        /* the relabeled patches carry their top label now: nothing more to change */
        CHECK_EQ(tseg_tx_spatial_refine(&tx, &q, votes, &n_changed), TSEG_OK);
        CHECK_EQ(n_changed, 0);
        /* a threshold no share reaches: nothing changes */
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK); /* refine 0.7 inside */
        tx.params.label.spatial_refine = 0.0;
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
        tx.params.label.spatial_refine = 1.0 + 1e-9;
        CHECK_EQ(tseg_tx_spatial_refine(&tx, &q, votes, &n_changed), TSEG_OK);
        CHECK_EQ(n_changed, 0);
    }
    tseg_free(votes);
    tseg_spatial_cloud_free(&q);
    free(one);
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

int main(void)
{
    build_database("test_label_votes.db");
    RUN(test_votes_and_unary);
    RUN(test_spatial_refine);
    fixture_close();
    return check_report();
}
