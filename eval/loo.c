/*
 * loo.c - the leave-one-out runner: run every model of a list through a caller's callback
 * (on the caller's worker pool or in order), keep each model's figures or failure in its own
 * slot, then aggregate in model order.
 *
 * The runner knows nothing of what a model run does (retrieval, transfer, labeling, reading
 * a segmentation): the benchmark commands supply that, and the store handles or indexes a
 * worker needs come with the pool. Aggregating only after every model ran, in the order the
 * models were added, makes the means independent of the number of threads and of the order
 * in which models finish.
 *
 * Invariant: a slot's state is EMPTY until set or fail; only SET slots enter the means.
 *
 * References: Chen et al. 2009, Sec. 3.5 (per model, per category, over categories); method
 * paper Sec. 5 (each model is left out of the database it is processed against).
 */
#include "tseg_eval.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef enum slot_state { SLOT_EMPTY, SLOT_SET, SLOT_FAILED } slot_state;

typedef struct loo_model {
    char *name;
    char *category; /* NULL when none */
    slot_state state;
    double values[TSEG_EVAL_MAX_VALUES];
    char message[TSEG_ERROR_MSG_SIZE];
} loo_model;

struct tseg_eval_loo {
    int32_t n_values;
    tseg_vec models; /* loo_model, in the order added */
    tseg_eval_agg *agg;
    tseg_eval_accum model_mean;
    int32_t n_ok, n_failed;
};

static loo_model *slot(const tseg_eval_loo *loo, int32_t i)
{
    return &TSEG_VEC_AT(&loo->models, loo_model, (size_t)i);
}

tseg_status tseg_eval_loo_create(int32_t n_values, tseg_eval_loo **out_loo)
{
    if (!out_loo) return TSEG_INVAL;
    *out_loo = NULL;
    if (n_values < 1 || n_values > TSEG_EVAL_MAX_VALUES) return TSEG_INVAL;
    tseg_eval_loo *loo = tseg_calloc(1, sizeof *loo);
    if (!loo) return TSEG_NOMEM;
    loo->n_values = n_values;
    tseg_vec_init(&loo->models, sizeof(loo_model));
    tseg_eval_accum_init(&loo->model_mean, n_values);
    if (tseg_eval_agg_create(n_values, &loo->agg) != TSEG_OK) {
        tseg_vec_free(&loo->models);
        tseg_free(loo);
        return TSEG_NOMEM;
    }
    *out_loo = loo;
    return TSEG_OK;
}

void tseg_eval_loo_destroy(tseg_eval_loo *loo)
{
    if (!loo) return;
    for (size_t i = 0; i < loo->models.size; i++) {
        tseg_free(TSEG_VEC_AT(&loo->models, loo_model, i).name);
        tseg_free(TSEG_VEC_AT(&loo->models, loo_model, i).category);
    }
    tseg_vec_free(&loo->models);
    tseg_eval_agg_destroy(loo->agg);
    tseg_free(loo);
}

tseg_status tseg_eval_loo_add(tseg_eval_loo *loo, const char *name, const char *category,
                              int32_t *out_index)
{
    loo_model m;
    memset(&m, 0, sizeof m);
    m.name = tseg_strdup(name ? name : "?");
    m.category = category ? tseg_strdup(category) : NULL;
    for (int32_t k = 0; k < TSEG_EVAL_MAX_VALUES; k++)
        m.values[k] = NAN;
    if (!m.name || (category && !m.category) || tseg_vec_push(&loo->models, &m) != TSEG_OK) {
        tseg_free(m.name);
        tseg_free(m.category);
        return TSEG_NOMEM;
    }
    if (out_index) *out_index = (int32_t)loo->models.size - 1;
    return TSEG_OK;
}

void tseg_eval_loo_set(tseg_eval_loo *loo, int32_t i, const double *values)
{
    loo_model *m = slot(loo, i);
    memcpy(m->values, values, (size_t)loo->n_values * sizeof *values);
    m->message[0] = 0;
    m->state = SLOT_SET;
}

void tseg_eval_loo_fail(tseg_eval_loo *loo, int32_t i, const char *message)
{
    loo_model *m = slot(loo, i);
    snprintf(m->message, sizeof m->message, "%s", message && message[0] ? message : "failed");
    m->state = SLOT_FAILED;
}

tseg_status tseg_eval_loo_finish(tseg_eval_loo *loo, const tseg_reporter *rep)
{
    for (int32_t i = 0; i < (int32_t)loo->models.size; i++) {
        loo_model *m = slot(loo, i);
        if (m->state != SLOT_SET) {
            if (m->state == SLOT_EMPTY) snprintf(m->message, sizeof m->message, "not run");
            loo->n_failed++;
            tseg_report_log(rep, TSEG_LOG_WARN, "model %s: %s", m->name, m->message);
            continue;
        }
        if (tseg_eval_agg_add(loo->agg, m->category, m->values) != TSEG_OK) return TSEG_NOMEM;
        tseg_eval_accum_add(&loo->model_mean, m->values);
        loo->n_ok++;
    }
    return TSEG_OK;
}

void tseg_eval_loo_params_init(tseg_eval_loo_params *params)
{
    memset(params, 0, sizeof *params);
    params->stage = "leave-one-out";
}

/* What a job needs to run one model and record its outcome. */
typedef struct loo_job {
    tseg_eval_loo *loo;
    tseg_eval_loo_model_fn run;
    void *user;
} loo_job;

static void run_job(void *job_user, void *worker, int32_t i)
{
    loo_job *job = job_user;
    double values[TSEG_EVAL_MAX_VALUES];
    for (int32_t k = 0; k < TSEG_EVAL_MAX_VALUES; k++)
        values[k] = NAN;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status status = job->run(job->user, worker, i, values, &err);
    if (status == TSEG_OK)
        tseg_eval_loo_set(job->loo, i, values);
    else
        tseg_eval_loo_fail(job->loo, i, err.msg[0] ? err.msg : tseg_status_str(status));
}

tseg_status tseg_eval_loo_run(tseg_eval_loo *loo, const tseg_eval_loo_params *params,
                              tseg_eval_loo_model_fn run, void *user, tseg_error *err)
{
    tseg_eval_loo_params defaults;
    if (!params) {
        tseg_eval_loo_params_init(&defaults);
        params = &defaults;
    }
    loo_job job = {loo, run, user};
    int32_t n = (int32_t)loo->models.size;
    if (params->pool) {
        tseg_status status = params->pool(params->pool_user, n, run_job, &job, err);
        if (status != TSEG_OK) return status;
    } else {
        for (int32_t i = 0; i < n; i++) {
            run_job(&job, NULL, i);
            if (tseg_report_progress(params->reporter, params->stage, i + 1, n) != 0)
                return tseg_error_set(err, TSEG_CANCELED, "%s: canceled", params->stage);
        }
    }
    if (tseg_eval_loo_finish(loo, params->reporter) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    return TSEG_OK;
}

int32_t tseg_eval_loo_n_models(const tseg_eval_loo *loo)
{
    return (int32_t)loo->models.size;
}

int32_t tseg_eval_loo_n_ok(const tseg_eval_loo *loo)
{
    return loo->n_ok;
}

int32_t tseg_eval_loo_n_failed(const tseg_eval_loo *loo)
{
    return loo->n_failed;
}

const char *tseg_eval_loo_name(const tseg_eval_loo *loo, int32_t i)
{
    return slot(loo, i)->name;
}

const char *tseg_eval_loo_category(const tseg_eval_loo *loo, int32_t i)
{
    return slot(loo, i)->category;
}

int tseg_eval_loo_ok(const tseg_eval_loo *loo, int32_t i)
{
    return slot(loo, i)->state == SLOT_SET;
}

const double *tseg_eval_loo_values(const tseg_eval_loo *loo, int32_t i)
{
    return slot(loo, i)->values;
}

const char *tseg_eval_loo_message(const tseg_eval_loo *loo, int32_t i)
{
    const loo_model *m = slot(loo, i);
    return m->state == SLOT_SET ? NULL : m->message[0] ? m->message : NULL;
}

const tseg_eval_agg *tseg_eval_loo_agg(const tseg_eval_loo *loo)
{
    return loo->agg;
}

void tseg_eval_loo_model_mean(const tseg_eval_loo *loo, double *out_means)
{
    tseg_eval_accum_mean(&loo->model_mean, out_means);
}

tseg_status tseg_eval_loo_overall(const tseg_eval_loo *loo, const unsigned char *include,
                                  double *out_means, int32_t *out_n_models)
{
    tseg_eval_agg *agg = NULL;
    if (tseg_eval_agg_create(loo->n_values, &agg) != TSEG_OK) return TSEG_NOMEM;
    int32_t n = 0;
    for (int32_t i = 0; i < (int32_t)loo->models.size; i++) {
        const loo_model *m = slot(loo, i);
        if (m->state != SLOT_SET || (include && !include[i])) continue;
        if (tseg_eval_agg_add(agg, m->category, m->values) != TSEG_OK) {
            tseg_eval_agg_destroy(agg);
            return TSEG_NOMEM;
        }
        n++;
    }
    tseg_eval_agg_overall(agg, out_means);
    tseg_eval_agg_destroy(agg);
    if (out_n_models) *out_n_models = n;
    return TSEG_OK;
}
