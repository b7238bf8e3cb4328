/*
 * properties.c - the per-segmentation properties of the benchmark's analysis of how people
 * (and algorithms) decompose shapes: segment count, normalized segment area, segment
 * convexity, normalized cut length; and the histogram that bins them.
 *
 * Definitions follow Chen et al. 2009, Sec. 4.4 (Fig. 6):
 *   - Normalized segment area: a segment's area divided by the mean segment area of its
 *     segmentation (total area / n_segments), so equal-area segmentations peak at 1.
 *   - Convexity: "the average distance from a segment's surface to its convex hull
 *     [Kraevoy et al. 2007] normalized by the average radius of the model". The surface is
 *     sampled at face centroids, each weighted by its face's area; the hull is the convex
 *     hull of the segment's vertices (mesh/hull.c); a centroid's distance to the hull is its
 *     depth inside it (distance to the nearest hull facet plane). Average radius is the
 *     benchmark's (tseg_mesh_average_radius, the Cut Discrepancy normalization). A convex
 *     patch scores 0; the number grows with how far the surface folds inside its hull.
 *     The distance is measured along the hull's inward normal rather than to the hull
 *     surface along the mesh normal: for a point inside a convex body the two agree where
 *     the nearest hull point is unique, and the facet-plane form is exact and cheap.
 *   - Normalized cut length: the length of the cut between two segments divided by the mean
 *     over all cuts of the segmentation. A cut is the set of mesh edges whose two faces lie
 *     in a given pair of segments (one cut per adjacent pair, however many curves it forms);
 *     its length is the sum of those edges' lengths. Boundary and non-manifold edges (no
 *     neighbour in the topology) are never cut edges, as in the metrics (prepare.c).
 *
 * References: Chen, Golovinskiy, Funkhouser, "A benchmark for 3D mesh segmentation",
 * SIGGRAPH 2009, Sec. 4.4-4.5 and Fig. 6; Kraevoy, Julius, Sheffer, "Model composition from
 * interchangeable components", Pacific Graphics 2007 (the convexity measure).
 */
#include "eval_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void tseg_eval_properties_params_init(tseg_eval_properties_params *params)
{
    params->max_convexity_samples = 1024;
}

void tseg_eval_properties_free(tseg_eval_properties *props)
{
    if (!props) return;
    tseg_free(props->segment_area);
    tseg_free(props->area_fraction);
    tseg_free(props->convexity);
    tseg_free(props->cut_length);
    tseg_free(props->cut_length_raw);
    tseg_free(props->cut_segments);
    memset(props, 0, sizeof *props);
}

/* One cut edge: the segment pair (a < b) and its length. */
typedef struct cut_edge {
    int32_t a, b;
    double length;
} cut_edge;

static int cmp_cut_edge(const void *x, const void *y)
{
    const cut_edge *p = x, *q = y;
    if (p->a != q->a) return p->a < q->a ? -1 : 1;
    if (p->b != q->b) return p->b < q->b ? -1 : 1;
    return 0;
}

/* Cuts: group the cut edges by segment pair and sum their lengths (pairs ascending). */
static tseg_status compute_cuts(const tseg_eval_mesh *em, const int32_t *ids,
                                tseg_eval_properties *out)
{
    const int32_t *nb = em->topology.face_neighbors;
    const double *len = em->topology.edge_length;
    size_t n_edges = 0;
    for (int32_t f = 0; f < em->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = nb[3 * (size_t)f + (size_t)e];
            n_edges += g > f && ids[g] != ids[f]; /* each interior edge once, from its lower face */
        }
    if (n_edges == 0) return TSEG_OK;
    cut_edge *edges = tseg_malloc_array(n_edges, sizeof *edges);
    if (!edges) return TSEG_NOMEM;
    size_t k = 0;
    for (int32_t f = 0; f < em->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = nb[3 * (size_t)f + (size_t)e];
            if (!(g > f && ids[g] != ids[f])) continue;
            edges[k].a = ids[f] < ids[g] ? ids[f] : ids[g];
            edges[k].b = ids[f] < ids[g] ? ids[g] : ids[f];
            edges[k].length = len[3 * (size_t)f + (size_t)e];
            k++;
        }
    qsort(edges, n_edges, sizeof *edges, cmp_cut_edge);
    int32_t n_cuts = 0;
    for (size_t i = 0; i < n_edges; i++)
        n_cuts += i == 0 || cmp_cut_edge(&edges[i], &edges[i - 1]) != 0;
    out->cut_length = tseg_malloc_array((size_t)n_cuts, sizeof(double));
    out->cut_length_raw = tseg_calloc((size_t)n_cuts, sizeof(double));
    out->cut_segments = tseg_malloc_array((size_t)n_cuts * 2, sizeof(int32_t));
    if (!out->cut_length || !out->cut_length_raw || !out->cut_segments) {
        tseg_free(edges);
        return TSEG_NOMEM;
    }
    int32_t c = -1;
    double total = 0;
    for (size_t i = 0; i < n_edges; i++) {
        if (i == 0 || cmp_cut_edge(&edges[i], &edges[i - 1]) != 0) {
            c++;
            out->cut_segments[2 * c] = edges[i].a;
            out->cut_segments[2 * c + 1] = edges[i].b;
        }
        out->cut_length_raw[c] += edges[i].length;
        total += edges[i].length;
    }
    tseg_free(edges);
    out->n_cuts = n_cuts;
    double mean = total / n_cuts;
    for (int32_t i = 0; i < n_cuts; i++)
        out->cut_length[i] = mean > 0 ? out->cut_length_raw[i] / mean : NAN;
    return TSEG_OK;
}

/* Scratch shared by the segments of one segmentation. */
typedef struct hull_scratch {
    int32_t *vertex_stamp; /* [n_vertices] last segment that collected the vertex, -1 */
    double *points;        /* [n_vertices*3] the segment's vertices */
} hull_scratch;

/* Sanity check of a hull against rounding trouble the builder cannot see (nearly coplanar
   points a hair outside each other's facets): up to 256 evenly spaced points of its input must
   lie inside every facet plane within tol. */
static int hull_holds_points(const tseg_hull *hull, int32_t n_points, const double *points,
                             double tol)
{
    int32_t n_check = n_points < 256 ? n_points : 256;
    for (int32_t j = 0; j < n_check; j++) {
        const double *x = &points[3 * (size_t)((int64_t)j * n_points / n_check)];
        for (int32_t f = 0; f < hull->n_facets; f++) {
            const double *pl = &hull->planes[4 * (size_t)f];
            if (pl[0] * x[0] + pl[1] * x[1] + pl[2] * x[2] - pl[3] > tol) return 0;
        }
    }
    return 1;
}

/* Convexity of the segment made of faces [n]: area-weighted mean depth of (up to max_samples
   evenly spaced) face centroids inside the hull of the segment's vertices, / radius.
   *out_failed = 1 (and NaN) when the hull could not be built. */
static tseg_status segment_convexity(const tseg_mesh *mesh, const double *face_areas,
                                     const int32_t *faces, int32_t n, int32_t seg,
                                     int32_t max_samples, double radius, hull_scratch *scratch,
                                     double *out_convexity, int *out_failed)
{
    *out_failed = 0;
    int32_t n_points = 0;
    for (int32_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            int32_t v = mesh->faces[3 * (size_t)faces[i] + (size_t)c];
            if (scratch->vertex_stamp[v] == seg) continue;
            scratch->vertex_stamp[v] = seg;
            memcpy(&scratch->points[3 * (size_t)n_points], &mesh->vertices[3 * (size_t)v],
                   3 * sizeof(double));
            n_points++;
        }
    tseg_hull hull;
    tseg_status rc = tseg_hull_build(n_points, scratch->points, &hull, NULL);
    if (rc == TSEG_NOMEM) return rc;
    if (rc != TSEG_OK) {
        *out_failed = 1;
        *out_convexity = NAN;
        return TSEG_OK;
    }
    if (!hull_holds_points(&hull, n_points, scratch->points, 1e-5 * radius)) {
        tseg_hull_free(&hull);
        *out_failed = 1;
        *out_convexity = NAN;
        return TSEG_OK;
    }
    int32_t n_samples = max_samples > 0 && n > max_samples ? max_samples : n;
    double sum = 0, weight = 0;
    for (int32_t j = 0; j < n_samples; j++) {
        /* the centre of the j-th of n_samples equal runs of the face list */
        int32_t i = n_samples == n ? j : (int32_t)(((int64_t)2 * j + 1) * n / (2 * n_samples));
        int32_t f = faces[i];
        double centroid[3] = {0, 0, 0};
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 3; k++)
                centroid[k] += mesh->vertices[3 * (size_t)mesh->faces[3 * (size_t)f + (size_t)c] +
                                              (size_t)k] / 3.0;
        sum += face_areas[f] * tseg_hull_depth(&hull, centroid);
        weight += face_areas[f];
    }
    tseg_hull_free(&hull);
    *out_convexity = weight > 0 && radius > 0 ? sum / weight / radius : NAN;
    return TSEG_OK;
}

tseg_status tseg_eval_properties_compute(const tseg_eval_mesh *eval_mesh, const tseg_mesh *mesh,
                                         const int32_t *face_ids,
                                         const tseg_eval_properties_params *params,
                                         tseg_eval_properties *out_props, tseg_error *err)
{
    if (!eval_mesh || !mesh || !face_ids || !out_props)
        return tseg_error_set(err, TSEG_INVAL, "tseg_eval_properties_compute: NULL argument");
    memset(out_props, 0, sizeof *out_props);
    if (mesh->n_faces != eval_mesh->n_faces || mesh->n_vertices != eval_mesh->n_vertices)
        return tseg_error_set(err, TSEG_INVAL, "properties: the mesh (%d faces) is not the "
                              "evaluation mesh (%d faces)", (int)mesh->n_faces,
                              (int)eval_mesh->n_faces);
    tseg_eval_properties_params defaults;
    if (!params) {
        tseg_eval_properties_params_init(&defaults);
        params = &defaults;
    }
    const tseg_eval_mesh *em = eval_mesh;
    int32_t nf = em->n_faces, m = 0;
    tseg_status rc = TSEG_NOMEM;
    int32_t *ids = tseg_malloc_array((size_t)nf, sizeof *ids);
    int32_t *start = NULL, *grouped = NULL, *cursor = NULL;
    hull_scratch scratch = {NULL, NULL};
    tseg_eval_properties *p = out_props;
    if (!ids || tseg_eval_compact_ids(face_ids, nf, ids, &m) != TSEG_OK) goto done;
    p->n_segments = m;
    p->segment_area = tseg_calloc((size_t)m, sizeof(double));
    p->area_fraction = tseg_malloc_array((size_t)m, sizeof(double));
    p->convexity = tseg_malloc_array((size_t)m, sizeof(double));
    start = tseg_calloc((size_t)m + 1, sizeof *start);
    cursor = tseg_malloc_array((size_t)m, sizeof *cursor);
    grouped = tseg_malloc_array((size_t)nf, sizeof *grouped);
    scratch.vertex_stamp = tseg_malloc_array((size_t)mesh->n_vertices, sizeof(int32_t));
    scratch.points = tseg_malloc_array((size_t)mesh->n_vertices * 3, sizeof(double));
    if (!p->segment_area || !p->area_fraction || !p->convexity || !start || !cursor ||
        !grouped || !scratch.vertex_stamp || !scratch.points)
        goto done;
    /* faces grouped by segment, ascending within a segment (counting sort) */
    for (int32_t f = 0; f < nf; f++) {
        start[ids[f] + 1]++;
        p->segment_area[ids[f]] += em->face_areas[f];
    }
    for (int32_t s = 0; s < m; s++)
        start[s + 1] += start[s];
    memcpy(cursor, start, (size_t)m * sizeof *cursor);
    for (int32_t f = 0; f < nf; f++)
        grouped[cursor[ids[f]]++] = f;
    double mean_area = em->total_area / m;
    for (int32_t s = 0; s < m; s++) {
        p->area_fraction[s] = em->total_area > 0 ? p->segment_area[s] / em->total_area : NAN;
        p->segment_area[s] = mean_area > 0 ? p->segment_area[s] / mean_area : NAN;
    }
    for (int32_t v = 0; v < mesh->n_vertices; v++)
        scratch.vertex_stamp[v] = -1;
    for (int32_t s = 0; s < m; s++) {
        int failed = 0;
        rc = segment_convexity(mesh, em->face_areas, &grouped[start[s]], start[s + 1] - start[s],
                               s, params->max_convexity_samples, em->average_radius, &scratch,
                               &p->convexity[s], &failed);
        if (rc != TSEG_OK) goto done;
        p->n_hull_failures += failed;
    }
    rc = compute_cuts(em, ids, p);
done:
    tseg_free(ids);
    tseg_free(start);
    tseg_free(cursor);
    tseg_free(grouped);
    tseg_free(scratch.vertex_stamp);
    tseg_free(scratch.points);
    if (rc != TSEG_OK) {
        tseg_eval_properties_free(out_props);
        return tseg_error_set(err, rc, "properties: out of memory");
    }
    return TSEG_OK;
}

int64_t tseg_eval_histogram(int64_t n_values, const double *values, int32_t n_bins,
                            const double *bin_edges, double *out_fractions)
{
    for (int32_t i = 0; i < n_bins; i++)
        out_fractions[i] = 0;
    int64_t n = 0;
    for (int64_t k = 0; k < n_values; k++) {
        double x = values[k];
        if (isnan(x)) continue;
        /* binary search for the last edge <= x, clamped into 0..n_bins-1 */
        int32_t lo = 0, hi = n_bins;
        while (hi - lo > 1) {
            int32_t mid = lo + (hi - lo) / 2;
            if (x >= bin_edges[mid])
                lo = mid;
            else
                hi = mid;
        }
        out_fractions[lo] += 1;
        n++;
    }
    if (n > 0)
        for (int32_t i = 0; i < n_bins; i++)
            out_fractions[i] /= (double)n;
    return n;
}
