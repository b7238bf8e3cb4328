/*
 * triangulate.c - polygons into triangles on load, with the map back to the file's faces.
 *
 * A polygon of k corners becomes k - 2 triangles, consecutive and in the polygon's
 * orientation. Convex polygons (every corner turns the same way about the Newell normal) are
 * fanned from their first corner. Any other is ear-clipped in the plane of its Newell normal:
 * the first corner (in polygon order, from the last clipped one) that turns the polygon's way
 * and whose triangle holds no other corner is cut off, until three corners remain; a polygon
 * with no such ear (self-intersecting, or not planar enough to project) is fanned from there.
 * Faces with repeated corners or no area are kept as they come (tseg_mesh_repair drops them).
 *
 * References: M. Newell's normal of a polygon (sum of edge cross terms); ear clipping after
 * Meisters, "Polygons have ears" (1975).
 */
#include "mesh_int.h"

#include <math.h>
#include <string.h>

/* Newell normal of the polygon corners [k] over vertices; zero for a degenerate one. */
static void newell_normal(const double *vertices, const int32_t *corners, int32_t k, double *n)
{
    n[0] = n[1] = n[2] = 0;
    for (int32_t i = 0; i < k; i++) {
        const double *a = vertices + 3 * (size_t)corners[i];
        const double *b = vertices + 3 * (size_t)corners[(i + 1) % k];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
}

/* Corner positions projected on the plane orthogonal to the normal's largest axis, oriented
   so that a counter-clockwise turn about the normal is positive. */
static void project(const double *vertices, const int32_t *corners, int32_t k, const double *n,
                    double *xy)
{
    int axis = fabs(n[0]) >= fabs(n[1]) && fabs(n[0]) >= fabs(n[2]) ? 0
               : fabs(n[1]) >= fabs(n[2])                           ? 1
                                                                    : 2;
    int u = (axis + 1) % 3, v = (axis + 2) % 3;
    double sign = n[axis] < 0 ? -1.0 : 1.0;
    for (int32_t i = 0; i < k; i++) {
        const double *p = vertices + 3 * (size_t)corners[i];
        xy[2 * i] = p[u];
        xy[2 * i + 1] = sign * p[v];
    }
}

static double turn(const double *a, const double *b, const double *c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static void emit(int32_t *out, int32_t *n_out, int32_t a, int32_t b, int32_t c)
{
    int32_t *t = out + 3 * (size_t)*n_out;
    t[0] = a;
    t[1] = b;
    t[2] = c;
    (*n_out)++;
}

static int is_convex(const double *xy, int32_t k)
{
    for (int32_t i = 0; i < k; i++)
        if (turn(xy + 2 * i, xy + 2 * ((i + 1) % k), xy + 2 * ((i + 2) % k)) < 0) return 0;
    return 1;
}

/* p inside or on triangle abc (counter-clockwise). */
static int inside(const double *p, const double *a, const double *b, const double *c)
{
    return turn(a, b, p) >= 0 && turn(b, c, p) >= 0 && turn(c, a, p) >= 0;
}

int32_t tseg_mesh_int_triangulate(const double *vertices, const int32_t *corners, int32_t k,
                                  int32_t *scratch, double *xy, int32_t *out)
{
    int32_t n_out = 0;
    if (k == 3) {
        emit(out, &n_out, corners[0], corners[1], corners[2]);
        return n_out;
    }
    double n[3];
    newell_normal(vertices, corners, k, n);
    project(vertices, corners, k, n, xy);
    if (!(fabs(n[0]) + fabs(n[1]) + fabs(n[2]) > 0) || is_convex(xy, k)) {
        for (int32_t i = 2; i < k; i++)
            emit(out, &n_out, corners[0], corners[i - 1], corners[i]);
        return n_out;
    }
    /* scratch [k]: the corners (positions in the polygon) still in the remaining polygon. */
    int32_t m = k;
    for (int32_t i = 0; i < k; i++)
        scratch[i] = i;
    int32_t start = 0;
    while (m > 3) {
        int32_t ear = -1;
        for (int32_t step = 0; step < m && ear < 0; step++) {
            int32_t i = (start + step) % m;
            int32_t a = scratch[(i + m - 1) % m], b = scratch[i], c = scratch[(i + 1) % m];
            const double *pa = xy + 2 * a, *pb = xy + 2 * b, *pc = xy + 2 * c;
            if (turn(pa, pb, pc) <= 0) continue;
            int clear = 1;
            for (int32_t j = 0; j < m && clear; j++) {
                int32_t q = scratch[j];
                if (q == a || q == b || q == c) continue;
                const double *pq = xy + 2 * q;
                /* A corner at the same place as a triangle corner does not block it. */
                if ((pq[0] == pa[0] && pq[1] == pa[1]) || (pq[0] == pb[0] && pq[1] == pb[1]) ||
                    (pq[0] == pc[0] && pq[1] == pc[1]))
                    continue;
                if (inside(pq, pa, pb, pc)) clear = 0;
            }
            if (clear) ear = i;
        }
        if (ear < 0) break; /* no ear: fan the rest */
        emit(out, &n_out, corners[scratch[(ear + m - 1) % m]], corners[scratch[ear]],
             corners[scratch[(ear + 1) % m]]);
        memmove(scratch + ear, scratch + ear + 1, (size_t)(m - ear - 1) * sizeof *scratch);
        m--;
        start = ear % m;
    }
    for (int32_t i = 2; i < m; i++)
        emit(out, &n_out, corners[scratch[0]], corners[scratch[i - 1]], corners[scratch[i]]);
    return n_out;
}

tseg_status tseg_mesh_int_from_polygons(const char *name, int32_t n_vertices, double *vertices,
                                        int32_t n_faces, int32_t *face_start, int32_t *corners,
                                        tseg_mesh *out_mesh, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_mesh m = {0};
    m.n_vertices = n_vertices;
    m.vertices = vertices;
    tseg_mesh_origin *o = NULL;
    int32_t *scratch = NULL;
    double *xy = NULL;
    int32_t max_k = 3;
    long long n_tri = 0;
    for (int32_t f = 0; f < n_faces; f++) {
        int32_t k = face_start[f + 1] - face_start[f];
        if (k > max_k) max_k = k;
        n_tri += k - 2;
    }
    if (n_tri > INT32_MAX / 3) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: too many faces after triangulation", name);
        goto fail;
    }
    m.n_faces = (int32_t)n_tri;
    m.faces = tseg_malloc_array((size_t)n_tri * 3, sizeof *m.faces);
    if (!m.faces) goto nomem;
    if (max_k == 3) { /* triangles only: they are the faces */
        memcpy(m.faces, corners, (size_t)n_tri * 3 * sizeof *m.faces);
        tseg_free(face_start);
        tseg_free(corners);
        *out_mesh = m;
        return TSEG_OK;
    }
    o = tseg_calloc(1, sizeof *o);
    scratch = tseg_malloc_array((size_t)max_k, sizeof *scratch);
    xy = tseg_malloc_array((size_t)max_k * 2, sizeof *xy);
    if (!o || !scratch || !xy) goto nomem;
    o->n_faces = n_faces;
    o->n_vertices = n_vertices;
    o->face_start = face_start;
    o->corners = corners;
    face_start = corners = NULL;
    o->triangle_face = tseg_malloc_array((size_t)n_tri, sizeof *o->triangle_face);
    o->face_triangle = tseg_malloc_array((size_t)n_faces, sizeof *o->face_triangle);
    o->vertices = tseg_malloc_array((size_t)n_vertices * 3, sizeof *o->vertices);
    if (!o->triangle_face || !o->face_triangle || !o->vertices) goto nomem;
    memcpy(o->vertices, vertices, (size_t)n_vertices * 3 * sizeof *o->vertices);
    int32_t t = 0;
    for (int32_t f = 0; f < n_faces; f++) {
        int32_t k = o->face_start[f + 1] - o->face_start[f];
        int32_t got = tseg_mesh_int_triangulate(vertices, o->corners + o->face_start[f], k, scratch,
                                                xy, m.faces + 3 * (size_t)t);
        /* The face's largest triangle carries its result. */
        int32_t best = t;
        double best_area = -1;
        for (int32_t i = t; i < t + got; i++) {
            o->triangle_face[i] = f;
            const int32_t *tri = m.faces + 3 * (size_t)i;
            double area = tseg_mesh_int_triangle_area(vertices, tri);
            if (area > best_area) best_area = area, best = i;
        }
        o->face_triangle[f] = best;
        t += got;
    }
    m.origin = o;
    tseg_free(scratch);
    tseg_free(xy);
    *out_mesh = m;
    return TSEG_OK;
nomem:
    rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory triangulating", name);
fail:
    tseg_free(scratch);
    tseg_free(xy);
    tseg_free(face_start);
    tseg_free(corners);
    m.origin = o;
    tseg_mesh_free(&m);
    return rc;
}
