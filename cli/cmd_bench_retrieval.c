/*
 * cmd_bench_retrieval.c - `transeg bench retrieval DB`: leave-one-out shape retrieval.
 *
 * Every stored shape with a category queries the database with its own stored signature,
 * itself excluded; the ranked categories give nearest neighbour, precision at 10, first tier
 * and second tier (Shilane et al., "The Princeton Shape Benchmark", SMI 2004). Figures are
 * averaged per category and the overall figure is the mean of the category means (the
 * benchmark's aggregation, METRICS.md).
 *
 * Per-query scores: tseg_eval_retrieval (a query's class size C counts the query; the list
 * is deep enough, 2(C-1) results, for exact tiers). The queries run in order through the
 * leave-one-out runner (eval/loo.c), which aggregates per category, then over categories (NaN
 * skipped).
 */
#include "bench_int.h"
#include "tseg_index.h"

#include <stdlib.h>
#include <string.h>

#define N_METRICS 4
static const char *const metric_names[N_METRICS] = {"nn", "p_at_10", "first_tier", "second_tier"};

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg bench retrieval DB [--json]\n\n"
                 "Leave-one-out retrieval over the database's shapes with their stored\n"
                 "signatures: nearest neighbour, precision@10, first and second tier, per\n"
                 "category and overall (mean of the category means).\n");
}

static int same(const char *a, const char *b)
{
    return a && b && !strcmp(a, b);
}

/* The stored signatures, their categories and the scratch of one query. */
typedef struct retrieval {
    tseg_nn_index *index;
    int64_t n_sigs;
    int32_t dims;
    int64_t *sig_ids;         /* [n_sigs] ascending */
    double *sigs;             /* [n_sigs*dims] */
    const char **category_of; /* [n_sigs], NULL for shapes without one */
    int32_t *class_size;      /* [n_sigs] shapes of the row's category, itself included */
    int64_t *query_rows;      /* [n_queries] the rows with a category, in id order */
    int64_t depth;            /* results per query */
    int64_t *ranked_ids;      /* [depth] */
    double *dists;            /* [depth] */
    const char **ranked;      /* [depth] categories of the results */
} retrieval;

/* Row of a shape id (rows are ordered by id), -1 when it has none. */
static int64_t row_of(const retrieval *rt, int64_t id)
{
    int64_t lo = 0, hi = rt->n_sigs - 1;
    while (lo <= hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (rt->sig_ids[mid] == id) return mid;
        if (rt->sig_ids[mid] < id)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* The runner's callback: query i's scores (leave-one-out: the query itself is excluded). */
static tseg_status run_query(void *user, void *worker, int32_t i, double *out_scores,
                             tseg_error *err)
{
    (void)worker;
    retrieval *rt = user;
    int64_t q = rt->query_rows[i];
    int32_t n = 0;
    if (tseg_nn_index_query(rt->index, rt->sigs + q * rt->dims, (int32_t)rt->depth, rt->sig_ids[q],
                            rt->ranked_ids, rt->dists, &n, err) != TSEG_OK)
        return err->status ? err->status : TSEG_INVAL;
    for (int32_t r = 0; r < n; r++) {
        int64_t row = row_of(rt, rt->ranked_ids[r]);
        rt->ranked[r] = row >= 0 ? rt->category_of[row] : NULL;
    }
    if (tseg_eval_retrieval(rt->category_of[q], rt->ranked, n, rt->class_size[q], out_scores) !=
        TSEG_OK)
        return tseg_error_set(err, TSEG_INVAL, "bad retrieval counts");
    return TSEG_OK;
}

/* Categories and class sizes of the signature rows, the queries, and the ranking depth that
   makes the second tier exact; the queries are added to loo by shape name. */
static tseg_status prepare_queries(retrieval *rt, const tseg_shape_list *list, tseg_eval_loo *loo)
{
    rt->category_of = tseg_calloc((size_t)rt->n_sigs, sizeof *rt->category_of);
    rt->class_size = tseg_calloc((size_t)rt->n_sigs, sizeof *rt->class_size);
    rt->query_rows = tseg_calloc((size_t)rt->n_sigs, sizeof *rt->query_rows);
    if (!rt->category_of || !rt->class_size || !rt->query_rows) return TSEG_NOMEM;
    /* Both lists are ordered by shape id. */
    for (int64_t i = 0, j = 0; i < rt->n_sigs; i++) {
        while (j < list->n && list->shapes[j].id < rt->sig_ids[i])
            j++;
        if (j < list->n && list->shapes[j].id == rt->sig_ids[i] && list->shapes[j].category &&
            list->shapes[j].category[0]) {
            rt->category_of[i] = list->shapes[j].category;
            int32_t index = 0;
            if (tseg_eval_loo_add(loo, list->shapes[j].name, rt->category_of[i], &index) != TSEG_OK)
                return TSEG_NOMEM;
            rt->query_rows[index] = i;
        }
    }
    int32_t max_class = 0;
    for (int64_t i = 0; i < rt->n_sigs; i++) {
        if (!rt->category_of[i]) continue;
        for (int64_t j = 0; j < rt->n_sigs; j++)
            rt->class_size[i] += same(rt->category_of[i], rt->category_of[j]);
        if (rt->class_size[i] > max_class) max_class = rt->class_size[i];
    }
    rt->depth = 2 * (int64_t)(max_class - 1);
    if (rt->depth < 10) rt->depth = 10;
    if (rt->depth > rt->n_sigs - 1) rt->depth = rt->n_sigs - 1;
    rt->ranked_ids = tseg_calloc((size_t)rt->depth, sizeof *rt->ranked_ids);
    rt->dists = tseg_calloc((size_t)rt->depth, sizeof *rt->dists);
    rt->ranked = tseg_calloc((size_t)rt->depth, sizeof *rt->ranked);
    if (!rt->ranked_ids || !rt->dists || !rt->ranked) return TSEG_NOMEM;
    return TSEG_OK;
}

static void free_retrieval(retrieval *rt)
{
    tseg_free(rt->category_of);
    tseg_free(rt->class_size);
    tseg_free(rt->query_rows);
    tseg_free(rt->ranked_ids);
    tseg_free(rt->dists);
    tseg_free(rt->ranked);
    tseg_free(rt->sig_ids);
    tseg_free(rt->sigs);
    tseg_nn_index_destroy(rt->index);
}

static void print_results(const tseg_eval_loo *loo, const char *db_path, int64_t n_sigs,
                          double seconds, int json_out)
{
    const tseg_eval_agg *agg = tseg_eval_loo_agg(loo);
    double overall[N_METRICS];
    tseg_eval_agg_overall(agg, overall);
    int32_t n_queries = tseg_eval_loo_n_ok(loo);
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "database", db_path);
        cli_json_int(&json, "shapes", n_sigs);
        cli_json_int(&json, "queries", n_queries);
        cli_json_number(&json, "seconds", seconds);
        bench_json_values(&json, "overall", N_METRICS, metric_names, overall);
        bench_json_categories(&json, agg, N_METRICS, metric_names, NULL, 1);
        cli_json_end_object(&json);
        cli_json_finish(&json);
        return;
    }
    printf("leave-one-out retrieval over %lld shapes (%d queries), %.2f s\n\n", (long long)n_sigs,
           n_queries, seconds);
    printf("%-14s %6s %6s %7s %10s %11s\n", "category", "models", "nn", "p@10", "first_tier",
           "second_tier");
    for (int32_t c = 0; c < tseg_eval_agg_n_categories(agg); c++) {
        const char *name = NULL;
        double v[N_METRICS];
        int32_t n_models = 0;
        tseg_eval_agg_category(agg, c, &name, v, &n_models);
        printf("%-14s %6d %6.3f %7.3f %10.3f %11.3f\n", name, n_models, v[0], v[1], v[2], v[3]);
    }
    printf("%-14s %6d %6.3f %7.3f %10.3f %11.3f\n", "overall", n_queries, overall[0], overall[1],
           overall[2], overall[3]);
}

int tseg_cli_bench_retrieval(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    const char *db_path = NULL;
    int json_out = 0;
    int urc = cli_parse_db_args("bench retrieval", argc, argv, &state, &db_path, &json_out, usage);
    if (urc != 0) return urc;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_reporter rep = cli_reporter(&state);
    tseg_store *store = NULL;
    tseg_shape_list list = {0, NULL};
    retrieval rt;
    memset(&rt, 0, sizeof rt);
    tseg_eval_loo *loo = NULL;
    if (tseg_store_open(db_path, TSEG_STORE_READONLY, &store, &err) != TSEG_OK ||
        tseg_store_list_shapes(store, &list, &err) != TSEG_OK ||
        tseg_store_load_signatures(store, &rt.sig_ids, &rt.sigs, &rt.n_sigs, &rt.dims, &err) !=
            TSEG_OK ||
        tseg_nn_index_open(store, &rep, &rt.index, &err) != TSEG_OK)
        goto fail;
    if (rt.n_sigs < 2) {
        tseg_error_set(&err, TSEG_INVAL, "%s holds %lld shapes; leave-one-out needs 2", db_path,
                       (long long)rt.n_sigs);
        goto fail;
    }
    if (tseg_eval_loo_create(N_METRICS, &loo) != TSEG_OK ||
        prepare_queries(&rt, &list, loo) != TSEG_OK) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    tseg_eval_loo_params params;
    tseg_eval_loo_params_init(&params);
    params.reporter = &rep;
    params.stage = "retrieval";
    double t0 = tseg_time_now();
    if (tseg_eval_loo_run(loo, &params, run_query, &rt, &err) != TSEG_OK) goto fail;
    cli_progress_done(&state);
    double seconds = tseg_time_now() - t0;
    if (tseg_eval_loo_n_failed(loo) > 0) {
        /* a query fails only when the index does: no figure without every query */
        for (int32_t i = 0; i < tseg_eval_loo_n_models(loo); i++)
            if (!tseg_eval_loo_ok(loo, i)) {
                tseg_error_set(&err, TSEG_DB, "%s", tseg_eval_loo_message(loo, i));
                break;
            }
        goto fail;
    }
    print_results(loo, db_path, rt.n_sigs, seconds, json_out);
    rc = TSEG_EXIT_OK;
    goto done;
fail:
    bench_report_error(&state, "bench retrieval", &err);
done:
    tseg_eval_loo_destroy(loo);
    free_retrieval(&rt);
    tseg_shape_list_free(&list);
    tseg_store_close(store);
    return rc;
}
