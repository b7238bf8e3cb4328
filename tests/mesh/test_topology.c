/* Tests mesh/topology.c: adjacency, dihedral signs, vertex graph, components, repairs. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <string.h>

#define TEST_PI 3.14159265358979323846

static int32_t n_edges(const tseg_topology *t)
{
    return t->vertex_adj_start[t->n_vertices] / 2;
}

/* Adjacency must be symmetric and CSR lists sorted, symmetric, with correct lengths. */
static void check_consistent(const tseg_mesh *m, const tseg_topology *t)
{
    int bad = 0;
    for (int32_t f = 0; f < m->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = t->face_neighbors[3 * f + e];
            if (g < 0) continue;
            int back = 0;
            for (int k = 0; k < 3; k++)
                if (t->face_neighbors[3 * g + k] == f) {
                    back = 1;
                    if (fabs(t->dihedral[3 * g + k] - t->dihedral[3 * f + e]) > 1e-12) bad++;
                }
            if (!back) bad++;
        }
    for (int32_t v = 0; v < m->n_vertices; v++)
        for (int32_t k = t->vertex_adj_start[v]; k < t->vertex_adj_start[v + 1]; k++) {
            int32_t u = t->vertex_adj[k];
            if (k > t->vertex_adj_start[v] && t->vertex_adj[k - 1] >= u) bad++;
            const double *a = m->vertices + 3 * v, *b = m->vertices + 3 * u;
            double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                            (a[2] - b[2]) * (a[2] - b[2]));
            if (fabs(d - t->vertex_adj_length[k]) > 1e-12) bad++;
            int found = 0;
            for (int32_t j = t->vertex_adj_start[u]; j < t->vertex_adj_start[u + 1]; j++)
                if (t->vertex_adj[j] == v) found = 1;
            if (!found) bad++;
        }
    CHECK_EQ(bad, 0);
}

static void test_cube(void)
{
    tseg_mesh box = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(2, 2, 2, 1, &box), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&box, &t, &err), TSEG_OK);
    CHECK_EQ(n_edges(&t), 18);
    CHECK_EQ(t.n_boundary_edges, 0);
    CHECK_EQ(t.n_nonmanifold_edges, 0);
    CHECK_EQ(t.n_components, 1);
    int n_right = 0, n_flat = 0, other = 0;
    for (int i = 0; i < 36; i++) {
        CHECK(t.face_neighbors[i] >= 0);
        if (fabs(t.dihedral[i] - TEST_PI / 2) < 1e-9)
            n_right++;
        else if (fabs(t.dihedral[i]) < 1e-9)
            n_flat++;
        else
            other++;
        CHECK_NEAR(t.edge_length[i], t.dihedral[i] != 0 ? 2.0 : 2.0 * sqrt(2.0), 1e-12);
    }
    CHECK_EQ(n_right, 24); /* 12 cube edges, seen from both sides, convex: +pi/2 */
    CHECK_EQ(n_flat, 12);  /* 6 diagonals */
    CHECK_EQ(other, 0);
    check_consistent(&box, &t);
    tseg_topology_free(&t);
    tseg_topology_free(&t);
    tseg_mesh_free(&box);
}

static void test_sphere_and_dumbbell(void)
{
    tseg_mesh s = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(3, &s), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&s, &t, &err), TSEG_OK);
    CHECK_EQ(s.n_vertices - n_edges(&t) + s.n_faces, 2); /* Euler characteristic */
    double min_d = 1e9;
    for (int i = 0; i < 3 * s.n_faces; i++)
        if (t.dihedral[i] < min_d) min_d = t.dihedral[i];
    CHECK(min_d > 0); /* a sphere is convex everywhere */
    check_consistent(&s, &t);
    tseg_topology_free(&t);
    tseg_mesh_free(&s);

    int32_t *part = NULL;
    CHECK_EQ(tseg_shape_dumbbell(3, &s, &part), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&s, &t, &err), TSEG_OK);
    CHECK_EQ(t.n_components, 1);
    /* Concave creases exist where the neck meets a bulb, and the strongest ones are on faces
       next to a neck/bulb boundary or in the neck itself. */
    double most_concave = 0;
    int32_t where = -1;
    for (int i = 0; i < 3 * s.n_faces; i++)
        if (t.dihedral[i] < most_concave) {
            most_concave = t.dihedral[i];
            where = i / 3;
        }
    CHECK(most_concave < -0.1);
    CHECK(where >= 0 && part != NULL);
    if (where >= 0 && part) {
        int near_neck = part[where] == 1;
        for (int e = 0; e < 3; e++) {
            int32_t g = t.face_neighbors[3 * where + e];
            if (g >= 0 && part[g] == 1) near_neck = 1;
        }
        CHECK(near_neck);
    }
    tseg_free(part);
    tseg_topology_free(&t);
    tseg_mesh_free(&s);
}

static void test_two_boxes(void)
{
    tseg_mesh a = {0}, b = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(1, 1, 1, 2, &a), TSEG_OK);
    CHECK_EQ(tseg_shape_box(1, 1, 1, 1, &b), TSEG_OK);
    double v[3 * 200];
    int32_t f[3 * 200];
    int32_t nv = a.n_vertices + b.n_vertices, nf = a.n_faces + b.n_faces;
    CHECK(nv <= 200 && nf <= 200);
    memcpy(v, a.vertices, sizeof(double) * 3 * (size_t)a.n_vertices);
    memcpy(f, b.faces, sizeof(int32_t) * 3 * (size_t)b.n_faces);
    for (int i = 0; i < 3 * b.n_vertices; i++)
        v[3 * a.n_vertices + i] = b.vertices[i] + 5.0;
    for (int i = 0; i < 3 * b.n_faces; i++)
        f[i] += a.n_vertices; /* box b first */
    memcpy(f + 3 * b.n_faces, a.faces, sizeof(int32_t) * 3 * (size_t)a.n_faces);
    tseg_mesh both = {nv, nf, v, f, NULL};
    CHECK_EQ(tseg_topology_build(&both, &t, &err), TSEG_OK);
    CHECK_EQ(t.n_components, 2);
    CHECK_EQ(t.face_component[0], 0);
    CHECK_EQ(t.face_component[nf - 1], 1);
    int32_t n0 = 0;
    for (int i = 0; i < nf; i++)
        n0 += t.face_component[i] == 0;
    CHECK_EQ(n0, b.n_faces);
    check_consistent(&both, &t);
    tseg_topology_free(&t);
    tseg_mesh_free(&a);
    tseg_mesh_free(&b);
}

static void test_repairs(void)
{
    tseg_topology t;
    tseg_error err;
    /* One triangle: 3 boundary edges. */
    double v1[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int32_t f1[3] = {0, 1, 2};
    tseg_mesh one = {3, 1, v1, f1, NULL};
    CHECK_EQ(tseg_topology_build(&one, &t, &err), TSEG_OK);
    CHECK_EQ(t.n_boundary_edges, 3);
    CHECK_EQ(t.n_components, 1);
    tseg_topology_free(&t);
    /* Three triangles on the edge 0-1 (a "book"): non-manifold, treated as boundary. */
    double v3[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
    int32_t f3[9] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    tseg_mesh book = {5, 3, v3, f3, NULL};
    CHECK_EQ(tseg_topology_build(&book, &t, &err), TSEG_OK);
    CHECK_EQ(t.n_nonmanifold_edges, 1);
    CHECK_EQ(t.n_boundary_edges, 6);
    CHECK_EQ(t.face_neighbors[0], -1);
    CHECK_EQ(t.face_neighbors[3], -1);
    CHECK_EQ(t.face_neighbors[6], -1);
    CHECK_EQ(t.n_components, 3);
    CHECK_EQ(n_edges(&t), 7);
    tseg_topology_free(&t);
    /* Two triangles sharing edge 0-1 with a degenerate face (0,1,1) in between: the repair
       links the two real faces and isolates the degenerate one. */
    int32_t fd[9] = {0, 1, 2, 0, 1, 1, 1, 0, 3};
    tseg_mesh deg = {5, 3, v3, fd, NULL};
    CHECK_EQ(tseg_topology_build(&deg, &t, &err), TSEG_OK);
    CHECK_EQ(t.face_neighbors[0], 2);
    CHECK_EQ(t.face_neighbors[6], 1 - 1 + 0);
    CHECK_EQ(t.face_neighbors[3], -1);
    CHECK_EQ(t.face_neighbors[4], -1);
    CHECK_EQ(t.face_neighbors[5], -1);
    CHECK_EQ(t.n_nonmanifold_edges, 0);
    CHECK_EQ(t.n_components, 2);
    CHECK_EQ(t.face_component[1], 1);
    /* Flat fold between faces 0 and 2 (z = 0 plane, both normals +z or -z). */
    CHECK(isfinite(t.dihedral[0]));
    CHECK_EQ(t.vertex_adj_start[5] / 2, 5); /* 0-1, 0-2, 1-2, 0-3, 1-3; vertex 4 unused */
    tseg_topology_free(&t);
    /* Bad meshes are refused. */
    int32_t fbad[3] = {0, 1, 7};
    tseg_mesh bad = {3, 1, v1, fbad, NULL};
    CHECK_EQ(tseg_topology_build(&bad, &t, &err), TSEG_FORMAT);
    CHECK(t.face_neighbors == NULL);
}

static void test_permutation(void)
{
    tseg_mesh s = {0};
    tseg_topology t1, t2;
    tseg_error err;
    int32_t *part = NULL;
    CHECK_EQ(tseg_shape_dumbbell(2, &s, &part), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&s, &t1, &err), TSEG_OK);
    double sum1 = 0;
    for (int i = 0; i < 3 * s.n_faces; i++)
        sum1 += t1.dihedral[i];
    int32_t *perm = NULL;
    CHECK_EQ(tseg_mesh_permute(&s, 11, &perm), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&s, &t2, &err), TSEG_OK);
    double sum2 = 0;
    for (int i = 0; i < 3 * s.n_faces; i++)
        sum2 += t2.dihedral[i];
    CHECK_NEAR(sum1, sum2, 1e-9);
    CHECK_EQ(t1.n_components, t2.n_components);
    CHECK_EQ(n_edges(&t1), n_edges(&t2));
    tseg_free(perm);
    tseg_free(part);
    tseg_topology_free(&t1);
    tseg_topology_free(&t2);
    tseg_mesh_free(&s);
}

static void test_alloc_failures(void)
{
    tseg_mesh s = {0};
    CHECK_EQ(tseg_shape_sphere(1, &s), TSEG_OK);
    int ok = 0;
    for (long n = 0; n < 200 && !ok; n++) {
        tseg_topology t;
        tseg_error err;
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_topology_build(&s, &t, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK)
            ok = 1;
        else {
            CHECK_EQ(rc, TSEG_NOMEM);
            CHECK(t.face_neighbors == NULL && t.vertex_adj == NULL);
        }
        tseg_topology_free(&t);
    }
    CHECK(ok);
    tseg_mesh_free(&s);
}

static void test_speed(void)
{
    tseg_mesh s = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(6, &s), TSEG_OK); /* 81920 faces */
    double t0 = tseg_time_now();
    CHECK_EQ(tseg_topology_build(&s, &t, &err), TSEG_OK);
    double dt = tseg_time_now() - t0;
    /* Printed, not asserted: a test must pass on a busy machine (speed: transeg bench). */
    fprintf(stderr, "   topology of %d faces: %.1f ms\n", (int)s.n_faces, dt * 1e3);
    tseg_topology_free(&t);
    tseg_mesh_free(&s);
}

int main(void)
{
    RUN(test_cube);
    RUN(test_sphere_and_dumbbell);
    RUN(test_two_boxes);
    RUN(test_repairs);
    RUN(test_permutation);
    RUN(test_alloc_failures);
    RUN(test_speed);
    return check_report();
}
