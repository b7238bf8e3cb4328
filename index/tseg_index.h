/*
 * tseg_index.h - the SQLite store of shapes, segmentations, segment descriptors and
 * signatures, and the FLANN nearest-neighbour index over the signatures.
 *
 * index/ is the only module that calls sqlite3_* or flann_*. Schema and BLOB layouts:
 * sql/schema.sql and sql/README.md. All ids are SQLite rowids (int64).
 *
 * Writes: the ingest driver wraps each shape in tseg_store_begin / tseg_store_commit (or
 * tseg_store_rollback), so a crash leaves only complete shapes.
 *
 * A tseg_store handle is not thread-safe; use one per thread.
 */
#ifndef TSEG_INDEX_H
#define TSEG_INDEX_H

#include "tseg_core.h"
#include "tseg_mesh.h"
#include "tseg_retrieval.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct tseg_store tseg_store; /* opaque: sqlite3 connection + prepared statements */

/* Length of a stored segment descriptor (TSEG_DESCRIBE_DIMS in describe/tseg_describe.h). */
#define TSEG_INDEX_DESCRIPTOR_DIMS 79

/* How tseg_store_open opens a database. */
typedef enum tseg_store_mode {
    TSEG_STORE_READWRITE = 0, /* an existing database of this build's schema, read and written */
    TSEG_STORE_CREATE = 1,    /* read-write; a missing database is created, an older one
                                 migrated */
    TSEG_STORE_READONLY = 2   /* reads only: nothing is written, neither into the file nor
                                 beside it (no -wal, -shm, .flann files), so a database in a
                                 folder the user cannot write can be read */
} tseg_store_mode;

/*
 * Open a database. Read-write modes: WAL, foreign keys on, a 30 s busy timeout. A missing file
 * is TSEG_IO (without TSEG_STORE_CREATE); a database whose schema is missing or older than
 * this build is TSEG_DB (run ingest on it to upgrade); a schema newer than this build is
 * always TSEG_DB.
 *
 * TSEG_STORE_READONLY opens the file as SQLite's "immutable" database (no locks, no
 * write-ahead log, no shared-memory file) unless a write-ahead log <path>-wal exists beside it
 * (an ingest is writing, or one was interrupted): then it reads through the log with SQLite's
 * ordinary read-only locking, which uses the -shm file beside it. An immutable handle does
 * not see, and must not overlap with, an ingest that starts writing after it was opened.
 */
tseg_status tseg_store_open(const char *path, tseg_store_mode mode, tseg_store **out_store,
                            tseg_error *err);
void tseg_store_close(tseg_store *store);
/* Path the store was opened with (borrowed). */
const char *tseg_store_path(const tseg_store *store);
/* 1 when the store was opened TSEG_STORE_READONLY. */
int tseg_store_is_readonly(const tseg_store *store);

tseg_status tseg_store_begin(tseg_store *store, tseg_error *err);
/*
 * tseg_store_begin waiting at most wait_ms (>= 0) for another connection's write lock instead
 * of the connection's busy timeout. A lock still held then is TSEG_DB with *out_busy = 1:
 * retryable, no transaction was started. Any other failure sets *out_busy = 0.
 */
tseg_status tseg_store_begin_wait(tseg_store *store, int wait_ms, int *out_busy,
                                  tseg_error *err);
tseg_status tseg_store_commit(tseg_store *store, tseg_error *err);
void tseg_store_rollback(tseg_store *store);

/* ---------------------------------------------------------------- writing */

/* Find or create a collection by name (e.g. "psb", "labeled-psb"). */
tseg_status tseg_store_collection(tseg_store *store, const char *name, const char *source,
                                  int64_t *out_collection_id, tseg_error *err);

/* What a shape row holds besides its mesh and signature. Strings are borrowed. */
typedef struct tseg_shape_info {
    int64_t id;           /* filled on read */
    int64_t collection_id;
    const char *name;     /* e.g. "1" for PSB model 1; unique in the database */
    const char *category; /* e.g. "Human"; may be NULL/"" when unknown */
    const char *source_entry; /* archive entry or file path the mesh came from */
    uint64_t content_hash;    /* tseg_mesh_hash */
    int32_t n_vertices;
    int32_t n_faces;
} tseg_shape_info;

/*
 * Look a shape up: TSEG_NOTFOUND when absent. Names are unique; content hashes are not (the
 * PSB holds byte-identical meshes under different ids), so by_hash returns the lowest id with
 * that hash, and tseg_store_find_shape matches name and hash together (re-ingest detection).
 */
tseg_status tseg_store_find_shape_by_hash(tseg_store *store, uint64_t content_hash,
                                          int64_t *out_shape_id, tseg_error *err);
tseg_status tseg_store_find_shape(tseg_store *store, const char *name, uint64_t content_hash,
                                  int64_t *out_shape_id, tseg_error *err);
tseg_status tseg_store_find_shape_by_name(tseg_store *store, const char *name,
                                          int64_t *out_shape_id, tseg_error *err);

/* Insert a shape with its mesh and signature [n_signature]. A name already stored: TSEG_DB. */
tseg_status tseg_store_insert_shape(tseg_store *store, const tseg_shape_info *info,
                                    const tseg_mesh *mesh, const double *signature,
                                    int32_t n_signature, int64_t *out_shape_id, tseg_error *err);

/*
 * Insert a segmentation of a shape: face_segment [n_faces] with ids 0..n_segments-1,
 * descriptors [n_segments*79], segment_labels [n_segments] canonical label names or NULL
 * (whole array NULL for unlabeled segmentations). source names the file/entry; (shape,
 * source) is unique: inserting an existing pair returns TSEG_OK with *out_id of the existing
 * row and changes nothing.
 */
tseg_status tseg_store_insert_segmentation(tseg_store *store, int64_t shape_id,
                                           tseg_segmentation_kind kind, const char *source,
                                           int32_t n_faces, const int32_t *face_segment,
                                           int32_t n_segments, const double *descriptors,
                                           const char *const *segment_labels,
                                           int64_t *out_segmentation_id, tseg_error *err);

/* Does the shape already have a segmentation from this source? (0/1 in *out_exists) */
tseg_status tseg_store_has_segmentation(tseg_store *store, int64_t shape_id, const char *source,
                                        int *out_exists, tseg_error *err);

/*
 * Boundary statistics of a stored segmentation (describe/boundary.c,
 * tseg_describe_boundary_stats): length [n_cells] and boundary [n_cells], finite and
 * non-negative (TSEG_NUMERIC otherwise). Replaces an earlier row of the same segmentation.
 */
tseg_status tseg_store_insert_boundary_stats(tseg_store *store, int64_t segmentation_id,
                                             int32_t n_cells, const double *length,
                                             const double *boundary, tseg_error *err);
/* Does the shape's segmentation from this source have boundary statistics of n_cells cells?
   (0/1 in *out_exists; 0 also when there is no such segmentation or only another layout) */
tseg_status tseg_store_has_boundary_stats(tseg_store *store, int64_t shape_id, const char *source,
                                          int32_t n_cells, int *out_exists, tseg_error *err);
/*
 * Pool the boundary statistics of the human segmentations of shape_ids [n_shapes]: per shape
 * the mean over its human segmentations with statistics of n_cells cells (rows of another
 * layout are ignored), summed over the shapes into out_length / out_boundary [n_cells].
 * *out_n_shapes counts the shapes that had any (0: both arrays zero).
 */
tseg_status tseg_store_load_boundary_stats(tseg_store *store, const int64_t *shape_ids,
                                           int32_t n_shapes, int32_t n_cells,
                                           double *out_length, double *out_boundary,
                                           int32_t *out_n_shapes, tseg_error *err);

/*
 * The describe fields of a stored shape (sql/004_shape_fields.sql): its filled raw shape
 * diameter sdf [n_faces] and centricity [n_faces] (finite, >= 0; TSEG_NUMERIC otherwise) and
 * its longest geodesic distance (> 0), under the key params_key. Replaces an earlier row of
 * the shape.
 */
tseg_status tseg_store_insert_shape_fields(tseg_store *store, int64_t shape_id,
                                           uint64_t params_key, int32_t n_faces,
                                           const double *sdf, const double *centricity,
                                           double max_geodesic, tseg_error *err);
/* Load them into out_sdf [n_faces], out_centricity [n_faces] and *out_max_geodesic;
   *out_found = 0 (outputs unspecified) when the shape has no row, a row of another key or
   face count, or one whose values are not valid. */
tseg_status tseg_store_load_shape_fields(tseg_store *store, int64_t shape_id,
                                         uint64_t params_key, int32_t n_faces, double *out_sdf,
                                         double *out_centricity, double *out_max_geodesic,
                                         int *out_found, tseg_error *err);

/* ---------------------------------------------------------------- reading */

/* Owned shape list; free with tseg_shape_list_free. Strings are owned by the list. */
typedef struct tseg_shape_list {
    int64_t n;
    tseg_shape_info *shapes; /* [n], ordered by id */
} tseg_shape_list;

tseg_status tseg_store_list_shapes(tseg_store *store, tseg_shape_list *out_list,
                                   tseg_error *err);
void tseg_shape_list_free(tseg_shape_list *list);

tseg_status tseg_store_load_mesh(tseg_store *store, int64_t shape_id, tseg_mesh *out_mesh,
                                 tseg_error *err);

/* Dimensions of the stored signatures: 0 with *out_n = 0 when none are stored, -1 when
   they differ between shapes. */
tseg_status tseg_store_signature_dims(tseg_store *store, int32_t *out_dims, int64_t *out_n,
                                      tseg_error *err);
/* TSEG_DB naming the database when stored signatures exist and do not all have dims values
   (written by a build with another signature format); TSEG_OK otherwise. */
tseg_status tseg_store_require_signature_dims(tseg_store *store, int32_t dims, tseg_error *err);

/* All signatures: out_ids [n], out_signatures [n*dims] (owned, tseg_free). */
tseg_status tseg_store_load_signatures(tseg_store *store, int64_t **out_ids,
                                       double **out_signatures, int64_t *out_n,
                                       int32_t *out_dims, tseg_error *err);

/* One segmentation's metadata. */
typedef struct tseg_segmentation_info {
    int64_t id;
    int64_t shape_id;
    tseg_segmentation_kind kind;
    char source[256];
    int32_t n_segments;
} tseg_segmentation_info;

/* Segmentations of a shape (owned array, tseg_free), ordered by id. */
tseg_status tseg_store_list_segmentations(tseg_store *store, int64_t shape_id,
                                          tseg_segmentation_info **out_list, int32_t *out_n,
                                          tseg_error *err);

/* Per-face segment ids [n_faces] of a segmentation (owned, tseg_free). */
tseg_status tseg_store_load_face_segments(tseg_store *store, int64_t segmentation_id,
                                          int32_t **out_face_segment, int32_t *out_n_faces,
                                          tseg_error *err);

/*
 * Segment descriptors of a set of shapes, the columns of X in Eq. 1. shape_ids NULL means
 * every stored shape. kind_mask selects segmentation kinds (bit (1 << kind)); 0 means all.
 * Segments with no faces are left out. Order: by the order of shape_ids, then segmentation id,
 * then segment index. Owned; free with tseg_segment_set_free (tseg_retrieval.h).
 */
tseg_status tseg_store_load_segments(tseg_store *store, const int64_t *shape_ids,
                                     int32_t n_shapes, unsigned kind_mask,
                                     tseg_segment_set *out_set, tseg_error *err);

/*
 * Label adjacency learned from the database: out_adjacent [n_labels*n_labels] (owned) is 1
 * where some stored labeled shape has faces of the two labels sharing an edge (and on the
 * diagonal). Label ids as in tseg_store_load_segments' vocabulary: the store's global label
 * ids. out_n_labels receives the vocabulary size. The labels of shape exclude_shape_id
 * (0 = none) and of every stored shape with the same mesh (content hash) do not count: a
 * leave-one-out query must not learn from its own labeling.
 */
tseg_status tseg_store_label_adjacency(tseg_store *store, int64_t exclude_shape_id,
                                       uint8_t **out_adjacent,
                                       int32_t *out_n_labels, tseg_error *err);

/* ---------------------------------------------------------------- summary */

typedef struct tseg_category_count {
    char *collection;   /* owned */
    char *category;     /* owned; "" when unknown */
    int64_t n_shapes;
    int64_t n_human;    /* segmentations of kind TSEG_SEGMENTATION_HUMAN */
    int64_t n_labeled;  /* segmentations of kind TSEG_SEGMENTATION_LABELS */
    int64_t n_segments;
} tseg_category_count;

typedef struct tseg_label_count {
    char *name;         /* owned */
    int64_t n_segments; /* stored segments carrying the label */
    int64_t n_shapes;   /* shapes with at least one such segment */
} tseg_label_count;

/* What a database holds, for `transeg info`. Free with tseg_store_summary_free. */
typedef struct tseg_store_summary {
    int32_t schema_version;
    int64_t n_shapes, n_segmentations, n_segments;
    int64_t n_human;          /* human segmentations */
    int64_t n_boundary_stats; /* of them, with boundary statistics (migration 003) */
    int32_t n_categories;
    tseg_category_count *categories; /* ordered by collection, then category */
    int32_t n_labels;
    tseg_label_count *labels;        /* [n_labels] indexed by label id */
} tseg_store_summary;

tseg_status tseg_store_summarize(tseg_store *store, tseg_store_summary *out_summary,
                                 tseg_error *err);
void tseg_store_summary_free(tseg_store_summary *summary);

/* ---------------------------------------------------------------- nearest neighbours */

typedef struct tseg_nn_index tseg_nn_index; /* opaque: FLANN index + its copy of the data */

/*
 * Open the signature index for a store: load <db path>.flann if it matches the database's
 * signatures (same ids and content stamp, kept in <db path>.flann.stamp), otherwise build it
 * with FLANN and save it (a failure to save is only logged: the index still works in memory).
 * A store opened TSEG_STORE_READONLY never saves: the index is then built in memory. A
 * database without signatures gives an empty index. rep may be NULL.
 */
tseg_status tseg_nn_index_open(tseg_store *store, const tseg_reporter *rep,
                               tseg_nn_index **out_index, tseg_error *err);
void tseg_nn_index_destroy(tseg_nn_index *index);

/* Number of indexed shapes; signature length; whether the FLANN file was loaded (1) rather
   than built (0) by tseg_nn_index_open. */
int64_t tseg_nn_index_size(const tseg_nn_index *index);
int32_t tseg_nn_index_dims(const tseg_nn_index *index);
/*
 * TSEG_DB with a message naming the database when the index's signatures do not have dims
 * dimensions (a database written by a build with another signature format), else TSEG_OK.
 */
tseg_status tseg_nn_index_require_dims(const tseg_nn_index *index, const char *db_path,
                                       int32_t dims, tseg_error *err);

int tseg_nn_index_was_loaded(const tseg_nn_index *index);

/*
 * How far apart the stored shapes are: the given quantile (0..1, linear interpolation) of the
 * distances from each stored shape to its nearest other stored shape (measured when the index
 * is opened, on at most 2000 shapes, every (n/2000)-th). A query whose nearest shape is
 * farther than, say, the 0.99 quantile is unlike anything the database holds. NaN for fewer
 * than 2 stored shapes or a quantile outside [0, 1].
 */
double tseg_nn_index_spread(const tseg_nn_index *index, double quantile);

/*
 * The k nearest stored shapes to signature [dims], skipping exclude_shape_id (0 = none).
 * out_shape_ids [k], out_distances [k]; *out_n <= k found. The distance is the Euclidean
 * distance between element-wise square roots of the signatures (negative entries count as
 * 0): for L1-normalised histograms that is sqrt(2) times the Hellinger distance, in [0, sqrt 2].
 * Results equal an exact linear search in double precision (FLANN proposes candidates in
 * float; they are re-ranked exactly and the search falls back to a full scan whenever float
 * rounding could have hidden a closer shape). Ties are broken by shape id, so results are
 * deterministic. Not thread-safe: FLANN's C API sets its global log level on every search.
 */
tseg_status tseg_nn_index_query(const tseg_nn_index *index, const double *signature,
                                int32_t k, int64_t exclude_shape_id, int64_t *out_shape_ids,
                                double *out_distances, int32_t *out_n, tseg_error *err);

/* ---------------------------------------------------------------- retrieval */

/* What tseg_index_retrieve fetches for a query (tseg_retrieval.h). */
typedef struct tseg_retrieval_request {
    int32_t n_shapes;           /* the top n usable shapes (Sec. 3: 10) */
    int64_t exclude_shape_id;   /* left out, with every stored shape of the same mesh (content
                                   hash): leave-one-out; 0 = none */
    tseg_segmentation_kind kind; /* the segmentations whose segments form X */
    int same_category;          /* keep only the nearest usable shape's stored category (and
                                   uncategorized shapes) */
    int with_labels;            /* load the shapes' meshes and labeled segmentations and the
                                   database's label adjacency (labeling) */
    double spread_quantile;     /* > 0: the retrieval's spread at this quantile */
} tseg_retrieval_request;

/*
 * Retrieve the stored shapes nearest to signature [TSEG_SIGNATURE_DIMS]: the first
 * request->n_shapes of the ranking that have a segmentation of the request's kind (others
 * are counted as skipped), with request->same_category only those of the first such shape's
 * category, each with its segmentations of the kind, their segments with descriptors (order:
 * shapes, segmentation id, segment index), the pooled boundary statistics of their human
 * segmentations, and with request->with_labels their meshes, labeled segmentations and the
 * label adjacency of the database without request->exclude_shape_id. *out is filled (owned;
 * tseg_retrieval_free); an empty retrieval (no usable shape) is TSEG_OK with n_shapes 0.
 * TSEG_DB when the index's signatures do not match this build or a stored labeling does not
 * fit its mesh.
 */
tseg_status tseg_index_retrieve(tseg_store *store, const tseg_nn_index *index,
                                const double *signature, const tseg_retrieval_request *request,
                                tseg_retrieval *out, tseg_error *err);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_INDEX_H */
