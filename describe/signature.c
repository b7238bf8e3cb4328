/*
 * signature.c - the global shape signature used for retrieval (method paper Sec. 3 "Shape
 * query": Gal, Shamir, Cohen-Or 2007, with the paper's invitation to "integrate
 * state-of-the-art shape query" methods).
 *
 * Three L1-normalised blocks, concatenated, each scaled to a fixed mass (w_b^2 / sum w^2), so
 * the whole vector still sums to 1 and its Hellinger distance (what index/nn.c ranks by) is
 * sqrt of the weighted sum of the blocks' squared Hellinger distances:
 *
 *   1. Gal et al.'s 2-D histogram over the surface of (local diameter, centricity),
 *      TSEG_SIGNATURE_SDF_BINS x TSEG_SIGNATURE_CENTRICITY_BINS, row-major by SDF bin, each
 *      face adding its area (so the signature does not depend on the tessellation), soft-
 *      binned in both axes, optionally smoothed; weight 1.
 *   2. Geodesic distance distribution: the area-weighted histogram of the geodesic distances
 *      from TSEG_SIGNATURE_GEODESIC_SOURCES farthest-point source faces to every face, over
 *      3 cbar (TSEG_SIGNATURE_GEODESIC_BINS bins); intrinsic, so pose-oblivious like block 1;
 *      weight 2.
 *   3. Osada et al.'s D2 shape distribution of the whole surface: Euclidean distances between
 *      random pairs of the context's area-weighted surface samples, over 3 cbar
 *      (TSEG_SIGNATURE_D2_BINS bins); rotation-invariant but not articulation-invariant;
 *      weight 2.
 *
 * Measured on the full PSB, leave-one-out retrieval, mean of the category means
 * (bench/RESULTS.md "retrieval signature"): block 1 alone precision@10 0.702 / nearest
 * neighbour 0.911; blocks 1+2 0.781; 1+2+3 0.796 / 0.947. Either extra block alone is weaker
 * than block 1 (0.557, 0.523): they add what the (SDF, centricity) histogram cannot see, the
 * spread of the shape's extent.
 *
 * Block 1's axes, with cbar the area-weighted mean centricity of the mesh (its "size", nearly
 * unchanged by articulation, unlike a bounding box):
 *   SDF axis:        sdf_f / (signature_sdf_over * cbar), log-mapped with sdf_log_alpha and
 *                    clamped to [0, 1]: thickness relative to the shape's size, which keeps the
 *                    thin-vs-thick proportion that per-mesh max normalisation would erase
 *                    (signature_sdf_over <= 0 falls back to ctx->sdf_normalized);
 *   centricity axis: c_f / (signature_centricity_over * cbar), clamped to [0, 1]
 *                    (signature_centricity_over <= 0: c_f / max c).
 * These axes give ~0.05 more precision@10 than the per-mesh max normalisations.
 *
 * Invariance: every quantity is divided by cbar (uniform scale), is rotation-invariant, and
 * the geodesic sources (ties broken by the canonical face rank) and the D2 sample pairs (the
 * context's samples, drawn in canonical face order, paired by params.seed) do not depend on
 * how faces and vertices are numbered.
 *
 * References: Gal, Shamir, Cohen-Or, "Pose-oblivious shape signature", IEEE TVCG 13(2), 2007,
 * Sec. 3-4 (local diameter, centricity, the 2-D histogram); Osada, Funkhouser, Chazelle,
 * Dobkin, "Shape distributions", ACM TOG 21(4), 2002 (D2); method paper Sec. 3 "Shape query".
 */
#include "tseg_describe.h"

#include "describe_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SDF_BINS TSEG_SIGNATURE_SDF_BINS
#define C_BINS TSEG_SIGNATURE_CENTRICITY_BINS
#define JOINT_DIMS (SDF_BINS * C_BINS)
#define GEO_BINS TSEG_SIGNATURE_GEODESIC_BINS
#define D2_BINS TSEG_SIGNATURE_D2_BINS
/* Block weights (see the header): block b gets mass w_b^2 / sum of w^2. */
#define WEIGHT_JOINT 1.0
#define WEIGHT_GEODESIC 2.0
#define WEIGHT_D2 2.0
/* Both distance blocks histogram distance / (DISTANCE_OVER * cbar), clamped to [0, 1]. */
#define DISTANCE_OVER 3.0
#define D2_PAIRS 20000

/* Separable Gaussian blur of a SDF_BINS x C_BINS grid, sigma in bins, borders clamped. */
static void smooth(double *grid, double sigma)
{
    double kernel[9];
    int radius = (int)ceil(3 * sigma);
    if (radius > 4) radius = 4;
    if (radius < 1) return;
    double sum = 0;
    for (int k = -radius; k <= radius; k++) {
        kernel[k + radius] = exp(-0.5 * (double)(k * k) / (sigma * sigma));
        sum += kernel[k + radius];
    }
    for (int k = 0; k <= 2 * radius; k++) kernel[k] /= sum;
    double tmp[SDF_BINS * C_BINS];
    for (int i = 0; i < SDF_BINS; i++)
        for (int j = 0; j < C_BINS; j++) {
            double v = 0;
            for (int k = -radius; k <= radius; k++) {
                int jj = j + k < 0 ? 0 : (j + k >= C_BINS ? C_BINS - 1 : j + k);
                v += kernel[k + radius] * grid[i * C_BINS + jj];
            }
            tmp[i * C_BINS + j] = v;
        }
    for (int i = 0; i < SDF_BINS; i++)
        for (int j = 0; j < C_BINS; j++) {
            double v = 0;
            for (int k = -radius; k <= radius; k++) {
                int ii = i + k < 0 ? 0 : (i + k >= SDF_BINS ? SDF_BINS - 1 : i + k);
                v += kernel[k + radius] * tmp[ii * C_BINS + j];
            }
            grid[i * C_BINS + j] = v;
        }
}

/* Soft-bin (x, y) in [0,1]^2 with weight w: bilinear between the four nearest centres. */
static void soft_bin_2d(double *grid, double x, double y, double w)
{
    double row[SDF_BINS], col[C_BINS];
    memset(row, 0, sizeof row);
    memset(col, 0, sizeof col);
    tseg_describe_soft_bin(row, SDF_BINS, x, 1.0);
    tseg_describe_soft_bin(col, C_BINS, y, 1.0);
    /* At most two non-zero entries in each: find them. */
    int ri[2], ci[2], nr = 0, nc = 0;
    for (int i = 0; i < SDF_BINS && nr < 2; i++)
        if (row[i] != 0) ri[nr++] = i;
    for (int j = 0; j < C_BINS && nc < 2; j++)
        if (col[j] != 0) ci[nc++] = j;
    for (int a = 0; a < nr; a++)
        for (int b = 0; b < nc; b++) grid[ri[a] * C_BINS + ci[b]] += w * row[ri[a]] * col[ci[b]];
}

/* Scale hist [n] to sum to mass; a block without any weight gets its mass spread evenly
   (cannot happen for a mesh with area: block 2 always holds the sources' own faces). */
static void set_mass(double *hist, int n, double mass)
{
    double total = 0;
    for (int i = 0; i < n; i++) total += hist[i];
    for (int i = 0; i < n; i++) hist[i] = total > 0 ? hist[i] * mass / total : mass / n;
}

/* Block 1: Gal et al.'s (SDF, centricity) histogram, unnormalised. */
static void joint_block(const tseg_describe_context *ctx, double mean_c, double max_c,
                        double *grid)
{
    const tseg_describe_params *params = &ctx->params;
    double sdf_scale = params->signature_sdf_over > 0 ? params->signature_sdf_over * mean_c : 0;
    double c_scale = params->signature_centricity_over > 0
                         ? params->signature_centricity_over * mean_c : max_c;
    for (int32_t f = 0; f < ctx->mesh->n_faces; f++) {
        double y = c_scale > 0 ? ctx->centricity[f] / c_scale : 1.0;
        double x;
        if (sdf_scale > 0)
            x = tseg_describe_log_map(ctx->sdf[f] / sdf_scale, params->sdf_log_alpha);
        else
            x = ctx->sdf_normalized[f];
        soft_bin_2d(grid, x, y, ctx->face_areas[f]);
    }
    if (params->signature_smoothing > 0) smooth(grid, params->signature_smoothing);
}

/* Is face a before face b: larger key first, ties by canonical rank. */
static int before(double key_a, int32_t rank_a, double key_b, int32_t rank_b)
{
    return key_a > key_b || (key_a == key_b && rank_a < rank_b);
}

/*
 * Block 2: distances from farthest-point sources. The first source is the most central face
 * (smallest centricity), each next one the face farthest from those chosen so far within the
 * reach of the first (other components stay unreached and add nothing). Unnormalised.
 */
static tseg_status geodesic_block(const tseg_describe_context *ctx, double scale, double *hist)
{
    int32_t n = ctx->mesh->n_faces;
    double *dist = tseg_malloc_array((size_t)n, sizeof *dist);
    double *nearest = tseg_malloc_array((size_t)n, sizeof *nearest);
    tseg_status st = TSEG_NOMEM;
    if (!dist || !nearest) goto done;
    int32_t source = 0;
    for (int32_t f = 1; f < n; f++)
        if (before(-ctx->centricity[f], ctx->face_rank[f], -ctx->centricity[source],
                   ctx->face_rank[source]))
            source = f;
    for (int32_t f = 0; f < n; f++) nearest[f] = INFINITY;
    for (int s = 0; s < TSEG_SIGNATURE_GEODESIC_SOURCES; s++) {
        st = tseg_geodesic_from_faces(ctx->mesh, ctx->topology, &source, 1, dist);
        if (st != TSEG_OK) goto done;
        int32_t next = -1;
        for (int32_t f = 0; f < n; f++) {
            if (!isfinite(dist[f])) continue;
            tseg_describe_soft_bin(hist, GEO_BINS, dist[f] / scale, ctx->face_areas[f]);
            if (dist[f] < nearest[f]) nearest[f] = dist[f];
            if (isfinite(nearest[f]) &&
                (next < 0 || before(nearest[f], ctx->face_rank[f], nearest[next],
                                    ctx->face_rank[next])))
                next = f;
        }
        if (next < 0) break;
        source = next;
    }
    st = TSEG_OK;
done:
    tseg_free(dist);
    tseg_free(nearest);
    return st;
}

/* Block 3: D2 over the context's surface samples, taken in canonical face order (the stored
   samples are grouped by face index), random pairs from params.seed. Unnormalised. */
static tseg_status d2_block(const tseg_describe_context *ctx, double scale, double *hist)
{
    int32_t n = ctx->n_samples;
    if (n < 2) return TSEG_OK;
    int32_t *canon = tseg_malloc_array((size_t)n, sizeof *canon);
    if (!canon) return TSEG_NOMEM;
    int32_t at = 0;
    for (int32_t i = 0; i < ctx->mesh->n_faces; i++) {
        int32_t f = ctx->face_order[i];
        for (int32_t k = ctx->face_sample_start[f]; k < ctx->face_sample_start[f + 1]; k++)
            canon[at++] = k;
    }
    tseg_rng rng;
    tseg_rng_seed(&rng, ctx->params.seed ^ 0x6432u); /* "d2" */
    const double *p = ctx->sample_points;
    for (int k = 0; k < D2_PAIRS; k++) {
        int32_t i = (int32_t)tseg_rng_below(&rng, (uint64_t)n);
        int32_t j = (int32_t)tseg_rng_below(&rng, (uint64_t)(n - 1));
        if (j >= i) j++;
        const double *a = p + 3 * (size_t)canon[i], *b = p + 3 * (size_t)canon[j];
        double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        tseg_describe_soft_bin(hist, D2_BINS, sqrt(dx * dx + dy * dy + dz * dz) / scale, 1.0);
    }
    tseg_free(canon);
    return TSEG_OK;
}

tseg_status tseg_describe_signature(const tseg_describe_context *ctx, double *out_signature)
{
    if (!ctx || !out_signature) return TSEG_INVAL;
    int32_t n = ctx->mesh->n_faces;
    memset(out_signature, 0, TSEG_SIGNATURE_DIMS * sizeof *out_signature);

    double max_c = 0, mean_c = ctx->mean_centricity;
    for (int32_t f = 0; f < n; f++)
        if (ctx->centricity[f] > max_c) max_c = ctx->centricity[f];
    if (!(ctx->total_area > 0) || !(mean_c > 0)) return TSEG_NUMERIC;

    double *joint = out_signature;
    double *geo = out_signature + TSEG_SIGNATURE_OFFSET_GEODESIC;
    double *d2 = out_signature + TSEG_SIGNATURE_OFFSET_D2;
    joint_block(ctx, mean_c, max_c, joint);
    tseg_status st = geodesic_block(ctx, DISTANCE_OVER * mean_c, geo);
    if (st != TSEG_OK) return st;
    st = d2_block(ctx, DISTANCE_OVER * mean_c, d2);
    if (st != TSEG_OK) return st;

    double joint_total = 0;
    for (int i = 0; i < JOINT_DIMS; i++) joint_total += joint[i];
    if (!(joint_total > 0)) return TSEG_NUMERIC;
    const double w_sum = WEIGHT_JOINT * WEIGHT_JOINT + WEIGHT_GEODESIC * WEIGHT_GEODESIC +
                         WEIGHT_D2 * WEIGHT_D2;
    set_mass(joint, JOINT_DIMS, WEIGHT_JOINT * WEIGHT_JOINT / w_sum);
    set_mass(geo, GEO_BINS, WEIGHT_GEODESIC * WEIGHT_GEODESIC / w_sum);
    set_mass(d2, D2_BINS, WEIGHT_D2 * WEIGHT_D2 / w_sum);
    return TSEG_OK;
}
