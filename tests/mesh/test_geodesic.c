/* Tests mesh/geodesic.c: fast-marching face distances (bounds against the straight line and
   the dual-graph path, exact on flat faces, antipodal distance on spheres), vertex-graph
   Dijkstra against brute force, multiple sources, unreachable faces, bad arguments. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <string.h>

#define TEST_PI 3.14159265358979323846

/* Bellman-Ford on the dual graph (centroid - edge midpoint - centroid): the length of an
   actual path on the surface, so an upper bound for the geodesic distance. */
static void brute_dual(const tseg_mesh *m, const tseg_topology *t, int32_t src, double *d)
{
    int n = m->n_faces;
    double *c = tseg_malloc_array((size_t)n * 3, sizeof *c);
    tseg_mesh_face_centroids(m, c);
    for (int i = 0; i < n; i++)
        d[i] = INFINITY;
    d[src] = 0;
    for (int changed = 1; changed;) {
        changed = 0;
        for (int f = 0; f < n; f++) {
            if (!isfinite(d[f])) continue;
            for (int e = 0; e < 3; e++) {
                int g = t->face_neighbors[3 * f + e];
                if (g < 0) continue;
                const double *a = m->vertices + 3 * m->faces[3 * f + e];
                const double *b = m->vertices + 3 * m->faces[3 * f + (e + 1) % 3];
                double mid[3] = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
                double w = sqrt(pow(c[3 * f] - mid[0], 2) + pow(c[3 * f + 1] - mid[1], 2) +
                                pow(c[3 * f + 2] - mid[2], 2)) +
                           sqrt(pow(c[3 * g] - mid[0], 2) + pow(c[3 * g + 1] - mid[1], 2) +
                                pow(c[3 * g + 2] - mid[2], 2));
                if (d[f] + w < d[g] - 1e-15) {
                    d[g] = d[f] + w;
                    changed = 1;
                }
            }
        }
    }
    tseg_free(c);
}

static double centroid_dist(const double *c, int32_t f, int32_t g)
{
    return sqrt(pow(c[3 * f] - c[3 * g], 2) + pow(c[3 * f + 1] - c[3 * g + 1], 2) +
                pow(c[3 * f + 2] - c[3 * g + 2], 2));
}

static void test_bounds(void)
{
    tseg_mesh m = {0};
    tseg_topology t;
    tseg_error err;
    int32_t *part = NULL;
    CHECK_EQ(tseg_shape_dumbbell(2, &m, &part), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&m, &t, &err), TSEG_OK);
    double *d = tseg_malloc_array((size_t)m.n_faces, sizeof *d);
    double *ref = tseg_malloc_array((size_t)m.n_faces, sizeof *ref);
    double *c = tseg_malloc_array((size_t)m.n_faces * 3, sizeof *c);
    tseg_mesh_face_centroids(&m, c);
    int32_t srcs[3] = {0, 17, m.n_faces - 1};
    for (int k = 0; k < 3; k++) {
        CHECK_EQ(tseg_geodesic_from_faces(&m, &t, &srcs[k], 1, d), TSEG_OK);
        brute_dual(&m, &t, srcs[k], ref);
        int below_chord = 0, above_dual = 0;
        double ratio = 0;
        for (int f = 0; f < m.n_faces; f++) {
            if (d[f] < centroid_dist(c, f, srcs[k]) - 1e-9) below_chord++;
            if (d[f] > ref[f] * 1.03 + 1e-12) above_dual++;
            if (ref[f] > 0) ratio += d[f] / ref[f];
        }
        CHECK_EQ(below_chord, 0);
        CHECK_EQ(above_dual, 0);
        /* On average clearly shorter than the zig-zagging dual-graph paths. */
        CHECK(ratio / (m.n_faces - 1) < 0.97);
        CHECK(d[srcs[k]] == 0);
    }
    /* A few sources: exactly the pointwise minimum of the single-source fields. */
    double *a = tseg_malloc_array((size_t)m.n_faces, sizeof *a);
    double *b = tseg_malloc_array((size_t)m.n_faces, sizeof *b);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, &srcs[0], 1, a), TSEG_OK);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, &srcs[2], 1, b), TSEG_OK);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, srcs, 3, d), TSEG_OK);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, &srcs[1], 1, ref), TSEG_OK);
    int bad = 0;
    for (int f = 0; f < m.n_faces; f++)
        if (d[f] != fmin(fmin(a[f], b[f]), ref[f])) bad++;
    CHECK_EQ(bad, 0);
    CHECK(d[0] == 0 && d[17] == 0);
    /* Bad arguments. */
    int32_t out_of_range = m.n_faces;
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, &out_of_range, 1, d), TSEG_INVAL);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, srcs, -1, d), TSEG_INVAL);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, NULL, 0, d), TSEG_OK);
    CHECK(isinf(d[0]));
    for (long n = 0; n < 9; n++) {
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_geodesic_from_faces(&m, &t, srcs, 1, d);
        tseg_alloc_fail_after(-1);
        CHECK_EQ(rc, TSEG_NOMEM);
    }
    tseg_free(a);
    tseg_free(b);
    tseg_free(c);
    tseg_free(d);
    tseg_free(ref);
    tseg_free(part);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

static void test_region(void)
{
    /* Many sources (a region: the faces of the left bulb): one joint march, close to the
       minimum of single-source runs over the region. */
    tseg_mesh m = {0};
    tseg_topology t;
    tseg_error err;
    int32_t *part = NULL;
    CHECK_EQ(tseg_shape_dumbbell(3, &m, &part), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&m, &t, &err), TSEG_OK);
    double *d = tseg_malloc_array((size_t)m.n_faces, sizeof *d);
    double *a = tseg_malloc_array((size_t)m.n_faces, sizeof *a);
    double *ref = tseg_malloc_array((size_t)m.n_faces, sizeof *ref);
    int32_t *region = tseg_malloc_array((size_t)m.n_faces, sizeof *region);
    int n_region = 0;
    for (int f = 0; f < m.n_faces; f++)
        if (part[f] == 0) region[n_region++] = f;
    CHECK(n_region > 16);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, region, n_region, d), TSEG_OK);
    for (int f = 0; f < m.n_faces; f++)
        ref[f] = INFINITY;
    for (int i = 0; i < n_region; i++) {
        CHECK_EQ(tseg_geodesic_from_faces(&m, &t, &region[i], 1, a), TSEG_OK);
        for (int f = 0; f < m.n_faces; f++)
            ref[f] = fmin(ref[f], a[f]);
    }
    double worst = 0, mean = 0, longest = 0;
    int n_out = 0;
    for (int f = 0; f < m.n_faces; f++)
        longest = fmax(longest, ref[f]);
    for (int f = 0; f < m.n_faces; f++) {
        if (part[f] == 0) {
            CHECK(d[f] == 0);
            continue;
        }
        worst = fmax(worst, fabs(d[f] - ref[f]) / longest);
        mean += fabs(d[f] - ref[f]) / ref[f];
        n_out++;
    }
    /* Near a set of point sources the true front is a chain of small arcs that first-order
       marching on corners smooths over: the joint march runs a little long there (~2% on this
       1280-face dumbbell, ~7% on the 320-face one). */
    fprintf(stderr,
            "   region of %d faces vs the minimum of single runs: mean relative "
            "difference %.4f, worst %.4f of the longest distance\n",
            n_region, mean / n_out, worst);
    CHECK(mean / n_out < 0.03);
    CHECK(worst < 0.05);
    tseg_free(d);
    tseg_free(a);
    tseg_free(ref);
    tseg_free(region);
    tseg_free(part);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

static void test_flat(void)
{
    /* On one flat side of a box the surface distance is the straight line. */
    tseg_mesh m = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(1, 1, 1, 10, &m), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&m, &t, &err), TSEG_OK);
    double *c = tseg_malloc_array((size_t)m.n_faces * 3, sizeof *c);
    double *n = tseg_malloc_array((size_t)m.n_faces * 3, sizeof *n);
    double *d = tseg_malloc_array((size_t)m.n_faces, sizeof *d);
    tseg_mesh_face_centroids(&m, c);
    tseg_mesh_face_normals(&m, n);
    int32_t src = -1;
    for (int f = 0; f < m.n_faces && src < 0; f++)
        if (n[3 * f + 2] > 0.5 && c[3 * f] < -0.4 && c[3 * f + 1] < -0.4) src = f;
    CHECK(src >= 0);
    CHECK_EQ(tseg_geodesic_from_faces(&m, &t, &src, 1, d), TSEG_OK);
    double worst = 0, mean = 0;
    int n_top = 0;
    for (int f = 0; f < m.n_faces; f++) {
        if (!(n[3 * f + 2] > 0.5) || f == src) continue;
        double e = centroid_dist(c, f, src);
        worst = fmax(worst, fabs(d[f] - e) / e);
        mean += fabs(d[f] - e) / e;
        n_top++;
    }
    mean /= n_top;
    fprintf(stderr, "   flat: relative error mean %.5f, worst %.5f over %d faces\n", mean, worst,
            n_top);
    CHECK(n_top == 199);
    /* First-order fast marching: exact where the front crosses triangles cleanly, a few
       percent where it runs along grid lines next to the source. */
    CHECK(mean < 0.01);
    CHECK(worst < 0.04);
    tseg_free(c);
    tseg_free(n);
    tseg_free(d);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

static void test_sphere_antipodal(void)
{
    tseg_mesh s = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(5, &s), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&s, &t, &err), TSEG_OK);
    double *c = tseg_malloc_array((size_t)s.n_faces * 3, sizeof *c);
    double *d = tseg_malloc_array((size_t)s.n_faces, sizeof *d);
    tseg_mesh_face_centroids(&s, c);
    int32_t top = 0, bottom = 0;
    for (int f = 0; f < s.n_faces; f++) {
        if (c[3 * f + 2] > c[3 * top + 2]) top = f;
        if (c[3 * f + 2] < c[3 * bottom + 2]) bottom = f;
    }
    CHECK_EQ(tseg_geodesic_from_faces(&s, &t, &top, 1, d), TSEG_OK);
    fprintf(stderr, "   icosphere antipodal distance %.4f (pi = %.4f)\n", d[bottom], TEST_PI);
    CHECK(fabs(d[bottom] - TEST_PI) < 0.05 * TEST_PI);
    /* Every distance is at least the straight chord and at most ~pi. */
    int bad = 0;
    for (int f = 0; f < s.n_faces; f++) {
        double chord = sqrt(pow(c[3 * f] - c[3 * top], 2) + pow(c[3 * f + 1] - c[3 * top + 1], 2) +
                            pow(c[3 * f + 2] - c[3 * top + 2], 2));
        if (d[f] < chord - 1e-12 || d[f] > 1.02 * TEST_PI) bad++;
    }
    CHECK_EQ(bad, 0);
    tseg_free(c);
    tseg_free(d);
    tseg_topology_free(&t);
    tseg_mesh_free(&s);
}

static void test_vertex_dijkstra(void)
{
    tseg_mesh m = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(1, 2, 3, 3, &m), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&m, &t, &err), TSEG_OK);
    int n = m.n_vertices;
    double *d = tseg_malloc_array((size_t)n, sizeof *d);
    double *ref = tseg_malloc_array((size_t)n, sizeof *ref);
    int32_t src[2] = {0, n - 1};
    CHECK_EQ(tseg_geodesic_vertex_dijkstra(&t, src, 2, d), TSEG_OK);
    /* Bellman-Ford over the face edges directly. */
    for (int v = 0; v < n; v++)
        ref[v] = INFINITY;
    ref[0] = ref[n - 1] = 0;
    for (int changed = 1; changed;) {
        changed = 0;
        for (int f = 0; f < m.n_faces; f++)
            for (int e = 0; e < 3; e++) {
                int a = m.faces[3 * f + e], b = m.faces[3 * f + (e + 1) % 3];
                const double *pa = m.vertices + 3 * a, *pb = m.vertices + 3 * b;
                double w =
                    sqrt(pow(pa[0] - pb[0], 2) + pow(pa[1] - pb[1], 2) + pow(pa[2] - pb[2], 2));
                if (ref[a] + w < ref[b] - 1e-15) {
                    ref[b] = ref[a] + w;
                    changed = 1;
                }
                if (ref[b] + w < ref[a] - 1e-15) {
                    ref[a] = ref[b] + w;
                    changed = 1;
                }
            }
    }
    double worst = 0;
    for (int v = 0; v < n; v++)
        worst = fmax(worst, fabs(d[v] - ref[v]));
    CHECK(worst < 1e-9);
    int32_t bad_src = n;
    CHECK_EQ(tseg_geodesic_vertex_dijkstra(&t, &bad_src, 1, d), TSEG_INVAL);
    tseg_alloc_fail_after(0);
    CHECK_EQ(tseg_geodesic_vertex_dijkstra(&t, src, 1, d), TSEG_NOMEM);
    tseg_alloc_fail_after(-1);
    tseg_free(d);
    tseg_free(ref);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

static void test_unreachable(void)
{
    double v[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0};
    int32_t f[6] = {0, 1, 2, 3, 4, 5};
    tseg_mesh two = {6, 2, v, f, NULL};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_topology_build(&two, &t, &err), TSEG_OK);
    double d[6];
    int32_t s = 0;
    CHECK_EQ(tseg_geodesic_from_faces(&two, &t, &s, 1, d), TSEG_OK);
    CHECK(d[0] == 0 && isinf(d[1]));
    CHECK_EQ(tseg_geodesic_vertex_dijkstra(&t, &s, 1, d), TSEG_OK);
    CHECK(d[0] == 0 && d[1] == 1 && isinf(d[3]));
    tseg_topology_free(&t);
}

int main(void)
{
    RUN(test_bounds);
    RUN(test_region);
    RUN(test_flat);
    RUN(test_sphere_antipodal);
    RUN(test_vertex_dijkstra);
    RUN(test_unreachable);
    return check_report();
}
