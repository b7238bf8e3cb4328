/*
 * Tests segment/transfer.c (with score.c and retrieval.c) end to end on the fixture's database: a new shape gets a segmentation close to its part structure, leave-one-out excludes the shape, fixed k and determinism, stages one at a time and a given segmentation, edge cases (a sphere, two components).
 */
#include "transfer_fixture.h"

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
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 0);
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
        CHECK(strncmp(tx.retrieval.shapes[0].name, "Cross", 5) == 0);
        /* a segmentation transfer does not label */
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_INVAL);
    }
    tseg_transfer_free(&tx);
    /* labels, with the labeling parameters: by faces against the part labels, and (one
       category retrieved) only from the crosses' vocabulary */
    labeling_params(&params, 7);
    rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        double acc = label_accuracy(&tx, &fig);
        fprintf(stderr, "cross: label accuracy %.3f\n", acc);
        CHECK(acc > 0.8);
        for (int32_t f = 0; f < fig.mesh.n_faces && tx.face_label; f++) {
            const char *l = tx.label_names[tx.face_label[f]];
            int in_vocabulary = !strcmp(l, "body") || !strcmp(l, "arm");
            CHECK(in_vocabulary); /* no label of the 4th retrieved shape's category */
            if (!in_vocabulary) break;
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
    params.auto_k = (tseg_auto_k)3;
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_INVAL);
    params.auto_k = TSEG_AUTO_K_BOUNDED;
    params.boundary_k_factor = -1;
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_INVAL);
    params.boundary_k_factor = 1.5;
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_OK);
    tseg_status rc = fixture_run(&tx, store, nn, ids[7], 0, NULL, &err);
    if (rc != TSEG_OK) fprintf(stderr, "transfer: %s\n", err.msg);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK(is_partition(&tx));
        CHECK_EQ(tx.n_retrieved, 4);
        for (int32_t r = 0; r < tx.n_retrieved; r++) CHECK(tx.retrieval.shapes[r].id != ids[7]);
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
    CHECK_EQ(fixture_run(&a, store, nn, 0, 0, NULL, &err), TSEG_OK);
    CHECK_EQ(fixture_run(&b, store, nn, 0, 0, NULL, &err), TSEG_OK);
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
    labeling_params(&params, 5);
    params.n_retrieve = 10;
    params.category_retrieval = 0;
    tseg_transfer tx;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    /* out of order */
    CHECK_EQ(tseg_transfer_score(&tx, NULL, &err), TSEG_INVAL);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(fixture_retrieve(&tx, store, nn, 0, NULL, &err), TSEG_OK);
    CHECK(tx.n_labels >= 4);
    CHECK(tx.n_ks >= 1);
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, fig.part, fig.n_parts, NULL, &err), TSEG_OK);
    CHECK_EQ(tx.n_segments, fig.n_parts);
    CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
    if (tx.face_label) {
        double acc = label_accuracy(&tx, &fig);
        fprintf(stderr, "jack (given parts): label accuracy %.3f\n", acc);
        CHECK(acc > 0.8);
    }
    /* with the labeling's category filter (its default) the jack's parts are labeled too */
    if (tx.face_label) {
        tseg_transfer_params p2 = params;
        p2.category_retrieval = 1;
        tseg_transfer t2;
        CHECK_EQ(tseg_transfer_init(&t2, &fig.mesh, &p2, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_prepare(&t2, NULL, &err), TSEG_OK);
        CHECK_EQ(fixture_retrieve(&t2, store, nn, 0, NULL, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_set_segmentation(&t2, fig.part, fig.n_parts, NULL, &err),
                 TSEG_OK);
        CHECK_EQ(tseg_transfer_label(&t2, NULL, &err), TSEG_OK);
        double acc = label_accuracy(&t2, &fig);
        fprintf(stderr, "jack (given parts), one category: label accuracy %.3f\n", acc);
        CHECK(acc > 0.8);
        tseg_transfer_free(&t2);
    }
    /* a bad given segmentation */
    int32_t *bad = calloc((size_t)fig.mesh.n_faces, sizeof(int32_t));
    bad[3] = 9;
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, bad, 2, NULL, &err), TSEG_FORMAT);
    free(bad);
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
    for (int run = 0; run < 4; run++) {
        int m = run % 2, labeling = run >= 2;
        tseg_transfer_params params;
        tseg_transfer_params_init(&params, 1);
        if (labeling) tseg_transfer_params_for_labeling(&params);
        tseg_transfer tx;
        tseg_error err;
        CHECK_EQ(tseg_transfer_init(&tx, meshes[m], &params, &err), TSEG_OK);
        tseg_status rc = fixture_run(&tx, store, nn, 0, labeling, NULL, &err);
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
            CHECK(labeling ? tx.face_label != NULL : tx.face_label == NULL);
        }
        tseg_transfer_free(&tx);
    }
    tseg_mesh_free(&sphere);
    tseg_mesh_free(&two);
}

int main(void)
{
    build_database("test_transfer.db");
    RUN(test_new_shape);
    RUN(test_leave_one_out);
    RUN(test_fixed_k_and_determinism);
    RUN(test_stages_and_given_segmentation);
    RUN(test_degenerate_shapes);
    fixture_close();
    return check_report();
}
