/*
 * cmd_bench_label.c - `transeg bench label DB`: leave-one-out labeling over every stored model
 * with a labeled segmentation (method paper Sec. 5 "Labeling accuracy", Table 1): the model is
 * left out of retrieval, a segmentation is transferred and labeled (Sec. 4.3), and the
 * recognition rate of Eq. 9 (area-weighted fraction of correctly labeled faces, against the
 * model's own labels) is averaged per category and over categories by the leave-one-out
 * runner (bench_seeded_run, eval/loo.c). Also reports the labeling ILP time. Models run on worker
 * threads, each with its own store handle and index.
 */
#include "bench_int.h"
#include "tseg_segment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg bench label DB [options]\n\n"
            "Leave-one-out label transfer over every stored model with labels; recognition\n"
            "rate (Eq. 9, higher is better) per category and overall, and labeling ILP time.\n"
            "Leave-one-out leaves out the model and every stored shape with the same mesh\n"
            "(content hash), from the retrieval and from the label adjacency.\n\n"
            "options:\n"
            "  --models LIST    only these models (names, ranges: 1-20,41)\n"
            "  --fold dev|test  only the models with odd (dev) or even (test) ids\n"
            "  --given          label the model's own human segmentation with the most\n"
            "                   segments instead of a transferred one (isolates Sec. 4.3)\n"
            "  --seeds LIST     run once per seed (1,2,3 or 1-3) and report the mean over the\n"
            "                   seeds with its spread: min / max of the overall figure and\n"
            "                   the pooled per-model SD between seeds\n");
    bench_usage_run_options(out);
    fprintf(out, "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n");
}

/* What one model's run leaves besides its recognition rate (printed with --per-model). */
typedef struct model_run {
    double bound;          /* accuracy with each output segment given its best label */
    int32_t same_category; /* retrieved shapes of the model's own category */
    int32_t n_retrieved;
    int32_t n_faces, n_segments, n_labels;
    double label_seconds, ilp_seconds, total_seconds;
} model_run;

/* Labeling ILP and whole-transfer seconds over the models that succeeded. */
typedef struct times {
    double ilp_median, ilp_max, total_median;
} times;

typedef struct bench {
    int given;
    cli_state *state;
    const char *const *param_args;
    int n_param_args;
    int per_model;
    times tm[BENCH_MAX_SEEDS]; /* each seed's */
} bench;

/* Each output segment given the truth label that covers most of its area: what a perfect
   labeling of this segmentation would score (Eq. 9). */
static double best_label_bound(int32_t n_faces, const double *areas, const int32_t *truth,
                               const int32_t *face_segment, int32_t n_segments, int32_t n_global,
                               double *scratch)
{
    size_t cells = (size_t)n_segments * (size_t)(n_global + 1);
    for (size_t c = 0; c < cells; c++)
        scratch[c] = 0;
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

/* A model's mesh, its true per-face labels (global label ids, -1 where none) and face areas,
   and its human segmentation with the most segments (for --given); owned by the caller. */
typedef struct truth_set {
    tseg_mesh mesh;
    int32_t n_faces;
    int32_t *truth;    /* [n_faces] */
    double *areas;     /* [n_faces] */
    int32_t n_global;  /* labels in the model's own labeled segments (own.n_labels) */
    int64_t finest_id; /* 0 when the model has no human segmentation */
    int32_t finest_n_segments;
} truth_set;

static void free_truth(truth_set *t)
{
    tseg_free(t->truth);
    tseg_free(t->areas);
    tseg_mesh_free(&t->mesh);
}

static tseg_status load_truth(tseg_store *store, int64_t shape_id, truth_set *t, tseg_error *err)
{
    tseg_segmentation_info *segms = NULL;
    int32_t n_segms = 0, *truth_seg = NULL;
    tseg_segment_set own;
    memset(&own, 0, sizeof own);
    tseg_status status = tseg_store_list_segmentations(store, shape_id, &segms, &n_segms, err);
    if (status == TSEG_OK) status = tseg_store_load_mesh(store, shape_id, &t->mesh, err);
    if (status != TSEG_OK) goto done;
    const tseg_segmentation_info *labeled = NULL, *finest = NULL;
    for (int32_t s = 0; s < n_segms; s++) {
        if (segms[s].kind == TSEG_SEGMENTATION_LABELS && !labeled) labeled = &segms[s];
        if (segms[s].kind == TSEG_SEGMENTATION_HUMAN &&
            (!finest || segms[s].n_segments > finest->n_segments))
            finest = &segms[s];
    }
    if (!labeled) {
        status = tseg_error_set(err, TSEG_NOTFOUND, "no labeled segmentation");
        goto done;
    }
    if (finest) {
        t->finest_id = finest->id;
        t->finest_n_segments = finest->n_segments;
    }
    /* Ground truth: per-face global label ids. */
    status = tseg_store_load_face_segments(store, labeled->id, &truth_seg, &t->n_faces, err);
    if (status == TSEG_OK)
        status = tseg_store_load_segments(store, &shape_id, 1, 1u << TSEG_SEGMENTATION_LABELS, &own,
                                          err);
    if (status != TSEG_OK) goto done;
    if (t->n_faces != t->mesh.n_faces) {
        status = tseg_error_set(err, TSEG_DB, "labels cover %d faces, the mesh has %d",
                                (int)t->n_faces, (int)t->mesh.n_faces);
        goto done;
    }
    t->truth = tseg_malloc_array((size_t)t->n_faces, sizeof(int32_t));
    t->areas = tseg_malloc_array((size_t)t->n_faces, sizeof(double));
    if (!t->truth || !t->areas) {
        status = tseg_error_set(err, TSEG_NOMEM, "out of memory");
        goto done;
    }
    for (int32_t f = 0; f < t->n_faces; f++) {
        t->truth[f] = -1;
        for (int64_t c = 0; c < own.n; c++)
            if (own.segmentation_ids[c] == labeled->id && own.segment_index[c] == truth_seg[f]) {
                t->truth[f] = own.label_ids[c];
                break;
            }
    }
    t->n_global = own.n_labels;
    tseg_mesh_face_areas(&t->mesh, t->areas);
done:
    tseg_segment_set_free(&own);
    tseg_free(truth_seg);
    tseg_free(segms);
    return status;
}

/* The transfer and labeling of one model with itself left out (the command's calls into the
   transfer): a transferred segmentation, or with --given the model's finest human one. */
static tseg_status transfer_model(const bench *b, transfer_worker *worker, uint64_t seed,
                                  int64_t shape_id, const truth_set *t, tseg_transfer *tx,
                                  tseg_error *err)
{
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, seed);
    tseg_transfer_params_for_labeling(&params);
    for (int p = 0; p < b->n_param_args; p++)
        transfer_cli_set_param(&params, b->param_args[p], NULL);
    if (worker->single_threaded) params.threads = 1;
    if (tseg_transfer_init(tx, &t->mesh, &params, err) != TSEG_OK)
        return err->status ? err->status : TSEG_INVAL;
    if (!b->given) {
        if (transfer_cli_run(tx, worker->store, worker->index, shape_id, 1, NULL, err) != TSEG_OK)
            return err->status ? err->status : TSEG_INVAL;
        return TSEG_OK;
    }
    if (!t->finest_id) return tseg_error_set(err, TSEG_NOTFOUND, "--given: no human segmentation");
    int32_t *given = NULL, nf = 0;
    tseg_status status = TSEG_OK;
    if (tseg_store_load_face_segments(worker->store, t->finest_id, &given, &nf, err) != TSEG_OK ||
        tseg_transfer_prepare(tx, NULL, err) != TSEG_OK ||
        transfer_cli_retrieve(tx, worker->store, worker->index, shape_id, NULL, err) != TSEG_OK ||
        tseg_transfer_set_segmentation(tx, given, t->finest_n_segments, NULL, err) != TSEG_OK ||
        tseg_transfer_label(tx, NULL, err) != TSEG_OK)
        status = err->status ? err->status : TSEG_INVAL;
    tseg_free(given);
    return status;
}

/* Eq. 9 of the labeling and of its best-label bound, and what the transfer retrieved (of the
   stored shapes, models->list, the retrieved ones of the model's category). */
static tseg_status record_run(const bench_models *models, const transfer_cli_model *model,
                              const truth_set *t, const tseg_transfer *tx, model_run *r,
                              double *out_accuracy, tseg_error *err)
{
    int32_t *predicted = tseg_malloc_array((size_t)t->n_faces, sizeof(int32_t));
    if (!predicted) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    for (int32_t f = 0; f < t->n_faces; f++)
        predicted[f] = tx->label_global[tx->face_label[f]];
    *out_accuracy = tseg_eval_label_accuracy(t->n_faces, t->areas, t->truth, predicted);
    tseg_free(predicted);
    int32_t n_global = t->n_global;
    for (int32_t f = 0; f < t->n_faces; f++)
        if (t->truth[f] + 1 > n_global) n_global = t->truth[f] + 1;
    for (int32_t a = 0; a < tx->n_labels; a++)
        if (tx->label_global[a] + 1 > n_global) n_global = tx->label_global[a] + 1;
    double *scratch =
        tseg_malloc_array((size_t)tx->n_segments * (size_t)(n_global + 1), sizeof(double));
    if (!scratch) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    r->bound = best_label_bound(t->n_faces, t->areas, t->truth, tx->face_segment, tx->n_segments,
                                n_global, scratch);
    tseg_free(scratch);
    const tseg_shape_list *shapes = &models->list;
    r->same_category = 0;
    r->n_retrieved = tx->n_retrieved;
    for (int32_t q = 0; q < tx->n_retrieved && model->category; q++)
        for (int64_t k = 0; k < shapes->n; k++)
            if (shapes->shapes[k].id == tx->retrieval.shapes[q].id && shapes->shapes[k].category &&
                !strcmp(shapes->shapes[k].category, model->category))
                r->same_category++;
    r->n_faces = t->n_faces;
    r->n_segments = tx->n_segments;
    r->n_labels = tx->n_labels;
    r->label_seconds = tx->stage_seconds[TSEG_STAGE_LABEL];
    r->ilp_seconds = tx->label_ilp_seconds;
    r->total_seconds = 0;
    for (int s = 0; s < TSEG_STAGE_COUNT; s++)
        r->total_seconds += tx->stage_seconds[s];
    return TSEG_OK;
}

/* The runner's callback: label model i and score it by Eq. 9. */
static tseg_status run_model(void *user, const bench_model_job *job, double *out_accuracy,
                             tseg_error *err)
{
    const bench *b = user;
    const transfer_cli_model *model = job->model;
    model_run *r = job->run;
    truth_set t = {0};
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    tseg_status status = load_truth(job->worker->store, model->shape_id, &t, err);
    if (status == TSEG_OK)
        status = transfer_model(b, job->worker, job->seed, model->shape_id, &t, &tx, err);
    if (status == TSEG_OK) status = record_run(job->models, model, &t, &tx, r, out_accuracy, err);
    if (status == TSEG_OK && b->state->verbose) {
        char line[256];
        snprintf(line, sizeof line, "model %s: %d segments, recognition %.3f, ILP %.3f s",
                 model->name, (int)r->n_segments, *out_accuracy, r->ilp_seconds);
        cli_log(b->state, TSEG_LOG_INFO, line);
    }
    tseg_transfer_free(&tx);
    free_truth(&t);
    return status;
}

typedef struct extra_opts {
    int given;
    const char *seeds_text; /* --seeds or NULL */
} extra_opts;

/* bench label's own options: --given, --seeds LIST. */
static int parse_extra(void *user, int argc, char **argv, int *i)
{
    extra_opts *x = user;
    int seeds = bench_parse_seeds_option("bench label", argc, argv, i, &x->seeds_text);
    if (seeds != 0) return seeds;
    if (strcmp(argv[*i], "--given")) return 0;
    x->given = 1;
    return 1;
}

static tseg_status time_summary(const tseg_eval_loo *loo, const model_run *runs, times *out)
{
    int32_t n = tseg_eval_loo_n_models(loo), m = 0;
    double *t = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
    if (!t) return TSEG_NOMEM;
    out->ilp_max = 0;
    for (int32_t r = 0; r < n; r++) {
        if (!tseg_eval_loo_ok(loo, r)) continue;
        t[m++] = runs[r].ilp_seconds;
        if (runs[r].ilp_seconds > out->ilp_max) out->ilp_max = runs[r].ilp_seconds;
    }
    out->ilp_median = transfer_cli_median(t, m);
    m = 0;
    for (int32_t r = 0; r < n; r++)
        if (tseg_eval_loo_ok(loo, r)) t[m++] = runs[r].total_seconds;
    out->total_median = transfer_cli_median(t, m);
    tseg_free(t);
    return TSEG_OK;
}

static const char *const accuracy_name[1] = {"accuracy"};

/* A model's fields in "per_model" (bench_seeded's json_model). */
static void json_model(cli_json *json, const tseg_eval_loo *loo, int32_t i, const void *run)
{
    const model_run *mr = run;
    cli_json_number(json, "accuracy", tseg_eval_loo_values(loo, i)[0]);
    cli_json_number(json, "bound", mr->bound);
    cli_json_int(json, "retrieved", mr->n_retrieved);
    cli_json_int(json, "same_category_retrieved", mr->same_category);
    cli_json_int(json, "segments", mr->n_segments);
    cli_json_int(json, "labels", mr->n_labels);
    cli_json_number(json, "label_stage_seconds", mr->label_seconds);
    cli_json_number(json, "label_ilp_seconds", mr->ilp_seconds);
}

static const char *algorithm_name(int given)
{
    return given ? "transeg-label (given human segmentation)"
                 : "transeg-label (transferred segmentation)";
}

/* One seed's fields of its JSON object (bench_seeded's json_run). */
static void json_run(void *user, cli_json *jp, int s, long seed, const tseg_eval_loo *loo,
                     double seconds)
{
    const bench *b = user;
    const times *tm = &b->tm[s];
    double overall;
    tseg_eval_agg_overall(tseg_eval_loo_agg(loo), &overall);
    cli_json_string(jp, "algorithm", algorithm_name(b->given));
    cli_json_int(jp, "seed", seed);
    bench_json_values(jp, "overall", 1, accuracy_name, &overall);
    bench_folds_json(jp, loo, 1, accuracy_name);
    bench_json_categories(jp, tseg_eval_loo_agg(loo), 1, accuracy_name, NULL, 0);
    cli_json_int(jp, "models", tseg_eval_loo_n_ok(loo));
    cli_json_int(jp, "failed", tseg_eval_loo_n_failed(loo));
    cli_json_number(jp, "seconds", seconds);
    cli_json_begin_object(jp, "label_ilp_seconds");
    cli_json_number(jp, "median", tm->ilp_median);
    cli_json_number(jp, "max", tm->ilp_max);
    cli_json_end_object(jp);
    cli_json_number(jp, "median_seconds_per_mesh", tm->total_median);
}

static void print_text(const tseg_eval_loo *loo, const model_run *runs, double seconds,
                       const times *tm, int per_model)
{
    if (per_model) {
        for (int32_t r = 0; r < tseg_eval_loo_n_models(loo); r++) {
            if (!tseg_eval_loo_ok(loo, r)) continue;
            const char *category = tseg_eval_loo_category(loo, r);
            printf("%-12s %-12s %6.1f%%  %2d segments  ILP %.3f s (stage %.3f s)\n",
                   tseg_eval_loo_name(loo, r), category ? category : "-",
                   100 * tseg_eval_loo_values(loo, r)[0], (int)runs[r].n_segments,
                   runs[r].ilp_seconds, runs[r].label_seconds);
        }
        printf("\n");
    }
    const tseg_eval_agg *agg = tseg_eval_loo_agg(loo);
    printf("%-12s %6s %12s\n", "category", "models", "recognition");
    for (int32_t k = 0; k < tseg_eval_agg_n_categories(agg); k++) {
        const char *name;
        double mean;
        int32_t nm;
        tseg_eval_agg_category(agg, k, &name, &mean, &nm);
        printf("%-12s %6d %11.1f%%\n", name, (int)nm, 100 * mean);
    }
    double overall;
    tseg_eval_agg_overall(agg, &overall);
    int n_ok = (int)tseg_eval_loo_n_ok(loo), n_failed = (int)tseg_eval_loo_n_failed(loo);
    printf("%-12s %6d %11.1f%%\n", "overall", n_ok, 100 * overall);
    bench_folds_text(loo, 0, "recognition rate");
    printf("(%d models, %d failed, %.1f s; labeling ILP median %.3f s, max %.3f s; "
           "median %.2f s per mesh)\n",
           n_ok, n_failed, seconds, tm->ilp_median, tm->ilp_max, tm->total_median);
}

/* bench_seeded's summarize and print_text. */
static tseg_status summarize(void *user, int s, const tseg_eval_loo *loo, const void *runs)
{
    bench *b = user;
    return time_summary(loo, runs, &b->tm[s]);
}

static void print_seed_text(void *user, int s, const tseg_eval_loo *loo, const void *runs,
                            double seconds)
{
    const bench *b = user;
    print_text(loo, runs, seconds, &b->tm[s], b->per_model);
}

int tseg_cli_bench_label(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    extra_opts extra = {0, NULL};
    transfer_cli_opts o;
    int urc = transfer_cli_parse_opts("bench label", TRANSFER_CLI_BENCH, argc, argv, &state, &o,
                                      parse_extra, &extra, usage);
    if (urc != 0) return urc;
    bench_seeds seeds = {{o.seed}, 1};
    if (extra.seeds_text && bench_parse_seeds("bench label", extra.seeds_text, &seeds) != 0)
        return TSEG_EXIT_USAGE;
    bench b = {extra.given, &state, o.params, o.n_params, o.per_model, {{0, 0, 0}}};
    bench_seeded cmd = {.command = "bench label",
                        .kind = TSEG_SEGMENTATION_LABELS,
                        .run_size = sizeof(model_run),
                        .n_values = 1,
                        .run_model = run_model,
                        .summarize = summarize,
                        .print_text = print_seed_text,
                        .json_run = json_run,
                        .json_model = json_model,
                        .algorithm = algorithm_name(extra.given),
                        .names = accuracy_name,
                        .user = &b};
    return bench_seeded_run(&cmd, &o, &seeds, extra.seeds_text != NULL, &state);
}
