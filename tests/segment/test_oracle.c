/* Tests segment/oracle.c: the candidates' Rand disagreement with reference segmentations. */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Toy: 4 patches on a chain 0-1-2-3 with 3, 1, 2 and 4 faces (10 faces). */
enum { N_PATCHES = 4, N_FACES = 10, N_CAND = 8, N_SEGM = 5 };
static int32_t face_patch[N_FACES] = {0, 0, 0, 1, 2, 2, 3, 3, 3, 3};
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
    CHECK_EQ(tseg_oracle_costs(&pt, &cand, 2, refs, c, &err), TSEG_OK);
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
    CHECK_EQ(tseg_oracle_costs(&pt, &cand, 1, bad_refs, c, &err), TSEG_INVAL);
    CHECK_EQ(tseg_oracle_costs(&pt, &cand, 0, refs, c, &err), TSEG_INVAL);
}

static void test_invalid(void)
{
    tseg_patches pt;
    tseg_candidates cand;
    toy(&pt, &cand);
    double c[N_CAND];
    tseg_error err;
    const int32_t ref[N_FACES] = {0, 0, 0, 0, 1, 1, 1, 1, 1, 1};
    const int32_t *refs[1] = {ref};
    face_patch[5] = N_PATCHES; /* a face outside every patch */
    CHECK_EQ(tseg_oracle_costs(&pt, &cand, 1, refs, c, &err), TSEG_INVAL);
    face_patch[5] = 2;
    seg_patches[3] = N_PATCHES; /* a candidate naming a patch that does not exist */
    CHECK_EQ(tseg_oracle_costs(&pt, &cand, 1, refs, c, &err), TSEG_INVAL);
    seg_patches[3] = 3;
    const int32_t *null_refs[1] = {NULL};
    CHECK_EQ(tseg_oracle_costs(&pt, &cand, 1, null_refs, c, &err), TSEG_INVAL);
    CHECK_EQ(tseg_oracle_costs(&pt, &cand, 1, refs, c, &err), TSEG_OK);
}

int main(void)
{
    RUN(test_reference_costs);
    RUN(test_invalid);
    return check_report();
}
