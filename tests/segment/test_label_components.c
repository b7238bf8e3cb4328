/*
 * Tests segment/label_components.c: X for labeling on the fixture (the columns are the
 * connected label components of the retrieved shapes, recounted here by a flood fill, with
 * their labels, position values, relation distances and registration clouds), and
 * tseg_tx_part_distances on meshes made in code.
 */
#include "transfer_fixture.h"

/* The kept label components of retrieved shape s (labeled, at least frac of the surface),
   by a flood fill over face adjacency; out_labels [return value] their label ids in order of
   their first face. */
static int32_t count_components(const tseg_retrieved_shape *s, double frac, int32_t *out_labels)
{
    tseg_topology topo;
    tseg_error err;
    int32_t nf = s->mesh.n_faces, n_kept = 0;
    if (tseg_topology_build(&s->mesh, &topo, &err) != TSEG_OK) return -1;
    double *area = malloc(sizeof(double) * (size_t)nf), total = 0;
    int32_t *comp = malloc(sizeof(int32_t) * (size_t)nf);
    int32_t *stack = malloc(sizeof(int32_t) * (size_t)nf);
    tseg_mesh_face_areas(&s->mesh, area);
    for (int32_t f = 0; f < nf; f++) {
        total += area[f];
        comp[f] = -1;
    }
    for (int32_t f0 = 0; f0 < nf; f0++) {
        if (comp[f0] >= 0) continue;
        int32_t seg = s->face_segment[f0], top = 0;
        double a = 0;
        comp[f0] = 1;
        stack[top++] = f0;
        while (top > 0) {
            int32_t f = stack[--top];
            a += area[f];
            for (int e = 0; e < 3; e++) {
                int32_t g = topo.face_neighbors[3 * (size_t)f + (size_t)e];
                if (g >= 0 && comp[g] < 0 && s->face_segment[g] == seg) {
                    comp[g] = 1;
                    stack[top++] = g;
                }
            }
        }
        int32_t label = seg >= 0 && seg < s->n_label_segments ? s->segment_label[seg] : -1;
        if (label >= 0 && a >= frac * total * (1 + 1e-12)) out_labels[n_kept++] = label;
    }
    free(area);
    free(comp);
    free(stack);
    tseg_topology_free(&topo);
    return n_kept;
}

/*
 * The retrieve stage of a labeling on a new cross (all three categories retrieved): each
 * column is one of the components a flood fill finds, of its shape, with its label (a label
 * of the retrieved vocabulary, the local label mapping back to it), kq[r] their number (at
 * least 1), position values in (0, 10) and >= 0, relation distances 0 on the diagonal,
 * positive and nearly symmetric within a shape, NAN across shapes; one registration cloud per
 * shape with valid labels. With a larger min_component_fraction fewer components, kq >= 1.
 */
static void test_components(void)
{
    figure fig;
    make_figure(0, 3141, &fig);
    const double fractions[2] = {-1, 0.2}; /* -1: the labeling default */
    for (int run = 0; run < 2; run++) {
        tseg_transfer_params params;
        labeling_params(&params, 37);
        params.category_retrieval = 0;
        params.n_retrieve = run == 0 ? 9 : 4;
        if (fractions[run] >= 0) params.min_component_fraction = fractions[run];
        double frac = params.min_component_fraction;
        CHECK(params.label.relation_weight > 0 && params.label.spatial_refine > 0);
        tseg_transfer tx;
        tseg_error err;
        CHECK_EQ(tseg_transfer_init(&tx, &fig.mesh, &params, &err), TSEG_OK);
        CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
        tseg_status rc = fixture_retrieve(&tx, store, nn, 0, NULL, &err);
        CHECK_EQ(rc, TSEG_OK);
        if (rc != TSEG_OK) {
            tseg_transfer_free(&tx);
            continue;
        }
        const tseg_segment_set *set = &tx.segments;
        size_t n = (size_t)set->n;
        CHECK(n > 0);
        CHECK_EQ(set->dims, TSEG_DESCRIBE_DIMS);
        int32_t n_bad = 0;
        for (size_t k = 0; k < n * TSEG_DESCRIBE_DIMS; k++) n_bad += !isfinite(set->descriptors[k]);
        CHECK_EQ(n_bad, 0);
        /* columns: shape by shape in rank order, each shape's the components recounted */
        size_t c = 0;
        for (int32_t r = 0; r < tx.n_retrieved; r++) {
            const tseg_retrieved_shape *s = &tx.retrieval.shapes[r];
            int32_t *labels = malloc(sizeof(int32_t) * (size_t)s->mesh.n_faces);
            int32_t m = count_components(s, frac, labels);
            CHECK(m >= 0);
            CHECK_EQ(tx.kq[r], m > 0 ? m : 1);
            int32_t here = 0;
            for (; c < n && set->shape_ids[c] == s->id; c++, here++) {
                if (here >= m) continue;
                n_bad += set->label_ids[c] != labels[here];
                n_bad += set->segment_index[c] != here;
                n_bad += set->segmentation_ids[c] != s->label_segmentation_id;
                n_bad += set->segment_ids[c] != 0;
            }
            CHECK_EQ(here, m);
            CHECK_EQ(n_bad, 0);
            free(labels);
        }
        CHECK_EQ(c, n); /* no column of another shape */
        /* labels: of the vocabulary, the local ones mapping back to it */
        for (size_t k = 0; k < n; k++) {
            int32_t g = set->label_ids[k], l = tx.column_labels[k];
            n_bad += g < 0 || g >= set->n_labels || l < 0 || l >= tx.n_labels;
            if (l >= 0 && l < tx.n_labels) {
                n_bad += tx.label_global[l] != g;
                n_bad += g >= 0 && g < set->n_labels &&
                         strcmp(tx.label_names[l], set->label_names[g]) != 0;
            }
        }
        CHECK_EQ(n_bad, 0);
        /* position values */
        CHECK(tx.column_position != NULL);
        for (size_t k = 0; tx.column_position && k < n; k++) {
            n_bad += !(tx.column_position[2 * k] > 0 && tx.column_position[2 * k] < 10);
            n_bad += !(tx.column_position[2 * k + 1] >= 0);
        }
        CHECK_EQ(n_bad, 0);
        /* relation distances */
        CHECK(tx.column_relation != NULL);
        int32_t n_pairs = 0;
        for (size_t a = 0; tx.column_relation && a < n; a++)
            for (size_t b = 0; b < n; b++) {
                double d = tx.column_relation[a * n + b], e = tx.column_relation[b * n + a];
                if (set->shape_ids[a] != set->shape_ids[b]) {
                    n_bad += !isnan(d);
                } else if (a == b) {
                    n_bad += d != 0;
                } else {
                    n_bad += !(d > 0.05 && d < 10);
                    n_bad += !(fabs(d - e) < 0.1 * (d + e));
                    n_pairs++;
                }
            }
        CHECK_EQ(n_bad, 0);
        CHECK(run == 1 || n_pairs > 0);
        /* registration clouds */
        CHECK(tx.spatial != NULL && tx.n_spatial == tx.n_retrieved);
        for (int32_t r = 0; tx.spatial && r < tx.n_spatial; r++) {
            CHECK(tx.spatial[r].n > 100 && tx.spatial[r].n <= TSEG_SPATIAL_REFERENCE_POINTS);
            for (int32_t i = 0; i < tx.spatial[r].n; i++)
                n_bad += tx.spatial[r].labels[i] < 0 || tx.spatial[r].labels[i] >= set->n_labels;
        }
        CHECK_EQ(n_bad, 0);
        fprintf(stderr, "min_component_fraction %g: %d columns from %d shapes\n", frac, (int)n,
                (int)tx.n_retrieved);
        tseg_transfer_free(&tx);
    }
    free_figure(&fig);
}

/* Mesh a followed by mesh b shifted by dx along x (two connected components). */
static void concat_meshes(const tseg_mesh *a, const tseg_mesh *b, double dx, tseg_mesh *out)
{
    memset(out, 0, sizeof *out);
    out->n_vertices = a->n_vertices + b->n_vertices;
    out->n_faces = a->n_faces + b->n_faces;
    out->vertices = tseg_malloc_array((size_t)out->n_vertices * 3, sizeof(double));
    out->faces = tseg_malloc_array((size_t)out->n_faces * 3, sizeof(int32_t));
    memcpy(out->vertices, a->vertices, sizeof(double) * 3 * (size_t)a->n_vertices);
    for (int32_t v = 0; v < b->n_vertices; v++)
        for (int k = 0; k < 3; k++)
            out->vertices[3 * (size_t)(a->n_vertices + v) + (size_t)k] =
                b->vertices[3 * (size_t)v + (size_t)k] + (k == 0 ? dx : 0.0);
    memcpy(out->faces, a->faces, sizeof(int32_t) * 3 * (size_t)a->n_faces);
    for (int32_t t = 0; t < 3 * b->n_faces; t++)
        out->faces[3 * (size_t)a->n_faces + (size_t)t] = b->faces[t] + a->n_vertices;
}

/*
 * tseg_tx_part_distances on a cylinder of height 8 cut into four slabs along its axis: 0 on
 * the diagonal, symmetric within a tolerance, growing with the slabs' separation (at least
 * the axial distance), over the mean centricity given; 1e3 across the components of two
 * cylinders; entries past n in a row untouched.
 */
static void test_part_distances(void)
{
    tseg_mesh cyl, two;
    tseg_topology topo;
    tseg_error err;
    CHECK_EQ(tseg_shape_cylinder(0.5, 8.0, 24, 32, &cyl), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&cyl, &topo, &err), TSEG_OK);
    int32_t nf = cyl.n_faces;
    double *area = malloc(sizeof(double) * (size_t)nf);
    double *cen = malloc(sizeof(double) * 3 * (size_t)nf);
    int32_t *part = malloc(sizeof(int32_t) * (size_t)nf);
    tseg_mesh_face_areas(&cyl, area);
    tseg_mesh_face_centroids(&cyl, cen);
    for (int32_t f = 0; f < nf; f++) {
        int32_t p = (int32_t)floor((cen[3 * f + 2] + 4.0) / 2.0);
        part[f] = p < 0 ? 0 : p > 3 ? 3 : p;
    }
    int32_t *start = NULL, *faces = NULL;
    CHECK_EQ(tseg_tx_group_faces(4, nf, part, &start, &faces), TSEG_OK);
    enum { STRIDE = 6 };
    double d[4 * STRIDE], d2[4 * STRIDE];
    for (int t = 0; t < 4 * STRIDE; t++) d[t] = d2[t] = -7;
    CHECK_EQ(tseg_tx_part_distances(&cyl, &topo, area, 1.0, start, faces, 4, d, STRIDE, &err),
             TSEG_OK);
    CHECK_EQ(tseg_tx_part_distances(&cyl, &topo, area, 2.0, start, faces, 4, d2, STRIDE, &err),
             TSEG_OK);
    int32_t n_bad = 0;
    for (int a = 0; a < 4; a++) {
        n_bad += d[a * STRIDE + a] != 0;
        for (int b = 4; b < STRIDE; b++) n_bad += d[a * STRIDE + b] != -7;
        for (int b = 0; b < 4; b++) {
            double x = d[a * STRIDE + b], y = d[b * STRIDE + a];
            n_bad += !isfinite(x) || !(x >= 0);
            n_bad += fabs(x - y) > 0.05 * (x + y);
            n_bad += fabs(d2[a * STRIDE + b] - 0.5 * x) > 1e-12 * (1 + x);
            /* at least the slabs' axial gap, less than it plus half the circumference and
               the cap's radius */
            double gap = 2.0 * abs(a - b) - (a != b ? 1.0 : 0.0);
            n_bad += a != b && !(x >= gap && x <= 2.0 * abs(a - b) + 0.5 * 3.1416 + 1.0);
        }
    }
    CHECK_EQ(n_bad, 0);
    fprintf(stderr, "cylinder slabs: d01 %.3f d02 %.3f d03 %.3f d12 %.3f\n", d[1], d[2], d[3],
            d[STRIDE + 2]);
    CHECK(d[1] < d[2] && d[2] < d[3]);
    CHECK(d[STRIDE + 2] < d[STRIDE + 3]);
    tseg_free(start);
    tseg_free(faces);
    /* two cylinders side by side, one part each */
    concat_meshes(&cyl, &cyl, 3.0, &two);
    tseg_topology topo2;
    CHECK_EQ(tseg_topology_build(&two, &topo2, &err), TSEG_OK);
    double *area2 = malloc(sizeof(double) * (size_t)two.n_faces);
    tseg_mesh_face_areas(&two, area2);
    int32_t *part2 = malloc(sizeof(int32_t) * (size_t)two.n_faces);
    for (int32_t f = 0; f < two.n_faces; f++) part2[f] = f >= nf;
    CHECK_EQ(tseg_tx_group_faces(2, two.n_faces, part2, &start, &faces), TSEG_OK);
    double e[4];
    CHECK_EQ(tseg_tx_part_distances(&two, &topo2, area2, 1.0, start, faces, 2, e, 2, &err),
             TSEG_OK);
    CHECK(e[0] == 0 && e[3] == 0);
    CHECK(e[1] == 1e3 && e[2] == 1e3);
    tseg_free(start);
    tseg_free(faces);
    free(area2);
    free(part2);
    tseg_topology_free(&topo2);
    tseg_mesh_free(&two);
    free(area);
    free(cen);
    free(part);
    tseg_topology_free(&topo);
    tseg_mesh_free(&cyl);
}

int main(void)
{
    RUN(test_part_distances);
    build_database("test_label_components.db");
    RUN(test_components);
    fixture_close();
    return check_report();
}
