/*
 * Tests segment/pipeline.c end to end on a tiny synthetic database: cross, jack and
 * dumbbell figures stored through the index API with their part segmentations ("human") and
 * labels; a new shape must find a segmentation close to its own part structure and the right
 * labels; edge cases (a sphere, a two-component mesh, fixed k, a given segmentation) must give
 * valid results without errors.
 */
#include "check.h"
#include "tseg_segment.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SUBDIV 4

typedef struct figure {
    tseg_mesh mesh;
    int32_t *part;       /* [n_faces] part id 0..n_parts-1 */
    int32_t n_parts;
    const char *part_label[8];
    const char *category;
} figure;

/* kind 0 = cross (4 arms in a plane), 1 = jack (6 spikes), 2 = dumbbell */
static void make_figure(int kind, uint64_t seed, figure *fig)
{
    memset(fig, 0, sizeof *fig);
    tseg_rng rng;
    tseg_rng_seed(&rng, seed);
    int32_t *arm = NULL;
    if (kind == 2) {
        CHECK_EQ(tseg_shape_dumbbell(SUBDIV, &fig->mesh, NULL), TSEG_OK);
        /* Parts at the concave crease |x| = 1.1 (where a concavity-driven cut lands; the
           shape's own out_face_part puts the boundary at the flare's inflection). */
        fig->part = malloc(sizeof(int32_t) * (size_t)fig->mesh.n_faces);
        for (int32_t f = 0; f < fig->mesh.n_faces; f++) {
            double cx = 0;
            for (int e = 0; e < 3; e++)
                cx += fig->mesh.vertices[3 * (size_t)fig->mesh.faces[3 * f + e]] / 3.0;
            fig->part[f] = cx < -1.1 ? 0 : (cx > 1.1 ? 2 : 1);
        }
        fig->n_parts = 3;
        fig->part_label[0] = "bulb";
        fig->part_label[1] = "neck";
        fig->part_label[2] = "bulb";
        fig->category = "Dumbbell";
    } else {
        double dirs[18], lens[6];
        int n_arms = kind == 0 ? 4 : 6;
        const double d[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
        memcpy(dirs, d, sizeof d);
        for (int k = 0; k < n_arms; k++) lens[k] = 1.4 + 0.5 * tseg_rng_uniform(&rng);
        /* arm_threshold 0.055: the arms start at the concave crease (see test_randcuts.c) */
        CHECK_EQ(tseg_shape_star(SUBDIV, n_arms, dirs, lens, 8.0, 0.055, &fig->mesh, &arm),
                 TSEG_OK);
        fig->n_parts = n_arms + 1;
        fig->part = malloc(sizeof(int32_t) * (size_t)fig->mesh.n_faces);
        for (int32_t f = 0; f < fig->mesh.n_faces; f++) fig->part[f] = arm[f] + 1; /* body 0 */
        tseg_free(arm);
        fig->part_label[0] = kind == 0 ? "body" : "core";
        for (int k = 1; k <= n_arms; k++) fig->part_label[k] = kind == 0 ? "arm" : "spike";
        fig->category = kind == 0 ? "Cross" : "Jack";
    }
    double R[9], t[3] = {tseg_rng_normal(&rng), tseg_rng_normal(&rng), tseg_rng_normal(&rng)};
    tseg_rng_rotation(&rng, R);
    tseg_mesh_transform(&fig->mesh, R, 0.5 + tseg_rng_uniform(&rng), t);
}

static void free_figure(figure *fig)
{
    tseg_mesh_free(&fig->mesh);
    free(fig->part);
}

/* 1 - Rand index by face count (no quirks; just a similarity check). */
static double rand_error(int32_t n, const int32_t *a, const int32_t *b)
{
    int32_t na = 0, nb = 0;
    for (int32_t i = 0; i < n; i++) {
        if (a[i] + 1 > na) na = a[i] + 1;
        if (b[i] + 1 > nb) nb = b[i] + 1;
    }
    double *cnt = calloc((size_t)na * (size_t)nb, sizeof(double));
    double *ca = calloc((size_t)na, sizeof(double)), *cb = calloc((size_t)nb, sizeof(double));
    for (int32_t i = 0; i < n; i++) {
        cnt[(size_t)a[i] * (size_t)nb + (size_t)b[i]] += 1;
        ca[a[i]] += 1;
        cb[b[i]] += 1;
    }
    double sa = 0, sb = 0, sab = 0;
    for (int32_t i = 0; i < na; i++) sa += ca[i] * (ca[i] - 1) / 2;
    for (int32_t j = 0; j < nb; j++) sb += cb[j] * (cb[j] - 1) / 2;
    for (size_t k = 0; k < (size_t)na * (size_t)nb; k++) sab += cnt[k] * (cnt[k] - 1) / 2;
    double pairs = (double)n * (double)(n - 1) / 2;
    free(cnt);
    free(ca);
    free(cb);
    return (sa + sb - 2 * sab) / pairs;
}

/* Store a figure: shape + signature, part segmentation (human), labels segmentation. */
/* store_figure also stores the human segmentation's boundary statistics (as ingest does). */
static int with_boundary_stats = 1;

static int64_t store_figure(tseg_store *store, int64_t collection, const figure *fig,
                            const char *name)
{
    tseg_topology topo;
    tseg_describe_params dp;
    tseg_describe_params_init(&dp);
    tseg_describe_context *ctx = NULL;
    tseg_error err;
    CHECK_EQ(tseg_topology_build(&fig->mesh, &topo, &err), TSEG_OK);
    CHECK_EQ(tseg_describe_context_create(&fig->mesh, &topo, &dp, NULL, &ctx, &err), TSEG_OK);
    double sig[TSEG_SIGNATURE_DIMS];
    CHECK_EQ(tseg_describe_signature(ctx, sig), TSEG_OK);
    tseg_shape_info info;
    memset(&info, 0, sizeof info);
    info.collection_id = collection;
    info.name = name;
    info.category = fig->category;
    info.source_entry = name;
    info.content_hash = tseg_mesh_hash(&fig->mesh);
    info.n_vertices = fig->mesh.n_vertices;
    info.n_faces = fig->mesh.n_faces;
    int64_t shape_id = 0, seg_id = 0;
    CHECK_EQ(tseg_store_insert_shape(store, &info, &fig->mesh, sig, TSEG_SIGNATURE_DIMS,
                                     &shape_id, &err),
             TSEG_OK);
    double *desc = malloc(sizeof(double) * (size_t)fig->n_parts * TSEG_DESCRIBE_DIMS);
    CHECK_EQ(tseg_describe_segmentation(ctx, fig->part, fig->n_parts, desc), TSEG_OK);
    char source[128];
    snprintf(source, sizeof source, "%s.seg", name);
    CHECK_EQ(tseg_store_insert_segmentation(store, shape_id, TSEG_SEGMENTATION_HUMAN, source,
                                            fig->mesh.n_faces, fig->part, fig->n_parts, desc,
                                            NULL, &seg_id, &err),
             TSEG_OK);
    if (with_boundary_stats) {
        double len[TSEG_BOUNDARY_CELLS], cut[TSEG_BOUNDARY_CELLS];
        CHECK_EQ(tseg_describe_boundary_stats(ctx, fig->part, len, cut), TSEG_OK);
        CHECK_EQ(tseg_store_insert_boundary_stats(store, seg_id, TSEG_BOUNDARY_CELLS, len, cut,
                                                  &err),
                 TSEG_OK);
    }
    /* labels: one segment per distinct label */
    const char *names[8];
    int32_t n_names = 0, part_to_label[8];
    for (int32_t p = 0; p < fig->n_parts; p++) {
        int32_t l = -1;
        for (int32_t q = 0; q < n_names; q++)
            if (!strcmp(names[q], fig->part_label[p])) l = q;
        if (l < 0) {
            names[n_names] = fig->part_label[p];
            l = n_names++;
        }
        part_to_label[p] = l;
    }
    int32_t *face_label = malloc(sizeof(int32_t) * (size_t)fig->mesh.n_faces);
    for (int32_t f = 0; f < fig->mesh.n_faces; f++) face_label[f] = part_to_label[fig->part[f]];
    double *ldesc = malloc(sizeof(double) * (size_t)n_names * TSEG_DESCRIBE_DIMS);
    CHECK_EQ(tseg_describe_segmentation(ctx, face_label, n_names, ldesc), TSEG_OK);
    snprintf(source, sizeof source, "%s_labels.txt", name);
    CHECK_EQ(tseg_store_insert_segmentation(store, shape_id, TSEG_SEGMENTATION_LABELS, source,
                                            fig->mesh.n_faces, face_label, n_names, ldesc, names,
                                            &seg_id, &err),
             TSEG_OK);
    free(desc);
    free(ldesc);
    free(face_label);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    return shape_id;
}

static tseg_store *store;
static tseg_nn_index *nn;
static int64_t ids[9];

/* A new, empty store file TSEG_TEST_TMP/name (its leftovers from an earlier run removed). */
static tseg_store *open_new_store(const char *name, tseg_error *err)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", TSEG_TEST_TMP, name);
    const char *suffixes[] = {"", "-wal", "-shm", ".flann"};
    for (int i = 0; i < 4; i++) {
        char p[1100];
        snprintf(p, sizeof p, "%s%s", path, suffixes[i]);
        unlink(p);
    }
    tseg_store *out = NULL;
    CHECK_EQ(tseg_store_open(path, 1, &out, err), TSEG_OK);
    return out;
}

static void build_database(void)
{
    tseg_error err;
    store = open_new_store("pipeline_test.db", &err);
    if (!store) {
        fprintf(stderr, "%s\n", err.msg);
        exit(1);
    }
    int64_t coll = 0;
    CHECK_EQ(tseg_store_collection(store, "synthetic", "test_pipeline", &coll, &err), TSEG_OK);
    CHECK_EQ(tseg_store_begin(store, &err), TSEG_OK);
    for (int kind = 0; kind < 3; kind++)
        for (int i = 0; i < 3; i++) {
            figure fig;
            make_figure(kind, (uint64_t)(100 + 10 * kind + i), &fig);
            char name[32];
            snprintf(name, sizeof name, "%s%d", fig.category, i);
            ids[kind * 3 + i] = store_figure(store, coll, &fig, name);
            free_figure(&fig);
        }
    CHECK_EQ(tseg_store_commit(store, &err), TSEG_OK);
    CHECK_EQ(tseg_nn_index_open(store, NULL, &nn, &err), TSEG_OK);
}

/* Fraction of the figure's faces whose transferred label names their part's label (by
   faces, not area); 0 when the transfer has no labels. */
static double label_accuracy(const tseg_transfer *tx, const figure *fig)
{
    if (!tx->face_label) return 0;
    int32_t correct = 0;
    for (int32_t f = 0; f < fig->mesh.n_faces; f++)
        correct += !strcmp(tx->label_names[tx->face_label[f]], fig->part_label[fig->part[f]]);
    return (double)correct / fig->mesh.n_faces;
}

/* Start a transfer of mesh with params and run it (labels too when with_labels); a failure
   is printed. tx must be freed by the caller either way. */
static tseg_status run_transfer(tseg_transfer *tx, const tseg_mesh *mesh,
                                const tseg_transfer_params *params, int with_labels)
{
    tseg_error err;
    tseg_status rc = tseg_transfer_init(tx, mesh, params, &err);
    if (rc == TSEG_OK) rc = tseg_transfer_run(tx, store, nn, 0, with_labels, NULL, &err);
    if (rc != TSEG_OK) fprintf(stderr, "transfer: %s\n", err.msg);
    return rc;
}

static int is_partition(const tseg_transfer *tx)
{
    if (tx->n_segments < 1) return 0;
    int32_t *seen = calloc((size_t)tx->n_segments, sizeof(int32_t));
    int ok = 1;
    for (int32_t f = 0; f < tx->mesh->n_faces && ok; f++) {
        int32_t s = tx->face_segment[f];
        ok = s >= 0 && s < tx->n_segments;
        if (ok) seen[s]++;
    }
    for (int32_t s = 0; s < tx->n_segments && ok; s++) ok = seen[s] > 0;
    free(seen);
    return ok;
}

/* A new cross (not in the database) gets a segmentation close to its 5 parts and the right
   labels; the retrieved shapes are the crosses first. */
static void test_new_shape(void)
{
    figure fig;
    make_figure(0, 999, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 7);
    params.n_retrieve = 4; /* 3 shapes per category here; PSB has 20 and retrieves 10 */
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK(is_partition(&tx));
        double ri = rand_error(fig.mesh.n_faces, tx.face_segment, fig.part);
        fprintf(stderr, "cross: %d segments, 1-RI %.4f, %d patches, %d candidates, %d kept\n",
                (int)tx.n_segments, ri, (int)tx.patches.n_patches,
                (int)tx.candidates.n_segments, (int)tx.n_kept);
        for (int s = 0; s < TSEG_STAGE_COUNT; s++)
            fprintf(stderr, "  %-10s %.3f s\n", tseg_transfer_stage_name((tseg_transfer_stage)s),
                    tx.stage_seconds[s]);
        CHECK(ri < 0.12);
        CHECK(tx.n_segments >= 3 && tx.n_segments <= 8);
        CHECK(tx.n_retrieved == 4);
        CHECK(strncmp(tx.retrieved_names[0], "Cross", 5) == 0);
        /* labels: area-free accuracy by faces against the part labels */
        double acc = label_accuracy(&tx, &fig);
        fprintf(stderr, "cross: label accuracy %.3f\n", acc);
        CHECK(acc > 0.8);
        /* with the category vote the labels come from the crosses' columns only, so no
           face gets a label of the 4th retrieved shape's category */
        tx.params.label.category_vote = 1;
        CHECK_EQ(tseg_transfer_label(&tx, store, NULL, &err), TSEG_OK);
        for (int32_t f = 0; f < fig.mesh.n_faces && tx.face_label; f++) {
            const char *l = tx.label_names[tx.face_label[f]];
            if (strcmp(l, "body") && strcmp(l, "arm")) {
                CHECK(!"label outside the Cross vocabulary");
                break;
            }
        }
    }
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/* Leave-one-out on a stored dumbbell: itself excluded from retrieval and from X. */
static void test_leave_one_out(void)
{
    tseg_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    tseg_error err;
    CHECK_EQ(tseg_store_load_mesh(store, ids[7], &mesh, &err), TSEG_OK);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 3);
    params.n_retrieve = 4;
    tseg_transfer tx;
    /* Out-of-range selection settings are refused up front, not ignored. */
    params.consensus = 3;
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_INVAL);
    params.consensus = 0;
    params.boundary_k_factor = -1;
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_INVAL);
    params.boundary_k_factor = 1.5;
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_OK);
    tseg_status rc = tseg_transfer_run(&tx, store, nn, ids[7], 0, NULL, &err);
    if (rc != TSEG_OK) fprintf(stderr, "transfer: %s\n", err.msg);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK(is_partition(&tx));
        CHECK_EQ(tx.n_retrieved, 4);
        for (int32_t r = 0; r < tx.n_retrieved; r++) CHECK(tx.retrieved_ids[r] != ids[7]);
        for (int64_t c = 0; c < tx.segments.n; c++) CHECK(tx.segments.shape_ids[c] != ids[7]);
        int32_t *truth = NULL, n_faces = 0;
        tseg_segmentation_info *segms = NULL;
        int32_t n_segms = 0;
        CHECK_EQ(tseg_store_list_segmentations(store, ids[7], &segms, &n_segms, &err), TSEG_OK);
        CHECK_EQ(tseg_store_load_face_segments(store, segms[0].id, &truth, &n_faces, &err),
                 TSEG_OK);
        double ri = rand_error(n_faces, tx.face_segment, truth);
        fprintf(stderr, "dumbbell (leave-one-out): %d segments, 1-RI %.4f\n", (int)tx.n_segments,
                ri);
        CHECK(ri < 0.12);
        tseg_free(truth);
        tseg_free(segms);
    }
    tseg_transfer_free(&tx);
    tseg_mesh_free(&mesh);
}

/* Fixed k, and determinism: the same seed gives the same segmentation. */
static void test_fixed_k_and_determinism(void)
{
    figure fig;
    make_figure(1, 555, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 11);
    params.select.fixed_k = 2;
    tseg_transfer a, b;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&a, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_init(&b, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_run(&a, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_run(&b, store, nn, 0, 0, NULL, &err), TSEG_OK);
    if (a.face_segment && b.face_segment) {
        CHECK_EQ(a.n_segments, 2);
        CHECK(memcmp(a.face_segment, b.face_segment,
                     sizeof(int32_t) * (size_t)fig.mesh.n_faces) == 0);
        CHECK(is_partition(&a));
    }
    tseg_transfer_free(&a);
    tseg_transfer_free(&b);
    free_figure(&fig);
}

/* Stages one at a time, then labels for a given segmentation (the shape's own parts). */
static void test_stages_and_given_segmentation(void)
{
    figure fig;
    make_figure(1, 777, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 5);
    params.kind_mask = 1u << TSEG_SEGMENTATION_LABELS;
    tseg_transfer tx;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    /* out of order */
    CHECK_EQ(tseg_transfer_score(&tx, NULL, &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_retrieve(&tx, store, nn, 0, NULL, &err), TSEG_OK);
    CHECK(tx.n_labels >= 4);
    CHECK(tx.n_ks >= 1);
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, fig.part, fig.n_parts, NULL, &err), TSEG_OK);
    CHECK_EQ(tx.n_segments, fig.n_parts);
    CHECK_EQ(tseg_transfer_label(&tx, store, NULL, &err), TSEG_OK);
    if (tx.face_label) {
        double acc = label_accuracy(&tx, &fig);
        fprintf(stderr, "jack (given parts): label accuracy %.3f\n", acc);
        CHECK(acc > 0.8);
    }
    /* every unary (label.unary_mode) labels the jack's distinct parts: Eq. 7's weights
       alone, blended with the nearest-part votes (2, 3: the default), and the votes alone
       (1) once the retrieval keeps one category (tseg_transfer_params_for_labeling). The
       votes alone over the plain top 10 (mixed categories) scored 0 here, printed and not
       checked: each shape votes within its own vocabulary, so other categories' shapes can
       outvote the jacks, which Eq. 7's weights (the closest columns) do not allow. */
    for (int mode = 0; mode <= 3 && tx.face_label; mode++) {
        for (int consensus = 0; consensus < 2; consensus++) {
            tseg_transfer_params p2 = params;
            if (consensus) tseg_transfer_params_for_labeling(&p2);
            p2.label.unary_mode = mode;
            tseg_transfer t2;
            CHECK_EQ(tseg_transfer_init(&t2, &fig.mesh, &p2, &err), TSEG_OK);
            CHECK_EQ(tseg_transfer_prepare(&t2, NULL, &err), TSEG_OK);
            CHECK_EQ(tseg_transfer_retrieve(&t2, store, nn, 0, NULL, &err), TSEG_OK);
            CHECK_EQ(tseg_transfer_set_segmentation(&t2, fig.part, fig.n_parts, NULL, &err),
                     TSEG_OK);
            CHECK_EQ(tseg_transfer_label(&t2, store, NULL, &err), TSEG_OK);
            double acc = label_accuracy(&t2, &fig);
            fprintf(stderr, "jack (given parts), unary mode %d, %s: label accuracy %.3f\n",
                    mode, consensus ? "one category" : "top 10", acc);
            if (mode != 1 || consensus) CHECK(acc > 0.8);
            tseg_transfer_free(&t2);
        }
    }
    /* a bad given segmentation */
    int32_t *bad = calloc((size_t)fig.mesh.n_faces, sizeof(int32_t));
    bad[3] = 9;
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, bad, 2, NULL, &err), TSEG_FORMAT);
    free(bad);
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/* Sum of B_i over the selected candidates of tx. */
static double selected_weakness(const tseg_transfer *tx)
{
    double sum = 0;
    for (int32_t t = 0; t < tx->selection.n_selected; t++)
        sum += tx->boundary_weakness[tx->selection.selected[t]];
    return sum;
}

/*
 * The boundary term of the selection cost (boundary_weight, pipeline.c): not computed when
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
    CHECK_EQ(tseg_transfer_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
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
 * The boundary prior (boundary_prior_weight, pipeline.c): the retrieved shapes' statistics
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
    CHECK_EQ(tseg_transfer_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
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
    CHECK_EQ(tseg_transfer_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK(tx.boundary_ratio != NULL && tx.boundary_prior == NULL);
    tseg_transfer_free(&tx);
    params.cut_prior_power = 0;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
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
            CHECK_EQ(tseg_transfer_run(&tx, bare, bare_nn, 0, 0, NULL, &err), TSEG_OK);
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

/* Mean boundary-prior score r_i over all candidates of a finished run. */
static double mean_candidate_prior(const tseg_transfer *tx)
{
    double sum = 0;
    int32_t n = tx->candidates.n_segments;
    for (int32_t i = 0; i < n; i++) sum += tx->boundary_prior[i];
    return n > 0 ? sum / n : 0;
}

/*
 * The cut prior (cut_prior_power, pipeline.c cut_prior_weights): with it the randomized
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
    CHECK_EQ(tseg_transfer_run(&off, store, nn, 0, 0, NULL, &err), TSEG_OK);
    params.cut_prior_power = 2.0;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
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
        CHECK_EQ(tseg_transfer_run(&again, store, nn, 0, 0, NULL, &err), TSEG_OK);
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

/* Length-weighted mean cell ratio over the mesh edges between two patches of a run. */
static double patch_boundary_ratio(const tseg_transfer *tx)
{
    double sum = 0, len = 0;
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = tx->topology.face_neighbors[3 * f + e];
            if (g < 0 || tx->patches.face_patch[f] == tx->patches.face_patch[g]) continue;
            int32_t cell = tseg_describe_edge_cell(tx->context, f, e);
            if (cell < 0) continue;
            double l = tx->topology.edge_length[3 * f + e];
            sum += l * tx->boundary_ratio[cell];
            len += l;
        }
    return len > 0 ? sum / len : 0;
}

/*
 * The patch prior (patch_prior_power, pipeline.c tseg_transfer_patches): with it the patch
 * boundaries run along edges of higher cut likelihood than without; still a valid partition;
 * bad values refused.
 */
static void test_patch_prior(void)
{
    figure fig;
    make_figure(0, 9595, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 29);
    params.n_retrieve = 4;
    tseg_transfer tx, off;
    tseg_error err;
    params.patch_prior_power = 0;
    CHECK_EQ(tseg_transfer_init(&off, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_run(&off, store, nn, 0, 0, NULL, &err), TSEG_OK);
    params.patch_prior_power = 2.0;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
    if (!tx.boundary_ratio || !off.boundary_ratio || !tx.face_segment) goto out;
    CHECK(is_partition(&tx));
    double on = patch_boundary_ratio(&tx), without = patch_boundary_ratio(&off);
    fprintf(stderr, "cross: patch boundaries' mean ratio %.4f without the patch prior, %.4f "
                    "with\n", without, on);
    CHECK(on > without);
    tseg_transfer bad;
    params.patch_prior_power = -1;
    CHECK_EQ(tseg_transfer_init(&bad, &fig.mesh, &params, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "patch_prior_power") != NULL);
out:
    tseg_transfer_free(&tx);
    tseg_transfer_free(&off);
    free_figure(&fig);
}

/*
 * The thickness contrast (contrast_weight, pipeline.c contrast_scores): finite, >= 0, 0 for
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
    CHECK_EQ(tseg_transfer_run(&tx, store, nn, 0, 0, NULL, &err), TSEG_OK);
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
        CHECK_EQ(tseg_transfer_run(&tb, store, nn, 0, 0, NULL, &err), TSEG_OK);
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

/* A sphere and a mesh of two separate spheres: valid segmentations, no error. */
static void test_degenerate_shapes(void)
{
    tseg_mesh sphere, two;
    memset(&two, 0, sizeof two);
    CHECK_EQ(tseg_shape_sphere(SUBDIV, &sphere), TSEG_OK);
    /* two spheres side by side */
    two.n_vertices = 2 * sphere.n_vertices;
    two.n_faces = 2 * sphere.n_faces;
    two.vertices = tseg_malloc_array((size_t)two.n_vertices * 3, sizeof(double));
    two.faces = tseg_malloc_array((size_t)two.n_faces * 3, sizeof(int32_t));
    for (int32_t v = 0; v < sphere.n_vertices; v++)
        for (int c = 0; c < 3; c++) {
            two.vertices[3 * v + c] = sphere.vertices[3 * v + c];
            two.vertices[3 * (v + sphere.n_vertices) + c] =
                sphere.vertices[3 * v + c] + (c == 0 ? 3.0 : 0.0);
        }
    for (int32_t f = 0; f < sphere.n_faces * 3; f++) {
        two.faces[f] = sphere.faces[f];
        two.faces[f + sphere.n_faces * 3] = sphere.faces[f] + sphere.n_vertices;
    }
    const tseg_mesh *meshes[2] = {&sphere, &two};
    for (int m = 0; m < 2; m++) {
        tseg_transfer_params params;
        tseg_transfer_params_init(&params, 1);
        tseg_transfer tx;
        tseg_error err;
        CHECK_EQ(tseg_transfer_init(&tx, meshes[m], &params, &err), TSEG_OK);
        tseg_status rc = tseg_transfer_run(&tx, store, nn, 0, 1, NULL, &err);
        if (rc != TSEG_OK) fprintf(stderr, "transfer (%s): %s\n", m ? "two" : "sphere", err.msg);
        CHECK_EQ(rc, TSEG_OK);
        if (rc == TSEG_OK) {
            CHECK(is_partition(&tx));
            fprintf(stderr, "%s: %d segments, %d warnings\n", m ? "two spheres" : "sphere",
                    (int)tx.n_segments, (int)tx.n_warnings);
            /* the sphere is unlike every stored figure: the "may not explain" warning */
            int unexplained = 0;
            for (int32_t w = 0; w < tx.n_warnings; w++)
                unexplained += strstr(tx.warnings[w], "may not explain") != NULL;
            if (m == 0) CHECK(unexplained == 1);
            if (m == 1) {
                CHECK(tx.n_segments >= 2);
                CHECK(tx.n_warnings >= 1); /* two components */
                /* no segment spans both components */
                for (int32_t f = 0; f < sphere.n_faces; f++)
                    for (int32_t g = sphere.n_faces; g < two.n_faces; g += 97)
                        if (tx.face_segment[f] == tx.face_segment[g]) {
                            CHECK(0);
                            f = sphere.n_faces;
                            break;
                        }
            }
            CHECK(tx.face_label != NULL);
        }
        tseg_transfer_free(&tx);
    }
    tseg_mesh_free(&sphere);
    tseg_mesh_free(&two);
}

/* The labeling transfer's parameters against the small test database (4 retrieved). */
static void labeling_params(tseg_transfer_params *params, uint64_t seed)
{
    tseg_transfer_params_init(params, seed);
    tseg_transfer_params_for_labeling(params);
    params->n_retrieve = 4;
}

/* Labeling with the position values: the label components carry them, the labels stay
   those of the retrieved vocabulary and a new cross is still labeled well. Then the patch
   refinement of the registration votes on a one-segment "segmentation". */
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
        CHECK_EQ(tseg_transfer_label(&tx, store, NULL, &err), TSEG_OK);
        double acc0 = label_accuracy(&tx, &fig);
        fprintf(stderr, "cross, labeling parameters: label accuracy %.3f with position weight 1, "
                        "%.3f without\n", acc, acc0);
        /* k = k~ alone merged some arm with the body (about 0.7); with the labeling's 1.5 k~,
           the registration votes and their patch refinement 0.95 both ways. The position
           values must not cost accuracy */
        CHECK(acc > 0.6);
        CHECK(acc >= acc0 - 1e-9);
        /* the patch refinement (label.spatial_refine): one segment of the whole cross gets
           one label, but with the refinement the arms' patches take "arm" back from the
           registration votes, and only faces change, the segment keeps its label */
        int32_t *one = calloc((size_t)fig.mesh.n_faces, sizeof(int32_t));
        double acc_off = 0, acc_on = 0;
        for (int on = 0; on < 2; on++) {
            tx.params.label.spatial_refine = on ? 0.7 : 0.0;
            CHECK_EQ(tseg_transfer_set_segmentation(&tx, one, 1, NULL, &err), TSEG_OK);
            CHECK_EQ(tseg_transfer_label(&tx, store, NULL, &err), TSEG_OK);
            if (!tx.face_label) continue;
            int32_t differ = 0;
            for (int32_t f = 0; f < fig.mesh.n_faces; f++)
                differ += tx.face_label[f] != tx.segment_label[0];
            CHECK(on ? differ > 0 : differ == 0);
            *(on ? &acc_on : &acc_off) = label_accuracy(&tx, &fig);
        }
        fprintf(stderr, "cross as one segment: label accuracy %.3f, %.3f with the patch "
                        "refinement\n", acc_off, acc_on);
        CHECK(acc_on > acc_off + 0.2);
        free(one);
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

/* The labeling ILP's global terms in the pipeline: the label components carry their area
   fractions (each shape's sum at most 1), and with a count_penalty far above every other
   cost (other labels cost 1 here, so any label is open to any segment) the labels exceed
   their bounds U_l (the most components of the label in one retrieved shape, recomputed
   here) only by what the segment count forces: sum_l max(0, n_l - U_l) = max(0, S - sum U). */
static void test_label_global_terms(void)
{
    figure fig;
    make_figure(0, 4242, &fig);
    tseg_transfer_params params;
    labeling_params(&params, 5);
    params.k_scale = 2.0; /* more segments than components, so the bound has to act */
    params.label.count_penalty = 100.0;
    params.label.area_prior = 0.5;
    params.label.other_label_cost = 1.0;
    tseg_transfer tx;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK(tx.column_area != NULL);
        for (int32_t r = 0; tx.column_area && r < tx.n_retrieved; r++) {
            double sum = 0;
            for (int64_t c = 0; c < tx.segments.n; c++)
                if (tx.segments.shape_ids[c] == tx.retrieved_ids[r]) {
                    CHECK(tx.column_area[c] > 0 && tx.column_area[c] <= 1);
                    sum += tx.column_area[c];
                }
            CHECK(sum <= 1 + 1e-9);
        }
        int32_t *bound = calloc((size_t)tx.n_labels, sizeof(int32_t));
        int32_t *in_shape = calloc((size_t)tx.n_labels, sizeof(int32_t));
        int32_t *used = calloc((size_t)tx.n_labels, sizeof(int32_t));
        for (int32_t r = 0; r < tx.n_retrieved; r++) {
            memset(in_shape, 0, (size_t)tx.n_labels * sizeof(int32_t));
            for (int64_t c = 0; c < tx.segments.n; c++)
                if (tx.segments.shape_ids[c] == tx.retrieved_ids[r] && tx.column_labels[c] >= 0)
                    in_shape[tx.column_labels[c]]++;
            for (int32_t l = 0; l < tx.n_labels; l++)
                if (in_shape[l] > bound[l]) bound[l] = in_shape[l];
        }
        for (int32_t i = 0; i < tx.n_segments; i++) used[tx.segment_label[i]]++;
        int32_t n_bound = 0, excess = 0;
        for (int32_t l = 0; l < tx.n_labels; l++) {
            n_bound += bound[l];
            if (used[l] > bound[l]) excess += used[l] - bound[l];
        }
        fprintf(stderr, "cross, global label terms: %d segments, %d label slots, accuracy %.3f\n",
                (int)tx.n_segments, (int)n_bound, label_accuracy(&tx, &fig));
        CHECK(n_bound > 0);
        CHECK_EQ(excess, tx.n_segments > n_bound ? tx.n_segments - n_bound : 0);
        free(bound);
        free(in_shape);
        free(used);
    }
    tseg_transfer_free(&tx);
    free_figure(&fig);
}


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
        if (rc[on] == TSEG_OK) rc[on] = tseg_transfer_retrieve(&tx[on], store, nn, 0, NULL, &err);
        CHECK_EQ(rc[on], TSEG_OK);
    }
    if (rc[0] == TSEG_OK && rc[1] == TSEG_OK) {
        CHECK_EQ(tx[0].n_retrieved, 4);
        CHECK(strncmp(tx[0].retrieved_names[3], "Jack", 4) != 0);
        CHECK_EQ(tx[1].n_retrieved, 3);
        for (int32_t r = 0; r < tx[1].n_retrieved && r < 3; r++) {
            CHECK(strncmp(tx[1].retrieved_names[r], "Jack", 4) == 0);
            CHECK_EQ(tx[1].retrieved_ids[r], tx[0].retrieved_ids[r]);
            CHECK_EQ(tx[1].kq[r], tx[0].kq[r]);
        }
        for (int64_t c = 0; c < tx[1].segments.n; c++) {
            int from_kept = 0;
            for (int32_t r = 0; r < tx[1].n_retrieved; r++)
                from_kept |= tx[1].segments.shape_ids[c] == tx[1].retrieved_ids[r];
            CHECK(from_kept);
        }
    }
    for (int on = 0; on < 2; on++) tseg_transfer_free(&tx[on]);
    free_figure(&fig);
}

/* category_rank 1 keeps only the second category of the ranking; the category check tries
   both categories, keeps the jacks for a jack (they reconstruct it better), and ends with
   exactly the result of a plain run with the chosen category. */
static void test_category_check(void)
{
    figure fig;
    make_figure(1, 4242, &fig);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 5);
    params.n_retrieve = 4;
    params.category_retrieval = 1;
    params.category_rank = 1;
    tseg_transfer tx, plain;
    tseg_error err;
    tseg_status rc = tseg_transfer_init(&tx, &fig.mesh, &params, &err);
    if (rc == TSEG_OK) rc = tseg_transfer_prepare(&tx, NULL, &err);
    if (rc == TSEG_OK) rc = tseg_transfer_retrieve(&tx, store, nn, 0, NULL, &err);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK_EQ(tx.n_categories_seen, 2);
        CHECK_EQ(tx.n_retrieved, 1);
        CHECK(strncmp(tx.retrieved_names[0], "Jack", 4) != 0);
        CHECK(strcmp(tx.retrieved_category, "Jack") != 0 && tx.retrieved_category[0]);
    }
    tseg_transfer_free(&tx);

    params.category_rank = 0;
    params.category_check = 3; /* only 2 categories among the top 4 */
    rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK_EQ(tx.n_category_trials, 2);
        CHECK(tx.category_trials[0].ok && tx.category_trials[1].ok);
        CHECK_EQ(tx.category_chosen, 0);
        CHECK_EQ(strcmp(tx.category_trials[0].category, "Jack"), 0);
        CHECK(tx.category_trials[0].area_energy < tx.category_trials[1].area_energy);
        CHECK_EQ(strcmp(tx.retrieved_category, "Jack"), 0);
        CHECK_EQ(tx.n_retrieved, 3);
        CHECK(tx.face_label != NULL);
        CHECK(is_partition(&tx));
        fprintf(stderr, "category check: %s %.4f (%d shapes), %s %.4f (%d shapes)\n",
                tx.category_trials[0].category, tx.category_trials[0].area_energy,
                (int)tx.category_trials[0].n_retrieved, tx.category_trials[1].category,
                tx.category_trials[1].area_energy, (int)tx.category_trials[1].n_retrieved);
    }
    /* One shape per category in the trials; the chosen category is rerun with all three. */
    params.category_check_shapes = 1;
    tseg_transfer one;
    rc = run_transfer(&one, &fig.mesh, &params, 0);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK_EQ(one.n_category_trials, 2);
        CHECK_EQ(one.category_trials[0].n_retrieved, 1);
        CHECK_EQ(one.category_trials[1].n_retrieved, 1);
        CHECK_EQ(one.n_retrieved, one.category_chosen == 0 ? 3 : 1);
    }
    tseg_transfer_free(&one);
    /* The check turns the consensus on by itself (segmentation's params have it off). */
    params.category_check_shapes = 0;
    params.category_retrieval = 0;
    rc = run_transfer(&one, &fig.mesh, &params, 0);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) CHECK_EQ(one.n_category_trials, 2);
    tseg_transfer_free(&one);
    params.category_retrieval = 1;
    params.category_check = 0;
    tseg_status rc_plain = run_transfer(&plain, &fig.mesh, &params, 1);
    CHECK_EQ(rc_plain, TSEG_OK);
    if (rc == TSEG_OK && rc_plain == TSEG_OK) {
        CHECK_EQ(plain.n_segments, tx.n_segments);
        int same = plain.n_segments == tx.n_segments;
        for (int32_t f = 0; f < fig.mesh.n_faces && same; f++)
            same = plain.face_segment[f] == tx.face_segment[f] &&
                   plain.face_label[f] == tx.face_label[f];
        CHECK(same);
        CHECK_EQ(plain.n_category_trials, 0);
        CHECK_EQ(plain.category_chosen, -1);
    }
    tseg_transfer_free(&plain);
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
 * The relational term (label.relation_weight, pipeline.c relation_costs) on a database of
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
    CHECK_EQ(tseg_store_collection(kites, "kites", "test_pipeline", &coll, &err), TSEG_OK);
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
    /* variant 0: no relational term; 1: with it, the further weighted labels open at 1.5;
       2: with it, the sibling labels open instead (label.sibling_ratio); 3: no relational
       term but the registration votes (label.spatial_weight 1): registered onto the stored
       kites, the long tail lands on a tail, the arm opposite it on a front */
    int consistent[4] = {0, 0, 0, 0};
    for (int variant = 0; variant < 4 && kite_nn; variant++) {
        int with = variant == 1 || variant == 2;
        tseg_transfer_params params;
        labeling_params(&params, 3);
        /* without the position values (which alone tell a front arm from a side arm here:
           its centricity is higher) and with the third and further weighted labels open */
        params.label.position_weight = 0;
        params.label.extra_label_cost = variant < 2 ? 1.5 : 0.0;
        /* variants 0-1 without siblings; 2 with them, in groups of two: front and side are
           the kite's only look-alikes */
        params.label.sibling_ratio = variant == 2 ? 1.5 : 0.0;
        params.label.sibling_min_group = 2;
        params.label.relation_weight = with ? 10.0 : 0.0;
        params.label.spatial_weight = variant == 3 ? 1.0 : 0.0;
        params.label.spatial_refine = 0.0; /* (no patches with the given parts anyway) */
        params.label.extra_label_cost = variant == 3 ? 0.0 : params.label.extra_label_cost;
        tseg_transfer tx;
        CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_retrieve(&tx, kites, kite_nn, 0, NULL, &err), TSEG_OK);
        CHECK_EQ(tx.n_labels, 4);
        CHECK(with ? tx.column_relation != NULL : tx.column_relation == NULL);
        /* the stored kites' labeled clouds: there exactly with the votes on */
        CHECK(variant == 3 ? tx.spatial != NULL && tx.n_spatial == tx.n_retrieved
                           : tx.spatial == NULL);
        for (int32_t r = 0; variant == 3 && tx.spatial && r < tx.n_spatial; r++) {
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
        CHECK_EQ(tseg_transfer_label(&tx, kites, NULL, &err), TSEG_OK);
        if (tx.face_label) {
            const char *l[5];
            kite_labels(&tx, &fig, l);
            consistent[variant] = kite_consistent(l);
            fprintf(stderr, "kite, relation weight %g, extra %g, siblings %g, spatial %g:",
                    params.label.relation_weight, params.label.extra_label_cost,
                    params.label.sibling_ratio, params.label.spatial_weight);
            for (int p = 0; p < 5; p++) fprintf(stderr, " %s", l[p]);
            fprintf(stderr, "\n");
        }
        tseg_transfer_free(&tx);
    }
    fprintf(stderr, "kite (given parts): the labels are a kite's: %s without the relational "
                    "term, %s with it, %s with it and the sibling labels open, %s with the "
                    "registration votes alone\n",
            consistent[0] ? "yes" : "no", consistent[1] ? "yes" : "no",
            consistent[2] ? "yes" : "no", consistent[3] ? "yes" : "no");
    CHECK(consistent[1]);
    CHECK(consistent[2]);
    CHECK(consistent[3]);
    free_figure(&fig);
    tseg_nn_index_destroy(kite_nn);
    tseg_store_close(kites);
}

int main(void)
{
    double t0 = tseg_time_now();
    build_database();
    fprintf(stderr, "database: %.2f s\n", tseg_time_now() - t0);
    RUN(test_new_shape);
    RUN(test_leave_one_out);
    RUN(test_fixed_k_and_determinism);
    RUN(test_stages_and_given_segmentation);
    RUN(test_boundary_term);
    RUN(test_boundary_prior);
    RUN(test_cut_prior);
    RUN(test_contrast);
    RUN(test_patch_prior);
    RUN(test_degenerate_shapes);
    RUN(test_label_position);
    RUN(test_label_global_terms);
    RUN(test_category_retrieval);
    RUN(test_category_check);
    RUN(test_label_relation);
    tseg_nn_index_destroy(nn);
    tseg_store_close(store);
    fprintf(stderr, "total: %.2f s\n", tseg_time_now() - t0);
    return check_report();
}
