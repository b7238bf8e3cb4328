/*
 * cmd_bench_label.c - `transeg bench label DB`: leave-one-out labeling over every stored model
 * with a labeled segmentation (method paper Sec. 5 "Labeling accuracy", Table 1): the model is
 * left out of retrieval, a segmentation is transferred and labeled (Sec. 4.3), and the
 * recognition rate of Eq. 9 (area-weighted fraction of correctly labeled faces, against the
 * model's own labels) is averaged per category and over categories. Also reports the labeling
 * ILP time. Models run on worker threads, each with its own store handle and index.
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
            "usage: transeg bench label DB [options]\n\n"
            "Leave-one-out label transfer over every stored model with labels; recognition\n"
            "rate (Eq. 9, higher is better) per category and overall, and labeling ILP time.\n\n"
            "options:\n"
            "  --models LIST    only these models (names, ranges: 1-20,41)\n"
            "  --given          label the model's own human segmentation with the most\n"
            "                   segments instead of a transferred one (isolates Sec. 4.3)\n"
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
    double accuracy;
    double bound;          /* accuracy with each output segment given its best label */
    int32_t same_category; /* retrieved shapes of the model's own category */
    int32_t n_retrieved;
    int32_t n_faces, n_segments, n_labels;
    double label_seconds, ilp_seconds, total_seconds;
} model_run;

typedef struct bench {
    model_run *runs;
    uint64_t seed;
    int given;
    cli_state *state;
    const char *const *param_args;
    int n_param_args;
    const tseg_shape_list *shapes; /* every stored shape, for the retrieved categories */
} bench;

/* Each output segment given the truth label that covers most of its area: what a perfect
   labeling of this segmentation would score (Eq. 9). */
static double best_label_bound(int32_t n_faces, const double *areas, const int32_t *truth,
                               const int32_t *face_segment, int32_t n_segments,
                               int32_t n_global, double *scratch)
{
    size_t cells = (size_t)n_segments * (size_t)(n_global + 1);
    for (size_t c = 0; c < cells; c++) scratch[c] = 0;
    double total = 0, best_sum = 0;
    for (int32_t f = 0; f < n_faces; f++) {
        int32_t t = truth[f] >= 0 && truth[f] < n_global ? truth[f] : n_global;
        scratch[(size_t)face_segment[f] * (size_t)(n_global + 1) + (size_t)t] += areas[f];
        total += areas[f];
    }
    for (int32_t s = 0; s < n_segments; s++) {
        double best = 0;
        for (int32_t t = 0; t < n_global; t++) /* the "no label" slot never counts */
            if (scratch[(size_t)s * (size_t)(n_global + 1) + (size_t)t] > best)
                best = scratch[(size_t)s * (size_t)(n_global + 1) + (size_t)t];
        best_sum += best;
    }
    return total > 0 ? best_sum / total : NAN;
}

static void run_model(void *user, transfer_worker *worker, int32_t i)
{
    bench *b = user;
    model_run *r = &b->runs[i];
    tseg_error err;
    tseg_error_clear(&err);
    tseg_mesh mesh = {0};
    tseg_segmentation_info *segms = NULL;
    int32_t n_segms = 0, n_faces = 0;
    int32_t *truth_seg = NULL, *truth = NULL, *predicted = NULL, *given = NULL;
    double *areas = NULL;
    tseg_segment_set own;
    memset(&own, 0, sizeof own);
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    if (tseg_store_list_segmentations(worker->store, r->shape_id, &segms, &n_segms, &err) !=
            TSEG_OK ||
        tseg_store_load_mesh(worker->store, r->shape_id, &mesh, &err) != TSEG_OK)
        goto fail;
    const tseg_segmentation_info *labeled = NULL, *finest = NULL;
    for (int32_t s = 0; s < n_segms; s++) {
        if (segms[s].kind == TSEG_SEGMENTATION_LABELS && !labeled) labeled = &segms[s];
        if (segms[s].kind == TSEG_SEGMENTATION_HUMAN &&
            (!finest || segms[s].n_segments > finest->n_segments))
            finest = &segms[s];
    }
    if (!labeled) {
        tseg_error_set(&err, TSEG_NOTFOUND, "no labeled segmentation");
        goto fail;
    }
    /* Ground truth: per-face global label ids. */
    if (tseg_store_load_face_segments(worker->store, labeled->id, &truth_seg, &n_faces, &err) !=
            TSEG_OK ||
        tseg_store_load_segments(worker->store, &r->shape_id, 1,
                                 1u << TSEG_SEGMENTATION_LABELS, &own, &err) != TSEG_OK)
        goto fail;
    if (n_faces != mesh.n_faces) {
        tseg_error_set(&err, TSEG_DB, "labels cover %d faces, the mesh has %d", (int)n_faces,
                       (int)mesh.n_faces);
        goto fail;
    }
    truth = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    predicted = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    areas = tseg_malloc_array((size_t)n_faces, sizeof(double));
    if (!truth || !predicted || !areas) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    for (int32_t f = 0; f < n_faces; f++) {
        truth[f] = -1;
        for (int64_t c = 0; c < own.n; c++)
            if (own.segmentation_ids[c] == labeled->id && own.segment_index[c] == truth_seg[f]) {
                truth[f] = own.label_ids[c];
                break;
            }
    }
    tseg_mesh_face_areas(&mesh, areas);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, b->seed);
    tseg_transfer_params_for_labeling(&params);
    for (int p = 0; p < b->n_param_args; p++)
        transfer_cli_set_param(&params, b->param_args[p], NULL);
    if (tseg_transfer_init(&tx, &mesh, &params, &err) != TSEG_OK) goto fail;
    if (b->given) {
        int32_t nf = 0;
        if (!finest) {
            tseg_error_set(&err, TSEG_NOTFOUND, "--given: no human segmentation");
            goto fail;
        }
        if (tseg_store_load_face_segments(worker->store, finest->id, &given, &nf, &err) !=
                TSEG_OK ||
            tseg_transfer_prepare(&tx, NULL, &err) != TSEG_OK ||
            transfer_cli_retrieve(&tx, worker->store, worker->index, r->shape_id, NULL, &err) !=
                TSEG_OK ||
            tseg_transfer_set_segmentation(&tx, given, finest->n_segments, NULL, &err) !=
                TSEG_OK ||
            tseg_transfer_label(&tx, NULL, &err) != TSEG_OK)
            goto fail;
    } else if (transfer_cli_run(&tx, worker->store, worker->index, r->shape_id, 1, NULL,
                                 &err) != TSEG_OK) {
        goto fail;
    }
    for (int32_t f = 0; f < n_faces; f++) predicted[f] = tx.label_global[tx.face_label[f]];
    r->accuracy = tseg_eval_label_accuracy(n_faces, areas, truth, predicted);
    {
        int32_t n_global = own.n_labels;
        for (int32_t f = 0; f < n_faces; f++)
            if (truth[f] + 1 > n_global) n_global = truth[f] + 1;
        for (int32_t a = 0; a < tx.n_labels; a++)
            if (tx.label_global[a] + 1 > n_global) n_global = tx.label_global[a] + 1;
        double *scratch = tseg_malloc_array((size_t)tx.n_segments * (size_t)(n_global + 1),
                                            sizeof(double));
        if (!scratch) {
            tseg_error_set(&err, TSEG_NOMEM, "out of memory");
            goto fail;
        }
        r->bound = best_label_bound(n_faces, areas, truth, tx.face_segment, tx.n_segments,
                                    n_global, scratch);
        tseg_free(scratch);
    }
    r->same_category = 0;
    r->n_retrieved = tx.n_retrieved;
    for (int32_t q = 0; q < tx.n_retrieved && r->category; q++)
        for (int64_t k = 0; k < b->shapes->n; k++)
            if (b->shapes->shapes[k].id == tx.retrieval.shapes[q].id && b->shapes->shapes[k].category &&
                !strcmp(b->shapes->shapes[k].category, r->category))
                r->same_category++;
    r->n_faces = n_faces;
    r->n_segments = tx.n_segments;
    r->n_labels = tx.n_labels;
    r->label_seconds = tx.stage_seconds[TSEG_STAGE_LABEL];
    r->ilp_seconds = tx.label_ilp_seconds;
    r->total_seconds = 0;
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) r->total_seconds += tx.stage_seconds[s];
    r->ok = 1;
    if (b->state->verbose) {
        char line[256];
        snprintf(line, sizeof line, "model %s: %d segments, recognition %.3f, ILP %.3f s",
                 r->name, (int)r->n_segments, r->accuracy, r->ilp_seconds);
        cli_log(b->state, TSEG_LOG_INFO, line);
    }
    goto done;
fail:
    r->ok = 0;
    snprintf(r->message, sizeof r->message, "%s",
             err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_transfer_free(&tx);
    tseg_segment_set_free(&own);
    tseg_free(truth_seg);
    tseg_free(truth);
    tseg_free(predicted);
    tseg_free(given);
    tseg_free(areas);
    tseg_free(segms);
    tseg_mesh_free(&mesh);
}

/* bench label's own option: --given. */
static int parse_given(void *user, int argc, char **argv, int *i)
{
    (void)argc;
    if (strcmp(argv[*i], "--given")) return 0;
    *(int *)user = 1;
    return 1;
}

int tseg_cli_bench_label(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    transfer_cli_opts o;
    int given = 0;
    int urc = transfer_cli_parse_opts("bench label", TRANSFER_CLI_BENCH, argc, argv, &state, &o,
                                      parse_given, &given, usage);
    if (urc != 0) return urc;
    const char *db_path = o.db_path;
    const char *const *param_args = o.params;
    int n_param_args = o.n_params, json_out = o.json, per_model = o.per_model;
    long threads = o.threads, seed = o.seed;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_store *store = NULL;
    tseg_shape_list list = {0, NULL};
    transfer_cli_model *models = NULL;
    int32_t n_runs = 0;
    model_run *runs = NULL;
    tseg_eval_agg *agg = NULL;
    double *times = NULL;
    if (tseg_store_open(db_path, 0, &store, &err) != TSEG_OK ||
        transfer_cli_select_models(store, db_path, "bench label", o.models_text,
                                   TSEG_SEGMENTATION_LABELS, &list, &models, &n_runs,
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
    bench b = {runs, (uint64_t)seed, given, &state, param_args, n_param_args, &list};
    double t0 = tseg_time_now();
    if (transfer_cli_run_pool(db_path, (int)threads, n_runs, run_model, &b, &state, "bench label",
                              &err) != TSEG_OK)
        goto fail;
    double seconds = tseg_time_now() - t0;
    if (tseg_eval_agg_create(1, &agg) != TSEG_OK) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    times = tseg_malloc_array((size_t)n_runs, sizeof(double));
    if (!times) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    int32_t n_ok = 0, n_failed = 0;
    double ilp_max = 0;
    for (int32_t r = 0; r < n_runs; r++) {
        if (!runs[r].ok) {
            n_failed++;
            cli_errorf("warning: model %s: %s", runs[r].name, runs[r].message);
            continue;
        }
        if (tseg_eval_agg_add(agg, runs[r].category, &runs[r].accuracy) != TSEG_OK) {
            tseg_error_set(&err, TSEG_NOMEM, "out of memory");
            goto fail;
        }
        times[n_ok++] = runs[r].ilp_seconds;
        if (runs[r].ilp_seconds > ilp_max) ilp_max = runs[r].ilp_seconds;
    }
    double ilp_median = transfer_cli_median(times, n_ok);
    int32_t m = 0;
    for (int32_t r = 0; r < n_runs; r++)
        if (runs[r].ok) times[m++] = runs[r].total_seconds;
    double total_median = transfer_cli_median(times, m);
    double overall;
    tseg_eval_agg_overall(agg, &overall);
    int32_t n_cat = tseg_eval_agg_n_categories(agg);
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "algorithm",
                        given ? "transeg-label (given human segmentation)"
                              : "transeg-label (transferred segmentation)");
        cli_json_begin_object(&json, "overall");
        cli_json_number(&json, "accuracy", overall);
        cli_json_end_object(&json);
        cli_json_begin_object(&json, "categories");
        for (int32_t k = 0; k < n_cat; k++) {
            const char *name;
            double mean;
            int32_t nm;
            tseg_eval_agg_category(agg, k, &name, &mean, &nm);
            cli_json_begin_object(&json, name);
            cli_json_number(&json, "accuracy", mean);
            cli_json_int(&json, "models", nm);
            cli_json_end_object(&json);
        }
        cli_json_end_object(&json);
        cli_json_int(&json, "models", n_ok);
        cli_json_int(&json, "failed", n_failed);
        cli_json_number(&json, "seconds", seconds);
        cli_json_begin_object(&json, "label_ilp_seconds");
        cli_json_number(&json, "median", ilp_median);
        cli_json_number(&json, "max", ilp_max);
        cli_json_end_object(&json);
        cli_json_number(&json, "median_seconds_per_mesh", total_median);
        if (per_model) {
            cli_json_begin_array(&json, "per_model");
            for (int32_t r = 0; r < n_runs; r++) {
                const model_run *mr = &runs[r];
                cli_json_begin_object(&json, NULL);
                cli_json_string(&json, "name", mr->name);
                cli_json_string(&json, "category", mr->category);
                if (mr->ok) {
                    cli_json_number(&json, "accuracy", mr->accuracy);
                    cli_json_number(&json, "bound", mr->bound);
                    cli_json_int(&json, "retrieved", mr->n_retrieved);
                    cli_json_int(&json, "same_category_retrieved", mr->same_category);
                    cli_json_int(&json, "segments", mr->n_segments);
                    cli_json_int(&json, "labels", mr->n_labels);
                    cli_json_number(&json, "label_stage_seconds", mr->label_seconds);
                    cli_json_number(&json, "label_ilp_seconds", mr->ilp_seconds);
                } else {
                    cli_json_string(&json, "error", mr->message);
                }
                cli_json_end_object(&json);
            }
            cli_json_end_array(&json);
        }
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        if (per_model) {
            for (int32_t r = 0; r < n_runs; r++)
                if (runs[r].ok)
                    printf("%-12s %-12s %6.1f%%  %2d segments  ILP %.3f s (stage %.3f s)\n",
                           runs[r].name, runs[r].category ? runs[r].category : "-",
                           100 * runs[r].accuracy, (int)runs[r].n_segments, runs[r].ilp_seconds,
                           runs[r].label_seconds);
            printf("\n");
        }
        printf("%-12s %6s %12s\n", "category", "models", "recognition");
        for (int32_t k = 0; k < n_cat; k++) {
            const char *name;
            double mean;
            int32_t nm;
            tseg_eval_agg_category(agg, k, &name, &mean, &nm);
            printf("%-12s %6d %11.1f%%\n", name, (int)nm, 100 * mean);
        }
        printf("%-12s %6d %11.1f%%\n", "overall", (int)n_ok, 100 * overall);
        printf("(%d models, %d failed, %.1f s; labeling ILP median %.3f s, max %.3f s; "
               "median %.2f s per mesh)\n",
               (int)n_ok, (int)n_failed, seconds, ilp_median, ilp_max, total_median);
    }
    rc = n_failed ? TSEG_EXIT_PARTIAL : TSEG_EXIT_OK;
    if (n_ok == 0) rc = TSEG_EXIT_FAIL;
    goto done;
fail:
    cli_progress_done(&state);
    cli_errorf("bench label: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_eval_agg_destroy(agg);
    tseg_free(times);
    tseg_free(runs);
    tseg_shape_list_free(&list);
    tseg_store_close(store);
    tseg_free(models);
    return rc;
}
