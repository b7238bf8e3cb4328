/*
 * store_fixture.h - test helpers for tests/index/test_store*.c: fresh database files, fake
 * descriptors, a two-segment split of a mesh, and a store holding the round-trip data
 * (shape "12" of a sphere with its twin "12-twin", a human and a labels segmentation of it).
 */
#ifndef TSEG_TESTS_STORE_FIXTURE_H
#define TSEG_TESTS_STORE_FIXTURE_H

#include "check.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <stdio.h>
#include <string.h>

static char db_path[512];

static void fresh_db(const char *name)
{
    snprintf(db_path, sizeof db_path, "%s/%s", TSEG_TEST_TMP, name);
    char extra[600];
    remove(db_path);
    snprintf(extra, sizeof extra, "%s-wal", db_path);
    remove(extra);
    snprintf(extra, sizeof extra, "%s-shm", db_path);
    remove(extra);
}

static void fake_descriptors(int32_t n_segments, double *out)
{
    for (int32_t s = 0; s < n_segments; s++)
        for (int d = 0; d < TSEG_INDEX_DESCRIPTOR_DIMS; d++)
            out[s * TSEG_INDEX_DESCRIPTOR_DIMS + d] = s + d / 100.0;
}

/* Two segments by the sign of z of the face centroid. */
static int32_t *split_by_z(const tseg_mesh *mesh)
{
    int32_t *seg = tseg_malloc_array((size_t)mesh->n_faces, sizeof *seg);
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        double z = 0;
        for (int c = 0; c < 3; c++) z += mesh->vertices[3 * mesh->faces[3 * f + c] + 2];
        seg[f] = z > 0 ? 1 : 0;
    }
    return seg;
}

/* The round-trip database. */
typedef struct fixture {
    tseg_store *store;
    tseg_mesh mesh;
    int64_t coll;        /* collection "psb" */
    tseg_shape_info info; /* shape "12" */
    double sig[256];
    int64_t id, twin_id; /* "12" and "12-twin" (the same mesh) */
    int32_t *seg;        /* split_by_z of the mesh */
    double desc[2 * TSEG_INDEX_DESCRIPTOR_DIMS];
    int64_t g1, g2;      /* human "12_0.seg" and labels "12_labels.txt" (torso, head) */
} fixture;

/* Open a fresh database `name` and store the collection and the two shapes. 0 on failure. */
static int fixture_shapes(fixture *fx, const char *name)
{
    tseg_error err;
    memset(fx, 0, sizeof *fx);
    fresh_db(name);
    CHECK_EQ(tseg_store_open(db_path, 1, &fx->store, &err), TSEG_OK);
    if (!fx->store) return 0;
    CHECK_EQ(tseg_store_collection(fx->store, "psb", "x.tar.xz", &fx->coll, &err), TSEG_OK);
    CHECK_EQ(tseg_shape_sphere(2, &fx->mesh), TSEG_OK);
    for (int i = 0; i < 256; i++) fx->sig[i] = i / 32640.0;
    fx->info.collection_id = fx->coll;
    fx->info.name = "12";
    fx->info.category = "Human";
    fx->info.source_entry = "data/off/12.off";
    fx->info.content_hash = tseg_mesh_hash(&fx->mesh);
    fx->info.n_vertices = fx->mesh.n_vertices;
    fx->info.n_faces = fx->mesh.n_faces;
    CHECK_EQ(tseg_store_insert_shape(fx->store, &fx->info, &fx->mesh, fx->sig, 256, &fx->id,
                                     &err),
             TSEG_OK);
    CHECK(fx->id > 0);
    tseg_shape_info twin = fx->info;
    twin.name = "12-twin";
    CHECK_EQ(tseg_store_insert_shape(fx->store, &twin, &fx->mesh, fx->sig, 256, &fx->twin_id,
                                     &err),
             TSEG_OK);
    CHECK(fx->twin_id > fx->id);
    return fx->id > 0;
}

/* Add the human and the labels segmentation of shape "12". 0 on failure. */
static int fixture_segmentations(fixture *fx)
{
    tseg_error err;
    fx->seg = split_by_z(&fx->mesh);
    fake_descriptors(2, fx->desc);
    CHECK_EQ(tseg_store_insert_segmentation(fx->store, fx->id, TSEG_SEGMENTATION_HUMAN,
                                            "12_0.seg", fx->mesh.n_faces, fx->seg, 2, fx->desc,
                                            NULL, &fx->g1, &err),
             TSEG_OK);
    const char *names[2] = {"torso", "head"};
    CHECK_EQ(tseg_store_insert_segmentation(fx->store, fx->id, TSEG_SEGMENTATION_LABELS,
                                            "12_labels.txt", fx->mesh.n_faces, fx->seg, 2,
                                            fx->desc, names, &fx->g2, &err),
             TSEG_OK);
    CHECK(fx->g2 != fx->g1);
    return fx->g1 > 0 && fx->g2 > 0;
}

static void fixture_close(fixture *fx)
{
    tseg_store_close(fx->store);
    tseg_free(fx->seg);
    tseg_mesh_free(&fx->mesh);
    memset(fx, 0, sizeof *fx);
}

#endif /* TSEG_TESTS_STORE_FIXTURE_H */
