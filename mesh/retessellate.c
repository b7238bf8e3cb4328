/*
 * retessellate.c - the same surface with other triangles, and small vertex noise, for the
 * invariance benchmark: every output face remembers the input face it lies on, so per-face
 * data (a human segmentation) carries over.
 *
 * Edge splitting: each undirected edge (its two vertex ids, shared by every face that uses
 * it, non-manifold edges included) is split or not, at a parameter t along it measured from
 * its lower vertex id, so the faces on both sides get the same new vertex and the result has
 * no cracks. A face with 0..3 split edges is cut into 1..4 triangles that keep its
 * orientation: with one split edge into two triangles through the opposite corner; with two
 * into a corner triangle and a quad cut along its shorter diagonal; with three into the four
 * triangles of the midpoint rule. Splitting every edge at t = 1/2 is the 1-to-4 midpoint
 * subdivision (4x the faces, the same surface); splitting a random subset at random t gives
 * an irregular tessellation of the same surface. Output faces come in the order of their
 * parents.
 */
#include "mesh_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct edge_ref {
    uint64_t key; /* lower vertex << 32 | higher vertex */
    int32_t slot; /* 3 f + e */
} edge_ref;

static int cmp_edge_ref(const void *pa, const void *pb)
{
    const edge_ref *a = pa, *b = pb;
    if (a->key != b->key) return a->key < b->key ? -1 : 1;
    return (a->slot > b->slot) - (a->slot < b->slot);
}

static uint64_t edge_key(int32_t u, int32_t v)
{
    int32_t lo = u < v ? u : v, hi = u < v ? v : u;
    return (uint64_t)(uint32_t)lo << 32 | (uint64_t)(uint32_t)hi;
}

/* Undirected edge ids: out_edge [3 n_faces] for each face's edge e (corner e to e + 1);
 *out_n_edges distinct edges, numbered in key order. */
static tseg_status number_edges(const tseg_mesh *mesh, int32_t *out_edge, int32_t *out_n_edges)
{
    size_t n = (size_t)mesh->n_faces * 3;
    edge_ref *refs = tseg_malloc_array(n > 0 ? n : 1, sizeof *refs);
    if (!refs) return TSEG_NOMEM;
    for (int32_t f = 0; f < mesh->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            const int32_t *c = &mesh->faces[3 * f];
            refs[3 * f + e].key = edge_key(c[e], c[(e + 1) % 3]);
            refs[3 * f + e].slot = 3 * f + e;
        }
    qsort(refs, n, sizeof *refs, cmp_edge_ref);
    int32_t id = -1;
    for (size_t i = 0; i < n; i++) {
        if (i == 0 || refs[i].key != refs[i - 1].key) id++;
        out_edge[refs[i].slot] = id;
    }
    *out_n_edges = id + 1;
    tseg_free(refs);
    return TSEG_OK;
}

static double dist2(const double *p, const double *q)
{
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += (p[k] - q[k]) * (p[k] - q[k]);
    return d;
}

/* The output being built: vertices and faces with their parents. */
typedef struct builder {
    double *vertices;
    int32_t n_vertices;
    int32_t *faces, *parent;
    int32_t n_faces;
} builder;

static void emit(builder *b, int32_t parent, int32_t x, int32_t y, int32_t z)
{
    int32_t *t = &b->faces[3 * b->n_faces];
    t[0] = x;
    t[1] = y;
    t[2] = z;
    b->parent[b->n_faces++] = parent;
}

/* Face f's triangles; mid[e] is the new vertex on edge e (corner e to e + 1) or -1. */
static void split_face(builder *b, int32_t f, const int32_t *c, const int32_t *mid)
{
    int n_split = (mid[0] >= 0) + (mid[1] >= 0) + (mid[2] >= 0);
    if (n_split == 0) {
        emit(b, f, c[0], c[1], c[2]);
    } else if (n_split == 3) {
        emit(b, f, c[0], mid[0], mid[2]);
        emit(b, f, mid[0], c[1], mid[1]);
        emit(b, f, mid[2], mid[1], c[2]);
        emit(b, f, mid[0], mid[1], mid[2]);
    } else if (n_split == 1) {
        int r = mid[0] >= 0 ? 0 : mid[1] >= 0 ? 1 : 2; /* the split edge r: corners r, r+1 */
        int32_t a = c[r], bb = c[(r + 1) % 3], cc = c[(r + 2) % 3], m = mid[r];
        emit(b, f, a, m, cc);
        emit(b, f, m, bb, cc);
    } else {
        int r = mid[0] < 0 ? 1 : mid[1] < 0 ? 2 : 0; /* edges r and r+1 split, r+2 not */
        int32_t a = c[r], bb = c[(r + 1) % 3], cc = c[(r + 2) % 3];
        int32_t m0 = mid[r], m1 = mid[(r + 1) % 3];
        emit(b, f, m0, bb, m1);
        /* the quad a, m0, m1, cc along its shorter diagonal */
        const double *V = b->vertices;
        if (dist2(&V[3 * a], &V[3 * m1]) <= dist2(&V[3 * m0], &V[3 * cc])) {
            emit(b, f, a, m0, m1);
            emit(b, f, a, m1, cc);
        } else {
            emit(b, f, a, m0, cc);
            emit(b, f, m0, m1, cc);
        }
    }
}

/*
 * Split the edges with split_t[edge] in (0, 1) at that parameter from the edge's lower
 * vertex id (others, e.g. -1, stay); edge ids as number_edges gives them.
 */
static tseg_status split_edges(const tseg_mesh *mesh, const int32_t *edge, int32_t n_edges,
                               const double *split_t, tseg_mesh *out, int32_t **out_parent)
{
    int32_t n_new = 0;
    for (int32_t e = 0; e < n_edges; e++)
        n_new += split_t[e] > 0 && split_t[e] < 1;
    builder b = {0};
    int32_t *new_vertex = tseg_malloc_array((size_t)(n_edges > 0 ? n_edges : 1), sizeof(int32_t));
    b.vertices = tseg_malloc_array((size_t)(mesh->n_vertices + n_new) * 3, sizeof(double));
    b.faces = tseg_malloc_array((size_t)mesh->n_faces * 12, sizeof(int32_t));
    b.parent =
        tseg_malloc_array((size_t)(mesh->n_faces > 0 ? mesh->n_faces : 1) * 4, sizeof(int32_t));
    if (!new_vertex || !b.vertices || !b.faces || !b.parent) {
        tseg_free(new_vertex);
        tseg_free(b.vertices);
        tseg_free(b.faces);
        tseg_free(b.parent);
        return TSEG_NOMEM;
    }
    memcpy(b.vertices, mesh->vertices, (size_t)mesh->n_vertices * 3 * sizeof(double));
    b.n_vertices = mesh->n_vertices;
    for (int32_t e = 0; e < n_edges; e++)
        new_vertex[e] = -1;
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        const int32_t *c = &mesh->faces[3 * f];
        int32_t mid[3];
        for (int k = 0; k < 3; k++) {
            int32_t id = edge[3 * f + k];
            mid[k] = -1;
            if (!(split_t[id] > 0 && split_t[id] < 1)) continue;
            if (new_vertex[id] < 0) {
                int32_t u = c[k], v = c[(k + 1) % 3];
                int32_t lo = u < v ? u : v, hi = u < v ? v : u;
                double *p = &b.vertices[3 * b.n_vertices];
                for (int d = 0; d < 3; d++)
                    p[d] = (1 - split_t[id]) * mesh->vertices[3 * lo + d] +
                           split_t[id] * mesh->vertices[3 * hi + d];
                new_vertex[id] = b.n_vertices++;
            }
            mid[k] = new_vertex[id];
        }
        split_face(&b, f, c, mid);
    }
    tseg_free(new_vertex);
    memset(out, 0, sizeof *out);
    out->n_vertices = b.n_vertices;
    out->n_faces = b.n_faces;
    out->vertices = b.vertices;
    out->faces =
        tseg_realloc_array(b.faces, (size_t)(b.n_faces > 0 ? b.n_faces : 1) * 3, sizeof(int32_t));
    if (!out->faces) out->faces = b.faces;
    *out_parent = b.parent;
    return TSEG_OK;
}

/* The shared front of both splitters: edge ids and a per-edge parameter array. */
static tseg_status retessellate(const tseg_mesh *mesh, double fraction, int random_t, uint64_t seed,
                                tseg_mesh *out, int32_t **out_parent, tseg_error *err)
{
    memset(out, 0, sizeof *out);
    *out_parent = NULL;
    int32_t *edge =
        tseg_malloc_array((size_t)(mesh->n_faces > 0 ? mesh->n_faces : 1) * 3, sizeof(int32_t));
    int32_t n_edges = 0;
    if (!edge || number_edges(mesh, edge, &n_edges) != TSEG_OK) {
        tseg_free(edge);
        return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    double *t = tseg_malloc_array((size_t)(n_edges > 0 ? n_edges : 1), sizeof(double));
    if (!t) {
        tseg_free(edge);
        return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    tseg_rng rng;
    tseg_rng_seed(&rng, seed);
    for (int32_t e = 0; e < n_edges; e++) {
        int split = fraction >= 1 || tseg_rng_uniform(&rng) < fraction;
        double at = random_t ? 0.25 + 0.5 * tseg_rng_uniform(&rng) : 0.5;
        t[e] = split ? at : -1;
    }
    tseg_status status = split_edges(mesh, edge, n_edges, t, out, out_parent);
    tseg_free(t);
    tseg_free(edge);
    if (status != TSEG_OK) return tseg_error_set(err, status, "out of memory");
    return TSEG_OK;
}

tseg_status tseg_mesh_subdivide_midpoint(const tseg_mesh *mesh, tseg_mesh *out_mesh,
                                         int32_t **out_parent, tseg_error *err)
{
    return retessellate(mesh, 1.0, 0, 0, out_mesh, out_parent, err);
}

tseg_status tseg_mesh_split_random_edges(const tseg_mesh *mesh, double fraction, uint64_t seed,
                                         tseg_mesh *out_mesh, int32_t **out_parent, tseg_error *err)
{
    if (!(fraction >= 0 && fraction <= 1))
        return tseg_error_set(err, TSEG_INVAL, "split fraction %g is not in [0, 1]", fraction);
    return retessellate(mesh, fraction, 1, seed, out_mesh, out_parent, err);
}

void tseg_mesh_add_noise(tseg_mesh *mesh, double sigma, uint64_t seed)
{
    tseg_rng rng;
    tseg_rng_seed(&rng, seed);
    for (int64_t i = 0; i < (int64_t)mesh->n_vertices * 3; i++)
        mesh->vertices[i] += sigma * tseg_rng_normal(&rng);
}
