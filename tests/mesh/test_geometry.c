/* Tests mesh/geometry.c: areas, normals, centroids, average radius, bbox diagonal. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>

#define TEST_PI 3.14159265358979323846

static void test_box(void)
{
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(1, 1, 1, 1, &box), TSEG_OK);
    CHECK_EQ(box.n_faces, 12);
    CHECK_NEAR(tseg_mesh_total_area(&box), 6.0, 1e-12);
    CHECK_NEAR(tseg_mesh_bbox_diagonal(&box), sqrt(3.0), 1e-12);
    double areas[12], normals[36], centroids[36];
    tseg_mesh_face_areas(&box, areas);
    tseg_mesh_face_normals(&box, normals);
    tseg_mesh_face_centroids(&box, centroids);
    for (int f = 0; f < 12; f++) {
        CHECK_NEAR(areas[f], 0.5, 1e-12);
        /* Outward: the normal points the same way as the centroid (box centred at 0). */
        double d = normals[3 * f] * centroids[3 * f] + normals[3 * f + 1] * centroids[3 * f + 1] +
                   normals[3 * f + 2] * centroids[3 * f + 2];
        CHECK(d > 0.1);
        double len =
            sqrt(normals[3 * f] * normals[3 * f] + normals[3 * f + 1] * normals[3 * f + 1] +
                 normals[3 * f + 2] * normals[3 * f + 2]);
        CHECK_NEAR(len, 1.0, 1e-12);
    }
    tseg_mesh_free(&box);
    /* A 2x4x6 box scaled: area 2*(8+12+24) = 88, diagonal sqrt(56). */
    CHECK_EQ(tseg_shape_box(2, 4, 6, 3, &box), TSEG_OK);
    CHECK_NEAR(tseg_mesh_total_area(&box), 88.0, 1e-9);
    CHECK_NEAR(tseg_mesh_bbox_diagonal(&box), sqrt(56.0), 1e-12);
    tseg_mesh_free(&box);
}

static void test_sphere_radius(void)
{
    tseg_mesh s = {0};
    CHECK_EQ(tseg_shape_sphere(4, &s), TSEG_OK);
    CHECK_NEAR(tseg_mesh_total_area(&s), 4 * TEST_PI, 4 * TEST_PI * 0.01);
    /* Face centroids sit slightly inside the unit sphere. */
    double r = tseg_mesh_average_radius(&s);
    CHECK(r < 1.0 && r > 0.99);
    /* Translation and scale: R scales, does not move. */
    double rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {5, -3, 2};
    tseg_mesh_transform(&s, rot, 2.0, t);
    CHECK_NEAR(tseg_mesh_average_radius(&s), 2 * r, 1e-9);
    tseg_mesh_free(&s);
}

static void test_degenerate(void)
{
    double v[9] = {0, 0, 0, 1, 0, 0, 2, 0, 0};
    int32_t f[3] = {0, 1, 2};
    tseg_mesh m = {3, 1, v, f, NULL};
    double n[3] = {9, 9, 9}, a = -1;
    tseg_mesh_face_normals(&m, n);
    tseg_mesh_face_areas(&m, &a);
    CHECK(n[0] == 0 && n[1] == 0 && n[2] == 0);
    CHECK(a == 0);
    /* Zero total area: average radius stays finite (uniform face weights). */
    CHECK(isfinite(tseg_mesh_average_radius(&m)));
}

int main(void)
{
    RUN(test_box);
    RUN(test_sphere_radius);
    RUN(test_degenerate);
    return check_report();
}
