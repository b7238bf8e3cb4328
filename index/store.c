/*
 * store.c - the SQLite connection: opening, schema migrations, transactions and the helpers
 * every store_*.c file uses.
 *
 * The store_*.c files (with nn.c, which reads signatures through this API) are the only
 * files of transeg that talk to SQLite; each owns one kind of row: store_shapes.c,
 * store_segmentations.c, store_labels.c, store_segments.c, store_boundary.c, store_summary.c. Every
 * SQLite failure becomes TSEG_DB with SQLite's own message and what we were doing; SQLite's global
 * error log is routed into a sink that drops it, so nothing prints.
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

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* SQL of the statements prepared once per connection (ids in store_int.h). */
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
    [STMT_FIELDS_INSERT] =
        "INSERT OR REPLACE INTO shape_fields(shape_id, params_key, max_geodesic, data) "
        "VALUES (?1, ?2, ?3, ?4)",
    [STMT_FIELDS_LOAD] =
        "SELECT f.params_key, f.max_geodesic, f.data, s.n_faces FROM shape_fields f "
        "JOIN shapes s ON s.id = f.shape_id WHERE f.shape_id = ?1",
};

void tseg_store_int_drop_pairs(tseg_store *store)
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

tseg_status tseg_store_int_nomem(tseg_error *err, const char *doing)
{
    return tseg_error_set(err, TSEG_NOMEM, "out of memory while %s", doing);
}

tseg_status tseg_store_int_stmt(tseg_store *store, int which, sqlite3_stmt **out, tseg_error *err)
{
    if (!store->stmts[which]) {
        int rc = sqlite3_prepare_v3(store->db, stmt_sql[which], -1, SQLITE_PREPARE_PERSISTENT,
                                    &store->stmts[which], NULL);
        if (rc != SQLITE_OK) {
            if (rc == SQLITE_NOMEM) return tseg_store_int_nomem(err, "preparing a statement");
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
void tseg_store_int_done(sqlite3_stmt *stmt)
{
    if (stmt) sqlite3_reset(stmt);
}

tseg_status tseg_store_int_fail(tseg_store *store, int rc, tseg_error *err, const char *doing)
{
    if (rc == SQLITE_NOMEM) return tseg_store_int_nomem(err, doing);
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
tseg_status tseg_store_int_savepoint_begin(tseg_store *store, tseg_error *err)
{
    tseg_status st = exec_sql(store, "SAVEPOINT tseg_write", err, "starting a write");
    if (st == TSEG_OK) store->savepoint_depth++;
    return st;
}

tseg_status tseg_store_int_savepoint_end(tseg_store *store, tseg_status st, tseg_error *err)
{
    store->savepoint_depth--;
    if (st == TSEG_OK) {
        st = exec_sql(store, "RELEASE tseg_write", err, "finishing a write");
        if (st == TSEG_OK) return TSEG_OK;
    }
    /* Undo this call's rows; the outer transaction (if any) stays open and unchanged. */
    tseg_store_int_drop_pairs(store);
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

/* The integer in the first column of the one row of sql (a PRAGMA or an aggregate). */
static tseg_status query_long(tseg_store *store, const char *sql, long *out, tseg_error *err,
                              const char *doing)
{
    sqlite3_stmt *stmt = NULL;
    int rc = sqlite3_prepare_v2(store->db, sql, -1, &stmt, NULL);
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, doing);
    rc = sqlite3_step(stmt);
    if (rc != SQLITE_ROW) {
        tseg_status st = tseg_store_int_fail(store, rc, err, doing);
        sqlite3_finalize(stmt);
        return st;
    }
    *out = (long)sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    return TSEG_OK;
}

tseg_status tseg_store_int_user_version(tseg_store *store, long *out, tseg_error *err)
{
    return query_long(store, "PRAGMA user_version", out, err, "reading the schema version");
}

static tseg_status count_tables(tseg_store *store, long *out, tseg_error *err)
{
    return query_long(store, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'", out, err,
                      "reading the schema");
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
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, doing);
    rc = sqlite3_step(stmt);
    tseg_status st = TSEG_OK;
    if (rc == SQLITE_ROW)
        st = tseg_error_set(err, TSEG_DB, "%s: %s: foreign key violation in table %s",
                            store->path, doing, (const char *)sqlite3_column_text(stmt, 0));
    else if (rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, doing);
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
        st = tseg_store_int_user_version(store, &now, err);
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

/*
 * The URI that opens path read-only: "file:" + the percent-encoded path (absolute paths as
 * "file://" + path, so that a leading "//" is not read as an authority) + "?mode=ro", and
 * "&immutable=1" when no write-ahead log lies beside the file: SQLite then needs neither
 * locks nor -shm/-wal files (which it would create, and leave behind, in a writable folder
 * and which it cannot create in a read-only one). With a log present the log must be read,
 * with ordinary read-only locking. Owned; sqlite3_free.
 */
static char *readonly_uri(const char *path)
{
    char *wal = sqlite3_mprintf("%s-wal", path);
    if (!wal) return NULL;
    int has_wal = access(wal, F_OK) == 0;
    sqlite3_free(wal);
    size_t len = strlen(path);
    char *encoded = sqlite3_malloc64((sqlite3_uint64)len * 3 + 1);
    if (!encoded) return NULL;
    static const char hex[] = "0123456789ABCDEF";
    char *o = encoded;
    for (const unsigned char *p = (const unsigned char *)path; *p; p++) {
        if (isalnum(*p) || strchr("/-._~", *p)) {
            *o++ = (char)*p;
        } else {
            *o++ = '%';
            *o++ = hex[*p >> 4];
            *o++ = hex[*p & 15];
        }
    }
    *o = '\0';
    char *uri = sqlite3_mprintf("file:%s%s?mode=ro%s", path[0] == '/' ? "//" : "", encoded,
                                has_wal ? "" : "&immutable=1");
    sqlite3_free(encoded);
    return uri;
}

/*
 * The schema version and the number of tables, read in one snapshot: another process that
 * creates the database at the same moment writes both in one transaction (migrate), so a
 * reader sees either neither or both.
 */
static tseg_status read_schema_state(tseg_store *store, long *out_version, long *out_tables,
                                     tseg_error *err)
{
    tseg_status st = exec_sql(store, "BEGIN", err, "reading the schema version");
    if (st != TSEG_OK) return st;
    st = tseg_store_int_user_version(store, out_version, err);
    if (st == TSEG_OK) st = count_tables(store, out_tables, err);
    if (st == TSEG_OK) st = exec_sql(store, "COMMIT", err, "reading the schema version");
    if (st != TSEG_OK) (void)sqlite3_exec(store->db, "ROLLBACK", NULL, NULL, NULL);
    return st;
}

/* WAL mode. Changing the journal mode needs the database to itself and SQLite does not wait
   for that through the busy handler, so a writer opening at the same moment as another is
   retried here, for as long as the busy timeout. */
static tseg_status set_wal(tseg_store *store, tseg_error *err)
{
    for (int waited_ms = 0;; waited_ms += 10) {
        int rc = sqlite3_exec(store->db, "PRAGMA journal_mode = WAL", NULL, NULL, NULL);
        int busy = (rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED;
        if (rc == SQLITE_OK) return TSEG_OK;
        if (!busy || waited_ms >= TSEG_STORE_BUSY_TIMEOUT_MS)
            return tseg_store_int_fail(store, rc, err, "configuring the connection");
        sqlite3_sleep(10);
    }
}

tseg_status tseg_store_open(const char *path, tseg_store_mode mode, tseg_store **out_store,
                            tseg_error *err)
{
    tseg_status st = TSEG_OK;
    tseg_store *store = NULL;
    char *uri = NULL;
    if (!path || !out_store) return tseg_error_set(err, TSEG_INVAL, "tseg_store_open: NULL path");
    *out_store = NULL;
    if (mode != TSEG_STORE_READWRITE && mode != TSEG_STORE_CREATE && mode != TSEG_STORE_READONLY)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_open: unknown mode %d", (int)mode);
    int create = mode == TSEG_STORE_CREATE;
    pthread_once(&sqlite_setup_once, sqlite_setup);

    store = tseg_calloc(1, sizeof *store);
    if (!store) return tseg_store_int_nomem(err, "opening a database");
    store->path = tseg_strdup(path);
    store->is_readonly = mode == TSEG_STORE_READONLY;
    if (store->is_readonly) uri = readonly_uri(path);
    if (!store->path || (store->is_readonly && !uri)) {
        st = tseg_store_int_nomem(err, "opening a database");
        goto fail;
    }
    /* Without create the file must exist: SQLite's message for a missing one gives no
       reason. */
    if (mode != TSEG_STORE_CREATE && access(path, F_OK) != 0) {
        st = tseg_error_set(err, TSEG_IO, "%s: cannot open the database: %s", path,
                            strerror(errno));
        goto fail;
    }
    int flags = store->is_readonly ? SQLITE_OPEN_READONLY | SQLITE_OPEN_URI
                                   : SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0);
    int rc = sqlite3_open_v2(store->is_readonly ? uri : path, &store->db, flags, NULL);
    if (rc != SQLITE_OK) {
        if (!store->db) {
            st = tseg_store_int_nomem(err, "opening a database");
        } else {
            st = tseg_error_set(err, rc == SQLITE_CANTOPEN ? TSEG_IO : TSEG_DB,
                                "%s: cannot open the database: %s", path,
                                sqlite3_errmsg(store->db));
        }
        goto fail;
    }
    sqlite3_extended_result_codes(store->db, 1);
    sqlite3_busy_timeout(store->db, TSEG_STORE_BUSY_TIMEOUT_MS);

    long version = 0, tables = 0;
    st = read_schema_state(store, &version, &tables, err);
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
    if (store->is_readonly) {
        /* Foreign keys only matter to writes; the journal mode is the file's own. */
        sqlite3_free(uri);
        *out_store = store;
        return TSEG_OK;
    }
    /* WAL: readers (query, bench) proceed while an ingest writes. NORMAL sync is safe in WAL
       mode against process crashes: a kill never loses a committed shape. */
    st = set_wal(store, err);
    if (st == TSEG_OK)
        st = exec_sql(store, "PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON", err,
                      "configuring the connection");
    if (st != TSEG_OK) goto fail;
    if (version < latest) {
        st = migrate(store, version, err);
        if (st != TSEG_OK) goto fail;
    }
    *out_store = store;
    return TSEG_OK;

fail:
    sqlite3_free(uri);
    tseg_store_close(store);
    return st;
}

void tseg_store_close(tseg_store *store)
{
    if (!store) return;
    for (int i = 0; i < STMT_COUNT; i++) sqlite3_finalize(store->stmts[i]);
    tseg_store_int_drop_pairs(store);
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

int tseg_store_is_readonly(const tseg_store *store)
{
    return store ? store->is_readonly : 0;
}

tseg_status tseg_store_begin(tseg_store *store, tseg_error *err)
{
    /* IMMEDIATE: take the write lock now, so a busy database fails here and not halfway. */
    return exec_sql(store, "BEGIN IMMEDIATE", err, "starting a transaction");
}

tseg_status tseg_store_begin_wait(tseg_store *store, int wait_ms, int *out_busy, tseg_error *err)
{
    *out_busy = 0;
    if (!store || wait_ms < 0)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_begin_wait: bad argument");
    /* The connection's busy handler waits for the lock; this call waits wait_ms instead and
       puts the connection's own timeout back afterwards. */
    sqlite3_busy_timeout(store->db, wait_ms);
    int rc = sqlite3_exec(store->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
    sqlite3_busy_timeout(store->db, TSEG_STORE_BUSY_TIMEOUT_MS);
    if (rc == SQLITE_OK) return TSEG_OK;
    if ((rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED) {
        *out_busy = 1;
        return tseg_error_set(err, TSEG_DB, "%s: the database is locked by another writer",
                              store->path);
    }
    return tseg_store_int_fail(store, rc, err, "starting a transaction");
}

tseg_status tseg_store_commit(tseg_store *store, tseg_error *err)
{
    tseg_status st = exec_sql(store, "COMMIT", err, "committing a transaction");
    if (st != TSEG_OK) tseg_store_rollback(store);
    return st;
}

void tseg_store_rollback(tseg_store *store)
{
    if (store) tseg_store_int_drop_pairs(store);
    if (store && store->db && !sqlite3_get_autocommit(store->db))
        (void)sqlite3_exec(store->db, "ROLLBACK", NULL, NULL, NULL);
}

/* ---------------------------------------------------------------- small lookups */

/* Run a one-column id query with one bound text or int64; TSEG_NOTFOUND without a row. */
tseg_status tseg_store_int_select_id(tseg_store *store, sqlite3_stmt *stmt, int64_t *out_id,
                             tseg_error *err, const char *doing)
{
    int rc = sqlite3_step(stmt);
    tseg_status st = TSEG_OK;
    if (rc == SQLITE_ROW) {
        if (out_id) *out_id = sqlite3_column_int64(stmt, 0);
    } else if (rc == SQLITE_DONE) {
        st = TSEG_NOTFOUND;
    } else {
        st = tseg_store_int_fail(store, rc, err, doing);
    }
    tseg_store_int_done(stmt);
    return st;
}

/* ---------------------------------------------------------------- binding and reading columns */

/* Bind an array as a little-endian BLOB (SQLite copies it: SQLITE_TRANSIENT would copy
   twice, so we hand over our buffer with sqlite3_free-compatible ownership instead). */
int tseg_store_int_bind_f64(sqlite3_stmt *stmt, int col, const double *values, size_t count)
{
    if (count == 0) return sqlite3_bind_zeroblob(stmt, col, 0);
    unsigned char *buf = sqlite3_malloc64((sqlite3_uint64)(count * sizeof(double)));
    if (!buf) return SQLITE_NOMEM;
    tseg_blob_put_f64(buf, values, count);
    return sqlite3_bind_blob64(stmt, col, buf, (sqlite3_uint64)(count * sizeof(double)),
                               sqlite3_free);
}

int tseg_store_int_bind_i32(sqlite3_stmt *stmt, int col, const int32_t *values, size_t count)
{
    if (count == 0) return sqlite3_bind_zeroblob(stmt, col, 0);
    unsigned char *buf = sqlite3_malloc64((sqlite3_uint64)(count * sizeof(int32_t)));
    if (!buf) return SQLITE_NOMEM;
    tseg_blob_put_i32(buf, values, count);
    return sqlite3_bind_blob64(stmt, col, buf, (sqlite3_uint64)(count * sizeof(int32_t)),
                               sqlite3_free);
}

tseg_status tseg_store_int_bind_ok(tseg_store *store, int rc, tseg_error *err, const char *doing)
{
    if (rc == SQLITE_OK) return TSEG_OK;
    return tseg_store_int_fail(store, rc, err, doing);
}

char *tseg_store_int_column_text(sqlite3_stmt *stmt, int col, int *failed)
{
    const unsigned char *text = sqlite3_column_text(stmt, col);
    if (!text) return NULL;
    char *copy = tseg_strdup((const char *)text);
    if (!copy) *failed = 1;
    return copy;
}
