/* Tests segment/select.c: the exact-cover ILP of Eq. 2-6 on toy patch sets. */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Toy: 4 patches on a chain 0-1-2-3. */
static const int32_t toy_start[] = {0, 1, 2, 3, 4, 6, 8, 10, 14};
static const int32_t toy_patches[] = {0, 1, 2, 3, 0, 1, 2, 3, 1, 2, 0, 1, 2, 3};
/* candidates: {0} {1} {2} {3} {0,1} {2,3} {1,2} {0,1,2,3} */
static const double toy_energy[] = {0.45, 0.45, 0.45, 0.45, 0.1, 0.1, 0.05, 0.2};
enum { TOY_N = 8 };

static int same_set(const tseg_selection *s, const int32_t *want, int n)
{
    if (s->n_selected != n) return 0;
    for (int i = 0; i < n; i++)
        if (s->selected[i] != want[i]) return 0;
    return 1;
}

static void toy_params(tseg_select_params *p)
{
    tseg_select_params_init(p);
    p->alpha = 0.5;
    p->error_weight = 1.0;
}

static void test_best_partition(void)
{
    tseg_select_params p;
    toy_params(&p);
    tseg_selection s;
    tseg_error err;
    CHECK_EQ(tseg_select_solve(4, TOY_N, toy_start, toy_patches, toy_energy, NULL, 0, &p, NULL,
                               &s, &err),
             TSEG_OK);
    /* costs E - 0.5: {0,1}+{2,3} = -0.8 beats {0}{1,2}{3} = -0.55 and the whole = -0.3. */
    const int32_t want[] = {4, 5};
    CHECK(same_set(&s, want, 2));
    CHECK_NEAR(s.objective, -0.8, 1e-9);
    CHECK(s.is_optimal);
    CHECK(!s.used_fallback && !s.k_adjusted);
    tseg_selection_free(&s);
    /* A large alpha rewards many segments: the four singles. */
    p.alpha = 5.0;
    CHECK_EQ(tseg_select_solve(4, TOY_N, toy_start, toy_patches, toy_energy, NULL, 0, &p, NULL,
                               &s, NULL),
             TSEG_OK);
    const int32_t singles[] = {0, 1, 2, 3};
    CHECK(same_set(&s, singles, 4));
    tseg_selection_free(&s);
    /* alpha 0: the fewest, cheapest: the whole chain (0.2). */
    p.alpha = 0.0;
    CHECK_EQ(tseg_select_solve(4, TOY_N, toy_start, toy_patches, toy_energy, NULL, 0, &p, NULL,
                               &s, NULL),
             TSEG_OK);
    const int32_t whole[] = {7};
    CHECK(same_set(&s, whole, 1));
    tseg_selection_free(&s);
}

static void test_fixed_k(void)
{
    tseg_select_params p;
    toy_params(&p);
    tseg_selection s;
    p.fixed_k = 1;
    CHECK_EQ(tseg_select_solve(4, TOY_N, toy_start, toy_patches, toy_energy, NULL, 0, &p, NULL,
                               &s, NULL),
             TSEG_OK);
    const int32_t whole[] = {7};
    CHECK(same_set(&s, whole, 1));
    CHECK_EQ(s.k_min, 1);
    CHECK_EQ(s.k_max, 4);
    tseg_selection_free(&s);
    /* k = 3: {0}{1,2}{3} = 0.95 beats {0,1}{2}{3} = 1.0 */
    p.fixed_k = 3;
    CHECK_EQ(tseg_select_solve(4, TOY_N, toy_start, toy_patches, toy_energy, NULL, 0, &p, NULL,
                               &s, NULL),
             TSEG_OK);
    const int32_t three[] = {0, 3, 6};
    CHECK(same_set(&s, three, 3));
    CHECK(!s.k_adjusted);
    CHECK_NEAR(s.objective, 0.95, 1e-9);
    tseg_selection_free(&s);
    /* k = 6 cannot be reached (4 patches): nearest feasible 4, flagged. */
    p.fixed_k = 6;
    CHECK_EQ(tseg_select_solve(4, TOY_N, toy_start, toy_patches, toy_energy, NULL, 0, &p, NULL,
                               &s, NULL),
             TSEG_OK);
    CHECK_EQ(s.n_selected, 4);
    CHECK(s.k_adjusted);
    tseg_selection_free(&s);
}

/* Reachable counts with a gap: {0,1,2} or the singles: k = 2 is unreachable. */
static void test_k_gap(void)
{
    const int32_t start[] = {0, 3, 4, 5, 6};
    const int32_t patches[] = {0, 1, 2, 0, 1, 2};
    const double energy[] = {0.3, 0.1, 0.1, 0.1};
    tseg_select_params p;
    toy_params(&p);
    p.fixed_k = 2;
    tseg_selection s;
    CHECK_EQ(tseg_select_solve(3, 4, start, patches, energy, NULL, 0, &p, NULL, &s, NULL),
             TSEG_OK);
    CHECK(s.n_selected == 1 || s.n_selected == 3);
    CHECK(s.k_adjusted);
    CHECK_EQ(s.k_min, 1);
    CHECK_EQ(s.k_max, 3);
    tseg_selection_free(&s);
}

static void test_infeasible_and_invalid(void)
{
    /* patch 3 covered by nothing */
    const int32_t start[] = {0, 2, 3};
    const int32_t patches[] = {0, 1, 2};
    const double energy[] = {0.1, 0.1};
    tseg_select_params p;
    toy_params(&p);
    tseg_selection s;
    tseg_error err;
    tseg_error_clear(&err);
    CHECK_EQ(tseg_select_solve(4, 2, start, patches, energy, NULL, 0, &p, NULL, &s, &err),
             TSEG_INFEASIBLE);
    CHECK(strstr(err.msg, "cover") != NULL);
    CHECK(s.selected == NULL);
    /* an invalid fallback (not a cover) is ignored */
    const int32_t fb[] = {0};
    CHECK_EQ(tseg_select_solve(4, 2, start, patches, energy, fb, 1, &p, NULL, &s, &err),
             TSEG_INFEASIBLE);
    /* duplicate patch inside a candidate, out-of-range patch, NaN energy */
    const int32_t dup_start[] = {0, 2};
    const int32_t dup[] = {0, 0};
    CHECK_EQ(tseg_select_solve(1, 1, dup_start, dup, energy, NULL, 0, &p, NULL, &s, &err),
             TSEG_INVAL);
    const int32_t oor[] = {0, 5};
    CHECK_EQ(tseg_select_solve(2, 1, dup_start, oor, energy, NULL, 0, &p, NULL, &s, &err),
             TSEG_INVAL);
    const double nan_energy[] = {NAN};
    const int32_t one[] = {0, 1};
    CHECK_EQ(tseg_select_solve(2, 1, dup_start, one, nan_energy, NULL, 0, &p, NULL, &s, &err),
             TSEG_NUMERIC);
    CHECK_EQ(tseg_select_solve(0, 0, dup_start, one, energy, NULL, 0, &p, NULL, &s, &err),
             TSEG_INVAL);
}

/* A time limit so small that GLPK cannot even start is still answered with the fallback. */
static void test_fallback(void)
{
    tseg_select_params p;
    toy_params(&p);
    tseg_selection s;
    const int32_t fb[] = {7};
    p.time_limit = 0.0; /* 1 ms: the toy solves anyway; either answer is a valid cover */
    CHECK_EQ(tseg_select_solve(4, TOY_N, toy_start, toy_patches, toy_energy, fb, 1, &p, NULL, &s,
                               NULL),
             TSEG_OK);
    CHECK(s.n_selected >= 1);
    int covered[4] = {0};
    for (int t = 0; t < s.n_selected; t++)
        for (int32_t q = toy_start[s.selected[t]]; q < toy_start[s.selected[t] + 1]; q++)
            covered[toy_patches[q]]++;
    for (int i = 0; i < 4; i++) CHECK_EQ(covered[i], 1);
    tseg_selection_free(&s);
}

/* Property: random intervals on a chain of patches; the ILP optimum equals the dynamic
   programme over interval partitions, with and without a fixed k. */
static void test_random_chains(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 77);
    for (int trial = 0; trial < 15; trial++) {
        int m = 20 + (int)tseg_rng_below(&rng, 20);
        int n_max = m + 150;
        int32_t *start = malloc(sizeof(int32_t) * (size_t)(n_max + 1));
        int32_t *patches = malloc(sizeof(int32_t) * (size_t)n_max * (size_t)m);
        double *energy = malloc(sizeof(double) * (size_t)n_max);
        int *lo = malloc(sizeof(int) * (size_t)n_max), *hi = malloc(sizeof(int) * (size_t)n_max);
        int n = 0, t = 0;
        start[0] = 0;
        for (int i = 0; i < m; i++) { /* singles guarantee a cover */
            lo[n] = hi[n] = i;
            patches[t++] = i;
            energy[n] = 0.3 + 0.5 * tseg_rng_uniform(&rng);
            start[++n] = t;
        }
        while (n < n_max) {
            int a = (int)tseg_rng_below(&rng, (uint64_t)m);
            int len = 2 + (int)tseg_rng_below(&rng, 8);
            int b = a + len - 1;
            if (b >= m) continue;
            lo[n] = a;
            hi[n] = b;
            for (int q = b; q >= a; q--) patches[t++] = q; /* any order inside */
            energy[n] = 0.8 * tseg_rng_uniform(&rng);
            start[++n] = t;
        }
        tseg_select_params p;
        toy_params(&p);
        p.alpha = 0.4;
        int fixed = trial % 3 == 0 ? 0 : 3 + (int)tseg_rng_below(&rng, 6);
        p.fixed_k = fixed;
        /* DP: best[i][k] = min cost covering patches 0..i-1 with k segments */
        enum { MAXM = 40, MAXK = 41 };
        static double best[MAXM + 1][MAXK];
        for (int i = 0; i <= m; i++)
            for (int k = 0; k <= m; k++) best[i][k] = INFINITY;
        best[0][0] = 0;
        for (int i = 1; i <= m; i++)
            for (int c = 0; c < n; c++) {
                if (hi[c] != i - 1) continue;
                double cost = energy[c] - (fixed ? 0 : p.alpha);
                for (int k = 1; k <= m; k++)
                    if (best[lo[c]][k - 1] + cost < best[i][k])
                        best[i][k] = best[lo[c]][k - 1] + cost;
            }
        /* With k fixed but unreachable, the nearest reachable k is used (lower side first). */
        int k_expect = 0;
        for (int step = 0; fixed && step <= m && !k_expect; step++) {
            if (fixed - step >= 1 && isfinite(best[m][fixed - step])) k_expect = fixed - step;
            else if (fixed + step <= m && isfinite(best[m][fixed + step])) k_expect = fixed + step;
        }
        double opt = INFINITY;
        for (int k = 1; k <= m; k++)
            if (!fixed || k == k_expect)
                if (best[m][k] < opt) opt = best[m][k];
        tseg_selection s;
        CHECK_EQ(tseg_select_solve(m, n, start, patches, energy, NULL, 0, &p, NULL, &s, NULL),
                 TSEG_OK);
        CHECK_NEAR(s.objective, opt, 1e-7);
        if (fixed) {
            CHECK_EQ(s.n_selected, k_expect);
            CHECK_EQ(s.k_adjusted, k_expect != fixed);
        }
        tseg_selection_free(&s);
        free(start);
        free(patches);
        free(energy);
        free(lo);
        free(hi);
    }
}

int main(void)
{
    RUN(test_best_partition);
    RUN(test_fixed_k);
    RUN(test_k_gap);
    RUN(test_infeasible_and_invalid);
    RUN(test_fallback);
    RUN(test_random_chains);
    return check_report();
}
