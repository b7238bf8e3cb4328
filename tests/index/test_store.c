/*
 * test_store.c - index/store.c: round trips of every table, idempotent migrations, atomic
 * calls and rolled-back transactions, refused files, and an allocation-failure loop over the
 * writes of one shape.
 */
#include "check.h"
#include "store_int.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <sqlite3.h>

#include <stdio.h>
#include <string.h>
#include <unistd.h>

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

static void test_round_trip(void)
{
    tseg_error err;
    tseg_store *store = NULL;
    tseg_mesh mesh = {0}, back = {0};
    fresh_db("store_round_trip.db");
    CHECK_EQ(tseg_store_open(db_path, 1, &store, &err), TSEG_OK);
    if (!store) return;
    CHECK(!strcmp(tseg_store_path(store), db_path));
    int64_t coll = 0, coll2 = 0;
    CHECK_EQ(tseg_store_collection(store, "psb", "x.tar.xz", &coll, &err), TSEG_OK);
    CHECK_EQ(tseg_store_collection(store, "psb", "other", &coll2, &err), TSEG_OK);
    CHECK_EQ(coll, coll2);

    CHECK_EQ(tseg_shape_sphere(2, &mesh), TSEG_OK);
    double sig[256];
    for (int i = 0; i < 256; i++) sig[i] = i / 32640.0;
    tseg_shape_info info = {0};
    info.collection_id = coll;
    info.name = "12";
    info.category = "Human";
    info.source_entry = "data/off/12.off";
    info.content_hash = tseg_mesh_hash(&mesh);
    info.n_vertices = mesh.n_vertices;
    info.n_faces = mesh.n_faces;
    int64_t id = 0, found = 0;
    CHECK_EQ(tseg_store_insert_shape(store, &info, &mesh, sig, 256, &id, &err), TSEG_OK);
    CHECK(id > 0);
    CHECK_EQ(tseg_store_find_shape_by_hash(store, info.content_hash, &found, &err), TSEG_OK);
    CHECK_EQ(found, id);
    CHECK_EQ(tseg_store_find_shape_by_name(store, "12", &found, &err), TSEG_OK);
    CHECK_EQ(found, id);
    CHECK_EQ(tseg_store_find_shape_by_name(store, "13", &found, &err), TSEG_NOTFOUND);
    CHECK_EQ(tseg_store_find_shape_by_hash(store, info.content_hash + 1, &found, &err),
             TSEG_NOTFOUND);

    /* Same name again: refused, and the failed call leaves nothing behind. */
    tseg_shape_info dup = info;
    dup.content_hash = info.content_hash + 7;
    CHECK_EQ(tseg_store_insert_shape(store, &dup, &mesh, sig, 256, NULL, &err), TSEG_DB);
    CHECK(strstr(err.msg, "UNIQUE") != NULL);
    CHECK_EQ(tseg_store_find_shape_by_hash(store, dup.content_hash, &found, &err),
             TSEG_NOTFOUND);
    /* The same mesh under another name is another shape (the PSB has such pairs). */
    tseg_shape_info twin = info;
    twin.name = "12-twin";
    int64_t twin_id = 0;
    CHECK_EQ(tseg_store_insert_shape(store, &twin, &mesh, sig, 256, &twin_id, &err), TSEG_OK);
    CHECK(twin_id > id);
    CHECK_EQ(tseg_store_find_shape_by_hash(store, info.content_hash, &found, &err), TSEG_OK);
    CHECK_EQ(found, id); /* the lowest id */
    CHECK_EQ(tseg_store_find_shape(store, "12-twin", info.content_hash, &found, &err), TSEG_OK);
    CHECK_EQ(found, twin_id);
    CHECK_EQ(tseg_store_find_shape(store, "12", info.content_hash + 1, &found, &err),
             TSEG_NOTFOUND);
    CHECK_EQ(tseg_store_begin(store, &err), TSEG_OK);
    tseg_store_rollback(store); /* (nothing to undo: just exercise it) */

    CHECK_EQ(tseg_store_load_mesh(store, id, &back, &err), TSEG_OK);
    CHECK_EQ(back.n_vertices, mesh.n_vertices);
    CHECK_EQ(back.n_faces, mesh.n_faces);
    CHECK(!memcmp(back.vertices, mesh.vertices, sizeof(double) * 3 * (size_t)mesh.n_vertices));
    CHECK(!memcmp(back.faces, mesh.faces, sizeof(int32_t) * 3 * (size_t)mesh.n_faces));
    CHECK_EQ(tseg_mesh_hash(&back), info.content_hash);
    tseg_mesh_free(&back);
    CHECK_EQ(tseg_store_load_mesh(store, id + 100, &back, &err), TSEG_NOTFOUND);

    tseg_shape_list list;
    CHECK_EQ(tseg_store_list_shapes(store, &list, &err), TSEG_OK);
    CHECK_EQ(list.n, 2);
    if (list.n == 2) {
        CHECK(!strcmp(list.shapes[0].name, "12"));
        CHECK(!strcmp(list.shapes[0].category, "Human"));
        CHECK(!strcmp(list.shapes[0].source_entry, "data/off/12.off"));
        CHECK(list.shapes[0].content_hash == info.content_hash);
        CHECK_EQ(list.shapes[0].n_faces, mesh.n_faces);
        CHECK_EQ(list.shapes[0].collection_id, coll);
    }
    tseg_shape_list_free(&list);

    int64_t *ids = NULL;
    double *sigs = NULL;
    int64_t n = 0;
    int32_t dims = 0;
    CHECK_EQ(tseg_store_load_signatures(store, &ids, &sigs, &n, &dims, &err), TSEG_OK);
    CHECK_EQ(n, 2);
    CHECK_EQ(dims, 256);
    if (n == 2) {
        CHECK_EQ(ids[0], id);
        CHECK(!memcmp(sigs, sig, sizeof sig));
    }
    tseg_free(ids);
    tseg_free(sigs);

    /* Segmentations: one human, one labels. */
    int32_t *seg = split_by_z(&mesh);
    double desc[2 * TSEG_INDEX_DESCRIPTOR_DIMS];
    fake_descriptors(2, desc);
    int64_t g1 = 0, g1again = 0, g2 = 0;
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_HUMAN, "12_0.seg",
                                            mesh.n_faces, seg, 2, desc, NULL, &g1, &err),
             TSEG_OK);
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_HUMAN, "12_0.seg",
                                            mesh.n_faces, seg, 2, desc, NULL, &g1again, &err),
             TSEG_OK);
    CHECK_EQ(g1, g1again);
    const char *names[2] = {"torso", "head"};
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_LABELS,
                                            "12_labels.txt", mesh.n_faces, seg, 2, desc,
                                            names, &g2, &err),
             TSEG_OK);
    CHECK(g2 != g1);
    /* Wrong face count and out-of-range ids are refused. */
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_HUMAN, "bad.seg",
                                            mesh.n_faces - 1, seg, 2, desc, NULL, NULL, &err),
             TSEG_INVAL);
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_HUMAN, "bad.seg",
                                            mesh.n_faces, seg, 1, desc, NULL, NULL, &err),
             TSEG_INVAL);
    /* Boundary statistics: stored per segmentation, pooled per shape as the mean over its
       human segmentations (labels never count), refused when not finite. */
    {
        enum { NC = 4 };
        double len[NC] = {0.5, 0.25, 0.25, 0}, b1[NC] = {0.1, 0, 0.05, 0},
               b2[NC] = {0.3, 0.1, 0.05, 0}, bad[NC] = {0, NAN, 0, 0};
        int has = -1;
        CHECK_EQ(tseg_store_has_boundary_stats(store, id, "12_0.seg", NC, &has, &err), TSEG_OK);
        CHECK_EQ(has, 0);
        CHECK_EQ(tseg_store_insert_boundary_stats(store, g1, NC, len, b1, &err), TSEG_OK);
        CHECK_EQ(tseg_store_has_boundary_stats(store, id, "12_0.seg", NC, &has, &err), TSEG_OK);
        CHECK_EQ(has, 1);
        CHECK_EQ(tseg_store_has_boundary_stats(store, id, "12_0.seg", NC + 1, &has, &err),
                 TSEG_OK);
        CHECK_EQ(has, 0);
        CHECK_EQ(tseg_store_insert_boundary_stats(store, g2, NC, len, b2, &err), TSEG_OK);
        CHECK_EQ(tseg_store_insert_boundary_stats(store, g1, NC, len, bad, &err),
                 TSEG_NUMERIC);
        double L[NC + 1], B[NC + 1]; /* room for the other-layout call below */
        int32_t n_with = -1;
        int64_t both[2] = {id, id + 1000};
        CHECK_EQ(tseg_store_load_boundary_stats(store, both, 2, NC, L, B, &n_with, &err),
                 TSEG_OK);
        CHECK_EQ(n_with, 1); /* the second id has no shape */
        for (int c = 0; c < NC; c++) {
            CHECK_NEAR(L[c], len[c], 0.0);
            CHECK_NEAR(B[c], b1[c], 0.0); /* g2 is a labels segmentation: not pooled */
        }
        /* Another cell layout is not comparable: ignored. */
        CHECK_EQ(tseg_store_load_boundary_stats(store, both, 2, NC + 1, L, B, &n_with, &err),
                 TSEG_OK);
        CHECK_EQ(n_with, 0);
    }
    int exists = -1;
    CHECK_EQ(tseg_store_has_segmentation(store, id, "12_0.seg", &exists, &err), TSEG_OK);
    CHECK_EQ(exists, 1);
    CHECK_EQ(tseg_store_has_segmentation(store, id, "bad.seg", &exists, &err), TSEG_OK);
    CHECK_EQ(exists, 0);

    tseg_segmentation_info *segs = NULL;
    int32_t n_segs = 0;
    CHECK_EQ(tseg_store_list_segmentations(store, id, &segs, &n_segs, &err), TSEG_OK);
    CHECK_EQ(n_segs, 2);
    if (n_segs == 2) {
        CHECK_EQ(segs[0].id, g1);
        CHECK_EQ(segs[0].kind, TSEG_SEGMENTATION_HUMAN);
        CHECK(!strcmp(segs[0].source, "12_0.seg"));
        CHECK_EQ(segs[1].kind, TSEG_SEGMENTATION_LABELS);
        CHECK_EQ(segs[1].n_segments, 2);
    }
    tseg_free(segs);

    int32_t *face_segment = NULL, nf = 0;
    CHECK_EQ(tseg_store_load_face_segments(store, g2, &face_segment, &nf, &err), TSEG_OK);
    CHECK_EQ(nf, mesh.n_faces);
    if (face_segment) CHECK(!memcmp(face_segment, seg, sizeof(int32_t) * (size_t)nf));
    tseg_free(face_segment);

    tseg_segment_set set;
    CHECK_EQ(tseg_store_load_segments(store, &id, 1, 0, &set, &err), TSEG_OK);
    CHECK_EQ(set.n, 4);
    CHECK_EQ(set.dims, TSEG_INDEX_DESCRIPTOR_DIMS);
    CHECK_EQ(set.n_labels, 2);
    if (set.n == 4 && set.n_labels == 2) {
        CHECK(!strcmp(set.label_names[0], "torso"));
        CHECK(!strcmp(set.label_names[1], "head"));
        CHECK_EQ(set.label_ids[0], -1);
        CHECK_EQ(set.label_ids[2], 0);
        CHECK_EQ(set.label_ids[3], 1);
        CHECK_EQ(set.segment_index[3], 1);
        CHECK_EQ(set.segmentation_ids[3], g2);
        CHECK_EQ(set.shape_ids[0], id);
        CHECK(!memcmp(set.descriptors + 3 * TSEG_INDEX_DESCRIPTOR_DIMS,
                      desc + TSEG_INDEX_DESCRIPTOR_DIMS, sizeof(double) * 79));
    }
    tseg_segment_set_free(&set);
    CHECK_EQ(tseg_store_load_segments(store, NULL, 0, 1u << TSEG_SEGMENTATION_LABELS, &set,
                                      &err), TSEG_OK);
    CHECK_EQ(set.n, 2);
    tseg_segment_set_free(&set);

    uint8_t *adjacent = NULL;
    int32_t n_labels = 0;
    CHECK_EQ(tseg_store_label_adjacency(store, 0, &adjacent, &n_labels, &err), TSEG_OK);
    CHECK_EQ(n_labels, 2);
    if (adjacent && n_labels == 2) {
        CHECK_EQ(adjacent[0], 1);
        CHECK_EQ(adjacent[1], 1); /* the two halves of a sphere share the equator */
        CHECK_EQ(adjacent[2], 1);
        CHECK_EQ(adjacent[3], 1);
    }
    tseg_free(adjacent);
    /* Leaving out the only labeled shape: only the diagonal remains. */
    CHECK_EQ(tseg_store_label_adjacency(store, id, &adjacent, &n_labels, &err), TSEG_OK);
    CHECK_EQ(n_labels, 2);
    if (adjacent && n_labels == 2) {
        CHECK_EQ(adjacent[0], 1);
        CHECK_EQ(adjacent[1], 0);
        CHECK_EQ(adjacent[2], 0);
        CHECK_EQ(adjacent[3], 1);
    }
    tseg_free(adjacent);

    tseg_store_summary summary;
    CHECK_EQ(tseg_store_summarize(store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.schema_version, 3);
    CHECK_EQ(summary.n_shapes, 2);
    CHECK_EQ(summary.n_segmentations, 2);
    CHECK_EQ(summary.n_segments, 4);
    CHECK_EQ(summary.n_categories, 1);
    CHECK_EQ(summary.n_labels, 2);
    if (summary.n_categories == 1) {
        CHECK_EQ(summary.categories[0].n_shapes, 2);
        CHECK(!strcmp(summary.categories[0].collection, "psb"));
        CHECK_EQ(summary.categories[0].n_human, 1);
        CHECK_EQ(summary.categories[0].n_labeled, 1);
    }
    if (summary.n_labels == 2) CHECK_EQ(summary.labels[1].n_shapes, 1);
    tseg_store_summary_free(&summary);

    tseg_free(seg);
    tseg_store_close(store);

    /* Migrations are idempotent: reopening (with and without create) changes nothing. */
    CHECK_EQ(tseg_store_open(db_path, 1, &store, &err), TSEG_OK);
    CHECK_EQ(tseg_store_summarize(store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.schema_version, 3);
    CHECK_EQ(summary.n_shapes, 2);
    CHECK_EQ(summary.n_segments, 4);
    tseg_store_summary_free(&summary);
    tseg_store_close(store);
    CHECK_EQ(tseg_store_open(db_path, 0, &store, &err), TSEG_OK);
    CHECK_EQ(tseg_store_find_shape_by_name(store, "12", &found, &err), TSEG_OK);
    tseg_store_close(store);
    tseg_mesh_free(&mesh);
}

static void test_rollback(void)
{
    tseg_error err;
    tseg_store *store = NULL;
    tseg_mesh mesh = {0};
    fresh_db("store_rollback.db");
    CHECK_EQ(tseg_store_open(db_path, 1, &store, &err), TSEG_OK);
    if (!store) return;
    CHECK_EQ(tseg_shape_box(1, 2, 3, 2, &mesh), TSEG_OK);
    int64_t coll = 0;
    CHECK_EQ(tseg_store_collection(store, "c", NULL, &coll, &err), TSEG_OK);
    double sig[4] = {0.25, 0.25, 0.25, 0.25};
    tseg_shape_info info = {0};
    info.collection_id = coll;
    info.name = "box";
    info.content_hash = tseg_mesh_hash(&mesh);

    CHECK_EQ(tseg_store_begin(store, &err), TSEG_OK);
    int64_t id = 0;
    CHECK_EQ(tseg_store_insert_shape(store, &info, &mesh, sig, 4, &id, &err), TSEG_OK);
    int32_t *seg = split_by_z(&mesh);
    double desc[2 * TSEG_INDEX_DESCRIPTOR_DIMS];
    fake_descriptors(2, desc);
    const char *names[2] = {"a", "b"};
    CHECK_EQ(tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_LABELS, "box.txt",
                                            mesh.n_faces, seg, 2, desc, names, NULL, &err),
             TSEG_OK);
    tseg_store_rollback(store);

    int64_t found = 0;
    CHECK_EQ(tseg_store_find_shape_by_name(store, "box", &found, &err), TSEG_NOTFOUND);
    tseg_store_summary summary;
    CHECK_EQ(tseg_store_summarize(store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.n_shapes, 0);
    CHECK_EQ(summary.n_segments, 0);
    CHECK_EQ(summary.n_labels, 0); /* the labels created inside the transaction are gone too */
    tseg_store_summary_free(&summary);

    /* A committed transaction survives a reopen. */
    CHECK_EQ(tseg_store_begin(store, &err), TSEG_OK);
    CHECK_EQ(tseg_store_insert_shape(store, &info, &mesh, sig, 4, &id, &err), TSEG_OK);
    CHECK_EQ(tseg_store_commit(store, &err), TSEG_OK);
    tseg_store_close(store);
    CHECK_EQ(tseg_store_open(db_path, 0, &store, &err), TSEG_OK);
    CHECK_EQ(tseg_store_find_shape_by_name(store, "box", &found, &err), TSEG_OK);
    CHECK_EQ(found, id);
    tseg_store_close(store);
    tseg_free(seg);
    tseg_mesh_free(&mesh);
}

static void test_refused(void)
{
    tseg_error err;
    tseg_store *store = NULL;
    char path[600];
    snprintf(path, sizeof path, "%s/store_missing_dir/none.db", TSEG_TEST_TMP);
    CHECK(tseg_store_open(path, 0, &store, &err) != TSEG_OK);
    CHECK(store == NULL);
    CHECK(strstr(err.msg, "none.db") != NULL);

    snprintf(path, sizeof path, "%s/store_garbage.db", TSEG_TEST_TMP);
    FILE *f = fopen(path, "wb");
    for (int i = 0; i < 200; i++) fputs("this is not a database ", f);
    fclose(f);
    CHECK_EQ(tseg_store_open(path, 1, &store, &err), TSEG_DB);
    CHECK(store == NULL);
    CHECK(strstr(err.msg, "store_garbage.db") != NULL);

    /* An empty file without create: not a transeg database (and left untouched). */
    snprintf(path, sizeof path, "%s/store_empty.db", TSEG_TEST_TMP);
    f = fopen(path, "wb");
    fclose(f);
    CHECK_EQ(tseg_store_open(path, 0, &store, &err), TSEG_DB);
    CHECK(strstr(err.msg, "not a transeg database") != NULL);
}

/* Fail the Nth allocation inside the writes of one shape: every failure is a clean
   TSEG_NOMEM that leaves no row behind; eventually the writes succeed. */
static void test_alloc_failures(void)
{
    tseg_error err;
    tseg_store *store = NULL;
    tseg_mesh mesh = {0};
    fresh_db("store_alloc.db");
    CHECK_EQ(tseg_store_open(db_path, 1, &store, &err), TSEG_OK);
    if (!store) return;
    CHECK_EQ(tseg_shape_sphere(1, &mesh), TSEG_OK);
    int64_t coll = 0;
    CHECK_EQ(tseg_store_collection(store, "c", NULL, &coll, &err), TSEG_OK);
    int32_t *seg = split_by_z(&mesh);
    double desc[2 * TSEG_INDEX_DESCRIPTOR_DIMS];
    fake_descriptors(2, desc);
    const char *names[2] = {"a", "b"};
    double sig[4] = {0.25, 0.25, 0.25, 0.25};
    tseg_shape_info info = {0};
    info.collection_id = coll;
    info.name = "s";
    info.content_hash = tseg_mesh_hash(&mesh);
    int succeeded = 0, failures = 0;
    for (long n = 0; n < 200 && !succeeded; n++) {
        CHECK_EQ(tseg_store_begin(store, &err), TSEG_OK);
        tseg_alloc_fail_after(n);
        int64_t id = 0;
        tseg_status st = tseg_store_insert_shape(store, &info, &mesh, sig, 4, &id, &err);
        if (st == TSEG_OK)
            st = tseg_store_insert_segmentation(store, id, TSEG_SEGMENTATION_LABELS, "s.txt",
                                                mesh.n_faces, seg, 2, desc, names, NULL, &err);
        tseg_alloc_fail_after(-1);
        if (st == TSEG_OK) {
            CHECK_EQ(tseg_store_commit(store, &err), TSEG_OK);
            succeeded = 1;
        } else {
            CHECK_EQ(st, TSEG_NOMEM);
            tseg_store_rollback(store);
            int64_t found = 0;
            CHECK_EQ(tseg_store_find_shape_by_name(store, "s", &found, &err), TSEG_NOTFOUND);
            failures++;
        }
    }
    CHECK(succeeded);
    CHECK(failures > 0);
    tseg_store_summary summary;
    CHECK_EQ(tseg_store_summarize(store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.n_shapes, 1);
    CHECK_EQ(summary.n_segments, 2);
    tseg_store_summary_free(&summary);
    tseg_free(seg);
    tseg_mesh_free(&mesh);
    tseg_store_close(store);
}

/* A database made by the first schema (user_version 1) is upgraded in place: the shapes
   table is rebuilt without losing a row or cascading into signatures and segmentations. */
static void test_upgrade_from_v1(void)
{
    fresh_db("store_v1.db");
    sqlite3 *db = NULL;
    CHECK_EQ(sqlite3_open(db_path, &db), SQLITE_OK);
    const char *v1 = NULL;
    for (int i = 0; i < tseg_sql_n_files; i++)
        if (!strncmp(tseg_sql_files[i].name, "001_", 4)) v1 = tseg_sql_files[i].text;
    CHECK(v1 != NULL);
    if (!v1) return;
    CHECK_EQ(sqlite3_exec(db, v1, NULL, NULL, NULL), SQLITE_OK);
    CHECK_EQ(sqlite3_exec(db, "PRAGMA foreign_keys = ON; PRAGMA user_version = 1; "
                              "INSERT INTO collections(id, name) VALUES (1, 'c'); "
                              "INSERT INTO shapes VALUES (7, 1, 'a', 'Cat', 'a.off', 99, 3, 1, "
                              "zeroblob(72), zeroblob(12)); "
                              "INSERT INTO signatures VALUES (7, 1, zeroblob(8)); "
                              "INSERT INTO segmentations VALUES (3, 7, 1, 'a.seg', 1, x''); "
                              "INSERT INTO segments VALUES (5, 3, 0, 1, zeroblob(4), NULL, "
                              "zeroblob(632));",
                          NULL, NULL, NULL),
             SQLITE_OK);
    sqlite3_close(db);

    tseg_error err;
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(db_path, 0, &store, &err), TSEG_DB); /* needs an upgrade */
    CHECK(strstr(err.msg, "older") != NULL);
    CHECK_EQ(tseg_store_open(db_path, 1, &store, &err), TSEG_OK);
    if (!store) return;
    tseg_store_summary summary;
    CHECK_EQ(tseg_store_summarize(store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.schema_version, 3);
    CHECK_EQ(summary.n_shapes, 1);
    CHECK_EQ(summary.n_segmentations, 1);
    CHECK_EQ(summary.n_segments, 1);
    tseg_store_summary_free(&summary);
    int64_t found = 0;
    CHECK_EQ(tseg_store_find_shape(store, "a", 99, &found, &err), TSEG_OK);
    CHECK_EQ(found, 7);
    int64_t *ids = NULL;
    double *sigs = NULL;
    int64_t n = 0;
    int32_t dims = 0;
    CHECK_EQ(tseg_store_load_signatures(store, &ids, &sigs, &n, &dims, &err), TSEG_OK);
    CHECK_EQ(n, 1);
    tseg_free(ids);
    tseg_free(sigs);
    /* Foreign keys are back on: a segmentation of a missing shape is refused. */
    int32_t fs[1] = {0};
    double desc[TSEG_INDEX_DESCRIPTOR_DIMS] = {0};
    CHECK(tseg_store_insert_segmentation(store, 12345, TSEG_SEGMENTATION_HUMAN, "x.seg", 1, fs,
                                         1, desc, NULL, NULL, &err) != TSEG_OK);
    tseg_store_close(store);

    /* A schema newer than this build is refused. */
    CHECK_EQ(sqlite3_open(db_path, &db), SQLITE_OK);
    CHECK_EQ(sqlite3_exec(db, "PRAGMA user_version = 999", NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(db);
    CHECK_EQ(tseg_store_open(db_path, 1, &store, &err), TSEG_DB);
    CHECK(strstr(err.msg, "newer") != NULL);
}

int main(void)
{
    RUN(test_upgrade_from_v1);
    RUN(test_round_trip);
    RUN(test_rollback);
    RUN(test_refused);
    RUN(test_alloc_failures);
    return check_report();
}
