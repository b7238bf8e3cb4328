/*
 * cmd_bench_invariance.c - `transeg bench invariance DB`: does the segment transfer give the
 * same segmentation, up to renaming of segments, for the same mesh rotated, scaled and moved,
 * or with its faces permuted; and for the same seed run twice (issue 4's acceptance; the
 * method paper's pipeline, Sec. 3-4.2, with the pose-oblivious retrieval of Sec. 3).
 *
 * For every model (left out of retrieval, as in `bench segment`) the transfer runs on:
 *   reference  the stored mesh, seed S;
 *   repeat     the same again (determinism: must be identical);
 *   seed       the stored mesh, seed S + 1 (how far the output moves with the random stream
 *              alone: the scale against which the three transforms are judged);
 *   rotated    a random rotation (drawn from S and the model's index);
 *   scaled     scaled by 2.5 and translated by (10, -5, 3);
 *   permuted   vertices and faces in a random order (the output is mapped back to the stored
 *              face order).
 * Each variant's segmentation is compared with the reference by the benchmark's Rand Index
 * (tseg_eval_model with the reference as the one "human" segmentation; 0 = the same up to
 * renaming) and by the segment count. Reported per variant: mean 1-RI, the fraction of models
 * with exactly the same partition, and the mean |k - k_ref|.
 */
#include "cli_int.h"
#include "transfer_cli.h"
#include "tseg_eval.h"
#include "tseg_segment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { V_REFERENCE, V_REPEAT, V_SEED, V_ROTATED, V_SCALED, V_PERMUTED, N_VARIANTS };
static const char *const variant_names[N_VARIANTS] = {"reference", "repeat",  "seed",
                                                      "rotated",   "scaled", "permuted"};

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg bench invariance DB [options]\n\n"
            "Leave-one-out segment transfer of each model as stored, repeated, with the next\n"
            "seed, rotated, scaled + translated and with permuted faces; each compared with\n"
            "the stored-mesh result by the Rand Index (0 = same up to renaming).\n\n"
            "options:\n"
            "  --models LIST    only these models (names, ranges: 1-20,41)\n"
            "  --k auto|mode    automatic segment count (default) or the mode of the\n"
            "                   model's human segment counts (Eq. 5)\n"
            "  --threads N      worker threads (default 2)\n"
            "  --seed S         random seed (default 1)\n"
            "  --per-model      per-model rows / JSON entries\n"
            "  --json           results as JSON on stdout\n"
            "  --param KEY=VAL  set a transfer parameter (repeatable; keys as in\n"
            "                   'transeg bench segment --help')\n"
            "  -v, -q           more / less logging on stderr\n");
}

typedef struct model_run {
    const transfer_cli_model *model;
    int ok;
    char message[TSEG_ERROR_MSG_SIZE];
    int32_t k[N_VARIANTS];
    double ri[N_VARIANTS];    /* 1 - Rand Index against the reference */
    int same[N_VARIANTS];     /* identical partition */
} model_run;

typedef struct bench {
    model_run *runs;
    int use_mode_k;
    uint64_t seed;
    cli_state *state;
    const char *const *params;
    int n_params;
} bench;

/* Are two labelings the same partition (a bijection between their ids)? */
static int same_partition(const int32_t *a, const int32_t *b, int32_t n, int32_t na, int32_t nb)
{
    if (na != nb) return 0;
    int32_t *ab = tseg_malloc_array((size_t)na, sizeof *ab);
    int32_t *ba = tseg_malloc_array((size_t)nb, sizeof *ba);
    int same = ab && ba;
    for (int32_t i = 0; same && i < na; i++) ab[i] = ba[i] = -1;
    for (int32_t f = 0; same && f < n; f++) {
        if (a[f] < 0 || a[f] >= na || b[f] < 0 || b[f] >= nb) {
            same = 0;
        } else if (ab[a[f]] < 0 && ba[b[f]] < 0) {
            ab[a[f]] = b[f];
            ba[b[f]] = a[f];
        } else if (ab[a[f]] != b[f] || ba[b[f]] != a[f]) {
            same = 0;
        }
    }
    tseg_free(ab);
    tseg_free(ba);
    return same;
}

static tseg_status transfer_once(const tseg_mesh *mesh, uint64_t seed, const bench *b,
                                 int32_t k_mode, transfer_worker *worker, int64_t exclude,
                                 int32_t **out_faces, int32_t *out_k, tseg_error *err)
{
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, seed);
    if (b->use_mode_k) params.select.fixed_k = k_mode;
    for (int p = 0; p < b->n_params; p++) transfer_cli_set_param(&params, b->params[p], NULL);
    tseg_status status = tseg_transfer_init(&tx, mesh, &params, err);
    if (status == TSEG_OK)
        status = transfer_cli_run(&tx, worker->store, worker->index, exclude, 0, NULL, err);
    if (status == TSEG_OK) {
        *out_faces = tx.face_segment; /* take ownership */
        tx.face_segment = NULL;
        *out_k = tx.n_segments;
    }
    tseg_transfer_free(&tx);
    return status;
}

/* The mode of the model's human segment counts (Eq. 5's k for --k mode); 0 when none. */
static int32_t mode_of_humans(tseg_store *store, int64_t shape_id, tseg_error *err, int *ok)
{
    tseg_segmentation_info *segms = NULL;
    int32_t n = 0, n_humans = 0, k = 0;
    *ok = tseg_store_list_segmentations(store, shape_id, &segms, &n, err) == TSEG_OK;
    int32_t *counts = *ok ? tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof *counts) : NULL;
    if (*ok && !counts) {
        tseg_error_set(err, TSEG_NOMEM, "out of memory");
        *ok = 0;
    }
    for (int32_t i = 0; counts && i < n; i++)
        if (segms[i].kind == TSEG_SEGMENTATION_HUMAN) counts[n_humans++] = segms[i].n_segments;
    if (counts) k = transfer_cli_mode(counts, n_humans);
    tseg_free(counts);
    tseg_free(segms);
    return k;
}

static void run_model(void *user, transfer_worker *worker, int32_t i)
{
    bench *b = user;
    model_run *r = &b->runs[i];
    tseg_error err;
    tseg_error_clear(&err);
    tseg_mesh mesh = {0}, variant = {0};
    int32_t *faces[N_VARIANTS] = {NULL};
    int32_t *perm = NULL;
    tseg_eval_mesh *em = NULL;
    int ok = 0;
    if (tseg_store_load_mesh(worker->store, r->model->shape_id, &mesh, &err) != TSEG_OK) goto fail;
    int32_t k_mode = b->use_mode_k ? mode_of_humans(worker->store, r->model->shape_id, &err, &ok)
                                   : 0;
    if (b->use_mode_k && (!ok || k_mode < 1)) {
        if (ok) tseg_error_set(&err, TSEG_NOTFOUND, "no human segmentation (needed for --k mode)");
        goto fail;
    }
    tseg_rng rng;
    tseg_rng_seed(&rng, b->seed * 0x9e3779b97f4a7c15ULL + (uint64_t)r->model->shape_id);
    for (int v = 0; v < N_VARIANTS; v++) {
        uint64_t seed = v == V_SEED ? b->seed + 1 : b->seed;
        const tseg_mesh *input = &mesh;
        tseg_mesh_free(&variant);
        if (v == V_ROTATED || v == V_SCALED || v == V_PERMUTED) {
            if (tseg_mesh_copy(&mesh, &variant) != TSEG_OK) {
                tseg_error_set(&err, TSEG_NOMEM, "out of memory");
                goto fail;
            }
            input = &variant;
        }
        if (v == V_ROTATED) {
            double R[9], t[3] = {0, 0, 0};
            tseg_rng_rotation(&rng, R);
            tseg_mesh_transform(&variant, R, 1.0, t);
        } else if (v == V_SCALED) {
            const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {10, -5, 3};
            tseg_mesh_transform(&variant, I, 2.5, t);
        } else if (v == V_PERMUTED) {
            /* vertices and faces in a random order; new face j = stored face perm[j] */
            if (tseg_mesh_permute(&variant, tseg_rng_next(&rng), &perm) != TSEG_OK) {
                tseg_error_set(&err, TSEG_NOMEM, "out of memory");
                goto fail;
            }
        }
        if (transfer_once(input, seed, b, k_mode, worker, r->model->shape_id, &faces[v], &r->k[v],
                          &err) != TSEG_OK)
            goto fail;
        if (v == V_PERMUTED) {
            int32_t *back = tseg_malloc_array((size_t)mesh.n_faces, sizeof *back);
            if (!back) {
                tseg_error_set(&err, TSEG_NOMEM, "out of memory");
                goto fail;
            }
            for (int32_t j = 0; j < mesh.n_faces; j++) back[perm[j]] = faces[v][j];
            tseg_free(faces[v]);
            faces[v] = back;
        }
    }
    if (tseg_eval_mesh_create(&mesh, &em, &err) != TSEG_OK) goto fail;
    for (int v = 0; v < N_VARIANTS; v++) {
        tseg_eval_scores scores;
        const int32_t *ref = faces[V_REFERENCE];
        if (tseg_eval_model(em, 1, &ref, faces[v], &scores, NULL, &err) != TSEG_OK) goto fail;
        r->ri[v] = scores.v[TSEG_EVAL_RI];
        r->same[v] = same_partition(ref, faces[v], mesh.n_faces, r->k[V_REFERENCE], r->k[v]);
    }
    r->ok = 1;
    if (b->state->verbose) {
        char line[256];
        snprintf(line, sizeof line,
                 "model %s: k %d; 1-RI repeat %.4f seed %.4f rotated %.4f scaled %.4f "
                 "permuted %.4f",
                 r->model->name, (int)r->k[V_REFERENCE], r->ri[V_REPEAT], r->ri[V_SEED],
                 r->ri[V_ROTATED], r->ri[V_SCALED], r->ri[V_PERMUTED]);
        cli_log(b->state, TSEG_LOG_INFO, line);
    }
    goto done;
fail:
    r->ok = 0;
    snprintf(r->message, sizeof r->message, "%s",
             err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_eval_mesh_destroy(em);
    for (int v = 0; v < N_VARIANTS; v++) tseg_free(faces[v]);
    tseg_free(perm);
    tseg_mesh_free(&variant);
    tseg_mesh_free(&mesh);
}

int tseg_cli_bench_invariance(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    transfer_cli_opts o;
    int urc = transfer_cli_parse_opts("bench invariance", TRANSFER_CLI_BENCH | TRANSFER_CLI_K, argc, argv, &state,
                                      &o, NULL, NULL, usage);
    if (urc != 0) return urc;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_store *store = NULL;
    tseg_shape_list list = {0, NULL};
    transfer_cli_model *models = NULL;
    int32_t n_models = 0;
    model_run *runs = NULL;
    if (tseg_store_open(o.db_path, 0, &store, &err) != TSEG_OK ||
        transfer_cli_select_models(store, o.db_path, "bench invariance", o.models_text,
                                   TSEG_SEGMENTATION_HUMAN, &list, &models, &n_models,
                                   &err) != TSEG_OK)
        goto fail;
    tseg_store_close(store);
    store = NULL;
    runs = tseg_calloc((size_t)n_models, sizeof *runs);
    if (!runs) {
        tseg_error_set(&err, TSEG_NOMEM, "out of memory");
        goto fail;
    }
    for (int32_t r = 0; r < n_models; r++) runs[r].model = &models[r];
    bench b = {runs, o.use_mode_k, (uint64_t)o.seed, &state, o.params, o.n_params};
    double t0 = tseg_time_now();
    if (transfer_cli_run_pool(o.db_path, (int)o.threads, n_models, run_model, &b, &state,
                              "bench invariance", &err) != TSEG_OK)
        goto fail;
    double seconds = tseg_time_now() - t0;

    double mean_ri[N_VARIANTS] = {0}, mean_dk[N_VARIANTS] = {0}, max_ri[N_VARIANTS] = {0};
    int32_t n_same[N_VARIANTS] = {0}, n_ok = 0, n_failed = 0;
    for (int32_t r = 0; r < n_models; r++) {
        if (!runs[r].ok) {
            n_failed++;
            cli_errorf("warning: model %s: %s", runs[r].model->name, runs[r].message);
            continue;
        }
        n_ok++;
        for (int v = 0; v < N_VARIANTS; v++) {
            mean_ri[v] += runs[r].ri[v];
            if (runs[r].ri[v] > max_ri[v]) max_ri[v] = runs[r].ri[v];
            mean_dk[v] += fabs((double)(runs[r].k[v] - runs[r].k[V_REFERENCE]));
            n_same[v] += runs[r].same[v];
        }
    }
    for (int v = 0; v < N_VARIANTS && n_ok > 0; v++) {
        mean_ri[v] /= n_ok;
        mean_dk[v] /= n_ok;
    }
    if (o.json) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "k", o.use_mode_k ? "mode" : "auto");
        cli_json_begin_object(&json, "variants");
        for (int v = 1; v < N_VARIANTS; v++) {
            cli_json_begin_object(&json, variant_names[v]);
            cli_json_number(&json, "mean_ri", mean_ri[v]);
            cli_json_number(&json, "max_ri", max_ri[v]);
            cli_json_number(&json, "identical_fraction", n_ok ? (double)n_same[v] / n_ok : 0);
            cli_json_number(&json, "mean_abs_dk", mean_dk[v]);
            cli_json_end_object(&json);
        }
        cli_json_end_object(&json);
        cli_json_int(&json, "models", n_ok);
        cli_json_int(&json, "failed", n_failed);
        cli_json_number(&json, "seconds", seconds);
        if (o.per_model) {
            cli_json_begin_array(&json, "per_model");
            for (int32_t r = 0; r < n_models; r++) {
                cli_json_begin_object(&json, NULL);
                cli_json_string(&json, "name", runs[r].model->name);
                if (runs[r].ok) {
                    cli_json_int(&json, "k", runs[r].k[V_REFERENCE]);
                    for (int v = 1; v < N_VARIANTS; v++) {
                        cli_json_begin_object(&json, variant_names[v]);
                        cli_json_number(&json, "ri", runs[r].ri[v]);
                        cli_json_int(&json, "k", runs[r].k[v]);
                        cli_json_bool(&json, "identical", runs[r].same[v]);
                        cli_json_end_object(&json);
                    }
                } else {
                    cli_json_string(&json, "error", runs[r].message);
                }
                cli_json_end_object(&json);
            }
            cli_json_end_array(&json);
        }
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        if (o.per_model) {
            printf("%-12s %4s", "model", "k");
            for (int v = 1; v < N_VARIANTS; v++) printf(" %9s", variant_names[v]);
            printf("\n");
            for (int32_t r = 0; r < n_models; r++) {
                if (!runs[r].ok) continue;
                printf("%-12s %4d", runs[r].model->name, (int)runs[r].k[V_REFERENCE]);
                for (int v = 1; v < N_VARIANTS; v++) printf(" %9.4f", runs[r].ri[v]);
                printf("\n");
            }
            printf("\n");
        }
        printf("%-10s %9s %9s %10s %8s\n", "variant", "mean 1-RI", "max 1-RI", "identical",
               "mean|dk|");
        for (int v = 1; v < N_VARIANTS; v++)
            printf("%-10s %9.4f %9.4f %9.1f%% %8.2f\n", variant_names[v], mean_ri[v], max_ri[v],
                   n_ok ? 100.0 * n_same[v] / n_ok : 0.0, mean_dk[v]);
        printf("(k %s; %d models, %d failed, %.1f s; 1-RI against the stored mesh's result,\n"
               " 0 = the same segmentation up to renaming)\n",
               o.use_mode_k ? "mode" : "auto", (int)n_ok, (int)n_failed, seconds);
    }
    rc = n_failed ? TSEG_EXIT_PARTIAL : TSEG_EXIT_OK;
    if (n_ok == 0) rc = TSEG_EXIT_FAIL;
    goto done;
fail:
    cli_progress_done(&state);
    cli_errorf("bench invariance: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_free(runs);
    tseg_free(models);
    tseg_shape_list_free(&list);
    tseg_store_close(store);
    return rc;
}
