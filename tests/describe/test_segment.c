/*
 * test_segment.c - describe/segment.c (with box.c, d2.c, histogram.c, context.c): the 79-D
 * descriptor's parts on shapes with known answers, determinism, tiny and empty segments,
 * and the per-call cost.
 */
#include "check.h"
#include "tseg_describe.h"
#include "tseg_mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double sum_range(const double *v, int a, int b)
{
    double s = 0;
    for (int i = a; i < b; i++)
        s += v[i];
    return s;
}

static void check_histograms(const double *d)
{
    CHECK_NEAR(sum_range(d, TSEG_DESCRIBE_OFFSET_D2, TSEG_DESCRIBE_OFFSET_D2 + 36), 1.0, 1e-9);
    CHECK_NEAR(sum_range(d, TSEG_DESCRIBE_OFFSET_SDF, TSEG_DESCRIBE_OFFSET_SDF + 36), 1.0, 1e-9);
    for (int i = 0; i < TSEG_DESCRIBE_DIMS; i++)
        CHECK(isfinite(d[i]) && d[i] >= 0);
}

static void test_box(void)
{
    tseg_mesh mesh = {0};
    tseg_topology topo;
    tseg_error err;
    memset(&topo, 0, sizeof topo);
    CHECK_EQ(tseg_shape_box(4, 2, 1, 8, &mesh), TSEG_OK);
    /* rotate it: the PCA box must not care */
    double c = cos(0.7), s = sin(0.7);
    double R[9] = {c, -s, 0, s * 0.6, c * 0.6, -0.8, s * 0.8, c * 0.8, 0.6};
    double t[3] = {3, -2, 5};
    tseg_mesh_transform(&mesh, R, 1.0, t);
    CHECK_EQ(tseg_topology_build(&mesh, &topo, &err), TSEG_OK);
    tseg_describe_params params;
    tseg_describe_params_init(&params);
    tseg_describe_context *ctx = NULL;
    CHECK_EQ(tseg_describe_context_create(&mesh, &topo, &params, NULL, &ctx, &err), TSEG_OK);
    if (!ctx) return;
    CHECK_EQ(ctx->n_samples, params.n_samples);
    CHECK_EQ(ctx->face_sample_start[mesh.n_faces], ctx->n_samples);
    for (int32_t i = 1; i < ctx->n_samples; i++)
        CHECK(ctx->sample_face[i] >= ctx->sample_face[i - 1]);
    CHECK_NEAR(ctx->total_area, 2 * (8 + 4 + 2), 1e-9);
    /* The longest geodesic of a 4x2x1 box is at least its length. */
    CHECK(ctx->max_geodesic > 4.0 && ctx->max_geodesic < 8.0);
    for (int32_t f = 0; f < mesh.n_faces; f++)
        CHECK(ctx->sdf_normalized[f] >= 0 && ctx->sdf_normalized[f] <= 1);

    int32_t n = mesh.n_faces;
    int32_t *all = malloc(sizeof *all * (size_t)n);
    for (int32_t f = 0; f < n; f++)
        all[f] = f;
    double d[TSEG_DESCRIBE_DIMS], d2[TSEG_DESCRIBE_DIMS];
    CHECK_EQ(tseg_describe_segment(ctx, all, n, d), TSEG_OK);
    check_histograms(d);
    const double *cx = d + TSEG_DESCRIBE_OFFSET_CONTEXT;
    double g = ctx->max_geodesic;
    CHECK_NEAR(cx[0] * g, 4.0, 0.05);
    CHECK_NEAR(cx[1] * g, 2.0, 0.05);
    CHECK_NEAR(cx[2] * g, 1.0, 0.05);
    CHECK_NEAR(cx[3] * g, sqrt(21.0), 0.05);
    CHECK_NEAR(cx[4], 2.0, 0.05);
    CHECK_NEAR(cx[5], 0.5, 0.02);
    CHECK_NEAR(cx[6], 4.0, 0.2);

    /* Any order of the same faces gives the identical descriptor. */
    for (int32_t i = n - 1; i > 0; i--) {
        int32_t j = (int32_t)(((uint32_t)i * 7919u) % (uint32_t)(i + 1));
        int32_t tmp = all[i];
        all[i] = all[j];
        all[j] = tmp;
    }
    CHECK_EQ(tseg_describe_segment(ctx, all, n, d2), TSEG_OK);
    CHECK(!memcmp(d, d2, sizeof d));

    /* One face: centroid + corners, still a proper descriptor. */
    int32_t one = 5;
    CHECK_EQ(tseg_describe_segment(ctx, &one, 1, d), TSEG_OK);
    check_histograms(d);
    CHECK(d[TSEG_DESCRIBE_OFFSET_CONTEXT + 2] < 1e-9); /* a triangle has no height */
    CHECK_NEAR(d[TSEG_DESCRIBE_OFFSET_CONTEXT + 6], params.max_box_ratio, 1e-12);
    /* Empty: zeros. Bad faces: INVAL. Duplicates: INVAL. */
    CHECK_EQ(tseg_describe_segment(ctx, NULL, 0, d), TSEG_OK);
    CHECK_NEAR(sum_range(d, 0, TSEG_DESCRIBE_DIMS), 0.0, 0);
    int32_t bad[2] = {0, n};
    CHECK_EQ(tseg_describe_segment(ctx, bad, 2, d), TSEG_INVAL);
    int32_t dup[3] = {4, 2, 4};
    CHECK_EQ(tseg_describe_segment(ctx, dup, 3, d), TSEG_INVAL);

    /* A segmentation equals its segments described one by one; an empty id is zero. */
    int32_t *labels = malloc(sizeof *labels * (size_t)n);
    for (int32_t f = 0; f < n; f++)
        labels[f] = (f % 3 == 0) ? 0 : 2;
    double *many = malloc(sizeof *many * 3 * TSEG_DESCRIBE_DIMS);
    CHECK_EQ(tseg_describe_segmentation(ctx, labels, 3, many), TSEG_OK);
    int32_t m = 0;
    for (int32_t f = 0; f < n; f++)
        if (labels[f] == 2) all[m++] = f;
    CHECK_EQ(tseg_describe_segment(ctx, all, m, d), TSEG_OK);
    CHECK(!memcmp(d, many + 2 * TSEG_DESCRIBE_DIMS, sizeof d));
    CHECK_NEAR(sum_range(many + TSEG_DESCRIBE_DIMS, 0, TSEG_DESCRIBE_DIMS), 0.0, 0);
    labels[0] = 3;
    CHECK_EQ(tseg_describe_segmentation(ctx, labels, 3, many), TSEG_INVAL);
    free(labels);
    free(many);
    free(all);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
}

/* Thin parts have small normalised SDF, thick parts large: a dumbbell's neck vs its bulbs. */
static void test_sdf_histogram_separates_parts(void)
{
    tseg_mesh mesh = {0};
    tseg_topology topo;
    tseg_error err;
    int32_t *part = NULL;
    memset(&topo, 0, sizeof topo);
    CHECK_EQ(tseg_shape_dumbbell(4, &mesh, &part), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&mesh, &topo, &err), TSEG_OK);
    tseg_describe_context *ctx = NULL;
    CHECK_EQ(tseg_describe_context_create(&mesh, &topo, NULL, NULL, &ctx, &err), TSEG_OK);
    if (!ctx) return;
    double *desc = malloc(sizeof *desc * 3 * TSEG_DESCRIBE_DIMS);
    CHECK_EQ(tseg_describe_segmentation(ctx, part, 3, desc), TSEG_OK);
    double mean[3];
    for (int s = 0; s < 3; s++) {
        const double *h = desc + s * TSEG_DESCRIBE_DIMS + TSEG_DESCRIBE_OFFSET_SDF;
        mean[s] = 0;
        for (int b = 0; b < 36; b++)
            mean[s] += h[b] * (b + 0.5) / 36.0;
        check_histograms(desc + s * TSEG_DESCRIBE_DIMS);
    }
    CHECK(mean[1] < mean[0] - 0.1);
    CHECK(mean[1] < mean[2] - 0.1);
    CHECK(fabs(mean[0] - mean[2]) < 0.05); /* the two bulbs are mirror images */
    /* The bulbs are the same size, the neck is narrower: box context says so. */
    const double *c0 = desc + TSEG_DESCRIBE_OFFSET_CONTEXT;
    const double *c2 = desc + 2 * TSEG_DESCRIBE_DIMS + TSEG_DESCRIBE_OFFSET_CONTEXT;
    CHECK_NEAR(c0[3], c2[3], 0.03);
    free(desc);
    tseg_free(part);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
}

/* Candidate segments are described by the ten thousand: keep a call cheap. */
static void test_speed(void)
{
    tseg_mesh mesh = {0};
    tseg_topology topo;
    tseg_error err;
    memset(&topo, 0, sizeof topo);
    CHECK_EQ(tseg_shape_sphere(5, &mesh), TSEG_OK); /* 20480 faces */
    CHECK_EQ(tseg_topology_build(&mesh, &topo, &err), TSEG_OK);
    tseg_describe_context *ctx = NULL;
    CHECK_EQ(tseg_describe_context_create(&mesh, &topo, NULL, NULL, &ctx, &err), TSEG_OK);
    if (!ctx) return;
    int32_t n = mesh.n_faces;
    int32_t *faces = malloc(sizeof *faces * (size_t)n);
    double d[TSEG_DESCRIBE_DIMS];
    int calls = 2000;
    clock_t t0 = clock(); /* CPU time: the machine is shared */
    for (int c = 0; c < calls; c++) {
        /* a band of faces: a quarter of the mesh, shifted each call */
        int32_t m = 0;
        for (int32_t f = (c * 37) % 4; f < n; f += 4)
            faces[m++] = f;
        CHECK_EQ(tseg_describe_segment(ctx, faces, m, d), TSEG_OK);
    }
    double per_call = (double)(clock() - t0) / CLOCKS_PER_SEC / calls;
    fprintf(stderr, "describe_segment: %.1f us CPU per call (5120 faces, ~2048 samples)\n",
            per_call * 1e6);
    free(faces);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
}

/* Fail the Nth allocation of context creation and of a segment descriptor: a clean
   TSEG_NOMEM (and no context), then success. */
static void test_alloc_failures(void)
{
    tseg_mesh mesh = {0};
    tseg_topology topo;
    tseg_error err;
    memset(&topo, 0, sizeof topo);
    CHECK_EQ(tseg_shape_sphere(2, &mesh), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&mesh, &topo, &err), TSEG_OK);
    tseg_describe_params params;
    tseg_describe_params_init(&params);
    params.n_samples = 256;
    tseg_describe_context *ctx = NULL;
    int failures = 0, bad = 0;
    for (long n = 0; n < 10000; n++) {
        tseg_alloc_fail_after(n);
        tseg_status st = tseg_describe_context_create(&mesh, &topo, &params, NULL, &ctx, &err);
        tseg_alloc_fail_after(-1);
        if (st == TSEG_OK) break;
        if (st != TSEG_NOMEM) bad++;
        CHECK(ctx == NULL);
        failures++;
    }
    CHECK(ctx != NULL);
    CHECK(failures > 3);
    CHECK_EQ(bad, 0);
    if (ctx) {
        /* Not in canonical order (ranks 9, 3, 5): the copy-and-sort path allocates too. */
        int32_t faces[3] = {ctx->face_order[9], ctx->face_order[3], ctx->face_order[5]};
        double d[TSEG_DESCRIBE_DIMS];
        CHECK_EQ(tseg_alloc_fail_after(0) >= 0, 1);
        CHECK_EQ(tseg_describe_segment(ctx, faces, 3, d), TSEG_NOMEM);
        tseg_alloc_fail_after(1);
        CHECK_EQ(tseg_describe_segment(ctx, faces, 3, d), TSEG_NOMEM);
        tseg_alloc_fail_after(-1);
        CHECK_EQ(tseg_describe_segment(ctx, faces, 3, d), TSEG_OK);
    }
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
}

/*
 * The same (asymmetric) star with its faces and vertices renumbered, or rotated and scaled:
 * the descriptor of the same geometric face set is the same up to rounding (samples drawn and
 * gathered in the canonical face order, context.c and segment.c).
 */
/* The descriptors do not depend on face numbering, pose or scale: with rays from every face
   (budget 0) and with rays from a third of the faces (the cast faces are chosen in canonical
   order, so they follow the faces). The budgeted descriptors differ from the full ones, but
   little. */
static void test_invariance(void)
{
    const double dirs[12] = {1, 0, 0, -0.8, 0.6, 0, 0, 1, 0.3, 0.2, -1, 0};
    const double lens[4] = {1.3, 1.5, 1.7, 1.9};
    tseg_mesh base = {0};
    int32_t *arm = NULL;
    CHECK_EQ(tseg_shape_star(3, 4, dirs, lens, 8.0, 0.055, &base, &arm), TSEG_OK);
    tseg_describe_params params;
    tseg_describe_params_init(&params);
    double ref[3][TSEG_DESCRIBE_DIMS], full[3][TSEG_DESCRIBE_DIMS];
    int32_t n = base.n_faces;
    int32_t *faces = malloc(sizeof *faces * (size_t)n);
    for (int pass = 0; pass < 2; pass++) {
        params.sdf_max_faces = pass == 0 ? 0 : n / 3;
        for (int variant = 0; variant < 3; variant++) {
            tseg_mesh m = {0};
            CHECK_EQ(tseg_mesh_copy(&base, &m), TSEG_OK);
            int32_t *perm = NULL; /* new face j = old face perm[j] */
            if (variant == 1) CHECK_EQ(tseg_mesh_permute(&m, 99, &perm), TSEG_OK);
            if (variant == 2) {
                double c = cos(1.2), sn = sin(1.2);
                const double R[9] = {1, 0, 0, 0, c, -sn, 0, sn, c}, t[3] = {-4, 2, 7};
                tseg_mesh_transform(&m, R, 0.3, t);
            }
            tseg_topology topo;
            tseg_error err;
            memset(&topo, 0, sizeof topo);
            CHECK_EQ(tseg_topology_build(&m, &topo, &err), TSEG_OK);
            tseg_describe_context *ctx = NULL;
            CHECK_EQ(tseg_describe_context_create(&m, &topo, &params, NULL, &ctx, &err), TSEG_OK);
            /* segments: arm 1; arm 3 with the body; every other face of the original numbering */
            for (int which = 0; which < 3 && ctx; which++) {
                int32_t k = 0;
                for (int32_t j = 0; j < n; j++) {
                    int32_t old = perm ? perm[j] : j;
                    int in = which == 0   ? arm[old] == 1
                             : which == 1 ? arm[old] == 3 || arm[old] < 0
                                          : old % 2 == 0;
                    if (in) faces[k++] = j;
                }
                double d[TSEG_DESCRIBE_DIMS];
                CHECK_EQ(tseg_describe_segment(ctx, faces, k, d), TSEG_OK);
                if (variant == 0) {
                    memcpy(ref[which], d, sizeof d);
                    if (pass == 0) memcpy(full[which], d, sizeof d);
                    if (pass == 1) {
                        double l1 = 0;
                        for (int b = 0; b < 36; b++)
                            l1 += fabs(d[TSEG_DESCRIBE_OFFSET_SDF + b] -
                                       full[which][TSEG_DESCRIBE_OFFSET_SDF + b]);
                        fprintf(stderr,
                                "   rays from %d of %d faces, segment %d: SDF histogram "
                                "L1 %.3f from rays from every face\n",
                                (int)n / 3, (int)n, which, l1);
                        CHECK(l1 > 0 && l1 < 0.5); /* under half of the mass moves */
                    }
                } else {
                    double worst = 0;
                    int at = 0;
                    for (int i = 0; i < TSEG_DESCRIBE_DIMS; i++)
                        if (fabs(d[i] - ref[which][i]) > worst) {
                            worst = fabs(d[i] - ref[which][i]);
                            at = i;
                        }
                    fprintf(
                        stderr,
                        "   %s, segment %d: largest descriptor difference %.3g (dimension %d)\n",
                        variant == 1 ? "permuted" : "rotated+scaled", which, worst, at);
                    CHECK(worst < 1e-6);
                }
            }
            tseg_describe_context_destroy(ctx);
            tseg_topology_free(&topo);
            tseg_free(perm);
            tseg_mesh_free(&m);
        }
    }
    free(faces);
    tseg_free(arm);
    tseg_mesh_free(&base);
}

int main(void)
{
    RUN(test_alloc_failures);
    RUN(test_box);
    RUN(test_invariance);
    RUN(test_sdf_histogram_separates_parts);
    RUN(test_speed);
    return check_report();
}
