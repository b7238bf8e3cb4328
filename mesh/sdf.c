/*
 * sdf.c - the shape diameter function per face, and the fill step for faces without a value.
 *
 * For each face: n_rays rays leave the centroid inside a cone of full opening cone_degrees
 * around the inward normal -n. The directions are one fixed set for the whole mesh: ray i
 * makes the angle theta_i = (i + 1/2) / n_rays * half with the axis (evenly spread in angle,
 * the natural companion of the paper's 1/angle weights) at azimuth phi0 + i * golden angle,
 * with phi0 drawn from the seed. The set is mapped into each face's frame (face_frame): the
 * axis -n, and a first tangent pointing from the midpoint of the face's longest edge to the
 * opposite corner. That frame turns with the mesh, so a rotated mesh casts the same rays and
 * its signature changes only by float rounding (`transeg bench invariance` checks it), and it
 * does not depend on face order, nor on vertex order except for equilateral faces
 * (tseg_mesh_face_lead_corner). A frame built from -n alone (Duff et al.) is kept as the
 * fallback for degenerate faces; it is the same for every face with the same normal, so it
 * does not turn with the mesh.
 * Spreading the rays evenly in solid angle instead would put most of them near the rim,
 * where a ray measures a chord rather than the diameter: on a unit sphere (chord 2 cos
 * theta) the estimator gives 1.88 with the angle spread and 1.53 with the solid-angle one.
 *
 * Which hits count. The ray starts on the surface heading into the solid, so the first
 * surface it meets should be the far wall seen from inside: there the wall's outward normal
 * points along the ray, n_hit . d > 0 (the face is back-facing to the ray; the ray exits the
 * solid through it). A hit with n_hit . d <= 0 meets a wall from outside: the ray had already
 * left the solid (through a gap in a non-watertight mesh, or because the origin sits in a
 * crease and the ray started outside) and its length is not a local diameter, so it is
 * ignored. Shapira et al. phrase the test with the normal at the ray's origin ("ignore
 * intersections where the normal points in the same direction as the origin's normal"); we
 * use the ray direction instead because with a 120-degree cone the origin-normal test rejects
 * valid rays: on a sphere, a ray at more than 45 degrees from the axis hits a point whose
 * normal makes an acute angle with the origin's, although it crossed the interior exactly.
 * Misses, hits on the origin face, and hits nearer than tnear = 1e-5 * bbox diagonal (float
 * self-intersection noise; Embree stores vertices in single precision) are ignored too.
 *
 * Aggregation (paper, section 3): the median and the standard deviation of the valid lengths
 * are taken; lengths farther than outlier_sigma standard deviations from the median are
 * dropped; the rest are averaged with weight 1/angle between the ray and the cone axis. The
 * angle is floored at half/sqrt(n_rays) (about 11 degrees for the paper's cone and 30 rays)
 * so that the rays nearest the axis do not take an unbounded weight. uniform_weights = 1 gives
 * a plain mean instead.
 *
 * Threads: faces are split into contiguous blocks, one per thread; every face is computed
 * independently from the same inputs, so the result is bit-identical for any thread count.
 *
 * References: L. Shapira, A. Shamir, D. Cohen-Or, "Consistent mesh partitioning and
 * skeletonisation using the shape diameter function", The Visual Computer 24(4), 2008,
 * section 3 (cone of 120 degrees, 30 rays, median +- 1 std-dev, 1/angle weights). T. Duff et
 * al., "Building an orthonormal basis, revisited", JCGT 6(1), 2017 (the face frame).
 */
#include "mesh_int.h"

#include <math.h>
#include <pthread.h>
#include <string.h>

#define SDF_PI 3.14159265358979323846
#define SDF_MAX_RAYS 1024

void tseg_sdf_params_init(tseg_sdf_params *params)
{
    params->n_rays = 30;          /* Shapira et al. 2008, section 3 */
    params->cone_degrees = 120.0; /* ibid.: full opening of the cone */
    params->outlier_sigma = 1.0;  /* ibid.: keep lengths within one std-dev of the median */
    params->seed = 0x5DF5EED;
    params->uniform_weights = 0; /* ibid.: weights are the inverse angle to the cone axis */
    params->n_threads = 1;
}

typedef struct sdf_shared {
    const tseg_mesh *mesh;
    const tseg_raycaster *rc;
    const double *normals;    /* [n_faces*3] */
    const double *centroids;  /* [n_faces*3] */
    const double *local_dirs; /* [n_rays*3], z = cone axis */
    const double *weights;    /* [n_rays] */
    int n_rays;
    double outlier_sigma;
    double tnear;
    double *out_sdf;
} sdf_shared;

typedef struct sdf_job {
    const sdf_shared *shared;
    const int32_t *faces; /* the faces to cast from, NULL: every face */
    int32_t begin, end;   /* a range of faces[] (or of the face indices) */
    double *work;         /* [n_rays * 11] doubles */
    int32_t *hit_face;
    pthread_t thread;
    int started;
} sdf_job;

/* Orthonormal basis (b1, b2) completing the unit vector a (Duff et al. 2017). */
static void basis(const double *a, double *b1, double *b2)
{
    double sign = a[2] >= 0 ? 1.0 : -1.0;
    double p = -1.0 / (sign + a[2]);
    double q = a[0] * a[1] * p;
    b1[0] = 1.0 + sign * a[0] * a[0] * p;
    b1[1] = sign * q;
    b1[2] = -sign * a[0];
    b2[0] = q;
    b2[1] = sign + a[1] * a[1] * p;
    b2[2] = -a[1];
}

/*
 * The face frame of the file comment: (b1, b2, axis) orthonormal, b1 from the longest edge's
 * midpoint towards the opposite corner, projected onto the plane normal to axis.
 */
static void face_frame(const tseg_mesh *mesh, int32_t f, const double *axis, double *b1, double *b2)
{
    const int32_t *t = mesh->faces + 3 * (size_t)f;
    int corner = tseg_mesh_face_lead_corner(mesh, f);
    const double *pa = mesh->vertices + 3 * (size_t)t[(corner + 1) % 3];
    const double *pb = mesh->vertices + 3 * (size_t)t[(corner + 2) % 3];
    double longest = sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                          (pa[2] - pb[2]) * (pa[2] - pb[2]));
    if (longest > 0) {
        const double *o = mesh->vertices + 3 * (size_t)t[corner];
        const double *p = mesh->vertices + 3 * (size_t)t[(corner + 1) % 3];
        const double *q = mesh->vertices + 3 * (size_t)t[(corner + 2) % 3];
        double d[3], dot = 0, norm = 0;
        for (int k = 0; k < 3; k++) {
            d[k] = o[k] - 0.5 * (p[k] + q[k]);
            dot += d[k] * axis[k];
        }
        for (int k = 0; k < 3; k++) {
            d[k] -= dot * axis[k];
            norm += d[k] * d[k];
        }
        norm = sqrt(norm);
        if (norm > 1e-12 * longest && isfinite(norm)) {
            for (int k = 0; k < 3; k++)
                b1[k] = d[k] / norm;
            b2[0] = axis[1] * b1[2] - axis[2] * b1[1];
            b2[1] = axis[2] * b1[0] - axis[0] * b1[2];
            b2[2] = axis[0] * b1[1] - axis[1] * b1[0];
            return;
        }
    }
    basis(axis, b1, b2);
}

static void sort_small(double *x, int n)
{
    for (int i = 1; i < n; i++) {
        double v = x[i];
        int j = i - 1;
        while (j >= 0 && x[j] > v) {
            x[j + 1] = x[j];
            j--;
        }
        x[j + 1] = v;
    }
}

static double face_sdf(const sdf_shared *s, int32_t f, double *work, int32_t *hit_face)
{
    const int n = s->n_rays;
    double *origins = work, *dirs = work + 3 * n, *t = work + 6 * n;
    double *len = work + 7 * n, *w = work + 8 * n, *sorted = work + 9 * n;
    const double *nf = s->normals + 3 * (size_t)f;
    if (nf[0] == 0 && nf[1] == 0 && nf[2] == 0) return TSEG_SDF_MISSING;
    double axis[3] = {-nf[0], -nf[1], -nf[2]}, b1[3], b2[3];
    face_frame(s->mesh, f, axis, b1, b2);
    const double *c = s->centroids + 3 * (size_t)f;
    for (int i = 0; i < n; i++) {
        const double *l = s->local_dirs + 3 * i;
        for (int k = 0; k < 3; k++) {
            origins[3 * i + k] = c[k];
            dirs[3 * i + k] = l[0] * b1[k] + l[1] * b2[k] + l[2] * axis[k];
        }
    }
    tseg_raycaster_cast(s->rc, (size_t)n, origins, dirs, s->tnear, t, hit_face);

    int m = 0;
    for (int i = 0; i < n; i++) {
        int32_t g = hit_face[i];
        if (g < 0 || g == f || !(t[i] > s->tnear)) continue;
        const double *ng = s->normals + 3 * (size_t)g;
        const double *d = dirs + 3 * i;
        if (!(ng[0] * d[0] + ng[1] * d[1] + ng[2] * d[2] > 0)) continue; /* see file comment */
        len[m] = t[i];
        w[m] = s->weights[i];
        m++;
    }
    if (m == 0) return TSEG_SDF_MISSING;

    memcpy(sorted, len, (size_t)m * sizeof *sorted);
    sort_small(sorted, m);
    double median = (m % 2) ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
    double mean = 0;
    for (int i = 0; i < m; i++)
        mean += len[i];
    mean /= m;
    double var = 0;
    for (int i = 0; i < m; i++)
        var += (len[i] - mean) * (len[i] - mean);
    double sd = sqrt(var / m);
    /* The tolerance term keeps every ray when all lengths agree up to rounding. */
    double keep = s->outlier_sigma * sd + 1e-12 * median;
    double sum = 0, wsum = 0;
    for (int i = 0; i < m; i++) {
        if (fabs(len[i] - median) > keep) continue;
        sum += w[i] * len[i];
        wsum += w[i];
    }
    if (!(wsum > 0)) return median;
    return sum / wsum;
}

static void *sdf_worker(void *arg)
{
    sdf_job *job = arg;
    for (int32_t i = job->begin; i < job->end; i++) {
        int32_t f = job->faces ? job->faces[i] : i;
        job->shared->out_sdf[f] = face_sdf(job->shared, f, job->work, job->hit_face);
    }
    return NULL;
}

tseg_status tseg_sdf_compute(const tseg_mesh *mesh, const tseg_raycaster *rc,
                             const tseg_sdf_params *params, double *out_sdf, tseg_error *err)
{
    return tseg_sdf_compute_faces(mesh, rc, params, NULL, mesh ? mesh->n_faces : 0, out_sdf, err);
}

tseg_status tseg_sdf_compute_faces(const tseg_mesh *mesh, const tseg_raycaster *rc,
                                   const tseg_sdf_params *params, const int32_t *faces,
                                   int32_t n_list, double *out_sdf, tseg_error *err)
{
    tseg_status status = TSEG_OK;
    tseg_sdf_params defaults;
    double *normals = NULL, *centroids = NULL, *local = NULL, *weights = NULL, *work = NULL;
    int32_t *hits = NULL;
    sdf_job *jobs = NULL;

    if (!params) {
        tseg_sdf_params_init(&defaults);
        params = &defaults;
    }
    status = tseg_mesh_validate(mesh, "sdf", err);
    if (status != TSEG_OK) return status;
    if (!rc || !out_sdf) return tseg_error_set(err, TSEG_INVAL, "sdf: NULL raycaster or output");
    if (tseg_mesh_int_raycaster_n_faces(rc) != mesh->n_faces)
        return tseg_error_set(err, TSEG_INVAL,
                              "sdf: the raycaster was built for %d faces, the mesh has %d",
                              (int)tseg_mesh_int_raycaster_n_faces(rc), (int)mesh->n_faces);
    if (params->n_rays < 1 || params->n_rays > SDF_MAX_RAYS || !(params->cone_degrees > 0) ||
        !(params->cone_degrees < 180) || !(params->outlier_sigma > 0) || params->n_threads < 1 ||
        params->n_threads > 256)
        return tseg_error_set(err, TSEG_INVAL,
                              "sdf: bad parameters (n_rays %d in 1..%d, cone %g in (0,180) "
                              "degrees, outlier_sigma %g > 0, n_threads %d in 1..256)",
                              params->n_rays, SDF_MAX_RAYS, params->cone_degrees,
                              params->outlier_sigma, params->n_threads);

    if (faces) {
        if (n_list < 0 || n_list > mesh->n_faces)
            return tseg_error_set(err, TSEG_INVAL, "sdf: %d faces listed, the mesh has %d",
                                  (int)n_list, (int)mesh->n_faces);
        for (int32_t i = 0; i < n_list; i++)
            if (faces[i] < 0 || faces[i] >= mesh->n_faces)
                return tseg_error_set(err, TSEG_INVAL, "sdf: listed face %d out of range 0..%d",
                                      (int)faces[i], (int)mesh->n_faces - 1);
        for (int32_t f = 0; f < mesh->n_faces; f++)
            out_sdf[f] = TSEG_SDF_MISSING;
    } else {
        n_list = mesh->n_faces;
    }
    if (n_list == 0) return TSEG_OK;

    const int n = params->n_rays;
    int n_threads = params->n_threads;
    if (n_threads > n_list) n_threads = (int)n_list;
    normals = tseg_malloc_array((size_t)mesh->n_faces * 3, sizeof *normals);
    centroids = tseg_malloc_array((size_t)mesh->n_faces * 3, sizeof *centroids);
    local = tseg_malloc_array((size_t)n * 3, sizeof *local);
    weights = tseg_malloc_array((size_t)n, sizeof *weights);
    work = tseg_malloc_array((size_t)n_threads * (size_t)n * 11, sizeof *work);
    hits = tseg_malloc_array((size_t)n_threads * (size_t)n, sizeof *hits);
    jobs = tseg_calloc((size_t)n_threads, sizeof *jobs);
    if (!normals || !centroids || !local || !weights || !work || !hits || !jobs) {
        status =
            tseg_error_set(err, TSEG_NOMEM, "sdf: out of memory for %d faces", (int)mesh->n_faces);
        goto done;
    }
    tseg_mesh_face_normals(mesh, normals);
    tseg_mesh_face_centroids(mesh, centroids);

    /* The fixed ray set: evenly spread in angle from the axis, golden-angle azimuths. */
    tseg_rng rng;
    tseg_rng_seed(&rng, params->seed);
    const double half = 0.5 * params->cone_degrees * SDF_PI / 180.0;
    const double phi0 = 2.0 * SDF_PI * tseg_rng_uniform(&rng);
    const double golden = SDF_PI * (3.0 - sqrt(5.0));
    const double angle_floor = half / sqrt((double)n);
    for (int i = 0; i < n; i++) {
        double angle = ((double)i + 0.5) / (double)n * half;
        double phi = phi0 + golden * (double)i;
        local[3 * i] = sin(angle) * cos(phi);
        local[3 * i + 1] = sin(angle) * sin(phi);
        local[3 * i + 2] = cos(angle);
        weights[i] = params->uniform_weights ? 1.0 : 1.0 / fmax(angle, angle_floor);
    }

    sdf_shared shared = {mesh,
                         rc,
                         normals,
                         centroids,
                         local,
                         weights,
                         n,
                         params->outlier_sigma,
                         1e-5 * tseg_mesh_bbox_diagonal(mesh),
                         out_sdf};
    for (int k = 0; k < n_threads; k++) {
        jobs[k].shared = &shared;
        jobs[k].faces = faces;
        jobs[k].begin = (int32_t)((int64_t)n_list * k / n_threads);
        jobs[k].end = (int32_t)((int64_t)n_list * (k + 1) / n_threads);
        jobs[k].work = work + (size_t)k * (size_t)n * 11;
        jobs[k].hit_face = hits + (size_t)k * (size_t)n;
    }
    /* Job 0 runs on the calling thread; a job whose thread cannot start runs here too. */
    for (int k = 1; k < n_threads; k++)
        jobs[k].started = pthread_create(&jobs[k].thread, NULL, sdf_worker, &jobs[k]) == 0;
    sdf_worker(&jobs[0]);
    for (int k = 1; k < n_threads; k++) {
        if (jobs[k].started)
            pthread_join(jobs[k].thread, NULL);
        else
            sdf_worker(&jobs[k]);
    }
done:
    tseg_free(normals);
    tseg_free(centroids);
    tseg_free(local);
    tseg_free(weights);
    tseg_free(work);
    tseg_free(hits);
    tseg_free(jobs);
    return status;
}

/* ---------------------------------------------------------------- fill step */

static int is_valid(double x)
{
    return isfinite(x) && x >= 0;
}

/* Area of face f: tseg_mesh_face_areas on the one-face view of the mesh (no allocation, so
   the fill step cannot fail). */
static double face_area(const tseg_mesh *mesh, int32_t f)
{
    tseg_mesh one = *mesh;
    one.faces = mesh->faces + 3 * (size_t)f;
    one.n_faces = 1;
    double area;
    tseg_mesh_face_areas(&one, &area);
    return area;
}

/* Area-weighted mean of the valid neighbours of f (plain mean if their areas are all 0).
   Returns 0 when f has no valid neighbour. pending marks faces filled in the current wave;
   they do not count yet (NULL: every valid value counts). */
static int neighbour_mean(const tseg_mesh *mesh, const tseg_topology *topology, const double *sdf,
                          const uint8_t *pending, int32_t f, double *out)
{
    double sum = 0, wsum = 0, plain = 0;
    int count = 0;
    for (int e = 0; e < 3; e++) {
        int32_t g = topology->face_neighbors[3 * (size_t)f + (size_t)e];
        if (g < 0 || !is_valid(sdf[g]) || (pending && pending[g])) continue;
        double a = face_area(mesh, g);
        sum += a * sdf[g];
        wsum += a;
        plain += sdf[g];
        count++;
    }
    if (count == 0) return 0;
    *out = wsum > 0 ? sum / wsum : plain / count;
    return 1;
}

/* Lower median of the valid values without allocating: bisection on the IEEE bit patterns,
   which order like the values for non-negative doubles. Returns -1 when nothing is valid. */
static double valid_median(const double *sdf, int32_t n)
{
    int64_t n_valid = 0;
    for (int32_t f = 0; f < n; f++)
        n_valid += is_valid(sdf[f]);
    if (n_valid == 0) return -1.0;
    int64_t rank = (n_valid - 1) / 2;            /* 0-based rank of the lower median */
    uint64_t lo = 0, hi = 0x7FF0000000000000ULL; /* bits of +0.0 .. +inf */
    while (lo < hi) {
        uint64_t mid = lo + (hi - lo) / 2;
        int64_t at_most = 0;
        for (int32_t f = 0; f < n; f++) {
            if (!is_valid(sdf[f])) continue;
            uint64_t bits;
            double x = sdf[f] == 0.0 ? 0.0 : sdf[f];
            memcpy(&bits, &x, sizeof bits);
            at_most += bits <= mid;
        }
        if (at_most > rank)
            hi = mid;
        else
            lo = mid + 1;
    }
    double out;
    memcpy(&out, &lo, sizeof out);
    return out;
}

void tseg_sdf_fill_missing(const tseg_mesh *mesh, const tseg_topology *topology, double *sdf)
{
    const int32_t n = mesh->n_faces;
    for (int32_t f = 0; f < n; f++)
        if (!is_valid(sdf[f])) sdf[f] = TSEG_SDF_MISSING;

    /* Waves: a face is filled from neighbours that were valid before the wave started, so the
       result does not depend on face order. If the marker array cannot be allocated, fall back
       to in-place sweeps in face order (still deterministic, order-dependent values). */
    uint8_t *pending = tseg_calloc((size_t)n, 1);
    for (;;) {
        int32_t filled = 0, remaining = 0;
        for (int32_t f = 0; f < n; f++) {
            if (sdf[f] != TSEG_SDF_MISSING) continue;
            double value;
            if (neighbour_mean(mesh, topology, sdf, pending, f, &value)) {
                sdf[f] = value;
                if (pending) pending[f] = 1;
                filled++;
            } else {
                remaining++;
            }
        }
        if (pending)
            for (int32_t f = 0; f < n; f++)
                pending[f] = 0;
        if (filled == 0 || remaining == 0) break;
    }
    tseg_free(pending);

    /* Whatever is left lies in components without any valid face. */
    int any_left = 0;
    for (int32_t f = 0; f < n && !any_left; f++)
        any_left = sdf[f] == TSEG_SDF_MISSING;
    if (!any_left) return;
    double fallback = valid_median(sdf, n);
    if (fallback < 0) fallback = tseg_mesh_bbox_diagonal(mesh) / 10.0;
    for (int32_t f = 0; f < n; f++)
        if (sdf[f] == TSEG_SDF_MISSING) sdf[f] = fallback;
}
