/*
 * store_fields.c - the stored describe fields of a shape (migration 004): its shape diameter
 * and centricity per face and its longest geodesic distance, keyed by the describe parameters that made them, so
 * a later ingest of more segmentations or labels of the shape skips the rays and the
 * geodesic marches (describe/context.c, tseg_describe_context_create_from_fields).
 *
 * References: sql/004_shape_fields.sql (the layout).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <math.h>
#include <sqlite3.h>
#include <string.h>

tseg_status tseg_store_insert_shape_fields(tseg_store *store, int64_t shape_id,
                                           uint64_t params_key, int32_t n_faces,
                                           const double *sdf, const double *centricity,
                                           double max_geodesic, tseg_error *err)
{
    if (!store || n_faces <= 0 || !sdf || !centricity)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_insert_shape_fields: missing "
                              "argument");
    if (!(max_geodesic > 0) || !isfinite(max_geodesic))
        return tseg_error_set(err, TSEG_NUMERIC, "describe fields of shape %lld: longest "
                              "geodesic distance %g", (long long)shape_id, max_geodesic);
    for (int32_t f = 0; f < n_faces; f++)
        if (!isfinite(sdf[f]) || sdf[f] < 0)
            return tseg_error_set(err, TSEG_NUMERIC, "describe fields of shape %lld: face %d "
                                  "has shape diameter %g", (long long)shape_id, (int)f, sdf[f]);
    for (int32_t f = 0; f < n_faces; f++)
        if (!isfinite(centricity[f]) || centricity[f] < 0)
            return tseg_error_set(err, TSEG_NUMERIC, "describe fields of shape %lld: face %d "
                                  "has centricity %g", (long long)shape_id, (int)f,
                                  centricity[f]);
    double *data = tseg_malloc_array(2 * (size_t)n_faces, sizeof(double));
    if (!data) return tseg_store_int_nomem(err, "storing describe fields");
    memcpy(data, sdf, (size_t)n_faces * sizeof(double));
    memcpy(data + n_faces, centricity, (size_t)n_faces * sizeof(double));
    sqlite3_stmt *stmt = NULL;
    tseg_status st = tseg_store_int_stmt(store, STMT_FIELDS_INSERT, &stmt, err);
    if (st != TSEG_OK) {
        tseg_free(data);
        return st;
    }
    int rc = sqlite3_bind_int64(stmt, 1, shape_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(stmt, 2, (sqlite3_int64)params_key);
    if (rc == SQLITE_OK) rc = sqlite3_bind_double(stmt, 3, max_geodesic);
    if (rc == SQLITE_OK) rc = tseg_store_int_bind_f64(stmt, 4, data, 2 * (size_t)n_faces);
    st = tseg_store_int_bind_ok(store, rc, err, "storing describe fields");
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc != SQLITE_DONE) st = tseg_store_int_fail(store, rc, err, "storing describe fields");
    }
    tseg_store_int_done(stmt);
    tseg_free(data);
    return st;
}

tseg_status tseg_store_load_shape_fields(tseg_store *store, int64_t shape_id,
                                         uint64_t params_key, int32_t n_faces, double *out_sdf,
                                         double *out_centricity, double *out_max_geodesic,
                                         int *out_found, tseg_error *err)
{
    if (!store || n_faces <= 0 || !out_sdf || !out_centricity || !out_max_geodesic ||
        !out_found)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_load_shape_fields: missing argument");
    *out_found = 0;
    sqlite3_stmt *stmt = NULL;
    tseg_status st = tseg_store_int_stmt(store, STMT_FIELDS_LOAD, &stmt, err);
    if (st != TSEG_OK) return st;
    int rc = sqlite3_bind_int64(stmt, 1, shape_id);
    st = tseg_store_int_bind_ok(store, rc, err, "reading describe fields");
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc == SQLITE_ROW) {
            /* Another key, another face count or a blob of the wrong size: not these fields
               (the caller computes them). */
            double g = sqlite3_column_double(stmt, 1);
            size_t bytes = 2 * (size_t)n_faces * sizeof(double);
            const unsigned char *blob = sqlite3_column_blob(stmt, 2);
            if ((uint64_t)sqlite3_column_int64(stmt, 0) == params_key &&
                sqlite3_column_int64(stmt, 3) == n_faces && blob &&
                (size_t)sqlite3_column_bytes(stmt, 2) == bytes && g > 0 && isfinite(g)) {
                tseg_blob_get_f64(out_sdf, blob, (size_t)n_faces);
                tseg_blob_get_f64(out_centricity, blob + (size_t)n_faces * sizeof(double),
                                  (size_t)n_faces);
                int ok = 1;
                for (int32_t f = 0; f < n_faces && ok; f++)
                    ok = isfinite(out_sdf[f]) && out_sdf[f] >= 0 && isfinite(out_centricity[f]) &&
                         out_centricity[f] >= 0;
                if (ok) {
                    *out_max_geodesic = g;
                    *out_found = 1;
                }
            }
        } else if (rc != SQLITE_DONE) {
            st = tseg_store_int_fail(store, rc, err, "reading describe fields");
        }
    }
    tseg_store_int_done(stmt);
    return st;
}
