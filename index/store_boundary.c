/*
 * store_boundary.c - boundary statistics of human segmentations (migration 003): storing one
 * row per segmentation and pooling them over retrieved shapes for the boundary prior.
 *
 * References: describe/boundary.c (the statistics); sql/003_boundary_stats.sql (the layout).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <math.h>
#include <sqlite3.h>
#include <string.h>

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
    if (!data) return tseg_store_int_nomem(err, "storing boundary statistics");
    memcpy(data, length, (size_t)n_cells * sizeof(double));
    memcpy(data + n_cells, boundary, (size_t)n_cells * sizeof(double));
    sqlite3_stmt *stmt = NULL;
    tseg_status st = tseg_store_int_stmt(store, STMT_BOUNDARY_INSERT, &stmt, err);
    if (st == TSEG_OK) {
        int rc = sqlite3_bind_int64(stmt, 1, segmentation_id);
        if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, n_cells);
        if (rc == SQLITE_OK) rc = tseg_store_int_bind_f64(stmt, 3, data, (size_t)n_cells * 2);
        st = tseg_store_int_bind_ok(store, rc, err, "storing boundary statistics");
        if (st == TSEG_OK) {
            rc = sqlite3_step(stmt);
            if (rc != SQLITE_DONE)
                st = tseg_store_int_fail(store, rc, err, "storing boundary statistics");
        }
        tseg_store_int_done(stmt);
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
    tseg_status st = tseg_store_int_stmt(store, STMT_BOUNDARY_HAS, &stmt, err);
    if (st != TSEG_OK) return st;
    int rc = sqlite3_bind_int64(stmt, 1, shape_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(stmt, 2, source, -1, SQLITE_TRANSIENT);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 3, n_cells);
    st = tseg_store_int_bind_ok(store, rc, err, "reading boundary statistics");
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc == SQLITE_ROW) *out_exists = 1;
        else if (rc != SQLITE_DONE)
            st = tseg_store_int_fail(store, rc, err, "reading boundary statistics");
    }
    tseg_store_int_done(stmt);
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
        return tseg_store_int_nomem(err, "reading boundary statistics");
    }
    tseg_status st = TSEG_OK;
    for (int32_t s = 0; s < n_shapes && st == TSEG_OK; s++) {
        sqlite3_stmt *stmt = NULL;
        st = tseg_store_int_stmt(store, STMT_BOUNDARY_OF_SHAPE, &stmt, err);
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
        if (rc != SQLITE_DONE)
            st = tseg_store_int_fail(store, rc, err, "reading boundary statistics");
        tseg_store_int_done(stmt);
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
