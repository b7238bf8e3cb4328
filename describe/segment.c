/*
 * segment.c - the 79-D segment descriptor: D2 (36) + SDF histogram (36) + box context (7).
 *
 * Layout of the output (also sql/README.md, segments.descriptor):
 *   [0, 36)   D2 of the segment's surface samples, distances / the segment's PCA box
 *             diagonal (scale-free: it describes the segment's shape, while its size relative
 *             to the mesh is carried by the context values)
 *   [36, 72)  area-weighted histogram of the normalised SDF (ctx->sdf_normalized) of the
 *             segment's faces, summed in integer area units (describe_int.h,
 *             tseg_describe_sums: exact, so a union of parts sums its parts, parts.c)
 *   [72, 79)  PCA box length, width, height, diagonal, each / ctx->max_geodesic; then
 *             length/width, height/width, length/height, each clamped to max_box_ratio (a
 *             zero denominator gives the clamp value, 0/0 gives 1)
 *
 * Points: the context's samples that fall in the segment's faces; when there are fewer than
 * min_segment_points of them (tiny segments), the faces' centroids, and for fewer faces than
 * that also their corners, so even a single face gets a defined box and D2.
 *
 * Determinism: the face list is put in the canonical face order (ctx->face_rank ascending,
 * by a radix sort; skipped when it already is), and the D2 pair stream is seeded with
 * params.seed mixed with an order-independent hash of the faces' canonical ranks, so the
 * result depends only on (context, face set, seed), and a mesh with its faces or vertices
 * renumbered gets the same descriptors for the same geometric face set.
 *
 * Cost: O(faces + samples in the segment + d2_pairs); no work proportional to the whole mesh.
 *
 * References: method paper Sec. 4.1 "Shape descriptor"; Osada et al. 2002 (D2); Shapira et
 * al. 2008 (SDF).
 */
#include "tseg_describe.h"

#include "describe_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/*
 * keys [n] (values in 0..max_key) sorted ascending by LSD radix sort on 11-bit digits, using
 * scratch [n]; the result is in keys.
 */
static void radix_sort(int32_t *keys, int32_t *scratch, int32_t n, int32_t max_key)
{
    enum { BITS = 11, BUCKETS = 1 << BITS };
    int32_t count[BUCKETS];
    int32_t *from = keys, *to = scratch;
    for (int shift = 0; shift < 31 && (max_key >> shift) > 0; shift += BITS) {
        memset(count, 0, sizeof count);
        for (int32_t i = 0; i < n; i++) count[(from[i] >> shift) & (BUCKETS - 1)]++;
        int32_t sum = 0;
        for (int b = 0; b < BUCKETS; b++) {
            int32_t c = count[b];
            count[b] = sum;
            sum += c;
        }
        for (int32_t i = 0; i < n; i++) to[count[(from[i] >> shift) & (BUCKETS - 1)]++] = from[i];
        int32_t *t = from;
        from = to;
        to = t;
    }
    if (from != keys) memcpy(keys, from, (size_t)n * sizeof *keys);
}

static double clamp_ratio(double num, double den, double max_ratio)
{
    if (den > 0) {
        double r = num / den;
        return r < max_ratio ? r : max_ratio;
    }
    return num > 0 ? max_ratio : 1.0;
}

void tseg_describe_sums_merge(tseg_describe_sums *a, const tseg_describe_sums *b)
{
    for (int k = 0; k < TSEG_DESCRIBE_SDF_BINS; k++) {
        a->area_hist[k] += b->area_hist[k];
        a->count_hist[k] += b->count_hist[k];
    }
    a->area += b->area;
    a->hash += b->hash;
    a->n_faces += b->n_faces;
    a->n_samples += b->n_samples;
}

void tseg_describe_finish(const tseg_describe_context *ctx, const tseg_describe_sums *sums,
                          const double *points, int32_t n_points, double *out_descriptor)
{
    const tseg_describe_params *params = &ctx->params;

    /* SDF histogram: by area units, or by face for a set without area. */
    double *sdf_hist = out_descriptor + TSEG_DESCRIBE_OFFSET_SDF;
    if (sums->area > 0) {
        for (int b = 0; b < TSEG_DESCRIBE_SDF_BINS; b++)
            sdf_hist[b] = (double)sums->area_hist[b] / (double)sums->area;
    } else {
        double total = (double)sums->n_faces * (double)TSEG_DESCRIBE_COUNT_UNIT;
        for (int b = 0; b < TSEG_DESCRIBE_SDF_BINS; b++)
            sdf_hist[b] = (double)sums->count_hist[b] / total;
    }

    /* Box context. */
    double ext[3];
    tseg_describe_pca_box(points, n_points, ext);
    double diagonal = sqrt(ext[0] * ext[0] + ext[1] * ext[1] + ext[2] * ext[2]);
    double g = ctx->max_geodesic > 0 ? ctx->max_geodesic : 1.0;
    double *context = out_descriptor + TSEG_DESCRIBE_OFFSET_CONTEXT;
    context[0] = ext[0] / g;
    context[1] = ext[1] / g;
    context[2] = ext[2] / g;
    context[3] = diagonal / g;
    context[4] = clamp_ratio(ext[0], ext[1], params->max_box_ratio);
    context[5] = clamp_ratio(ext[2], ext[1], params->max_box_ratio);
    context[6] = clamp_ratio(ext[0], ext[2], params->max_box_ratio);

    /* D2, seeded by the face set. */
    tseg_rng rng;
    tseg_rng_seed(&rng,
                  params->seed ^ tseg_describe_mix64(sums->hash ^ (uint64_t)sums->n_faces));
    tseg_describe_d2(points, n_points, diagonal, params->d2_pairs, &rng, TSEG_DESCRIBE_D2_BINS,
                     out_descriptor + TSEG_DESCRIBE_OFFSET_D2);
}

tseg_status tseg_describe_segment(const tseg_describe_context *ctx, const int32_t *faces,
                                  int32_t n_faces, double *out_descriptor)
{
    tseg_status st = TSEG_OK;
    int32_t *sorted = NULL;
    double *points = NULL;
    if (!ctx || !out_descriptor || n_faces < 0 || (n_faces > 0 && !faces))
        return TSEG_INVAL;
    memset(out_descriptor, 0, TSEG_DESCRIBE_DIMS * sizeof *out_descriptor);
    if (n_faces == 0) return TSEG_OK;
    const tseg_mesh *mesh = ctx->mesh;
    const tseg_describe_params *params = &ctx->params;

    /* Canonical order: the faces' ranks, ascending, and validation. */
    sorted = tseg_malloc_array(2 * (size_t)n_faces, sizeof *sorted);
    if (!sorted) return TSEG_NOMEM;
    int32_t *ranks = sorted;
    int ascending = 1;
    for (int32_t i = 0; i < n_faces; i++) {
        if (faces[i] < 0 || faces[i] >= mesh->n_faces) {
            st = TSEG_INVAL;
            goto done;
        }
        ranks[i] = ctx->face_rank[faces[i]];
        if (i && ranks[i] <= ranks[i - 1]) ascending = 0;
    }
    if (!ascending) {
        radix_sort(ranks, sorted + n_faces, n_faces, mesh->n_faces - 1);
        for (int32_t i = 1; i < n_faces; i++) {
            if (ranks[i] == ranks[i - 1]) {
                st = TSEG_INVAL; /* duplicate face: a caller error */
                goto done;
            }
        }
    }

    tseg_describe_sums sums;
    memset(&sums, 0, sizeof sums);
    for (int32_t i = 0; i < n_faces; i++)
        tseg_describe_sums_add_rank(&sums, ctx, ranks[i]);

    /* The point set. */
    int32_t n_points = 0;
    int32_t n_sampled = sums.n_samples;
    int use_samples = n_sampled >= params->min_segment_points && n_sampled >= 2;
    int with_corners = !use_samples && n_faces < params->min_segment_points;
    size_t capacity = use_samples ? (size_t)n_sampled
                                  : (size_t)n_faces * (with_corners ? 4u : 1u);
    points = tseg_malloc_array(capacity * 3, sizeof *points);
    if (!points) {
        st = TSEG_NOMEM;
        goto done;
    }
    if (use_samples) {
        for (int32_t i = 0; i < n_faces; i++) {
            /* A face holds about n_samples / n_faces samples (often none): a plain loop, not
               a memcpy call per face. */
            const double *from = ctx->rank_sample_points + 3 * (size_t)ctx->rank_sample_start[ranks[i]];
            const double *end =
                ctx->rank_sample_points + 3 * (size_t)ctx->rank_sample_start[ranks[i] + 1];
            double *to = points + 3 * (size_t)n_points;
            n_points += (int32_t)((end - from) / 3);
            while (from < end) *to++ = *from++;
        }
    } else {
        for (int32_t i = 0; i < n_faces; i++) {
            int32_t f = ctx->face_order[ranks[i]];
            const int32_t *tri = mesh->faces + 3 * (size_t)f;
            double *c = points + 3 * (size_t)n_points++;
            c[0] = c[1] = c[2] = 0;
            for (int v = 0; v < 3; v++)
                for (int k = 0; k < 3; k++) c[k] += mesh->vertices[3 * tri[v] + k] / 3.0;
            if (with_corners) {
                int lead = tseg_mesh_face_lead_corner(mesh, f); /* corner-order free */
                for (int v = 0; v < 3; v++) {
                    memcpy(points + 3 * (size_t)n_points,
                           mesh->vertices + 3 * (size_t)tri[(lead + v) % 3], 3 * sizeof *points);
                    n_points++;
                }
            }
        }
    }
    tseg_describe_finish(ctx, &sums, points, n_points, out_descriptor);

done:
    tseg_free(sorted);
    tseg_free(points);
    if (st != TSEG_OK) memset(out_descriptor, 0, TSEG_DESCRIBE_DIMS * sizeof *out_descriptor);
    return st;
}

tseg_status tseg_describe_segmentation(const tseg_describe_context *ctx, const int32_t *labels,
                                       int32_t n_segments, double *out_descriptors)
{
    if (!ctx || !labels || n_segments <= 0 || !out_descriptors) return TSEG_INVAL;
    int32_t n = ctx->mesh->n_faces;
    for (int32_t f = 0; f < n; f++)
        if (labels[f] < 0 || labels[f] >= n_segments) return TSEG_INVAL;
    int32_t *start = tseg_calloc((size_t)n_segments + 1, sizeof *start);
    int32_t *order = tseg_malloc_array((size_t)n, sizeof *order);
    int32_t *fill = tseg_malloc_array((size_t)n_segments, sizeof *fill);
    tseg_status st = TSEG_OK;
    if (!start || !order || !fill) {
        st = TSEG_NOMEM;
        goto done;
    }
    for (int32_t f = 0; f < n; f++) start[labels[f] + 1]++;
    for (int32_t s = 0; s < n_segments; s++) start[s + 1] += start[s];
    memcpy(fill, start, (size_t)n_segments * sizeof *fill);
    for (int32_t f = 0; f < n; f++) order[fill[labels[f]]++] = f; /* ascending per segment */
    for (int32_t s = 0; s < n_segments && st == TSEG_OK; s++)
        st = tseg_describe_segment(ctx, order + start[s], start[s + 1] - start[s],
                                   out_descriptors + (size_t)s * TSEG_DESCRIBE_DIMS);
done:
    tseg_free(start);
    tseg_free(order);
    tseg_free(fill);
    return st;
}
