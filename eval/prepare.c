/*
 * prepare.c - what the benchmark metrics need from a mesh and from one segmentation,
 * computed once and shared by every pair (tseg_eval_mesh, tseg_eval_seg).
 *
 * Per mesh: face areas, total area, the area-weighted average radius of the Cut Discrepancy
 * normalisation, and the topology (face neighbours across edges, vertex graph with edge
 * lengths). Per segmentation: compact ids, segment face counts and areas, faces grouped by
 * segment (so a pair's contingency table is built in O(F) without hashing), the cut vertices
 * and the distance field from them.
 *
 * Cut vertices (Sec. 3.4.1 and METRICS.md): an edge is a cut edge when the two faces on its
 * sides carry different ids; its two endpoints are cut vertices. Distances are shortest paths
 * along mesh edges (Dijkstra with edge lengths) from the whole set of cut vertices, so one run
 * per segmentation gives, for every vertex, its distance to the nearest cut of that
 * segmentation; a pair's CD is then a lookup per cut vertex of the other segmentation.
 *
 * References: Chen et al. 2009, Sec. 3.4.1 (cut discrepancy, avgRadius); METRICS.md (the
 * program's vertex-based cuts, edge-path distances and area-weighted radius).
 */
#include "eval_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- per mesh */

tseg_status tseg_eval_mesh_create(const tseg_mesh *mesh, tseg_eval_mesh **out_eval_mesh,
                                  tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_eval_mesh *em = NULL;
    if (!mesh || !out_eval_mesh)
        return tseg_error_set(err, TSEG_INVAL, "tseg_eval_mesh_create: NULL argument");
    *out_eval_mesh = NULL;
    if (mesh->n_faces <= 0 || mesh->n_vertices <= 0 || !mesh->faces || !mesh->vertices)
        return tseg_error_set(err, TSEG_FORMAT, "eval: the mesh has no faces");
    for (size_t i = 0; i < (size_t)mesh->n_faces * 3; i++)
        if (mesh->faces[i] < 0 || mesh->faces[i] >= mesh->n_vertices)
            return tseg_error_set(err, TSEG_FORMAT, "eval: face %zu has vertex index %d out of "
                                  "range", i / 3, (int)mesh->faces[i]);
    em = tseg_calloc(1, sizeof *em);
    if (!em) return tseg_error_set(err, TSEG_NOMEM, "eval: out of memory");
    em->n_faces = mesh->n_faces;
    em->n_vertices = mesh->n_vertices;
    em->face_areas = tseg_malloc_array((size_t)mesh->n_faces, sizeof(double));
    if (!em->face_areas) {
        rc = tseg_error_set(err, TSEG_NOMEM, "eval: out of memory");
        goto done;
    }
    tseg_mesh_face_areas(mesh, em->face_areas);
    em->faces = tseg_malloc_array((size_t)mesh->n_faces * 3, sizeof *em->faces);
    if (!em->faces) {
        rc = tseg_error_set(err, TSEG_NOMEM, "eval: out of memory");
        goto done;
    }
    memcpy(em->faces, mesh->faces, (size_t)mesh->n_faces * 3 * sizeof *em->faces);
    em->total_area = 0.0;
    for (int32_t f = 0; f < mesh->n_faces; f++) em->total_area += em->face_areas[f];
    em->average_radius = tseg_mesh_average_radius(mesh);
    rc = tseg_topology_build(mesh, &em->topology, err);
done:
    if (rc != TSEG_OK) {
        tseg_eval_mesh_destroy(em);
        return rc;
    }
    *out_eval_mesh = em;
    return TSEG_OK;
}

void tseg_eval_mesh_destroy(tseg_eval_mesh *eval_mesh)
{
    if (!eval_mesh) return;
    tseg_free(eval_mesh->face_areas);
    tseg_free(eval_mesh->faces);
    tseg_topology_free(&eval_mesh->topology);
    tseg_free(eval_mesh);
}

int32_t tseg_eval_mesh_n_faces(const tseg_eval_mesh *eval_mesh)
{
    return eval_mesh->n_faces;
}

int32_t tseg_eval_mesh_n_vertices(const tseg_eval_mesh *eval_mesh)
{
    return eval_mesh->n_vertices;
}

double tseg_eval_mesh_total_area(const tseg_eval_mesh *eval_mesh)
{
    return eval_mesh->total_area;
}

double tseg_eval_mesh_average_radius(const tseg_eval_mesh *eval_mesh)
{
    return eval_mesh->average_radius;
}

const double *tseg_eval_mesh_face_areas(const tseg_eval_mesh *eval_mesh)
{
    return eval_mesh->face_areas;
}

/* ---------------------------------------------------------------- per segmentation */

static int cmp_int32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

/* Compact ids to 0..m-1 keeping their order. Direct table when ids are small (always for
   .seg files), sorting otherwise. */
tseg_status tseg_eval_compact_ids(const int32_t *ids, int32_t nf, int32_t *out, int32_t *out_m)
{
    int32_t lo = ids[0], hi = ids[0];
    for (int32_t f = 1; f < nf; f++) {
        if (ids[f] < lo) lo = ids[f];
        if (ids[f] > hi) hi = ids[f];
    }
    int64_t range = (int64_t)hi - (int64_t)lo + 1;
    if (range <= 4 * (int64_t)nf + 1024) {
        int32_t *map = tseg_malloc_array((size_t)range, sizeof *map);
        if (!map) return TSEG_NOMEM;
        for (int64_t i = 0; i < range; i++) map[i] = -1;
        for (int32_t f = 0; f < nf; f++) map[(int64_t)ids[f] - lo] = 0;
        int32_t m = 0;
        for (int64_t i = 0; i < range; i++)
            if (map[i] == 0) map[i] = m++;
        for (int32_t f = 0; f < nf; f++) out[f] = map[(int64_t)ids[f] - lo];
        tseg_free(map);
        *out_m = m;
        return TSEG_OK;
    }
    int32_t *sorted = tseg_malloc_array((size_t)nf, sizeof *sorted);
    if (!sorted) return TSEG_NOMEM;
    memcpy(sorted, ids, (size_t)nf * sizeof *sorted);
    qsort(sorted, (size_t)nf, sizeof *sorted, cmp_int32);
    int32_t m = 0;
    for (int32_t f = 0; f < nf; f++)
        if (f == 0 || sorted[f] != sorted[m - 1]) sorted[m++] = sorted[f];
    for (int32_t f = 0; f < nf; f++) {
        const int32_t *hit = bsearch(&ids[f], sorted, (size_t)m, sizeof *sorted, cmp_int32);
        out[f] = (int32_t)(hit - sorted);
    }
    tseg_free(sorted);
    *out_m = m;
    return TSEG_OK;
}

tseg_status tseg_eval_seg_create(const tseg_eval_mesh *eval_mesh, const int32_t *face_ids,
                                 tseg_eval_seg **out_seg, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_eval_seg *s = NULL;
    unsigned char *is_cut = NULL;
    if (!eval_mesh || !face_ids || !out_seg)
        return tseg_error_set(err, TSEG_INVAL, "tseg_eval_seg_create: NULL argument");
    *out_seg = NULL;
    const tseg_eval_mesh *em = eval_mesh;
    int32_t nf = em->n_faces, nv = em->n_vertices;
    s = tseg_calloc(1, sizeof *s);
    if (!s) goto nomem;
    s->mesh = em;
    s->n_faces = nf;
    s->ids = tseg_malloc_array((size_t)nf, sizeof *s->ids);
    if (!s->ids) goto nomem;
    if (tseg_eval_compact_ids(face_ids, nf, s->ids, &s->n_segments) != TSEG_OK) goto nomem;
    int32_t m = s->n_segments;
    s->seg_size = tseg_calloc((size_t)m, sizeof *s->seg_size);
    s->seg_area = tseg_calloc((size_t)m, sizeof *s->seg_area);
    s->seg_start = tseg_calloc((size_t)m + 1, sizeof *s->seg_start);
    s->seg_faces = tseg_malloc_array((size_t)nf, sizeof *s->seg_faces);
    if (!s->seg_size || !s->seg_area || !s->seg_start || !s->seg_faces) goto nomem;
    for (int32_t f = 0; f < nf; f++) {
        s->seg_size[s->ids[f]]++;
        s->seg_area[s->ids[f]] += em->face_areas[f];
    }
    for (int32_t i = 0; i < m; i++) s->seg_start[i + 1] = s->seg_start[i] + s->seg_size[i];
    /* Counting sort of faces by segment (ascending face order within a segment). Use seg_faces
       positions through a running cursor kept in a scratch copy of seg_start. */
    {
        int32_t *cursor = tseg_malloc_array((size_t)m, sizeof *cursor);
        if (!cursor) goto nomem;
        memcpy(cursor, s->seg_start, (size_t)m * sizeof *cursor);
        for (int32_t f = 0; f < nf; f++) s->seg_faces[cursor[s->ids[f]]++] = f;
        tseg_free(cursor);
    }

    /* Cut vertices: both endpoints of every edge whose two faces carry different ids. Edge e
       of face f runs from faces[3f+e] to faces[3f+(e+1)%3]; boundary and non-manifold edges
       have no neighbour (-1) and are never cuts. */
    is_cut = tseg_calloc((size_t)nv, 1);
    if (!is_cut) goto nomem;
    const int32_t *nb = em->topology.face_neighbors;
    for (int32_t f = 0; f < nf; f++) {
        for (int e = 0; e < 3; e++) {
            int32_t g = nb[3 * (size_t)f + (size_t)e];
            if (g < 0 || s->ids[g] == s->ids[f]) continue;
            is_cut[em->faces[3 * (size_t)f + (size_t)e]] = 1;
            is_cut[em->faces[3 * (size_t)f + (size_t)((e + 1) % 3)]] = 1;
        }
    }
    int32_t n_cut = 0;
    for (int32_t v = 0; v < nv; v++) n_cut += is_cut[v];
    s->n_cut = n_cut;
    if (n_cut > 0) {
        s->cut = tseg_malloc_array((size_t)n_cut, sizeof *s->cut);
        s->dist = tseg_malloc_array((size_t)nv, sizeof *s->dist);
        if (!s->cut || !s->dist) goto nomem;
        n_cut = 0;
        for (int32_t v = 0; v < nv; v++)
            if (is_cut[v]) s->cut[n_cut++] = v;
        if (tseg_geodesic_vertex_dijkstra(&em->topology, s->cut, s->n_cut, s->dist) != TSEG_OK)
            goto nomem;
    }
    tseg_free(is_cut);
    *out_seg = s;
    return TSEG_OK;
nomem:
    rc = tseg_error_set(err, TSEG_NOMEM, "eval: out of memory");
    tseg_free(is_cut);
    tseg_eval_seg_destroy(s);
    return rc;
}

void tseg_eval_seg_destroy(tseg_eval_seg *seg)
{
    if (!seg) return;
    tseg_free(seg->ids);
    tseg_free(seg->seg_size);
    tseg_free(seg->seg_area);
    tseg_free(seg->seg_start);
    tseg_free(seg->seg_faces);
    tseg_free(seg->cut);
    tseg_free(seg->dist);
    tseg_free(seg);
}

int32_t tseg_eval_seg_n_segments(const tseg_eval_seg *seg)
{
    return seg->n_segments;
}

int32_t tseg_eval_seg_n_cut_vertices(const tseg_eval_seg *seg)
{
    return seg->n_cut;
}

void tseg_eval_fill_none(int32_t n_faces, int32_t *out_ids)
{
    for (int32_t f = 0; f < n_faces; f++) out_ids[f] = 0;
}

void tseg_eval_fill_every(int32_t n_faces, int32_t *out_ids)
{
    for (int32_t f = 0; f < n_faces; f++) out_ids[f] = f;
}
