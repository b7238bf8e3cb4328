/* Tests mesh/centricity.c: the sampled estimate against the exact mean geodesic distance,
   the sphere's analytic values, determinism, components, bad arguments. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <string.h>

#define TEST_PI 3.14159265358979323846

/* Exact: one Dijkstra per face. */
static void exact_centricity(const tseg_mesh *m, const tseg_topology *t, double *out,
                             double *out_max)
{
    int n = m->n_faces;
    double *a = tseg_malloc_array((size_t)n, sizeof *a);
    double *d = tseg_malloc_array((size_t)n, sizeof *d);
    tseg_mesh_face_areas(m, a);
    double total = 0;
    for (int f = 0; f < n; f++)
        total += a[f];
    *out_max = 0;
    for (int32_t f = 0; f < n; f++) {
        CHECK_EQ(tseg_geodesic_from_faces(m, t, &f, 1, d), TSEG_OK);
        double s = 0;
        for (int g = 0; g < n; g++) {
            s += a[g] * d[g];
            if (d[g] > *out_max) *out_max = d[g];
        }
        out[f] = s / total;
    }
    tseg_free(a);
    tseg_free(d);
}

static void test_against_exact(void)
{
    tseg_mesh m = {0};
    tseg_topology t;
    tseg_error err;
    int32_t *arm = NULL;
    double dirs[9] = {1, 0, 0, 0, 1, 0, -1, -1, 1}, lens[3] = {1.5, 0.8, 1.2};
    CHECK_EQ(tseg_shape_star(3, 3, dirs, lens, 6.0, 0.1, &m, &arm), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&m, &t, &err), TSEG_OK);
    int n = m.n_faces;
    double *exact = tseg_malloc_array((size_t)n, sizeof *exact);
    double *est = tseg_malloc_array((size_t)n, sizeof *est);
    double exact_max, est_max;
    exact_centricity(&m, &t, exact, &exact_max);
    tseg_geodesic_params p;
    tseg_geodesic_params_init(&p);
    CHECK_EQ(tseg_geodesic_centricity(&m, &t, &p, est, &est_max, &err), TSEG_OK);
    double rel = 0, worst = 0;
    for (int f = 0; f < n; f++) {
        double r = fabs(est[f] - exact[f]) / exact[f];
        rel += r;
        worst = fmax(worst, r);
    }
    rel /= n;
    fprintf(stderr,
            "   star, %d faces, %d samples: mean rel. error %.4f, worst %.4f; "
            "longest %.4f vs exact %.4f\n",
            n, p.n_samples, rel, worst, est_max, exact_max);
    CHECK(rel < 0.02);
    CHECK(worst < 0.06);
    CHECK(est_max <= exact_max + 1e-12);
    CHECK(est_max > 0.98 * exact_max);
    /* The tips of the arms are the least central faces; the body the most. */
    int32_t most = 0, least = 0;
    for (int f = 0; f < n; f++) {
        if (est[f] < est[most]) most = f;
        if (est[f] > est[least]) least = f;
    }
    CHECK(arm[most] == -1);
    CHECK(arm[least] >= 0);
    /* Determinism. */
    double *again = tseg_malloc_array((size_t)n, sizeof *again);
    double again_max;
    CHECK_EQ(tseg_geodesic_centricity(&m, &t, &p, again, &again_max, &err), TSEG_OK);
    CHECK(memcmp(again, est, (size_t)n * sizeof *est) == 0 && again_max == est_max);
    /* More samples: closer. */
    p.n_samples = 128;
    CHECK_EQ(tseg_geodesic_centricity(&m, &t, &p, again, &again_max, &err), TSEG_OK);
    double rel2 = 0;
    for (int f = 0; f < n; f++)
        rel2 += fabs(again[f] - exact[f]) / exact[f];
    rel2 /= n;
    CHECK(rel2 < rel);
    tseg_free(again);
    tseg_free(exact);
    tseg_free(est);
    tseg_free(arm);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

static void test_sphere(void)
{
    /* On the unit sphere the mean geodesic distance from any point is pi/2, the diameter pi;
       the dual graph overestimates slightly. */
    tseg_mesh s = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(4, &s), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&s, &t, &err), TSEG_OK);
    double *c = tseg_malloc_array((size_t)s.n_faces, sizeof *c);
    double longest;
    CHECK_EQ(tseg_geodesic_centricity(&s, &t, NULL, c, &longest, &err), TSEG_OK);
    double lo = 1e9, hi = 0;
    for (int f = 0; f < s.n_faces; f++) {
        lo = fmin(lo, c[f]);
        hi = fmax(hi, c[f]);
    }
    fprintf(stderr, "   sphere centricity in [%.4f, %.4f], longest %.4f\n", lo, hi, longest);
    CHECK(lo > TEST_PI / 2 * 0.97 && hi < TEST_PI / 2 * 1.08);
    CHECK(longest > TEST_PI * 0.97 && longest < TEST_PI * 1.08);
    tseg_free(c);
    tseg_topology_free(&t);
    tseg_mesh_free(&s);
}

static void test_components_and_errors(void)
{
    /* A big box and a small box: each face's centricity only involves its own component. */
    tseg_mesh a = {0}, b = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(2, 2, 2, 4, &a), TSEG_OK);
    CHECK_EQ(tseg_shape_box(0.1, 0.1, 0.1, 1, &b), TSEG_OK);
    int nv = a.n_vertices + b.n_vertices, nf = a.n_faces + b.n_faces;
    double *v = tseg_malloc_array((size_t)nv * 3, sizeof *v);
    int32_t *f = tseg_malloc_array((size_t)nf * 3, sizeof *f);
    memcpy(v, a.vertices, sizeof(double) * 3 * (size_t)a.n_vertices);
    for (int i = 0; i < 3 * b.n_vertices; i++)
        v[3 * a.n_vertices + i] = b.vertices[i] + 10;
    memcpy(f, a.faces, sizeof(int32_t) * 3 * (size_t)a.n_faces);
    for (int i = 0; i < 3 * b.n_faces; i++)
        f[3 * a.n_faces + i] = b.faces[i] + a.n_vertices;
    tseg_mesh both = {nv, nf, v, f, NULL};
    CHECK_EQ(tseg_topology_build(&both, &t, &err), TSEG_OK);
    CHECK_EQ(t.n_components, 2);
    double *c = tseg_malloc_array((size_t)nf, sizeof *c);
    double longest;
    CHECK_EQ(tseg_geodesic_centricity(&both, &t, NULL, c, &longest, &err), TSEG_OK);
    int bad = 0;
    for (int i = a.n_faces; i < nf; i++)
        if (!(c[i] > 0 && c[i] < 0.3)) bad++;
    for (int i = 0; i < a.n_faces; i++)
        if (!(c[i] > 1 && c[i] < 4)) {
            if (bad++ < 3) fprintf(stderr, "   face %d centricity %g\n", i, c[i]);
        }
    CHECK_EQ(bad, 0);
    CHECK(longest > 3 && longest < 6);
    /* The first fields of each component: the same centricity; in field j every face of a
       component with more than j faces is reached, exactly one face per component is at 0
       (its source), and field 0 of the big box ends where the longest distance allows. */
    enum { FIELDS = 3 };
    double *fields = tseg_malloc_array((size_t)FIELDS * (size_t)nf, sizeof *fields);
    double *c2 = tseg_malloc_array((size_t)nf, sizeof *c2);
    double longest2;
    CHECK_EQ(tseg_geodesic_centricity_fields(&both, &t, NULL, c2, &longest2, FIELDS, fields, &err),
             TSEG_OK);
    CHECK(memcmp(c, c2, (size_t)nf * sizeof *c) == 0 && longest2 == longest);
    for (int j = 0; j < FIELDS; j++) {
        int zeros[2] = {0, 0}, unreached = 0;
        for (int i = 0; i < nf; i++) {
            double d = fields[(size_t)j * (size_t)nf + (size_t)i];
            if (!(d >= 0 && d <= longest)) unreached++;
            if (d == 0) zeros[t.face_component[i]]++;
        }
        CHECK_EQ(unreached, 0);
        CHECK(zeros[0] == 1 && zeros[1] == 1);
    }
    CHECK_EQ(tseg_geodesic_centricity_fields(&both, &t, NULL, c2, NULL, 2, NULL, &err),
             TSEG_INVAL);
    tseg_free(fields);
    tseg_free(c2);
    tseg_geodesic_params p;
    tseg_geodesic_params_init(&p);
    p.n_samples = 0;
    CHECK_EQ(tseg_geodesic_centricity(&both, &t, &p, c, &longest, &err), TSEG_INVAL);
    tseg_topology t_other;
    CHECK_EQ(tseg_topology_build(&a, &t_other, &err), TSEG_OK);
    CHECK_EQ(tseg_geodesic_centricity(&both, &t_other, NULL, c, &longest, &err), TSEG_INVAL);
    /* Allocation failures: clean NOMEM, then success. */
    int ok = 0;
    for (long n = 0; n < 40 && !ok; n++) {
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_geodesic_centricity(&both, &t, NULL, c, &longest, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK)
            ok = 1;
        else
            CHECK_EQ(rc, TSEG_NOMEM);
    }
    CHECK(ok);
    tseg_topology_free(&t_other);
    tseg_topology_free(&t);
    tseg_free(c);
    tseg_free(v);
    tseg_free(f);
    tseg_mesh_free(&a);
    tseg_mesh_free(&b);
}

int main(void)
{
    RUN(test_against_exact);
    RUN(test_sphere);
    RUN(test_components_and_errors);
    return check_report();
}
