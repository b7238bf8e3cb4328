/*
 * store_segmentations.c - segmentation rows: inserting a segmentation (its segment rows,
 * face sets and the segment adjacency), and reading segmentations back per face.
 *
 * A segmentation stores each segment's faces in ascending order and, once per segmentation,
 * the pairs of segments that share a mesh edge (the adjacency BLOB of sql/README.md), from
 * which tseg_store_label_adjacency learns which labels touch. The face pairs of a shape are
 * cached on the handle, so the edge sort runs once for all of its segmentations.
 *
 * References: method paper Sec. 3 (the database of segmented shapes), Sec. 4.3, Eq. 7 (label
 * pairs never adjacent in the database).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    tseg_status st = tseg_store_int_stmt(store, STMT_SHAPE_FACES, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_int64(stmt, 1, shape_id);
    int rc = sqlite3_step(stmt);
    if (rc == SQLITE_DONE) {
        tseg_store_int_done(stmt);
        return tseg_error_set(err, TSEG_NOTFOUND, "%s: no shape with id %lld", store->path,
                              (long long)shape_id);
    }
    if (rc != SQLITE_ROW) {
        st = tseg_store_int_fail(store, rc, err, "reading a shape's faces");
        tseg_store_int_done(stmt);
        return st;
    }
    int32_t n_faces = sqlite3_column_int(stmt, 0);
    const void *blob = sqlite3_column_blob(stmt, 1);
    size_t bytes = (size_t)sqlite3_column_bytes(stmt, 1);
    if (n_faces <= 0 || bytes != (size_t)n_faces * 3 * sizeof(int32_t) || !blob) {
        tseg_store_int_done(stmt);
        return tseg_error_set(err, TSEG_DB, "%s: shape %lld: faces BLOB has %zu bytes for %d "
                              "faces", store->path, (long long)shape_id, bytes, n_faces);
    }
    int32_t *faces = tseg_malloc_array((size_t)n_faces * 3, sizeof(int32_t));
    if (!faces) {
        tseg_store_int_done(stmt);
        return tseg_store_int_nomem(err, "reading a shape's faces");
    }
    tseg_blob_get_i32(faces, blob, (size_t)n_faces * 3);
    tseg_store_int_done(stmt);
    *out_n_faces = n_faces;
    *out_faces = faces;
    return TSEG_OK;
}

static tseg_status find_segmentation(tseg_store *store, int64_t shape_id, const char *source,
                                     int64_t *out_id, tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_status st = tseg_store_int_stmt(store, STMT_SEGMENTATION_FIND, &stmt, err);
    if (st != TSEG_OK) return st;
    sqlite3_bind_int64(stmt, 1, shape_id);
    sqlite3_bind_text(stmt, 2, source, -1, SQLITE_TRANSIENT);
    return tseg_store_int_select_id(store, stmt, out_id, err, "looking up a segmentation");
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
        tseg_store_int_drop_pairs(store);
        st = load_shape_faces(store, shape_id, &shape_n_faces, &shape_faces, err);
        if (st != TSEG_OK) goto done;
        st = face_adjacency(shape_faces, shape_n_faces, &store->face_pairs,
                            &store->n_face_pairs);
        if (st != TSEG_OK) {
            st = tseg_store_int_nomem(err, doing);
            goto done;
        }
        if (!store->face_pairs) {
            /* no shared edge at all: keep a 1-element sentinel so the cache is valid */
            store->face_pairs = tseg_calloc(2, sizeof(int32_t));
            if (!store->face_pairs) {
                st = tseg_store_int_nomem(err, doing);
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
        st = tseg_store_int_nomem(err, doing);
        goto done;
    }
    /* Counting sort of faces by segment: faces of segment s are order[start[s]..start[s+1]),
       ascending because faces are visited in order. */
    order = tseg_malloc_array((size_t)n_faces, sizeof *order);
    start = tseg_calloc((size_t)n_segments + 1, sizeof *start);
    if (!order || !start) {
        st = tseg_store_int_nomem(err, doing);
        goto done;
    }
    for (int32_t f = 0; f < n_faces; f++) start[face_segment[f] + 1]++;
    for (int32_t s = 0; s < n_segments; s++) start[s + 1] += start[s];
    {
        int32_t *fill = tseg_malloc_array((size_t)n_segments, sizeof *fill);
        if (!fill) {
            st = tseg_store_int_nomem(err, doing);
            goto done;
        }
        memcpy(fill, start, (size_t)n_segments * sizeof *fill);
        for (int32_t f = 0; f < n_faces; f++) order[fill[face_segment[f]]++] = f;
        tseg_free(fill);
    }

    st = tseg_store_int_stmt(store, STMT_SEGMENTATION_INSERT, &stmt, err);
    if (st != TSEG_OK) goto done;
    int rc = sqlite3_bind_int64(stmt, 1, shape_id);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, (int)kind);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(stmt, 3, source, -1, SQLITE_TRANSIENT);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 4, n_segments);
    if (rc == SQLITE_OK) rc = tseg_store_int_bind_i32(stmt, 5, pairs, (size_t)n_pairs * 2);
    st = tseg_store_int_bind_ok(store, rc, err, doing);
    if (st == TSEG_OK) {
        rc = sqlite3_step(stmt);
        if (rc != SQLITE_DONE) st = tseg_store_int_fail(store, rc, err, doing);
    }
    tseg_store_int_done(stmt);
    if (st != TSEG_OK) goto done;
    int64_t segmentation_id = sqlite3_last_insert_rowid(store->db);

    for (int32_t s = 0; s < n_segments; s++) {
        int64_t lid = -1;
        if (segment_labels && segment_labels[s]) {
            st = tseg_store_int_label_id(store, segment_labels[s], &lid, err);
            if (st != TSEG_OK) goto done;
        }
        st = tseg_store_int_stmt(store, STMT_SEGMENT_INSERT, &stmt, err);
        if (st != TSEG_OK) goto done;
        int32_t count = start[s + 1] - start[s];
        rc = sqlite3_bind_int64(stmt, 1, segmentation_id);
        if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 2, s);
        if (rc == SQLITE_OK) rc = sqlite3_bind_int(stmt, 3, count);
        if (rc == SQLITE_OK) rc = tseg_store_int_bind_i32(stmt, 4, order + start[s], (size_t)count);
        if (rc == SQLITE_OK && lid >= 0) rc = sqlite3_bind_int64(stmt, 5, lid);
        if (rc == SQLITE_OK)
            rc = tseg_store_int_bind_f64(stmt, 6,
                                         descriptors + (size_t)s * TSEG_INDEX_DESCRIPTOR_DIMS,
                                         TSEG_INDEX_DESCRIPTOR_DIMS);
        st = tseg_store_int_bind_ok(store, rc, err, doing);
        if (st == TSEG_OK) {
            rc = sqlite3_step(stmt);
            if (rc != SQLITE_DONE) st = tseg_store_int_fail(store, rc, err, doing);
        }
        tseg_store_int_done(stmt);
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
    tseg_status st = tseg_store_int_savepoint_begin(store, err);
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
    return tseg_store_int_savepoint_end(store, st, err);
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

tseg_status tseg_store_list_segmentations(tseg_store *store, int64_t shape_id,
                                          tseg_segmentation_info **out_list, int32_t *out_n,
                                          tseg_error *err)
{
    sqlite3_stmt *stmt = NULL;
    tseg_vec list;
    tseg_vec_init(&list, sizeof(tseg_segmentation_info));
    *out_list = NULL;
    *out_n = 0;
    tseg_status st = tseg_store_int_stmt(store, STMT_SEGMENTATION_LIST, &stmt, err);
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
            st = tseg_store_int_nomem(err, "listing segmentations");
            break;
        }
    }
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, "listing segmentations");
    tseg_store_int_done(stmt);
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
    if (rc != SQLITE_OK) return tseg_store_int_fail(store, rc, err, "loading a segmentation");
    sqlite3_bind_int64(stmt, 1, segmentation_id);
    rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) n_faces = sqlite3_column_int(stmt, 0);
    sqlite3_finalize(stmt);
    if (rc == SQLITE_DONE)
        return tseg_error_set(err, TSEG_NOTFOUND, "%s: no segmentation with id %lld",
                              store->path, (long long)segmentation_id);
    if (rc != SQLITE_ROW) return tseg_store_int_fail(store, rc, err, "loading a segmentation");
    if (n_faces <= 0)
        return tseg_error_set(err, TSEG_DB, "%s: segmentation %lld: shape has %d faces",
                              store->path, (long long)segmentation_id, n_faces);
    face_segment = tseg_malloc_array((size_t)n_faces, sizeof *face_segment);
    if (!face_segment) return tseg_store_int_nomem(err, "loading a segmentation");
    for (int32_t f = 0; f < n_faces; f++) face_segment[f] = -1;

    st = tseg_store_int_stmt(store, STMT_SEGMENT_FACES, &stmt, err);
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
    if (st == TSEG_OK && rc != SQLITE_DONE)
        st = tseg_store_int_fail(store, rc, err, "loading segments");
    tseg_store_int_done(stmt);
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
