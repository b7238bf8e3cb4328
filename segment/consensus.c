/*
 * consensus.c - selection costs from the generated segmentations: the expected Rand
 * disagreement of each candidate segment with an ensemble of segmentations.
 *
 * The benchmark's Rand index (benchmark paper Sec. 3.4.3; docs/METRICS.md) decomposes over
 * the segments of the segmentation being scored. With n_i faces in segment i of S, m_g in
 * segment g of a reference R and n_ig in both, the face pairs on which S and R disagree are
 *     sum_i C(n_i) + sum_g C(m_g) - 2 sum_{i,g} C(n_ig),          C(x) = x (x - 1) / 2,
 * and the middle sum does not depend on S. Against an ensemble of references in which two
 * patches p, q lie in one segment with probability Q(p, q), the expected disagreement of a
 * cover is therefore a constant plus sum_i c_i, with (C(x) ~ x^2 / 2, faces of one patch always
 * together: Q(p, p) = 1)
 *     c_i = (2 theta n_i^2 - 2 sum_{p,q in i} n_p n_q Q(p, q)) / N^2,
 * where n_p counts the faces of patch p and theta = 1/2 is exactly the Rand disagreement (a
 * larger theta asks for more agreement before two patches share a segment: finer covers).
 * The selection ILP (select.c, Eq. 3-6's exact cover) minimising sum_i x_i c_i then returns
 * the cover of candidates closest, in expected Rand distance, to the ensemble: a median
 * partition restricted to the candidates.
 *
 * The ensemble is the randomized-cut segmentations themselves (Sec. 3: 80 per target k over
 * the retrieved shapes' k range, plus the highest-min-cut ones), each weighted by how well
 * the database reconstructs it: w_j = exp(-(e_j - e_min) / (T sd(e))), e_j the face-weighted
 * mean of its segments' L2 reconstruction errors (the prefilter of Sec. 4.1, available for
 * every candidate), e_min and sd(e) the smallest and the standard deviation over the
 * ensemble. T -> infinity is the plain partition function of Golovinskiy & Funkhouser 2008
 * (co-membership instead of their cut probability per edge); small T trusts the database's
 * best-explained segmentations alone. The whole-component segmentation (the cover that is
 * always generated first) is not part of the ensemble unless it is the only one.
 *
 * Measurements (PSB leave-one-out, bench segment) are in pipeline.c's file comment.
 */
#include "tseg_oversegment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Faces of the original mesh in every patch. */
static void patch_face_counts(const tseg_patches *patches, double *out_counts)
{
    memset(out_counts, 0, (size_t)patches->n_patches * sizeof *out_counts);
    for (int32_t f = 0; f < patches->n_faces; f++) out_counts[patches->face_patch[f]] += 1.0;
}

/* The patches' face map: every face in a patch. */
static tseg_status check_patches(const tseg_patches *patches, tseg_error *err)
{
    if (!patches || patches->n_patches < 1 || patches->n_faces < 1 || !patches->face_patch)
        return tseg_error_set(err, TSEG_INVAL, "consensus: bad arguments");
    for (int32_t f = 0; f < patches->n_faces; f++)
        if (patches->face_patch[f] < 0 || patches->face_patch[f] >= patches->n_patches)
            return tseg_error_set(err, TSEG_INVAL, "consensus: face %d has patch %d of %d",
                                  (int)f, (int)patches->face_patch[f],
                                  (int)patches->n_patches);
    return TSEG_OK;
}

/* The patches and the generated segmentations. */
static tseg_status check_inputs(const tseg_patches *patches, const tseg_candidates *cand,
                                tseg_error *err)
{
    tseg_status rc = check_patches(patches, err);
    if (rc != TSEG_OK) return rc;
    if (!cand || !cand->seg_start || cand->n_segmentations < 1 || !cand->segm_start ||
        !cand->segm_segments)
        return tseg_error_set(err, TSEG_INVAL, "consensus: bad arguments");
    int32_t n_entries = cand->segm_start[cand->n_segmentations];
    for (int32_t t = 0; t < n_entries; t++)
        if (cand->segm_segments[t] < 0 || cand->segm_segments[t] >= cand->n_segments)
            return tseg_error_set(err, TSEG_INVAL,
                                  "consensus: a segmentation lists segment %d of %d",
                                  (int)cand->segm_segments[t], (int)cand->n_segments);
    return TSEG_OK;
}

tseg_status tseg_consensus_weights(const tseg_patches *patches, const tseg_candidates *cand,
                                   const double *segment_errors, double temperature,
                                   double *out_weights, tseg_error *err)
{
    tseg_status rc = check_inputs(patches, cand, err);
    if (rc != TSEG_OK) return rc;
    if (!segment_errors || !out_weights)
        return tseg_error_set(err, TSEG_INVAL, "consensus: bad arguments");
    int32_t n_segm = cand->n_segmentations;
    double *counts = tseg_malloc_array((size_t)patches->n_patches, sizeof(double));
    double *segment_faces = tseg_calloc((size_t)(cand->n_segments > 0 ? cand->n_segments : 1),
                                        sizeof(double));
    if (!counts || !segment_faces) {
        rc = tseg_error_set(err, TSEG_NOMEM, "consensus: out of memory");
        goto done;
    }
    patch_face_counts(patches, counts);
    for (int32_t i = 0; i < cand->n_segments; i++)
        for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
            segment_faces[i] += counts[cand->seg_patches[q]];
    /* The whole-component cover (segmentation 0) joins only when it is alone. */
    int32_t first = n_segm > 1 ? 1 : 0;
    double e_min = INFINITY, e_sum = 0, e_sq = 0;
    out_weights[0] = 0;
    for (int32_t j = first; j < n_segm; j++) {
        double e = 0;
        for (int32_t t = cand->segm_start[j]; t < cand->segm_start[j + 1]; t++) {
            int32_t i = cand->segm_segments[t];
            e += segment_faces[i] / (double)patches->n_faces * segment_errors[i];
        }
        if (!isfinite(e)) {
            rc = tseg_error_set(err, TSEG_NUMERIC, "consensus: segmentation %d has error %g",
                                (int)j, e);
            goto done;
        }
        out_weights[j] = e;
        if (e < e_min) e_min = e;
        e_sum += e;
        e_sq += e * e;
    }
    int32_t n_used = n_segm - first;
    double mean = e_sum / n_used;
    double sd = sqrt(fmax(0.0, e_sq / n_used - mean * mean));
    for (int32_t j = first; j < n_segm; j++) {
        if (temperature <= 0 || !(sd > 0))
            out_weights[j] = 1.0;
        else
            out_weights[j] = exp(-(out_weights[j] - e_min) / (temperature * sd));
    }
done:
    tseg_free(counts);
    tseg_free(segment_faces);
    return rc;
}

tseg_status tseg_consensus_costs(const tseg_patches *patches, const tseg_candidates *cand,
                                 const double *segmentation_weights, double theta,
                                 double *out_costs, tseg_error *err)
{
    tseg_status rc = check_inputs(patches, cand, err);
    if (rc != TSEG_OK) return rc;
    if (!segmentation_weights || !out_costs || !isfinite(theta))
        return tseg_error_set(err, TSEG_INVAL, "consensus: bad arguments");
    int32_t n_patches = patches->n_patches;
    size_t n_pairs = (size_t)n_patches * (size_t)n_patches;
    double *together = tseg_calloc(n_pairs, sizeof(double)); /* Q(p, q), row-major */
    double *counts = tseg_malloc_array((size_t)n_patches, sizeof(double));
    if (!together || !counts) {
        rc = tseg_error_set(err, TSEG_NOMEM, "consensus: out of memory");
        goto done;
    }
    patch_face_counts(patches, counts);
    double w_sum = 0;
    for (int32_t j = 0; j < cand->n_segmentations; j++) {
        double w = segmentation_weights[j];
        if (!(w >= 0) || !isfinite(w)) {
            rc = tseg_error_set(err, TSEG_INVAL, "consensus: segmentation %d has weight %g",
                                (int)j, w);
            goto done;
        }
        if (w == 0) continue;
        w_sum += w;
        for (int32_t t = cand->segm_start[j]; t < cand->segm_start[j + 1]; t++) {
            int32_t i = cand->segm_segments[t];
            for (int32_t a = cand->seg_start[i]; a < cand->seg_start[i + 1]; a++) {
                double *row = together + (size_t)cand->seg_patches[a] * (size_t)n_patches;
                for (int32_t b = cand->seg_start[i]; b < cand->seg_start[i + 1]; b++)
                    row[cand->seg_patches[b]] += w;
            }
        }
    }
    if (!(w_sum > 0)) {
        rc = tseg_error_set(err, TSEG_INVAL, "consensus: every segmentation has weight 0");
        goto done;
    }
    for (size_t z = 0; z < n_pairs; z++) together[z] /= w_sum;
    for (int32_t p = 0; p < n_patches; p++) together[(size_t)p * (size_t)n_patches + (size_t)p] = 1.0;
    double n2 = (double)patches->n_faces * (double)patches->n_faces;
    for (int32_t i = 0; i < cand->n_segments; i++) {
        double faces = 0, same = 0;
        for (int32_t a = cand->seg_start[i]; a < cand->seg_start[i + 1]; a++) {
            int32_t p = cand->seg_patches[a];
            const double *row = together + (size_t)p * (size_t)n_patches;
            double inner = 0;
            for (int32_t b = cand->seg_start[i]; b < cand->seg_start[i + 1]; b++) {
                int32_t q = cand->seg_patches[b];
                inner += counts[q] * row[q];
            }
            faces += counts[p];
            same += counts[p] * inner;
        }
        out_costs[i] = (2.0 * theta * faces * faces - 2.0 * same) / n2;
    }
done:
    tseg_free(together);
    tseg_free(counts);
    return rc;
}

tseg_status tseg_consensus_reference_costs(const tseg_patches *patches,
                                           const tseg_candidates *cand, int32_t n_references,
                                           const int32_t *const *references, double *out_costs,
                                           tseg_error *err)
{
    tseg_status rc = check_patches(patches, err);
    if (rc != TSEG_OK) return rc;
    if (!cand || !cand->seg_start || n_references < 1 || !references || !out_costs)
        return tseg_error_set(err, TSEG_INVAL, "consensus: bad arguments");
    int32_t n_faces = patches->n_faces, n_patches = patches->n_patches;
    int32_t *n_ref_segments = tseg_calloc((size_t)n_references, sizeof(int32_t));
    int32_t *offset = tseg_calloc((size_t)n_references + 1, sizeof(int32_t));
    double *patch_count = NULL; /* [n_patches x sum of reference segment counts] faces */
    double *in_segment = NULL;
    if (!n_ref_segments || !offset) {
        rc = tseg_error_set(err, TSEG_NOMEM, "consensus: out of memory");
        goto done;
    }
    for (int32_t r = 0; r < n_references; r++) {
        if (!references[r]) {
            rc = tseg_error_set(err, TSEG_INVAL, "consensus: reference %d is NULL", (int)r);
            goto done;
        }
        for (int32_t f = 0; f < n_faces; f++) {
            int32_t g = references[r][f];
            if (g < 0 || g >= n_faces) {
                rc = tseg_error_set(err, TSEG_INVAL,
                                    "consensus: reference %d gives face %d segment %d", (int)r,
                                    (int)f, (int)g);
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
        rc = tseg_error_set(err, TSEG_NOMEM, "consensus: out of memory");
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
                rc = tseg_error_set(err, TSEG_INVAL, "consensus: candidate %d has patch %d",
                                    (int)i, (int)p);
                goto done;
            }
            const double *row = patch_count + (size_t)p * (size_t)width;
            for (int32_t g = 0; g < width; g++) in_segment[g] += row[g];
        }
        double faces = 0;
        for (int32_t g = 0; g < offset[1]; g++) faces += in_segment[g];
        double same = 0;
        for (int32_t g = 0; g < width; g++) same += in_segment[g] * (in_segment[g] - 1) / 2;
        out_costs[i] = (faces * (faces - 1) / 2 - 2 * same / n_references) / n2;
    }
done:
    tseg_free(n_ref_segments);
    tseg_free(offset);
    tseg_free(patch_count);
    tseg_free(in_segment);
    return rc;
}
