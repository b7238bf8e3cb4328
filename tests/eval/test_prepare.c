/* Tests eval/prepare.c: per-mesh data (areas, average radius), per-segmentation data (compact
   ids, segment sizes, cut vertices) and the distance field from the cut vertices against Floyd-Warshall. */
#include "check.h"
#include "eval_ref.h"
#include "../../eval/eval_int.h"

#include <math.h>
#include <string.h>

static void test_mesh_data(void)
{
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(2, 1, 1, 2, &box), TSEG_OK);
    tseg_eval_mesh *em = NULL;
    tseg_error err;
    CHECK_EQ(tseg_eval_mesh_create(&box, &em, &err), TSEG_OK);
    CHECK_EQ(tseg_eval_mesh_n_faces(em), box.n_faces);
    CHECK_EQ(tseg_eval_mesh_n_vertices(em), box.n_vertices);
    CHECK_NEAR(tseg_eval_mesh_total_area(em), 2 * (2 + 2 + 1), 1e-12);
    CHECK_NEAR(tseg_eval_mesh_average_radius(em), ref_avg_radius(&box), 1e-12);
    double sum = 0;
    for (int32_t f = 0; f < box.n_faces; f++) sum += tseg_eval_mesh_face_areas(em)[f];
    CHECK_NEAR(sum, 10.0, 1e-12);
    tseg_eval_mesh_destroy(em);
    /* Bad meshes. */
    tseg_mesh empty = {0};
    CHECK_EQ(tseg_eval_mesh_create(&empty, &em, &err), TSEG_FORMAT);
    box.faces[4] = box.n_vertices + 3;
    CHECK_EQ(tseg_eval_mesh_create(&box, &em, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "face 1") != NULL);
    CHECK(em == NULL);
    tseg_mesh_free(&box);
}

static void test_seg_data(void)
{
    tseg_mesh sphere = {0};
    CHECK_EQ(tseg_shape_sphere(1, &sphere), TSEG_OK);
    tseg_eval_mesh *em = NULL;
    tseg_error err;
    CHECK_EQ(tseg_eval_mesh_create(&sphere, &em, &err), TSEG_OK);
    int32_t nf = sphere.n_faces;
    int32_t ids[80];
    double c[240];
    tseg_mesh_face_centroids(&sphere, c);
    for (int32_t f = 0; f < nf; f++) ids[f] = c[3 * f + 2] > 0 ? -5 : 2000000000;
    tseg_eval_seg *s = NULL;
    CHECK_EQ(tseg_eval_seg_create(em, ids, &s, &err), TSEG_OK);
    CHECK_EQ(tseg_eval_seg_n_segments(s), 2);
    /* order kept: -5 -> 0 */
    for (int32_t f = 0; f < nf; f++) CHECK_EQ(s->ids[f], ids[f] == -5 ? 0 : 1);
    CHECK_EQ(s->seg_size[0] + s->seg_size[1], nf);
    CHECK_NEAR(s->seg_area[0] + s->seg_area[1], tseg_eval_mesh_total_area(em), 1e-12);
    for (int32_t i = 0; i < 2; i++)
        for (int32_t k = s->seg_start[i]; k < s->seg_start[i + 1]; k++)
            CHECK_EQ(s->ids[s->seg_faces[k]], i);
    /* Cut vertices equal the brute-force set. */
    unsigned char ref[42];
    ref_cut_vertices(&sphere, ids, ref);
    int n_ref = 0;
    for (int v = 0; v < sphere.n_vertices; v++) n_ref += ref[v];
    CHECK_EQ(tseg_eval_seg_n_cut_vertices(s), n_ref);
    for (int32_t k = 0; k < s->n_cut; k++) CHECK(ref[s->cut[k]]);
    /* The distance field equals the nearest cut vertex by Floyd-Warshall. */
    double *apsp = ref_all_pairs(&sphere);
    int32_t nv = sphere.n_vertices;
    for (int32_t v = 0; v < nv; v++) {
        double best = INFINITY;
        for (int32_t w = 0; w < nv; w++)
            if (ref[w] && apsp[v * nv + w] < best) best = apsp[v * nv + w];
        CHECK_NEAR(s->dist[v], best, 1e-12);
    }
    free(apsp);
    tseg_eval_seg_destroy(s);
    /* One segment: no cut, no distance field. */
    for (int32_t f = 0; f < nf; f++) ids[f] = 9;
    CHECK_EQ(tseg_eval_seg_create(em, ids, &s, &err), TSEG_OK);
    CHECK_EQ(tseg_eval_seg_n_cut_vertices(s), 0);
    CHECK(s->dist == NULL);
    tseg_eval_seg_destroy(s);
    /* Every face: every vertex is a cut vertex at distance 0. */
    tseg_eval_fill_every(nf, ids);
    CHECK_EQ(tseg_eval_seg_create(em, ids, &s, &err), TSEG_OK);
    CHECK_EQ(tseg_eval_seg_n_segments(s), nf);
    CHECK_EQ(tseg_eval_seg_n_cut_vertices(s), sphere.n_vertices);
    tseg_eval_seg_destroy(s);
    tseg_eval_mesh_destroy(em);
    tseg_mesh_free(&sphere);
}

static void test_dijkstra_unreachable(void)
{
    /* Two separate triangles: distances from vertex 0 reach only the first. */
    double v[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5, 6, 5, 5, 5, 6, 5};
    int32_t fc[6] = {0, 1, 2, 3, 4, 5};
    tseg_mesh m = {6, 2, v, fc, NULL};
    tseg_topology topo;
    tseg_error err;
    CHECK_EQ(tseg_topology_build(&m, &topo, &err), TSEG_OK);
    double d[6];
    int32_t src[1] = {0};
    CHECK_EQ(tseg_geodesic_vertex_dijkstra(&topo, src, 1, d), TSEG_OK);
    CHECK_NEAR(d[0], 0, 0);
    CHECK_NEAR(d[1], 1, 1e-15);
    CHECK_NEAR(d[2], 1, 1e-15);
    CHECK(isinf(d[3]) && isinf(d[5]));
    tseg_topology_free(&topo);
}

static void test_alloc_failures(void)
{
    tseg_mesh sphere = {0};
    CHECK_EQ(tseg_shape_sphere(2, &sphere), TSEG_OK);
    int32_t *ids = tseg_malloc_array((size_t)sphere.n_faces, sizeof *ids);
    for (int32_t f = 0; f < sphere.n_faces; f++) ids[f] = (f * 7) % 5 + 100000 * (f % 2);
    int ok = 0;
    for (long n = 0; n < 300 && !ok; n++) {
        tseg_eval_mesh *em = NULL;
        tseg_eval_seg *s = NULL;
        tseg_error err;
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_eval_mesh_create(&sphere, &em, &err);
        if (rc == TSEG_OK) rc = tseg_eval_seg_create(em, ids, &s, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK) {
            ok = 1;
            CHECK_EQ(tseg_eval_seg_n_segments(s), 10);
        } else {
            CHECK_EQ(rc, TSEG_NOMEM);
            CHECK(s == NULL);
        }
        tseg_eval_seg_destroy(s);
        tseg_eval_mesh_destroy(em);
    }
    CHECK(ok);
    tseg_free(ids);
    tseg_mesh_free(&sphere);
}

int main(void)
{
    RUN(test_mesh_data);
    RUN(test_seg_data);
    RUN(test_dijkstra_unreachable);
    RUN(test_alloc_failures);
    return check_report();
}
