/*
 * eigen.c - the top eigenvector of a symmetric operator outside a known eigenvector, by
 * restarted Lanczos.
 *
 * The normalized cuts of patches.c need the second eigenvector of the normalized affinity
 * N = D^-1/2 W D^-1/2 of a region [SM00, Sec. 2.1, Eq. 6-7]: the first one, D^1/2 1, is
 * known, so it is deflated and the largest eigenvalue of what is left is wanted. Each cycle runs up
 * to LANCZOS_STEPS Lanczos steps from the current vector, reorthogonalising every new basis vector
 * twice against the deflated vector and the whole basis (the regions are at most a few thousand
 * nodes, so the full basis is cheap and keeps the Ritz values free of ghost copies), takes the top
 * eigenpair (theta, s) of the small tridiagonal matrix from LAPACK's dstevr (MRRR, only the one
 * pair is computed) and restarts from the Ritz vector sum_k s_k q_k until its residual |beta_m s_m|
 * is below LANCZOS_TOL or LANCZOS_CYCLES cycles have run. A dense eigen-solve of the whole region
 * (dsyevr) would cost O(n^3) instead of O(m n^2) for regions of a few thousand nodes, so the
 * Lanczos iteration stays.
 *
 * References:
 *   Shi & Malik, "Normalized cuts and image segmentation", PAMI 2000 [SM00], Sec. 2.1
 *   (the generalised eigensystem) and Sec. 3 (solved by the Lanczos method).
 *   Golub & Van Loan, "Matrix Computations", Ch. 10 (Lanczos with full reorthogonalisation,
 *   restarting).
 *   Dhillon, Parlett & Voemel, "The design and implementation of the MRRR algorithm", ACM TOMS
 *   32 (2006) (LAPACK's dstevr/dstemr).
 *   Method paper Sec. 3 "Initial segmentation" (the normalized cut into about 50 patches).
 */
#include "segment_int.h"

#include <math.h>
#include <stddef.h>

/* Numerical constants of the eigen-solver (not tunables of the method). */
#define LANCZOS_STEPS 60 /* Krylov space size per restart cycle */
#define LANCZOS_CYCLES 4 /* explicit restarts from the current Ritz vector */
#define LANCZOS_TOL 1e-4 /* residual norm of the Ritz pair that stops the cycles */

/* LAPACK (in OpenBLAS): selected eigenpairs of a symmetric tridiagonal matrix, by the MRRR
   algorithm; jobz_len and range_len are the hidden Fortran string lengths. */
void dstevr_(const char *jobz, const char *range, const int *n, double *d, double *e,
             const double *vl, const double *vu, const int *il, const int *iu, const double *abstol,
             int *m, double *w, double *z, const int *ldz, int *isuppz, double *work,
             const int *lwork, int *iwork, const int *liwork, int *info, size_t jobz_len,
             size_t range_len);

/*
 * The largest eigenvalue of the symmetric tridiagonal matrix of order n (diagonal d [n],
 * off-diagonal e [n-1], both overwritten) and its unit eigenvector out_s [n]. work
 * [TRIDIAG_WORK * n] and iwork [TRIDIAG_IWORK * n] are scratch. Returns 0, or -1 when
 * LAPACK reports a failure.
 */
#define TRIDIAG_WORK 20  /* dstevr: lwork >= 20 n */
#define TRIDIAG_IWORK 10 /* dstevr: liwork >= 10 n */
static int tridiag_top(int n, double *d, double *e, double *out_value, double *out_s, double *work,
                       int *iwork)
{
    const double vl = 0.0, vu = 0.0, abstol = 0.0; /* abstol 0: full accuracy */
    const int il = n, iu = n, ldz = n, lwork = TRIDIAG_WORK * n, liwork = TRIDIAG_IWORK * n;
    int found = 0, info = 0, isuppz[2];
    double value[1];
    dstevr_("V", "I", &n, d, e, &vl, &vu, &il, &iu, &abstol, &found, value, out_s, &ldz, isuppz,
            work, &lwork, iwork, &liwork, &info, 1, 1);
    if (info != 0 || found != 1) return -1;
    *out_value = value[0];
    return 0;
}

static double dot(const double *a, const double *b, int32_t n)
{
    double s = 0.0;
    for (int32_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* v -= (u . v) u for a unit vector u; returns the removed component. */
static double remove_component(const double *u, double *v, int32_t n)
{
    double h = dot(u, v, n);
    for (int32_t i = 0; i < n; i++)
        v[i] -= h * u[i];
    return h;
}

/* v -= h u, returning next . v (the dot product over the updated v, summed in index order). */
static double update_and_dot(const double *u, double h, const double *next, double *v, int32_t n)
{
    double s = 0.0;
    for (int32_t i = 0; i < n; i++) {
        v[i] -= h * u[i];
        s += next[i] * v[i];
    }
    return s;
}

/*
 * The start vector of a cycle: v orthogonal to deflate, as q0 = v / |v|. A v inside the span
 * of deflate (possible only for tiny n) is replaced by a fixed pattern. Returns 0 when even
 * that has no component outside deflate (n == 1: nothing to find).
 */
static int start_vector(int32_t n, const double *deflate, double *v, double *q0)
{
    remove_component(deflate, v, n);
    double nv = sqrt(dot(v, v, n));
    if (!(nv > 1e-300)) {
        for (int32_t i = 0; i < n; i++)
            v[i] = (double)((i * 7919) % 101) - 50.0;
        remove_component(deflate, v, n);
        nv = sqrt(dot(v, v, n));
        if (!(nv > 1e-300)) return 0;
    }
    for (int32_t i = 0; i < n; i++)
        q0[i] = v[i] / nv;
    return 1;
}

/*
 * Up to m Lanczos steps from q [0..n) into the basis q [(m+1)*n], the tridiagonal alpha [m],
 * beta [m] (beta[j] couples steps j and j+1), z [n] scratch. Every new vector is
 * reorthogonalised twice against deflate and all earlier basis vectors. Returns the number of
 * steps taken (fewer than m when an invariant subspace is found).
 */
static int lanczos_steps(int32_t n, int m, tseg_segment_int_matvec matvec, void *user,
                         const double *deflate, double *q, double *alpha, double *beta, double *z)
{
    int steps = 0;
    for (int j = 0; j < m; j++) {
        double *qj = q + (size_t)j * (size_t)n;
        matvec(user, qj, z);
        alpha[j] = dot(qj, z, n);
        for (int32_t i = 0; i < n; i++)
            z[i] -= alpha[j] * qj[i];
        if (j > 0) {
            double *qp = q + (size_t)(j - 1) * (size_t)n;
            for (int32_t i = 0; i < n; i++)
                z[i] -= beta[j - 1] * qp[i];
        }
        for (int pass = 0; pass < 2; pass++) {
            /* z -= (u . z) u for u = deflate, q_0 .. q_j in turn (modified Gram-Schmidt);
               each update is fused with the next vector's dot product, which reads the
               updated z[i] and sums in the same order as a separate pass would. */
            double h = dot(deflate, z, n);
            const double *u = deflate;
            for (int k = 0; k <= j; k++) {
                const double *next = q + (size_t)k * (size_t)n;
                h = update_and_dot(u, h, next, z, n);
                u = next;
            }
            for (int32_t i = 0; i < n; i++)
                z[i] -= h * u[i];
        }
        beta[j] = sqrt(dot(z, z, n));
        steps = j + 1;
        if (beta[j] < 1e-12) break; /* invariant subspace: the Ritz pairs are exact */
        double *qn = q + (size_t)(j + 1) * (size_t)n;
        for (int32_t i = 0; i < n; i++)
            qn[i] = z[i] / beta[j];
    }
    return steps;
}

tseg_status tseg_segment_int_eigen_top(int32_t n, tseg_segment_int_matvec matvec, void *user,
                                       const double *deflate, tseg_rng *rng, double *out_v)
{
    int m = n - 1 < LANCZOS_STEPS ? (int)(n - 1) : LANCZOS_STEPS;
    tseg_status rc = TSEG_OK;
    double *v = out_v;
    double *q = tseg_malloc_array(((size_t)m + 1) * (size_t)n, sizeof *q);
    double *z = tseg_malloc_array((size_t)n, sizeof *z);
    double *alpha = tseg_malloc_array((size_t)m + 1, sizeof *alpha);
    double *beta = tseg_malloc_array((size_t)m + 1, sizeof *beta);
    double *td = tseg_malloc_array((size_t)m + 1, sizeof *td);
    double *te = tseg_malloc_array((size_t)m + 1, sizeof *te);
    double *ritz = tseg_malloc_array((size_t)m + 1, sizeof *ritz);
    double *work = tseg_malloc_array(TRIDIAG_WORK * ((size_t)m + 1), sizeof *work);
    int *iwork = tseg_malloc_array(TRIDIAG_IWORK * ((size_t)m + 1), sizeof *iwork);
    if (!q || !z || !alpha || !beta || !td || !te || !ritz || !work || !iwork) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t i = 0; i < n; i++)
        v[i] = tseg_rng_uniform(rng) - 0.5;
    for (int cycle = 0; cycle < LANCZOS_CYCLES; cycle++) {
        if (!start_vector(n, deflate, v, q)) break;
        int steps = lanczos_steps(n, m, matvec, user, deflate, q, alpha, beta, z);
        for (int i = 0; i < steps; i++) {
            td[i] = alpha[i];
            te[i] = i + 1 < steps ? beta[i] : 0.0;
        }
        double theta;
        if (tridiag_top(steps, td, te, &theta, ritz, work, iwork) != 0) {
            rc = TSEG_NUMERIC;
            goto done;
        }
        /* The Ritz vector sum_k s_k q_k of the top Ritz value theta. */
        for (int32_t i = 0; i < n; i++)
            v[i] = 0.0;
        for (int k = 0; k < steps; k++) {
            double s = ritz[k];
            double *qk = q + (size_t)k * (size_t)n;
            for (int32_t i = 0; i < n; i++)
                v[i] += s * qk[i];
        }
        double residual = fabs(beta[steps - 1] * ritz[steps - 1]);
        if (residual < LANCZOS_TOL || steps < m) break;
    }
done:
    tseg_free(q);
    tseg_free(z);
    tseg_free(alpha);
    tseg_free(beta);
    tseg_free(td);
    tseg_free(te);
    tseg_free(ritz);
    tseg_free(work);
    tseg_free(iwork);
    return rc;
}
