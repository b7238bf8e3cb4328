/*
 * store_labels.c - the label vocabulary (dense 0-based ids) and the label adjacency learned
 * from the stored labeled segmentations.
 *
 * labels.id is assigned as the current number of labels, so ids are dense and 0-based: the
 * index into every label-name array the API hands out.
 *
 * References: method paper Sec. 4.3, Eq. 7 (label pairs never adjacent in the database).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <sqlite3.h>
#include <string.h>

/* Get or create the dense 0-based id of a label name. */
tseg_status tseg_store_int_label_id(tseg_store *store, const char *name, int64_t *out_id,
                            tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = tseg_store_int_stmt(store, STMT_LABEL_FIND, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    st = tseg_store_int_select_id(store, stmt, out_id, err, "looking up a label");
    if (st != TSEG_NOTFOUND) return st;
    st = tseg_store_int_stmt(store, STMT_LABEL_INSERT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(stmt);
    tseg_store_int_done(stmt);
    if (rc != SQLITE_DONE) return tseg_store_int_fail(store, rc, err, "storing a label");
    *out_id = sqlite3_last_insert_rowid(store->db);
    return TSEG_OK;
}

/* The whole label vocabulary, label_names[id] (owned strings). */
tseg_status tseg_store_int_label_names(tseg_store *store, char ***out_names, int32_t *out_n,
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
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, "loading labels");
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) {
        n = sqlite3_column_int(stmt, 0);
        if (sqlite3_column_int(stmt, 1) != n - 1)
            st = tseg_error_set(err, TSEG_DB, "%s: label ids are not dense 0..%d", store->path,
                                n - 1);
    } else {
        st = tseg_store_int_fail(store, rc, err, "loading labels");
    }
    sqlite3_finalize(stmt);
    if (st != TSEG_OK || n == 0) return st;
    names = tseg_calloc((size_t)n, sizeof *names);
    if (!names) return tseg_store_int_nomem(err, "loading labels");
    rc = sqlite3_prepare_v2(store->db, "SELECT id, name FROM labels", -1, &stmt, NULL);
    if (rc != SQLITE_OK) {
        tseg_free(names);
        return tseg_store_int_fail(store, rc, err, "loading labels");
    }
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        int64_t id = sqlite3_column_int64(stmt, 0);
        int failed = 0;
        if (id < 0 || id >= n) continue; /* excluded by the density check above */
        names[id] = tseg_store_int_column_text(stmt, 1, &failed);
        if (failed) {
            st = tseg_store_int_nomem(err, "loading labels");
            break;
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, "loading labels");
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

    st = tseg_store_int_label_names(store, &names, &n_labels, err);
    if (st != TSEG_OK) return st;
    for (int32_t i = 0; i < n_labels; i++) tseg_free(names[i]);
    tseg_free(names);
    adjacent = tseg_calloc((size_t)(n_labels ? n_labels : 1) * (size_t)(n_labels ? n_labels : 1),
                           1);
    if (!adjacent) return tseg_store_int_nomem(err, "computing label adjacency");
    for (int32_t i = 0; i < n_labels; i++) adjacent[(size_t)i * (size_t)n_labels + (size_t)i] = 1;

    int rc = sqlite3_prepare_v2(store->db,
                                "SELECT g.id, g.n_segments, g.adjacency FROM segmentations g "
                                "WHERE g.shape_id NOT IN (SELECT x.id FROM shapes x WHERE "
                                "x.id = ?1 OR x.content_hash = (SELECT h.content_hash FROM "
                                "shapes h WHERE h.id = ?1)) AND EXISTS (SELECT 1 FROM segments "
                                "s WHERE s.segmentation_id = g.id AND s.label_id IS NOT NULL)",
                                -1, &groups, NULL);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(groups, 1, exclude_shape_id);
    if (rc == SQLITE_OK)
        rc = sqlite3_prepare_v2(store->db, "SELECT segment_index, label_id FROM segments "
                                "WHERE segmentation_id = ?1", -1, &labels, NULL);
    if (rc != SQLITE_OK) {
        st = tseg_store_int_fail(store, rc, err, "computing label adjacency");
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
            st = tseg_store_int_nomem(err, "computing label adjacency");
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
            st = tseg_store_int_fail(store, rc, err, "computing label adjacency");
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
        st = tseg_store_int_fail(store, rc, err, "computing label adjacency");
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
