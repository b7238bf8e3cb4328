/*
 * eigen.c - the top eigenvector of a symmetric operator outside a known eigenvector, by
 * restarted Lanczos, and the tridiagonal QL eigen-solve it needs.
 *
 * The normalized cuts of patches.c need the second eigenvector of the normalized affinity
 * N = D^-1/2 W D^-1/2 of a region [SM00, Sec. 2.1, Eq. 6-7]: the first one, D^1/2 1, is known, so it
 * is deflated and the largest eigenvalue of what is left is wanted. Each cycle runs up to
 * LANCZOS_STEPS Lanczos steps from the current vector, reorthogonalising every new basis
 * vector twice against the deflated vector and the whole basis (the regions are at most a
 * few thousand nodes, so the full basis is cheap and keeps the Ritz values free of ghost
 * copies), solves the small tridiagonal eigenproblem by implicit QL and restarts from the top
 * Ritz vector until its residual |beta_m s_m| is below LANCZOS_TOL or LANCZOS_CYCLES cycles
 * have run.
 *
 * References:
 *   Shi & Malik, "Normalized cuts and image segmentation", PAMI 2000 [SM00], Sec. 2.1
 *   (the generalised eigensystem) and Sec. 3 (solved by the Lanczos method).
 *   Golub & Van Loan, "Matrix Computations", Ch. 8 (implicit symmetric QL/QR steps with the
 *   Wilkinson shift) and Ch. 10 (Lanczos with full reorthogonalisation, restarting).
 *   Method paper Sec. 3 "Initial segmentation" (the normalized cut into about 50 patches).
 */
#include "segment_int.h"

#include <math.h>

/* Numerical constants of the eigen-solver (not tunables of the method). */
#define LANCZOS_STEPS 60 /* Krylov space size per restart cycle */
#define LANCZOS_CYCLES 4 /* explicit restarts from the current Ritz vector */
#define LANCZOS_TOL 1e-4 /* residual norm of the Ritz pair that stops the cycles */

int tseg_segment_int_tridiag_ql(int n, double *d, double *e, double *z)
{
    if (n <= 0) return 0;
    e[n - 1] = 0.0;
    for (int l = 0; l < n; l++) {
        int iter = 0;
        int m;
        for (;;) {
            for (m = l; m < n - 1; m++) {
                double dd = fabs(d[m]) + fabs(d[m + 1]);
                if (fabs(e[m]) <= 1e-15 * dd) break;
            }
            if (m == l) break;
            if (++iter > 60) return -1;
            double g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            double r = hypot(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + (g >= 0.0 ? r : -r));
            double s = 1.0, c = 1.0, p = 0.0;
            int i;
            int deflated = 0;
            for (i = m - 1; i >= l; i--) {
                double f = s * e[i];
                double b = c * e[i];
                r = hypot(f, g);
                e[i + 1] = r;
                if (r == 0.0) {
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    deflated = 1;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
                for (int k = 0; k < n; k++) {
                    double zf = z[k * n + i + 1];
                    z[k * n + i + 1] = s * z[k * n + i] + c * zf;
                    z[k * n + i] = c * z[k * n + i] - s * zf;
                }
            }
            if (deflated) continue;
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    return 0;
}

static double dot(const double *a, const double *b, int32_t n)
{
    double s = 0.0;
    for (int32_t i = 0; i < n; i++) s += a[i] * b[i];
    return s;
}

/* v -= (u . v) u for a unit vector u; returns the removed component. */
static double remove_component(const double *u, double *v, int32_t n)
{
    double h = dot(u, v, n);
    for (int32_t i = 0; i < n; i++) v[i] -= h * u[i];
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
        for (int32_t i = 0; i < n; i++) v[i] = (double)((i * 7919) % 101) - 50.0;
        remove_component(deflate, v, n);
        nv = sqrt(dot(v, v, n));
        if (!(nv > 1e-300)) return 0;
    }
    for (int32_t i = 0; i < n; i++) q0[i] = v[i] / nv;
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
        for (int32_t i = 0; i < n; i++) z[i] -= alpha[j] * qj[i];
        if (j > 0) {
            double *qp = q + (size_t)(j - 1) * (size_t)n;
            for (int32_t i = 0; i < n; i++) z[i] -= beta[j - 1] * qp[i];
        }
        for (int pass = 0; pass < 2; pass++) {
            remove_component(deflate, z, n);
            for (int k = 0; k <= j; k++) remove_component(q + (size_t)k * (size_t)n, z, n);
        }
        beta[j] = sqrt(dot(z, z, n));
        steps = j + 1;
        if (beta[j] < 1e-12) break; /* invariant subspace: the Ritz pairs are exact */
        double *qn = q + (size_t)(j + 1) * (size_t)n;
        for (int32_t i = 0; i < n; i++) qn[i] = z[i] / beta[j];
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
    double *tz = tseg_malloc_array((size_t)m * (size_t)m + 1, sizeof *tz);
    if (!q || !z || !alpha || !beta || !td || !te || !tz) {
        rc = TSEG_NOMEM;
        goto done;
    }
    for (int32_t i = 0; i < n; i++) v[i] = tseg_rng_uniform(rng) - 0.5;
    for (int cycle = 0; cycle < LANCZOS_CYCLES; cycle++) {
        if (!start_vector(n, deflate, v, q)) break;
        int steps = lanczos_steps(n, m, matvec, user, deflate, q, alpha, beta, z);
        for (int i = 0; i < steps; i++) {
            td[i] = alpha[i];
            te[i] = i + 1 < steps ? beta[i] : 0.0;
        }
        for (int i = 0; i < steps * steps; i++) tz[i] = 0.0;
        for (int i = 0; i < steps; i++) tz[i * steps + i] = 1.0;
        if (tseg_segment_int_tridiag_ql(steps, td, te, tz) != 0) {
            rc = TSEG_NUMERIC;
            goto done;
        }
        int best = 0;
        for (int i = 1; i < steps; i++)
            if (td[i] > td[best]) best = i;
        for (int32_t i = 0; i < n; i++) v[i] = 0.0;
        for (int k = 0; k < steps; k++) {
            double s = tz[k * steps + best];
            double *qk = q + (size_t)k * (size_t)n;
            for (int32_t i = 0; i < n; i++) v[i] += s * qk[i];
        }
        double residual = fabs(beta[steps - 1] * tz[(steps - 1) * steps + best]);
        if (residual < LANCZOS_TOL || steps < m) break;
    }
done:
    tseg_free(q);
    tseg_free(z);
    tseg_free(alpha);
    tseg_free(beta);
    tseg_free(td);
    tseg_free(te);
    tseg_free(tz);
    return rc;
}
