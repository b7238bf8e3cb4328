/*
 * test_signature.c - describe/signature.c: the pose-oblivious signature is invariant to
 * rotation, uniform scale, translation and vertex/face permutation (within 0.01%: at most 0.01% of
 * the histogram mass moves, i.e. total variation distance L1/2 < 1e-4), and a
 * transformed shape retrieves the same top 10 as the original from a small synthetic
 * database (through the real store and FLANN index). The four blocks hold their fixed masses;
 * the rotational asymmetry block is near 0 for surfaces of revolution (a capped cylinder, a
 * lathed vase, in any pose) and clearly larger for a star figure.
 */
#include "check.h"
#include "tseg_describe.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SUBDIV 4

/* Star figures: n_arms arms in seeded directions with seeded lengths. */
static void make_star_at(int subdiv, int n_arms, uint64_t seed, tseg_mesh *mesh)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, seed);
    double dirs[24], lengths[8];
    if (n_arms > 8) n_arms = 8;
    for (int a = 0; a < n_arms; a++) {
        for (int k = 0; k < 3; k++) dirs[3 * a + k] = tseg_rng_normal(&rng);
        lengths[a] = 0.8 + 0.8 * tseg_rng_uniform(&rng);
    }
    CHECK_EQ(tseg_shape_star(subdiv, n_arms, dirs, lengths, 6.0, 0.1, mesh, NULL), TSEG_OK);
}

static void make_star(int n_arms, uint64_t seed, tseg_mesh *mesh)
{
    make_star_at(SUBDIV, n_arms, seed, mesh);
}

/* Signature [TSEG_SIGNATURE_DIMS] and/or asymmetry [2] of a mesh (either may be NULL). */
static tseg_status describe_of(const tseg_mesh *mesh, double *sig, double *asymmetry)
{
    tseg_topology topo;
    tseg_error err;
    tseg_describe_context *ctx = NULL;
    memset(&topo, 0, sizeof topo);
    memset(&err, 0, sizeof err);
    tseg_status st = tseg_topology_build(mesh, &topo, &err);
    if (st == TSEG_OK) st = tseg_describe_context_create(mesh, &topo, NULL, NULL, &ctx, &err);
    if (st == TSEG_OK && sig) st = tseg_describe_signature(ctx, sig);
    if (st == TSEG_OK && asymmetry) st = tseg_describe_rotational_asymmetry(ctx, asymmetry);
    if (st != TSEG_OK) fprintf(stderr, "describe: %s\n", err.msg);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    return st;
}

static tseg_status signature_of(const tseg_mesh *mesh, double *sig)
{
    return describe_of(mesh, sig, NULL);
}

/* A lathed vase along z: the capped cylinder (64 around, 32 rings) with ring radius
   0.45 + 0.25 sin(2.2 z + 0.6) over z in [-1, 1] (between 0.2 and 0.7). */
static void make_vase(tseg_mesh *mesh)
{
    CHECK_EQ(tseg_shape_cylinder(1.0, 2.0, 64, 32, mesh), TSEG_OK);
    for (int32_t i = 0; i < mesh->n_vertices; i++) {
        double *p = &mesh->vertices[3 * (size_t)i];
        double k = 0.45 + 0.25 * sin(2.2 * p[2] + 0.6);
        p[0] *= k;
        p[1] *= k;
    }
}

static double l1(const double *a, const double *b)
{
    double s = 0;
    for (int i = 0; i < TSEG_SIGNATURE_DIMS; i++) s += fabs(a[i] - b[i]);
    return s;
}

static void transform(tseg_mesh *mesh, int which)
{
    double c = cos(1.1), s = sin(1.1);
    double R[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    double t[3] = {10, -4, 2.5};
    double zero[3] = {0, 0, 0};
    double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    switch (which) {
    case 0: tseg_mesh_transform(mesh, R, 1.0, zero); break;
    case 1: tseg_mesh_transform(mesh, I, 3.7, zero); break;
    case 2: tseg_mesh_transform(mesh, I, 1.0, t); break;
    case 3: CHECK_EQ(tseg_mesh_permute(mesh, 99, NULL), TSEG_OK); break;
    default:
        tseg_mesh_transform(mesh, R, 0.25, t);
        CHECK_EQ(tseg_mesh_permute(mesh, 5, NULL), TSEG_OK);
        break;
    }
}

static const char *const transform_names[5] = {"rotate", "scale", "translate", "permute",
                                               "all"};

/* At 20480 faces (the PSB's median mesh has 18020). The SDF's rays are drawn in a frame that
   turns with the face (mesh/sdf.c), so a rotation casts the same rays and only float rounding
   (Embree's single-precision vertices) is left: less than 0.01% of the mass may move. With
   the earlier frame built from the normal alone a rotation moved 0.53%. */
static void test_invariance(void)
{
    tseg_mesh base = {0};
    make_star_at(5, 5, 42, &base);
    double ref[TSEG_SIGNATURE_DIMS], sig[TSEG_SIGNATURE_DIMS], ref_asym[2];
    CHECK_EQ(describe_of(&base, ref, ref_asym), TSEG_OK);
    CHECK_NEAR(l1(ref, (double[TSEG_SIGNATURE_DIMS]){0}), 1.0, 1e-9);
    for (int w = 0; w < 5; w++) {
        tseg_mesh m = {0};
        CHECK_EQ(tseg_mesh_copy(&base, &m), TSEG_OK);
        transform(&m, w);
        double asym[2];
        CHECK_EQ(describe_of(&m, sig, asym), TSEG_OK);
        /* At most 0.01% of the signature's mass moves (total variation = L1 / 2). */
        double d = l1(ref, sig);
        fprintf(stderr, "invariance %-9s L1 %.7f, total variation %.5f%%, asymmetry moved "
                "%.2g %.2g\n", transform_names[w], d, 50 * d, fabs(asym[0] - ref_asym[0]),
                fabs(asym[1] - ref_asym[1]));
        CHECK(d / 2 < 1e-4);
        CHECK_NEAR(asym[0], ref_asym[0], 1e-9);
        CHECK_NEAR(asym[1], ref_asym[1], 1e-9);
        tseg_mesh_free(&m);
    }
    /* ... while a different shape is far away. */
    tseg_mesh other = {0};
    make_star(2, 7, &other);
    CHECK_EQ(signature_of(&other, sig), TSEG_OK);
    fprintf(stderr, "different shape L1 %.5f\n", l1(ref, sig));
    CHECK(l1(ref, sig) > 0.1);
    tseg_mesh_free(&other);
    tseg_mesh_free(&base);
}

/* Block sums: blocks 1-3 share 1 - SYMMETRY_MASS as 1 : 4 : 4 (squared weights 1, 2, 2),
   block 4 is [mu a1, mu (1 - a1), mu a2, mu (1 - a2)] with the exposed measures. */
static void test_layout(void)
{
    CHECK_EQ(TSEG_SIGNATURE_DIMS, 324);
    CHECK_EQ(TSEG_SIGNATURE_OFFSET_SYMMETRY, 320);
    tseg_mesh m = {0};
    make_star(5, 42, &m);
    double sig[TSEG_SIGNATURE_DIMS], asym[2];
    CHECK_EQ(describe_of(&m, sig, asym), TSEG_OK);
    static const int start[4] = {0, TSEG_SIGNATURE_OFFSET_GEODESIC, TSEG_SIGNATURE_OFFSET_D2,
                                 TSEG_SIGNATURE_OFFSET_SYMMETRY};
    const double rest = 1 - TSEG_SIGNATURE_SYMMETRY_MASS;
    const double mass[4] = {rest / 9, rest * 4 / 9, rest * 4 / 9, TSEG_SIGNATURE_SYMMETRY_MASS};
    double total = 0;
    for (int b = 0; b < 4; b++) {
        int end = b < 3 ? start[b + 1] : TSEG_SIGNATURE_DIMS;
        double sum = 0;
        for (int i = start[b]; i < end; i++) {
            CHECK(sig[i] >= 0);
            sum += sig[i];
        }
        CHECK_NEAR(sum, mass[b], 1e-12);
        total += sum;
    }
    CHECK_NEAR(total, 1.0, 1e-12);
    const double *sym = sig + TSEG_SIGNATURE_OFFSET_SYMMETRY;
    const double mu = TSEG_SIGNATURE_SYMMETRY_MASS / 2;
    CHECK_NEAR(sym[0], mu * asym[0], 1e-15);
    CHECK_NEAR(sym[1], mu * (1 - asym[0]), 1e-15);
    CHECK_NEAR(sym[2], mu * asym[1], 1e-15);
    CHECK_NEAR(sym[3], mu * (1 - asym[1]), 1e-15);
    CHECK_EQ(tseg_describe_rotational_asymmetry(NULL, asym), TSEG_INVAL);
    tseg_mesh_free(&m);
}

/* Surfaces of revolution have both measures near 0, in any pose; a star with 5 arms has a
   much larger radius asymmetry. */
static void test_asymmetry(void)
{
    tseg_mesh cyl = {0}, vase = {0}, star = {0};
    CHECK_EQ(tseg_shape_cylinder(0.5, 2.0, 64, 16, &cyl), TSEG_OK);
    make_vase(&vase);
    make_star(5, 42, &star);
    double a_cyl[2], a_vase[2], a_star[2];
    CHECK_EQ(describe_of(&cyl, NULL, a_cyl), TSEG_OK);
    CHECK_EQ(describe_of(&vase, NULL, a_vase), TSEG_OK);
    CHECK_EQ(describe_of(&star, NULL, a_star), TSEG_OK);
    fprintf(stderr, "asymmetry (area, radius): cylinder %.5f %.5f, vase %.5f %.5f, star %.5f "
            "%.5f\n", a_cyl[0], a_cyl[1], a_vase[0], a_vase[1], a_star[0], a_star[1]);
    CHECK(a_cyl[0] < 0.05 && a_cyl[1] < 0.05);
    CHECK(a_vase[0] < 0.05 && a_vase[1] < 0.05);
    CHECK(a_star[1] > a_vase[1] + 0.1 && a_star[1] > a_cyl[1] + 0.1);
    CHECK(a_star[0] > a_vase[0] && a_star[0] > a_cyl[0]);
    /* The vase rotated off every coordinate axis, scaled and moved: still a surface of
       revolution to the measure (its axis is the principal axis, wherever it points). */
    double c = cos(0.7), s = sin(0.7), c2 = cos(1.9), s2 = sin(1.9);
    /* R = Rz(1.9) Rx(0.7), row-major */
    double R[9] = {c2, -s2 * c, s2 * s, s2, c2 * c, -c2 * s, 0, s, c};
    double t[3] = {3, -1, 7};
    double a_posed[2];
    tseg_mesh_transform(&vase, R, 2.5, t);
    CHECK_EQ(tseg_mesh_permute(&vase, 11, NULL), TSEG_OK);
    CHECK_EQ(describe_of(&vase, NULL, a_posed), TSEG_OK);
    fprintf(stderr, "asymmetry posed vase %.5f %.5f\n", a_posed[0], a_posed[1]);
    CHECK(a_posed[0] < 0.05 && a_posed[1] < 0.05);
    tseg_mesh_free(&cyl);
    tseg_mesh_free(&vase);
    tseg_mesh_free(&star);
}

static void test_retrieval_invariance(void)
{
    char path[512], side[600];
    snprintf(path, sizeof path, "%s/signature_db.db", TSEG_TEST_TMP);
    const char *sfx[] = {"", "-wal", "-shm", ".flann", ".flann.stamp"};
    for (int i = 0; i < 5; i++) {
        snprintf(side, sizeof side, "%s%s", path, sfx[i]);
        remove(side);
    }
    tseg_error err;
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(path, 1, &store, &err), TSEG_OK);
    if (!store) return;
    int64_t coll = 0;
    CHECK_EQ(tseg_store_collection(store, "synthetic", NULL, &coll, &err), TSEG_OK);
    /* Three classes of ten: a query's top ten is then its own class, with a clear gap to the
       eleventh, so "the same top 10" tests the signature and not a near-tie. */
    static const int arms[3] = {2, 4, 7};
    int n_shapes = 0;
    for (int c = 0; c < 3; c++) {
        for (int k = 0; k < 10; k++) {
            tseg_mesh m = {0};
            make_star(arms[c], (uint64_t)(100 * c + k), &m);
            double sig[TSEG_SIGNATURE_DIMS];
            CHECK_EQ(signature_of(&m, sig), TSEG_OK);
            char name[32], cat[32];
            snprintf(name, sizeof name, "star%d_%d", arms[c], k);
            snprintf(cat, sizeof cat, "arms%d", arms[c]);
            tseg_shape_info info = {0};
            info.collection_id = coll;
            info.name = name;
            info.category = cat;
            info.content_hash = tseg_mesh_hash(&m);
            CHECK_EQ(tseg_store_insert_shape(store, &info, &m, sig, TSEG_SIGNATURE_DIMS, NULL,
                                             &err), TSEG_OK);
            tseg_mesh_free(&m);
            n_shapes++;
        }
    }
    tseg_nn_index *index = NULL;
    CHECK_EQ(tseg_nn_index_open(store, NULL, &index, &err), TSEG_OK);
    if (!index) return;
    int same_top10 = 0, queries = 0;
    for (int c = 0; c < 3; c++) {
        tseg_mesh q = {0};
        make_star(arms[c], (uint64_t)(100 * c + 50), &q); /* a new instance, not stored */
        double sig[TSEG_SIGNATURE_DIMS];
        CHECK_EQ(signature_of(&q, sig), TSEG_OK);
        int64_t ref_ids[10], ids[10];
        double ref_d[10], d[10];
        int32_t n_ref = 0, n = 0;
        CHECK_EQ(tseg_nn_index_query(index, sig, 10, 0, ref_ids, ref_d, &n_ref, &err), TSEG_OK);
        CHECK_EQ(n_ref, 10);
        for (int w = 0; w < 5; w++) {
            tseg_mesh m = {0};
            CHECK_EQ(tseg_mesh_copy(&q, &m), TSEG_OK);
            transform(&m, w);
            CHECK_EQ(signature_of(&m, sig), TSEG_OK);
            CHECK_EQ(tseg_nn_index_query(index, sig, 10, 0, ids, d, &n, &err), TSEG_OK);
            /* same set of ten (order may swap between near-equal distances) */
            int shared = 0;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n_ref; j++) shared += ids[i] == ref_ids[j];
            same_top10 += shared == 10 && ids[0] == ref_ids[0];
            queries++;
            tseg_mesh_free(&m);
        }
        tseg_mesh_free(&q);
    }
    fprintf(stderr, "same top-10 for %d of %d transformed queries\n", same_top10, queries);
    CHECK_EQ(same_top10, queries);
    tseg_nn_index_destroy(index);
    tseg_store_close(store);
}

int main(void)
{
    RUN(test_layout);
    RUN(test_asymmetry);
    RUN(test_invariance);
    RUN(test_retrieval_invariance);
    return check_report();
}
