/*
 * test_signature.c - describe/signature.c: the pose-oblivious signature is invariant to
 * rotation, uniform scale, translation and vertex/face permutation (within 0.01%: at most 0.01% of
 * the histogram mass moves, i.e. total variation distance L1/2 < 1e-4), and a
 * transformed shape retrieves the same top 10 as the original from a small synthetic
 * database (through the real store and FLANN index).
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

static tseg_status signature_of(const tseg_mesh *mesh, double *sig)
{
    tseg_topology topo;
    tseg_error err;
    tseg_describe_context *ctx = NULL;
    memset(&topo, 0, sizeof topo);
    tseg_status st = tseg_topology_build(mesh, &topo, &err);
    if (st == TSEG_OK) st = tseg_describe_context_create(mesh, &topo, NULL, NULL, &ctx, &err);
    if (st == TSEG_OK) st = tseg_describe_signature(ctx, sig);
    if (st != TSEG_OK) fprintf(stderr, "signature: %s\n", err.msg);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    return st;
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
    double ref[TSEG_SIGNATURE_DIMS], sig[TSEG_SIGNATURE_DIMS];
    CHECK_EQ(signature_of(&base, ref), TSEG_OK);
    CHECK_NEAR(l1(ref, (double[TSEG_SIGNATURE_DIMS]){0}), 1.0, 1e-9);
    for (int w = 0; w < 5; w++) {
        tseg_mesh m = {0};
        CHECK_EQ(tseg_mesh_copy(&base, &m), TSEG_OK);
        transform(&m, w);
        CHECK_EQ(signature_of(&m, sig), TSEG_OK);
        /* At most 0.01% of the signature's mass moves (total variation = L1 / 2). */
        double d = l1(ref, sig);
        fprintf(stderr, "invariance %-9s L1 %.7f, total variation %.5f%%\n",
                transform_names[w], d, 50 * d);
        CHECK(d / 2 < 1e-4);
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
    RUN(test_invariance);
    RUN(test_retrieval_invariance);
    return check_report();
}
