/*
 * tseg_segment.h - segment transfer: L2/L1 sparse reconstruction scoring (Eq. 1), the binary
 * ILP that selects a segmentation from the candidate segments (Eq. 2-6), the labeling ILP
 * (Eq. 7-8) and the transfer pipeline that composes retrieval, patches, candidates,
 * descriptors, scoring, selection and labeling.
 *
 * The patch and candidate stages themselves are declared in tseg_oversegment.h.
 *
 * References (method paper, ../shared/papers/000_...):
 *   Sec. 3   pipeline: top-10 retrieval, ~50 patches, randomized cuts for k in [0.5 k_q,
 *            1.5 k_q], 80 cuts per k.
 *   Sec. 4.1 Eq. 1: E_i = ||Y_i - X beta||^2 + lambda ||beta||_1; L2 pruning keeps the best
 *            20% plus the highest-min-cut segmentations.
 *   Sec. 4.2 Eq. 2-6: min sum x_i E_i - alpha sum x_i, A x = 1, optional sum x_i = k.
 *   Sec. 4.3 Eq. 7-8: labels from the two largest reconstruction weights, pairwise penalty for
 *            label pairs never adjacent in the database, linearized ILP.
 *
 * Conventions: indices are 0-based (GLPK's 1-based indices never leave select.c/label.c).
 * Descriptor matrices are stored one descriptor after another ([n*dims]); read as a
 * dims x n column-major matrix this is X of Eq. 1 with one column per database segment.
 * No function here prints or aborts; all are reentrant (one tseg_store per thread).
 */
#ifndef TSEG_SEGMENT_H
#define TSEG_SEGMENT_H

#include "tseg_core.h"
#include "tseg_describe.h"
#include "tseg_index.h"
#include "tseg_mesh.h"
#include "tseg_oversegment.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ================================================================ sparse reconstruction */

typedef struct tseg_sparse_params {
    /*
     * Descriptor preprocessing, applied identically to every column of X and every candidate
     * Y: each of the three descriptor blocks (D2 histogram, SDF histogram, 7 context values)
     * is multiplied by its weight, then (normalize != 0) the whole vector is scaled to unit
     * Euclidean norm. With unit vectors and nonnegative weights E lies in [0, 1] and lambda
     * has a scale-free meaning.
     */
    double block_weight[3];
    int normalize;
    /*
     * Standardize each dimension over the dictionary's columns before the block weights:
     * subtract the mean, divide by the standard deviation times sqrt(dims). Raw descriptors
     * are dominated by the box ratios (values 1-10 against histogram entries of ~0.03), and as
     * positive vectors they are all nearly parallel; standardized, each dimension counts by its
     * spread among the database segments.
     */
    int standardize;
    /*
     * L2 pruning (Sec. 4.1): ridge regression with mu = ridge * trace(X X^T) / dims, i.e. a
     * fraction of the mean eigenvalue of X X^T (scale-free). Without the ridge, X (79 x N,
     * N > 79) spans the whole space and every candidate reconstructs exactly.
     */
    double ridge;
    double keep_fraction; /* Sec. 4.1: "retain top 20%" */
    int32_t keep_min;     /* keep at least this many (tiny candidate sets) */
    /* L1 (Eq. 1). */
    double lambda;
    int nonnegative;      /* 1: beta >= 0 (weights are similarities; labeling ranks them) */
    int path_steps;       /* warm-started lambda path from lambda_max down to lambda */
    int max_sweeps;       /* coordinate-descent sweeps per path step */
    double tolerance;     /* stop when the largest objective decrease of a sweep < tol */
} tseg_sparse_params;

void tseg_sparse_params_init(tseg_sparse_params *params);

/* Opaque: the preprocessed X, its Gram matrix X^T X and the ridge factor of X X^T + mu I. */
typedef struct tseg_sparse_dictionary tseg_sparse_dictionary;

/*
 * Build the dictionary from descriptors [n_columns*dims] (column j at j*dims). Copies and
 * preprocesses them (params->block_weight, params->normalize; the block weights assume
 * dims == TSEG_DESCRIBE_DIMS, other dims use weight 1). Columns that are zero after
 * preprocessing never receive weight. The params are copied into the dictionary.
 * TSEG_INVAL for n_columns < 1 or dims < 1, TSEG_NUMERIC for NaN/inf input.
 */
tseg_status tseg_sparse_dictionary_create(const double *descriptors, int32_t n_columns,
                                          int32_t dims, const tseg_sparse_params *params,
                                          tseg_sparse_dictionary **out_dict, tseg_error *err);
void tseg_sparse_dictionary_destroy(tseg_sparse_dictionary *dict);
int32_t tseg_sparse_dictionary_columns(const tseg_sparse_dictionary *dict);

/*
 * Ridge (L2) reconstruction errors ||y - X b||^2 with b = (X^T X + mu I)^-1 X^T y, for
 * n candidates Y [n*dims] (preprocessed like the columns). Uses the identity
 * y - X b = mu (X X^T + mu I)^-1 y, so one dims x dims Cholesky factor, computed once in
 * tseg_sparse_dictionary_create, serves every candidate. out_errors [n]. A candidate that is
 * zero after preprocessing gets error 1 (nothing reconstructed of a unit vector).
 */
tseg_status tseg_sparse_l2_errors(const tseg_sparse_dictionary *dict, const double *Y, int32_t n,
                                  double *out_errors, tseg_error *err);

/*
 * Segment pruning (Sec. 4.1): out_keep [n] = 1 for the ceil(keep_fraction * n) (at least
 * keep_min) candidates with the smallest errors (ties by index) and for every is_forced[i]
 * (is_forced may be NULL). Returns the number kept.
 */
int32_t tseg_sparse_prefilter(const double *l2_errors, const uint8_t *is_forced, int32_t n,
                              const tseg_sparse_params *params, uint8_t *out_keep);

/* The L1 solution of one candidate: E_i and its sparse beta. Owned arrays. */
typedef struct tseg_sparse_code {
    double energy;       /* E_i of Eq. 1: residual + lambda * ||beta||_1 */
    double residual;     /* ||Y_i - X beta||^2 (preprocessed vectors) */
    int32_t n_nonzero;
    int32_t *indices;    /* [n_nonzero] dictionary columns, by decreasing weight (ties: index) */
    double *weights;     /* [n_nonzero] beta at those columns */
    int32_t sweeps;      /* coordinate-descent sweeps used (diagnostics) */
} tseg_sparse_code;

/*
 * Solve Eq. 1 for n candidates Y [n*dims] by coordinate descent on the precomputed Gram
 * matrix, with an active set and a warm-started lambda path. out_codes [n] (zeroed or freed
 * by the caller before; free with tseg_sparse_codes_free). Deterministic.
 */
tseg_status tseg_sparse_l1_solve(const tseg_sparse_dictionary *dict, const double *Y, int32_t n,
                                 tseg_sparse_code *out_codes, tseg_error *err);
void tseg_sparse_codes_free(tseg_sparse_code *codes, int32_t n);

/* ================================================================ selection ILP */

typedef struct tseg_select_params {
    /*
     * Eq. 2: the per-segment reward. Costs are error_weight * E_i - alpha. The paper's
     * alpha = 1.5 presumes its own E scale; with unit-normalised descriptors E lies in
     * [0, 1], so error_weight rescales E to the scale alpha was chosen for (see the value and
     * its measurement in select.c's params_init).
     */
    double alpha;
    double error_weight;
    int32_t fixed_k;      /* Eq. 5: 0 = off; otherwise the number of segments */
    /*
     * Without fixed_k: optional bounds k_lower <= sum x_i <= k_upper on Eq. 2 (0 = none); if
     * no cover satisfies them the count is left free (warning).
     */
    int32_t k_lower, k_upper;
    double time_limit;    /* seconds for glp_intopt */
} tseg_select_params;

void tseg_select_params_init(tseg_select_params *params);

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

/*
 * Eq. 2-6: choose candidates that cover each of n_patches patches exactly once, minimising
 * sum x_i (error_weight * energies[i] - alpha) (the alpha term dropped when k is fixed).
 * Candidates are patch sets in CSR form: candidate i covers seg_patches[seg_start[i] ..
 * seg_start[i+1]) (patch ids in 0..n_patches-1, no duplicates inside a candidate).
 *
 * fallback [n_fallback] (may be NULL) lists candidates known to form a cover (e.g. the whole
 * components); it is returned, with a warning through rep, if GLPK finds no solution in the
 * time limit. With fixed k unreachable, the nearest reachable k is used (warning,
 * k_adjusted = 1). TSEG_INFEASIBLE only when no exact cover exists at all and no fallback
 * is given. out_selection is owned by the caller (tseg_selection_free).
 */
tseg_status tseg_select_solve(int32_t n_patches, int32_t n_candidates, const int32_t *seg_start,
                              const int32_t *seg_patches, const double *energies,
                              const int32_t *fallback, int32_t n_fallback,
                              const tseg_select_params *params, const tseg_reporter *rep,
                              tseg_selection *out_selection, tseg_error *err);
void tseg_selection_free(tseg_selection *selection);

/* ================================================================ labeling ILP */

#define TSEG_LABEL_POSITION_DIMS 2

typedef struct tseg_label_params {
    double other_label_cost;    /* Eq. 7: W_i^j for labels not among the top 2 (1e3) */
    double nonadjacent_penalty; /* Eq. 7: W_ij^pq for label pairs never adjacent */
    /*
     * W_ij^pp for two adjacent segments with the same label. In a labeled segmentation two
     * touching parts never share a label, so a small penalty breaks ties like upper/lower arm
     * (0 = the paper: same labels are always compatible).
     */
    double same_label_penalty;
    /* Unary from every labeled weight (1: cost 1 - the label's share of the weight; 2: the
       paper's top-two form over the two labels with the largest summed weight) instead of
       the paper's two largest single weights (0). */
    int vote_all_weights;
    /* W_ij^pq for ANY two segments (adjacent or not) whose labels p != q never occur together
       in one retrieved shape's labeling (0 = the paper: only adjacent pairs interact). */
    double cooccur_penalty;
    /* Weights of retrieved shape r (rank 0 = nearest) scaled by 1 / (r + 1)^rank_power before
       the unary costs are formed (0 = the paper: unscaled). */
    double rank_power;
    /* The codes the unary costs come from: re-solved with this Eq. 1 lambda (0 = the
       sparse params' lambda), standardize (1) and block weights (< 0 = the sparse params'
       weight); all at their defaults = the selection's codes are used as they are. */
    double lambda;
    int standardize;
    double block_weight[3];
    /* > 0: the label codes' descriptors get TSEG_LABEL_POSITION_DIMS more values, the
       segment's area-weighted mean and standard deviation of centricity over the mesh's mean
       centricity (where on the shape the part lies: extremities far, a torso central), each
       times this weight, for the database components and the output segments alike (needs
       label components, i.e. tseg_transfer_params_for_labeling). 0 = the paper's 79-D;
       default 1 (label.c). */
    double position_weight;
    /* 1: label only from the retrieved shapes of one stored category, the one whose columns
       carry the most area-weighted reconstruction weight; 2: the one whose columns alone
       reconstruct the segments best; 0 = the paper: all retrieved shapes. */
    int category_vote;
    double category_min_share; /* vote 1 applies only when the winner holds this share */
    /* > 0: the labeling ILP also pays this weight times sum_l |A_l - T_l|, A_l the area
       fraction of the output labeled l and T_l its mean area fraction over the retrieved
       labeled shapes (a chair's back, seat, legs and arms keep their proportions);
       0 = the paper's Eq. 8 (tseg_label_solve_global). */
    double area_prior;
    /* > 0: each segment beyond U_l carrying label l costs this much, U_l = the most connected
       components of label l in one retrieved shape (a hand has one thumb: five segments
       cannot all be "finger 1"); 0 = the paper's Eq. 8 (tseg_label_solve_global); default
       0.5 (label.c). */
    double count_penalty;
    /* > 0: the relational term (departure from Sec. 4.3). Every pair of output segments
       i, j (adjacent or not) assigned labels p, q pays relation_weight / (S - 1) times the
       mean, over the retrieved shapes holding a component labeled p and another labeled q,
       of min(1, min |d_ij - D_ab| over such components a, b): d_ij and D_ab the geodesic
       distances between the parts' centre faces over their mesh's mean centricity (pipeline.c
       relation_costs, also for the pairs no shape holds). Which finger is
       the thumb's neighbour, which plier half the jaw's, follows from where the parts lie
       relative to each other, which no per-segment descriptor sees. 0 = off = the paper's
       Eq. 8; default 10 (label.c). */
    double relation_weight;
    int relation_mode; /* 0: centre-to-centre distances; 1: mean distance of one part's faces
                          to the other part (pipeline.c part_distances) */
    int relation_min_segments; /* the term applies to labelings of at least this many
                                  segments (with 2 or 3, one or two pairs decide everything) */
    /* > 0: a label that carries some reconstruction weight of the segment but is not among
       its top two costs this (instead of other_label_cost), so that context (relation_weight)
       can reach it; 0 = the paper's Eq. 7. */
    double extra_label_cost;
    /* > 0: sibling labels. Two labels are siblings when, in the retrieved shapes, a part of
       one lies as close to a part of the other in the same shape (79-D descriptors, unit
       length) as parts of the same label in two different shapes lie to each other, times
       this ratio (the four fingers, the legs of an animal). With the relational term on
       (relation_min_segments), every sibling of a segment's top-two labels is opened at
       sibling_cost, so the parts' layout decides among look-alikes (pipeline.c
       open_sibling_labels). 0 = off; default 1 (label.c). */
    double sibling_ratio;
    double sibling_cost;
    int sibling_min_group; /* a label's siblings open only when it has at least this many
                              look-alikes counting itself (3: fingers yes, a bird's wing and
                              tail no) */
    /* Nearest-part votes (departure from Eq. 7; pipeline.c nearest_part_shares): every
       retrieved shape votes for the labels of its parts nearest to the segment (softness
       nearest_tau), giving each label a share v_l. 0 = the paper: the two largest
       reconstruction weights alone; 1: the two largest shares alone, in Eq. 7's form;
       2: Eq. 7's two labels, cost (1 - nearest_mix) * Eq. 7's + nearest_mix * (1 - v_l);
       3 (default, label.c): as 2 over Eq. 7's two labels and the two largest shares of at
       least nearest_floor (Eq. 7's cost counted as 1 for a label outside its two). */
    int unary_mode;
    double nearest_tau;
    double nearest_mix;
    double nearest_floor;
    /* Rigid-registration votes (departure from Sec. 4.3; spatial.c, pipeline.c
       spatial_unary): each retrieved shape registered onto the query votes, with weight
       exp(-(fit / best fit - 1) / spatial_tau), for the label of its nearest point to each
       query sample; a segment's share s_l of label l is its samples' vote for l. Costs become
       (1 - spatial_weight) * the cost so far (1 for a label it did not allow)
       + spatial_weight * (1 - s_l) for the labels allowed so far and those of share at
       least spatial_floor. 0 = off. */
    double spatial_weight;
    double spatial_tau;
    double spatial_floor;
    /* > 0 (in (0.5, 1]): after the ILP, a patch of the initial segmentation whose votes give
       one other label a share >= spatial_refine and its current label <= 1 - spatial_refine
       takes that label (face labels only; pipeline.c spatial_refine). 0 = off. */
    double spatial_refine;
    double time_limit;          /* seconds */
} tseg_label_params;

void tseg_label_params_init(tseg_label_params *params);

/*
 * Rigid-registration label evidence (spatial.c; departure from Sec. 4.3): a shape's surface
 * samples in its own principal frame (centred, principal axes, unit RMS radius), in
 * canonical face order, at most max_points of them (0: all; every ceil(n / max_points)-th
 * otherwise), each with its face and, when face_label is given, that face's label. Free
 * with tseg_spatial_cloud_free. TSEG_NUMERIC for a mesh whose samples span no volume.
 */
#define TSEG_SPATIAL_CHAMFER_POINTS 500 /* points of each cloud in the orientation search */
#define TSEG_SPATIAL_ICP_POINTS 1000    /* query points in each ICP step */
#define TSEG_SPATIAL_ICP_ITERATIONS 10
#define TSEG_SPATIAL_REFERENCE_POINTS 2000 /* points kept of a retrieved shape */
typedef struct tseg_spatial_cloud {
    int32_t n;
    double *points;  /* [n*3] */
    int32_t *faces;  /* [n] */
    int32_t *labels; /* [n] or NULL */
} tseg_spatial_cloud;
tseg_status tseg_spatial_cloud_build(const tseg_describe_context *ctx, const int32_t *face_label,
                                     int32_t max_points, tseg_spatial_cloud *out,
                                     tseg_error *err);
void tseg_spatial_cloud_free(tseg_spatial_cloud *cloud);
/* Register query onto ref: the best of the 48 signed axis permutations by chamfer distance,
   refined by ICP. out_map [12]: x -> out_map[9 + b] + sum_a out_map[3 a + b] x_a; out_fit
   the final symmetric chamfer distance (mean squared, in unit-RMS units). */
tseg_status tseg_spatial_register(const tseg_spatial_cloud *query, const tseg_spatial_cloud *ref,
                                  double out_map[12], double *out_fit, tseg_error *err);
/* out_labels [query->n]: the label of ref's point nearest to each mapped query point. */
tseg_status tseg_spatial_transfer(const tseg_spatial_cloud *query, const double map[12],
                                  const tseg_spatial_cloud *ref, int32_t *out_labels,
                                  tseg_error *err);

/*
 * Unary costs W_i^j of Eq. 7 for n_segments segments over n_labels labels from their L1
 * codes: with beta_1 >= beta_2 the two largest weights on columns that carry a label
 * (column_labels[col] >= 0; labels in 0..n_labels-1), label l_1 costs beta_2/(beta_1+beta_2)
 * and l_2 costs beta_1/(beta_1+beta_2) - the larger weight gets the LOWER cost (the paper's
 * printed assignment is inverted; see label.c). Same label twice: cost 0. One labeled
 * weight: cost 0 for its label. Every other label: params->other_label_cost.
 * out_unary [n_segments*n_labels]. Returns the number of segments that had no labeled
 * weight at all (all their labels cost other_label_cost).
 */
int32_t tseg_label_unary_from_codes(const tseg_sparse_code *codes, int32_t n_segments,
                                    const int32_t *column_labels, int32_t n_labels,
                                    const tseg_label_params *params, double *out_unary);
/* The same with every weight on column c multiplied by column_scale[c] (NULL: 1). */
int32_t tseg_label_unary_scaled(const tseg_sparse_code *codes, int32_t n_segments,
                                const int32_t *column_labels, const double *column_scale,
                                int32_t n_labels, const tseg_label_params *params,
                                double *out_unary);

/*
 * Eq. 8: choose one label per segment minimising sum unary + sum over adjacent segment pairs
 * (edges [n_edges*2]) of nonadjacent_penalty where compatible[p*n_labels+q] == 0.
 * compatible [n_labels*n_labels] may be NULL (everything compatible). out_labels
 * [n_segments], out_energy (may be NULL). Solved exactly with GLPK (falls back to the
 * best unary label per segment, TSEG_OK with a warning through rep, if GLPK fails).
 */
tseg_status tseg_label_solve(int32_t n_segments, int32_t n_labels, const double *unary,
                             int32_t n_edges, const int32_t *edges, const uint8_t *compatible,
                             const tseg_label_params *params, const tseg_reporter *rep,
                             int32_t *out_labels, double *out_energy, tseg_error *err);
/* The same with an explicit cost table per edge: edge_cost [n_edges*n_labels*n_labels],
   W^pq of edge t at (t*n_labels + p)*n_labels + q (p the label of edges[2t]). */
tseg_status tseg_label_solve_costs(int32_t n_segments, int32_t n_labels, const double *unary,
                                   int32_t n_edges, const int32_t *edges,
                                   const double *edge_cost, const tseg_label_params *params,
                                   const tseg_reporter *rep, int32_t *out_labels,
                                   double *out_energy, tseg_error *err);

/*
 * Inputs of the labeling ILP's global terms (any pointer may be NULL: that term is off).
 * label.area_prior: segment_area [n_segments] the segments' area fractions, label_target
 * [n_labels] each label's target area fraction; per label in play a row
 * sum_i a_i x_i^l - d_l^+ + d_l^- = T_l and area_prior * (d_l^+ + d_l^-) in the objective.
 * label.count_penalty: label_count [n_labels] how many segments may carry each label; per
 * label a row sum_i x_i^l - c_l <= U_l and count_penalty * c_l in the objective.
 */
typedef struct tseg_label_globals {
    const double *segment_area;
    const double *label_target;
    const double *label_count;
} tseg_label_globals;

/* tseg_label_solve_costs plus the global terms (globals NULL or weights 0: exactly it). */
tseg_status tseg_label_solve_global(int32_t n_segments, int32_t n_labels, const double *unary,
                                    int32_t n_edges, const int32_t *edges,
                                    const double *edge_cost, const tseg_label_globals *globals,
                                    const tseg_label_params *params, const tseg_reporter *rep,
                                    int32_t *out_labels, double *out_energy, tseg_error *err);

/*
 * Adjacent segment pairs of a per-face segmentation (face_segment [n_faces], ids
 * 0..n_segments-1): pairs (a < b) sharing at least one mesh edge, sorted. *out_edges
 * [*out_n_edges*2] owned (tseg_free).
 */
tseg_status tseg_segment_adjacency(const tseg_topology *topology, const int32_t *face_segment,
                                   int32_t n_segments, int32_t **out_edges,
                                   int32_t *out_n_edges);

/* ================================================================ the transfer pipeline */

typedef enum tseg_transfer_stage {
    TSEG_STAGE_PREPARE = 0, /* topology, describe context, signature of the query mesh */
    TSEG_STAGE_RETRIEVE,    /* top-k shapes, their segments (X), ks */
    TSEG_STAGE_PATCHES,
    TSEG_STAGE_CANDIDATES,
    TSEG_STAGE_DESCRIBE,    /* descriptors of every candidate */
    TSEG_STAGE_SCORE,       /* L2 pruning + L1 codes */
    TSEG_STAGE_SELECT,      /* the selection ILP, per-face segment ids */
    TSEG_STAGE_LABEL,       /* the labeling ILP */
    TSEG_STAGE_COUNT
} tseg_transfer_stage;

/* Stage name ("prepare", "retrieve", ...). */
const char *tseg_transfer_stage_name(tseg_transfer_stage stage);

typedef struct tseg_transfer_params {
    int32_t n_retrieve;      /* Sec. 3: top 10 */
    /*
     * Warn that the database may not explain the mesh when its nearest stored shape is
     * farther than this quantile of the stored shapes' own nearest-neighbour distances
     * (tseg_nn_index_spread); 0 = never warn.
     */
    double unexplained_quantile;
    /*
     * Category consensus of the retrieval (a departure from Sec. 3; 0 = off, the default;
     * labeling turns it on, see tseg_transfer_params_for_labeling): of the top n_retrieve
     * usable shapes, only those of the nearest one's stored category (and uncategorized
     * ones) are retrieved, so n_retrieved may be smaller.
     */
    int category_retrieval;
    /*
     * Category check (a departure from Sec. 3; turns category_retrieval on; 0 or 1 = off): the
     * transfer runs through select once for each of the first category_check distinct stored
     * categories among the top n_retrieve usable shapes, each time with only that category's
     * shapes (category_rank 0, 1, ...), and keeps the category whose selected segments
     * reconstruct best (see tseg_transfer_run and pipeline.c for the score). category_rank
     * is which category the consensus keeps (with category_retrieval): 0 = the nearest usable
     * shape's.
     */
    int category_check;
    int category_rank;
    /* Shapes per category in a trial of the check: its nearest category_check_shapes (0 = all
       of its shapes among the top n_retrieve, then the chosen trial is the result); with a
       limit the chosen category is rerun with all of its shapes. */
    int category_check_shapes;
    /* Retrieval keeps at most this many shapes (0 = no limit; set by the check's trials). */
    int category_shape_limit;
    /*
     * Which stored segmentations form X (bit 1 << tseg_segmentation_kind; 0 = all). The
     * benchmark transfer uses the human segmentations; labeling uses the labeled ones.
     */
    unsigned kind_mask;
    /*
     * Label columns of human segments (for labeling with a human-segmentation X): a human
     * segment takes the label covering most of its faces in the same shape's labeled
     * segmentation.
     */
    int infer_column_labels;
    double k_low, k_high;    /* Sec. 3: k in [0.5 k_q, 1.5 k_q] */
    /* k_q: each retrieved shape's mode segment count (1) or every segmentation's count (0) */
    int ks_from_modes;
    /* X only from human segmentations whose count is their shape's mode (1), or all (0) */
    int columns_mode_only;
    /*
     * X = the connected components of every label of the retrieved shapes' labeled
     * segmentations, each described with its own shape's context (one context per retrieved
     * shape), components under min_component_fraction of the area left out; k_q = the
     * number of components. Used for labeling (tseg_transfer_params_for_labeling).
     */
    int label_components;
    double min_component_fraction;
    int32_t max_k;           /* clamp on generated k (0 = n_patches) */
    tseg_describe_params describe;
    tseg_patch_params patches;
    tseg_candidate_params candidates;
    tseg_sparse_params sparse;
    tseg_select_params select; /* select.fixed_k: 0 = automatic k (Eq. 2), else Eq. 5 */
    /*
     * Eq. 2 balance. Only the threshold alpha / error_weight matters (a segment pays off when
     * its E is below it). energy_quantile in (0, 1) makes it relative to this mesh: the
     * selection uses error_weight = alpha / (that quantile of the kept candidates' E), so a
     * segment is rewarded when it reconstructs better than that fraction of the candidates.
     * 0 = use select.error_weight as given.
     */
    double energy_quantile;
    /*
     * Selection cost of candidate i: (area_i / total area)^energy_area_power * E_i. 0 is the
     * paper's Eq. 2 (every segment's E counts the same, whatever its size).
     */
    double energy_area_power;
    /* auto_k = TSEG_AUTO_K_RETRIEVED selects round(k_scale * k~) segments (1: k~ itself).
       Labeling, 35 leave-one-out PSB models: k_scale 1 / 1.25 / 1.5 / 2 -> recognition
       0.828 / 0.821 / 0.819 / 0.810 although the best label per segment would reach
       0.902 / 0.917 / 0.929 / 0.942: finer pieces are labeled worse. */
    double k_scale;
    /* k~'s weights: w_r = (rank + 1)^-k_rank_power (1: 1 / (rank + 1); 0: the plain mean;
       large: the nearest shape's count). */
    double k_rank_power;
    /*
     * Boundary term added to the selection cost (an extension of Eq. 2, see pipeline.c):
     * cost_i += boundary_weight * B_i with B_i = sum over the patch-graph edges e on the
     * boundary of candidate i of length(e) * (1 - P(e))^boundary_power / (total patch-graph
     * edge length), where P(e) is the fraction of the randomized segmentations (Sec. 3) that
     * cut e: the partition function of [GF08]. 0 = off (the paper).
     */
    double boundary_weight;
    double boundary_power;
    /* P(e) of the boundary term from the generated segmentations of at most
       round(boundary_k_factor k~) segments only (0 = all of them). Default 1.5 (the bounded
       Eq. 2's upper bound); 0 for labeling (tseg_transfer_params_for_labeling). */
    double boundary_k_factor;
    /*
     * Boundary prior (a departure from Sec. 4.2; describe/boundary.c, pipeline.c): with
     * weight w > 0, every candidate's cost gains -w r_i, r_i the mean likelihood ratio, along
     * its boundary, that the retrieved shapes' humans cut at an edge of that kind (edge cells
     * by dihedral angle, shape diameter and centricity; the statistics are stored at ingest,
     * sql/003_boundary_stats.sql), and Eq. 2's alpha becomes boundary_prior_alpha. Cells are
     * smoothed towards the overall rate with boundary_prior_smoothing (in units of a shape's
     * total edge length) per retrieved shape. Off (warning) when no retrieved shape has
     * statistics; 0 = off (the paper). Default 0.4 / 0.4 / 0.002, for labeling too.
     * Measurements in pipeline.c.
     */
    double boundary_prior_weight;
    double boundary_prior_alpha;
    double boundary_prior_smoothing;
    /*
     * Thickness contrast (a departure from Sec. 4.2; pipeline.c contrast_scores): with weight
     * w > 0 every candidate's cost gains -w c_i, c_i = |mean log shape diameter of the
     * candidate - that of the patches just outside it| (area-weighted; 0 for a whole
     * component): people cut where parts of different thickness meet (a leg and the seat, an
     * arm and the torso), not through a part of uniform thickness. Default 1.5, for labeling
     * too; 0 = off (the paper). Measurements in pipeline.c.
     */
    double contrast_weight;
    /*
     * Cut prior (a departure from Sec. 3; pipeline.c cut_prior_weights): the randomized cuts
     * run on the patch graph with every edge's weight times r^-gamma, gamma = cut_prior_power
     * and r the boundary prior's mean likelihood ratio along that patch boundary, so the
     * candidates follow where the retrieved shapes' humans cut. Needs the stored boundary
     * statistics (as the boundary prior; without them the cuts are the paper's). Default 0.5,
     * 0 for labeling (tseg_transfer_params_for_labeling); 0 = off (the paper). Measurements
     * in pipeline.c.
     */
    double cut_prior_power;
    /* Patch prior (pipeline.c tseg_transfer_patches): the same for the normalized-cut patches,
       every mesh edge's affinity times r^-gamma with r its cell's ratio. 0 = off (the paper). */
    double patch_prior_power;
    /*
     * Consensus selection (segment/consensus.c, an alternative to Eq. 2's energies): when
     * consensus is 1 the selection ILP minimises each candidate's expected Rand disagreement
     * with the generated segmentations (tseg_consensus_costs), every segmentation weighted by
     * how well the database reconstructs it (tseg_consensus_weights with the L2 errors of
     * Sec. 4.1, temperature consensus_temperature), alpha and the boundary term unused; the
     * k bounds or fixed k apply as with Eq. 2. 0 = the energies of Eq. 2 (plus the boundary
     * term above). Measurements in pipeline.c.
     */
    int consensus;
    double consensus_temperature;
    double consensus_theta;
    /* consensus 2: the Eq. 2 cost (with the boundary term) plus consensus_weight times the
       consensus cost, in the units of select.error_weight * E. */
    double consensus_weight;
    /*
     * Automatic k (select.fixed_k == 0), with k~ = the rank-weighted mean (weights 1/(rank+1),
     * see k_rank_power)
     * of the retrieved shapes' mode segment counts, rounded: TSEG_AUTO_K_EQ2 is the paper's Eq. 2 alone; TSEG_AUTO_K_BOUNDED adds
     * round(k_low k~) <= sum x_i <= round(k_high k~), the range the candidates were generated
     * for (Sec. 3); TSEG_AUTO_K_RETRIEVED uses Eq. 5 with k = k~. Default: bounded (with
     * the boundary term it beat k~, see pipeline.c).
     */
    int auto_k;
    tseg_label_params label;
} tseg_transfer_params;

enum { TSEG_AUTO_K_EQ2 = 0, TSEG_AUTO_K_BOUNDED = 1, TSEG_AUTO_K_RETRIEVED = 2 };

/* Fill defaults (the sub-params through their own _params_init) and seeds from seed. */
void tseg_transfer_params_init(tseg_transfer_params *params, uint64_t seed);

/*
 * Switch initialised params to the labeling setting (Sec. 4.3, `transeg label`): X holds
 * the segments whose labels the labeling step needs (see pipeline.c for the choice).
 */
void tseg_transfer_params_for_labeling(tseg_transfer_params *params);

#define TSEG_TRANSFER_MAX_WARNINGS 8
#define TSEG_TRANSFER_MAX_CATEGORY_TRIALS 8
#define TSEG_CATEGORY_NAME_SIZE 64

/* One category tried by the category check (tseg_transfer_params.category_check). */
typedef struct tseg_category_trial {
    char category[TSEG_CATEGORY_NAME_SIZE];
    int32_t n_retrieved;   /* shapes of that category among the top n_retrieve */
    double distance;       /* signature distance of its nearest shape */
    int32_t n_segments;    /* of the selected segmentation */
    double area_energy;    /* sum over selected segments of area fraction * E_i (Eq. 1) */
    double mean_energy;    /* unweighted mean of E_i over the selected segments */
    double area_residual;  /* as area_energy with the residual ||Y_i - X beta||^2 alone */
    double objective;      /* Eq. 2 at the selection */
    int ok;                /* 0: the trial failed (its error became a warning) */
} tseg_category_trial;
#define TSEG_TRANSFER_WARNING_SIZE 200

/*
 * The whole state of one transfer: every stage's result lives here as plain arrays, so a
 * caller can run stages one at a time, inspect or store them, and time each. Create with
 * tseg_transfer_init, free with tseg_transfer_free. Not shared between threads.
 */
typedef struct tseg_transfer {
    tseg_transfer_params params;
    const tseg_mesh *mesh;   /* borrowed query mesh */
    /* prepare */
    tseg_topology topology;
    tseg_describe_context *context;
    double signature[TSEG_SIGNATURE_DIMS];
    /* retrieve */
    int32_t n_retrieved;
    int32_t n_categories_seen;   /* distinct stored categories among the top n_retrieve usable
                                    shapes (set by retrieve with category_retrieval) */
    char retrieved_category[TSEG_CATEGORY_NAME_SIZE]; /* the category kept ("" = none) */
    int64_t *retrieved_ids;      /* [n_retrieved] shape ids, nearest first */
    double *retrieved_distances; /* [n_retrieved] */
    char **retrieved_names;      /* [n_retrieved] shape names (owned) */
    int64_t excluded_shape_id;   /* left out of retrieval and of the label adjacency (0 none) */
    tseg_segment_set segments;   /* X: segments of the retrieved shapes (kind_mask) */
    double *column_position;     /* [segments.n * TSEG_LABEL_POSITION_DIMS] unweighted
                                    position values of the label components (label.
                                    position_weight), else NULL */
    double *column_area;         /* [segments.n] area fraction of its shape of each label
                                    component (label.area_prior), else NULL */
    double *column_relation;     /* [segments.n^2] geodesic distance between two label
                                    components of one shape over its mean centricity
                                    (label.relation_mode), NAN for components of different
                                    shapes (label.relation_weight), else NULL */
    tseg_spatial_cloud *spatial; /* [n_retrieved] the retrieved shapes' labeled clouds (store
                                    label ids; n = 0 for a shape without labels or whose
                                    samples span no volume), NULL when label.spatial_weight
                                    and label.spatial_refine are both 0 */
    int32_t n_spatial;           /* entries of spatial */
    int32_t *column_labels;      /* [segments.n] local label 0..n_labels-1 or -1 */
    int32_t n_labels;            /* labels seen among the columns */
    int32_t *label_global;       /* [n_labels] store label id of each local label */
    char **label_names;          /* [n_labels] (owned) */
    int32_t n_ks;
    int32_t *ks;                 /* [n_ks] target segment counts for randomized cuts */
    int32_t *kq;                 /* [n_retrieved] mode segment count of each retrieved shape */
    double *boundary_ratio;      /* [TSEG_BOUNDARY_CELLS] the boundary prior's P(c) / p0 over
                                    the retrieved shapes, NULL when the prior is off */
    int32_t n_prior_shapes;      /* retrieved shapes that had boundary statistics */
    /* patches, candidates */
    tseg_patches patches;
    tseg_candidates candidates;
    /* describe */
    double *candidate_descriptors; /* [candidates.n_segments*TSEG_DESCRIBE_DIMS] */
    /* score */
    tseg_sparse_dictionary *dictionary; /* X of Eq. 1 from segments (built by score or
                                           set_segmentation) */
    double *l2_errors;           /* [n_candidates] */
    uint8_t *is_kept;            /* [n_candidates] */
    int32_t n_kept;
    tseg_sparse_code *codes;     /* [n_candidates]; only kept entries are filled */
    /* select */
    tseg_selection selection;    /* candidate indices */
    double error_weight_used;    /* select.error_weight after energy_quantile */
    double *boundary_weakness;   /* [n_candidates] B_i of the boundary term (select; NULL when
                                    boundary_weight == 0) */
    double *contrast;            /* [n_candidates] c_i of the thickness contrast (select; NULL
                                    when contrast_weight is 0) */
    double *boundary_prior;      /* [n_candidates] r_i of the boundary prior (select; NULL when
                                    the prior is off) */
    int32_t k_retrieved;         /* k~: rank-weighted mean of kq, rounded (set by select) */
    int32_t n_references;        /* oracle references (tseg_transfer_set_references), borrowed */
    const int32_t *const *references;
    int32_t n_segments;
    int32_t *face_segment;       /* [n_faces] output ids 0..n_segments-1, original face order */
    int32_t *segment_candidate;  /* [n_segments] candidate behind each output segment, or -1
                                    when the segmentation was given (tseg_transfer_set_segmentation) */
    tseg_sparse_code *segment_codes; /* [n_segments] codes of the output segments */
    /* label */
    int32_t *segment_label;      /* [n_segments] local label id */
    int32_t *face_label;         /* [n_faces] local label id */
    double label_energy;
    double label_ilp_seconds;    /* the labeling ILP alone (the stage also loads adjacency) */
    /* category check (tseg_transfer_run with params.category_check > 1) */
    int32_t n_category_trials;
    tseg_category_trial category_trials[TSEG_TRANSFER_MAX_CATEGORY_TRIALS];
    int32_t category_chosen;     /* index into category_trials, -1 = no check ran */
    /* bookkeeping */
    int stage_done[TSEG_STAGE_COUNT];
    double stage_seconds[TSEG_STAGE_COUNT];
    int32_t n_warnings;
    char warnings[TSEG_TRANSFER_MAX_WARNINGS][TSEG_TRANSFER_WARNING_SIZE];
} tseg_transfer;

/* Start a transfer of mesh (borrowed; must outlive tx). params copied (NULL = defaults). */
tseg_status tseg_transfer_init(tseg_transfer *tx, const tseg_mesh *mesh,
                               const tseg_transfer_params *params, tseg_error *err);
void tseg_transfer_free(tseg_transfer *tx);

/* The stages, in order; each requires the previous ones (TSEG_INVAL otherwise). rep may be
   NULL. Each records its wall time in tx->stage_seconds. */
tseg_status tseg_transfer_prepare(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
/*
 * Top n_retrieve shapes by signature, skipping exclude_shape_id (leave-one-out; 0 = none),
 * with params.category_retrieval only those of the nearest one's category (see
 * tseg_transfer_params), and their segments of params.kind_mask. Retrieved shapes with no such segmentation are
 * skipped (they cannot contribute columns) with a warning. ks: for every k_q (each retrieved
 * shape's mode segment count, or every segmentation's count, see ks_from_modes), the integers
 * round(k_low k_q)..round(k_high k_q), plus select.fixed_k when set. TSEG_NOTFOUND if no retrieved shape has segments.
 */
tseg_status tseg_transfer_retrieve(tseg_transfer *tx, tseg_store *store,
                                   const tseg_nn_index *index, int64_t exclude_shape_id,
                                   const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_patches(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_candidates(tseg_transfer *tx, const tseg_reporter *rep,
                                     tseg_error *err);
tseg_status tseg_transfer_describe(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_score(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_transfer_select(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
/*
 * Benchmark oracle: with n_references > 0 face segmentations of this mesh (borrowed; they
 * must outlive the selection), tseg_transfer_select scores the kept candidates by their
 * Rand disagreement with them (tseg_consensus_reference_costs) instead of Eq. 2, within the
 * same k bounds or fixed k: the best segmentation the candidates allow. 0 switches it off.
 * Clears any earlier selection.
 */
tseg_status tseg_transfer_set_references(tseg_transfer *tx, int32_t n_references,
                                         const int32_t *const *references, tseg_error *err);
/*
 * Label the output segmentation (from tseg_transfer_select or
 * tseg_transfer_set_segmentation). Needs the store for the label adjacency. TSEG_NOTFOUND
 * when no column of X carries a label.
 */
tseg_status tseg_transfer_label(tseg_transfer *tx, tseg_store *store, const tseg_reporter *rep,
                                tseg_error *err);

/*
 * Instead of patches..select: take a given segmentation (face_segment [n_faces], ids
 * 0..n_segments-1), describe its segments with the query's context and reconstruct them
 * (L1 codes) so that tseg_transfer_label can run. Requires prepare and retrieve.
 */
tseg_status tseg_transfer_set_segmentation(tseg_transfer *tx, const int32_t *face_segment,
                                           int32_t n_segments, const tseg_reporter *rep,
                                           tseg_error *err);

/*
 * Everything from prepare to select (and label when with_labels != 0). With
 * params.category_check > 1 (category_retrieval then on), retrieve..select run once per
 * category tried (tx->category_trials) and tx ends with the chosen category's result; a
 * failed trial other than the first is a warning, not an error. stage_seconds then sum every
 * trial.
 */
tseg_status tseg_transfer_run(tseg_transfer *tx, tseg_store *store, const tseg_nn_index *index,
                              int64_t exclude_shape_id, int with_labels,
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
