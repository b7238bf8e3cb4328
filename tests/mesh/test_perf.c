/*
 * Timing of the mesh kernel on a 55,112-face latitude-longitude unit sphere (the size of the
 * largest PSB mesh): OFF load, topology, raycaster, SDF (1 and 2 threads), geodesic
 * centricity, one geodesic field, decimation. Label `slow`. Times are printed, never asserted
 * (a test must pass on a busy machine); speed is measured by `transeg bench`.
 */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <stdio.h>
#include <time.h>

#define TEST_PI 3.14159265358979323846

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Closed, outward-oriented UV sphere: n_lat bands, n_lon sectors, fans at the poles. */
static tseg_status uv_sphere(int n_lat, int n_lon, tseg_mesh *m)
{
    m->n_vertices = 2 + (n_lat - 1) * n_lon;
    m->n_faces = 2 * n_lon * (n_lat - 1);
    m->vertices = tseg_malloc_array((size_t)m->n_vertices * 3, sizeof *m->vertices);
    m->faces = tseg_malloc_array((size_t)m->n_faces * 3, sizeof *m->faces);
    if (!m->vertices || !m->faces) return TSEG_NOMEM;
    double *v = m->vertices;
    int32_t *f = m->faces;
    v[0] = 0, v[1] = 0, v[2] = 1;
    int k = 1;
    for (int i = 1; i < n_lat; i++)
        for (int j = 0; j < n_lon; j++, k++) {
            double th = TEST_PI * i / n_lat, ph = 2 * TEST_PI * j / n_lon;
            v[3 * k] = sin(th) * cos(ph);
            v[3 * k + 1] = sin(th) * sin(ph);
            v[3 * k + 2] = cos(th);
        }
    v[3 * k] = 0, v[3 * k + 1] = 0, v[3 * k + 2] = -1;
    int south = k, n = 0;
#define RING(i, j) (1 + ((i)-1) * n_lon + ((j) % n_lon))
    for (int j = 0; j < n_lon; j++, n++) {
        f[3 * n] = 0, f[3 * n + 1] = RING(1, j), f[3 * n + 2] = RING(1, j + 1);
    }
    for (int i = 1; i < n_lat - 1; i++)
        for (int j = 0; j < n_lon; j++) {
            int a = RING(i, j), b = RING(i + 1, j), c = RING(i + 1, j + 1), d = RING(i, j + 1);
            f[3 * n] = a, f[3 * n + 1] = b, f[3 * n + 2] = c, n++;
            f[3 * n] = a, f[3 * n + 1] = c, f[3 * n + 2] = d, n++;
        }
    for (int j = 0; j < n_lon; j++, n++) {
        f[3 * n] = south, f[3 * n + 1] = RING(n_lat - 1, j + 1), f[3 * n + 2] = RING(n_lat - 1, j);
    }
#undef RING
    m->n_faces = n;
    return TSEG_OK;
}

#define TIME(label, stmt)                                                                          \
    do {                                                                                           \
        double w0_ = tseg_time_now(), c0_ = cpu_now();                                             \
        stmt;                                                                                      \
        double w_ = tseg_time_now() - w0_, c_ = cpu_now() - c0_;                                   \
        fprintf(stderr, "   %-34s wall %8.3f s   cpu %8.3f s\n", label, w_, c_);                   \
    } while (0)

int main(void)
{
    tseg_mesh s = {0}, loaded = {0}, coarse = {0};
    tseg_topology t;
    tseg_raycaster *rc = NULL;
    tseg_error err;
    int32_t *map = NULL;
    CHECK_EQ(uv_sphere(167, 166, &s), TSEG_OK);
    fprintf(stderr, "   UV sphere: %d faces, %d vertices\n", (int)s.n_faces, (int)s.n_vertices);
    const char *path = TSEG_TEST_TMP "/test_perf_sphere.off";
    CHECK_EQ(tseg_mesh_save_off(&s, path, &err), TSEG_OK);
    TIME("load OFF (file)", CHECK_EQ(tseg_mesh_load_file(path, NULL, &loaded, &err), TSEG_OK));
    remove(path);
    CHECK(tseg_mesh_hash(&loaded) == tseg_mesh_hash(&s));
    TIME("topology", CHECK_EQ(tseg_topology_build(&s, &t, &err), TSEG_OK));
    CHECK_EQ(t.n_components, 1);
    TIME("raycaster (Embree BVH)", CHECK_EQ(tseg_raycaster_create(&s, &rc, &err), TSEG_OK));
    double *sdf = tseg_malloc_array((size_t)s.n_faces, sizeof *sdf);
    double *c = tseg_malloc_array((size_t)s.n_faces, sizeof *c);
    tseg_sdf_params sp;
    tseg_sdf_params_init(&sp);
    TIME("SDF, 30 rays, 1 thread",
         CHECK_EQ(tseg_sdf_compute(&s, rc, &sp, sdf, &err), TSEG_OK));
    sp.n_threads = 2;
    TIME("SDF, 30 rays, 2 threads",
         CHECK_EQ(tseg_sdf_compute(&s, rc, &sp, sdf, &err), TSEG_OK));
    double mean = 0;
    int missing = 0;
    for (int f = 0; f < s.n_faces; f++) {
        if (sdf[f] == TSEG_SDF_MISSING)
            missing++;
        else
            mean += sdf[f];
    }
    mean /= (s.n_faces - missing);
    fprintf(stderr, "   SDF mean %.4f (diameter 2), %d missing\n", mean, missing);
    CHECK(mean > 1.8 && mean < 2.0);
    int32_t src = 0;
    TIME("geodesic field, one source",
         CHECK_EQ(tseg_geodesic_from_faces(&s, &t, &src, 1, c), TSEG_OK));
    double longest = 0;
    tseg_geodesic_params gp;
    tseg_geodesic_params_init(&gp);
    TIME("centricity, 32 samples",
         CHECK_EQ(tseg_geodesic_centricity(&s, &t, &gp, c, &longest, &err), TSEG_OK));
    double lo = 1e9, hi = 0;
    for (int f = 0; f < s.n_faces; f++) {
        lo = fmin(lo, c[f]);
        hi = fmax(hi, c[f]);
    }
    fprintf(stderr, "   centricity in [%.4f, %.4f] (pi/2 = 1.5708), longest %.4f (pi)\n", lo, hi,
            longest);
    CHECK(fabs(longest - TEST_PI) < 0.05 * TEST_PI);
    CHECK(lo > 0.97 * TEST_PI / 2 && hi < 1.03 * TEST_PI / 2);
    TIME("decimate to 2000 faces + map",
         CHECK_EQ(tseg_mesh_decimate(&s, 2000, &coarse, &map, &err), TSEG_OK));
    tseg_free(map);
    tseg_free(sdf);
    tseg_free(c);
    tseg_raycaster_destroy(rc);
    tseg_topology_free(&t);
    tseg_mesh_free(&coarse);
    tseg_mesh_free(&loaded);
    tseg_mesh_free(&s);
    return check_report();
}
