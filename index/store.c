/*
 * store.c - the SQLite store: schema migrations, shapes, signatures, segmentations, segments
 * and the label vocabulary.
 *
 * The only file of transeg (with nn.c, which reads signatures through this API) that talks
 * to SQLite. Every SQLite failure becomes TSEG_DB with SQLite's own message and what we were
 * doing; SQLite's global error log is routed into a sink that drops it, so nothing prints.
 *
 * Invariants kept here (see sql/README.md for the layouts):
 *   - user_version = number of the last applied migration (sql/NNN_*.sql).
 *   - every multi-row write runs inside a SAVEPOINT, so a single call is atomic even outside
 *     tseg_store_begin / tseg_store_commit.
 *   - labels.id is dense and 0-based: the label vocabulary index handed to callers.
 *
 * References: SQLite documentation (WAL, PRAGMA user_version, SAVEPOINT).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Statements prepared once per connection, on first use. */
enum {
    STMT_FIND_HASH,
    STMT_FIND_NAME,
    STMT_FIND_EXACT,
    STMT_COLLECTION_INSERT,
    STMT_COLLECTION_SELECT,
    STMT_SHAPE_INSERT,
    STMT_SIGNATURE_INSERT,
    STMT_SEGMENTATION_FIND,
    STMT_SHAPE_FACES,
    STMT_SEGMENTATION_INSERT,
    STMT_SEGMENT_INSERT,
    STMT_LABEL_FIND,
    STMT_LABEL_INSERT,
    STMT_SEGMENTS_OF_SHAPE,
    STMT_SEGMENTATION_LIST,
    STMT_SEGMENT_FACES,
    STMT_BOUNDARY_INSERT,
    STMT_BOUNDARY_OF_SHAPE,
    STMT_BOUNDARY_HAS,
    STMT_COUNT
};

static const char *const stmt_sql[STMT_COUNT] = {
    [STMT_FIND_HASH] = "SELECT id FROM shapes WHERE content_hash = ?1 ORDER BY id LIMIT 1",
    [STMT_FIND_EXACT] = "SELECT id FROM shapes WHERE name = ?1 AND content_hash = ?2",
    [STMT_FIND_NAME] = "SELECT id FROM shapes WHERE name = ?1",
    [STMT_COLLECTION_INSERT] = "INSERT OR IGNORE INTO collections(name, source) VALUES (?1, ?2)",
    [STMT_COLLECTION_SELECT] = "SELECT id FROM collections WHERE name = ?1",
    [STMT_SHAPE_INSERT] =
        "INSERT INTO shapes(collection_id, name, category, source_entry, content_hash, "
        "n_vertices, n_faces, vertices, faces) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
    [STMT_SIGNATURE_INSERT] = "INSERT INTO signatures(shape_id, dims, data) VALUES (?1, ?2, ?3)",
    [STMT_SEGMENTATION_FIND] = "SELECT id FROM segmentations WHERE shape_id = ?1 AND source = ?2",
    [STMT_SHAPE_FACES] = "SELECT n_faces, faces FROM shapes WHERE id = ?1",
    [STMT_SEGMENTATION_INSERT] =
        "INSERT INTO segmentations(shape_id, kind, source, n_segments, adjacency) "
        "VALUES (?1, ?2, ?3, ?4, ?5)",
    [STMT_SEGMENT_INSERT] =
        "INSERT INTO segments(segmentation_id, segment_index, n_faces, faces, label_id, "
        "descriptor) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
    [STMT_LABEL_FIND] = "SELECT id FROM labels WHERE name = ?1",
    [STMT_LABEL_INSERT] =
        "INSERT INTO labels(id, name) VALUES ((SELECT COUNT(*) FROM labels), ?1)",
    [STMT_SEGMENTS_OF_SHAPE] =
        "SELECT s.id, g.id, g.kind, s.segment_index, s.label_id, s.descriptor "
        "FROM segmentations g JOIN segments s ON s.segmentation_id = g.id "
        "WHERE g.shape_id = ?1 AND s.n_faces > 0 ORDER BY g.id, s.segment_index",
    [STMT_SEGMENTATION_LIST] =
        "SELECT id, kind, source, n_segments FROM segmentations WHERE shape_id = ?1 ORDER BY id",
    [STMT_SEGMENT_FACES] =
        "SELECT segment_index, n_faces, faces FROM segments WHERE segmentation_id = ?1",
    [STMT_BOUNDARY_INSERT] =
        "INSERT OR REPLACE INTO boundary_stats(segmentation_id, n_cells, data) VALUES (?1, ?2, ?3)",
    [STMT_BOUNDARY_OF_SHAPE] =
        "SELECT b.n_cells, b.data FROM segmentations g JOIN boundary_stats b "
        "ON b.segmentation_id = g.id WHERE g.shape_id = ?1 AND g.kind = ?2 ORDER BY g.id",
    [STMT_BOUNDARY_HAS] =
        "SELECT 1 FROM segmentations g JOIN boundary_stats b ON b.segmentation_id = g.id "
        "WHERE g.shape_id = ?1 AND g.source = ?2 AND b.n_cells = ?3",
};

struct tseg_store {
    sqlite3 *db;
    char *path;
    sqlite3_stmt *stmts[STMT_COUNT];
    int savepoint_depth;
    /* Face pairs sharing an edge of the shape last given a segmentation (a shape has ~11),
       so the edge sort runs once per shape. Dropped on every rollback: rowids are reused. */
    int64_t pairs_shape_id;
    int32_t pairs_n_faces;
    int64_t n_face_pairs;
    int32_t *face_pairs; /* [2*n_face_pairs] */
};

static void drop_pair_cache(tseg_store *store)
{
    tseg_free(store->face_pairs);
    store->face_pairs = NULL;
    store->n_face_pairs = 0;
    store->pairs_shape_id = 0;
    store->pairs_n_faces = 0;
}

/* ---------------------------------------------------------------- process-wide setup */

/* SQLite's error log would otherwise be silent already, but make "never prints" explicit:
   every logged message is dropped here (errors still reach callers through return codes). */
static void sqlite_log_sink(void *user, int code, const char *msg)
{
    (void)user;
    (void)code;
    (void)msg;
}

static pthread_once_t sqlite_setup_once = PTHREAD_ONCE_INIT;

static void sqlite_setup(void)
{
    /* Fails with SQLITE_MISUSE when SQLite was initialised earlier; nothing to do then. */
    (void)sqlite3_config(SQLITE_CONFIG_LOG, sqlite_log_sink, (void *)NULL);
    (void)sqlite3_initialize();
}

/* ---------------------------------------------------------------- error helpers */

static tseg_status db_fail(const tseg_store *store, tseg_error *err, const char *doing)
{
    return tseg_error_set(err, TSEG_DB, "%s: %s: %s", store->path, doing,
                          sqlite3_errmsg(store->db));
}

static tseg_status nomem(tseg_error *err, const char *doing)
{
    return tseg_error_set(err, TSEG_NOMEM, "out of memory while %s", doing);
}

static tseg_status get_stmt(tseg_store *store, int which, sqlite3_stmt **out, tseg_error *err)
{
    if (!store->stmts[which]) {
        int rc = sqlite3_prepare_v3(store->db, stmt_sql[which], -1, SQLITE_PREPARE_PERSISTENT,
                                    &store->stmts[which], NULL);
        if (rc != SQLITE_OK) {
            if (rc == SQLITE_NOMEM) return nomem(err, "preparing a statement");
            return db_fail(store, err, "preparing a statement");
        }
    } else {
        sqlite3_reset(store->stmts[which]);
        sqlite3_clear_bindings(store->stmts[which]);
    }
    *out = store->stmts[which];
    return TSEG_OK;
}

/* Finish with a statement: reset it so it holds no read lock. */
static void done_stmt(sqlite3_stmt *stmt)
{
    if (stmt) sqlite3_reset(stmt);
}

static tseg_status step_fail(tseg_store *store, int rc, tseg_error *err, const char *doing)
{
    if (rc == SQLITE_NOMEM) return nomem(err, doing);
    return db_fail(store, err, doing);
}

static tseg_status exec_sql(tseg_store *store, const char *sql, tseg_error *err,
                            const char *doing)
{
    char *msg = NULL;
    int rc = sqlite3_exec(store->db, sql, NULL, NULL, &msg);
    if (rc != SQLITE_OK) {
        tseg_status st = rc == SQLITE_NOMEM ? TSEG_NOMEM : TSEG_DB;
        tseg_error_set(err, st, "%s: %s: %s", store->path, doing,
                       msg ? msg : sqlite3_errstr(rc));
        sqlite3_free(msg);
        return st;
    }
    return TSEG_OK;
}

/* Savepoints make a single API call atomic inside or outside an outer transaction. */
static tseg_status savepoint_begin(tseg_store *store, tseg_error *err)
{
    tseg_status st = exec_sql(store, "SAVEPOINT tseg_write", err, "starting a write");
    if (st == TSEG_OK) store->savepoint_depth++;
    return st;
}

static tseg_status savepoint_end(tseg_store *store, tseg_status st, tseg_error *err)
{
    store->savepoint_depth--;
    if (st == TSEG_OK) {
        st = exec_sql(store, "RELEASE tseg_write", err, "finishing a write");
        if (st == TSEG_OK) return TSEG_OK;
    }
    /* Undo this call's rows; the outer transaction (if any) stays open and unchanged. */
    drop_pair_cache(store);
    (void)sqlite3_exec(store->db, "ROLLBACK TO tseg_write; RELEASE tseg_write", NULL, NULL, NULL);
    return st;
}

/* ---------------------------------------------------------------- open, migrate, close */

static long migration_number(const char *name)
{
    long n = 0;
    int digits = 0;
    for (const char *p = name; *p >= '0' && *p <= '9'; p++, digits++) n = n * 10 + (*p - '0');
    return digits ? n : -1;
}

static tseg_status read_user_version(tseg_store *store, long *out, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    int rc = sqlite3_prepare_v2(store->db, "PRAGMA user_version", -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "reading the schema version");
    rc = sqlite3_step(stmt);
    if (rc != SQLITE_ROW) {
        tseg_status st = step_fail(store, rc, err, "reading the schema version");
        sqlite3_finalize(stmt);
        return st;
    }
    *out = (long)sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    return TSEG_OK;
}

static tseg_status count_tables(tseg_store *store, long *out, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    int rc = sqlite3_prepare_v2(store->db,
                                "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'", -1,
                                &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "reading the schema");
    rc = sqlite3_step(stmt);
    if (rc != SQLITE_ROW) {
        tseg_status st = step_fail(store, rc, err, "reading the schema");
        sqlite3_finalize(stmt);
        return st;
    }
    *out = (long)sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    return TSEG_OK;
}

static long latest_migration(void)
{
    long latest = 0;
    for (int i = 0; i < tseg_sql_n_files; i++) {
        long n = migration_number(tseg_sql_files[i].name);
        if (n > latest) latest = n;
    }
    return latest;
}

/* Does PRAGMA foreign_key_check report any violation? */
static tseg_status check_foreign_keys(tseg_store *store, tseg_error *err, const char *doing)
{
    sqlite3_stmt *stmt = NULL;
    int rc = sqlite3_prepare_v2(store->db, "PRAGMA foreign_key_check", -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, doing);
    rc = sqlite3_step(stmt);
    tseg_status st = TSEG_OK;
    if (rc == SQLITE_ROW)
        st = tseg_error_set(err, TSEG_DB, "%s: %s: foreign key violation in table %s",
                            store->path, doing, (const char *)sqlite3_column_text(stmt, 0));
    else if (rc != SQLITE_DONE)
        st = step_fail(store, rc, err, doing);
    sqlite3_finalize(stmt);
    return st;
}

/*
 * Apply every migration numbered above the current user_version, each in its own
 * transaction together with the version bump, so an interrupted upgrade resumes cleanly.
 * Foreign keys are off while a migration runs (a table rebuild drops and renames tables,
 * which must not cascade) and are checked before its commit.
 */
static tseg_status migrate(tseg_store *store, long version, tseg_error *err)
{
    tseg_status st = exec_sql(store, "PRAGMA foreign_keys = OFF", err, "preparing migrations");
    if (st != TSEG_OK) return st;
    for (int i = 0; i < tseg_sql_n_files && st == TSEG_OK; i++) {
        long n = migration_number(tseg_sql_files[i].name);
        if (n <= version) continue;
        char doing[160];
        snprintf(doing, sizeof doing, "applying migration %s", tseg_sql_files[i].name);
        st = exec_sql(store, "BEGIN IMMEDIATE", err, doing);
        if (st != TSEG_OK) break;
        /* Re-check under the write lock: another process may have migrated meanwhile. */
        long now = 0;
        st = read_user_version(store, &now, err);
        if (st == TSEG_OK && now < n) {
            st = exec_sql(store, tseg_sql_files[i].text, err, doing);
            if (st == TSEG_OK) st = check_foreign_keys(store, err, doing);
            if (st == TSEG_OK) {
                char bump[64];
                snprintf(bump, sizeof bump, "PRAGMA user_version = %ld", n);
                st = exec_sql(store, bump, err, doing);
            }
        }
        if (st == TSEG_OK) st = exec_sql(store, "COMMIT", err, doing);
        if (st != TSEG_OK) (void)sqlite3_exec(store->db, "ROLLBACK", NULL, NULL, NULL);
    }
    tseg_status on = exec_sql(store, "PRAGMA foreign_keys = ON", err, "finishing migrations");
    return st != TSEG_OK ? st : on;
}

tseg_status tseg_store_open(const char *path, int create, tseg_store **out_store,
                            tseg_error *err)
{
    tseg_status st = TSEG_OK;
    tseg_store *store = NULL;
    if (!path || !out_store) return tseg_error_set(err, TSEG_INVAL, "tseg_store_open: NULL path");
    *out_store = NULL;
    pthread_once(&sqlite_setup_once, sqlite_setup);

    store = tseg_calloc(1, sizeof *store);
    if (!store) return nomem(err, "opening a database");
    store->path = tseg_strdup(path);
    if (!store->path) {
        st = nomem(err, "opening a database");
        goto fail;
    }
    int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0);
    int rc = sqlite3_open_v2(path, &store->db, flags, NULL);
    if (rc != SQLITE_OK) {
        if (!store->db) {
            st = nomem(err, "opening a database");
        } else {
            st = tseg_error_set(err, rc == SQLITE_CANTOPEN ? TSEG_IO : TSEG_DB,
                                "%s: cannot open the database: %s", path,
                                sqlite3_errmsg(store->db));
        }
        goto fail;
    }
    sqlite3_extended_result_codes(store->db, 1);
    sqlite3_busy_timeout(store->db, 30000);

    long version = 0, tables = 0;
    st = read_user_version(store, &version, err);
    if (st != TSEG_OK) goto fail;
    st = count_tables(store, &tables, err);
    if (st != TSEG_OK) goto fail;
    long latest = latest_migration();
    if (version == 0 && tables > 0) {
        st = tseg_error_set(err, TSEG_DB, "%s: not a transeg database (it has %ld tables "
                            "but no transeg schema version)", path, tables);
        goto fail;
    }
    if (version > latest) {
        st = tseg_error_set(err, TSEG_DB, "%s: schema version %ld is newer than this transeg "
                            "knows (%ld)", path, version, latest);
        goto fail;
    }
    if (version < latest) {
        if (!create) {
            st = tseg_error_set(err, TSEG_DB, version == 0
                                ? "%s: not a transeg database (empty; create it with "
                                  "'transeg ingest')"
                                : "%s: schema version %ld is older than %ld; run "
                                  "'transeg ingest' on it to upgrade",
                                path, version, latest);
            goto fail;
        }
    }
    /* WAL: readers (query, bench) proceed while an ingest writes. NORMAL sync is safe in WAL
       mode against process crashes: a kill never loses a committed shape. */
    st = exec_sql(store, "PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL; "
                         "PRAGMA foreign_keys = ON",
                  err, "configuring the connection");
    if (st != TSEG_OK) goto fail;
    if (version < latest) {
        st = migrate(store, version, err);
        if (st != TSEG_OK) goto fail;
    }
    *out_store = store;
    return TSEG_OK;

fail:
    tseg_store_close(store);
    return st;
}

void tseg_store_close(tseg_store *store)
{
    if (!store) return;
    for (int i = 0; i < STMT_COUNT; i++) sqlite3_finalize(store->stmts[i]);
    drop_pair_cache(store);
    if (store->db) {
        if (!sqlite3_get_autocommit(store->db))
            (void)sqlite3_exec(store->db, "ROLLBACK", NULL, NULL, NULL);
        sqlite3_close_v2(store->db);
    }
    tseg_free(store->path);
    tseg_free(store);
}

const char *tseg_store_path(const tseg_store *store)
{
    return store ? store->path : NULL;
}

tseg_status tseg_store_begin(tseg_store *store, tseg_error *err)
{
    /* IMMEDIATE: take the write lock now, so a busy database fails here and not halfway. */
    return exec_sql(store, "BEGIN IMMEDIATE", err, "starting a transaction");
}

tseg_status tseg_store_commit(tseg_store *store, tseg_error *err)
{
    tseg_status st = exec_sql(store, "COMMIT", err, "committing a transaction");
    if (st != TSEG_OK) tseg_store_rollback(store);
    return st;
}

void tseg_store_rollback(tseg_store *store)
{
    if (store) drop_pair_cache(store);
    if (store && store->db && !sqlite3_get_autocommit(store->db))
        (void)sqlite3_exec(store->db, "ROLLBACK", NULL, NULL, NULL);
}

/* ---------------------------------------------------------------- small lookups */

/* Run a one-column id query with one bound text or int64; TSEG_NOTFOUND without a row. */
static tseg_status select_id(tseg_store *store, sqlite3_stmt *stmt, int64_t *out_id,
                             tseg_error *err, const char *doing)
{
    int rc = sqlite3_step(stmt);
    tseg_status st = TSEG_OK;
    if (rc == SQLITE_ROW) {
        if (out_id) *out_id = sqlite3_column_int64(stmt, 0);
    } else if (rc == SQLITE_DONE) {
        st = TSEG_NOTFOUND;
    } else {
        st = step_fail(store, rc, err, doing);
    }
    done_stmt(stmt);
    return st;
}

tseg_status tseg_store_collection(tseg_store *store, const char *name, const char *source,
                                  int64_t *out_collection_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    if (!name || !*name)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_collection: empty name");
    tseg_status st = get_stmt(store, STMT_COLLECTION_INSERT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    if (source)
        sqlite3_bind_text(stmt, 2, source, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(stmt);
    done_stmt(stmt);
    if (rc != SQLITE_DONE) return step_fail(store, rc, err, "storing a collection");
    st = get_stmt(store, STMT_COLLECTION_SELECT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    st = select_id(store, stmt, out_collection_id, err, "looking up a collection");
    if (st == TSEG_NOTFOUND)
        st = tseg_error_set(err, TSEG_DB, "%s: collection '%s' vanished after insert",
                            store->path, name);
    return st;
}

tseg_status tseg_store_find_shape_by_hash(tseg_store *store, uint64_t content_hash,
                                          int64_t *out_shape_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = get_stmt(store, STMT_FIND_HASH, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_int64(stmt, 1, (sqlite3_int64)content_hash);
    st = select_id(store, stmt, out_shape_id, err, "looking up a shape by content hash");
    if (st == TSEG_NOTFOUND)
        tseg_error_set(err, TSEG_NOTFOUND, "no shape with content hash %016llx",
                       (unsigned long long)content_hash);
    return st;
}

tseg_status tseg_store_find_shape_by_name(tseg_store *store, const char *name,
                                          int64_t *out_shape_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    if (!name) return tseg_error_set(err, TSEG_INVAL, "tseg_store_find_shape_by_name: NULL");
    tseg_status st = get_stmt(store, STMT_FIND_NAME, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    st = select_id(store, stmt, out_shape_id, err, "looking up a shape by name");
    if (st == TSEG_NOTFOUND) tseg_error_set(err, TSEG_NOTFOUND, "no shape named '%s'", name);
    return st;
}

tseg_status tseg_store_find_shape(tseg_store *store, const char *name, uint64_t content_hash,
                                  int64_t *out_shape_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    if (!name) return tseg_error_set(err, TSEG_INVAL, "tseg_store_find_shape: NULL name");
    tseg_status st = get_stmt(store, STMT_FIND_EXACT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(stmt, 2, (sqlite3_int64)content_hash);
    st = select_id(store, stmt, out_shape_id, err, "looking up a shape");
    if (st == TSEG_NOTFOUND)
        tseg_error_set(err, TSEG_NOTFOUND, "no shape named '%s' with content hash %016llx",
                       name, (unsigned long long)content_hash);
    return st;
}

/* ---------------------------------------------------------------- inserting shapes */

/* Bind an array as a little-endian BLOB (SQLite copies it: SQLITE_TRANSIENT would copy
   twice, so we hand over our buffer with sqlite3_free-compatible ownership instead). */
static int bind_f64_blob(sqlite3_stmt *stmt, int col, const double *values, size_t count)
{
    if (count == 0) return sqlite3_bind_zeroblob(stmt, col, 0);
    unsigned char *buf = sqlite3_malloc64((sqlite3_uint64)(count * sizeof(double)));
    if (!buf) return SQLITE_NOMEM;
    tseg_blob_put_f64(buf, values, count);
    return sqlite3_bind_blob64(stmt, col, buf, (sqlite3_uint64)(count * sizeof(double)),
                               sqlite3_free);
}

static int bind_i32_blob(sqlite3_stmt *stmt, int col, const int32_t *values, size_t count)
{
    if (count == 0) return sqlite3_bind_zeroblob(stmt, col, 0);
    unsigned char *buf = sqlite3_malloc64((sqlite3_uint64)(count * sizeof(int32_t)));
    if (!buf) return SQLITE_NOMEM;
    tseg_blob_put_i32(buf, values, count);
    return sqlite3_bind_blob64(stmt, col, buf, (sqlite3_uint64)(count * sizeof(int32_t)),
                               sqlite3_free);
}

static tseg_status bind_ok(tseg_store *store, int rc, tseg_error *err, const char *doing)
{
    if (rc == SQLITE_OK) return TSEG_OK;
    return step_fail(store, rc, err, doing);
}

static tseg_status insert_shape_rows(tseg_store *store, const tseg_shape_info *info,
                                     const tseg_mesh *mesh, const double *signature,
                                     int32_t n_signature, int64_t *out_shape_id,
                                     tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    char doing[160];
    snprintf(doing, sizeof doing, "storing shape '%s'", info->name);
    tseg_status st = get_stmt(store, STMT_SHAPE_INSERT, &stmt, err);
    if (st != TSEG_OK) return st;
    int rc = sqlite3_bind_int64(stmt, 1, info->collection_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(stmt, 2, info->name, -1, SQLITE_TRANSIENT);
    if (rc == SQLITE_OK && info->category && info->category[0])
        rc = sqlite3_bind_text(stmt, 3, info->category, -1, SQLITE_TRANSIENT);
    if (rc == SQLITE_OK && info->source_entry)
        rc = sqlite3_bind_text(stmt, 4, info->source_entry, -1, SQLITE_TRANSIENT);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(stmt, 5, (sqlite3_int64)info->content_hash);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 6, mesh->n_vertices);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 7, mesh->n_faces);
    if (rc == SQLITE_OK)
        rc = bind_f64_blob(stmt, 8, mesh->vertices, (size_t)mesh->n_vertices * 3);
    if (rc == SQLITE_OK) rc = bind_i32_blob(stmt, 9, mesh->faces, (size_t)mesh->n_faces * 3);
    st = bind_ok(store, rc, err, doing);
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc != SQLITE_DONE) st = step_fail(store, rc, err, doing);
    }
    done_stmt(stmt);
    if (st != TSEG_OK) return st;
    int64_t shape_id = sqlite3_last_insert_rowid(store->db);

    st = get_stmt(store, STMT_SIGNATURE_INSERT, &stmt, err);
    if (st != TSEG_OK) return st;
    rc = sqlite3_bind_int64(stmt, 1, shape_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, n_signature);
    if (rc == SQLITE_OK) rc = bind_f64_blob(stmt, 3, signature, (size_t)n_signature);
    st = bind_ok(store, rc, err, doing);
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc != SQLITE_DONE) st = step_fail(store, rc, err, doing);
    }
    done_stmt(stmt);
    if (st == TSEG_OK && out_shape_id) *out_shape_id = shape_id;
    return st;
}

tseg_status tseg_store_insert_shape(tseg_store *store, const tseg_shape_info *info,
                                    const tseg_mesh *mesh, const double *signature,
                                    int32_t n_signature, int64_t *out_shape_id, tseg_error *err)
{
    if (!store || !info || !info->name || !info->name[0] || !mesh || !signature ||
        n_signature <= 0)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_insert_shape: missing argument");
    if (mesh->n_vertices <= 0 || mesh->n_faces <= 0 || !mesh->vertices || !mesh->faces)
        return tseg_error_set(err, TSEG_INVAL, "shape '%s': empty mesh", info->name);
    tseg_status st = savepoint_begin(store, err);
    if (st != TSEG_OK) return st;
    st = insert_shape_rows(store, info, mesh, signature, n_signature, out_shape_id, err);
    return savepoint_end(store, st, err);
}

/* ---------------------------------------------------------------- inserting segmentations */

typedef struct edge_item {
    int32_t lo, hi, face;
} edge_item;

static int compare_edges(const void *a, const void *b)
{
    const edge_item *x = a, *y = b;
    if (x->lo != y->lo) return x->lo < y->lo ? -1 : 1;
    if (x->hi != y->hi) return x->hi < y->hi ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

static int compare_pairs(const void *a, const void *b)
{
    const int32_t *x = a, *y = b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return (x[1] > y[1]) - (x[1] < y[1]);
}

/*
 * Pairs of faces that share a mesh edge (both edge vertices; every pair of faces around a
 * non-manifold edge), from faces [n_faces*3]. out_pairs [2*n], owned by the caller.
 */
static tseg_status face_adjacency(const int32_t *faces, int32_t n_faces, int32_t **out_pairs,
                                  int64_t *out_n)
{
    tseg_status st = TSEG_OK;
    size_t n_edges = (size_t)n_faces * 3;
    edge_item *edges = tseg_malloc_array(n_edges, sizeof *edges);
    tseg_vec pairs;
    tseg_vec_init(&pairs, 2 * sizeof(int32_t));
    *out_pairs = NULL;
    *out_n = 0;
    if (!edges) return TSEG_NOMEM;
    for (int32_t f = 0; f < n_faces; f++) {
        for (int e = 0; e < 3; e++) {
            int32_t a = faces[3 * f + e], b = faces[3 * f + (e + 1) % 3];
            edge_item *it = &edges[3 * (size_t)f + (size_t)e];
            it->lo = a < b ? a : b;
            it->hi = a < b ? b : a;
            it->face = f;
        }
    }
    qsort(edges, n_edges, sizeof *edges, compare_edges);
    st = tseg_vec_reserve(&pairs, n_edges / 2 + 1);
    for (size_t i = 0; i < n_edges && st == TSEG_OK;) {
        size_t j = i + 1;
        while (j < n_edges && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) j++;
        for (size_t p = i; p < j && st == TSEG_OK; p++)
            for (size_t q = p + 1; q < j && st == TSEG_OK; q++) {
                if (edges[p].face == edges[q].face) continue;
                int32_t pair[2] = {edges[p].face, edges[q].face};
                st = tseg_vec_push(&pairs, pair);
            }
        i = j;
    }
    tseg_free(edges);
    if (st != TSEG_OK) {
        tseg_vec_free(&pairs);
        return st;
    }
    *out_n = (int64_t)pairs.size;
    *out_pairs = pairs.size ? tseg_vec_release(&pairs) : NULL;
    tseg_vec_free(&pairs);
    return TSEG_OK;
}

/*
 * Pairs (a < b) of segments that share a mesh edge, sorted and unique, from the face pairs.
 * out_pairs [2*n_pairs], owned by the caller.
 */
static tseg_status segment_adjacency(const int32_t *face_pairs, int64_t n_face_pairs,
                                     const int32_t *face_segment, int32_t **out_pairs,
                                     int32_t *out_n_pairs)
{
    tseg_vec pairs;
    tseg_vec_init(&pairs, 2 * sizeof(int32_t));
    *out_pairs = NULL;
    *out_n_pairs = 0;
    for (int64_t i = 0; i < n_face_pairs; i++) {
        int32_t sa = face_segment[face_pairs[2 * i]], sb = face_segment[face_pairs[2 * i + 1]];
        if (sa == sb) continue;
        int32_t pair[2] = {sa < sb ? sa : sb, sa < sb ? sb : sa};
        /* cheap de-duplication of runs before the final sort */
        if (pairs.size) {
            const int32_t *last = (const int32_t *)pairs.data + 2 * (pairs.size - 1);
            if (last[0] == pair[0] && last[1] == pair[1]) continue;
        }
        if (tseg_vec_push(&pairs, pair) != TSEG_OK) {
            tseg_vec_free(&pairs);
            return TSEG_NOMEM;
        }
    }
    int32_t *p = pairs.data;
    size_t n = pairs.size, kept = 0;
    if (n) qsort(p, n, 2 * sizeof(int32_t), compare_pairs);
    for (size_t i = 0; i < n; i++) {
        if (kept && p[2 * kept - 2] == p[2 * i] && p[2 * kept - 1] == p[2 * i + 1]) continue;
        p[2 * kept] = p[2 * i];
        p[2 * kept + 1] = p[2 * i + 1];
        kept++;
    }
    *out_n_pairs = (int32_t)kept;
    *out_pairs = tseg_vec_release(&pairs);
    return TSEG_OK;
}

/* Read a shape's face count and faces [n_faces*3] (owned) from its row. */
static tseg_status load_shape_faces(tseg_store *store, int64_t shape_id, int32_t *out_n_faces,
                                    int32_t **out_faces, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = get_stmt(store, STMT_SHAPE_FACES, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_int64(stmt, 1, shape_id);
    int rc = sqlite3_step(stmt);
    if (rc == SQLITE_DONE) {
        done_stmt(stmt);
        return tseg_error_set(err, TSEG_NOTFOUND, "%s: no shape with id %lld", store->path,
                              (long long)shape_id);
    }
    if (rc != SQLITE_ROW) {
        st = step_fail(store, rc, err, "reading a shape's faces");
        done_stmt(stmt);
        return st;
    }
    int32_t n_faces = sqlite3_column_int(stmt, 0);
    const void *blob = sqlite3_column_blob(stmt, 1);
    size_t bytes = (size_t)sqlite3_column_bytes(stmt, 1);
    if (n_faces <= 0 || bytes != (size_t)n_faces * 3 * sizeof(int32_t) || !blob) {
        done_stmt(stmt);
        return tseg_error_set(err, TSEG_DB, "%s: shape %lld: faces BLOB has %zu bytes for %d "
                              "faces", store->path, (long long)shape_id, bytes, n_faces);
    }
    int32_t *faces = tseg_malloc_array((size_t)n_faces * 3, sizeof(int32_t));
    if (!faces) {
        done_stmt(stmt);
        return nomem(err, "reading a shape's faces");
    }
    tseg_blob_get_i32(faces, blob, (size_t)n_faces * 3);
    done_stmt(stmt);
    *out_n_faces = n_faces;
    *out_faces = faces;
    return TSEG_OK;
}

/* Get or create the dense 0-based id of a label name. */
static tseg_status label_id(tseg_store *store, const char *name, int64_t *out_id,
                            tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = get_stmt(store, STMT_LABEL_FIND, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    st = select_id(store, stmt, out_id, err, "looking up a label");
    if (st != TSEG_NOTFOUND) return st;
    st = get_stmt(store, STMT_LABEL_INSERT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(stmt);
    done_stmt(stmt);
    if (rc != SQLITE_DONE) return step_fail(store, rc, err, "storing a label");
    *out_id = sqlite3_last_insert_rowid(store->db);
    return TSEG_OK;
}

static tseg_status find_segmentation(tseg_store *store, int64_t shape_id, const char *source,
                                     int64_t *out_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = get_stmt(store, STMT_SEGMENTATION_FIND, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_int64(stmt, 1, shape_id);
    sqlite3_bind_text(stmt, 2, source, -1, SQLITE_TRANSIENT);
    return select_id(store, stmt, out_id, err, "looking up a segmentation");
}

static tseg_status insert_segmentation_rows(tseg_store *store, int64_t shape_id,
                                            tseg_segmentation_kind kind, const char *source,
                                            int32_t n_faces, const int32_t *face_segment,
                                            int32_t n_segments, const double *descriptors,
                                            const char *const *segment_labels,
                                            int64_t *out_id, tseg_error *err)
{
    tseg_status st = TSEG_OK;
    int32_t *shape_faces = NULL, *pairs = NULL, *order = NULL, *start = NULL;
    int32_t shape_n_faces = 0, n_pairs = 0;
    sqlite3_stmt *stmt = NULL;
    char doing[320];
    snprintf(doing, sizeof doing, "storing segmentation '%s' of shape %lld", source,
             (long long)shape_id);

    if (store->face_pairs == NULL || store->pairs_shape_id != shape_id) {
        drop_pair_cache(store);
        st = load_shape_faces(store, shape_id, &shape_n_faces, &shape_faces, err);
        if (st != TSEG_OK) goto done;
        st = face_adjacency(shape_faces, shape_n_faces, &store->face_pairs,
                            &store->n_face_pairs);
        if (st != TSEG_OK) {
            st = nomem(err, doing);
            goto done;
        }
        if (!store->face_pairs) {
            /* no shared edge at all: keep a 1-element sentinel so the cache is valid */
            store->face_pairs = tseg_calloc(2, sizeof(int32_t));
            if (!store->face_pairs) {
                st = nomem(err, doing);
                goto done;
            }
        }
        store->pairs_shape_id = shape_id;
        store->pairs_n_faces = shape_n_faces;
    }
    shape_n_faces = store->pairs_n_faces;
    if (shape_n_faces != n_faces) {
        st = tseg_error_set(err, TSEG_INVAL, "segmentation '%s' has %d faces, shape %lld has %d",
                            source, n_faces, (long long)shape_id, shape_n_faces);
        goto done;
    }
    for (int32_t f = 0; f < n_faces; f++) {
        if (face_segment[f] < 0 || face_segment[f] >= n_segments) {
            st = tseg_error_set(err, TSEG_INVAL, "segmentation '%s': face %d has segment %d, "
                                "outside 0..%d", source, f, face_segment[f], n_segments - 1);
            goto done;
        }
    }
    st = segment_adjacency(store->face_pairs, store->n_face_pairs, face_segment, &pairs,
                           &n_pairs);
    if (st != TSEG_OK) {
        st = nomem(err, doing);
        goto done;
    }
    /* Counting sort of faces by segment: faces of segment s are order[start[s]..start[s+1]),
       ascending because faces are visited in order. */
    order = tseg_malloc_array((size_t)n_faces, sizeof *order);
    start = tseg_calloc((size_t)n_segments + 1, sizeof *start);
    if (!order || !start) {
        st = nomem(err, doing);
        goto done;
    }
    for (int32_t f = 0; f < n_faces; f++) start[face_segment[f] + 1]++;
    for (int32_t s = 0; s < n_segments; s++) start[s + 1] += start[s];
    {
        int32_t *fill = tseg_malloc_array((size_t)n_segments, sizeof *fill);
        if (!fill) {
            st = nomem(err, doing);
            goto done;
        }
        memcpy(fill, start, (size_t)n_segments * sizeof *fill);
        for (int32_t f = 0; f < n_faces; f++) order[fill[face_segment[f]]++] = f;
        tseg_free(fill);
    }

    st = get_stmt(store, STMT_SEGMENTATION_INSERT, &stmt, err);
    if (st != TSEG_OK) goto done;
    int rc = sqlite3_bind_int64(stmt, 1, shape_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, (int)kind);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(stmt, 3, source, -1, SQLITE_TRANSIENT);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 4, n_segments);
    if (rc == SQLITE_OK) rc = bind_i32_blob(stmt, 5, pairs, (size_t)n_pairs * 2);
    st = bind_ok(store, rc, err, doing);
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc != SQLITE_DONE) st = step_fail(store, rc, err, doing);
    }
    done_stmt(stmt);
    if (st != TSEG_OK) goto done;
    int64_t segmentation_id = sqlite3_last_insert_rowid(store->db);

    for (int32_t s = 0; s < n_segments; s++) {
        int64_t lid = -1;
        if (segment_labels && segment_labels[s]) {
            st = label_id(store, segment_labels[s], &lid, err);
            if (st != TSEG_OK) goto done;
        }
        st = get_stmt(store, STMT_SEGMENT_INSERT, &stmt, err);
        if (st != TSEG_OK) goto done;
        int32_t count = start[s + 1] - start[s];
        rc = sqlite3_bind_int64(stmt, 1, segmentation_id);
        if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, s);
        if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 3, count);
        if (rc == SQLITE_OK) rc = bind_i32_blob(stmt, 4, order + start[s], (size_t)count);
        if (rc == SQLITE_OK && lid >= 0) rc = sqlite3_bind_int64(stmt, 5, lid);
        if (rc == SQLITE_OK)
            rc = bind_f64_blob(stmt, 6, descriptors + (size_t)s * TSEG_INDEX_DESCRIPTOR_DIMS,
                               TSEG_INDEX_DESCRIPTOR_DIMS);
        st = bind_ok(store, rc, err, doing);
        if (st == TSEG_OK) {
            rc = sqlite3_step(stmt);
            if (rc != SQLITE_DONE) st = step_fail(store, rc, err, doing);
        }
        done_stmt(stmt);
        if (st != TSEG_OK) goto done;
    }
    if (out_id) *out_id = segmentation_id;

done:
    tseg_free(shape_faces);
    tseg_free(pairs);
    tseg_free(order);
    tseg_free(start);
    return st;
}

tseg_status tseg_store_insert_segmentation(tseg_store *store, int64_t shape_id,
                                           tseg_segmentation_kind kind, const char *source,
                                           int32_t n_faces, const int32_t *face_segment,
                                           int32_t n_segments, const double *descriptors,
                                           const char *const *segment_labels,
                                           int64_t *out_segmentation_id, tseg_error *err)
{
    if (!store || !source || !source[0] || !face_segment || !descriptors || n_faces <= 0 ||
        n_segments <= 0)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_insert_segmentation: missing "
                              "argument");
    if (kind != TSEG_SEGMENTATION_HUMAN && kind != TSEG_SEGMENTATION_LABELS)
        return tseg_error_set(err, TSEG_INVAL, "segmentation '%s': unknown kind %d", source,
                              (int)kind);
    tseg_status st = savepoint_begin(store, err);
    if (st != TSEG_OK) return st;
    int64_t existing = 0;
    st = find_segmentation(store, shape_id, source, &existing, err);
    if (st == TSEG_OK) {
        if (out_segmentation_id) *out_segmentation_id = existing;
    } else if (st == TSEG_NOTFOUND) {
        st = insert_segmentation_rows(store, shape_id, kind, source, n_faces, face_segment,
                                      n_segments, descriptors, segment_labels,
                                      out_segmentation_id, err);
    }
    return savepoint_end(store, st, err);
}

tseg_status tseg_store_has_segmentation(tseg_store *store, int64_t shape_id, const char *source,
                                        int *out_exists, tseg_error *err)
{
    if (!source) return tseg_error_set(err, TSEG_INVAL, "tseg_store_has_segmentation: NULL");
    tseg_status st = find_segmentation(store, shape_id, source, NULL, err);
    if (st == TSEG_OK || st == TSEG_NOTFOUND) {
        *out_exists = st == TSEG_OK;
        return TSEG_OK;
    }
    return st;
}

/* ---------------------------------------------------------------- reading */

static char *dup_column_text(sqlite3_stmt *stmt, int col, int *failed)
{
    const unsigned char *text = sqlite3_column_text(stmt, col);
    if (!text) return NULL;
    char *copy = tseg_strdup((const char *)text);
    if (!copy) *failed = 1;
    return copy;
}

void tseg_shape_list_free(tseg_shape_list *list)
{
    if (!list) return;
    for (int64_t i = 0; i < list->n && list->shapes; i++) {
        tseg_free((char *)list->shapes[i].name);
        tseg_free((char *)list->shapes[i].category);
        tseg_free((char *)list->shapes[i].source_entry);
    }
    tseg_free(list->shapes);
    list->shapes = NULL;
    list->n = 0;
}

tseg_status tseg_store_list_shapes(tseg_store *store, tseg_shape_list *out_list,
                                   tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = TSEG_OK;
    tseg_vec shapes;
    tseg_vec_init(&shapes, sizeof(tseg_shape_info));
    out_list->n = 0;
    out_list->shapes = NULL;
    int rc = sqlite3_prepare_v2(store->db,
                                "SELECT id, collection_id, name, category, source_entry, "
                                "content_hash, n_vertices, n_faces FROM shapes ORDER BY id",
                                -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "listing shapes");
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tseg_shape_info info;
        int failed = 0;
        memset(&info, 0, sizeof info);
        info.id = sqlite3_column_int64(stmt, 0);
        info.collection_id = sqlite3_column_int64(stmt, 1);
        info.name = dup_column_text(stmt, 2, &failed);
        info.category = dup_column_text(stmt, 3, &failed);
        info.source_entry = dup_column_text(stmt, 4, &failed);
        info.content_hash = (uint64_t)sqlite3_column_int64(stmt, 5);
        info.n_vertices = sqlite3_column_int(stmt, 6);
        info.n_faces = sqlite3_column_int(stmt, 7);
        if (failed || tseg_vec_push(&shapes, &info) != TSEG_OK) {
            tseg_free((char *)info.name);
            tseg_free((char *)info.category);
            tseg_free((char *)info.source_entry);
            st = nomem(err, "listing shapes");
            break;
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE) st = step_fail(store, rc, err, "listing shapes");
    sqlite3_finalize(stmt);
    out_list->n = (int64_t)shapes.size;
    out_list->shapes = shapes.data;
    if (st != TSEG_OK) tseg_shape_list_free(out_list);
    return st;
}

tseg_status tseg_store_load_mesh(tseg_store *store, int64_t shape_id, tseg_mesh *out_mesh,
                                 tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = TSEG_OK;
    memset(out_mesh, 0, sizeof *out_mesh);
    int rc = sqlite3_prepare_v2(store->db,
                                "SELECT n_vertices, n_faces, vertices, faces FROM shapes "
                                "WHERE id = ?1", -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "loading a mesh");
    sqlite3_bind_int64(stmt, 1, shape_id);
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_DONE) {
        st = tseg_error_set(err, TSEG_NOTFOUND, "%s: no shape with id %lld", store->path,
                            (long long)shape_id);
        goto done;
    }
    if (rc != SQLITE_ROW) {
        st = step_fail(store, rc, err, "loading a mesh");
        goto done;
    }
    int32_t nv = sqlite3_column_int(stmt, 0), nf = sqlite3_column_int(stmt, 1);
    const void *vblob = sqlite3_column_blob(stmt, 2);
    size_t vbytes = (size_t)sqlite3_column_bytes(stmt, 2);
    const void *fblob = sqlite3_column_blob(stmt, 3);
    size_t fbytes = (size_t)sqlite3_column_bytes(stmt, 3);
    if (nv <= 0 || nf <= 0 || !vblob || !fblob || vbytes != (size_t)nv * 3 * sizeof(double) ||
        fbytes != (size_t)nf * 3 * sizeof(int32_t)) {
        st = tseg_error_set(err, TSEG_DB, "%s: shape %lld: mesh BLOBs do not match %d vertices "
                            "/ %d faces", store->path, (long long)shape_id, nv, nf);
        goto done;
    }
    out_mesh->vertices = tseg_malloc_array((size_t)nv * 3, sizeof(double));
    out_mesh->faces = tseg_malloc_array((size_t)nf * 3, sizeof(int32_t));
    if (!out_mesh->vertices || !out_mesh->faces) {
        tseg_free(out_mesh->vertices);
        tseg_free(out_mesh->faces);
        memset(out_mesh, 0, sizeof *out_mesh);
        st = nomem(err, "loading a mesh");
        goto done;
    }
    tseg_blob_get_f64(out_mesh->vertices, vblob, (size_t)nv * 3);
    tseg_blob_get_i32(out_mesh->faces, fblob, (size_t)nf * 3);
    out_mesh->n_vertices = nv;
    out_mesh->n_faces = nf;
done:
    sqlite3_finalize(stmt);
    return st;
}

tseg_status tseg_store_signature_dims(tseg_store *store, int32_t *out_dims, int64_t *out_n,
                                     tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    *out_dims = 0;
    *out_n = 0;
    int rc = sqlite3_prepare_v2(store->db, "SELECT MIN(dims), MAX(dims), COUNT(*) FROM "
                                "signatures", -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "reading signature dims");
    tseg_status st = TSEG_OK;
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) {
        int32_t lo = sqlite3_column_int(stmt, 0), hi = sqlite3_column_int(stmt, 1);
        *out_n = sqlite3_column_int64(stmt, 2);
        *out_dims = lo == hi ? lo : -1;
    } else {
        st = step_fail(store, rc, err, "reading signature dims");
    }
    sqlite3_finalize(stmt);
    return st;
}

tseg_status tseg_index_dims_mismatch(tseg_error *err, const char *db_path, int32_t stored_dims,
                                     int32_t dims)
{
    if (stored_dims < 0)
        return tseg_error_set(err, TSEG_DB, "%s: its shape signatures differ in length (written "
                              "by builds with different signature formats): ingest the "
                              "collections into a new database", db_path ? db_path : "database");
    return tseg_error_set(err, TSEG_DB,
                          "%s: its shape signatures have %d dimensions but this build computes "
                          "%d (the signature format changed): ingest the collections into a "
                          "new database", db_path ? db_path : "database", (int)stored_dims,
                          (int)dims);
}

tseg_status tseg_store_require_signature_dims(tseg_store *store, int32_t dims, tseg_error *err)
{
    int32_t stored = 0;
    int64_t n = 0;
    tseg_status st = tseg_store_signature_dims(store, &stored, &n, err);
    if (st != TSEG_OK || n == 0 || stored == dims) return st;
    return tseg_index_dims_mismatch(err, store->path, stored, dims);
}

tseg_status tseg_store_load_signatures(tseg_store *store, int64_t **out_ids,
                                       double **out_signatures, int64_t *out_n,
                                       int32_t *out_dims, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = TSEG_OK;
    tseg_vec ids, values;
    tseg_vec_init(&ids, sizeof(int64_t));
    tseg_vec_init(&values, sizeof(double));
    int32_t dims = 0;
    *out_ids = NULL;
    *out_signatures = NULL;
    *out_n = 0;
    *out_dims = 0;
    int rc = sqlite3_prepare_v2(store->db, "SELECT shape_id, dims, data FROM signatures "
                                "ORDER BY shape_id", -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "loading signatures");
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        int64_t id = sqlite3_column_int64(stmt, 0);
        int32_t d = sqlite3_column_int(stmt, 1);
        const void *blob = sqlite3_column_blob(stmt, 2);
        size_t bytes = (size_t)sqlite3_column_bytes(stmt, 2);
        if (d <= 0 || (dims && d != dims) || !blob || bytes != (size_t)d * sizeof(double)) {
            st = tseg_error_set(err, TSEG_DB, "%s: signature of shape %lld has %d dims / %zu "
                                "bytes (others have %d dims)", store->path, (long long)id, d,
                                bytes, dims);
            break;
        }
        dims = d;
        if (tseg_vec_push(&ids, &id) != TSEG_OK ||
            tseg_vec_reserve(&values, values.size + (size_t)d) != TSEG_OK) {
            st = nomem(err, "loading signatures");
            break;
        }
        tseg_blob_get_f64((double *)values.data + values.size, blob, (size_t)d);
        values.size += (size_t)d;
    }
    if (st == TSEG_OK && rc != SQLITE_DONE) st = step_fail(store, rc, err, "loading signatures");
    sqlite3_finalize(stmt);
    if (st != TSEG_OK) {
        tseg_vec_free(&ids);
        tseg_vec_free(&values);
        return st;
    }
    *out_n = (int64_t)ids.size;
    *out_dims = dims;
    *out_ids = tseg_vec_release(&ids);
    *out_signatures = tseg_vec_release(&values);
    return TSEG_OK;
}

tseg_status tseg_store_list_segmentations(tseg_store *store, int64_t shape_id,
                                          tseg_segmentation_info **out_list, int32_t *out_n,
                                          tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_vec list;
    tseg_vec_init(&list, sizeof(tseg_segmentation_info));
    *out_list = NULL;
    *out_n = 0;
    tseg_status st = get_stmt(store, STMT_SEGMENTATION_LIST, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_int64(stmt, 1, shape_id);
    int rc;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tseg_segmentation_info info;
        memset(&info, 0, sizeof info);
        info.id = sqlite3_column_int64(stmt, 0);
        info.shape_id = shape_id;
        info.kind = (tseg_segmentation_kind)sqlite3_column_int(stmt, 1);
        const unsigned char *source = sqlite3_column_text(stmt, 2);
        snprintf(info.source, sizeof info.source, "%s", source ? (const char *)source : "");
        info.n_segments = sqlite3_column_int(stmt, 3);
        if (tseg_vec_push(&list, &info) != TSEG_OK) {
            st = nomem(err, "listing segmentations");
            break;
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = step_fail(store, rc, err, "listing segmentations");
    done_stmt(stmt);
    if (st != TSEG_OK) {
        tseg_vec_free(&list);
        return st;
    }
    *out_n = (int32_t)list.size;
    *out_list = tseg_vec_release(&list);
    return TSEG_OK;
}

tseg_status tseg_store_load_face_segments(tseg_store *store, int64_t segmentation_id,
                                          int32_t **out_face_segment, int32_t *out_n_faces,
                                          tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = TSEG_OK;
    int32_t *face_segment = NULL;
    int32_t n_faces = 0;
    *out_face_segment = NULL;
    *out_n_faces = 0;
    int rc = sqlite3_prepare_v2(store->db,
                                "SELECT s.n_faces FROM segmentations g JOIN shapes s ON "
                                "s.id = g.shape_id WHERE g.id = ?1", -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "loading a segmentation");
    sqlite3_bind_int64(stmt, 1, segmentation_id);
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) n_faces = sqlite3_column_int(stmt, 0);
    sqlite3_finalize(stmt);
    if (rc == SQLITE_DONE)
        return tseg_error_set(err, TSEG_NOTFOUND, "%s: no segmentation with id %lld",
                              store->path, (long long)segmentation_id);
    if (rc != SQLITE_ROW) return step_fail(store, rc, err, "loading a segmentation");
    if (n_faces <= 0)
        return tseg_error_set(err, TSEG_DB, "%s: segmentation %lld: shape has %d faces",
                              store->path, (long long)segmentation_id, n_faces);
    face_segment = tseg_malloc_array((size_t)n_faces, sizeof *face_segment);
    if (!face_segment) return nomem(err, "loading a segmentation");
    for (int32_t f = 0; f < n_faces; f++) face_segment[f] = -1;

    st = get_stmt(store, STMT_SEGMENT_FACES, &stmt, err);
    if (st != TSEG_OK) goto done;
    sqlite3_bind_int64(stmt, 1, segmentation_id);
    int32_t assigned = 0;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        int32_t index = sqlite3_column_int(stmt, 0), count = sqlite3_column_int(stmt, 1);
        const unsigned char *blob = sqlite3_column_blob(stmt, 2);
        size_t bytes = (size_t)sqlite3_column_bytes(stmt, 2);
        if (count < 0 || bytes != (size_t)count * sizeof(int32_t)) {
            st = tseg_error_set(err, TSEG_DB, "%s: segmentation %lld segment %d: faces BLOB has "
                                "%zu bytes for %d faces", store->path,
                                (long long)segmentation_id, index, bytes, count);
            break;
        }
        for (int32_t i = 0; i < count; i++) {
            int32_t f;
            tseg_blob_get_i32(&f, blob + (size_t)i * sizeof(int32_t), 1);
            if (f < 0 || f >= n_faces || face_segment[f] != -1) {
                st = tseg_error_set(err, TSEG_DB, "%s: segmentation %lld segment %d: face %d "
                                    "out of range or in two segments", store->path,
                                    (long long)segmentation_id, index, f);
                break;
            }
            face_segment[f] = index;
            assigned++;
        }
        if (st != TSEG_OK) break;
    }
    if (st == TSEG_OK && rc != SQLITE_DONE) st = step_fail(store, rc, err, "loading segments");
    done_stmt(stmt);
    if (st == TSEG_OK && assigned != n_faces)
        st = tseg_error_set(err, TSEG_DB, "%s: segmentation %lld covers %d of %d faces",
                            store->path, (long long)segmentation_id, assigned, n_faces);
done:
    if (st != TSEG_OK) {
        tseg_free(face_segment);
        return st;
    }
    *out_face_segment = face_segment;
    *out_n_faces = n_faces;
    return TSEG_OK;
}

/* The whole label vocabulary, label_names[id] (owned strings). */
static tseg_status load_label_names(tseg_store *store, char ***out_names, int32_t *out_n,
                                    tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = TSEG_OK;
    char **names = NULL;
    int32_t n = 0;
    *out_names = NULL;
    *out_n = 0;
    int rc = sqlite3_prepare_v2(store->db, "SELECT COUNT(*), COALESCE(MAX(id), -1) FROM labels",
                                -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "loading labels");
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) {
        n = sqlite3_column_int(stmt, 0);
        if (sqlite3_column_int(stmt, 1) != n - 1)
            st = tseg_error_set(err, TSEG_DB, "%s: label ids are not dense 0..%d", store->path,
                                n - 1);
    } else {
        st = step_fail(store, rc, err, "loading labels");
    }
    sqlite3_finalize(stmt);
    if (st != TSEG_OK || n == 0) return st;
    names = tseg_calloc((size_t)n, sizeof *names);
    if (!names) return nomem(err, "loading labels");
    rc = sqlite3_prepare_v2(store->db, "SELECT id, name FROM labels", -1, &stmt, NULL);
    if (rc != SQLITE_OK) {
        tseg_free(names);
        return step_fail(store, rc, err, "loading labels");
    }
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        int64_t id = sqlite3_column_int64(stmt, 0);
        int failed = 0;
        if (id < 0 || id >= n) continue; /* excluded by the density check above */
        names[id] = dup_column_text(stmt, 1, &failed);
        if (failed) {
            st = nomem(err, "loading labels");
            break;
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE) st = step_fail(store, rc, err, "loading labels");
    sqlite3_finalize(stmt);
    if (st != TSEG_OK) {
        for (int32_t i = 0; i < n; i++) tseg_free(names[i]);
        tseg_free(names);
        return st;
    }
    *out_names = names;
    *out_n = n;
    return TSEG_OK;
}

typedef struct segment_row {
    int64_t segment_id, shape_id, segmentation_id;
    int32_t index, label;
} segment_row;

tseg_status tseg_store_load_segments(tseg_store *store, const int64_t *shape_ids,
                                     int32_t n_shapes, unsigned kind_mask,
                                     tseg_segment_set *out_set, tseg_error *err)
{
    tseg_status st = TSEG_OK;
    tseg_vec rows, values;
    int64_t *all_ids = NULL;
    sqlite3_stmt *stmt = NULL;
    tseg_vec_init(&rows, sizeof(segment_row));
    tseg_vec_init(&values, sizeof(double));
    memset(out_set, 0, sizeof *out_set);
    out_set->dims = TSEG_INDEX_DESCRIPTOR_DIMS;

    if (!shape_ids) {
        /* NULL means every shape of the store. */
        tseg_shape_list list;
        st = tseg_store_list_shapes(store, &list, err);
        if (st != TSEG_OK) return st;
        all_ids = tseg_malloc_array((size_t)(list.n ? list.n : 1), sizeof *all_ids);
        if (!all_ids) {
            tseg_shape_list_free(&list);
            return nomem(err, "loading segments");
        }
        for (int64_t i = 0; i < list.n; i++) all_ids[i] = list.shapes[i].id;
        n_shapes = (int32_t)list.n;
        tseg_shape_list_free(&list);
        shape_ids = all_ids;
    }
    st = load_label_names(store, &out_set->label_names, &out_set->n_labels, err);
    if (st != TSEG_OK) goto done;

    for (int32_t i = 0; i < n_shapes && st == TSEG_OK; i++) {
        st = get_stmt(store, STMT_SEGMENTS_OF_SHAPE, &stmt, err);
        if (st != TSEG_OK) break;
        sqlite3_bind_int64(stmt, 1, shape_ids[i]);
        int rc;
        while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
            int kind = sqlite3_column_int(stmt, 2);
            if (kind_mask && !(kind_mask & (1u << (unsigned)kind))) continue;
            segment_row row;
            row.segment_id = sqlite3_column_int64(stmt, 0);
            row.segmentation_id = sqlite3_column_int64(stmt, 1);
            row.shape_id = shape_ids[i];
            row.index = sqlite3_column_int(stmt, 3);
            row.label = sqlite3_column_type(stmt, 4) == SQLITE_NULL
                            ? -1 : sqlite3_column_int(stmt, 4);
            const void *blob = sqlite3_column_blob(stmt, 5);
            size_t bytes = (size_t)sqlite3_column_bytes(stmt, 5);
            if (!blob || bytes != TSEG_INDEX_DESCRIPTOR_DIMS * sizeof(double) ||
                row.label >= out_set->n_labels) {
                st = tseg_error_set(err, TSEG_DB, "%s: segment %lld: descriptor BLOB has %zu "
                                    "bytes or label %d is unknown", store->path,
                                    (long long)row.segment_id, bytes, row.label);
                break;
            }
            if (tseg_vec_push(&rows, &row) != TSEG_OK ||
                tseg_vec_reserve(&values, values.size + TSEG_INDEX_DESCRIPTOR_DIMS) != TSEG_OK) {
                st = nomem(err, "loading segments");
                break;
            }
            tseg_blob_get_f64((double *)values.data + values.size, blob,
                              TSEG_INDEX_DESCRIPTOR_DIMS);
            values.size += TSEG_INDEX_DESCRIPTOR_DIMS;
        }
        if (st == TSEG_OK && rc != SQLITE_DONE) st = step_fail(store, rc, err, "loading segments");
        done_stmt(stmt);
    }
    if (st != TSEG_OK) goto done;

    size_t n = rows.size, alloc_n = n ? n : 1;
    out_set->n = (int64_t)n;
    out_set->segment_ids = tseg_malloc_array(alloc_n, sizeof(int64_t));
    out_set->shape_ids = tseg_malloc_array(alloc_n, sizeof(int64_t));
    out_set->segmentation_ids = tseg_malloc_array(alloc_n, sizeof(int64_t));
    out_set->segment_index = tseg_malloc_array(alloc_n, sizeof(int32_t));
    out_set->label_ids = tseg_malloc_array(alloc_n, sizeof(int32_t));
    if (!out_set->segment_ids || !out_set->shape_ids || !out_set->segmentation_ids ||
        !out_set->segment_index || !out_set->label_ids) {
        st = nomem(err, "loading segments");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        const segment_row *row = &TSEG_VEC_AT(&rows, segment_row, i);
        out_set->segment_ids[i] = row->segment_id;
        out_set->shape_ids[i] = row->shape_id;
        out_set->segmentation_ids[i] = row->segmentation_id;
        out_set->segment_index[i] = row->index;
        out_set->label_ids[i] = row->label;
    }
    out_set->descriptors = values.data ? tseg_vec_release(&values)
                                       : tseg_calloc(1, sizeof(double));
    if (!out_set->descriptors) st = nomem(err, "loading segments");
done:
    tseg_vec_free(&rows);
    tseg_vec_free(&values);
    tseg_free(all_ids);
    if (st != TSEG_OK) tseg_segment_set_free(out_set);
    return st;
}

tseg_status tseg_store_label_adjacency(tseg_store *store, int64_t exclude_shape_id,
                                       uint8_t **out_adjacent,
                                       int32_t *out_n_labels, tseg_error *err)
{
    tseg_status st = TSEG_OK;
    char **names = NULL;
    int32_t n_labels = 0;
    uint8_t *adjacent = NULL;
    int32_t *segment_label = NULL;
    sqlite3_stmt *groups = NULL, *labels = NULL;
    *out_adjacent = NULL;
    *out_n_labels = 0;

    st = load_label_names(store, &names, &n_labels, err);
    if (st != TSEG_OK) return st;
    for (int32_t i = 0; i < n_labels; i++) tseg_free(names[i]);
    tseg_free(names);
    adjacent = tseg_calloc((size_t)(n_labels ? n_labels : 1) * (size_t)(n_labels ? n_labels : 1),
                           1);
    if (!adjacent) return nomem(err, "computing label adjacency");
    for (int32_t i = 0; i < n_labels; i++) adjacent[(size_t)i * (size_t)n_labels + (size_t)i] = 1;

    int rc = sqlite3_prepare_v2(store->db,
                                "SELECT g.id, g.n_segments, g.adjacency FROM segmentations g "
                                "WHERE g.shape_id != ?1 AND EXISTS (SELECT 1 FROM segments s "
                                "WHERE s.segmentation_id = g.id AND s.label_id IS NOT NULL)",
                                -1, &groups, NULL);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(groups, 1, exclude_shape_id);
    if (rc == SQLITE_OK)
        rc = sqlite3_prepare_v2(store->db, "SELECT segment_index, label_id FROM segments "
                                "WHERE segmentation_id = ?1", -1, &labels, NULL);
    if (rc != SQLITE_OK) {
        st = step_fail(store, rc, err, "computing label adjacency");
        goto done;
    }
    while ((rc = sqlite3_step(groups)) == SQLITE_ROW) {
        int64_t gid = sqlite3_column_int64(groups, 0);
        int32_t n_segments = sqlite3_column_int(groups, 1);
        const unsigned char *blob = sqlite3_column_blob(groups, 2);
        size_t bytes = (size_t)sqlite3_column_bytes(groups, 2);
        if (n_segments <= 0 || bytes % (2 * sizeof(int32_t))) {
            st = tseg_error_set(err, TSEG_DB, "%s: segmentation %lld: adjacency BLOB has %zu "
                                "bytes", store->path, (long long)gid, bytes);
            break;
        }
        int32_t *grown = tseg_realloc_array(segment_label, (size_t)n_segments, sizeof(int32_t));
        if (!grown) {
            st = nomem(err, "computing label adjacency");
            break;
        }
        segment_label = grown;
        for (int32_t s = 0; s < n_segments; s++) segment_label[s] = -1;
        sqlite3_reset(labels);
        sqlite3_bind_int64(labels, 1, gid);
        while ((rc = sqlite3_step(labels)) == SQLITE_ROW) {
            int32_t s = sqlite3_column_int(labels, 0);
            if (s >= 0 && s < n_segments && sqlite3_column_type(labels, 1) != SQLITE_NULL)
                segment_label[s] = sqlite3_column_int(labels, 1);
        }
        if (rc != SQLITE_DONE) {
            st = step_fail(store, rc, err, "computing label adjacency");
            break;
        }
        size_t n_pairs = bytes / (2 * sizeof(int32_t));
        for (size_t p = 0; p < n_pairs; p++) {
            int32_t ab[2];
            tseg_blob_get_i32(ab, blob + p * 2 * sizeof(int32_t), 2);
            if (ab[0] < 0 || ab[1] < 0 || ab[0] >= n_segments || ab[1] >= n_segments) {
                st = tseg_error_set(err, TSEG_DB, "%s: segmentation %lld: adjacency pair "
                                    "(%d, %d) out of range", store->path, (long long)gid,
                                    ab[0], ab[1]);
                break;
            }
            int32_t la = segment_label[ab[0]], lb = segment_label[ab[1]];
            if (la < 0 || lb < 0 || la >= n_labels || lb >= n_labels) continue;
            adjacent[(size_t)la * (size_t)n_labels + (size_t)lb] = 1;
            adjacent[(size_t)lb * (size_t)n_labels + (size_t)la] = 1;
        }
        if (st != TSEG_OK) break;
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = step_fail(store, rc, err, "computing label adjacency");
done:
    sqlite3_finalize(groups);
    sqlite3_finalize(labels);
    tseg_free(segment_label);
    if (st != TSEG_OK) {
        tseg_free(adjacent);
        return st;
    }
    *out_adjacent = adjacent;
    *out_n_labels = n_labels;
    return TSEG_OK;
}

/* ---------------------------------------------------------------- summary (for info) */

void tseg_store_summary_free(tseg_store_summary *summary)
{
    if (!summary) return;
    for (int32_t i = 0; i < summary->n_categories && summary->categories; i++) {
        tseg_free(summary->categories[i].collection);
        tseg_free(summary->categories[i].category);
    }
    for (int32_t i = 0; i < summary->n_labels && summary->labels; i++)
        tseg_free(summary->labels[i].name);
    tseg_free(summary->categories);
    tseg_free(summary->labels);
    memset(summary, 0, sizeof *summary);
}

tseg_status tseg_store_summarize(tseg_store *store, tseg_store_summary *out, tseg_error *err)
{
    static const char *const category_sql =
        "SELECT c.name, COALESCE(s.category, ''), COUNT(*), "
        "  SUM((SELECT COUNT(*) FROM segmentations g WHERE g.shape_id = s.id AND g.kind = 1)), "
        "  SUM((SELECT COUNT(*) FROM segmentations g WHERE g.shape_id = s.id AND g.kind = 2)), "
        "  SUM((SELECT COUNT(*) FROM segmentations g JOIN segments t ON "
        "       t.segmentation_id = g.id WHERE g.shape_id = s.id)) "
        "FROM shapes s JOIN collections c ON c.id = s.collection_id "
        "GROUP BY c.name, COALESCE(s.category, '') ORDER BY c.name, COALESCE(s.category, '')";
    static const char *const label_sql =
        "SELECT l.name, COUNT(t.id), COUNT(DISTINCT g.shape_id) FROM labels l "
        "LEFT JOIN segments t ON t.label_id = l.id "
        "LEFT JOIN segmentations g ON g.id = t.segmentation_id GROUP BY l.id ORDER BY l.id";
    sqlite3_stmt *stmt = NULL;
    tseg_status st = TSEG_OK;
    tseg_vec categories, labels;
    tseg_vec_init(&categories, sizeof(tseg_category_count));
    tseg_vec_init(&labels, sizeof(tseg_label_count));
    memset(out, 0, sizeof *out);
    long version = 0;
    st = read_user_version(store, &version, err);
    if (st != TSEG_OK) return st;
    out->schema_version = (int32_t)version;

    int rc = sqlite3_prepare_v2(store->db, category_sql, -1, &stmt, NULL);
    if (rc != SQLITE_OK) return step_fail(store, rc, err, "summarising the database");
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tseg_category_count row;
        int failed = 0;
        memset(&row, 0, sizeof row);
        row.collection = dup_column_text(stmt, 0, &failed);
        row.category = dup_column_text(stmt, 1, &failed);
        row.n_shapes = sqlite3_column_int64(stmt, 2);
        row.n_human = sqlite3_column_int64(stmt, 3);
        row.n_labeled = sqlite3_column_int64(stmt, 4);
        row.n_segments = sqlite3_column_int64(stmt, 5);
        if (failed || tseg_vec_push(&categories, &row) != TSEG_OK) {
            tseg_free(row.collection);
            tseg_free(row.category);
            st = nomem(err, "summarising the database");
            break;
        }
        out->n_shapes += row.n_shapes;
        out->n_human += row.n_human;
        out->n_segmentations += row.n_human + row.n_labeled;
        out->n_segments += row.n_segments;
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = step_fail(store, rc, err, "summarising the database");
    sqlite3_finalize(stmt);
    stmt = NULL;
    if (st == TSEG_OK && version >= 3) {
        rc = sqlite3_prepare_v2(store->db, "SELECT COUNT(*) FROM boundary_stats", -1, &stmt,
                                NULL);
        if (rc != SQLITE_OK) st = step_fail(store, rc, err, "summarising boundary statistics");
        else if ((rc = sqlite3_step(stmt)) == SQLITE_ROW)
            out->n_boundary_stats = sqlite3_column_int64(stmt, 0);
        else
            st = step_fail(store, rc, err, "summarising boundary statistics");
        sqlite3_finalize(stmt);
        stmt = NULL;
    }
    if (st == TSEG_OK) {
        rc = sqlite3_prepare_v2(store->db, label_sql, -1, &stmt, NULL);
        if (rc != SQLITE_OK) st = step_fail(store, rc, err, "summarising labels");
    }
    while (st == TSEG_OK && (rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tseg_label_count row;
        int failed = 0;
        row.name = dup_column_text(stmt, 0, &failed);
        row.n_segments = sqlite3_column_int64(stmt, 1);
        row.n_shapes = sqlite3_column_int64(stmt, 2);
        if (failed || tseg_vec_push(&labels, &row) != TSEG_OK) {
            tseg_free(row.name);
            st = nomem(err, "summarising labels");
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE) st = step_fail(store, rc, err, "summarising labels");
    sqlite3_finalize(stmt);
    out->n_categories = (int32_t)categories.size;
    out->categories = tseg_vec_release(&categories);
    out->n_labels = (int32_t)labels.size;
    out->labels = tseg_vec_release(&labels);
    if (st != TSEG_OK) tseg_store_summary_free(out);
    return st;
}

/* ---------------------------------------------------------------- boundary statistics */

tseg_status tseg_store_insert_boundary_stats(tseg_store *store, int64_t segmentation_id,
                                             int32_t n_cells, const double *length,
                                             const double *boundary, tseg_error *err)
{
    if (!store || n_cells <= 0 || !length || !boundary)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_insert_boundary_stats: missing "
                              "argument");
    for (int32_t c = 0; c < n_cells; c++)
        if (!isfinite(length[c]) || !isfinite(boundary[c]) || length[c] < 0 || boundary[c] < 0)
            return tseg_error_set(err, TSEG_NUMERIC, "boundary statistics of segmentation "
                                  "%lld: cell %d is not a finite non-negative length",
                                  (long long)segmentation_id, (int)c);
    double *data = tseg_malloc_array((size_t)n_cells * 2, sizeof(double));
    if (!data) return nomem(err, "storing boundary statistics");
    memcpy(data, length, (size_t)n_cells * sizeof(double));
    memcpy(data + n_cells, boundary, (size_t)n_cells * sizeof(double));
    sqlite3_stmt *stmt = NULL;
    tseg_status st = get_stmt(store, STMT_BOUNDARY_INSERT, &stmt, err);
    if (st == TSEG_OK) {
        int rc = sqlite3_bind_int64(stmt, 1, segmentation_id);
        if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, n_cells);
        if (rc == SQLITE_OK) rc = bind_f64_blob(stmt, 3, data, (size_t)n_cells * 2);
        st = bind_ok(store, rc, err, "storing boundary statistics");
        if (st == TSEG_OK) {
            rc = sqlite3_step(stmt);
            if (rc != SQLITE_DONE) st = step_fail(store, rc, err, "storing boundary statistics");
        }
        done_stmt(stmt);
    }
    tseg_free(data);
    return st;
}

tseg_status tseg_store_has_boundary_stats(tseg_store *store, int64_t shape_id, const char *source,
                                          int32_t n_cells, int *out_exists, tseg_error *err)
{
    if (!store || !source || !out_exists)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_has_boundary_stats: NULL");
    *out_exists = 0;
    sqlite3_stmt *stmt = NULL;
    tseg_status st = get_stmt(store, STMT_BOUNDARY_HAS, &stmt, err);
    if (st != TSEG_OK) return st;
    int rc = sqlite3_bind_int64(stmt, 1, shape_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(stmt, 2, source, -1, SQLITE_TRANSIENT);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 3, n_cells);
    st = bind_ok(store, rc, err, "reading boundary statistics");
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc == SQLITE_ROW) *out_exists = 1;
        else if (rc != SQLITE_DONE) st = step_fail(store, rc, err, "reading boundary statistics");
    }
    done_stmt(stmt);
    return st;
}

tseg_status tseg_store_load_boundary_stats(tseg_store *store, const int64_t *shape_ids,
                                           int32_t n_shapes, int32_t n_cells,
                                           double *out_length, double *out_boundary,
                                           int32_t *out_n_shapes, tseg_error *err)
{
    if (!store || (n_shapes > 0 && !shape_ids) || n_cells <= 0 || !out_length ||
        !out_boundary || !out_n_shapes)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_load_boundary_stats: missing "
                              "argument");
    memset(out_length, 0, (size_t)n_cells * sizeof(double));
    memset(out_boundary, 0, (size_t)n_cells * sizeof(double));
    *out_n_shapes = 0;
    double *row = tseg_malloc_array((size_t)n_cells * 2, sizeof(double));
    double *sum_boundary = tseg_malloc_array((size_t)n_cells, sizeof(double));
    if (!row || !sum_boundary) {
        tseg_free(row);
        tseg_free(sum_boundary);
        return nomem(err, "reading boundary statistics");
    }
    tseg_status st = TSEG_OK;
    for (int32_t s = 0; s < n_shapes && st == TSEG_OK; s++) {
        sqlite3_stmt *stmt = NULL;
        st = get_stmt(store, STMT_BOUNDARY_OF_SHAPE, &stmt, err);
        if (st != TSEG_OK) break;
        sqlite3_bind_int64(stmt, 1, shape_ids[s]);
        sqlite3_bind_int(stmt, 2, (int)TSEG_SEGMENTATION_HUMAN);
        int rc, n_rows = 0;
        memset(sum_boundary, 0, (size_t)n_cells * sizeof(double));
        while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
            /* Rows of another cell layout (a different build) are not comparable: skipped. */
            if (sqlite3_column_int(stmt, 0) != n_cells ||
                sqlite3_column_bytes(stmt, 1) != (int)((size_t)n_cells * 2 * sizeof(double)))
                continue;
            tseg_blob_get_f64(row, sqlite3_column_blob(stmt, 1), (size_t)n_cells * 2);
            if (n_rows == 0)
                for (int32_t c = 0; c < n_cells; c++) out_length[c] += row[c];
            for (int32_t c = 0; c < n_cells; c++) sum_boundary[c] += row[n_cells + c];
            n_rows++;
        }
        if (rc != SQLITE_DONE) st = step_fail(store, rc, err, "reading boundary statistics");
        done_stmt(stmt);
        if (st == TSEG_OK && n_rows > 0) {
            /* a shape counts once: its humans' mean boundary length per cell */
            for (int32_t c = 0; c < n_cells; c++) out_boundary[c] += sum_boundary[c] / n_rows;
            (*out_n_shapes)++;
        }
    }
    tseg_free(row);
    tseg_free(sum_boundary);
    return st;
}
