/*
 * store_shapes.c - shape rows: collections, shape lookup, inserting a shape with its
 * signature, listing shapes, loading meshes and the signatures the nearest-neighbour index
 * is built from.
 *
 * A shape row holds the mesh as little-endian BLOBs (sql/README.md) and one signature row.
 * Names are unique; content hashes are not (the PSB holds byte-identical meshes under
 * different ids), so re-ingest detection matches name and hash together.
 *
 * References: Gal, Shamir, Cohen-Or 2007 (the signature); method paper Sec. 3 (the database).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <sqlite3.h>
#include <stdio.h>
#include <string.h>

tseg_status tseg_store_collection(tseg_store *store, const char *name, const char *source,
                                  int64_t *out_collection_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    if (!name || !*name)
        return tseg_error_set(err, TSEG_INVAL, "tseg_store_collection: empty name");
    tseg_status st = tseg_store_int_stmt(store, STMT_COLLECTION_INSERT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    if (source)
        sqlite3_bind_text(stmt, 2, source, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(stmt);
    tseg_store_int_done(stmt);
    if (rc != SQLITE_DONE) return tseg_store_int_fail(store, rc, err, "storing a collection");
    st = tseg_store_int_stmt(store, STMT_COLLECTION_SELECT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    st = tseg_store_int_select_id(store, stmt, out_collection_id, err, "looking up a collection");
    if (st == TSEG_NOTFOUND)
        st = tseg_error_set(err, TSEG_DB, "%s: collection '%s' vanished after insert",
                            store->path, name);
    return st;
}

tseg_status tseg_store_find_shape_by_hash(tseg_store *store, uint64_t content_hash,
                                          int64_t *out_shape_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = tseg_store_int_stmt(store, STMT_FIND_HASH, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_int64(stmt, 1, (sqlite3_int64)content_hash);
    st = tseg_store_int_select_id(store, stmt, out_shape_id, err,
                                  "looking up a shape by content hash");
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
    tseg_status st = tseg_store_int_stmt(store, STMT_FIND_NAME, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    st = tseg_store_int_select_id(store, stmt, out_shape_id, err, "looking up a shape by name");
    if (st == TSEG_NOTFOUND) tseg_error_set(err, TSEG_NOTFOUND, "no shape named '%s'", name);
    return st;
}

tseg_status tseg_store_find_shape(tseg_store *store, const char *name, uint64_t content_hash,
                                  int64_t *out_shape_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    if (!name) return tseg_error_set(err, TSEG_INVAL, "tseg_store_find_shape: NULL name");
    tseg_status st = tseg_store_int_stmt(store, STMT_FIND_EXACT, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_text(stmt, 1, name, -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(stmt, 2, (sqlite3_int64)content_hash);
    st = tseg_store_int_select_id(store, stmt, out_shape_id, err, "looking up a shape");
    if (st == TSEG_NOTFOUND)
        tseg_error_set(err, TSEG_NOTFOUND, "no shape named '%s' with content hash %016llx",
                       name, (unsigned long long)content_hash);
    return st;
}

static tseg_status insert_shape_rows(tseg_store *store, const tseg_shape_info *info,
                                     const tseg_mesh *mesh, const double *signature,
                                     int32_t n_signature, int64_t *out_shape_id,
                                     tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    char doing[160];
    snprintf(doing, sizeof doing, "storing shape '%s'", info->name);
    tseg_status st = tseg_store_int_stmt(store, STMT_SHAPE_INSERT, &stmt, err);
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
        rc = tseg_store_int_bind_f64(stmt, 8, mesh->vertices, (size_t)mesh->n_vertices * 3);
    if (rc == SQLITE_OK)
        rc = tseg_store_int_bind_i32(stmt, 9, mesh->faces, (size_t)mesh->n_faces * 3);
    st = tseg_store_int_bind_ok(store, rc, err, doing);
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc != SQLITE_DONE) st = tseg_store_int_fail(store, rc, err, doing);
    }
    tseg_store_int_done(stmt);
    if (st != TSEG_OK) return st;
    int64_t shape_id = sqlite3_last_insert_rowid(store->db);

    st = tseg_store_int_stmt(store, STMT_SIGNATURE_INSERT, &stmt, err);
    if (st != TSEG_OK) return st;
    rc = sqlite3_bind_int64(stmt, 1, shape_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, n_signature);
    if (rc == SQLITE_OK) rc = tseg_store_int_bind_f64(stmt, 3, signature, (size_t)n_signature);
    st = tseg_store_int_bind_ok(store, rc, err, doing);
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc != SQLITE_DONE) st = tseg_store_int_fail(store, rc, err, doing);
    }
    tseg_store_int_done(stmt);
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
    tseg_status st = tseg_store_int_savepoint_begin(store, err);
    if (st != TSEG_OK) return st;
    st = insert_shape_rows(store, info, mesh, signature, n_signature, out_shape_id, err);
    return tseg_store_int_savepoint_end(store, st, err);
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
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, "listing shapes");
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tseg_shape_info info;
        int failed = 0;
        memset(&info, 0, sizeof info);
        info.id = sqlite3_column_int64(stmt, 0);
        info.collection_id = sqlite3_column_int64(stmt, 1);
        info.name = tseg_store_int_column_text(stmt, 2, &failed);
        info.category = tseg_store_int_column_text(stmt, 3, &failed);
        info.source_entry = tseg_store_int_column_text(stmt, 4, &failed);
        info.content_hash = (uint64_t)sqlite3_column_int64(stmt, 5);
        info.n_vertices = sqlite3_column_int(stmt, 6);
        info.n_faces = sqlite3_column_int(stmt, 7);
        if (failed || tseg_vec_push(&shapes, &info) != TSEG_OK) {
            tseg_free((char *)info.name);
            tseg_free((char *)info.category);
            tseg_free((char *)info.source_entry);
            st = tseg_store_int_nomem(err, "listing shapes");
            break;
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, "listing shapes");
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
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, "loading a mesh");
    sqlite3_bind_int64(stmt, 1, shape_id);
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_DONE) {
        st = tseg_error_set(err, TSEG_NOTFOUND, "%s: no shape with id %lld", store->path,
                            (long long)shape_id);
        goto done;
    }
    if (rc != SQLITE_ROW) {
        st = tseg_store_int_fail(store, rc, err, "loading a mesh");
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
        st = tseg_store_int_nomem(err, "loading a mesh");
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
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, "reading signature dims");
    tseg_status st = TSEG_OK;
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) {
        int32_t lo = sqlite3_column_int(stmt, 0), hi = sqlite3_column_int(stmt, 1);
        *out_n = sqlite3_column_int64(stmt, 2);
        *out_dims = lo == hi ? lo : -1;
    } else {
        st = tseg_store_int_fail(store, rc, err, "reading signature dims");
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
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, "loading signatures");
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
            st = tseg_store_int_nomem(err, "loading signatures");
            break;
        }
        tseg_blob_get_f64((double *)values.data + values.size, blob, (size_t)d);
        values.size += (size_t)d;
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, "loading signatures");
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
