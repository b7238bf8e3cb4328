/*
 * eigen.c - the top eigenvector of a symmetric operator outside a known eigenvector, by
 * restarted Lanczos.
 *
 * The normalized cuts of patches.c need the second eigenvector of the normalized affinity
 * N = D^-1/2 W D^-1/2 of a region [SM00, Sec. 2.1, Eq. 6-7]: the first one, D^1/2 1, is
 * known, so it is deflated and the largest eigenvalue of what is left is wanted. Each cycle runs up
 * to LANCZOS_STEPS Lanczos steps from the current vector and reorthogonalises every new basis
 * vector against the deflated vector and the whole basis (full reorthogonalisation: the regions
 * are at most a few thousand nodes, so the full basis is cheap and keeps the Ritz values free of
 * ghost copies). The reorthogonalisation is classical Gram-Schmidt written as two BLAS
 * matrix-vector products over the basis, repeated once when the pass removed more than
 * 1 - 1/sqrt(2) of the vector's norm (the DGKS criterion, "twice is enough"): as stable as
 * modified Gram-Schmidt applied twice, without its chain of dependent dot products, and usually
 * one pass instead of two. The cycle then takes
 * the top eigenpair (theta, s) of the small tridiagonal matrix from LAPACK's dstevr (MRRR, only
 * the one pair is computed) and restarts from the Ritz vector sum_k s_k q_k until its residual
 * |beta_m s_m| is below LANCZOS_TOL or LANCZOS_CYCLES cycles have run. A cycle costs O(m^2 n)
 * for the reorthogonalisation plus m products with the sparse operator; a dense eigen-solve of
 * the region (dsyevr) would cost O(n^3), so the Lanczos iteration stays.
 *
 * References:
 *   Shi & Malik, "Normalized cuts and image segmentation", PAMI 2000 [SM00], Sec. 2.1
 *   (the generalised eigensystem) and Sec. 3 (solved by the Lanczos method).
 *   Golub & Van Loan, "Matrix Computations" [GVL], Sec. 5.2.8 (classical and modified
 *   Gram-Schmidt) and Ch. 10 (Lanczos with full reorthogonalisation, restarting).
 *   Daniel, Gragg, Kaufman & Stewart, "Reorthogonalization and stable algorithms for updating
 *   the Gram-Schmidt QR factorization", Math. Comp. 30 (1976) [DGKS] (the second pass only when
 *   the first removed most of the vector); Parlett, "The Symmetric Eigenvalue Problem", Sec. 6.9
 *   (twice is enough).
 *   Dhillon, Parlett & Voemel, "The design and implementation of the MRRR algorithm", ACM TOMS
 *   32 (2006) (LAPACK's dstevr/dstemr).
 *   Method paper Sec. 3 "Initial segmentation" (the normalized cut into about 50 patches).
 */
#include "segment_int.h"

#include <cblas.h>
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

/* A reorthogonalisation pass that leaves at least this fraction of the norm is the last. */
#define REORTH_KEEP 0.7071067811865476 /* 1/sqrt(2) [DGKS] */

/*
 * Up to m Lanczos steps from q_0 into the basis b [(m+2)*n]: column 0 of b is the deflated
 * vector, column k+1 is q_k, so the first j+2 columns are everything q_(j+1) is made
 * orthogonal to. alpha [m], beta [m] (beta[j] couples steps j and j+1) get the tridiagonal;
 * z [n] and h [m+2] are scratch. Each reorthogonalisation pass is classical Gram-Schmidt
 * against those columns B, h = B^T z and z -= B h [GVL, Sec. 5.2.8]; a second pass follows
 * when the first shrank z below REORTH_KEEP of its norm [DGKS]. Returns the number of steps
 * taken (fewer than m when an invariant subspace is found).
 */
static int lanczos_steps(int32_t n, int m, tseg_segment_int_matvec matvec, void *user, double *b,
                         double *alpha, double *beta, double *z, double *h)
{
    int steps = 0;
    for (int j = 0; j < m; j++) {
        double *qj = b + (size_t)(j + 1) * (size_t)n;
        matvec(user, qj, z);
        alpha[j] = cblas_ddot(n, qj, 1, z, 1);
        cblas_daxpy(n, -alpha[j], qj, 1, z, 1);
        if (j > 0) cblas_daxpy(n, -beta[j - 1], qj - n, 1, z, 1);
        int cols = j + 2;
        double before = sqrt(cblas_ddot(n, z, 1, z, 1)), norm = before;
        for (int pass = 0; pass < 2; pass++) {
            cblas_dgemv(CblasColMajor, CblasTrans, n, cols, 1.0, b, n, z, 1, 0.0, h, 1);
            cblas_dgemv(CblasColMajor, CblasNoTrans, n, cols, -1.0, b, n, h, 1, 1.0, z, 1);
            norm = sqrt(cblas_ddot(n, z, 1, z, 1));
            if (norm > REORTH_KEEP * before) break;
            before = norm;
        }
        beta[j] = norm;
        steps = j + 1;
        if (beta[j] < 1e-12) break; /* invariant subspace: the Ritz pairs are exact */
        double *qn = qj + n;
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
    double *b = tseg_malloc_array(((size_t)m + 2) * (size_t)n, sizeof *b);
    double *z = tseg_malloc_array((size_t)n, sizeof *z);
    double *h = tseg_malloc_array((size_t)m + 2, sizeof *h);
    double *alpha = tseg_malloc_array((size_t)m + 1, sizeof *alpha);
    double *beta = tseg_malloc_array((size_t)m + 1, sizeof *beta);
    double *td = tseg_malloc_array((size_t)m + 1, sizeof *td);
    double *te = tseg_malloc_array((size_t)m + 1, sizeof *te);
    double *ritz = tseg_malloc_array((size_t)m + 1, sizeof *ritz);
    double *work = tseg_malloc_array(TRIDIAG_WORK * ((size_t)m + 1), sizeof *work);
    int *iwork = tseg_malloc_array(TRIDIAG_IWORK * ((size_t)m + 1), sizeof *iwork);
    if (!b || !z || !h || !alpha || !beta || !td || !te || !ritz || !work || !iwork) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t i = 0; i < n; i++)
        v[i] = tseg_rng_uniform(rng) - 0.5;
    for (int32_t i = 0; i < n; i++)
        b[i] = deflate[i];
    for (int cycle = 0; cycle < LANCZOS_CYCLES; cycle++) {
        if (!start_vector(n, deflate, v, b + n)) break;
        int steps = lanczos_steps(n, m, matvec, user, b, alpha, beta, z, h);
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
        cblas_dgemv(CblasColMajor, CblasNoTrans, n, steps, 1.0, b + n, n, ritz, 1, 0.0, v, 1);
        double residual = fabs(beta[steps - 1] * ritz[steps - 1]);
        if (residual < LANCZOS_TOL || steps < m) break;
    }
done:
    tseg_free(b);
    tseg_free(h);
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
