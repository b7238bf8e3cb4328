/* Tests segment/sparse.c: lasso recovery and optimality (KKT), L2 pruning, edge cases. */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { DIMS = 79 };

static void normalize(double *v, int d)
{
    double ss = 0;
    for (int i = 0; i < d; i++) ss += v[i] * v[i];
    double n = sqrt(ss);
    if (n > 0)
        for (int i = 0; i < d; i++) v[i] /= n;
}

/* Peaky nonnegative random columns (u^4) normalised to unit length: histogram-like but not
   too coherent. */
static double *random_columns(tseg_rng *rng, int n, int d)
{
    double *x = malloc(sizeof(double) * (size_t)n * (size_t)d);
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < d; i++) {
            double u = tseg_rng_uniform(rng);
            x[(size_t)j * (size_t)d + (size_t)i] = u * u * u * u;
        }
        normalize(x + (size_t)j * (size_t)d, d);
    }
    return x;
}

/* Check the lasso optimality conditions of f(b) = ||y - Xb||^2 + lambda |b|_1 at the code:
   gradient g_j = 2 x_j^T (y - X b); nonzero b_j: g_j = lambda sign(b_j); zero: |g_j| <= lambda
   (nonnegative: g_j <= lambda). Returns the largest violation. */
static double kkt_violation(const double *x, int n, int d, const double *y,
                            const tseg_sparse_code *code, double lambda, int nonneg)
{
    double *beta = calloc((size_t)n, sizeof(double));
    double *r = malloc(sizeof(double) * (size_t)d);
    memcpy(r, y, sizeof(double) * (size_t)d);
    for (int e = 0; e < code->n_nonzero; e++) {
        int j = code->indices[e];
        beta[j] = code->weights[e];
        for (int i = 0; i < d; i++) r[i] -= beta[j] * x[(size_t)j * (size_t)d + (size_t)i];
    }
    double worst = 0;
    for (int j = 0; j < n; j++) {
        double g = 0;
        for (int i = 0; i < d; i++) g += 2.0 * x[(size_t)j * (size_t)d + (size_t)i] * r[i];
        double v;
        if (beta[j] > 0)
            v = fabs(g - lambda);
        else if (beta[j] < 0)
            v = fabs(g + lambda);
        else
            v = nonneg ? fmax(0.0, g - lambda) : fmax(0.0, fabs(g) - lambda);
        if (v > worst) worst = v;
    }
    free(beta);
    free(r);
    return worst;
}

static void test_lasso_recovers_sparse_combination(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 11);
    const int n = 300;
    double *x = random_columns(&rng, n, DIMS);
    const int support[3] = {17, 123, 250};
    const double truth[3] = {0.6, 0.3, 0.1};
    double y[DIMS] = {0};
    for (int s = 0; s < 3; s++)
        for (int i = 0; i < DIMS; i++) y[i] += truth[s] * x[(size_t)support[s] * DIMS + (size_t)i];
    double ynorm = 0;
    for (int i = 0; i < DIMS; i++) ynorm += y[i] * y[i];
    ynorm = sqrt(ynorm);

    tseg_sparse_params p;
    tseg_sparse_params_init(&p);
    p.lambda = 1e-4;
    tseg_sparse_dictionary *dict = NULL;
    tseg_error err;
    CHECK_EQ(tseg_sparse_dictionary_create(x, n, DIMS, &p, &dict, &err), TSEG_OK);
    CHECK_EQ(tseg_sparse_dictionary_columns(dict), n);
    tseg_sparse_code code;
    memset(&code, 0, sizeof code);
    CHECK_EQ(tseg_sparse_l1_solve(dict, y, 1, &code, &err), TSEG_OK);
    /* The three true columns carry the three largest weights, in order, ~ truth/||y||. */
    CHECK(code.n_nonzero >= 3);
    if (code.n_nonzero >= 3) {
        for (int s = 0; s < 3; s++) {
            CHECK_EQ(code.indices[s], support[s]);
            CHECK_NEAR(code.weights[s], truth[s] / ynorm, 0.02);
        }
        double rest = 0;
        for (int e = 3; e < code.n_nonzero; e++) rest += code.weights[e];
        CHECK(rest < 0.01);
    }
    CHECK(code.residual < 1e-4);
    double l1 = 0;
    for (int e = 0; e < code.n_nonzero; e++) l1 += fabs(code.weights[e]);
    CHECK_NEAR(code.energy, code.residual + p.lambda * l1, 1e-12);
    double yu[DIMS];
    memcpy(yu, y, sizeof yu);
    normalize(yu, DIMS);
    CHECK(kkt_violation(x, n, DIMS, yu, &code, p.lambda, 1) < 1e-4);
    tseg_sparse_codes_free(&code, 1);
    tseg_sparse_dictionary_destroy(dict);
    free(x);
}

/* At the default lambda and on random candidates the solution is optimal (KKT), sparse,
   nonnegative and deterministic. */
static void test_lasso_optimality_and_determinism(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 5);
    const int n = 500, m = 20;
    double *x = random_columns(&rng, n, DIMS);
    double *y = random_columns(&rng, m, DIMS);
    for (int nonneg = 1; nonneg <= 1; nonneg++) {
        tseg_sparse_params p;
        tseg_sparse_params_init(&p);
        tseg_sparse_dictionary *dict = NULL;
        CHECK_EQ(tseg_sparse_dictionary_create(x, n, DIMS, &p, &dict, NULL), TSEG_OK);
        tseg_sparse_code a[20], b[20];
        memset(a, 0, sizeof a);
        memset(b, 0, sizeof b);
        CHECK_EQ(tseg_sparse_l1_solve(dict, y, m, a, NULL), TSEG_OK);
        CHECK_EQ(tseg_sparse_l1_solve(dict, y, m, b, NULL), TSEG_OK);
        for (int i = 0; i < m; i++) {
            /* solved exactly (active set) */
            double viol = kkt_violation(x, n, DIMS, y + (size_t)i * DIMS, &a[i], p.lambda, nonneg);
            CHECK(viol < (nonneg ? 1e-9 : 0.05 * p.lambda));
            CHECK(a[i].n_nonzero > 0 && (!nonneg || a[i].n_nonzero <= DIMS));
            CHECK(a[i].energy > 0 && a[i].energy <= 1.0);
            CHECK_EQ(a[i].n_nonzero, b[i].n_nonzero);
            CHECK(a[i].energy == b[i].energy);
            for (int e = 0; e + 1 < a[i].n_nonzero; e++)
                CHECK(fabs(a[i].weights[e]) >= fabs(a[i].weights[e + 1]));
            if (nonneg)
                for (int e = 0; e < a[i].n_nonzero; e++) CHECK(a[i].weights[e] > 0);
        }
        tseg_sparse_codes_free(a, m);
        tseg_sparse_codes_free(b, m);
        tseg_sparse_dictionary_destroy(dict);
    }
    free(x);
    free(y);
}

/* Strongly correlated columns (uniform entries, like the overlapping histograms of real
   descriptors, where coordinate descent crawls): the active set still ends at the optimum,
   to rounding. */
static void test_lasso_exact_on_correlated_columns(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 11);
    const int n = 250, m = 10;
    double *x = malloc(sizeof(double) * (size_t)n * DIMS);
    double *y = malloc(sizeof(double) * (size_t)m * DIMS);
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < DIMS; i++) x[(size_t)j * DIMS + (size_t)i] = tseg_rng_uniform(&rng);
        normalize(x + (size_t)j * DIMS, DIMS);
    }
    for (int c = 0; c < m; c++) {
        for (int i = 0; i < DIMS; i++) y[(size_t)c * DIMS + (size_t)i] = tseg_rng_uniform(&rng);
        normalize(y + (size_t)c * DIMS, DIMS);
    }
    tseg_sparse_params p;
    tseg_sparse_params_init(&p);
    p.lambda = 0.002; /* small: many columns compete */
    tseg_sparse_dictionary *dict = NULL;
    CHECK_EQ(tseg_sparse_dictionary_create(x, n, DIMS, &p, &dict, NULL), TSEG_OK);
    tseg_sparse_code codes[10];
    memset(codes, 0, sizeof codes);
    CHECK_EQ(tseg_sparse_l1_solve(dict, y, m, codes, NULL), TSEG_OK);
    for (int c = 0; c < m; c++) {
        CHECK(codes[c].n_nonzero > 1);
        CHECK(kkt_violation(x, n, DIMS, y + (size_t)c * DIMS, &codes[c], p.lambda, 1) < 1e-10);
    }
    tseg_sparse_codes_free(codes, m);
    tseg_sparse_dictionary_destroy(dict);
    free(x);
    free(y);
}

/* A candidate that is a column reconstructs with a lower energy than unrelated ones, and a
   huge lambda gives beta = 0 with energy ||y||^2 = 1. */
static void test_lasso_extremes(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 9);
    const int n = 100;
    double *x = random_columns(&rng, n, DIMS);
    tseg_sparse_params p;
    tseg_sparse_params_init(&p);
    p.lambda = 10.0;
    tseg_sparse_dictionary *dict = NULL;
    CHECK_EQ(tseg_sparse_dictionary_create(x, n, DIMS, &p, &dict, NULL), TSEG_OK);
    tseg_sparse_code code;
    CHECK_EQ(tseg_sparse_l1_solve(dict, x + 5 * DIMS, 1, &code, NULL), TSEG_OK);
    CHECK_EQ(code.n_nonzero, 0);
    CHECK_NEAR(code.energy, 1.0, 1e-12);
    tseg_sparse_codes_free(&code, 1);
    /* Zero and NaN candidates. */
    double zero[DIMS] = {0};
    CHECK_EQ(tseg_sparse_l1_solve(dict, zero, 1, &code, NULL), TSEG_OK);
    CHECK_NEAR(code.energy, 1.0, 0);
    tseg_sparse_codes_free(&code, 1);
    double bad[DIMS] = {0};
    bad[3] = NAN;
    tseg_error err;
    CHECK_EQ(tseg_sparse_l1_solve(dict, bad, 1, &code, &err), TSEG_NUMERIC);
    double e2;
    CHECK_EQ(tseg_sparse_l2_errors(dict, bad, 1, &e2, &err), TSEG_NUMERIC);
    tseg_sparse_dictionary_destroy(dict);
    /* Default lambda: an exact column beats random candidates. */
    tseg_sparse_params_init(&p);
    CHECK_EQ(tseg_sparse_dictionary_create(x, n, DIMS, &p, &dict, NULL), TSEG_OK);
    double *others = random_columns(&rng, 10, DIMS);
    tseg_sparse_code col, rnd[10];
    CHECK_EQ(tseg_sparse_l1_solve(dict, x + 42 * DIMS, 1, &col, NULL), TSEG_OK);
    CHECK_EQ(tseg_sparse_l1_solve(dict, others, 10, rnd, NULL), TSEG_OK);
    CHECK(col.n_nonzero >= 1 && col.indices[0] == 42);
    for (int i = 0; i < 10; i++) CHECK(col.energy < rnd[i].energy);
    tseg_sparse_codes_free(&col, 1);
    tseg_sparse_codes_free(rnd, 10);
    tseg_sparse_dictionary_destroy(dict);
    free(others);
    free(x);
    /* Bad arguments. */
    CHECK_EQ(tseg_sparse_dictionary_create(zero, 0, DIMS, &p, &dict, NULL), TSEG_INVAL);
    double nan_col[DIMS] = {0};
    nan_col[0] = INFINITY;
    CHECK_EQ(tseg_sparse_dictionary_create(nan_col, 1, DIMS, &p, &dict, NULL), TSEG_NUMERIC);
    CHECK(dict == NULL);
}

/* L2: with fewer columns than dimensions an exact column has (near) zero error and ranks
   first; random vectors do not lie in the span. Pruning keeps the best fraction plus forced. */
static void test_l2_prefilter(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 3);
    const int n = 30, m = 40;
    double *x = random_columns(&rng, n, DIMS);
    double *y = random_columns(&rng, m, DIMS);
    memcpy(y + 17 * DIMS, x + 7 * DIMS, sizeof(double) * DIMS); /* candidate 17 = column 7 */
    /* candidate 30 = scaled column 2 (normalisation makes scale irrelevant) */
    for (int i = 0; i < DIMS; i++) y[30 * DIMS + i] = 3.0 * x[2 * DIMS + i];
    tseg_sparse_params p;
    tseg_sparse_params_init(&p);
    p.ridge = 1e-4;
    p.keep_min = 0;
    p.keep_fraction = 0.2; /* the paper's value; the default is 0.1 */
    tseg_sparse_dictionary *dict = NULL;
    CHECK_EQ(tseg_sparse_dictionary_create(x, n, DIMS, &p, &dict, NULL), TSEG_OK);
    double errors[40];
    CHECK_EQ(tseg_sparse_l2_errors(dict, y, m, errors, NULL), TSEG_OK);
    int best = 0;
    for (int i = 1; i < m; i++)
        if (errors[i] < errors[best]) best = i;
    CHECK(best == 17 || best == 30);
    CHECK(errors[17] < 1e-4);
    CHECK(errors[30] < 1e-4);
    for (int i = 0; i < m; i++)
        if (i != 17 && i != 30) CHECK(errors[i] > 100 * errors[17]);
    for (int i = 0; i < m; i++) CHECK(errors[i] >= 0 && errors[i] <= 1.0 + 1e-12);

    /* Ridge residual check against an explicit normal-equations solve on a tiny case. */
    uint8_t keep[40], forced[40] = {0};
    forced[3] = 1;
    forced[17] = 1;
    int32_t kept = tseg_sparse_prefilter(errors, forced, m, &p, keep);
    /* ceil(0.2 * 40) = 8 best by error, plus candidate 3 if it is not among them. */
    int rank3 = 0;
    for (int i = 0; i < m; i++) rank3 += errors[i] < errors[3];
    CHECK_EQ(kept, rank3 < 8 ? 8 : 9);
    CHECK(keep[17] && keep[30] && keep[3]);
    for (int i = 0; i < m; i++) {
        int rank = 0;
        for (int j = 0; j < m; j++) rank += errors[j] < errors[i];
        CHECK_EQ(keep[i], (rank < 8 || forced[i]) ? 1 : 0);
    }
    tseg_sparse_dictionary_destroy(dict);
    free(x);
    free(y);
}

/* The dual-form ridge residual equals the primal one: solve (X^T X + mu I) b = X^T y by
   Gaussian elimination for a small N and compare ||y - X b||^2. */
static void test_l2_matches_primal(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 21);
    const int n = 12, d = 10;
    double *x = random_columns(&rng, n, d);
    double *y = random_columns(&rng, 1, d);
    tseg_sparse_params p;
    tseg_sparse_params_init(&p);
    p.ridge = 0.05;
    tseg_sparse_dictionary *dict = NULL;
    CHECK_EQ(tseg_sparse_dictionary_create(x, n, d, &p, &dict, NULL), TSEG_OK);
    double e_dual;
    CHECK_EQ(tseg_sparse_l2_errors(dict, y, 1, &e_dual, NULL), TSEG_OK);
    double trace = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < d; i++) trace += x[j * d + i] * x[j * d + i];
    double mu = p.ridge * trace / d;
    double a[12][13];
    for (int r = 0; r < n; r++) {
        for (int c = 0; c < n; c++) {
            double s = 0;
            for (int i = 0; i < d; i++) s += x[r * d + i] * x[c * d + i];
            a[r][c] = s + (r == c ? mu : 0);
        }
        double s = 0;
        for (int i = 0; i < d; i++) s += x[r * d + i] * y[i];
        a[r][n] = s;
    }
    for (int c = 0; c < n; c++)
        for (int r = c + 1; r < n; r++) {
            double f = a[r][c] / a[c][c];
            for (int k = c; k <= n; k++) a[r][k] -= f * a[c][k];
        }
    double b[12];
    for (int r = n - 1; r >= 0; r--) {
        double s = a[r][n];
        for (int k = r + 1; k < n; k++) s -= a[r][k] * b[k];
        b[r] = s / a[r][r];
    }
    double e_primal = 0;
    for (int i = 0; i < d; i++) {
        double ri = y[i];
        for (int j = 0; j < n; j++) ri -= x[j * d + i] * b[j];
        e_primal += ri * ri;
    }
    CHECK_NEAR(e_dual, e_primal, 1e-10);
    tseg_sparse_dictionary_destroy(dict);
    free(x);
    free(y);
}

/* Failing the Nth allocation gives TSEG_NOMEM and no crash, for every N. */
static void test_allocation_failures(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 1);
    double *x = random_columns(&rng, 50, DIMS);
    tseg_sparse_params p;
    tseg_sparse_params_init(&p);
    for (long fail = 0; fail < 20; fail++) {
        tseg_sparse_dictionary *dict = NULL;
        tseg_alloc_fail_after(fail);
        tseg_status rc = tseg_sparse_dictionary_create(x, 50, DIMS, &p, &dict, NULL);
        tseg_sparse_code code;
        memset(&code, 0, sizeof code);
        if (rc == TSEG_OK) {
            rc = tseg_sparse_l1_solve(dict, x, 1, &code, NULL);
            tseg_sparse_codes_free(&code, 1);
        }
        tseg_alloc_fail_after(-1);
        CHECK(rc == TSEG_OK || rc == TSEG_NOMEM);
        tseg_sparse_dictionary_destroy(dict);
    }
    free(x);
}

int main(void)
{
    RUN(test_lasso_recovers_sparse_combination);
    RUN(test_lasso_optimality_and_determinism);
    RUN(test_lasso_exact_on_correlated_columns);
    RUN(test_lasso_extremes);
    RUN(test_l2_prefilter);
    RUN(test_l2_matches_primal);
    RUN(test_allocation_failures);
    return check_report();
}
