/*
 * box.c - the PCA-oriented bounding box of a point set (the segment context of Sec. 4.1).
 *
 * Axes are the eigenvectors of the points' covariance (tseg_describe_jacobi3, defined here and
 * shared with signature.c's symmetry block: cyclic Jacobi rotations on the 3x3 symmetric
 * matrix, exact to rounding, a handful of sweeps; at this size it is cheaper than a LAPACK
 * driver such as dsyev and as accurate, and describe/ depends on no third-party library);
 * the extents are max - min of the projections. Invariant to rotation and translation of the points, and to their order up to
 * rounding.
 *
 * References: method paper Sec. 4.1 "(a) global ratio: the length, width, height and diagonal
 * length of the segment oriented bounding box"; Golub & Van Loan, Matrix Computations,
 * Sec. 8.5 (Jacobi method).
 */
#include "describe_int.h"

#include <math.h>

void tseg_describe_jacobi3(double a[3][3], double v[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) v[i][j] = i == j ? 1.0 : 0.0;
    for (int sweep = 0; sweep < 32; sweep++) {
        double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
        double diag = fabs(a[0][0]) + fabs(a[1][1]) + fabs(a[2][2]);
        if (off <= 1e-15 * diag || off == 0) return;
        for (int p = 0; p < 2; p++) {
            for (int q = p + 1; q < 3; q++) {
                if (a[p][q] == 0) continue;
                double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 3; k++) {
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
}

double tseg_describe_principal_axes(const double *points, const double *weights,
                                    const int32_t *order, int32_t n, double out_mean[3],
                                    double out_axes[3][3])
{
    double total = 0, mean[3] = {0, 0, 0};
    for (int32_t i = 0; i < n; i++) {
        int32_t p = order ? order[i] : i;
        double w = weights ? weights[p] : 1.0;
        total += w;
        for (int k = 0; k < 3; k++) mean[k] += w * points[3 * (size_t)p + (size_t)k];
    }
    if (!(total > 0)) return total;
    for (int k = 0; k < 3; k++) mean[k] /= total;
    double cov[3][3] = {{0}};
    for (int32_t i = 0; i < n; i++) {
        int32_t p = order ? order[i] : i;
        double w = weights ? weights[p] : 1.0, d[3];
        for (int k = 0; k < 3; k++) d[k] = points[3 * (size_t)p + (size_t)k] - mean[k];
        for (int r = 0; r < 3; r++)
            for (int c = r; c < 3; c++) cov[r][c] += w * d[r] * d[c];
    }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < r; c++) cov[r][c] = cov[c][r];
    for (int k = 0; k < 3; k++) out_mean[k] = mean[k];
    tseg_describe_jacobi3(cov, out_axes);
    return total;
}

void tseg_describe_pca_box(const double *points, int32_t n, double *out_extents)
{
    out_extents[0] = out_extents[1] = out_extents[2] = 0;
    if (n < 2) return;
    double mean[3], axes[3][3];
    tseg_describe_principal_axes(points, NULL, NULL, n, mean, axes);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int32_t i = 0; i < n; i++) {
        for (int a = 0; a < 3; a++) {
            double t = 0;
            for (int k = 0; k < 3; k++) t += (points[3 * i + k] - mean[k]) * axes[k][a];
            if (t < lo[a]) lo[a] = t;
            if (t > hi[a]) hi[a] = t;
        }
    }
    double e[3];
    for (int a = 0; a < 3; a++) e[a] = hi[a] - lo[a];
    /* sort descending */
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (e[j] > e[i]) {
                double t = e[i];
                e[i] = e[j];
                e[j] = t;
            }
    for (int a = 0; a < 3; a++) out_extents[a] = e[a];
}
