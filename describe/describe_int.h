/*
 * describe_int.h - helpers shared by the files of describe/ (not public).
 */
#ifndef TSEG_DESCRIBE_INT_H
#define TSEG_DESCRIBE_INT_H

#include "tseg_describe.h"

/* Area-weighted quantile q in [0, 1] of values [n] (weights [n], negatives count as 0). */
tseg_status tseg_describe_weighted_quantile(const double *values, const double *weights,
                                            int32_t n, double q, double *out);

/* Shapira et al.'s log map of x clamped to [0, 1]: log(1 + alpha x) / log(1 + alpha). */
double tseg_describe_log_map(double x, double alpha);

/*
 * Add weight w at position x in [0, 1] to a histogram of n_bins bins over [0, 1] by linear
 * interpolation between the two nearest bin centres (soft binning: the histogram changes
 * continuously with x, which keeps descriptors stable under resampling). x sits between the
 * centres (i + 0.5) / n of two bins and splits w by distance; beyond the outer centres it
 * goes wholly to the outer bin; NaN counts as 0. Inline: it runs once per face and pair.
 */
static inline void tseg_describe_soft_bin(double *hist, int n_bins, double x, double w)
{
    if (!(x >= 0)) x = 0; /* also catches NaN */
    if (x > 1) x = 1;
    double pos = x * (double)n_bins - 0.5;
    if (pos <= 0) {
        hist[0] += w;
        return;
    }
    if (pos >= (double)(n_bins - 1)) {
        hist[n_bins - 1] += w;
        return;
    }
    int lo = (int)pos; /* pos > 0: truncation is floor */
    double t = pos - (double)lo;
    hist[lo] += w * (1 - t);
    hist[lo + 1] += w * t;
}

/* SplitMix64's finaliser: a well-mixed 64-bit value of z. */
static inline uint64_t tseg_describe_mix64(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/*
 * Where soft binning (above) puts x: the weight share t in [0, 1] goes to bin lo + 1, the rest
 * to bin lo, lo in [0, n_bins - 2] (n_bins >= 2). Beyond the outer centres t is 0 or 1.
 */
static inline void tseg_describe_soft_split(int n_bins, double x, int32_t *out_lo, double *out_t)
{
    if (!(x >= 0)) x = 0;
    if (x > 1) x = 1;
    double pos = x * (double)n_bins - 0.5;
    if (pos <= 0) {
        *out_lo = 0;
        *out_t = 0;
    } else if (pos >= (double)(n_bins - 1)) {
        *out_lo = n_bins - 2;
        *out_t = 1;
    } else {
        *out_lo = (int32_t)pos;
        *out_t = pos - (double)*out_lo;
    }
}

/*
 * The SDF histogram of a face set in integers (segment.c), so that the sums over the parts of
 * a union (parts.c) equal the sums over its faces exactly, in any order: a face of area a
 * weighs round(a / mesh area * TSEG_DESCRIBE_AREA_UNITS) units, split between its two bins by
 * soft binning (rounded once, the two shares summing to the face's units), and for sets
 * without area one TSEG_DESCRIBE_COUNT_UNIT per face split alike. hash is the sum of a mix of
 * the faces' canonical ranks (the D2 seed), n_samples the context samples in the faces.
 */
#define TSEG_DESCRIBE_AREA_UNITS 4503599627370496.0 /* 2^52 */
#define TSEG_DESCRIBE_COUNT_UNIT 4294967296LL       /* 2^32 */

typedef struct tseg_describe_sums {
    int64_t area_hist[TSEG_DESCRIBE_SDF_BINS];
    int64_t count_hist[TSEG_DESCRIBE_SDF_BINS];
    int64_t area;
    uint64_t hash;
    int32_t n_faces;
    int32_t n_samples;
} tseg_describe_sums;

/* Add the face of canonical rank r (ctx's rank_* arrays) to sums. */
static inline void tseg_describe_sums_add_rank(tseg_describe_sums *sums,
                                               const tseg_describe_context *ctx, int32_t r)
{
    int32_t lo = ctx->rank_sdf_bin[r];
    int64_t high = ctx->rank_area_high[r];
    sums->area_hist[lo] += ctx->rank_area_units[r] - high;
    sums->area_hist[lo + 1] += high;
    int64_t count_high = ctx->rank_count_high[r];
    sums->count_hist[lo] += TSEG_DESCRIBE_COUNT_UNIT - count_high;
    sums->count_hist[lo + 1] += count_high;
    sums->area += ctx->rank_area_units[r];
    sums->hash += ctx->rank_hash[r]; /* commutative */
    sums->n_faces++;
    sums->n_samples += ctx->rank_sample_start[r + 1] - ctx->rank_sample_start[r];
}

/* Add the sums b to a. */
void tseg_describe_sums_merge(tseg_describe_sums *a, const tseg_describe_sums *b);

/*
 * The descriptor of a face set from its sums and its points [n_points*3] in canonical order
 * (segment.c's point rule): SDF histogram, box context and the D2 seeded by the set.
 */
void tseg_describe_finish(const tseg_describe_context *ctx, const tseg_describe_sums *sums,
                          const double *points, int32_t n_points, double *out_descriptor);

/*
 * Weighted mean and principal axes of points [n*3] (box.c): weights [n] or NULL (each 1),
 * order [n] the point indices in the order the sums run (NULL: 0..n-1; a canonical order makes
 * the result independent of how the points are numbered). out_mean [3]; out_axes [3][3] the
 * covariance's eigenvectors as columns (tseg_describe_jacobi3; the covariance is left
 * unnormalised, which its eigenvectors do not see). Returns the total weight; with a total
 * <= 0 the outputs are not set.
 */
double tseg_describe_principal_axes(const double *points, const double *weights,
                                    const int32_t *order, int32_t n, double out_mean[3],
                                    double out_axes[3][3]);

/*
 * Principal-axis box of points [n*3]: extents along the three principal axes, sorted
 * descending into out_extents [3] (length >= width >= height).
 */
void tseg_describe_pca_box(const double *points, int32_t n, double *out_extents);

/* D2 histogram of points [n*3]: n_bins bins over [0, 1] of |p - q| / scale, sums to 1
   (zeros when there is no pair). Uses all pairs when there are at most n_pairs of them,
   else n_pairs random pairs from rng. */
void tseg_describe_d2(const double *points, int32_t n, double scale, int n_pairs, tseg_rng *rng,
                      int n_bins, double *out_hist);

#endif /* TSEG_DESCRIBE_INT_H */
