/* Tests mesh/retessellate.c: midpoint subdivision and random edge splits give the same surface
   (the same area, per parent face too), without cracks (a closed sphere stays closed), with
   orientation kept; vertex noise is deterministic for a seed. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <string.h>

/* Output faces per parent, area per parent and the orientation of each output face against
   its parent's normal. */
static void check_same_surface(const tseg_mesh *in, const tseg_mesh *out, const int32_t *parent)
{
    double *a_in = tseg_malloc_array((size_t)in->n_faces, sizeof(double));
    double *a_out = tseg_malloc_array((size_t)out->n_faces, sizeof(double));
    double *n_in = tseg_malloc_array((size_t)in->n_faces * 3, sizeof(double));
    double *n_out = tseg_malloc_array((size_t)out->n_faces * 3, sizeof(double));
    double *sum = tseg_calloc((size_t)in->n_faces, sizeof(double));
    tseg_mesh_face_areas(in, a_in);
    tseg_mesh_face_areas(out, a_out);
    tseg_mesh_face_normals(in, n_in);
    tseg_mesh_face_normals(out, n_out);
    int ordered = 1, flipped = 0;
    for (int32_t f = 0; f < out->n_faces; f++) {
        CHECK(parent[f] >= 0 && parent[f] < in->n_faces);
        if (f > 0 && parent[f] < parent[f - 1]) ordered = 0;
        sum[parent[f]] += a_out[f];
        const double *p = &n_in[3 * parent[f]], *q = &n_out[3 * f];
        if (p[0] * q[0] + p[1] * q[1] + p[2] * q[2] < 0.99) flipped++;
    }
    CHECK(ordered);
    CHECK_EQ(flipped, 0);
    double worst = 0;
    for (int32_t f = 0; f < in->n_faces; f++)
        worst = fmax(worst, fabs(sum[f] - a_in[f]) / a_in[f]);
    CHECK(worst < 1e-9);
    CHECK_NEAR(tseg_mesh_total_area(out), tseg_mesh_total_area(in),
               1e-9 * tseg_mesh_total_area(in));
    tseg_topology topo;
    CHECK_EQ(tseg_topology_build(out, &topo, NULL), TSEG_OK);
    CHECK_EQ(topo.n_boundary_edges, 0); /* no cracks */
    CHECK_EQ(topo.n_components, 1);
    tseg_topology_free(&topo);
    tseg_free(a_in);
    tseg_free(a_out);
    tseg_free(n_in);
    tseg_free(n_out);
    tseg_free(sum);
}

static void test_subdivide(void)
{
    tseg_mesh s, fine;
    CHECK_EQ(tseg_shape_sphere(2, &s), TSEG_OK);
    int32_t *parent = NULL;
    CHECK_EQ(tseg_mesh_subdivide_midpoint(&s, &fine, &parent, NULL), TSEG_OK);
    CHECK_EQ(fine.n_faces, 4 * s.n_faces);
    /* closed triangle mesh: E = 3F / 2 new vertices */
    CHECK_EQ(fine.n_vertices, s.n_vertices + 3 * s.n_faces / 2);
    CHECK(!memcmp(fine.vertices, s.vertices, (size_t)s.n_vertices * 3 * sizeof(double)));
    for (int32_t f = 0; f < fine.n_faces; f++)
        CHECK_EQ(parent[f], f / 4);
    check_same_surface(&s, &fine, parent);
    tseg_free(parent);
    tseg_mesh_free(&fine);
    tseg_mesh_free(&s);
}

static void test_random_splits(void)
{
    tseg_mesh s, a, b;
    CHECK_EQ(tseg_shape_sphere(2, &s), TSEG_OK);
    int32_t *pa = NULL, *pb = NULL;
    CHECK_EQ(tseg_mesh_split_random_edges(&s, 0.3, 7, &a, &pa, NULL), TSEG_OK);
    CHECK_EQ(tseg_mesh_split_random_edges(&s, 0.3, 7, &b, &pb, NULL), TSEG_OK);
    CHECK(a.n_faces > s.n_faces && a.n_faces < 2 * s.n_faces); /* about 1 + 3 x 0.3 */
    CHECK_EQ(a.n_faces, b.n_faces);                            /* deterministic for a seed */
    CHECK(!memcmp(a.faces, b.faces, (size_t)a.n_faces * 3 * sizeof(int32_t)));
    CHECK(!memcmp(a.vertices, b.vertices, (size_t)a.n_vertices * 3 * sizeof(double)));
    check_same_surface(&s, &a, pa);
    tseg_free(pa);
    tseg_free(pb);
    tseg_mesh_free(&a);
    tseg_mesh_free(&b);
    CHECK_EQ(tseg_mesh_split_random_edges(&s, 0, 7, &a, &pa, NULL), TSEG_OK);
    CHECK_EQ(a.n_faces, s.n_faces);
    CHECK(!memcmp(a.faces, s.faces, (size_t)s.n_faces * 3 * sizeof(int32_t)));
    tseg_free(pa);
    tseg_mesh_free(&a);
    tseg_error err;
    tseg_error_clear(&err);
    CHECK_EQ(tseg_mesh_split_random_edges(&s, 1.5, 7, &a, &pa, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "fraction") != NULL);
    tseg_mesh_free(&s);
}

static void test_noise(void)
{
    tseg_mesh s, a, b;
    CHECK_EQ(tseg_shape_sphere(2, &s), TSEG_OK);
    CHECK_EQ(tseg_mesh_copy(&s, &a), TSEG_OK);
    CHECK_EQ(tseg_mesh_copy(&s, &b), TSEG_OK);
    tseg_mesh_add_noise(&a, 0.01, 3);
    tseg_mesh_add_noise(&b, 0.01, 3);
    CHECK(!memcmp(a.vertices, b.vertices, (size_t)s.n_vertices * 3 * sizeof(double)));
    double ss = 0;
    for (int32_t i = 0; i < s.n_vertices * 3; i++)
        ss += (a.vertices[i] - s.vertices[i]) * (a.vertices[i] - s.vertices[i]);
    double rms = sqrt(ss / (s.n_vertices * 3));
    CHECK(rms > 0.007 && rms < 0.013);
    tseg_mesh_free(&a);
    tseg_mesh_free(&b);
    tseg_mesh_free(&s);
}

int main(void)
{
    RUN(test_subdivide);
    RUN(test_random_splits);
    RUN(test_noise);
    return check_report();
}
