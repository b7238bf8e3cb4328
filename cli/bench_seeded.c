/*
 * bench_seeded.c - the run of `bench segment` and `bench label` over their seeds
 * (bench_int.h): the models selected once, one leave-one-out run per seed with the command's
 * model function, each seed's table or JSON object, the spread over seeds and the exit status.
 *
 * A seed's records are the command's, run_size bytes per model, in the order of the models;
 * the runner writes each model's figures into its slot, so the results do not depend on the
 * number of threads.
 */
#include "bench_int.h"

#include <stdlib.h>
#include <string.h>

/* What the runner's callback needs of the current seed. */
typedef struct seed_run {
    const bench_seeded *cmd;
    const bench_models *models;
    uint64_t seed;
    unsigned char *runs; /* [models->n * cmd->run_size] */
} seed_run;

/* The runner's callback (tseg_eval_loo_model_fn): the command's model function on model i. */
static tseg_status run_one(void *user, void *worker, int32_t i, double *values, tseg_error *err)
{
    const seed_run *sr = user;
    bench_model_job job = {sr->models, &sr->models->models[i], sr->seed, worker,
                           sr->runs + (size_t)i * sr->cmd->run_size};
    return sr->cmd->run_model(sr->cmd->user, &job, values, err);
}

/* One seed's run as an object (inside the current array, or the document). */
static void json_run_object(const bench_seeded *cmd, cli_json *json, int s, long seed,
                            const tseg_eval_loo *loo, const unsigned char *runs, double seconds,
                            int per_model)
{
    cli_json_begin_object(json, NULL);
    cmd->json_run(cmd->user, json, s, seed, loo, seconds);
    if (per_model) {
        cli_json_begin_array(json, "per_model");
        for (int32_t r = 0; r < tseg_eval_loo_n_models(loo); r++) {
            cli_json_begin_object(json, NULL);
            cli_json_string(json, "name", tseg_eval_loo_name(loo, r));
            cli_json_string(json, "category", tseg_eval_loo_category(loo, r));
            if (tseg_eval_loo_ok(loo, r))
                cmd->json_model(json, loo, r, runs + (size_t)r * cmd->run_size);
            else
                cli_json_string(json, "error", tseg_eval_loo_message(loo, r));
            cli_json_end_object(json);
        }
        cli_json_end_array(json);
    }
    cli_json_end_object(json);
}

/* The JSON document: one run's object, or with several seeds every seed's run and the
   spread. */
static tseg_status print_json(const bench_seeded *cmd, const tseg_eval_loo *const *loos,
                              const unsigned char *runs, int32_t n, const bench_seeds *seeds,
                              int multi, const double *seconds, int per_model)
{
    cli_json json;
    cli_json_init(&json, stdout);
    tseg_status status = TSEG_OK;
    if (!multi) {
        json_run_object(cmd, &json, 0, seeds->seeds[0], loos[0], runs, seconds[0], per_model);
    } else {
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "algorithm", cmd->algorithm);
        cli_json_begin_array(&json, "runs");
        for (int s = 0; s < seeds->n; s++)
            json_run_object(cmd, &json, s, seeds->seeds[s], loos[s],
                            runs + (size_t)s * (size_t)n * cmd->run_size, seconds[s], per_model);
        cli_json_end_array(&json);
        status = bench_seeds_json(&json, loos, seeds, cmd->n_values, cmd->names);
        cli_json_end_object(&json);
    }
    cli_json_finish(&json);
    return status;
}

int bench_seeded_run(const bench_seeded *cmd, const transfer_cli_opts *opts,
                     const bench_seeds *seeds, int multi, cli_state *state)
{
    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    bench_models models;
    tseg_eval_loo *loos[BENCH_MAX_SEEDS] = {NULL};
    unsigned char *runs = NULL;
    double seconds[BENCH_MAX_SEEDS];
    if (bench_select_models(opts, cmd->command, cmd->kind, cmd->run_size, &models, &err) != TSEG_OK)
        goto fail;
    runs = tseg_calloc((size_t)seeds->n * (size_t)(models.n > 0 ? models.n : 1), cmd->run_size);
    if (!runs) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    for (int s = 0; s < seeds->n; s++) {
        seed_run sr = {cmd, &models, (uint64_t)seeds->seeds[s],
                       runs + (size_t)s * (size_t)models.n * cmd->run_size};
        if (bench_run(&models, opts, cmd->command, state, cmd->n_values, run_one, &sr, &loos[s],
                      &seconds[s], &err) != TSEG_OK)
            goto fail;
        if (cmd->summarize(cmd->user, s, loos[s], sr.runs) != TSEG_OK) {
            tseg_error_set(&err, TSEG_NOMEM, "out of memory");
            goto fail;
        }
        if (!opts->json) { /* each seed's table as soon as it ran */
            if (multi) printf("%sseed %ld:\n", s ? "\n" : "", seeds->seeds[s]);
            cmd->print_text(cmd->user, s, loos[s], sr.runs, seconds[s]);
            fflush(stdout);
        }
    }
    tseg_status out_status = TSEG_OK;
    if (opts->json)
        out_status = print_json(cmd, (const tseg_eval_loo *const *)loos, runs, models.n, seeds,
                                multi, seconds, opts->per_model);
    else if (multi)
        out_status =
            bench_seeds_text((const tseg_eval_loo *const *)loos, seeds, cmd->n_values, cmd->names);
    if (out_status != TSEG_OK) {
        tseg_error_set(&err, out_status, "the seeds' runs do not match");
        goto fail;
    }
    rc = TSEG_EXIT_OK;
    for (int s = 0; s < seeds->n; s++) {
        int seed_rc = bench_exit_status(loos[s]);
        if (seed_rc == TSEG_EXIT_FAIL || (seed_rc == TSEG_EXIT_PARTIAL && rc == TSEG_EXIT_OK))
            rc = seed_rc;
    }
    goto done;
fail:
    bench_report_error(state, cmd->command, &err);
done:
    for (int s = 0; s < BENCH_MAX_SEEDS; s++)
        tseg_eval_loo_destroy(loos[s]);
    tseg_free(runs);
    bench_models_free(&models);
    return rc;
}

int bench_parse_seeds_option(const char *command, int argc, char **argv, int *i,
                             const char **seeds_text)
{
    if (strcmp(argv[*i], "--seeds")) return 0;
    if (*i + 1 >= argc) {
        cli_errorf("%s: --seeds needs a value", command);
        return -1;
    }
    *seeds_text = argv[++*i];
    return 1;
}
