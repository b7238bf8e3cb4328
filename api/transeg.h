/*
 * transeg.h - the public API of libtranseg: transfer part segmentations and semantic labels
 * from a database of labeled meshes onto a new triangle mesh.
 *
 * A database is built by `transeg ingest DB SOURCE...`; this API opens one and answers, for a
 * mesh given as arrays of vertices and triangles (or loaded from a file by
 * transeg_load_mesh):
 *
 *   transeg_query    the k stored shapes most like the mesh (global signature, FLANN)
 *   transeg_segment  a segmentation of the mesh: one segment id per face (method paper
 *                    Sec. 3-4.2: retrieval, patches, randomized cuts, L1 reconstruction, ILP)
 *   transeg_label    one semantic label per face (Sec. 4.3), of a given segmentation or of
 *                    the one transeg_segment would find
 *
 * Errors (SQLite's style): every function returns TRANSEG_OK (0) or a TRANSEG_* code; the
 * code and a message naming what failed (the file, the option, the argument) stay on the
 * handle until the next call on it: transeg_errcode, transeg_errmsg. Nothing prints, nothing
 * aborts.
 *
 * Memory: inputs are borrowed for the duration of the call; output arrays are the caller's,
 * sized as documented. The only memory the library hands over is transeg_load_mesh's arrays
 * (free them with transeg_free); strings the library returns (shape names, label names,
 * warnings, messages) are owned by the handle, valid for as long as documented there.
 *
 * Threads: a handle is not thread-safe; use one handle per thread, each opened by
 * transeg_open. Handles on different threads work independently (the CLI's benchmark workers
 * run that way); the only state they touch in common is FLANN's global log level, which every
 * search sets to the same value. Results do not depend on the thread. A thread that ran
 * transeg_segment or transeg_label may call transeg_thread_cleanup before it exits.
 *
 * Indices are 0-based. Coordinates are doubles, triangles counter-clockwise seen from outside
 * (as in the stored meshes; the descriptors are orientation-invariant where the paper's are).
 * The same seed gives the same result.
 *
 * Linking: pkg-config transeg, or find_package(transeg) and transeg::transeg (shared
 * libtranseg.so.MAJOR) / transeg::transeg_static.
 */
#ifndef TRANSEG_H
#define TRANSEG_H

#include "transeg/version.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define TRANSEG_API __attribute__((visibility("default")))
#else
#define TRANSEG_API
#endif

/* ---------------------------------------------------------------- results and version */

/* Result codes (the same values as the library's internal status codes). */
#define TRANSEG_OK 0
#define TRANSEG_NOMEM 1      /* out of memory */
#define TRANSEG_INVAL 2      /* bad argument or option (the message names it) */
#define TRANSEG_IO 3         /* a file could not be opened, read or written */
#define TRANSEG_FORMAT 4     /* malformed input: a mesh file, vertex/face arrays, a segmentation */
#define TRANSEG_DB 5         /* the database reported an error or is not a current transeg one */
#define TRANSEG_SOLVER 6     /* a numerical or ILP solver failed */
#define TRANSEG_INFEASIBLE 7 /* an optimisation problem has no feasible point */
#define TRANSEG_NUMERIC 8    /* NaN/inf or an ill-conditioned computation */
#define TRANSEG_NOTFOUND 9   /* nothing in the database to transfer from (or a missing file) */

/* The library's version, "MAJOR.MINOR.PATCH" (TRANSEG_VERSION is the header's). */
TRANSEG_API const char *transeg_version(void);
/* MAJOR * 1000000 + MINOR * 1000 + PATCH (TRANSEG_VERSION_NUMBER is the header's). */
TRANSEG_API int transeg_version_number(void);

/* A short constant English name of a result code ("database error"). Never NULL. */
TRANSEG_API const char *transeg_errstr(int code);

/* ---------------------------------------------------------------- the database handle */

typedef struct transeg_db transeg_db; /* opaque */

/* transeg_open flags: exactly one of READONLY and READWRITE, CREATE only with READWRITE. */
#define TRANSEG_OPEN_READONLY 0x01  /* read only: writes nothing, neither into the database
                                       nor beside it (no -wal, -shm or .flann files), so a
                                       database in a folder the user cannot write is readable;
                                       the signature index is then built in memory when no
                                       saved one matches */
#define TRANSEG_OPEN_READWRITE 0x02 /* read-write: may save the signature index beside it */
#define TRANSEG_OPEN_CREATE 0x04    /* create a missing database (empty), upgrade an older one */

/*
 * Open the database at path. *out_db always receives a handle, also on failure (then with the
 * failure's code and message, e.g. "x.db: cannot open the database: No such file or
 * directory"), except when memory runs out before one exists (then NULL, and the call returns
 * TRANSEG_NOMEM); close it with transeg_close in both cases.
 *
 * A read-only handle treats the database file as unchanging while it is open unless a
 * write-ahead log (path-wal) lies beside it when it is opened: do not open one read-only
 * while a `transeg ingest` into it may start.
 *
 * The handle reads the stored shapes and builds (or loads) the signature index at its first
 * query, segment or label; shapes stored later are seen after reopening.
 */
TRANSEG_API int transeg_open(const char *path, int flags, transeg_db **out_db);

/*
 * A handle on no database, for transeg_load_mesh (and its errors) without opening one, as the
 * Python module's transeg.load_mesh does. transeg_query, transeg_segment and transeg_label on
 * it fail with TRANSEG_INVAL. *out_db is NULL only when memory runs out (TRANSEG_NOMEM); close
 * it with transeg_close.
 */
TRANSEG_API int transeg_open_none(transeg_db **out_db);

/* Close a handle and free everything it owns. NULL is a no-op. */
TRANSEG_API void transeg_close(transeg_db *db);

/* The code of the handle's last call (TRANSEG_NOMEM for NULL). */
TRANSEG_API int transeg_errcode(const transeg_db *db);
/* Its message ("" after success; "out of memory" for NULL). Owned by the handle, valid until
   the next call on it. */
TRANSEG_API const char *transeg_errmsg(const transeg_db *db);

/* ---------------------------------------------------------------- options */

/*
 * How one transeg_segment / transeg_label call runs. Fill with transeg_options_init, then
 * change fields; a NULL options pointer means the defaults. Every transfer parameter of
 * `transeg params` can be set through params as "key=value" text (e.g. "select.alpha=2");
 * the fields below are shorthands that take precedence over params.
 */
typedef struct transeg_options {
    uint64_t seed;             /* random seed (default 1); the same seed, the same result */
    int32_t n_retrieve;        /* database shapes to transfer from (0: the default, 10) */
    int32_t n_segments;        /* 0: automatic segment count; k > 0: exactly k segments */
    int32_t n_params;          /* entries of params */
    const char *const *params; /* [n_params] "key=value" (borrowed); keys: `transeg params` */
} transeg_options;

TRANSEG_API void transeg_options_init(transeg_options *options);

/* ---------------------------------------------------------------- meshes */

/*
 * Load a mesh (.off including COFF / NOFF and face colours, .obj, .ply, .stl) into
 * *out_vertices [*out_n_vertices * 3] (x, y, z) and *out_faces [*out_n_faces * 3] (vertex
 * indices of triangles), both allocated by the library: free them with transeg_free.
 * Triangles keep the file's order; a polygon with more than three corners becomes
 * consecutive triangles (a fan when convex, ear clipping otherwise), so *out_n_faces may
 * exceed the file's face count: transeg_load_mesh_polygons says which file face each
 * triangle comes from. db receives the error (TRANSEG_NOTFOUND, TRANSEG_IO, TRANSEG_FORMAT
 * naming the file and line); the outputs are NULL / 0 on failure.
 */
TRANSEG_API int transeg_load_mesh(transeg_db *db, const char *path, double **out_vertices,
                                  int32_t *out_n_vertices, int32_t **out_faces,
                                  int32_t *out_n_faces);

/*
 * transeg_load_mesh, and *out_triangle_face [*out_n_faces] (allocated, transeg_free; may be
 * NULL to skip) the 0-based file face of each triangle, *out_n_file_faces (may be NULL) the
 * file's face count. A result per triangle (transeg_segment, transeg_label) becomes one per
 * file face by taking any of the face's triangles: results of one face's triangles agree
 * except where a segment boundary crosses a polygon.
 */
TRANSEG_API int transeg_load_mesh_polygons(transeg_db *db, const char *path,
                                           double **out_vertices, int32_t *out_n_vertices,
                                           int32_t **out_faces, int32_t *out_n_faces,
                                           int32_t **out_triangle_face,
                                           int32_t *out_n_file_faces);

/* Free memory the library handed over (transeg_load_mesh's arrays). NULL is a no-op. */
TRANSEG_API void transeg_free(void *ptr);

/*
 * The mesh arguments of the calls below: vertices [n_vertices * 3] and faces [n_faces * 3]
 * (0-based vertex indices), n_vertices >= 3 and n_faces >= 1, finite coordinates, indices in
 * range (TRANSEG_FORMAT naming the first bad vertex or face otherwise). Borrowed.
 *
 * Faces without area (a repeated vertex index, corners on one line) and unused vertices are
 * left out of the computation, so they move neither the signature nor the result; such a
 * face still gets a result, the one of the nearest face sharing a vertex with it. A mesh with
 * fewer than 4 faces with area is refused (TRANSEG_FORMAT).
 */

/* ---------------------------------------------------------------- retrieval */

/* One retrieved shape. */
typedef struct transeg_match {
    int64_t shape_id;     /* the database's id of the shape */
    double distance;      /* signature distance to the query, in [0, sqrt 2] */
    const char *name;     /* the stored shape's name; owned by the handle, valid until
                             transeg_close */
    const char *category; /* its category, "" when it has none; same lifetime */
} transeg_match;

/*
 * The k (>= 1) stored shapes nearest to the mesh by global signature, nearest first (ties by
 * id): out_matches [k], *out_n <= k of them filled (fewer when the database holds fewer). The
 * mesh is described as ingest describes stored shapes, so the result is `transeg query`'s;
 * the distances of transeg_segment's retrieval differ slightly, because a transfer describes
 * the mesh with its own seed.
 */
TRANSEG_API int transeg_query(transeg_db *db, const double *vertices, int32_t n_vertices,
                              const int32_t *faces, int32_t n_faces, int32_t k,
                              transeg_match *out_matches, int32_t *out_n);

/* ---------------------------------------------------------------- transfer */

/*
 * Segment the mesh by transfer from the database's human segmentations: out_face_segment
 * [n_faces] receives each face's segment id, 0..*out_n_segments-1 (every id is used,
 * numbered in the order of each segment's first face). TRANSEG_NOTFOUND when no retrieved
 * shape has a human segmentation; TRANSEG_INVAL for a bad option.
 */
TRANSEG_API int transeg_segment(transeg_db *db, const double *vertices, int32_t n_vertices,
                                const int32_t *faces, int32_t n_faces,
                                const transeg_options *options, int32_t *out_face_segment,
                                int32_t *out_n_segments);

/*
 * Label the mesh by transfer from the database's labeled shapes (the labeling defaults of
 * `transeg params`, then options). face_segment [n_faces] (ids 0..n-1, each used) is the
 * segmentation to label, or NULL to label the segmentation the labeling task finds itself.
 * out_face_label [n_faces] receives each face's label, an index into *out_label_names
 * [*out_n_labels] (the labels of the retrieved shapes; names owned by the handle, valid until
 * the next transeg_label on it or transeg_close). out_n_labels and out_label_names may be
 * NULL. TRANSEG_NOTFOUND when no retrieved shape carries labels.
 */
TRANSEG_API int transeg_label(transeg_db *db, const double *vertices, int32_t n_vertices,
                              const int32_t *faces, int32_t n_faces, const int32_t *face_segment,
                              const transeg_options *options, int32_t *out_face_label,
                              int32_t *out_n_labels, const char *const **out_label_names);

/*
 * Warnings of the handle's last transeg_segment / transeg_label (e.g. a mesh the database
 * cannot explain): how many, and the i-th (NULL out of range; owned by the handle, valid until
 * its next call).
 */
TRANSEG_API int transeg_warning_count(const transeg_db *db);
TRANSEG_API const char *transeg_warning(const transeg_db *db, int i);

/*
 * Release the per-thread state of the ILP solver (GLPK keeps one environment per thread). Call
 * it on a thread after its last transeg_segment / transeg_label, with none running on it;
 * harmless otherwise.
 */
TRANSEG_API void transeg_thread_cleanup(void);

#ifdef __cplusplus
}
#endif

#endif /* TRANSEG_H */
