/*
 * parallel.c - a fork-join loop over independent items for the transfer's stages (describe,
 * score): items [0, n) go to n_threads workers in chunks taken in order from a shared counter.
 *
 * Each item's result is written by the callback into the item's own slot, so the results do
 * not depend on the number of threads or on which worker ran an item. Worker 0 is the calling
 * thread; a worker thread that cannot be started leaves its share to the others. On a failure
 * the remaining chunks are skipped and the error of the lowest failing chunk is returned.
 */
#include "segment_int.h"

#include <pthread.h>
#include <string.h>

#define PARALLEL_MAX_THREADS 64

typedef struct parallel_shared {
    tseg_tx_chunk_fn fn;
    void *user;
    int32_t n, chunk;
    int32_t next;      /* first item of the next chunk to hand out */
    int32_t failed_at; /* lowest failing chunk's first item, n when none */
    tseg_error err;    /* that chunk's error */
    pthread_mutex_t lock;
} parallel_shared;

typedef struct parallel_worker {
    parallel_shared *shared;
    int id;
    pthread_t thread;
    int started;
} parallel_worker;

static void *parallel_main(void *arg)
{
    parallel_worker *w = arg;
    parallel_shared *s = w->shared;
    for (;;) {
        pthread_mutex_lock(&s->lock);
        int32_t begin = s->next;
        int stop = begin >= s->n || s->failed_at < s->n;
        if (!stop) s->next = begin + (s->n - begin < s->chunk ? s->n - begin : s->chunk);
        int32_t end = s->next;
        pthread_mutex_unlock(&s->lock);
        if (stop) break;
        tseg_error err = {0};
        if (s->fn(s->user, w->id, begin, end, &err) != TSEG_OK) {
            pthread_mutex_lock(&s->lock);
            if (begin < s->failed_at) {
                s->failed_at = begin;
                s->err = err;
                if (s->err.status == TSEG_OK) s->err.status = TSEG_INVAL;
            }
            pthread_mutex_unlock(&s->lock);
        }
    }
    return NULL;
}

tseg_status tseg_tx_parallel(int n_threads, int32_t n, int32_t chunk, tseg_tx_chunk_fn fn,
                             void *user, tseg_error *err)
{
    if (n <= 0) return TSEG_OK;
    if (n_threads < 1) n_threads = 1;
    if (n_threads > PARALLEL_MAX_THREADS) n_threads = PARALLEL_MAX_THREADS;
    if (chunk < 1) chunk = 1;
    if ((int64_t)n_threads * chunk > n) n_threads = (int)((n + chunk - 1) / chunk);
    if (n_threads == 1) return fn(user, 0, 0, n, err);
    parallel_shared s;
    memset(&s, 0, sizeof s);
    s.fn = fn;
    s.user = user;
    s.n = n;
    s.chunk = chunk;
    s.failed_at = n;
    if (pthread_mutex_init(&s.lock, NULL) != 0) return fn(user, 0, 0, n, err);
    parallel_worker workers[PARALLEL_MAX_THREADS];
    for (int t = 0; t < n_threads; t++) {
        workers[t].shared = &s;
        workers[t].id = t;
        workers[t].started = 0;
    }
    for (int t = 1; t < n_threads; t++)
        workers[t].started =
            pthread_create(&workers[t].thread, NULL, parallel_main, &workers[t]) == 0;
    parallel_main(&workers[0]);
    for (int t = 1; t < n_threads; t++)
        if (workers[t].started) pthread_join(workers[t].thread, NULL);
    pthread_mutex_destroy(&s.lock);
    if (s.failed_at < n) {
        if (err) *err = s.err;
        return s.err.status;
    }
    return TSEG_OK;
}
