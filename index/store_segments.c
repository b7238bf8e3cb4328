/*
 * store_segments.c - reading segment descriptors back as one set: the columns of X in Eq. 1.
 *
 * References: method paper Sec. 4.1 (segment descriptors), Eq. 1 (sparse reconstruction).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <sqlite3.h>
#include <string.h>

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
            return tseg_store_int_nomem(err, "loading segments");
        }
        for (int64_t i = 0; i < list.n; i++) all_ids[i] = list.shapes[i].id;
        n_shapes = (int32_t)list.n;
        tseg_shape_list_free(&list);
        shape_ids = all_ids;
    }
    st = tseg_store_int_label_names(store, &out_set->label_names, &out_set->n_labels, err);
    if (st != TSEG_OK) goto done;

    for (int32_t i = 0; i < n_shapes && st == TSEG_OK; i++) {
        st = tseg_store_int_stmt(store, STMT_SEGMENTS_OF_SHAPE, &stmt, err);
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
                st = tseg_store_int_nomem(err, "loading segments");
                break;
            }
            tseg_blob_get_f64((double *)values.data + values.size, blob,
                              TSEG_INDEX_DESCRIPTOR_DIMS);
            values.size += TSEG_INDEX_DESCRIPTOR_DIMS;
        }
        if (st == TSEG_OK && rc != SQLITE_DONE)
            st = tseg_store_int_fail(store, rc, err, "loading segments");
        tseg_store_int_done(stmt);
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
        st = tseg_store_int_nomem(err, "loading segments");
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
    if (!out_set->descriptors) st = tseg_store_int_nomem(err, "loading segments");
done:
    tseg_vec_free(&rows);
    tseg_vec_free(&values);
    tseg_free(all_ids);
    if (st != TSEG_OK) tseg_segment_set_free(out_set);
    return st;
}
