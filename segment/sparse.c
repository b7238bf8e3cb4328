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
 * L1: f(b) = ||y - X b||^2 + lambda ||b||_1 with b >= 0, minimised by cyclic coordinate
 * descent on the Gram matrix G = X^T X (cblas_dsyrk once per dictionary) and c = X^T y
 * (cblas_dgemv once per candidate). Coordinate j: rho = c_j - (G b)_j + G_jj b_j, new
 * b_j = max(rho - lambda/2, 0) / G_jj (the 1/2 because the quadratic term has no 1/2 in
 * Eq. 1). Sweeps run over the active set only, maintaining q = G b on the active set; at
 * convergence the full q is rebuilt and every inactive coordinate is checked against the
 * optimality condition c_j - q_j <= lambda/2; violators join the active set and the sweeps
 * resume. Solutions are warm-started along a geometric lambda path from lambda_max =
 * 2 max_j c_j (where b = 0 becomes optimal) down to lambda.
 *
 * Nonnegative beta: the columns are nonnegative histograms-plus-ratios, and the labeling
 * step (Sec. 4.3) ranks the two LARGEST weights as the most similar database segments; a
 * negative weight ("subtract this segment") has no similarity meaning and, with N > dims,
 * signed combinations can cancel into anything.
 *
 * References: method paper Sec. 4.1, Eq. 1; Friedman, Hastie, Tibshirani, "Regularization
 * paths for generalized linear models via coordinate descent", J. Stat. Softw. 2010 (path,
 * warm starts, active sets, covariance updates).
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

/* The L1 solver's settings (not tunables): a warm-started path of this many geometric steps
   from lambda_max down to lambda, at most this many coordinate-descent sweeps per step, and
   a sweep's largest objective decrease below tolerance * ||y||^2 as convergence. */
#define PATH_STEPS 4
#define MAX_SWEEPS 500
#define TOLERANCE 1e-9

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

/* --------------------------------------------------------------- L1 coordinate descent */

typedef struct cd_work {
    double *c;       /* [N] X^T y */
    double *beta;    /* [N] */
    double *q;       /* [N] G beta (exact on the active set during sweeps) */
    int32_t *active; /* [N] active coordinates */
    uint8_t *in_active;
    double *r;       /* [dims] residual */
    /* The active set's block of G, gathered: ga [ga_cap*ga_cap], row a holds
       G[active[a], active[b]] at b < ga_n; and the active entries of q, beta, c and diag G. */
    double *ga;
    int32_t ga_n, ga_cap;
    double *qa, *ba, *ca, *gd, *gi; /* [N] */
} cd_work;

static void cd_work_free(cd_work *w)
{
    tseg_free(w->c);
    tseg_free(w->beta);
    tseg_free(w->q);
    tseg_free(w->active);
    tseg_free(w->in_active);
    tseg_free(w->r);
    tseg_free(w->ga);
    tseg_free(w->qa);
    tseg_free(w->ba);
    tseg_free(w->ca);
    tseg_free(w->gd);
    tseg_free(w->gi);
}

static int cd_work_alloc(cd_work *w, int32_t n, int32_t dims)
{
    memset(w, 0, sizeof *w);
    w->c = tseg_malloc_array((size_t)n, sizeof(double));
    w->beta = tseg_calloc((size_t)n, sizeof(double));
    w->q = tseg_calloc((size_t)n, sizeof(double));
    w->active = tseg_malloc_array((size_t)n, sizeof(int32_t));
    w->in_active = tseg_calloc((size_t)n, 1);
    w->r = tseg_malloc_array((size_t)dims, sizeof(double));
    w->qa = tseg_malloc_array((size_t)n, sizeof(double));
    w->ba = tseg_malloc_array((size_t)n, sizeof(double));
    w->ca = tseg_malloc_array((size_t)n, sizeof(double));
    w->gd = tseg_malloc_array((size_t)n, sizeof(double));
    w->gi = tseg_malloc_array((size_t)n, sizeof(double));
    if (!w->c || !w->beta || !w->q || !w->active || !w->in_active || !w->r || !w->qa || !w->ba ||
        !w->ca || !w->gd || !w->gi) {
        cd_work_free(w);
        return -1;
    }
    return 0;
}

/*
 * Extend the gathered block ga to the first n_active active coordinates (the active set only
 * grows within one solve). Returns 0, or -1 when it cannot be allocated.
 */
static int cd_gather_block(const tseg_sparse_dictionary *dict, cd_work *w, int32_t n_active)
{
    const size_t n = (size_t)dict->n;
    if (n_active > w->ga_cap) {
        int32_t cap = w->ga_cap > 0 ? 2 * w->ga_cap : 64;
        if (cap < n_active) cap = n_active;
        if (cap > dict->n) cap = dict->n;
        double *ga = tseg_malloc_array((size_t)cap * (size_t)cap, sizeof *ga);
        if (!ga) return -1;
        for (int32_t a = 0; a < w->ga_n; a++)
            memcpy(ga + (size_t)a * (size_t)cap, w->ga + (size_t)a * (size_t)w->ga_cap,
                   (size_t)w->ga_n * sizeof *ga);
        tseg_free(w->ga);
        w->ga = ga;
        w->ga_cap = cap;
    }
    const size_t cap = (size_t)w->ga_cap;
    for (int32_t a = 0; a < n_active; a++) {
        const double *gj = dict->gram + (size_t)w->active[a] * n;
        double *row = w->ga + (size_t)a * cap;
        for (int32_t b = a < w->ga_n ? w->ga_n : 0; b < n_active; b++)
            row[b] = gj[w->active[b]];
    }
    w->ga_n = n_active;
    return 0;
}

/* y += alpha x for x, y [n] that do not overlap. */
static void axpy_unrolled(int32_t n, double alpha, const double *restrict x, double *restrict y)
{
    int32_t i = 0;
    for (; i + 4 <= n; i += 4) {
        y[i] += alpha * x[i];
        y[i + 1] += alpha * x[i + 1];
        y[i + 2] += alpha * x[i + 2];
        y[i + 3] += alpha * x[i + 3];
    }
    for (; i < n; i++)
        y[i] += alpha * x[i];
}

/* Cyclic sweeps over the active set until the largest objective decrease of a sweep is
   below tol. Returns the sweeps used. q is kept exact on active coordinates. The sweeps run
   on the gathered active block (contiguous rows); the arithmetic is the same as on G itself.
   The new value multiplies by 1/G_jj, computed once per call, rather than dividing: the
   division would sit on the chain from one coordinate's update to the next one's rho. */
static int32_t cd_sweeps(const tseg_sparse_dictionary *dict, cd_work *w, int32_t n_active,
                         double lambda, int32_t max_sweeps, double tol)
{
    const size_t n = (size_t)dict->n;
    const double *g = dict->gram;
    const double half = 0.5 * lambda;
    int32_t sweep = 0;
    if (cd_gather_block(dict, w, n_active) != 0) {
        /* No memory for the block: the same sweeps straight on G. */
        while (sweep < max_sweeps) {
            sweep++;
            double max_decrease = 0;
            for (int32_t a = 0; a < n_active; a++) {
                int32_t j = w->active[a];
                double gjj = g[(size_t)j * n + (size_t)j];
                double old = w->beta[j];
                double rho = w->c[j] - w->q[j] + gjj * old;
                double nb = rho > half ? (rho - half) * (1.0 / gjj) : 0.0; /* beta >= 0 */
                double delta = nb - old;
                if (delta == 0) continue;
                w->beta[j] = nb;
                const double *gj = g + (size_t)j * n; /* G column j is contiguous */
                for (int32_t b = 0; b < n_active; b++) {
                    int32_t k = w->active[b];
                    w->q[k] += delta * gj[k];
                }
                double decrease = gjj * delta * delta; /* exact decrease of f along j */
                if (decrease > max_decrease) max_decrease = decrease;
            }
            if (max_decrease < tol) break;
        }
        return sweep;
    }
    const size_t cap = (size_t)w->ga_cap;
    double *qa = w->qa, *ba = w->ba, *ca = w->ca, *gd = w->gd;
    for (int32_t a = 0; a < n_active; a++) {
        int32_t j = w->active[a];
        qa[a] = w->q[j];
        ba[a] = w->beta[j];
        ca[a] = w->c[j];
        gd[a] = w->ga[(size_t)a * cap + (size_t)a];
    }
    double *gi = w->gi;
    for (int32_t a = 0; a < n_active; a++)
        gi[a] = 1.0 / gd[a];
    while (sweep < max_sweeps) {
        sweep++;
        double max_decrease = 0;
        for (int32_t a = 0; a < n_active; a++) {
            double gjj = gd[a];
            double old = ba[a];
            double rho = ca[a] - qa[a] + gjj * old;
            double nb = rho > half ? (rho - half) * gi[a] : 0.0; /* beta >= 0 */
            double delta = nb - old;
            if (delta == 0) continue;
            ba[a] = nb;
            /* q += delta * G[:, j] on the active set (unrolled by four so the compiler pairs
               the element-wise updates into vector instructions; same arithmetic). */
            axpy_unrolled(n_active, delta, w->ga + (size_t)a * cap, qa);
            /* Exact decrease of f along coordinate j. */
            double decrease = gjj * delta * delta;
            if (decrease > max_decrease) max_decrease = decrease;
        }
        if (max_decrease < tol) break;
    }
    for (int32_t a = 0; a < n_active; a++) {
        int32_t j = w->active[a];
        w->q[j] = qa[a];
        w->beta[j] = ba[a];
    }
    return sweep;
}

/* Rebuild q = G beta on all coordinates from the active ones. */
static void cd_full_q(const tseg_sparse_dictionary *dict, cd_work *w, int32_t n_active)
{
    const size_t n = (size_t)dict->n;
    memset(w->q, 0, n * sizeof(double));
    for (int32_t a = 0; a < n_active; a++) {
        int32_t j = w->active[a];
        if (w->beta[j] != 0)
            cblas_daxpy(dict->n, w->beta[j], dict->gram + (size_t)j * n, 1, w->q, 1);
    }
}

/*
 * Add KKT violators to the active set, at most max_add of them, the largest violations first
 * (a working set: with positively correlated histogram columns nearly every column violates
 * the condition at beta = 0, and admitting them all makes each sweep O(N^2)). Returns how many
 * were added.
 */
enum { MAX_ADD = 8 };

static int32_t cd_add_violators(const tseg_sparse_dictionary *dict, cd_work *w,
                                int32_t *n_active, double lambda)
{
    const size_t n = (size_t)dict->n;
    const double half = 0.5 * lambda * (1.0 + 1e-9);
    int32_t best[MAX_ADD];
    double best_v[MAX_ADD];
    int32_t n_best = 0;
    for (size_t j = 0; j < n; j++) {
        if (w->in_active[j]) continue;
        if (!(dict->gram[j * n + j] > 0)) continue; /* zero column: never useful */
        double grad = w->c[j] - w->q[j];
        double v = grad - half;
        if (!(v > 0)) continue;
        /* v scaled by the column norm: the objective decrease of a step on j is v^2 / G_jj */
        v = v * v / dict->gram[j * n + j];
        if (n_best < MAX_ADD) {
            int32_t k = n_best++;
            while (k > 0 && best_v[k - 1] < v) {
                best_v[k] = best_v[k - 1];
                best[k] = best[k - 1];
                k--;
            }
            best_v[k] = v;
            best[k] = (int32_t)j;
        } else if (v > best_v[MAX_ADD - 1]) {
            int32_t k = MAX_ADD - 1;
            while (k > 0 && best_v[k - 1] < v) {
                best_v[k] = best_v[k - 1];
                best[k] = best[k - 1];
                k--;
            }
            best_v[k] = v;
            best[k] = (int32_t)j;
        }
    }
    for (int32_t k = 0; k < n_best; k++) {
        w->in_active[best[k]] = 1;
        w->active[(*n_active)++] = best[k];
    }
    return n_best;
}

/*
 * Support polish: once coordinate descent has found the support S and the signs s of beta,
 * the optimum on that support solves G_SS b = c_S - (lambda/2) s exactly. Solve it (small
 * Cholesky, |S| <= about dims) and accept it when the signs are unchanged; then check the
 * optimality of the other coordinates and, if some violate it, resume coordinate descent
 * with them. Cyclic coordinate descent alone converges slowly on the strongly correlated
 * histogram columns; this makes the result exact in a few steps. Returns the extra sweeps.
 */
static int32_t cd_polish(const tseg_sparse_dictionary *dict, cd_work *w, int32_t *n_active,
                         double lambda, int32_t max_sweeps, double tol)
{
    const size_t n = (size_t)dict->n;
    int32_t sweeps = 0;
    for (int round = 0; round < 4 * dict->dims; round++) {
        int32_t s = 0;
        for (int32_t a = 0; a < *n_active; a++)
            if (w->beta[w->active[a]] != 0) s++;
        if (s == 0 || s > 2 * dict->dims) break;
        size_t ss = (size_t)s;
        int32_t *support = tseg_malloc_array(ss, sizeof(int32_t));
        double *a_mat = tseg_malloc_array(ss * ss, sizeof(double));
        double *rhs = tseg_malloc_array(ss, sizeof(double));
        if (!support || !a_mat || !rhs) {
            tseg_free(support);
            tseg_free(a_mat);
            tseg_free(rhs);
            break; /* keep the coordinate-descent solution */
        }
        int32_t k = 0;
        for (int32_t a = 0; a < *n_active; a++)
            if (w->beta[w->active[a]] != 0) support[k++] = w->active[a];
        for (size_t c = 0; c < ss; c++) {
            const double *gc = dict->gram + (size_t)support[c] * n;
            for (size_t r = 0; r < ss; r++) a_mat[c * ss + r] = gc[support[r]];
            double sign = w->beta[support[c]] > 0 ? 1.0 : -1.0;
            rhs[c] = w->c[support[c]] - 0.5 * lambda * sign;
        }
        int ok = cholesky_lower(a_mat, s) == 0;
        if (ok) {
            cblas_dtrsv(CblasColMajor, CblasLower, CblasNoTrans, CblasNonUnit, s, a_mat, s, rhs,
                        1);
            cblas_dtrsv(CblasColMajor, CblasLower, CblasTrans, CblasNonUnit, s, a_mat, s, rhs, 1);
            for (size_t c = 0; c < ss && ok; c++) ok = isfinite(rhs[c]);
        }
        if (ok) {
            /* Move towards the support optimum, stopping at the first sign change (that
               coordinate becomes 0): the objective is a convex quadratic on the orthant, so
               the move never increases it. */
            double t = 1.0;
            int32_t blocking = -1;
            for (size_t c = 0; c < ss; c++) {
                double b = w->beta[support[c]], target = rhs[c];
                if ((b > 0 && target <= 0) || (b < 0 && target >= 0)) {
                    double tc = b / (b - target);
                    if (tc < t) {
                        t = tc;
                        blocking = (int32_t)c;
                    }
                }
            }
            for (size_t c = 0; c < ss; c++) {
                double b = w->beta[support[c]];
                w->beta[support[c]] = (int32_t)c == blocking ? 0.0 : b + t * (rhs[c] - b);
            }
            if (blocking >= 0) {
                tseg_free(support);
                tseg_free(a_mat);
                tseg_free(rhs);
                cd_full_q(dict, w, *n_active);
                sweeps += cd_sweeps(dict, w, *n_active, lambda, max_sweeps, tol);
                continue;
            }
        }
        tseg_free(support);
        tseg_free(a_mat);
        tseg_free(rhs);
        if (!ok) break;
        cd_full_q(dict, w, *n_active);
        if (cd_add_violators(dict, w, n_active, lambda) == 0) break;
        sweeps += cd_sweeps(dict, w, *n_active, lambda, max_sweeps, tol);
        cd_full_q(dict, w, *n_active);
    }
    return sweeps;
}

static int compare_code_entries(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    /* value holds -|weight|: ascending = decreasing magnitude. */
    if (x->value < y->value) return -1;
    if (x->value > y->value) return 1;
    return (x->index > y->index) - (x->index < y->index);
}

static tseg_status solve_one(const tseg_sparse_dictionary *dict, cd_work *w, const double *y_raw,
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
    double yy = cblas_ddot(dims, w->r, 1, w->r, 1);
    if (norm == 0) {
        code->energy = 1.0; /* nothing to reconstruct: treated as the worst unit vector */
        code->residual = 1.0;
        return TSEG_OK;
    }
    /* c = X^T y */
    cblas_dgemv(CblasColMajor, CblasTrans, dims, dict->n, 1.0, dict->x, dims, w->r, 1, 0.0,
                w->c, 1);
    memset(w->beta, 0, n * sizeof(double));
    memset(w->q, 0, n * sizeof(double));
    memset(w->in_active, 0, n);
    w->ga_n = 0; /* a new active set */
    double cmax = 0;
    for (size_t j = 0; j < n; j++) {
        if (!(dict->gram[j * n + j] > 0)) continue;
        double v = w->c[j];
        if (v > cmax) cmax = v;
    }
    double lambda_max = 2.0 * cmax;
    int32_t n_active = 0, sweeps = 0;
    double tol = TOLERANCE * yy;
    if (lambda_max > p->lambda) {
        int steps = PATH_STEPS;
        double ratio = p->lambda > 0 ? pow(p->lambda / lambda_max, 1.0 / steps) : 0.0;
        double lam = lambda_max;
        for (int s = 1; s <= steps; s++) {
            lam = s == steps ? p->lambda : lam * ratio;
            /* Sweep the active set, rebuild q, admit KKT violators, until none remain (a
               round with nothing added after the first means lam's optimum is reached). */
            for (int round = 0; round < 1000; round++) {
                int32_t added = cd_add_violators(dict, w, &n_active, lam);
                if (added == 0 && round > 0) break;
                sweeps += cd_sweeps(dict, w, n_active, lam, MAX_SWEEPS, tol);
                cd_full_q(dict, w, n_active);
            }
        }
        sweeps += cd_polish(dict, w, &n_active, p->lambda, MAX_SWEEPS, tol);
    }
    /* Collect nonzeros, compute the residual exactly from X. */
    int32_t nnz = 0;
    for (int32_t a = 0; a < n_active; a++)
        if (w->beta[w->active[a]] != 0) nnz++;
    code->sweeps = sweeps;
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
        int32_t k = 0;
        for (int32_t a = 0; a < n_active; a++) {
            int32_t j = w->active[a];
            if (w->beta[j] == 0) continue;
            entries[k].value = -fabs(w->beta[j]);
            entries[k].index = j;
            k++;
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
    cd_work w;
    if (cd_work_alloc(&w, dict->n, dict->dims) != 0)
        return tseg_error_set(err, TSEG_NOMEM, "sparse l1: out of memory (%d columns)",
                              (int)dict->n);
    tseg_status rc = TSEG_OK;
    int32_t i = 0;
    for (; i < n; i++) {
        rc = solve_one(dict, &w, Y + (size_t)i * (size_t)dict->dims, &out_codes[i], err, i);
        if (rc != TSEG_OK) break;
    }
    if (rc != TSEG_OK) tseg_sparse_codes_free(out_codes, i);
    cd_work_free(&w);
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
