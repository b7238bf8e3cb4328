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
