/*
 * Tests segment/label_terms.c: the segment adjacency on meshes made in code (a box's sides,
 * slabs, one segment, none), and on a labeling run of the fixture the pair costs (Eq. 7's
 * nonadjacent penalty, the relational term's appended pairs and their bounds), the label
 * counts and the unary costs.
 */
#include "transfer_fixture.h"

/* The side of an axis-aligned box centred at 0 that face f lies on: 2 axis + (positive). */
static int32_t box_side(const tseg_mesh *m, int32_t f)
{
    double c[3] = {0, 0, 0};
    for (int e = 0; e < 3; e++)
        for (int k = 0; k < 3; k++)
            c[k] += m->vertices[3 * (size_t)m->faces[3 * f + e] + (size_t)k];
    int best = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(c[k]) > fabs(c[best])) best = k;
    return 2 * best + (c[best] > 0);
}

static void test_adjacency_box(void)
{
    tseg_mesh box;
    tseg_topology topo;
    tseg_error err;
    CHECK_EQ(tseg_shape_box(2, 2, 2, 3, &box), TSEG_OK);
    CHECK_EQ(tseg_topology_build(&box, &topo, &err), TSEG_OK);
    int32_t nf = box.n_faces;
    int32_t *seg = malloc(sizeof(int32_t) * (size_t)nf);
    /* the six sides: every pair of sides but the opposite ones, 12 pairs */
    for (int32_t f = 0; f < nf; f++) seg[f] = box_side(&box, f);
    int32_t *edges = NULL, n_edges = -1;
    CHECK_EQ(tseg_segment_adjacency(&topo, seg, 6, &edges, &n_edges), TSEG_OK);
    const int32_t want[24] = {0, 2, 0, 3, 0, 4, 0, 5, 1, 2, 1, 3, 1, 4, 1, 5,
                              2, 4, 2, 5, 3, 4, 3, 5};
    CHECK_EQ(n_edges, 12);
    if (edges && n_edges == 12) CHECK(!memcmp(edges, want, sizeof want));
    tseg_free(edges);
    /* the sides renumbered in reverse: the same pairs mapped, still a < b and sorted */
    for (int32_t f = 0; f < nf; f++) seg[f] = 5 - seg[f];
    CHECK_EQ(tseg_segment_adjacency(&topo, seg, 6, &edges, &n_edges), TSEG_OK);
    CHECK_EQ(n_edges, 12);
    int32_t n_bad = 0;
    for (int32_t t = 0; edges && t < n_edges; t++) {
        int32_t a = edges[2 * t], b = edges[2 * t + 1];
        n_bad += !(a < b) || a / 2 == b / 2;
        if (t > 0)
            n_bad += !(edges[2 * t - 2] < a || (edges[2 * t - 2] == a && edges[2 * t - 1] < b));
    }
    CHECK_EQ(n_bad, 0);
    tseg_free(edges);
    /* three slabs along x: 0-1 and 1-2 touch, 0-2 do not */
    double *cen = malloc(sizeof(double) * 3 * (size_t)nf);
    tseg_mesh_face_centroids(&box, cen);
    for (int32_t f = 0; f < nf; f++)
        seg[f] = cen[3 * f] < -1.0 / 3 ? 0 : cen[3 * f] > 1.0 / 3 ? 2 : 1;
    CHECK_EQ(tseg_segment_adjacency(&topo, seg, 3, &edges, &n_edges), TSEG_OK);
    const int32_t want_slabs[4] = {0, 1, 1, 2};
    CHECK_EQ(n_edges, 2);
    if (edges && n_edges == 2) CHECK(!memcmp(edges, want_slabs, sizeof want_slabs));
    tseg_free(edges);
    /* one segment: no pairs; an unused id changes nothing */
    for (int32_t f = 0; f < nf; f++) seg[f] = 0;
    CHECK_EQ(tseg_segment_adjacency(&topo, seg, 1, &edges, &n_edges), TSEG_OK);
    CHECK_EQ(n_edges, 0);
    tseg_free(edges);
    CHECK_EQ(tseg_segment_adjacency(&topo, seg, 4, &edges, &n_edges), TSEG_OK);
    CHECK_EQ(n_edges, 0);
    tseg_free(edges);
    /* no segments at all: nothing, and no array */
    edges = (int32_t *)seg;
    n_edges = 7;
    CHECK_EQ(tseg_segment_adjacency(&topo, seg, 0, &edges, &n_edges), TSEG_OK);
    CHECK(edges == NULL);
    CHECK_EQ(n_edges, 0);
    free(cen);
    free(seg);
    tseg_topology_free(&topo);
    tseg_mesh_free(&box);
}

/* compat [L*L] as labeling.c builds it from the retrieval's label adjacency. */
static void compatibility(const tseg_transfer *tx, uint8_t *compat)
{
    int32_t L = tx->n_labels, ng = tx->retrieval.n_adjacency_labels;
    for (int32_t a = 0; a < L; a++)
        for (int32_t b = 0; b < L; b++) {
            int32_t ga = tx->label_global[a], gb = tx->label_global[b];
            uint8_t c = a == b;
            if (!c && ga < ng && gb < ng)
                c = tx->retrieval.label_adjacent[(size_t)ga * (size_t)ng + (size_t)gb] ||
                    tx->retrieval.label_adjacent[(size_t)gb * (size_t)ng + (size_t)ga];
            compat[(size_t)a * (size_t)L + (size_t)b] = c;
        }
}

static int32_t label_named(const tseg_transfer *tx, const char *name)
{
    for (int32_t l = 0; l < tx->n_labels; l++)
        if (!strcmp(tx->label_names[l], name)) return l;
    return -1;
}

/*
 * Pair costs and label counts on a labeling run of a new cross (every retrieved shape one
 * of the database's 4 nearest, all retrieved vocabularies pooled: labels that never touch
 * exist, e.g. "arm" and "bulb").
 */
static void test_pair_costs_and_counts(void)
{
    figure fig;
    make_figure(0, 8642, &fig);
    tseg_transfer_params params;
    labeling_params(&params, 31);
    params.category_retrieval = 0; /* a cross, a jack and a dumbbell vocabulary */
    params.n_retrieve = 9;
    tseg_transfer tx;
    tseg_error err;
    tseg_status rc = run_transfer(&tx, &fig.mesh, &params, 1);
    CHECK_EQ(rc, TSEG_OK);
    if (rc != TSEG_OK) goto out;
    int32_t L = tx.n_labels, S = tx.n_segments;
    size_t per = (size_t)L * (size_t)L;
    CHECK(L >= 5); /* body arm core spike bulb neck */
    CHECK(tx.column_relation != NULL);
    uint8_t *compat = malloc(per);
    compatibility(&tx, compat);
    int32_t n_never = 0;
    for (size_t pq = 0; pq < per; pq++) n_never += !compat[pq];
    CHECK(n_never > 0);
    int32_t *adj = NULL, n_adj = 0;
    CHECK_EQ(tseg_segment_adjacency(&tx.topology, tx.face_segment, S, &adj, &n_adj), TSEG_OK);
    CHECK(n_adj >= 1);
    fprintf(stderr, "cross: %d segments, %d adjacent pairs, %d labels\n", (int)S, (int)n_adj,
            (int)L);
    const tseg_label_params *lp = &tx.params.label;
    /* 1. without the relational term: the adjacent pairs alone, nonadjacent_penalty exactly
          where the labels never touch */
    tx.params.label.relation_weight = 0;
    /* tseg_ allocated: the pair costs grow it with tseg_realloc_array */
    int32_t *edges = tseg_malloc_array(2 * (size_t)(n_adj > 0 ? n_adj : 1), sizeof(int32_t));
    memcpy(edges, adj, sizeof(int32_t) * 2 * (size_t)n_adj);
    int32_t n_edges = n_adj;
    double *cost = NULL;
    CHECK_EQ(tseg_tx_label_pair_costs(&tx, compat, &edges, &n_edges, &cost, &err), TSEG_OK);
    CHECK_EQ(n_edges, n_adj);
    int32_t n_wrong = 0;
    for (int32_t t = 0; cost && t < n_edges; t++)
        for (size_t pq = 0; pq < per; pq++) {
            int diag = pq % ((size_t)L + 1) == 0;
            double want = !diag && !compat[pq] ? lp->nonadjacent_penalty : 0.0;
            n_wrong += cost[(size_t)t * per + pq] != want;
        }
    CHECK_EQ(n_wrong, 0);
    tseg_free(cost);
    /* 2. with it (and S >= relation_min_segments): every other pair appended once, after the
          adjacent ones; costs finite, non-negative, the relational part within
          [0, relation_weight / (S - 1)] */
    tx.params.label.relation_weight = params.label.relation_weight;
    tx.params.label.relation_min_segments = S;
    CHECK(S >= 3);
    n_edges = n_adj;
    CHECK_EQ(tseg_tx_label_pair_costs(&tx, compat, &edges, &n_edges, &cost, &err), TSEG_OK);
    CHECK_EQ(n_edges, S * (S - 1) / 2);
    CHECK(!memcmp(edges, adj, sizeof(int32_t) * 2 * (size_t)n_adj));
    uint8_t *seen = calloc((size_t)S * (size_t)S, 1);
    n_wrong = 0;
    for (int32_t t = 0; t < n_edges; t++) {
        int32_t i = edges[2 * t], j = edges[2 * t + 1];
        n_wrong += !(i >= 0 && i < j && j < S) || seen[(size_t)i * (size_t)S + (size_t)j]++;
    }
    CHECK_EQ(n_wrong, 0);
    double w = lp->relation_weight / (S - 1), rel_max = 0;
    int32_t n_bad = 0, n_positive = 0;
    for (int32_t t = 0; cost && t < n_edges; t++)
        for (size_t pq = 0; pq < per; pq++) {
            double c = cost[(size_t)t * per + pq];
            int diag = pq % ((size_t)L + 1) == 0;
            double base = t < n_adj && !diag && !compat[pq] ? lp->nonadjacent_penalty : 0.0;
            n_bad += !isfinite(c) || !(c >= 0) || !(c - base >= -1e-12) || !(c - base <= w + 1e-12);
            n_positive += c - base > 0;
            rel_max = fmax(rel_max, c - base);
        }
    CHECK_EQ(n_bad, 0);
    CHECK(n_positive > 0);
    fprintf(stderr, "relational costs up to %.4f (bound %.4f)\n", rel_max, w);
    tseg_free(cost);
    /* 3. fewer segments than relation_min_segments: the adjacent pairs only */
    tx.params.label.relation_min_segments = S + 1;
    n_edges = n_adj;
    memcpy(edges, adj, sizeof(int32_t) * 2 * (size_t)n_adj);
    CHECK_EQ(tseg_tx_label_pair_costs(&tx, compat, &edges, &n_edges, &cost, &err), TSEG_OK);
    CHECK_EQ(n_edges, n_adj);
    tseg_free(cost);
    tx.params.label.relation_min_segments = params.label.relation_min_segments;
    /* label counts: the most components of each label in one retrieved shape, recounted */
    double *count = calloc((size_t)L, sizeof(double));
    double *recount = calloc((size_t)L, sizeof(double));
    CHECK_EQ(tseg_tx_label_counts(&tx, count), TSEG_OK);
    for (int32_t r = 0; r < tx.n_retrieved; r++) {
        double *here = calloc((size_t)L, sizeof(double));
        for (int64_t c = 0; c < tx.segments.n; c++)
            if (tx.segments.shape_ids[c] == tx.retrieval.shapes[r].id && tx.column_labels[c] >= 0)
                here[tx.column_labels[c]] += 1;
        for (int32_t l = 0; l < L; l++) recount[l] = fmax(recount[l], here[l]);
        free(here);
    }
    CHECK(!memcmp(count, recount, sizeof(double) * (size_t)L));
    /* every local label is some column's: at least 1; and sum_l U_l bounds each shape's
       number of components (its kq) */
    double sum = 0;
    int32_t kq_max = 0, n_zero = 0;
    for (int32_t l = 0; l < L; l++) {
        sum += count[l];
        n_zero += !(count[l] >= 1);
    }
    for (int32_t r = 0; r < tx.n_retrieved; r++) kq_max = tx.kq[r] > kq_max ? tx.kq[r] : kq_max;
    CHECK_EQ(n_zero, 0);
    CHECK(sum >= kq_max);
    /* the dumbbells' two bulbs are two components of one label */
    int32_t bulb = label_named(&tx, "bulb");
    CHECK(bulb >= 0);
    if (bulb >= 0) CHECK_EQ(count[bulb], 2);
    CHECK(label_named(&tx, "arm") >= 0);
    free(count);
    free(recount);
    /* unary costs: Eq. 7 blended with the votes, finite and non-negative; every segment has a
       label below TSEG_LABEL_OTHER_COST */
    double *unary = malloc(sizeof(double) * (size_t)S * (size_t)L);
    tseg_tx_reporter sr;
    tseg_tx_reporter_init(&sr, &tx, NULL);
    CHECK_EQ(tseg_tx_label_unary(&tx, &sr, unary, &err), TSEG_OK);
    n_bad = 0;
    for (int32_t i = 0; i < S; i++) {
        double lowest = INFINITY;
        for (int32_t l = 0; l < L; l++) {
            double u = unary[(size_t)i * (size_t)L + (size_t)l];
            n_bad += !isfinite(u) || !(u >= 0);
            lowest = fmin(lowest, u);
        }
        n_bad += !(lowest < TSEG_LABEL_OTHER_COST);
    }
    CHECK_EQ(n_bad, 0);
    free(unary);
    free(seen);
    tseg_free(edges);
    free(compat);
    tseg_free(adj);
out:
    tseg_transfer_free(&tx);
    free_figure(&fig);
}

int main(void)
{
    RUN(test_adjacency_box);
    build_database("test_label_terms.db");
    RUN(test_pair_costs_and_counts);
    fixture_close();
    return check_report();
}
