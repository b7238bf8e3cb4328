/*
 * Tests segment/patches.c: every face gets a patch, patches are connected and never span two
 * components, the count is near the target, the patch graph is symmetric and matches the
 * face adjacency, boundaries follow the creases (box sides, dumbbell necks, star arms), and
 * the result is deterministic given the seed.
 */
#include "check.h"
#include "tseg_oversegment.h"

#include <stdlib.h>
#include <string.h>

/* Build mesh + topology or fail the test. */
static int make_topology(const tseg_mesh *m, tseg_topology *t)
{
    tseg_error err;
    tseg_status rc = tseg_topology_build(m, t, &err);
    CHECK_EQ(rc, TSEG_OK);
    if (rc != TSEG_OK) fprintf(stderr, "topology: %s\n", err.msg);
    return rc == TSEG_OK;
}

/* Structural invariants every patch decomposition must satisfy. */
static void check_invariants(const tseg_mesh *m, const tseg_topology *t, const tseg_patches *p)
{
    CHECK_EQ(p->n_faces, m->n_faces);
    CHECK(p->n_patches >= 1);
    int32_t np = p->n_patches;
    int32_t *count = calloc((size_t)np, sizeof *count);
    int bad = 0;
    for (int32_t f = 0; f < m->n_faces; f++) {
        if (p->face_patch[f] < 0 || p->face_patch[f] >= np) {
            bad++;
            continue;
        }
        count[p->face_patch[f]]++;
    }
    CHECK_EQ(bad, 0);
    int empty = 0;
    for (int32_t i = 0; i < np; i++) empty += count[i] == 0;
    CHECK_EQ(empty, 0);

    /* Connected: BFS inside each patch reaches all of its faces. */
    int32_t *seen = calloc((size_t)m->n_faces, sizeof *seen);
    int32_t *stack = malloc((size_t)m->n_faces * sizeof *stack);
    int32_t *visits = calloc((size_t)np, sizeof *visits);
    int disconnected = 0;
    for (int32_t s = 0; s < m->n_faces; s++) {
        int32_t l = p->face_patch[s];
        if (seen[s] || visits[l]) {
            if (!seen[s]) disconnected++;
            continue;
        }
        visits[l] = 1;
        int32_t top = 0;
        stack[top++] = s;
        seen[s] = 1;
        while (top > 0) {
            int32_t f = stack[--top];
            for (int e = 0; e < 3; e++) {
                int32_t g = t->face_neighbors[3 * f + e];
                if (g >= 0 && !seen[g] && p->face_patch[g] == l) {
                    seen[g] = 1;
                    stack[top++] = g;
                }
            }
        }
    }
    CHECK_EQ(disconnected, 0);

    /* One component per patch. */
    int32_t *comp_of = malloc((size_t)np * sizeof *comp_of);
    for (int32_t i = 0; i < np; i++) comp_of[i] = -1;
    int mixed = 0;
    for (int32_t f = 0; f < m->n_faces; f++) {
        int32_t l = p->face_patch[f];
        if (comp_of[l] < 0) comp_of[l] = t->face_component[f];
        else if (comp_of[l] != t->face_component[f]) mixed++;
    }
    CHECK_EQ(mixed, 0);

    /* Areas are in units of the mean face area: they sum to the face count (each face's area
       is on a 2^-24 grid, so the sum may be off by up to half a grid step per face). */
    double sum = 0;
    int nonpos = 0;
    for (int32_t i = 0; i < np; i++) {
        sum += p->patch_area[i];
        nonpos += !(p->patch_area[i] > 0);
    }
    CHECK_EQ(nonpos, 0);
    CHECK_NEAR(sum, (double)m->n_faces, 0.5 * m->n_faces / 16777216.0 + 1e-9 * sum);

    /* Patch graph: sorted rows, no self loops, symmetric with equal weights, positive. */
    int asym = 0, unsorted = 0, selfloop = 0, nonpos_w = 0;
    for (int32_t a = 0; a < np; a++) {
        for (int32_t k = p->adj_start[a]; k < p->adj_start[a + 1]; k++) {
            int32_t b = p->adj[k];
            if (b == a) selfloop++;
            if (k > p->adj_start[a] && p->adj[k - 1] >= b) unsorted++;
            if (!(p->adj_weight[k] > 0) || !(p->adj_length[k] > 0)) nonpos_w++;
            int found = 0;
            for (int32_t q = p->adj_start[b]; q < p->adj_start[b + 1]; q++)
                if (p->adj[q] == a && p->adj_weight[q] == p->adj_weight[k] &&
                    p->adj_length[q] == p->adj_length[k])
                    found = 1;
            if (!found) asym++;
        }
    }
    CHECK_EQ(asym, 0);
    CHECK_EQ(unsorted, 0);
    CHECK_EQ(selfloop, 0);
    CHECK_EQ(nonpos_w, 0);
    /* Every pair of adjacent faces in different patches is an edge of the patch graph. */
    int missing = 0;
    for (int32_t f = 0; f < m->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = t->face_neighbors[3 * f + e];
            if (g < 0) continue;
            int32_t a = p->face_patch[f], b = p->face_patch[g];
            if (a == b) continue;
            int found = 0;
            for (int32_t k = p->adj_start[a]; k < p->adj_start[a + 1]; k++) found |= p->adj[k] == b;
            if (!found) missing++;
        }
    CHECK_EQ(missing, 0);
    free(count);
    free(seen);
    free(stack);
    free(visits);
    free(comp_of);
}

/*
 * Area-weighted purity of the patches against a ground-truth face labelling (labels
 * 0..n_labels-1): each patch votes for its majority label; the fraction of the area whose
 * label equals its patch's vote.
 */
static double purity(const tseg_mesh *m, const tseg_patches *p, const int32_t *gt, int n_labels)
{
    double *areas = malloc((size_t)m->n_faces * sizeof *areas);
    tseg_mesh_face_areas(m, areas);
    double *acc = calloc((size_t)p->n_patches * (size_t)n_labels, sizeof *acc);
    double total = 0;
    for (int32_t f = 0; f < m->n_faces; f++) {
        acc[(size_t)p->face_patch[f] * (size_t)n_labels + (size_t)gt[f]] += areas[f];
        total += areas[f];
    }
    double good = 0;
    for (int32_t i = 0; i < p->n_patches; i++) {
        double best = 0;
        for (int l = 0; l < n_labels; l++)
            if (acc[(size_t)i * (size_t)n_labels + (size_t)l] > best)
                best = acc[(size_t)i * (size_t)n_labels + (size_t)l];
        good += best;
    }
    free(areas);
    free(acc);
    return good / total;
}

static void test_dumbbell(void)
{
    tseg_mesh m;
    int32_t *part = NULL;
    CHECK_EQ(tseg_shape_dumbbell(4, &m, &part), TSEG_OK);
    tseg_topology t;
    if (!make_topology(&m, &t)) return;
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    tseg_patches p;
    tseg_error err;
    tseg_status rc = tseg_patches_compute(&m, &t, &pp, NULL, &p, &err);
    CHECK_EQ(rc, TSEG_OK);
    if (rc == TSEG_OK) {
        check_invariants(&m, &t, &p);
        CHECK(p.n_patches >= 30 && p.n_patches <= 70);
        /* The concave band of the flare is 1 < |x| < 1.5 (strongest at 1); the shape's
           part map puts the boundary at 1.5, the crease labelling at 1.1. */
        double pur_shape = purity(&m, &p, part, 3);
        for (int32_t f = 0; f < m.n_faces; f++) {
            double cx = 0;
            for (int e = 0; e < 3; e++) cx += m.vertices[3 * (size_t)m.faces[3 * f + e]] / 3.0;
            part[f] = cx < -1.1 ? 0 : (cx > 1.1 ? 2 : 1);
        }
        double pur = purity(&m, &p, part, 3);
        fprintf(stderr, "   dumbbell: purity against the shape's part map %.4f\n", pur_shape);
        CHECK(pur_shape > 0.85);
        fprintf(stderr, "   dumbbell: %d faces, %d patches, purity %.4f\n", (int)m.n_faces,
                (int)p.n_patches, pur);
        CHECK(pur > 0.97);
    }
    tseg_patches_free(&p);
    tseg_topology_free(&t);
    tseg_free(part);
    tseg_mesh_free(&m);
}

static void test_star(void)
{
    const double dirs[12] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0};
    const double lens[4] = {1.5, 1.5, 1.5, 1.5};
    tseg_mesh m;
    int32_t *arm = NULL;
    /* arm_threshold at the concave crease of r = 1 + 1.5 cos^8 (see test_randcuts.c) */
    CHECK_EQ(tseg_shape_star(4, 4, dirs, lens, 8.0, 0.055, &m, &arm), TSEG_OK);
    for (int32_t f = 0; f < m.n_faces; f++) arm[f] += 1; /* body = 0 */
    tseg_topology t;
    if (!make_topology(&m, &t)) return;
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    tseg_patches p;
    tseg_error err;
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p, &err), TSEG_OK);
    check_invariants(&m, &t, &p);
    double pur = purity(&m, &p, arm, 5);
    fprintf(stderr, "   star: %d faces, %d patches, purity %.4f\n", (int)m.n_faces,
            (int)p.n_patches, pur);
    CHECK(pur > 0.95);
    tseg_patches_free(&p);
    tseg_topology_free(&t);
    tseg_free(arm);
    tseg_mesh_free(&m);
}

/* Box sides are separated by 90-degree convex creases: patches stay on one side. */
static void test_box_creases(void)
{
    tseg_mesh m;
    CHECK_EQ(tseg_shape_box(2, 1.5, 1, 8, &m), TSEG_OK);
    tseg_topology t;
    if (!make_topology(&m, &t)) return;
    double *normals = malloc((size_t)m.n_faces * 3 * sizeof *normals);
    int32_t *side = malloc((size_t)m.n_faces * sizeof *side);
    tseg_mesh_face_normals(&m, normals);
    for (int32_t f = 0; f < m.n_faces; f++) {
        int axis = 0;
        for (int a = 1; a < 3; a++)
            if (fabs(normals[3 * f + a]) > fabs(normals[3 * f + axis])) axis = a;
        side[f] = 2 * axis + (normals[3 * f + axis] > 0);
    }
    /*
     * The box is symmetric, so the Fiedler vectors of its sides are degenerate and which split
     * the normalized cut finds depends on the seeded start vector and matching order: over
     * seeds 1-8 the 6-patch purity ranged 0.83-1.00 both before and after the canonical face
     * order (mean 0.967 / 0.947). Asserted: every seed keeps the patches mostly on one side
     * and the mean over the seeds is high; 20 patches are always pure.
     */
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    int targets[2] = {6, 20};
    for (int i = 0; i < 2; i++) {
        double sum = 0, worst = 1;
        int n_seeds = targets[i] == 6 ? 8 : 1;
        for (int seed = 1; seed <= n_seeds; seed++) {
            pp.target_patches = targets[i];
            pp.seed = (uint64_t)seed;
            tseg_patches p;
            tseg_error err;
            CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p, &err), TSEG_OK);
            check_invariants(&m, &t, &p);
            double pur = purity(&m, &p, side, 6);
            sum += pur;
            if (pur < worst) worst = pur;
            if (targets[i] == 6) CHECK_EQ(p.n_patches, 6);
            tseg_patches_free(&p);
        }
        fprintf(stderr, "   box target %d: mean purity %.4f over %d seeds, worst %.4f\n",
                targets[i], sum / n_seeds, n_seeds, worst);
        CHECK(worst > 0.8);
        CHECK(sum / n_seeds > (targets[i] == 6 ? 0.93 : 0.99));
    }
    free(normals);
    free(side);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

/* Concatenate two meshes into one with two components. */
static void concat(const tseg_mesh *a, const tseg_mesh *b, tseg_mesh *out)
{
    out->n_vertices = a->n_vertices + b->n_vertices;
    out->n_faces = a->n_faces + b->n_faces;
    out->vertices = tseg_malloc_array((size_t)out->n_vertices * 3, sizeof(double));
    out->faces = tseg_malloc_array((size_t)out->n_faces * 3, sizeof(int32_t));
    memcpy(out->vertices, a->vertices, (size_t)a->n_vertices * 3 * sizeof(double));
    memcpy(out->vertices + 3 * (size_t)a->n_vertices, b->vertices,
           (size_t)b->n_vertices * 3 * sizeof(double));
    memcpy(out->faces, a->faces, (size_t)a->n_faces * 3 * sizeof(int32_t));
    for (int32_t i = 0; i < 3 * b->n_faces; i++)
        out->faces[3 * (size_t)a->n_faces + (size_t)i] = b->faces[i] + a->n_vertices;
}

static void test_components(void)
{
    tseg_mesh a, b, m;
    CHECK_EQ(tseg_shape_sphere(3, &a), TSEG_OK);
    CHECK_EQ(tseg_shape_box(1, 1, 1, 4, &b), TSEG_OK);
    /* The box touches the sphere (shared position, no shared edge): still two components. */
    const double shift[3] = {1.5, 0, 0};
    tseg_mesh_transform(&b, NULL, 1.0, shift);
    concat(&a, &b, &m);
    tseg_topology t;
    if (!make_topology(&m, &t)) return;
    CHECK_EQ(t.n_components, 2);
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    pp.target_patches = 12;
    tseg_patches p;
    tseg_error err;
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p, &err), TSEG_OK);
    check_invariants(&m, &t, &p);
    CHECK(p.n_patches >= 8 && p.n_patches <= 16);
    tseg_patches_free(&p);
    /* Target below the component count: one patch per component. */
    pp.target_patches = 1;
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p, &err), TSEG_OK);
    check_invariants(&m, &t, &p);
    CHECK_EQ(p.n_patches, 2);
    tseg_patches_free(&p);
    tseg_topology_free(&t);
    tseg_mesh_free(&a);
    tseg_mesh_free(&b);
    tseg_mesh_free(&m);
}

static void test_determinism_and_levels(void)
{
    tseg_mesh m;
    CHECK_EQ(tseg_shape_dumbbell(3, &m, NULL), TSEG_OK);
    tseg_topology t;
    if (!make_topology(&m, &t)) return;
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    pp.seed = 77;
    tseg_patches p1, p2, p3;
    tseg_error err;
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p1, &err), TSEG_OK);
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p2, &err), TSEG_OK);
    CHECK_EQ(p1.n_patches, p2.n_patches);
    CHECK(memcmp(p1.face_patch, p2.face_patch, (size_t)m.n_faces * sizeof(int32_t)) == 0);
    CHECK_EQ(p1.adj_start[p1.n_patches], p2.adj_start[p2.n_patches]);
    CHECK(memcmp(p1.adj_weight, p2.adj_weight,
                 (size_t)p1.adj_start[p1.n_patches] * sizeof(double)) == 0);
    /* No coarsening at all: same invariants on the full dual graph. */
    pp.decimate_faces = 0;
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p3, &err), TSEG_OK);
    check_invariants(&m, &t, &p3);
    CHECK(p3.n_patches >= 30 && p3.n_patches <= 70);
    tseg_patches_free(&p1);
    tseg_patches_free(&p2);
    tseg_patches_free(&p3);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

static void test_bad_input(void)
{
    tseg_mesh m;
    CHECK_EQ(tseg_shape_sphere(1, &m), TSEG_OK);
    tseg_topology t;
    if (!make_topology(&m, &t)) return;
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    tseg_patches p;
    tseg_error err;
    pp.target_patches = 0;
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "target_patches") != NULL);
    tseg_patch_params_init(&pp);
    t.n_faces--;
    CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p, &err), TSEG_INVAL);
    t.n_faces++;
    tseg_patches_free(&p);
    tseg_patches_free(NULL);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

/* Fail every allocation in turn: clean TSEG_NOMEM, nothing returned. */
static void test_alloc_failures(void)
{
    tseg_mesh m;
    CHECK_EQ(tseg_shape_sphere(2, &m), TSEG_OK);
    tseg_topology t;
    if (!make_topology(&m, &t)) return;
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    pp.target_patches = 8;
    pp.decimate_faces = 64;
    tseg_patches p;
    tseg_error err;
    tseg_alloc_fail_after(-1);
    int wrong = 0;
    long n_ok = 0;
    for (long i = 0; i < 5000; i++) {
        tseg_alloc_fail_after(i);
        tseg_status rc = tseg_patches_compute(&m, &t, &pp, NULL, &p, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK) {
            n_ok = i;
            tseg_patches_free(&p);
            break;
        }
        if (rc != TSEG_NOMEM || p.face_patch != NULL) wrong++;
    }
    CHECK_EQ(wrong, 0);
    CHECK(n_ok > 10);
    tseg_topology_free(&t);
    tseg_mesh_free(&m);
}

/* Same partition up to renaming (a bijection between the ids)? */
static int same_partition(int32_t n, const int32_t *a, const int32_t *b, int32_t k)
{
    int32_t *ab = malloc(sizeof(int32_t) * (size_t)k), *ba = malloc(sizeof(int32_t) * (size_t)k);
    for (int32_t i = 0; i < k; i++) ab[i] = ba[i] = -1;
    int same = 1;
    for (int32_t f = 0; f < n && same; f++) {
        if (ab[a[f]] < 0 && ba[b[f]] < 0) {
            ab[a[f]] = b[f];
            ba[b[f]] = a[f];
        } else if (ab[a[f]] != b[f] || ba[b[f]] != a[f]) {
            same = 0;
        }
    }
    free(ab);
    free(ba);
    return same;
}

/*
 * Invariance: the same (asymmetric) star with its vertices and faces permuted, and rotated,
 * scaled and moved, gets exactly the same patches up to renaming (canonical face order and
 * the grid of the graph inputs, patches.c).
 */
static void test_invariance(void)
{
    const double dirs[12] = {1, 0, 0, -0.8, 0.6, 0, 0, 1, 0.3, 0.2, -1, 0};
    const double lens[4] = {1.3, 1.5, 1.7, 1.9};
    tseg_mesh base;
    int32_t *arm = NULL;
    CHECK_EQ(tseg_shape_star(4, 4, dirs, lens, 8.0, 0.055, &base, &arm), TSEG_OK);
    tseg_free(arm);
    tseg_patch_params pp;
    tseg_patch_params_init(&pp);
    tseg_patches ref;
    tseg_error err;
    tseg_topology t;
    if (!make_topology(&base, &t)) return;
    CHECK_EQ(tseg_patches_compute(&base, &t, &pp, NULL, &ref, &err), TSEG_OK);
    {
        /* A caller-supplied canonical order gives the same patches; a non-permutation is
           refused. */
        int32_t *order = malloc(sizeof(int32_t) * (size_t)base.n_faces);
        CHECK_EQ(tseg_mesh_canonical_order(&base, &t, order, NULL, &err), TSEG_OK);
        tseg_patch_params given = pp;
        given.face_order = order;
        tseg_patches p2;
        CHECK_EQ(tseg_patches_compute(&base, &t, &given, NULL, &p2, &err), TSEG_OK);
        CHECK_EQ(p2.n_patches, ref.n_patches);
        int same = 1;
        for (int32_t f = 0; f < base.n_faces; f++) same &= p2.face_patch[f] == ref.face_patch[f];
        CHECK(same);
        tseg_patches_free(&p2);
        order[1] = order[0];
        CHECK_EQ(tseg_patches_compute(&base, &t, &given, NULL, &p2, &err), TSEG_INVAL);
        free(order);
    }
    tseg_topology_free(&t);
    for (int variant = 0; variant < 3; variant++) {
        tseg_mesh m;
        CHECK_EQ(tseg_mesh_copy(&base, &m), TSEG_OK);
        int32_t *perm = NULL;
        if (variant == 0 || variant == 2) CHECK_EQ(tseg_mesh_permute(&m, 77, &perm), TSEG_OK);
        if (variant >= 1) {
            double c = cos(0.7), sn = sin(0.7);
            const double R[9] = {c, 0, sn, 0, 1, 0, -sn, 0, c}, tr[3] = {3, -1, 2};
            tseg_mesh_transform(&m, R, 3.7, tr);
        }
        if (!make_topology(&m, &t)) return;
        tseg_patches p;
        CHECK_EQ(tseg_patches_compute(&m, &t, &pp, NULL, &p, &err), TSEG_OK);
        int32_t *back = malloc(sizeof(int32_t) * (size_t)m.n_faces);
        for (int32_t j = 0; j < m.n_faces; j++) back[perm ? perm[j] : j] = p.face_patch[j];
        CHECK_EQ(p.n_patches, ref.n_patches);
        int same = p.n_patches == ref.n_patches &&
                   same_partition(m.n_faces, ref.face_patch, back, ref.n_patches);
        fprintf(stderr, "   invariance variant %d (%s): %s\n", variant,
                variant == 0 ? "permuted" : variant == 1 ? "rotated+scaled" : "both",
                same ? "identical" : "DIFFERENT");
        CHECK(same);
        free(back);
        tseg_free(perm);
        tseg_patches_free(&p);
        tseg_topology_free(&t);
        tseg_mesh_free(&m);
    }
    tseg_patches_free(&ref);
    tseg_mesh_free(&base);
}

int main(void)
{
    RUN(test_dumbbell);
    RUN(test_star);
    RUN(test_box_creases);
    RUN(test_invariance);
    RUN(test_components);
    RUN(test_determinism_and_levels);
    RUN(test_bad_input);
    RUN(test_alloc_failures);
    return check_report();
}
