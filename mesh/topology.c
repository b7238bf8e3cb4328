/*
 * topology.c - face adjacency across edges, signed dihedral angles, edge lengths, the vertex
 * graph (CSR) and connected components.
 *
 * Edges are found without hashing: every directed edge (a,b), a != b, is bucketed by
 * min(a,b) with a counting sort and each bucket is sorted by (max(a,b), half-edge id). Equal
 * keys then sit together, and the order is fully determined by the input, so the result is
 * deterministic and costs O(F) plus small per-vertex sorts.
 *
 * Repairs (documented, face order never changes):
 * - An edge shared by more than 2 faces is non-manifold: it is counted in n_nonmanifold_edges
 *   and treated as a boundary on every face that has it (face_neighbors = -1, dihedral 0);
 *   it is NOT counted in n_boundary_edges, which counts edges with exactly one face.
 * - A degenerate face (a repeated vertex index) takes part in no face adjacency: all three of
 *   its neighbours are -1, so it forms a component of its own, and the faces around it are
 *   linked to each other across the edge it collapses onto when exactly two remain. Its
 *   distinct edges still enter the vertex graph.
 * - Faces whose orientations disagree across an edge are still linked; their dihedral sign is
 *   then meaningless (the benchmark meshes are all consistently oriented).
 *
 * Dihedral sign convention: with unit normals n_f, n_g and the unit direction d of the edge as
 * it runs in face f (from faces[3f+e] to faces[3f+(e+1)%3]), the signed angle is
 *     atan2( (n_f x n_g) . d , n_f . n_g ).
 * On a counter-clockwise, outward-oriented mesh this is positive for convex edges (the
 * neighbour bends away, below f's plane: its opposite vertex lies on the back side of f) and
 * negative for concave ones, and it is the same seen from either face. atan2 keeps small
 * angles accurate where acos would not. Example: on the cube the top face (n = +z) and the
 * side x = +1 (n = +x) meet along an edge that runs +y in the top face; (z x x) . y = +1, so
 * the angle is +pi/2.
 */
#include "mesh_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct half_edge {
    int32_t hi; /* max(a,b) */
    int32_t he; /* 3f+e */
} half_edge;

static int cmp_half_edge(const void *x, const void *y)
{
    const half_edge *p = x, *q = y;
    if (p->hi != q->hi) return p->hi < q->hi ? -1 : 1;
    return (p->he > q->he) - (p->he < q->he);
}

static void sort_bucket(half_edge *h, int32_t n)
{
    if (n > 24) {
        qsort(h, (size_t)n, sizeof *h, cmp_half_edge);
        return;
    }
    for (int32_t i = 1; i < n; i++) {
        half_edge x = h[i];
        int32_t j = i - 1;
        while (j >= 0 && cmp_half_edge(&h[j], &x) > 0) {
            h[j + 1] = h[j];
            j--;
        }
        h[j + 1] = x;
    }
}

static int is_degenerate(const int32_t *t)
{
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

/* Signed dihedral across edge e of face f to face g (see the file comment); normals are the
   unit face normals of tseg_mesh_face_normals [n_faces*3]. */
static double signed_dihedral(const tseg_mesh *mesh, const double *normals, int32_t f, int e,
                              int32_t g)
{
    const double *nf = normals + 3 * (size_t)f, *ng = normals + 3 * (size_t)g;
    if ((nf[0] == 0 && nf[1] == 0 && nf[2] == 0) || (ng[0] == 0 && ng[1] == 0 && ng[2] == 0))
        return 0.0;
    const int32_t *t = mesh->faces + 3 * (size_t)f;
    const double *a = mesh->vertices + 3 * (size_t)t[e];
    const double *b = mesh->vertices + 3 * (size_t)t[(e + 1) % 3];
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0)) return 0.0;
    double c[3] = {nf[1] * ng[2] - nf[2] * ng[1], nf[2] * ng[0] - nf[0] * ng[2],
                   nf[0] * ng[1] - nf[1] * ng[0]};
    double s = (c[0] * d[0] + c[1] * d[1] + c[2] * d[2]) / len;
    double co = nf[0] * ng[0] + nf[1] * ng[1] + nf[2] * ng[2];
    return atan2(s, co);
}

/*
 * Walk the groups of equal (lo, hi) in the sorted buckets: link pairs, compute their dihedral
 * angle, count boundary and non-manifold edges and the vertex degrees (one undirected edge
 * per group, into t->vertex_adj_start[v+1]).
 */
static void link_faces(const tseg_mesh *mesh, const double *normals, const uint8_t *degenerate,
                       const int32_t *bucket_start, half_edge *hes, tseg_topology *t)
{
    const int32_t nv = mesh->n_vertices;
    for (int32_t lo = 0; lo < nv; lo++) {
        half_edge *b = hes + bucket_start[lo];
        int32_t n = bucket_start[lo + 1] - bucket_start[lo];
        sort_bucket(b, n);
        for (int32_t i = 0; i < n;) {
            int32_t j = i;
            while (j < n && b[j].hi == b[i].hi)
                j++;
            int32_t n_adj = 0, first = -1, second = -1;
            for (int32_t k = i; k < j; k++) {
                if (degenerate[b[k].he / 3]) continue;
                if (n_adj == 0) first = b[k].he;
                if (n_adj == 1) second = b[k].he;
                n_adj++;
            }
            if (n_adj == 1) t->n_boundary_edges++;
            if (n_adj > 2) t->n_nonmanifold_edges++;
            if (n_adj == 2) {
                int32_t f = first / 3, g = second / 3;
                t->face_neighbors[first] = g;
                t->face_neighbors[second] = f;
                /* The formula gives the same value from either side on a consistently
                   oriented mesh; compute it once. */
                double angle = signed_dihedral(mesh, normals, f, first % 3, g);
                t->dihedral[first] = angle;
                t->dihedral[second] = angle;
            }
            t->vertex_adj_start[lo + 1]++;
            t->vertex_adj_start[b[i].hi + 1]++;
            i = j;
        }
    }
}

/*
 * The vertex graph in CSR form from the degrees link_faces counted, filled by a second walk
 * over the sorted buckets. Edges come in (lo, hi) order, so every adjacency list comes out
 * sorted by neighbour index: entries u < v land while bucket u is walked, before bucket v
 * appends its larger neighbours. fill [n_vertices] is scratch.
 */
static tseg_status build_vertex_graph(const int32_t *bucket_start, const half_edge *hes,
                                      int32_t *fill, tseg_topology *t, tseg_error *err)
{
    const int32_t nv = t->n_vertices;
    for (int32_t v = 0; v < nv; v++)
        t->vertex_adj_start[v + 1] += t->vertex_adj_start[v];
    size_t n_adj_total = (size_t)t->vertex_adj_start[nv];
    t->vertex_adj = tseg_malloc_array(n_adj_total, sizeof *t->vertex_adj);
    t->vertex_adj_length = tseg_malloc_array(n_adj_total, sizeof *t->vertex_adj_length);
    if (!t->vertex_adj || !t->vertex_adj_length)
        return tseg_error_set(err, TSEG_NOMEM, "topology: out of memory for the vertex graph");
    memcpy(fill, t->vertex_adj_start, (size_t)nv * sizeof *fill);
    for (int32_t u = 0; u < nv; u++) {
        const half_edge *b = hes + bucket_start[u];
        int32_t n = bucket_start[u + 1] - bucket_start[u];
        for (int32_t i = 0; i < n; i++) {
            if (i > 0 && b[i].hi == b[i - 1].hi) continue;
            int32_t v = b[i].hi;
            double len = t->edge_length[b[i].he];
            t->vertex_adj[fill[u]] = v;
            t->vertex_adj_length[fill[u]++] = len;
            t->vertex_adj[fill[v]] = u;
            t->vertex_adj_length[fill[v]++] = len;
        }
    }
    return TSEG_OK;
}

/* Connected components by breadth-first search in face order: component ids follow the index
   of each component's first face. queue [n_faces] is scratch. */
static void label_components(tseg_topology *t, int32_t *queue)
{
    const int32_t nf = t->n_faces;
    for (int32_t f = 0; f < nf; f++)
        t->face_component[f] = -1;
    for (int32_t seed = 0; seed < nf; seed++) {
        if (t->face_component[seed] >= 0) continue;
        int32_t id = t->n_components++, head = 0, tail = 0;
        t->face_component[seed] = id;
        queue[tail++] = seed;
        while (head < tail) {
            int32_t f = queue[head++];
            for (int e = 0; e < 3; e++) {
                int32_t g = t->face_neighbors[3 * (size_t)f + (size_t)e];
                if (g >= 0 && t->face_component[g] < 0) {
                    t->face_component[g] = id;
                    queue[tail++] = g;
                }
            }
        }
    }
}

void tseg_topology_free(tseg_topology *topology)
{
    if (!topology) return;
    tseg_free(topology->face_neighbors);
    tseg_free(topology->dihedral);
    tseg_free(topology->edge_length);
    tseg_free(topology->vertex_adj_start);
    tseg_free(topology->vertex_adj);
    tseg_free(topology->vertex_adj_length);
    tseg_free(topology->face_component);
    memset(topology, 0, sizeof *topology);
}

tseg_status tseg_topology_build(const tseg_mesh *mesh, tseg_topology *out_topology, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_topology t = {0};
    int32_t *bucket_start = NULL, *fill = NULL, *queue = NULL;
    half_edge *hes = NULL;
    uint8_t *degenerate = NULL;
    double *normals = NULL;

    if (!out_topology) return tseg_error_set(err, TSEG_INVAL, "topology: NULL output");
    memset(out_topology, 0, sizeof *out_topology);
    rc = tseg_mesh_validate(mesh, "topology", err);
    if (rc != TSEG_OK) return rc;

    const int32_t nf = mesh->n_faces, nv = mesh->n_vertices;
    const size_t n_he = (size_t)nf * 3;
    t.n_faces = nf;
    t.n_vertices = nv;
    t.face_neighbors = tseg_malloc_array(n_he, sizeof *t.face_neighbors);
    t.dihedral = tseg_calloc(n_he, sizeof *t.dihedral);
    t.edge_length = tseg_malloc_array(n_he, sizeof *t.edge_length);
    t.vertex_adj_start = tseg_calloc((size_t)nv + 1, sizeof *t.vertex_adj_start);
    t.face_component = tseg_malloc_array((size_t)nf, sizeof *t.face_component);
    bucket_start = tseg_calloc((size_t)nv + 1, sizeof *bucket_start);
    fill = tseg_malloc_array((size_t)nv, sizeof *fill);
    hes = tseg_malloc_array(n_he, sizeof *hes);
    degenerate = tseg_malloc_array((size_t)nf, sizeof *degenerate);
    queue = tseg_malloc_array((size_t)nf, sizeof *queue);
    normals = tseg_malloc_array(n_he, sizeof *normals);
    if (!t.face_neighbors || !t.dihedral || !t.edge_length || !t.vertex_adj_start ||
        !t.face_component || !bucket_start || !fill || !hes || !degenerate || !queue ||
        !normals) {
        rc = tseg_error_set(err, TSEG_NOMEM, "topology: out of memory for %d faces", (int)nf);
        goto done;
    }

    for (size_t i = 0; i < n_he; i++)
        t.face_neighbors[i] = -1;

    /* Edge lengths and the counting sort of directed edges by their smaller vertex. */
    for (int32_t f = 0; f < nf; f++) {
        const int32_t *tri = mesh->faces + 3 * (size_t)f;
        degenerate[f] = (uint8_t)is_degenerate(tri);
        for (int e = 0; e < 3; e++) {
            int32_t a = tri[e], b = tri[(e + 1) % 3];
            const double *pa = mesh->vertices + 3 * (size_t)a;
            const double *pb = mesh->vertices + 3 * (size_t)b;
            double dx = pb[0] - pa[0], dy = pb[1] - pa[1], dz = pb[2] - pa[2];
            t.edge_length[3 * (size_t)f + (size_t)e] = sqrt(dx * dx + dy * dy + dz * dz);
            if (a != b) bucket_start[(a < b ? a : b) + 1]++;
        }
    }
    for (int32_t v = 0; v < nv; v++)
        bucket_start[v + 1] += bucket_start[v];
    memcpy(fill, bucket_start, (size_t)nv * sizeof *fill);
    for (int32_t f = 0; f < nf; f++) {
        const int32_t *tri = mesh->faces + 3 * (size_t)f;
        for (int e = 0; e < 3; e++) {
            int32_t a = tri[e], b = tri[(e + 1) % 3];
            if (a == b) continue;
            int32_t lo = a < b ? a : b, hi = a < b ? b : a;
            half_edge h = {hi, 3 * f + e};
            hes[fill[lo]++] = h;
        }
    }

    tseg_mesh_face_normals(mesh, normals);
    link_faces(mesh, normals, degenerate, bucket_start, hes, &t);
    rc = build_vertex_graph(bucket_start, hes, fill, &t, err);
    if (rc != TSEG_OK) goto done;
    label_components(&t, queue);

    *out_topology = t;
    memset(&t, 0, sizeof t);
done:
    tseg_topology_free(&t);
    tseg_free(bucket_start);
    tseg_free(fill);
    tseg_free(hes);
    tseg_free(degenerate);
    tseg_free(queue);
    tseg_free(normals);
    return rc;
}
