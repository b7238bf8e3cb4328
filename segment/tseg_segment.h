/*
 * tseg_segment.h - the segment transfer: from a query mesh and its retrieved database shapes
 * to a segmentation (and labels) of the query, as separate stages with storable results.
 *
 *   prepare     topology, describe context (shape diameter, centricity), signature
 *   retrieve    takes the retrieved shapes (tseg_retrieval, filled by index/ or the caller):
 *               the columns of X, the target counts k, the boundary prior's ratios
 *   patches     normalized cuts into ~50 patches (tseg_oversegment.h)
 *   candidates  randomized cuts, 80 per target k (tseg_oversegment.h), under the cut prior
 *   describe    the 79-D descriptor of every candidate segment
 *   score       L2 pruning and the L1 reconstruction energy of Eq. 1
 *   select      the binary ILP of Eq. 2-6 over the kept candidates
 *   label       the labeling ILP of Eq. 7-8 (and the departures of docs/DESIGN.md)
 *
 * Every tunable lives in tseg_transfer_params, whose defaults, ranges and documentation come
 * from one table (transfer_params.c; `transeg params` prints it). The solvers behind the
 * stages are declared in segment_int.h.
 *
 * References (method paper, ../shared/papers/000_02cc4bd77a8444a1.txt):
 *   Sec. 3   pipeline: top-10 retrieval, ~50 patches, randomized cuts for k in [0.5 k_q,
 *            1.5 k_q], 80 cuts per k.
 *   Sec. 4.1 Eq. 1: E_i = ||Y_i - X beta||^2 + lambda ||beta||_1; L2 pruning keeps the best
 *            candidates plus the highest-min-cut segmentations.
 *   Sec. 4.2 Eq. 2-6: min sum x_i E_i - alpha sum x_i, A x = 1, optional sum x_i = k.
 *   Sec. 4.3 Eq. 7-8: labels from the two largest reconstruction weights, pairwise penalty for
 *            label pairs never adjacent in the database, linearized ILP.
 *
 * Conventions: indices are 0-based (GLPK's 1-based indices never leave the ILP files,
 * select.c and label.c). Descriptor matrices are stored one descriptor after another ([n*dims]).
 * No function here prints or aborts; all are reentrant (one tseg_transfer per thread).
 */
#ifndef TSEG_SEGMENT_H
#define TSEG_SEGMENT_H

#include "tseg_core.h"
#include "tseg_describe.h"
#include "tseg_mesh.h"
#include "tseg_oversegment.h"
#include "tseg_retrieval.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ================================================================ parameters */

/* Sec. 4.1: L2 pruning and the L1 problem of Eq. 1. */
typedef struct tseg_sparse_params {
    /* L2 pruning: ridge regression with mu = ridge * trace(X X^T) / dims (a fraction of the
       mean eigenvalue of X X^T, scale-free). */
    double ridge;
    double keep_fraction; /* fraction of the candidates kept by the L2 pruning */
    int32_t keep_min;     /* keep at least this many */
    double lambda;        /* Eq. 1 */
} tseg_sparse_params;

/* Sec. 4.2: the selection ILP. */
typedef struct tseg_select_params {
    /* Eq. 2: costs are error_weight * E_i - alpha; only the threshold alpha / error_weight
       matters (a segment pays off when its cost is below it). */
    double alpha;
    double error_weight;
    int32_t fixed_k; /* Eq. 5: 0 = off; otherwise the number of segments (an input) */
    /* Without fixed_k: optional bounds k_lower <= sum x_i <= k_upper on Eq. 2 (0 = none; set
       by the transfer from auto_k). */
    int32_t k_lower, k_upper;
    double time_limit; /* seconds for glp_intopt */
} tseg_select_params;

/* Sec. 4.3: the labeling ILP and its departures (docs/DESIGN.md). */
typedef struct tseg_label_params {
    double nonadjacent_penalty; /* Eq. 7: W_ij^pq for label pairs never adjacent */
    /* Each segment beyond U_l carrying label l costs this, U_l = the most connected
       components of label l in one retrieved shape (a hand has one thumb). */
    double count_penalty;
    /* The label codes' descriptors get TSEG_LABEL_POSITION_DIMS more values, the segment's
       area-weighted mean and standard deviation of centricity over the mesh's mean, times
       this weight (where on the shape the part lies). 0 = the paper's 79-D. */
    double position_weight;
    /* Relational term: every pair of output segments assigned labels p, q pays
       relation_weight / (S - 1) times the mean over the retrieved shapes of
       min(1, min |d_ij - D_ab|), d and D geodesic distances between the parts' centre faces
       over their mesh's mean centricity (label_terms.c), for labelings of at least
       relation_min_segments segments. 0 = off. */
    double relation_weight;
    int32_t relation_min_segments;
    /* Sibling labels: labels whose parts look as alike within one shape as the same label's
       parts across shapes (times sibling_ratio) are opened at sibling_cost next to a
       segment's allowed labels, when a label has at least sibling_min_group look-alikes
       (counting itself) and the relational term is on. 0 = off. */
    double sibling_ratio;
    double sibling_cost;
    int32_t sibling_min_group;
    /* Nearest-part votes: each retrieved shape votes for the labels of its parts nearest to
       the segment (softness nearest_tau); costs of Eq. 7's two labels and of the two largest
       shares of at least nearest_floor become (1 - nearest_mix) * Eq. 7's (1 outside its
       two) + nearest_mix * (1 - share). */
    double nearest_tau;
    double nearest_mix;
    double nearest_floor;
    /* Rigid-registration votes (spatial.c, label_votes.c): each retrieved shape registered
       onto the query votes with weight exp(-(fit / best fit - 1) / spatial_tau) for the label
       of its nearest point to each query sample; costs become (1 - spatial_weight) * cost +
       spatial_weight * (1 - share) for the labels allowed so far and those with share >=
       spatial_floor. 0 = off. */
    double spatial_weight;
    double spatial_tau;
    double spatial_floor;
    /* After the ILP a patch whose votes give one other label a share >= spatial_refine (and
       its own <= 1 - spatial_refine) takes that label (face labels only). 0 = off; otherwise
       in (0.5, 1]. */
    double spatial_refine;
    double time_limit; /* seconds */
} tseg_label_params;

/* What the transfer is for: the parameter table has a default for each. */
typedef enum tseg_transfer_task {
    TSEG_TASK_SEGMENT = 0, /* X = the retrieved shapes' human segments (benchmark transfer) */
    TSEG_TASK_LABEL = 1    /* X = the connected components of their labeled parts */
} tseg_transfer_task;

/*
 * Automatic k (select.fixed_k == 0), with k~ = the rank-weighted mean (weights 1 / (rank + 1))
 * of the retrieved shapes' mode segment counts, rounded.
 */
typedef enum tseg_auto_k {
    TSEG_AUTO_K_EQ2 = 0,      /* the paper's Eq. 2 alone */
    TSEG_AUTO_K_BOUNDED = 1,  /* Eq. 2 within [round(k_low k~), round(k_high k~)] */
    TSEG_AUTO_K_RETRIEVED = 2 /* Eq. 5 with k = round(k_scale k~) */
} tseg_auto_k;

#define TSEG_TRANSFER_THREADS 2

typedef struct tseg_transfer_params {
    tseg_transfer_task task;
    /* retrieval (Sec. 3) */
    int32_t n_retrieve;
    int32_t category_retrieval;  /* 1: only the nearest usable shape's stored category */
    double unexplained_quantile; /* warn beyond this quantile of the NN distances; 0 never */
    /* candidates (Sec. 3) */
    double k_low, k_high;          /* k in [k_low k_q, k_high k_q] */
    double cut_prior_power;        /* randomized cuts on weights * ratio^-power; 0 off */
    double min_component_fraction; /* labeling: label components below this area are left out */
    /* selection (Sec. 4.2) */
    tseg_auto_k auto_k;
    double k_scale;               /* TSEG_AUTO_K_RETRIEVED: k = round(k_scale k~) */
    double boundary_weight;       /* gamma of the boundary term; 0 off */
    double boundary_k_factor;     /* P(e) from cuts of <= round(f k~) segments; 0 all */
    double boundary_prior_weight; /* beta of the boundary prior; 0 off */
    double boundary_prior_alpha;  /* Eq. 2's alpha while the prior is on */
    double boundary_prior_smoothing;
    double contrast_weight; /* thickness contrast; 0 off */
    /* large meshes (proxy.c): more than proxy_above faces (0 never) are segmented on a
       decimated proxy of about proxy_faces faces */
    int32_t proxy_above;
    int32_t proxy_faces;
    /* Worker threads inside one transfer (the shape diameter beside the centricity, the
       descriptors, the L1 codes), default TSEG_TRANSFER_THREADS; results do not depend on it.
       Callers that run transfers on several threads of their own set 1. */
    int32_t threads;
    /* stages */
    tseg_describe_params describe; /* must match the ingest's: not tunable */
    tseg_patch_params patches;
    tseg_candidate_params candidates;
    tseg_sparse_params sparse;
    tseg_select_params select; /* select.fixed_k: 0 = automatic k, else Eq. 5 */
    tseg_label_params label;
} tseg_transfer_params;

/*
 * Fill the segmentation defaults from the parameter table and seed every stage's random
 * stream from seed. tseg_transfer_params_for_labeling switches initialised params to the
 * labeling defaults (task TSEG_TASK_LABEL and every key's labeling default).
 */
void tseg_transfer_params_init(tseg_transfer_params *params, uint64_t seed);
void tseg_transfer_params_for_labeling(tseg_transfer_params *params);

/* Every tunable's value within its table range (TSEG_INVAL naming the key otherwise). */
tseg_status tseg_transfer_params_check(const tseg_transfer_params *params, tseg_error *err);

typedef enum tseg_param_type {
    TSEG_PARAM_DOUBLE = 0,
    TSEG_PARAM_INT = 1,   /* int32_t */
    TSEG_PARAM_BOOL = 2,  /* int32_t 0 / 1 */
    TSEG_PARAM_AUTO_K = 3 /* tseg_auto_k, by name */
} tseg_param_type;

/* One row of the parameter table. */
typedef struct tseg_param_info {
    const char *key; /* "sparse.lambda" */
    tseg_param_type type;
    size_t offset;       /* in tseg_transfer_params */
    double value;        /* segmentation default */
    double label_value;  /* labeling default */
    double min, max;     /* allowed range, inclusive */
    const char *doc;     /* one line */
    const char *section; /* method paper section, or the departure in docs/DESIGN.md */
} tseg_param_info;

int32_t tseg_transfer_param_count(void);
const tseg_param_info *tseg_transfer_param_at(int32_t i); /* NULL out of range */
const tseg_param_info *tseg_transfer_param_find(const char *key, size_t key_len);
/* The name of an auto_k value ("eq2", "bounded", "retrieved"). */
const char *tseg_auto_k_name(int value);
/* A parameter's current value as a double (enum and integer values too). */
double tseg_transfer_param_get(const tseg_transfer_params *params, const tseg_param_info *info);
/*
 * Set one parameter from "key=value" text (an auto_k value by name or number). TSEG_INVAL
 * for an unknown key, a malformed value or one outside the key's range, naming which.
 */
tseg_status tseg_transfer_param_assign(tseg_transfer_params *params, const char *assignment,
                                       tseg_error *err);

/* ================================================================ stage results */

/* The L1 solution of one candidate: E_i and its sparse beta. Owned arrays. */
typedef struct tseg_sparse_code {
    double energy;   /* E_i of Eq. 1: residual + lambda * ||beta||_1 */
    double residual; /* ||Y_i - X beta||^2 (preprocessed vectors) */
    int32_t n_nonzero;
    int32_t *indices; /* [n_nonzero] dictionary columns, by decreasing weight (ties: index) */
    double *weights;  /* [n_nonzero] beta at those columns */
    int32_t sweeps;   /* support systems solved by the active-set method (diagnostics) */
} tseg_sparse_code;

void tseg_sparse_codes_free(tseg_sparse_code *codes, int32_t n);

/* Opaque: the preprocessed X, its Gram matrix and the ridge factor (sparse.c). */
typedef struct tseg_sparse_dictionary tseg_sparse_dictionary;

typedef struct tseg_selection {
    int32_t n_selected;
    int32_t *selected;    /* [n_selected] candidate indices, ascending (owned) */
    double objective;     /* Eq. 2 at the solution (sum of costs) */
    int32_t k_requested;  /* params->fixed_k */
    int32_t k_min, k_max; /* segment counts reachable with these candidates (when k fixed) */
    int is_optimal;       /* 0: time limit reached, best solution found so far */
    int used_fallback;    /* 1: no ILP solution, the fallback cover was returned */
    int k_adjusted;       /* 1: fixed_k was unreachable; n_selected is the nearest feasible */
} tseg_selection;

void tseg_selection_free(tseg_selection *selection);

/* A registration cloud (spatial.c): surface samples in a shape's principal frame. */
typedef struct tseg_spatial_cloud {
    int32_t n;
    double *points;  /* [n*3] */
    int32_t *faces;  /* [n] */
    int32_t *labels; /* [n] or NULL */
} tseg_spatial_cloud;

void tseg_spatial_cloud_free(tseg_spatial_cloud *cloud);

#define TSEG_LABEL_POSITION_DIMS 2

/* ================================================================ the transfer */

typedef enum tseg_transfer_stage {
    TSEG_STAGE_PREPARE = 0, /* topology, describe context, signature of the query mesh */
    TSEG_STAGE_RETRIEVE,    /* X, target counts, boundary prior from the retrieved shapes */
    TSEG_STAGE_PATCHES,
    TSEG_STAGE_CANDIDATES,
    TSEG_STAGE_DESCRIBE, /* descriptors of every candidate */
    TSEG_STAGE_SCORE,    /* L2 pruning + L1 codes */
    TSEG_STAGE_SELECT,   /* the selection ILP, per-face segment ids */
    TSEG_STAGE_LABEL,    /* the labeling ILP */
    TSEG_STAGE_COUNT
} tseg_transfer_stage;

/* Stage name ("prepare", "retrieve", ...). */
const char *tseg_transfer_stage_name(tseg_transfer_stage stage);

#define TSEG_TRANSFER_MAX_WARNINGS 8
#define TSEG_TRANSFER_WARNING_SIZE 200

/*
 * The whole state of one transfer: every stage's result lives here as plain arrays, so a
 * caller can run stages one at a time, inspect or store them, and time each. Create with
 * tseg_transfer_init, free with tseg_transfer_free. Not shared between threads.
 */
typedef struct tseg_transfer {
    tseg_transfer_params params;
    const tseg_mesh *mesh; /* the query mesh the stages run on: borrowed, or &proxy */
    /* Large meshes (proxy.c): with more than params.proxy_above faces the stages run on proxy,
       a decimation of proxy_fine (the caller's mesh; NULL without a proxy), and proxy_map
       [proxy_fine->n_faces] gives each original face its proxy face. face_segment and
       face_label are per original face after every public call; the proxy's own are kept
       in proxy_segment / proxy_label. */
    const tseg_mesh *proxy_fine;
    tseg_mesh proxy;
    int32_t *proxy_map;
    int32_t *proxy_segment, *proxy_label;
    /* prepare */
    tseg_topology topology;
    tseg_describe_context *context;
    double signature[TSEG_SIGNATURE_DIMS];
    /* retrieve */
    tseg_retrieval retrieval;    /* owned (moved in by tseg_transfer_retrieve) */
    int32_t n_retrieved;         /* retrieval.n_shapes */
    tseg_segment_set segments;   /* X: human segments or label components */
    double *column_position;     /* [segments.n * TSEG_LABEL_POSITION_DIMS] unweighted position
                                    values of the label components, else NULL */
    double *column_relation;     /* [segments.n^2] geodesic distance between two label
                                    components of one shape over its mean centricity, NAN for
                                    components of different shapes; NULL without the
                                    relational term */
    tseg_spatial_cloud *spatial; /* [n_spatial] the retrieved shapes' labeled clouds (store
                                    label ids; n = 0 for a shape without labels or whose
                                    samples span no volume), NULL without registration votes */
    int32_t n_spatial;
    int32_t *column_labels; /* [segments.n] local label 0..n_labels-1 or -1 */
    int32_t n_labels;       /* labels seen among the columns */
    int32_t *label_global;  /* [n_labels] store label id of each local label */
    char **label_names;     /* [n_labels] (owned) */
    int32_t n_ks;
    int32_t *ks;            /* [n_ks] target segment counts for randomized cuts */
    int32_t *kq;            /* [n_retrieved] mode segment count of each retrieved shape */
    double *boundary_ratio; /* [TSEG_BOUNDARY_CELLS] the boundary prior's P(c) / p0 over
                               the retrieved shapes, NULL when the prior is off */
    int32_t n_prior_shapes; /* retrieved shapes that had boundary statistics */
    /* patches, candidates */
    tseg_patches patches;
    tseg_candidates candidates;
    /* describe */
    double *candidate_descriptors; /* [candidates.n_segments*TSEG_DESCRIBE_DIMS] */
    /* score */
    tseg_sparse_dictionary *dictionary; /* X of Eq. 1 from segments (built by score or
                                           set_segmentation) */
    double *l2_errors;                  /* [n_candidates] */
    uint8_t *is_kept;                   /* [n_candidates] */
    int32_t n_kept;
    tseg_sparse_code *codes; /* [n_candidates]; only kept entries are filled */
    /* select */
    tseg_selection selection;  /* candidate indices */
    double *boundary_weakness; /* [n_candidates] B_i of the boundary term, or NULL */
    double *contrast;          /* [n_candidates] c_i of the thickness contrast, or NULL */
    double *boundary_prior;    /* [n_candidates] r_i of the boundary prior, or NULL */
    int32_t k_retrieved;       /* k~: rank-weighted mean of kq, rounded (set by select) */
    int32_t n_references;      /* oracle references (tseg_transfer_set_references), borrowed */
    const int32_t *const *references;
    int32_t n_segments;
    int32_t *face_segment;           /* [n_faces] output ids 0..n_segments-1, original face order
                                        (of the caller's mesh, also with a proxy) */
    int32_t *segment_candidate;      /* [n_segments] candidate behind each output segment, or -1
                                        when the segmentation was given */
    tseg_sparse_code *segment_codes; /* [n_segments] codes of the output segments */
    /* label */
    int32_t *segment_label; /* [n_segments] local label id */
    int32_t *face_label;    /* [n_faces] local label id (per original face, as face_segment) */
    double label_energy;
    double label_ilp_seconds; /* the labeling ILP alone */
    /* bookkeeping */
    int stage_done[TSEG_STAGE_COUNT];
    double stage_seconds[TSEG_STAGE_COUNT];
    int32_t n_warnings;
    char warnings[TSEG_TRANSFER_MAX_WARNINGS][TSEG_TRANSFER_WARNING_SIZE];
} tseg_transfer;

/* Start a transfer of mesh (borrowed; must outlive tx). params copied (NULL = defaults);
   TSEG_INVAL when a parameter is out of range. A mesh of more than params.proxy_above faces
   is decimated here to its proxy (see tx->proxy_fine). */
tseg_status tseg_transfer_init(tseg_transfer *tx, const tseg_mesh *mesh,
                               const tseg_transfer_params *params, tseg_error *err);
void tseg_transfer_free(tseg_transfer *tx);

/* The stages, in order; each requires the previous ones (TSEG_INVAL otherwise). rep may be
   NULL. Each records its wall time in tx->stage_seconds. */
tseg_status tseg_transfer_prepare(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
/*
 * Take the retrieved shapes of tx->signature (moved into tx->retrieval; *retrieval is left
 * empty, also on failure). The retrieval's kind must fit the task: human segmentations for
 * TSEG_TASK_SEGMENT, labels with meshes and label adjacency for TSEG_TASK_LABEL. Builds X
 * (segmentation: the segments of each shape's segmentations with its mode count; labeling:
 * the connected label components), the local labels, the target counts ks (for every k_q,
 * round(k_low k_q)..round(k_high k_q), plus select.fixed_k) and the boundary prior's ratios.
 * TSEG_NOTFOUND when no retrieved shape contributes a column.
 */
tseg_status tseg_transfer_retrieve(tseg_transfer *tx, tseg_retrieval *retrieval,
                                   const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_patches(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_candidates(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_describe(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_score(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_select(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
/*
 * Benchmark oracle: with n_references > 0 face segmentations of this mesh (borrowed; they
 * must outlive the selection), tseg_transfer_select scores the kept candidates by their
 * Rand disagreement with them (oracle.c) instead of Eq. 2, within the same k bounds or fixed
 * k: the best segmentation the candidates allow. 0 switches it off. Clears any earlier
 * selection.
 */
tseg_status tseg_transfer_set_references(tseg_transfer *tx, int32_t n_references,
                                         const int32_t *const *references, tseg_error *err);
/*
 * Label the output segmentation (from tseg_transfer_select or
 * tseg_transfer_set_segmentation) with the retrieval's labels and label adjacency.
 * TSEG_NOTFOUND when no column of X carries a label.
 */
tseg_status tseg_transfer_label(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);

/*
 * Instead of patches..select: take a given segmentation (face_segment [n_faces], ids
 * 0..n_segments-1), describe its segments with the query's context and reconstruct them
 * (L1 codes) so that tseg_transfer_label can run. Requires prepare and retrieve. With a
 * proxy, each proxy face takes the segment most of its original faces have, and
 * tx->face_segment becomes that segmentation mapped back.
 */
tseg_status tseg_transfer_set_segmentation(tseg_transfer *tx, const int32_t *face_segment,
                                           int32_t n_segments, const tseg_reporter *rep,
                                           tseg_error *err);

/*
 * Everything from prepare to select (and label when with_labels != 0) with the given
 * retrieval (moved into tx as by tseg_transfer_retrieve). prepare may have run before (the
 * signature is what a caller retrieves with).
 */
tseg_status tseg_transfer_run(tseg_transfer *tx, tseg_retrieval *retrieval, int with_labels,
                              const tseg_reporter *rep, tseg_error *err);

/*
 * Release the ILP solver's per-thread state (GLPK keeps one environment per thread). Call it
 * on a worker thread after its last selection/labeling solve, with no solve in progress on
 * that thread; harmless when the thread never solved anything.
 */
void tseg_segment_thread_cleanup(void);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_SEGMENT_H */
