/*
 * Tests segment/eigen.c: on the path Laplacian (known spectrum) the restarted Lanczos finds
 * the largest eigenpair outside a deflated eigenvector (small residual, unit norm, orthogonal
 * to the deflated vector, exact when the Krylov space is the whole space), gives the same
 * vector for the same seed, handles n = 1 and reports allocation failures as TSEG_NOMEM.
 */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

/* The path Laplacian of order n: 2 on the diagonal, -1 beside it (Dirichlet ends). Its
   eigenvalues are 2 - 2 cos(k pi / (n + 1)), k = 1..n, eigenvectors sin(i k pi / (n + 1)). */
static void path_matvec(void *user, const double *x, double *y)
{
    int32_t n = *(const int32_t *)user;
    for (int32_t i = 0; i < n; i++) {
        double s = 2.0 * x[i];
        if (i > 0) s -= x[i - 1];
        if (i + 1 < n) s -= x[i + 1];
        y[i] = s;
    }
}

/* Largest eigenvalue of the path Laplacian outside its top eigenvector: the second one. */
static void test_eigen_top_deflated(void)
{
    int32_t n = 200;
    double *top = malloc((size_t)n * sizeof *top);
    double *v = malloc((size_t)n * sizeof *v);
    double *av = malloc((size_t)n * sizeof *av);
    double norm = 0.0;
    for (int32_t i = 0; i < n; i++) {
        top[i] = sin((double)(i + 1) * (double)n * PI / (double)(n + 1));
        norm += top[i] * top[i];
    }
    for (int32_t i = 0; i < n; i++)
        top[i] /= sqrt(norm);
    tseg_rng rng;
    tseg_rng_seed(&rng, 7);
    CHECK_EQ(tseg_segment_int_eigen_top(n, path_matvec, &n, top, &rng, v), TSEG_OK);
    path_matvec(&n, v, av);
    double vv = 0.0, vav = 0.0, vtop = 0.0;
    for (int32_t i = 0; i < n; i++) {
        vv += v[i] * v[i];
        vav += v[i] * av[i];
        vtop += v[i] * top[i];
    }
    CHECK_NEAR(vv, 1.0, 1e-9);
    CHECK(fabs(vtop) < 1e-9);
    /* The Ritz value: the eigenvalue is known, the spectrum is dense, so Lanczos with 4 x 60
       steps gets it to a few digits. */
    double second = 2.0 - 2.0 * cos((double)(n - 1) * PI / (double)(n + 1));
    CHECK_NEAR(vav, second, 1e-4);
    double res = 0.0;
    for (int32_t i = 0; i < n; i++)
        res += (av[i] - vav * v[i]) * (av[i] - vav * v[i]);
    CHECK(sqrt(res) < 0.05);
    /* Same seed, same vector. */
    double *w = malloc((size_t)n * sizeof *w);
    tseg_rng_seed(&rng, 7);
    CHECK_EQ(tseg_segment_int_eigen_top(n, path_matvec, &n, top, &rng, w), TSEG_OK);
    int same = 1;
    for (int32_t i = 0; i < n; i++)
        same &= v[i] == w[i];
    CHECK(same);
    free(w);
    free(top);
    free(v);
    free(av);
}

/* A small exact case: the Krylov space becomes invariant and the pair is exact. */
static void test_eigen_top_small(void)
{
    int32_t n = 5;
    double top[5], v[5], av[5];
    for (int i = 0; i < 5; i++)
        top[i] = sin((i + 1) * 5 * PI / 6.0);
    double norm = 0.0;
    for (int i = 0; i < 5; i++)
        norm += top[i] * top[i];
    for (int i = 0; i < 5; i++)
        top[i] /= sqrt(norm);
    tseg_rng rng;
    tseg_rng_seed(&rng, 3);
    CHECK_EQ(tseg_segment_int_eigen_top(n, path_matvec, &n, top, &rng, v), TSEG_OK);
    path_matvec(&n, v, av);
    double lambda = 2.0 - 2.0 * cos(4 * PI / 6.0);
    for (int i = 0; i < 5; i++)
        CHECK_NEAR(av[i], lambda * v[i], 1e-10);
}

static void test_eigen_top_single(void)
{
    int32_t n = 1;
    double top[1] = {1.0}, v[1] = {42.0};
    tseg_rng rng;
    tseg_rng_seed(&rng, 1);
    CHECK_EQ(tseg_segment_int_eigen_top(n, path_matvec, &n, top, &rng, v), TSEG_OK);
    CHECK(fabs(v[0]) < 1e-12);
}

static void test_eigen_top_nomem(void)
{
    int32_t n = 30;
    double top[30], v[30];
    for (int i = 0; i < 30; i++)
        top[i] = 1.0 / sqrt(30.0);
    int ok = 0;
    for (long k = 0; k < 20 && !ok; k++) {
        tseg_rng rng;
        tseg_rng_seed(&rng, 1);
        tseg_alloc_fail_after(k);
        tseg_status rc = tseg_segment_int_eigen_top(n, path_matvec, &n, top, &rng, v);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK)
            ok = 1;
        else
            CHECK_EQ(rc, TSEG_NOMEM);
    }
    CHECK(ok);
}

int main(void)
{
    RUN(test_eigen_top_deflated);
    RUN(test_eigen_top_small);
    RUN(test_eigen_top_single);
    RUN(test_eigen_top_nomem);
    return check_report();
}
