/*
 * ingest_int.h - the ingest driver's jobs (not public): what the calling thread queues for a
 * model and what a describe worker fills in (ingest_job.c), written by the driver (ingest.c).
 */
#ifndef TSEG_INGEST_INT_H
#define TSEG_INGEST_INT_H

#include "tseg_ingest.h"

/* One .seg or labels file of a job, described. */
typedef struct tseg_ingest_result {
    tseg_segmentation_kind kind;
    char source[256];
    int32_t n_segments;
    int32_t *face_segment; /* [n_faces] */
    double *descriptors;   /* [n_segments*79] */
    tseg_labels labels;    /* kind LABELS: names */
    /* kind HUMAN: boundary statistics (describe/boundary.c) [2*TSEG_BOUNDARY_CELLS], length
       then boundary; NULL when they could not be computed */
    double *boundary;
    int stored;            /* the segmentation is already stored: only add its statistics */
} tseg_ingest_result;

/* A model in flight: queued by the reader, described by a worker, written by the driver. */
typedef struct tseg_ingest_job {
    int64_t seq;
    tseg_model model;
    tseg_mesh mesh;
    uint64_t hash;
    int64_t existing_id;   /* 0: new shape */
    uint8_t *need_seg;     /* [model.n_segs] 1: new; 2: stored, lacks boundary statistics */
    int need_labels;
    /* The describe fields (sql/004_shape_fields.sql) under key fields_key: loaded by the
       reader for a stored shape (fields_reused: its context is built from them), otherwise
       copied from the context the worker computed, for the writer to store. */
    uint64_t fields_key;
    double *fields;    /* [2 * mesh.n_faces]: shape diameter, then centricity; or NULL */
    double fields_max_geodesic;
    int fields_reused;
    /* results */
    int done;
    tseg_status status;    /* fatal (NOMEM) or per-shape failure (status != OK: skip shape) */
    tseg_error error;
    double signature[TSEG_SIGNATURE_DIMS];
    int32_t n_results;
    tseg_ingest_result *results;
    tseg_vec skips;        /* tseg_ingest_skip */
    double seconds;
    struct tseg_ingest_job *next; /* work queue link */
} tseg_ingest_job;

/* Free a job and everything it owns; NULL is fine. */
void tseg_ingest_int_job_free(tseg_ingest_job *j);
/* Record a skipped entry in skips (a lost record under NOMEM is only a report). */
void tseg_ingest_int_add_skip(tseg_vec *skips, const char *entry, const char *model,
                              tseg_status status, const char *reason);
/* The describe work of one job (a worker thread): topology, context (from the stored fields
   when j->fields_reused), signature of a new shape, every needed .seg and labels file parsed
   and described; a bad file becomes a skip, a mesh that cannot be described j->status. */
void tseg_ingest_int_run_job(tseg_ingest_job *j, const tseg_describe_params *dparams);

#endif /* TSEG_INGEST_INT_H */
