/*
 * hull.c - the convex hull of a 3-D point set (quickhull) and the depth of a point inside it.
 *
 * Quickhull (Barber, Dobkin, Huhdanpaa 1996): start from a tetrahedron of extreme points,
 * give every remaining point to one facet it lies above ("outside set"), then repeatedly take
 * a facet's farthest outside point (the eye), find the facets it sees by a walk over facet
 * neighbours, replace them by a cone of new facets from the eye to the horizon (the boundary
 * of the seen region), and hand the seen facets' outside points to the new facets. A point is
 * above a facet when its signed distance exceeds a tolerance tied to the input's extent, so
 * points on or within the tolerance of the hull never become vertices and coplanar input
 * (a flat box side sampled on a grid) is harmless.
 *
 * Invariants while building: every live facet is counter-clockwise seen from outside, its
 * plane n.x = d has a unit outward normal, nb[e] is the live facet across edge e (from v[e]
 * to v[(e+1)%3]), and every point still to be processed sits in the outside list of exactly
 * one live facet it lies above. The seen region of an eye must be bounded by one simple
 * cycle; when rounding breaks that (exactly coplanar input) the run stops rather than return
 * a broken hull, and the build retries on slightly joggled points.
 *
 * References: C. B. Barber, D. P. Dobkin, H. Huhdanpaa, "The quickhull algorithm for convex
 * hulls", ACM TOMS 22(4), 1996; qhull's joggle option (QJ) for the retries.
 */
#include "tseg_mesh.h"

#include <math.h>
#include <string.h>

typedef struct facet {
    int32_t v[3];
    int32_t nb[3];
    double n[3], d;
    int32_t outside;   /* first point of the outside list, -1 when empty */
    int32_t far_point; /* the outside point farthest above the plane */
    double far_dist;
    int32_t seen;      /* stamp of the last eye that saw this facet */
    int32_t unseen;    /* stamp of the last eye that tested it and did not see it */
    int alive;
} facet;

typedef struct builder {
    const double *p; /* [n*3] */
    int32_t n;
    double tol;
    facet *f;
    int32_t n_facets, cap_facets;
    int32_t *next;     /* [n] outside-list links */
    int32_t *start_at; /* [n] new facet whose horizon edge starts at vertex, -1 */
    int32_t *end_at;   /* [n] new facet whose horizon edge ends at vertex, -1 */
    int32_t *stack;    /* facets that may have outside points */
    int32_t n_stack, cap_stack;
    int32_t *visible, *horizon; /* scratch: seen facets, horizon edges (facet * 3 + edge) */
    int32_t cap_visible, cap_horizon;
} builder;

static const double *pt(const builder *b, int32_t i)
{
    return &b->p[3 * (size_t)i];
}

static double plane_dist(const facet *f, const double *x)
{
    return f->n[0] * x[0] + f->n[1] * x[1] + f->n[2] * x[2] - f->d;
}

static void cross_sub(const double *a, const double *b, const double *c, double *out)
{
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    out[0] = u[1] * w[2] - u[2] * w[1];
    out[1] = u[2] * w[0] - u[0] * w[2];
    out[2] = u[0] * w[1] - u[1] * w[0];
}

/* Plane through the facet's corners, normal by the right-hand rule; 0 when degenerate. */
static int set_plane(const builder *b, facet *f)
{
    const double *a = pt(b, f->v[0]), *q = pt(b, f->v[1]), *c = pt(b, f->v[2]);
    double n[3];
    cross_sub(a, q, c, n);
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0)) return 0;
    for (int k = 0; k < 3; k++)
        f->n[k] = n[k] / len;
    /* offset through the centroid: the corners then sit symmetrically about the plane */
    double m[3];
    for (int k = 0; k < 3; k++)
        m[k] = (a[k] + q[k] + c[k]) / 3.0;
    f->d = f->n[0] * m[0] + f->n[1] * m[1] + f->n[2] * m[2];
    return 1;
}

static tseg_status grow(void **ptr, int32_t *cap, int32_t need, size_t elem)
{
    if (need <= *cap) return TSEG_OK;
    int32_t c = *cap ? *cap : 64;
    while (c < need) {
        if (c > INT32_MAX / 2) return TSEG_NOMEM;
        c *= 2;
    }
    void *q = tseg_realloc_array(*ptr, (size_t)c, elem);
    if (!q) return TSEG_NOMEM;
    *ptr = q;
    *cap = c;
    return TSEG_OK;
}

/* Append a facet (a, b, c) with no neighbours yet; index in *out. */
static tseg_status add_facet(builder *b, int32_t a, int32_t q, int32_t c, int32_t *out)
{
    int32_t cap = b->cap_facets;
    tseg_status rc = grow((void **)&b->f, &cap, b->n_facets + 1, sizeof *b->f);
    if (rc != TSEG_OK) return rc;
    b->cap_facets = cap;
    facet *f = &b->f[b->n_facets];
    memset(f, 0, sizeof *f);
    f->v[0] = a;
    f->v[1] = q;
    f->v[2] = c;
    f->nb[0] = f->nb[1] = f->nb[2] = -1;
    f->outside = -1;
    f->far_point = -1;
    f->seen = f->unseen = -1;
    f->alive = 1;
    if (!set_plane(b, f)) return TSEG_NUMERIC;
    *out = b->n_facets++;
    return TSEG_OK;
}

static tseg_status push_stack(builder *b, int32_t fi)
{
    tseg_status rc = grow((void **)&b->stack, &b->cap_stack, b->n_stack + 1, sizeof *b->stack);
    if (rc != TSEG_OK) return rc;
    b->stack[b->n_stack++] = fi;
    return TSEG_OK;
}

/* Put point i in the outside list of the candidate facet it lies farthest above; drop it
   when it lies above none (it is inside the hull, or on it within the tolerance). */
static void assign_point(builder *b, int32_t i, const int32_t *cands, int32_t n_cands)
{
    int32_t best = -1;
    double best_d = b->tol;
    for (int32_t k = 0; k < n_cands; k++) {
        double dd = plane_dist(&b->f[cands[k]], pt(b, i));
        if (dd > best_d) {
            best_d = dd;
            best = cands[k];
        }
    }
    if (best < 0) return;
    facet *f = &b->f[best];
    b->next[i] = f->outside;
    f->outside = i;
    if (f->far_point < 0 || best_d > f->far_dist) {
        f->far_point = i;
        f->far_dist = best_d;
    }
}

/* Link neighbours of a small facet set by matching opposite edges (the initial simplex). */
static void link_all(builder *b, const int32_t *ids, int32_t n_ids)
{
    for (int32_t x = 0; x < n_ids; x++)
        for (int e = 0; e < 3; e++) {
            facet *f = &b->f[ids[x]];
            int32_t a = f->v[e], c = f->v[(e + 1) % 3];
            for (int32_t y = 0; y < n_ids; y++)
                for (int k = 0; k < 3; k++) {
                    const facet *g = &b->f[ids[y]];
                    if (g->v[k] == c && g->v[(k + 1) % 3] == a) f->nb[e] = ids[y];
                }
        }
}

/* The starting tetrahedron; *out_dim < 3 (and no facets) when the points span less. */
static tseg_status initial_simplex(builder *b, int *out_dim)
{
    int32_t ext[6] = {0, 0, 0, 0, 0, 0}; /* min x, max x, min y, ... */
    for (int32_t i = 1; i < b->n; i++)
        for (int k = 0; k < 3; k++) {
            if (pt(b, i)[k] < pt(b, ext[2 * k])[k]) ext[2 * k] = i;
            if (pt(b, i)[k] > pt(b, ext[2 * k + 1])[k]) ext[2 * k + 1] = i;
        }
    int32_t i0 = ext[0], i1 = ext[1];
    double best = -1;
    for (int x = 0; x < 6; x++)
        for (int y = x + 1; y < 6; y++) {
            const double *p = pt(b, ext[x]), *q = pt(b, ext[y]);
            double dd = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                        (p[2] - q[2]) * (p[2] - q[2]);
            if (dd > best) {
                best = dd;
                i0 = ext[x];
                i1 = ext[y];
            }
        }
    *out_dim = 0;
    if (sqrt(best) <= b->tol) return TSEG_OK;
    *out_dim = 1;
    int32_t i2 = -1;
    best = b->tol;
    for (int32_t i = 0; i < b->n; i++) {
        double c[3];
        cross_sub(pt(b, i0), pt(b, i1), pt(b, i), c);
        double dd = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / sqrt(
            (pt(b, i1)[0] - pt(b, i0)[0]) * (pt(b, i1)[0] - pt(b, i0)[0]) +
            (pt(b, i1)[1] - pt(b, i0)[1]) * (pt(b, i1)[1] - pt(b, i0)[1]) +
            (pt(b, i1)[2] - pt(b, i0)[2]) * (pt(b, i1)[2] - pt(b, i0)[2]));
        if (dd > best) {
            best = dd;
            i2 = i;
        }
    }
    if (i2 < 0) return TSEG_OK;
    *out_dim = 2;
    facet base;
    memset(&base, 0, sizeof base);
    base.v[0] = i0;
    base.v[1] = i1;
    base.v[2] = i2;
    if (!set_plane(b, &base)) return TSEG_OK;
    int32_t i3 = -1;
    best = b->tol;
    for (int32_t i = 0; i < b->n; i++) {
        double dd = fabs(plane_dist(&base, pt(b, i)));
        if (dd > best) {
            best = dd;
            i3 = i;
        }
    }
    if (i3 < 0) return TSEG_OK;
    *out_dim = 3;
    /* Orient every facet away from the apex side it does not contain. */
    int above = plane_dist(&base, pt(b, i3)) > 0;
    int32_t tri[4][3];
    if (above) {
        int32_t t[4][3] = {{i0, i2, i1}, {i0, i1, i3}, {i1, i2, i3}, {i2, i0, i3}};
        memcpy(tri, t, sizeof tri);
    } else {
        int32_t t[4][3] = {{i0, i1, i2}, {i0, i3, i1}, {i1, i3, i2}, {i2, i3, i0}};
        memcpy(tri, t, sizeof tri);
    }
    int32_t ids[4];
    for (int k = 0; k < 4; k++) {
        tseg_status rc = add_facet(b, tri[k][0], tri[k][1], tri[k][2], &ids[k]);
        if (rc != TSEG_OK) return rc;
    }
    link_all(b, ids, 4);
    for (int32_t i = 0; i < b->n; i++)
        if (i != i0 && i != i1 && i != i2 && i != i3) assign_point(b, i, ids, 4);
    for (int k = 0; k < 4; k++) {
        tseg_status rc = push_stack(b, ids[k]);
        if (rc != TSEG_OK) return rc;
    }
    return TSEG_OK;
}

/* The facets the eye sees (walk from `first`) into b->visible, the horizon edges (seen
   facet * 3 + edge) into b->horizon. */
static tseg_status find_horizon(builder *b, int32_t first, int32_t eye, int32_t stamp,
                                int32_t *out_n_visible, int32_t *out_n_horizon)
{
    int32_t n_vis = 0, n_hor = 0;
    /* at most every facet is seen, and a seen facet gives at most 3 horizon edges */
    if (b->n_facets > INT32_MAX / 3) return TSEG_NOMEM;
    tseg_status rc = grow((void **)&b->visible, &b->cap_visible, b->n_facets, sizeof(int32_t));
    if (rc == TSEG_OK)
        rc = grow((void **)&b->horizon, &b->cap_horizon, 3 * b->n_facets, sizeof(int32_t));
    if (rc != TSEG_OK) return rc;
    b->f[first].seen = stamp;
    b->visible[n_vis++] = first;
    for (int32_t k = 0; k < n_vis; k++) {
        int32_t fi = b->visible[k];
        for (int e = 0; e < 3; e++) {
            int32_t g = b->f[fi].nb[e];
            if (g < 0) return TSEG_NUMERIC;
            facet *gf = &b->f[g];
            if (gf->seen == stamp) continue;
            if (gf->unseen != stamp) {
                if (plane_dist(gf, pt(b, eye)) > b->tol) {
                    gf->seen = stamp;
                    b->visible[n_vis++] = g;
                    continue;
                }
                gf->unseen = stamp;
            }
            b->horizon[n_hor++] = fi * 3 + e;
        }
    }
    *out_n_visible = n_vis;
    *out_n_horizon = n_hor;
    return TSEG_OK;
}

/* Replace the seen facets by the cone from the eye over the horizon. */
static tseg_status add_cone(builder *b, int32_t eye, int32_t n_vis, int32_t n_hor)
{
    tseg_status rc = TSEG_OK;
    int32_t first_new = b->n_facets;
    for (int32_t h = 0; h < n_hor && rc == TSEG_OK; h++) {
        int32_t fi = b->horizon[h] / 3, e = b->horizon[h] % 3;
        int32_t a = b->f[fi].v[e], c = b->f[fi].v[(e + 1) % 3], other = b->f[fi].nb[e];
        if (b->start_at[a] >= 0 || b->end_at[c] >= 0) {
            rc = TSEG_NUMERIC; /* the horizon is not one simple cycle */
            break;
        }
        int32_t nf;
        rc = add_facet(b, a, c, eye, &nf);
        if (rc != TSEG_OK) break;
        b->f[nf].nb[0] = other;
        facet *of = &b->f[other];
        for (int k = 0; k < 3; k++)
            if (of->v[k] == c && of->v[(k + 1) % 3] == a) of->nb[k] = nf;
        b->start_at[a] = nf;
        b->end_at[c] = nf;
    }
    for (int32_t nf = first_new; nf < b->n_facets && rc == TSEG_OK; nf++) {
        facet *f = &b->f[nf];
        f->nb[1] = b->start_at[f->v[1]]; /* edge c -> eye: the facet starting at c */
        f->nb[2] = b->end_at[f->v[0]];   /* edge eye -> a: the facet ending at a */
        if (f->nb[1] < 0 || f->nb[2] < 0) rc = TSEG_NUMERIC;
    }
    for (int32_t nf = first_new; nf < b->n_facets; nf++) {
        b->start_at[b->f[nf].v[0]] = -1;
        b->end_at[b->f[nf].v[1]] = -1;
    }
    if (rc != TSEG_OK) return rc;
    int32_t n_new = b->n_facets - first_new;
    int32_t *cands = tseg_malloc_array((size_t)n_new, sizeof *cands);
    if (!cands) return TSEG_NOMEM;
    for (int32_t k = 0; k < n_new; k++)
        cands[k] = first_new + k;
    for (int32_t k = 0; k < n_vis; k++) {
        facet *f = &b->f[b->visible[k]];
        f->alive = 0;
        for (int32_t i = f->outside; i >= 0;) {
            int32_t nx = b->next[i];
            if (i != eye) assign_point(b, i, cands, n_new);
            i = nx;
        }
        f->outside = -1;
    }
    tseg_free(cands);
    for (int32_t nf = first_new; nf < b->n_facets && rc == TSEG_OK; nf++)
        if (b->f[nf].outside >= 0) rc = push_stack(b, nf);
    return rc;
}

/* Every edge of the finished hull must be convex: the far corner of the facet across it lies
   below the facet's plane (within slack). Facets nearly collinear with their eye get
   normals of rounding noise and break this; the caller then retries on joggled points. */
static int is_convex(const builder *b, double slack)
{
    for (int32_t i = 0; i < b->n_facets; i++) {
        const facet *f = &b->f[i];
        if (!f->alive) continue;
        for (int e = 0; e < 3; e++) {
            const facet *g = &b->f[f->nb[e]];
            for (int k = 0; k < 3; k++) {
                int32_t v = g->v[k];
                if (v == f->v[e] || v == f->v[(e + 1) % 3]) continue;
                if (plane_dist(f, pt(b, v)) > slack) return 0;
            }
        }
    }
    return 1;
}

static tseg_status run(builder *b, int *out_dim)
{
    tseg_status rc = initial_simplex(b, out_dim);
    int32_t stamp = 0;
    while (rc == TSEG_OK && b->n_stack > 0) {
        int32_t fi = b->stack[--b->n_stack];
        if (!b->f[fi].alive || b->f[fi].outside < 0) continue;
        int32_t eye = b->f[fi].far_point, n_vis = 0, n_hor = 0;
        rc = find_horizon(b, fi, eye, stamp++, &n_vis, &n_hor);
        if (rc == TSEG_OK) rc = add_cone(b, eye, n_vis, n_hor);
    }
    if (rc == TSEG_OK && *out_dim == 3 && !is_convex(b, 100.0 * b->tol)) rc = TSEG_NUMERIC;
    return rc;
}

static double facet_area(const builder *b, const facet *f)
{
    double n[3];
    cross_sub(pt(b, f->v[0]), pt(b, f->v[1]), pt(b, f->v[2]), n);
    return 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

/* One quickhull run over points with tolerance tol; fills out_hull (empty on failure). */
static tseg_status build_once(int32_t n_points, const double *points, double tol,
                              double min_area, tseg_hull *out_hull)
{
    builder b;
    memset(&b, 0, sizeof b);
    b.p = points;
    b.n = n_points;
    b.tol = tol;
    tseg_status rc = TSEG_NOMEM;
    b.next = tseg_malloc_array((size_t)n_points, sizeof *b.next);
    b.start_at = tseg_malloc_array((size_t)n_points, sizeof *b.start_at);
    b.end_at = tseg_malloc_array((size_t)n_points, sizeof *b.end_at);
    if (b.next && b.start_at && b.end_at) {
        for (int32_t i = 0; i < n_points; i++)
            b.next[i] = b.start_at[i] = b.end_at[i] = -1;
        int dim = 0;
        rc = run(&b, &dim);
        out_hull->dimension = dim;
    }
    if (rc == TSEG_OK && out_hull->dimension == 3) {
        int32_t n_live = 0;
        for (int32_t i = 0; i < b.n_facets; i++)
            n_live += b.f[i].alive;
        out_hull->facets = tseg_malloc_array((size_t)n_live * 3, sizeof(int32_t));
        out_hull->planes = tseg_malloc_array((size_t)n_live * 4, sizeof(double));
        if (!out_hull->facets || !out_hull->planes) {
            rc = TSEG_NOMEM;
        } else {
            int32_t k = 0;
            for (int32_t i = 0; i < b.n_facets; i++) {
                if (!b.f[i].alive) continue;
                memcpy(&out_hull->facets[3 * (size_t)k], b.f[i].v, 3 * sizeof(int32_t));
                double *pl = &out_hull->planes[4 * (size_t)k];
                memcpy(pl, b.f[i].n, 3 * sizeof(double));
                pl[3] = b.f[i].d;
                if (facet_area(&b, &b.f[i]) < min_area) {
                    /* a sliver's normal is rounding noise; the plane of a true sliver (at an
                       edge between two facets) is never nearer an inside point than theirs */
                    pl[0] = pl[1] = pl[2] = 0.0;
                    pl[3] = INFINITY;
                }
                k++;
            }
            out_hull->n_facets = n_live;
        }
    }
    tseg_free(b.f);
    tseg_free(b.next);
    tseg_free(b.start_at);
    tseg_free(b.end_at);
    tseg_free(b.stack);
    tseg_free(b.visible);
    tseg_free(b.horizon);
    if (rc != TSEG_OK) tseg_hull_free(out_hull);
    return rc;
}

/* Joggle amplitudes, as fractions of the bounding-box diagonal, for the retries after a
   rounding failure (each well above the tolerance, far below any measured distance). */
static const double joggle[] = {1e-7, 1e-6, 1e-5, 1e-4};

tseg_status tseg_hull_build(int32_t n_points, const double *points, tseg_hull *out_hull,
                            tseg_error *err)
{
    if (!out_hull || n_points < 0 || (n_points > 0 && !points))
        return tseg_error_set(err, TSEG_INVAL, "tseg_hull_build: bad argument");
    memset(out_hull, 0, sizeof *out_hull);
    if (n_points == 0) return TSEG_OK;
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = points[k];
    for (int32_t i = 0; i < n_points; i++)
        for (int k = 0; k < 3; k++) {
            double x = points[3 * (size_t)i + (size_t)k];
            if (!isfinite(x))
                return tseg_error_set(err, TSEG_INVAL, "hull: point %d is not finite", (int)i);
            lo[k] = x < lo[k] ? x : lo[k];
            hi[k] = x > hi[k] ? x : hi[k];
        }
    double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                       (hi[2] - lo[2]) * (hi[2] - lo[2]));
    double mag = 0;
    for (int k = 0; k < 3; k++)
        mag = fmax(mag, fmax(fabs(lo[k]), fabs(hi[k])));
    /* rounding of a plane distance grows with the coordinates' magnitude; flatness below this
       is invisible at any scale the callers measure */
    double tol = 1e-9 * diag + 1e-13 * mag;
    double min_area = 1e-8 * diag * diag;
    tseg_status rc = build_once(n_points, points, tol, min_area, out_hull);
    /*
     * Exactly coplanar input (flat regions of a mesh) can make the seen region of an eye touch
     * itself at a vertex, which no cone can repair. Like qhull's joggle option, retry on the
     * points moved by a tiny deterministic random offset, which puts them in general
     * position; facets still index the caller's points, planes are those of the moved ones.
     */
    double *moved = NULL;
    for (size_t attempt = 0; rc == TSEG_NUMERIC && attempt < sizeof joggle / sizeof *joggle;
         attempt++) {
        if (!moved) moved = tseg_malloc_array((size_t)n_points * 3, sizeof *moved);
        if (!moved) {
            rc = TSEG_NOMEM;
            break;
        }
        tseg_rng rng;
        tseg_rng_seed(&rng, 0x68756c6cu + attempt);
        double amp = joggle[attempt] * diag;
        for (size_t i = 0; i < (size_t)n_points * 3; i++)
            moved[i] = points[i] + amp * (2.0 * tseg_rng_uniform(&rng) - 1.0);
        rc = build_once(n_points, moved, tol, min_area, out_hull);
    }
    tseg_free(moved);
    if (rc == TSEG_NOMEM) return tseg_error_set(err, rc, "hull: out of memory");
    if (rc != TSEG_OK)
        return tseg_error_set(err, rc, "hull: rounding broke the hull of %d points (nearly "
                              "degenerate input)", (int)n_points);
    return TSEG_OK;
}

void tseg_hull_free(tseg_hull *hull)
{
    if (!hull) return;
    tseg_free(hull->facets);
    tseg_free(hull->planes);
    memset(hull, 0, sizeof *hull);
}

double tseg_hull_depth(const tseg_hull *hull, const double *point)
{
    if (!hull || hull->n_facets <= 0) return 0.0;
    double best = INFINITY;
    for (int32_t i = 0; i < hull->n_facets; i++) {
        const double *pl = &hull->planes[4 * (size_t)i];
        double h = pl[3] - (pl[0] * point[0] + pl[1] * point[1] + pl[2] * point[2]);
        if (h < best) best = h;
    }
    return best > 0 ? best : 0.0;
}
