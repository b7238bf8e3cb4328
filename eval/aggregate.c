/*
 * aggregate.c - the benchmark's means: over the pairs of a model, over the models of a
 * category, over the categories of the dataset, each skipping undefined (NaN) values.
 *
 * Averaging in three levels keeps models with many human segmentations and categories with
 * many models from weighing more (Sec. 3.5). NaN is the one sentinel for "undefined" (e.g. CD
 * when a segmentation has no cut): it is left out of every mean it would enter, and a mean
 * with nothing to average is NaN itself.
 *
 * Invariant: categories are kept in the order they were first added; names are owned copies.
 *
 * References: Chen et al. 2009, Sec. 3.5 (averages computed first within each model, then
 * within each object category, then across the database).
 */
#include "tseg_eval.h"

#include <math.h>
#include <string.h>

void tseg_eval_accum_init(tseg_eval_accum *acc, int32_t n_values)
{
    memset(acc, 0, sizeof *acc);
    if (n_values < 0) n_values = 0;
    if (n_values > TSEG_EVAL_MAX_VALUES) n_values = TSEG_EVAL_MAX_VALUES;
    acc->n_values = n_values;
}

void tseg_eval_accum_add(tseg_eval_accum *acc, const double *values)
{
    for (int32_t k = 0; k < acc->n_values; k++) {
        if (isnan(values[k])) continue;
        acc->sum[k] += values[k];
        acc->count[k]++;
    }
}

void tseg_eval_accum_mean(const tseg_eval_accum *acc, double *out_means)
{
    for (int32_t k = 0; k < acc->n_values; k++)
        out_means[k] = acc->count[k] ? acc->sum[k] / (double)acc->count[k] : NAN;
}

typedef struct category {
    char *name;
    tseg_eval_accum acc;
    int32_t n_models;
} category;

struct tseg_eval_agg {
    int32_t n_values;
    int32_t n_models;
    tseg_vec categories; /* category */
};

tseg_status tseg_eval_agg_create(int32_t n_values, tseg_eval_agg **out_agg)
{
    if (!out_agg) return TSEG_INVAL;
    *out_agg = NULL;
    if (n_values < 1 || n_values > TSEG_EVAL_MAX_VALUES) return TSEG_INVAL;
    tseg_eval_agg *agg = tseg_calloc(1, sizeof *agg);
    if (!agg) return TSEG_NOMEM;
    agg->n_values = n_values;
    tseg_vec_init(&agg->categories, sizeof(category));
    *out_agg = agg;
    return TSEG_OK;
}

void tseg_eval_agg_destroy(tseg_eval_agg *agg)
{
    if (!agg) return;
    for (size_t i = 0; i < agg->categories.size; i++)
        tseg_free(TSEG_VEC_AT(&agg->categories, category, i).name);
    tseg_vec_free(&agg->categories);
    tseg_free(agg);
}

tseg_status tseg_eval_agg_add(tseg_eval_agg *agg, const char *category_name, const double *values)
{
    if (!agg || !values) return TSEG_INVAL;
    const char *name = category_name ? category_name : "(uncategorized)";
    category *c = NULL;
    for (size_t i = 0; i < agg->categories.size; i++) {
        category *k = &TSEG_VEC_AT(&agg->categories, category, i);
        if (!strcmp(k->name, name)) c = k;
    }
    if (!c) {
        category fresh;
        memset(&fresh, 0, sizeof fresh);
        fresh.name = tseg_strdup(name);
        if (!fresh.name) return TSEG_NOMEM;
        tseg_eval_accum_init(&fresh.acc, agg->n_values);
        if (tseg_vec_push(&agg->categories, &fresh) != TSEG_OK) {
            tseg_free(fresh.name);
            return TSEG_NOMEM;
        }
        c = &TSEG_VEC_AT(&agg->categories, category, agg->categories.size - 1);
    }
    tseg_eval_accum_add(&c->acc, values);
    c->n_models++;
    agg->n_models++;
    return TSEG_OK;
}

int32_t tseg_eval_agg_n_models(const tseg_eval_agg *agg)
{
    return agg->n_models;
}

int32_t tseg_eval_agg_n_values(const tseg_eval_agg *agg)
{
    return agg->n_values;
}

int32_t tseg_eval_agg_n_categories(const tseg_eval_agg *agg)
{
    return (int32_t)agg->categories.size;
}

void tseg_eval_agg_category(const tseg_eval_agg *agg, int32_t k, const char **out_name,
                            double *out_means, int32_t *out_n_models)
{
    const category *c = &TSEG_VEC_AT(&agg->categories, category, (size_t)k);
    if (out_name) *out_name = c->name;
    if (out_means) tseg_eval_accum_mean(&c->acc, out_means);
    if (out_n_models) *out_n_models = c->n_models;
}

void tseg_eval_agg_overall(const tseg_eval_agg *agg, double *out_means)
{
    tseg_eval_accum over;
    tseg_eval_accum_init(&over, agg->n_values);
    for (size_t i = 0; i < agg->categories.size; i++) {
        double means[TSEG_EVAL_MAX_VALUES];
        tseg_eval_accum_mean(&TSEG_VEC_AT(&agg->categories, category, i).acc, means);
        tseg_eval_accum_add(&over, means);
    }
    tseg_eval_accum_mean(&over, out_means);
}

/* ---------------------------------------------------------------- spread over seeds */

static int runners_match(const tseg_eval_loo *const *loos, int32_t n_seeds)
{
    if (!loos || n_seeds < 1 || !loos[0]) return 0;
    for (int32_t s = 1; s < n_seeds; s++) {
        if (!loos[s] || tseg_eval_loo_n_models(loos[s]) != tseg_eval_loo_n_models(loos[0]))
            return 0;
    }
    return 1;
}

/* Each model's sample variance between seeds, averaged over the models that have value k
   under every seed; out_sd [n_values] its square root; *out_n_models the models included
   that ran under every seed. */
static void model_spread(const tseg_eval_loo *const *loos, int32_t n_seeds,
                         const unsigned char *include, int32_t n_values, double *out_sd,
                         int32_t *out_n_models)
{
    tseg_eval_accum var;
    tseg_eval_accum_init(&var, n_values);
    int32_t n_models = tseg_eval_loo_n_models(loos[0]);
    *out_n_models = 0;
    for (int32_t i = 0; i < n_models; i++) {
        if (include && !include[i]) continue;
        int all_ok = 1;
        for (int32_t s = 0; s < n_seeds; s++)
            all_ok &= tseg_eval_loo_ok(loos[s], i) != 0;
        *out_n_models += all_ok;
        double v[TSEG_EVAL_MAX_VALUES];
        for (int32_t k = 0; k < n_values; k++) {
            double sum = 0, sum_sq = 0;
            int32_t n = 0;
            for (int32_t s = 0; s < n_seeds; s++) {
                if (!tseg_eval_loo_ok(loos[s], i)) continue;
                double x = tseg_eval_loo_values(loos[s], i)[k];
                if (isnan(x)) continue;
                sum += x;
                sum_sq += x * x;
                n++;
            }
            if (n < n_seeds) {
                v[k] = NAN;
            } else if (n_seeds == 1) {
                v[k] = 0;
            } else {
                double mean = sum / n, ss = sum_sq - n * mean * mean;
                v[k] = (ss > 0 ? ss : 0) / (n - 1);
            }
        }
        tseg_eval_accum_add(&var, v);
    }
    tseg_eval_accum_mean(&var, out_sd);
    for (int32_t k = 0; k < n_values; k++)
        out_sd[k] = sqrt(out_sd[k]);
}

tseg_status tseg_eval_seed_spread_compute(const tseg_eval_loo *const *loos, int32_t n_seeds,
                                          const unsigned char *include, tseg_eval_seed_spread *out)
{
    if (!out || !runners_match(loos, n_seeds)) return TSEG_INVAL;
    memset(out, 0, sizeof *out);
    int32_t n_values = tseg_eval_agg_n_values(tseg_eval_loo_agg(loos[0]));
    for (int32_t s = 1; s < n_seeds; s++)
        if (tseg_eval_agg_n_values(tseg_eval_loo_agg(loos[s])) != n_values) return TSEG_INVAL;
    out->n_seeds = n_seeds;
    out->n_values = n_values;
    tseg_eval_accum over;
    tseg_eval_accum_init(&over, n_values);
    for (int32_t k = 0; k < n_values; k++) {
        out->min[k] = NAN;
        out->max[k] = NAN;
    }
    for (int32_t s = 0; s < n_seeds; s++) {
        double v[TSEG_EVAL_MAX_VALUES];
        if (tseg_eval_loo_overall(loos[s], include, v, NULL) != TSEG_OK) return TSEG_NOMEM;
        tseg_eval_accum_add(&over, v);
        for (int32_t k = 0; k < n_values; k++) {
            if (isnan(v[k])) continue;
            if (isnan(out->min[k]) || v[k] < out->min[k]) out->min[k] = v[k];
            if (isnan(out->max[k]) || v[k] > out->max[k]) out->max[k] = v[k];
        }
    }
    tseg_eval_accum_mean(&over, out->mean);
    model_spread(loos, n_seeds, include, n_values, out->model_sd, &out->n_models);
    return TSEG_OK;
}

void tseg_eval_seed_category(const tseg_eval_loo *const *loos, int32_t n_seeds, const char *name,
                             double *out_means, int32_t *out_n_models)
{
    const tseg_eval_agg *first = tseg_eval_loo_agg(loos[0]);
    tseg_eval_accum acc;
    tseg_eval_accum_init(&acc, first->n_values);
    if (out_n_models) *out_n_models = 0;
    for (int32_t s = 0; s < n_seeds; s++) {
        const tseg_eval_agg *agg = tseg_eval_loo_agg(loos[s]);
        for (size_t c = 0; c < agg->categories.size; c++) {
            const category *k = &TSEG_VEC_AT(&agg->categories, category, c);
            if (strcmp(k->name, name)) continue;
            double means[TSEG_EVAL_MAX_VALUES];
            tseg_eval_accum_mean(&k->acc, means);
            tseg_eval_accum_add(&acc, means);
            if (s == 0 && out_n_models) *out_n_models = k->n_models;
        }
    }
    tseg_eval_accum_mean(&acc, out_means);
}
