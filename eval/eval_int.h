/*
 * eval_int.h - the layouts of tseg_eval_mesh and tseg_eval_seg, shared by prepare.c (which
 * builds them) and metrics.c / model.c (which read them).
 *
 * Invariants: seg->ids are 0..n_segments-1 in the order of the original ids; seg_start is the
 * CSR of faces grouped by segment (seg_faces[seg_start[s] .. seg_start[s+1]) are the faces of
 * segment s, ascending); dist is NULL exactly when n_cut == 0.
 */
#ifndef TSEG_EVAL_INT_H
#define TSEG_EVAL_INT_H

#include "tseg_eval.h"

struct tseg_eval_mesh {
    int32_t n_faces;
    int32_t n_vertices;
    double *face_areas; /* [n_faces] */
    int32_t *faces;     /* [n_faces*3] copy of the mesh's vertex indices (cut-edge endpoints) */
    double total_area;
    double average_radius;
    tseg_topology topology; /* face_neighbors and the vertex graph with edge lengths */
};

struct tseg_eval_seg {
    const tseg_eval_mesh *mesh; /* the mesh it was made with (checked by compare) */
    int32_t n_faces;
    int32_t n_segments;
    int32_t *ids;       /* [n_faces] compact ids */
    int32_t *seg_size;  /* [n_segments] faces */
    double *seg_area;   /* [n_segments] area */
    int32_t *seg_start; /* [n_segments+1] */
    int32_t *seg_faces; /* [n_faces] */
    int32_t n_cut;      /* cut vertices */
    int32_t *cut;       /* [n_cut] ascending vertex ids */
    double *dist;       /* [n_vertices] edge-path distance to the nearest cut vertex */
};

/* Segment ids [nf] (any int32) compacted to 0..m-1 keeping their order into out [nf]; the
   number of distinct ids in *out_m. TSEG_NOMEM. (prepare.c; also used by properties.c) */
tseg_status tseg_eval_compact_ids(const int32_t *ids, int32_t nf, int32_t *out, int32_t *out_m);

#endif
