/*
 * cmd_ingest.c - `transeg ingest DB SOURCE...`: store collections in a database.
 *
 * Each SOURCE (archive, folder, or manifest .tsv file) is read in one pass by the ingest
 * driver (ingest/tseg_ingest.h): new shapes are described on worker threads and written one
 * transaction per shape; shapes already stored only gain their missing segmentations. Bad
 * entries are skipped and listed; the exit status is 3 when anything was skipped.
 */
#include "cli_int.h"

#include <sys/stat.h>
#include <unistd.h>
#include "tseg_index.h"
#include "tseg_ingest.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    tseg_ingest_params defaults;
    tseg_ingest_params_init(&defaults);
    fprintf(out,
            "usage: transeg ingest DB SOURCE... [options]\n\n"
            "Store meshes, human segmentations and labels in the database DB (created when\n"
            "missing). SOURCE is an archive (tar.xz, zip, ...), a folder, or a manifest .tsv.\n"
            "Re-running is safe: stored shapes only gain what they lack.\n\n"
            "options:\n"
            "  --layout L        psb | labeled | manifest | auto (default auto)\n"
            "  --manifest FILE   manifest file on disk (paths relative to SOURCE)\n"
            "  --collection NAME collection name (default: SOURCE's file name)\n"
            "  --threads N       describe worker threads (default 2)\n"
            "  --max-faces N     skip meshes with more than N faces (default %d; 0: no limit)\n"
            "  --busy-wait S     wait up to S seconds per shape while another process writes\n"
            "                    to DB (default %.0f), retrying each second\n"
            "  --json            print the summary as JSON on stdout\n"
            "  -v, -q            more / less logging on stderr\n\n"
            "exit status: 0 all stored, 3 some entries skipped (listed), 1 failure, 2 usage\n",
            (int)defaults.max_faces, defaults.busy_wait_seconds);
}

static void print_skips_json(cli_json *json, const tseg_ingest_summary *sum)
{
    cli_json_begin_array(json, "skipped");
    for (int32_t i = 0; i < sum->n_skipped; i++) {
        cli_json_begin_object(json, NULL);
        cli_json_string(json, "entry", sum->skipped[i].entry);
        cli_json_string(json, "model", sum->skipped[i].model);
        cli_json_string(json, "status", tseg_status_str(sum->skipped[i].status));
        cli_json_string(json, "reason", sum->skipped[i].reason);
        cli_json_end_object(json);
    }
    cli_json_end_array(json);
}

/* One option that takes a value into params; 0, or -1 after printing why the value is bad. */
static int option_value(const char *a, const char *v, tseg_ingest_params *params)
{
    long n = 0;
    if (!strcmp(a, "--layout")) {
        if (tseg_layout_kind_parse(v, &params->layout) == TSEG_OK) return 0;
        cli_errorf("ingest: unknown layout '%s' (psb, labeled, manifest, auto)", v);
    } else if (!strcmp(a, "--manifest")) {
        params->manifest_path = v;
        return 0;
    } else if (!strcmp(a, "--collection")) {
        params->collection = v;
        return 0;
    } else if (!strcmp(a, "--max-faces")) {
        if (cli_parse_long(v, &n) == 0 && n >= 0 && n <= INT32_MAX) {
            params->max_faces = (int32_t)n;
            return 0;
        }
        cli_errorf("ingest: --max-faces needs a face count >= 0, not '%s'", v);
    } else if (!strcmp(a, "--busy-wait")) {
        if (cli_parse_long(v, &n) == 0 && n >= 0 && n <= 86400) {
            params->busy_wait_seconds = (double)n;
            return 0;
        }
        cli_errorf("ingest: --busy-wait needs seconds in 0..86400, not '%s'", v);
    } else {
        if (cli_parse_long(v, &n) == 0 && n >= 1 && n <= 64) {
            params->n_threads = (int)n;
            return 0;
        }
        cli_errorf("ingest: --threads needs an integer in 1..64, not '%s'", v);
    }
    return -1;
}

/* argv into params, *db_path and sources [n]; TSEG_EXIT_OK or TSEG_EXIT_USAGE (printed). */
static int parse_args(int argc, char **argv, cli_state *state, int *json_out,
                      tseg_ingest_params *params, const char **db_path, const char **sources,
                      int *n_sources)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (cli_parse_output_flag(state, a, json_out)) continue;
        if (!strcmp(a, "--layout") || !strcmp(a, "--manifest") || !strcmp(a, "--collection") ||
            !strcmp(a, "--threads") || !strcmp(a, "--max-faces") || !strcmp(a, "--busy-wait")) {
            if (i + 1 >= argc) {
                cli_errorf("ingest: %s needs a value", a);
                return TSEG_EXIT_USAGE;
            }
            if (option_value(a, argv[++i], params) != 0) return TSEG_EXIT_USAGE;
        } else if (a[0] == '-' && a[1]) {
            cli_errorf("ingest: unknown option '%s'", a);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else if (!*db_path) {
            *db_path = a;
        } else {
            sources[(*n_sources)++] = a;
        }
    }
    if (!*db_path || *n_sources == 0) {
        cli_errorf("ingest: need a database and at least one source");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    return TSEG_EXIT_OK;
}

/* One source's summary: a JSON object or the text lines. */
static void print_summary(cli_json *json, const char *source, tseg_status st,
                          const tseg_error *err, const tseg_ingest_summary *sum)
{
    if (json) {
        cli_json_begin_object(json, NULL);
        cli_json_string(json, "source", source);
        cli_json_string(json, "layout", tseg_layout_kind_name(sum->layout.kind));
        cli_json_string(json, "status", tseg_status_str(st));
        if (st != TSEG_OK) cli_json_string(json, "error", err->msg);
        cli_json_int(json, "models", sum->n_models);
        cli_json_int(json, "shapes_added", sum->n_shapes_added);
        cli_json_int(json, "shapes_existing", sum->n_shapes_existing);
        cli_json_int(json, "shapes_described", sum->n_shapes_described);
        cli_json_int(json, "contexts_reused", sum->n_contexts_reused);
        cli_json_int(json, "segmentations_added", sum->n_segmentations_added);
        cli_json_int(json, "segmentations_existing", sum->n_segmentations_existing);
        cli_json_int(json, "segments_added", sum->n_segments_added);
        cli_json_int(json, "boundary_stats_added", sum->n_boundary_stats_added);
        cli_json_int(json, "entries", sum->layout.n_entries);
        cli_json_int(json, "entries_ignored", sum->layout.n_skipped);
        cli_json_int(json, "models_incomplete", sum->layout.n_incomplete);
        cli_json_number(json, "seconds", sum->seconds);
        cli_json_number(json, "describe_seconds", sum->describe_seconds);
        print_skips_json(json, sum);
        cli_json_end_object(json);
        return;
    }
    printf("%s: %d models (%s layout): %d shapes added, %d already stored; "
           "%lld segmentations added (%lld segments), %lld already stored; "
           "%d skipped; %.1f s\n",
           source, sum->n_models, tseg_layout_kind_name(sum->layout.kind), sum->n_shapes_added,
           sum->n_shapes_existing, (long long)sum->n_segmentations_added,
           (long long)sum->n_segments_added, (long long)sum->n_segmentations_existing,
           sum->n_skipped, sum->seconds);
    for (int32_t i = 0; i < sum->n_skipped; i++)
        printf("  skipped %s: %s\n", sum->skipped[i].entry, sum->skipped[i].reason);
}

/*
 * A failed ingest leaves no new database behind: the file this run created is removed (with
 * its -wal and -shm) when it holds no shape, checked just before, so that a database another
 * process is filling at the same time stays.
 */
static void remove_if_empty(const char *db_path)
{
    tseg_store *store = NULL;
    tseg_shape_list list = {0, NULL};
    tseg_error err;
    tseg_error_clear(&err);
    int empty = tseg_store_open(db_path, TSEG_STORE_READWRITE, &store, &err) == TSEG_OK &&
                tseg_store_list_shapes(store, &list, &err) == TSEG_OK && list.n == 0;
    tseg_shape_list_free(&list);
    tseg_store_close(store);
    if (!empty) return;
    static const char *const suffixes[] = {"", "-wal", "-shm", "-journal"};
    for (size_t i = 0; i < sizeof suffixes / sizeof suffixes[0]; i++) {
        char path[4096];
        if (snprintf(path, sizeof path, "%s%s", db_path, suffixes[i]) < (int)sizeof path)
            (void)unlink(path);
    }
}

int tseg_cli_ingest(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    tseg_ingest_params params;
    tseg_ingest_params_init(&params);
    int json_out = 0;
    const char *db_path = NULL;
    const char **sources = calloc((size_t)argc, sizeof *sources);
    int n_sources = 0;
    if (!sources) {
        cli_errorf("ingest: out of memory");
        return TSEG_EXIT_FAIL;
    }
    int urc = parse_args(argc, argv, &state, &json_out, &params, &db_path, sources, &n_sources);
    if (urc != TSEG_EXIT_OK) {
        free(sources);
        return urc;
    }
    tseg_reporter rep = cli_reporter(&state);
    params.reporter = &rep;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_store *store = NULL;
    struct stat db_info;
    int db_existed = stat(db_path, &db_info) == 0;
    if (tseg_store_open(db_path, TSEG_STORE_CREATE, &store, &err) != TSEG_OK) {
        cli_errorf("ingest: %s", err.msg);
        free(sources);
        return TSEG_EXIT_FAIL;
    }
    cli_json json;
    if (json_out) {
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "database", db_path);
        cli_json_begin_array(&json, "sources");
    }
    int exit_code = TSEG_EXIT_OK;
    long total_skipped = 0;
    double total_seconds = 0;
    for (int s = 0; s < n_sources; s++) {
        tseg_ingest_summary sum;
        tseg_error_clear(&err);
        tseg_status st = tseg_ingest_run(store, sources[s], &params, &sum, &err);
        cli_progress_done(&state);
        total_skipped += sum.n_skipped;
        total_seconds += sum.seconds;
        print_summary(json_out ? &json : NULL, sources[s], st, &err, &sum);
        if (st != TSEG_OK) {
            cli_errorf("ingest: %s: %s", sources[s], err.msg);
            exit_code = TSEG_EXIT_FAIL;
            tseg_ingest_summary_free(&sum);
            break;
        }
        if (sum.n_skipped > 0 && exit_code == TSEG_EXIT_OK) exit_code = TSEG_EXIT_PARTIAL;
        tseg_ingest_summary_free(&sum);
    }
    if (json_out) {
        cli_json_end_array(&json);
        cli_json_int(&json, "skipped", total_skipped);
        cli_json_number(&json, "seconds", total_seconds);
        cli_json_int(&json, "exit_status", exit_code);
        cli_json_end_object(&json);
        cli_json_finish(&json);
    }
    tseg_store_close(store);
    if (exit_code == TSEG_EXIT_FAIL && !db_existed) remove_if_empty(db_path);
    free(sources);
    return exit_code;
}
