/*
 * test_boundary.c - describe/boundary.c: edge cells and the boundary statistics of a
 * segmentation, on the dumbbell (whose neck-to-bulb cuts lie just past a concave crease) and
 * a box (every edge flat or a convex right angle), under rotation, scale and permutation.
 */
#include "check.h"
#include "tseg_describe.h"
#include "tseg_mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct fixture {
    tseg_mesh mesh;
    tseg_topology topo;
    tseg_describe_context *ctx;
} fixture;

static int fixture_init(fixture *fx)
{
    tseg_error err;
    memset(&fx->topo, 0, sizeof fx->topo);
    fx->ctx = NULL;
    if (tseg_topology_build(&fx->mesh, &fx->topo, &err) != TSEG_OK) return 0;
    tseg_describe_params params;
    tseg_describe_params_init(&params);
    return tseg_describe_context_create(&fx->mesh, &fx->topo, &params, NULL, &fx->ctx, &err) ==
           TSEG_OK;
}

static void fixture_free(fixture *fx)
{
    tseg_describe_context_destroy(fx->ctx);
    tseg_topology_free(&fx->topo);
    tseg_mesh_free(&fx->mesh);
}

static double sum(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += v[i];
    return s;
}

/* Length of the edges between different parts, over the total interior edge length. */
static double cut_fraction(const fixture *fx, const int32_t *part)
{
    double cut = 0, total = 0;
    for (int32_t f = 0; f < fx->mesh.n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = fx->topo.face_neighbors[3 * f + e];
            if (g <= f) continue;
            total += fx->topo.edge_length[3 * f + e];
            if (part[f] != part[g]) cut += fx->topo.edge_length[3 * f + e];
        }
    return total > 0 ? cut / total : 0;
}

static void test_dumbbell(void)
{
    fixture fx = {0};
    int32_t *part = NULL;
    CHECK_EQ(tseg_shape_dumbbell(3, &fx.mesh, &part), TSEG_OK);
    CHECK(fixture_init(&fx));
    if (!fx.ctx) {
        fixture_free(&fx);
        tseg_free(part);
        return;
    }
    double length[TSEG_BOUNDARY_CELLS], boundary[TSEG_BOUNDARY_CELLS];
    CHECK_EQ(tseg_describe_boundary_stats(fx.ctx, part, length, boundary), TSEG_OK);
    CHECK_NEAR(sum(length, TSEG_BOUNDARY_CELLS), 1.0, 1e-9);
    CHECK_NEAR(sum(boundary, TSEG_BOUNDARY_CELLS), cut_fraction(&fx, part), 1e-12);
    CHECK(sum(boundary, TSEG_BOUNDARY_CELLS) > 0);
    for (int c = 0; c < TSEG_BOUNDARY_CELLS; c++) {
        CHECK(length[c] >= 0 && boundary[c] >= 0);
        CHECK(boundary[c] <= length[c] + 1e-15);
    }
    /* The cuts lie on the flare, in the neck's thin and the shape's central region: their
       cells are a small part of the mesh, so the cut rate there is far above the average. */
    double rate = sum(boundary, TSEG_BOUNDARY_CELLS), best_ratio = 0;
    for (int c = 0; c < TSEG_BOUNDARY_CELLS; c++)
        if (length[c] > 0 && boundary[c] / length[c] / rate > best_ratio)
            best_ratio = boundary[c] / length[c] / rate;
    CHECK(best_ratio > 5);
    /* One segment: no boundary. */
    int32_t *one = calloc((size_t)fx.mesh.n_faces, sizeof *one);
    double b1[TSEG_BOUNDARY_CELLS], l1[TSEG_BOUNDARY_CELLS];
    CHECK_EQ(tseg_describe_boundary_stats(fx.ctx, one, l1, b1), TSEG_OK);
    CHECK_NEAR(sum(b1, TSEG_BOUNDARY_CELLS), 0.0, 0.0);
    for (int c = 0; c < TSEG_BOUNDARY_CELLS; c++) CHECK_NEAR(l1[c], length[c], 1e-15);
    /* Bad input. */
    one[7] = -1;
    CHECK_EQ(tseg_describe_boundary_stats(fx.ctx, one, l1, b1), TSEG_INVAL);
    CHECK_EQ(tseg_describe_boundary_stats(NULL, part, l1, b1), TSEG_INVAL);
    CHECK_EQ(tseg_describe_boundary_stats(fx.ctx, part, NULL, b1), TSEG_INVAL);
    CHECK_EQ(tseg_describe_edge_cell(fx.ctx, -1, 0), -1);
    CHECK_EQ(tseg_describe_edge_cell(fx.ctx, 0, 3), -1);
    free(one);

    /* Rotated, scaled, moved and renumbered: the same statistics (the cells are local,
       pose-oblivious quantities; the SDF rays are random, so up to a little noise). */
    fixture moved = {0};
    int32_t *part2 = NULL, *perm = NULL;
    CHECK_EQ(tseg_shape_dumbbell(3, &moved.mesh, &part2), TSEG_OK);
    double c = cos(1.1), s = sin(1.1);
    double R[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    double t[3] = {4, -1, 2};
    tseg_mesh_transform(&moved.mesh, R, 3.5, t);
    CHECK_EQ(tseg_mesh_permute(&moved.mesh, 99, &perm), TSEG_OK);
    CHECK(fixture_init(&moved));
    if (moved.ctx && perm) {
        int32_t *part3 = malloc(sizeof *part3 * (size_t)moved.mesh.n_faces);
        for (int32_t f = 0; f < moved.mesh.n_faces; f++) part3[f] = part2[perm[f]];
        double l2[TSEG_BOUNDARY_CELLS], b2[TSEG_BOUNDARY_CELLS];
        CHECK_EQ(tseg_describe_boundary_stats(moved.ctx, part3, l2, b2), TSEG_OK);
        double dl = 0, db = 0;
        for (int k = 0; k < TSEG_BOUNDARY_CELLS; k++) {
            dl += fabs(l2[k] - length[k]);
            db += fabs(b2[k] - boundary[k]);
        }
        CHECK(dl < 0.05);
        CHECK(db < 0.05 * rate + 1e-12);
        CHECK_NEAR(sum(b2, TSEG_BOUNDARY_CELLS), rate, 1e-9);
        free(part3);
    }
    tseg_free(perm);
    tseg_free(part2);
    fixture_free(&moved);
    tseg_free(part);
    fixture_free(&fx);
}

static void test_box_cells(void)
{
    fixture fx = {0};
    CHECK_EQ(tseg_shape_box(2, 2, 2, 4, &fx.mesh), TSEG_OK);
    CHECK(fixture_init(&fx));
    if (!fx.ctx) {
        fixture_free(&fx);
        return;
    }
    /* A box has flat edges (angle bin 2) and convex right angles (bin 0), nothing concave. */
    int n_flat = 0, n_convex = 0, n_other = 0;
    for (int32_t f = 0; f < fx.mesh.n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t cell = tseg_describe_edge_cell(fx.ctx, f, e);
            CHECK(cell >= 0 && cell < TSEG_BOUNDARY_CELLS);
            int a = cell / (TSEG_BOUNDARY_SDF_BINS * TSEG_BOUNDARY_CENTRICITY_BINS);
            if (a == 2) n_flat++;
            else if (a == 0) n_convex++;
            else n_other++;
        }
    CHECK(n_flat > 0 && n_convex > 0);
    CHECK_EQ(n_other, 0);
    fixture_free(&fx);
}

int main(void)
{
    test_dumbbell();
    test_box_cells();
    return check_report();
}
