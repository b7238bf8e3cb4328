/*
 * decimate.c - quadric decimation (through the OpenMesh bridge) and the map from every
 * original face to a face of the coarse mesh.
 *
 * The map: fine face f goes to the coarse triangle nearest to f's centroid (point-triangle
 * distance), among the coarse faces whose normal agrees with f's (dot > 0) when one is at
 * most twice as far as the nearest coarse face of any orientation. Distances to triangles,
 * not to their centroids, keep the two sides of a thin part (a plate, a finger) apart: a top
 * face lies on a top coarse triangle although a bottom centroid may be closer than any top
 * centroid. Candidates come from a uniform grid (about one coarse face per cell) in which
 * every coarse triangle is listed in each cell its bounding box meets; the cells are searched
 * in growing cubic shells around the fine centroid's cell until no unseen triangle can be
 * nearer (one not met in shells 0..r-1 is at least (r-1) cells away, whatever its size, so
 * long slivers of the decimation do not widen every search); ties go to the lower coarse
 * index, so the map is deterministic.
 *
 * References: M. Garland, P. Heckbert, "Surface simplification using quadric error
 * metrics", SIGGRAPH 1997 (OpenMesh's ModQuadricT).
 */
#include "mesh_int.h"
#include "openmesh_bridge_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct grid {
    double lo[3];
    double cell;
    int32_t dim[3];
    int32_t *start; /* [cells+1] CSR of coarse faces per cell */
    int32_t *items;
} grid;

static int32_t clampi(int64_t x, int32_t hi)
{
    return (int32_t)(x < 0 ? 0 : x > hi ? hi : x);
}

static size_t cell_index(const grid *g, int32_t i, int32_t j, int32_t k)
{
    return ((size_t)k * (size_t)g->dim[1] + (size_t)j) * (size_t)g->dim[0] + (size_t)i;
}

static void cell_of(const grid *g, const double *p, int32_t *ijk)
{
    for (int a = 0; a < 3; a++)
        ijk[a] = clampi((int64_t)floor((p[a] - g->lo[a]) / g->cell), g->dim[a] - 1);
}

static void cell_range(const grid *g, const double *pa, const double *pb, const double *pc,
                       int32_t *lo, int32_t *hi)
{
    double mn[3], mx[3];
    for (int a = 0; a < 3; a++) {
        mn[a] = fmin(pa[a], fmin(pb[a], pc[a]));
        mx[a] = fmax(pa[a], fmax(pb[a], pc[a]));
    }
    cell_of(g, mn, lo);
    cell_of(g, mx, hi);
}

/* The grid over the coarse triangles: cells of about one centroid each, every triangle listed
   in each cell its bounding box meets (ascending triangle index within a cell). */
static tseg_status grid_build(grid *g, const tseg_mesh *coarse)
{
    int32_t n = coarse->n_faces;
    const double *v = coarse->vertices;
    double hi[3];
    for (int a = 0; a < 3; a++)
        g->lo[a] = hi[a] = v[a];
    for (int32_t i = 1; i < coarse->n_vertices; i++)
        for (int a = 0; a < 3; a++) {
            double x = v[3 * (size_t)i + (size_t)a];
            if (x < g->lo[a]) g->lo[a] = x;
            if (x > hi[a]) hi[a] = x;
        }
    double ext = 0;
    for (int a = 0; a < 3; a++)
        ext = fmax(ext, hi[a] - g->lo[a]);
    int32_t per_axis = (int32_t)ceil(cbrt((double)n));
    if (per_axis < 1) per_axis = 1;
    g->cell = ext > 0 ? ext / per_axis : 1.0;
    size_t cells = 1;
    for (int a = 0; a < 3; a++) {
        g->dim[a] = clampi((int64_t)floor((hi[a] - g->lo[a]) / g->cell) + 1, per_axis);
        cells *= (size_t)g->dim[a];
    }
    g->start = tseg_calloc(cells + 1, sizeof *g->start);
    if (!g->start) return TSEG_NOMEM;
    size_t total = 0;
    for (int pass = 0; pass < 2; pass++) {
        for (int32_t t = 0; t < n; t++) {
            const int32_t *f = coarse->faces + 3 * (size_t)t;
            int32_t lo[3], up[3];
            cell_range(g, v + 3 * (size_t)f[0], v + 3 * (size_t)f[1], v + 3 * (size_t)f[2], lo, up);
            for (int32_t k = lo[2]; k <= up[2]; k++)
                for (int32_t j = lo[1]; j <= up[1]; j++)
                    for (int32_t i = lo[0]; i <= up[0]; i++) {
                        size_t c = cell_index(g, i, j, k);
                        if (pass == 0)
                            g->start[c + 1]++;
                        else
                            g->items[g->start[c]++] = t;
                    }
        }
        if (pass == 0) {
            for (size_t c = 0; c < cells; c++)
                g->start[c + 1] += g->start[c];
            total = (size_t)g->start[cells];
            if (total > (size_t)INT32_MAX) return TSEG_NOMEM;
            g->items = tseg_malloc_array(total > 0 ? total : 1, sizeof *g->items);
            if (!g->items) return TSEG_NOMEM;
        }
    }
    /* the fill pass advanced each start to the next cell's: shift back */
    for (size_t c = cells; c > 0; c--)
        g->start[c] = g->start[c - 1];
    g->start[0] = 0;
    return TSEG_OK;
}

static void grid_free(grid *g)
{
    tseg_free(g->start);
    tseg_free(g->items);
}

static double dist2(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

/* Squared distance from p to triangle abc (closest point by Voronoi regions; Ericson,
   "Real-Time Collision Detection", 5.1.5). */
static double point_triangle_dist2(const double *p, const double *a, const double *b,
                                   const double *c)
{
    double ab[3], ac[3], ap[3], q[3];
    for (int k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ac[k] = c[k] - a[k];
        ap[k] = p[k] - a[k];
    }
#define DOT(u, v) ((u)[0] * (v)[0] + (u)[1] * (v)[1] + (u)[2] * (v)[2])
    double d1 = DOT(ab, ap), d2 = DOT(ac, ap);
    if (d1 <= 0 && d2 <= 0) return dist2(p, a);
    double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
    double d3 = DOT(ab, bp), d4 = DOT(ac, bp);
    if (d3 >= 0 && d4 <= d3) return dist2(p, b);
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + v * ab[k];
        return dist2(p, q);
    }
    double cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    double d5 = DOT(ab, cp), d6 = DOT(ac, cp);
    if (d6 >= 0 && d5 <= d6) return dist2(p, c);
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + w * ac[k];
        return dist2(p, q);
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int k = 0; k < 3; k++)
            q[k] = b[k] + w * (c[k] - b[k]);
        return dist2(p, q);
    }
    double denom = va + vb + vc;
    if (!(denom != 0)) return dist2(p, a); /* degenerate triangle */
    double v = vb / denom, w = vc / denom;
    for (int k = 0; k < 3; k++)
        q[k] = a[k] + ab[k] * v + ac[k] * w;
#undef DOT
    return dist2(p, q);
}

typedef struct coarse_info {
    const tseg_mesh *mesh;
    const double *normals;
} coarse_info;

/* The coarse face nearest to point p (fine face centroid, normal n): smallest point-triangle
   distance, preferring faces whose normal agrees with n when they are at most twice as far
   as the nearest face of any orientation. */
static int32_t nearest_coarse(const grid *g, const coarse_info *ci, const double *p,
                              const double *n)
{
    int32_t c[3];
    cell_of(g, p, c);
    int32_t best_any = -1, best_agree = -1;
    double d_any = INFINITY, d_agree = INFINITY;
    int32_t max_r = g->dim[0];
    if (g->dim[1] > max_r) max_r = g->dim[1];
    if (g->dim[2] > max_r) max_r = g->dim[2];
    for (int32_t r = 0; r <= max_r; r++) {
        /* A triangle met in no cell of shells 0..r-1 is at least (r-1) cells away. */
        double lower = (r - 1) * g->cell;
        if (r > 0 && lower > 0) {
            double l2 = lower * lower;
            if (best_agree >= 0 && l2 > d_agree) break;
            if (best_any >= 0 && l2 > 4 * d_any && best_agree < 0) break;
        }
        for (int32_t k = c[2] - r; k <= c[2] + r; k++) {
            if (k < 0 || k >= g->dim[2]) continue;
            for (int32_t j = c[1] - r; j <= c[1] + r; j++) {
                if (j < 0 || j >= g->dim[1]) continue;
                for (int32_t i = c[0] - r; i <= c[0] + r; i++) {
                    if (i < 0 || i >= g->dim[0]) continue;
                    int on_shell = abs(i - c[0]) == r || abs(j - c[1]) == r || abs(k - c[2]) == r;
                    if (!on_shell) continue;
                    size_t cell = cell_index(g, i, j, k);
                    for (int32_t q = g->start[cell]; q < g->start[cell + 1]; q++) {
                        int32_t idx = g->items[q];
                        const int32_t *t = ci->mesh->faces + 3 * (size_t)idx;
                        const double *v = ci->mesh->vertices;
                        double d = point_triangle_dist2(p, v + 3 * (size_t)t[0],
                                                        v + 3 * (size_t)t[1], v + 3 * (size_t)t[2]);
                        if (d < d_any || (d == d_any && idx < best_any)) {
                            d_any = d;
                            best_any = idx;
                        }
                        const double *m = ci->normals + 3 * (size_t)idx;
                        if (n[0] * m[0] + n[1] * m[1] + n[2] * m[2] > 0 &&
                            (d < d_agree || (d == d_agree && idx < best_agree))) {
                            d_agree = d;
                            best_agree = idx;
                        }
                    }
                }
            }
        }
    }
    if (best_agree >= 0 && d_agree <= 4 * d_any) return best_agree;
    return best_any;
}

tseg_status tseg_mesh_decimate(const tseg_mesh *mesh, int32_t target_faces, tseg_mesh *out_coarse,
                               int32_t **out_fine_to_coarse, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_mesh coarse = {0};
    int32_t *map = NULL;
    double *fc = NULL, *fn = NULL, *cn = NULL;
    grid g = {{0, 0, 0}, 0, {0, 0, 0}, NULL, NULL};

    if (!out_coarse || !out_fine_to_coarse)
        return tseg_error_set(err, TSEG_INVAL, "decimate: NULL output");
    memset(out_coarse, 0, sizeof *out_coarse);
    *out_fine_to_coarse = NULL;
    rc = tseg_mesh_validate(mesh, "decimate", err);
    if (rc != TSEG_OK) return rc;
    if (target_faces < 1)
        return tseg_error_set(err, TSEG_INVAL, "decimate: target_faces %d < 1", (int)target_faces);

    map = tseg_malloc_array((size_t)mesh->n_faces, sizeof *map);
    if (!map) return tseg_error_set(err, TSEG_NOMEM, "decimate: out of memory");
    if (mesh->n_faces <= target_faces) {
        if (tseg_mesh_copy(mesh, &coarse) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "decimate: out of memory");
            goto done;
        }
        for (int32_t f = 0; f < mesh->n_faces; f++)
            map[f] = f;
        goto success;
    }

    rc = tseg_mesh_int_bridge_decimate(mesh, target_faces, &coarse, err);
    if (rc != TSEG_OK) goto done;

    fc = tseg_malloc_array((size_t)mesh->n_faces * 3, sizeof *fc);
    fn = tseg_malloc_array((size_t)mesh->n_faces * 3, sizeof *fn);
    cn = tseg_malloc_array((size_t)coarse.n_faces * 3, sizeof *cn);
    if (!fc || !fn || !cn) {
        rc = tseg_error_set(err, TSEG_NOMEM, "decimate: out of memory");
        goto done;
    }
    tseg_mesh_face_centroids(mesh, fc);
    tseg_mesh_face_normals(mesh, fn);
    tseg_mesh_face_normals(&coarse, cn);
    if (grid_build(&g, &coarse) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "decimate: out of memory");
        goto done;
    }
    coarse_info ci = {&coarse, cn};
    for (int32_t f = 0; f < mesh->n_faces; f++)
        map[f] = nearest_coarse(&g, &ci, fc + 3 * (size_t)f, fn + 3 * (size_t)f);

success:
    *out_coarse = coarse;
    memset(&coarse, 0, sizeof coarse);
    *out_fine_to_coarse = map;
    map = NULL;
done:
    grid_free(&g);
    tseg_mesh_free(&coarse);
    tseg_free(map);
    tseg_free(fc);
    tseg_free(fn);
    tseg_free(cn);
    return rc;
}
