/*
 * Tests segment/retrieval.c without any database: a retrieval filled by hand (two shapes,
 * their human segmentations and segments, boundary statistics) is moved into the transfer,
 * which keeps the columns of each shape's mode-count segmentations, sets k_q and the target
 * counts, turns the statistics into likelihood ratios and warns about what is missing; a
 * retrieval of the wrong kind or without shapes is refused.
 */
#include "check.h"
#include "segment_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Shape r (ids 11, 12) with segmentations of counts[k] segments (ids 100 r + k), every
   segment a column with a descriptor made of its indices. */
static void add_shape(tseg_retrieval *ret, int32_t r, const int32_t *counts, int32_t n_segms)
{
    tseg_retrieved_shape *s = &ret->shapes[r];
    s->id = 11 + r;
    s->name = tseg_strdup(r == 0 ? "near" : "far");
    s->distance = 0.1 * (r + 1);
    s->n_segmentations = n_segms;
    s->segmentation_ids = malloc(sizeof(int64_t) * (size_t)n_segms);
    s->segment_counts = malloc(sizeof(int32_t) * (size_t)n_segms);
    tseg_segment_set *set = &ret->segments;
    for (int32_t k = 0; k < n_segms; k++) {
        s->segmentation_ids[k] = 100 * (r + 1) + k;
        s->segment_counts[k] = counts[k];
        for (int32_t i = 0; i < counts[k]; i++) {
            int64_t c = set->n++;
            size_t d = TSEG_DESCRIBE_DIMS;
            set->descriptors = realloc(set->descriptors, sizeof(double) * d * (size_t)set->n);
            set->segment_ids = realloc(set->segment_ids, sizeof(int64_t) * (size_t)set->n);
            set->shape_ids = realloc(set->shape_ids, sizeof(int64_t) * (size_t)set->n);
            set->segmentation_ids =
                realloc(set->segmentation_ids, sizeof(int64_t) * (size_t)set->n);
            set->segment_index = realloc(set->segment_index, sizeof(int32_t) * (size_t)set->n);
            set->label_ids = realloc(set->label_ids, sizeof(int32_t) * (size_t)set->n);
            for (size_t t = 0; t < d; t++)
                set->descriptors[(size_t)c * d + t] = 1.0 + (double)((t + (size_t)c) % 7);
            set->segment_ids[c] = 1000 + c;
            set->shape_ids[c] = s->id;
            set->segmentation_ids[c] = s->segmentation_ids[k];
            set->segment_index[c] = i;
            set->label_ids[c] = -1;
        }
    }
}

static void make_retrieval(tseg_retrieval *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->kind = TSEG_SEGMENTATION_HUMAN;
    ret->n_wanted = 2;
    ret->n_considered = 3;
    ret->n_usable = 2;
    ret->n_skipped = 1;
    ret->spread = NAN;
    ret->n_shapes = 2;
    ret->shapes = calloc(2, sizeof *ret->shapes);
    ret->segments.dims = TSEG_DESCRIBE_DIMS;
    const int32_t a[3] = {3, 4, 3}, b[2] = {6, 2};
    add_shape(ret, 0, a, 3); /* mode 3: segmentations 100 and 102 */
    add_shape(ret, 1, b, 2); /* a tie of 6 and 2: the mode is the smaller, 2 */
    ret->n_boundary_shapes = 2;
    for (int32_t c = 0; c < TSEG_BOUNDARY_CELLS; c++) {
        ret->boundary_length[c] = 1.0;
        ret->boundary_cut[c] = c == 5 ? 0.5 : 0.01;
    }
}

static void test_columns_and_counts(void)
{
    tseg_mesh mesh;
    CHECK_EQ(tseg_shape_sphere(2, &mesh), TSEG_OK);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 3);
    tseg_transfer tx;
    tseg_error err;
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_OK);
    tseg_retrieval ret;
    make_retrieval(&ret);
    /* retrieve needs prepare first; the retrieval is freed either way */
    CHECK_EQ(tseg_transfer_retrieve(&tx, &ret, NULL, &err), TSEG_INVAL);
    CHECK_EQ(ret.n_shapes, 0);
    make_retrieval(&ret);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_retrieve(&tx, &ret, NULL, &err), TSEG_OK);
    CHECK(ret.shapes == NULL); /* moved into tx */
    CHECK_EQ(tx.n_retrieved, 2);
    CHECK_EQ(tx.kq[0], 3);
    CHECK_EQ(tx.kq[1], 2);
    /* columns: 3 + 3 of shape 11 (segmentations 100, 102), 2 of shape 12 (201) */
    CHECK_EQ(tx.segments.n, 8);
    for (int64_t c = 0; c < tx.segments.n; c++) {
        int64_t s = tx.segments.segmentation_ids[c];
        CHECK(s == 100 || s == 102 || s == 201);
    }
    /* ks: round(0.5 k)..round(1.5 k) for k = 3 and 2: {2, .., 5} and {1, 2, 3}, united */
    CHECK_EQ(tx.n_ks, 5);
    for (int32_t i = 0; i < tx.n_ks; i++)
        CHECK_EQ(tx.ks[i], i + 1);
    /* ratios: the cell the humans cut more often than the rest is above 1, the others below */
    CHECK(tx.boundary_ratio != NULL);
    if (tx.boundary_ratio) {
        CHECK(tx.boundary_ratio[5] > 1.0);
        CHECK(tx.boundary_ratio[0] < 1.0);
    }
    CHECK_EQ(tx.n_labels, 0);
    /* the skipped shape and the short retrieval are warnings */
    CHECK(tx.n_warnings >= 1);
    CHECK(strstr(tx.warnings[0], "skipped") != NULL);
    /* a second retrieve is refused */
    make_retrieval(&ret);
    CHECK_EQ(tseg_transfer_retrieve(&tx, &ret, NULL, &err), TSEG_INVAL);
    CHECK_EQ(ret.n_shapes, 0);
    tseg_transfer_free(&tx);
    tseg_mesh_free(&mesh);
}

static void test_refused(void)
{
    tseg_mesh mesh;
    CHECK_EQ(tseg_shape_sphere(2, &mesh), TSEG_OK);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, 3);
    tseg_transfer tx;
    tseg_error err;
    tseg_retrieval ret;
    /* labels for a segmentation transfer */
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    make_retrieval(&ret);
    ret.kind = TSEG_SEGMENTATION_LABELS;
    CHECK_EQ(tseg_transfer_retrieve(&tx, &ret, NULL, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "labeled") != NULL);
    tseg_transfer_free(&tx);
    /* nothing retrieved */
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    memset(&ret, 0, sizeof ret);
    ret.kind = TSEG_SEGMENTATION_HUMAN;
    ret.n_considered = 4;
    CHECK_EQ(tseg_transfer_retrieve(&tx, &ret, NULL, &err), TSEG_NOTFOUND);
    tseg_transfer_free(&tx);
    /* the boundary prior without statistics: off, with a warning */
    CHECK_EQ(tseg_transfer_init(&tx, &mesh, &params, &err), TSEG_OK);
    CHECK_EQ(tseg_transfer_prepare(&tx, NULL, &err), TSEG_OK);
    make_retrieval(&ret);
    ret.n_boundary_shapes = 0;
    memset(ret.boundary_cut, 0, sizeof ret.boundary_cut);
    CHECK_EQ(tseg_transfer_retrieve(&tx, &ret, NULL, &err), TSEG_OK);
    CHECK(tx.boundary_ratio == NULL);
    int found = 0;
    for (int32_t w = 0; w < tx.n_warnings; w++)
        found |= strstr(tx.warnings[w], "boundary") != NULL;
    CHECK(found);
    tseg_transfer_free(&tx);
    tseg_mesh_free(&mesh);
}

int main(void)
{
    RUN(test_columns_and_counts);
    RUN(test_refused);
    return check_report();
}
