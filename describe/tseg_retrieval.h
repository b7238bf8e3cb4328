/*
 * tseg_retrieval.h - the retrieved shapes as the transfer consumes them: plain data that
 * index/ (tseg_index_retrieve) or any other caller fills, so that segment/ needs no database.
 *
 * A retrieval holds the top-n database shapes of a query by signature distance (method paper
 * Sec. 3: "the shapes ranked in top 10"), the segments of one segmentation kind of those
 * shapes with their 79-D descriptors (the columns of X in Eq. 1), the pooled boundary
 * statistics of their human segmentations (describe/boundary.c), and, for labeling, their
 * meshes with per-face labels and the label adjacency of the database (Eq. 7's W_ij^pq).
 *
 * Invariants: shapes are ordered nearest first; every column of `segments` belongs to one of
 * the shapes; label ids are indices into segments.label_names (0..segments.n_labels-1) and
 * into the label_adjacent matrix (n_adjacency_labels <= segments.n_labels is allowed: labels
 * past it have no recorded adjacency).
 *
 * Ownership: everything reachable from a tseg_retrieval is owned by it; free it with
 * tseg_retrieval_free.
 */
#ifndef TSEG_RETRIEVAL_H
#define TSEG_RETRIEVAL_H

#include "tseg_core.h"
#include "tseg_describe.h"
#include "tseg_mesh.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum tseg_segmentation_kind {
    TSEG_SEGMENTATION_HUMAN = 1, /* a benchmark annotator's .seg file */
    TSEG_SEGMENTATION_LABELS = 2 /* a labels file: one segment per semantic label */
} tseg_segmentation_kind;

/*
 * A set of database segments with their descriptors: the columns of X in Eq. 1. Owned
 * arrays; free with tseg_segment_set_free.
 */
typedef struct tseg_segment_set {
    int64_t n;
    int32_t dims;              /* 79 */
    double *descriptors;       /* [n*dims] */
    int64_t *segment_ids;      /* [n] store row id (0 for segments not stored as rows) */
    int64_t *shape_ids;        /* [n] */
    int64_t *segmentation_ids; /* [n] */
    int32_t *segment_index;    /* [n] id of the segment inside its segmentation */
    int32_t *label_ids;        /* [n] label vocabulary id, -1 when unlabeled */
    /* Label vocabulary of the set: label_names[label_id] (owned). */
    int32_t n_labels;
    char **label_names;
} tseg_segment_set;

void tseg_segment_set_free(tseg_segment_set *set);

/* One retrieved shape. */
typedef struct tseg_retrieved_shape {
    int64_t id;
    char *name;      /* owned */
    char *category;  /* owned; NULL when the shape has none */
    double distance; /* signature distance to the query */
    /* The shape's segmentations of the retrieval's kind, ordered by id. */
    int32_t n_segmentations;
    int64_t *segmentation_ids; /* [n_segmentations] */
    int32_t *segment_counts;   /* [n_segmentations] */
    /*
     * Labeling only (tseg_retrieval_request.with_meshes): the mesh and its labeled
     * segmentation, face_segment [mesh.n_faces] segment ids 0..n_label_segments-1 and
     * segment_label [n_label_segments] their label ids (-1 unlabeled). mesh.n_faces == 0 and
     * both NULL when not loaded or the shape has no labels.
     */
    tseg_mesh mesh;
    int64_t label_segmentation_id;
    int32_t n_label_segments;
    int32_t *face_segment;
    int32_t *segment_label;
} tseg_retrieved_shape;

typedef struct tseg_retrieval {
    tseg_segmentation_kind kind;
    int32_t n_shapes;
    tseg_retrieved_shape *shapes; /* [n_shapes] nearest first */
    int64_t exclude_shape_id;     /* left out with its twins (leave-one-out; 0 = none) */
    int32_t n_wanted;             /* the number of shapes asked for */
    int32_t n_considered;         /* shapes the nearest-neighbour query returned */
    int32_t n_usable;             /* of those scanned, shapes with a segmentation of the kind
                                     (at most n_wanted; with a category filter more than
                                     n_shapes) */
    int32_t n_skipped;            /* of those scanned, shapes without one */
    int32_t n_twins;              /* of those scanned, stored twins of the excluded shape (the
                                     same mesh), left out with it */
    /* The signature distance that the given quantile of stored shapes stay within from their
       own nearest neighbour (NAN when unknown): a query farther from its nearest shape is
       not explained by the database. */
    double spread_quantile;
    double spread;
    /* Every segment of the shapes' segmentations of the kind (order: shapes, then
       segmentation id, then segment index), with the store's label vocabulary. */
    tseg_segment_set segments;
    /* Boundary statistics of the shapes' human segmentations, pooled
       (tseg_store_load_boundary_stats): per cell the interior edge length and the cut
       length; n_boundary_shapes shapes had any (0: both zero). */
    int32_t n_boundary_shapes;
    double boundary_length[TSEG_BOUNDARY_CELLS];
    double boundary_cut[TSEG_BOUNDARY_CELLS];
    /* Labeling only: label_adjacent [n_adjacency_labels^2] is 1 where some database shape
       other than exclude_shape_id has faces of the two labels sharing an edge, and on the
       diagonal; NULL when not loaded. */
    int32_t n_adjacency_labels;
    uint8_t *label_adjacent;
} tseg_retrieval;

void tseg_retrieval_free(tseg_retrieval *retrieval);

/* The rank (index into retrieval->shapes) of a shape id, or -1. */
int32_t tseg_retrieval_rank(const tseg_retrieval *retrieval, int64_t shape_id);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_RETRIEVAL_H */
