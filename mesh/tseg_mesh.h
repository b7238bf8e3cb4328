/*
 * tseg_mesh.h - the triangle mesh: I/O, per-face geometry, topology, decimation, ray casting,
 * geodesic distances and the per-face shape diameter function.
 *
 * mesh/ knows nothing about databases, indexes or solvers. Third-party code (OpenMesh for
 * file formats and decimation, Embree for rays) stays inside the mesh/ sources; no
 * third-party header is included here.
 *
 * Face order is sacred: .seg files and label files index faces by their position in the file.
 * Loaders keep the file's triangles in file order. Polygons are triangulated on load
 * (triangles of one face are consecutive, in file order) and tseg_mesh_repair drops faces
 * without area; both record where each triangle came from (tseg_mesh_origin) so that every
 * result can be written back one value per face of the file (tseg_mesh_to_input).
 *
 * Indices are 0-based. Geometry is double precision.
 */
#ifndef TSEG_MESH_H
#define TSEG_MESH_H

#include "tseg_core.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- the mesh */

/*
 * Where the triangles of a mesh came from, when they are not the input's faces one to one
 * (polygons were triangulated, faces without area or unused vertices were dropped). The input
 * is kept as read so that outputs can list its faces (PLY).
 */
typedef struct tseg_mesh_origin {
    int32_t n_faces;        /* faces of the input */
    int32_t n_vertices;     /* vertices of the input */
    int32_t *triangle_face; /* [mesh n_faces] the input face each triangle is part of */
    /* [n_faces] the triangle whose result an input face takes: its largest triangle, or for a
       face without one (no area) the triangle of the nearest face sharing a vertex */
    int32_t *face_triangle;
    double *vertices;     /* [n_vertices*3] the input's vertices */
    int32_t *face_start;  /* [n_faces+1] corners of face f: corners[face_start[f] ..
                             face_start[f+1]) */
    int32_t *corners;     /* input vertex indices */
} tseg_mesh_origin;

/* Plain data; owned arrays are freed by tseg_mesh_free. */
typedef struct tseg_mesh {
    int32_t n_vertices;
    int32_t n_faces;
    double *vertices; /* [n_vertices*3] x,y,z */
    int32_t *faces;   /* [n_faces*3] vertex indices, counter-clockwise seen from outside */
    tseg_mesh_origin *origin; /* NULL: the triangles are the input's faces, one to one */
} tseg_mesh;

typedef enum tseg_mesh_format {
    TSEG_MESH_FORMAT_AUTO = 0, /* from the file name's extension, then from the content */
    TSEG_MESH_FORMAT_OFF,
    TSEG_MESH_FORMAT_OBJ,
    TSEG_MESH_FORMAT_PLY,
    TSEG_MESH_FORMAT_STL
} tseg_mesh_format;

/* Loader options. Fill with tseg_mesh_load_params_init. */
typedef struct tseg_mesh_load_params {
    tseg_mesh_format format;
    /*
     * Polygons with more than 3 corners: 1 = triangulate (default): a convex polygon as a fan
     * from its first corner, any other by ear clipping in the plane of its Newell normal
     * (mesh/triangulate.c); out_mesh->origin then maps triangles to file faces.
     * 0 = reject with TSEG_FORMAT.
     */
    int triangulate;
    /*
     * Degenerate faces (repeated vertex index): 0 = reject, 1 = keep (documented repair: the
     * face stays in place with zero area so face order is unchanged). Default 1.
     */
    int keep_degenerate;
    const tseg_reporter *reporter; /* warnings about repairs; may be NULL */
    /*
     * Refuse meshes with more faces than this (TSEG_FORMAT naming the file, its face count
     * and the limit); 0 = no limit. Default TSEG_MESH_MAX_FACES. Every later stage (topology,
     * shape diameter, descriptors, segmentation) grows at least linearly with the face count,
     * so the limit bounds time and memory per shape. Refused before the mesh is built, in a
     * fraction of a second: OFF and PLY from their headers, binary STL from its count, OBJ
     * and ASCII STL by counting their face statements (mesh/face_limit.c).
     */
    int32_t max_faces;
} tseg_mesh_load_params;

/* The default face limit: the PSB's largest mesh has about 40,000 faces. The transfer segments
   meshes of more than its proxy_above parameter (200,000) on a decimated proxy
   (segment/proxy.c); up to this limit that stays within a minute of CPU. */
#define TSEG_MESH_MAX_FACES 1000000

void tseg_mesh_load_params_init(tseg_mesh_load_params *params);

/*
 * Load a triangle mesh from a file. On failure returns TSEG_IO / TSEG_FORMAT / TSEG_NOMEM
 * (TSEG_NOTFOUND when the file does not exist), out_mesh is left empty, and err names the
 * file, the line (for text formats) and the problem: truncated file, wrong counts, NaN/inf
 * coordinates, out-of-range indices, empty mesh. out_mesh must be zeroed or freed by the
 * caller before the call.
 *
 * OFF has a strict reader of its own (mesh/off.c, line-numbered messages, full double
 * precision). OBJ, PLY (ascii, binary little/big endian) and STL (ascii, binary) go through
 * OpenMesh's readers (mesh/openmesh_bridge.cpp): coordinates pass through single precision,
 * STL corners are merged into shared vertices, and because those readers silently drop
 * faces with a repeated vertex, such files are refused (the face order could not be kept).
 */
tseg_status tseg_mesh_load_file(const char *path, const tseg_mesh_load_params *params,
                                tseg_mesh *out_mesh, tseg_error *err);

/*
 * Load from a memory buffer, e.g. an archive entry. name is used for the format (extension)
 * and in error messages.
 */
tseg_status tseg_mesh_load_memory(const char *name, const void *data, size_t size,
                                  const tseg_mesh_load_params *params, tseg_mesh *out_mesh,
                                  tseg_error *err);

/* The fewest faces with area the method describes (a signature needs a solid's worth). */
#define TSEG_MESH_MIN_FACES 4

/*
 * Make a loaded or given mesh fit for the method (mesh/repair.c). Dropped: faces without
 * area (a repeated vertex index, or corners on one line: an exactly zero cross product) and
 * vertices no kept face uses. The other triangles keep their order. out_mesh->origin records
 * the input (mesh's own origin composed with this step), so every result on out_mesh can be
 * given per input face by tseg_mesh_to_input: a dropped face takes the result of the nearest
 * face (in faces, through shared vertices) that kept a triangle. When nothing is dropped,
 * out_mesh is a copy of mesh (with its origin, if any).
 *
 * Refused with TSEG_FORMAT and a message naming `name` and the reason: fewer than
 * TSEG_MESH_MIN_FACES faces with area. A dropped face is reported through reporter (WARN,
 * may be NULL). out_mesh is owned by the caller (tseg_mesh_free); it may not be mesh.
 */
tseg_status tseg_mesh_repair(const tseg_mesh *mesh, const char *name,
                             const tseg_reporter *reporter, tseg_mesh *out_mesh,
                             tseg_error *err);

/* Faces of the input: mesh->origin->n_faces, or mesh->n_faces without an origin. */
int32_t tseg_mesh_input_faces(const tseg_mesh *mesh);

/*
 * One value per input face from one per triangle: out [tseg_mesh_input_faces(mesh)]
 * receives values[face_triangle[f]] (a copy of values without an origin). out may not alias
 * values.
 */
void tseg_mesh_to_input(const tseg_mesh *mesh, const int32_t *values, int32_t *out);

/*
 * The same for a segmentation: then renumbers the ids 0..n-1 in the order of each id's first
 * input face (a triangle's segment may be nobody's once polygons take one triangle's value).
 * Returns n.
 */
int32_t tseg_mesh_to_input_segments(const tseg_mesh *mesh, const int32_t *face_segment,
                                    int32_t *out);

/*
 * The same into a new array [tseg_mesh_input_faces(mesh)] (free with tseg_free; NULL when
 * memory runs out): tseg_mesh_to_input_segments when is_segmentation, else tseg_mesh_to_input.
 */
int32_t *tseg_mesh_input_values(const tseg_mesh *mesh, const int32_t *values,
                                int is_segmentation);

/*
 * Load a mesh file for the method: tseg_mesh_load_file, then tseg_mesh_repair (warnings
 * through params->reporter). The result's origin leads back to the file's faces.
 */
tseg_status tseg_mesh_load_repaired(const char *path, const tseg_mesh_load_params *params,
                                    tseg_mesh *out_mesh, tseg_error *err);

/* One value per triangle from one per input face: out [mesh->n_faces] receives
   values[triangle_face[t]] (a copy without an origin). */
void tseg_mesh_from_input(const tseg_mesh *mesh, const int32_t *values, int32_t *out);

/* Write an OFF file (exact face order). */
tseg_status tseg_mesh_save_off(const tseg_mesh *mesh, const char *path, tseg_error *err);

/*
 * Write an ASCII PLY with one colour per face (face_rgb [n_faces*3] bytes), for viewing
 * segmentations. A mesh with an origin is written as its input (the file's vertices and
 * polygons), face_rgb then holding one colour per input face [tseg_mesh_input_faces*3].
 */
tseg_status tseg_mesh_save_ply_colored(const tseg_mesh *mesh, const uint8_t *face_rgb,
                                       const char *path, tseg_error *err);

/* Deep copy (with the origin). */
tseg_status tseg_mesh_copy(const tseg_mesh *src, tseg_mesh *out_mesh);

/* Free the arrays and zero the struct. Accepts NULL and already-freed meshes. */
void tseg_mesh_free(tseg_mesh *mesh);

/*
 * Check a mesh built in memory: counts > 0, finite coordinates, indices in range. Returns
 * TSEG_FORMAT with a message naming the first bad vertex/face.
 */
tseg_status tseg_mesh_validate(const tseg_mesh *mesh, const char *name, tseg_error *err);

/* Hash of the geometry and connectivity (for re-ingest detection). */
uint64_t tseg_mesh_hash(const tseg_mesh *mesh);

/* ---------------------------------------------------------------- per-face geometry */

/* Face areas [n_faces]. */
void tseg_mesh_face_areas(const tseg_mesh *mesh, double *out_areas);
/* Unit face normals [n_faces*3] (zero vector for degenerate faces). */
void tseg_mesh_face_normals(const tseg_mesh *mesh, double *out_normals);
/* Face centroids (mean of 3 corners) [n_faces*3]. */
void tseg_mesh_face_centroids(const tseg_mesh *mesh, double *out_centroids);
/*
 * The corner of face f opposite its longest edge (0..2), the face's own starting corner: a
 * frame or a sample built from it turns with the mesh and does not depend on where the
 * face's corner list starts. Lengths are compared on a 2^-20 relative grid. Isosceles faces
 * (two longest edges tie) take the tied corner whose counter-clockwise successor is the other
 * tied corner; equilateral ones the corner with the lowest vertex index (only there does the
 * numbering decide).
 */
int tseg_mesh_face_lead_corner(const tseg_mesh *mesh, int32_t f);
/* Total surface area. */
double tseg_mesh_total_area(const tseg_mesh *mesh);
/*
 * Average radius as in the benchmark's CD normalisation (METRICS.md): area-weighted mean
 * distance of face centroids to the area-weighted surface centroid.
 */
double tseg_mesh_average_radius(const tseg_mesh *mesh);
/* Axis-aligned bounding box diagonal length. */
double tseg_mesh_bbox_diagonal(const tseg_mesh *mesh);

/* ---------------------------------------------------------------- topology */

/*
 * Face adjacency across edges and the vertex graph. Built once per mesh; read-only after.
 * Edge e of face f runs from faces[3f+e] to faces[3f+(e+1)%3].
 */
typedef struct tseg_topology {
    int32_t n_faces;
    int32_t n_vertices;
    /* Neighbour face across edge e of face f, or -1 (boundary, or non-manifold edge). */
    int32_t *face_neighbors; /* [n_faces*3] */
    /*
     * Signed dihedral angle across edge e of face f, in radians: angle between the normals
     * (0 = flat), positive for convex edges, negative for concave edges. 0 where there is no
     * neighbour.
     */
    double *dihedral; /* [n_faces*3] */
    double *edge_length; /* [n_faces*3] length of edge e of face f */
    /* Vertex adjacency in CSR form: neighbours of v are vertex_adj[vertex_adj_start[v] ..
       vertex_adj_start[v+1]) with edge lengths in vertex_adj_length at the same positions. */
    int32_t *vertex_adj_start;  /* [n_vertices+1] */
    int32_t *vertex_adj;        /* [vertex_adj_start[n_vertices]] */
    double *vertex_adj_length;  /* same length as vertex_adj */
    /* Connected components over face adjacency. */
    int32_t n_components;
    int32_t *face_component; /* [n_faces] component id 0..n_components-1 */
    /* Diagnostics. */
    int32_t n_boundary_edges;
    int32_t n_nonmanifold_edges; /* edges shared by more than 2 faces (treated as boundary) */
} tseg_topology;

tseg_status tseg_topology_build(const tseg_mesh *mesh, tseg_topology *out_topology,
                                tseg_error *err);
void tseg_topology_free(tseg_topology *topology);

/*
 * A canonical face order (mesh/canonical.c): out_order [n_faces] lists the faces by a hash of
 * their intrinsic geometry and neighbourhood (colour refinement on the dual graph), so the
 * same mesh rotated, scaled, moved or with permuted faces/vertices gets the same order of
 * the same geometric faces, except among faces that are indistinguishable (exact
 * symmetries), which keep their input order. out_rank [n_faces] (may be NULL) is the inverse:
 * out_order[out_rank[f]] == f.
 */
tseg_status tseg_mesh_canonical_order(const tseg_mesh *mesh, const tseg_topology *topology,
                                      int32_t *out_order, int32_t *out_rank, tseg_error *err);

/* ---------------------------------------------------------------- decimation */

/*
 * Decimate with OpenMesh (quadric error, no normal flips) to about target_faces faces.
 * fine_to_coarse [mesh->n_faces] receives, for every original face, the index of the coarse
 * face nearest to it (so per-coarse-face results can be mapped back to every original
 * face): the coarse triangle nearest to the fine centroid, preferring one whose normal
 * agrees (mesh/decimate.c). Caller frees *out_fine_to_coarse with tseg_free. If the mesh
 * already has <= target_faces faces, out is a copy and the map is the identity.
 * Deterministic. Non-manifold faces cannot enter OpenMesh's mesh; they are still mapped.
 */
tseg_status tseg_mesh_decimate(const tseg_mesh *mesh, int32_t target_faces, tseg_mesh *out_coarse,
                               int32_t **out_fine_to_coarse, tseg_error *err);

/* ---------------------------------------------------------------- ray casting */

typedef struct tseg_raycaster tseg_raycaster; /* opaque; Embree scene */

tseg_status tseg_raycaster_create(const tseg_mesh *mesh, tseg_raycaster **out, tseg_error *err);
void tseg_raycaster_destroy(tseg_raycaster *rc);

/*
 * Cast n rays (origins [n*3], unit directions [n*3]) starting at distance tnear. For each
 * ray out_t[i] is the hit distance or -1 for a miss, out_face[i] the hit face or -1.
 * Thread-safe for concurrent calls on the same raycaster.
 */
void tseg_raycaster_cast(const tseg_raycaster *rc, size_t n, const double *origins,
                         const double *directions, double tnear, double *out_t,
                         int32_t *out_face);

/* ---------------------------------------------------------------- shape diameter */

/* The sentinel for "no valid ray" before the fill step. */
#define TSEG_SDF_MISSING (-1.0)

typedef struct tseg_sdf_params {
    int n_rays;          /* rays per face in the cone (Shapira et al. 2008 use 30) */
    double cone_degrees; /* full cone opening angle (120 in Shapira et al.) */
    double outlier_sigma; /* keep rays within this many std-devs of the median (1 = paper) */
    uint64_t seed;       /* ray directions are deterministic given this seed */
    /* Added by the mesh module (defaults from tseg_sdf_params_init): */
    int uniform_weights; /* 0: weight 1/angle to the cone axis (paper); 1: plain mean */
    int n_threads;       /* worker threads (>= 1); results do not depend on it */
} tseg_sdf_params;

void tseg_sdf_params_init(tseg_sdf_params *params);

/*
 * Raw per-face shape diameter (Shapira, Shamir, Cohen-Or 2008): rays in a cone around the
 * inward normal, outlier rejection, weighted mean. Faces with no valid ray get
 * TSEG_SDF_MISSING. out_sdf [n_faces], in mesh units.
 *
 * Rays start at the face centroid; the same fixed set of directions (evenly spread in angle
 * from the cone axis, golden-angle azimuths turned by a seed-derived angle) is turned into
 * each face's frame. On a unit sphere the raw value is about 1.88 (a chord at angle theta is
 * 2 cos theta; see mesh/sdf.c). A hit counts only when the ray leaves the solid there: the hit face's outward normal
 * points along the ray (n_hit . d > 0). A hit seen from the front means the ray was already
 * outside (a gap, or an origin in a crease) and is ignored, as are misses and hits on the
 * face itself. rc must have been built from this mesh. Deterministic for any n_threads.
 */
tseg_status tseg_sdf_compute(const tseg_mesh *mesh, const tseg_raycaster *rc,
                             const tseg_sdf_params *params, double *out_sdf, tseg_error *err);

/*
 * The same for the n_list faces listed in faces[] only (each at most once); every other face
 * gets TSEG_SDF_MISSING, for tseg_sdf_fill_missing to fill from its neighbours. faces NULL:
 * every face, as tseg_sdf_compute. TSEG_INVAL for a listed face out of range.
 */
tseg_status tseg_sdf_compute_faces(const tseg_mesh *mesh, const tseg_raycaster *rc,
                                   const tseg_sdf_params *params, const int32_t *faces,
                                   int32_t n_list, double *out_sdf, tseg_error *err);

/*
 * Fill step: every TSEG_SDF_MISSING face takes the area-weighted mean of its neighbours'
 * valid values (repeated until all are filled; a component with no valid face gets the
 * global median, or the bbox diagonal / 10 if nothing is valid).
 */
void tseg_sdf_fill_missing(const tseg_mesh *mesh, const tseg_topology *topology, double *sdf);

/* ---------------------------------------------------------------- geodesic distances */

/*
 * Approximate geodesic distances between face centroids, from a set of source faces:
 * first-order fast marching (Kimmel & Sethian 1998) on the vertices, read out at each
 * centroid (mesh/geodesic.c explains why not Dijkstra on the face dual graph, whose paths
 * come out too long by an amount that depends on the triangulation). out_dist [n_faces], 0 on the
 * sources, INFINITY for faces in other connected components (face adjacency across edges).
 * Up to 16 sources the result is the pointwise minimum of single-source runs; larger source
 * sets use one joint march. Returns TSEG_INVAL for bad arguments (source out of range), else
 * TSEG_NOMEM or TSEG_OK. Deterministic; reentrant.
 */
tseg_status tseg_geodesic_from_faces(const tseg_mesh *mesh, const tseg_topology *topology,
                                     const int32_t *sources, int32_t n_sources, double *out_dist);

/*
 * Per-mesh geodesic summary computed once and shared by the signature and all segment
 * descriptors: centricity of every face (area-weighted mean geodesic distance to the surface,
 * estimated from n_samples farthest-point source faces) and the longest geodesic distance.
 *
 * Sources are chosen per connected component (in proportion to its area, at least 8 or all
 * its faces): first the face nearest the component's area centroid, then farthest-point
 * sampling. centricity(f) = sum over sources s of w_s d(s, f), w_s = area of the Voronoi cell
 * of s / area of the component. The longest distance is the largest sampled distance. No
 * random numbers are used (seed is reserved). Cost: one fast-marching run per source.
 * out_centricity [n_faces]; out_max_distance may be NULL.
 */
typedef struct tseg_geodesic_params {
    int n_samples; /* source faces for the centricity estimate (default 32, 1..4096) */
    uint64_t seed; /* reserved: the source choice is deterministic without it */
} tseg_geodesic_params;

void tseg_geodesic_params_init(tseg_geodesic_params *params);

tseg_status tseg_geodesic_centricity(const tseg_mesh *mesh, const tseg_topology *topology,
                                     const tseg_geodesic_params *params, double *out_centricity,
                                     double *out_max_distance, tseg_error *err);

/*
 * The same, and the fields of the first n_fields farthest-point sources of each component:
 * out_fields [n_fields * n_faces], out_fields[j * n_faces + f] the geodesic distance of face f
 * from the j-th source of f's component (INFINITY where that component has fewer sources).
 */
tseg_status tseg_geodesic_centricity_fields(const tseg_mesh *mesh, const tseg_topology *topology,
                                            const tseg_geodesic_params *params,
                                            double *out_centricity, double *out_max_distance,
                                            int n_fields, double *out_fields, tseg_error *err);

/*
 * Vertex-graph Dijkstra (edge lengths) from a set of source vertices; used by the cut
 * discrepancy metric (METRICS.md: shortest paths along mesh edges). out_dist [n_vertices],
 * INFINITY where unreachable. TSEG_INVAL for a source out of range.
 */
tseg_status tseg_geodesic_vertex_dijkstra(const tseg_topology *topology, const int32_t *sources,
                                          int32_t n_sources, double *out_dist);

/* ---------------------------------------------------------------- convex hull */

/*
 * The convex hull of a point set (mesh/hull.c, quickhull). Plain data, freed by
 * tseg_hull_free. With dimension 3, facets [n_facets*3] index the input points, each
 * triangle counter-clockwise seen from outside, and planes [n_facets*4] hold each facet's
 * unit outward normal (nx, ny, nz) and offset d: a point x is inside when n.x <= d for every
 * facet. Points within a tolerance of the hull (1e-9 of the bounding-box diagonal) count as
 * on it and never become vertices, so coplanar facets appear as several triangles. With
 * fewer than 4 affinely independent points (dimension 0, 1 or 2) there are no facets.
 */
typedef struct tseg_hull {
    int dimension; /* 3, or 0..2 for a point, a segment or a flat set */
    int32_t n_facets;
    int32_t *facets;
    double *planes;
} tseg_hull;

/*
 * Build the hull of points [n_points*3] (borrowed for the call). out_hull is overwritten.
 * TSEG_INVAL for a NULL argument or a non-finite coordinate, TSEG_NOMEM, TSEG_NUMERIC when
 * rounding makes the construction inconsistent (coplanar or collinear input can: the seen
 * region pinches, or an edge of the result is not convex) even after retrying on points
 * joggled by up to 1e-4 of the bounding-box diagonal (planes then come from the joggled
 * points); out_hull is then empty. Deterministic; reentrant.
 */
tseg_status tseg_hull_build(int32_t n_points, const double *points, tseg_hull *out_hull,
                            tseg_error *err);
void tseg_hull_free(tseg_hull *hull);

/*
 * Depth of a point inside the hull: its distance to the hull's boundary, min over facets of
 * d - n.x (for a point inside a convex polytope the nearest boundary point lies on the
 * nearest facet plane). 0 for points on or outside the hull and for hulls of dimension < 3
 * (a flat point set is its own boundary). O(n_facets).
 */
double tseg_hull_depth(const tseg_hull *hull, const double *point);

/* ---------------------------------------------------------------- meshes made in code */

/*
 * Closed, outward-oriented, single-component triangle meshes for tests and the demo
 * (mesh/shapes.c). All return TSEG_NOMEM or TSEG_OK; out_mesh is owned by the caller.
 */
/* Unit sphere: subdivided icosahedron; subdivisions 0..6 (20 * 4^s faces). */
tseg_status tseg_shape_sphere(int subdivisions, tseg_mesh *out_mesh);
/* Axis-aligned box [-sx/2,sx/2]x..., each face split into n*n quads of 2 triangles. */
tseg_status tseg_shape_box(double sx, double sy, double sz, int n, tseg_mesh *out_mesh);
/* Closed cylinder along z, radius r, height h (centred at 0), n_around x n_height quads,
   capped with triangle fans. */
tseg_status tseg_shape_cylinder(double r, double h, int n_around, int n_height,
                                tseg_mesh *out_mesh);
/*
 * Radially deformed sphere ("star" figures): a sphere of `subdivisions` whose vertex in unit
 * direction d moves to radius 1 + sum_k arm_length[k] * max(0, dot(d, arm_dir[k]))^sharpness.
 * With n_arms = 0 it is the unit sphere. arm_dirs [n_arms*3] need not be unit length.
 * out_face_arm [n_faces] (optional, may be NULL; caller frees with tseg_free) receives, for
 * each face, the arm it belongs to (0..n_arms-1) or -1 for the body: a face belongs to arm k
 * when its centroid's deformation is dominated by arm k and exceeds arm_threshold.
 */
tseg_status tseg_shape_star(int subdivisions, int n_arms, const double *arm_dirs,
                            const double *arm_lengths, double sharpness, double arm_threshold,
                            tseg_mesh *out_mesh, int32_t **out_face_arm);
/* Dumbbell along x in [-3,3]: two unit-radius bulbs centred at x = +-2 joined by a neck of
   radius 0.3 over |x| < 1 (a surface of revolution). out_face_part (optional): 0 left bulb,
   1 neck, 2 right bulb, split at |x| = 1.1, just past the concave crease where the neck
   meets the flare. */
tseg_status tseg_shape_dumbbell(int subdivisions, tseg_mesh *out_mesh, int32_t **out_face_part);

/*
 * A cross-category composition (mesh/compose.c): the dumbbell above with spikes (the star
 * figures' radial bumps, as on the generated Jack) on its bulbs. Spike k sits on bulb
 * spike_bulb[k] (0 = the bulb at x = -2, 1 = at x = +2) along spike_dirs [n_spikes*3] (need
 * not be unit; should point away from the neck) with length spike_lengths[k]; sharpness as
 * in tseg_shape_star. out_face_part (optional, caller frees): the dumbbell's parts (0 left
 * bulb, 1 neck, 2 right bulb) and 3 + k for the faces of spike k (a face's undeformed bump,
 * dominated by spike k, exceeds spike_threshold).
 */
tseg_status tseg_shape_spiked_dumbbell(int subdivisions, int n_spikes, const int *spike_bulb,
                                       const double *spike_dirs, const double *spike_lengths,
                                       double sharpness, double spike_threshold,
                                       tseg_mesh *out_mesh, int32_t **out_face_part);

/* Apply a rigid motion + uniform scale: v' = scale * R v + t, R row-major [9]. */
void tseg_mesh_transform(tseg_mesh *mesh, const double *rotation, double scale,
                         const double *translation);
/*
 * Permute vertices and faces with the given seed (for invariance tests). out_face_perm
 * [n_faces] (optional): new face i is old face out_face_perm[i]. Caller frees it.
 */
tseg_status tseg_mesh_permute(tseg_mesh *mesh, uint64_t seed, int32_t **out_face_perm);

/*
 * The same surface with other triangles (mesh/retessellate.c), for invariance tests. Every
 * output face lies on one input face: *out_parent [out_mesh->n_faces] (tseg_free) gives it,
 * so per-face data carries over; output faces come in their parents' order, and the input's
 * vertices keep their indices.
 *   subdivide_midpoint   every edge split at its midpoint: the 1-to-4 rule, 4x the faces;
 *   split_random_edges   each edge split with probability fraction (in [0, 1]) at a random
 *                        point in the middle half of the edge: an irregular tessellation.
 * Edges are shared by vertex ids, so the result has no cracks. Deterministic for a seed.
 */
tseg_status tseg_mesh_subdivide_midpoint(const tseg_mesh *mesh, tseg_mesh *out_mesh,
                                         int32_t **out_parent, tseg_error *err);
tseg_status tseg_mesh_split_random_edges(const tseg_mesh *mesh, double fraction, uint64_t seed,
                                         tseg_mesh *out_mesh, int32_t **out_parent,
                                         tseg_error *err);
/* Add independent Gaussian noise of standard deviation sigma to every vertex coordinate. */
void tseg_mesh_add_noise(tseg_mesh *mesh, double sigma, uint64_t seed);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_MESH_H */
