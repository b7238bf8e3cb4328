/*
 * label_components.c - X for labeling: every connected component (over face adjacency) of
 * every labeled segment of the retrieved shapes, described with its own shape's context.
 *
 * The stored labeled segments are one per label (both arms of a figure are one segment),
 * which a connected candidate can never resemble; the components are the labeled parts
 * themselves. Components smaller than min_component_fraction of the surface (stray islands)
 * are left out, and k_q of a shape becomes its number of components. For the labeling's
 * departures (docs/DESIGN.md) each component also gets its position values (centricity, for
 * label.position_weight) and, per shape, the geodesic distances between its components (the
 * relational term); each shape's labeled surface samples become a registration cloud (the
 * registration votes). Costs one describe context per retrieved shape (the SDF rays
 * dominate).
 *
 * References: method paper Sec. 4.3; describe/tseg_describe.h (the 79-D descriptor).
 */
#include "segment_int.h"

#include <math.h>
#include <string.h>

void tseg_tx_segment_position(const tseg_describe_context *ctx, const int32_t *faces, int32_t n,
                              double *out)
{
    double cbar = ctx->mean_centricity > 0 ? ctx->mean_centricity : 1.0;
    double a = 0, m1 = 0, m2 = 0;
    for (int32_t i = 0; i < n; i++) {
        double w = ctx->face_areas[faces[i]], c = ctx->centricity[faces[i]] / cbar;
        a += w;
        m1 += w * c;
        m2 += w * c * c;
    }
    double mean = a > 0 ? m1 / a : 0, var = a > 0 ? m2 / a - mean * mean : 0;
    out[0] = mean;
    out[1] = var > 0 ? sqrt(var) : 0;
}

/* The face of faces[n] whose centroid (centroids [n_faces * 3]) lies nearest the set's
   area-weighted centroid (ties: the earlier face); -1 for an empty set. */
static int32_t centre_face(const double *centroids, const double *face_areas, const int32_t *faces,
                           int32_t n)
{
    double c[3] = {0, 0, 0}, a = 0;
    for (int32_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++)
            c[k] += face_areas[faces[i]] * centroids[3 * (size_t)faces[i] + (size_t)k];
        a += face_areas[faces[i]];
    }
    for (int k = 0; k < 3 && a > 0; k++)
        c[k] /= a;
    int32_t best = n > 0 ? faces[0] : -1;
    double best_d = INFINITY;
    for (int32_t i = 0; i < n; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++) {
            double x = centroids[3 * (size_t)faces[i] + (size_t)k] - c[k];
            d += x * x;
        }
        if (d < best_d) {
            best_d = d;
            best = faces[i];
        }
    }
    return best;
}

tseg_status tseg_tx_part_distances(const tseg_mesh *mesh, const tseg_topology *topo,
                                   const double *face_areas, double mean_centricity,
                                   const int32_t *start, const int32_t *faces, int32_t n,
                                   double *out, size_t stride, tseg_error *err)
{
    double *dist =
        tseg_malloc_array((size_t)(mesh->n_faces > 0 ? mesh->n_faces : 1), sizeof(double));
    int32_t *centres = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(int32_t));
    double *centroids = tseg_malloc_array((size_t)mesh->n_faces * 3u + 1u, sizeof(double));
    if (!dist || !centres || !centroids) {
        tseg_free(dist);
        tseg_free(centres);
        tseg_free(centroids);
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    }
    double scale = mean_centricity > 0 ? mean_centricity : 1.0;
    tseg_mesh_face_centroids(mesh, centroids);
    for (int32_t a = 0; a < n; a++)
        centres[a] = centre_face(centroids, face_areas, faces + start[a], start[a + 1] - start[a]);
    tseg_free(centroids);
    tseg_status rc = TSEG_OK;
    for (int32_t b = 0; b < n && rc == TSEG_OK; b++) {
        rc = tseg_geodesic_from_faces(mesh, topo, &centres[b], 1, dist);
        if (rc != TSEG_OK) break;
        for (int32_t a = 0; a < n; a++) {
            double d = dist[centres[a]] / scale;
            out[(size_t)a * stride + (size_t)b] = isfinite(d) ? d : 1e3;
        }
    }
    tseg_free(dist);
    tseg_free(centres);
    if (rc != TSEG_OK)
        return tseg_error_set(err, rc, "transfer: geodesic distances between parts: %s",
                              tseg_status_str(rc));
    return TSEG_OK;
}

/* The columns being built, shape after shape. */
typedef struct components {
    tseg_vec desc, shp, segm, idx, labv, posv; /* per column */
    tseg_vec relv, reln;   /* per shape its n_kept x n_kept distance block, and its n_kept */
    tseg_vec partf, parts; /* scratch: the current shape's kept components' faces (CSR) */
} components;

static void components_init(components *c)
{
    tseg_vec_init(&c->desc, sizeof(double));
    tseg_vec_init(&c->shp, sizeof(int64_t));
    tseg_vec_init(&c->segm, sizeof(int64_t));
    tseg_vec_init(&c->idx, sizeof(int32_t));
    tseg_vec_init(&c->labv, sizeof(int32_t));
    tseg_vec_init(&c->posv, sizeof(double));
    tseg_vec_init(&c->relv, sizeof(double));
    tseg_vec_init(&c->reln, sizeof(int32_t));
    tseg_vec_init(&c->partf, sizeof(int32_t));
    tseg_vec_init(&c->parts, sizeof(int32_t));
}

static void components_free(components *c)
{
    tseg_vec *all[] = {&c->desc, &c->shp,  &c->segm, &c->idx,   &c->labv,
                       &c->posv, &c->relv, &c->reln, &c->partf, &c->parts};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        tseg_vec_free(all[i]);
}

/* One shape's scratch: its topology and context, and face arrays. */
typedef struct shape_work {
    tseg_topology topo;
    tseg_describe_context *ctx;
    int32_t *comp, *stack, *faces;
} shape_work;

static void shape_work_free(shape_work *w)
{
    tseg_topology_free(&w->topo);
    tseg_describe_context_destroy(w->ctx);
    tseg_free(w->comp);
    tseg_free(w->stack);
    tseg_free(w->faces);
    memset(w, 0, sizeof *w);
}

/* Append one kept component (faces [n], label) of shape s as a column. */
static tseg_status add_column(const tseg_transfer *tx, const tseg_retrieved_shape *s, shape_work *w,
                              int32_t n, int32_t label, int32_t n_kept, components *c,
                              tseg_error *err)
{
    double d[TSEG_DESCRIBE_DIMS];
    tseg_status rc = tseg_describe_segment(w->ctx, w->faces, n, d);
    if (rc != TSEG_OK)
        return tseg_error_set(err, rc, "transfer: describing a label component: %s",
                              tseg_status_str(rc));
    double pos[TSEG_LABEL_POSITION_DIMS];
    tseg_tx_segment_position(w->ctx, w->faces, n, pos);
    if (tseg_vec_append(&c->desc, d, TSEG_DESCRIBE_DIMS) != TSEG_OK ||
        tseg_vec_append(&c->posv, pos, TSEG_LABEL_POSITION_DIMS) != TSEG_OK ||
        tseg_vec_push(&c->shp, &s->id) != TSEG_OK ||
        tseg_vec_push(&c->segm, &s->label_segmentation_id) != TSEG_OK ||
        tseg_vec_push(&c->idx, &n_kept) != TSEG_OK || tseg_vec_push(&c->labv, &label) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    if (tx->params.label.relation_weight > 0) {
        int32_t at = (int32_t)c->partf.size;
        if (tseg_vec_push(&c->parts, &at) != TSEG_OK ||
            tseg_vec_append(&c->partf, w->faces, (size_t)n) != TSEG_OK)
            return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    }
    return TSEG_OK;
}

/* The components of shape r (flood fill over faces of one labeled segment); *out_n_kept. */
static tseg_status shape_components(tseg_transfer *tx, int32_t r, shape_work *w, components *c,
                                    int32_t *out_n_kept, tseg_error *err)
{
    const tseg_retrieved_shape *s = &tx->retrieval.shapes[r];
    const int32_t *face_seg = s->face_segment;
    int32_t n_faces = s->mesh.n_faces, n_lab = s->n_label_segments;
    for (int32_t f = 0; f < n_faces; f++)
        w->comp[f] = -1;
    int32_t n_comp = 0, n_kept = 0;
    c->partf.size = c->parts.size = 0;
    for (int32_t f0 = 0; f0 < n_faces; f0++) {
        if (w->comp[f0] >= 0) continue;
        int32_t seg = face_seg[f0], top = 0, n = 0;
        double area = 0;
        w->comp[f0] = n_comp;
        w->stack[top++] = f0;
        while (top > 0) {
            int32_t f = w->stack[--top];
            w->faces[n++] = f;
            area += w->ctx->face_areas[f];
            for (int e = 0; e < 3; e++) {
                int32_t g = w->topo.face_neighbors[3 * (size_t)f + (size_t)e];
                if (g >= 0 && w->comp[g] < 0 && face_seg[g] == seg) {
                    w->comp[g] = n_comp;
                    w->stack[top++] = g;
                }
            }
        }
        n_comp++;
        int32_t label = seg >= 0 && seg < n_lab ? s->segment_label[seg] : -1;
        if (label < 0 || area < tx->params.min_component_fraction * w->ctx->total_area) continue;
        tseg_status rc = add_column(tx, s, w, n, label, n_kept, c, err);
        if (rc != TSEG_OK) return rc;
        n_kept++;
    }
    *out_n_kept = n_kept;
    return TSEG_OK;
}

/* Shape r: context, registration cloud, components, and their distance block. */
static tseg_status add_shape(tseg_transfer *tx, int32_t r, components *c, tseg_error *err)
{
    const tseg_retrieved_shape *s = &tx->retrieval.shapes[r];
    int32_t n_faces = s->mesh.n_faces;
    shape_work w;
    memset(&w, 0, sizeof w);
    tseg_status rc = tseg_topology_build(&s->mesh, &w.topo, err);
    if (rc == TSEG_OK)
        rc = tseg_describe_context_create(&s->mesh, &w.topo, &tx->params.describe, NULL, &w.ctx,
                                          err);
    if (rc != TSEG_OK) goto done;
    w.comp = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    w.stack = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    w.faces = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    if (!w.comp || !w.stack || !w.faces) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    if (tx->spatial) {
        /* the shape's labeled cloud for the registration votes (comp as scratch) */
        for (int32_t f = 0; f < n_faces; f++) {
            int32_t seg = s->face_segment[f];
            w.comp[f] = seg >= 0 && seg < s->n_label_segments ? s->segment_label[seg] : -1;
        }
        rc = tseg_spatial_cloud_build(w.ctx, w.comp, TSEG_SPATIAL_REFERENCE_POINTS, &tx->spatial[r],
                                      err);
        if (rc == TSEG_NUMERIC) { /* samples spanning no volume: this shape does not vote */
            tseg_error_clear(err);
            rc = TSEG_OK;
        }
        if (rc != TSEG_OK) goto done;
    }
    int32_t n_kept = 0;
    rc = shape_components(tx, r, &w, c, &n_kept, err);
    if (rc != TSEG_OK) goto done;
    if (tx->params.label.relation_weight > 0 && n_kept > 0) {
        size_t nk = (size_t)n_kept, at_block = c->relv.size;
        int32_t at = (int32_t)c->partf.size;
        if (tseg_vec_push(&c->parts, &at) != TSEG_OK ||
            tseg_vec_push(&c->reln, &n_kept) != TSEG_OK ||
            tseg_vec_reserve(&c->relv, at_block + nk * nk) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        c->relv.size = at_block + nk * nk; /* part_distances writes every entry */
        rc = tseg_tx_part_distances(&s->mesh, &w.topo, w.ctx->face_areas, w.ctx->mean_centricity,
                                    (const int32_t *)c->parts.data, (const int32_t *)c->partf.data,
                                    n_kept, (double *)c->relv.data + at_block, nk, err);
        if (rc != TSEG_OK) goto done;
    }
    tx->kq[r] = n_kept > 0 ? n_kept : 1;
done:
    shape_work_free(&w);
    return rc;
}

/* The per-shape distance blocks on the diagonal of tx->column_relation [n * n]. */
static tseg_status relation_matrix(tseg_transfer *tx, const components *c, size_t n,
                                   tseg_error *err)
{
    tx->column_relation = tseg_malloc_array(n * n, sizeof(double));
    if (!tx->column_relation) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    for (size_t t = 0; t < n * n; t++)
        tx->column_relation[t] = NAN;
    /* each shape's columns are consecutive */
    const double *blk = c->relv.data;
    size_t first = 0;
    for (size_t k = 0; k < c->reln.size; k++) {
        size_t nk = (size_t)((const int32_t *)c->reln.data)[k];
        for (size_t a = 0; a < nk; a++)
            for (size_t b = 0; b < nk; b++)
                tx->column_relation[(first + a) * n + first + b] = *blk++;
        first += nk;
    }
    return TSEG_OK;
}

tseg_status tseg_tx_label_components(tseg_transfer *tx, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_segment_set *set = &tx->segments;
    tseg_retrieval *ret = &tx->retrieval;
    components c;
    components_init(&c);
    memset(set, 0, sizeof *set);
    tseg_tx_free_spatial(tx);
    if ((tx->params.label.spatial_weight > 0 || tx->params.label.spatial_refine > 0) &&
        tx->n_retrieved > 0) {
        tx->spatial = tseg_calloc((size_t)tx->n_retrieved, sizeof *tx->spatial);
        if (!tx->spatial) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        tx->n_spatial = tx->n_retrieved;
    }
    for (int32_t r = 0; r < tx->n_retrieved && rc == TSEG_OK; r++) {
        const tseg_retrieved_shape *s = &ret->shapes[r];
        if (!s->face_segment || s->mesh.n_faces < 1) continue; /* no labels: no column */
        rc = add_shape(tx, r, &c, err);
    }
    if (rc != TSEG_OK) goto done;
    size_t n = c.shp.size;
    set->n = (int64_t)n;
    set->dims = TSEG_DESCRIBE_DIMS;
    set->descriptors = n ? tseg_vec_release(&c.desc) : tseg_calloc(1, sizeof(double));
    set->shape_ids = n ? tseg_vec_release(&c.shp) : tseg_calloc(1, sizeof(int64_t));
    set->segmentation_ids = n ? tseg_vec_release(&c.segm) : tseg_calloc(1, sizeof(int64_t));
    set->segment_index = n ? tseg_vec_release(&c.idx) : tseg_calloc(1, sizeof(int32_t));
    set->label_ids = n ? tseg_vec_release(&c.labv) : tseg_calloc(1, sizeof(int32_t));
    set->segment_ids = tseg_calloc(n ? n : 1, sizeof(int64_t)); /* not stored rows: 0 */
    tx->column_position = n ? tseg_vec_release(&c.posv) : NULL;
    /* the vocabulary moves over */
    set->n_labels = ret->segments.n_labels;
    set->label_names = ret->segments.label_names;
    ret->segments.label_names = NULL;
    ret->segments.n_labels = 0;
    if (!set->descriptors || !set->shape_ids || !set->segmentation_ids || !set->segment_index ||
        !set->label_ids || !set->segment_ids) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    if (tx->params.label.relation_weight > 0 && n > 0) rc = relation_matrix(tx, &c, n, err);
done:
    components_free(&c);
    if (rc != TSEG_OK) {
        tseg_segment_set_free(set);
        tseg_tx_free_spatial(tx);
        tseg_free(tx->column_position);
        tx->column_position = NULL;
        tseg_free(tx->column_relation);
        tx->column_relation = NULL;
    }
    return rc;
}
