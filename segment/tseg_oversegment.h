/*
 * tseg_oversegment.h - the initial segmentation of the method paper (Sec. 3 "Initial
 * segmentation", Sec. 4.1 "Segments pruning"): normalized-cut patches with concavity
 * affinity, then randomized cuts over the patch graph, giving the candidate segments that the
 * selection ILP (Eq. 2-6) chooses from.
 *
 * References:
 *   Shi & Malik, "Normalized cuts and image segmentation", PAMI 2000 [SM00].
 *   Golovinskiy & Funkhouser, "Randomized cuts for 3D mesh analysis", TOG 2008 [GF08].
 *   Huang, Koltun, Guibas 2011 [HKG11]: include the highest-min-cut segmentation per k so a
 *   complete cover always exists.
 *
 * Every candidate segment is a set of whole patches, so Eq. 3 (each patch covered exactly
 * once) is a set-partitioning constraint over patches.
 */
#ifndef TSEG_OVERSEGMENT_H
#define TSEG_OVERSEGMENT_H

#include "tseg_core.h"
#include "tseg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- patches */

/* Sec. 3: "around 50 patches", and "for each initial target segment number ... 80 randomized
   segmentations". */
#define TSEG_PATCHES_TARGET 50
#define TSEG_CUTS_PER_K 80

typedef struct tseg_patch_params {
    int target_patches;   /* Sec. 3: "around 50 patches" */
    /*
     * Coarsen the face dual graph to about this many nodes before the spectral cuts (0 =
     * never). Coarsening is affinity-aware heavy-edge matching of adjacent faces (multilevel
     * graph partitioning), not geometric decimation: every coarse node is a connected set of
     * original faces, so patch boundaries stay on original mesh edges and no fine-to-coarse
     * nearest-face map is needed.
     */
    int decimate_faces;
    /*
     * Concavity affinity (Katz & Tal 2003): d = 1 - cos(dihedral), times convex_weight on
     * convex edges; affinity = exp(-d / mean d) times the shared edge length.
     */
    double convex_weight;
    /*
     * Lower bound of the per-length affinity (0 < min_affinity <= 1). Without it, faces
     * surrounded by strong creases (noise, coarse sampling of a tight concave flare) are all
     * but isolated and the Fiedler vector localises on them instead of finding the part cut.
     */
    double min_affinity;
    /* Patches (connected pieces) smaller than this fraction of total_area / target_patches
       are merged into the neighbour they share the most affinity with; the Ncut threshold
       sweep never cuts off a side smaller than that either. */
    double min_patch_fraction;
    /* Greedy boundary-smoothing passes on the original faces after the coarse cut. */
    int refine_passes;
    uint64_t seed;
    /*
     * Optional, borrowed: the mesh's canonical face order (tseg_mesh_canonical_order), when
     * the caller already has it (the describe context computes it too); NULL = compute it.
     * Not a tunable: it must be the order of exactly this mesh and topology.
     */
    const int32_t *face_order;
} tseg_patch_params;

void tseg_patch_params_init(tseg_patch_params *params);

/* Patch decomposition of a mesh, with the patch adjacency graph. Owned arrays. */
typedef struct tseg_patches {
    int32_t n_faces;      /* faces of the ORIGINAL mesh */
    int32_t n_patches;
    int32_t *face_patch;  /* [n_faces] patch of every original face, 0..n_patches-1 */
    double *patch_area;   /* [n_patches] in units of the mesh's mean face area (on the
                             2^-24 grid of patches.c, so rotation/scale leave it unchanged) */
    /* Patch graph in CSR form: neighbours of p are adj[adj_start[p] .. adj_start[p+1]). */
    int32_t *adj_start;   /* [n_patches+1] */
    int32_t *adj;         /* neighbour patch ids */
    double *adj_weight;   /* affinity * edge length summed over the shared boundary (higher =
                             harder to cut) */
    double *adj_length;   /* shared boundary length, in units of the mean edge length */
} tseg_patches;

/*
 * Normalized cut of the face dual graph into about params->target_patches connected patches
 * (segment/patches.c): concavity affinity, multilevel coarsening to about
 * params->decimate_faces nodes, recursive two-way normalized cuts (Lanczos Fiedler vector,
 * best-Ncut threshold sweep), boundary smoothing on the original faces, connectivity
 * enforcement and merging of pieces below min_patch_fraction of the mean patch area.
 * Every original face gets a patch; every patch is edge-connected (across
 * topology->face_neighbors) and inside one component, so a mesh with more components than
 * target_patches gets one patch per component. Patch ids are ordered by their lowest face
 * index; adj rows are sorted and symmetric (same weight and length seen from both sides).
 * Deterministic given params->seed; reentrant. Returns TSEG_INVAL for bad parameters or a
 * topology that does not match the mesh, TSEG_NOMEM, TSEG_NUMERIC if the eigen-solver fails,
 * TSEG_CANCELED if rep->progress asks to stop. out_patches is owned by the caller
 * (tseg_patches_free) and left empty on failure.
 */
tseg_status tseg_patches_compute(const tseg_mesh *mesh, const tseg_topology *topology,
                                 const tseg_patch_params *params, const tseg_reporter *rep,
                                 tseg_patches *out_patches, tseg_error *err);
void tseg_patches_free(tseg_patches *patches);

/* ---------------------------------------------------------------- candidate segments */

typedef struct tseg_candidate_params {
    int cuts_per_k;  /* Sec. 3: "for each initial target segment number ... 80 randomized
                        segmentations" */
    /* Log-normal noise on patch-graph weights and areas: each randomized segmentation draws
       its sigma uniformly from [noise_min, noise_max]. */
    double noise_min;
    double noise_max;
    /* Probability that a randomized segmentation gets the local boundary refinement (the
       deterministic highest-min-cut one always does). */
    double refine_probability;
    /*
     * Cut objective J = sum_S cut(S) / area(S)^area_exponent, used by the clustering merges,
     * the refinement and the choice of the highest-min-cut segmentation. 1 is the
     * area-normalized cut (strong pull towards equal areas, which drags part boundaries
     * into big parts); 0.5 is scale-invariant and lets boundaries sit on the creases.
     */
    double area_exponent;
    uint64_t seed;
} tseg_candidate_params;

void tseg_candidate_params_init(tseg_candidate_params *params);

/*
 * Deduplicated candidate segments, each a set of patches (sorted patch ids), CSR form.
 * is_forced[i] is 1 when segment i belongs to a highest-min-cut segmentation (kept by the
 * L2 pruning regardless of score, Sec. 4.1).
 */
typedef struct tseg_candidates {
    int32_t n_segments;
    int32_t *seg_start;   /* [n_segments+1] */
    int32_t *seg_patches; /* [seg_start[n_segments]] */
    uint8_t *is_forced;   /* [n_segments] */
    /*
     * Every segmentation generated (before dedup): the whole-component one first, then per
     * distinct clamped k its cuts_per_k randomized segmentations followed by its
     * highest-min-cut one. Segmentation j consists of the segment ids
     * segm_segments[segm_start[j] .. segm_start[j+1]), which partition the patches.
     */
    int32_t n_segmentations;
    int32_t *segm_start;    /* [n_segmentations+1] */
    int32_t *segm_segments; /* [segm_start[n_segmentations]] segment ids */
    int32_t *segm_k;        /* [n_segmentations] number of segments obtained */
    uint8_t *segm_forced;   /* [n_segmentations] 1 = whole components or highest-min-cut */
} tseg_candidates;

/*
 * Randomized cuts over the patch graph: for every target k in ks [n_ks] (clamped to
 * n_components..n_patches; repeated values are done once), params->cuts_per_k randomized
 * segmentations into k connected segments plus one deterministic highest-min-cut
 * segmentation (the least area-normalized cut sum_S cut(S)/area(S) found for that k).
 * Segments are deduplicated as patch sets; every segment is connected in the patch graph
 * and lies in one component. The whole-component segments are always present (forced), so a
 * cover exists. Deterministic given params->seed; the segmentations of one k do not depend
 * on the other ks. patches must be symmetric (as tseg_patches_compute makes it) and at most
 * 2048 (the clustering keeps dense n_patches^2 matrices); more gives TSEG_INVAL.
 * out_candidates is owned by the caller (tseg_candidates_free).
 */
tseg_status tseg_candidates_generate(const tseg_patches *patches, const int32_t *ks,
                                     int32_t n_ks, const tseg_candidate_params *params,
                                     const tseg_reporter *rep, tseg_candidates *out_candidates,
                                     tseg_error *err);
void tseg_candidates_free(tseg_candidates *candidates);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_OVERSEGMENT_H */
