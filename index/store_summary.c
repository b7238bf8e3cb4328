/*
 * store_summary.c - what a database holds, per collection and category and per label, for
 * `transeg info`.
 */
#include "tseg_index.h"

#include "store_int.h"

#include <sqlite3.h>
#include <string.h>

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
    st = tseg_store_int_user_version(store, &version, err);
    if (st != TSEG_OK) return st;
    out->schema_version = (int32_t)version;

    int rc = sqlite3_prepare_v2(store->db, category_sql, -1, &stmt, NULL);
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, "summarising the database");
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tseg_category_count row;
        int failed = 0;
        memset(&row, 0, sizeof row);
        row.collection = tseg_store_int_column_text(stmt, 0, &failed);
        row.category = tseg_store_int_column_text(stmt, 1, &failed);
        row.n_shapes = sqlite3_column_int64(stmt, 2);
        row.n_human = sqlite3_column_int64(stmt, 3);
        row.n_labeled = sqlite3_column_int64(stmt, 4);
        row.n_segments = sqlite3_column_int64(stmt, 5);
        if (failed || tseg_vec_push(&categories, &row) != TSEG_OK) {
            tseg_free(row.collection);
            tseg_free(row.category);
            st = tseg_store_int_nomem(err, "summarising the database");
            break;
        }
        out->n_shapes += row.n_shapes;
        out->n_human += row.n_human;
        out->n_segmentations += row.n_human + row.n_labeled;
        out->n_segments += row.n_segments;
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, "summarising the database");
    sqlite3_finalize(stmt);
    stmt = NULL;
    if (st == TSEG_OK && version >= 3) {
        rc = sqlite3_prepare_v2(store->db, "SELECT COUNT(*) FROM boundary_stats", -1, &stmt,
                                NULL);
        if (rc != SQLITE_OK)
            st = tseg_store_int_fail(store, rc, err, "summarising boundary statistics");
        else if ((rc = sqlite3_step(stmt)) == SQLITE_ROW)
            out->n_boundary_stats = sqlite3_column_int64(stmt, 0);
        else
            st = tseg_store_int_fail(store, rc, err, "summarising boundary statistics");
        sqlite3_finalize(stmt);
        stmt = NULL;
    }
    if (st == TSEG_OK) {
        rc = sqlite3_prepare_v2(store->db, label_sql, -1, &stmt, NULL);
        if (rc != SQLITE_OK) st = tseg_store_int_fail(store, rc, err, "summarising labels");
    }
    while (st == TSEG_OK && (rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tseg_label_count row;
        int failed = 0;
        row.name = tseg_store_int_column_text(stmt, 0, &failed);
        row.n_segments = sqlite3_column_int64(stmt, 1);
        row.n_shapes = sqlite3_column_int64(stmt, 2);
        if (failed || tseg_vec_push(&labels, &row) != TSEG_OK) {
            tseg_free(row.name);
            st = tseg_store_int_nomem(err, "summarising labels");
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, "summarising labels");
    sqlite3_finalize(stmt);
    out->n_categories = (int32_t)categories.size;
    out->categories = tseg_vec_release(&categories);
    out->n_labels = (int32_t)labels.size;
    out->labels = tseg_vec_release(&labels);
    if (st != TSEG_OK) tseg_store_summary_free(out);
    return st;
}
