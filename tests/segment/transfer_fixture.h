/*
 * transfer_fixture.h - the tiny synthetic database the transfer tests run against: cross,
 * jack and dumbbell figures (3 each) stored through the index API with their part
 * segmentations ("human"), boundary statistics and labels; and a run of the transfer fed by
 * the index (tseg_index_retrieve), as the CLI does. Header-only (static functions): each
 * test executable builds its own database.
 */
#ifndef TSEG_TRANSFER_FIXTURE_H
#define TSEG_TRANSFER_FIXTURE_H

#include "api_int.h"
#include "check.h"
#include "segment_int.h"
#include "tseg_index.h"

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

static void build_database(const char *db_name)
{
    tseg_error err;
    store = open_new_store(db_name, &err);
    if (!store) {
        fprintf(stderr, "%s\n", err.msg);
        exit(1);
    }
    int64_t coll = 0;
    CHECK_EQ(tseg_store_collection(store, "synthetic", db_name, &coll, &err), TSEG_OK);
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

/* The retrieval of tx->signature from the fixture's database, as the CLI asks for it. */
static tseg_status fixture_retrieval(const tseg_transfer *tx, tseg_store *st,
                                     tseg_nn_index *index, int64_t exclude, tseg_retrieval *out,
                                     tseg_error *err)
{
    return tseg_api_retrieve(st, index, tx, exclude, out, err);
}

/* The retrieve stage from the fixture's database (prepare must have run). */
static tseg_status fixture_retrieve(tseg_transfer *tx, tseg_store *st, tseg_nn_index *index,
                                    int64_t exclude, const tseg_reporter *rep, tseg_error *err)
{
    tseg_retrieval ret;
    tseg_status rc = fixture_retrieval(tx, st, index, exclude, &ret, err);
    if (rc != TSEG_OK) return rc;
    return tseg_transfer_retrieve(tx, &ret, rep, err);
}

/* prepare, retrieve from the fixture's database, and every stage after it. */
static tseg_status fixture_run(tseg_transfer *tx, tseg_store *st, tseg_nn_index *index,
                               int64_t exclude, int with_labels, const tseg_reporter *rep,
                               tseg_error *err)
{
    tseg_retrieval ret;
    tseg_status rc = tseg_transfer_prepare(tx, rep, err);
    if (rc == TSEG_OK) rc = fixture_retrieval(tx, st, index, exclude, &ret, err);
    if (rc != TSEG_OK) return rc;
    return tseg_transfer_run(tx, &ret, with_labels, rep, err);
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
    if (rc == TSEG_OK) rc = fixture_run(tx, store, nn, 0, with_labels, NULL, &err);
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

/* The labeling transfer's parameters against the small test database (4 retrieved). */
static void labeling_params(tseg_transfer_params *params, uint64_t seed)
{
    tseg_transfer_params_init(params, seed);
    tseg_transfer_params_for_labeling(params);
    params->n_retrieve = 4;
}

/* Close the database build_database opened. */
static void fixture_close(void)
{
    tseg_nn_index_destroy(nn);
    tseg_store_close(store);
}

#endif /* TSEG_TRANSFER_FIXTURE_H */
