/* Tests eval/properties.c on meshes made in code whose properties are known: a cube split in
   two halves and in three slabs (areas, cut lengths, convexity 0 of convex parts), a dumbbell
   whole and in its three parts (a non-convex segment scores higher), scale invariance,
   sparse ids, sampling, and the histogram's binning. */
#include "check.h"
#include "tseg_eval.h"
#include "tseg_mesh.h"

#include <string.h>

/* Segment ids of a box's faces by the centroid's z against the given cut heights. */
static int32_t *slabs_by_z(const tseg_mesh *m, int n_cuts, const double *cuts, int32_t id_step)
{
    int32_t *ids = tseg_malloc_array((size_t)m->n_faces, sizeof *ids);
    double *c = tseg_malloc_array((size_t)m->n_faces * 3, sizeof *c);
    tseg_mesh_face_centroids(m, c);
    for (int32_t f = 0; f < m->n_faces; f++) {
        int32_t s = 0;
        for (int k = 0; k < n_cuts; k++)
            s += c[3 * f + 2] > cuts[k];
        ids[f] = s * id_step;
    }
    tseg_free(c);
    return ids;
}

static void props_of(const tseg_mesh *m, const int32_t *ids, tseg_eval_properties *out)
{
    tseg_eval_mesh *em = NULL;
    tseg_error err;
    CHECK_EQ(tseg_eval_mesh_create(m, &em, &err), TSEG_OK);
    CHECK_EQ(tseg_eval_properties_compute(em, m, ids, NULL, out, &err), TSEG_OK);
    tseg_eval_mesh_destroy(em);
}

static void test_cube_halves(void)
{
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(1, 1, 1, 4, &box), TSEG_OK);
    double cut = 0.0;
    int32_t *ids = slabs_by_z(&box, 1, &cut, 1);
    tseg_eval_properties p;
    props_of(&box, ids, &p);
    CHECK_EQ(p.n_segments, 2);
    for (int s = 0; s < 2; s++) {
        CHECK_NEAR(p.segment_area[s], 1.0, 1e-12);  /* equal halves: the mean area */
        CHECK_NEAR(p.area_fraction[s], 0.5, 1e-12);
        CHECK_NEAR(p.convexity[s], 0.0, 1e-9);      /* an open half-box lies on its hull */
    }
    CHECK_EQ(p.n_cuts, 1);
    CHECK_NEAR(p.cut_length_raw[0], 4.0, 1e-12); /* the square ring around the middle */
    CHECK_NEAR(p.cut_length[0], 1.0, 1e-12);
    CHECK_EQ(p.cut_segments[0], 0);
    CHECK_EQ(p.cut_segments[1], 1);
    CHECK_EQ(p.n_hull_failures, 0);
    tseg_eval_properties_free(&p);
    tseg_eval_properties_free(&p); /* idempotent */
    tseg_free(ids);
    tseg_mesh_free(&box);
}

static void test_cube_slabs_sparse_ids(void)
{
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(1, 1, 1, 6, &box), TSEG_OK);
    double cuts[2] = {-1.0 / 6.0, 1.0 / 6.0};
    int32_t *ids = slabs_by_z(&box, 2, cuts, 1000); /* ids 0, 1000, 2000 */
    tseg_eval_properties p;
    props_of(&box, ids, &p);
    CHECK_EQ(p.n_segments, 3);
    /* areas 1 + 4/3, 4/3, 1 + 4/3 of a mean of 2 */
    CHECK_NEAR(p.segment_area[0], 7.0 / 6.0, 1e-9);
    CHECK_NEAR(p.segment_area[1], 4.0 / 6.0, 1e-9);
    CHECK_NEAR(p.segment_area[2], 7.0 / 6.0, 1e-9);
    CHECK_NEAR(p.area_fraction[1], 4.0 / 18.0, 1e-9);
    CHECK_EQ(p.n_cuts, 2); /* slabs 0-1 and 1-2; 0 and 2 do not touch */
    CHECK_NEAR(p.cut_length_raw[0], 4.0, 1e-12);
    CHECK_NEAR(p.cut_length_raw[1], 4.0, 1e-12);
    CHECK_NEAR(p.cut_length[0], 1.0, 1e-12);
    CHECK_EQ(p.cut_segments[2], 1);
    CHECK_EQ(p.cut_segments[3], 2);
    for (int s = 0; s < 3; s++)
        CHECK_NEAR(p.convexity[s], 0.0, 1e-9); /* the middle ring too: on its hull */
    tseg_eval_properties_free(&p);
    tseg_free(ids);
    tseg_mesh_free(&box);
}

static void test_unequal_cuts(void)
{
    /* a 1 x 1 x 3 box split by x (one cut: a 1 x 3 rectangle loop), then with the part above
       z = 0.75 made a third segment: three cuts of unequal length */
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(1, 1, 3, 4, &box), TSEG_OK);
    double *c = tseg_malloc_array((size_t)box.n_faces * 3, sizeof *c);
    tseg_mesh_face_centroids(&box, c);
    int32_t *ids = tseg_malloc_array((size_t)box.n_faces, sizeof *ids);
    for (int32_t f = 0; f < box.n_faces; f++)
        ids[f] = c[3 * f + 0] > 0 ? 1 : 0;
    tseg_eval_properties p;
    props_of(&box, ids, &p);
    CHECK_EQ(p.n_cuts, 1);
    CHECK_NEAR(p.cut_length_raw[0], 2 * (1 + 3), 1e-12);
    tseg_eval_properties_free(&p);
    for (int32_t f = 0; f < box.n_faces; f++)
        ids[f] = c[3 * f + 2] > 0.75 ? 2 : (c[3 * f + 0] > 0 ? 1 : 0);
    props_of(&box, ids, &p);
    /* cuts: 0-1 (x = 0 below z = 0.75: 2 * 2.25 + 1 = 5.5), 0-2 and 1-2 (half rings: 2 each) */
    CHECK_EQ(p.n_cuts, 3);
    CHECK_NEAR(p.cut_length_raw[0], 5.5, 1e-12);
    CHECK_NEAR(p.cut_length_raw[1], 2.0, 1e-12);
    CHECK_NEAR(p.cut_length_raw[2], 2.0, 1e-12);
    double mean = 9.5 / 3.0;
    CHECK_NEAR(p.cut_length[0], 5.5 / mean, 1e-12);
    CHECK_NEAR(p.cut_length[1], 2.0 / mean, 1e-12);
    tseg_eval_properties_free(&p);
    tseg_free(ids);
    tseg_free(c);
    tseg_mesh_free(&box);
}

static void test_dumbbell_convexity(void)
{
    tseg_mesh m = {0};
    int32_t *part = NULL;
    CHECK_EQ(tseg_shape_dumbbell(4, &m, &part), TSEG_OK);
    int32_t *one = tseg_calloc((size_t)m.n_faces, sizeof *one);
    tseg_eval_properties whole, parts;
    props_of(&m, one, &whole);
    props_of(&m, part, &parts);
    CHECK_EQ(whole.n_segments, 1);
    CHECK_EQ(whole.n_cuts, 0);
    CHECK_NEAR(whole.segment_area[0], 1.0, 1e-12);
    CHECK_EQ(parts.n_segments, 3);
    CHECK_EQ(parts.n_cuts, 2);
    /* the neck lies far inside the hull of the two bulbs */
    CHECK(whole.convexity[0] > 0.05);
    double worst_part = 0;
    for (int s = 0; s < 3; s++) {
        CHECK(parts.convexity[s] >= 0);
        if (parts.convexity[s] > worst_part) worst_part = parts.convexity[s];
    }
    CHECK(whole.convexity[0] > 3 * worst_part);
    /* the two necks' cuts are mirror images: equal lengths, normalized 1 */
    CHECK_NEAR(parts.cut_length[0], 1.0, 1e-6);
    CHECK_NEAR(parts.cut_length[1], 1.0, 1e-6);

    /* scale invariance: x3 leaves every normalized property, triples raw cut lengths */
    tseg_mesh big = {0};
    CHECK_EQ(tseg_mesh_copy(&m, &big), TSEG_OK);
    tseg_mesh_transform(&big, NULL, 3.0, NULL);
    tseg_eval_properties scaled;
    props_of(&big, part, &scaled);
    for (int s = 0; s < 3; s++) {
        CHECK_NEAR(scaled.convexity[s], parts.convexity[s], 1e-9);
        CHECK_NEAR(scaled.segment_area[s], parts.segment_area[s], 1e-9);
    }
    CHECK_NEAR(scaled.cut_length_raw[0], 3 * parts.cut_length_raw[0], 1e-9);

    /* sampling every face vs the default cap agree closely */
    tseg_eval_mesh *em = NULL;
    CHECK_EQ(tseg_eval_mesh_create(&m, &em, NULL), TSEG_OK);
    tseg_eval_properties_params pp;
    tseg_eval_properties_params_init(&pp);
    CHECK_EQ(pp.max_convexity_samples, 1024);
    pp.max_convexity_samples = 0;
    tseg_eval_properties exact;
    CHECK_EQ(tseg_eval_properties_compute(em, &m, one, &pp, &exact, NULL), TSEG_OK);
    pp.max_convexity_samples = 200;
    tseg_eval_properties sampled;
    CHECK_EQ(tseg_eval_properties_compute(em, &m, one, &pp, &sampled, NULL), TSEG_OK);
    CHECK(m.n_faces > 200);
    CHECK_NEAR(sampled.convexity[0], exact.convexity[0], 0.1 * exact.convexity[0]);
    CHECK_NEAR(exact.convexity[0], whole.convexity[0], 0.05 * exact.convexity[0]);

    /* a sphere is convex: every face is a hull facet */
    tseg_mesh sphere = {0};
    CHECK_EQ(tseg_shape_sphere(3, &sphere), TSEG_OK);
    int32_t *zero = tseg_calloc((size_t)sphere.n_faces, sizeof *zero);
    tseg_eval_properties sp;
    props_of(&sphere, zero, &sp);
    CHECK_NEAR(sp.convexity[0], 0.0, 1e-9);

    /* a mesh that is not the evaluation mesh is refused */
    tseg_error err;
    tseg_error_clear(&err);
    tseg_eval_properties bad;
    CHECK_EQ(tseg_eval_properties_compute(em, &sphere, zero, NULL, &bad, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "not the evaluation mesh") != NULL);

    tseg_eval_properties_free(&sp);
    tseg_eval_properties_free(&exact);
    tseg_eval_properties_free(&sampled);
    tseg_eval_properties_free(&scaled);
    tseg_eval_properties_free(&whole);
    tseg_eval_properties_free(&parts);
    tseg_eval_mesh_destroy(em);
    tseg_free(zero);
    tseg_free(one);
    tseg_free(part);
    tseg_mesh_free(&sphere);
    tseg_mesh_free(&big);
    tseg_mesh_free(&m);
}

static void test_histogram(void)
{
    double edges[4] = {0, 1, 2, 3};
    double values[8] = {-5, 0, 0.5, 1, 2.5, 3, 99, NAN};
    double frac[3];
    CHECK_EQ(tseg_eval_histogram(8, values, 3, edges, frac), 7);
    CHECK_NEAR(frac[0], 3.0 / 7.0, 1e-12); /* -5 (clamped), 0, 0.5 */
    CHECK_NEAR(frac[1], 1.0 / 7.0, 1e-12); /* 1 */
    CHECK_NEAR(frac[2], 3.0 / 7.0, 1e-12); /* 2.5, 3 and 99 (clamped) */
    double none[1] = {NAN};
    CHECK_EQ(tseg_eval_histogram(1, none, 3, edges, frac), 0);
    CHECK_NEAR(frac[0] + frac[1] + frac[2], 0.0, 0);
}

int main(void)
{
    RUN(test_cube_halves);
    RUN(test_cube_slabs_sparse_ids);
    RUN(test_unequal_cuts);
    RUN(test_dumbbell_convexity);
    RUN(test_histogram);
    return check_report();
}
