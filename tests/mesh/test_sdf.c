/* Tests mesh/sdf.c: analytic shape diameters, determinism across threads, the fill step. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <string.h>

static void sdf_of(const tseg_mesh *m, const tseg_sdf_params *p, double *sdf)
{
    tseg_raycaster *rc = NULL;
    tseg_error err;
    CHECK_EQ(tseg_raycaster_create(m, &rc, &err), TSEG_OK);
    CHECK_EQ(tseg_sdf_compute(m, rc, p, sdf, &err), TSEG_OK);
    tseg_raycaster_destroy(rc);
}

static void stats(const double *x, int n, double *mean, double *sd, int *n_missing)
{
    double s = 0, s2 = 0;
    int k = 0;
    *n_missing = 0;
    for (int i = 0; i < n; i++) {
        if (x[i] == TSEG_SDF_MISSING) {
            (*n_missing)++;
            continue;
        }
        s += x[i];
        s2 += x[i] * x[i];
        k++;
    }
    *mean = k ? s / k : 0;
    *sd = k ? sqrt(fmax(0, s2 / k - *mean * *mean)) : 0;
}

static void test_sphere(void)
{
    tseg_mesh s = {0};
    tseg_sdf_params p;
    tseg_sdf_params_init(&p);
    CHECK_EQ(p.n_rays, 30);
    CHECK_NEAR(p.cone_degrees, 120.0, 0);
    CHECK_EQ(tseg_shape_sphere(4, &s), TSEG_OK);
    static double sdf[5120];
    sdf_of(&s, &p, sdf);
    double mean, sd;
    int missing;
    stats(sdf, s.n_faces, &mean, &sd, &missing);
    fprintf(stderr, "   sphere: mean %.4f sd %.4f missing %d\n", mean, sd, missing);
    CHECK_EQ(missing, 0);
    /* Diameter 2; the cone's chords 2 cos(theta) pull the estimate to ~1.88 (sdf.c). */
    CHECK(mean > 1.8 && mean < 2.0);
    CHECK(sd < 0.05 * mean);
    /* Uniform weights: lower (rim rays count as much as axis rays). */
    static double plain[5120];
    p.uniform_weights = 1;
    sdf_of(&s, &p, plain);
    double mean2, sd2;
    stats(plain, s.n_faces, &mean2, &sd2, &missing);
    CHECK(mean2 < mean && mean2 > 1.6);
    /* Scale equivariance. */
    p.uniform_weights = 0;
    double rot[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, t[3] = {3, 4, 5};
    tseg_mesh_transform(&s, rot, 2.5, t);
    static double scaled[5120];
    sdf_of(&s, &p, scaled);
    double mean3, sd3;
    stats(scaled, s.n_faces, &mean3, &sd3, &missing);
    CHECK_NEAR(mean3, 2.5 * mean, 0.01 * mean3);
    tseg_mesh_free(&s);
}

static void test_cylinder(void)
{
    /* Long cylinder r = 0.25 (diameter 0.5), height 4: faces in the middle band measure
       about the diameter; the caps do not matter there. */
    tseg_mesh c = {0};
    tseg_sdf_params p;
    tseg_sdf_params_init(&p);
    CHECK_EQ(tseg_shape_cylinder(0.25, 4.0, 64, 64, &c), TSEG_OK);
    double *sdf = tseg_malloc_array((size_t)c.n_faces, sizeof *sdf);
    double *cen = tseg_malloc_array((size_t)c.n_faces * 3, sizeof *cen);
    sdf_of(&c, &p, sdf);
    tseg_mesh_face_centroids(&c, cen);
    double s = 0;
    int n = 0, missing = 0;
    for (int f = 0; f < c.n_faces; f++) {
        double r = hypot(cen[3 * f], cen[3 * f + 1]);
        if (fabs(cen[3 * f + 2]) < 1.0 && r > 0.2) {
            if (sdf[f] == TSEG_SDF_MISSING) {
                missing++;
                continue;
            }
            s += sdf[f];
            n++;
        }
    }
    CHECK(n > 100);
    CHECK_EQ(missing, 0);
    double mean = s / n;
    fprintf(stderr, "   cylinder middle: mean %.4f over %d faces (diameter 0.5)\n", mean, n);
    CHECK(mean > 0.45 && mean < 0.55);
    tseg_free(sdf);
    tseg_free(cen);
    tseg_mesh_free(&c);
}

static void test_dumbbell_neck_thinner(void)
{
    tseg_mesh d = {0};
    int32_t *part = NULL;
    tseg_sdf_params p;
    tseg_sdf_params_init(&p);
    CHECK_EQ(tseg_shape_dumbbell(4, &d, &part), TSEG_OK);
    double *sdf = tseg_malloc_array((size_t)d.n_faces, sizeof *sdf);
    sdf_of(&d, &p, sdf);
    double sum[3] = {0, 0, 0};
    int cnt[3] = {0, 0, 0};
    for (int f = 0; f < d.n_faces; f++)
        if (sdf[f] != TSEG_SDF_MISSING && part[f] >= 0 && part[f] < 3) {
            sum[part[f]] += sdf[f];
            cnt[part[f]]++;
        }
    CHECK(cnt[0] > 0 && cnt[1] > 0 && cnt[2] > 0);
    if (cnt[0] && cnt[1] && cnt[2]) {
        double bulb = 0.5 * (sum[0] / cnt[0] + sum[2] / cnt[2]), neck = sum[1] / cnt[1];
        fprintf(stderr, "   dumbbell: bulbs %.3f neck %.3f\n", bulb, neck);
        CHECK(neck < 0.8 * bulb);
    }
    tseg_free(sdf);
    tseg_free(part);
    tseg_mesh_free(&d);
}

/* The three-armed star both the determinism and the face-list tests cast on. */
static void make_star(tseg_mesh *s, int32_t **arm)
{
    double dirs[9] = {1, 0, 0, 0, 1, 1, -1, -1, 0}, lens[3] = {1.0, 0.7, 1.3};
    CHECK_EQ(tseg_shape_star(4, 3, dirs, lens, 8.0, 0.1, s, arm), TSEG_OK);
}

static void test_threads_deterministic(void)
{
    tseg_mesh s = {0};
    int32_t *arm = NULL;
    make_star(&s, &arm);
    tseg_sdf_params p;
    tseg_sdf_params_init(&p);
    double *a = tseg_malloc_array((size_t)s.n_faces, sizeof *a);
    double *b = tseg_malloc_array((size_t)s.n_faces, sizeof *b);
    sdf_of(&s, &p, a);
    p.n_threads = 3;
    sdf_of(&s, &p, b);
    CHECK(memcmp(a, b, (size_t)s.n_faces * sizeof *a) == 0);
    /* Another seed: close but not identical. */
    p.seed = 99;
    sdf_of(&s, &p, b);
    CHECK(memcmp(a, b, (size_t)s.n_faces * sizeof *a) != 0);
    /* Face permutation: the per-face values follow their faces. */
    int32_t *perm = NULL;
    p.seed = 0;
    tseg_sdf_params_init(&p);
    CHECK_EQ(tseg_mesh_permute(&s, 5, &perm), TSEG_OK);
    sdf_of(&s, &p, b);
    int differ = 0;
    for (int f = 0; f < s.n_faces; f++)
        if (fabs(b[f] - a[perm[f]]) > 1e-5 * (1 + fabs(a[perm[f]]))) differ++;
    fprintf(stderr, "   permuted: %d of %d faces differ\n", differ, (int)s.n_faces);
    CHECK(differ < s.n_faces / 200 + 1); /* Embree hit distances are floats (~1e-7 relative) and a
                                          length right at the outlier threshold may flip */
    tseg_free(perm);
    tseg_free(arm);
    tseg_free(a);
    tseg_free(b);
    tseg_mesh_free(&s);
}

/* A face list: the listed faces get exactly the values of a full run (on two threads too),
   every other face TSEG_SDF_MISSING; a face out of range is refused. */
static void test_listed_faces(void)
{
    tseg_mesh s = {0};
    int32_t *arm = NULL;
    make_star(&s, &arm);
    tseg_sdf_params p;
    tseg_sdf_params_init(&p);
    const int32_t n = s.n_faces;
    double *full = tseg_malloc_array((size_t)n, sizeof *full);
    double *part = tseg_malloc_array((size_t)n, sizeof *part);
    int32_t *list = tseg_malloc_array((size_t)n, sizeof *list);
    sdf_of(&s, &p, full);
    int32_t k = 0;
    for (int32_t f = n - 1; f >= 0; f -= 3)
        list[k++] = f; /* any order */
    tseg_raycaster *rc = NULL;
    tseg_error err;
    CHECK_EQ(tseg_raycaster_create(&s, &rc, &err), TSEG_OK);
    p.n_threads = 2;
    CHECK_EQ(tseg_sdf_compute_faces(&s, rc, &p, list, k, part, &err), TSEG_OK);
    int listed_same = 1, others_missing = 1;
    for (int32_t f = 0; f < n; f++) {
        int listed = (n - 1 - f) % 3 == 0;
        if (listed && memcmp(&part[f], &full[f], sizeof *full) != 0) listed_same = 0;
        if (!listed && part[f] != TSEG_SDF_MISSING) others_missing = 0;
    }
    CHECK(listed_same);
    CHECK(others_missing);
    list[0] = n;
    CHECK_EQ(tseg_sdf_compute_faces(&s, rc, &p, list, k, part, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "out of range") != NULL);
    tseg_raycaster_destroy(rc);
    tseg_free(list);
    tseg_free(full);
    tseg_free(part);
    tseg_free(arm);
    tseg_mesh_free(&s);
}

static void test_bad_params(void)
{
    tseg_mesh s = {0}, box = {0};
    tseg_raycaster *rc = NULL;
    tseg_error err;
    tseg_sdf_params p;
    CHECK_EQ(tseg_shape_sphere(1, &s), TSEG_OK);
    CHECK_EQ(tseg_shape_box(1, 1, 1, 1, &box), TSEG_OK);
    CHECK_EQ(tseg_raycaster_create(&s, &rc, &err), TSEG_OK);
    double sdf[80];
    tseg_sdf_params_init(&p);
    p.n_rays = 0;
    CHECK_EQ(tseg_sdf_compute(&s, rc, &p, sdf, &err), TSEG_INVAL);
    tseg_sdf_params_init(&p);
    p.cone_degrees = 180;
    CHECK_EQ(tseg_sdf_compute(&s, rc, &p, sdf, &err), TSEG_INVAL);
    tseg_sdf_params_init(&p);
    CHECK_EQ(tseg_sdf_compute(&box, rc, &p, sdf, &err), TSEG_INVAL); /* wrong raycaster */
    CHECK(strstr(err.msg, "raycaster") != NULL);
    CHECK_EQ(tseg_sdf_compute(&s, rc, NULL, sdf, &err), TSEG_OK);
    for (long n = 0; n < 8; n++) {
        tseg_alloc_fail_after(n);
        tseg_status rc2 = tseg_sdf_compute(&s, rc, &p, sdf, &err);
        tseg_alloc_fail_after(-1);
        CHECK(rc2 == TSEG_NOMEM || (rc2 == TSEG_OK && n >= 7));
    }
    tseg_raycaster_destroy(rc);
    tseg_mesh_free(&s);
    tseg_mesh_free(&box);
}

static void test_open_mesh_missing_and_fill(void)
{
    /* A single open square (2 triangles) facing +z: inward rays go to -z and hit nothing. */
    double v[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    int32_t f[6] = {0, 1, 2, 0, 2, 3};
    tseg_mesh sq = {4, 2, v, f, NULL};
    tseg_sdf_params p;
    tseg_sdf_params_init(&p);
    double sdf[2];
    sdf_of(&sq, &p, sdf);
    CHECK(sdf[0] == TSEG_SDF_MISSING && sdf[1] == TSEG_SDF_MISSING);
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_topology_build(&sq, &t, &err), TSEG_OK);
    tseg_sdf_fill_missing(&sq, &t, sdf); /* nothing valid: bbox diagonal / 10 */
    CHECK_NEAR(sdf[0], sqrt(2.0) / 10, 1e-12);
    CHECK_NEAR(sdf[1], sqrt(2.0) / 10, 1e-12);
    tseg_topology_free(&t);
}

static void test_fill(void)
{
    /* A strip of faces: fill propagates from valid neighbours, area-weighted. */
    tseg_mesh c = {0};
    tseg_topology t;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(1, 1, 1, 4, &c), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&c, &t, &err), TSEG_OK);
    int n = c.n_faces;
    double *sdf = tseg_malloc_array((size_t)n, sizeof *sdf);
    for (int i = 0; i < n; i++)
        sdf[i] = TSEG_SDF_MISSING;
    sdf[0] = 1.0;
    sdf[n - 1] = 3.0;
    tseg_sdf_fill_missing(&c, &t, sdf);
    int bad = 0;
    for (int i = 0; i < n; i++)
        if (!(sdf[i] >= 1.0 && sdf[i] <= 3.0)) bad++;
    CHECK_EQ(bad, 0);
    CHECK(sdf[0] == 1.0 && sdf[n - 1] == 3.0);
    /* A neighbour of face 0 that is far from face n-1 takes exactly 1.0. */
    int32_t g = t.face_neighbors[0];
    CHECK(g >= 0 && sdf[g] == 1.0);
    /* Order independence: same values after permuting the faces. */
    int32_t *perm = NULL;
    double *before = tseg_malloc_array((size_t)n, sizeof *before);
    memcpy(before, sdf, (size_t)n * sizeof *sdf);
    CHECK_EQ(tseg_mesh_permute(&c, 3, &perm), TSEG_OK);
    tseg_topology t2;
    CHECK_EQ(tseg_topology_build(&c, &t2, &err), TSEG_OK);
    for (int i = 0; i < n; i++)
        sdf[i] = TSEG_SDF_MISSING;
    for (int i = 0; i < n; i++) {
        if (perm[i] == 0) sdf[i] = 1.0;
        if (perm[i] == n - 1) sdf[i] = 3.0;
    }
    tseg_sdf_fill_missing(&c, &t2, sdf);
    int differ = 0;
    for (int i = 0; i < n; i++)
        if (fabs(sdf[i] - before[perm[i]]) > 1e-12) differ++;
    CHECK_EQ(differ, 0);
    /* Two components, one without any valid face: it takes the global (lower) median. */
    tseg_free(perm);
    tseg_free(before);
    tseg_free(sdf);
    tseg_topology_free(&t);
    tseg_topology_free(&t2);
    tseg_mesh_free(&c);

    double v[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0};
    int32_t f[9] = {0, 1, 2, 3, 4, 5, 3, 5, 4};
    tseg_mesh two = {6, 3, v, f, NULL};
    CHECK_EQ(tseg_topology_build(&two, &t, &err), TSEG_OK);
    double s3[3] = {0.7, TSEG_SDF_MISSING, NAN};
    tseg_sdf_fill_missing(&two, &t, s3);
    CHECK(s3[1] == 0.7 && s3[2] == 0.7);
    tseg_topology_free(&t);
}

int main(void)
{
    RUN(test_sphere);
    RUN(test_cylinder);
    RUN(test_dumbbell_neck_thinner);
    RUN(test_threads_deterministic);
    RUN(test_listed_faces);
    RUN(test_bad_params);
    RUN(test_open_mesh_missing_and_fill);
    RUN(test_fill);
    return check_report();
}
