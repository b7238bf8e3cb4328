/*
 * Tests describe/retrieval.c: a retrieval filled by hand with heap arrays (names, categories,
 * segmentation ids, a mesh, labeled faces, a segment set with its vocabulary, the label
 * adjacency) is freed completely and left zeroed (the sanitizer build checks for leaks);
 * freeing NULL, a zeroed or partly filled retrieval is harmless; tseg_retrieval_rank.
 */
#include "check.h"
#include "tseg_mesh.h"
#include "tseg_retrieval.h"

#include <stdint.h>
#include <string.h>

static int all_zero(const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        if (b[i]) return 0;
    return 1;
}

/* n_cols columns of dims descriptors over n_labels labels (names "label<k>", one NULL). */
static void fill_segment_set(tseg_segment_set *set, int64_t n_cols, int32_t n_labels)
{
    size_t n = (size_t)n_cols;
    set->n = n_cols;
    set->dims = TSEG_DESCRIBE_DIMS;
    set->descriptors = tseg_calloc(n * TSEG_DESCRIBE_DIMS, sizeof(double));
    set->segment_ids = tseg_malloc_array(n, sizeof(int64_t));
    set->shape_ids = tseg_malloc_array(n, sizeof(int64_t));
    set->segmentation_ids = tseg_malloc_array(n, sizeof(int64_t));
    set->segment_index = tseg_malloc_array(n, sizeof(int32_t));
    set->label_ids = tseg_malloc_array(n, sizeof(int32_t));
    for (size_t c = 0; c < n; c++) {
        set->segment_ids[c] = (int64_t)c + 1;
        set->shape_ids[c] = 100 + (int64_t)(c % 3);
        set->segmentation_ids[c] = 10;
        set->segment_index[c] = (int32_t)c;
        set->label_ids[c] = (int32_t)(c % (size_t)n_labels);
    }
    set->n_labels = n_labels;
    set->label_names = tseg_calloc((size_t)n_labels, sizeof(char *));
    for (int32_t l = 0; l + 1 < n_labels; l++) { /* the last one stays NULL */
        char name[32];
        snprintf(name, sizeof name, "label%d", (int)l);
        set->label_names[l] = tseg_strdup(name);
    }
}

static void fill_retrieval(tseg_retrieval *ret)
{
    memset(ret, 0, sizeof *ret);
    ret->kind = TSEG_SEGMENTATION_LABELS;
    ret->n_shapes = 3;
    ret->shapes = tseg_calloc(3, sizeof *ret->shapes);
    const int64_t shape_ids[3] = {42, 7, 99};
    for (int32_t r = 0; r < 3; r++) {
        tseg_retrieved_shape *s = &ret->shapes[r];
        char name[32];
        snprintf(name, sizeof name, "shape%d", (int)r);
        s->id = shape_ids[r];
        s->name = tseg_strdup(name);
        s->category = r == 1 ? NULL : tseg_strdup("Cup");
        s->distance = 0.1 * r;
        s->n_segmentations = r + 1;
        s->segmentation_ids = tseg_malloc_array((size_t)(r + 1), sizeof(int64_t));
        s->segment_counts = tseg_malloc_array((size_t)(r + 1), sizeof(int32_t));
        for (int32_t k = 0; k <= r; k++) {
            s->segmentation_ids[k] = 10 * r + k;
            s->segment_counts[k] = 2 + k;
        }
    }
    /* shape 0 with a mesh and its labeled faces (shapes 1 and 2 have none: mesh.n_faces 0) */
    tseg_retrieved_shape *s = &ret->shapes[0];
    CHECK_EQ(tseg_shape_sphere(2, &s->mesh), TSEG_OK);
    s->label_segmentation_id = 11;
    s->n_label_segments = 2;
    s->face_segment = tseg_malloc_array((size_t)s->mesh.n_faces, sizeof(int32_t));
    for (int32_t f = 0; f < s->mesh.n_faces; f++) s->face_segment[f] = f % 2;
    s->segment_label = tseg_malloc_array(2, sizeof(int32_t));
    s->segment_label[0] = 0;
    s->segment_label[1] = -1;
    fill_segment_set(&ret->segments, 7, 3);
    ret->n_boundary_shapes = 1;
    ret->boundary_length[0] = 1.0;
    ret->spread = 0.5;
    ret->n_adjacency_labels = 3;
    ret->label_adjacent = tseg_calloc(9, 1);
    ret->label_adjacent[0] = ret->label_adjacent[4] = ret->label_adjacent[8] = 1;
}

static void test_free_filled(void)
{
    tseg_retrieval ret;
    fill_retrieval(&ret);
    CHECK(ret.shapes[0].mesh.n_faces > 0);
    tseg_retrieval_free(&ret);
    CHECK(all_zero(&ret, sizeof ret));
    /* freeing again is harmless */
    tseg_retrieval_free(&ret);
    CHECK(all_zero(&ret, sizeof ret));
    tseg_retrieval_free(NULL);
}

/* A retrieval left partly filled (as a failed tseg_index_retrieve would): shapes without
   names or meshes, a segment set whose arrays are partly NULL, no label names. */
static void test_free_partial(void)
{
    tseg_retrieval ret;
    memset(&ret, 0, sizeof ret);
    ret.n_shapes = 2;
    ret.shapes = tseg_calloc(2, sizeof *ret.shapes);
    ret.shapes[1].name = tseg_strdup("only a name");
    ret.segments.n = 4;
    ret.segments.descriptors = tseg_calloc(4 * TSEG_DESCRIBE_DIMS, sizeof(double));
    ret.segments.n_labels = 2;
    ret.segments.label_names = NULL;
    tseg_retrieval_free(&ret);
    CHECK(all_zero(&ret, sizeof ret));
    /* n_shapes without shapes */
    memset(&ret, 0, sizeof ret);
    ret.n_shapes = 5;
    tseg_retrieval_free(&ret);
    CHECK(all_zero(&ret, sizeof ret));
    /* a segment set alone, and NULL */
    tseg_segment_set set;
    memset(&set, 0, sizeof set);
    fill_segment_set(&set, 5, 2);
    tseg_segment_set_free(&set);
    CHECK(all_zero(&set, sizeof set));
    tseg_segment_set_free(&set);
    tseg_segment_set_free(NULL);
}

static void test_rank(void)
{
    tseg_retrieval ret;
    fill_retrieval(&ret);
    CHECK_EQ(tseg_retrieval_rank(&ret, 42), 0);
    CHECK_EQ(tseg_retrieval_rank(&ret, 7), 1);
    CHECK_EQ(tseg_retrieval_rank(&ret, 99), 2);
    CHECK_EQ(tseg_retrieval_rank(&ret, 5), -1);
    CHECK_EQ(tseg_retrieval_rank(&ret, 0), -1);
    /* the same id twice: its first (nearest) rank */
    ret.shapes[2].id = 7;
    CHECK_EQ(tseg_retrieval_rank(&ret, 7), 1);
    tseg_retrieval_free(&ret);
    /* empty */
    CHECK_EQ(tseg_retrieval_rank(&ret, 42), -1);
}

int main(void)
{
    RUN(test_free_filled);
    RUN(test_free_partial);
    RUN(test_rank);
    return check_report();
}
