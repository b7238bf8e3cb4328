/*
 * test_parts.c - describe/parts.c: the descriptor of a union of parts equals the descriptor
 * of its faces (tseg_describe_segment, faces in any order) bit for bit, for unions large and
 * tiny (the centroid path); bad part lists are refused.
 */
#include "check.h"
#include "tseg_describe.h"
#include "tseg_mesh.h"

#include <stdlib.h>
#include <string.h>

static uint64_t next(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static void test_union_equals_faces(void)
{
    tseg_mesh mesh = {0};
    tseg_topology topo;
    tseg_error err;
    memset(&topo, 0, sizeof topo);
    int32_t *arm = NULL;
    double dirs[12] = {1, 0, 0, -0.5, 0.8, 0.1, -0.4, -0.7, 0.3, 0.1, 0.2, -0.95};
    double lens[4] = {1.0, 0.7, 1.2, 0.5};
    CHECK_EQ(tseg_shape_star(3, 4, dirs, lens, 6.0, 0.1, &mesh, &arm), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&mesh, &topo, &err), TSEG_OK);
    tseg_describe_params params;
    tseg_describe_params_init(&params);
    tseg_describe_context *ctx = NULL;
    CHECK_EQ(tseg_describe_context_create(&mesh, &topo, &params, NULL, &ctx, &err), TSEG_OK);
    if (!ctx) return;
    const int32_t n = mesh.n_faces;

    /* 24 parts: by arm and a pseudo-random strip of faces; parts 22 and 23 single faces. */
    enum { N_PARTS = 24 };
    int32_t *face_part = malloc(sizeof *face_part * (size_t)n);
    uint64_t seed = 0x9e3779b97f4a7c15ULL;
    for (int32_t f = 0; f < n; f++)
        face_part[f] = (int32_t)(((arm[f] + 1) * 5 + (int32_t)(next(&seed) % 5)) % 22);
    face_part[7] = 22;
    face_part[n - 3] = 23;
    tseg_describe_parts *parts = NULL;
    CHECK_EQ(tseg_describe_parts_create(ctx, face_part, N_PARTS, &parts), TSEG_OK);

    int32_t *faces = malloc(sizeof *faces * (size_t)n);
    double by_union[TSEG_DESCRIBE_DIMS], by_faces[TSEG_DESCRIBE_DIMS];
    int n_equal = 0, n_tiny = 0, n_trials = 120;
    for (int trial = 0; trial < n_trials && parts; trial++) {
        int32_t ids[N_PARTS], n_ids = 0;
        if (trial == 0) {
            ids[n_ids++] = 22; /* one face */
        } else if (trial == 1) {
            ids[n_ids++] = 23;
            ids[n_ids++] = 22; /* two faces */
        } else if (trial == 2) {
            for (int32_t p = N_PARTS - 1; p >= 0; p--) ids[n_ids++] = p; /* everything */
        } else {
            for (int32_t p = 0; p < N_PARTS; p++)
                if (next(&seed) % 3 == 0) ids[n_ids++] = p;
            for (int32_t i = n_ids - 1; i > 0; i--) { /* any order */
                int32_t j = (int32_t)(next(&seed) % (uint64_t)(i + 1)), t = ids[i];
                ids[i] = ids[j];
                ids[j] = t;
            }
        }
        uint8_t in[N_PARTS] = {0};
        for (int32_t i = 0; i < n_ids; i++) in[ids[i]] = 1;
        int32_t m = 0;
        for (int32_t f = n - 1; f >= 0; f--) /* descending: the face path sorts them */
            if (in[face_part[f]]) faces[m++] = f;
        n_tiny += m < params.min_segment_points;
        CHECK_EQ(tseg_describe_union(parts, ids, n_ids, by_union), TSEG_OK);
        CHECK_EQ(tseg_describe_segment(ctx, faces, m, by_faces), TSEG_OK);
        n_equal += memcmp(by_union, by_faces, sizeof by_union) == 0;
    }
    CHECK_EQ(n_equal, n_trials);
    CHECK(n_tiny >= 2);

    /* Refused: a part twice, a part out of range, a partition with a bad part. */
    int32_t twice[2] = {3, 3}, out[1] = {N_PARTS};
    CHECK_EQ(tseg_describe_union(parts, twice, 2, by_union), TSEG_INVAL);
    CHECK_EQ(tseg_describe_union(parts, out, 1, by_union), TSEG_INVAL);
    CHECK_EQ(tseg_describe_union(parts, NULL, 0, by_union), TSEG_OK);
    for (int i = 0; i < TSEG_DESCRIBE_DIMS; i++) CHECK_EQ(by_union[i], 0.0);
    face_part[5] = N_PARTS;
    tseg_describe_parts *bad = NULL;
    CHECK_EQ(tseg_describe_parts_create(ctx, face_part, N_PARTS, &bad), TSEG_INVAL);
    CHECK(bad == NULL);

    tseg_describe_parts_destroy(parts);
    free(faces);
    free(face_part);
    tseg_free(arm);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
}

int main(void)
{
    RUN(test_union_equals_faces);
    return check_report();
}
