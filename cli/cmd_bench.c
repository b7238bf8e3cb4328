/*
 * cmd_bench.c - `transeg bench <what>`: dispatch to the leave-one-out benchmarks, and the
 * pieces they share (bench_int.h): model selection, the worker pool behind the leave-one-out
 * runner (eval/loo.c), the JSON of the means and the exit status.
 *
 * References: method paper Sec. 5 (each model is processed with itself left out of the
 * database); Chen et al. 2009 Sec. 3.5 (means per model, per category, over categories).
 */
#include "bench_int.h"

#include <string.h>

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg bench <what> DB [options]\n\n"
                 "  retrieval DB   leave-one-out retrieval: nn, precision@10, first/second tier\n"
                 "  segment DB     leave-one-out segment transfer scored with the PSB metrics\n"
                 "  label DB       leave-one-out labeling recognition rate (Eq. 9)\n"
                 "  invariance DB  the transfer on rotated, scaled and face-permuted copies\n"
                 "  speed DB       whole-process and per-stage time of segment on stored meshes\n\n"
                 "'transeg bench <what> --help' for the options of each.\n");
}

int tseg_cli_bench(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    if (!strcmp(argv[1], "retrieval")) return tseg_cli_bench_retrieval(argc - 1, argv + 1);
    if (!strcmp(argv[1], "segment")) return tseg_cli_bench_segment(argc - 1, argv + 1);
    if (!strcmp(argv[1], "label")) return tseg_cli_bench_label(argc - 1, argv + 1);
    if (!strcmp(argv[1], "invariance")) return tseg_cli_bench_invariance(argc - 1, argv + 1);
    if (!strcmp(argv[1], "speed")) return tseg_cli_bench_speed(argc - 1, argv + 1);
    cli_errorf("unknown benchmark '%s'", argv[1]);
    usage(stderr);
    return TSEG_EXIT_USAGE;
}

/* ---------------------------------------------------------------- models and the pool */

tseg_status bench_select_models(const transfer_cli_opts *opts, const char *command,
                                tseg_segmentation_kind kind, size_t run_size, bench_models *out,
                                tseg_error *err)
{
    memset(out, 0, sizeof *out);
    tseg_store *store = NULL;
    tseg_status status = tseg_store_open(opts->db_path, TSEG_STORE_READONLY, &store, err);
    if (status == TSEG_OK)
        status = transfer_cli_select_models(store, opts->db_path, command, opts->models_text,
                                            opts->fold, kind,
                                            &out->list, &out->models, &out->n, err);
    tseg_store_close(store);
    if (status == TSEG_OK) {
        out->runs = tseg_calloc((size_t)(out->n > 0 ? out->n : 1), run_size);
        if (!out->runs) status = tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    return status;
}

void bench_models_free(bench_models *models)
{
    tseg_free(models->runs);
    tseg_free(models->models);
    tseg_shape_list_free(&models->list);
    memset(models, 0, sizeof *models);
}

/* The runner's pool: transfer_cli_run_pool with the runner's job. */
typedef struct bench_pool {
    const char *db_path;
    int n_threads;
    cli_state *state;
    const char *stage;
    tseg_eval_loo_job_fn job;
    void *job_user;
} bench_pool;

static void pool_job(void *user, transfer_worker *worker, int32_t i)
{
    bench_pool *pool = user;
    pool->job(pool->job_user, worker, i);
}

static tseg_status run_pool(void *pool_user, int32_t n_jobs, tseg_eval_loo_job_fn job,
                            void *job_user, tseg_error *err)
{
    bench_pool *pool = pool_user;
    pool->job = job;
    pool->job_user = job_user;
    return transfer_cli_run_pool(pool->db_path, pool->n_threads, n_jobs, pool_job, pool,
                                 pool->state, pool->stage, err);
}

tseg_status bench_run(const bench_models *models, const transfer_cli_opts *opts,
                      const char *command, cli_state *state, int32_t n_values,
                      tseg_eval_loo_model_fn run, void *user, tseg_eval_loo **out_loo,
                      double *out_seconds, tseg_error *err)
{
    *out_seconds = 0;
    tseg_status status = tseg_eval_loo_create(n_values, out_loo);
    for (int32_t i = 0; status == TSEG_OK && i < models->n; i++)
        status =
            tseg_eval_loo_add(*out_loo, models->models[i].name, models->models[i].category, NULL);
    if (status != TSEG_OK) return tseg_error_set(err, status, "out of memory");
    bench_pool pool = {opts->db_path, (int)opts->threads, state, command, NULL, NULL};
    tseg_reporter rep = cli_reporter(state);
    tseg_eval_loo_params params;
    tseg_eval_loo_params_init(&params);
    params.pool = run_pool;
    params.pool_user = &pool;
    params.reporter = &rep;
    params.stage = command;
    double t0 = tseg_time_now();
    status = tseg_eval_loo_run(*out_loo, &params, run, user, err);
    *out_seconds = tseg_time_now() - t0;
    return status;
}

/* ---------------------------------------------------------------- output */

void bench_usage_run_options(FILE *out)
{
    fprintf(out, "  --threads N      worker threads (default 2)\n"
                 "  --seed S         random seed (default 1)\n"
                 "  --per-model      per-model rows / JSON entries\n"
                 "  --json           results as JSON on stdout\n");
}

static const char *value_name(const char *const *names, int32_t k)
{
    return names ? names[k] : tseg_eval_metric_name((int)k);
}

void bench_json_values(cli_json *json, const char *key, int32_t n_values, const char *const *names,
                       const double *values)
{
    cli_json_begin_object(json, key);
    for (int32_t k = 0; k < n_values; k++)
        cli_json_number(json, value_name(names, k), values[k]);
    cli_json_end_object(json);
}

void bench_json_categories(cli_json *json, const tseg_eval_agg *agg, int32_t n_values,
                           const char *const *names, const int32_t *order, int models_first)
{
    cli_json_begin_object(json, "categories");
    for (int32_t c = 0; c < tseg_eval_agg_n_categories(agg); c++) {
        const char *name = NULL;
        double means[TSEG_EVAL_MAX_VALUES];
        int32_t n_models = 0;
        tseg_eval_agg_category(agg, order ? order[c] : c, &name, means, &n_models);
        cli_json_begin_object(json, name);
        if (models_first) cli_json_int(json, "models", n_models);
        for (int32_t k = 0; k < n_values; k++)
            cli_json_number(json, value_name(names, k), means[k]);
        if (!models_first) cli_json_int(json, "models", n_models);
        cli_json_end_object(json);
    }
    cli_json_end_object(json);
}

int bench_exit_status(const tseg_eval_loo *loo)
{
    if (tseg_eval_loo_n_ok(loo) == 0) return TSEG_EXIT_FAIL;
    return tseg_eval_loo_n_failed(loo) ? TSEG_EXIT_PARTIAL : TSEG_EXIT_OK;
}

void bench_report_error(cli_state *state, const char *command, const tseg_error *err)
{
    cli_progress_done(state);
    cli_errorf("%s: %s", command, err->msg[0] ? err->msg : tseg_status_str(err->status));
}
