/*
 * ingest.c - the ingest driver: one pass over a collection, describing on worker threads,
 * writing on the calling thread, one transaction per shape.
 *
 * Flow (see tseg_ingest.h for the contract):
 *   reader callback (calling thread): parse the mesh, hash it, decide what the shape needs
 *     (everything / only missing segmentations / nothing) from the store, queue a job;
 *   workers (ingest_job.c): topology, describe context, signature, parse and describe each
 *     needed .seg and labels file; bad files become skips inside the job;
 *   calling thread: whenever it waits (queue full, end of pass), it writes finished jobs in
 *     sequence order, each in its own transaction.
 *
 * Only the calling thread touches the store and the reporter. The number of jobs in flight
 * is bounded (2 per worker + 2), which bounds memory to a few meshes beyond what the reader
 * itself buffers.
 *
 * References: method paper Sec. 3-4.1; SQLite transactions (kill safety).
 */
#include "ingest_int.h"

#include <pthread.h>
#include <stdio.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>

void tseg_ingest_params_init(tseg_ingest_params *params)
{
    memset(params, 0, sizeof *params);
    params->layout = TSEG_LAYOUT_AUTO;
    params->n_threads = 2;
    tseg_mesh_load_params load;
    tseg_mesh_load_params_init(&load);
    params->max_faces = load.max_faces;
    params->busy_wait_seconds = 600.0;
    tseg_describe_params_init(&params->describe);
}

void tseg_ingest_summary_free(tseg_ingest_summary *summary)
{
    if (!summary) return;
    tseg_free(summary->skipped);
    summary->skipped = NULL;
    summary->n_skipped = 0;
}

void tseg_ingest_source_key(const char *entry_name, tseg_segmentation_kind kind, char *out,
                            size_t size)
{
    const char *key = entry_name ? entry_name : "";
    if (kind == TSEG_SEGMENTATION_HUMAN) {
        const char *p = strstr(key, "data/seg/");
        while (p && p != key && p[-1] != '/') p = strstr(p + 1, "data/seg/");
        if (p) key = p;
    } else {
        /* last two path components */
        const char *last = strrchr(key, '/');
        if (last && last != key) {
            const char *q = last - 1;
            while (q > key && q[-1] != '/') q--;
            key = q;
        }
    }
    snprintf(out, size, "%s", key);
}

/* ---------------------------------------------------------------- the driver state */

typedef struct name_hash {
    char *name;
    uint64_t hash;
} name_hash;

typedef struct driver {
    tseg_store *store;
    const tseg_ingest_params *params;
    const tseg_reporter *rep;
    tseg_ingest_summary *summary;
    char collection_name[128];
    const char *source_path;
    int64_t collection_id;
    tseg_error *err;

    /* threads */
    pthread_mutex_t lock;
    pthread_cond_t work_ready;  /* workers wait for jobs */
    pthread_cond_t job_done;    /* the writer waits for results */
    tseg_ingest_job *queue_head, *queue_tail;
    int stopping;
    int n_workers;
    pthread_t *workers;

    /* in flight, by sequence: pending[seq % capacity] */
    tseg_ingest_job **pending;
    int64_t capacity;
    int64_t next_seq;     /* next sequence to dispatch */
    int64_t next_write;   /* next sequence to write */
    tseg_status fatal;

    /* names and hashes dispatched in this run (duplicate detection) */
    tseg_vec seen;
    tseg_vec skips;
    long total_known;
} driver;

/* The reader's progress ("reading <path>") is shown until the first shape is written; after
   that only "ingest" progress is, so the two stages do not take turns on one progress bar. */
static int reader_progress(void *user, const char *stage, long done, long total)
{
    driver *d = user;
    if (d->next_write > 0) return 0;
    return tseg_report_progress(d->rep, stage, done, total);
}

static void reader_log(void *user, tseg_log_level level, const char *msg)
{
    driver *d = user;
    if (d->rep && d->rep->log) d->rep->log(d->rep->user, level, msg);
}

static void *worker_main(void *arg)
{
    driver *d = arg;
    pthread_mutex_lock(&d->lock);
    for (;;) {
        while (!d->queue_head && !d->stopping) pthread_cond_wait(&d->work_ready, &d->lock);
        if (!d->queue_head) break;
        tseg_ingest_job *j = d->queue_head;
        d->queue_head = j->next;
        if (!d->queue_head) d->queue_tail = NULL;
        pthread_mutex_unlock(&d->lock);
        tseg_ingest_int_run_job(j, &d->params->describe);
        pthread_mutex_lock(&d->lock);
        j->done = 1;
        pthread_cond_broadcast(&d->job_done);
    }
    pthread_mutex_unlock(&d->lock);
    return NULL;
}

static void record_skip(driver *d, const char *entry, const char *model, tseg_status status,
                        const char *reason)
{
    tseg_ingest_int_add_skip(&d->skips, entry, model, status, reason);
    tseg_report_log(d->rep, TSEG_LOG_WARN, "skipped %s: %s", entry ? entry : model, reason);
}

/* One step of the wait for another writer's lock (begin_write). */
#define BUSY_STEP_MS 1000

static tseg_status ensure_collection(driver *d)
{
    if (d->collection_id) return TSEG_OK;
    return tseg_store_collection(d->store, d->collection_name, d->source_path, &d->collection_id,
                                 d->err);
}

/* Wait for the write lock, in one-second steps so the wait can be reported, for at most
   busy_wait_seconds. */
static tseg_status begin_write(driver *d, const tseg_ingest_job *j)
{
    const double limit = d->params->busy_wait_seconds;
    double t0 = tseg_time_now();
    for (int attempt = 1;; attempt++) {
        int busy = 0;
        tseg_status st = tseg_store_begin_wait(d->store, BUSY_STEP_MS, &busy, d->err);
        if (st == TSEG_OK || !busy) return st;
        double waited = tseg_time_now() - t0;
        if (waited >= limit)
            return tseg_error_set(d->err, TSEG_DB,
                                  "%s: the database stayed locked by another writer for %.0f s "
                                  "(shape '%s' and the ones after it are not stored; the "
                                  "%d shape(s) stored before it are kept)",
                                  tseg_store_path(d->store), waited, j->model.name,
                                  d->summary->n_shapes_added);
        if (attempt == 1 || attempt % 10 == 0)
            tseg_report_log(d->rep, TSEG_LOG_WARN,
                            "database busy, retrying shape %s (waited %.0f s of at most %.0f s)",
                            j->model.name, waited, limit);
    }
}

/*
 * Under the write lock, what the store holds now: another writer may have stored the shape
 * since on_model looked. *io_shape_id becomes its id when it was stored with this mesh;
 * *out_conflict is set when the name was taken with another mesh.
 */
static tseg_status recheck_shape(driver *d, const tseg_ingest_job *j, int64_t *io_shape_id,
                                 int *out_conflict)
{
    *out_conflict = 0;
    if (*io_shape_id) return TSEG_OK;
    int64_t id = 0;
    tseg_error lerr;
    tseg_status st = tseg_store_find_shape_by_name(d->store, j->model.name, &id, &lerr);
    if (st == TSEG_NOTFOUND) return TSEG_OK;
    if (st == TSEG_OK) st = tseg_store_find_shape(d->store, j->model.name, j->hash, &id, &lerr);
    if (st == TSEG_NOTFOUND) {
        *out_conflict = 1;
        return TSEG_OK;
    }
    if (st != TSEG_OK) {
        if (d->err) *d->err = lerr;
        return st;
    }
    *io_shape_id = id;
    return TSEG_OK;
}

/* Is result r already stored on shape_id (with its boundary statistics when it has any)?
   *out_segmentation: the segmentation row exists; *out_stats: so do the statistics. */
static tseg_status recheck_result(driver *d, int64_t shape_id, const tseg_ingest_result *r,
                                  int *out_segmentation, int *out_stats)
{
    *out_segmentation = 0;
    *out_stats = 0;
    tseg_status st =
        tseg_store_has_segmentation(d->store, shape_id, r->source, out_segmentation, d->err);
    if (st == TSEG_OK && *out_segmentation && r->boundary)
        st = tseg_store_has_boundary_stats(d->store, shape_id, r->source, TSEG_BOUNDARY_CELLS,
                                           out_stats, d->err);
    return st;
}

/* Write one finished job (calling thread), in its own transaction. */
static tseg_status write_job(driver *d, tseg_ingest_job *j)
{
    tseg_ingest_summary *sum = d->summary;
    const tseg_model *m = &j->model;
    for (size_t i = 0; i < j->skips.size; i++) {
        const tseg_ingest_skip *s = &TSEG_VEC_AT(&j->skips, tseg_ingest_skip, i);
        record_skip(d, s->entry, s->model, s->status, s->reason);
    }
    sum->describe_seconds += j->seconds;
    if (j->status == TSEG_NOMEM) {
        tseg_error_set(d->err, TSEG_NOMEM, "%s", j->error.msg);
        return TSEG_NOMEM;
    }
    if (j->status != TSEG_OK) {
        /* The mesh cannot be described: skip the shape and everything attached to it. */
        char reason[TSEG_ERROR_MSG_SIZE + 128];
        snprintf(reason, sizeof reason, "%s (the shape and its %d segmentation file(s) are "
                 "skipped)", j->error.msg, m->n_segs + (m->labels.name ? 1 : 0));
        record_skip(d, m->mesh.name, m->name, j->status, reason);
        return TSEG_OK;
    }
    sum->n_shapes_described++;
    if (j->fields_reused) sum->n_contexts_reused++;
    if (j->existing_id && j->n_results == 0) return TSEG_OK; /* every new file was bad */

    tseg_status st = begin_write(d, j);
    if (st != TSEG_OK) return st; /* the message names the shape or the database */
    int64_t shape_id = j->existing_id;
    int conflict = 0, named = 0;
    st = recheck_shape(d, j, &shape_id, &conflict);
    if (st == TSEG_OK && conflict) {
        tseg_store_rollback(d->store);
        char reason[TSEG_ERROR_MSG_SIZE + 128];
        snprintf(reason, sizeof reason, "duplicate id: a shape named '%s' was stored with a "
                 "different mesh by another writer; the shape and its %d segmentation file(s) "
                 "are skipped", m->name, m->n_segs + (m->labels.name ? 1 : 0));
        record_skip(d, m->mesh.name, m->name, TSEG_FORMAT, reason);
        return TSEG_OK;
    }
    /* Stored by another writer between on_model's look-up and this transaction. */
    int stored_meanwhile = st == TSEG_OK && !j->existing_id && shape_id;
    if (st == TSEG_OK && !shape_id) {
        st = ensure_collection(d);
        if (st == TSEG_OK) {
            tseg_shape_info info;
            memset(&info, 0, sizeof info);
            info.collection_id = d->collection_id;
            info.name = m->name;
            info.category = m->category;
            info.source_entry = m->mesh.name;
            info.content_hash = j->hash;
            info.n_vertices = j->mesh.n_vertices;
            info.n_faces = j->mesh.n_faces;
            st = tseg_store_insert_shape(d->store, &info, &j->mesh, j->signature,
                                         TSEG_SIGNATURE_DIMS, &shape_id, d->err);
            named = st != TSEG_OK; /* the store's message names the shape */
        }
    }
    if (st == TSEG_OK && j->fields && !j->fields_reused)
        st = tseg_store_insert_shape_fields(d->store, shape_id, j->fields_key, j->mesh.n_faces,
                                            j->fields, j->fields + j->mesh.n_faces,
                                            j->fields_max_geodesic, d->err);
    int64_t added = 0, segments = 0, stats = 0, existing = 0;
    for (int32_t i = 0; i < j->n_results && st == TSEG_OK; i++) {
        tseg_ingest_result *r = &j->results[i];
        int has_segmentation = 0, has_stats = 0;
        if (shape_id != 0 && (j->existing_id || stored_meanwhile)) {
            st = recheck_result(d, shape_id, r, &has_segmentation, &has_stats);
            if (st != TSEG_OK) break;
        }
        if (has_segmentation && !r->stored) existing++;
        if (has_segmentation && (has_stats || !r->boundary)) continue;
        const int32_t *face_segment =
            r->kind == TSEG_SEGMENTATION_LABELS ? r->labels.face_label : r->face_segment;
        int64_t segmentation_id = 0;
        st = tseg_store_insert_segmentation(d->store, shape_id, r->kind, r->source,
                                            j->mesh.n_faces, face_segment, r->n_segments,
                                            r->descriptors,
                                            r->kind == TSEG_SEGMENTATION_LABELS
                                                ? (const char *const *)r->labels.names
                                                : NULL,
                                            &segmentation_id, d->err);
        if (st == TSEG_OK && r->boundary) {
            st = tseg_store_insert_boundary_stats(d->store, segmentation_id, TSEG_BOUNDARY_CELLS,
                                                  r->boundary, r->boundary + TSEG_BOUNDARY_CELLS,
                                                  d->err);
            if (st == TSEG_OK) stats++;
        }
        if (!r->stored && !has_segmentation) {
            added++;
            segments += r->n_segments;
        }
    }
    if (st == TSEG_OK) st = tseg_store_commit(d->store, d->err);
    if (st != TSEG_OK) {
        tseg_store_rollback(d->store);
        if (!j->existing_id) d->collection_id = 0; /* its row may have been rolled back too */
        if (!named) tseg_error_wrap(d->err, st, "storing shape '%s'", m->name);
        return st;
    }
    if (stored_meanwhile) sum->n_shapes_existing++;
    else if (!j->existing_id) sum->n_shapes_added++;
    sum->n_segmentations_added += added;
    sum->n_segmentations_existing += existing;
    sum->n_segments_added += segments;
    sum->n_boundary_stats_added += stats;
    tseg_report_log(d->rep, TSEG_LOG_DEBUG,
                    "stored %s (%s): %lld segmentation(s), %lld boundary statistics, %.2f s%s",
                    m->name, m->category ? m->category : "-", (long long)added,
                    (long long)stats, j->seconds,
                    stored_meanwhile ? " (the shape itself was stored by another writer)" : "");
    return TSEG_OK;
}

/*
 * Write every finished job in sequence order. With wait_for > 0, block until at most
 * `wait_for - 1` jobs remain in flight (so one more can be dispatched) - or, with
 * wait_for == -1, until all are written.
 */
static tseg_status drain(driver *d, int64_t max_in_flight)
{
    tseg_status st = TSEG_OK;
    for (;;) {
        pthread_mutex_lock(&d->lock);
        tseg_ingest_job *j = NULL;
        for (;;) {
            int64_t in_flight = d->next_seq - d->next_write;
            if (in_flight <= max_in_flight) break;
            tseg_ingest_job *head = d->pending[d->next_write % d->capacity];
            if (head && head->done) {
                j = head;
                break;
            }
            pthread_cond_wait(&d->job_done, &d->lock);
        }
        if (!j) {
            /* Nothing must be waited for; still write whatever is already finished. */
            if (d->next_write < d->next_seq) {
                tseg_ingest_job *head = d->pending[d->next_write % d->capacity];
                if (head && head->done) j = head;
            }
        }
        if (j) {
            d->pending[d->next_write % d->capacity] = NULL;
            d->next_write++;
        }
        pthread_mutex_unlock(&d->lock);
        if (!j) return TSEG_OK;
        st = write_job(d, j);
        tseg_ingest_int_job_free(j);
        if (st != TSEG_OK) return st;
        if (tseg_report_progress(d->rep, "ingest", (long)d->next_write, d->total_known))
            return tseg_error_set(d->err, TSEG_CANCELED, "ingest canceled");
    }
}

static void dispatch(driver *d, tseg_ingest_job *j)
{
    pthread_mutex_lock(&d->lock);
    j->seq = d->next_seq++;
    d->pending[j->seq % d->capacity] = j;
    j->next = NULL;
    if (d->queue_tail)
        d->queue_tail->next = j;
    else
        d->queue_head = j;
    d->queue_tail = j;
    pthread_cond_signal(&d->work_ready);
    pthread_mutex_unlock(&d->lock);
}

/* Steal the model's owned pointers into dst and leave src empty. */
static void take_model(tseg_model *dst, tseg_model *src)
{
    *dst = *src;
    memset(src, 0, sizeof *src);
}

/*
 * Which segmentation files of the model the shape still needs (all of them for a new shape):
 * j->need_seg [n_segs] (1: new; 2: stored, lacks boundary statistics) and j->need_labels.
 * *out_needed counts the files to describe, *out_present those already stored. A failure
 * is fatal (its message in d->err).
 */
static tseg_status plan_segmentations(driver *d, tseg_ingest_job *j, int32_t *out_needed,
                                      int32_t *out_present)
{
    const tseg_model *m = &j->model;
    tseg_status st = TSEG_OK;
    int32_t n_needed = 0, n_present = 0;
    j->need_seg = tseg_calloc((size_t)(m->n_segs ? m->n_segs : 1), 1);
    if (!j->need_seg) return tseg_error_set(d->err, TSEG_NOMEM, "out of memory");
    for (int32_t s = 0; s < m->n_segs; s++) {
        int exists = 0;
        if (j->existing_id) {
            char key[256];
            tseg_ingest_source_key(m->segs[s].name, TSEG_SEGMENTATION_HUMAN, key, sizeof key);
            st = tseg_store_has_segmentation(d->store, j->existing_id, key, &exists, d->err);
            if (st != TSEG_OK) return st;
            /* A stored segmentation without boundary statistics of this cell layout (a
               database older than migration 003, or another build) gets them now. */
            int has_stats = 1;
            if (exists)
                st = tseg_store_has_boundary_stats(d->store, j->existing_id, key,
                                                   TSEG_BOUNDARY_CELLS, &has_stats, d->err);
            if (st != TSEG_OK) return st;
            if (exists && !has_stats) {
                j->need_seg[s] = 2;
                n_needed++;
                n_present++;
                continue;
            }
        }
        j->need_seg[s] = (uint8_t)!exists;
        n_needed += !exists;
        n_present += exists;
    }
    if (m->labels.name) {
        int exists = 0;
        if (j->existing_id) {
            char key[256];
            tseg_ingest_source_key(m->labels.name, TSEG_SEGMENTATION_LABELS, key, sizeof key);
            st = tseg_store_has_segmentation(d->store, j->existing_id, key, &exists, d->err);
            if (st != TSEG_OK) return st;
        }
        j->need_labels = !exists;
        n_needed += !exists;
        n_present += exists;
    }
    *out_needed = n_needed;
    *out_present = n_present;
    return TSEG_OK;
}

static tseg_status on_model(void *user, tseg_model *model, tseg_error *cb_err)
{
    driver *d = user;
    tseg_ingest_summary *sum = d->summary;
    tseg_status st = TSEG_OK;
    tseg_ingest_job *j = NULL;
    (void)cb_err;
    sum->n_models++;
    if (d->fatal != TSEG_OK) return d->fatal;
    /* Names are copied: the model's strings move into the job, which may be freed early. */
    char mesh_name[256], model_name[64];
    snprintf(mesh_name, sizeof mesh_name, "%s", model->mesh.name ? model->mesh.name : model->name);
    snprintf(model_name, sizeof model_name, "%s", model->name ? model->name : "");

    /* Write what is finished and keep the number in flight bounded. */
    st = drain(d, d->capacity - 1);
    if (st != TSEG_OK) {
        d->fatal = st;
        return st;
    }

    j = tseg_calloc(1, sizeof *j);
    if (!j) {
        d->fatal = tseg_error_set(d->err, TSEG_NOMEM, "out of memory queueing %s", model_name);
        return d->fatal;
    }
    tseg_vec_init(&j->skips, sizeof(tseg_ingest_skip));
    take_model(&j->model, model);
    const tseg_model *m = &j->model;
    int32_t n_files = m->n_segs + (m->labels.name ? 1 : 0);

    /* Parse the mesh here: its hash decides what the shape needs. */
    tseg_error merr;
    tseg_error_clear(&merr);
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.max_faces = d->params->max_faces;
    if (!m->mesh.data) {
        st = tseg_error_set(&merr, TSEG_IO, "%s: the entry could not be read", mesh_name);
    } else {
        tseg_mesh loaded = {0};
        st = tseg_mesh_load_memory(m->mesh.name, m->mesh.data, m->mesh.size, &lp, &loaded,
                                   &merr);
        /* Faces without area and unused vertices out; .seg / labels follow
           (tseg_ingest_int_run_job). */
        if (st == TSEG_OK) st = tseg_mesh_repair(&loaded, m->mesh.name, NULL, &j->mesh, &merr);
        /* The shape's identity is the mesh as the file has it, so a database written before
           the repair still recognises its shapes. */
        if (st == TSEG_OK) j->hash = tseg_mesh_hash(&loaded);
        tseg_mesh_free(&loaded);
    }
    if (st == TSEG_NOMEM) {
        tseg_ingest_int_job_free(j);
        d->fatal = tseg_error_set(d->err, TSEG_NOMEM, "out of memory loading %s", mesh_name);
        return d->fatal;
    }
    if (st != TSEG_OK) {
        char reason[TSEG_ERROR_MSG_SIZE + 128];
        snprintf(reason, sizeof reason, "%s (the shape and its %d segmentation file(s) are "
                 "skipped)", merr.msg, n_files);
        record_skip(d, mesh_name, model_name, st, reason);
        tseg_ingest_int_job_free(j);
        return TSEG_OK;
    }
    /* The mesh text is no longer needed. */
    tseg_free(j->model.mesh.data);
    j->model.mesh.data = NULL;

    /* Duplicate names within this run. */
    for (size_t i = 0; i < d->seen.size; i++) {
        const name_hash *s = &TSEG_VEC_AT(&d->seen, name_hash, i);
        if (!strcmp(s->name, m->name)) {
            char reason[TSEG_ERROR_MSG_SIZE + 128];
            snprintf(reason, sizeof reason, "duplicate id: a model named '%s' was already seen "
                     "in this source; the shape and its %d segmentation file(s) are skipped",
                     m->name, n_files);
            record_skip(d, mesh_name, m->name, TSEG_FORMAT, reason);
            tseg_ingest_int_job_free(j);
            return TSEG_OK;
        }
    }
    name_hash nh = {tseg_strdup(m->name), j->hash};
    if (!nh.name || tseg_vec_push(&d->seen, &nh) != TSEG_OK) {
        tseg_free(nh.name);
        tseg_ingest_int_job_free(j);
        d->fatal = tseg_error_set(d->err, TSEG_NOMEM, "out of memory");
        return d->fatal;
    }

    /* What does the store already have? The same name with the same mesh is this shape;
       the same name with another mesh is a conflict. (Equal meshes under different names
       are distinct shapes: the PSB has two such pairs.) */
    int64_t by_name = 0, exact = 0;
    tseg_error lerr;
    st = tseg_store_find_shape_by_name(d->store, m->name, &by_name, &lerr);
    if (st == TSEG_OK) {
        st = tseg_store_find_shape(d->store, m->name, j->hash, &exact, &lerr);
        if (st == TSEG_NOTFOUND) {
            char reason[TSEG_ERROR_MSG_SIZE + 128];
            snprintf(reason, sizeof reason, "duplicate id: a shape named '%s' is already stored "
                     "with a different mesh; the shape and its %d segmentation file(s) are "
                     "skipped", m->name, n_files);
            record_skip(d, mesh_name, m->name, TSEG_FORMAT, reason);
            tseg_ingest_int_job_free(j);
            return TSEG_OK;
        }
    }
    if (st == TSEG_NOTFOUND) st = TSEG_OK;
    if (st != TSEG_OK) {
        if (d->err) *d->err = lerr;
        goto fatal;
    }
    int64_t by_hash = exact;
    j->existing_id = by_hash;
    int32_t n_needed = 0, n_present = 0;
    st = plan_segmentations(d, j, &n_needed, &n_present);
    if (st != TSEG_OK) goto fatal;
    sum->n_segmentations_existing += n_present;
    if (j->existing_id) sum->n_shapes_existing++;
    if (j->existing_id && n_needed == 0) {
        tseg_ingest_int_job_free(j);
        return TSEG_OK;
    }
    /* The fields belong to this exact (repaired) mesh and these parameters. */
    uint64_t mesh_hash = tseg_mesh_hash(&j->mesh);
    j->fields_key = tseg_hash_bytes(tseg_describe_fields_key(&d->params->describe), &mesh_hash,
                                    sizeof mesh_hash);
    if (j->existing_id) {
        j->fields = tseg_malloc_array(2 * (size_t)j->mesh.n_faces, sizeof *j->fields);
        if (!j->fields) {
            st = tseg_error_set(d->err, TSEG_NOMEM, "out of memory queueing %s", model_name);
            goto fatal;
        }
        st = tseg_store_load_shape_fields(d->store, j->existing_id, j->fields_key,
                                          j->mesh.n_faces, j->fields,
                                          j->fields + j->mesh.n_faces,
                                          &j->fields_max_geodesic, &j->fields_reused, &lerr);
        if (st != TSEG_OK) {
            if (d->err) *d->err = lerr;
            goto fatal;
        }
        if (!j->fields_reused) {
            tseg_free(j->fields);
            j->fields = NULL;
        }
    }
    dispatch(d, j);
    return TSEG_OK;

fatal:
    tseg_ingest_int_job_free(j);
    d->fatal = st;
    return st;
}

static void default_collection_name(const char *path, char *out, size_t size)
{
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", path);
    size_t n = strlen(buf);
    while (n > 1 && buf[n - 1] == '/') buf[--n] = '\0';
    const char *base = strrchr(buf, '/');
    base = base ? base + 1 : buf;
    snprintf(out, size, "%s", base);
    static const char *const exts[] = {".xz", ".gz", ".bz2", ".zst", ".lz4", ".tar", ".tgz",
                                       ".zip", ".7z", ".tsv"};
    for (int changed = 1; changed;) {
        changed = 0;
        size_t len = strlen(out);
        for (size_t e = 0; e < sizeof exts / sizeof exts[0]; e++) {
            size_t k = strlen(exts[e]);
            if (len > k && !strcmp(out + len - k, exts[e])) {
                out[len - k] = '\0';
                changed = 1;
                break;
            }
        }
    }
    if (!out[0]) snprintf(out, size, "collection");
}

/* A source that yields no model: TSEG_NOTFOUND naming the source and what was looked for. */
static tseg_status no_model_error(const char *source_path, tseg_layout_kind kind,
                                  const char *manifest_path, const tseg_layout_summary *layout,
                                  tseg_error *err)
{
    const char *wanted =
        kind == TSEG_LAYOUT_PSB ? "a PSB layout: data/off/<id>.off meshes"
        : kind == TSEG_LAYOUT_LABELED
            ? "a labeled-PSB layout: <Category>/<id>.off meshes with <id>_labels.txt"
        : kind == TSEG_LAYOUT_MANIFEST
            ? "the meshes a manifest lists"
            : "a manifest.tsv, a PSB layout (data/off/<id>.off) or a labeled-PSB layout "
              "(<Category>/<id>.off)";
    return tseg_error_set(err, TSEG_NOTFOUND,
                          "%s: no model found (looked for %s%s%s; %lld entr%s read, none "
                          "matched; symbolic links are followed)",
                          source_path, wanted, manifest_path ? " in " : "",
                          manifest_path ? manifest_path : "", (long long)layout->n_entries,
                          layout->n_entries == 1 ? "y" : "ies");
}

tseg_status tseg_ingest_run(tseg_store *store, const char *source_path,
                            const tseg_ingest_params *params, tseg_ingest_summary *out_summary,
                            tseg_error *err)
{
    tseg_ingest_params defaults;
    tseg_ingest_summary local_summary;
    tseg_ingest_summary *sum = out_summary ? out_summary : &local_summary;
    memset(sum, 0, sizeof *sum);
    if (!store || !source_path)
        return tseg_error_set(err, TSEG_INVAL, "tseg_ingest_run: NULL argument");
    if (!params) {
        tseg_ingest_params_init(&defaults);
        params = &defaults;
    }
    if (!(params->busy_wait_seconds >= 0) || params->max_faces < 0)
        return tseg_error_set(err, TSEG_INVAL, "tseg_ingest_run: busy_wait_seconds and "
                              "max_faces must be >= 0");
    /* never add signatures of this build's format to a database holding another one */
    tseg_status dims_st = tseg_store_require_signature_dims(store, TSEG_SIGNATURE_DIMS, err);
    if (dims_st != TSEG_OK) return dims_st;
    double t0 = tseg_time_now();
    driver d;
    memset(&d, 0, sizeof d);
    d.store = store;
    d.params = params;
    d.rep = params->reporter;
    d.summary = sum;
    d.source_path = source_path;
    d.err = err;
    d.fatal = TSEG_OK;
    d.total_known = -1; /* unknown until the reader's pass ends (the PSB delivers at the end) */
    tseg_vec_init(&d.seen, sizeof(name_hash));
    tseg_vec_init(&d.skips, sizeof(tseg_ingest_skip));
    /* A manifest file given as the source: its folder is the source root. */
    char manifest_dir[1024];
    const char *manifest_path = params->manifest_path;
    tseg_layout_kind layout = params->layout;
    size_t path_len = strlen(source_path);
    struct stat info;
    if (path_len > 4 && !strcmp(source_path + path_len - 4, ".tsv") &&
        stat(source_path, &info) == 0 && S_ISREG(info.st_mode)) {
        snprintf(manifest_dir, sizeof manifest_dir, "%s", source_path);
        char *slash = strrchr(manifest_dir, '/');
        if (slash)
            *slash = '\0';
        else
            snprintf(manifest_dir, sizeof manifest_dir, ".");
        manifest_path = source_path;
        layout = TSEG_LAYOUT_MANIFEST;
        source_path = manifest_dir;
        d.source_path = manifest_dir;
    }
    if (params->collection && params->collection[0])
        snprintf(d.collection_name, sizeof d.collection_name, "%s", params->collection);
    else
        default_collection_name(source_path, d.collection_name, sizeof d.collection_name);

    d.n_workers = params->n_threads > 0 ? params->n_threads : 1;
    d.capacity = 2 * d.n_workers + 2;
    d.pending = tseg_calloc((size_t)d.capacity, sizeof *d.pending);
    d.workers = tseg_calloc((size_t)d.n_workers, sizeof *d.workers);
    if (!d.pending || !d.workers) {
        tseg_free(d.pending);
        tseg_free(d.workers);
        return tseg_error_set(err, TSEG_NOMEM, "out of memory starting the ingest");
    }
    pthread_mutex_init(&d.lock, NULL);
    pthread_cond_init(&d.work_ready, NULL);
    pthread_cond_init(&d.job_done, NULL);
    int started = 0;
    tseg_status st = TSEG_OK;
    for (; started < d.n_workers; started++) {
        if (pthread_create(&d.workers[started], NULL, worker_main, &d) != 0) {
            if (started == 0)
                st = tseg_error_set(err, TSEG_NOMEM, "cannot start a worker thread");
            break;
        }
    }

    if (st == TSEG_OK) {
        tseg_layout_params lp;
        tseg_layout_params_init(&lp);
        lp.kind = layout;
        lp.manifest_path = manifest_path;
        tseg_reporter reader_rep = {reader_log, reader_progress, &d};
        lp.reporter = &reader_rep;
        lp.source.reporter = &reader_rep;
        tseg_error lerr;
        tseg_error_clear(&lerr);
        st = tseg_layout_read(source_path, &lp, on_model, &d, &sum->layout, &lerr);
        if (d.fatal != TSEG_OK) {
            st = d.fatal; /* err already holds the message */
        } else if (st != TSEG_OK) {
            if (err) *err = lerr;
        }
        if (st == TSEG_OK) {
            d.total_known = (long)d.next_seq;
            st = drain(&d, 0);
        }
    }

    /* Stop the workers; on failure drop what is still queued (pending[] owns the jobs). */
    pthread_mutex_lock(&d.lock);
    d.stopping = 1;
    d.queue_head = d.queue_tail = NULL;
    pthread_cond_broadcast(&d.work_ready);
    pthread_mutex_unlock(&d.lock);
    for (int i = 0; i < started; i++) pthread_join(d.workers[i], NULL);
    for (int64_t i = 0; i < d.capacity; i++) tseg_ingest_int_job_free(d.pending[i]);
    for (size_t i = 0; i < d.seen.size; i++) tseg_free(TSEG_VEC_AT(&d.seen, name_hash, i).name);
    tseg_vec_free(&d.seen);
    pthread_mutex_destroy(&d.lock);
    pthread_cond_destroy(&d.work_ready);
    pthread_cond_destroy(&d.job_done);
    tseg_free(d.pending);
    tseg_free(d.workers);

    if (st == TSEG_OK && sum->n_models == 0)
        st = no_model_error(source_path, layout, manifest_path, &sum->layout, err);
    sum->n_skipped = (int32_t)d.skips.size;
    sum->skipped = tseg_vec_release(&d.skips);
    sum->seconds = tseg_time_now() - t0;
    if (!out_summary) tseg_ingest_summary_free(sum);
    return st;
}
