/*
 * sparse.c - segment scoring by sparse reconstruction: ridge (L2) pruning and the L1
 * reconstruction energy of Eq. 1 over the database segment descriptors.
 *
 * X is dims x N (column-major, one database segment per column), Y a candidate descriptor.
 * Both are scaled to unit Euclidean norm: the raw descriptor mixes two histograms that sum to
 * 1 (entries ~0.03) with 7 context values of order 0.1-10, and on unit vectors E lies in
 * [0, 1] whatever the mesh, so lambda is scale-free. The blocks keep their raw relative
 * weights: segment size and elongation relative to the mesh (the context block) are what
 * tell parts apart (bench/RESULTS.md has the measurements of other weights and of
 * per-dimension standardization).
 *
 * L2 pruning: b = (X^T X + mu I)^-1 X^T y. Since dims (79) < N, the push-through identity
 * X^T (X X^T + mu I)^-1 = (X^T X + mu I)^-1 X^T gives the residual y - X b =
 * mu (X X^T + mu I)^-1 y, so the single factorization the paper mentions is a dims x dims
 * Cholesky (of K + mu I, K = X X^T) instead of N x N. Same numbers, N-independent cost.
 *
 * L1: f(b) = ||y - X b||^2 + lambda ||b||_1 with b >= 0, minimised exactly by the active-set
 * method of Lawson & Hanson's NNLS on the Gram matrix G = X^T X (cblas_dsyrk once per
 * dictionary) and c = X^T y (cblas_dgemv once per candidate): up to the constant y^T y, f is
 * b^T G b - 2 (c - lambda/2)^T b. Starting from b = 0 with an empty support P, the column j
 * outside P that most violates the optimality condition c_j - (G b)_j <= lambda/2 joins P
 * (the 1/2 because the quadratic term has no 1/2 in Eq. 1); the optimum z on P without the
 * sign constraints solves G_PP z = c_P - lambda/2 (a Cholesky factorization of at most
 * dims x dims, usually under 20 x 20); if some z_k <= 0, b moves towards z as far as b >= 0
 * allows and the columns that reach 0 leave P, and z is solved again; otherwise b_P = z and
 * the next violator is sought, until none is left: b is then the exact optimum (to rounding).
 * A column whose admission leaves G_PP singular is set aside. Cyclic coordinate descent
 * converges slowly on these strongly correlated histogram columns (bench/RESULTS.md has the
 * comparison).
 *
 * Nonnegative beta: the columns are nonnegative histograms-plus-ratios, and the labeling
 * step (Sec. 4.3) ranks the two LARGEST weights as the most similar database segments; a
 * negative weight ("subtract this segment") has no similarity meaning and, with N > dims,
 * signed combinations can cancel into anything.
 *
 * References: method paper Sec. 4.1, Eq. 1; Lawson & Hanson, "Solving Least Squares Problems",
 * Prentice-Hall 1974, Ch. 23 (the NNLS active-set algorithm).
 */
#include "segment_int.h"

#include <cblas.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct tseg_sparse_dictionary {
    int32_t dims;
    int32_t n;
    tseg_sparse_params params;
    double *x;      /* [n*dims] preprocessed columns */
    double *gram;   /* [n*n] X^T X, full symmetric, column-major */
    double *chol;   /* [dims*dims] lower Cholesky factor L of X X^T + mu I (column-major) */
    double mu;
};

/* The L1 solver's bound (not a tunable): at most this many admissions per dimension (the
   support rarely exceeds 20 columns; the bound only stops a cycle caused by rounding). */
#define L1_MAX_ADMISSIONS 6

/* --------------------------------------------------------------- preprocessing */

/*
 * Preprocess in place: unit Euclidean norm. Returns the norm before normalisation (0 for a
 * zero vector, left as it is), or -1 when the input holds NaN/inf.
 */
static double preprocess(const tseg_sparse_dictionary *dict, double *v)
{
    const int32_t dims = dict->dims;
    double ss = 0;
    for (int32_t d = 0; d < dims; d++) {
        if (!isfinite(v[d])) return -1;
        ss += v[d] * v[d];
    }
    double norm = sqrt(ss);
    if (norm > 0)
        for (int32_t d = 0; d < dims; d++) v[d] /= norm;
    return norm;
}

/* --------------------------------------------------------------- Cholesky (dims x dims) */

/* LAPACK's Cholesky factorization (OpenBLAS ships it; 32-bit integers). */
extern void dpotrf_(const char *uplo, const int *n, double *a, const int *lda, int *info);

/* In-place lower Cholesky of a column-major symmetric positive definite matrix (the lower
   triangle is read and overwritten, the strict upper one zeroed). Returns 0, or -1 if not
   positive definite. */
static int cholesky_lower(double *a, int32_t n)
{
    int order = (int)n, info = 0;
    dpotrf_("L", &order, a, &order, &info);
    if (info != 0) return -1;
    for (int32_t j = 0; j < n; j++)
        for (int32_t i = 0; i < j; i++) a[(size_t)j * (size_t)n + (size_t)i] = 0;
    return 0;
}

/* --------------------------------------------------------------- dictionary */

tseg_status tseg_sparse_dictionary_create(const double *descriptors, int32_t n_columns,
                                          int32_t dims, const tseg_sparse_params *params,
                                          tseg_sparse_dictionary **out_dict, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_sparse_dictionary *dict = NULL;
    *out_dict = NULL;
    if (n_columns < 1 || dims < 1 || !descriptors || !params)
        return tseg_error_set(err, TSEG_INVAL, "sparse dictionary: %d columns of %d dims",
                              (int)n_columns, (int)dims);
    dict = tseg_calloc(1, sizeof *dict);
    if (!dict) return tseg_error_set(err, TSEG_NOMEM, "sparse dictionary: out of memory");
    dict->dims = dims;
    dict->n = n_columns;
    dict->params = *params;
    size_t n = (size_t)n_columns, d = (size_t)dims;
    dict->x = tseg_malloc_array(n * d, sizeof(double));
    dict->gram = tseg_malloc_array(n * n, sizeof(double));
    dict->chol = tseg_malloc_array(d * d, sizeof(double));
    if (!dict->x || !dict->gram || !dict->chol) {
        rc = tseg_error_set(err, TSEG_NOMEM, "sparse dictionary: out of memory (%d columns)",
                            (int)n_columns);
        goto done;
    }
    memcpy(dict->x, descriptors, n * d * sizeof(double));
    for (size_t j = 0; j < n; j++) {
        if (preprocess(dict, dict->x + j * d) < 0) {
            rc = tseg_error_set(err, TSEG_NUMERIC,
                                "sparse dictionary: column %zu holds NaN or infinity", j);
            goto done;
        }
    }
    /* G = X^T X (upper triangle by dsyrk, mirrored so columns are contiguous and full). */
    cblas_dsyrk(CblasColMajor, CblasUpper, CblasTrans, n_columns, dims, 1.0, dict->x, dims, 0.0,
                dict->gram, n_columns);
    for (size_t j = 0; j < n; j++)
        for (size_t i = j + 1; i < n; i++) dict->gram[j * n + i] = dict->gram[i * n + j];
    /* K = X X^T in the lower triangle, then K + mu I, then its Cholesky factor. */
    cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, dims, n_columns, 1.0, dict->x, dims,
                0.0, dict->chol, dims);
    double trace = 0;
    for (size_t i = 0; i < d; i++) trace += dict->chol[i * d + i];
    dict->mu = params->ridge * trace / (double)dims;
    if (!(dict->mu > 0)) dict->mu = 1e-12 + params->ridge; /* all-zero dictionary */
    for (size_t i = 0; i < d; i++) dict->chol[i * d + i] += dict->mu;
    if (cholesky_lower(dict->chol, dims) != 0) {
        rc = tseg_error_set(err, TSEG_NUMERIC,
                            "sparse dictionary: X X^T + mu I is not positive definite "
                            "(mu = %g)", dict->mu);
        goto done;
    }
done:
    if (rc != TSEG_OK) {
        tseg_sparse_dictionary_destroy(dict);
        return rc;
    }
    *out_dict = dict;
    return TSEG_OK;
}

void tseg_sparse_dictionary_destroy(tseg_sparse_dictionary *dict)
{
    if (!dict) return;
    tseg_free(dict->x);
    tseg_free(dict->gram);
    tseg_free(dict->chol);
    tseg_free(dict);
}

int32_t tseg_sparse_dictionary_columns(const tseg_sparse_dictionary *dict)
{
    return dict ? dict->n : 0;
}

/* --------------------------------------------------------------- L2 pruning */

tseg_status tseg_sparse_l2_errors(const tseg_sparse_dictionary *dict, const double *Y, int32_t n,
                                  double *out_errors, tseg_error *err)
{
    if (!dict || (n > 0 && (!Y || !out_errors)) || n < 0)
        return tseg_error_set(err, TSEG_INVAL, "sparse l2: bad arguments");
    size_t d = (size_t)dict->dims;
    double *z = tseg_malloc_array(d, sizeof(double));
    if (!z) return tseg_error_set(err, TSEG_NOMEM, "sparse l2: out of memory");
    for (int32_t i = 0; i < n; i++) {
        memcpy(z, Y + (size_t)i * d, d * sizeof(double));
        double norm = preprocess(dict, z);
        if (norm < 0) {
            tseg_free(z);
            return tseg_error_set(err, TSEG_NUMERIC, "sparse l2: candidate %d holds NaN/inf",
                                  (int)i);
        }
        if (norm == 0) {
            out_errors[i] = 1.0;
            continue;
        }
        /* z = (L L^T)^-1 y by two triangular solves; residual = mu z. */
        cblas_dtrsv(CblasColMajor, CblasLower, CblasNoTrans, CblasNonUnit, dict->dims,
                    dict->chol, dict->dims, z, 1);
        cblas_dtrsv(CblasColMajor, CblasLower, CblasTrans, CblasNonUnit, dict->dims, dict->chol,
                    dict->dims, z, 1);
        double ss = cblas_ddot(dict->dims, z, 1, z, 1);
        out_errors[i] = dict->mu * dict->mu * ss;
    }
    tseg_free(z);
    return TSEG_OK;
}

typedef struct ranked {
    double value;
    int32_t index;
} ranked;

static int compare_ranked(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    if (x->value < y->value) return -1;
    if (x->value > y->value) return 1;
    return (x->index > y->index) - (x->index < y->index);
}

int32_t tseg_sparse_prefilter(const double *l2_errors, const uint8_t *is_forced, int32_t n,
                              const tseg_sparse_params *params, uint8_t *out_keep)
{
    if (n <= 0) return 0;
    int32_t want = (int32_t)ceil(params->keep_fraction * (double)n);
    if (want < params->keep_min) want = params->keep_min;
    if (want > n) want = n;
    memset(out_keep, 0, (size_t)n);
    ranked *order = tseg_malloc_array((size_t)n, sizeof *order);
    if (!order) {
        /* Without scratch memory keep everything: slower, never wrong. */
        memset(out_keep, 1, (size_t)n);
        return n;
    }
    for (int32_t i = 0; i < n; i++) {
        /* NaN sorts last. */
        order[i].value = isnan(l2_errors[i]) ? INFINITY : l2_errors[i];
        order[i].index = i;
    }
    qsort(order, (size_t)n, sizeof *order, compare_ranked);
    for (int32_t r = 0; r < want; r++) out_keep[order[r].index] = 1;
    tseg_free(order);
    int32_t kept = 0;
    for (int32_t i = 0; i < n; i++) {
        if (is_forced && is_forced[i]) out_keep[i] = 1;
        kept += out_keep[i];
    }
    return kept;
}

/* --------------------------------------------------------------- L1 active set */

typedef struct l1_work {
    double *c;         /* [N] X^T y */
    double *beta;      /* [N] */
    double *q;         /* [N] G beta */
    int32_t *support;  /* [cap] the passive set P, in the order admitted */
    double *a;         /* [cap*cap] G_PP, then its Cholesky factor */
    double *z;         /* [cap] the optimum on P without the sign constraints */
    uint8_t *excluded; /* [N] columns that left G_PP singular or could not enter */
    double *r;         /* [dims] residual */
    int32_t cap;
} l1_work;

static void l1_work_free(l1_work *w)
{
    tseg_free(w->c);
    tseg_free(w->beta);
    tseg_free(w->q);
    tseg_free(w->support);
    tseg_free(w->a);
    tseg_free(w->z);
    tseg_free(w->excluded);
    tseg_free(w->r);
}

static int l1_work_alloc(l1_work *w, int32_t n, int32_t dims)
{
    memset(w, 0, sizeof *w);
    /* G_PP is positive definite only while P has at most dims columns (G = X^T X has rank
       <= dims); room for one more lets the singular admission be detected and undone. */
    w->cap = (n < dims ? n : dims) + 1;
    size_t cap = (size_t)w->cap;
    w->c = tseg_malloc_array((size_t)n, sizeof(double));
    w->beta = tseg_calloc((size_t)n, sizeof(double));
    w->q = tseg_calloc((size_t)n, sizeof(double));
    w->support = tseg_malloc_array(cap, sizeof(int32_t));
    w->a = tseg_malloc_array(cap * cap, sizeof(double));
    w->z = tseg_malloc_array(cap, sizeof(double));
    w->excluded = tseg_calloc((size_t)n, 1);
    w->r = tseg_malloc_array((size_t)dims, sizeof(double));
    if (!w->c || !w->beta || !w->q || !w->support || !w->a || !w->z || !w->excluded || !w->r) {
        l1_work_free(w);
        return -1;
    }
    return 0;
}

/* q = G beta from the support's columns of G. */
static void l1_update_q(const tseg_sparse_dictionary *dict, l1_work *w, int32_t np)
{
    const size_t n = (size_t)dict->n;
    memset(w->q, 0, n * sizeof(double));
    for (int32_t k = 0; k < np; k++) {
        int32_t j = w->support[k];
        if (w->beta[j] != 0)
            cblas_daxpy(dict->n, w->beta[j], dict->gram + (size_t)j * n, 1, w->q, 1);
    }
}

/*
 * The column that most violates the optimality condition c_j - q_j <= lambda/2 at beta_j = 0
 * (by more than a relative 1e-9 of lambda/2), or -1 when the current beta is optimal.
 */
static int32_t l1_most_violating(const tseg_sparse_dictionary *dict, const l1_work *w, double half)
{
    const size_t n = (size_t)dict->n;
    const double bound = half * (1.0 + 1e-9);
    int32_t best = -1;
    double best_v = 0;
    for (size_t j = 0; j < n; j++) {
        if (w->excluded[j] || w->beta[j] != 0) continue;
        if (!(dict->gram[j * n + j] > 0)) continue; /* zero column: never useful */
        double v = w->c[j] - w->q[j] - bound;
        if (v > best_v) {
            best_v = v;
            best = (int32_t)j;
        }
    }
    return best;
}

/*
 * z = G_PP^-1 (c_P - lambda/2) on the first np support columns (Cholesky). Returns 0, or -1
 * when G_PP is not positive definite or the solution is not finite.
 */
static int l1_solve_support(const tseg_sparse_dictionary *dict, l1_work *w, int32_t np, double half)
{
    const size_t n = (size_t)dict->n, s = (size_t)np;
    for (size_t k = 0; k < s; k++) {
        const double *gk = dict->gram + (size_t)w->support[k] * n;
        for (size_t l = 0; l < s; l++)
            w->a[k * s + l] = gk[w->support[l]];
        w->z[k] = w->c[w->support[k]] - half;
    }
    if (cholesky_lower(w->a, np) != 0) return -1;
    cblas_dtrsv(CblasColMajor, CblasLower, CblasNoTrans, CblasNonUnit, np, w->a, np, w->z, 1);
    cblas_dtrsv(CblasColMajor, CblasLower, CblasTrans, CblasNonUnit, np, w->a, np, w->z, 1);
    for (size_t k = 0; k < s; k++)
        if (!isfinite(w->z[k])) return -1;
    return 0;
}

/*
 * min f(b) = b^T G b - 2 (c - lambda/2 1)^T b over b >= 0 (Eq. 1 up to the constant y^T y)
 * by the active-set method of Lawson & Hanson's NNLS (file comment). beta starts at 0 and
 * ends at the optimum; returns the number of support solves.
 */
static int32_t l1_active_set(const tseg_sparse_dictionary *dict, l1_work *w, double lambda,
                             int32_t *out_np)
{
    const double half = 0.5 * lambda;
    int32_t np = 0, solves = 0;
    for (int outer = 0; outer < L1_MAX_ADMISSIONS * dict->dims; outer++) {
        l1_update_q(dict, w, np);
        int32_t j = l1_most_violating(dict, w, half);
        if (j < 0 || np >= w->cap) break;
        w->support[np++] = j;
        /* Inner loop: move from beta towards the optimum on P, dropping the columns whose
           weight reaches 0 first, until the optimum on P is positive. */
        for (int inner = 0; inner <= np + 1; inner++) {
            solves++;
            if (l1_solve_support(dict, w, np, half) != 0) {
                /* j made G_PP singular: take it out again (it still has weight 0). */
                w->excluded[j] = 1;
                w->beta[j] = 0;
                np--;
                break;
            }
            int positive = 1;
            for (int32_t k = 0; k < np; k++)
                if (!(w->z[k] > 0)) positive = 0;
            if (positive) {
                for (int32_t k = 0; k < np; k++)
                    w->beta[w->support[k]] = w->z[k];
                break;
            }
            /* The longest step t in [0, 1] along z - beta that keeps beta >= 0. */
            double t = 1.0;
            for (int32_t k = 0; k < np; k++) {
                double b = w->beta[w->support[k]];
                if (!(w->z[k] > 0)) {
                    double tk = b / (b - w->z[k]);
                    if (tk < t) t = tk;
                }
            }
            int32_t kept = 0;
            for (int32_t k = 0; k < np; k++) {
                int32_t col = w->support[k];
                double b = w->beta[col];
                double nb = b + t * (w->z[k] - b);
                if (!(w->z[k] > 0) && b / (b - w->z[k]) <= t) nb = 0; /* the blocking ones */
                w->beta[col] = nb > 0 ? nb : 0;
                if (nb > 0) w->support[kept++] = col;
            }
            if (kept == np) { /* nothing blocked (not finite): stop moving j */
                w->excluded[j] = 1;
                break;
            }
            np = kept;
            if (np == 0) break;
        }
    }
    *out_np = np;
    return solves;
}

static int compare_code_entries(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    /* value holds -|weight|: ascending = decreasing magnitude. */
    if (x->value < y->value) return -1;
    if (x->value > y->value) return 1;
    return (x->index > y->index) - (x->index < y->index);
}

static tseg_status solve_one(const tseg_sparse_dictionary *dict, l1_work *w, const double *y_raw,
                             tseg_sparse_code *code, tseg_error *err, int32_t which)
{
    const int32_t dims = dict->dims;
    const size_t n = (size_t)dict->n;
    const tseg_sparse_params *p = &dict->params;
    memset(code, 0, sizeof *code);
    memcpy(w->r, y_raw, (size_t)dims * sizeof(double));
    double norm = preprocess(dict, w->r);
    if (norm < 0)
        return tseg_error_set(err, TSEG_NUMERIC, "sparse l1: candidate %d holds NaN/inf",
                              (int)which);
    if (norm == 0) {
        code->energy = 1.0; /* nothing to reconstruct: treated as the worst unit vector */
        code->residual = 1.0;
        return TSEG_OK;
    }
    /* c = X^T y */
    cblas_dgemv(CblasColMajor, CblasTrans, dims, dict->n, 1.0, dict->x, dims, w->r, 1, 0.0, w->c,
                1);
    memset(w->beta, 0, n * sizeof(double));
    memset(w->excluded, 0, n);
    int32_t nnz = 0;
    code->sweeps = l1_active_set(dict, w, p->lambda, &nnz);
    /* Collect the support by decreasing weight, compute the residual exactly from X. */
    double l1 = 0;
    if (nnz > 0) {
        ranked *entries = tseg_malloc_array((size_t)nnz, sizeof *entries);
        code->indices = tseg_malloc_array((size_t)nnz, sizeof(int32_t));
        code->weights = tseg_malloc_array((size_t)nnz, sizeof(double));
        if (!entries || !code->indices || !code->weights) {
            tseg_free(entries);
            tseg_free(code->indices);
            tseg_free(code->weights);
            memset(code, 0, sizeof *code);
            return tseg_error_set(err, TSEG_NOMEM, "sparse l1: out of memory");
        }
        for (int32_t k = 0; k < nnz; k++) {
            int32_t j = w->support[k];
            entries[k].value = -fabs(w->beta[j]);
            entries[k].index = j;
        }
        qsort(entries, (size_t)nnz, sizeof *entries, compare_code_entries);
        for (int32_t e = 0; e < nnz; e++) {
            int32_t j = entries[e].index;
            code->indices[e] = j;
            code->weights[e] = w->beta[j];
            l1 += fabs(w->beta[j]);
            cblas_daxpy(dims, -w->beta[j], dict->x + (size_t)j * (size_t)dims, 1, w->r, 1);
        }
        tseg_free(entries);
    }
    code->n_nonzero = nnz;
    code->residual = cblas_ddot(dims, w->r, 1, w->r, 1);
    code->energy = code->residual + p->lambda * l1;
    if (!isfinite(code->energy)) {
        tseg_sparse_codes_free(code, 1);
        return tseg_error_set(err, TSEG_NUMERIC, "sparse l1: candidate %d: energy is not finite",
                              (int)which);
    }
    return TSEG_OK;
}

tseg_status tseg_sparse_l1_solve(const tseg_sparse_dictionary *dict, const double *Y, int32_t n,
                                 tseg_sparse_code *out_codes, tseg_error *err)
{
    if (!dict || n < 0 || (n > 0 && (!Y || !out_codes)))
        return tseg_error_set(err, TSEG_INVAL, "sparse l1: bad arguments");
    l1_work w;
    if (l1_work_alloc(&w, dict->n, dict->dims) != 0)
        return tseg_error_set(err, TSEG_NOMEM, "sparse l1: out of memory (%d columns)",
                              (int)dict->n);
    tseg_status rc = TSEG_OK;
    int32_t i = 0;
    for (; i < n; i++) {
        rc = solve_one(dict, &w, Y + (size_t)i * (size_t)dict->dims, &out_codes[i], err, i);
        if (rc != TSEG_OK) break;
    }
    if (rc != TSEG_OK) tseg_sparse_codes_free(out_codes, i);
    l1_work_free(&w);
    return rc;
}

void tseg_sparse_codes_free(tseg_sparse_code *codes, int32_t n)
{
    if (!codes) return;
    for (int32_t i = 0; i < n; i++) {
        tseg_free(codes[i].indices);
        tseg_free(codes[i].weights);
        memset(&codes[i], 0, sizeof codes[i]);
    }
}
