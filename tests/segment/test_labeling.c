/*
 * Tests segment/labeling.c with label_terms.c, label_votes.c and label_components.c: position values, label counts and the relational term on the fixture's database.
 */
#include "transfer_fixture.h"

/* Labeling with the position values: the label components carry them, the labels stay
   those of the retrieved vocabulary and a new cross is still labeled well; bad values of the
   registration parameters are refused. (The patch refinement's test is in
   test_label_votes.c.) */
static void test_label_position(void)
{
    figure fig;
    make_figure(0, 777, &fig);
    tseg_transfer_params params;
    labeling_params(&params, 9);
    params.label.position_weight = 1.0;
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK(tx.column_position != NULL);
        for (int64_t c = 0; tx.column_position && c < tx.segments.n; c++) {
            CHECK(tx.column_position[2 * c] > 0 && tx.column_position[2 * c] < 10);
            CHECK(tx.column_position[2 * c + 1] >= 0);
        }
        double acc = label_accuracy(&tx, &fig);
        /* the same segmentation labeled without the position values (the selection's codes) */
        tx.params.label.position_weight = 0;
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
        double acc0 = label_accuracy(&tx, &fig);
        fprintf(stderr, "cross, labeling parameters: label accuracy %.3f with position weight 1, "
                        "%.3f without\n", acc, acc0);
        /* k = k~ alone merged some arm with the body (about 0.7); with the labeling's 1.5 k~,
           the registration votes and their patch refinement 0.95 both ways. The position
           values must not cost accuracy */
        CHECK(acc > 0.6);
        CHECK(acc >= acc0 - 1e-9);
        /* bad values of the registration parameters */
        const double bad_weight[2] = {-0.1, 1.5}, bad_refine[3] = {0.4, 1.2, NAN};
        tseg_transfer bad;
        for (int b = 0; b < 2; b++) {
            tseg_transfer_params bp = params;
            bp.label.spatial_weight = bad_weight[b];
            CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &bp, &err), TSEG_INVAL);
        }
        for (int b = 0; b < 3; b++) {
            tseg_transfer_params bp = params;
            bp.label.spatial_refine = bad_refine[b];
            CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &bp, &err), TSEG_INVAL);
        }
        tseg_transfer_params bp = params;
        bp.label.spatial_tau = INFINITY;
        CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &bp, &err), TSEG_INVAL);
    }
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/* The most components of each label in one retrieved shape (U_l of label.count_penalty),
   and the segments labeled beyond it summed over the labels. */
static int32_t label_excess(const tseg_transfer *tx)
{
    int32_t *bound = calloc((size_t)tx->n_labels, sizeof(int32_t));
    int32_t *in_shape = calloc((size_t)tx->n_labels, sizeof(int32_t));
    int32_t *used = calloc((size_t)tx->n_labels, sizeof(int32_t));
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        memset(in_shape, 0, (size_t)tx->n_labels * sizeof(int32_t));
        for (int64_t c = 0; c < tx->segments.n; c++)
            if (tx->segments.shape_ids[c] == tx->retrieval.shapes[r].id &&
                tx->column_labels[c] >= 0)
                in_shape[tx->column_labels[c]]++;
        for (int32_t l = 0; l < tx->n_labels; l++)
            if (in_shape[l] > bound[l]) bound[l] = in_shape[l];
    }
    for (int32_t i = 0; i < tx->n_segments; i++) used[tx->segment_label[i]]++;
    int32_t excess = 0;
    for (int32_t l = 0; l < tx->n_labels; l++)
        if (used[l] > bound[l]) excess += used[l] - bound[l];
    free(bound);
    free(in_shape);
    free(used);
    return excess;
}

/* The label counts in the pipeline: on a segmentation finer than the retrieved shapes'
   components (k_scale 2), a count_penalty far above every other cost leaves no more segments
   beyond their label's bound U_l than the same segmentation labeled without it. */
static void test_label_global_terms(void)
{
    figure fig;
    make_figure(0, 4242, &fig);
    tseg_transfer_params params;
    labeling_params(&params, 5);
    params.k_scale = 2.0; /* more segments than components, so the bound has to act */
    params.label.count_penalty = 0.0;
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        int32_t excess_off = label_excess(&tx);
        tx.params.label.count_penalty = 100.0;
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
        int32_t excess_on = tx.segment_label ? label_excess(&tx) : -1;
        fprintf(stderr, "cross, label counts: %d segments, %d beyond their bounds without the "
                        "count term, %d with it\n",
                (int)tx.n_segments, (int)excess_off, (int)excess_on);
        CHECK(excess_on >= 0 && excess_on <= excess_off);
    }
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/* A kite: a star of four arms of one length (jittered) in a plane, named by where they lie
   relative to one of them: the "tail", the "front" opposite it and two "side" arms at right
   angles. Their descriptors hardly differ; only the arms' relative positions tell them
   apart (and only up to the star's symmetry: see kite_consistent). */
static void make_kite(uint64_t seed, figure *fig)
{
    memset(fig, 0, sizeof *fig);
    tseg_rng rng;
    tseg_rng_seed(&rng, seed);
    const double dirs[12] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0};
    double lens[4];
    for (int k = 0; k < 4; k++) lens[k] = (k ? 1.6 : 2.3) + 0.04 * (tseg_rng_uniform(&rng) - 0.5);
    int32_t *arm = NULL;
    CHECK_EQ(tseg_shape_star(SUBDIV, 4, dirs, lens, 8.0, 0.055, &fig->mesh, &arm), TSEG_OK);
    fig->n_parts = 5;
    fig->part = malloc(sizeof(int32_t) * (size_t)fig->mesh.n_faces);
    for (int32_t f = 0; f < fig->mesh.n_faces; f++) fig->part[f] = arm ? arm[f] + 1 : 0;
    tseg_free(arm);
    const char *names[5] = {"body", "tail", "front", "side", "side"};
    for (int p = 0; p < 5; p++) fig->part_label[p] = names[p];
    fig->category = "Kite";
    double R[9], t[3] = {tseg_rng_normal(&rng), tseg_rng_normal(&rng), tseg_rng_normal(&rng)};
    tseg_rng_rotation(&rng, R);
    tseg_mesh_transform(&fig->mesh, R, 0.5 + tseg_rng_uniform(&rng), t);
}

/* The label names of the kite's parts in tx (labeled with the parts as its segmentation:
   the label of the part's first face). */
static void kite_labels(const tseg_transfer *tx, const figure *fig, const char **out)
{
    for (int p = 0; p < 5; p++) out[p] = "?";
    for (int32_t f = fig->mesh.n_faces - 1; f >= 0; f--)
        out[fig->part[f]] = tx->label_names[tx->face_label[f]];
}

/* Whether the labels l[5] of the kite's parts are a kite's up to its symmetry: the body
   "body", one arm "tail", the arm opposite it (parts 1-2 and 3-4 are opposite) "front", the
   other two "side". */
static int kite_consistent(const char **l)
{
    if (strcmp(l[0], "body")) return 0;
    for (int p = 1; p < 5; p++) {
        int opposite = p % 2 ? p + 1 : p - 1, n_side = 0;
        if (strcmp(l[p], "tail") || strcmp(l[opposite], "front")) continue;
        for (int q = 1; q < 5; q++) n_side += q != p && q != opposite && !strcmp(l[q], "side");
        if (n_side == 2) return 1;
    }
    return 0;
}

/*
 * The relational term (label.relation_weight, label_terms.c relation_costs) on a database of
 * kites, labeling a new kite's own parts: the label components carry their centre distances
 * (0 on the diagonal, positive and nearly symmetric within a shape, NAN across shapes, and
 * absent when the term is off); with the term the labels are a kite's (kite_consistent:
 * the front arm is the one opposite the tail), which without it they are not (printed);
 * the same when, instead of every weighted label, the sibling labels are opened (tail, front
 * and side look alike: label.sibling_ratio).
 */
static void test_label_relation(void)
{
    tseg_error err;
    tseg_nn_index *kite_nn = NULL;
    tseg_store *kites = open_new_store("relation_test.db", &err);
    if (!kites) return;
    int64_t coll = 0;
    CHECK_EQ(tseg_store_collection(kites, "kites", "test_labeling", &coll, &err), TSEG_OK);
    CHECK_EQ(tseg_store_begin(kites, &err), TSEG_OK);
    for (int i = 0; i < 3; i++) {
        figure k;
        make_kite((uint64_t)(500 + i), &k);
        char name[32];
        snprintf(name, sizeof name, "Kite%d", i);
        store_figure(kites, coll, &k, name);
        free_figure(&k);
    }
    CHECK_EQ(tseg_store_commit(kites, &err), TSEG_OK);
    CHECK_EQ(tseg_nn_index_open(kites, NULL, &kite_nn, &err), TSEG_OK);
    figure fig;
    make_kite(777, &fig);
    /* variant 0: no relational term; 1: with it and the sibling labels open
       (label.sibling_ratio); 2: no relational term but the registration votes
       (label.spatial_weight 1): registered onto the stored kites, the long tail lands on a
       tail, the arm opposite it on a front */
    int consistent[3] = {0, 0, 0};
    for (int variant = 0; variant < 3 && kite_nn; variant++) {
        int with = variant == 1;
        tseg_transfer_params params;
        labeling_params(&params, 3);
        /* without the position values (which alone tell a front arm from a side arm here:
           its centricity is higher) */
        params.label.position_weight = 0;
        /* siblings in groups of two: front and side are the kite's only look-alikes */
        params.label.sibling_ratio = variant == 1 ? 1.5 : 0.0;
        params.label.sibling_min_group = 2;
        params.label.relation_weight = with ? 10.0 : 0.0;
        params.label.spatial_weight = variant == 2 ? 1.0 : 0.0;
        params.label.spatial_refine = 0.0; /* (no patches with the given parts anyway) */
        tseg_transfer tx;
        CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
        CHECK_EQ(fixture_retrieve(&tx, kites, kite_nn, 0, NULL, &err), TSEG_OK);
        CHECK_EQ(tx.n_labels, 4);
        CHECK(with ? tx.column_relation != NULL : tx.column_relation == NULL);
        /* the stored kites' labeled clouds: there exactly with the votes on */
        CHECK(variant == 2 ? tx.spatial != NULL && tx.n_spatial == tx.n_retrieved
                           : tx.spatial == NULL);
        for (int32_t r = 0; variant == 2 && tx.spatial && r < tx.n_spatial; r++) {
            CHECK(tx.spatial[r].n > 100 && tx.spatial[r].n <= TSEG_SPATIAL_REFERENCE_POINTS);
            int32_t bad = 0;
            for (int32_t i = 0; i < tx.spatial[r].n; i++)
                bad += tx.spatial[r].labels[i] < 0 || tx.spatial[r].labels[i] >= tx.segments.n_labels;
            CHECK_EQ(bad, 0);
        }
        size_t n = (size_t)tx.segments.n;
        for (size_t a = 0; with && tx.column_relation && a < n; a++)
            for (size_t b = 0; b < n; b++) {
                double d = tx.column_relation[a * n + b], e = tx.column_relation[b * n + a];
                if (tx.segments.shape_ids[a] != tx.segments.shape_ids[b]) {
                    CHECK(isnan(d));
                } else if (a == b) {
                    CHECK(d == 0);
                } else {
                    CHECK(d > 0.05 && d < 10);
                    CHECK(fabs(d - e) < 0.1 * (d + e));
                }
            }
        CHECK_EQ(tseg_transfer_set_segmentation(&tx, fig.part, fig.n_parts, NULL, &err),
                 TSEG_OK);
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
        if (tx.face_label) {
            const char *l[5];
            kite_labels(&tx, &fig, l);
            consistent[variant] = kite_consistent(l);
            fprintf(stderr, "kite, relation weight %g, siblings %g, spatial %g:",
                    params.label.relation_weight, params.label.sibling_ratio,
                    params.label.spatial_weight);
            for (int p = 0; p < 5; p++) fprintf(stderr, " %s", l[p]);
            fprintf(stderr, "\n");
        }
        tseg_transfer_free(&tx);
    }
    fprintf(stderr, "kite (given parts): the labels are a kite's: %s without the relational "
                    "term, %s with it and the sibling labels open, %s with the registration "
                    "votes alone\n",
            consistent[0] ? "yes" : "no", consistent[1] ? "yes" : "no",
            consistent[2] ? "yes" : "no");
    CHECK(consistent[1]);
    CHECK(consistent[2]);
    free_figure(&fig);
    tseg_nn_index_destroy(kite_nn);
    tseg_store_close(kites);
}

int main(void)
{
    build_database("test_labeling.db");
    RUN(test_label_position);
    RUN(test_label_global_terms);
    RUN(test_label_relation);
    fixture_close();
    return check_report();
}
