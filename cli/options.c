/*
 * options.c - the option loop shared by the transfer commands (transfer_cli_parse_opts in
 * transfer_cli.h: segment, label and the transfer benchmarks): one parser for DB [MESH],
 * --seed, --param, --json, -v, -q and, where the command takes them, --models, --k,
 * --threads, --per-model, --exclude, --ply, --html, -o and the batch options (MESH..., --out-dir,
 * -j, -r), with each command's own options handed
 * to a callback; and the model selection and --exclude lookup they share.
 */
#include "transfer_cli.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int needs_value(const char *command, int argc, int i, const char *option)
{
    if (i + 1 < argc) return 0;
    cli_errorf("%s: %s needs a value", command, option);
    return -1;
}

int transfer_cli_parse_opts(const char *command, unsigned accept, int argc, char **argv,
                            cli_state *state, transfer_cli_opts *opts, transfer_cli_extra_fn extra,
                            void *user, void (*usage)(FILE *out))
{
    memset(opts, 0, sizeof *opts);
    opts->threads = 2;
    opts->seed = 1;
    opts->max_faces = -1;
    opts->jobs = 1;
    const int bench = (accept & TRANSFER_CLI_BENCH) != 0;
    const int batch = (accept & TRANSFER_CLI_BATCH) != 0;
    const int mesh = batch || (accept & TRANSFER_CLI_MESH) != 0;
    const int out = (accept & TRANSFER_CLI_OUT) != 0, with_k = (accept & TRANSFER_CLI_K) != 0;
    if (batch) {
        opts->inputs = tseg_calloc((size_t)argc, sizeof *opts->inputs);
        if (!opts->inputs) {
            cli_errorf("%s: out of memory", command);
            return TSEG_EXIT_FAIL;
        }
        /* With --out-dir, --ply is a switch: every mesh's PLY goes to DIR/<stem>.ply. */
        for (int i = 1; i < argc; i++) opts->ply_in_dir |= !strcmp(argv[i], "--out-dir");
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (extra) {
            int used = extra(user, argc, argv, &i);
            if (used < 0) return TSEG_EXIT_USAGE;
            if (used > 0) continue;
        }
        if (batch && (!strcmp(a, "-r") || !strcmp(a, "--recursive"))) {
            opts->recursive = 1;
            continue;
        }
        if (batch && opts->ply_in_dir && !strcmp(a, "--ply")) {
            const char *next = i + 1 < argc ? argv[i + 1] : "";
            size_t n = strlen(next);
            if (n > 4 && !strcmp(next + n - 4, ".ply") && access(next, F_OK) != 0) {
                cli_errorf("%s: with --out-dir, --ply takes no file name (each mesh's PLY is "
                           "DIR/<name>.ply); '%s' would be read as a mesh",
                           command, next);
                return TSEG_EXIT_USAGE;
            }
            opts->ply_path = "";
            continue;
        }
        if (batch && (!strcmp(a, "--out-dir") || !strcmp(a, "-j") || !strcmp(a, "--jobs"))) {
            if (needs_value(command, argc, i, a) != 0) return TSEG_EXIT_USAGE;
            const char *v = argv[++i];
            if (!strcmp(a, "--out-dir")) {
                opts->out_dir = v;
            } else if (cli_parse_long(v, &opts->jobs) != 0 || opts->jobs < 1 || opts->jobs > 64) {
                cli_errorf("%s: %s needs 1..64, not '%s'", command, a, v);
                return TSEG_EXIT_USAGE;
            }
            continue;
        }
        int with_value = !strcmp(a, "--seed") || !strcmp(a, "--param") ||
                         (bench && (!strcmp(a, "--models") || !strcmp(a, "--threads") ||
                                    !strcmp(a, "--fold"))) ||
                         (with_k && !strcmp(a, "--k")) ||
                         (mesh && (!strcmp(a, "--exclude") || !strcmp(a, "--ply") ||
                                   !strcmp(a, "--html") ||
                                   !strcmp(a, "--max-faces"))) ||
                         (out && !strcmp(a, "-o"));
        if (!strcmp(a, "--json")) {
            opts->json = 1;
        } else if (bench && !strcmp(a, "--per-model")) {
            opts->per_model = 1;
        } else if (!strcmp(a, "-v")) {
            state->verbose++;
        } else if (!strcmp(a, "-q")) {
            state->quiet = 1;
        } else if (with_value) {
            if (needs_value(command, argc, i, a) != 0) return TSEG_EXIT_USAGE;
            const char *v = argv[++i];
            if (!strcmp(a, "--models")) {
                opts->models_text = v;
            } else if (!strcmp(a, "--fold")) {
                if (!strcmp(v, "dev")) {
                    opts->fold = 1;
                } else if (!strcmp(v, "test")) {
                    opts->fold = 2;
                } else {
                    cli_errorf("%s: --fold is 'dev' (odd model ids) or 'test' (even ids), not '%s'",
                               command, v);
                    return TSEG_EXIT_USAGE;
                }
            } else if (!strcmp(a, "--exclude")) {
                opts->exclude = v;
            } else if (!strcmp(a, "--ply")) {
                opts->ply_path = v;
            } else if (!strcmp(a, "--html")) {
                opts->html_path = v;
            } else if (!strcmp(a, "--max-faces")) {
                if (cli_parse_long(v, &opts->max_faces) != 0 || opts->max_faces < 0 ||
                    opts->max_faces > 2000000000L) {
                    cli_errorf("%s: --max-faces needs a count >= 0 (0 = no limit), not '%s'",
                               command, v);
                    return TSEG_EXIT_USAGE;
                }
            } else if (!strcmp(a, "-o")) {
                opts->out_path = v;
            } else if (!strcmp(a, "--k")) {
                if (!strcmp(v, "auto")) {
                    opts->use_mode_k = 0;
                } else if (!strcmp(v, "mode")) {
                    opts->use_mode_k = 1;
                } else {
                    cli_errorf("%s: --k is 'auto' or 'mode', not '%s'", command, v);
                    return TSEG_EXIT_USAGE;
                }
            } else if (!strcmp(a, "--threads")) {
                if (cli_parse_long(v, &opts->threads) != 0 || opts->threads < 1 ||
                    opts->threads > 64) {
                    cli_errorf("%s: --threads needs 1..64, not '%s'", command, v);
                    return TSEG_EXIT_USAGE;
                }
            } else if (!strcmp(a, "--seed")) {
                if (cli_parse_long(v, &opts->seed) != 0 || opts->seed < 0) {
                    cli_errorf("%s: --seed needs a non-negative integer, not '%s'", command, v);
                    return TSEG_EXIT_USAGE;
                }
            } else {
                if (opts->n_params >= TRANSFER_CLI_MAX_PARAMS) {
                    cli_errorf("%s: at most %d --param", command, TRANSFER_CLI_MAX_PARAMS);
                    return TSEG_EXIT_USAGE;
                }
                opts->params[opts->n_params++] = v;
            }
        } else if (a[0] == '-' && a[1]) {
            cli_errorf("%s: unknown option '%s'", command, a);
            if (usage) usage(stderr);
            return TSEG_EXIT_USAGE;
        } else if (!opts->db_path) {
            opts->db_path = a;
        } else if (batch) {
            opts->inputs[opts->n_inputs++] = a;
            if (!opts->mesh_path) opts->mesh_path = a;
        } else if (mesh && !opts->mesh_path) {
            opts->mesh_path = a;
        } else {
            cli_errorf("%s: unexpected argument '%s'", command, a);
            return TSEG_EXIT_USAGE;
        }
    }
    if (!opts->db_path || (mesh && !opts->mesh_path)) {
        cli_errorf(mesh ? "%s: need a database and a mesh" : "%s: need a database", command);
        if (usage) usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    if (transfer_cli_check_params(command, opts->params, opts->n_params) != 0)
        return TSEG_EXIT_USAGE;
    return 0;
}

void transfer_cli_opts_free(transfer_cli_opts *opts)
{
    tseg_free(opts->inputs);
    opts->inputs = NULL;
    opts->n_inputs = 0;
}

tseg_status transfer_cli_exclude_id(tseg_store *store, const char *command, const char *name,
                                    int64_t *out_id, tseg_error *err)
{
    *out_id = 0;
    if (!name) return TSEG_OK;
    tseg_status st = tseg_store_find_shape_by_name(store, name, out_id, err);
    if (st == TSEG_NOTFOUND) cli_errorf("%s: --exclude: %s", command, err->msg);
    return st;
}

/* The fold of a model named by its integer id: 1 odd (dev), 2 even (test), 0 not an id. */
static int model_fold(const char *name)
{
    char *end = NULL;
    long id = strtol(name, &end, 10);
    if (!name[0] || !end || *end != '\0' || id < 0) return 0;
    return id % 2 ? 1 : 2;
}

tseg_status transfer_cli_select_models(tseg_store *store, const char *db_path,
                                       const char *command, const char *models_text, int fold,
                                       tseg_segmentation_kind kind, tseg_shape_list *list,
                                       transfer_cli_model **out_models, int32_t *out_n,
                                       tseg_error *err)
{
    tseg_status status = TSEG_OK;
    char **wanted = NULL;
    int32_t n_wanted = 0, n = 0;
    transfer_cli_model *models = NULL;
    *out_models = NULL;
    *out_n = 0;
    if (models_text) {
        wanted = transfer_cli_parse_models(models_text, &n_wanted, err);
        if (!wanted) return err->status ? err->status : TSEG_INVAL;
    }
    status = tseg_store_list_shapes(store, list, err);
    if (status != TSEG_OK) goto done;
    models = tseg_calloc((size_t)(list->n > 0 ? list->n : 1), sizeof *models);
    if (!models) {
        status = tseg_error_set(err, TSEG_NOMEM, "out of memory");
        goto done;
    }
    for (int64_t s = 0; s < list->n; s++) {
        const tseg_shape_info *info = &list->shapes[s];
        if (wanted) {
            int hit = 0;
            for (int32_t w = 0; w < n_wanted && !hit; w++) hit = !strcmp(wanted[w], info->name);
            if (!hit) continue;
        } else {
            tseg_segmentation_info *segms = NULL;
            int32_t n_segms = 0, found = 0;
            status = tseg_store_list_segmentations(store, info->id, &segms, &n_segms, err);
            if (status != TSEG_OK) goto done;
            for (int32_t k = 0; k < n_segms; k++) found += segms[k].kind == kind;
            tseg_free(segms);
            if (!found) continue;
        }
        if (fold && model_fold(info->name) != fold) continue;
        models[n].name = info->name;
        models[n].category = info->category && info->category[0] ? info->category : NULL;
        models[n].shape_id = info->id;
        n++;
    }
    for (int32_t w = 0; wanted && w < n_wanted && n < n_wanted; w++) {
        int hit = fold && model_fold(wanted[w]) != fold; /* left out by the fold, not missing */
        for (int32_t r = 0; r < n && !hit; r++) hit = !strcmp(models[r].name, wanted[w]);
        if (!hit) cli_errorf("%s: warning: no stored model '%s'", command, wanted[w]);
    }
    if (n == 0) {
        status = tseg_error_set(err, TSEG_NOTFOUND, "%s: no model to benchmark", db_path);
        goto done;
    }
    *out_models = models;
    *out_n = n;
    models = NULL;
done:
    tseg_free(models);
    transfer_cli_free_names(wanted, n_wanted);
    return status;
}

tseg_status transfer_cli_open_db(const transfer_cli_opts *opts, const char *command,
                                 const tseg_reporter *rep, tseg_store **out_store,
                                 tseg_nn_index **out_index, int64_t *out_exclude_id,
                                 int *out_usage_error, tseg_error *err)
{
    *out_usage_error = 0;
    tseg_status st = tseg_store_open(opts->db_path, TSEG_STORE_READONLY, out_store, err);
    if (st == TSEG_OK) {
        st = transfer_cli_exclude_id(*out_store, command, opts->exclude, out_exclude_id, err);
        *out_usage_error = st == TSEG_NOTFOUND;
    }
    if (st == TSEG_OK) st = tseg_nn_index_open(*out_store, rep, out_index, err);
    return st;
}

int32_t transfer_cli_mode(const int32_t *counts, int32_t n)
{
    int32_t best = 0, best_run = 0;
    for (int32_t i = 0; i < n; i++) {
        int32_t run = 0;
        for (int32_t j = 0; j < n; j++) run += counts[j] == counts[i];
        if (run > best_run || (run == best_run && counts[i] < best)) {
            best_run = run;
            best = counts[i];
        }
    }
    return best;
}
