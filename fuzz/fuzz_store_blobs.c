/*
 * fuzz_store_blobs.c - libFuzzer target: the store's readers of BLOB columns (index/blob.c
 * and the store_*.c files that decode rows): meshes, signatures, segment face lists and
 * descriptors, segmentation adjacency, boundary statistics, a shape's describe fields. A
 * database written by another
 * program (or damaged) must give TSEG_DB naming the row, never a read out of bounds.
 *
 * Input: 8 count bytes (n_vertices, n_faces, n_segments, segment n_faces, segment index,
 * signature dims, boundary n_cells, kind) then 7 BLOBs, each a little-endian uint16 length
 * and that many bytes: shape vertices, shape faces, segmentation adjacency, segment faces,
 * segment descriptor, signature, boundary statistics (which is also the describe fields'
 * data, under the key of count byte 6). The rows go into an in-memory
 * database with transeg's schema (foreign keys off), then every reader runs over them.
 */
#include "store_int.h"
#include "tseg_index.h"

#include <sqlite3.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

enum { N_BLOBS = 7 };

typedef struct input {
    int counts[8];
    const uint8_t *blob[N_BLOBS];
    int blob_size[N_BLOBS];
} input;

static int split_input(const uint8_t *data, size_t size, input *in)
{
    if (size < 8) return 0;
    for (int i = 0; i < 8; i++) in->counts[i] = data[i];
    size_t at = 8;
    for (int b = 0; b < N_BLOBS; b++) {
        size_t n = 0;
        if (at + 2 <= size) {
            n = (size_t)data[at] | (size_t)data[at + 1] << 8;
            at += 2;
        }
        if (n > size - at) n = size - at;
        in->blob[b] = data + at;
        in->blob_size[b] = (int)n;
        at += n;
    }
    return 1;
}

/* Run one statement with up to 8 bound values: ints first (n_ints), then BLOBs. */
static void exec_row(sqlite3 *db, const char *sql, const int64_t *ints, int n_ints,
                     const input *in, const int *blobs, int n_blobs)
{
    sqlite3_stmt *stmt = NULL;
    if (sqlite3_prepare_v2(db, sql, -1, &stmt, NULL) != SQLITE_OK) abort();
    for (int i = 0; i < n_ints; i++) sqlite3_bind_int64(stmt, i + 1, ints[i]);
    for (int b = 0; b < n_blobs; b++) {
        const void *bytes = in->blob[blobs[b]];
        sqlite3_bind_blob(stmt, n_ints + b + 1, bytes ? bytes : (const void *)"",
                          in->blob_size[blobs[b]], SQLITE_STATIC);
    }
    (void)sqlite3_step(stmt); /* a CHECK constraint may refuse the row: fine */
    sqlite3_finalize(stmt);
}

static void check_status(tseg_status st, const tseg_error *err)
{
    if (st == TSEG_OK || st == TSEG_NOTFOUND || st == TSEG_NOMEM) return;
    if (st != TSEG_DB && st != TSEG_NUMERIC && st != TSEG_FORMAT) abort();
    if (!err->msg[0]) abort();
}

static void read_everything(tseg_store *store, int32_t n_cells, int32_t n_faces_shape)
{
    tseg_error err;
    tseg_mesh mesh = {0};
    tseg_error_clear(&err);
    check_status(tseg_store_load_mesh(store, 1, &mesh, &err), &err);
    tseg_mesh_free(&mesh);

    int64_t *ids = NULL, n = 0;
    double *signatures = NULL;
    int32_t dims = 0;
    tseg_error_clear(&err);
    check_status(tseg_store_load_signatures(store, &ids, &signatures, &n, &dims, &err), &err);
    tseg_free(ids);
    tseg_free(signatures);
    tseg_error_clear(&err);
    check_status(tseg_store_signature_dims(store, &dims, &n, &err), &err);

    tseg_segmentation_info *list = NULL;
    int32_t n_list = 0;
    tseg_error_clear(&err);
    check_status(tseg_store_list_segmentations(store, 1, &list, &n_list, &err), &err);
    tseg_free(list);

    int32_t *face_segment = NULL, n_faces = 0;
    tseg_error_clear(&err);
    check_status(tseg_store_load_face_segments(store, 1, &face_segment, &n_faces, &err), &err);
    tseg_free(face_segment);

    tseg_segment_set set;
    memset(&set, 0, sizeof set);
    tseg_error_clear(&err);
    tseg_status st = tseg_store_load_segments(store, NULL, 0, 0, &set, &err);
    check_status(st, &err);
    if (st == TSEG_OK) tseg_segment_set_free(&set);

    uint8_t *adjacent = NULL;
    int32_t n_labels = 0;
    tseg_error_clear(&err);
    check_status(tseg_store_label_adjacency(store, 0, &adjacent, &n_labels, &err), &err);
    tseg_free(adjacent);

    if (n_cells > 0) {
        int64_t shape = 1;
        double *length = calloc((size_t)n_cells, sizeof *length);
        double *boundary = calloc((size_t)n_cells, sizeof *boundary);
        int32_t n_shapes = 0;
        tseg_error_clear(&err);
        if (length && boundary)
            check_status(tseg_store_load_boundary_stats(store, &shape, 1, n_cells, length,
                                                        boundary, &n_shapes, &err),
                         &err);
        free(length);
        free(boundary);
    }

    if (n_faces_shape > 0) {
        double *sdf = calloc((size_t)n_faces_shape, sizeof *sdf);
        double *centricity = calloc((size_t)n_faces_shape, sizeof *centricity);
        double max_geodesic = 0;
        int found = 0;
        tseg_error_clear(&err);
        if (sdf && centricity) {
            check_status(tseg_store_load_shape_fields(store, 1, (uint64_t)n_cells, n_faces_shape,
                                                      sdf, centricity, &max_geodesic, &found,
                                                      &err),
                         &err);
            /* What is found is valid. */
            if (found && !(max_geodesic > 0)) abort();
            for (int32_t f = 0; found && f < n_faces_shape; f++)
                if (!(sdf[f] >= 0) || !(centricity[f] >= 0)) abort();
        }
        free(sdf);
        free(centricity);
    }

    tseg_store_summary summary;
    tseg_error_clear(&err);
    st = tseg_store_summarize(store, &summary, &err);
    check_status(st, &err);
    if (st == TSEG_OK) tseg_store_summary_free(&summary);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static tseg_store *store = NULL;
    tseg_error err;
    if (!store && tseg_store_open(":memory:", 1, &store, &err) != TSEG_OK) abort();
    input in;
    memset(&in, 0, sizeof in);
    if (!split_input(data, size, &in)) return 0;
    sqlite3 *db = store->db;
    if (sqlite3_exec(db, "PRAGMA foreign_keys = OFF; DELETE FROM boundary_stats; "
                         "DELETE FROM shape_fields; "
                         "DELETE FROM segments; DELETE FROM segmentations; DELETE FROM "
                         "signatures; DELETE FROM shapes; DELETE FROM labels; DELETE FROM "
                         "collections; INSERT INTO collections(id, name) VALUES (1, 'fuzz'); "
                         "INSERT INTO labels(id, name) VALUES (0, 'a'), (1, 'b')",
                     NULL, NULL, NULL) != SQLITE_OK)
        abort();
    const int *c = in.counts;
    int64_t shape[3] = {c[0], c[1], 0};
    int shape_blobs[2] = {0, 1};
    exec_row(db, "INSERT INTO shapes(id, collection_id, name, content_hash, n_vertices, "
                 "n_faces, vertices, faces) VALUES (1, 1, 's', 7, ?1, ?2, ?3, ?4)",
             shape, 2, &in, shape_blobs, 2);
    int64_t segmentation[2] = {c[7] % 2 + 1, c[2]};
    int adjacency_blob[1] = {2};
    exec_row(db, "INSERT INTO segmentations(id, shape_id, kind, source, n_segments, adjacency) "
                 "VALUES (1, 1, ?1, 'x.seg', ?2, ?3)",
             segmentation, 2, &in, adjacency_blob, 1);
    int64_t segment[3] = {c[4] % 4, c[3], c[7] / 2 % 3 - 1};
    int segment_blobs[2] = {3, 4};
    exec_row(db, "INSERT INTO segments(segmentation_id, segment_index, n_faces, label_id, faces, "
                 "descriptor) VALUES (1, ?1, ?2, nullif(?3, -1), ?4, ?5)",
             segment, 3, &in, segment_blobs, 2);
    int64_t signature[1] = {c[5]};
    int signature_blob[1] = {5};
    exec_row(db, "INSERT INTO signatures(shape_id, dims, data) VALUES (1, ?1, ?2)", signature,
             1, &in, signature_blob, 1);
    int64_t stats[1] = {c[6]};
    int stats_blob[1] = {6};
    exec_row(db, "INSERT INTO boundary_stats(segmentation_id, n_cells, data) VALUES (1, ?1, ?2)",
             stats, 1, &in, stats_blob, 1);
    int64_t fields[2] = {c[6], c[6] + 1};
    exec_row(db, "INSERT INTO shape_fields(shape_id, params_key, max_geodesic, data) "
                 "VALUES (1, ?1, ?2 / 7.0, ?3)",
             fields, 2, &in, stats_blob, 1);
    read_everything(store, c[6], c[1]);
    return 0;
}
