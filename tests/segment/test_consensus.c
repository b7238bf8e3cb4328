/* Tests segment/consensus.c: ensemble weights and expected-Rand selection costs on a toy. */
#include "check.h"
#include "tseg_oversegment.h"
#include "tseg_segment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Toy: 4 patches on a chain 0-1-2-3 with 3, 1, 2 and 4 faces (10 faces). */
enum { N_PATCHES = 4, N_FACES = 10, N_CAND = 8, N_SEGM = 5 };
static int32_t face_patch[N_FACES] = {0, 0, 0, 1, 2, 2, 3, 3, 3, 3};
static const double patch_faces[N_PATCHES] = {3, 1, 2, 4};
/* candidates: 0 {0} 1 {1} 2 {2} 3 {3} 4 {0,1} 5 {2,3} 6 {1,2} 7 {0,1,2,3} */
static int32_t seg_start[N_CAND + 1] = {0, 1, 2, 3, 4, 6, 8, 10, 14};
static int32_t seg_patches[14] = {0, 1, 2, 3, 0, 1, 2, 3, 1, 2, 0, 1, 2, 3};
/* segmentations: 0 whole, 1 {0,1}{2,3}, 2 {0}{1,2}{3}, 3 {0,1}{2,3} again, 4 singles */
static int32_t segm_start[N_SEGM + 1] = {0, 1, 3, 6, 8, 12};
static int32_t segm_segments[12] = {7, 4, 5, 0, 6, 3, 4, 5, 0, 1, 2, 3};

static void toy(tseg_patches *pt, tseg_candidates *cand)
{
    memset(pt, 0, sizeof *pt);
    memset(cand, 0, sizeof *cand);
    pt->n_faces = N_FACES;
    pt->n_patches = N_PATCHES;
    pt->face_patch = face_patch;
    cand->n_segments = N_CAND;
    cand->seg_start = seg_start;
    cand->seg_patches = seg_patches;
    cand->n_segmentations = N_SEGM;
    cand->segm_start = segm_start;
    cand->segm_segments = segm_segments;
}

/* Patch -> segment id of candidate list `cover` (n entries), -1 if uncovered. */
static void cover_labels(const int32_t *cover, int n, int32_t *out)
{
    for (int p = 0; p < N_PATCHES; p++) out[p] = -1;
    for (int t = 0; t < n; t++)
        for (int32_t a = seg_start[cover[t]]; a < seg_start[cover[t] + 1]; a++)
            out[seg_patches[a]] = t;
}

/* Expected disagreement (ordered face pairs, / N^2) of a cover with the weighted ensemble. */
static double brute_disagreement(const int32_t *cover, int n, const double *w)
{
    int32_t s[N_PATCHES], r[N_PATCHES];
    cover_labels(cover, n, s);
    double total = 0, w_sum = 0;
    for (int j = 0; j < N_SEGM; j++) {
        if (w[j] == 0) continue;
        cover_labels(segm_segments + segm_start[j], segm_start[j + 1] - segm_start[j], r);
        double d = 0;
        for (int p = 0; p < N_PATCHES; p++)
            for (int q = 0; q < N_PATCHES; q++)
                if ((s[p] == s[q]) != (r[p] == r[q])) d += patch_faces[p] * patch_faces[q];
        total += w[j] * d;
        w_sum += w[j];
    }
    return total / w_sum / (N_FACES * N_FACES);
}

static void test_costs_are_expected_rand(void)
{
    tseg_patches pt;
    tseg_candidates cand;
    toy(&pt, &cand);
    const double w[N_SEGM] = {0, 1, 0.5, 2, 0.25};
    double c[N_CAND];
    tseg_error err;
    CHECK_EQ(tseg_consensus_costs(&pt, &cand, w, 0.5, c, &err), TSEG_OK);
    /* The constant: E[sum_g m_g^2] / N^2 of the references. */
    double k = 0, w_sum = 0;
    for (int j = 0; j < N_SEGM; j++) {
        double m2 = 0;
        for (int32_t t = segm_start[j]; t < segm_start[j + 1]; t++) {
            double m = 0;
            for (int32_t a = seg_start[segm_segments[t]]; a < seg_start[segm_segments[t] + 1]; a++)
                m += patch_faces[seg_patches[a]];
            m2 += m * m;
        }
        k += w[j] * m2;
        w_sum += w[j];
    }
    k /= w_sum * N_FACES * N_FACES;
    /* Every exact cover of the chain by the candidates. */
    const int32_t covers[][4] = {{7}, {4, 5}, {0, 6, 3}, {0, 1, 5}, {4, 2, 3}, {0, 1, 2, 3}};
    const int sizes[] = {1, 2, 3, 3, 3, 4};
    double best = INFINITY;
    int best_cover = -1;
    for (int v = 0; v < 6; v++) {
        double sum = 0;
        for (int t = 0; t < sizes[v]; t++) sum += c[covers[v][t]];
        double d = brute_disagreement(covers[v], sizes[v], w);
        CHECK_NEAR(sum + k, d, 1e-12);
        if (d < best) best = d, best_cover = v;
    }
    /* Weight 3 of 3.75 on {0,1}{2,3}: the closest cover is that one, and the ILP finds it. */
    CHECK_EQ(best_cover, 1);
    tseg_select_params sp;
    tseg_select_params_init(&sp);
    sp.alpha = 0;
    sp.error_weight = 1;
    tseg_selection sel;
    CHECK_EQ(tseg_select_solve(N_PATCHES, N_CAND, seg_start, seg_patches, c, NULL, 0, &sp, NULL,
                               &sel, &err),
             TSEG_OK);
    CHECK_EQ(sel.n_selected, 2);
    if (sel.n_selected == 2) CHECK(sel.selected[0] == 4 && sel.selected[1] == 5);
    tseg_selection_free(&sel);
    /* A larger theta asks for more agreement before patches join: theta 0.95 splits the
       chain into singles ({0,1} shares only 3 / 3.75 = 0.8 of the weight). */
    CHECK_EQ(tseg_consensus_costs(&pt, &cand, w, 0.95, c, &err), TSEG_OK);
    CHECK_EQ(tseg_select_solve(N_PATCHES, N_CAND, seg_start, seg_patches, c, NULL, 0, &sp, NULL,
                               &sel, &err),
             TSEG_OK);
    CHECK_EQ(sel.n_selected, 4);
    tseg_selection_free(&sel);
}

static void test_weights(void)
{
    tseg_patches pt;
    tseg_candidates cand;
    toy(&pt, &cand);
    /* Errors per candidate; segmentation errors (face-weighted means):
       1: (4 * 0.1 + 6 * 0.2) / 10 = 0.16, 2: (3 * 0.3 + 3 * 0.1 + 4 * 0.3) / 10 = 0.24,
       3: 0.16, 4: (3 + 1 + 2 + 4) * 0.3 / 10 = 0.3. */
    const double errors[N_CAND] = {0.3, 0.3, 0.3, 0.3, 0.1, 0.2, 0.1, 0.05};
    double w[N_SEGM];
    tseg_error err;
    CHECK_EQ(tseg_consensus_weights(&pt, &cand, errors, 1.0, w, &err), TSEG_OK);
    double e[4] = {0.16, 0.24, 0.16, 0.3}, mean = 0.215, sd = 0;
    for (int j = 0; j < 4; j++) sd += (e[j] - mean) * (e[j] - mean) / 4;
    sd = sqrt(sd);
    CHECK_EQ(w[0], 0.0); /* the whole components: not in the ensemble */
    CHECK_NEAR(w[1], 1.0, 1e-12);
    CHECK_NEAR(w[3], 1.0, 1e-12);
    CHECK_NEAR(w[2], exp(-(0.24 - 0.16) / sd), 1e-12);
    CHECK_NEAR(w[4], exp(-(0.3 - 0.16) / sd), 1e-12);
    /* A lower temperature trusts the best-explained ones more. */
    double w_cold[N_SEGM];
    CHECK_EQ(tseg_consensus_weights(&pt, &cand, errors, 0.25, w_cold, &err), TSEG_OK);
    CHECK(w_cold[2] < w[2] && w_cold[4] < w[4]);
    /* Temperature 0: the plain ensemble. */
    CHECK_EQ(tseg_consensus_weights(&pt, &cand, errors, 0.0, w, &err), TSEG_OK);
    for (int j = 1; j < N_SEGM; j++) CHECK_EQ(w[j], 1.0);
    /* Only the whole components generated: they are the ensemble. */
    cand.n_segmentations = 1;
    CHECK_EQ(tseg_consensus_weights(&pt, &cand, errors, 1.0, w, &err), TSEG_OK);
    CHECK_EQ(w[0], 1.0);
}

/* Face-level references: the cost is each cover's exact pair disagreement with them. */
static void test_reference_costs(void)
{
    tseg_patches pt;
    tseg_candidates cand;
    toy(&pt, &cand);
    const int32_t ref_a[N_FACES] = {0, 0, 0, 0, 1, 1, 1, 1, 1, 1};
    const int32_t ref_b[N_FACES] = {0, 0, 1, 1, 1, 1, 2, 2, 2, 2};
    const int32_t *refs[2] = {ref_a, ref_b};
    double c[N_CAND];
    tseg_error err;
    CHECK_EQ(tseg_consensus_reference_costs(&pt, &cand, 2, refs, c, &err), TSEG_OK);
    double k = 0; /* mean_r sum_g C(m_g) / N^2 */
    const double sizes_a[] = {4, 6}, sizes_b[] = {2, 4, 4};
    for (int g = 0; g < 2; g++) k += sizes_a[g] * (sizes_a[g] - 1) / 2 / 2;
    for (int g = 0; g < 3; g++) k += sizes_b[g] * (sizes_b[g] - 1) / 2 / 2;
    k /= N_FACES * N_FACES;
    const int32_t covers[][4] = {{7}, {4, 5}, {0, 6, 3}, {0, 1, 5}, {4, 2, 3}, {0, 1, 2, 3}};
    const int n_cover[] = {1, 2, 3, 3, 3, 4};
    double best = INFINITY;
    int best_cover = -1;
    for (int v = 0; v < 6; v++) {
        int32_t s[N_PATCHES];
        cover_labels(covers[v], n_cover[v], s);
        double d = 0;
        for (int r = 0; r < 2; r++)
            for (int f = 0; f < N_FACES; f++)
                for (int g = f + 1; g < N_FACES; g++)
                    if ((s[face_patch[f]] == s[face_patch[g]]) != (refs[r][f] == refs[r][g]))
                        d += 0.5;
        d /= N_FACES * N_FACES;
        double sum = 0;
        for (int t = 0; t < n_cover[v]; t++) sum += c[covers[v][t]];
        CHECK_NEAR(sum + k, d, 1e-12);
        if (d < best) best = d, best_cover = v;
    }
    /* Patches {0,1} = faces 0-3 and {2,3} = faces 4-9: reference a exactly. */
    CHECK_EQ(best_cover, 1);
    /* A face with a negative segment id is refused. */
    const int32_t bad[N_FACES] = {0, 0, 0, 0, 1, -1, 1, 1, 1, 1};
    const int32_t *bad_refs[1] = {bad};
    CHECK_EQ(tseg_consensus_reference_costs(&pt, &cand, 1, bad_refs, c, &err), TSEG_INVAL);
    CHECK_EQ(tseg_consensus_reference_costs(&pt, &cand, 0, refs, c, &err), TSEG_INVAL);
}

static void test_invalid(void)
{
    tseg_patches pt;
    tseg_candidates cand;
    toy(&pt, &cand);
    double c[N_CAND];
    tseg_error err;
    const double zero[N_SEGM] = {0, 0, 0, 0, 0};
    CHECK_EQ(tseg_consensus_costs(&pt, &cand, zero, 0.5, c, &err), TSEG_INVAL);
    const double negative[N_SEGM] = {0, 1, -1, 1, 1};
    CHECK_EQ(tseg_consensus_costs(&pt, &cand, negative, 0.5, c, &err), TSEG_INVAL);
    const double ok[N_SEGM] = {0, 1, 1, 1, 1};
    segm_segments[3] = N_CAND; /* out of range */
    CHECK_EQ(tseg_consensus_costs(&pt, &cand, ok, 0.5, c, &err), TSEG_INVAL);
    segm_segments[3] = 0;
    face_patch[5] = N_PATCHES;
    CHECK_EQ(tseg_consensus_costs(&pt, &cand, ok, 0.5, c, &err), TSEG_INVAL);
    face_patch[5] = 2;
    const double errors[N_CAND] = {0.3, NAN, 0.3, 0.3, 0.1, 0.2, 0.1, 0.05};
    double w[N_SEGM];
    CHECK_EQ(tseg_consensus_weights(&pt, &cand, errors, 1.0, w, &err), TSEG_NUMERIC);
    CHECK_EQ(tseg_consensus_costs(&pt, &cand, ok, 0.5, c, &err), TSEG_OK);
}

int main(void)
{
    RUN(test_costs_are_expected_rand);
    RUN(test_weights);
    RUN(test_reference_costs);
    RUN(test_invalid);
    return check_report();
}
