/*
 * test_store.c - index/store.c: opening and migrating (idempotent reopen, upgrade from the
 * first schema, refused files), atomic calls and rolled-back transactions, waiting for
 * another connection's write lock (tseg_store_begin_wait), and an
 * allocation-failure loop over the writes of one shape. The rows themselves are tested by
 * test_store_<file>.c, one per index/store_<file>.c.
 */
#include "check.h"
#include "store_fixture.h"
#include "store_int.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <sqlite3.h>

#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* Migrations are idempotent: reopening (with and without create) changes nothing. */
static void test_reopen(void)
{
    tseg_error err;
    fixture fx;
    int ok = fixture_shapes(&fx, "store_round_trip.db") && fixture_segmentations(&fx);
    tseg_store *store = fx.store;
    if (!ok) {
        fixture_close(&fx);
        return;
    }
    CHECK(!strcmp(tseg_store_path(store), db_path));
    CHECK_EQ(tseg_store_begin(store, &err), TSEG_OK);
    tseg_store_rollback(store); /* (nothing to undo: just exercise it) */
    tseg_store_close(store);
    fx.store = NULL;

    int64_t found = 0;
    tseg_store_summary summary;
    CHECK_EQ(tseg_store_open(db_path, 1, &store, &err), TSEG_OK);
    CHECK_EQ(tseg_store_summarize(store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.schema_version, 4);
    CHECK_EQ(summary.n_shapes, 2);
    CHECK_EQ(summary.n_segments, 4);
    tseg_store_summary_free(&summary);
    tseg_store_close(store);
    CHECK_EQ(tseg_store_open(db_path, 0, &store, &err), TSEG_OK);
    CHECK_EQ(tseg_store_find_shape_by_name(store, "12", &found, &err), TSEG_OK);
    tseg_store_close(store);
    fixture_close(&fx);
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
    CHECK_EQ(summary.schema_version, 4);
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

/* tseg_store_begin_wait: another handle's write lock is a retryable busy status after the
   wait, and the same call succeeds once the lock is released. */
static void test_begin_wait(void)
{
    tseg_error err;
    tseg_store *a = NULL, *b = NULL;
    fresh_db("store_busy.db");
    CHECK_EQ(tseg_store_open(db_path, 1, &a, &err), TSEG_OK);
    CHECK_EQ(tseg_store_open(db_path, 1, &b, &err), TSEG_OK);
    if (!a || !b) {
        tseg_store_close(a);
        tseg_store_close(b);
        return;
    }
    int busy = -1;
    CHECK_EQ(tseg_store_begin_wait(a, 0, &busy, &err), TSEG_OK);
    CHECK_EQ(busy, 0);
    CHECK_EQ(tseg_store_begin_wait(b, 50, &busy, &err), TSEG_DB);
    CHECK_EQ(busy, 1);
    CHECK(strstr(err.msg, "locked by another writer") != NULL);
    CHECK(strstr(err.msg, db_path) != NULL);
    CHECK_EQ(tseg_store_commit(a, &err), TSEG_OK);
    CHECK_EQ(tseg_store_begin_wait(b, 50, &busy, &err), TSEG_OK);
    CHECK_EQ(busy, 0);
    tseg_store_rollback(b);
    CHECK_EQ(tseg_store_begin_wait(b, -1, &busy, &err), TSEG_INVAL);
    tseg_store_close(a);
    tseg_store_close(b);
}

int main(void)
{
    RUN(test_upgrade_from_v1);
    RUN(test_reopen);
    RUN(test_rollback);
    RUN(test_refused);
    RUN(test_alloc_failures);
    RUN(test_begin_wait);
    return check_report();
}
