/*
 * select.c - the binary ILP that selects the final segmentation from the candidate segments.
 *
 * One binary x_i per (kept) candidate; every patch covered exactly once (Eq. 3-4, a
 * set-partitioning constraint, because candidates are sets of whole patches); objective
 * sum x_i (w E_i - alpha) (Eq. 2, w = error_weight); optional sum x_i = k (Eq. 5, then the
 * alpha term is a constant and dropped). Solved with GLPK's branch and cut (glp_intopt,
 * MIP presolve on, time limit).
 *
 * Fixed k: the reachable segment counts of an exact cover form a set whose extremes k_min and
 * k_max are found with two small ILPs (min / max sum x_i); a requested k outside them is
 * clamped, and an unreachable k inside is replaced by the nearest reachable one (k-1, k+1,
 * k-2, ...), with a warning. The caller's fallback cover (the whole components) is returned,
 * with a warning, if GLPK finds nothing within the time limit, so the pipeline never ends
 * infeasible.
 *
 * GLPK runs under the guard of ilp_int.h, so a GLPK error becomes TSEG_SOLVER; rows and
 * columns are 1-based only inside this file.
 *
 * References: method paper Sec. 4.2, Eq. 2-6; Huang, Koltun, Guibas 2011 (the cover
 * constraint and the highest-min-cut segmentations that guarantee a cover).
 */
#include "ilp_int.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void tseg_selection_free(tseg_selection *selection)
{
    if (!selection) return;
    tseg_free(selection->selected);
    memset(selection, 0, sizeof *selection);
}

/* The problem data shared by the ILP solves. */
typedef struct cover_problem {
    int32_t n_patches;
    int32_t n_candidates;
    const int32_t *seg_start;
    const int32_t *seg_patches;
    const double *cost; /* [n_candidates] objective coefficients */
    double time_limit;
} cover_problem;

typedef enum objective_kind { OBJ_COST, OBJ_MIN_COUNT, OBJ_MAX_COUNT } objective_kind;

/*
 * Solve one ILP with k_lo <= sum x_i <= k_hi (0 = that side unbounded; both 0: no count row).
 * On return *out_found is 1 with out_x [n]
 * (0/1) when GLPK has an integer feasible point, *out_optimal 1 when proven optimal.
 * Returns TSEG_SOLVER on a GLPK error (message in err), TSEG_NOMEM, else TSEG_OK (also for
 * infeasible: *out_found = 0).
 */
static tseg_status solve_cover(const cover_problem *cp, objective_kind kind, int32_t k_lo,
                               int32_t k_hi, uint8_t *out_x, int *out_found, int *out_optimal,
                               tseg_error *err)
{
    volatile tseg_status rc = TSEG_OK; /* volatile: survives the GLPK longjmp */
    tseg_ilp_guard guard;
    glp_prob *volatile lp = NULL;
    int *volatile ia = NULL;
    int *volatile ja = NULL;
    double *volatile ar = NULL;
    *out_found = 0;
    *out_optimal = 0;
    size_t nnz = (size_t)cp->seg_start[cp->n_candidates];
    int count_row = k_lo > 0 || k_hi > 0;
    size_t total = nnz + (count_row ? (size_t)cp->n_candidates : 0);
    ia = tseg_malloc_array(total + 1, sizeof(int));
    ja = tseg_malloc_array(total + 1, sizeof(int));
    ar = tseg_malloc_array(total + 1, sizeof(double));
    if (!ia || !ja || !ar) {
        rc = tseg_error_set(err, TSEG_NOMEM, "select: out of memory");
        goto done;
    }
    if (setjmp(guard.jump)) {
        /* GLPK hit an internal error: its environment is unusable; free it whole. */
        tseg_ilp_abandon();
        lp = NULL;
        rc = tseg_error_set(err, TSEG_SOLVER, "select: GLPK reported an internal error");
        goto done;
    }
    tseg_ilp_begin(&guard);

    lp = glp_create_prob();
    glp_set_obj_dir(lp, kind == OBJ_MAX_COUNT ? GLP_MAX : GLP_MIN);
    int n_rows = cp->n_patches + (count_row ? 1 : 0);
    glp_add_rows(lp, n_rows);
    for (int r = 1; r <= cp->n_patches; r++) glp_set_row_bnds(lp, r, GLP_FX, 1.0, 1.0);
    if (count_row) {
        int type = k_lo > 0 && k_hi > 0 ? (k_lo == k_hi ? GLP_FX : GLP_DB)
                                        : (k_lo > 0 ? GLP_LO : GLP_UP);
        glp_set_row_bnds(lp, n_rows, type, (double)k_lo, (double)k_hi);
    }
    glp_add_cols(lp, cp->n_candidates);
    size_t e = 0;
    for (int32_t i = 0; i < cp->n_candidates; i++) {
        int col = (int)i + 1;
        glp_set_col_kind(lp, col, GLP_BV);
        double c = kind == OBJ_COST ? cp->cost[i] : 1.0;
        glp_set_obj_coef(lp, col, c);
        for (int32_t t = cp->seg_start[i]; t < cp->seg_start[i + 1]; t++) {
            e++;
            ia[e] = (int)cp->seg_patches[t] + 1;
            ja[e] = col;
            ar[e] = 1.0;
        }
        if (count_row) {
            e++;
            ia[e] = n_rows;
            ja[e] = col;
            ar[e] = 1.0;
        }
    }
    glp_load_matrix(lp, (int)e, ia, ja, ar);

    glp_iocp iocp;
    tseg_ilp_options(&iocp, cp->time_limit);
    int ret = glp_intopt(lp, &iocp);
    int status = glp_mip_status(lp);
    if (ret == 0 || ret == GLP_ETMLIM || ret == GLP_EMIPGAP || ret == GLP_ESTOP) {
        if (status == GLP_OPT || status == GLP_FEAS) {
            *out_found = 1;
            *out_optimal = status == GLP_OPT;
            for (int32_t i = 0; i < cp->n_candidates; i++)
                out_x[i] = glp_mip_col_val(lp, (int)i + 1) > 0.5;
        }
    } else if (ret != GLP_ENOPFS && ret != GLP_ENODFS) {
        /* GLP_EFAIL, GLP_EBOUND, ...: report, do not crash. NOPFS = proven infeasible. */
        rc = tseg_error_set(err, TSEG_SOLVER, "select: glp_intopt failed (code %d)", ret);
    }
    glp_delete_prob(lp);
    lp = NULL;
    tseg_ilp_end();
done:
    tseg_free(ia);
    tseg_free(ja);
    tseg_free(ar);
    return rc;
}

/* --------------------------------------------------------------- validation */

/* Is the candidate list [list, n] an exact cover? (scratch [n_patches]) */
static int is_exact_cover(const cover_problem *cp, const int32_t *list, int32_t n,
                          int32_t *scratch)
{
    memset(scratch, 0, (size_t)cp->n_patches * sizeof *scratch);
    for (int32_t t = 0; t < n; t++) {
        int32_t i = list[t];
        if (i < 0 || i >= cp->n_candidates) return 0;
        for (int32_t s = cp->seg_start[i]; s < cp->seg_start[i + 1]; s++)
            scratch[cp->seg_patches[s]]++;
    }
    for (int32_t p = 0; p < cp->n_patches; p++)
        if (scratch[p] != 1) return 0;
    return 1;
}

static tseg_status fill_selection(const cover_problem *cp, const uint8_t *x,
                                  tseg_selection *out, tseg_error *err)
{
    int32_t k = 0;
    for (int32_t i = 0; i < cp->n_candidates; i++) k += x[i] ? 1 : 0;
    out->selected = tseg_malloc_array((size_t)(k > 0 ? k : 1), sizeof(int32_t));
    if (!out->selected) return tseg_error_set(err, TSEG_NOMEM, "select: out of memory");
    out->n_selected = 0;
    out->objective = 0;
    for (int32_t i = 0; i < cp->n_candidates; i++)
        if (x[i]) {
            out->selected[out->n_selected++] = i;
            out->objective += cp->cost[i];
        }
    return TSEG_OK;
}

tseg_status tseg_select_solve(int32_t n_patches, int32_t n_candidates, const int32_t *seg_start,
                              const int32_t *seg_patches, const double *energies,
                              const int32_t *fallback, int32_t n_fallback,
                              const tseg_select_params *params, const tseg_reporter *rep,
                              tseg_selection *out_selection, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    double *cost = NULL;
    uint8_t *x = NULL;
    int32_t *scratch = NULL;
    memset(out_selection, 0, sizeof *out_selection);
    if (n_patches < 1 || n_candidates < 0 || !seg_start || (n_candidates > 0 && !seg_patches) ||
        (n_candidates > 0 && !energies) || !params)
        return tseg_error_set(err, TSEG_INVAL, "select: bad arguments (%d patches, %d candidates)",
                              (int)n_patches, (int)n_candidates);
    cover_problem cp = {n_patches, n_candidates, seg_start, seg_patches, NULL,
                        params->time_limit};
    cost = tseg_malloc_array((size_t)(n_candidates > 0 ? n_candidates : 1), sizeof(double));
    x = tseg_calloc((size_t)(n_candidates > 0 ? n_candidates : 1), 1);
    scratch = tseg_malloc_array((size_t)n_patches, sizeof(int32_t));
    if (!cost || !x || !scratch) {
        rc = tseg_error_set(err, TSEG_NOMEM, "select: out of memory");
        goto done;
    }
    /* Validate the patch sets (GLPK would abort on a duplicate or out-of-range entry). */
    memset(scratch, 0, (size_t)n_patches * sizeof *scratch);
    for (int32_t i = 0; i < n_candidates; i++) {
        if (seg_start[i + 1] <= seg_start[i]) {
            rc = tseg_error_set(err, TSEG_INVAL, "select: candidate %d is empty", (int)i);
            goto done;
        }
        for (int32_t s = seg_start[i]; s < seg_start[i + 1]; s++) {
            int32_t p = seg_patches[s];
            if (p < 0 || p >= n_patches) {
                rc = tseg_error_set(err, TSEG_INVAL, "select: candidate %d has patch %d of %d",
                                    (int)i, (int)p, (int)n_patches);
                goto done;
            }
            if (scratch[p] == i + 1) {
                rc = tseg_error_set(err, TSEG_INVAL, "select: candidate %d lists patch %d twice",
                                    (int)i, (int)p);
                goto done;
            }
            scratch[p] = i + 1;
        }
        if (!isfinite(energies[i])) {
            rc = tseg_error_set(err, TSEG_NUMERIC, "select: candidate %d has energy %g", (int)i,
                                energies[i]);
            goto done;
        }
        cost[i] = params->error_weight * energies[i] - (params->fixed_k > 0 ? 0.0 : params->alpha);
    }
    cp.cost = cost;
    int fallback_ok = fallback && n_fallback > 0 &&
                      is_exact_cover(&cp, fallback, n_fallback, scratch);
    out_selection->k_requested = params->fixed_k;

    int found = 0, optimal = 0;
    if (n_candidates > 0) {
        if (params->fixed_k <= 0) {
            int32_t lo = params->k_lower, hi = params->k_upper;
            if (lo > 0 && hi > 0 && lo > hi) lo = hi;
            rc = solve_cover(&cp, OBJ_COST, lo, hi, x, &found, &optimal, err);
            if (rc != TSEG_OK) goto done;
            if (!found && (lo > 0 || hi > 0)) {
                tseg_report_log(rep, TSEG_LOG_WARN,
                                "select: no cover with %d..%d segments; count left free",
                                (int)lo, (int)hi);
                rc = solve_cover(&cp, OBJ_COST, 0, 0, x, &found, &optimal, err);
                if (rc != TSEG_OK) goto done;
            }
        } else {
            int fmin_found = 0, fmax_found = 0, o1 = 0, o2 = 0;
            int32_t kmin = 0, kmax = 0;
            rc = solve_cover(&cp, OBJ_MIN_COUNT, 0, 0, x, &fmin_found, &o1, err);
            if (rc != TSEG_OK) goto done;
            for (int32_t i = 0; i < n_candidates; i++) kmin += x[i];
            rc = solve_cover(&cp, OBJ_MAX_COUNT, 0, 0, x, &fmax_found, &o2, err);
            if (rc != TSEG_OK) goto done;
            for (int32_t i = 0; i < n_candidates; i++) kmax += x[i];
            memset(x, 0, (size_t)n_candidates);
            if (fmin_found && fmax_found) {
                out_selection->k_min = kmin;
                out_selection->k_max = kmax;
                int32_t want = params->fixed_k;
                int32_t k0 = want < kmin ? kmin : want > kmax ? kmax : want;
                /* Try k0, then alternate outwards; the extremes are known to be feasible. */
                for (int32_t step = 0; step <= kmax - kmin && !found; step++) {
                    for (int side = 0; side < 2 && !found; side++) {
                        int32_t k = side == 0 ? k0 - step : k0 + step;
                        if (step == 0 && side == 1) continue;
                        if (k < kmin || k > kmax) continue;
                        rc = solve_cover(&cp, OBJ_COST, k, k, x, &found, &optimal, err);
                        if (rc != TSEG_OK) goto done;
                        if (found && k != want) {
                            out_selection->k_adjusted = 1;
                            tseg_report_log(rep, TSEG_LOG_WARN,
                                            "select: %d segments cannot be formed from the "
                                            "candidates (reachable %d..%d); using %d",
                                            (int)want, (int)kmin, (int)kmax, (int)k);
                        }
                    }
                }
            }
        }
    }
    if (found) {
        out_selection->is_optimal = optimal;
        if (!optimal)
            tseg_report_log(rep, TSEG_LOG_WARN,
                            "select: time limit (%.1f s) reached; using the best cover found",
                            params->time_limit);
        rc = fill_selection(&cp, x, out_selection, err);
        goto done;
    }
    if (fallback_ok) {
        tseg_report_log(rep, TSEG_LOG_WARN,
                        "select: no ILP solution within the limits; using the fallback cover "
                        "(%d segments)",
                        (int)n_fallback);
        memset(x, 0, (size_t)n_candidates);
        for (int32_t t = 0; t < n_fallback; t++) x[fallback[t]] = 1;
        out_selection->used_fallback = 1;
        rc = fill_selection(&cp, x, out_selection, err);
        goto done;
    }
    rc = tseg_error_set(err, TSEG_INFEASIBLE,
                        "select: the %d candidates cannot cover the %d patches exactly once",
                        (int)n_candidates, (int)n_patches);
done:
    tseg_free(cost);
    tseg_free(x);
    tseg_free(scratch);
    if (rc != TSEG_OK) tseg_selection_free(out_selection);
    return rc;
}
