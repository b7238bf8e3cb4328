/*
 * test_repair.c - mesh/repair.c and mesh/triangulate.c: faces without area and unused
 * vertices leave the mesh the method sees exactly as it was without them, every result goes
 * back one value per input face (a dropped face takes a neighbour's), polygons (convex and
 * not) become triangles covering their area, and a mesh of too few faces with area is refused
 * with its name.
 */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* sphere with a face "0 0 1" and an unused vertex appended (the brief's zero-area face). */
static void sphere_with_junk(const tseg_mesh *sphere, tseg_mesh *out)
{
    memset(out, 0, sizeof *out);
    out->n_vertices = sphere->n_vertices + 1;
    out->n_faces = sphere->n_faces + 2;
    out->vertices = malloc((size_t)out->n_vertices * 3 * sizeof(double));
    out->faces = malloc((size_t)out->n_faces * 3 * sizeof(int32_t));
    memcpy(out->vertices, sphere->vertices, (size_t)sphere->n_vertices * 3 * sizeof(double));
    double *extra = out->vertices + 3 * (size_t)sphere->n_vertices;
    extra[0] = 5, extra[1] = 5, extra[2] = 5; /* far away: would move a bounding box */
    /* Faces: the sphere's first 10, then "0 0 1", the rest, then a collinear one. */
    int32_t *f = out->faces;
    memcpy(f, sphere->faces, 30 * sizeof(int32_t));
    f[30] = 0, f[31] = 0, f[32] = 1;
    memcpy(f + 33, sphere->faces + 30, (size_t)(sphere->n_faces - 10) * 3 * sizeof(int32_t));
    int32_t *last = f + 3 * (size_t)(out->n_faces - 1);
    last[0] = 2, last[1] = 2, last[2] = 3;
}

static void test_degenerate_faces_leave_the_surface(void)
{
    tseg_mesh sphere = {0}, junk = {0}, repaired = {0};
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(2, &sphere), TSEG_OK);
    sphere_with_junk(&sphere, &junk);
    CHECK_EQ(tseg_mesh_repair(&junk, "junk.off", NULL, &repaired, &err), TSEG_OK);
    /* Exactly the sphere: same vertices (the unused one was last), same triangles. */
    CHECK_EQ(repaired.n_vertices, sphere.n_vertices);
    CHECK_EQ(repaired.n_faces, sphere.n_faces);
    CHECK(memcmp(repaired.vertices, sphere.vertices,
                 (size_t)sphere.n_vertices * 3 * sizeof(double)) == 0);
    CHECK(memcmp(repaired.faces, sphere.faces, (size_t)sphere.n_faces * 3 * sizeof(int32_t)) == 0);
    CHECK(repaired.origin != NULL);
    CHECK_EQ(tseg_mesh_input_faces(&repaired), junk.n_faces);
    CHECK_EQ(tseg_mesh_hash(&repaired), tseg_mesh_hash(&sphere));

    /* Results per input face: a segmentation by triangle index parity. */
    int32_t *seg = malloc((size_t)repaired.n_faces * sizeof *seg);
    for (int32_t t = 0; t < repaired.n_faces; t++)
        seg[t] = t < 40 ? 0 : 1;
    int32_t *input = malloc((size_t)junk.n_faces * sizeof *input);
    tseg_mesh_to_input(&repaired, seg, input);
    CHECK_EQ(input[9], 0);
    CHECK_EQ(input[10], input[0]); /* "0 0 1" shares vertex 0 with face 0's neighbourhood */
    CHECK_EQ(input[11], 0);        /* the sphere's face 10 */
    CHECK_EQ(input[junk.n_faces - 2], 1);
    int32_t back[4000];
    tseg_mesh_from_input(&repaired, input, back);
    CHECK(memcmp(back, seg, (size_t)repaired.n_faces * sizeof *seg) == 0);
    /* The dropped faces' values come from a face sharing a vertex. */
    const int32_t *tri = repaired.faces + 3 * (size_t)repaired.origin->face_triangle[10];
    int shares = 0;
    for (int k = 0; k < 3; k++)
        shares |= tri[k] == 0 || tri[k] == 1;
    CHECK(shares);
    free(seg);
    free(input);
    tseg_mesh_free(&repaired);

    /* Nothing to repair: a copy without an origin. */
    CHECK_EQ(tseg_mesh_repair(&sphere, "s.off", NULL, &repaired, &err), TSEG_OK);
    CHECK(repaired.origin == NULL && repaired.n_faces == sphere.n_faces);
    tseg_mesh_free(&repaired);
    tseg_mesh_free(&junk);
    tseg_mesh_free(&sphere);
}

static void test_too_few_faces_refused(void)
{
    static const char one[] = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    tseg_mesh m = {0}, r = {0};
    tseg_error err;
    CHECK_EQ(tseg_mesh_load_memory("one.off", one, strlen(one), NULL, &m, &err), TSEG_OK);
    CHECK_EQ(tseg_mesh_repair(&m, "one.off", NULL, &r, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "one.off") && strstr(err.msg, "at least 4"));
    CHECK(r.faces == NULL && r.n_faces == 0);
    tseg_mesh_free(&m);
    /* Four faces, all on one line: no area at all. */
    static const char flat[] = "OFF\n3 4 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n3 1 2 0\n3 2 0 1\n"
                               "3 0 2 1\n";
    CHECK_EQ(tseg_mesh_load_memory("line.off", flat, strlen(flat), NULL, &m, &err), TSEG_OK);
    CHECK_EQ(tseg_mesh_repair(&m, "line.off", NULL, &r, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "line.off") && strstr(err.msg, "0 face(s) with area"));
    tseg_mesh_free(&m);
}

static double area_of(const tseg_mesh *m)
{
    return tseg_mesh_total_area(m);
}

static void test_polygons(void)
{
    /* An L-shaped hexagon (non-convex, area 3) and a convex pentagon, in the z = 0 plane. */
    static const char off[] = "OFF\n11 2 0\n"
                              "0 0 0\n2 0 0\n2 1 0\n1 1 0\n1 2 0\n0 2 0\n"
                              "10 0 0\n11 0 0\n11.5 1 0\n10.5 1.5 0\n9.5 1 0\n"
                              "6 0 1 2 3 4 5\n5 6 7 8 9 10\n";
    tseg_mesh m = {0};
    tseg_error err;
    CHECK_EQ(tseg_mesh_load_memory("poly.off", off, strlen(off), NULL, &m, &err), TSEG_OK);
    CHECK_EQ(m.n_faces, 4 + 3);
    CHECK(m.origin && m.origin->n_faces == 2);
    for (int32_t t = 0; t < 4; t++)
        CHECK_EQ(m.origin->triangle_face[t], 0);
    for (int32_t t = 4; t < 7; t++)
        CHECK_EQ(m.origin->triangle_face[t], 1);
    /* Every triangle keeps the polygon's orientation (+z) and they cover its area. */
    double *normals = malloc((size_t)m.n_faces * 3 * sizeof(double));
    tseg_mesh_face_normals(&m, normals);
    for (int32_t t = 0; t < m.n_faces; t++)
        CHECK_NEAR(normals[3 * t + 2], 1.0, 1e-12);
    free(normals);
    double *areas = malloc((size_t)m.n_faces * sizeof(double));
    tseg_mesh_face_areas(&m, areas);
    double l_area = areas[0] + areas[1] + areas[2] + areas[3];
    CHECK_NEAR(l_area, 3.0, 1e-12);
    free(areas);
    CHECK(area_of(&m) > 3.0);
    /* A quad per input face survives a copy. */
    tseg_mesh c = {0};
    CHECK_EQ(tseg_mesh_copy(&m, &c), TSEG_OK);
    CHECK(c.origin && c.origin->n_faces == 2 && c.origin->face_triangle[1] >= 4);
    tseg_mesh_free(&c);
    tseg_mesh_free(&m);
}

int main(void)
{
    RUN(test_degenerate_faces_leave_the_surface);
    RUN(test_too_few_faces_refused);
    RUN(test_polygons);
    return check_report();
}
