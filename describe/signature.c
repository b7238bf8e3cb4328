/*
 * signature.c - the global shape signature used for retrieval (method paper Sec. 3 "Shape
 * query": Gal, Shamir, Cohen-Or 2007, with the paper's invitation to "integrate
 * state-of-the-art shape query" methods).
 *
 * Four L1-normalised blocks, concatenated, each scaled to a fixed mass, so the whole vector
 * still sums to 1 and its Hellinger distance (what index/nn.c ranks by) is sqrt of the
 * mass-weighted sum of the blocks' squared Hellinger distances. Block 4 holds
 * TSEG_SIGNATURE_SYMMETRY_MASS (0.3); blocks 1-3 share the rest as w_b^2 / sum w^2:
 *
 *   1. Gal et al.'s 2-D histogram over the surface of (local diameter, centricity),
 *      TSEG_SIGNATURE_SDF_BINS x TSEG_SIGNATURE_CENTRICITY_BINS, row-major by SDF bin, each
 *      face adding its area (so the signature does not depend on the tessellation), soft-
 *      binned in both axes, optionally smoothed; weight 1.
 *   2. Geodesic distance distribution: the area-weighted histogram of the geodesic distances
 *      from TSEG_SIGNATURE_GEODESIC_SOURCES farthest-point source faces (the centricity's
 *      first ones) to every face of their component, over
 *      3 cbar (TSEG_SIGNATURE_GEODESIC_BINS bins); intrinsic, so pose-oblivious like block 1;
 *      weight 2.
 *   3. Osada et al.'s D2 shape distribution of the whole surface: Euclidean distances between
 *      random pairs of the context's area-weighted surface samples, over 3 cbar
 *      (TSEG_SIGNATURE_D2_BINS bins); rotation-invariant but not articulation-invariant;
 *      weight 2.
 *   4. Rotational asymmetry (tseg_describe_rotational_asymmetry): how far the surface is from
 *      a surface of revolution about one of its principal axes. Vases, bearings, cups and
 *      mechanical parts are close to one, busts, teddies and fish are not, and blocks 1-3
 *      hardly tell them apart (a vase's nearest neighbours are busts). Two numbers in [0, 1], area asymmetry a1 and
 *      radius asymmetry a2, each stored as the 2-bin histogram (a, 1 - a) at mass 0.15, so
 *      the block is a distribution like the others.
 *
 * What each block adds to leave-one-out retrieval on the PSB, and how the mass of block 4 was
 * chosen, is in bench/RESULTS.md ("Retrieval signature"): blocks 2 and 3 see the spread of
 * the shape's extent that the (SDF, centricity) histogram cannot, block 4 separates the
 * near-revolution shapes.
 *
 * Block 4 in detail: the principal axes e0, e1, e2 are the eigenvectors of the area-weighted
 * covariance of the face centroids about their area-weighted mean m. About each axis a, a
 * face at centroid c has height h = (c - m).e_a and radius r = |c - m - h e_a|; the heights
 * [min h, max h] are cut into TSEG_SIGNATURE_SYMMETRY_SLICES equal slices and the angle
 * atan2((c - m).u2, (c - m).u1) around the axis, with u1 = e_(a+1)%3 and u2 = e_a x u1, into
 * TSEG_SIGNATURE_SYMMETRY_SECTORS sectors; each slice b and sector s sums area A[b][s] and
 * area * radius R[b][s]. Then
 *   area asymmetry   = sum_b (sum_s |A[b][s] - mean_s A[b][s]|) / 2 / total area: the
 *                      fraction of the area that must move between sectors to even them out;
 *   radius asymmetry = sum_b T_b * mean_s |rbar_s - mean rbar| / mean rbar / total area, with
 *                      rbar_s = R / A over the slice's non-empty sectors and T_b its area;
 * a1 and a2 are each the minimum over the three axes (independently), clamped to [0, 1].
 * Both are 0 for a surface of revolution about a principal axis (tests/describe: a capped
 * cylinder and a lathed vase give < 1e-5 in any pose, a five-arm star 0.17 / 0.22).
 * Invariant to translation and uniform scale (heights are binned relative to their range,
 * areas divided by the total), to rotation (the frame is the shape's own; the sign of an
 * eigenvector and which of the other two becomes u1 only shift or mirror the sectors, which
 * the measures do not see) and to face numbering (every sum runs in the canonical face
 * order). Degenerate case: when the two eigenvalues other than e_a's are equal (a symmetric
 * shape about e_a, or one with a 4-fold symmetry) the eigenvectors, and so the sectors'
 * angular origin, are arbitrary within that plane. For a surface of revolution this is
 * harmless, its sectors are equal at any origin; a shape with only a discrete symmetry can
 * measure differently in different poses (PSB Mech model 328, whose pattern repeats every
 * 45 degrees about its axis, is one; bench/RESULTS.md has its values).
 *
 * Block 1's axes, with cbar the area-weighted mean centricity of the mesh (its "size", nearly
 * unchanged by articulation, unlike a bounding box):
 *   SDF axis:        sdf_f / (signature_sdf_over * cbar), log-mapped with sdf_log_alpha and
 *                    clamped to [0, 1]: thickness relative to the shape's size, which keeps the
 *                    thin-vs-thick proportion that per-mesh max normalisation would erase
 *                    (signature_sdf_over <= 0 falls back to ctx->sdf_normalized);
 *   centricity axis: c_f / (signature_centricity_over * cbar), clamped to [0, 1]
 *                    (signature_centricity_over <= 0: c_f / max c).
 * bench/RESULTS.md compares these axes with the per-mesh max normalisations.
 *
 * Invariance: every quantity of blocks 1-3 is divided by cbar (uniform scale), is rotation-
 * invariant, and the geodesic sources (ties broken by the canonical face rank) and the D2
 * sample pairs (the context's samples, drawn in canonical face order, paired by params.seed)
 * do not depend on how faces and vertices are numbered; block 4 as above.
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
/* Block weights (see the header): block b of 1-3 gets mass (1 - SYMMETRY_MASS) w_b^2 / sum
   of w^2. */
#define WEIGHT_JOINT 1.0
#define WEIGHT_GEODESIC 2.0
#define WEIGHT_D2 2.0
/* Both distance blocks histogram distance / (DISTANCE_OVER * cbar), clamped to [0, 1]. */
#define DISTANCE_OVER 3.0
#define D2_PAIRS 20000
#define SLICES TSEG_SIGNATURE_SYMMETRY_SLICES
#define SECTORS TSEG_SIGNATURE_SYMMETRY_SECTORS
#define SIGNATURE_PI 3.14159265358979323846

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
 * Block 2: distances from farthest-point sources: the first TSEG_SIGNATURE_GEODESIC_SOURCES
 * sources of the centricity's farthest-point sampling (the face nearest the area centroid,
 * then each next the face farthest from those before), of the component holding the most
 * central face (smallest centricity; ties by canonical rank); the fields come with the
 * context, so no further march. Faces of other components add nothing. Unnormalised.
 */
static tseg_status geodesic_block(const tseg_describe_context *ctx, double scale, double *hist)
{
    int32_t n = ctx->mesh->n_faces;
    int32_t central = 0;
    for (int32_t f = 1; f < n; f++)
        if (before(-ctx->centricity[f], ctx->face_rank[f], -ctx->centricity[central],
                   ctx->face_rank[central]))
            central = f;
    const int32_t *component = ctx->topology->face_component;
    for (int s = 0; s < TSEG_SIGNATURE_GEODESIC_SOURCES; s++) {
        const double *dist = ctx->geodesic_fields + (size_t)s * (size_t)n;
        for (int32_t f = 0; f < n; f++)
            if (component[f] == component[central] && isfinite(dist[f]))
                tseg_describe_soft_bin(hist, GEO_BINS, dist[f] / scale, ctx->face_areas[f]);
    }
    return TSEG_OK;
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

/*
 * The two asymmetry measures about one axis: axis [3] unit, ref [3] a unit vector orthogonal
 * to it (the sectors' angular origin), c [n*3] face centroids, mean [3] their area-weighted
 * mean, total the mesh's area. out [2]: area asymmetry, radius asymmetry (not clamped).
 */
static void asymmetry_about(const tseg_describe_context *ctx, const double *c,
                            const double mean[3], double total, const double axis[3],
                            const double ref[3], double out[2])
{
    int32_t n = ctx->mesh->n_faces;
    /* u2 = axis x ref: (ref, u2, axis) is right-handed, angles counter-clockwise about axis. */
    const double u2[3] = {axis[1] * ref[2] - axis[2] * ref[1],
                          axis[2] * ref[0] - axis[0] * ref[2],
                          axis[0] * ref[1] - axis[1] * ref[0]};
    double h_min = INFINITY, h_max = -INFINITY;
    for (int32_t f = 0; f < n; f++) {
        const double *p = c + 3 * (size_t)f;
        double h = (p[0] - mean[0]) * axis[0] + (p[1] - mean[1]) * axis[1] +
                   (p[2] - mean[2]) * axis[2];
        if (h < h_min) h_min = h;
        if (h > h_max) h_max = h;
    }
    double range = h_max - h_min;
    double area[SLICES][SECTORS], area_radius[SLICES][SECTORS];
    memset(area, 0, sizeof area);
    memset(area_radius, 0, sizeof area_radius);
    for (int32_t i = 0; i < n; i++) {
        int32_t f = ctx->face_order[i];
        const double *p = c + 3 * (size_t)f;
        double d[3] = {p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]};
        double h = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
        double x = d[0] * ref[0] + d[1] * ref[1] + d[2] * ref[2];
        double y = d[0] * u2[0] + d[1] * u2[1] + d[2] * u2[2];
        /* The radius from the in-plane components: equal to |d - h axis| for an orthonormal
           frame, and never negative under rounding. */
        double radius = sqrt(x * x + y * y);
        int b = range > 0 ? (int)floor((h - h_min) / range * SLICES) : 0;
        if (b > SLICES - 1) b = SLICES - 1; /* the top face, h == h_max */
        if (b < 0) b = 0;
        int s = (int)floor((atan2(y, x) + SIGNATURE_PI) / (2 * SIGNATURE_PI) * SECTORS) % SECTORS;
        if (s < 0) s += SECTORS;
        area[b][s] += ctx->face_areas[f];
        area_radius[b][s] += ctx->face_areas[f] * radius;
    }
    double moved = 0, radius_spread = 0;
    for (int b = 0; b < SLICES; b++) {
        double slice = 0;
        for (int s = 0; s < SECTORS; s++) slice += area[b][s];
        if (!(slice > 0)) continue;
        double even = slice / SECTORS, dev = 0;
        for (int s = 0; s < SECTORS; s++) dev += fabs(area[b][s] - even);
        moved += dev / 2; /* the area that must move to even the sectors out */
        double rbar[SECTORS], rbar_mean = 0;
        int filled = 0;
        for (int s = 0; s < SECTORS; s++)
            if (area[b][s] > 0) {
                rbar[filled] = area_radius[b][s] / area[b][s];
                rbar_mean += rbar[filled++];
            }
        rbar_mean /= filled;
        if (!(rbar_mean > 0)) continue; /* every face of the slice on the axis */
        double rdev = 0;
        for (int k = 0; k < filled; k++) rdev += fabs(rbar[k] - rbar_mean);
        radius_spread += slice * (rdev / filled) / rbar_mean;
    }
    out[0] = moved / total;
    out[1] = radius_spread / total;
}

static double clamp01(double x)
{
    return x > 1 ? 1 : (x >= 0 ? x : 0); /* NaN -> 0 */
}

tseg_status tseg_describe_rotational_asymmetry(const tseg_describe_context *ctx,
                                               double out_asymmetry[2])
{
    if (!ctx || !out_asymmetry) return TSEG_INVAL;
    int32_t n = ctx->mesh->n_faces;
    double *c = tseg_malloc_array((size_t)n * 3, sizeof *c);
    if (!c) return TSEG_NOMEM;
    tseg_mesh_face_centroids(ctx->mesh, c);
    double mean[3], v[3][3];
    double total = tseg_describe_principal_axes(c, ctx->face_areas, ctx->face_order, n, mean, v);
    if (!(total > 0)) {
        tseg_free(c);
        return TSEG_NUMERIC;
    }
    double best[2] = {INFINITY, INFINITY};
    for (int a = 0; a < 3; a++) {
        /* Eigenvector a's sign and which of the other two comes next depend on the pose, but
           either choice only permutes (shifts or mirrors) the 8 sectors, which the measures
           do not see. */
        int o = (a + 1) % 3;
        double axis[3] = {v[0][a], v[1][a], v[2][a]}, ref[3] = {v[0][o], v[1][o], v[2][o]};
        double m[2];
        asymmetry_about(ctx, c, mean, total, axis, ref, m);
        if (m[0] < best[0]) best[0] = m[0];
        if (m[1] < best[1]) best[1] = m[1];
    }
    tseg_free(c);
    out_asymmetry[0] = clamp01(best[0]);
    out_asymmetry[1] = clamp01(best[1]);
    return TSEG_OK;
}

tseg_status tseg_describe_signature(const tseg_describe_context *ctx, double *out_signature)
{
    if (!ctx || !out_signature) return TSEG_INVAL;
    if (!ctx->geodesic_fields) return TSEG_INVAL; /* a context from stored fields */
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

    double asym[2];
    st = tseg_describe_rotational_asymmetry(ctx, asym);
    if (st != TSEG_OK) return st;

    double joint_total = 0;
    for (int i = 0; i < JOINT_DIMS; i++) joint_total += joint[i];
    if (!(joint_total > 0)) return TSEG_NUMERIC;
    /* Blocks 1-3 share 1 - SYMMETRY_MASS in the ratio of their squared weights. */
    const double w_sum = WEIGHT_JOINT * WEIGHT_JOINT + WEIGHT_GEODESIC * WEIGHT_GEODESIC +
                         WEIGHT_D2 * WEIGHT_D2;
    const double rest = 1 - TSEG_SIGNATURE_SYMMETRY_MASS;
    set_mass(joint, JOINT_DIMS, rest * WEIGHT_JOINT * WEIGHT_JOINT / w_sum);
    set_mass(geo, GEO_BINS, rest * WEIGHT_GEODESIC * WEIGHT_GEODESIC / w_sum);
    set_mass(d2, D2_BINS, rest * WEIGHT_D2 * WEIGHT_D2 / w_sum);
    /* Block 4: each measure a as the 2-bin histogram (a, 1 - a) at mass SYMMETRY_MASS / 2, so
       the vector stays a distribution and the Hellinger distance covers it too. */
    double *sym = out_signature + TSEG_SIGNATURE_OFFSET_SYMMETRY;
    const double mu = TSEG_SIGNATURE_SYMMETRY_MASS / 2;
    sym[0] = mu * asym[0];
    sym[1] = mu * (1 - asym[0]);
    sym[2] = mu * asym[1];
    sym[3] = mu * (1 - asym[1]);
    return TSEG_OK;
}
