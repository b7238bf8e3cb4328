/*
 * cmd_bench_invariance.c - `transeg bench invariance DB`: does the segment transfer give the
 * same segmentation, up to renaming of segments, for the same mesh rotated, scaled and moved,
 * or with its faces permuted; and for the same seed run twice (the method paper's pipeline,
 * Sec. 3-4.2, with the pose-oblivious retrieval of Sec. 3, must not depend on pose, scale,
 * face order or anything but the seed).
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
#include "bench_int.h"
#include "tseg_segment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { V_REFERENCE, V_REPEAT, V_SEED, V_ROTATED, V_SCALED, V_PERMUTED, N_VARIANTS };
static const char *const variant_names[N_VARIANTS] = {"reference", "repeat", "seed",
                                                      "rotated",   "scaled", "permuted"};

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg bench invariance DB [options]\n\n"
                 "Leave-one-out segment transfer of each model as stored, repeated, with the next\n"
                 "seed, rotated, scaled + translated and with permuted faces; each compared with\n"
                 "the stored-mesh result by the Rand Index (0 = same up to renaming). The model\n"
                 "and every stored shape with the same mesh are left out of the retrieval.\n\n"
                 "options:\n"
                 "  --models LIST    only these models (names, ranges: 1-20,41)\n"
                 "  --fold dev|test  only the models with odd (dev) or even (test) ids\n"
                 "  --k auto|mode    automatic segment count (default) or the mode of the\n"
                 "                   model's human segment counts (Eq. 5)\n");
    bench_usage_run_options(out);
    fprintf(out, "  --param KEY=VAL  set a transfer parameter (repeatable; keys as in\n"
                 "                   'transeg bench segment --help')\n"
                 "  -v, -q           more / less logging on stderr\n");
}

/* One model's segment counts and comparisons with the reference, per variant. */
typedef struct model_run {
    int32_t k[N_VARIANTS];
    double ri[N_VARIANTS]; /* 1 - Rand Index against the reference */
    int same[N_VARIANTS];  /* identical partition */
} model_run;

/* The figures each model gives the runner: per compared variant (V_REPEAT..V_PERMUTED) its
   1 - RI, whether it is identical (0 or 1) and |k - k_ref|; their means over models are the
   report's mean 1-RI, identical fraction and mean |dk|. */
#define N_COMPARED (N_VARIANTS - 1)
#define VALUE_RI(v) ((v)-1)
#define VALUE_SAME(v) (N_COMPARED + (v)-1)
#define VALUE_DK(v) (2 * N_COMPARED + (v)-1)
#define N_VALUES (3 * N_COMPARED)

typedef struct bench {
    const bench_models *models;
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
    for (int32_t i = 0; same && i < na; i++)
        ab[i] = ba[i] = -1;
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
    for (int p = 0; p < b->n_params; p++)
        transfer_cli_set_param(&params, b->params[p], NULL);
    if (worker->single_threaded) params.threads = 1;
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

/* Variant v of mesh in *variant (V_ROTATED, V_SCALED, V_PERMUTED; the others use the stored
   mesh as it is). For V_PERMUTED *perm [n_faces] maps new face j to stored face perm[j]. */
static tseg_status make_variant(const tseg_mesh *mesh, int v, tseg_rng *rng, tseg_mesh *variant,
                                int32_t **perm, tseg_error *err)
{
    if (tseg_mesh_copy(mesh, variant) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    if (v == V_ROTATED) {
        double R[9], t[3] = {0, 0, 0};
        tseg_rng_rotation(rng, R);
        tseg_mesh_transform(variant, R, 1.0, t);
    } else if (v == V_SCALED) {
        const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {10, -5, 3};
        tseg_mesh_transform(variant, I, 2.5, t);
    } else if (v == V_PERMUTED) {
        /* vertices and faces in a random order */
        if (tseg_mesh_permute(variant, tseg_rng_next(rng), perm) != TSEG_OK)
            return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    return TSEG_OK;
}

/* The transfer of every variant; faces[v] [n_faces] in the stored face order (owned by the
   caller), r->k[v] their segment counts. */
static tseg_status transfer_variants(const bench *b, transfer_worker *worker,
                                     const transfer_cli_model *model, const tseg_mesh *mesh,
                                     int32_t k_mode, int32_t **faces, model_run *r, tseg_error *err)
{
    tseg_mesh variant = {0};
    int32_t *perm = NULL;
    tseg_status status = TSEG_OK;
    tseg_rng rng;
    tseg_rng_seed(&rng, b->seed * 0x9e3779b97f4a7c15ULL + (uint64_t)model->shape_id);
    for (int v = 0; status == TSEG_OK && v < N_VARIANTS; v++) {
        uint64_t seed = v == V_SEED ? b->seed + 1 : b->seed;
        const tseg_mesh *input = mesh;
        tseg_mesh_free(&variant);
        if (v == V_ROTATED || v == V_SCALED || v == V_PERMUTED) {
            status = make_variant(mesh, v, &rng, &variant, &perm, err);
            input = &variant;
        }
        if (status == TSEG_OK)
            status = transfer_once(input, seed, b, k_mode, worker, model->shape_id, &faces[v],
                                   &r->k[v], err);
        if (status == TSEG_OK && v == V_PERMUTED) {
            int32_t *back = tseg_malloc_array((size_t)mesh->n_faces, sizeof *back);
            if (!back) {
                status = tseg_error_set(err, TSEG_NOMEM, "out of memory");
                break;
            }
            for (int32_t j = 0; j < mesh->n_faces; j++)
                back[perm[j]] = faces[v][j];
            tseg_free(faces[v]);
            faces[v] = back;
        }
    }
    tseg_free(perm);
    tseg_mesh_free(&variant);
    return status;
}

/* The runner's callback: transfer every variant of model i and compare with the reference. */
static tseg_status run_model(void *user, void *worker_ptr, int32_t i, double *out_values,
                             tseg_error *err)
{
    bench *b = user;
    transfer_worker *worker = worker_ptr;
    const transfer_cli_model *model = &b->models->models[i];
    model_run *r = &b->runs[i];
    tseg_mesh mesh = {0};
    int32_t *faces[N_VARIANTS] = {NULL};
    tseg_eval_mesh *em = NULL;
    int ok = 0;
    int32_t k_mode = 0;
    tseg_status status = tseg_store_load_mesh(worker->store, model->shape_id, &mesh, err);
    if (status != TSEG_OK) goto done;
    if (b->use_mode_k) {
        k_mode = mode_of_humans(worker->store, model->shape_id, err, &ok);
        if (!ok || k_mode < 1) {
            if (ok)
                tseg_error_set(err, TSEG_NOTFOUND, "no human segmentation (needed for --k mode)");
            status = err->status ? err->status : TSEG_INVAL;
            goto done;
        }
    }
    status = transfer_variants(b, worker, model, &mesh, k_mode, faces, r, err);
    if (status == TSEG_OK) status = tseg_eval_mesh_create(&mesh, &em, err);
    for (int v = 0; status == TSEG_OK && v < N_VARIANTS; v++) {
        tseg_eval_scores scores;
        const int32_t *ref = faces[V_REFERENCE];
        status = tseg_eval_model(em, 1, &ref, faces[v], &scores, NULL, err);
        r->ri[v] = scores.v[TSEG_EVAL_RI];
        r->same[v] = same_partition(ref, faces[v], mesh.n_faces, r->k[V_REFERENCE], r->k[v]);
    }
    if (status != TSEG_OK) goto done;
    for (int v = 1; v < N_VARIANTS; v++) {
        out_values[VALUE_RI(v)] = r->ri[v];
        out_values[VALUE_SAME(v)] = r->same[v];
        out_values[VALUE_DK(v)] = fabs((double)(r->k[v] - r->k[V_REFERENCE]));
    }
    if (b->state->verbose) {
        char line[256];
        snprintf(line, sizeof line,
                 "model %s: k %d; 1-RI repeat %.4f seed %.4f rotated %.4f scaled %.4f "
                 "permuted %.4f",
                 model->name, (int)r->k[V_REFERENCE], r->ri[V_REPEAT], r->ri[V_SEED],
                 r->ri[V_ROTATED], r->ri[V_SCALED], r->ri[V_PERMUTED]);
        cli_log(b->state, TSEG_LOG_INFO, line);
    }
done:
    tseg_eval_mesh_destroy(em);
    for (int v = 0; v < N_VARIANTS; v++)
        tseg_free(faces[v]);
    tseg_mesh_free(&mesh);
    return status;
}

/* The per-variant summary over the models that succeeded (zeros when none did). */
typedef struct summary {
    double mean[N_VALUES];
    double max_ri[N_VARIANTS];
    int32_t n_same[N_VARIANTS]; /* models with an identical partition */
} summary;

static void summarize(const tseg_eval_loo *loo, const model_run *runs, summary *out)
{
    memset(out, 0, sizeof *out);
    if (tseg_eval_loo_n_ok(loo) > 0) tseg_eval_loo_model_mean(loo, out->mean);
    for (int32_t r = 0; r < tseg_eval_loo_n_models(loo); r++)
        for (int v = 0; v < N_VARIANTS && tseg_eval_loo_ok(loo, r); v++)
            if (runs[r].ri[v] > out->max_ri[v]) out->max_ri[v] = runs[r].ri[v];
    for (int32_t r = 0; r < tseg_eval_loo_n_models(loo); r++)
        for (int v = 0; v < N_VARIANTS && tseg_eval_loo_ok(loo, r); v++)
            out->n_same[v] += runs[r].same[v];
}

static void print_json(const tseg_eval_loo *loo, const model_run *runs, const summary *sum,
                       int use_mode_k, double seconds, int per_model)
{
    cli_json json;
    cli_json_init(&json, stdout);
    cli_json_begin_object(&json, NULL);
    cli_json_string(&json, "k", use_mode_k ? "mode" : "auto");
    cli_json_begin_object(&json, "variants");
    for (int v = 1; v < N_VARIANTS; v++) {
        cli_json_begin_object(&json, variant_names[v]);
        cli_json_number(&json, "mean_ri", sum->mean[VALUE_RI(v)]);
        cli_json_number(&json, "max_ri", sum->max_ri[v]);
        cli_json_number(&json, "identical_fraction", sum->mean[VALUE_SAME(v)]);
        cli_json_number(&json, "mean_abs_dk", sum->mean[VALUE_DK(v)]);
        cli_json_end_object(&json);
    }
    cli_json_end_object(&json);
    cli_json_int(&json, "models", tseg_eval_loo_n_ok(loo));
    cli_json_int(&json, "failed", tseg_eval_loo_n_failed(loo));
    cli_json_number(&json, "seconds", seconds);
    if (per_model) {
        cli_json_begin_array(&json, "per_model");
        for (int32_t r = 0; r < tseg_eval_loo_n_models(loo); r++) {
            cli_json_begin_object(&json, NULL);
            cli_json_string(&json, "name", tseg_eval_loo_name(loo, r));
            if (tseg_eval_loo_ok(loo, r)) {
                cli_json_int(&json, "k", runs[r].k[V_REFERENCE]);
                for (int v = 1; v < N_VARIANTS; v++) {
                    cli_json_begin_object(&json, variant_names[v]);
                    cli_json_number(&json, "ri", runs[r].ri[v]);
                    cli_json_int(&json, "k", runs[r].k[v]);
                    cli_json_bool(&json, "identical", runs[r].same[v]);
                    cli_json_end_object(&json);
                }
            } else {
                cli_json_string(&json, "error", tseg_eval_loo_message(loo, r));
            }
            cli_json_end_object(&json);
        }
        cli_json_end_array(&json);
    }
    cli_json_end_object(&json);
    cli_json_finish(&json);
}

static void print_text(const tseg_eval_loo *loo, const model_run *runs, const summary *sum,
                       int use_mode_k, double seconds, int per_model)
{
    if (per_model) {
        printf("%-12s %4s", "model", "k");
        for (int v = 1; v < N_VARIANTS; v++)
            printf(" %9s", variant_names[v]);
        printf("\n");
        for (int32_t r = 0; r < tseg_eval_loo_n_models(loo); r++) {
            if (!tseg_eval_loo_ok(loo, r)) continue;
            printf("%-12s %4d", tseg_eval_loo_name(loo, r), (int)runs[r].k[V_REFERENCE]);
            for (int v = 1; v < N_VARIANTS; v++)
                printf(" %9.4f", runs[r].ri[v]);
            printf("\n");
        }
        printf("\n");
    }
    printf("%-10s %9s %9s %10s %8s\n", "variant", "mean 1-RI", "max 1-RI", "identical", "mean|dk|");
    int32_t n_ok = tseg_eval_loo_n_ok(loo);
    for (int v = 1; v < N_VARIANTS; v++)
        printf("%-10s %9.4f %9.4f %9.1f%% %8.2f\n", variant_names[v], sum->mean[VALUE_RI(v)],
               sum->max_ri[v], n_ok ? 100.0 * sum->n_same[v] / n_ok : 0.0, sum->mean[VALUE_DK(v)]);
    printf("(k %s; %d models, %d failed, %.1f s; 1-RI against the stored mesh's result,\n"
           " 0 = the same segmentation up to renaming)\n",
           use_mode_k ? "mode" : "auto", (int)n_ok, (int)tseg_eval_loo_n_failed(loo), seconds);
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
    int urc = transfer_cli_parse_opts("bench invariance", TRANSFER_CLI_BENCH | TRANSFER_CLI_K, argc,
                                      argv, &state, &o, NULL, NULL, usage);
    if (urc != 0) return urc;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    bench_models models;
    tseg_eval_loo *loo = NULL;
    double seconds = 0;
    if (bench_select_models(&o, "bench invariance", TSEG_SEGMENTATION_HUMAN, sizeof(model_run),
                            &models, &err) != TSEG_OK)
        goto fail;
    model_run *runs = models.runs;
    bench b = {&models, runs, o.use_mode_k, (uint64_t)o.seed, &state, o.params, o.n_params};
    if (bench_run(&models, &o, "bench invariance", &state, N_VALUES, run_model, &b, &loo, &seconds,
                  &err) != TSEG_OK)
        goto fail;
    summary sum;
    summarize(loo, runs, &sum);
    if (o.json)
        print_json(loo, runs, &sum, o.use_mode_k, seconds, o.per_model);
    else
        print_text(loo, runs, &sum, o.use_mode_k, seconds, o.per_model);
    rc = bench_exit_status(loo);
    goto done;
fail:
    bench_report_error(&state, "bench invariance", &err);
done:
    tseg_eval_loo_destroy(loo);
    bench_models_free(&models);
    return rc;
}
