/*
 * cmd_query.c - `transeg query DB MESH`: the k stored shapes most like a mesh.
 *
 * The mesh is described exactly as ingest describes stored shapes (default describe
 * parameters), and its pose-oblivious signature is looked up in the database's FLANN index
 * (index/tseg_index.h). Method paper Sec. 3 "Shape query": the top 10 are the database
 * shapes whose segmentations are transferred.
 */
#include "cli_int.h"
#include "tseg_describe.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg query DB MESH [options]\n\n"
                 "The k database shapes whose pose-oblivious signature is nearest to MESH's.\n\n"
                 "options:\n"
                 "  -k N            number of shapes (default 10)\n"
                 "  --exclude NAME  leave the stored shape NAME out (e.g. the query itself)\n"
                 "  --json          results as JSON on stdout\n"
                 "  -v, -q          more / less logging on stderr\n");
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
    const char *db_path, *mesh_path, *exclude;
    long k;
    int json_out;
} query_opts;

/* 0, or TSEG_EXIT_USAGE after the message. */
static int parse_args(int argc, char **argv, cli_state *state, query_opts *o)
{
    memset(o, 0, sizeof *o);
    o->k = 10;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (cli_parse_output_flag(state, a, &o->json_out)) {
            continue;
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
        } else if (!o->mesh_path) {
            o->mesh_path = a;
        } else {
            cli_errorf("query: unexpected argument '%s'", a);
            return TSEG_EXIT_USAGE;
        }
    }
    if (!o->db_path || !o->mesh_path) {
        cli_errorf("query: need a database and a mesh");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    return 0;
}

/* The n results ids / dists [n] as a table or JSON. */
static void print_results(const query_opts *o, const tseg_shape_list *list, const int64_t *ids,
                          const double *dists, int32_t n, double describe_seconds)
{
    const char *mesh_path = o->mesh_path, *db_path = o->db_path;
    long k = o->k;
    if (o->json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "query", mesh_path);
        cli_json_string(&json, "database", db_path);
        cli_json_int(&json, "k", k);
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
        printf("%-5s %-12s %-14s %s\n", "rank", "name", "category", "distance");
        for (int32_t i = 0; i < n; i++) {
            const tseg_shape_info *info = find_info(list, ids[i]);
            printf("%-5d %-12s %-14s %.6f\n", i + 1, info ? info->name : "?",
                   info && info->category ? info->category : "-", dists[i]);
        }
    }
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
    int urc = parse_args(argc, argv, &state, &o);
    if (urc != 0) return urc;
    const char *db_path = o.db_path, *mesh_path = o.mesh_path, *exclude = o.exclude;
    long k = o.k;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_reporter rep = cli_reporter(&state);
    tseg_store *store = NULL;
    tseg_nn_index *index = NULL;
    tseg_mesh mesh = {0};
    tseg_topology topo;
    memset(&topo, 0, sizeof topo);
    tseg_describe_context *ctx = NULL;
    tseg_shape_list list = {0, NULL};
    int64_t *ids = NULL;
    double *dists = NULL;
    double signature[TSEG_SIGNATURE_DIMS];

    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.reporter = &rep;
    if (tseg_store_open(db_path, TSEG_STORE_READONLY, &store, &err) != TSEG_OK ||
        tseg_mesh_load_repaired(mesh_path, &lp, &mesh, &err) != TSEG_OK ||
        tseg_topology_build(&mesh, &topo, &err) != TSEG_OK)
        goto fail;
    tseg_describe_params dp;
    tseg_describe_params_init(&dp);
    dp.sdf.n_threads = 2; /* one mesh: use both cores (the result does not depend on it) */
    double t0 = tseg_time_now();
    if (tseg_describe_context_create(&mesh, &topo, &dp, NULL, &ctx, &err) != TSEG_OK) goto fail;
    tseg_status st = tseg_describe_signature(ctx, signature);
    if (st != TSEG_OK) {
        tseg_error_set(&err, st, "%s: cannot compute the signature", mesh_path);
        goto fail;
    }
    double describe_seconds = tseg_time_now() - t0;
    int64_t exclude_id = 0;
    if (exclude) {
        st = tseg_store_find_shape_by_name(store, exclude, &exclude_id, &err);
        if (st == TSEG_NOTFOUND) {
            cli_errorf("query: --exclude: %s", err.msg);
            rc = TSEG_EXIT_USAGE;
            goto done;
        }
        if (st != TSEG_OK) goto fail;
    }
    if (tseg_nn_index_open(store, &rep, &index, &err) != TSEG_OK ||
        tseg_nn_index_require_dims(index, db_path, TSEG_SIGNATURE_DIMS, &err) != TSEG_OK ||
        tseg_store_list_shapes(store, &list, &err) != TSEG_OK)
        goto fail;
    ids = calloc((size_t)k, sizeof *ids);
    dists = calloc((size_t)k, sizeof *dists);
    if (!ids || !dists) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    int32_t n = 0;
    if (tseg_nn_index_query(index, signature, (int32_t)k, exclude_id, ids, dists, &n, &err) !=
        TSEG_OK)
        goto fail;

    print_results(&o, &list, ids, dists, n, describe_seconds);
    rc = TSEG_EXIT_OK;
    goto done;
fail:
    cli_errorf("query: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
    rc = TSEG_EXIT_FAIL;
done:
    free(ids);
    free(dists);
    tseg_shape_list_free(&list);
    tseg_nn_index_destroy(index);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
    tseg_store_close(store);
    return rc;
}
