/*
 * retrieval.c - freeing the plain retrieval data of tseg_retrieval.h (filled by index/ or a
 * caller, read by segment/).
 */
#include "tseg_retrieval.h"

#include <string.h>

void tseg_segment_set_free(tseg_segment_set *set)
{
    if (!set) return;
    tseg_free(set->descriptors);
    tseg_free(set->segment_ids);
    tseg_free(set->shape_ids);
    tseg_free(set->segmentation_ids);
    tseg_free(set->segment_index);
    tseg_free(set->label_ids);
    for (int32_t i = 0; i < set->n_labels && set->label_names; i++)
        tseg_free(set->label_names[i]);
    tseg_free(set->label_names);
    memset(set, 0, sizeof *set);
}

void tseg_retrieval_free(tseg_retrieval *retrieval)
{
    if (!retrieval) return;
    for (int32_t r = 0; retrieval->shapes && r < retrieval->n_shapes; r++) {
        tseg_retrieved_shape *s = &retrieval->shapes[r];
        tseg_free(s->name);
        tseg_free(s->category);
        tseg_free(s->segmentation_ids);
        tseg_free(s->segment_counts);
        tseg_mesh_free(&s->mesh);
        tseg_free(s->face_segment);
        tseg_free(s->segment_label);
    }
    tseg_free(retrieval->shapes);
    tseg_segment_set_free(&retrieval->segments);
    tseg_free(retrieval->label_adjacent);
    memset(retrieval, 0, sizeof *retrieval);
}

int32_t tseg_retrieval_rank(const tseg_retrieval *retrieval, int64_t shape_id)
{
    for (int32_t r = 0; r < retrieval->n_shapes; r++)
        if (retrieval->shapes[r].id == shape_id) return r;
    return -1;
}
