/*
 * cmd_eval.c - `transeg eval`: the segmentation benchmark's metrics for one pair, or for a
 * whole benchmark collection.
 *
 *   transeg eval MESH SEG_A SEG_B [--json]
 *   transeg eval --benchmark ARCHIVE_OR_DIR --algorithm DIR|none|every|human [--json] ...
 *
 * Benchmark mode reads the collection in one pass (tseg_layout_read; the PSB archive's xz
 * stream is decoded once). Each model the layout delivers is queued to worker threads, which
 * parse the mesh and the .seg files and compute the model's mean scores (tseg_eval_model);
 * the main thread then aggregates per category and over categories in delivery order, so the
 * result does not depend on the number of threads.
 *
 * References: Chen et al. 2009, Sec. 3.4 (metrics) and 3.5 (protocol and averaging).
 */
#include "bench_int.h"
#include "model_pool.h"
#include "tseg_mesh.h"
#include "tseg_source.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg eval MESH SEG_A SEG_B [--json]\n"
            "       transeg eval --benchmark ARCHIVE_OR_DIR --algorithm DIR|none|every|human\n"
            "                    [--json] [--per-model] [--threads N] [--layout KIND] [-q|-v]\n"
            "\n"
            "The Princeton Segmentation Benchmark's metrics (lower is better): cut discrepancy\n"
            "(cd), Hamming distance (hd) with missing and false-alarm rates (rm, rf), 1 - Rand\n"
            "Index (ri), global/local consistency error by face count (gce, lce) and with area\n"
            "ratios (gcea, lcea).\n"
            "\n"
            "Pair mode scores SEG_A (evaluated) against SEG_B (reference) on MESH; .seg files\n"
            "hold one segment id per face, in the mesh's face order.\n"
            "\n"
            "Benchmark mode scores a segmentation of every model against each human\n"
            "segmentation of that model, averages per model, per category, then over the\n"
            "categories. --algorithm DIR reads DIR/<id>.seg; none = one segment per mesh;\n"
            "every = one face per segment; human = each human segmentation against the other\n"
            "humans of its model. A model whose DIR/<id>.seg is missing or malformed is\n"
            "reported, counted and left out of the means (exit status 3).\n"
            "\n"
            "options:\n"
            "  --json         results as JSON on stdout\n"
            "  --per-model    also list every model's scores\n"
            "  --threads N    worker threads for the metrics (default 2)\n"
            "  --layout KIND  auto (default), psb, labeled or manifest\n"
            "  -q, -v         less / more on stderr\n");
}

/* ---------------------------------------------------------------- shared helpers */

static void print_header(void)
{
    printf("%-16s %6s", "category", "models");
    for (int k = 0; k < TSEG_EVAL_N_METRICS; k++)
        printf(" %8s", tseg_eval_metric_name(k));
    printf("\n");
}

static void print_row(const char *name, long n_models, const double *v)
{
    printf("%-16s %6ld", name, n_models);
    for (int k = 0; k < TSEG_EVAL_N_METRICS; k++) {
        if (isnan(v[k]))
            printf(" %8s", "-");
        else
            printf(" %8.4f", v[k]);
    }
    printf("\n");
}

/* ---------------------------------------------------------------- pair mode */

static int run_pair(const char *mesh_path, const char *a_path, const char *b_path, int json_out)
{
    int status = TSEG_EXIT_FAIL;
    tseg_mesh mesh = {0};
    int32_t *a = NULL, *b = NULL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.triangulate = 0; /* segmentations are compared face by face of the file */
    tseg_status rc = tseg_mesh_load_file(mesh_path, &lp, &mesh, &err);
    if (rc == TSEG_OK) rc = model_pool_read_seg_file(a_path, mesh.n_faces, &a, &err);
    if (rc == TSEG_OK) rc = model_pool_read_seg_file(b_path, mesh.n_faces, &b, &err);
    tseg_eval_scores sc;
    if (rc == TSEG_OK) rc = tseg_eval_pair(&mesh, a, b, &sc, &err);
    if (rc != TSEG_OK) {
        cli_errorf("eval: %s", err.msg);
        goto done;
    }
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        for (int k = 0; k < TSEG_EVAL_N_METRICS; k++)
            cli_json_number(&json, tseg_eval_metric_name(k), sc.v[k]);
        cli_json_int(&json, "faces", mesh.n_faces);
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        for (int k = 0; k < TSEG_EVAL_N_METRICS; k++) {
            if (isnan(sc.v[k]))
                printf("%-5s undefined\n", tseg_eval_metric_name(k));
            else
                printf("%-5s %.6f\n", tseg_eval_metric_name(k), sc.v[k]);
        }
    }
    status = TSEG_EXIT_OK;
done:
    tseg_free(a);
    tseg_free(b);
    tseg_mesh_free(&mesh);
    return status;
}

/* ---------------------------------------------------------------- benchmark mode */

typedef enum algo_kind { ALGO_DIR, ALGO_NONE, ALGO_EVERY, ALGO_HUMAN } algo_kind;

/* What a model's outcome holds besides its scores (kept by the leave-one-out runner). */
typedef struct model_extra {
    int32_t n_faces;
    int32_t n_humans;
    int32_t n_pairs;
    int missing_algo; /* the algorithm's .seg was missing or malformed */
} model_extra;

typedef struct bench {
    algo_kind algo;
    const char *algo_dir;
    pthread_mutex_t lock;
    tseg_eval_loo *loo; /* names, categories, scores or failures; grown and set under lock */
    tseg_vec extras;    /* model_extra, indexed by seq (the index in loo); grown under lock */
    cli_state *cli;
    const tseg_reporter *rep;
    model_pool *pool;
} bench;

/* The algorithm's segmentation of the model in *out_evaluated [n_faces] (NULL for the human
   score); *out_missing = 1 when DIR/<name>.seg is missing or malformed. */
static tseg_status algorithm_segmentation(const bench *bm, const tseg_model *model, int32_t n_faces,
                                          int32_t **out_evaluated, int *out_missing,
                                          tseg_error *err)
{
    *out_evaluated = NULL;
    if (bm->algo == ALGO_HUMAN) return TSEG_OK;
    if (bm->algo == ALGO_DIR) {
        size_t len = strlen(bm->algo_dir) + strlen(model->name) + 8;
        char *path = tseg_malloc(len);
        if (!path) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
        snprintf(path, len, "%s/%s.seg", bm->algo_dir, model->name);
        tseg_status rc = model_pool_read_seg_file(path, n_faces, out_evaluated, err);
        tseg_free(path);
        *out_missing = rc != TSEG_OK;
        return rc;
    }
    *out_evaluated = tseg_malloc_array((size_t)n_faces, sizeof **out_evaluated);
    if (!*out_evaluated) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    if (bm->algo == ALGO_NONE)
        tseg_eval_fill_none(n_faces, *out_evaluated);
    else
        tseg_eval_fill_every(n_faces, *out_evaluated);
    return TSEG_OK;
}

/* Parse and score one model (runs on a worker thread). */
static tseg_status evaluate_model(const bench *bm, tseg_model *model, model_extra *extra,
                                  tseg_eval_scores *out_scores, tseg_error *err)
{
    tseg_mesh mesh = {0};
    tseg_eval_mesh *em = NULL;
    int32_t **humans = NULL, *evaluated = NULL;
    int32_t n_humans = 0;
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.triangulate = 0; /* segmentations are compared face by face of the file */
    tseg_status rc = tseg_mesh_load_memory(model->mesh.name, model->mesh.data, model->mesh.size,
                                           &lp, &mesh, err);
    if (rc != TSEG_OK) goto done;
    extra->n_faces = mesh.n_faces;
    rc = tseg_eval_mesh_create(&mesh, &em, err);
    if (rc != TSEG_OK) goto done;
    humans = tseg_calloc((size_t)(model->n_segs ? model->n_segs : 1), sizeof *humans);
    if (!humans) {
        rc = tseg_error_set(err, TSEG_NOMEM, "out of memory");
        goto done;
    }
    for (int32_t i = 0; i < model->n_segs; i++) {
        int32_t n = 0;
        rc = tseg_seg_parse(model->segs[i].name, (const char *)model->segs[i].data,
                            model->segs[i].size, mesh.n_faces, &humans[n_humans], &n, err);
        if (rc != TSEG_OK) goto done;
        n_humans++;
    }
    extra->n_humans = n_humans;
    if (n_humans == 0) {
        rc = tseg_error_set(err, TSEG_NOTFOUND, "no human segmentation");
        goto done;
    }
    rc = algorithm_segmentation(bm, model, mesh.n_faces, &evaluated, &extra->missing_algo, err);
    if (rc != TSEG_OK) goto done;
    rc = tseg_eval_model(em, n_humans, (const int32_t *const *)humans, evaluated, out_scores,
                         &extra->n_pairs, err);
done:
    for (int32_t i = 0; i < n_humans; i++)
        tseg_free(humans[i]);
    tseg_free(humans);
    tseg_free(evaluated);
    tseg_eval_mesh_destroy(em);
    tseg_mesh_free(&mesh);
    return rc;
}

/* The pool's model function (worker thread): score the model, keep the outcome under seq. */
static void score_model(void *user, tseg_model *model, int32_t seq)
{
    bench *bm = user;
    model_extra extra;
    memset(&extra, 0, sizeof extra);
    tseg_eval_scores scores;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status rc = evaluate_model(bm, model, &extra, &scores, &err);
    pthread_mutex_lock(&bm->lock);
    TSEG_VEC_AT(&bm->extras, model_extra, (size_t)seq) = extra;
    if (rc == TSEG_OK)
        tseg_eval_loo_set(bm->loo, seq, scores.v);
    else
        tseg_eval_loo_fail(bm->loo, seq, err.msg[0] ? err.msg : tseg_status_str(rc));
    pthread_mutex_unlock(&bm->lock);
}

/* Layout callback (main thread): record the model's identity, queue it to the workers. */
static tseg_status on_model(void *user, tseg_model *model, tseg_error *err)
{
    bench *bm = user;
    model_extra extra;
    memset(&extra, 0, sizeof extra);
    int32_t seq = 0;
    pthread_mutex_lock(&bm->lock);
    tseg_status rc = tseg_eval_loo_add(bm->loo, model->name, model->category, &seq);
    if (rc == TSEG_OK) rc = tseg_vec_push(&bm->extras, &extra);
    pthread_mutex_unlock(&bm->lock);
    if (rc != TSEG_OK) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    model_pool_push(bm->pool, model, seq);
    return TSEG_OK;
}

/* Order categories as the benchmark's README lists them; unknown ones after, by name. */
static int category_rank(const char *name)
{
    for (int i = 0; i < TSEG_PSB_N_CATEGORIES; i++)
        if (name && !strcmp(name, tseg_psb_category_name(i))) return i;
    return TSEG_PSB_N_CATEGORIES;
}

/* order [n_categories]: agg's categories by benchmark rank, then name (insertion sort:
   stable, few categories). */
static void category_order(const tseg_eval_agg *agg, int32_t *order)
{
    int32_t n_cat = tseg_eval_agg_n_categories(agg);
    for (int32_t k = 0; k < n_cat; k++)
        order[k] = k;
    for (int32_t k = 1; k < n_cat; k++) {
        int32_t x = order[k], j = k;
        const char *xn;
        tseg_eval_agg_category(agg, x, &xn, NULL, NULL);
        while (j > 0) {
            const char *yn;
            tseg_eval_agg_category(agg, order[j - 1], &yn, NULL, NULL);
            int rx = category_rank(xn), ry = category_rank(yn);
            if (ry < rx || (ry == rx && strcmp(yn, xn) <= 0)) break;
            order[j] = order[j - 1];
            j--;
        }
        order[j] = x;
    }
}

/* The figures of a benchmark run, for the two output formats. */
typedef struct eval_report {
    const char *algorithm;
    const char *layout;
    const int32_t *order; /* categories in print order */
    long n_failed, n_missing;
    double seconds;
    int per_model, json_out;
} eval_report;

static void print_benchmark_json(const bench *bm, const eval_report *r)
{
    const tseg_eval_agg *agg = tseg_eval_loo_agg(bm->loo);
    double overall[TSEG_EVAL_N_METRICS];
    tseg_eval_agg_overall(agg, overall);
    cli_json json;
    cli_json_init(&json, stdout);
    cli_json_begin_object(&json, NULL);
    cli_json_string(&json, "algorithm", r->algorithm);
    cli_json_string(&json, "layout", r->layout);
    bench_json_values(&json, "overall", TSEG_EVAL_N_METRICS, NULL, overall);
    bench_json_categories(&json, agg, TSEG_EVAL_N_METRICS, NULL, r->order, 0);
    cli_json_int(&json, "models", tseg_eval_agg_n_models(agg));
    cli_json_int(&json, "failed", r->n_failed);
    cli_json_int(&json, "missing_algorithm", r->n_missing);
    cli_json_number(&json, "seconds", r->seconds);
    if (r->per_model) {
        cli_json_begin_array(&json, "per_model");
        for (int32_t i = 0; i < tseg_eval_loo_n_models(bm->loo); i++) {
            const model_extra *x = &TSEG_VEC_AT(&bm->extras, model_extra, (size_t)i);
            cli_json_begin_object(&json, NULL);
            cli_json_string(&json, "name", tseg_eval_loo_name(bm->loo, i));
            cli_json_string(&json, "category", tseg_eval_loo_category(bm->loo, i));
            cli_json_int(&json, "faces", x->n_faces);
            cli_json_int(&json, "humans", x->n_humans);
            if (tseg_eval_loo_ok(bm->loo, i)) {
                const double *v = tseg_eval_loo_values(bm->loo, i);
                for (int m = 0; m < TSEG_EVAL_N_METRICS; m++)
                    cli_json_number(&json, tseg_eval_metric_name(m), v[m]);
            } else {
                cli_json_string(&json, "error", tseg_eval_loo_message(bm->loo, i));
            }
            cli_json_end_object(&json);
        }
        cli_json_end_array(&json);
    }
    cli_json_end_object(&json);
    cli_json_finish(&json);
}

static void print_benchmark_text(const bench *bm, const eval_report *r)
{
    const tseg_eval_agg *agg = tseg_eval_loo_agg(bm->loo);
    if (r->per_model) {
        printf("%-16s %6s", "model", "humans");
        for (int k = 0; k < TSEG_EVAL_N_METRICS; k++)
            printf(" %8s", tseg_eval_metric_name(k));
        printf("\n");
        for (int32_t i = 0; i < tseg_eval_loo_n_models(bm->loo); i++)
            if (tseg_eval_loo_ok(bm->loo, i))
                print_row(tseg_eval_loo_name(bm->loo, i),
                          TSEG_VEC_AT(&bm->extras, model_extra, (size_t)i).n_humans,
                          tseg_eval_loo_values(bm->loo, i));
        printf("\n");
    }
    print_header();
    for (int32_t k = 0; k < tseg_eval_agg_n_categories(agg); k++) {
        const char *name;
        double means[TSEG_EVAL_N_METRICS];
        int32_t nm;
        tseg_eval_agg_category(agg, r->order[k], &name, means, &nm);
        print_row(name, nm, means);
    }
    double overall[TSEG_EVAL_N_METRICS];
    tseg_eval_agg_overall(agg, overall);
    long n_models = tseg_eval_agg_n_models(agg);
    print_row("overall", n_models, overall);
    printf("(%s, %ld models, %ld failed, %.1f s)\n", r->algorithm, n_models, r->n_failed,
           r->seconds);
}

/* Aggregate and print; returns the exit status. */
static int report_benchmark(bench *bm, eval_report *r, double t0)
{
    int32_t *order = NULL;
    if (tseg_eval_loo_finish(bm->loo, bm->rep) != TSEG_OK) {
        cli_errorf("eval: out of memory");
        return TSEG_EXIT_FAIL;
    }
    const tseg_eval_agg *agg = tseg_eval_loo_agg(bm->loo);
    int32_t n_cat = tseg_eval_agg_n_categories(agg);
    order = tseg_malloc_array((size_t)(n_cat > 0 ? n_cat : 1), sizeof *order);
    if (!order) {
        cli_errorf("eval: out of memory");
        return TSEG_EXIT_FAIL;
    }
    category_order(agg, order);
    r->order = order;
    r->n_failed = tseg_eval_loo_n_failed(bm->loo);
    r->n_missing = 0;
    for (size_t i = 0; i < bm->extras.size; i++)
        r->n_missing += !tseg_eval_loo_ok(bm->loo, (int32_t)i) &&
                        TSEG_VEC_AT(&bm->extras, model_extra, i).missing_algo;
    r->seconds = tseg_time_now() - t0;
    long n_models = tseg_eval_agg_n_models(agg);
    if (r->json_out)
        print_benchmark_json(bm, r);
    else
        print_benchmark_text(bm, r);
    if (!bm->cli->quiet)
        fprintf(stderr,
                "transeg: eval: %ld models scored, %ld failed (%ld without an algorithm "
                "segmentation), %.1f s\n",
                n_models, r->n_failed, r->n_missing, r->seconds);
    tseg_free(order);
    return n_models == 0 ? TSEG_EXIT_FAIL : r->n_failed ? TSEG_EXIT_PARTIAL : TSEG_EXIT_OK;
}

static int run_benchmark(const char *source, const char *algorithm, tseg_layout_kind kind,
                         int json_out, int per_model, long n_threads, cli_state *cli)
{
    int status = TSEG_EXIT_FAIL;
    double t0 = tseg_time_now();
    bench bm;
    memset(&bm, 0, sizeof bm);
    tseg_vec_init(&bm.extras, sizeof(model_extra));
    tseg_reporter rep = cli_reporter(cli);
    bm.cli = cli;
    bm.rep = &rep;
    if (!strcmp(algorithm, "none"))
        bm.algo = ALGO_NONE;
    else if (!strcmp(algorithm, "every"))
        bm.algo = ALGO_EVERY;
    else if (!strcmp(algorithm, "human"))
        bm.algo = ALGO_HUMAN;
    else {
        bm.algo = ALGO_DIR;
        bm.algo_dir = algorithm;
    }
    pthread_mutex_init(&bm.lock, NULL);
    tseg_error err;
    tseg_error_clear(&err);
    if (tseg_eval_loo_create(TSEG_EVAL_N_METRICS, &bm.loo) != TSEG_OK) {
        cli_errorf("eval: out of memory");
        goto cleanup;
    }
    if (model_pool_create(n_threads, score_model, &bm, cli, "evaluating models", &bm.pool, &err) !=
        TSEG_OK) {
        cli_errorf("eval: %s", err.msg);
        goto cleanup;
    }
    tseg_layout_summary summary;
    tseg_status rc = model_pool_read(bm.pool, "eval", source, kind, on_model, &bm, &summary);
    if (rc != TSEG_OK && bm.extras.size == 0) goto cleanup;
    eval_report report = {algorithm, tseg_layout_kind_name(summary.kind), NULL, 0, 0, 0, per_model,
                          json_out};
    status = report_benchmark(&bm, &report, t0);
    if (rc != TSEG_OK && status == TSEG_EXIT_OK) status = TSEG_EXIT_PARTIAL;

cleanup:
    model_pool_destroy(bm.pool);
    tseg_eval_loo_destroy(bm.loo);
    tseg_vec_free(&bm.extras);
    pthread_mutex_destroy(&bm.lock);
    return status;
}

/* ---------------------------------------------------------------- entry point */

int tseg_cli_eval(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state cli;
    cli_state_init(&cli);
    const char *benchmark = NULL, *algorithm = NULL, *positional[3] = {NULL, NULL, NULL};
    int n_positional = 0, json_out = 0, per_model = 0;
    long n_threads = 2;
    tseg_layout_kind kind = TSEG_LAYOUT_AUTO;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (cli_parse_output_flag(&cli, a, &json_out)) {
            continue;
        } else if (!strcmp(a, "--per-model")) {
            per_model = 1;
        } else if (!strcmp(a, "--benchmark") || !strcmp(a, "--algorithm") ||
                   !strcmp(a, "--threads") || !strcmp(a, "--layout")) {
            if (i + 1 >= argc) {
                cli_errorf("eval: %s needs a value", a);
                return TSEG_EXIT_USAGE;
            }
            const char *v = argv[++i];
            if (!strcmp(a, "--benchmark"))
                benchmark = v;
            else if (!strcmp(a, "--algorithm"))
                algorithm = v;
            else if (model_pool_parse_option("eval", a, v, &n_threads, &kind) != 1)
                return TSEG_EXIT_USAGE;
        } else if (a[0] == '-' && a[1] != 0) {
            cli_errorf("eval: unknown option '%s'", a);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else {
            if (n_positional == 3) {
                cli_errorf("eval: unexpected argument '%s'", a);
                return TSEG_EXIT_USAGE;
            }
            positional[n_positional++] = a;
        }
    }
    if (benchmark || algorithm) {
        if (!benchmark || !algorithm) {
            cli_errorf("eval: --benchmark and --algorithm go together");
            usage(stderr);
            return TSEG_EXIT_USAGE;
        }
        if (n_positional) {
            cli_errorf("eval: unexpected argument '%s' with --benchmark", positional[0]);
            return TSEG_EXIT_USAGE;
        }
        return run_benchmark(benchmark, algorithm, kind, json_out, per_model, n_threads, &cli);
    }
    if (n_positional != 3) {
        cli_errorf("eval: expected MESH SEG_A SEG_B, or --benchmark and --algorithm");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    return run_pair(positional[0], positional[1], positional[2], json_out);
}
