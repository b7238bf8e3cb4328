/*
 * boundary.c - per-edge cells and the boundary statistics of human segmentations
 * (tseg_describe.h; the transfer's boundary prior: segment/retrieval.c, select_terms.c).
 *
 * The method paper (Sec. 4.2) chooses a cover of candidate segments by their reconstruction
 * energies alone; where the cuts between them run is never scored. The benchmark's humans
 * cut at edges of a recognisable kind: deep concave creases above all, and (per category)
 * at particular thicknesses and distances from the shape's centre (a neck, a table leg's
 * top). Each interior mesh edge gets a cell from three local quantities that do not depend on
 * pose, scale or numbering:
 *   a  the signed dihedral angle (topology.dihedral; positive convex) in 8 bins with edges
 *      0.5, 0.15, -0.05, -0.15, -0.3, -0.6, -1.0 rad (two convex, one flat, five concave);
 *   s  the mean of the two faces' normalized shape diameter (ctx->sdf_normalized, [0, 1]) in
 *      6 equal bins;
 *   c  the mean of the two faces' centricity over the mesh's mean centricity in 6 bins with
 *      edges 0.7, 0.85, 1.0, 1.15, 1.3.
 * cell = (a * 6 + s) * 6 + c. The statistics of one segmentation are two length histograms
 * over the cells (all edges; cut edges), each over the mesh's total interior edge length so
 * that every shape weighs the same when the retrieved shapes' statistics are pooled.
 */
#include "tseg_describe.h"

#include <math.h>
#include <string.h>

static const double angle_edges[TSEG_BOUNDARY_ANGLE_BINS - 1] = {0.5,  0.15, -0.05, -0.15,
                                                                 -0.3, -0.6, -1.0};
static const double centricity_edges[TSEG_BOUNDARY_CENTRICITY_BINS - 1] = {0.7, 0.85, 1.0,
                                                                           1.15, 1.3};

int32_t tseg_describe_edge_cell(const tseg_describe_context *ctx, int32_t face, int edge)
{
    if (!ctx || !ctx->topology || face < 0 || face >= ctx->topology->n_faces || edge < 0 ||
        edge > 2)
        return -1;
    const tseg_topology *topo = ctx->topology;
    int32_t other = topo->face_neighbors[3 * face + edge];
    if (other < 0) return -1;
    double d = topo->dihedral[3 * face + edge];
    int a = 0;
    while (a < TSEG_BOUNDARY_ANGLE_BINS - 1 && !(d > angle_edges[a])) a++;
    double sdf = 0.5 * (ctx->sdf_normalized[face] + ctx->sdf_normalized[other]);
    int s = isfinite(sdf) ? (int)(sdf * TSEG_BOUNDARY_SDF_BINS) : 0;
    if (s < 0) s = 0;
    if (s >= TSEG_BOUNDARY_SDF_BINS) s = TSEG_BOUNDARY_SDF_BINS - 1;
    double mean = ctx->mean_centricity > 0 ? ctx->mean_centricity : 1.0;
    double cen = 0.5 * (ctx->centricity[face] + ctx->centricity[other]) / mean;
    int c = 0;
    while (c < TSEG_BOUNDARY_CENTRICITY_BINS - 1 && !(cen < centricity_edges[c])) c++;
    return (int32_t)((a * TSEG_BOUNDARY_SDF_BINS + s) * TSEG_BOUNDARY_CENTRICITY_BINS + c);
}

tseg_status tseg_describe_boundary_stats(const tseg_describe_context *ctx,
                                         const int32_t *face_segment, double *out_length,
                                         double *out_boundary)
{
    if (!ctx || !ctx->topology || !face_segment || !out_length || !out_boundary)
        return TSEG_INVAL;
    const tseg_topology *topo = ctx->topology;
    int32_t n_faces = topo->n_faces;
    for (int32_t f = 0; f < n_faces; f++)
        if (face_segment[f] < 0) return TSEG_INVAL;
    memset(out_length, 0, TSEG_BOUNDARY_CELLS * sizeof *out_length);
    memset(out_boundary, 0, TSEG_BOUNDARY_CELLS * sizeof *out_boundary);
    double total = 0;
    for (int32_t f = 0; f < n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = topo->face_neighbors[3 * f + e];
            if (g <= f) continue; /* each interior edge once (and none without a neighbour) */
            int32_t cell = tseg_describe_edge_cell(ctx, f, e);
            double len = topo->edge_length[3 * f + e];
            if (cell < 0 || !(len > 0) || !isfinite(len)) continue;
            out_length[cell] += len;
            if (face_segment[f] != face_segment[g]) out_boundary[cell] += len;
            total += len;
        }
    if (total > 0)
        for (int32_t c = 0; c < TSEG_BOUNDARY_CELLS; c++) {
            out_length[c] /= total;
            out_boundary[c] /= total;
        }
    return TSEG_OK;
}
