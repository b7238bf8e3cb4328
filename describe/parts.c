/*
 * parts.c - descriptors of unions of parts: a query's candidate segments are unions of its
 * patches, so what a descriptor sums over faces is summed once per patch, and a candidate
 * adds up its patches' sums instead of visiting its faces.
 *
 * Exactness: the SDF histogram, the area, the D2 seed's hash and the sample count of a face
 * set are integer sums (describe_int.h, tseg_describe_sums), which add up the same over parts
 * as over faces; the points are the context's samples in canonical rank order, taken by one
 * scan of the samples (each knows its part), the same points in the same order the face path
 * gathers. So tseg_describe_union gives the descriptor tseg_describe_segment gives for the
 * union's faces, bit for bit. A union with too few samples for the sample point set (a tiny
 * segment: centroids and corners) is handed to tseg_describe_segment with its faces.
 *
 * Cost per union: O(parts + samples of the mesh + d2_pairs), independent of its face count.
 *
 * References: method paper Sec. 4.1 ("Shape descriptor"); describe/segment.c.
 */
#include "tseg_describe.h"

#include "describe_int.h"

#include <stdlib.h>
#include <string.h>

struct tseg_describe_parts {
    const tseg_describe_context *ctx;
    int32_t n_parts;
    tseg_describe_sums *sums; /* [n_parts] */
    int32_t *part_start;      /* [n_parts + 1] faces of part p: part_faces[part_start[p] ..] */
    int32_t *part_faces;      /* [n_faces] */
    int32_t *sample_part;     /* [ctx->n_samples] the part of each sample, in rank order */
};

void tseg_describe_parts_destroy(tseg_describe_parts *parts)
{
    if (!parts) return;
    tseg_free(parts->sums);
    tseg_free(parts->part_start);
    tseg_free(parts->part_faces);
    tseg_free(parts->sample_part);
    tseg_free(parts);
}

tseg_status tseg_describe_parts_create(const tseg_describe_context *ctx, const int32_t *face_part,
                                       int32_t n_parts, tseg_describe_parts **out_parts)
{
    if (!out_parts) return TSEG_INVAL;
    *out_parts = NULL;
    if (!ctx || !face_part || n_parts <= 0) return TSEG_INVAL;
    const int32_t n_faces = ctx->mesh->n_faces;
    for (int32_t f = 0; f < n_faces; f++)
        if (face_part[f] < 0 || face_part[f] >= n_parts) return TSEG_INVAL;
    tseg_describe_parts *parts = tseg_calloc(1, sizeof *parts);
    if (!parts) return TSEG_NOMEM;
    parts->ctx = ctx;
    parts->n_parts = n_parts;
    parts->sums = tseg_calloc((size_t)n_parts, sizeof *parts->sums);
    parts->part_start = tseg_calloc((size_t)n_parts + 1, sizeof *parts->part_start);
    parts->part_faces = tseg_malloc_array((size_t)n_faces, sizeof *parts->part_faces);
    parts->sample_part =
        tseg_malloc_array((size_t)(ctx->n_samples > 0 ? ctx->n_samples : 1), sizeof(int32_t));
    int32_t *fill = tseg_malloc_array((size_t)n_parts, sizeof *fill);
    if (!parts->sums || !parts->part_start || !parts->part_faces || !parts->sample_part || !fill) {
        tseg_free(fill);
        tseg_describe_parts_destroy(parts);
        return TSEG_NOMEM;
    }
    for (int32_t f = 0; f < n_faces; f++)
        parts->part_start[face_part[f] + 1]++;
    for (int32_t p = 0; p < n_parts; p++)
        parts->part_start[p + 1] += parts->part_start[p];
    memcpy(fill, parts->part_start, (size_t)n_parts * sizeof *fill);
    /* In rank order: each part's sums and faces, and the part of every sample. */
    for (int32_t r = 0; r < n_faces; r++) {
        int32_t f = ctx->face_order[r];
        int32_t p = face_part[f];
        tseg_describe_sums_add_rank(&parts->sums[p], ctx, r);
        parts->part_faces[fill[p]++] = f;
        for (int32_t i = ctx->rank_sample_start[r]; i < ctx->rank_sample_start[r + 1]; i++)
            parts->sample_part[i] = p;
    }
    tseg_free(fill);
    *out_parts = parts;
    return TSEG_OK;
}

tseg_status tseg_describe_union(const tseg_describe_parts *parts, const int32_t *part_ids,
                                int32_t n_ids, double *out_descriptor)
{
    if (!parts || !out_descriptor || n_ids < 0 || (n_ids > 0 && !part_ids)) return TSEG_INVAL;
    memset(out_descriptor, 0, TSEG_DESCRIBE_DIMS * sizeof *out_descriptor);
    const tseg_describe_context *ctx = parts->ctx;
    const tseg_describe_params *params = &ctx->params;
    uint8_t *member = tseg_calloc((size_t)parts->n_parts, 1);
    if (!member) return TSEG_NOMEM;
    tseg_status st = TSEG_OK;
    double *points = NULL;
    int32_t *faces = NULL;
    tseg_describe_sums sums;
    memset(&sums, 0, sizeof sums);
    for (int32_t i = 0; i < n_ids; i++) {
        int32_t p = part_ids[i];
        if (p < 0 || p >= parts->n_parts || member[p]) {
            st = TSEG_INVAL; /* out of range or listed twice: a caller error */
            goto done;
        }
        member[p] = 1;
        tseg_describe_sums_merge(&sums, &parts->sums[p]);
    }
    if (sums.n_faces == 0) goto done;
    if (sums.n_samples >= params->min_segment_points && sums.n_samples >= 2) {
        points = tseg_malloc_array((size_t)sums.n_samples * 3, sizeof *points);
        if (!points) {
            st = TSEG_NOMEM;
            goto done;
        }
        int32_t n_points = 0;
        for (int32_t i = 0; i < ctx->n_samples; i++) {
            if (!member[parts->sample_part[i]]) continue;
            const double *from = ctx->rank_sample_points + 3 * (size_t)i;
            double *to = points + 3 * (size_t)n_points++;
            to[0] = from[0];
            to[1] = from[1];
            to[2] = from[2];
        }
        tseg_describe_finish(ctx, &sums, points, n_points, out_descriptor);
    } else {
        /* Too few samples: the face path's centroids (and corners). */
        faces = tseg_malloc_array((size_t)sums.n_faces, sizeof *faces);
        if (!faces) {
            st = TSEG_NOMEM;
            goto done;
        }
        int32_t n = 0;
        for (int32_t i = 0; i < n_ids; i++) {
            int32_t p = part_ids[i], size = parts->part_start[p + 1] - parts->part_start[p];
            memcpy(faces + n, parts->part_faces + parts->part_start[p], (size_t)size * sizeof *faces);
            n += size;
        }
        st = tseg_describe_segment(ctx, faces, n, out_descriptor);
    }
done:
    tseg_free(member);
    tseg_free(points);
    tseg_free(faces);
    if (st != TSEG_OK) memset(out_descriptor, 0, TSEG_DESCRIBE_DIMS * sizeof *out_descriptor);
    return st;
}
