/*
 * spatial.c - label evidence from rigid registration (departure from the method paper's
 * Sec. 4.3, which labels a segment from its 79-D reconstruction alone).
 *
 * Each shape is a cloud of its surface samples (the describe context's area-weighted
 * samples, gathered in the canonical face order) in its own principal frame: centred on the
 * samples' mean, rotated onto the eigenvectors of their covariance (largest variance first),
 * scaled to unit RMS radius. A principal frame is defined only up to the signs of its axes
 * and, when two variances are close, their order, so the query cloud is tried in all 48
 * signed axis permutations (reflections included: a mirrored part keeps its label) against
 * each retrieved labeled shape; the one with the smallest symmetric chamfer distance (mean
 * squared nearest-point distance, both ways, on TSEG_SPATIAL_CHAMFER_POINTS points of each)
 * is refined by iterative closest points (TSEG_SPATIAL_ICP_ITERATIONS steps of the best
 * orthogonal map from the query's points to their nearest reference points: the polar factor
 * of their cross-covariance, Besl & McKay 1992 with Horn's closed form), and the final
 * chamfer distance is the registration's fit. Every query sample then takes the label of
 * its nearest reference point, and the retrieved shapes vote with weight
 * exp(-(fit / best fit - 1) / tau): shapes that register well decide.
 *
 * In the labeling these votes become a segment's share of each label (label_votes.c); the
 * prototype's measurements of these steps are in bench/RESULTS.md.
 *
 * Invariance: the frame is the cloud's own (translation, rotation, uniform scale), the
 * orientation search covers its sign and order ambiguity, and every sum runs over the points
 * in canonical face order, so face and vertex numbering do not matter. A shape whose two or
 * three variances are equal (a surface of revolution, a cube) has an arbitrary frame within
 * that eigenspace; for a surface of revolution that is harmless, the registration sees the
 * same cloud either way.
 */
#include "segment_int.h"

#include <math.h>
#include <string.h>

void tseg_spatial_cloud_free(tseg_spatial_cloud *cloud)
{
    if (!cloud) return;
    tseg_free(cloud->points);
    tseg_free(cloud->labels);
    tseg_free(cloud->faces);
    memset(cloud, 0, sizeof *cloud);
}

tseg_status tseg_spatial_cloud_build(const tseg_describe_context *ctx, const int32_t *face_label,
                                     int32_t max_points, tseg_spatial_cloud *out,
                                     tseg_error *err)
{
    memset(out, 0, sizeof *out);
    if (!ctx || !ctx->mesh || max_points < 0)
        return tseg_error_set(err, TSEG_INVAL, "spatial: bad arguments");
    int32_t n_faces = ctx->mesh->n_faces, n_all = ctx->n_samples;
    if (n_all < 4)
        return tseg_error_set(err, TSEG_NUMERIC, "spatial: the mesh has %d surface samples",
                              (int)n_all);
    int32_t step = max_points > 0 && n_all > max_points ? (n_all + max_points - 1) / max_points : 1;
    int32_t n = (n_all + step - 1) / step;
    double *all = tseg_malloc_array((size_t)n_all * 3, sizeof(double));
    int32_t *all_face = tseg_malloc_array((size_t)n_all, sizeof(int32_t));
    out->points = tseg_malloc_array((size_t)n * 3, sizeof(double));
    out->faces = tseg_malloc_array((size_t)n, sizeof(int32_t));
    out->labels = face_label ? tseg_malloc_array((size_t)n, sizeof(int32_t)) : NULL;
    if (!all || !all_face || !out->points || !out->faces || (face_label && !out->labels)) {
        tseg_free(all);
        tseg_free(all_face);
        tseg_spatial_cloud_free(out);
        return tseg_error_set(err, TSEG_NOMEM, "spatial: out of memory");
    }
    /* every sample, in canonical face order */
    int32_t m = 0;
    for (int32_t r = 0; r < n_faces; r++) {
        int32_t f = ctx->face_order ? ctx->face_order[r] : r;
        for (int32_t s = ctx->face_sample_start[f]; s < ctx->face_sample_start[f + 1]; s++) {
            memcpy(all + 3 * (size_t)m, ctx->sample_points + 3 * (size_t)s, 3 * sizeof(double));
            all_face[m++] = f;
        }
    }
    double mean[3] = {0, 0, 0}, cov[3][3] = {{0}}, r2 = 0;
    for (int32_t i = 0; i < m; i++)
        for (int a = 0; a < 3; a++) mean[a] += all[3 * (size_t)i + (size_t)a];
    for (int a = 0; a < 3; a++) mean[a] /= m;
    for (int32_t i = 0; i < m; i++) {
        double d[3];
        for (int a = 0; a < 3; a++) d[a] = all[3 * (size_t)i + (size_t)a] - mean[a];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) cov[a][b] += d[a] * d[b] / m;
        r2 += (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / m;
    }
    if (!(r2 > 0) || !isfinite(r2)) {
        tseg_free(all);
        tseg_free(all_face);
        tseg_spatial_cloud_free(out);
        return tseg_error_set(err, TSEG_NUMERIC, "spatial: the surface samples span no volume");
    }
    double vec[3][3], val[3];
    tseg_describe_jacobi3(cov, vec);
    for (int a = 0; a < 3; a++) val[a] = cov[a][a];
    int ord[3] = {0, 1, 2};
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++)
            if (val[ord[b]] > val[ord[a]]) {
                int t = ord[a];
                ord[a] = ord[b];
                ord[b] = t;
            }
    double scale = 1 / sqrt(r2);
    for (int32_t i = 0, k = 0; i < m; i += step, k++) {
        double d[3];
        for (int a = 0; a < 3; a++) d[a] = all[3 * (size_t)i + (size_t)a] - mean[a];
        for (int a = 0; a < 3; a++) {
            double x = 0;
            for (int b = 0; b < 3; b++) x += vec[b][ord[a]] * d[b];
            out->points[3 * (size_t)k + (size_t)a] = x * scale;
        }
        out->faces[k] = all_face[i];
        if (out->labels) out->labels[k] = face_label[all_face[i]];
    }
    out->n = n;
    tseg_free(all);
    tseg_free(all_face);
    return TSEG_OK;
}

static const int axis_perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                     {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};

/* Index of the point of b [nb*3] nearest to p (the first of equals), its squared distance. */
static int32_t nearest_point(const double *p, const double *b, int32_t nb, double *out_d2)
{
    double best = INFINITY;
    int32_t at = 0;
    for (int32_t j = 0; j < nb; j++) {
        double dx = p[0] - b[3 * (size_t)j], dy = p[1] - b[3 * (size_t)j + 1],
               dz = p[2] - b[3 * (size_t)j + 2];
        double d = dx * dx + dy * dy + dz * dz;
        if (d < best) {
            best = d;
            at = j;
        }
    }
    *out_d2 = best;
    return at;
}

/* Mean squared nearest-point distance from a [na*3] to b [nb*3] plus from b to a. */
static double chamfer(const double *a, int32_t na, const double *b, int32_t nb)
{
    double s_ab = 0, s_ba = 0, d;
    for (int32_t i = 0; i < na; i++) {
        nearest_point(a + 3 * (size_t)i, b, nb, &d);
        s_ab += d;
    }
    for (int32_t j = 0; j < nb; j++) {
        nearest_point(b + 3 * (size_t)j, a, na, &d);
        s_ba += d;
    }
    return s_ab / na + s_ba / nb;
}

/* Every step-th of the n points into out [ceil(n/step)*3]; returns the count. */
static int32_t strided(const double *points, int32_t n, int32_t step, double *out)
{
    int32_t k = 0;
    for (int32_t i = 0; i < n; i += step, k++) memcpy(out + 3 * (size_t)k, points + 3 * (size_t)i, 3 * sizeof(double));
    return k;
}

static void apply_map(const double map[12], const double *in, double *out)
{
    for (int b = 0; b < 3; b++)
        out[b] = map[9 + b] + map[b] * in[0] + map[3 + b] * in[1] + map[6 + b] * in[2];
}

tseg_status tseg_spatial_register(const tseg_spatial_cloud *query, const tseg_spatial_cloud *ref,
                                  double out_map[12], double *out_fit, tseg_error *err)
{
    if (!query || !ref || query->n < 1 || ref->n < 1 || !out_map || !out_fit)
        return tseg_error_set(err, TSEG_INVAL, "spatial: bad arguments");
    int32_t sq = (query->n + TSEG_SPATIAL_CHAMFER_POINTS - 1) / TSEG_SPATIAL_CHAMFER_POINTS;
    int32_t sr = (ref->n + TSEG_SPATIAL_CHAMFER_POINTS - 1) / TSEG_SPATIAL_CHAMFER_POINTS;
    int32_t iq = (query->n + TSEG_SPATIAL_ICP_POINTS - 1) / TSEG_SPATIAL_ICP_POINTS;
    size_t cap = (size_t)query->n + (size_t)ref->n;
    double *qs = tseg_malloc_array(cap * 3, sizeof(double));
    double *rs = tseg_malloc_array(cap * 3, sizeof(double));
    double *qi = tseg_malloc_array(cap * 3, sizeof(double));
    double *moved = tseg_malloc_array(cap * 3, sizeof(double));
    double *target = tseg_malloc_array(cap * 3, sizeof(double));
    if (!qs || !rs || !qi || !moved || !target) {
        tseg_free(qs);
        tseg_free(rs);
        tseg_free(qi);
        tseg_free(moved);
        tseg_free(target);
        return tseg_error_set(err, TSEG_NOMEM, "spatial: out of memory");
    }
    int32_t nq = strided(query->points, query->n, sq, qs);
    int32_t nr = strided(ref->points, ref->n, sr, rs);
    int32_t ni = strided(query->points, query->n, iq, qi);
    /* the 48 signed axis permutations: x'_a = sign_a x_perm(a) */
    double best = INFINITY, map[12];
    for (int o = 0; o < 48; o++) {
        const int *pm = axis_perms[o / 8];
        double cand[12] = {0};
        for (int a = 0; a < 3; a++) cand[3 * pm[a] + a] = ((o >> a) & 1) ? -1.0 : 1.0;
        for (int32_t i = 0; i < nq; i++) apply_map(cand, qs + 3 * (size_t)i, moved + 3 * (size_t)i);
        double c = chamfer(moved, nq, rs, nr);
        if (c < best) {
            best = c;
            memcpy(map, cand, sizeof map);
        }
    }
    /* ICP: the orthogonal R and shift t minimising sum |R^T (x - cx) + cy - y|^2 over the
       query points x and their nearest reference points y: R = H (H^T H)^-1/2 with
       H = sum (x - cx)(y - cy)^T (the polar factor; reflections allowed) */
    for (int it = 0; it < TSEG_SPATIAL_ICP_ITERATIONS; it++) {
        double cx[3] = {0, 0, 0}, cy[3] = {0, 0, 0}, h[3][3] = {{0}}, d2;
        for (int32_t i = 0; i < ni; i++) {
            double *x = moved + 3 * (size_t)i, *y = target + 3 * (size_t)i;
            apply_map(map, qi + 3 * (size_t)i, x);
            int32_t j = nearest_point(x, ref->points, ref->n, &d2);
            memcpy(y, ref->points + 3 * (size_t)j, 3 * sizeof(double));
            for (int a = 0; a < 3; a++) {
                cx[a] += x[a] / ni;
                cy[a] += y[a] / ni;
            }
        }
        for (int32_t i = 0; i < ni; i++)
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++)
                    h[a][b] += (moved[3 * (size_t)i + (size_t)a] - cx[a]) * (target[3 * (size_t)i + (size_t)b] - cy[b]);
        double hth[3][3], v[3][3], e[3], inv[3][3], rot[3][3];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                hth[a][b] = 0;
                for (int k = 0; k < 3; k++) hth[a][b] += h[k][a] * h[k][b];
            }
        tseg_describe_jacobi3(hth, v);
        for (int k = 0; k < 3; k++) e[k] = hth[k][k];
        int ok = 1;
        for (int k = 0; k < 3; k++) ok &= e[k] > 1e-18 * (e[0] + e[1] + e[2]) && isfinite(e[k]);
        if (!ok) break; /* a flat or degenerate correspondence: keep the current map */
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                inv[a][b] = 0;
                for (int k = 0; k < 3; k++) inv[a][b] += v[a][k] * v[b][k] / sqrt(e[k]);
            }
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                rot[a][b] = 0;
                for (int k = 0; k < 3; k++) rot[a][b] += h[a][k] * inv[k][b];
            }
        /* compose: x -> R^T (map(x) - cx) + cy */
        double next[12];
        for (int col = 0; col < 3; col++) /* the linear part's column for input axis col */
            for (int b = 0; b < 3; b++) {
                double s = 0;
                for (int a = 0; a < 3; a++) s += rot[a][b] * map[3 * col + a];
                next[3 * col + b] = s;
            }
        for (int b = 0; b < 3; b++) {
            double s = cy[b];
            for (int a = 0; a < 3; a++) s += rot[a][b] * (map[9 + a] - cx[a]);
            next[9 + b] = s;
        }
        memcpy(map, next, sizeof map);
    }
    for (int32_t i = 0; i < nq; i++) apply_map(map, qs + 3 * (size_t)i, moved + 3 * (size_t)i);
    *out_fit = chamfer(moved, nq, rs, nr);
    memcpy(out_map, map, sizeof map);
    tseg_free(qs);
    tseg_free(rs);
    tseg_free(qi);
    tseg_free(moved);
    tseg_free(target);
    return TSEG_OK;
}

tseg_status tseg_spatial_transfer(const tseg_spatial_cloud *query, const double map[12],
                                  const tseg_spatial_cloud *ref, int32_t *out_labels,
                                  tseg_error *err)
{
    if (!query || !ref || !ref->labels || !map || !out_labels || ref->n < 1)
        return tseg_error_set(err, TSEG_INVAL, "spatial: bad arguments");
    for (int32_t i = 0; i < query->n; i++) {
        double x[3], d2;
        apply_map(map, query->points + 3 * (size_t)i, x);
        out_labels[i] = ref->labels[nearest_point(x, ref->points, ref->n, &d2)];
    }
    return TSEG_OK;
}
