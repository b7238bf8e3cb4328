/*
 * bench_int.h - what the leave-one-out benchmark commands share (cmd_bench.c): the models a
 * benchmark runs on, the worker pool as the pool of the leave-one-out runner (tseg_eval_loo),
 * the JSON of the means and the exit status.
 *
 * A benchmark command selects its models, runs its model callback over them through
 * bench_run (one store handle and signature index per worker thread), and prints the runner's
 * per-model results and means; the transfer calls stay in the command's model callback.
 */
#ifndef TSEG_BENCH_INT_H
#define TSEG_BENCH_INT_H

#include "cli_int.h"
#include "transfer_cli.h"
#include "tseg_eval.h"

/* The models of one benchmark, in stored id order; models [n] point into list. runs [n] are
   the command's zeroed per-model records of run_size bytes each. */
typedef struct bench_models {
    tseg_shape_list list;
    transfer_cli_model *models;
    int32_t n;
    void *runs;
} bench_models;

/*
 * Open opts->db_path, select the models named by opts->models_text (every model with a
 * segmentation of kind when NULL; transfer_cli_select_models), close the store again and
 * allocate the runs. *out is zeroed first and must be freed with bench_models_free, also on
 * failure.
 */
tseg_status bench_select_models(const transfer_cli_opts *opts, const char *command,
                                tseg_segmentation_kind kind, size_t run_size, bench_models *out,
                                tseg_error *err);
void bench_models_free(bench_models *models);

/*
 * Run run(user, worker, i, values, err) for every model on opts->threads worker threads
 * (worker is a transfer_worker *, with its own store and index on opts->db_path; progress on
 * stderr under the stage name `command`), then aggregate n_values figures per model, per
 * category and over categories; failed models are reported on stderr as warnings.
 * *out_loo (tseg_eval_loo_destroy, also on failure) names the models in the order of
 * models->models. *out_seconds is the wall-clock time of the run.
 */
tseg_status bench_run(const bench_models *models, const transfer_cli_opts *opts,
                      const char *command, cli_state *state, int32_t n_values,
                      tseg_eval_loo_model_fn run, void *user, tseg_eval_loo **out_loo,
                      double *out_seconds, tseg_error *err);

/* An object `key` with names[k]: values[k] for k < n_values; names NULL = the segmentation
   metrics' names (tseg_eval_metric_name). */
void bench_json_values(cli_json *json, const char *key, int32_t n_values, const char *const *names,
                       const double *values);

/*
 * The object "categories": for each category of agg (in the order order [n_categories], or
 * agg's order when NULL) an object of its means named names [n_values] and its "models"
 * count, that count first when models_first (names NULL as in bench_json_values).
 */
void bench_json_categories(cli_json *json, const tseg_eval_agg *agg, int32_t n_values,
                           const char *const *names, const int32_t *order, int models_first);

/* The --threads, --seed, --per-model and --json lines of the benchmarks' --help. */
void bench_usage_run_options(FILE *out);

/* TSEG_EXIT_OK, TSEG_EXIT_PARTIAL when some model failed, TSEG_EXIT_FAIL when none ran. */
int bench_exit_status(const tseg_eval_loo *loo);

/* End the progress line and print "<command>: <message>". */
void bench_report_error(cli_state *state, const char *command, const tseg_error *err);

/* ------------------------------------------------ human segmentations (bench_humans.c) */

/* A model's mesh and human segmentations: humans [n_humans][mesh.n_faces] and their segment
   counts [n_humans], all owned (bench_humans_free, also after a failure). */
typedef struct bench_humans {
    tseg_mesh mesh;
    int32_t **humans;
    int32_t *counts;
    int32_t n_humans;
} bench_humans;

/* The stored mesh and human segmentations of shape_id; TSEG_NOTFOUND when it has none. */
tseg_status bench_load_humans(tseg_store *store, int64_t shape_id, bench_humans *h,
                              tseg_error *err);
void bench_humans_free(bench_humans *h);

/*
 * h's segmentations carried over to another tessellation of the same surface, which is moved
 * into out->mesh (the caller's mesh is left empty): to_children gives each face of fine the
 * segment of its parent face parent [fine->n_faces] in h->mesh; to_coarse gives each face of
 * coarse the area-weighted majority segment of the faces of h->mesh that fine_to_coarse
 * [h->mesh.n_faces] maps to it (tseg_mesh_decimate's map), and coarse faces that no face maps
 * to the segment of a neighbour. out is freed with bench_humans_free, also on failure.
 */
tseg_status bench_humans_to_children(const bench_humans *h, tseg_mesh *fine, const int32_t *parent,
                                     bench_humans *out, tseg_error *err);
tseg_status bench_humans_to_coarse(const bench_humans *h, tseg_mesh *coarse,
                                   const int32_t *fine_to_coarse, bench_humans *out,
                                   tseg_error *err);

/* ------------------------------------------------ folds and seeds (bench_seeds.c) */

/* --seeds LIST: "1,2,3", "1-3" or a mix; distinct seeds >= 0, at most BENCH_MAX_SEEDS. */
#define BENCH_MAX_SEEDS 16
typedef struct bench_seeds {
    long seeds[BENCH_MAX_SEEDS];
    int n;
} bench_seeds;

/* Parse --seeds; 0, or -1 after printing "<command>: --seeds ..." on stderr. */
int bench_parse_seeds(const char *command, const char *text, bench_seeds *out);

/* The fold of a model named by its integer id: 1 odd (dev), 2 even (test), 0 not an id. */
int bench_model_fold(const char *name);

/* The object "folds": for dev and test (each when it has models) the mean of category means
   [n_values] and its model count (names as in bench_json_values). */
void bench_folds_json(cli_json *json, const tseg_eval_loo *loo, int32_t n_values,
                      const char *const *names);
/* One line "folds (mean of category means): dev X (n models), test Y (m models); label" with
   figure `value`, when a fold has models. */
void bench_folds_text(const tseg_eval_loo *loo, int32_t value, const char *label);

/*
 * The runs of the same models under seeds->seeds (loos [seeds->n], the models in the same
 * order): the object "over_seeds" (JSON) or a table (text) with, over all models and each
 * fold that has models, the mean over seeds of the mean of category means, its min and max
 * over the seeds and the pooled per-model SD between seeds (tseg_eval_seed_spread_compute),
 * and each category's mean over seeds. TSEG_NOMEM, TSEG_INVAL when the runs do not match.
 */
tseg_status bench_seeds_json(cli_json *json, const tseg_eval_loo *const *loos,
                             const bench_seeds *seeds, int32_t n_values, const char *const *names);
tseg_status bench_seeds_text(const tseg_eval_loo *const *loos, const bench_seeds *seeds,
                             int32_t n_values, const char *const *names);

/* ------------------------------------------------ one run per seed (bench_seeded.c) */

/* What a model's run gets (bench_seeded_run): the models, the model, the seed of this run, the
   worker's store and index, and the command's record of the model (zeroed, run_size bytes). */
typedef struct bench_model_job {
    const bench_models *models;
    const transfer_cli_model *model;
    uint64_t seed;
    transfer_worker *worker;
    void *run;
} bench_model_job;

/* One model's run (worker thread): its figures values [n_values]; TSEG_OK or a status with
   err set (the model is then counted as failed). */
typedef tseg_status (*bench_model_fn)(void *user, const bench_model_job *job, double *values,
                                      tseg_error *err);

/*
 * A leave-one-out benchmark run once per seed (bench segment, bench label): what the command
 * adds to the shared plumbing. runs [models' n] are the command's records of one seed's run.
 */
typedef struct bench_seeded {
    const char *command;         /* "bench segment": progress and messages */
    tseg_segmentation_kind kind; /* the models: every one with a segmentation of kind */
    size_t run_size;             /* bytes of the command's record of one model */
    int32_t n_values;            /* figures per model, named names (NULL: the metrics) */
    bench_model_fn run_model;
    /* After seed s's run: the command's summary of it; TSEG_NOMEM fails the command. */
    tseg_status (*summarize)(void *user, int s, const tseg_eval_loo *loo, const void *runs);
    /* Seed s's text table (seconds: the run's wall-clock time). */
    void (*print_text)(void *user, int s, const tseg_eval_loo *loo, const void *runs,
                       double seconds);
    /* Seed s's fields of its JSON object, before "per_model". */
    void (*json_run)(void *user, cli_json *json, int s, long seed, const tseg_eval_loo *loo,
                     double seconds);
    /* Model i's fields in "per_model" after its name and category, when it succeeded. */
    void (*json_model)(cli_json *json, const tseg_eval_loo *loo, int32_t i, const void *run);
    const char *algorithm; /* the JSON document's "algorithm" over several seeds */
    const char *const *names;
    void *user;
} bench_seeded;

/*
 * Select the models (bench_select_models), run them once per seed of seeds (bench_run) and
 * print: without --json each seed's table as soon as it ran ("seed S:" above it when multi),
 * then with multi the spread over the seeds (bench_seeds_text); with --json one run's object,
 * or with multi {"algorithm", "runs": [...], "over_seeds"}. Failures are reported as
 * "<command>: <message>". Returns the exit status: the worst of the seeds' (bench_exit_status).
 */
int bench_seeded_run(const bench_seeded *cmd, const transfer_cli_opts *opts,
                     const bench_seeds *seeds, int multi, cli_state *state);

/* A command's --seeds LIST option (for its transfer_cli_extra_fn): 1 when argv[*i] is
   --seeds (*seeds_text set, i advanced), -1 after "<command>: --seeds needs a value", 0 else. */
int bench_parse_seeds_option(const char *command, int argc, char **argv, int *i,
                             const char **seeds_text);

#endif /* TSEG_BENCH_INT_H */
