/*
 * tseg_eval.h - the segmentation benchmark's metrics (CD, HD/Rm/Rf, Rand Index, GCE/LCE and
 * their area variants), their aggregation per model / category / dataset, the leave-one-out
 * runner the benchmark commands share, labeling accuracy and shape-retrieval metrics.
 *
 * The metrics reproduce the benchmark's own evaluation program, which is what every published
 * figure means (../shared/docs/METRICS.md states its behaviour; where the paper's prose
 * differs, the program wins and the comment at the definition says so). Lower is better for
 * all nine segmentation metrics.
 *
 * Cost model: everything that depends on one segmentation only (segment sizes and areas, cut
 * vertices, the geodesic distance field from its cut vertices) is computed once in a
 * tseg_eval_seg and reused for every pair it takes part in; a pair then costs O(F + V_cut)
 * through a sparse contingency table (each face adds to one cell), so RI/GCE/LCE/HD are
 * O(F + m*n) or better and CD is a lookup per cut vertex.
 *
 * Thread safety: every function is reentrant; tseg_eval_mesh and tseg_eval_seg are read-only
 * after creation and may be shared by threads.
 *
 * References: Chen, Golovinskiy, Funkhouser, "A benchmark for 3D mesh segmentation",
 * SIGGRAPH 2009: Sec. 3.4.1 (Cut Discrepancy), 3.4.2 (Hamming Distance), 3.4.3 (Rand Index),
 * 3.4.4 (Consistency Error), 3.5 (aggregation). Method paper Eq. 9 (labeling accuracy, the
 * recognition rate of Kalogerakis et al. 2010).
 */
#ifndef TSEG_EVAL_H
#define TSEG_EVAL_H

#include "tseg_core.h"
#include "tseg_mesh.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- metric scores */

/* Indices into tseg_eval_scores.v, in the order the JSON output uses. */
typedef enum tseg_eval_metric {
    TSEG_EVAL_CD = 0,   /* cut discrepancy / average radius (NaN when either has no cut) */
    TSEG_EVAL_HD = 1,   /* Hamming distance (Rm + Rf) / 2, by area */
    TSEG_EVAL_RM = 2,   /* missing rate DH(A => B) / total area */
    TSEG_EVAL_RF = 3,   /* false-alarm rate DH(B => A) / total area */
    TSEG_EVAL_RI = 4,   /* 1 - Rand Index, by face count, with the program's (F-1) div 2 */
    TSEG_EVAL_GCE = 5,  /* global consistency error, by face count */
    TSEG_EVAL_LCE = 6,  /* local consistency error, by face count */
    TSEG_EVAL_GCEA = 7, /* GCE with area ratios, per-face weight 1, / F */
    TSEG_EVAL_LCEA = 8  /* LCE with area ratios, per-face weight 1, / F */
} tseg_eval_metric;

#define TSEG_EVAL_N_METRICS 9

/* "cd", "hd", "rm", "rf", "ri", "gce", "lce", "gcea", "lcea"; NULL out of range. */
const char *tseg_eval_metric_name(int metric);

/* Scores of one pair, or means over pairs. NaN marks an undefined value. */
typedef struct tseg_eval_scores {
    double v[TSEG_EVAL_N_METRICS]; /* indexed by tseg_eval_metric */
} tseg_eval_scores;

/* ---------------------------------------------------------------- per-mesh data */

/*
 * What every metric needs from the mesh, computed once: face areas, total area, the
 * area-weighted average radius (METRICS.md: mean distance of face centroids to the surface
 * centroid, weights = face areas), the undirected edges with the faces around each, and the
 * vertex graph with edge lengths. Opaque; read-only after creation.
 */
typedef struct tseg_eval_mesh tseg_eval_mesh;

/*
 * Build from a mesh (borrowed for the call only; nothing is kept). TSEG_FORMAT when the mesh
 * has no faces or an index out of range, TSEG_NOMEM.
 */
tseg_status tseg_eval_mesh_create(const tseg_mesh *mesh, tseg_eval_mesh **out_eval_mesh,
                                  tseg_error *err);
void tseg_eval_mesh_destroy(tseg_eval_mesh *eval_mesh);

int32_t tseg_eval_mesh_n_faces(const tseg_eval_mesh *eval_mesh);
int32_t tseg_eval_mesh_n_vertices(const tseg_eval_mesh *eval_mesh);
double tseg_eval_mesh_total_area(const tseg_eval_mesh *eval_mesh);
double tseg_eval_mesh_average_radius(const tseg_eval_mesh *eval_mesh);
/* Face areas [n_faces], owned by eval_mesh. */
const double *tseg_eval_mesh_face_areas(const tseg_eval_mesh *eval_mesh);

/* ---------------------------------------------------------------- per-segmentation data */

/*
 * One segmentation prepared for comparison: ids compacted (order kept), segment face counts
 * and areas, faces grouped by segment, cut vertices (endpoints of edges whose faces carry
 * different ids) and the shortest-path distance along mesh edges from the nearest cut vertex
 * to every vertex (multi-source Dijkstra; INFINITY everywhere when there is no cut).
 * Opaque; read-only after creation; must be used with the eval_mesh it was made with.
 */
typedef struct tseg_eval_seg tseg_eval_seg;

/*
 * face_ids [n_faces] are any int32 segment ids (need not be compact or connected: a segment
 * is the set of faces sharing an id, METRICS.md). Borrowed for the call only.
 */
tseg_status tseg_eval_seg_create(const tseg_eval_mesh *eval_mesh, const int32_t *face_ids,
                                 tseg_eval_seg **out_seg, tseg_error *err);
void tseg_eval_seg_destroy(tseg_eval_seg *seg);

int32_t tseg_eval_seg_n_segments(const tseg_eval_seg *seg);
int32_t tseg_eval_seg_n_cut_vertices(const tseg_eval_seg *seg);

/*
 * All nine metrics of the pair (evaluated a, reference b: Rm = DH(a => b) / area, Rf =
 * DH(b => a) / area). Allocates O(segments of a) scratch. TSEG_INVAL when a and b were made
 * from different meshes, TSEG_NOMEM.
 */
tseg_status tseg_eval_compare(const tseg_eval_mesh *eval_mesh, const tseg_eval_seg *a,
                              const tseg_eval_seg *b, tseg_eval_scores *out_scores,
                              tseg_error *err);

/* Convenience: one pair straight from a mesh and two id arrays [n_faces]. */
tseg_status tseg_eval_pair(const tseg_mesh *mesh, const int32_t *a, const int32_t *b,
                           tseg_eval_scores *out_scores, tseg_error *err);

/* The trivial segmentations of the benchmark's sanity bars: one segment (all 0) / one face
   per segment (face i gets id i). out_ids [n_faces]. */
void tseg_eval_fill_none(int32_t n_faces, int32_t *out_ids);
void tseg_eval_fill_every(int32_t n_faces, int32_t *out_ids);

/* ---------------------------------------------------------------- one model (Sec. 3.5) */

/*
 * Model mean of an evaluated segmentation: `evaluated` [n_faces] scored against each of the
 * n_humans human segmentations humans[h] [n_faces]; each metric is the mean over the pairs
 * where it is defined (NaN when none). out_n_pairs (may be NULL) = n_humans.
 * With evaluated == NULL this is the "Human" score instead: each human segmentation against
 * every other one of the same model (all ordered pairs; NaN with fewer than 2 humans).
 */
tseg_status tseg_eval_model(const tseg_eval_mesh *eval_mesh, int32_t n_humans,
                            const int32_t *const *humans, const int32_t *evaluated,
                            tseg_eval_scores *out_mean, int32_t *out_n_pairs, tseg_error *err);

/* ---------------------------------------------------------------- aggregation (Sec. 3.5) */

#define TSEG_EVAL_MAX_VALUES 16

/*
 * Running mean of up to TSEG_EVAL_MAX_VALUES values that skips NaN (undefined) entries, e.g.
 * the pairs of one model. Plain data: zero it with tseg_eval_accum_init.
 */
typedef struct tseg_eval_accum {
    int32_t n_values;
    double sum[TSEG_EVAL_MAX_VALUES];
    int64_t count[TSEG_EVAL_MAX_VALUES];
} tseg_eval_accum;

void tseg_eval_accum_init(tseg_eval_accum *acc, int32_t n_values);
void tseg_eval_accum_add(tseg_eval_accum *acc, const double *values);
/* out_means [n_values]: mean of the non-NaN values added, NaN where there was none. */
void tseg_eval_accum_mean(const tseg_eval_accum *acc, double *out_means);

/*
 * The benchmark's three-level mean, used by every benchmark command: per-model values (each
 * already a mean over that model's pairs) are averaged per category, and the category means
 * are averaged for the dataset figure; at both levels NaN values are skipped, so a category
 * in which no model defines a value does not enter the overall mean of that value.
 */
typedef struct tseg_eval_agg tseg_eval_agg; /* opaque */

/* n_values in 1..TSEG_EVAL_MAX_VALUES (TSEG_INVAL otherwise). */
tseg_status tseg_eval_agg_create(int32_t n_values, tseg_eval_agg **out_agg);
void tseg_eval_agg_destroy(tseg_eval_agg *agg);

/* Add one model's values [n_values] under a category (NULL = "(uncategorized)"). */
tseg_status tseg_eval_agg_add(tseg_eval_agg *agg, const char *category, const double *values);

int32_t tseg_eval_agg_n_models(const tseg_eval_agg *agg);
/* Categories in the order they were first added. */
int32_t tseg_eval_agg_n_categories(const tseg_eval_agg *agg);
/* Category k: its name (owned by agg), means [n_values] and number of models. */
void tseg_eval_agg_category(const tseg_eval_agg *agg, int32_t k, const char **out_name,
                            double *out_means, int32_t *out_n_models);
/* Mean over categories of the category means [n_values]. */
void tseg_eval_agg_overall(const tseg_eval_agg *agg, double *out_means);

/* ---------------------------------------------------------------- leave-one-out runner */

/*
 * The leave-one-out protocol every benchmark command follows (method paper Sec. 5; Chen et
 * al. 2009 Sec. 3.5): each model of a list is processed on its own (the caller leaves it out
 * of whatever it retrieves from), yields n_values figures or a failure, and the figures of the
 * models that succeeded are averaged per category and over categories (tseg_eval_agg), and
 * also over models. Results are kept per model and aggregated in model order after all models
 * ran, so the means do not depend on which thread ran which model or when.
 *
 * Opaque. Names and categories are owned copies. tseg_eval_loo_set / _fail for distinct
 * models may run concurrently; everything else must not run concurrently with any call on
 * the same runner.
 */
typedef struct tseg_eval_loo tseg_eval_loo;

/* n_values in 1..TSEG_EVAL_MAX_VALUES (TSEG_INVAL otherwise), TSEG_NOMEM. */
tseg_status tseg_eval_loo_create(int32_t n_values, tseg_eval_loo **out_loo);
void tseg_eval_loo_destroy(tseg_eval_loo *loo);

/* Append a model (not yet run); category NULL = none ("(uncategorized)" in the means).
   out_index (may be NULL) gets its index, 0-based in the order added. TSEG_NOMEM. */
tseg_status tseg_eval_loo_add(tseg_eval_loo *loo, const char *name, const char *category,
                              int32_t *out_index);

/* Record model i's figures [n_values] (NaN = undefined, skipped by the means) or its failure
   (message copied, truncated to TSEG_ERROR_MSG_SIZE; NULL = "failed"). The last call wins. */
void tseg_eval_loo_set(tseg_eval_loo *loo, int32_t i, const double *values);
void tseg_eval_loo_fail(tseg_eval_loo *loo, int32_t i, const char *message);

/*
 * Aggregate in model order: every model with figures enters the means, every other one (failed
 * or never recorded) is counted as failed and reported through rep (may be NULL) as a warning
 * "model <name>: <message>". Call once, after the last set / fail. TSEG_NOMEM.
 */
tseg_status tseg_eval_loo_finish(tseg_eval_loo *loo, const tseg_reporter *rep);

/* Run one model: fill out_values [n_values], or return an error with its message in err (the
   model then counts as failed). worker is what the pool hands this thread (NULL without a
   pool). Called concurrently for distinct i when the pool runs threads. */
typedef tseg_status (*tseg_eval_loo_model_fn)(void *user, void *worker, int32_t i,
                                              double *out_values, tseg_error *err);

/* A job of the runner: run model i on worker. */
typedef void (*tseg_eval_loo_job_fn)(void *job_user, void *worker, int32_t i);

/* A pool: call job(job_user, worker, i) once for every i in 0..n_jobs-1, on any threads, and
   return when all are done (reporting progress as it likes). An error return means the pool
   could not run the jobs (e.g. a worker could not open its resources). */
typedef tseg_status (*tseg_eval_loo_pool_fn)(void *pool_user, int32_t n_jobs,
                                             tseg_eval_loo_job_fn job, void *job_user,
                                             tseg_error *err);

typedef struct tseg_eval_loo_params {
    tseg_eval_loo_pool_fn pool; /* NULL: models run in order on the calling thread */
    void *pool_user;
    const tseg_reporter *reporter; /* failure warnings; progress when there is no pool */
    const char *stage;             /* progress stage name */
} tseg_eval_loo_params;

/* No pool, no reporter, stage "leave-one-out". */
void tseg_eval_loo_params_init(tseg_eval_loo_params *params);

/*
 * Run run(user, worker, i, ...) for every model added, record each result, then
 * tseg_eval_loo_finish. Without a pool the reporter gets progress (stage, done, n_models)
 * after each model, and a non-zero progress return stops the run with TSEG_CANCELED. Returns
 * the pool's error, TSEG_CANCELED or TSEG_NOMEM (message in err, may be NULL); a failing model
 * is not an error of the run.
 */
tseg_status tseg_eval_loo_run(tseg_eval_loo *loo, const tseg_eval_loo_params *params,
                              tseg_eval_loo_model_fn run, void *user, tseg_error *err);

int32_t tseg_eval_loo_n_models(const tseg_eval_loo *loo);
/* After finish: the models that entered the means / that did not. */
int32_t tseg_eval_loo_n_ok(const tseg_eval_loo *loo);
int32_t tseg_eval_loo_n_failed(const tseg_eval_loo *loo);

/* Model i: its name, category (NULL when none), whether it has figures, the figures
   [n_values] (owned by loo; NaN until set), the failure message (NULL unless failed). */
const char *tseg_eval_loo_name(const tseg_eval_loo *loo, int32_t i);
const char *tseg_eval_loo_category(const tseg_eval_loo *loo, int32_t i);
int tseg_eval_loo_ok(const tseg_eval_loo *loo, int32_t i);
const double *tseg_eval_loo_values(const tseg_eval_loo *loo, int32_t i);
const char *tseg_eval_loo_message(const tseg_eval_loo *loo, int32_t i);

/* After finish: the per-category / per-dataset means (owned by loo), and the plain mean over
   the models that succeeded [n_values] (NaN skipped). */
const tseg_eval_agg *tseg_eval_loo_agg(const tseg_eval_loo *loo);
void tseg_eval_loo_model_mean(const tseg_eval_loo *loo, double *out_means);

/* ---------------------------------------------------------------- segmentation properties */

/*
 * The properties of one segmentation that Chen et al. 2009 histogram in Sec. 4.4-4.5 (their
 * Fig. 6, b-e), with the paper's normalizations (eval/properties.c):
 *   segment_area   area of a segment / the mean segment area of this segmentation (6d),
 *   area_fraction  area of a segment / the mesh's area (an extra, unnormalized by count),
 *   convexity      the area-weighted mean distance from the segment's surface to its convex
 *                  hull / the mesh's average radius (6b; Kraevoy et al. 2007): 0 for a
 *                  segment whose surface lies on its hull, larger the more it folds inwards;
 *                  NaN when the hull could not be built (n_hull_failures counts them),
 *   cut_length     the length of the boundary between two adjacent segments / the mean of
 *                  those lengths in this segmentation (6c); one cut per adjacent pair,
 *   n_segments     the number of segments (6e).
 * A segment is the set of faces sharing an id (not necessarily connected), as in the metrics.
 * Plain data, arrays owned by the struct and freed by tseg_eval_properties_free.
 */
typedef struct tseg_eval_properties {
    int32_t n_segments;
    double *segment_area;  /* [n_segments], in the order of the compacted ids */
    double *area_fraction; /* [n_segments] */
    double *convexity;     /* [n_segments] */
    int32_t n_cuts;
    double *cut_length;     /* [n_cuts] normalized */
    double *cut_length_raw; /* [n_cuts] in mesh units */
    int32_t *cut_segments;  /* [n_cuts*2] the two (compacted) segments, lower first */
    int32_t n_hull_failures;
} tseg_eval_properties;

typedef struct tseg_eval_properties_params {
    /* Convexity samples at most this many faces per segment (evenly spaced in the segment's
       face order, area-weighted), 0 = every face: the depth of a face centroid costs one
       plane test per hull facet. Default 1024. */
    int32_t max_convexity_samples;
} tseg_eval_properties_params;

void tseg_eval_properties_params_init(tseg_eval_properties_params *params);

/*
 * Compute the properties of face_ids [n_faces] (any int32 ids) on a mesh; eval_mesh must have
 * been made from the same mesh (face areas, adjacency, average radius come from it; the
 * vertex positions from mesh). Both borrowed. out_props is overwritten (free it with
 * tseg_eval_properties_free). params NULL = defaults. TSEG_INVAL when the face counts
 * differ, TSEG_NOMEM. Reentrant.
 */
tseg_status tseg_eval_properties_compute(const tseg_eval_mesh *eval_mesh, const tseg_mesh *mesh,
                                         const int32_t *face_ids,
                                         const tseg_eval_properties_params *params,
                                         tseg_eval_properties *out_props, tseg_error *err);
void tseg_eval_properties_free(tseg_eval_properties *props);

/*
 * Histogram of values [n_values] over n_bins bins between bin_edges [n_bins+1] (ascending):
 * value x falls in bin i when edges[i] <= x < edges[i+1]; values below edges[0] count in the
 * first bin and values at or above edges[n_bins] in the last (so the fractions sum to 1);
 * NaN values are skipped. out_fractions [n_bins] are counts / the number of non-NaN values
 * (all 0 when there is none). Returns that number.
 */
int64_t tseg_eval_histogram(int64_t n_values, const double *values, int32_t n_bins,
                            const double *bin_edges, double *out_fractions);

/* ---------------------------------------------------------------- labeling accuracy */

/*
 * Recognition rate, method paper Eq. 9 (Kalogerakis et al. 2010): the fraction of surface area
 * whose predicted label equals the true label, sum_i a_i [c_i == c*_i] / sum_i a_i.
 * face_areas, truth, predicted [n_faces]; labels are ids in one shared dictionary. NaN when the
 * total area is 0. Higher is better (it is an accuracy, not an error).
 */
double tseg_eval_label_accuracy(int32_t n_faces, const double *face_areas, const int32_t *truth,
                                const int32_t *predicted);

/* ---------------------------------------------------------------- retrieval */

typedef enum tseg_eval_retrieval_metric {
    TSEG_EVAL_NN = 0,         /* 1 when the first result has the query's class */
    TSEG_EVAL_P10 = 1,        /* same-class results among the first 10, / 10 */
    TSEG_EVAL_FIRST_TIER = 2, /* same-class results among the first C-1, / (C-1) */
    TSEG_EVAL_SECOND_TIER = 3 /* same-class results among the first 2(C-1), / (C-1) */
} tseg_eval_retrieval_metric;

#define TSEG_EVAL_N_RETRIEVAL 4

/* "nn", "p10", "first_tier", "second_tier"; NULL out of range. */
const char *tseg_eval_retrieval_metric_name(int metric);

/*
 * Standard retrieval scores of one query (higher is better). ranked [n_ranked] are the
 * categories of the results in rank order, the query itself left out; class_size C is the
 * number of shapes of the query's class in the database, the query included. Ranks beyond
 * n_ranked count as misses (so a top-10 list gives exact NN and P@10 but truncated tiers when
 * 2(C-1) > 10). A NULL category never matches. out_values [TSEG_EVAL_N_RETRIEVAL]; the tiers
 * are NaN when C < 2. TSEG_INVAL on a NULL query category or negative counts.
 */
tseg_status tseg_eval_retrieval(const char *query_category, const char *const *ranked,
                                int32_t n_ranked, int32_t class_size, double *out_values);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_EVAL_H */
