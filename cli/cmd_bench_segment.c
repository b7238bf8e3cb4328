/*
 * cmd_bench_segment.c - `transeg bench segment DB`: leave-one-out segment transfer over the
 * stored benchmark, scored exactly as the benchmark does (method paper Sec. 5 "Segmentation
 * results"; Chen et al. 2009 Sec. 3.4-3.5).
 *
 * For every model with human segmentations: the model is left out of retrieval (and so its
 * segmentations are out of X), a segmentation is transferred onto its stored mesh, and it is
 * scored against each of the model's human segmentations; model means are averaged per
 * category and over categories by the leave-one-out runner (bench_seeded_run, eval/loo.c). The JSON
 * has the shape of `transeg eval --benchmark --json` plus the per-stage median seconds. Models
 * run on worker threads, each with its own store handle and index; results are aggregated in
 * model order, so they do not depend on the number of threads.
 */
#include "bench_int.h"
#include "tseg_segment.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg bench segment DB [options]\n\n"
            "Leave-one-out segment transfer over every stored model with human segmentations,\n"
            "scored with the benchmark's metrics (lower is better). Leave-one-out leaves out\n"
            "the model and every stored shape with the same mesh (content hash).\n\n"
            "options:\n"
            "  --models LIST    only these models (names, ranges: 1-20,41)\n"
            "  --fold dev|test  only the models with odd (dev) or even (test) ids\n"
            "  --k auto|mode    automatic segment count (Eq. 2 within [0.5, 1.5] x the\n"
            "                   retrieved shapes' count, default) or the mode of the model's\n"
            "                   human segment counts (Eq. 5)\n"
            "  --alpha A        the per-segment reward of Eq. 2 (automatic k)\n"
            "  --oracle         the candidates' upper bound: select by the model's own human\n"
            "                   segmentations (least mean Rand disagreement) instead of Eq. 2,\n"
            "                   within the same k range (or k = mode with --k mode)\n"
            "  -o DIR           also write DIR/<name>.seg (for transeg eval --benchmark)\n"
            "  --seeds LIST     run once per seed (1,2,3 or 1-3) and report the mean over the\n"
            "                   seeds with its spread: min / max of the overall figure and\n"
            "                   the pooled per-model SD between seeds (not with -o)\n");
    bench_usage_run_options(out);
    fprintf(out, "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n");
}

/* What one model's run leaves besides its nine scores (printed with --per-model). */
typedef struct model_run {
    int32_t n_faces, n_humans, n_segments, k_mode, k_retrieved;
    int32_t n_patches, n_candidates, n_kept;
    double objective;
    double stage_seconds[TSEG_STAGE_COUNT];
    double total_seconds;
    int32_t n_warnings;
} model_run;

typedef struct bench {
    int use_mode_k;
    int oracle; /* --oracle: select by the model's own human segmentations */
    double alpha;
    const char *out_dir;
    cli_state *state;
    const char *const *param_args;
    int n_param_args;
    const char *algorithm;
    int per_model;
    double stage_median[BENCH_MAX_SEEDS][TSEG_STAGE_COUNT + 1]; /* each seed's */
} bench;

/* The transfer of one model with its own segmentations left out (the command's calls into
   the transfer); tx is initialised here and freed by the caller. */
static tseg_status transfer_model(const bench *b, transfer_worker *worker, uint64_t seed,
                                  int64_t shape_id, const bench_humans *h, int32_t k_mode,
                                  tseg_transfer *tx, tseg_error *err)
{
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, seed);
    if (b->use_mode_k) params.select.fixed_k = k_mode;
    if (b->alpha >= 0) params.select.alpha = b->alpha;
    for (int p = 0; p < b->n_param_args; p++)
        transfer_cli_set_param(&params, b->param_args[p], NULL);
    if (worker->single_threaded) params.threads = 1;
    if (tseg_transfer_init(tx, &h->mesh, &params, err) != TSEG_OK ||
        (b->oracle && tseg_transfer_set_references(
                          tx, h->n_humans, (const int32_t *const *)h->humans, err) != TSEG_OK) ||
        transfer_cli_run(tx, worker->store, worker->index, shape_id, 0, NULL, err) != TSEG_OK)
        return err->status ? err->status : TSEG_INVAL;
    return TSEG_OK;
}

static void record_run(model_run *r, const bench_humans *h, int32_t k_mode, const tseg_transfer *tx)
{
    r->n_faces = h->mesh.n_faces;
    r->n_humans = h->n_humans;
    r->k_mode = k_mode;
    r->n_segments = tx->n_segments;
    r->k_retrieved = tx->k_retrieved;
    r->n_patches = tx->patches.n_patches;
    r->n_candidates = tx->candidates.n_segments;
    r->n_kept = tx->n_kept;
    r->objective = tx->selection.objective;
    r->n_warnings = tx->n_warnings;
    r->total_seconds = 0;
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) {
        r->stage_seconds[s] = tx->stage_seconds[s];
        r->total_seconds += tx->stage_seconds[s];
    }
}

/* The runner's callback: transfer model i and score it against its humans. */
static tseg_status run_model(void *user, const bench_model_job *job, double *out_scores,
                             tseg_error *err)
{
    const bench *b = user;
    const transfer_cli_model *model = job->model;
    model_run *r = job->run;
    bench_humans h;
    memset(&h, 0, sizeof h);
    tseg_eval_mesh *em = NULL;
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    tseg_eval_scores scores;
    tseg_status status = bench_load_humans(job->worker->store, model->shape_id, &h, err);
    int32_t k_mode = status == TSEG_OK ? transfer_cli_mode(h.counts, h.n_humans) : 0;
    if (status == TSEG_OK)
        status = transfer_model(b, job->worker, job->seed, model->shape_id, &h, k_mode, &tx, err);
    if (status == TSEG_OK && b->out_dir) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s.seg", b->out_dir, model->name);
        status = transfer_cli_write_seg(path, tx.face_segment, h.mesh.n_faces, err);
    }
    if (status == TSEG_OK) status = tseg_eval_mesh_create(&h.mesh, &em, err);
    if (status == TSEG_OK)
        status = tseg_eval_model(em, h.n_humans, (const int32_t *const *)h.humans, tx.face_segment,
                                 &scores, NULL, err);
    if (status == TSEG_OK) {
        record_run(r, &h, k_mode, &tx);
        memcpy(out_scores, scores.v, sizeof scores.v);
        if (b->state->verbose) {
            char line[256];
            snprintf(line, sizeof line, "model %s: %d segments (human mode %d), ri %.4f, %.1f s",
                     model->name, (int)r->n_segments, (int)r->k_mode, scores.v[TSEG_EVAL_RI],
                     r->total_seconds);
            cli_log(b->state, TSEG_LOG_INFO, line);
        }
    }
    tseg_transfer_free(&tx);
    tseg_eval_mesh_destroy(em);
    bench_humans_free(&h);
    return status;
}

typedef struct extra_opts {
    double alpha; /* < 0 keeps the default */
    int oracle;
    const char *seeds_text; /* --seeds or NULL */
} extra_opts;

/* --alpha A: the Eq. 2 reward; --oracle: the candidates' upper bound; --seeds LIST. */
static int parse_extra(void *user, int argc, char **argv, int *i)
{
    extra_opts *x = user;
    if (!strcmp(argv[*i], "--oracle")) {
        x->oracle = 1;
        return 1;
    }
    int seeds = bench_parse_seeds_option("bench segment", argc, argv, i, &x->seeds_text);
    if (seeds != 0) return seeds;
    if (strcmp(argv[*i], "--alpha")) return 0;
    double *alpha = &x->alpha;
    if (*i + 1 >= argc || cli_parse_double(argv[*i + 1], alpha) != 0 || *alpha < 0) {
        cli_errorf("bench segment: --alpha needs a number >= 0");
        return -1;
    }
    ++*i;
    return 1;
}

/* Median over the models that succeeded of each stage's seconds, and of the total (the last
   entry); out_median [TSEG_STAGE_COUNT + 1]. */
static tseg_status stage_medians(const tseg_eval_loo *loo, const model_run *runs,
                                 double *out_median)
{
    int32_t n = tseg_eval_loo_n_models(loo);
    double *times = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
    if (!times) return TSEG_NOMEM;
    for (int s = 0; s <= TSEG_STAGE_COUNT; s++) {
        int32_t m = 0;
        for (int32_t r = 0; r < n; r++)
            if (tseg_eval_loo_ok(loo, r))
                times[m++] =
                    s < TSEG_STAGE_COUNT ? runs[r].stage_seconds[s] : runs[r].total_seconds;
        out_median[s] = transfer_cli_median(times, m);
    }
    tseg_free(times);
    return TSEG_OK;
}

/* A model's fields in "per_model" (bench_seeded's json_model). */
static void json_model(cli_json *json, const tseg_eval_loo *loo, int32_t i, const void *run)
{
    const model_run *m = run;
    const double *scores = tseg_eval_loo_values(loo, i);
    cli_json_int(json, "faces", m->n_faces);
    cli_json_int(json, "humans", m->n_humans);
    cli_json_int(json, "segments", m->n_segments);
    cli_json_int(json, "k_mode", m->k_mode);
    cli_json_int(json, "k_retrieved", m->k_retrieved);
    cli_json_int(json, "patches", m->n_patches);
    cli_json_int(json, "candidates", m->n_candidates);
    cli_json_int(json, "kept", m->n_kept);
    cli_json_number(json, "objective", m->objective);
    cli_json_number(json, "seconds", m->total_seconds);
    for (int k = 0; k < TSEG_EVAL_N_METRICS; k++)
        cli_json_number(json, tseg_eval_metric_name(k), scores[k]);
}

/* One seed's fields of its JSON object (bench_seeded's json_run). */
static void json_run(void *user, cli_json *jp, int s, long seed, const tseg_eval_loo *loo,
                     double seconds)
{
    const bench *b = user;
    const double *stage_median = b->stage_median[s];
    const tseg_eval_agg *agg = tseg_eval_loo_agg(loo);
    double overall[TSEG_EVAL_N_METRICS];
    tseg_eval_agg_overall(agg, overall);
    cli_json_string(jp, "algorithm", b->algorithm);
    cli_json_string(jp, "layout", "store");
    cli_json_int(jp, "seed", seed);
    bench_json_values(jp, "overall", TSEG_EVAL_N_METRICS, NULL, overall);
    bench_folds_json(jp, loo, TSEG_EVAL_N_METRICS, NULL);
    bench_json_categories(jp, agg, TSEG_EVAL_N_METRICS, NULL, NULL, 0);
    cli_json_int(jp, "models", tseg_eval_loo_n_ok(loo));
    cli_json_int(jp, "failed", tseg_eval_loo_n_failed(loo));
    cli_json_int(jp, "missing_algorithm", 0);
    cli_json_number(jp, "seconds", seconds);
    cli_json_begin_object(jp, "stage_median_seconds");
    for (int st = 0; st < TSEG_STAGE_LABEL; st++)
        cli_json_number(jp, tseg_transfer_stage_name((tseg_transfer_stage)st), stage_median[st]);
    cli_json_number(jp, "total", stage_median[TSEG_STAGE_COUNT]);
    cli_json_end_object(jp);
}

static void print_row(const char *name, long n, const double *v)
{
    printf("%-12s %6ld", name, n);
    for (int m = 0; m < TSEG_EVAL_N_METRICS; m++)
        printf(" %7.4f", v[m]);
    printf("\n");
}

static void print_text(const tseg_eval_loo *loo, const model_run *runs, const char *algorithm,
                       double seconds, const double *stage_median, int per_model)
{
    if (per_model) {
        printf("%-12s %6s %4s %4s %6s", "model", "faces", "k", "mode", "sec");
        for (int m = 0; m < TSEG_EVAL_N_METRICS; m++)
            printf(" %7s", tseg_eval_metric_name(m));
        printf("\n");
        for (int32_t r = 0; r < tseg_eval_loo_n_models(loo); r++) {
            const model_run *m = &runs[r];
            if (!tseg_eval_loo_ok(loo, r)) continue;
            printf("%-12s %6d %4d %4d %6.2f", tseg_eval_loo_name(loo, r), (int)m->n_faces,
                   (int)m->n_segments, (int)m->k_mode, m->total_seconds);
            const double *scores = tseg_eval_loo_values(loo, r);
            for (int k = 0; k < TSEG_EVAL_N_METRICS; k++)
                printf(" %7.4f", scores[k]);
            printf("\n");
        }
        printf("\n");
    }
    const tseg_eval_agg *agg = tseg_eval_loo_agg(loo);
    printf("%-12s %6s", "category", "models");
    for (int m = 0; m < TSEG_EVAL_N_METRICS; m++)
        printf(" %7s", tseg_eval_metric_name(m));
    printf("\n");
    for (int32_t k = 0; k < tseg_eval_agg_n_categories(agg); k++) {
        const char *name;
        double means[TSEG_EVAL_N_METRICS];
        int32_t nm;
        tseg_eval_agg_category(agg, k, &name, means, &nm);
        print_row(name, nm, means);
    }
    double overall[TSEG_EVAL_N_METRICS];
    tseg_eval_agg_overall(agg, overall);
    print_row("overall", tseg_eval_loo_n_ok(loo), overall);
    bench_folds_text(loo, TSEG_EVAL_RI, "1-RI");
    printf("(%s; %d models, %d failed, %.1f s)\n", algorithm, (int)tseg_eval_loo_n_ok(loo),
           (int)tseg_eval_loo_n_failed(loo), seconds);
    printf("median seconds per mesh:");
    for (int s = 0; s < TSEG_STAGE_LABEL; s++)
        printf(" %s %.2f", tseg_transfer_stage_name((tseg_transfer_stage)s), stage_median[s]);
    printf(" | total %.2f\n", stage_median[TSEG_STAGE_COUNT]);
}

/* bench_seeded's summarize and print_text. */
static tseg_status summarize(void *user, int s, const tseg_eval_loo *loo, const void *runs)
{
    bench *b = user;
    return stage_medians(loo, runs, b->stage_median[s]);
}

static void print_seed_text(void *user, int s, const tseg_eval_loo *loo, const void *runs,
                            double seconds)
{
    const bench *b = user;
    print_text(loo, runs, b->algorithm, seconds, b->stage_median[s], b->per_model);
}

int tseg_cli_bench_segment(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    transfer_cli_opts o;
    extra_opts extra = {-1.0, 0, NULL};
    int urc = transfer_cli_parse_opts("bench segment",
                                      TRANSFER_CLI_BENCH | TRANSFER_CLI_K | TRANSFER_CLI_OUT, argc,
                                      argv, &state, &o, parse_extra, &extra, usage);
    if (urc != 0) return urc;
    bench_seeds seeds = {{o.seed}, 1};
    if (extra.seeds_text && bench_parse_seeds("bench segment", extra.seeds_text, &seeds) != 0)
        return TSEG_EXIT_USAGE;
    if (extra.seeds_text && o.out_path) {
        cli_errorf("bench segment: -o writes the segmentations of one seed: not with --seeds");
        return TSEG_EXIT_USAGE;
    }
    const int multi = extra.seeds_text != NULL;
    /* -o DIR: created when missing, checked before any model runs. */
    if (o.out_path && mkdir(o.out_path, 0777) != 0 && errno != EEXIST) {
        cli_errorf("bench segment: -o %s: cannot create the folder: %s", o.out_path,
                   strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    struct stat out_st;
    if (o.out_path && (stat(o.out_path, &out_st) != 0 || !S_ISDIR(out_st.st_mode))) {
        cli_errorf("bench segment: -o %s: not a folder", o.out_path);
        return TSEG_EXIT_FAIL;
    }

    const char *algorithm =
        extra.oracle
            ? (o.use_mode_k ? "candidates' upper bound (oracle selection, k = mode of human counts)"
                            : "candidates' upper bound (oracle selection, automatic k range)")
        : o.use_mode_k ? "transeg-transfer (k = mode of human counts)"
                       : "transeg-transfer (automatic k)";
    bench b = {o.use_mode_k, extra.oracle, extra.alpha, o.out_path,  &state,
               o.params,     o.n_params,   algorithm,   o.per_model, {{0}}};
    bench_seeded cmd = {.command = "bench segment",
                        .kind = TSEG_SEGMENTATION_HUMAN,
                        .run_size = sizeof(model_run),
                        .n_values = TSEG_EVAL_N_METRICS,
                        .run_model = run_model,
                        .summarize = summarize,
                        .print_text = print_seed_text,
                        .json_run = json_run,
                        .json_model = json_model,
                        .algorithm = algorithm,
                        .names = NULL,
                        .user = &b};
    return bench_seeded_run(&cmd, &o, &seeds, multi, &state);
}
