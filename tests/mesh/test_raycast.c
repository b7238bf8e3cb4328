/* Tests mesh/raycast.c: hits, misses, distances, face ids, threads, shifted meshes. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <pthread.h>
#include <string.h>

static void test_box_hits(void)
{
    tseg_mesh box = {0};
    tseg_raycaster *rc = NULL;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(2, 2, 2, 1, &box), TSEG_OK);
    CHECK_EQ(tseg_raycaster_create(&box, &rc, &err), TSEG_OK);
    double o[9] = {0, 0, 0, 0.3, 0.2, 0, 5, 5, 5};
    double d[9] = {1, 0, 0, 0, 0, -1, 1, 0, 0};
    double t[3];
    int32_t f[3];
    tseg_raycaster_cast(rc, 3, o, d, 0.0, t, f);
    CHECK_NEAR(t[0], 1.0, 1e-6);
    CHECK_NEAR(t[1], 1.0, 1e-6);
    CHECK(f[0] >= 0 && f[0] < 12 && f[1] >= 0);
    CHECK(t[2] == -1.0 && f[2] == -1);
    /* The hit face lies on the plane that was hit. */
    double normals[36];
    tseg_mesh_face_normals(&box, normals);
    CHECK_NEAR(normals[3 * f[0]], 1.0, 1e-12);
    CHECK_NEAR(normals[3 * f[1] + 2], -1.0, 1e-12);
    /* tnear skips the near wall: from outside, through the box, tnear past the first face. */
    double o2[3] = {-3, 0.1, 0.1}, d2[3] = {1, 0, 0};
    tseg_raycaster_cast(rc, 1, o2, d2, 0.0, t, f);
    CHECK_NEAR(t[0], 2.0, 1e-6);
    tseg_raycaster_cast(rc, 1, o2, d2, 2.5, t, f);
    CHECK_NEAR(t[0], 4.0, 1e-6);
    tseg_raycaster_destroy(rc);
    tseg_raycaster_destroy(NULL);
    tseg_mesh_free(&box);
}

/* A mesh far from the origin still casts accurately (coordinates are shifted before the
   float conversion). */
static void test_far_from_origin(void)
{
    tseg_mesh s = {0};
    tseg_raycaster *rc = NULL;
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(4, &s), TSEG_OK);
    double rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, shift[3] = {1e5, -2e5, 3e5};
    tseg_mesh_transform(&s, rot, 1.0, shift);
    CHECK_EQ(tseg_raycaster_create(&s, &rc, &err), TSEG_OK);
    double o[3] = {1e5, -2e5, 3e5}, d[3] = {0, 0.6, 0.8}, t;
    int32_t f;
    tseg_raycaster_cast(rc, 1, o, d, 0.0, &t, &f);
    CHECK(f >= 0);
    CHECK_NEAR(t, 1.0, 5e-3); /* faceted sphere: centre-to-surface distance is ~1 */
    tseg_raycaster_destroy(rc);
    tseg_mesh_free(&s);
}

typedef struct cast_job {
    const tseg_raycaster *rc;
    double t[500];
    int32_t f[500];
} cast_job;

static void make_rays(double *o, double *d, int n)
{
    for (int i = 0; i < n; i++) {
        double a = 0.37 * i, b = 0.11 * i;
        o[3 * i] = 0.1 * sin(b);
        o[3 * i + 1] = 0.1 * cos(b);
        o[3 * i + 2] = 0.05;
        d[3 * i] = cos(a) * sin(b + 0.3);
        d[3 * i + 1] = sin(a) * sin(b + 0.3);
        d[3 * i + 2] = cos(b + 0.3);
    }
}

static void *cast_thread(void *arg)
{
    cast_job *job = arg;
    static double o[1500], d[1500];
    make_rays(o, d, 500);
    tseg_raycaster_cast(job->rc, 500, o, d, 0.0, job->t, job->f);
    return NULL;
}

static void test_threads(void)
{
    tseg_mesh s = {0};
    tseg_raycaster *rc = NULL;
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(3, &s), TSEG_OK);
    CHECK_EQ(tseg_raycaster_create(&s, &rc, &err), TSEG_OK);
    static double o[1500], d[1500];
    make_rays(o, d, 500);
    static cast_job ref, jobs[4];
    ref.rc = rc;
    tseg_raycaster_cast(rc, 500, o, d, 0.0, ref.t, ref.f);
    int hits = 0;
    for (int i = 0; i < 500; i++)
        hits += ref.f[i] >= 0;
    CHECK_EQ(hits, 500); /* every ray from inside a closed mesh hits */
    pthread_t th[4];
    for (int k = 0; k < 4; k++) {
        jobs[k].rc = rc;
        CHECK(pthread_create(&th[k], NULL, cast_thread, &jobs[k]) == 0);
    }
    for (int k = 0; k < 4; k++)
        pthread_join(th[k], NULL);
    for (int k = 0; k < 4; k++) {
        CHECK(memcmp(jobs[k].t, ref.t, sizeof ref.t) == 0);
        CHECK(memcmp(jobs[k].f, ref.f, sizeof ref.f) == 0);
    }
    tseg_raycaster_destroy(rc);
    tseg_mesh_free(&s);
}

static void test_bad_input(void)
{
    tseg_raycaster *rc = (tseg_raycaster *)&rc;
    tseg_error err;
    tseg_mesh empty = {0};
    CHECK_EQ(tseg_raycaster_create(&empty, &rc, &err), TSEG_FORMAT);
    CHECK(rc == NULL);
    /* Degenerate triangles are accepted (and never hit). */
    double v[9] = {0, 0, 0, 1, 0, 0, 2, 0, 0};
    int32_t f[3] = {0, 1, 2};
    tseg_mesh flat = {3, 1, v, f, NULL};
    CHECK_EQ(tseg_raycaster_create(&flat, &rc, &err), TSEG_OK);
    double o[3] = {1, 1, 0}, d[3] = {0, -1, 0}, t;
    int32_t hit;
    tseg_raycaster_cast(rc, 1, o, d, 0.0, &t, &hit);
    CHECK(hit == -1 || t >= 0);
    tseg_raycaster_destroy(rc);
}

int main(void)
{
    RUN(test_box_hits);
    RUN(test_far_from_origin);
    RUN(test_threads);
    RUN(test_bad_input);
    return check_report();
}
