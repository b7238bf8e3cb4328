/* Tests mesh/hull.c: hulls of point sets whose hull is known (cube corners with points on the
   sides and inside, a sphere's vertices, random points), checked by volume, area, Euler's
   formula, closure (every edge used once each way) and containment; degenerate inputs; the
   depth of points inside. */
#include "check.h"
#include "tseg_mesh.h"

#include <string.h>

/* Volume (divergence theorem about the origin) and area of the hull's triangles. */
static void hull_measures(const tseg_hull *h, const double *p, double *out_volume,
                          double *out_area)
{
    double vol = 0, area = 0;
    for (int32_t f = 0; f < h->n_facets; f++) {
        const double *a = &p[3 * h->facets[3 * f]], *b = &p[3 * h->facets[3 * f + 1]],
                     *c = &p[3 * h->facets[3 * f + 2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        area += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
    }
    *out_volume = vol;
    *out_area = area;
}

/* Every directed edge appears once and its reverse once (a closed, consistently oriented
   surface); returns the number of distinct vertices used. */
static int32_t check_closed(const tseg_hull *h, int32_t n_points)
{
    int32_t n_bad = 0;
    for (int32_t f = 0; f < h->n_facets; f++)
        for (int e = 0; e < 3; e++) {
            int32_t a = h->facets[3 * f + e], b = h->facets[3 * f + (e + 1) % 3];
            int same = 0, reverse = 0;
            for (int32_t g = 0; g < h->n_facets; g++)
                for (int k = 0; k < 3; k++) {
                    int32_t x = h->facets[3 * g + k], y = h->facets[3 * g + (k + 1) % 3];
                    same += x == a && y == b;
                    reverse += x == b && y == a;
                }
            n_bad += same != 1 || reverse != 1;
        }
    CHECK_EQ(n_bad, 0);
    int32_t n_used = 0;
    for (int32_t i = 0; i < n_points; i++) {
        int used = 0;
        for (int32_t k = 0; k < 3 * h->n_facets; k++)
            used |= h->facets[k] == i;
        n_used += used;
    }
    return n_used;
}

/* Largest signed distance of any point above any facet plane (<= ~0 when all are inside). */
static double max_outside(const tseg_hull *h, int32_t n, const double *p)
{
    double worst = -INFINITY;
    for (int32_t i = 0; i < n; i++)
        for (int32_t f = 0; f < h->n_facets; f++) {
            const double *pl = &h->planes[4 * f];
            double d = pl[0] * p[3 * i] + pl[1] * p[3 * i + 1] + pl[2] * p[3 * i + 2] - pl[3];
            if (d > worst) worst = d;
        }
    return worst;
}

static void test_cube_with_inner_and_side_points(void)
{
    /* a box mesh sampled 4x4 per side: corners, edge and side points all lie on the hull */
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(2, 1, 3, 4, &box), TSEG_OK);
    int32_t n = box.n_vertices + 2;
    double *p = tseg_malloc_array((size_t)n * 3, sizeof *p);
    memcpy(p, box.vertices, (size_t)box.n_vertices * 3 * sizeof *p);
    double inner[6] = {0.1, 0.2, -0.3, -0.5, 0.1, 1.0};
    memcpy(&p[3 * box.n_vertices], inner, sizeof inner);
    tseg_hull h;
    tseg_error err;
    CHECK_EQ(tseg_hull_build(n, p, &h, &err), TSEG_OK);
    CHECK_EQ(h.dimension, 3);
    CHECK_EQ(h.n_facets, 12); /* only the 8 corners are vertices: 6 sides of 2 triangles */
    double vol, area;
    hull_measures(&h, p, &vol, &area);
    CHECK_NEAR(vol, 6.0, 1e-9);
    CHECK_NEAR(area, 2 * (2 * 1 + 2 * 3 + 1 * 3), 1e-9);
    CHECK_EQ(check_closed(&h, n), 8);
    CHECK(max_outside(&h, n, p) < 1e-9);
    /* depth: the centre is 0.5 from the nearest side (y), an inner point as computed */
    double centre[3] = {0, 0, 0};
    CHECK_NEAR(tseg_hull_depth(&h, centre), 0.5, 1e-12);
    CHECK_NEAR(tseg_hull_depth(&h, &inner[3]), 0.4, 1e-12); /* y = 0.1: 0.4 from y = 0.5 */
    CHECK_NEAR(tseg_hull_depth(&h, &box.vertices[0]), 0.0, 1e-12);
    double outside[3] = {5, 0, 0};
    CHECK_NEAR(tseg_hull_depth(&h, outside), 0.0, 0);
    tseg_hull_free(&h);
    tseg_hull_free(&h); /* idempotent */
    tseg_free(p);
    tseg_mesh_free(&box);
}

static void test_sphere_vertices_all_on_hull(void)
{
    tseg_mesh s = {0};
    CHECK_EQ(tseg_shape_sphere(3, &s), TSEG_OK);
    tseg_hull h;
    CHECK_EQ(tseg_hull_build(s.n_vertices, s.vertices, &h, NULL), TSEG_OK);
    /* a strictly convex vertex set: every point is a hull vertex, F = 2V - 4 */
    CHECK_EQ(h.n_facets, 2 * s.n_vertices - 4);
    CHECK_EQ(check_closed(&h, s.n_vertices), s.n_vertices);
    double vol, area, mesh_vol, mesh_area;
    tseg_hull mesh_as_hull = {3, s.n_faces, s.faces, NULL};
    hull_measures(&h, s.vertices, &vol, &area);
    hull_measures(&mesh_as_hull, s.vertices, &mesh_vol, &mesh_area);
    /* the hull of a convex polyhedron's vertices is that polyhedron */
    CHECK_NEAR(vol, mesh_vol, 1e-9);
    CHECK_NEAR(area, mesh_area, 1e-9);
    CHECK(max_outside(&h, s.n_vertices, s.vertices) < 1e-9);
    tseg_hull_free(&h);
    tseg_mesh_free(&s);
}

static void test_random_points(void)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, 7);
    enum { N = 2000 };
    static double p[N * 3];
    for (int i = 0; i < N * 3; i++)
        p[i] = tseg_rng_normal(&rng);
    tseg_hull h;
    CHECK_EQ(tseg_hull_build(N, p, &h, NULL), TSEG_OK);
    CHECK_EQ(h.dimension, 3);
    int32_t n_used = check_closed(&h, N);
    /* triangulated sphere-like surface: Euler V - E + F = 2 with E = 3F/2 */
    CHECK_EQ(n_used - 3 * h.n_facets / 2 + h.n_facets, 2);
    CHECK(n_used > 20 && n_used < N);
    CHECK(max_outside(&h, N, p) < 1e-9);
    double vol, area;
    hull_measures(&h, p, &vol, &area);
    CHECK(vol > 0);
    /* deterministic */
    tseg_hull h2;
    CHECK_EQ(tseg_hull_build(N, p, &h2, NULL), TSEG_OK);
    CHECK_EQ(h2.n_facets, h.n_facets);
    CHECK(memcmp(h2.facets, h.facets, (size_t)h.n_facets * 3 * sizeof(int32_t)) == 0);
    tseg_hull_free(&h);
    tseg_hull_free(&h2);
}

static void test_degenerate(void)
{
    tseg_hull h;
    double one[3] = {1, 2, 3};
    CHECK_EQ(tseg_hull_build(1, one, &h, NULL), TSEG_OK);
    CHECK_EQ(h.dimension, 0);
    CHECK_EQ(h.n_facets, 0);
    double line[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
    CHECK_EQ(tseg_hull_build(3, line, &h, NULL), TSEG_OK);
    CHECK_EQ(h.dimension, 1);
    /* a flat grid: dimension 2, depth 0 everywhere */
    double flat[5 * 5 * 3];
    for (int i = 0; i < 25; i++) {
        flat[3 * i] = i % 5;
        flat[3 * i + 1] = i / 5;
        flat[3 * i + 2] = 0.5 * (i % 5) + 0.25 * (i / 5); /* a tilted plane */
    }
    CHECK_EQ(tseg_hull_build(25, flat, &h, NULL), TSEG_OK);
    CHECK_EQ(h.dimension, 2);
    CHECK_EQ(h.n_facets, 0);
    CHECK_NEAR(tseg_hull_depth(&h, &flat[3 * 12]), 0.0, 0);
    CHECK_EQ(tseg_hull_build(0, NULL, &h, NULL), TSEG_OK);
    CHECK_EQ(h.n_facets, 0);
    double bad[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, NAN};
    tseg_error err;
    tseg_error_clear(&err);
    CHECK_EQ(tseg_hull_build(4, bad, &h, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "point 3") != NULL);
    /* a tetrahedron: exactly 4 facets, volume 1/6 */
    double tet[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    CHECK_EQ(tseg_hull_build(4, tet, &h, NULL), TSEG_OK);
    CHECK_EQ(h.n_facets, 4);
    double vol, area;
    hull_measures(&h, tet, &vol, &area);
    CHECK_NEAR(vol, 1.0 / 6.0, 1e-12);
    tseg_hull_free(&h);
}

static void test_noisy_sides(void)
{
    /* a cube's sides sampled on a 21 x 21 grid (distinct points, like a mesh's vertices) and
       moved by noise well above the coplanarity tolerance (or exactly flat): every run must
       give the cube */
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(1, 1, 1, 20, &box), TSEG_OK);
    int32_t n = box.n_vertices;
    double *p = tseg_malloc_array((size_t)n * 3, sizeof *p);
    int n_ok = 0;
    for (int seed = 0; seed < 20; seed++) {
        tseg_rng rng;
        tseg_rng_seed(&rng, (uint64_t)seed + 100);
        double noise = seed == 0 ? 0.0 : 1e-7 * (1 + 5 * tseg_rng_uniform(&rng));
        for (int32_t i = 0; i < 3 * n; i++)
            p[i] = box.vertices[i] + noise * (2 * tseg_rng_uniform(&rng) - 1);
        tseg_hull h;
        if (tseg_hull_build(n, p, &h, NULL) != TSEG_OK) continue;
        double vol, area;
        hull_measures(&h, p, &vol, &area);
        check_closed(&h, n);
        n_ok += fabs(vol - 1.0) < 1e-5 && fabs(area - 6.0) < 1e-5;
        CHECK(max_outside(&h, n, p) < 2e-4); /* within the largest joggle */
        tseg_hull_free(&h);
    }
    CHECK_EQ(n_ok, 20);
    tseg_free(p);
    tseg_mesh_free(&box);
}

int main(void)
{
    RUN(test_cube_with_inner_and_side_points);
    RUN(test_sphere_vertices_all_on_hull);
    RUN(test_random_points);
    RUN(test_degenerate);
    RUN(test_noisy_sides);
    return check_report();
}
