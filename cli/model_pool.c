/*
 * model_pool.c - the bounded model queue of `eval --benchmark` and `analyze` (model_pool.h).
 *
 * A ring of QUEUE_CAP jobs between the main thread, which reads the collection and pushes,
 * and the workers, which pop. At most QUEUE_CAP models wait in memory besides the ones being
 * worked on, so a large archive is never held whole. Progress is reported from the main
 * thread only (the reporter draws on stderr and is not shared with the workers).
 */
#include "model_pool.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define QUEUE_CAP 4

typedef struct job {
    tseg_model model;
    int32_t seq;
} job;

struct model_pool {
    model_pool_fn fn;
    void *user;
    cli_state *cli;
    tseg_reporter rep;
    const char *label;
    pthread_mutex_t lock;
    pthread_cond_t not_empty, not_full;
    job queue[QUEUE_CAP];
    int q_head, q_count, closed;
    size_t n_pushed, n_done;
    size_t n_reported; /* main thread only */
    pthread_t *threads;
    long n_started;
};

static void *worker_main(void *arg)
{
    model_pool *pool = arg;
    for (;;) {
        pthread_mutex_lock(&pool->lock);
        while (pool->q_count == 0 && !pool->closed)
            pthread_cond_wait(&pool->not_empty, &pool->lock);
        if (pool->q_count == 0 && pool->closed) {
            pthread_mutex_unlock(&pool->lock);
            return NULL;
        }
        job jb = pool->queue[pool->q_head];
        pool->q_head = (pool->q_head + 1) % QUEUE_CAP;
        pool->q_count--;
        pthread_cond_signal(&pool->not_full);
        pthread_mutex_unlock(&pool->lock);

        pool->fn(pool->user, &jb.model, jb.seq);
        tseg_model_free(&jb.model);

        pthread_mutex_lock(&pool->lock);
        pool->n_done++;
        pthread_mutex_unlock(&pool->lock);
    }
}

/* Close the queue and join the workers. */
static void stop_workers(model_pool *pool)
{
    pthread_mutex_lock(&pool->lock);
    pool->closed = 1;
    pthread_cond_broadcast(&pool->not_empty);
    pthread_mutex_unlock(&pool->lock);
    for (long t = 0; t < pool->n_started; t++)
        pthread_join(pool->threads[t], NULL);
    pool->n_started = 0;
}

tseg_status model_pool_create(long n_workers, model_pool_fn fn, void *user, cli_state *cli,
                              const char *label, model_pool **out, tseg_error *err)
{
    *out = NULL;
    model_pool *pool = tseg_calloc(1, sizeof *pool);
    if (pool)
        pool->threads =
            tseg_malloc_array((size_t)(n_workers > 0 ? n_workers : 1), sizeof *pool->threads);
    if (!pool || !pool->threads) {
        tseg_free(pool);
        return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    pool->fn = fn;
    pool->user = user;
    pool->cli = cli;
    pool->rep = cli_reporter(cli);
    pool->label = label;
    pthread_mutex_init(&pool->lock, NULL);
    pthread_cond_init(&pool->not_empty, NULL);
    pthread_cond_init(&pool->not_full, NULL);
    for (long t = 0; t < n_workers; t++) {
        if (pthread_create(&pool->threads[t], NULL, worker_main, pool) != 0) break;
        pool->n_started++;
    }
    if (pool->n_started == 0) {
        model_pool_destroy(pool);
        return tseg_error_set(err, TSEG_INVAL, "cannot start worker threads");
    }
    *out = pool;
    return TSEG_OK;
}

void model_pool_push(model_pool *pool, tseg_model *model, int32_t seq)
{
    pthread_mutex_lock(&pool->lock);
    while (pool->q_count == QUEUE_CAP)
        pthread_cond_wait(&pool->not_full, &pool->lock);
    job *jb = &pool->queue[(pool->q_head + pool->q_count) % QUEUE_CAP];
    jb->model = *model; /* take ownership of everything */
    jb->seq = seq;
    memset(model, 0, sizeof *model);
    pool->q_count++;
    pool->n_pushed++;
    size_t done = pool->n_done;
    pthread_cond_signal(&pool->not_empty);
    pthread_mutex_unlock(&pool->lock);
    if (done > pool->n_reported) {
        pool->n_reported = done;
        tseg_report_progress(&pool->rep, pool->label, (long)done, 0);
    }
}

/* After the last model is pushed: wait for the workers, reporting progress from this thread
   only, and join them. */
static void finish_workers(model_pool *pool)
{
    pthread_mutex_lock(&pool->lock);
    pool->closed = 1;
    pthread_cond_broadcast(&pool->not_empty);
    pthread_mutex_unlock(&pool->lock);
    for (;;) {
        pthread_mutex_lock(&pool->lock);
        size_t done = pool->n_done, total = pool->n_pushed;
        pthread_mutex_unlock(&pool->lock);
        tseg_report_progress(&pool->rep, pool->label, (long)done, (long)total);
        if (done >= total) break;
        struct timespec ts = {0, 100 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    stop_workers(pool);
    cli_progress_done(pool->cli);
}

tseg_status model_pool_read(model_pool *pool, const char *command, const char *source,
                            tseg_layout_kind kind, tseg_model_fn on_model, void *user,
                            tseg_layout_summary *out_summary)
{
    tseg_layout_params params;
    tseg_layout_params_init(&params);
    params.kind = kind;
    params.load_labels = 0;
    params.reporter = &pool->rep;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status rc = tseg_layout_read(source, &params, on_model, user, out_summary, &err);
    finish_workers(pool);
    if (rc != TSEG_OK) {
        cli_errorf("%s: %s", command, err.msg);
        if (pool->n_pushed > 0)
            cli_errorf("%s: reporting the %zu models read before the error", command,
                       pool->n_pushed);
    }
    return rc;
}

size_t model_pool_n_pushed(const model_pool *pool)
{
    return pool->n_pushed;
}

void model_pool_destroy(model_pool *pool)
{
    if (!pool) return;
    stop_workers(pool);
    for (int i = 0; i < pool->q_count; i++)
        tseg_model_free(&pool->queue[(pool->q_head + i) % QUEUE_CAP].model);
    pthread_mutex_destroy(&pool->lock);
    pthread_cond_destroy(&pool->not_empty);
    pthread_cond_destroy(&pool->not_full);
    tseg_free(pool->threads);
    tseg_free(pool);
}

int model_pool_parse_option(const char *command, const char *option, const char *value,
                            long *n_threads, tseg_layout_kind *kind)
{
    if (!strcmp(option, "--threads")) {
        if (cli_parse_long(value, n_threads) != 0 || *n_threads < 1 || *n_threads > 16) {
            cli_errorf("%s: --threads needs an integer 1..16", command);
            return -1;
        }
        return 1;
    }
    if (strcmp(option, "--layout")) return 0;
    if (tseg_layout_kind_parse(value, kind) != TSEG_OK) {
        cli_errorf("%s: --layout must be auto, psb, labeled or manifest", command);
        return -1;
    }
    return 1;
}

tseg_status model_pool_read_seg_file(const char *path, int32_t n_faces, int32_t **out_ids,
                                     tseg_error *err)
{
    unsigned char *data = NULL;
    size_t size = 0;
    int32_t n = 0;
    tseg_status rc = tseg_file_read(path, 0, &data, &size, err);
    if (rc == TSEG_OK)
        rc = tseg_seg_parse(path, (const char *)data, size, n_faces, out_ids, &n, err);
    tseg_free(data);
    return rc;
}
