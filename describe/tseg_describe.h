/*
 * tseg_describe.h - the global pose-oblivious signature and the 79-D segment descriptor.
 *
 * References:
 *   Gal, Shamir, Cohen-Or, "Pose-oblivious shape signature", IEEE TVCG 13(2), 2007: the
 *     signature is a 2-D histogram of local diameter (SDF) and centricity.
 *   Method paper (../shared/papers/000_...), Sec. 3 "Shape query" and Sec. 4.1 "Shape
 *     descriptor": 36-bin D2 shape distribution (Osada et al. 2002) + 36-bin SDF histogram
 *     + 7 context values = 79 dimensions.
 *
 * Per-mesh quantities (SDF, centricity, longest geodesic distance, surface samples) are
 * computed once in a tseg_describe_context and shared by the signature and every segment of
 * that mesh, stored or candidate. No third-party code here.
 */
#ifndef TSEG_DESCRIBE_H
#define TSEG_DESCRIBE_H

#include "tseg_core.h"
#include "tseg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TSEG_DESCRIBE_D2_BINS 36      /* Sec. 4.1: each histogram is of dimension 36 */
#define TSEG_DESCRIBE_SDF_BINS 36
#define TSEG_DESCRIBE_CONTEXT_DIMS 7  /* Sec. 4.1 (a) 4 global ratios + (b) 3 box ratios */
#define TSEG_DESCRIBE_DIMS 79         /* 36 + 36 + 7 */

/* Offsets of the three parts inside a descriptor. */
#define TSEG_DESCRIBE_OFFSET_D2 0
#define TSEG_DESCRIBE_OFFSET_SDF 36
#define TSEG_DESCRIBE_OFFSET_CONTEXT 72

/* Signature (signature.c): block 1, the (SDF, centricity) histogram, SDF_BINS x
   CENTRICITY_BINS row-major by SDF bin; block 2, the geodesic distance histogram; block 3, the
   D2 shape distribution; block 4, the rotational asymmetry, 4 values [mu a1, mu (1 - a1),
   mu a2, mu (1 - a2)] (mu = TSEG_SIGNATURE_SYMMETRY_MASS / 2, a1 and a2 from
   tseg_describe_rotational_asymmetry). Blocks 1-3 together hold mass
   1 - TSEG_SIGNATURE_SYMMETRY_MASS. */
#define TSEG_SIGNATURE_SDF_BINS 16
#define TSEG_SIGNATURE_CENTRICITY_BINS 16
#define TSEG_SIGNATURE_GEODESIC_BINS 32
#define TSEG_SIGNATURE_GEODESIC_SOURCES 8
#define TSEG_SIGNATURE_D2_BINS 32
#define TSEG_SIGNATURE_OFFSET_GEODESIC (TSEG_SIGNATURE_SDF_BINS * TSEG_SIGNATURE_CENTRICITY_BINS)
#define TSEG_SIGNATURE_OFFSET_D2 (TSEG_SIGNATURE_OFFSET_GEODESIC + TSEG_SIGNATURE_GEODESIC_BINS)
#define TSEG_SIGNATURE_SYMMETRY_DIMS 4
/* Block 4's share of the signature (chosen by PSB leave-one-out retrieval, bench/RESULTS.md) */
#define TSEG_SIGNATURE_SYMMETRY_MASS 0.3
/* Symmetry measure: TSEG_SIGNATURE_SYMMETRY_SLICES slices along the axis, as many sectors
   around it. */
#define TSEG_SIGNATURE_SYMMETRY_SLICES 16
#define TSEG_SIGNATURE_SYMMETRY_SECTORS 8
#define TSEG_SIGNATURE_OFFSET_SYMMETRY (TSEG_SIGNATURE_OFFSET_D2 + TSEG_SIGNATURE_D2_BINS)
#define TSEG_SIGNATURE_DIMS (TSEG_SIGNATURE_OFFSET_SYMMETRY + TSEG_SIGNATURE_SYMMETRY_DIMS)

typedef struct tseg_describe_params {
    tseg_sdf_params sdf;
    tseg_geodesic_params geodesic;
    int n_samples;   /* area-weighted surface samples per mesh, shared by all segments */
    int d2_pairs;    /* point pairs per segment for the D2 histogram (all pairs when fewer) */
    /* Rays are cast from at most this many faces (context.c); 0: from every face. */
    int sdf_max_faces;
    uint64_t seed;   /* sampling seed; same seed, same descriptors */
    /*
     * SDF normalisation (context.c): sdf / scale clamped to [0, 1], scale = the area-weighted
     * sdf_scale_quantile of the mesh's SDF values (a robust maximum), then Shapira et al.'s
     * log map log(1 + alpha x) / log(1 + alpha) with alpha = sdf_log_alpha (0 = linear).
     */
    double sdf_scale_quantile;
    double sdf_log_alpha;
    /*
     * Signature (signature.c). Both axes are measured against the mesh's area-weighted mean
     * centricity cbar (a size that articulation hardly changes):
     *   SDF axis:        log map (sdf_log_alpha) of sdf / (signature_sdf_over * cbar);
     *   centricity axis: centricity / (signature_centricity_over * cbar);
     * each clamped to [0, 1]. Chosen by leave-one-out retrieval on the PSB (bench/RESULTS.md).
     */
    double signature_sdf_over;
    double signature_centricity_over;
    /* Gaussian smoothing of the signature histogram, in bins (0 = bilinear soft binning only). */
    double signature_smoothing;
    /* Segments with fewer samples than this use face centroids (and corners) instead. */
    int min_segment_points;
    /* Box ratios (length/width, height/width, length/height) are clamped to this. */
    double max_box_ratio;
} tseg_describe_params;

void tseg_describe_params_init(tseg_describe_params *params);

/*
 * Per-mesh context. Borrows mesh and topology (they must outlive it). Owns its arrays.
 * Read-only after creation: concurrent tseg_describe_segment calls on one context are safe.
 */
typedef struct tseg_describe_context {
    const tseg_mesh *mesh;
    const tseg_topology *topology;
    double *face_areas;      /* [n_faces] */
    double *sdf;             /* [n_faces] filled shape diameter, mesh units */
    double *sdf_normalized;  /* [n_faces] in [0,1]: the scale-free value histogrammed */
    double *centricity;      /* [n_faces] mean geodesic distance, mesh units */
    double max_geodesic;     /* longest geodesic distance of the mesh (context normaliser) */
    /* [TSEG_SIGNATURE_GEODESIC_SOURCES * n_faces]: the centricity's first farthest-point
       fields of each component (tseg_geodesic_centricity_fields), for the signature. */
    double *geodesic_fields;
    double mean_centricity;  /* area-weighted mean centricity: the size the signature and the
                                label positions measure against (0 for a single point) */
    double total_area;
    /* The canonical face order (tseg_mesh_canonical_order) and its inverse: samples are
       drawn and segment point sets gathered in this order, so the descriptors do not depend
       on how the mesh's faces and vertices are numbered. */
    int32_t *face_order;     /* [n_faces] */
    int32_t *face_rank;      /* [n_faces] face_order[face_rank[f]] == f */
    /* Surface samples, grouped by face in face-index order: sample_face[i],
       sample_points[3i..3i+2]. */
    int32_t n_samples;
    int32_t *sample_face;
    double *sample_points;
    int32_t *face_sample_start; /* [n_faces+1] samples of face f: [start[f], start[f+1]) */
    /* The same per-face values and samples indexed by canonical rank r (face face_order[r]):
       a segment's faces gathered in rank order read these front to back. */
    /* The SDF histogram's soft binning of each rank's face in integers (describe_int.h,
       tseg_describe_sums): its lower bin, its area units and their share in the upper bin,
       the count unit's share there; and the mix of its rank that seeds the D2. */
    int32_t *rank_sdf_bin;       /* [n_faces] */
    int64_t *rank_area_units;    /* [n_faces] */
    int64_t *rank_area_high;     /* [n_faces] */
    int64_t *rank_count_high;    /* [n_faces] */
    uint64_t *rank_hash;         /* [n_faces] */
    int32_t *rank_sample_start;  /* [n_faces+1] samples of rank r: [start[r], start[r+1]) */
    double *rank_sample_points;  /* [n_samples*3] the samples in rank order */
    tseg_describe_params params;
} tseg_describe_context;

/*
 * Eigen-decomposition of the symmetric matrix a [3][3] by cyclic Jacobi rotations (box.c;
 * also segment/spatial.c's principal frames): the orthonormal eigenvectors into the columns
 * of v [3][3] (eigenvector k is v[0..2][k]), the matching eigenvalues left on a's diagonal
 * (a[k][k]), the rest of a destroyed. Eigenvalues are
 * not sorted and each eigenvector's sign is arbitrary; with repeated eigenvalues any
 * orthonormal basis of their eigenspace may come back.
 */
void tseg_describe_jacobi3(double a[3][3], double v[3][3]);

/*
 * Build the context: SDF (with Embree through mesh/), fill, centricity, samples. rep may be
 * NULL. Returns TSEG_NUMERIC if the mesh has no area.
 */
tseg_status tseg_describe_context_create(const tseg_mesh *mesh, const tseg_topology *topology,
                                         const tseg_describe_params *params,
                                         const tseg_reporter *rep,
                                         tseg_describe_context **out_ctx, tseg_error *err);
void tseg_describe_context_destroy(tseg_describe_context *ctx);

/*
 * The context of a mesh whose shape diameter, centricity and longest geodesic distance are
 * known already (a stored shape's fields, tseg_store_load_shape_fields): sdf [n_faces],
 * centricity [n_faces] and max_geodesic are ctx->sdf, ctx->centricity and ctx->max_geodesic
 * of a tseg_describe_context_create context with the same parameters. No rays are cast and no
 * geodesic field is marched; the canonical order, the normalisation, the mean centricity and
 * the samples are computed as there, so every segment descriptor and boundary statistic
 * equals the one that context gives, bit for bit. The farthest-point fields are not known
 * (geodesic_fields is NULL): tseg_describe_signature refuses the context (TSEG_INVAL).
 */
tseg_status tseg_describe_context_create_from_fields(const tseg_mesh *mesh,
                                                     const tseg_topology *topology,
                                                     const tseg_describe_params *params,
                                                     const double *sdf,
                                                     const double *centricity,
                                                     double max_geodesic,
                                                     tseg_describe_context **out_ctx,
                                                     tseg_error *err);

/*
 * The code version of the fields above: raise it whenever a change of the shape diameter, its
 * ray budget or the centricity's geodesic distances changes their values, so fields stored by
 * an older build are recomputed rather than reused.
 */
#define TSEG_DESCRIBE_FIELDS_VERSION 1

/* A key of everything the fields depend on: TSEG_DESCRIBE_FIELDS_VERSION and the parameters
   of the shape diameter, its ray budget and the geodesic sources (not the thread counts). */
uint64_t tseg_describe_fields_key(const tseg_describe_params *params);

/*
 * Global signature [TSEG_SIGNATURE_DIMS], L1-normalised to sum 1: the area-weighted, soft-
 * binned 2-D histogram of (SDF, centricity), both over the mesh's mean centricity (see the
 * params), then the geodesic distance histogram, the D2 shape distribution and the rotational
 * asymmetry block, each block scaled to a fixed mass (signature.c). Invariant to translation,
 * uniform scale and vertex/face permutation (exactly, with the mesh module's order-independent
 * SDF and centricity and the canonical face order) and to rotation up to float rounding (the
 * SDF's rays turn with the face). Compare signatures with
 * the Hellinger distance (tseg_nn_index_query does). TSEG_NUMERIC for a mesh without area.
 */
tseg_status tseg_describe_signature(const tseg_describe_context *ctx, double *out_signature);

/*
 * How far the mesh is from a surface of revolution (the signature's block 4), out_asymmetry
 * [2], each in [0, 1], 0 for a surface of revolution about a principal axis:
 *   [0] area asymmetry a1: about each principal axis of the area-weighted face centroids, the
 *       surface is cut into TSEG_SIGNATURE_SYMMETRY_SLICES slices along the axis and
 *       TSEG_SIGNATURE_SYMMETRY_SECTORS angular sectors around it; the fraction of the total
 *       area that would have to move between the sectors of its slice to give every sector
 *       the same area; the minimum over the three axes;
 *   [1] radius asymmetry a2: per slice, the mean absolute deviation of the sectors' area-
 *       weighted mean radii from their mean, relative to that mean, weighted by the slice's
 *       area (empty sectors left out); the minimum over the three axes (found independently
 *       of a1's).
 * Both are clamped to [0, 1]. Invariant to translation, rotation and uniform scale up to
 * rounding, and to face numbering (sums in the canonical face order). When the two
 * eigenvalues other than the axis's are equal the sectors' angular origin is arbitrary within
 * that plane: harmless for a surface of revolution, whose sectors are equal at any origin, but
 * a shape with only a discrete (e.g. 4-fold) symmetry about that axis may measure differently
 * in different poses (signature.c). Cost O(n_faces).
 * Reentrant. TSEG_INVAL for NULL arguments, TSEG_NUMERIC for a mesh without area, TSEG_NOMEM.
 */
tseg_status tseg_describe_rotational_asymmetry(const tseg_describe_context *ctx,
                                               double out_asymmetry[2]);

/*
 * 79-D descriptor of one segment given as a list of face indices [n_faces_in_segment]
 * (any order, no duplicates). Deterministic: depends only on the context, the face set and
 * params.seed. out_descriptor [TSEG_DESCRIBE_DIMS]:
 *   [0, 36)  D2: distances between random pairs (all pairs when there are at most d2_pairs)
 *            of the segment's surface samples, divided by the segment's PCA box diagonal,
 *            soft-binned over [0, 1], sums to 1 (the segment's shape, scale-free);
 *   [36, 72) area-weighted soft histogram of ctx->sdf_normalized over the segment's faces,
 *            sums to 1 (accumulated in integer area units, describe_int.h, so that it does
 *            not depend on the order of the faces);
 *   [72, 79) PCA box length, width, height, diagonal (each / ctx->max_geodesic), then
 *            length/width, height/width, length/height, each clamped to max_box_ratio
 *            (0/0 gives 1, x/0 the clamp).
 * Segments with fewer than min_segment_points samples use face centroids (plus corners when
 * the segment has fewer faces than that), so one face still gets a finite descriptor. An
 * empty list gives zeros. Cost O(faces + samples in the segment + d2_pairs). Reentrant on a
 * shared context. TSEG_INVAL for a face index out of range
 * or repeated, TSEG_NOMEM.
 */
tseg_status tseg_describe_segment(const tseg_describe_context *ctx, const int32_t *faces,
                                  int32_t n_faces, double *out_descriptor);

/*
 * A partition of the context's mesh into parts (a query's patches) prepared for describing
 * unions of parts (parts.c): face_part [n_faces] in [0, n_parts). Borrows ctx. Read-only
 * after creation: concurrent tseg_describe_union calls are safe.
 */
typedef struct tseg_describe_parts tseg_describe_parts;
tseg_status tseg_describe_parts_create(const tseg_describe_context *ctx, const int32_t *face_part,
                                       int32_t n_parts, tseg_describe_parts **out_parts);
void tseg_describe_parts_destroy(tseg_describe_parts *parts);

/*
 * The descriptor of the union of parts part_ids [n_ids] (distinct, in range; TSEG_INVAL
 * otherwise), equal bit for bit to tseg_describe_segment of the union's faces, at a cost
 * independent of its face count.
 */
tseg_status tseg_describe_union(const tseg_describe_parts *parts, const int32_t *part_ids,
                                int32_t n_ids, double *out_descriptor);

/*
 * Descriptors of every segment of a per-face segmentation (segment ids 0..n_segments-1 in
 * labels [n_faces]); out_descriptors [n_segments*TSEG_DESCRIBE_DIMS]. Empty segments get a
 * zero descriptor.
 */
tseg_status tseg_describe_segmentation(const tseg_describe_context *ctx, const int32_t *labels,
                                       int32_t n_segments, double *out_descriptors);

/*
 * Boundary statistics (describe/boundary.c; a departure from the method paper, which scores
 * boundaries by nothing but the cover; used by the transfer's boundary prior, see
 * tseg_transfer_params.boundary_prior_weight). Every interior mesh edge falls into one of
 * TSEG_BOUNDARY_CELLS cells by three local, pose-oblivious quantities of its two faces:
 * the signed dihedral angle (8 bins, convex to deeply concave), the mean normalized shape
 * diameter (6 bins over [0, 1]) and the mean centricity over the mesh's mean centricity
 * (6 bins). A human segmentation of a stored shape then gives, per cell, the edge length
 * the mesh has there and the length its segment boundaries take, both over the mesh's total
 * interior edge length: how often people cut at such an edge, learned per database shape.
 */
#define TSEG_BOUNDARY_ANGLE_BINS 8
#define TSEG_BOUNDARY_SDF_BINS 6
#define TSEG_BOUNDARY_CENTRICITY_BINS 6
#define TSEG_BOUNDARY_CELLS \
    (TSEG_BOUNDARY_ANGLE_BINS * TSEG_BOUNDARY_SDF_BINS * TSEG_BOUNDARY_CENTRICITY_BINS)

/* Cell 0..TSEG_BOUNDARY_CELLS-1 of edge `edge` (0..2) of face `face`, or -1 when the edge
   has no neighbour face (mesh boundary or non-manifold edge). */
int32_t tseg_describe_edge_cell(const tseg_describe_context *ctx, int32_t face, int edge);

/*
 * Boundary statistics of a per-face segmentation (segment ids in face_segment [n_faces],
 * any non-negative values): out_length [TSEG_BOUNDARY_CELLS] the interior edge length per
 * cell and out_boundary [TSEG_BOUNDARY_CELLS] the length of the edges whose two faces lie in
 * different segments, both over the total interior edge length (out_length sums to 1; all
 * zero for a mesh without interior edges). TSEG_INVAL for NULL arguments or a negative id.
 */
tseg_status tseg_describe_boundary_stats(const tseg_describe_context *ctx,
                                         const int32_t *face_segment, double *out_length,
                                         double *out_boundary);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_DESCRIBE_H */
