/*
 * oracle.c - the benchmark oracle's selection costs: each candidate segment's Rand
 * disagreement with the model's own human segmentations, so that the selection ILP returns
 * the best cover the candidates allow (`transeg bench segment --oracle`).
 *
 * The benchmark's Rand index (benchmark paper Sec. 3.4.3; ../shared/docs/METRICS.md)
 * decomposes over the segments of the segmentation being scored. With n_i faces in segment i
 * of S, m_g in segment g of a reference R and n_ig in both, the face pairs on which S and R
 * disagree are
 *     sum_i C(n_i) + sum_g C(m_g) - 2 sum_{i,g} C(n_ig),          C(x) = x (x - 1) / 2,
 * and the middle sum does not depend on S. Averaged over the references, the disagreement of
 * a cover is a constant plus sum_i c_i with
 *     c_i = (C(n_i) - 2 mean_R sum_g C(n_ig)) / N^2,
 * so the exact cover (select.c, Eq. 3-6) minimising sum_i x_i c_i is the cover of candidates
 * closest to the references in mean Rand distance.
 */
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The patches' face map: every face in a patch. */
static tseg_status check_patches(const tseg_patches *patches, tseg_error *err)
{
    if (!patches || patches->n_patches < 1 || patches->n_faces < 1 || !patches->face_patch)
        return tseg_error_set(err, TSEG_INVAL, "oracle: bad arguments");
    for (int32_t f = 0; f < patches->n_faces; f++)
        if (patches->face_patch[f] < 0 || patches->face_patch[f] >= patches->n_patches)
            return tseg_error_set(err, TSEG_INVAL, "oracle: face %d has patch %d of %d", (int)f,
                                  (int)patches->face_patch[f], (int)patches->n_patches);
    return TSEG_OK;
}

tseg_status tseg_oracle_costs(const tseg_patches *patches, const tseg_candidates *cand,
                              int32_t n_references, const int32_t *const *references,
                              double *out_costs, tseg_error *err)
{
    tseg_status rc = check_patches(patches, err);
    if (rc != TSEG_OK) return rc;
    if (!cand || !cand->seg_start || n_references < 1 || !references || !out_costs)
        return tseg_error_set(err, TSEG_INVAL, "oracle: bad arguments");
    int32_t n_faces = patches->n_faces, n_patches = patches->n_patches;
    int32_t *n_ref_segments = tseg_calloc((size_t)n_references, sizeof(int32_t));
    int32_t *offset = tseg_calloc((size_t)n_references + 1, sizeof(int32_t));
    double *patch_count = NULL; /* [n_patches x sum of reference segment counts] faces */
    double *in_segment = NULL;
    if (!n_ref_segments || !offset) {
        rc = tseg_error_set(err, TSEG_NOMEM, "oracle: out of memory");
        goto done;
    }
    for (int32_t r = 0; r < n_references; r++) {
        if (!references[r]) {
            rc = tseg_error_set(err, TSEG_INVAL, "oracle: reference %d is NULL", (int)r);
            goto done;
        }
        for (int32_t f = 0; f < n_faces; f++) {
            int32_t g = references[r][f];
            if (g < 0 || g >= n_faces) {
                rc =
                    tseg_error_set(err, TSEG_INVAL, "oracle: reference %d gives face %d segment %d",
                                   (int)r, (int)f, (int)g);
                goto done;
            }
            if (g + 1 > n_ref_segments[r]) n_ref_segments[r] = g + 1;
        }
        offset[r + 1] = offset[r] + n_ref_segments[r];
    }
    int32_t width = offset[n_references];
    patch_count = tseg_calloc((size_t)n_patches * (size_t)width, sizeof(double));
    in_segment = tseg_malloc_array((size_t)width, sizeof(double));
    if (!patch_count || !in_segment) {
        rc = tseg_error_set(err, TSEG_NOMEM, "oracle: out of memory");
        goto done;
    }
    for (int32_t r = 0; r < n_references; r++)
        for (int32_t f = 0; f < n_faces; f++)
            patch_count[(size_t)patches->face_patch[f] * (size_t)width +
                        (size_t)(offset[r] + references[r][f])] += 1.0;
    /* Exact pair counts (C(x) = x (x - 1) / 2), as the benchmark counts them, over N^2. */
    double n2 = (double)n_faces * (double)n_faces;
    for (int32_t i = 0; i < cand->n_segments; i++) {
        memset(in_segment, 0, (size_t)width * sizeof *in_segment);
        for (int32_t a = cand->seg_start[i]; a < cand->seg_start[i + 1]; a++) {
            int32_t p = cand->seg_patches[a];
            if (p < 0 || p >= n_patches) {
                rc = tseg_error_set(err, TSEG_INVAL, "oracle: candidate %d has patch %d", (int)i,
                                    (int)p);
                goto done;
            }
            const double *row = patch_count + (size_t)p * (size_t)width;
            for (int32_t g = 0; g < width; g++)
                in_segment[g] += row[g];
        }
        double faces = 0;
        for (int32_t g = 0; g < offset[1]; g++)
            faces += in_segment[g];
        double same = 0;
        for (int32_t g = 0; g < width; g++)
            same += in_segment[g] * (in_segment[g] - 1) / 2;
        out_costs[i] = (faces * (faces - 1) / 2 - 2 * same / n_references) / n2;
    }
done:
    tseg_free(n_ref_segments);
    tseg_free(offset);
    tseg_free(patch_count);
    tseg_free(in_segment);
    return rc;
}
