/*
 * label_terms.c - the labeling ILP's costs (Eq. 7-8 and the departures of docs/DESIGN.md):
 * segment adjacency, the pair costs (Eq. 7's nonadjacent penalty and the relational term),
 * the unary costs (Eq. 7 from the label codes, blended with the nearest-part votes), the
 * sibling labels and the label counts.
 *
 * Label codes: the output segments are reconstructed again (Eq. 1) from the label
 * components, both with the position values appended (label.position_weight): an upper and a
 * lower leg, or a head and a hand, which the 79-D descriptor hardly tells apart, differ by
 * where they sit on the shape.
 *
 * Nearest-part votes: Eq. 7's two labels and the two largest vote shares of at least
 * nearest_floor cost (1 - nearest_mix) * Eq. 7's cost (1 outside its two) + nearest_mix *
 * (1 - share): one shape, one vote, so a label is neither favoured because one shape holds
 * many parts of it nor lost because the L1 code spent its weight on a single column.
 *
 * References: method paper Sec. 4.3, Eq. 7-8.
 */
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int compare_int64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

tseg_status tseg_segment_adjacency(const tseg_topology *topology, const int32_t *face_segment,
                                   int32_t n_segments, int32_t **out_edges, int32_t *out_n_edges)
{
    *out_edges = NULL;
    *out_n_edges = 0;
    if (n_segments < 1) return TSEG_OK;
    /* Every cut edge gives a (a < b) key; sorted and made unique. */
    tseg_vec pairs;
    tseg_vec_init(&pairs, sizeof(int64_t));
    for (int32_t f = 0; f < topology->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = topology->face_neighbors[3 * (size_t)f + (size_t)e];
            if (g <= f) continue; /* each edge once; -1 = boundary */
            int32_t a = face_segment[f], b = face_segment[g];
            if (a == b) continue;
            if (a > b) {
                int32_t t = a;
                a = b;
                b = t;
            }
            int64_t key = (int64_t)a * (int64_t)n_segments + b;
            if (tseg_vec_push(&pairs, &key) != TSEG_OK) {
                tseg_vec_free(&pairs);
                return TSEG_NOMEM;
            }
        }
    int64_t *keys = pairs.data;
    size_t n = pairs.size;
    if (n > 1) qsort(keys, n, sizeof *keys, compare_int64);
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (u == 0 || keys[i] != keys[u - 1]) keys[u++] = keys[i];
    int32_t *edges = tseg_malloc_array(u > 0 ? 2 * u : 1, sizeof(int32_t));
    if (!edges) {
        tseg_vec_free(&pairs);
        return TSEG_NOMEM;
    }
    for (size_t i = 0; i < u; i++) {
        edges[2 * i] = (int32_t)(keys[i] / n_segments);
        edges[2 * i + 1] = (int32_t)(keys[i] % n_segments);
    }
    tseg_vec_free(&pairs);
    *out_edges = edges;
    *out_n_edges = (int32_t)u;
    return TSEG_OK;
}

/*
 * The relational term (label.relation_weight) added to cost[n_edges][L][L]: for segment pair
 * t = (i, j) and labels (p, q), w / (S - 1) times the mean over the retrieved shapes that hold
 * two distinct components a (label p) and b (label q) of min |d_ij - D_ab|, d and D the
 * geodesic distances between the parts over the mean centricity (tseg_tx_part_distances,
 * each symmetrized; D from label_components.c), each difference capped at 1 (parts on
 * different connected components are 1e3 apart, which would otherwise outweigh everything
 * else). Label pairs p != q that no retrieved shape holds pay nothing here. p == q with no shape
 * holding two components of the label: nothing for adjacent segments (two pieces of one over-cut
 * part, e.g. a table top cut in two), and w min(d, 1) for segments apart, as if D = 0: otherwise
 * one label that never pairs with itself would be free of every relational cost, and giving it to
 * many segments the cheapest way out (both lenses of a pair of glasses labeled "middle"). Dividing
 * by S - 1 keeps one segment's relational cost, summed over its partners, on the scale of its unary
 * cost (<= 1).
 */
static tseg_status relation_costs(const tseg_transfer *tx, int32_t n_edges, int32_t n_adjacent,
                                  const int32_t *edges, double *cost, tseg_error *err)
{
    int32_t L = tx->n_labels, S = tx->n_segments, R = tx->n_retrieved;
    size_t n_cols = (size_t)tx->segments.n, per = (size_t)L * (size_t)L;
    double w = tx->params.label.relation_weight / (double)(S > 1 ? S - 1 : 1);
    int32_t *start = NULL, *faces = NULL, *order = NULL, *shape_start = NULL;
    double *dseg = NULL, *sum = NULL, *best = NULL;
    int32_t *cnt = NULL;
    tseg_status rc = TSEG_OK;
    if (!tx->column_relation || S < 2 || n_edges < 1) return TSEG_OK;
    if (tseg_tx_group_faces(S, tx->mesh->n_faces, tx->face_segment, &start, &faces) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    dseg = tseg_malloc_array((size_t)S * (size_t)S, sizeof(double));
    order = tseg_malloc_array(n_cols ? n_cols : 1, sizeof(int32_t));
    shape_start = tseg_calloc((size_t)R + 1, sizeof(int32_t));
    sum = tseg_malloc_array(per, sizeof(double));
    best = tseg_malloc_array(per, sizeof(double));
    cnt = tseg_malloc_array(per, sizeof(int32_t));
    if (!dseg || !order || !shape_start || !sum || !best || !cnt) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t i = 0; i < S; i++)
        if (start[i + 1] == start[i]) goto done; /* an empty segment: no relations at all */
    rc =
        tseg_tx_part_distances(tx->mesh, &tx->topology, tx->context->face_areas,
                               tx->context->mean_centricity, start, faces, S, dseg, (size_t)S, err);
    if (rc != TSEG_OK) goto done;
    /* the labeled columns grouped by retrieved shape, in rank order */
    int32_t n_order = 0;
    for (int32_t r = 0; r < R; r++) {
        shape_start[r] = n_order;
        for (size_t c = 0; c < n_cols; c++)
            if (tx->segments.shape_ids[c] == tx->retrieval.shapes[r].id &&
                tx->column_labels[c] >= 0 && tx->column_labels[c] < L)
                order[n_order++] = (int32_t)c;
    }
    shape_start[R] = n_order;
    for (int32_t t = 0; t < n_edges; t++) {
        int32_t i = edges[2 * t], j = edges[2 * t + 1];
        double d = 0.5 * (dseg[(size_t)i * (size_t)S + (size_t)j] +
                          dseg[(size_t)j * (size_t)S + (size_t)i]);
        for (size_t pq = 0; pq < per; pq++)
            sum[pq] = 0, cnt[pq] = 0;
        for (int32_t r = 0; r < R; r++) {
            for (size_t pq = 0; pq < per; pq++)
                best[pq] = INFINITY;
            for (int32_t u = shape_start[r]; u < shape_start[r + 1]; u++)
                for (int32_t v = shape_start[r]; v < shape_start[r + 1]; v++) {
                    if (u == v) continue;
                    size_t a = (size_t)order[u], b = (size_t)order[v];
                    double D = 0.5 * (tx->column_relation[a * n_cols + b] +
                                      tx->column_relation[b * n_cols + a]);
                    if (!isfinite(D)) continue;
                    size_t pq =
                        (size_t)tx->column_labels[a] * (size_t)L + (size_t)tx->column_labels[b];
                    double e = fmin(fabs(d - D), 1.0);
                    if (e < best[pq]) best[pq] = e;
                }
            for (size_t pq = 0; pq < per; pq++)
                if (isfinite(best[pq])) sum[pq] += best[pq], cnt[pq]++;
        }
        for (size_t pq = 0; pq < per; pq++) {
            if (cnt[pq] > 0)
                cost[(size_t)t * per + pq] += w * sum[pq] / (double)cnt[pq];
            else if (pq % ((size_t)L + 1) == 0 && t >= n_adjacent) /* p == q, apart */
                cost[(size_t)t * per + pq] += w * fmin(d, 1.0);
        }
    }
done:
    tseg_free(start);
    tseg_free(faces);
    tseg_free(dseg);
    tseg_free(order);
    tseg_free(shape_start);
    tseg_free(sum);
    tseg_free(best);
    tseg_free(cnt);
    return rc;
}

/*
 * The pair costs per segment pair [n_edges][L][L]: adjacent pairs (*edges on entry) pay
 * nonadjacent_penalty where `compat` says the labels never touch in the database; with the
 * relational term (relation_weight > 0, at least relation_min_segments segments) every other
 * segment pair is appended to *edges and every pair pays the relational cost.
 */
tseg_status tseg_tx_label_pair_costs(const tseg_transfer *tx, const uint8_t *compat,
                                     int32_t **edges, int32_t *n_edges, double **out_cost,
                                     tseg_error *err)
{
    const tseg_label_params *lp = &tx->params.label;
    int32_t L = tx->n_labels, S = tx->n_segments;
    *out_cost = NULL;
    int use_rel =
        lp->relation_weight > 0 && S > 1 && S >= lp->relation_min_segments && tx->column_relation;
    int32_t n_adjacent = *n_edges; /* the adjacent pairs stay first */
    if (use_rel) {
        uint8_t *adjacent = tseg_calloc((size_t)S * (size_t)S, 1);
        if (!adjacent) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        for (int32_t t = 0; t < *n_edges; t++) {
            int32_t i = (*edges)[2 * t], j = (*edges)[2 * t + 1];
            adjacent[(size_t)i * (size_t)S + (size_t)j] =
                adjacent[(size_t)j * (size_t)S + (size_t)i] = 1;
        }
        int32_t n_all = (int32_t)((int64_t)S * (S - 1) / 2);
        int32_t *grown = tseg_realloc_array(*edges, (size_t)n_all * 2u, sizeof(int32_t));
        if (!grown) {
            tseg_free(adjacent);
            return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        }
        *edges = grown;
        int32_t t = *n_edges;
        for (int32_t i = 0; i < S; i++)
            for (int32_t j = i + 1; j < S; j++)
                if (!adjacent[(size_t)i * (size_t)S + (size_t)j]) {
                    grown[2 * t] = i;
                    grown[2 * t + 1] = j;
                    t++;
                }
        *n_edges = t;
        tseg_free(adjacent);
    }
    size_t per = (size_t)L * (size_t)L;
    double *cost = tseg_malloc_array(*n_edges > 0 ? (size_t)*n_edges * per : 1, sizeof(double));
    if (!cost) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    for (int32_t t = 0; t < *n_edges; t++)
        for (int32_t p = 0; p < L; p++)
            for (int32_t q = 0; q < L; q++) {
                size_t pq = (size_t)p * (size_t)L + (size_t)q;
                cost[(size_t)t * per + pq] =
                    t < n_adjacent && p != q && !compat[pq] ? lp->nonadjacent_penalty : 0.0;
            }
    if (use_rel) {
        tseg_status rc = relation_costs(tx, *n_edges, n_adjacent, *edges, cost, err);
        if (rc != TSEG_OK) {
            tseg_free(cost);
            return rc;
        }
    }
    *out_cost = cost;
    return TSEG_OK;
}

/*
 * The labeling's descriptors (built once per labeling for the label codes and then the
 * nearest-part votes, which scale them to unit length): cols [n_keep * dims] the columns,
 * orig [n_keep] their column indices, desc [S * dims] the output segments; with
 * label.position_weight each grows by the position values times the weight.
 */
typedef struct label_descriptors {
    double *cols, *desc;
    int32_t *orig;
    int32_t n_keep;
    size_t dims;
} label_descriptors;

static void label_descriptors_free(label_descriptors *ld)
{
    tseg_free(ld->cols);
    tseg_free(ld->desc);
    tseg_free(ld->orig);
    memset(ld, 0, sizeof *ld);
}

static tseg_status label_descriptors_build(const tseg_transfer *tx, label_descriptors *ld,
                                           tseg_error *err)
{
    memset(ld, 0, sizeof *ld);
    int32_t S = tx->n_segments;
    const tseg_label_params *lp = &tx->params.label;
    int with_position = lp->position_weight > 0 && tx->column_position;
    size_t n_cols = (size_t)tx->segments.n, src_dims = (size_t)tx->segments.dims;
    size_t dims = src_dims + (with_position ? TSEG_LABEL_POSITION_DIMS : 0);
    double *seg_desc = tseg_malloc_array((size_t)S * TSEG_DESCRIBE_DIMS, sizeof(double));
    ld->desc = tseg_malloc_array((size_t)S * dims, sizeof(double));
    ld->cols = tseg_malloc_array(n_cols ? n_cols * dims : 1, sizeof(double));
    ld->orig = tseg_malloc_array(n_cols ? n_cols : 1, sizeof(int32_t));
    ld->dims = dims;
    int32_t *seg_faces = NULL, *seg_start = NULL;
    tseg_status rc = TSEG_OK;
    if (!seg_desc || !ld->desc || !ld->cols || !ld->orig) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (size_t c = 0; c < n_cols; c++) {
        double *dst = ld->cols + (size_t)ld->n_keep * dims;
        memcpy(dst, tx->segments.descriptors + c * src_dims, src_dims * sizeof(double));
        if (with_position)
            for (int k = 0; k < TSEG_LABEL_POSITION_DIMS; k++)
                dst[src_dims + (size_t)k] =
                    lp->position_weight *
                    tx->column_position[c * TSEG_LABEL_POSITION_DIMS + (size_t)k];
        ld->orig[ld->n_keep++] = (int32_t)c;
    }
    rc = tseg_describe_segmentation(tx->context, tx->face_segment, S, seg_desc);
    if (rc != TSEG_OK) {
        rc = tseg_error_set(err, rc, "transfer: describing the segments: %s", tseg_status_str(rc));
        goto done;
    }
    if (with_position && tseg_tx_group_faces(S, tx->mesh->n_faces, tx->face_segment, &seg_start,
                                             &seg_faces) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t i = 0; i < S; i++) {
        double *dst = ld->desc + (size_t)i * dims;
        memcpy(dst, seg_desc + (size_t)i * TSEG_DESCRIBE_DIMS, src_dims * sizeof(double));
        if (!with_position) continue;
        tseg_tx_segment_position(tx->context, seg_faces + seg_start[i],
                                 seg_start[i + 1] - seg_start[i], dst + src_dims);
        for (int k = 0; k < TSEG_LABEL_POSITION_DIMS; k++)
            dst[src_dims + (size_t)k] *= lp->position_weight;
    }
done:
    tseg_free(seg_desc);
    tseg_free(seg_faces);
    tseg_free(seg_start);
    if (rc != TSEG_OK) label_descriptors_free(ld);
    return rc;
}

/* The output segments' codes (Eq. 1) over the label descriptors (with the position values),
   for the unary costs only; the selection keeps its own codes. Indices in the result refer
   to tx->segments as always. */
static tseg_status label_codes(const tseg_transfer *tx, const label_descriptors *ld,
                               tseg_sparse_code **out_codes, tseg_error *err)
{
    int32_t S = tx->n_segments;
    tseg_sparse_dictionary *dict = NULL;
    *out_codes = NULL;
    tseg_sparse_code *codes = tseg_calloc((size_t)S, sizeof(tseg_sparse_code));
    if (!codes) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    tseg_status rc = tseg_sparse_dictionary_create(ld->cols, ld->n_keep, (int32_t)ld->dims,
                                                   &tx->params.sparse, &dict, err);
    if (rc == TSEG_OK) rc = tseg_sparse_l1_solve(dict, ld->desc, S, codes, err);
    if (rc == TSEG_OK)
        for (int32_t i = 0; i < S; i++)
            for (int32_t e = 0; e < codes[i].n_nonzero; e++)
                codes[i].indices[e] = ld->orig[codes[i].indices[e]];
    tseg_sparse_dictionary_destroy(dict);
    if (rc != TSEG_OK) {
        tseg_sparse_codes_free(codes, S);
        tseg_free(codes);
        return rc;
    }
    *out_codes = codes;
    return TSEG_OK;
}

static void unit_rows(double *x, size_t n, size_t dims)
{
    for (size_t r = 0; r < n; r++) {
        double *v = x + r * dims, norm = 0;
        for (size_t k = 0; k < dims; k++)
            norm += v[k] * v[k];
        norm = norm > 0 ? sqrt(norm) : 1.0;
        for (size_t k = 0; k < dims; k++)
            v[k] /= norm;
    }
}

/*
 * Nearest-part vote shares (departure from Eq. 7's two largest weights):
 * every retrieved shape votes for the labels of its parts nearest to the segment. With d_rl
 * the smallest distance (unit-length label descriptors, as the codes use) from segment i to a
 * part of shape r labeled l, and d_r the smallest over l, shape r gives label l the vote
 * exp(-(d_rl / d_r - 1) / tau) / sum over r's labels; shares [S * L] = the summed votes over
 * their total. ldp: the labeling's descriptors, scaled to unit length here (in place). One shape,
 * one vote: a label is not favoured because one shape holds many parts of it, nor lost because the
 * L1 code spent its weight on a single column. Counts in out_unvoted the segments no shape voted
 * for (shares 0).
 */
static tseg_status nearest_part_shares(const tseg_transfer *tx, label_descriptors *ldp,
                                       double *shares, int32_t *out_unvoted, tseg_error *err)
{
    int32_t S = tx->n_segments, L = tx->n_labels, R = tx->n_retrieved;
    double tau = tx->params.label.nearest_tau;
    const label_descriptors ld = *ldp;
    *out_unvoted = 0;
    tseg_status rc = TSEG_OK;
    unit_rows(ld.cols, (size_t)ld.n_keep, ld.dims);
    unit_rows(ld.desc, (size_t)S, ld.dims);
    int32_t *shape_of = tseg_malloc_array(ld.n_keep ? (size_t)ld.n_keep : 1, sizeof(int32_t));
    double *d = tseg_malloc_array((size_t)R * (size_t)L, sizeof(double));
    double *votes = tseg_malloc_array((size_t)L, sizeof(double));
    if (!shape_of || !d || !votes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t k = 0; k < ld.n_keep; k++) {
        int32_t c = ld.orig[k];
        shape_of[k] = -1;
        for (int32_t r = 0; r < R; r++)
            if (tx->segments.shape_ids[c] == tx->retrieval.shapes[r].id) shape_of[k] = r;
    }
    for (int32_t i = 0; i < S; i++) {
        const double *y = ld.desc + (size_t)i * ld.dims;
        double *w = shares + (size_t)i * (size_t)L;
        for (size_t t = 0; t < (size_t)R * (size_t)L; t++)
            d[t] = INFINITY;
        for (int32_t k = 0; k < ld.n_keep; k++) {
            int32_t l = tx->column_labels[ld.orig[k]], r = shape_of[k];
            if (l < 0 || l >= L || r < 0) continue;
            const double *x = ld.cols + (size_t)k * ld.dims;
            double s = 0;
            for (size_t t = 0; t < ld.dims; t++)
                s += (x[t] - y[t]) * (x[t] - y[t]);
            s = sqrt(s);
            if (s < d[(size_t)r * (size_t)L + (size_t)l]) d[(size_t)r * (size_t)L + (size_t)l] = s;
        }
        for (int32_t l = 0; l < L; l++)
            votes[l] = 0;
        for (int32_t r = 0; r < R; r++) {
            const double *dr = d + (size_t)r * (size_t)L;
            double best = INFINITY, sum = 0;
            for (int32_t l = 0; l < L; l++)
                if (dr[l] < best) best = dr[l];
            if (!isfinite(best)) continue;
            double unit = best > 1e-12 ? best : 1e-12;
            for (int32_t l = 0; l < L; l++)
                if (isfinite(dr[l])) sum += exp(-(dr[l] / unit - 1.0) / tau);
            for (int32_t l = 0; l < L; l++)
                if (isfinite(dr[l])) votes[l] += exp(-(dr[l] / unit - 1.0) / tau) / sum;
        }
        double total = 0;
        for (int32_t l = 0; l < L; l++)
            total += votes[l];
        if (!(total > 0)) (*out_unvoted)++;
        for (int32_t l = 0; l < L; l++)
            w[l] = total > 0 ? votes[l] / total : 0.0;
    }
done:
    tseg_free(shape_of);
    tseg_free(d);
    tseg_free(votes);
    return rc;
}

/*
 * The nearest-part votes in unary [S * L] (Eq. 7's costs on entry), over the label
 * descriptors ld (scaled to unit length in place).
 */
static tseg_status nearest_part_unary(const tseg_transfer *tx, label_descriptors *ld, double *unary,
                                      tseg_error *err)
{
    const tseg_label_params *lpar = &tx->params.label;
    int32_t S = tx->n_segments, L = tx->n_labels;
    double *share = tseg_malloc_array((size_t)S * (size_t)L, sizeof(double));
    int32_t n_unvoted = 0;
    if (!share) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    tseg_status rc = nearest_part_shares(tx, ld, share, &n_unvoted, err);
    if (rc != TSEG_OK) {
        tseg_free(share);
        return rc;
    }
    double mix = lpar->nearest_mix, big = TSEG_LABEL_OTHER_COST;
    for (int32_t i = 0; i < S; i++) {
        double *w = unary + (size_t)i * (size_t)L;
        const double *v = share + (size_t)i * (size_t)L;
        /* the two largest shares of at least nearest_floor */
        int32_t m1 = -1, m2 = -1;
        for (int32_t l = 0; l < L; l++) {
            if (!(v[l] > 0) || !(v[l] >= lpar->nearest_floor)) continue;
            if (m1 < 0 || v[l] > v[m1]) {
                m2 = m1;
                m1 = l;
            } else if (m2 < 0 || v[l] > v[m2]) {
                m2 = l;
            }
        }
        for (int32_t l = 0; l < L; l++) {
            int in_b = w[l] < big, in_n = l == m1 || l == m2;
            if (in_b || in_n) w[l] = (1 - mix) * (in_b ? w[l] : 1.0) + mix * (1 - v[l]);
        }
    }
    tseg_free(share);
    return TSEG_OK;
}

tseg_status tseg_tx_label_unary(tseg_transfer *tx, tseg_tx_reporter *sr, double *unary,
                                tseg_error *err)
{
    int32_t S = tx->n_segments, L = tx->n_labels;
    const tseg_sparse_code *codes = tx->segment_codes;
    tseg_sparse_code *label_codes_own = NULL;
    label_descriptors ld;
    tseg_status rc = label_descriptors_build(tx, &ld, err);
    if (rc == TSEG_OK && tx->params.label.position_weight > 0) {
        rc = label_codes(tx, &ld, &label_codes_own, err);
        codes = label_codes_own;
    }
    if (rc == TSEG_OK) {
        int32_t n_unlabeled = tseg_label_unary_from_codes(codes, S, tx->column_labels, L, unary);
        rc = nearest_part_unary(tx, &ld, unary, err);
        if (rc == TSEG_OK && n_unlabeled > 0)
            tseg_tx_warnf(sr,
                          "%d of %d segments reconstruct from no labeled database segment; "
                          "their label comes from their neighbours",
                          (int)n_unlabeled, (int)S);
    }
    label_descriptors_free(&ld);
    if (label_codes_own) tseg_sparse_codes_free(label_codes_own, S);
    tseg_free(label_codes_own);
    return rc;
}

/* count [n_labels] (zeroed by the caller): the most components of each label in one
   retrieved shape (label.count_penalty's U_l). */
tseg_status tseg_tx_label_counts(const tseg_transfer *tx, double *count)
{
    int32_t L = tx->n_labels;
    double *in_shape = tseg_calloc((size_t)(L > 0 ? L : 1), sizeof(double));
    if (!in_shape) return TSEG_NOMEM;
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        memset(in_shape, 0, (size_t)L * sizeof(double));
        for (int64_t c = 0; c < tx->segments.n; c++) {
            int32_t l = tx->column_labels[c];
            if (tx->segments.shape_ids[c] != tx->retrieval.shapes[r].id || l < 0) continue;
            in_shape[l] += 1.0;
        }
        for (int32_t l = 0; l < L; l++)
            if (in_shape[l] > count[l]) count[l] = in_shape[l];
    }
    tseg_free(in_shape);
    return TSEG_OK;
}

/*
 * Sibling labels (label.sibling_ratio): out_sibling [L*L] (zeroed by the caller) is 1 for
 * labels p != q when cross(p, q) <= ratio * (self(p) + self(q)) / 2, where cross(p, q) is the
 * mean over the retrieved shapes holding both labels of the smallest descriptor distance
 * between a part labeled p and a part labeled q of that shape, and self(l) the mean over
 * pairs of different shapes holding l of the smallest distance between their parts labeled l.
 * Descriptors are the columns' 79-D descriptors scaled to unit length. A label held by one
 * shape only has no self distance and no siblings.
 */
static tseg_status sibling_labels(const tseg_transfer *tx, double ratio, uint8_t *out_sibling)
{
    int32_t L = tx->n_labels, R = tx->n_retrieved;
    int64_t n = tx->segments.n;
    size_t dims = (size_t)tx->segments.dims;
    if (L < 2 || n < 2) return TSEG_OK;
    double *unit = tseg_malloc_array((size_t)n * dims, sizeof(double));
    int32_t *shape_of = tseg_malloc_array((size_t)n, sizeof(int32_t));
    /* best[(r * L + p) * L + q]: the smallest p-q distance within shape r (cross) */
    double *best = tseg_malloc_array((size_t)R * (size_t)L * (size_t)L, sizeof(double));
    double *self_sum = tseg_calloc((size_t)L, sizeof(double));
    double *self_n = tseg_calloc((size_t)L, sizeof(double));
    double *pair_best = tseg_malloc_array((size_t)R * (size_t)R, sizeof(double));
    tseg_status rc = TSEG_NOMEM;
    if (!unit || !shape_of || !best || !self_sum || !self_n || !pair_best) goto done;
    memcpy(unit, tx->segments.descriptors, (size_t)n * dims * sizeof(double));
    unit_rows(unit, (size_t)n, dims);
    for (int64_t c = 0; c < n; c++) {
        shape_of[c] = -1;
        for (int32_t r = 0; r < R; r++)
            if (tx->segments.shape_ids[c] == tx->retrieval.shapes[r].id) shape_of[c] = r;
    }
    for (size_t i = 0; i < (size_t)R * (size_t)L * (size_t)L; i++)
        best[i] = INFINITY;
    for (int32_t l = 0; l < L; l++) {
        for (size_t i = 0; i < (size_t)R * (size_t)R; i++)
            pair_best[i] = INFINITY;
        for (int64_t a = 0; a < n; a++) {
            if (tx->column_labels[a] != l || shape_of[a] < 0) continue;
            for (int64_t b = 0; b < n; b++) {
                int32_t q = tx->column_labels[b];
                if (b == a || q < 0 || shape_of[b] < 0) continue;
                int32_t ra = shape_of[a], rb = shape_of[b];
                if (q != l && ra != rb) continue;
                if (q == l && ra == rb) continue;
                double d2 = 0;
                for (size_t k = 0; k < dims; k++) {
                    double t = unit[(size_t)a * dims + k] - unit[(size_t)b * dims + k];
                    d2 += t * t;
                }
                double d = sqrt(d2);
                double *slot =
                    q == l ? &pair_best[(size_t)ra * (size_t)R + (size_t)rb]
                           : &best[((size_t)ra * (size_t)L + (size_t)l) * (size_t)L + (size_t)q];
                if (d < *slot) *slot = d;
            }
        }
        for (int32_t ra = 0; ra < R; ra++)
            for (int32_t rb = ra + 1; rb < R; rb++) {
                double d = pair_best[(size_t)ra * (size_t)R + (size_t)rb];
                if (isfinite(d)) {
                    self_sum[l] += d;
                    self_n[l] += 1;
                }
            }
    }
    for (int32_t p = 0; p < L; p++)
        for (int32_t q = 0; q < L; q++) {
            if (p == q || !(self_n[p] > 0) || !(self_n[q] > 0)) continue;
            double sum = 0, cnt = 0;
            for (int32_t r = 0; r < R; r++) {
                double d = best[((size_t)r * (size_t)L + (size_t)p) * (size_t)L + (size_t)q];
                if (isfinite(d)) {
                    sum += d;
                    cnt += 1;
                }
            }
            if (!(cnt > 0)) continue;
            double self = 0.5 * (self_sum[p] / self_n[p] + self_sum[q] / self_n[q]);
            out_sibling[(size_t)p * (size_t)L + (size_t)q] = sum / cnt <= ratio * self;
        }
    rc = TSEG_OK;
done:
    tseg_free(unit);
    tseg_free(shape_of);
    tseg_free(best);
    tseg_free(self_sum);
    tseg_free(self_n);
    tseg_free(pair_best);
    return rc;
}

/* Open, for every segment, the siblings of the labels its unary allows (those below
   TSEG_LABEL_OTHER_COST) at sibling_cost (label.sibling_ratio). */
tseg_status tseg_tx_open_sibling_labels(const tseg_transfer *tx, double *unary)
{
    const tseg_label_params *lp = &tx->params.label;
    int32_t L = tx->n_labels, S = tx->n_segments;
    if (!(lp->sibling_ratio > 0) || !(lp->relation_weight > 0) || S < lp->relation_min_segments ||
        L < 2 || !(lp->sibling_cost < TSEG_LABEL_OTHER_COST))
        return TSEG_OK;
    uint8_t *sib = tseg_calloc((size_t)L * (size_t)L, 1);
    uint8_t *open = tseg_malloc_array((size_t)L, 1);
    if (!sib || !open) {
        tseg_free(sib);
        tseg_free(open);
        return TSEG_NOMEM;
    }
    tseg_status rc = sibling_labels(tx, lp->sibling_ratio, sib);
    /* a label with fewer than sibling_min_group - 1 siblings keeps them closed */
    for (int32_t p = 0; p < L; p++) {
        int32_t n_sib = 0;
        for (int32_t q = 0; q < L; q++)
            n_sib += sib[(size_t)p * (size_t)L + (size_t)q];
        if (n_sib + 1 < lp->sibling_min_group)
            for (int32_t q = 0; q < L; q++)
                sib[(size_t)p * (size_t)L + (size_t)q] = 0;
    }
    for (int32_t i = 0; i < S && rc == TSEG_OK; i++) {
        double *w = unary + (size_t)i * (size_t)L;
        memset(open, 0, (size_t)L);
        for (int32_t p = 0; p < L; p++) {
            if (!(w[p] < TSEG_LABEL_OTHER_COST)) continue;
            for (int32_t q = 0; q < L; q++)
                if (sib[(size_t)p * (size_t)L + (size_t)q] && !(w[q] < TSEG_LABEL_OTHER_COST))
                    open[q] = 1;
        }
        for (int32_t q = 0; q < L; q++)
            if (open[q]) w[q] = lp->sibling_cost;
    }
    tseg_free(sib);
    tseg_free(open);
    return rc;
}
