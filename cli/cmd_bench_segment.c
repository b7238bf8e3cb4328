/*
 * cmd_bench_segment.c - `transeg bench segment DB`: leave-one-out segment transfer over the
 * stored benchmark, scored exactly as the benchmark does (method paper Sec. 5 "Segmentation
 * results"; Chen et al. 2009 Sec. 3.4-3.5).
 *
 * For every model with human segmentations: the model is left out of retrieval (and so its
 * segmentations are out of X), a segmentation is transferred onto its stored mesh, and it is
 * scored against each of the model's human segmentations; model means are averaged per
 * category and over categories (tseg_eval_agg). The JSON has the shape of
 * `transeg eval --benchmark --json` plus the per-stage median seconds. Models run on worker
 * threads, each with its own store handle and index; results are aggregated in model order,
 * so they do not depend on the number of threads.
 */
#include "cli_int.h"
#include "transfer_cli.h"
#include "tseg_eval.h"
#include "tseg_segment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg bench segment DB [options]\n\n"
            "Leave-one-out segment transfer over every stored model with human segmentations,\n"
            "scored with the benchmark's metrics (lower is better).\n\n"
            "options:\n"
            "  --models LIST    only these models (names, ranges: 1-20,41)\n"
            "  --k auto|mode    automatic segment count (Eq. 2 within [0.5, 1.5] x the\n"
            "                   retrieved shapes' count, default) or the mode of the model's\n"
            "                   human segment counts (Eq. 5)\n"
            "  --alpha A        the per-segment reward of Eq. 2 (automatic k)\n"
            "  --oracle         the candidates' upper bound: select by the model's own human\n"
            "                   segmentations (least mean Rand disagreement) instead of Eq. 2,\n"
            "                   within the same k range (or k = mode with --k mode)\n"
            "  -o DIR           also write DIR/<name>.seg (for transeg eval --benchmark)\n"
            "  --threads N      worker threads (default 2)\n"
            "  --seed S         random seed (default 1)\n"
            "  --per-model      per-model rows / JSON entries\n"
            "  --json           results as JSON on stdout\n"
            "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n");
}

typedef struct model_run {
    const char *name;
    const char *category;
    int64_t shape_id;
    int ok;
    char message[TSEG_ERROR_MSG_SIZE];
    tseg_eval_scores scores;
    int32_t n_faces, n_humans, n_segments, k_mode, k_retrieved;
    int32_t n_patches, n_candidates, n_kept;
    double objective;
    double stage_seconds[TSEG_STAGE_COUNT];
    double total_seconds;
    int32_t n_warnings;
} model_run;

typedef struct bench {
    model_run *runs;
    int use_mode_k;
    int oracle; /* --oracle: select by the model's own human segmentations */
    double alpha;
    uint64_t seed;
    const char *out_dir;
    cli_state *state;
    const char *const *param_args;
    int n_param_args;
} bench;

static void run_model(void *user, transfer_worker *worker, int32_t i)
{
    bench *b = user;
    model_run *r = &b->runs[i];
    tseg_error err;
    tseg_error_clear(&err);
    tseg_mesh mesh = {0};
    tseg_segmentation_info *segms = NULL;
    int32_t n_segms = 0;
    int32_t **humans = NULL, *counts = NULL;
    tseg_eval_mesh *em = NULL;
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    if (tseg_store_list_segmentations(worker->store, r->shape_id, &segms, &n_segms, &err) !=
            TSEG_OK ||
        tseg_store_load_mesh(worker->store, r->shape_id, &mesh, &err) != TSEG_OK)
        goto fail;
    humans = tseg_calloc((size_t)(n_segms > 0 ? n_segms : 1), sizeof *humans);
    counts = tseg_calloc((size_t)(n_segms > 0 ? n_segms : 1), sizeof *counts);
    if (!humans || !counts) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    for (int32_t s = 0; s < n_segms; s++) {
        if (segms[s].kind != TSEG_SEGMENTATION_HUMAN) continue;
        int32_t nf = 0;
        if (tseg_store_load_face_segments(worker->store, segms[s].id, &humans[r->n_humans], &nf,
                                          &err) != TSEG_OK)
            goto fail;
        if (nf != mesh.n_faces) {
            tseg_error_set(&err, TSEG_DB, "segmentation %lld has %d faces, the mesh %d",
                           (long long)segms[s].id, (int)nf, (int)mesh.n_faces);
            goto fail;
        }
        counts[r->n_humans] = segms[s].n_segments;
        r->n_humans++;
    }
    if (r->n_humans == 0) {
        tseg_error_set(&err, TSEG_NOTFOUND, "no human segmentation");
        goto fail;
    }
    r->k_mode = transfer_cli_mode(counts, r->n_humans);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, b->seed);
    if (b->use_mode_k) params.select.fixed_k = r->k_mode;
    if (b->alpha >= 0) params.select.alpha = b->alpha;
    for (int p = 0; p < b->n_param_args; p++)
        transfer_cli_set_param(&params, b->param_args[p], NULL);
    if (tseg_transfer_init(&tx, &mesh, &params, &err) != TSEG_OK ||
        (b->oracle && tseg_transfer_set_references(&tx, r->n_humans,
                                                   (const int32_t *const *)humans,
                                                   &err) != TSEG_OK) ||
        transfer_cli_run(&tx, worker->store, worker->index, r->shape_id, 0, NULL, &err) !=
            TSEG_OK)
        goto fail;
    if (b->out_dir) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s.seg", b->out_dir, r->name);
        if (transfer_cli_write_seg(path, tx.face_segment, mesh.n_faces, &err) != TSEG_OK)
            goto fail;
    }
    if (tseg_eval_mesh_create(&mesh, &em, &err) != TSEG_OK ||
        tseg_eval_model(em, r->n_humans, (const int32_t *const *)humans, tx.face_segment,
                        &r->scores, NULL, &err) != TSEG_OK)
        goto fail;
    r->n_faces = mesh.n_faces;
    r->n_segments = tx.n_segments;
    r->k_retrieved = tx.k_retrieved;
    r->n_patches = tx.patches.n_patches;
    r->n_candidates = tx.candidates.n_segments;
    r->n_kept = tx.n_kept;
    r->objective = tx.selection.objective;
    r->n_warnings = tx.n_warnings;
    r->total_seconds = 0;
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) {
        r->stage_seconds[s] = tx.stage_seconds[s];
        r->total_seconds += tx.stage_seconds[s];
    }
    r->ok = 1;
    if (b->state->verbose) {
        char line[256];
        snprintf(line, sizeof line, "model %s: %d segments (human mode %d), ri %.4f, %.1f s",
                 r->name, (int)r->n_segments, (int)r->k_mode, r->scores.v[TSEG_EVAL_RI],
                 r->total_seconds);
        cli_log(b->state, TSEG_LOG_INFO, line);
    }
    goto done;
fail:
    r->ok = 0;
    snprintf(r->message, sizeof r->message, "%s", err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_transfer_free(&tx);
    tseg_eval_mesh_destroy(em);
    for (int32_t h = 0; humans && h < r->n_humans; h++) tseg_free(humans[h]);
    tseg_free(humans);
    tseg_free(counts);
    tseg_free(segms);
    tseg_mesh_free(&mesh);
}

typedef struct extra_opts {
    double alpha; /* < 0 keeps the default */
    int oracle;
} extra_opts;

/* --alpha A: the Eq. 2 reward; --oracle: the candidates' upper bound. */
static int parse_extra(void *user, int argc, char **argv, int *i)
{
    extra_opts *x = user;
    if (!strcmp(argv[*i], "--oracle")) {
        x->oracle = 1;
        return 1;
    }
    if (strcmp(argv[*i], "--alpha")) return 0;
    double *alpha = &x->alpha;
    if (*i + 1 >= argc || cli_parse_double(argv[*i + 1], alpha) != 0 || *alpha < 0) {
        cli_errorf("bench segment: --alpha needs a number >= 0");
        return -1;
    }
    ++*i;
    return 1;
}

static void print_row(const char *name, long n, const double *v)
{
    printf("%-12s %6ld", name, n);
    for (int m = 0; m < TSEG_EVAL_N_METRICS; m++) printf(" %7.4f", v[m]);
    printf("\n");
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
    extra_opts extra = {-1.0, 0};
    int urc = transfer_cli_parse_opts("bench segment", TRANSFER_CLI_BENCH | TRANSFER_CLI_K | TRANSFER_CLI_OUT, argc,
                                      argv, &state, &o, parse_extra, &extra, usage);
    double alpha = extra.alpha;
    if (urc != 0) return urc;
    const char *db_path = o.db_path, *out_dir = o.out_path;
    const char *const *param_args = o.params;
    int n_param_args = o.n_params, json_out = o.json, per_model = o.per_model;
    int use_mode = o.use_mode_k;
    long threads = o.threads, seed = o.seed;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_store *store = NULL;
    tseg_shape_list list = {0, NULL};
    transfer_cli_model *models = NULL;
    model_run *runs = NULL;
    tseg_eval_agg *agg = NULL;
    double *times = NULL;
    int32_t n_runs = 0;
    if (tseg_store_open(db_path, 0, &store, &err) != TSEG_OK ||
        transfer_cli_select_models(store, db_path, "bench segment", o.models_text,
                                   TSEG_SEGMENTATION_HUMAN, &list, &models, &n_runs,
                                   &err) != TSEG_OK)
        goto fail;
    runs = tseg_calloc((size_t)n_runs, sizeof *runs);
    if (!runs) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    for (int32_t r = 0; r < n_runs; r++) {
        runs[r].name = models[r].name;
        runs[r].category = models[r].category;
        runs[r].shape_id = models[r].shape_id;
    }
    tseg_store_close(store);
    store = NULL;

    bench b;
    b.runs = runs;
    b.use_mode_k = use_mode;
    b.oracle = extra.oracle;
    b.alpha = alpha;
    b.seed = (uint64_t)seed;
    b.out_dir = out_dir;
    b.state = &state;
    b.param_args = param_args;
    b.n_param_args = n_param_args;
    double t0 = tseg_time_now();
    if (transfer_cli_run_pool(db_path, (int)threads, n_runs, run_model, &b, &state,
                              "bench segment", &err) != TSEG_OK)
        goto fail;
    double seconds = tseg_time_now() - t0;

    if (tseg_eval_agg_create(TSEG_EVAL_N_METRICS, &agg) != TSEG_OK) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    times = tseg_malloc_array((size_t)n_runs * (TSEG_STAGE_COUNT + 1), sizeof(double));
    if (!times) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    int32_t n_ok = 0, n_failed = 0;
    for (int32_t r = 0; r < n_runs; r++) {
        if (!runs[r].ok) {
            n_failed++;
            cli_errorf("warning: model %s: %s", runs[r].name, runs[r].message);
            continue;
        }
        if (tseg_eval_agg_add(agg, runs[r].category, runs[r].scores.v) != TSEG_OK) {
            tseg_error_set(&err, TSEG_NOMEM, "out of memory");
            goto fail;
        }
        n_ok++;
    }
    double stage_median[TSEG_STAGE_COUNT + 1];
    for (int s = 0; s <= TSEG_STAGE_COUNT; s++) {
        int32_t m = 0;
        for (int32_t r = 0; r < n_runs; r++)
            if (runs[r].ok)
                times[m++] = s < TSEG_STAGE_COUNT ? runs[r].stage_seconds[s]
                                                  : runs[r].total_seconds;
        stage_median[s] = transfer_cli_median(times, m);
    }
    double overall[TSEG_EVAL_N_METRICS];
    tseg_eval_agg_overall(agg, overall);
    int32_t n_cat = tseg_eval_agg_n_categories(agg);
    const char *algorithm =
        extra.oracle ? (use_mode ? "candidates' upper bound (oracle selection, k = mode of human counts)"
                                 : "candidates' upper bound (oracle selection, automatic k range)")
                     : use_mode ? "transeg-transfer (k = mode of human counts)"
                                : "transeg-transfer (automatic k)";
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "algorithm", algorithm);
        cli_json_string(&json, "layout", "store");
        cli_json_begin_object(&json, "overall");
        for (int m = 0; m < TSEG_EVAL_N_METRICS; m++)
            cli_json_number(&json, tseg_eval_metric_name(m), overall[m]);
        cli_json_end_object(&json);
        cli_json_begin_object(&json, "categories");
        for (int32_t k = 0; k < n_cat; k++) {
            const char *name;
            double means[TSEG_EVAL_N_METRICS];
            int32_t nm;
            tseg_eval_agg_category(agg, k, &name, means, &nm);
            cli_json_begin_object(&json, name);
            for (int m = 0; m < TSEG_EVAL_N_METRICS; m++)
                cli_json_number(&json, tseg_eval_metric_name(m), means[m]);
            cli_json_int(&json, "models", nm);
            cli_json_end_object(&json);
        }
        cli_json_end_object(&json);
        cli_json_int(&json, "models", n_ok);
        cli_json_int(&json, "failed", n_failed);
        cli_json_int(&json, "missing_algorithm", 0);
        cli_json_number(&json, "seconds", seconds);
        cli_json_begin_object(&json, "stage_median_seconds");
        for (int s = 0; s < TSEG_STAGE_LABEL; s++)
            cli_json_number(&json, tseg_transfer_stage_name((tseg_transfer_stage)s),
                            stage_median[s]);
        cli_json_number(&json, "total", stage_median[TSEG_STAGE_COUNT]);
        cli_json_end_object(&json);
        if (per_model) {
            cli_json_begin_array(&json, "per_model");
            for (int32_t r = 0; r < n_runs; r++) {
                const model_run *m = &runs[r];
                cli_json_begin_object(&json, NULL);
                cli_json_string(&json, "name", m->name);
                cli_json_string(&json, "category", m->category);
                if (m->ok) {
                    cli_json_int(&json, "faces", m->n_faces);
                    cli_json_int(&json, "humans", m->n_humans);
                    cli_json_int(&json, "segments", m->n_segments);
                    cli_json_int(&json, "k_mode", m->k_mode);
                    cli_json_int(&json, "k_retrieved", m->k_retrieved);
                    cli_json_int(&json, "patches", m->n_patches);
                    cli_json_int(&json, "candidates", m->n_candidates);
                    cli_json_int(&json, "kept", m->n_kept);
                    cli_json_number(&json, "objective", m->objective);
                    cli_json_number(&json, "seconds", m->total_seconds);
                    for (int k = 0; k < TSEG_EVAL_N_METRICS; k++)
                        cli_json_number(&json, tseg_eval_metric_name(k), m->scores.v[k]);
                } else {
                    cli_json_string(&json, "error", m->message);
                }
                cli_json_end_object(&json);
            }
            cli_json_end_array(&json);
        }
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        if (per_model) {
            printf("%-12s %6s %4s %4s %6s", "model", "faces", "k", "mode", "sec");
            for (int m = 0; m < TSEG_EVAL_N_METRICS; m++) printf(" %7s", tseg_eval_metric_name(m));
            printf("\n");
            for (int32_t r = 0; r < n_runs; r++) {
                const model_run *m = &runs[r];
                if (!m->ok) continue;
                printf("%-12s %6d %4d %4d %6.2f", m->name, (int)m->n_faces, (int)m->n_segments,
                       (int)m->k_mode, m->total_seconds);
                for (int k = 0; k < TSEG_EVAL_N_METRICS; k++) printf(" %7.4f", m->scores.v[k]);
                printf("\n");
            }
            printf("\n");
        }
        printf("%-12s %6s", "category", "models");
        for (int m = 0; m < TSEG_EVAL_N_METRICS; m++) printf(" %7s", tseg_eval_metric_name(m));
        printf("\n");
        for (int32_t k = 0; k < n_cat; k++) {
            const char *name;
            double means[TSEG_EVAL_N_METRICS];
            int32_t nm;
            tseg_eval_agg_category(agg, k, &name, means, &nm);
            print_row(name, nm, means);
        }
        print_row("overall", n_ok, overall);
        printf("(%s; %d models, %d failed, %.1f s)\n", algorithm, (int)n_ok, (int)n_failed,
               seconds);
        printf("median seconds per mesh:");
        for (int s = 0; s < TSEG_STAGE_LABEL; s++)
            printf(" %s %.2f", tseg_transfer_stage_name((tseg_transfer_stage)s), stage_median[s]);
        printf(" | total %.2f\n", stage_median[TSEG_STAGE_COUNT]);
    }
    rc = n_failed ? TSEG_EXIT_PARTIAL : TSEG_EXIT_OK;
    if (n_ok == 0) rc = TSEG_EXIT_FAIL;
    goto done;
fail:
    cli_progress_done(&state);
    cli_errorf("bench segment: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_eval_agg_destroy(agg);
    tseg_free(times);
    tseg_free(runs);
    tseg_shape_list_free(&list);
    tseg_store_close(store);
    tseg_free(models);
    return rc;
}
