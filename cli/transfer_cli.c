/*
 * transfer_cli.c - output writers, JSON, model lists, the start of a mesh's transfer and the
 * worker pool shared by the segment / label / bench segment / bench label subcommands. The
 * pool's workers either open their own read-only store and index (the benchmarks) or share
 * the process's one, taking turns on it under a lock while everything else of a transfer runs
 * in parallel (batch runs).
 */
#include "transfer_cli.h"

#include "api_int.h"
#include "tseg_view.h"

#include <ctype.h>
#include <stddef.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void transfer_cli_color(int32_t id, uint8_t *rgb)
{
    tseg_view_color(id, rgb);
}

void transfer_cli_print_seg(FILE *out, const int32_t *face_segment, int32_t n_faces)
{
    for (int32_t i = 0; i < n_faces; i++) fprintf(out, "%d\n", (int)face_segment[i]);
}

tseg_status transfer_cli_write_seg(const char *path, const int32_t *face_segment, int32_t n_faces,
                                   tseg_error *err)
{
    char tmp[4200];
    FILE *f = cli_outfile_open(path, tmp, sizeof tmp, err);
    if (!f) return err ? err->status : TSEG_IO;
    transfer_cli_print_seg(f, face_segment, n_faces);
    return cli_outfile_commit(f, tmp, path, err);
}

tseg_status transfer_cli_read_seg(const char *path, int32_t n_faces, int32_t **out,
                                  int32_t *out_n_segments, tseg_error *err)
{
    *out = NULL;
    *out_n_segments = 0;
    FILE *f = fopen(path, "r");
    if (!f) return tseg_error_set(err, TSEG_IO, "%s: cannot open: %s", path, strerror(errno));
    int32_t *ids = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    if (!ids) {
        fclose(f);
        return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", path);
    }
    char line[256];
    int32_t n = 0, max_id = -1;
    long line_no = 0;
    while (fgets(line, sizeof line, f)) {
        line_no++;
        char *p = line;
        while (isspace((unsigned char)*p)) p++;
        if (!*p) continue; /* blank lines (e.g. a trailing newline) */
        char *end;
        errno = 0;
        long v = strtol(p, &end, 10);
        while (isspace((unsigned char)*end)) end++;
        if (end == p || *end || errno || v < 0 || v > 100000000) {
            fclose(f);
            tseg_free(ids);
            return tseg_error_set(err, TSEG_FORMAT, "%s:%ld: not a segment id", path, line_no);
        }
        if (n >= n_faces) {
            fclose(f);
            tseg_free(ids);
            return tseg_error_set(err, TSEG_FORMAT, "%s:%ld: more lines than the %d faces", path,
                                  line_no, (int)n_faces);
        }
        ids[n++] = (int32_t)v;
        if (v > max_id) max_id = (int32_t)v;
    }
    fclose(f);
    if (n != n_faces) {
        tseg_free(ids);
        return tseg_error_set(err, TSEG_FORMAT, "%s: %d lines for a mesh of %d faces", path,
                              (int)n, (int)n_faces);
    }
    *out = ids;
    *out_n_segments = max_id + 1;
    return TSEG_OK;
}

void transfer_cli_print_labels(FILE *out, const int32_t *face_label, int32_t n_faces,
                               char *const *label_names, int32_t n_labels)
{
    for (int32_t l = 0; l < n_labels; l++) {
        int any = 0;
        for (int32_t i = 0; i < n_faces && !any; i++) any = face_label[i] == l;
        if (!any) continue;
        fprintf(out, "%s\n", label_names[l]);
        int first = 1;
        for (int32_t i = 0; i < n_faces; i++)
            if (face_label[i] == l) {
                fprintf(out, first ? "%d" : " %d", (int)i + 1);
                first = 0;
            }
        fputc('\n', out);
    }
}

tseg_status transfer_cli_write_labels(const char *path, const int32_t *face_label,
                                      int32_t n_faces, char *const *label_names, int32_t n_labels,
                                      tseg_error *err)
{
    char tmp[4200];
    FILE *f = cli_outfile_open(path, tmp, sizeof tmp, err);
    if (!f) return err ? err->status : TSEG_IO;
    transfer_cli_print_labels(f, face_label, n_faces, label_names, n_labels);
    return cli_outfile_commit(f, tmp, path, err);
}

tseg_status transfer_cli_write_ply(const tseg_mesh *mesh, const int32_t *face_ids,
                                   char *const *label_names, int32_t n_labels, const char *path,
                                   tseg_error *err)
{
    int32_t n_faces = tseg_mesh_input_faces(mesh); /* face_ids are per input face */
    uint8_t *rgb = tseg_malloc_array((size_t)n_faces, 3);
    if (!rgb) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", path);
    for (int32_t f = 0; f < n_faces; f++) transfer_cli_color(face_ids[f], rgb + 3 * (size_t)f);
    char tmp[4200] = "";
    tseg_status rc = TSEG_OK;
    if (!cli_outfile_in_place(path)) rc = cli_outfile_temp_name(path, tmp, sizeof tmp, err);
    if (rc == TSEG_OK) rc = tseg_mesh_save_ply_colored(mesh, rgb, tmp[0] ? tmp : path, err);
    tseg_free(rgb);
    if (rc != TSEG_OK) {
        if (tmp[0]) unlink(tmp);
        return rc;
    }
    if ((rc = cli_outfile_rename(tmp, path, err)) != TSEG_OK) return rc;
    size_t n = strlen(path) + 6;
    char *legend = tseg_malloc_array(n, 1);
    if (!legend) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", path);
    snprintf(legend, n, "%s.json", path);
    const char *slash = strrchr(path, '/');
    rc = tseg_view_write_legend(legend, slash ? slash + 1 : path, face_ids, n_faces,
                                label_names, n_labels, err);
    tseg_free(legend);
    return rc;
}

tseg_status transfer_cli_write_html(const tseg_mesh *mesh, const tseg_transfer *tx, int labels,
                                    const char *mesh_path, const char *path, tseg_error *err)
{
    const char *name = strrchr(mesh_path, '/') ? strrchr(mesh_path, '/') + 1 : mesh_path;
    char title[512];
    snprintf(title, sizeof title, "%s: transeg %s", name, labels ? "label" : "segment");
    tseg_view_result results[2] = {
        {"segmentation", tx->face_segment, NULL, 0},
        {"labels", tx->face_label, tx->label_names, tx->n_labels}};
    return tseg_view_write_html(path, title, mesh, results, labels ? 2 : 1, err);
}

int transfer_cli_set_param(tseg_transfer_params *params, const char *assignment, tseg_error *err)
{
    return tseg_transfer_param_assign(params, assignment, err) == TSEG_OK ? 0 : -1;
}

void transfer_cli_param_help(FILE *out)
{
    for (int32_t i = 0; i < tseg_transfer_param_count(); i++) {
        const tseg_param_info *p = tseg_transfer_param_at(i);
        fprintf(out, "                     %-26s %s\n", p->key, p->doc);
    }
    fprintf(out, "                     (defaults and ranges: transeg params)\n");
}

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double transfer_cli_median(double *values, int32_t n)
{
    if (n <= 0) return NAN;
    qsort(values, (size_t)n, sizeof *values, compare_double);
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

void transfer_cli_json_transfer(cli_json *json, const tseg_transfer *tx)
{
    cli_json_int(json, "n_faces", tx->proxy_fine ? tx->proxy_fine->n_faces : tx->mesh->n_faces);
    if (tx->proxy_fine) cli_json_int(json, "proxy_faces", tx->mesh->n_faces);
    cli_json_int(json, "n_segments", tx->n_segments);
    cli_json_begin_object(json, "counts");
    cli_json_int(json, "retrieved", tx->n_retrieved);
    cli_json_int(json, "columns", tx->segments.n);
    cli_json_int(json, "patches", tx->patches.n_patches);
    cli_json_int(json, "segmentations", tx->candidates.n_segmentations);
    cli_json_int(json, "candidates", tx->candidates.n_segments);
    cli_json_int(json, "kept", tx->n_kept);
    cli_json_end_object(json);
    cli_json_begin_array(json, "retrieved");
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        cli_json_begin_object(json, NULL);
        cli_json_string(json, "name", tx->retrieval.shapes[r].name);
        cli_json_number(json, "distance", tx->retrieval.shapes[r].distance);
        cli_json_int(json, "k_mode", tx->kq[r]);
        cli_json_end_object(json);
    }
    cli_json_end_array(json);
    cli_json_begin_array(json, "ks");
    for (int32_t i = 0; i < tx->n_ks; i++) cli_json_int(json, NULL, tx->ks[i]);
    cli_json_end_array(json);
    cli_json_begin_object(json, "seconds");
    double total = 0;
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) {
        cli_json_number(json, tseg_transfer_stage_name((tseg_transfer_stage)s),
                        tx->stage_seconds[s]);
        total += tx->stage_seconds[s];
    }
    cli_json_number(json, "total", total);
    cli_json_end_object(json);
    if (tx->stage_done[TSEG_STAGE_SELECT]) {
        cli_json_begin_object(json, "selection");
        cli_json_number(json, "objective", tx->selection.objective);
        cli_json_int(json, "k_requested", tx->selection.k_requested);
        cli_json_bool(json, "optimal", tx->selection.is_optimal);
        cli_json_bool(json, "fallback", tx->selection.used_fallback);
        cli_json_bool(json, "k_adjusted", tx->selection.k_adjusted);
        cli_json_end_object(json);
    }
    cli_json_begin_array(json, "warnings");
    for (int32_t w = 0; w < tx->n_warnings; w++) cli_json_string(json, NULL, tx->warnings[w]);
    cli_json_end_array(json);
}

void transfer_cli_free_names(char **names, int32_t n)
{
    if (!names) return;
    for (int32_t i = 0; i < n; i++) tseg_free(names[i]);
    tseg_free(names);
}

char **transfer_cli_parse_models(const char *text, int32_t *out_n, tseg_error *err)
{
    tseg_vec names;
    tseg_vec_init(&names, sizeof(char *));
    *out_n = 0;
    const char *p = text;
    while (*p) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char item[128];
        if (len == 0 || len >= sizeof item) {
            tseg_error_set(err, TSEG_INVAL, "--models: empty or overlong item in '%s'", text);
            goto fail;
        }
        memcpy(item, p, len);
        item[len] = '\0';
        long a, b;
        char *dash = strchr(item, '-');
        if (dash && dash != item) {
            *dash = '\0';
            if (cli_parse_long(item, &a) != 0 || cli_parse_long(dash + 1, &b) != 0 || a > b ||
                b - a > 100000) {
                tseg_error_set(err, TSEG_INVAL, "--models: bad range '%.*s'", (int)len, p);
                goto fail;
            }
            for (long v = a; v <= b; v++) {
                char buf[32];
                snprintf(buf, sizeof buf, "%ld", v);
                char *s = tseg_strdup(buf);
                if (!s || tseg_vec_push(&names, &s) != TSEG_OK) {
                    tseg_free(s);
                    tseg_error_set(err, TSEG_NOMEM, "out of memory");
                    goto fail;
                }
            }
        } else {
            char *s = tseg_strdup(item);
            if (!s || tseg_vec_push(&names, &s) != TSEG_OK) {
                tseg_free(s);
                tseg_error_set(err, TSEG_NOMEM, "out of memory");
                goto fail;
            }
        }
        p += len;
        if (*p == ',') p++;
    }
    *out_n = (int32_t)names.size;
    if (names.size == 0) {
        tseg_error_set(err, TSEG_INVAL, "--models: no model in '%s'", text);
        goto fail;
    }
    return tseg_vec_release(&names);
fail:
    transfer_cli_free_names(names.data, (int32_t)names.size);
    names.data = NULL;
    tseg_vec_free(&names);
    *out_n = 0;
    return NULL;
}

/* ---------------------------------------------------------------- worker pool */

typedef struct pool {
    const char *db_path;         /* each worker opens its own store and index, or */
    tseg_store *shared_store;    /* every worker uses these, under db_lock */
    tseg_nn_index *shared_index;
    pthread_mutex_t db_lock;
    int32_t n_jobs;
    int32_t next;
    int32_t done;
    transfer_job_fn job;
    void *user;
    cli_state *state;
    const char *stage;
    pthread_mutex_t lock;
    tseg_status open_status;
    tseg_error open_err;
} pool;

typedef struct pool_thread {
    pool *pool;
    transfer_worker worker;
} pool_thread;

static void *pool_main(void *arg)
{
    pool_thread *t = arg;
    pool *pl = t->pool;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status st = TSEG_OK;
    if (pl->shared_store) {
        t->worker.store = pl->shared_store;
        t->worker.index = pl->shared_index;
        t->worker.db_lock = &pl->db_lock;
    } else {
        /* Read-only: every worker builds its index in memory when no index file matches. */
        st = tseg_store_open(pl->db_path, TSEG_STORE_READONLY, &t->worker.store, &err);
        if (st == TSEG_OK)
            st = tseg_nn_index_open(t->worker.store, NULL, &t->worker.index, &err);
    }
    if (st != TSEG_OK) {
        pthread_mutex_lock(&pl->lock);
        if (pl->open_status == TSEG_OK) {
            pl->open_status = st;
            pl->open_err = err;
        }
        pthread_mutex_unlock(&pl->lock);
        return NULL;
    }
    for (;;) {
        pthread_mutex_lock(&pl->lock);
        int32_t i = pl->next < pl->n_jobs ? pl->next++ : -1;
        pthread_mutex_unlock(&pl->lock);
        if (i < 0) break;
        pl->job(pl->user, &t->worker, i);
        pthread_mutex_lock(&pl->lock);
        pl->done++;
        if (pl->state) cli_progress(pl->state, pl->stage, pl->done, pl->n_jobs);
        pthread_mutex_unlock(&pl->lock);
    }
    tseg_segment_thread_cleanup();
    return NULL;
}

static tseg_status run_pool(pool *pl, int n_threads, tseg_error *err)
{
    if (n_threads < 1) n_threads = 1;
    if (n_threads > 64) n_threads = 64;
    pthread_mutex_init(&pl->lock, NULL);
    pthread_mutex_init(&pl->db_lock, NULL);
    pool_thread *threads = tseg_calloc((size_t)n_threads, sizeof *threads);
    pthread_t *tids = tseg_calloc((size_t)n_threads, sizeof *tids);
    if (!threads || !tids) {
        tseg_free(threads);
        tseg_free(tids);
        pthread_mutex_destroy(&pl->lock);
        pthread_mutex_destroy(&pl->db_lock);
        return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    int started = 0;
    for (int t = 0; t < n_threads; t++) {
        threads[t].pool = pl;
        threads[t].worker.id = t;
        threads[t].worker.single_threaded = n_threads > 1;
        if (n_threads == 1) break;
        if (pthread_create(&tids[t], NULL, pool_main, &threads[t]) != 0) break;
        started++;
    }
    if (started == 0) {
        pool_main(&threads[0]); /* single-threaded, or thread creation failed */
    } else {
        for (int t = 0; t < started; t++) pthread_join(tids[t], NULL);
    }
    if (!pl->shared_store)
        for (int t = 0; t < n_threads; t++) {
            tseg_nn_index_destroy(threads[t].worker.index);
            tseg_store_close(threads[t].worker.store);
        }
    if (pl->state) cli_progress_done(pl->state);
    tseg_free(threads);
    tseg_free(tids);
    pthread_mutex_destroy(&pl->lock);
    pthread_mutex_destroy(&pl->db_lock);
    if (pl->open_status != TSEG_OK) {
        if (err) *err = pl->open_err;
        return pl->open_status;
    }
    return TSEG_OK;
}

tseg_status transfer_cli_run_pool(const char *db_path, int n_threads, int32_t n_jobs,
                                  transfer_job_fn job, void *user, cli_state *state,
                                  const char *stage, tseg_error *err)
{
    pool pl;
    memset(&pl, 0, sizeof pl);
    pl.db_path = db_path;
    pl.n_jobs = n_jobs;
    pl.job = job;
    pl.user = user;
    pl.state = state;
    pl.stage = stage;
    return run_pool(&pl, n_threads, err);
}

tseg_status transfer_cli_run_pool_shared(tseg_store *store, tseg_nn_index *index, int n_threads,
                                         int32_t n_jobs, transfer_job_fn job, void *user,
                                         tseg_error *err)
{
    pool pl;
    memset(&pl, 0, sizeof pl);
    pl.shared_store = store;
    pl.shared_index = index;
    pl.n_jobs = n_jobs;
    pl.job = job;
    pl.user = user;
    return run_pool(&pl, n_threads, err);
}

int transfer_cli_check_params(const char *command, const char *const *assignments, int n)
{
    tseg_transfer_params check;
    tseg_transfer_params_init(&check, 1);
    tseg_error err;
    tseg_error_clear(&err);
    for (int p = 0; p < n; p++)
        if (transfer_cli_set_param(&check, assignments[p], &err) != 0) {
            cli_errorf("%s: %s", command, err.msg);
            return 1;
        }
    return 0;
}

/* ---------------------------------------------------------------- retrieval */

tseg_status transfer_cli_retrieve(tseg_transfer *tx, tseg_store *store,
                                  const tseg_nn_index *index, int64_t exclude_shape_id,
                                  const tseg_reporter *rep, tseg_error *err)
{
    transfer_worker own = {store, (tseg_nn_index *)index, NULL, 0, 0};
    return transfer_cli_worker_retrieve(tx, &own, exclude_shape_id, rep, err);
}

tseg_status transfer_cli_run(tseg_transfer *tx, tseg_store *store, const tseg_nn_index *index,
                             int64_t exclude_shape_id, int with_labels, const tseg_reporter *rep,
                             tseg_error *err)
{
    transfer_worker own = {store, (tseg_nn_index *)index, NULL, 0, 0};
    return transfer_cli_worker_run(tx, &own, exclude_shape_id, with_labels, rep, err);
}

void transfer_cli_lock_db(const transfer_worker *worker)
{
    if (worker->db_lock) pthread_mutex_lock(worker->db_lock);
}

void transfer_cli_unlock_db(const transfer_worker *worker)
{
    if (worker->db_lock) pthread_mutex_unlock(worker->db_lock);
}

tseg_status transfer_cli_worker_retrieve(tseg_transfer *tx, const transfer_worker *worker,
                                         int64_t exclude_shape_id, const tseg_reporter *rep,
                                         tseg_error *err)
{
    tseg_retrieval ret;
    double t0 = tseg_time_now();
    transfer_cli_lock_db(worker);
    tseg_status rc =
        tseg_api_retrieve(worker->store, worker->index, tx, exclude_shape_id, &ret, err);
    transfer_cli_unlock_db(worker);
    double db_seconds = tseg_time_now() - t0;
    if (rc != TSEG_OK) return rc;
    rc = tseg_transfer_retrieve(tx, &ret, rep, err);
    tx->stage_seconds[TSEG_STAGE_RETRIEVE] += db_seconds;
    return rc;
}

tseg_status transfer_cli_worker_run(tseg_transfer *tx, const transfer_worker *worker,
                                    int64_t exclude_shape_id, int with_labels,
                                    const tseg_reporter *rep, tseg_error *err)
{
    tseg_retrieval ret;
    tseg_status rc = tseg_transfer_prepare(tx, rep, err);
    double t0 = tseg_time_now();
    if (rc == TSEG_OK) {
        transfer_cli_lock_db(worker);
        rc = tseg_api_retrieve(worker->store, worker->index, tx, exclude_shape_id, &ret, err);
        transfer_cli_unlock_db(worker);
    }
    double db_seconds = tseg_time_now() - t0;
    if (rc != TSEG_OK) return rc;
    rc = tseg_transfer_run(tx, &ret, with_labels, rep, err);
    tx->stage_seconds[TSEG_STAGE_RETRIEVE] += db_seconds;
    return rc;
}

tseg_status transfer_cli_mesh_begin(const transfer_cli_opts *opts, const transfer_worker *worker,
                                    const char *path, const tseg_reporter *rep, int labeling,
                                    int32_t fixed_k, double alpha, transfer_cli_mesh *out,
                                    tseg_error *err)
{
    memset(out, 0, sizeof *out);
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.reporter = rep;
    if (opts->max_faces >= 0) lp.max_faces = (int32_t)opts->max_faces;
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, (uint64_t)opts->seed);
    if (labeling) tseg_transfer_params_for_labeling(&params);
    if (fixed_k > 0) params.select.fixed_k = fixed_k;
    if (alpha >= 0) params.select.alpha = alpha;
    for (int p = 0; p < opts->n_params; p++)
        transfer_cli_set_param(&params, opts->params[p], NULL);
    if (worker->single_threaded) params.threads = 1;
    tseg_status st = tseg_mesh_load_repaired(path, &lp, &out->mesh, err);
    if (st == TSEG_OK) st = tseg_transfer_init(&out->tx, &out->mesh, &params, err);
    return st;
}

tseg_status transfer_cli_mesh_write_views(const transfer_cli_mesh *tm, const int32_t *face_ids,
                                          char *const *label_names, int32_t n_labels,
                                          int labels, const char *mesh_path,
                                          const char *ply_path, const char *html_path,
                                          tseg_error *err)
{
    tseg_status st = TSEG_OK;
    if (ply_path)
        st = transfer_cli_write_ply(&tm->mesh, face_ids, label_names, n_labels, ply_path, err);
    if (st == TSEG_OK && html_path)
        st = transfer_cli_write_html(&tm->mesh, &tm->tx, labels, mesh_path, html_path, err);
    return st;
}

void transfer_cli_mesh_free(transfer_cli_mesh *tm)
{
    tseg_transfer_free(&tm->tx);
    tseg_mesh_free(&tm->mesh);
}

void transfer_cli_usage_mesh_options(FILE *out)
{
    fprintf(out,
            "  --html OUT.html  write a view page of the result (one mesh; see transeg view)\n"
            "  --exclude NAME   leave the stored shape NAME and its stored twins (the same\n"
            "                   mesh) out of retrieval (leave-one-out)\n"
            "  --max-faces N    refuse meshes of more than N faces (default 1000000; 0 = no\n"
            "                   limit)\n");
}
