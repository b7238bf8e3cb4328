/*
 * cmd_query.c - `transeg query DB MESH`: the k stored shapes most like a mesh.
 *
 * The mesh is described exactly as ingest describes stored shapes (default describe
 * parameters), and its pose-oblivious signature is looked up in the database's FLANN index
 * (index/tseg_index.h). Method paper Sec. 3 "Shape query": the top 10 are the database
 * shapes whose segmentations are transferred. Many meshes at once run as a batch (batch.h):
 * the database is opened once, the meshes are described in parallel.
 */
#include "batch.h"
#include "cli_int.h"
#include "tseg_describe.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg query DB MESH... [options]\n\n"
                 "The k database shapes whose pose-oblivious signature is nearest to MESH's.\n"
                 "Each MESH may also be a folder (its mesh files, sorted; -r: and its\n"
                 "sub-folders') or @LIST (a text file of paths, one per line, # comments).\n\n"
                 "options:\n"
                 "  -k N            number of shapes (default 10)\n"
                 "  --exclude NAME  leave the stored shape NAME out (e.g. the query itself)\n"
                 "  -j, --jobs N    meshes in parallel on N threads (default 1; same results)\n"
                 "  -r, --recursive folders: also their sub-folders\n"
                 "  --json          results as JSON on stdout; several meshes: an array, one\n"
                 "                  entry per mesh\n"
                 "  -v, -q          more / less logging on stderr\n\n"
                 "Several meshes: each table follows a line naming its mesh; a mesh that fails\n"
                 "is reported and the rest go on. Exit 0 all done, 3 some failed, 1 none done.\n");
}

/* Shape info by id (the list is ordered by id). */
static const tseg_shape_info *find_info(const tseg_shape_list *list, int64_t id)
{
    int64_t lo = 0, hi = list->n - 1;
    while (lo <= hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (list->shapes[mid].id == id) return &list->shapes[mid];
        if (list->shapes[mid].id < id)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return NULL;
}

/* The command line of query. */
typedef struct query_opts {
    const char *db_path, *exclude;
    const char **inputs; /* the meshes, folders and @lists [n_inputs] (owned array) */
    int n_inputs;
    long k, jobs;
    int json_out, recursive;
} query_opts;

/* 0, or TSEG_EXIT_USAGE after the message. */
static int parse_args(int argc, char **argv, cli_state *state, query_opts *o)
{
    memset(o, 0, sizeof *o);
    o->k = 10;
    o->jobs = 1;
    o->inputs = tseg_calloc((size_t)argc, sizeof *o->inputs);
    if (!o->inputs) {
        cli_errorf("query: out of memory");
        return TSEG_EXIT_FAIL;
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (cli_parse_output_flag(state, a, &o->json_out)) {
            continue;
        } else if (!strcmp(a, "-r") || !strcmp(a, "--recursive")) {
            o->recursive = 1;
        } else if (!strcmp(a, "-j") || !strcmp(a, "--jobs")) {
            if (i + 1 >= argc) {
                cli_errorf("query: %s needs a value", a);
                return TSEG_EXIT_USAGE;
            }
            const char *v = argv[++i];
            if (cli_parse_long(v, &o->jobs) != 0 || o->jobs < 1 || o->jobs > 64) {
                cli_errorf("query: %s needs 1..64, not '%s'", a, v);
                return TSEG_EXIT_USAGE;
            }
        } else if (!strcmp(a, "-k") || !strcmp(a, "--exclude")) {
            if (i + 1 >= argc) {
                cli_errorf("query: %s needs a value", a);
                return TSEG_EXIT_USAGE;
            }
            const char *v = argv[++i];
            if (!strcmp(a, "--exclude")) {
                o->exclude = v;
            } else if (cli_parse_long(v, &o->k) != 0 || o->k < 1 || o->k > 100000) {
                cli_errorf("query: -k needs a positive integer, not '%s'", v);
                return TSEG_EXIT_USAGE;
            }
        } else if (a[0] == '-' && a[1]) {
            cli_errorf("query: unknown option '%s'", a);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else if (!o->db_path) {
            o->db_path = a;
        } else {
            o->inputs[o->n_inputs++] = a;
        }
    }
    if (!o->db_path || o->n_inputs == 0) {
        cli_errorf("query: need a database and a mesh");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    return 0;
}

/* What every mesh of a run shares. */
typedef struct query_run {
    const query_opts *opts;
    const tseg_shape_list *list;
    int64_t exclude_id;
    int in_batch;
} query_run;

/* The n results ids / dists [n] of mesh_path as a table or JSON. */
static void print_results(FILE *out, const query_run *run, const char *mesh_path,
                          const int64_t *ids, const double *dists, int32_t n,
                          double describe_seconds)
{
    const query_opts *o = run->opts;
    const tseg_shape_list *list = run->list;
    if (o->json_out) {
        cli_json json;
        cli_json_init(&json, out);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "query", mesh_path);
        cli_json_string(&json, "database", o->db_path);
        cli_json_int(&json, "k", o->k);
        cli_json_number(&json, "describe_seconds", describe_seconds);
        cli_json_begin_array(&json, "results");
        for (int32_t i = 0; i < n; i++) {
            const tseg_shape_info *info = find_info(list, ids[i]);
            cli_json_begin_object(&json, NULL);
            cli_json_int(&json, "rank", i + 1);
            cli_json_int(&json, "id", ids[i]);
            cli_json_string(&json, "name", info ? info->name : NULL);
            if (info && info->category)
                cli_json_string(&json, "category", info->category);
            else
                cli_json_null(&json, "category");
            cli_json_number(&json, "distance", dists[i]);
            cli_json_end_object(&json);
        }
        cli_json_end_array(&json);
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        if (run->in_batch) fprintf(out, "%s:\n", mesh_path);
        fprintf(out, "%-5s %-12s %-14s %s\n", "rank", "name", "category", "distance");
        for (int32_t i = 0; i < n; i++) {
            const tseg_shape_info *info = find_info(list, ids[i]);
            fprintf(out, "%-5d %-12s %-14s %.6f\n", i + 1, info ? info->name : "?",
                    info && info->category ? info->category : "-", dists[i]);
        }
        if (run->in_batch) fputc('\n', out);
    }
}

/* One mesh: describe it, look its signature up (batch_fn). */
static tseg_status query_one(void *user, batch_item *item, tseg_error *err)
{
    const query_run *run = user;
    const char *mesh_path = item->mesh->path;
    long k = run->opts->k;
    tseg_mesh mesh = {0};
    tseg_topology topo;
    memset(&topo, 0, sizeof topo);
    tseg_describe_context *ctx = NULL;
    int64_t *ids = NULL;
    double *dists = NULL;
    double signature[TSEG_SIGNATURE_DIMS];
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.reporter = item->rep;
    tseg_status st = tseg_mesh_load_repaired(mesh_path, &lp, &mesh, err);
    if (st == TSEG_OK) st = tseg_topology_build(&mesh, &topo, err);
    tseg_describe_params dp;
    tseg_describe_params_init(&dp);
    /* one mesh at a time: use both cores (the result does not depend on it) */
    dp.sdf.n_threads = run->opts->jobs > 1 ? 1 : 2;
    double t0 = tseg_time_now();
    if (st == TSEG_OK) st = tseg_describe_context_create(&mesh, &topo, &dp, NULL, &ctx, err);
    if (st == TSEG_OK) {
        st = tseg_describe_signature(ctx, signature);
        if (st != TSEG_OK)
            tseg_error_set(err, st, "%s: cannot compute the signature", mesh_path);
    }
    double describe_seconds = tseg_time_now() - t0;
    if (st == TSEG_OK) {
        ids = calloc((size_t)k, sizeof *ids);
        dists = calloc((size_t)k, sizeof *dists);
        if (!ids || !dists) st = tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    int32_t n = 0;
    if (st == TSEG_OK) {
        transfer_cli_lock_db(item->worker);
        st = tseg_nn_index_query(item->worker->index, signature, (int32_t)k, run->exclude_id, ids,
                                 dists, &n, err);
        transfer_cli_unlock_db(item->worker);
    }
    if (st == TSEG_OK) {
        print_results(item->out, run, mesh_path, ids, dists, n, describe_seconds);
        const tseg_shape_info *info = n > 0 ? find_info(run->list, ids[0]) : NULL;
        snprintf(item->note, sizeof item->note, "nearest %s (%.4f)", info ? info->name : "-",
                 n > 0 ? dists[0] : 0.0);
    }
    free(ids);
    free(dists);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
    return st;
}

/* Open the database once for every mesh, then run the plan. */
static int run_queries(const query_opts *o, const batch_plan *plan, cli_state *state)
{
    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_reporter rep = cli_reporter(state);
    tseg_store *store = NULL;
    tseg_nn_index *index = NULL;
    tseg_shape_list list = {0, NULL};
    query_run run = {o, &list, 0, plan->is_batch};
    if (tseg_store_open(o->db_path, TSEG_STORE_READONLY, &store, &err) != TSEG_OK) goto fail;
    if (o->exclude) {
        tseg_status st = tseg_store_find_shape_by_name(store, o->exclude, &run.exclude_id, &err);
        if (st == TSEG_NOTFOUND) {
            cli_errorf("query: --exclude: %s", err.msg);
            rc = TSEG_EXIT_USAGE;
            goto done;
        }
        if (st != TSEG_OK) goto fail;
    }
    if (tseg_nn_index_open(store, &rep, &index, &err) != TSEG_OK ||
        tseg_nn_index_require_dims(index, o->db_path, TSEG_SIGNATURE_DIMS, &err) != TSEG_OK ||
        tseg_store_list_shapes(store, &list, &err) != TSEG_OK)
        goto fail;
    cli_progress_done(state);
    batch_run_opts ro = {"query", (int)o->jobs, o->json_out, "query"};
    rc = batch_run(plan, store, index, &ro, state, query_one, &run);
    goto done;
fail:
    cli_progress_done(state);
    cli_errorf("query: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
    rc = TSEG_EXIT_FAIL;
done:
    tseg_shape_list_free(&list);
    tseg_nn_index_destroy(index);
    tseg_store_close(store);
    return rc;
}

int tseg_cli_query(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    query_opts o;
    batch_plan plan = {0};
    int rc = parse_args(argc, argv, &state, &o);
    if (rc == 0) rc = batch_plan_expand("query", o.inputs, o.n_inputs, o.recursive, &plan);
    if (rc == 0) rc = run_queries(&o, &plan, &state);
    batch_plan_free(&plan);
    tseg_free(o.inputs);
    return rc;
}
