/*
 * model_pool.h - the models of a collection, read in one pass on the main thread and worked
 * on by threads: the bounded queue between the layout callback and the workers, the read
 * itself, and the options of the commands built on it (`eval --benchmark`, `analyze`).
 *
 * The command's layout callback records the model's identity under its own index seq and
 * hands the model to model_pool_push; a worker later calls the command's model function with
 * it. The command writes each result into its slot seq (guarded by its own lock when its
 * result storage grows on the main thread), so the results come out in delivery order
 * whatever the number of threads.
 */
#ifndef TSEG_MODEL_POOL_H
#define TSEG_MODEL_POOL_H

#include "cli_int.h"
#include "tseg_source.h"

#include <stdint.h>

typedef struct model_pool model_pool;

/* The work on one model (on a worker thread); model is the worker's to read, freed after. */
typedef void (*model_pool_fn)(void *user, tseg_model *model, int32_t seq);

/*
 * Start n_workers threads that run fn(user, model, seq) on the pushed models. Progress goes
 * to cli's stderr under the stage name label (kept, not copied). *out is NULL on failure,
 * with "out of memory" or "cannot start worker threads" in err.
 */
tseg_status model_pool_create(long n_workers, model_pool_fn fn, void *user, cli_state *cli,
                              const char *label, model_pool **out, tseg_error *err);

/*
 * Queue *model under seq (main thread, from the layout callback), waiting while the queue is
 * full; takes ownership of everything in *model and zeroes it. Reports the count of models
 * done so far (the total is not known yet).
 */
void model_pool_push(model_pool *pool, tseg_model *model, int32_t seq);

/*
 * Read the collection at source (tseg_layout_read of kind, without labels) with
 * on_model(user, ...) as its layout callback, which pushes the models; then wait for the
 * workers, reporting progress every 100 ms, and join them. A failed read is reported on
 * stderr as "<command>: <message>" and, when models were pushed before it, "<command>:
 * reporting the N models read before the error". Returns the read's status; *out_summary as
 * tseg_layout_read leaves it.
 */
tseg_status model_pool_read(model_pool *pool, const char *command, const char *source,
                            tseg_layout_kind kind, tseg_model_fn on_model, void *user,
                            tseg_layout_summary *out_summary);

/* Models pushed so far. */
size_t model_pool_n_pushed(const model_pool *pool);

/* Close the queue, join the workers, free the models still queued and the pool (NULL: no-op). */
void model_pool_destroy(model_pool *pool);

/*
 * The pool's options of a command: --threads N (1..16) into *n_threads and --layout KIND into
 * *kind. Returns 1 when option is one of them and value is good, -1 after printing
 * "<command>: <why>", 0 when option is another.
 */
int model_pool_parse_option(const char *command, const char *option, const char *value,
                            long *n_threads, tseg_layout_kind *kind);

/* The .seg file at path for a mesh of n_faces faces (tseg_seg_parse): *out_ids [n_faces]
   (tseg_free); what the commands read from an algorithm's folder. */
tseg_status model_pool_read_seg_file(const char *path, int32_t n_faces, int32_t **out_ids,
                                     tseg_error *err);

#endif /* TSEG_MODEL_POOL_H */
