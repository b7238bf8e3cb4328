/*
 * geodesic.c - shortest paths on the surface: fast marching from source faces, and
 * multi-source Dijkstra on the vertex graph; both with an indexed binary heap.
 *
 * Face-to-face distances use first-order fast marching on the vertices (Kimmel & Sethian):
 * the corners of each source face start at their straight-line distance from its centroid,
 * the front is advanced through the triangles with the planar update (falling back to
 * t + edge length when the front would not enter a triangle through the opposite edge), and
 * a face's distance is read out at its centroid from its corners by the same update. The
 * front only crosses faces of the sources' connected components (face adjacency across
 * edges, topology.c), so two components that touch at a vertex stay apart.
 *
 * Several sources. A vertex holds one time, so where the fronts of two sources meet, one
 * front "steals" the corners the other needs: next to a long, thin source face the readout
 * can then be off by far more than the first-order error. Up to
 * TSEG_MESH_INT_FMM_EXACT_SOURCES sources we therefore take the pointwise minimum of
 * single-source runs (each O(component)). Beyond that one joint march is used: sources that
 * are edge-adjacent form one cluster (a region's boundary is one front), each vertex
 * remembers the cluster its time came from, and the planar update only combines two corners
 * of the same cluster (a virtual source built from two fronts is meaningless). This is
 * accurate for regions and away from the lines where separate clusters meet.
 *
 * Why not Dijkstra on the face dual graph (centroid - edge midpoint - centroid)? Its paths
 * zig-zag through the triangles, so they come out too long by an amount that depends on the
 * triangulation, not the shape (worst on latitude-longitude spheres). Fast marching is
 * accurate to about a percent on such spheres (the tests bound its error).
 *
 * Determinism: the heap breaks equal keys by the smaller node id, so the settle order, and
 * thus every result, depends only on the input.
 *
 * References: R. Kimmel, J. A. Sethian, "Computing geodesic paths on manifolds", PNAS 95(15),
 * 1998 (the triangle update, section 4); E. W. Dijkstra, "A note on two problems in connexion
 * with graphs", Numerische Mathematik 1, 1959.
 */
#include "mesh_int.h"

#include <math.h>
#include <string.h>

/* ---------------------------------------------------------------- the heap */

tseg_status tseg_mesh_int_heap_init(tseg_mesh_int_heap *heap, int32_t n)
{
    heap->nodes = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof *heap->nodes);
    heap->pos = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof *heap->pos);
    heap->size = 0;
    heap->n = n;
    if (!heap->nodes || !heap->pos) {
        tseg_mesh_int_heap_free(heap);
        return TSEG_NOMEM;
    }
    for (int32_t i = 0; i < n; i++)
        heap->pos[i] = -1;
    return TSEG_OK;
}

void tseg_mesh_int_heap_free(tseg_mesh_int_heap *heap)
{
    tseg_free(heap->nodes);
    tseg_free(heap->pos);
    heap->nodes = NULL;
    heap->pos = NULL;
    heap->size = 0;
}

static int heap_less(const double *dist, int32_t a, int32_t b)
{
    return dist[a] < dist[b] || (dist[a] == dist[b] && a < b);
}

static void sift_up(tseg_mesh_int_heap *h, const double *dist, int32_t i)
{
    int32_t node = h->nodes[i];
    while (i > 0) {
        int32_t parent = (i - 1) / 2;
        if (!heap_less(dist, node, h->nodes[parent])) break;
        h->nodes[i] = h->nodes[parent];
        h->pos[h->nodes[i]] = i;
        i = parent;
    }
    h->nodes[i] = node;
    h->pos[node] = i;
}

static void sift_down(tseg_mesh_int_heap *h, const double *dist, int32_t i)
{
    int32_t node = h->nodes[i];
    for (;;) {
        int32_t child = 2 * i + 1;
        if (child >= h->size) break;
        if (child + 1 < h->size && heap_less(dist, h->nodes[child + 1], h->nodes[child])) child++;
        if (!heap_less(dist, h->nodes[child], node)) break;
        h->nodes[i] = h->nodes[child];
        h->pos[h->nodes[i]] = i;
        i = child;
    }
    h->nodes[i] = node;
    h->pos[node] = i;
}

void tseg_mesh_int_heap_push_or_decrease(tseg_mesh_int_heap *heap, const double *dist, int32_t node)
{
    int32_t i = heap->pos[node];
    if (i < 0) {
        i = heap->size++;
        heap->nodes[i] = node;
        heap->pos[node] = i;
    }
    sift_up(heap, dist, i);
}

int32_t tseg_mesh_int_heap_pop(tseg_mesh_int_heap *heap, const double *dist)
{
    if (heap->size == 0) return -1;
    int32_t top = heap->nodes[0];
    heap->pos[top] = -1;
    heap->size--;
    if (heap->size > 0) {
        heap->nodes[0] = heap->nodes[heap->size];
        heap->pos[heap->nodes[0]] = 0;
        sift_down(heap, dist, 0);
    }
    return top;
}

/* ---------------------------------------------------------------- fast marching */

static double dist3(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/*
 * The planar fast-marching update (Kimmel & Sethian 1998, section 4), from side lengths:
 * c = |AB|, b = |AX|, a = |BX|. Unfold the triangle A, B, X into the plane with A = (0,0),
 * B = (c,0) and X above the axis; place the virtual point source S below the axis at
 * distances tA, tB from A, B. If the segment S-X crosses the edge AB inside the segment, the
 * front reaches X straight from S and |SX| is the arrival time; otherwise (the front would
 * enter through another edge, or no such S exists) return INFINITY and let the edge updates
 * t + |AX|, t + |BX| decide.
 */
static double planar_update(double c, double b, double a, double ta, double tb)
{
    if (!(c > 0)) return INFINITY;
    double inv = 0.5 / c;
    double x = (b * b - a * a + c * c) * inv;
    double y2 = b * b - x * x;
    double y = y2 > 0 ? sqrt(y2) : 0.0;
    double sx = (ta * ta - tb * tb + c * c) * inv;
    double sy2 = ta * ta - sx * sx;
    if (sy2 < 0) return INFINITY;
    double sy = -sqrt(sy2);
    double h = y - sy;
    if (!(h > 0)) return INFINITY;
    double ix = sx + (x - sx) * (-sy / h); /* where S-X crosses the axis */
    if (ix < 0 || ix > c) return INFINITY;
    return sqrt((x - sx) * (x - sx) + h * h);
}

tseg_status tseg_mesh_int_fmm_init(tseg_mesh_int_fmm *fmm, const tseg_mesh *mesh,
                                   const tseg_topology *topology)
{
    memset(fmm, 0, sizeof *fmm);
    fmm->mesh = mesh;
    fmm->topology = topology;
    const int32_t nv = mesh->n_vertices, nf = mesh->n_faces;
    fmm->faces = tseg_malloc_array((size_t)nf, sizeof *fmm->faces);
    fmm->vf_start = tseg_calloc((size_t)nv + 1, sizeof *fmm->vf_start);
    fmm->vf = tseg_malloc_array((size_t)nf * 3, sizeof *fmm->vf);
    fmm->t = tseg_malloc_array((size_t)nv, sizeof *fmm->t);
    fmm->label = tseg_malloc_array((size_t)nv, sizeof *fmm->label);
    fmm->alive = tseg_calloc((size_t)nv, sizeof *fmm->alive);
    fmm->allowed = tseg_calloc((size_t)(topology->n_components > 0 ? topology->n_components : 1),
                               sizeof *fmm->allowed);
    fmm->is_source = tseg_calloc((size_t)nf, sizeof *fmm->is_source);
    fmm->source_label = tseg_malloc_array((size_t)nf, sizeof *fmm->source_label);
    fmm->queue = tseg_malloc_array((size_t)nf, sizeof *fmm->queue);
    fmm->touched = tseg_malloc_array((size_t)nv, sizeof *fmm->touched);
    double *centroids = tseg_malloc_array((size_t)nf * 3, sizeof *centroids);
    if (!fmm->faces || !fmm->vf_start || !fmm->vf || !fmm->t || !fmm->label || !fmm->alive ||
        !fmm->allowed || !fmm->is_source || !fmm->source_label || !fmm->queue || !fmm->touched ||
        !centroids || tseg_mesh_int_heap_init(&fmm->heap, nv) != TSEG_OK) {
        tseg_free(centroids);
        tseg_mesh_int_fmm_free(fmm);
        return TSEG_NOMEM;
    }
    tseg_mesh_face_centroids(mesh, centroids);
    for (int32_t v = 0; v < nv; v++)
        fmm->t[v] = INFINITY;
    for (int32_t f = 0; f < nf; f++)
        fmm->source_label[f] = -1;
    for (int32_t f = 0; f < nf; f++) {
        const int32_t *t = mesh->faces + 3 * (size_t)f;
        tseg_mesh_int_fmm_face *r = &fmm->faces[f];
        const double *c = centroids + 3 * (size_t)f;
        for (int k = 0; k < 3; k++) {
            r->v[k] = t[k];
            r->len[k] = topology->edge_length[3 * (size_t)f + (size_t)k];
            r->cd[k] = dist3(mesh->vertices + 3 * (size_t)t[k], c);
        }
        int degenerate = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        r->component = degenerate ? -1 : topology->face_component[f];
    }
    tseg_free(centroids);
    /* Incident faces of each vertex, in face order; a face listed once per distinct corner. */
    for (int32_t f = 0; f < nf; f++) {
        const int32_t *t = mesh->faces + 3 * (size_t)f;
        for (int k = 0; k < 3; k++)
            if ((k < 1 || t[k] != t[0]) && (k < 2 || t[k] != t[1])) fmm->vf_start[t[k] + 1]++;
    }
    for (int32_t v = 0; v < nv; v++)
        fmm->vf_start[v + 1] += fmm->vf_start[v];
    int32_t *fill = fmm->touched; /* scratch */
    memcpy(fill, fmm->vf_start, (size_t)nv * sizeof *fill);
    for (int32_t f = 0; f < nf; f++) {
        const int32_t *t = mesh->faces + 3 * (size_t)f;
        for (int k = 0; k < 3; k++)
            if ((k < 1 || t[k] != t[0]) && (k < 2 || t[k] != t[1]))
                fmm->vf[fill[t[k]]++] = 4 * f + k;
    }
    fmm->n_touched = 0;
    return TSEG_OK;
}

void tseg_mesh_int_fmm_free(tseg_mesh_int_fmm *fmm)
{
    tseg_free(fmm->faces);
    tseg_free(fmm->vf_start);
    tseg_free(fmm->vf);
    tseg_free(fmm->t);
    tseg_free(fmm->label);
    tseg_free(fmm->alive);
    tseg_free(fmm->allowed);
    tseg_free(fmm->is_source);
    tseg_free(fmm->source_label);
    tseg_free(fmm->queue);
    tseg_free(fmm->touched);
    tseg_mesh_int_heap_free(&fmm->heap);
    memset(fmm, 0, sizeof *fmm);
}

static void set_time(tseg_mesh_int_fmm *fmm, int32_t v, double t, int32_t label)
{
    if (!(t < fmm->t[v])) return;
    if (fmm->t[v] == INFINITY) fmm->touched[fmm->n_touched++] = v;
    fmm->t[v] = t;
    fmm->label[v] = label;
    tseg_mesh_int_heap_push_or_decrease(&fmm->heap, fmm->t, v);
}

void tseg_mesh_int_fmm_run(tseg_mesh_int_fmm *fmm, const int32_t *sources, int32_t n_sources)
{
    const tseg_mesh *mesh = fmm->mesh;
    const int32_t *comp = fmm->topology->face_component;
    double *time = fmm->t;
    for (int32_t i = 0; i < n_sources; i++) {
        fmm->is_source[sources[i]] = 1;
        fmm->allowed[comp[sources[i]]] = 1;
    }
    /* Label clusters of edge-adjacent source faces: one front per cluster (a region's
       boundary is one front, so its corners may be combined in the planar update). */
    int32_t n_labels = 0;
    for (int32_t i = 0; i < n_sources; i++) {
        if (fmm->source_label[sources[i]] >= 0) continue;
        int32_t head = 0, tail = 0;
        fmm->queue[tail++] = sources[i];
        fmm->source_label[sources[i]] = n_labels;
        while (head < tail) {
            int32_t f = fmm->queue[head++];
            for (int e = 0; e < 3; e++) {
                int32_t g = fmm->topology->face_neighbors[3 * (size_t)f + (size_t)e];
                if (g >= 0 && fmm->is_source[g] && fmm->source_label[g] < 0) {
                    fmm->source_label[g] = n_labels;
                    fmm->queue[tail++] = g;
                }
            }
        }
        n_labels++;
    }
    for (int32_t i = 0; i < n_sources; i++) {
        int32_t f = sources[i];
        for (int k = 0; k < 3; k++)
            set_time(fmm, fmm->faces[f].v[k], fmm->faces[f].cd[k], fmm->source_label[f]);
    }
    int32_t a;
    while ((a = tseg_mesh_int_heap_pop(&fmm->heap, time)) >= 0) {
        fmm->alive[a] = 1;
        const double ta = time[a];
        const int32_t la = fmm->label[a];
        for (int32_t k = fmm->vf_start[a]; k < fmm->vf_start[a + 1]; k++) {
            int32_t g = fmm->vf[k] >> 2, ia = fmm->vf[k] & 3;
            const tseg_mesh_int_fmm_face *r = &fmm->faces[g];
            if (r->component < 0) {
                /* Degenerate face: only crossed when it is a source; edge updates only. */
                if (!fmm->is_source[g]) continue;
                for (int j = 0; j < 3; j++)
                    if (r->v[j] != a && !fmm->alive[r->v[j]])
                        set_time(fmm, r->v[j],
                                 ta + dist3(mesh->vertices + 3 * (size_t)a,
                                            mesh->vertices + 3 * (size_t)r->v[j]),
                                 la);
                continue;
            }
            if (!fmm->allowed[r->component]) continue;
            int i1 = ia == 2 ? 0 : ia + 1, i2 = ia == 0 ? 2 : ia - 1;
            int32_t x1 = r->v[i1], x2 = r->v[i2];
            double l_a1 = r->len[ia], l_12 = r->len[i1], l_2a = r->len[i2];
            /* A planar update needs both upwind corners reached from the same source: a
               virtual source built from two different fronts is meaningless. */
            int alive1 = fmm->alive[x1], alive2 = fmm->alive[x2];
            if (!alive1) {
                double best = ta + l_a1;
                if (alive2 && fmm->label[x2] == la) {
                    /* Not before the front that is being settled: keeps the heap order. */
                    double u = fmax(planar_update(l_2a, l_a1, l_12, ta, time[x2]), ta);
                    if (u < best) best = u;
                }
                set_time(fmm, x1, best, la);
            }
            if (!alive2) {
                double best = ta + l_2a;
                if (alive1 && fmm->label[x1] == la) {
                    double u = fmax(planar_update(l_a1, l_2a, l_12, ta, time[x1]), ta);
                    if (u < best) best = u;
                }
                set_time(fmm, x2, best, la);
            }
        }
    }
}

double tseg_mesh_int_fmm_face_distance(const tseg_mesh_int_fmm *fmm, int32_t face)
{
    if (fmm->is_source[face]) return 0.0;
    if (!fmm->allowed[fmm->topology->face_component[face]]) return INFINITY;
    const tseg_mesh_int_fmm_face *r = &fmm->faces[face];
    double best = INFINITY;
    for (int i = 0; i < 3; i++) {
        double ti = fmm->t[r->v[i]];
        if (!(ti < INFINITY)) continue;
        double d = ti + r->cd[i];
        if (d < best) best = d;
        int j = i == 2 ? 0 : i + 1;
        double tj = fmm->t[r->v[j]];
        if (r->v[j] == r->v[i] || !(tj < INFINITY) || fmm->label[r->v[j]] != fmm->label[r->v[i]])
            continue;
        double u = planar_update(r->len[i], r->cd[i], r->cd[j], ti, tj);
        if (u < best) best = u;
    }
    return best;
}

void tseg_mesh_int_fmm_reset(tseg_mesh_int_fmm *fmm, const int32_t *sources, int32_t n_sources)
{
    for (int32_t i = 0; i < fmm->n_touched; i++) {
        fmm->t[fmm->touched[i]] = INFINITY;
        fmm->alive[fmm->touched[i]] = 0;
    }
    fmm->n_touched = 0;
    for (int32_t i = 0; i < n_sources; i++) {
        fmm->is_source[sources[i]] = 0;
        fmm->source_label[sources[i]] = -1;
        fmm->allowed[fmm->topology->face_component[sources[i]]] = 0;
    }
}

tseg_status tseg_geodesic_from_faces(const tseg_mesh *mesh, const tseg_topology *topology,
                                     const int32_t *sources, int32_t n_sources, double *out_dist)
{
    tseg_mesh_int_fmm fmm;
    if (!mesh || !topology || !out_dist || n_sources < 0 || (n_sources > 0 && !sources) ||
        topology->n_faces != mesh->n_faces || topology->n_vertices != mesh->n_vertices)
        return TSEG_INVAL;
    for (int32_t i = 0; i < n_sources; i++)
        if (sources[i] < 0 || sources[i] >= mesh->n_faces) return TSEG_INVAL;
    for (int32_t f = 0; f < mesh->n_faces; f++)
        out_dist[f] = INFINITY;
    if (n_sources == 0) return TSEG_OK;
    if (tseg_mesh_int_fmm_init(&fmm, mesh, topology) != TSEG_OK) return TSEG_NOMEM;
    if (n_sources <= TSEG_MESH_INT_FMM_EXACT_SOURCES) {
        /* Few sources: the pointwise minimum of single-source fields. */
        for (int32_t i = 0; i < n_sources; i++) {
            tseg_mesh_int_fmm_run(&fmm, &sources[i], 1);
            for (int32_t f = 0; f < mesh->n_faces; f++) {
                double d = tseg_mesh_int_fmm_face_distance(&fmm, f);
                if (d < out_dist[f]) out_dist[f] = d;
            }
            tseg_mesh_int_fmm_reset(&fmm, &sources[i], 1);
        }
    } else {
        tseg_mesh_int_fmm_run(&fmm, sources, n_sources);
        for (int32_t f = 0; f < mesh->n_faces; f++)
            out_dist[f] = tseg_mesh_int_fmm_face_distance(&fmm, f);
    }
    tseg_mesh_int_fmm_free(&fmm);
    return TSEG_OK;
}

/* ---------------------------------------------------------------- the vertex graph */

tseg_status tseg_geodesic_vertex_dijkstra(const tseg_topology *topology, const int32_t *sources,
                                          int32_t n_sources, double *out_dist)
{
    tseg_mesh_int_heap heap = {0};
    if (!topology || !out_dist || n_sources < 0 || (n_sources > 0 && !sources)) return TSEG_INVAL;
    const int32_t nv = topology->n_vertices;
    for (int32_t i = 0; i < n_sources; i++)
        if (sources[i] < 0 || sources[i] >= nv) return TSEG_INVAL;
    for (int32_t v = 0; v < nv; v++)
        out_dist[v] = INFINITY;
    if (n_sources == 0) return TSEG_OK;
    if (tseg_mesh_int_heap_init(&heap, nv) != TSEG_OK) return TSEG_NOMEM;
    for (int32_t i = 0; i < n_sources; i++) {
        out_dist[sources[i]] = 0.0;
        tseg_mesh_int_heap_push_or_decrease(&heap, out_dist, sources[i]);
    }
    int32_t v;
    while ((v = tseg_mesh_int_heap_pop(&heap, out_dist)) >= 0) {
        const double dv = out_dist[v];
        for (int32_t k = topology->vertex_adj_start[v]; k < topology->vertex_adj_start[v + 1];
             k++) {
            int32_t u = topology->vertex_adj[k];
            double nd = dv + topology->vertex_adj_length[k];
            if (nd < out_dist[u]) {
                out_dist[u] = nd;
                tseg_mesh_int_heap_push_or_decrease(&heap, out_dist, u);
            }
        }
    }
    tseg_mesh_int_heap_free(&heap);
    return TSEG_OK;
}
