/* Tests segment/spatial.c: principal-frame clouds, registration (48 orientations + ICP) and
   nearest-point label transfer. */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct shape {
    tseg_mesh mesh;
    tseg_topology topo;
    tseg_describe_context *ctx;
    int32_t *arm; /* [n_faces] 0 body, 1.. arms */
} shape;

/* A star with three arms of different lengths in no symmetric arrangement, so that its
   principal frame and the registration have one right answer (up to nothing). */
static void make_shape(shape *s, const double *R, double scale, const double *t, int mirror,
                       uint64_t permute_seed)
{
    memset(s, 0, sizeof *s);
    const double dirs[9] = {1, 0, 0, -0.3, 1, 0, -0.4, -0.5, 0.8};
    const double lens[3] = {2.2, 1.3, 0.8};
    int32_t *arm = NULL;
    CHECK_EQ(tseg_shape_star(3, 3, dirs, lens, 8.0, 0.055, &s->mesh, &arm), TSEG_OK);
    if (mirror) {
        for (int32_t v = 0; v < s->mesh.n_vertices; v++) s->mesh.vertices[3 * (size_t)v] *= -1;
        for (int32_t f = 0; f < s->mesh.n_faces; f++) { /* keep the faces outward */
            int32_t tmp = s->mesh.faces[3 * (size_t)f + 1];
            s->mesh.faces[3 * (size_t)f + 1] = s->mesh.faces[3 * (size_t)f + 2];
            s->mesh.faces[3 * (size_t)f + 2] = tmp;
        }
    }
    if (R) tseg_mesh_transform(&s->mesh, R, scale, t);
    s->arm = malloc(sizeof(int32_t) * (size_t)s->mesh.n_faces);
    if (permute_seed) {
        int32_t *perm = NULL;
        CHECK_EQ(tseg_mesh_permute(&s->mesh, permute_seed, &perm), TSEG_OK);
        for (int32_t f = 0; f < s->mesh.n_faces; f++) s->arm[f] = arm[perm[f]] + 1;
        tseg_free(perm);
    } else {
        for (int32_t f = 0; f < s->mesh.n_faces; f++) s->arm[f] = arm[f] + 1;
    }
    tseg_free(arm);
    tseg_describe_params dp;
    tseg_describe_params_init(&dp);
    CHECK_EQ(tseg_topology_build(&s->mesh, &s->topo, NULL), TSEG_OK);
    CHECK_EQ(tseg_describe_context_create(&s->mesh, &s->topo, &dp, NULL, &s->ctx, NULL), TSEG_OK);
}

static void free_shape(shape *s)
{
    tseg_describe_context_destroy(s->ctx);
    tseg_topology_free(&s->topo);
    tseg_mesh_free(&s->mesh);
    free(s->arm);
}

/* Register query onto ref, transfer ref's arms; the fraction of query points whose
   transferred arm is their own. */
static double transfer_accuracy(const shape *query, const shape *ref, double *out_fit)
{
    tseg_spatial_cloud qc, rc;
    CHECK_EQ(tseg_spatial_cloud_build(query->ctx, NULL, 0, &qc, NULL), TSEG_OK);
    CHECK_EQ(tseg_spatial_cloud_build(ref->ctx, ref->arm, TSEG_SPATIAL_REFERENCE_POINTS, &rc, NULL),
             TSEG_OK);
    CHECK(rc.n <= TSEG_SPATIAL_REFERENCE_POINTS);
    CHECK_EQ(qc.n, query->ctx->n_samples);
    double map[12];
    CHECK_EQ(tseg_spatial_register(&qc, &rc, map, out_fit, NULL), TSEG_OK);
    int32_t *lab = malloc(sizeof(int32_t) * (size_t)qc.n);
    CHECK_EQ(tseg_spatial_transfer(&qc, map, &rc, lab, NULL), TSEG_OK);
    int32_t ok = 0;
    for (int32_t i = 0; i < qc.n; i++) ok += lab[i] == query->arm[qc.faces[i]];
    double acc = (double)ok / qc.n;
    free(lab);
    tseg_spatial_cloud_free(&qc);
    tseg_spatial_cloud_free(&rc);
    return acc;
}

static void test_cloud_frame(void)
{
    shape s;
    make_shape(&s, NULL, 1, NULL, 0, 0);
    tseg_spatial_cloud c;
    CHECK_EQ(tseg_spatial_cloud_build(s.ctx, s.arm, 0, &c, NULL), TSEG_OK);
    /* centred, unit RMS radius, variances in decreasing order along x, y, z */
    double m[3] = {0, 0, 0}, var[3] = {0, 0, 0}, r2 = 0;
    for (int32_t i = 0; i < c.n; i++)
        for (int a = 0; a < 3; a++) m[a] += c.points[3 * (size_t)i + (size_t)a] / c.n;
    for (int32_t i = 0; i < c.n; i++)
        for (int a = 0; a < 3; a++) {
            double d = c.points[3 * (size_t)i + (size_t)a] - m[a];
            var[a] += d * d / c.n;
            r2 += d * d / c.n;
        }
    for (int a = 0; a < 3; a++) CHECK(fabs(m[a]) < 1e-9);
    CHECK_NEAR(r2, 1.0, 1e-9);
    CHECK(var[0] >= var[1] && var[1] >= var[2]);
    for (int32_t i = 0; i < c.n; i++) CHECK_EQ(c.labels[i], s.arm[c.faces[i]]);
    tseg_spatial_cloud_free(&c);
    /* bad arguments */
    CHECK_EQ(tseg_spatial_cloud_build(NULL, NULL, 0, &c, NULL), TSEG_INVAL);
    CHECK_EQ(tseg_spatial_cloud_build(s.ctx, NULL, -1, &c, NULL), TSEG_INVAL);
    double map[12], fit;
    CHECK_EQ(tseg_spatial_register(NULL, &c, map, &fit, NULL), TSEG_INVAL);
    free_shape(&s);
}

/* The same shape moved, scaled, mirrored and renumbered registers onto itself: near-zero fit
   and every arm transferred. */
static void test_register_moved(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 7);
    double R[9], t[3] = {0.4, -2.0, 1.1};
    tseg_rng_rotation(&rng, R);
    shape ref, moved, mirrored;
    make_shape(&ref, NULL, 1, NULL, 0, 0);
    make_shape(&moved, R, 2.7, t, 0, 11);
    make_shape(&mirrored, R, 0.3, t, 1, 0);
    double fit_moved, fit_mirrored;
    double acc_moved = transfer_accuracy(&moved, &ref, &fit_moved);
    double acc_mirrored = transfer_accuracy(&mirrored, &ref, &fit_mirrored);
    CHECK(acc_moved > 0.97);
    CHECK(acc_mirrored > 0.97);
    /* the points differ (500 query points against 2000 of the reference's), so the fit is
       small but not 0: 0.013 here, a 3 x 1 x 0.5 box 0.12 (test_fit_ranks) */
    CHECK(fit_moved < 0.03);
    CHECK(fit_mirrored < 0.03);
    free_shape(&ref);
    free_shape(&moved);
    free_shape(&mirrored);
}

/* A differently proportioned shape fits worse than the shape itself. */
static void test_fit_ranks(void)
{
    shape ref, same;
    make_shape(&ref, NULL, 1, NULL, 0, 0);
    make_shape(&same, NULL, 1, NULL, 0, 5);
    tseg_mesh sphere;
    CHECK_EQ(tseg_shape_box(3, 1, 0.5, 6, &sphere), TSEG_OK);
    tseg_topology topo;
    tseg_describe_context *ctx = NULL;
    tseg_describe_params dp;
    tseg_describe_params_init(&dp);
    CHECK_EQ(tseg_topology_build(&sphere, &topo, NULL), TSEG_OK);
    CHECK_EQ(tseg_describe_context_create(&sphere, &topo, &dp, NULL, &ctx, NULL), TSEG_OK);
    tseg_spatial_cloud box_cloud, ref_cloud, same_cloud;
    CHECK_EQ(tseg_spatial_cloud_build(ctx, NULL, 0, &box_cloud, NULL), TSEG_OK);
    CHECK_EQ(tseg_spatial_cloud_build(ref.ctx, ref.arm, TSEG_SPATIAL_REFERENCE_POINTS, &ref_cloud,
                                      NULL),
             TSEG_OK);
    CHECK_EQ(tseg_spatial_cloud_build(same.ctx, NULL, 0, &same_cloud, NULL), TSEG_OK);
    double map[12], fit_box, fit_same, map2[12], fit_same2;
    CHECK_EQ(tseg_spatial_register(&box_cloud, &ref_cloud, map, &fit_box, NULL), TSEG_OK);
    CHECK_EQ(tseg_spatial_register(&same_cloud, &ref_cloud, map, &fit_same, NULL), TSEG_OK);
    CHECK(fit_same < fit_box);
    /* the same query registers the same way twice */
    CHECK_EQ(tseg_spatial_register(&same_cloud, &ref_cloud, map2, &fit_same2, NULL), TSEG_OK);
    CHECK(fit_same == fit_same2);
    tseg_spatial_cloud renum;
    shape plain;
    make_shape(&plain, NULL, 1, NULL, 0, 0);
    CHECK_EQ(tseg_spatial_cloud_build(plain.ctx, NULL, 0, &renum, NULL), TSEG_OK);
    double fit_plain;
    CHECK_EQ(tseg_spatial_register(&renum, &ref_cloud, map2, &fit_plain, NULL), TSEG_OK);
    /* renumbered faces and vertices: the same registration up to rounding (the context's
       samples are drawn in canonical face order; their coordinates round differently when a
       face's corners come in another order): 5e-6 relative here */
    CHECK(fabs(fit_plain - fit_same) <= 1e-4 * fit_same);
    tseg_spatial_cloud_free(&renum);
    free_shape(&plain);
    tseg_spatial_cloud_free(&box_cloud);
    tseg_spatial_cloud_free(&ref_cloud);
    tseg_spatial_cloud_free(&same_cloud);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&sphere);
    free_shape(&ref);
    free_shape(&same);
}

int main(void)
{
    RUN(test_cloud_frame);
    RUN(test_register_moved);
    RUN(test_fit_ranks);
    return check_report();
}
