/*
 * segment_int.h - what the files of segment/ share: the solvers behind the transfer's stages
 * (sparse reconstruction, selection ILP, labeling ILP, rigid registration, the oracle costs,
 * the eigen-solver and the normalized cuts of the patches) and the transfer's internal
 * helpers. Not installed; the tests include it too.
 *
 * References: method paper Sec. 4.1 (Eq. 1), Sec. 4.2 (Eq. 2-6), Sec. 4.3 (Eq. 7-8).
 */
#ifndef TSEG_SEGMENT_INT_H
#define TSEG_SEGMENT_INT_H

#include "tseg_segment.h"

#include <stdint.h>

/* ================================================================ sparse.c (Sec. 4.1) */

/*
 * Build the dictionary X from descriptors [n_columns*dims] (column j at j*dims): copied and
 * scaled to unit Euclidean norm (columns that are zero stay zero and never receive weight).
 * The params are copied. TSEG_INVAL for n_columns < 1 or dims < 1, TSEG_NUMERIC for NaN/inf.
 */
tseg_status tseg_sparse_dictionary_create(const double *descriptors, int32_t n_columns,
                                          int32_t dims, const tseg_sparse_params *params,
                                          tseg_sparse_dictionary **out_dict, tseg_error *err);
void tseg_sparse_dictionary_destroy(tseg_sparse_dictionary *dict);
int32_t tseg_sparse_dictionary_columns(const tseg_sparse_dictionary *dict);

/*
 * Ridge (L2) reconstruction errors ||y - X b||^2, b = (X^T X + mu I)^-1 X^T y, for n
 * candidates Y [n*dims] (unit-normalised like the columns), through the identity
 * y - X b = mu (X X^T + mu I)^-1 y: one dims x dims Cholesky factor serves every candidate.
 * out_errors [n]; a zero candidate gets error 1.
 */
tseg_status tseg_sparse_l2_errors(const tseg_sparse_dictionary *dict, const double *Y, int32_t n,
                                  double *out_errors, tseg_error *err);

/*
 * Segment pruning (Sec. 4.1): out_keep [n] = 1 for the ceil(keep_fraction * n) (at least
 * keep_min) candidates with the smallest errors (ties by index) and for every is_forced[i]
 * (may be NULL). Returns the number kept.
 */
int32_t tseg_sparse_prefilter(const double *l2_errors, const uint8_t *is_forced, int32_t n,
                              const tseg_sparse_params *params, uint8_t *out_keep);

/*
 * Eq. 1 for n candidates Y [n*dims]: the exact nonnegative minimiser by an active-set method
 * (Lawson & Hanson's NNLS) on the Gram matrix. out_codes [n] (zeroed by the caller; free
 * with tseg_sparse_codes_free). Deterministic.
 */
tseg_status tseg_sparse_l1_solve(const tseg_sparse_dictionary *dict, const double *Y, int32_t n,
                                 tseg_sparse_code *out_codes, tseg_error *err);

/* ================================================================ select.c (Sec. 4.2) */

/*
 * Eq. 2-6: choose candidates that cover each of n_patches patches exactly once, minimising
 * sum x_i (error_weight * energies[i] - alpha) (the alpha term dropped when k is fixed).
 * Candidate i covers seg_patches[seg_start[i] .. seg_start[i+1]) (patch ids, no duplicates).
 * fallback [n_fallback] (may be NULL) is a known cover, returned with a warning if GLPK finds
 * nothing in the time limit. A fixed k that cannot be reached becomes the nearest reachable
 * one (warning, k_adjusted). TSEG_INFEASIBLE only when no exact cover exists and no fallback
 * is given. out_selection owned by the caller (tseg_selection_free).
 */
tseg_status tseg_select_solve(int32_t n_patches, int32_t n_candidates, const int32_t *seg_start,
                              const int32_t *seg_patches, const double *energies,
                              const int32_t *fallback, int32_t n_fallback,
                              const tseg_select_params *params, const tseg_reporter *rep,
                              tseg_selection *out_selection, tseg_error *err);

/* ================================================================ label.c (Sec. 4.3) */

/* Eq. 7's cost of a label outside a segment's top two ("a large value 1e3"). */
#define TSEG_LABEL_OTHER_COST 1e3

/*
 * Unary costs W_i^j of Eq. 7 for n_segments segments over n_labels labels from their L1
 * codes: with beta_1 >= beta_2 the two largest weights on labeled columns (column_labels[col]
 * in 0..n_labels-1), label l_1 costs beta_2/(beta_1+beta_2) and l_2 beta_1/(beta_1+beta_2)
 * (the larger weight gets the lower cost; label.c on the paper's inverted print). Same label
 * twice or one labeled weight: cost 0 for it. Every other label: TSEG_LABEL_OTHER_COST.
 * out_unary [n_segments*n_labels]. Returns the number of segments without labeled weight.
 */
int32_t tseg_label_unary_from_codes(const tseg_sparse_code *codes, int32_t n_segments,
                                    const int32_t *column_labels, int32_t n_labels,
                                    double *out_unary);

/*
 * Eq. 8 with a cost table per segment pair: choose one label per segment minimising
 * sum unary + sum over pairs t (edges [n_edges*2]) of edge_cost[(t*L + p)*L + q] (p the label
 * of edges[2t]) + count_penalty * the segments beyond label_count[l] per label (label_count
 * [n_labels] may be NULL: no count term). Exact with GLPK; falls back to the best unary label
 * per segment (TSEG_OK, warning through rep) when GLPK fails. out_labels [n_segments],
 * out_energy may be NULL.
 */
tseg_status tseg_label_solve_costs(int32_t n_segments, int32_t n_labels, const double *unary,
                                   int32_t n_edges, const int32_t *edges, const double *edge_cost,
                                   const double *label_count, const tseg_label_params *params,
                                   const tseg_reporter *rep, int32_t *out_labels,
                                   double *out_energy, tseg_error *err);

/* The paper's Eq. 8: adjacent pairs pay nonadjacent_penalty where compatible[p*L+q] == 0
   (compatible NULL: everything compatible). */
tseg_status tseg_label_solve(int32_t n_segments, int32_t n_labels, const double *unary,
                             int32_t n_edges, const int32_t *edges, const uint8_t *compatible,
                             const tseg_label_params *params, const tseg_reporter *rep,
                             int32_t *out_labels, double *out_energy, tseg_error *err);

/*
 * Adjacent segment pairs of a per-face segmentation (face_segment [n_faces], ids
 * 0..n_segments-1): pairs (a < b) sharing at least one mesh edge, sorted. *out_edges
 * [*out_n_edges*2] owned (tseg_free).
 */
tseg_status tseg_segment_adjacency(const tseg_topology *topology, const int32_t *face_segment,
                                   int32_t n_segments, int32_t **out_edges, int32_t *out_n_edges);

/* ================================================================ spatial.c */

#define TSEG_SPATIAL_CHAMFER_POINTS 500 /* points of each cloud in the orientation search */
#define TSEG_SPATIAL_ICP_POINTS 1000    /* query points in each ICP step */
#define TSEG_SPATIAL_ICP_ITERATIONS 10
#define TSEG_SPATIAL_REFERENCE_POINTS 2000 /* points kept of a retrieved shape */

/*
 * A shape's surface samples in its own principal frame (centred, principal axes, unit RMS
 * radius), in canonical face order, at most max_points of them (0: all; every
 * ceil(n / max_points)-th otherwise), each with its face and, when face_label is given, that
 * face's label. Free with tseg_spatial_cloud_free. TSEG_NUMERIC when the samples span no
 * volume.
 */
tseg_status tseg_spatial_cloud_build(const tseg_describe_context *ctx, const int32_t *face_label,
                                     int32_t max_points, tseg_spatial_cloud *out, tseg_error *err);
/* Register query onto ref: the best of the 48 signed axis permutations by chamfer distance,
   refined by ICP. out_map [12]: x -> out_map[9 + b] + sum_a out_map[3 a + b] x_a; out_fit
   the final symmetric chamfer distance (mean squared, in unit-RMS units). */
tseg_status tseg_spatial_register(const tseg_spatial_cloud *query, const tseg_spatial_cloud *ref,
                                  double out_map[12], double *out_fit, tseg_error *err);
/* out_labels [query->n]: the label of ref's point nearest to each mapped query point. */
tseg_status tseg_spatial_transfer(const tseg_spatial_cloud *query, const double map[12],
                                  const tseg_spatial_cloud *ref, int32_t *out_labels,
                                  tseg_error *err);

/* ================================================================ oracle.c */

/*
 * The benchmark oracle's selection costs: out_cost [n_segments] of every candidate, the
 * area-weighted mean over the n_references face segmentations (references[r] [n_faces]) of
 * the candidate's Rand disagreement with each (pairs of its faces split by the reference plus
 * pairs it cuts that the reference joins), so that the cover minimising their sum is the one
 * closest to the humans in Rand distance. TSEG_INVAL for bad references.
 */
tseg_status tseg_oracle_costs(const tseg_patches *patches, const tseg_candidates *candidates,
                              int32_t n_references, const int32_t *const *references,
                              double *out_cost, tseg_error *err);

/* ================================================================ the transfer's internals */

/* The reporter a stage hands to its solvers: warnings are kept in tx->warnings and
   forwarded, like progress, to the caller's reporter. */
typedef struct tseg_tx_reporter {
    tseg_reporter rep;
    tseg_transfer *tx;
    const tseg_reporter *outer;
} tseg_tx_reporter;

void tseg_tx_reporter_init(tseg_tx_reporter *sr, tseg_transfer *tx, const tseg_reporter *outer);
void tseg_tx_warnf(tseg_tx_reporter *sr, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* TSEG_INVAL unless tx is initialised and every stage before `stage` is done. */
tseg_status tseg_tx_require(const tseg_transfer *tx, tseg_transfer_stage stage, tseg_error *err);
/* Free the selection and labeling results (the stages from select on). */
void tseg_tx_free_output(tseg_transfer *tx);
/* Free the registration clouds. */
void tseg_tx_free_spatial(tseg_transfer *tx);

/* Large meshes (proxy.c): build the proxy when the mesh is over params.proxy_above (sets
   tx->mesh), free it, free the kept proxy outputs, and the three stages that write or read
   the per-face outputs, entered through these while tx->proxy_fine is set. */
tseg_status tseg_tx_proxy_init(tseg_transfer *tx, const tseg_mesh *mesh, tseg_error *err);
void tseg_tx_proxy_free(tseg_transfer *tx);
void tseg_tx_proxy_free_output(tseg_transfer *tx);
tseg_status tseg_tx_proxy_select(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_tx_proxy_label(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err);
tseg_status tseg_tx_proxy_set_segmentation(tseg_transfer *tx, const int32_t *face_segment,
                                           int32_t n_segments, const tseg_reporter *rep,
                                           tseg_error *err);

/*
 * parallel.c: run fn(user, worker, begin, end, err) over [0, n) in chunks of `chunk` items on
 * up to n_threads workers (worker ids 0 .. n_threads-1; 0 is the calling thread). fn writes
 * each item's result into that item's own slot and keeps per-worker scratch by worker id, so
 * results do not depend on n_threads. Returns TSEG_OK or the error of the lowest failing
 * chunk (copied into err); after a failure no new chunk starts.
 */
typedef tseg_status (*tseg_tx_chunk_fn)(void *user, int worker, int32_t begin, int32_t end,
                                        tseg_error *err);
tseg_status tseg_tx_parallel(int n_threads, int32_t n, int32_t chunk, tseg_tx_chunk_fn fn,
                             void *user, tseg_error *err);

/* Faces grouped by group id (face_group [n_faces], ids 0..n_groups-1) in CSR form: group g
   holds (*out_faces)[start[g] .. start[g + 1]), ascending. Both owned; TSEG_NOMEM. */
tseg_status tseg_tx_group_faces(int32_t n_groups, int32_t n_faces, const int32_t *face_group,
                                int32_t **out_start, int32_t **out_faces);
/*
 * x on a 2^-24 grid (as patches.c's inputs): the same mesh rotated, scaled or with its faces
 * permuted sums in another order, and discrete decisions downstream (the randomized cuts, the
 * ILP) would amplify that rounding; on the grid the values are bit-identical but for one
 * straddling a grid point.
 */
double tseg_tx_on_grid(double x);
/*
 * Per patch-graph entry a (tx->patches.adj), the length len[a] of the mesh edges between the
 * two patches and the length-weighted sum ratio_len[a] of their cells' likelihood ratios
 * (tx->boundary_ratio). Both [n_adj], zeroed by the caller.
 */
void tseg_tx_patch_edge_ratio_sums(const tseg_transfer *tx, double *len, double *ratio_len);
/* Renumber face ids so segments are numbered by their first face (deterministic, compact);
   out_old_of_new [n_ids] may be NULL. Returns the number of segments, -1 on NOMEM. */
int32_t tseg_tx_renumber_by_first_face(int32_t n_faces, int32_t n_ids, int32_t *face_ids,
                                       int32_t *out_old_of_new);

/*
 * Position of a face set on its mesh (label.position_weight), out[TSEG_LABEL_POSITION_DIMS]:
 * area-weighted mean and standard deviation of centricity / the mesh's mean centricity.
 */
void tseg_tx_segment_position(const tseg_describe_context *ctx, const int32_t *faces, int32_t n,
                              double *out);
/*
 * Geodesic distances between n parts of one mesh, part a's faces faces[start[a] ..
 * start[a + 1]), between the parts' centre faces (the face nearest the part's area-weighted
 * centroid), over the mesh's mean centricity, into out[a * stride + b]; 1e3 across connected
 * components. One fast-marching run per part.
 */
tseg_status tseg_tx_part_distances(const tseg_mesh *mesh, const tseg_topology *topo,
                                   const double *face_areas, double mean_centricity,
                                   const int32_t *start, const int32_t *faces, int32_t n,
                                   double *out, size_t stride, tseg_error *err);
/* X for labeling from tx->retrieval (label_components.c): tx->segments, column_position,
   column_relation, spatial and kq. */
tseg_status tseg_tx_label_components(tseg_transfer *tx, tseg_error *err);

/* The selection's cost terms (select_terms.c), each [n_candidates]. */
tseg_status tseg_tx_boundary_weakness(const tseg_patches *pt, const tseg_candidates *cand,
                                      int32_t k_max, double *out_b);
tseg_status tseg_tx_boundary_prior_scores(const tseg_transfer *tx, double *out_score);
tseg_status tseg_tx_contrast_scores(const tseg_transfer *tx, double *out_c);

/* The labeling's terms (label_terms.c, label_votes.c); see those files. */
tseg_status tseg_tx_label_unary(tseg_transfer *tx, tseg_tx_reporter *sr, double *unary,
                                tseg_error *err);
tseg_status tseg_tx_label_pair_costs(const tseg_transfer *tx, const uint8_t *compat,
                                     int32_t **edges, int32_t *n_edges, double **out_cost,
                                     tseg_error *err);
tseg_status tseg_tx_open_sibling_labels(const tseg_transfer *tx, double *unary);
tseg_status tseg_tx_label_counts(const tseg_transfer *tx, double *count);
tseg_status tseg_tx_spatial_votes(const tseg_transfer *tx, tseg_spatial_cloud *out_query,
                                  double **out_votes, tseg_error *err);
tseg_status tseg_tx_spatial_unary(const tseg_transfer *tx, const tseg_spatial_cloud *query,
                                  const double *votes, double *unary);
tseg_status tseg_tx_spatial_refine(tseg_transfer *tx, const tseg_spatial_cloud *query,
                                   const double *votes, int32_t *out_n_changed);

/* Defaults of the stage parameter blocks, from the parameter table (transfer_params.c). */
void tseg_sparse_params_init(tseg_sparse_params *params);
void tseg_select_params_init(tseg_select_params *params);
void tseg_label_params_init(tseg_label_params *params);

/* ================================================================ eigen.c */

/* y [n] = A x [n] for a symmetric operator A of order n; x and y do not overlap. */
typedef void (*tseg_segment_int_matvec)(void *user, const double *x, double *y);

/*
 * Unit eigenvector of the largest eigenvalue of A restricted to the orthogonal complement of
 * the unit vector deflate [n] (an eigenvector of A already known), by restarted Lanczos with
 * full reorthogonalisation against deflate and the Krylov basis. The start vector comes from
 * rng. out_v [n] receives the Ritz vector of the last cycle (already orthogonal to deflate);
 * for n == 1 it holds the start vector minus its deflate component. Returns TSEG_NOMEM, or
 * TSEG_NUMERIC when LAPACK fails on the tridiagonal eigenproblem.
 */
tseg_status tseg_segment_int_eigen_top(int32_t n, tseg_segment_int_matvec matvec, void *user,
                                       const double *deflate, tseg_rng *rng, double *out_v);

/* ================================================================ patches.c, ncut.c */

/* Symmetric weighted graph in CSR form; each undirected edge is stored in both rows. */
typedef struct tseg_segment_int_wgraph {
    int32_t n;
    int32_t *xadj;  /* [n+1] */
    int32_t *adj;   /* [xadj[n]] */
    double *w;      /* [xadj[n]] affinity * length (summed over merged edges) */
    double *len;    /* [xadj[n]] shared boundary length */
    double *self;   /* [n] volume inside the node: twice the internal affinity */
    double *area;   /* [n] */
    int32_t *count; /* [n] original faces in the node */
} tseg_segment_int_wgraph;

/* A value and its index; tseg_segment_int_keyed_cmp (ncut.c) orders by value, then index, so
   qsort gives one order for ties. */
typedef struct tseg_segment_int_keyed {
    double key;
    int32_t index;
} tseg_segment_int_keyed;

int tseg_segment_int_keyed_cmp(const void *pa, const void *pb);

/*
 * Recursive normalized cuts on graph g (ncut.c). region [g->n] must hold the initial regions
 * (the connected components), ids 0..*n_regions-1; the largest region is split in two at its
 * best Ncut threshold and each side into its connected pieces, until target regions exist or
 * nothing can be split (a side would get less than min_side_area). *n_regions gets the
 * count. rep receives progress and may cancel (TSEG_CANCELED). Returns TSEG_NOMEM, or
 * TSEG_NUMERIC from the eigen-solver.
 */
tseg_status tseg_segment_int_recursive_ncut(const tseg_segment_int_wgraph *g, int32_t target,
                                            double min_side_area, tseg_rng *rng,
                                            const tseg_reporter *rep, int32_t *region,
                                            int32_t *n_regions);

#endif /* TSEG_SEGMENT_INT_H */
