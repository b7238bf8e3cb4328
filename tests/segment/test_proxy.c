/*
 * Tests segment/proxy.c on the fixture's database, with the proxy threshold lowered below the
 * figures' size: a new cross is segmented and labeled on its decimated proxy, the results
 * come back one per original face (ids in range, close to the parts, identical on a second
 * run), a given segmentation of the original faces is labeled through the proxy, and
 * proxy_above = 0 keeps the mesh itself.
 */
#include "transfer_fixture.h"

#define PROXY_ABOVE 1000
#define PROXY_FACES 800

static void proxy_params(tseg_transfer_params *params, int labeling)
{
    if (labeling)
        labeling_params(params, 7);
    else
        tseg_transfer_params_init(params, 7);
    params->n_retrieve = 4;
    params->proxy_above = PROXY_ABOVE;
    params->proxy_faces = PROXY_FACES;
}

/* Every original face has a segment id in range, and (labels) a label in range. */
static int per_original_face(const tseg_transfer *tx, const tseg_mesh *mesh, int with_labels)
{
    if (!tx->face_segment || (with_labels && !tx->face_label)) return 0;
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        if (tx->face_segment[f] < 0 || tx->face_segment[f] >= tx->n_segments) return 0;
        if (with_labels && (tx->face_label[f] < 0 || tx->face_label[f] >= tx->n_labels)) return 0;
    }
    return 1;
}

static void test_segment_on_proxy(void)
{
    figure fig;
    make_figure(0, 999, &fig);
    CHECK(fig.mesh.n_faces > PROXY_ABOVE);
    tseg_transfer_params params;
    proxy_params(&params, 0);
    tseg_transfer tx, again;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 0);
    CHECK_EQ(rc, TSEG_OK);
    CHECK(tx.proxy_fine == &fig.mesh);
    CHECK(tx.mesh == &tx.proxy);
    CHECK(tx.proxy.n_faces <= PROXY_FACES + 10 && tx.proxy.n_faces > PROXY_FACES / 2);
    if (rc == TSEG_OK) {
        CHECK(per_original_face(&tx, &fig.mesh, 0));
        double ri = rand_error(fig.mesh.n_faces, tx.face_segment, fig.part);
        fprintf(stderr, "proxy: %d faces -> %d, %d segments, 1-RI %.4f\n", (int)fig.mesh.n_faces,
                (int)tx.proxy.n_faces, (int)tx.n_segments, ri);
        CHECK(ri < 0.2);
        CHECK(tx.n_segments >= 3 && tx.n_segments <= 8);
        /* deterministic */
        CHECK_EQ(run_transfer(&again, &fig.mesh, &params, 0), TSEG_OK);
        CHECK_EQ(again.n_segments, tx.n_segments);
        if (again.face_segment && again.n_segments == tx.n_segments)
            CHECK(memcmp(again.face_segment, tx.face_segment,
                         sizeof(int32_t) * (size_t)fig.mesh.n_faces) == 0);
        tseg_transfer_free(&again);
    }
    tseg_transfer_free(&tx);

    /* the threshold off: the mesh itself */
    params.proxy_above = 0;
    rc = run_transfer(&tx, &fig.mesh, &params, 0);
    CHECK_EQ(rc, TSEG_OK);
    CHECK(tx.proxy_fine == NULL);
    CHECK(tx.mesh == &fig.mesh);
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

/* Label accuracy of the figure's own parts given as the segmentation (set_segmentation, then
   label); -1 when a stage fails. */
static double given_parts_accuracy(figure *fig, const tseg_transfer_params *params)
{
    tseg_transfer tx;
    tseg_error err;
    double acc = -1;
    tseg_status rc = tseg_transfer_init(&tx, &fig->mesh, params, &err);
    if (rc == TSEG_OK) rc = tseg_transfer_prepare(&tx, NULL, &err);
    if (rc == TSEG_OK) rc = fixture_retrieve(&tx, store, nn, 0, NULL, &err);
    if (rc == TSEG_OK) rc = tseg_transfer_set_segmentation(&tx, fig->part, fig->n_parts, NULL, &err);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK_EQ(tx.n_segments, fig->n_parts);
        CHECK(per_original_face(&tx, &fig->mesh, 0));
        CHECK(rand_error(fig->mesh.n_faces, tx.face_segment, fig->part) < 0.05);
        rc = tseg_transfer_label(&tx, NULL, &err);
        CHECK_EQ(rc, TSEG_OK);
    }
    if (rc == TSEG_OK) {
        CHECK(per_original_face(&tx, &fig->mesh, 1));
        acc = label_accuracy(&tx, fig);
    }
    tseg_transfer_free(&tx);
    return acc;
}

static void test_label_on_proxy(void)
{
    figure fig;
    make_figure(0, 999, &fig);
    tseg_transfer_params params;
    proxy_params(&params, 1);
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        CHECK(per_original_face(&tx, &fig.mesh, 1));
        double acc = label_accuracy(&tx, &fig);
        fprintf(stderr, "proxy: label accuracy %.3f\n", acc);
        CHECK(acc > 0.8);
        /* labeling again after the run (the stage re-enters through the proxy) */
        CHECK_EQ(tseg_transfer_label(&tx, NULL, &err), TSEG_OK);
        CHECK(per_original_face(&tx, &fig.mesh, 1));
        CHECK(fabs(label_accuracy(&tx, &fig) - acc) < 1e-12);
    }
    tseg_transfer_free(&tx);

    /* a given segmentation of the original faces (the parts), labeled through the proxy */
    CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(fixture_retrieve(&tx, store, nn, 0, NULL, &err), TSEG_OK);
    int32_t bad = fig.part[0];
    fig.part[0] = fig.n_parts; /* out of range: refused naming the original face */
    CHECK_EQ(tseg_transfer_set_segmentation(&tx, fig.part, fig.n_parts, NULL, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "face 0 ") != NULL);
    fig.part[0] = bad;
    tseg_transfer_free(&tx);
    /* the jack and parameters of test_transfer.c's given-segmentation test */
    figure jack;
    make_figure(1, 777, &jack);
    labeling_params(&params, 5);
    params.n_retrieve = 10;
    params.category_retrieval = 0;
    params.proxy_above = PROXY_ABOVE;
    params.proxy_faces = PROXY_FACES;
    double acc_proxy = given_parts_accuracy(&jack, &params);
    params.proxy_above = 0;
    double acc_plain = given_parts_accuracy(&jack, &params);
    fprintf(stderr, "proxy: jack's given parts, label accuracy %.3f (%.3f without the proxy)\n",
            acc_proxy, acc_plain);
    CHECK(acc_proxy > 0.8);
    free_figure(&jack);
    free_figure(&fig);
}

int main(void)
{
    build_database("test_proxy.db");
    RUN(test_segment_on_proxy);
    RUN(test_label_on_proxy);
    fixture_close();
    return check_report();
}
