/* Tests segment/label.c: unary costs from the top-2 weights and the labeling ILP (Eq. 7-8). */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void test_unary_from_codes(void)
{
    tseg_label_params p;
    tseg_label_params_init(&p);
    /* columns 0..5 with labels; column 4 is unlabeled */
    const int32_t column_labels[] = {0, 1, 2, 1, -1, 3};
    int32_t idx0[] = {4, 2, 0, 5};
    double w0[] = {0.9, 0.6, 0.2, 0.1}; /* unlabeled top weight is skipped: top2 = 2 (0.6), 0 */
    int32_t idx1[] = {1, 3};
    double w1[] = {0.5, 0.4}; /* both label 1 */
    int32_t idx2[] = {5};
    double w2[] = {0.3};
    int32_t idx3[] = {4};
    double w3[] = {0.7}; /* only unlabeled */
    tseg_sparse_code codes[4];
    memset(codes, 0, sizeof codes);
    codes[0].n_nonzero = 4, codes[0].indices = idx0, codes[0].weights = w0;
    codes[1].n_nonzero = 2, codes[1].indices = idx1, codes[1].weights = w1;
    codes[2].n_nonzero = 1, codes[2].indices = idx2, codes[2].weights = w2;
    codes[3].n_nonzero = 1, codes[3].indices = idx3, codes[3].weights = w3;
    double unary[4 * 4];
    CHECK_EQ(tseg_label_unary_from_codes(codes, 4, column_labels, 4, unary), 1);
    /* segment 0: label 2 (weight 0.6) is cheaper than label 0 (0.2) */
    CHECK_NEAR(unary[0 * 4 + 2], 0.2 / 0.8, 1e-12);
    CHECK_NEAR(unary[0 * 4 + 0], 0.6 / 0.8, 1e-12);
    CHECK(unary[0 * 4 + 2] < unary[0 * 4 + 0]);
    CHECK_NEAR(unary[0 * 4 + 1], 1e3, 0);
    CHECK_NEAR(unary[0 * 4 + 3], 1e3, 0);
    CHECK_NEAR(unary[1 * 4 + 1], 0.0, 0);
    CHECK_NEAR(unary[1 * 4 + 0], 1e3, 0);
    CHECK_NEAR(unary[2 * 4 + 3], 0.0, 0);
    for (int l = 0; l < 4; l++) CHECK_NEAR(unary[3 * 4 + l], 1e3, 0);
}

/* Torso - upper arm - lower arm chain; the middle segment's top weight says "upper leg" but a
   lower arm never touches an upper leg in the database, so context picks "upper arm". */
static void test_context_fixes_confusion(void)
{
    enum { TORSO, UPPERARM, LOWERARM, UPPERLEG, NL };
    tseg_label_params p;
    tseg_label_params_init(&p);
    double unary[3 * NL];
    for (int i = 0; i < 3 * NL; i++) unary[i] = TSEG_LABEL_OTHER_COST;
    unary[0 * NL + TORSO] = 0.0;
    unary[1 * NL + UPPERLEG] = 0.4; /* larger weight 0.6 -> cost 0.4 */
    unary[1 * NL + UPPERARM] = 0.6;
    unary[2 * NL + LOWERARM] = 0.1;
    unary[2 * NL + TORSO] = 0.9;
    uint8_t compat[NL * NL] = {0};
    const int pairs[][2] = {{TORSO, UPPERARM}, {UPPERARM, LOWERARM}, {TORSO, UPPERLEG}};
    for (int l = 0; l < NL; l++) compat[l * NL + l] = 1;
    for (int t = 0; t < 3; t++) {
        compat[pairs[t][0] * NL + pairs[t][1]] = 1;
        compat[pairs[t][1] * NL + pairs[t][0]] = 1;
    }
    const int32_t edges[] = {0, 1, 1, 2};
    int32_t labels[3];
    double energy = -1;
    tseg_error err;
    CHECK_EQ(tseg_label_solve(3, NL, unary, 2, edges, compat, &p, NULL, labels, &energy, &err),
             TSEG_OK);
    CHECK_EQ(labels[0], TORSO);
    CHECK_EQ(labels[1], UPPERARM);
    CHECK_EQ(labels[2], LOWERARM);
    CHECK_NEAR(energy, 0.7, 1e-9);
    /* Without the adjacency knowledge, the top weight wins. */
    CHECK_EQ(tseg_label_solve(3, NL, unary, 2, edges, NULL, &p, NULL, labels, &energy, &err),
             TSEG_OK);
    CHECK_EQ(labels[1], UPPERLEG);
    CHECK_NEAR(energy, 0.5, 1e-9);
    /* Degenerate inputs. */
    CHECK_EQ(tseg_label_solve(0, NL, unary, 0, NULL, NULL, &p, NULL, labels, &energy, &err),
             TSEG_OK);
    const int32_t bad_edges[] = {0, 7};
    CHECK_EQ(tseg_label_solve(3, NL, unary, 1, bad_edges, NULL, &p, NULL, labels, NULL, &err),
             TSEG_INVAL);
}

static double energy_of(int n, int m, const double *unary, int n_edges, const int32_t *edges,
                        const uint8_t *compat, double penalty, const int32_t *labels)
{
    double e = 0;
    for (int i = 0; i < n; i++) e += unary[i * m + labels[i]];
    for (int t = 0; t < n_edges; t++) {
        int p = labels[edges[2 * t]], q = labels[edges[2 * t + 1]];
        if (p != q && !compat[p * m + q]) e += penalty;
    }
    return e;
}

/* Property: on random small problems the ILP reaches the exhaustive minimum. */
static void test_matches_brute_force(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 123);
    tseg_label_params p;
    tseg_label_params_init(&p);
    for (int trial = 0; trial < 40; trial++) {
        int n = 2 + (int)tseg_rng_below(&rng, 5); /* up to 6 segments */
        int m = 2 + (int)tseg_rng_below(&rng, 3); /* up to 4 labels */
        double unary[6 * 4];
        for (int i = 0; i < n * m; i++)
            unary[i] = tseg_rng_uniform(&rng) < 0.5 ? TSEG_LABEL_OTHER_COST
                                                    : tseg_rng_uniform(&rng);
        /* a random mix of small penalties makes the pairwise term matter */
        p.nonadjacent_penalty = trial % 2 ? 10.0 : 0.3;
        uint8_t compat[16];
        for (int a = 0; a < m; a++)
            for (int b = 0; b <= a; b++) {
                uint8_t c = a == b || tseg_rng_uniform(&rng) < 0.5;
                compat[a * m + b] = compat[b * m + a] = c;
            }
        int32_t edges[2 * 15];
        int n_edges = 0;
        for (int a = 0; a < n; a++)
            for (int b = a + 1; b < n; b++)
                if (tseg_rng_uniform(&rng) < 0.5) {
                    edges[2 * n_edges] = a;
                    edges[2 * n_edges + 1] = b;
                    n_edges++;
                }
        int32_t labels[6];
        double energy;
        CHECK_EQ(tseg_label_solve(n, m, unary, n_edges, edges, compat, &p, NULL, labels, &energy,
                                  NULL),
                 TSEG_OK);
        CHECK_NEAR(energy, energy_of(n, m, unary, n_edges, edges, compat,
                                     p.nonadjacent_penalty, labels),
                   1e-9);
        /* exhaustive */
        double best = INFINITY;
        int32_t cur[6];
        long total = 1;
        for (int i = 0; i < n; i++) total *= m;
        for (long code = 0; code < total; code++) {
            long c = code;
            for (int i = 0; i < n; i++) {
                cur[i] = (int32_t)(c % m);
                c /= m;
            }
            double e = energy_of(n, m, unary, n_edges, edges, compat, p.nonadjacent_penalty, cur);
            if (e < best) best = e;
        }
        CHECK_NEAR(energy, best, 1e-7);
    }
}

/* A human-sized problem (15 segments, 12 labels, chain + branches) is solved to a labeling no
   worse than the best unary labels (speed: `transeg bench label`, the ILP seconds). */
static void test_human_sized_problem(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 8);
    tseg_label_params p;
    tseg_label_params_init(&p);
    enum { N = 15, M = 12 };
    double unary[N * M];
    for (int i = 0; i < N; i++) {
        for (int l = 0; l < M; l++) unary[i * M + l] = TSEG_LABEL_OTHER_COST;
        int a = (int)tseg_rng_below(&rng, M), b = (int)tseg_rng_below(&rng, M);
        double u = tseg_rng_uniform(&rng);
        unary[i * M + a] = u;
        if (b != a) unary[i * M + b] = 1 - u;
    }
    uint8_t compat[M * M];
    for (int a = 0; a < M; a++)
        for (int b = 0; b <= a; b++) {
            uint8_t c = a == b || tseg_rng_uniform(&rng) < 0.3;
            compat[a * M + b] = compat[b * M + a] = c;
        }
    int32_t edges[2 * 2 * N];
    int n_edges = 0;
    for (int i = 1; i < N; i++) {
        edges[2 * n_edges] = (int32_t)tseg_rng_below(&rng, (uint64_t)i);
        edges[2 * n_edges + 1] = i;
        n_edges++;
    }
    int32_t labels[N];
    double energy = 0;
    CHECK_EQ(tseg_label_solve(N, M, unary, n_edges, edges, compat, &p, NULL, labels, &energy,
                              NULL),
             TSEG_OK);
    /* the best unary labels, with their pairwise penalties, bound the optimum from above */
    double greedy = 0;
    int32_t best[N];
    for (int i = 0; i < N; i++) {
        best[i] = 0;
        for (int l = 1; l < M; l++)
            if (unary[i * M + l] < unary[i * M + best[i]]) best[i] = l;
        greedy += unary[i * M + best[i]];
        CHECK(labels[i] >= 0 && labels[i] < M);
        CHECK(unary[i * M + labels[i]] < TSEG_LABEL_OTHER_COST);
    }
    for (int t = 0; t < n_edges; t++)
        if (!compat[best[edges[2 * t]] * M + best[edges[2 * t + 1]]])
            greedy += p.nonadjacent_penalty;
    CHECK(energy <= greedy + 1e-9);
}

/* Property: with an arbitrary nonnegative cost table per segment pair (the form the
   relational term of the transfer takes), the ILP still reaches the exhaustive minimum. */
static void test_edge_costs_match_brute_force(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 321);
    tseg_label_params p;
    tseg_label_params_init(&p);
    for (int trial = 0; trial < 40; trial++) {
        int n = 2 + (int)tseg_rng_below(&rng, 4); /* up to 5 segments */
        int m = 2 + (int)tseg_rng_below(&rng, 3); /* up to 4 labels */
        double unary[5 * 4];
        for (int i = 0; i < n * m; i++)
            unary[i] = tseg_rng_uniform(&rng) < 0.3 ? TSEG_LABEL_OTHER_COST : tseg_rng_uniform(&rng);
        int32_t edges[2 * 10];
        double cost[10 * 16];
        int n_edges = 0;
        for (int a = 0; a < n; a++)
            for (int b = a + 1; b < n; b++) { /* every pair, as with the relational term */
                edges[2 * n_edges] = a;
                edges[2 * n_edges + 1] = b;
                for (int q = 0; q < m * m; q++)
                    cost[n_edges * m * m + q] =
                        tseg_rng_uniform(&rng) < 0.5 ? 0.0 : 2.0 * tseg_rng_uniform(&rng);
                n_edges++;
            }
        int32_t labels[5];
        double energy;
        CHECK_EQ(tseg_label_solve_costs(n, m, unary, n_edges, edges, cost, NULL, &p, NULL, labels,
                                        &energy, NULL),
                 TSEG_OK);
        double best = INFINITY, mine = 0;
        for (int i = 0; i < n; i++) mine += unary[i * m + labels[i]];
        for (int t = 0; t < n_edges; t++)
            mine += cost[t * m * m + labels[edges[2 * t]] * m + labels[edges[2 * t + 1]]];
        CHECK_NEAR(energy, mine, 1e-9);
        long total = 1;
        for (int i = 0; i < n; i++) total *= m;
        for (long code = 0; code < total; code++) {
            int32_t cur[5];
            long c = code;
            for (int i = 0; i < n; i++) {
                cur[i] = (int32_t)(c % m);
                c /= m;
            }
            double e = 0;
            for (int i = 0; i < n; i++) e += unary[i * m + cur[i]];
            for (int t = 0; t < n_edges; t++)
                e += cost[t * m * m + cur[edges[2 * t]] * m + cur[edges[2 * t + 1]]];
            if (e < best) best = e;
        }
        CHECK_NEAR(energy, best, 1e-7);
    }
    /* a negative or non-finite pairwise cost is refused */
    double unary[2 * 2] = {0, 1, 1, 0};
    int32_t edge[2] = {0, 1};
    double bad[4] = {0, -1, 0, 0};
    int32_t labels[2];
    tseg_error err;
    tseg_error_clear(&err);
    CHECK_EQ(tseg_label_solve_costs(2, 2, unary, 1, edge, bad, NULL, &p, NULL, labels, NULL, &err),
             TSEG_NUMERIC);
    bad[1] = NAN;
    CHECK_EQ(tseg_label_solve_costs(2, 2, unary, 1, edge, bad, NULL, &p, NULL, labels, NULL, &err),
             TSEG_NUMERIC);
    CHECK_EQ(tseg_label_solve_costs(2, 2, unary, 1, edge, NULL, NULL, &p, NULL, labels, NULL, &err),
             TSEG_INVAL);
}

/* The label counts (label.count_penalty): on random problems with random pairwise costs and
   count bounds, the term on or off, the ILP reaches the exhaustive minimum of unary +
   pairwise + count_penalty * sum_l max(0, n_l - U_l), and its energy says so. */
static void test_global_terms_match_brute_force(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 777);
    tseg_label_params p;
    tseg_label_params_init(&p);
    for (int trial = 0; trial < 60; trial++) {
        int n = 2 + (int)tseg_rng_below(&rng, 4);
        int m = 2 + (int)tseg_rng_below(&rng, 3);
        p.count_penalty = trial % 3 != 0 ? 0.2 + 2.0 * tseg_rng_uniform(&rng) : 0.0;
        double unary[5 * 4], count[4];
        for (int i = 0; i < n * m; i++)
            unary[i] = tseg_rng_uniform(&rng) < 0.3 ? TSEG_LABEL_OTHER_COST : tseg_rng_uniform(&rng);
        for (int l = 0; l < m; l++) count[l] = (double)tseg_rng_below(&rng, 3);
        int32_t edges[2 * 4];
        double cost[4 * 16];
        int n_edges = n - 1; /* a chain */
        for (int t = 0; t < n_edges; t++) {
            edges[2 * t] = t;
            edges[2 * t + 1] = t + 1;
            for (int q = 0; q < m * m; q++)
                cost[t * m * m + q] = tseg_rng_uniform(&rng) < 0.5 ? 0.0 : tseg_rng_uniform(&rng);
        }
        int32_t labels[5];
        double energy;
        CHECK_EQ(tseg_label_solve_costs(n, m, unary, n_edges, edges, cost, count, &p, NULL, labels,
                                        &energy, NULL),
                 TSEG_OK);
        double best = INFINITY, mine = 0;
        long total = 1;
        for (int i = 0; i < n; i++) total *= m;
        for (long code = -1; code < total; code++) {
            int32_t cur[5];
            long c = code;
            for (int i = 0; i < n; i++) {
                cur[i] = code < 0 ? labels[i] : (int32_t)(c % m);
                c /= m;
            }
            double e = 0, k[4] = {0, 0, 0, 0};
            for (int i = 0; i < n; i++) {
                e += unary[i * m + cur[i]];
                k[cur[i]] += 1;
            }
            for (int t = 0; t < n_edges; t++)
                e += cost[t * m * m + cur[edges[2 * t]] * m + cur[edges[2 * t + 1]]];
            for (int l = 0; l < m; l++)
                if (k[l] > count[l]) e += p.count_penalty * (k[l] - count[l]);
            if (code < 0)
                mine = e;
            else if (e < best)
                best = e;
        }
        CHECK_NEAR(energy, mine, 1e-9);
        CHECK_NEAR(energy, best, 1e-7);
    }
}

/* Five fingers whose top two labels overlap (the hand of PSB model 184): the unary alone
   calls three of them finger 1 or 3; with one of each label allowed (count_penalty) they are
   spread over the five labels. */
static void test_count_penalty_spreads_labels(void)
{
    enum { THUMB, F1, F2, F3, F4, NL };
    tseg_label_params p;
    tseg_label_params_init(&p);
    double unary[5 * NL];
    for (int i = 0; i < 5 * NL; i++) unary[i] = TSEG_LABEL_OTHER_COST;
    unary[0 * NL + F1] = 0.34, unary[0 * NL + F2] = 0.66;
    unary[1 * NL + F1] = 0.57, unary[1 * NL + F3] = 0.43;
    unary[2 * NL + F3] = 0.37, unary[2 * NL + F4] = 0.63;
    unary[3 * NL + F3] = 0.25, unary[3 * NL + F4] = 0.75;
    unary[4 * NL + THUMB] = 0.58, unary[4 * NL + F1] = 0.42;
    const double one[NL] = {1, 1, 1, 1, 1};
    int32_t labels[5];
    double energy;
    p.count_penalty = 0.0; /* the paper's Eq. 8 */
    CHECK_EQ(tseg_label_solve_costs(5, NL, unary, 0, NULL, NULL, one, &p, NULL, labels, &energy,
                                    NULL),
             TSEG_OK);
    CHECK_EQ(labels[0], F1); /* without the count term: best unary each */
    CHECK_EQ(labels[4], F1);
    p.count_penalty = 1.0;
    CHECK_EQ(tseg_label_solve_costs(5, NL, unary, 0, NULL, NULL, one, &p, NULL, labels, &energy,
                                    NULL),
             TSEG_OK);
    int used[NL] = {0};
    for (int i = 0; i < 5; i++) used[labels[i]]++;
    for (int l = 0; l < NL; l++) CHECK_EQ(used[l], 1);
    CHECK_NEAR(energy, 0.66 + 0.57 + 0.63 + 0.25 + 0.58, 1e-9);
}

int main(void)
{
    RUN(test_unary_from_codes);
    RUN(test_context_fixes_confusion);
    RUN(test_matches_brute_force);
    RUN(test_edge_costs_match_brute_force);
    RUN(test_global_terms_match_brute_force);
    RUN(test_count_penalty_spreads_labels);
    RUN(test_human_sized_problem);
    return check_report();
}
