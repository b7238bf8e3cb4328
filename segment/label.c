/*
 * label.c - semantic labels for the output segments: unary costs from the two largest L1
 * reconstruction weights (Eq. 7) and the linearized labeling ILP (Eq. 8), solved with GLPK.
 *
 * Unary costs (Eq. 7). The paper prints W^{l_j1} = beta_j1 / (beta_j1 + beta_j2) with beta_j1
 * the LARGEST weight, which would make the best-matching database segment's label the more
 * expensive one, contradicting the text ("we prefer the label ... selected through segments
 * corresponding its top 2 reconstruction weights" and the Fig. 3 example where the top
 * weight's label wins unless context forbids it). We implement the evident intent: the label
 * of the larger weight costs beta_j2 / (beta_j1 + beta_j2) <= 1/2, the other
 * beta_j1 / (beta_j1 + beta_j2) >= 1/2; both labels equal -> cost 0; all other labels 1e3.
 * Only columns carrying a label count (unlabeled database segments are skipped when ranking).
 *
 * Pairwise costs. W_ij^pq = nonadjacent_penalty for adjacent output segments i, j whose
 * labels p, q never touch in any labeled database shape other than the query itself, else 0.
 * The paper's value is garbled ("1e_i"); the default 1 is the largest possible unary
 * difference between the two top labels, so one violation outweighs any weight ranking but
 * stays far below the 1e3 of a label outside the top two: context chooses between the two
 * candidates but never invents a third label. The transfer adds its own pair costs
 * (label_terms.c) through tseg_label_solve_costs' per-pair cost table, and the label counts
 * as a global term: each segment beyond U_l carrying label l pays count_penalty (a linear
 * row with a continuous slack per label).
 *
 * Linearization (Eq. 8). The paper introduces z_ij^pq with z <= x_i^p, z <= x_j^q and
 * sum_pq z = 1. We use the equivalent marginalization constraints sum_q z_ij^pq = x_i^p and
 * sum_p z_ij^pq = x_j^q (which imply the paper's): with binary x they force z_ij^pq =
 * x_i^p x_j^q exactly, so z can be continuous in [0, 1], and the LP relaxation is the local
 * marginal polytope, much tighter than the paper's (fewer branch-and-bound nodes).
 * Labels that are in no segment's top two are dropped from the ILP when that is provably
 * exact (the largest pairwise cost a segment can save < 1e3 - 1: such a label can never
 * lower E_L), and while that holds the x of a label costing 1e3 is fixed to 0, which keeps
 * the problem small when every segment pair carries costs.
 *
 * References: method paper Sec. 4.3, Eq. 7-8; Kalogerakis, Hertzmann, Singh 2010 (labels).
 */
#include "ilp_int.h"
#include "segment_int.h"

#include <math.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

int32_t tseg_label_unary_from_codes(const tseg_sparse_code *codes, int32_t n_segments,
                                    const int32_t *column_labels, int32_t n_labels,
                                    double *out_unary)
{
    int32_t n_unlabeled = 0;
    for (int32_t i = 0; i < n_segments; i++) {
        double *w = out_unary + (size_t)i * (size_t)n_labels;
        for (int32_t l = 0; l < n_labels; l++) w[l] = TSEG_LABEL_OTHER_COST;
        /* The two largest labeled weights. */
        int32_t l1 = -1, l2 = -1;
        double b1 = 0, b2 = 0;
        const tseg_sparse_code *c = &codes[i];
        for (int32_t e = 0; e < c->n_nonzero; e++) {
            int32_t lab = column_labels[c->indices[e]];
            double b = fabs(c->weights[e]);
            if (lab < 0 || lab >= n_labels || !(b > 0)) continue;
            if (b > b1) {
                l2 = l1;
                b2 = b1;
                l1 = lab;
                b1 = b;
            } else if (b > b2) {
                l2 = lab;
                b2 = b;
            }
        }
        if (l1 < 0) {
            n_unlabeled++;
            continue;
        }
        if (l2 < 0 || l2 == l1) {
            w[l1] = 0.0;
            continue;
        }
        w[l1] = b2 / (b1 + b2);
        w[l2] = b1 / (b1 + b2);
    }
    return n_unlabeled;
}

/* --------------------------------------------------------------- the ILP */

static double pair_cost(const uint8_t *compatible, int32_t n_labels, int32_t p, int32_t q,
                        double penalty)
{
    if (p == q) return 0.0;
    if (!compatible) return 0.0;
    return compatible[(size_t)p * (size_t)n_labels + (size_t)q] ? 0.0 : penalty;
}

/* The count term's inputs; weight 0 = no such term. */
typedef struct count_term {
    double weight;              /* count_penalty */
    const double *label_count;  /* [n_labels] */
} count_term;

static double labeling_energy(int32_t n_segments, int32_t n_labels, const double *unary,
                              int32_t n_edges, const int32_t *edges, const double *edge_cost,
                              const count_term *g, const int32_t *labels)
{
    double e = 0;
    if (g->weight > 0) {
        for (int32_t l = 0; l < n_labels; l++) {
            double n = 0;
            for (int32_t i = 0; i < n_segments; i++) n += labels[i] == l;
            if (n > g->label_count[l]) e += g->weight * (n - g->label_count[l]);
        }
    }
    for (int32_t i = 0; i < n_segments; i++) e += unary[(size_t)i * (size_t)n_labels + (size_t)labels[i]];
    for (int32_t t = 0; t < n_edges; t++)
        e += edge_cost[((size_t)t * (size_t)n_labels + (size_t)labels[edges[2 * t]]) *
                           (size_t)n_labels +
                       (size_t)labels[edges[2 * t + 1]]];
    return e;
}

/* The problem in the labels kept (use [m], ILP label index -> label). */
typedef struct label_ilp {
    int32_t n_segments, m, n_labels, n_edges;
    const int32_t *use;
    const double *unary;
    const int32_t *edges;
    const double *edge_cost;
    const count_term *count;
    int fix_expensive; /* x of a label costing TSEG_LABEL_OTHER_COST is fixed to 0 */
} label_ilp;

static int is_expensive(const label_ilp *p, int32_t i, int32_t a)
{
    return p->fix_expensive &&
           p->unary[(size_t)i * (size_t)p->n_labels + (size_t)p->use[a]] >= TSEG_LABEL_OTHER_COST;
}

/*
 * The columns and matrix entries of the ILP. Variables: x_i^a (binary) for a < m, columns
 * 1 + i*m + a; then z_t^{ab} (continuous), columns 1 + n*m + t*m*m + a*m + b; with the count
 * term c_a (continuous, >= 0) after them. Rows: one label per segment, then per pair the 2m
 * marginalization rows, then (count term) one row per label: sum_i x_i^a - c_a <= U_a.
 * Returns the number of matrix entries written to ia/ja/ar (1-based).
 */
static size_t build_label_ilp(glp_prob *lp, const label_ilp *p, int *ia, int *ja, double *ar)
{
    int32_t n_segments = p->n_segments, m = p->m, n_edges = p->n_edges;
    size_t n_x = (size_t)n_segments * (size_t)m;
    size_t n_z = (size_t)n_edges * (size_t)m * (size_t)m;
    int with_count = p->count->weight > 0;
    int n_pair_rows = (int)((size_t)n_segments + (size_t)n_edges * 2u * (size_t)m);
    int n_rows = n_pair_rows + (with_count ? (int)m : 0);
    glp_set_obj_dir(lp, GLP_MIN);
    glp_add_rows(lp, n_rows);
    for (int r = 1; r <= n_rows; r++) {
        if (r > n_pair_rows) {
            glp_set_row_bnds(lp, r, GLP_UP, 0.0, p->count->label_count[p->use[r - n_pair_rows - 1]]);
            continue;
        }
        double rhs = r <= n_segments ? 1.0 : 0.0;
        glp_set_row_bnds(lp, r, GLP_FX, rhs, rhs);
    }
    glp_add_cols(lp, (int)(n_x + n_z) + (with_count ? (int)m : 0));
    size_t e = 0;
    for (int32_t i = 0; i < n_segments; i++)
        for (int32_t a = 0; a < m; a++) {
            int col = (int)((size_t)i * (size_t)m + (size_t)a) + 1;
            glp_set_col_kind(lp, col, GLP_BV);
            glp_set_obj_coef(lp, col, p->unary[(size_t)i * (size_t)p->n_labels + (size_t)p->use[a]]);
            if (is_expensive(p, i, a)) glp_set_col_bnds(lp, col, GLP_FX, 0.0, 0.0);
            e++;
            ia[e] = (int)i + 1;
            ja[e] = col;
            ar[e] = 1.0;
            if (with_count) {
                e++;
                ia[e] = n_pair_rows + (int)a + 1;
                ja[e] = col;
                ar[e] = 1.0;
            }
        }
    for (int32_t a = 0; with_count && a < m; a++) {
        int col = (int)(n_x + n_z) + (int)a + 1;
        glp_set_col_bnds(lp, col, GLP_LO, 0.0, 0.0);
        glp_set_obj_coef(lp, col, p->count->weight);
        e++;
        ia[e] = n_pair_rows + (int)a + 1;
        ja[e] = col;
        ar[e] = -1.0;
    }
    for (int32_t t = 0; t < n_edges; t++) {
        int32_t si = p->edges[2 * t], sj = p->edges[2 * t + 1];
        int row_i = n_segments + (int)((size_t)t * 2u * (size_t)m) + 1; /* rows of x_i^a */
        int row_j = row_i + (int)m;                                   /* rows of x_j^b */
        for (int32_t a = 0; a < m; a++) {
            /* sum_b z^{ab} - x_i^a = 0 and sum_a z^{ab} - x_j^b = 0 */
            e++;
            ia[e] = row_i + (int)a;
            ja[e] = (int)((size_t)si * (size_t)m + (size_t)a) + 1;
            ar[e] = -1.0;
            e++;
            ia[e] = row_j + (int)a;
            ja[e] = (int)((size_t)sj * (size_t)m + (size_t)a) + 1;
            ar[e] = -1.0;
        }
        for (int32_t a = 0; a < m; a++)
            for (int32_t b = 0; b < m; b++) {
                int col = (int)(n_x + (size_t)t * (size_t)m * (size_t)m + (size_t)a * (size_t)m +
                                (size_t)b) + 1;
                if (is_expensive(p, si, a) || is_expensive(p, sj, b))
                    glp_set_col_bnds(lp, col, GLP_FX, 0.0, 0.0);
                else
                    glp_set_col_bnds(lp, col, GLP_DB, 0.0, 1.0);
                glp_set_obj_coef(lp, col,
                                 p->edge_cost[((size_t)t * (size_t)p->n_labels + (size_t)p->use[a]) *
                                                  (size_t)p->n_labels +
                                              (size_t)p->use[b]]);
                e++;
                ia[e] = row_i + (int)a;
                ja[e] = col;
                ar[e] = 1.0;
                e++;
                ia[e] = row_j + (int)b;
                ja[e] = col;
                ar[e] = 1.0;
            }
    }
    return e;
}

/* Solve under the GLPK guard. Returns 1 with labels (indices into use, written as labels)
   when GLPK found a solution, 0 when it did not, -1 on a GLPK internal error. *out_optimal
   tells whether it was proven optimal. */
static int run_label_ilp(const label_ilp *p, double time_limit, int *ia, int *ja, double *ar,
                         int32_t *out_labels, int *out_optimal)
{
    tseg_ilp_guard guard;
    glp_prob *volatile lp = NULL;
    *out_optimal = 0;
    if (setjmp(guard.jump)) {
        /* GLPK hit an internal error: its (thread-local) environment is unusable. */
        tseg_ilp_abandon();
        return -1;
    }
    tseg_ilp_begin(&guard);
    lp = glp_create_prob();
    size_t e = build_label_ilp(lp, p, ia, ja, ar);
    glp_load_matrix(lp, (int)e, ia, ja, ar);
    glp_iocp iocp;
    tseg_ilp_options(&iocp, time_limit);
    int ret = glp_intopt(lp, &iocp);
    int status = glp_mip_status(lp);
    int found = (ret == 0 || ret == GLP_ETMLIM) && (status == GLP_OPT || status == GLP_FEAS);
    if (found) {
        *out_optimal = status == GLP_OPT;
        for (int32_t i = 0; i < p->n_segments; i++) {
            int32_t best = -1;
            double best_val = 0.5;
            for (int32_t a = 0; a < p->m; a++) {
                double v = glp_mip_col_val(lp, (int)((size_t)i * (size_t)p->m + (size_t)a) + 1);
                if (v > best_val) {
                    best_val = v;
                    best = a;
                }
            }
            if (best >= 0) out_labels[i] = p->use[best];
        }
    }
    glp_delete_prob(lp);
    tseg_ilp_end();
    return found;
}

static tseg_status check_label_inputs(int32_t n_segments, int32_t n_labels, const double *unary,
                                      int32_t n_edges, const int32_t *edges,
                                      const double *edge_cost, const double *label_count,
                                      const tseg_label_params *params, const int32_t *out_labels,
                                      tseg_error *err)
{
    if (n_segments < 0 || n_labels < 1 || !unary || n_edges < 0 ||
        (n_edges > 0 && (!edges || !edge_cost)) || !params || !out_labels)
        return tseg_error_set(err, TSEG_INVAL, "label: bad arguments (%d segments, %d labels)",
                              (int)n_segments, (int)n_labels);
    for (int32_t t = 0; t < 2 * n_edges; t++)
        if (edges[t] < 0 || edges[t] >= n_segments)
            return tseg_error_set(err, TSEG_INVAL, "label: edge %d names segment %d of %d",
                                  (int)(t / 2), (int)edges[t], (int)n_segments);
    for (size_t t = 0; t < (size_t)n_segments * (size_t)n_labels; t++)
        if (!isfinite(unary[t]))
            return tseg_error_set(err, TSEG_NUMERIC, "label: unary cost %zu is not finite", t);
    for (size_t q = 0; q < (size_t)n_edges * (size_t)n_labels * (size_t)n_labels; q++)
        if (!isfinite(edge_cost[q]) || edge_cost[q] < 0)
            return tseg_error_set(err, TSEG_NUMERIC,
                                  "label: pairwise cost %zu of edge %d is %g (need finite, >= 0)",
                                  q % ((size_t)n_labels * (size_t)n_labels),
                                  (int)(q / ((size_t)n_labels * (size_t)n_labels)), edge_cost[q]);
    if (params->count_penalty > 0 && label_count) {
        if (!isfinite(params->count_penalty))
            return tseg_error_set(err, TSEG_INVAL, "label: count_penalty %g is not finite",
                                  params->count_penalty);
        for (int32_t l = 0; l < n_labels; l++)
            if (!(label_count[l] >= 0) || !isfinite(label_count[l]))
                return tseg_error_set(err, TSEG_NUMERIC, "label: label %d has count bound %g",
                                      (int)l, label_count[l]);
    }
    return TSEG_OK;
}

/*
 * Which labels enter the ILP (use [*out_m]) and whether the expensive ones are fixed to 0: a
 * label outside every top two can never lower E_L when the largest pairwise cost a segment
 * can save (the sum over its pairs of the pair's largest cost, plus 2 count_penalty) is below
 * TSEG_LABEL_OTHER_COST - 1, and every segment has a label below it (one whose labels all
 * cost the same may take any label, a dropped one included, to save pairwise cost).
 */
static tseg_status choose_labels(int32_t n_segments, int32_t n_labels, const double *unary,
                                 int32_t n_edges, const int32_t *edges, const double *edge_cost,
                                 const count_term *count, int32_t *use, int32_t *out_m,
                                 int *out_prune)
{
    double *saving = tseg_calloc((size_t)n_segments, sizeof(double));
    if (!saving) return TSEG_NOMEM;
    for (int32_t t = 0; t < n_edges; t++) {
        const double *c = edge_cost + (size_t)t * (size_t)n_labels * (size_t)n_labels;
        double mx = 0;
        for (size_t q = 0; q < (size_t)n_labels * (size_t)n_labels; q++)
            if (c[q] > mx) mx = c[q];
        saving[edges[2 * t]] += mx;
        saving[edges[2 * t + 1]] += mx;
    }
    double max_saving = 0;
    for (int32_t i = 0; i < n_segments; i++) {
        saving[i] += 2.0 * count->weight; /* one excess less, at most, per label touched */
        if (saving[i] > max_saving) max_saving = saving[i];
    }
    tseg_free(saving);
    int prune = max_saving < TSEG_LABEL_OTHER_COST - 1.0;
    for (int32_t i = 0; i < n_segments && prune; i++) {
        int cheap = 0;
        for (int32_t l = 0; l < n_labels && !cheap; l++)
            cheap = unary[(size_t)i * (size_t)n_labels + (size_t)l] < TSEG_LABEL_OTHER_COST;
        prune = cheap;
    }
    int32_t m = 0;
    for (int32_t l = 0; l < n_labels; l++) {
        int keep = !prune;
        for (int32_t i = 0; i < n_segments && !keep; i++)
            if (unary[(size_t)i * (size_t)n_labels + (size_t)l] < TSEG_LABEL_OTHER_COST) keep = 1;
        if (keep) use[m++] = l;
    }
    if (m == 0) { /* no segment has a top-2 label: every label costs the same, keep all */
        for (int32_t l = 0; l < n_labels; l++) use[l] = l;
        m = n_labels;
    }
    *out_m = m;
    *out_prune = prune;
    return TSEG_OK;
}

tseg_status tseg_label_solve_costs(int32_t n_segments, int32_t n_labels, const double *unary,
                                   int32_t n_edges, const int32_t *edges,
                                   const double *edge_cost, const double *label_count,
                                   const tseg_label_params *params, const tseg_reporter *rep,
                                   int32_t *out_labels, double *out_energy, tseg_error *err)
{
    tseg_status rc = check_label_inputs(n_segments, n_labels, unary, n_edges, edges, edge_cost,
                                        label_count, params, out_labels, err);
    if (rc != TSEG_OK) return rc;
    if (n_segments == 0) {
        if (out_energy) *out_energy = 0;
        return TSEG_OK;
    }
    count_term count = {params->count_penalty > 0 && label_count ? params->count_penalty : 0.0,
                        label_count};
    int32_t *use = NULL; /* [n_labels] ILP label index -> label */
    int *ia = NULL, *ja = NULL;
    double *ar = NULL;
    /* Fallback labels first (best unary each): what we return if GLPK fails. */
    for (int32_t i = 0; i < n_segments; i++) {
        const double *w = unary + (size_t)i * (size_t)n_labels;
        int32_t best = 0;
        for (int32_t l = 1; l < n_labels; l++)
            if (w[l] < w[best]) best = l;
        out_labels[i] = best;
    }
    int32_t m = 0;
    int prune = 0;
    use = tseg_malloc_array((size_t)n_labels, sizeof(int32_t));
    if (!use || choose_labels(n_segments, n_labels, unary, n_edges, edges, edge_cost, &count,
                              use, &m, &prune) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "label: out of memory");
        goto done;
    }
    size_t n_vars = (size_t)n_segments * (size_t)m + (size_t)n_edges * (size_t)m * (size_t)m;
    size_t nnz = (size_t)n_segments * (size_t)m * (1u + (count.weight > 0 ? 1u : 0u)) +
                 (size_t)n_edges * (size_t)m * (2u * (size_t)m + 2u) +
                 (count.weight > 0 ? (size_t)m : 0u);
    if (n_vars > 100000000u) {
        rc = tseg_error_set(err, TSEG_INVAL, "label: problem too large (%zu variables)", n_vars);
        goto done;
    }
    ia = tseg_malloc_array(nnz + 1, sizeof(int));
    ja = tseg_malloc_array(nnz + 1, sizeof(int));
    ar = tseg_malloc_array(nnz + 1, sizeof(double));
    if (!ia || !ja || !ar) {
        rc = tseg_error_set(err, TSEG_NOMEM, "label: out of memory (%zu variables)", n_vars);
        goto done;
    }
    label_ilp problem = {n_segments, m,     n_labels, n_edges, use,
                         unary,      edges, edge_cost, &count, prune};
    int optimal = 0;
    int found = run_label_ilp(&problem, params->time_limit, ia, ja, ar, out_labels, &optimal);
    if (found < 0)
        tseg_report_log(rep, TSEG_LOG_WARN,
                        "label: GLPK reported an internal error; using the best unary labels");
    else if (found == 0)
        tseg_report_log(rep, TSEG_LOG_WARN,
                        "label: GLPK found no labeling in %.1f s; using the best unary labels",
                        params->time_limit);
    else if (!optimal)
        tseg_report_log(rep, TSEG_LOG_WARN,
                        "label: time limit (%.1f s) reached; labels may not be optimal",
                        params->time_limit);
done:
    if (rc == TSEG_OK && out_energy)
        *out_energy = labeling_energy(n_segments, n_labels, unary, n_edges, edges, edge_cost,
                                      &count, out_labels);
    tseg_free(use);
    tseg_free(ia);
    tseg_free(ja);
    tseg_free(ar);
    return rc;
}

tseg_status tseg_label_solve(int32_t n_segments, int32_t n_labels, const double *unary,
                             int32_t n_edges, const int32_t *edges, const uint8_t *compatible,
                             const tseg_label_params *params, const tseg_reporter *rep,
                             int32_t *out_labels, double *out_energy, tseg_error *err)
{
    if (n_labels < 1 || n_edges < 0 || !params ||
        (size_t)n_edges * (size_t)n_labels * (size_t)n_labels > 100000000u)
        return tseg_error_set(err, TSEG_INVAL, "label: bad arguments (%d labels, %d edges)",
                              (int)n_labels, (int)n_edges);
    size_t per = (size_t)n_labels * (size_t)n_labels;
    double *cost = tseg_malloc_array(n_edges > 0 ? (size_t)n_edges * per : 1, sizeof(double));
    if (!cost) return tseg_error_set(err, TSEG_NOMEM, "label: out of memory");
    for (int32_t t = 0; t < n_edges; t++)
        for (int32_t p = 0; p < n_labels; p++)
            for (int32_t q = 0; q < n_labels; q++)
                cost[(size_t)t * per + (size_t)p * (size_t)n_labels + (size_t)q] =
                    pair_cost(compatible, n_labels, p, q, params->nonadjacent_penalty);
    tseg_status rc = tseg_label_solve_costs(n_segments, n_labels, unary, n_edges, edges, cost,
                                            NULL, params, rep, out_labels, out_energy, err);
    tseg_free(cost);
    return rc;
}
