/*
 * transeg.c - the public API (transeg.h) over the internal modules: a handle owns a store
 * connection, the signature index and the shape list, and every call composes the stages the
 * way the CLI does: tseg_transfer_prepare (signature), tseg_index_retrieve (the retrieved
 * shapes), tseg_transfer_run / tseg_transfer_set_segmentation + tseg_transfer_label.
 *
 * Invariants: db->index and db->shapes are loaded together, once, at the first call that
 * needs them (so shape names match the index); db->errcode / db->errmsg describe the last
 * call only (every entry point starts with begin()); the transfer of a call is freed before
 * it returns, after its outputs were copied out.
 *
 * References: method paper Sec. 3-4.3 (see segment/tseg_segment.h).
 */
#include "transeg.h"

#include "api_int.h"

#include "tseg_core.h"
#include "tseg_describe.h"
#include "tseg_index.h"
#include "tseg_mesh.h"
#include "tseg_segment.h"

#include <stdlib.h>
#include <string.h>

/* transeg.h's codes are tseg_status values. */
_Static_assert(TRANSEG_OK == (int)TSEG_OK && TRANSEG_NOMEM == (int)TSEG_NOMEM &&
                   TRANSEG_INVAL == (int)TSEG_INVAL && TRANSEG_IO == (int)TSEG_IO &&
                   TRANSEG_FORMAT == (int)TSEG_FORMAT && TRANSEG_DB == (int)TSEG_DB &&
                   TRANSEG_SOLVER == (int)TSEG_SOLVER &&
                   TRANSEG_INFEASIBLE == (int)TSEG_INFEASIBLE &&
                   TRANSEG_NUMERIC == (int)TSEG_NUMERIC && TRANSEG_NOTFOUND == (int)TSEG_NOTFOUND,
               "transeg.h result codes must equal tseg_status");

struct transeg_db {
    tseg_store *store;
    tseg_nn_index *index;  /* NULL until the first query / segment / label */
    tseg_shape_list shapes; /* loaded with the index; ordered by id */
    tseg_error err;        /* the last call's status and message */
    int32_t n_label_names; /* of the last transeg_label */
    char **label_names;
    int32_t n_warnings;    /* of the last transeg_segment / transeg_label */
    char warnings[TSEG_TRANSFER_MAX_WARNINGS][TSEG_TRANSFER_WARNING_SIZE];
};

/* ---------------------------------------------------------------- version and errors */

const char *transeg_version(void)
{
    return TRANSEG_VERSION;
}

int transeg_version_number(void)
{
    return TRANSEG_VERSION_NUMBER;
}

const char *transeg_errstr(int code)
{
    if (code < (int)TSEG_OK || code > (int)TSEG_CANCELED) return "unknown result code";
    return tseg_status_str((tseg_status)code);
}

int transeg_errcode(const transeg_db *db)
{
    return db ? (int)db->err.status : TRANSEG_NOMEM;
}

const char *transeg_errmsg(const transeg_db *db)
{
    if (!db) return "out of memory";
    if (db->err.status != TSEG_OK && !db->err.msg[0]) return tseg_status_str(db->err.status);
    return db->err.msg;
}

/* Start a call: clear the last call's error. */
static void begin(transeg_db *db)
{
    tseg_error_clear(&db->err);
}

/* End a call with rc (the message is already in db->err when rc came from a module). */
static int finish(transeg_db *db, tseg_status rc)
{
    if (rc != TSEG_OK && db->err.status == TSEG_OK) db->err.status = rc;
    if (rc == TSEG_OK) tseg_error_clear(&db->err);
    return (int)rc;
}

/* ---------------------------------------------------------------- open, close */

int transeg_open(const char *path, int flags, transeg_db **out_db)
{
    if (!out_db) return TRANSEG_INVAL;
    transeg_db *db = tseg_calloc(1, sizeof *db);
    *out_db = db;
    if (!db) return TRANSEG_NOMEM;
    begin(db);
    if (!path)
        return finish(db, tseg_error_set(&db->err, TSEG_INVAL, "transeg_open: NULL path"));
    int readonly = (flags & TRANSEG_OPEN_READONLY) != 0;
    int readwrite = (flags & TRANSEG_OPEN_READWRITE) != 0;
    int create = (flags & TRANSEG_OPEN_CREATE) != 0;
    if (readonly == readwrite || (create && !readwrite) ||
        (flags & ~(TRANSEG_OPEN_READONLY | TRANSEG_OPEN_READWRITE | TRANSEG_OPEN_CREATE)))
        return finish(db, tseg_error_set(&db->err, TSEG_INVAL,
                                         "transeg_open: %s: bad flags 0x%x (one of READONLY "
                                         "and READWRITE, CREATE only with READWRITE)",
                                         path, (unsigned)flags));
    tseg_store_mode mode = readonly ? TSEG_STORE_READONLY
                                    : create ? TSEG_STORE_CREATE : TSEG_STORE_READWRITE;
    return finish(db, tseg_store_open(path, mode, &db->store, &db->err));
}

int transeg_open_none(transeg_db **out_db)
{
    if (!out_db) return TRANSEG_INVAL;
    transeg_db *db = tseg_calloc(1, sizeof *db);
    *out_db = db;
    if (!db) return TRANSEG_NOMEM;
    begin(db);
    return finish(db, TSEG_OK);
}

static void free_label_names(transeg_db *db)
{
    for (int32_t i = 0; db->label_names && i < db->n_label_names; i++)
        tseg_free(db->label_names[i]);
    tseg_free(db->label_names);
    db->label_names = NULL;
    db->n_label_names = 0;
}

void transeg_close(transeg_db *db)
{
    if (!db) return;
    free_label_names(db);
    tseg_shape_list_free(&db->shapes);
    tseg_nn_index_destroy(db->index);
    tseg_store_close(db->store);
    tseg_free(db);
}

/* The index and the shape list, loaded at the first call that needs them. */
static tseg_status ensure_index(transeg_db *db)
{
    if (db->index) return TSEG_OK;
    if (!db->store)
        return tseg_error_set(&db->err, TSEG_INVAL, "the handle has no open database "
                              "(transeg_open failed, or transeg_open_none made it)");
    tseg_nn_index *index = NULL;
    tseg_status rc = tseg_nn_index_open(db->store, NULL, &index, &db->err);
    if (rc == TSEG_OK)
        rc = tseg_nn_index_require_dims(index, tseg_store_path(db->store), TSEG_SIGNATURE_DIMS,
                                        &db->err);
    if (rc == TSEG_OK) rc = tseg_store_list_shapes(db->store, &db->shapes, &db->err);
    if (rc != TSEG_OK) {
        tseg_nn_index_destroy(index);
        tseg_shape_list_free(&db->shapes);
        return rc;
    }
    db->index = index;
    return TSEG_OK;
}

/* ---------------------------------------------------------------- options, meshes */

void transeg_options_init(transeg_options *options)
{
    if (!options) return;
    memset(options, 0, sizeof *options);
    options->seed = 1;
}

void transeg_free(void *ptr)
{
    tseg_free(ptr);
}

int transeg_load_mesh_polygons(transeg_db *db, const char *path, double **out_vertices,
                               int32_t *out_n_vertices, int32_t **out_faces,
                               int32_t *out_n_faces, int32_t **out_triangle_face,
                               int32_t *out_n_file_faces)
{
    if (!db) return TRANSEG_INVAL;
    begin(db);
    if (!path || !out_vertices || !out_n_vertices || !out_faces || !out_n_faces)
        return finish(db, tseg_error_set(&db->err, TSEG_INVAL, "transeg_load_mesh: NULL argument"));
    *out_vertices = NULL;
    *out_faces = NULL;
    *out_n_vertices = *out_n_faces = 0;
    if (out_triangle_face) *out_triangle_face = NULL;
    if (out_n_file_faces) *out_n_file_faces = 0;
    tseg_mesh mesh = {0};
    tseg_status rc = tseg_mesh_load_file(path, NULL, &mesh, &db->err);
    if (rc != TSEG_OK) return finish(db, rc);
    int32_t *map = NULL;
    if (out_triangle_face) {
        map = tseg_malloc_array((size_t)mesh.n_faces, sizeof *map);
        if (!map) {
            tseg_mesh_free(&mesh);
            return finish(db, tseg_error_set(&db->err, TSEG_NOMEM, "%s: out of memory", path));
        }
        for (int32_t t = 0; t < mesh.n_faces; t++)
            map[t] = mesh.origin ? mesh.origin->triangle_face[t] : t;
        *out_triangle_face = map;
    }
    if (out_n_file_faces) *out_n_file_faces = tseg_mesh_input_faces(&mesh);
    *out_vertices = mesh.vertices;
    *out_faces = mesh.faces;
    *out_n_vertices = mesh.n_vertices;
    *out_n_faces = mesh.n_faces;
    mesh.vertices = NULL;
    mesh.faces = NULL;
    tseg_mesh_free(&mesh); /* the origin */
    return finish(db, TSEG_OK);
}

int transeg_load_mesh(transeg_db *db, const char *path, double **out_vertices,
                      int32_t *out_n_vertices, int32_t **out_faces, int32_t *out_n_faces)
{
    return transeg_load_mesh_polygons(db, path, out_vertices, out_n_vertices, out_faces,
                                      out_n_faces, NULL, NULL);
}

/*
 * The caller's arrays (borrowed: the const is only cast away because tseg_mesh is plain
 * data; nothing writes through it), validated and repaired into *out (owned, tseg_mesh_free).
 */
static tseg_status borrow_mesh(transeg_db *db, const char *fn, const double *vertices,
                               int32_t n_vertices, const int32_t *faces, int32_t n_faces,
                               tseg_mesh *out)
{
    memset(out, 0, sizeof *out);
    if (!db->store) return ensure_index(db); /* its message: no open database */
    if (!vertices || !faces)
        return tseg_error_set(&db->err, TSEG_INVAL, "%s: NULL vertices or faces", fn);
    if (n_vertices < 3 || n_faces < 1)
        return tseg_error_set(&db->err, TSEG_FORMAT,
                              "%s: a mesh needs at least 3 vertices and 1 face (%d and %d "
                              "given)", fn, (int)n_vertices, (int)n_faces);
    tseg_mesh given = {0};
    given.n_vertices = n_vertices;
    given.n_faces = n_faces;
    given.vertices = (double *)vertices;
    given.faces = (int32_t *)faces;
    /* The method runs on the repaired mesh (faces without area and unused vertices out,
       mesh/repair.c); results go back one per given face through out->origin. */
    return tseg_mesh_repair(&given, fn, NULL, out, &db->err);
}

/* Transfer parameters from options on top of the task's defaults. */
static tseg_status options_params(transeg_db *db, const char *fn, const transeg_options *options,
                                  int labeling, tseg_transfer_params *out)
{
    transeg_options defaults;
    transeg_options_init(&defaults);
    if (!options) options = &defaults;
    tseg_transfer_params_init(out, options->seed);
    if (labeling) tseg_transfer_params_for_labeling(out);
    if (options->n_params < 0 || (options->n_params > 0 && !options->params))
        return tseg_error_set(&db->err, TSEG_INVAL, "%s: options: %d params at %p", fn,
                              (int)options->n_params, (const void *)options->params);
    for (int32_t p = 0; p < options->n_params; p++) {
        if (!options->params[p])
            return tseg_error_set(&db->err, TSEG_INVAL, "%s: options: params[%d] is NULL", fn,
                                  (int)p);
        tseg_status rc = tseg_transfer_param_assign(out, options->params[p], &db->err);
        if (rc != TSEG_OK)
            return tseg_error_wrap(&db->err, rc, "%s: options: params[%d]", fn, (int)p);
    }
    if (options->n_retrieve < 0 || options->n_segments < 0)
        return tseg_error_set(&db->err, TSEG_INVAL,
                              "%s: options: n_retrieve (%d) and n_segments (%d) must be >= 0", fn,
                              (int)options->n_retrieve, (int)options->n_segments);
    if (options->n_retrieve > 0) out->n_retrieve = options->n_retrieve;
    if (options->n_segments > 0) out->select.fixed_k = options->n_segments;
    tseg_status rc = tseg_transfer_params_check(out, &db->err);
    if (rc != TSEG_OK) return tseg_error_wrap(&db->err, rc, "%s: options", fn);
    return TSEG_OK;
}

/* The retrieval of tx->signature from the database, as tx->params ask for it (the CLI's
   transfer_cli_run does the same). */
static tseg_status retrieve(transeg_db *db, const tseg_transfer *tx, tseg_retrieval *out)
{
    return tseg_api_retrieve(db->store, db->index, tx, 0, out, &db->err);
}

static void keep_warnings(transeg_db *db, const tseg_transfer *tx)
{
    db->n_warnings = tx->n_warnings;
    for (int32_t w = 0; w < tx->n_warnings; w++)
        memcpy(db->warnings[w], tx->warnings[w], sizeof db->warnings[w]);
}

int transeg_warning_count(const transeg_db *db)
{
    return db ? (int)db->n_warnings : 0;
}

const char *transeg_warning(const transeg_db *db, int i)
{
    if (!db || i < 0 || i >= db->n_warnings) return NULL;
    return db->warnings[i];
}

void transeg_thread_cleanup(void)
{
    tseg_segment_thread_cleanup();
}

/* ---------------------------------------------------------------- query */

static int compare_shape_id(const void *key, const void *elem)
{
    int64_t id = *(const int64_t *)key, other = ((const tseg_shape_info *)elem)->id;
    return (id > other) - (id < other);
}

int transeg_query(transeg_db *db, const double *vertices, int32_t n_vertices,
                  const int32_t *faces, int32_t n_faces, int32_t k, transeg_match *out_matches,
                  int32_t *out_n)
{
    if (!db) return TRANSEG_INVAL;
    begin(db);
    if (!out_matches || !out_n)
        return finish(db, tseg_error_set(&db->err, TSEG_INVAL, "transeg_query: NULL output"));
    *out_n = 0;
    if (k < 1)
        return finish(db, tseg_error_set(&db->err, TSEG_INVAL, "transeg_query: k = %d; it "
                                         "must be at least 1", (int)k));
    /* The mesh is described as ingest describes the stored shapes (default describe
       parameters, whose seeds do not follow a transfer seed), as `transeg query` does. */
    tseg_mesh mesh;
    tseg_topology topology;
    memset(&topology, 0, sizeof topology);
    tseg_describe_context *context = NULL;
    double signature[TSEG_SIGNATURE_DIMS];
    int64_t *ids = NULL;
    double *distances = NULL;
    tseg_status rc = borrow_mesh(db, "transeg_query", vertices, n_vertices, faces, n_faces, &mesh);
    if (rc == TSEG_OK) rc = ensure_index(db);
    if (rc == TSEG_OK) rc = tseg_topology_build(&mesh, &topology, &db->err);
    if (rc == TSEG_OK) {
        tseg_describe_params describe;
        tseg_describe_params_init(&describe);
        rc = tseg_describe_context_create(&mesh, &topology, &describe, NULL, &context, &db->err);
    }
    if (rc == TSEG_OK) {
        rc = tseg_describe_signature(context, signature);
        if (rc != TSEG_OK)
            tseg_error_set(&db->err, rc, "transeg_query: cannot compute the signature: %s",
                           tseg_status_str(rc));
    }
    if (rc == TSEG_OK) {
        ids = tseg_malloc_array((size_t)k, sizeof *ids);
        distances = tseg_malloc_array((size_t)k, sizeof *distances);
        if (!ids || !distances) rc = tseg_error_set(&db->err, TSEG_NOMEM, "out of memory");
    }
    int32_t n = 0;
    if (rc == TSEG_OK)
        rc = tseg_nn_index_query(db->index, signature, k, 0, ids, distances, &n, &db->err);
    for (int32_t i = 0; rc == TSEG_OK && i < n; i++) {
        const tseg_shape_info *shape =
            bsearch(&ids[i], db->shapes.shapes, (size_t)db->shapes.n, sizeof *db->shapes.shapes,
                    compare_shape_id);
        if (!shape) {
            rc = tseg_error_set(&db->err, TSEG_DB, "%s: indexed shape %lld is not stored",
                                tseg_store_path(db->store), (long long)ids[i]);
            break;
        }
        out_matches[i].shape_id = ids[i];
        out_matches[i].distance = distances[i];
        out_matches[i].name = shape->name;
        out_matches[i].category = shape->category ? shape->category : "";
    }
    if (rc == TSEG_OK) *out_n = n;
    tseg_free(ids);
    tseg_free(distances);
    tseg_describe_context_destroy(context);
    tseg_topology_free(&topology);
    tseg_mesh_free(&mesh);
    return finish(db, rc);
}

/* ---------------------------------------------------------------- segment, label */

int transeg_segment(transeg_db *db, const double *vertices, int32_t n_vertices,
                    const int32_t *faces, int32_t n_faces, const transeg_options *options,
                    int32_t *out_face_segment, int32_t *out_n_segments)
{
    if (!db) return TRANSEG_INVAL;
    begin(db);
    db->n_warnings = 0;
    if (!out_face_segment || !out_n_segments)
        return finish(db, tseg_error_set(&db->err, TSEG_INVAL, "transeg_segment: NULL output"));
    *out_n_segments = 0;
    tseg_mesh mesh;
    tseg_transfer_params params;
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    tseg_retrieval ret;
    memset(&ret, 0, sizeof ret);
    tseg_status rc =
        borrow_mesh(db, "transeg_segment", vertices, n_vertices, faces, n_faces, &mesh);
    if (rc == TSEG_OK) rc = options_params(db, "transeg_segment", options, 0, &params);
    if (rc == TSEG_OK) rc = ensure_index(db);
    if (rc == TSEG_OK) rc = tseg_transfer_init(&tx, &mesh, &params, &db->err);
    if (rc == TSEG_OK) rc = tseg_transfer_prepare(&tx, NULL, &db->err);
    if (rc == TSEG_OK) rc = retrieve(db, &tx, &ret);
    if (rc == TSEG_OK) rc = tseg_transfer_run(&tx, &ret, 0, NULL, &db->err);
    if (rc == TSEG_OK) /* one id per given face, renumbered by first face */
        *out_n_segments = tseg_mesh_to_input_segments(&mesh, tx.face_segment, out_face_segment);
    keep_warnings(db, &tx);
    tseg_retrieval_free(&ret);
    tseg_transfer_free(&tx);
    tseg_mesh_free(&mesh);
    return finish(db, rc);
}

int transeg_label(transeg_db *db, const double *vertices, int32_t n_vertices,
                  const int32_t *faces, int32_t n_faces, const int32_t *face_segment,
                  const transeg_options *options, int32_t *out_face_label, int32_t *out_n_labels,
                  const char *const **out_label_names)
{
    if (!db) return TRANSEG_INVAL;
    begin(db);
    db->n_warnings = 0;
    free_label_names(db);
    if (out_n_labels) *out_n_labels = 0;
    if (out_label_names) *out_label_names = NULL;
    if (!out_face_label)
        return finish(db, tseg_error_set(&db->err, TSEG_INVAL, "transeg_label: NULL output"));
    tseg_mesh mesh;
    tseg_transfer_params params;
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    tseg_retrieval ret;
    memset(&ret, 0, sizeof ret);
    int32_t *triangle_segment = NULL;
    tseg_status rc = borrow_mesh(db, "transeg_label", vertices, n_vertices, faces, n_faces, &mesh);
    if (rc == TSEG_OK) rc = options_params(db, "transeg_label", options, 1, &params);
    if (rc == TSEG_OK) rc = ensure_index(db);
    if (rc == TSEG_OK) rc = tseg_transfer_init(&tx, &mesh, &params, &db->err);
    if (rc == TSEG_OK) rc = tseg_transfer_prepare(&tx, NULL, &db->err);
    if (rc == TSEG_OK) rc = retrieve(db, &tx, &ret);
    if (face_segment) {
        int32_t n_segments = 0;
        for (int32_t f = 0; rc == TSEG_OK && f < n_faces; f++) {
            if (face_segment[f] < 0 || face_segment[f] >= n_faces)
                rc = tseg_error_set(&db->err, TSEG_FORMAT, "transeg_label: face %d has segment "
                                    "id %d (ids are 0..n-1 with n <= %d faces)", (int)f,
                                    (int)face_segment[f], (int)n_faces);
            else if (face_segment[f] + 1 > n_segments)
                n_segments = face_segment[f] + 1;
        }
        if (rc == TSEG_OK) rc = tseg_transfer_retrieve(&tx, &ret, NULL, &db->err);
        /* The given ids per given face onto the repaired mesh's triangles, renumbered. */
        if (rc == TSEG_OK && mesh.origin) {
            triangle_segment = tseg_malloc_array((size_t)mesh.n_faces, sizeof *triangle_segment);
            if (!triangle_segment) rc = tseg_error_set(&db->err, TSEG_NOMEM, "out of memory");
        }
        if (rc == TSEG_OK && triangle_segment) {
            tseg_mesh_from_input(&mesh, face_segment, triangle_segment);
            tseg_mesh plain = mesh; /* renumber over the triangles themselves */
            plain.origin = NULL;
            n_segments = tseg_mesh_to_input_segments(&plain, triangle_segment, triangle_segment);
        }
        if (rc == TSEG_OK)
            rc = tseg_transfer_set_segmentation(&tx, triangle_segment ? triangle_segment
                                                                      : face_segment,
                                                n_segments, NULL, &db->err);
        if (rc == TSEG_OK) rc = tseg_transfer_label(&tx, NULL, &db->err);
    } else if (rc == TSEG_OK) {
        rc = tseg_transfer_run(&tx, &ret, 1, NULL, &db->err);
    }
    if (rc == TSEG_OK) {
        db->label_names = tseg_calloc((size_t)(tx.n_labels > 0 ? tx.n_labels : 1),
                                      sizeof *db->label_names);
        if (!db->label_names) rc = tseg_error_set(&db->err, TSEG_NOMEM, "out of memory");
        for (int32_t l = 0; rc == TSEG_OK && l < tx.n_labels; l++) {
            db->label_names[l] = tseg_strdup(tx.label_names[l]);
            db->n_label_names = l + 1;
            if (!db->label_names[l]) rc = tseg_error_set(&db->err, TSEG_NOMEM, "out of memory");
        }
    }
    if (rc == TSEG_OK) {
        tseg_mesh_to_input(&mesh, tx.face_label, out_face_label);
        if (out_n_labels) *out_n_labels = db->n_label_names;
        if (out_label_names) *out_label_names = (const char *const *)db->label_names;
    } else {
        free_label_names(db);
    }
    keep_warnings(db, &tx);
    tseg_retrieval_free(&ret);
    tseg_transfer_free(&tx);
    tseg_free(triangle_segment);
    tseg_mesh_free(&mesh);
    return finish(db, rc);
}
