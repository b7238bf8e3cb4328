/*
 * bench_seeds.c - what `bench segment` and `bench label` report over their folds and over
 * several seeds (bench_int.h): the --seeds list, the dev / test fold of each model (odd /
 * even integer ids), and the mean over seeds with its spread in text and JSON.
 *
 * A headline figure is the mean over seeds of the mean of category means; its spread is the
 * min / max of that figure over the seeds and the pooled per-model SD between seeds
 * (tseg_eval_seed_spread_compute). The same is reported for each fold that has models.
 */
#include "bench_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int bench_parse_seeds(const char *command, const char *text, bench_seeds *out)
{
    memset(out, 0, sizeof *out);
    const char *p = text;
    while (*p) {
        char *end = NULL;
        long a = strtol(p, &end, 10), b = a;
        if (end == p || a < 0) goto bad;
        if (*end == '-') {
            const char *q = end + 1;
            b = strtol(q, &end, 10);
            if (end == q || b < a) goto bad;
        }
        for (long s = a; s <= b; s++) {
            if (out->n >= BENCH_MAX_SEEDS) {
                cli_errorf("%s: --seeds: at most %d seeds", command, BENCH_MAX_SEEDS);
                return -1;
            }
            for (int k = 0; k < out->n; k++)
                if (out->seeds[k] == s) {
                    cli_errorf("%s: --seeds: seed %ld twice in '%s'", command, s, text);
                    return -1;
                }
            out->seeds[out->n++] = s;
        }
        if (*end == ',')
            end++;
        else if (*end)
            goto bad;
        p = end;
    }
    if (out->n > 0) return 0;
bad:
    cli_errorf("%s: --seeds needs a list of seeds >= 0 such as 1,2,3 or 1-3, not '%s'", command,
               text);
    return -1;
}

int bench_model_fold(const char *name)
{
    char *end = NULL;
    long id = strtol(name, &end, 10);
    if (!name[0] || !end || *end != '\0' || id < 0) return 0;
    return id % 2 ? 1 : 2;
}

static const char *const fold_names[3] = {"all", "dev", "test"};

/* include [n_models] of fold (0 = every model) from the runner's model names. */
static unsigned char *fold_mask(const tseg_eval_loo *loo, int fold)
{
    int32_t n = tseg_eval_loo_n_models(loo);
    unsigned char *mask = tseg_calloc((size_t)(n > 0 ? n : 1), 1);
    if (!mask) return NULL;
    for (int32_t i = 0; i < n; i++)
        mask[i] =
            (unsigned char)(fold == 0 || bench_model_fold(tseg_eval_loo_name(loo, i)) == fold);
    return mask;
}

/* The spread of each fold (0 all, 1 dev, 2 test); n_models of a fold without models is 0. */
static tseg_status fold_spreads(const tseg_eval_loo *const *loos, int n_seeds,
                                tseg_eval_seed_spread *out)
{
    for (int fold = 0; fold < 3; fold++) {
        unsigned char *mask = fold_mask(loos[0], fold);
        if (!mask) return TSEG_NOMEM;
        tseg_status status = tseg_eval_seed_spread_compute(loos, n_seeds, mask, &out[fold]);
        tseg_free(mask);
        if (status != TSEG_OK) return status;
    }
    return TSEG_OK;
}

static const char *value_name(const char *const *names, int32_t k)
{
    return names ? names[k] : tseg_eval_metric_name((int)k);
}

void bench_folds_json(cli_json *json, const tseg_eval_loo *loo, int32_t n_values,
                      const char *const *names)
{
    cli_json_begin_object(json, "folds");
    for (int fold = 1; fold < 3; fold++) {
        unsigned char *mask = fold_mask(loo, fold);
        double means[TSEG_EVAL_MAX_VALUES];
        int32_t n = 0;
        if (!mask || tseg_eval_loo_overall(loo, mask, means, &n) != TSEG_OK || n == 0) {
            tseg_free(mask);
            continue;
        }
        tseg_free(mask);
        cli_json_begin_object(json, fold_names[fold]);
        cli_json_int(json, "models", n);
        for (int32_t k = 0; k < n_values; k++)
            cli_json_number(json, value_name(names, k), means[k]);
        cli_json_end_object(json);
    }
    cli_json_end_object(json);
}

void bench_folds_text(const tseg_eval_loo *loo, int32_t value, const char *label)
{
    int printed = 0;
    for (int fold = 1; fold < 3; fold++) {
        unsigned char *mask = fold_mask(loo, fold);
        double means[TSEG_EVAL_MAX_VALUES];
        int32_t n = 0;
        if (mask && tseg_eval_loo_overall(loo, mask, means, &n) == TSEG_OK && n > 0) {
            printf("%s %s %.4f (%d models)",
                   printed ? "," : "folds (mean of category means):", fold_names[fold],
                   means[value], (int)n);
            printed = 1;
        }
        tseg_free(mask);
    }
    if (printed) printf("; %s\n", label);
}

static void json_spread(cli_json *json, const char *key, const tseg_eval_seed_spread *sp,
                        const char *const *names)
{
    static const char *const parts[4] = {"mean", "min", "max", "model_sd"};
    cli_json_begin_object(json, key);
    cli_json_int(json, "models", sp->n_models);
    for (int p = 0; p < 4; p++) {
        const double *v = p == 0 ? sp->mean : p == 1 ? sp->min : p == 2 ? sp->max : sp->model_sd;
        bench_json_values(json, parts[p], sp->n_values, names, v);
    }
    cli_json_end_object(json);
}

tseg_status bench_seeds_json(cli_json *json, const tseg_eval_loo *const *loos,
                             const bench_seeds *seeds, int32_t n_values, const char *const *names)
{
    tseg_eval_seed_spread sp[3];
    tseg_status status = fold_spreads(loos, seeds->n, sp);
    if (status != TSEG_OK) return status;
    cli_json_begin_object(json, "over_seeds");
    cli_json_begin_array(json, "seeds");
    for (int s = 0; s < seeds->n; s++)
        cli_json_int(json, NULL, seeds->seeds[s]);
    cli_json_end_array(json);
    for (int fold = 0; fold < 3; fold++)
        if (sp[fold].n_models > 0 || fold == 0)
            json_spread(json, fold_names[fold], &sp[fold], names);
    const tseg_eval_agg *agg = tseg_eval_loo_agg(loos[0]);
    cli_json_begin_object(json, "categories");
    for (int32_t c = 0; c < tseg_eval_agg_n_categories(agg); c++) {
        const char *name = NULL;
        double means[TSEG_EVAL_MAX_VALUES];
        int32_t n_models = 0;
        tseg_eval_agg_category(agg, c, &name, NULL, NULL);
        tseg_eval_seed_category(loos, seeds->n, name, means, &n_models);
        cli_json_begin_object(json, name);
        for (int32_t k = 0; k < n_values; k++)
            cli_json_number(json, value_name(names, k), means[k]);
        cli_json_int(json, "models", n_models);
        cli_json_end_object(json);
    }
    cli_json_end_object(json);
    cli_json_end_object(json);
    return TSEG_OK;
}

static void text_row(const char *name, const char *what, int32_t n_values, const double *v)
{
    printf("%-12s %-8s", name, what);
    for (int32_t k = 0; k < n_values; k++)
        printf(" %7.4f", v[k]);
    printf("\n");
}

tseg_status bench_seeds_text(const tseg_eval_loo *const *loos, const bench_seeds *seeds,
                             int32_t n_values, const char *const *names)
{
    tseg_eval_seed_spread sp[3];
    tseg_status status = fold_spreads(loos, seeds->n, sp);
    if (status != TSEG_OK) return status;
    printf("\nover seeds");
    for (int s = 0; s < seeds->n; s++)
        printf("%s%ld", s ? "," : " ", seeds->seeds[s]);
    printf(" (means of category means; model SD = pooled per-model SD between seeds)\n");
    printf("%-12s %-8s", "category", "");
    for (int32_t k = 0; k < n_values; k++)
        printf(" %7s", value_name(names, k));
    printf("\n");
    const tseg_eval_agg *agg = tseg_eval_loo_agg(loos[0]);
    for (int32_t c = 0; c < tseg_eval_agg_n_categories(agg); c++) {
        const char *name = NULL;
        double means[TSEG_EVAL_MAX_VALUES];
        tseg_eval_agg_category(agg, c, &name, NULL, NULL);
        tseg_eval_seed_category(loos, seeds->n, name, means, NULL);
        text_row(name, "mean", n_values, means);
    }
    for (int fold = 0; fold < 3; fold++) {
        if (fold > 0 && sp[fold].n_models == 0) continue;
        const char *name = fold == 0 ? "overall" : fold_names[fold];
        text_row(name, "mean", n_values, sp[fold].mean);
        text_row("", "min", n_values, sp[fold].min);
        text_row("", "max", n_values, sp[fold].max);
        text_row("", "model SD", n_values, sp[fold].model_sd);
    }
    return TSEG_OK;
}
