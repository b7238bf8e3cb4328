/*
 * retrieve.c - a query's retrieved shapes from the store and the nearest-neighbour index, as
 * the plain tseg_retrieval the transfer consumes (describe/tseg_retrieval.h).
 *
 * The ranking is asked for 4 n shapes so that shapes without a segmentation of the wanted
 * kind, and stored twins of a left-out shape (the same mesh, by content hash), can be skipped; the first n usable ones are kept (with the category filter, only
 * those of the first usable shape's category, so fewer may remain). For labeling each kept
 * shape also brings its mesh and its first labeled segmentation (per face the segment, per
 * segment its label), and the retrieval the database's label adjacency.
 *
 * References: method paper Sec. 3 ("the shapes ranked in top 10").
 */
#include "tseg_index.h"

#include <math.h>
#include <string.h>

/* The shape list's entry of a shape id, or NULL. */
static const tseg_shape_info *shape_of(const tseg_shape_list *shapes, int64_t id)
{
    for (int64_t k = 0; k < shapes->n; k++)
        if (shapes->shapes[k].id == id) return &shapes->shapes[k];
    return NULL;
}

static const char *category_of(const tseg_shape_list *shapes, int64_t id, const char **name)
{
    *name = "?";
    for (int64_t k = 0; k < shapes->n; k++)
        if (shapes->shapes[k].id == id) {
            if (shapes->shapes[k].name) *name = shapes->shapes[k].name;
            return shapes->shapes[k].category && shapes->shapes[k].category[0]
                       ? shapes->shapes[k].category
                       : NULL;
        }
    return NULL;
}

/* Shape s's segmentations of the kind (ids and counts); *out_n 0 when it has none. */
static tseg_status shape_segmentations(tseg_store *store, tseg_retrieved_shape *s,
                                       tseg_segmentation_kind kind, tseg_error *err)
{
    tseg_segmentation_info *segms = NULL;
    int32_t n_segms = 0;
    tseg_status rc = tseg_store_list_segmentations(store, s->id, &segms, &n_segms, err);
    if (rc != TSEG_OK) return rc;
    s->segmentation_ids = tseg_malloc_array((size_t)(n_segms > 0 ? n_segms : 1), sizeof(int64_t));
    s->segment_counts = tseg_malloc_array((size_t)(n_segms > 0 ? n_segms : 1), sizeof(int32_t));
    if (!s->segmentation_ids || !s->segment_counts) {
        tseg_free(segms);
        return tseg_error_set(err, TSEG_NOMEM, "retrieve: out of memory");
    }
    s->n_segmentations = 0;
    for (int32_t k = 0; k < n_segms; k++) {
        if (segms[k].kind != kind) continue;
        s->segmentation_ids[s->n_segmentations] = segms[k].id;
        s->segment_counts[s->n_segmentations] = segms[k].n_segments;
        s->n_segmentations++;
    }
    tseg_free(segms);
    return TSEG_OK;
}

static void shape_free(tseg_retrieved_shape *s)
{
    tseg_free(s->name);
    tseg_free(s->category);
    tseg_free(s->segmentation_ids);
    tseg_free(s->segment_counts);
    memset(s, 0, sizeof *s);
}

/* The ranking scan: out->shapes, n_shapes, n_usable, n_skipped. */
static tseg_status scan_ranking(tseg_store *store, const tseg_shape_list *shapes,
                                const int64_t *ids, const double *dists, int32_t n_found,
                                const tseg_retrieval_request *req, tseg_retrieval *out,
                                tseg_error *err)
{
    const char *kept_category = NULL;
    int have_category = 0;
    /* the excluded shape's twins (the same mesh stored under another name) are left out too */
    const tseg_shape_info *excluded = shape_of(shapes, req->exclude_shape_id);
    for (int32_t r = 0; r < n_found && out->n_usable < req->n_shapes; r++) {
        const tseg_shape_info *candidate = shape_of(shapes, ids[r]);
        if (excluded && candidate && candidate->content_hash == excluded->content_hash) {
            out->n_twins++;
            continue;
        }
        tseg_retrieved_shape s;
        memset(&s, 0, sizeof s);
        s.id = ids[r];
        s.distance = dists[r];
        tseg_status rc = shape_segmentations(store, &s, req->kind, err);
        if (rc != TSEG_OK) {
            shape_free(&s);
            return rc;
        }
        if (s.n_segmentations == 0) {
            out->n_skipped++;
            shape_free(&s);
            continue;
        }
        out->n_usable++;
        const char *name = NULL, *category = category_of(shapes, s.id, &name);
        if (req->same_category && category) {
            /* the first categorized usable shape decides; uncategorized ones always stay */
            if (!have_category) {
                kept_category = category;
                have_category = 1;
            }
            if (strcmp(category, kept_category) != 0) {
                shape_free(&s);
                continue;
            }
        }
        s.name = tseg_strdup(name);
        s.category = category ? tseg_strdup(category) : NULL;
        if (!s.name || (category && !s.category)) {
            shape_free(&s);
            return tseg_error_set(err, TSEG_NOMEM, "retrieve: out of memory");
        }
        out->shapes[out->n_shapes++] = s;
    }
    return TSEG_OK;
}

/* Shape s's mesh and first labeled segmentation (segment -> label from out->segments). */
static tseg_status load_labels(tseg_store *store, const tseg_segment_set *lab,
                               tseg_retrieved_shape *s, tseg_error *err)
{
    int64_t segmentation = 0;
    int32_t n_lab = 0;
    for (int64_t c = 0; c < lab->n; c++)
        if (lab->shape_ids[c] == s->id) {
            if (!segmentation) segmentation = lab->segmentation_ids[c];
            if (lab->segmentation_ids[c] == segmentation && lab->segment_index[c] + 1 > n_lab)
                n_lab = lab->segment_index[c] + 1;
        }
    if (!segmentation) return TSEG_OK; /* no labels: contributes no column */
    int32_t n_faces = 0;
    tseg_status rc =
        tseg_store_load_face_segments(store, segmentation, &s->face_segment, &n_faces, err);
    if (rc == TSEG_OK) rc = tseg_store_load_mesh(store, s->id, &s->mesh, err);
    if (rc != TSEG_OK) return rc;
    if (s->mesh.n_faces != n_faces)
        return tseg_error_set(err, TSEG_DB,
                              "retrieve: labels of shape %lld cover %d faces, "
                              "the mesh has %d",
                              (long long)s->id, (int)n_faces, (int)s->mesh.n_faces);
    s->segment_label = tseg_malloc_array((size_t)(n_lab > 0 ? n_lab : 1), sizeof(int32_t));
    if (!s->segment_label) return tseg_error_set(err, TSEG_NOMEM, "retrieve: out of memory");
    for (int32_t i = 0; i < n_lab; i++)
        s->segment_label[i] = -1;
    for (int64_t c = 0; c < lab->n; c++)
        if (lab->segmentation_ids[c] == segmentation && lab->segment_index[c] >= 0 &&
            lab->segment_index[c] < n_lab)
            s->segment_label[lab->segment_index[c]] = lab->label_ids[c];
    s->label_segmentation_id = segmentation;
    s->n_label_segments = n_lab;
    return TSEG_OK;
}

/* Segments, boundary statistics and (with_labels) meshes, labels and label adjacency of the
   kept shapes. */
static tseg_status load_shape_data(tseg_store *store, const tseg_retrieval_request *req,
                                   tseg_retrieval *out, tseg_error *err)
{
    int32_t n = out->n_shapes;
    int64_t *kept = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(int64_t));
    if (!kept) return tseg_error_set(err, TSEG_NOMEM, "retrieve: out of memory");
    for (int32_t r = 0; r < n; r++)
        kept[r] = out->shapes[r].id;
    tseg_status rc =
        tseg_store_load_segments(store, kept, n, 1u << (unsigned)req->kind, &out->segments, err);
    if (rc == TSEG_OK)
        rc = tseg_store_load_boundary_stats(store, kept, n, TSEG_BOUNDARY_CELLS,
                                            out->boundary_length, out->boundary_cut,
                                            &out->n_boundary_shapes, err);
    tseg_free(kept);
    if (rc != TSEG_OK || !req->with_labels) return rc;
    for (int32_t r = 0; r < n && rc == TSEG_OK; r++)
        rc = load_labels(store, &out->segments, &out->shapes[r], err);
    if (rc == TSEG_OK)
        rc = tseg_store_label_adjacency(store, req->exclude_shape_id, &out->label_adjacent,
                                        &out->n_adjacency_labels, err);
    return rc;
}

tseg_status tseg_index_retrieve(tseg_store *store, const tseg_nn_index *index,
                                const double *signature, const tseg_retrieval_request *req,
                                tseg_retrieval *out, tseg_error *err)
{
    memset(out, 0, sizeof *out);
    if (!store || !index || !signature || !req || req->n_shapes < 1)
        return tseg_error_set(err, TSEG_INVAL, "retrieve: no store, index or signature");
    if (req->kind != TSEG_SEGMENTATION_HUMAN && req->kind != TSEG_SEGMENTATION_LABELS)
        return tseg_error_set(err, TSEG_INVAL, "retrieve: unknown segmentation kind %d",
                              (int)req->kind);
    out->kind = req->kind;
    out->exclude_shape_id = req->exclude_shape_id;
    out->n_wanted = req->n_shapes;
    out->spread_quantile = req->spread_quantile;
    out->spread = NAN;
    int32_t ask = req->n_shapes * 4; /* room to skip shapes without usable segmentations */
    int64_t *ids = tseg_malloc_array((size_t)ask, sizeof(int64_t));
    double *dists = tseg_malloc_array((size_t)ask, sizeof(double));
    out->shapes = tseg_calloc((size_t)req->n_shapes, sizeof *out->shapes);
    tseg_shape_list shapes;
    memset(&shapes, 0, sizeof shapes);
    tseg_status rc = TSEG_OK;
    if (!ids || !dists || !out->shapes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "retrieve: out of memory");
        goto done;
    }
    rc = tseg_nn_index_require_dims(index, tseg_store_path(store), TSEG_SIGNATURE_DIMS, err);
    if (rc == TSEG_OK)
        rc = tseg_nn_index_query(index, signature, ask, req->exclude_shape_id, ids, dists,
                                 &out->n_considered, err);
    if (rc == TSEG_OK) rc = tseg_store_list_shapes(store, &shapes, err);
    if (rc == TSEG_OK)
        rc = scan_ranking(store, &shapes, ids, dists, out->n_considered, req, out, err);
    if (rc == TSEG_OK) rc = load_shape_data(store, req, out, err);
    if (rc == TSEG_OK && req->spread_quantile > 0)
        out->spread = tseg_nn_index_spread(index, req->spread_quantile);
done:
    tseg_free(ids);
    tseg_free(dists);
    tseg_shape_list_free(&shapes);
    if (rc != TSEG_OK) tseg_retrieval_free(out);
    return rc;
}
