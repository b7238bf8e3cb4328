/* Tests eval/loo.c: the leave-one-out runner over fake models with known figures: the
   per-category and dataset means, failures counted and reported in model order, and the same
   result whatever order or threads the pool runs the models in. */
#include "check.h"
#include "tseg_eval.h"

#include <math.h>
#include <pthread.h>
#include <string.h>

/* Six fake models: figures (i, 10 i), model 3 fails, model 4 has an undefined second value. */
#define N_FAKE 6
static const char *const fake_names[N_FAKE] = {"1", "2", "3", "4", "5", "6"};
static const char *const fake_categories[N_FAKE] = {"Cup", "Ant", "Cup", "Ant", NULL, "Cup"};

typedef struct fake {
    int calls[N_FAKE];
    void *workers[N_FAKE];
} fake;

static tseg_status run_fake(void *user, void *worker, int32_t i, double *out_values,
                            tseg_error *err)
{
    fake *f = user;
    f->calls[i]++;
    f->workers[i] = worker;
    if (i == 2) return tseg_error_set(err, TSEG_SOLVER, "no feasible selection");
    out_values[0] = (double)(i + 1);
    out_values[1] = i == 3 ? NAN : 10.0 * (i + 1);
    return TSEG_OK;
}

static tseg_eval_loo *make_loo(void)
{
    tseg_eval_loo *loo = NULL;
    CHECK_EQ(tseg_eval_loo_create(2, &loo), TSEG_OK);
    for (int32_t i = 0; i < N_FAKE; i++) {
        int32_t index = -1;
        CHECK_EQ(tseg_eval_loo_add(loo, fake_names[i], fake_categories[i], &index), TSEG_OK);
        CHECK_EQ(index, i);
    }
    return loo;
}

/* Collects the warnings the runner reports. */
typedef struct log_sink {
    int n;
    char lines[8][128];
} log_sink;

static void collect_log(void *user, tseg_log_level level, const char *msg)
{
    log_sink *sink = user;
    if (level == TSEG_LOG_WARN && sink->n < 8)
        snprintf(sink->lines[sink->n++], sizeof sink->lines[0], "%s", msg);
}

static void test_in_order(void)
{
    tseg_eval_loo *loo = make_loo();
    fake f;
    memset(&f, 0, sizeof f);
    log_sink sink;
    memset(&sink, 0, sizeof sink);
    tseg_reporter rep = {collect_log, NULL, &sink};
    tseg_eval_loo_params params;
    tseg_eval_loo_params_init(&params);
    params.reporter = &rep;
    tseg_error err;
    tseg_error_clear(&err);
    CHECK_EQ(tseg_eval_loo_run(loo, &params, run_fake, &f, &err), TSEG_OK);
    for (int32_t i = 0; i < N_FAKE; i++) {
        CHECK_EQ(f.calls[i], 1);
        CHECK(f.workers[i] == NULL);
    }
    CHECK_EQ(tseg_eval_loo_n_models(loo), N_FAKE);
    CHECK_EQ(tseg_eval_loo_n_ok(loo), 5);
    CHECK_EQ(tseg_eval_loo_n_failed(loo), 1);
    CHECK(!tseg_eval_loo_ok(loo, 2));
    CHECK(!strcmp(tseg_eval_loo_message(loo, 2), "no feasible selection"));
    CHECK(tseg_eval_loo_message(loo, 0) == NULL);
    CHECK_EQ(sink.n, 1);
    CHECK(!strcmp(sink.lines[0], "model 3: no feasible selection"));
    CHECK(!strcmp(tseg_eval_loo_name(loo, 4), "5"));
    CHECK(tseg_eval_loo_category(loo, 4) == NULL);
    CHECK_NEAR(tseg_eval_loo_values(loo, 5)[1], 60.0, 0);

    /* Categories in the order of first appearance among the models that succeeded. */
    const tseg_eval_agg *agg = tseg_eval_loo_agg(loo);
    CHECK_EQ(tseg_eval_agg_n_categories(agg), 3);
    CHECK_EQ(tseg_eval_agg_n_models(agg), 5);
    const char *name;
    double means[2];
    int32_t n;
    tseg_eval_agg_category(agg, 0, &name, means, &n);
    CHECK(!strcmp(name, "Cup")); /* models 1 and 6 (3 failed) */
    CHECK_EQ(n, 2);
    CHECK_NEAR(means[0], 3.5, 1e-15);
    CHECK_NEAR(means[1], 35.0, 1e-15);
    tseg_eval_agg_category(agg, 1, &name, means, &n);
    CHECK(!strcmp(name, "Ant")); /* models 2 and 4; 4's second value is undefined */
    CHECK_EQ(n, 2);
    CHECK_NEAR(means[0], 3.0, 1e-15);
    CHECK_NEAR(means[1], 20.0, 1e-15);
    tseg_eval_agg_category(agg, 2, &name, means, &n);
    CHECK(!strcmp(name, "(uncategorized)"));
    CHECK_NEAR(means[0], 5.0, 1e-15);
    double overall[2];
    tseg_eval_agg_overall(agg, overall);
    CHECK_NEAR(overall[0], (3.5 + 3.0 + 5.0) / 3, 1e-15);
    CHECK_NEAR(overall[1], (35.0 + 20.0 + 50.0) / 3, 1e-14);
    tseg_eval_loo_model_mean(loo, means);
    CHECK_NEAR(means[0], (1 + 2 + 4 + 5 + 6) / 5.0, 1e-15);
    CHECK_NEAR(means[1], (10 + 20 + 50 + 60) / 4.0, 1e-15);
    tseg_eval_loo_destroy(loo);
}

/* A pool that runs the jobs last to first, as threads finishing out of order would. */
static int reverse_worker;
static tseg_status reverse_pool(void *pool_user, int32_t n_jobs, tseg_eval_loo_job_fn job,
                                void *job_user, tseg_error *err)
{
    (void)pool_user;
    (void)err;
    for (int32_t i = n_jobs - 1; i >= 0; i--)
        job(job_user, &reverse_worker, i);
    return TSEG_OK;
}

/* A pool of two threads taking jobs in turn. */
typedef struct thread_pool {
    pthread_mutex_t lock;
    int32_t next, n_jobs;
    tseg_eval_loo_job_fn job;
    void *job_user;
    pthread_mutex_t call_lock; /* the fake counts calls without its own lock */
} thread_pool;

static void *pool_thread(void *arg)
{
    thread_pool *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        int32_t i = p->next < p->n_jobs ? p->next++ : -1;
        pthread_mutex_unlock(&p->lock);
        if (i < 0) return NULL;
        pthread_mutex_lock(&p->call_lock);
        p->job(p->job_user, p, i);
        pthread_mutex_unlock(&p->call_lock);
    }
}

static tseg_status threads_pool(void *pool_user, int32_t n_jobs, tseg_eval_loo_job_fn job,
                                void *job_user, tseg_error *err)
{
    (void)pool_user;
    (void)err;
    thread_pool p;
    memset(&p, 0, sizeof p);
    pthread_mutex_init(&p.lock, NULL);
    pthread_mutex_init(&p.call_lock, NULL);
    p.n_jobs = n_jobs;
    p.job = job;
    p.job_user = job_user;
    pthread_t t[2];
    for (int k = 0; k < 2; k++)
        pthread_create(&t[k], NULL, pool_thread, &p);
    for (int k = 0; k < 2; k++)
        pthread_join(t[k], NULL);
    pthread_mutex_destroy(&p.lock);
    pthread_mutex_destroy(&p.call_lock);
    return TSEG_OK;
}

static void check_same(const tseg_eval_loo *a, const tseg_eval_loo *b)
{
    CHECK_EQ(tseg_eval_loo_n_ok(a), tseg_eval_loo_n_ok(b));
    CHECK_EQ(tseg_eval_loo_n_failed(a), tseg_eval_loo_n_failed(b));
    const tseg_eval_agg *ga = tseg_eval_loo_agg(a), *gb = tseg_eval_loo_agg(b);
    CHECK_EQ(tseg_eval_agg_n_categories(ga), tseg_eval_agg_n_categories(gb));
    for (int32_t k = 0; k < tseg_eval_agg_n_categories(ga); k++) {
        const char *na, *nb;
        double ma[2], mb[2];
        tseg_eval_agg_category(ga, k, &na, ma, NULL);
        tseg_eval_agg_category(gb, k, &nb, mb, NULL);
        CHECK(!strcmp(na, nb));
        CHECK(!memcmp(ma, mb, sizeof ma)); /* bit for bit */
    }
    double oa[2], ob[2];
    tseg_eval_agg_overall(ga, oa);
    tseg_eval_agg_overall(gb, ob);
    CHECK(!memcmp(oa, ob, sizeof oa));
}

static void test_pools_give_the_same_result(void)
{
    tseg_eval_loo *plain = make_loo(), *reversed = make_loo(), *threaded = make_loo();
    fake f;
    memset(&f, 0, sizeof f);
    tseg_eval_loo_params params;
    tseg_eval_loo_params_init(&params);
    CHECK_EQ(tseg_eval_loo_run(plain, &params, run_fake, &f, NULL), TSEG_OK);
    params.pool = reverse_pool;
    memset(&f, 0, sizeof f);
    CHECK_EQ(tseg_eval_loo_run(reversed, &params, run_fake, &f, NULL), TSEG_OK);
    for (int32_t i = 0; i < N_FAKE; i++)
        CHECK(f.workers[i] == &reverse_worker);
    params.pool = threads_pool;
    memset(&f, 0, sizeof f);
    CHECK_EQ(tseg_eval_loo_run(threaded, &params, run_fake, &f, NULL), TSEG_OK);
    for (int32_t i = 0; i < N_FAKE; i++)
        CHECK_EQ(f.calls[i], 1);
    check_same(plain, reversed);
    check_same(plain, threaded);
    tseg_eval_loo_destroy(plain);
    tseg_eval_loo_destroy(reversed);
    tseg_eval_loo_destroy(threaded);
}

static tseg_status broken_pool(void *pool_user, int32_t n_jobs, tseg_eval_loo_job_fn job,
                               void *job_user, tseg_error *err)
{
    (void)pool_user;
    (void)n_jobs;
    (void)job;
    (void)job_user;
    return tseg_error_set(err, TSEG_DB, "cannot open the store");
}

static int stop_after_two(void *user, const char *stage, long done, long total)
{
    (void)user;
    CHECK(!strcmp(stage, "fake"));
    CHECK_EQ(total, N_FAKE);
    return done >= 2;
}

static void test_pool_error_and_cancel(void)
{
    tseg_eval_loo *loo = make_loo();
    fake f;
    memset(&f, 0, sizeof f);
    tseg_eval_loo_params params;
    tseg_eval_loo_params_init(&params);
    params.pool = broken_pool;
    tseg_error err;
    tseg_error_clear(&err);
    CHECK_EQ(tseg_eval_loo_run(loo, &params, run_fake, &f, &err), TSEG_DB);
    CHECK(!strcmp(err.msg, "cannot open the store"));
    tseg_eval_loo_destroy(loo);

    loo = make_loo();
    tseg_reporter rep = {NULL, stop_after_two, NULL};
    tseg_eval_loo_params_init(&params);
    params.reporter = &rep;
    params.stage = "fake";
    tseg_error_clear(&err);
    CHECK_EQ(tseg_eval_loo_run(loo, &params, run_fake, &f, &err), TSEG_CANCELED);
    CHECK_EQ(f.calls[2], 0);
    tseg_eval_loo_destroy(loo);
}

/* Results recorded by hand (as a streaming caller does), one model never recorded. */
static void test_manual_and_limits(void)
{
    tseg_eval_loo *loo = NULL;
    CHECK_EQ(tseg_eval_loo_create(0, &loo), TSEG_INVAL);
    CHECK_EQ(tseg_eval_loo_create(TSEG_EVAL_MAX_VALUES + 1, &loo), TSEG_INVAL);
    CHECK_EQ(tseg_eval_loo_create(1, &loo), TSEG_OK);
    double one = 1, three = 3;
    CHECK_EQ(tseg_eval_loo_add(loo, "a", "X", NULL), TSEG_OK);
    CHECK_EQ(tseg_eval_loo_add(loo, "b", "X", NULL), TSEG_OK);
    CHECK_EQ(tseg_eval_loo_add(loo, "c", "Y", NULL), TSEG_OK);
    tseg_eval_loo_set(loo, 1, &three);
    tseg_eval_loo_fail(loo, 0, NULL);
    tseg_eval_loo_set(loo, 0, &one); /* the last call wins */
    CHECK(isnan(tseg_eval_loo_values(loo, 2)[0]));
    CHECK_EQ(tseg_eval_loo_finish(loo, NULL), TSEG_OK);
    CHECK_EQ(tseg_eval_loo_n_ok(loo), 2);
    CHECK_EQ(tseg_eval_loo_n_failed(loo), 1);
    CHECK(!strcmp(tseg_eval_loo_message(loo, 2), "not run"));
    double overall;
    tseg_eval_agg_overall(tseg_eval_loo_agg(loo), &overall);
    CHECK_NEAR(overall, 2.0, 1e-15); /* Y has no model that succeeded: it is not a category */
    CHECK_EQ(tseg_eval_agg_n_categories(tseg_eval_loo_agg(loo)), 1);
    tseg_eval_loo_destroy(loo);
    tseg_eval_loo_destroy(NULL);
}

/* The fake models with their figures scaled (seed-to-seed variation). */
typedef struct scaled_fake {
    fake f;
    double scale;
} scaled_fake;

static tseg_status run_scaled(void *user, void *worker, int32_t i, double *out_values,
                              tseg_error *err)
{
    scaled_fake *sf = user;
    tseg_status status = run_fake(&sf->f, worker, i, out_values, err);
    out_values[0] *= sf->scale;
    out_values[1] *= sf->scale;
    return status;
}

static tseg_eval_loo *scaled_run(double scale)
{
    tseg_eval_loo *loo = make_loo();
    scaled_fake sf;
    memset(&sf, 0, sizeof sf);
    sf.scale = scale;
    CHECK_EQ(tseg_eval_loo_run(loo, NULL, run_scaled, &sf, NULL), TSEG_OK);
    return loo;
}

/* The mean of category means over a subset of the models (a fold), and the spread between
   seeds: mean, min and max of the overall figure, and the pooled per-model SD. */
static void test_subset_and_seed_spread(void)
{
    tseg_eval_loo *loo = make_loo();
    fake f;
    memset(&f, 0, sizeof f);
    CHECK_EQ(tseg_eval_loo_run(loo, NULL, run_fake, &f, NULL), TSEG_OK);
    /* odd names 1, 3, 5: model 3 failed, so Cup {1} and uncategorized {5} */
    const unsigned char odd[N_FAKE] = {1, 0, 1, 0, 1, 0};
    double means[2];
    int32_t n = -1;
    CHECK_EQ(tseg_eval_loo_overall(loo, odd, means, &n), TSEG_OK);
    CHECK_EQ(n, 2);
    CHECK_NEAR(means[0], (1.0 + 5.0) / 2, 1e-15);
    CHECK_EQ(tseg_eval_loo_overall(loo, NULL, means, &n), TSEG_OK);
    CHECK_EQ(n, 5);
    CHECK_NEAR(means[0], (3.5 + 3.0 + 5.0) / 3, 1e-15);
    const unsigned char none[N_FAKE] = {0};
    CHECK_EQ(tseg_eval_loo_overall(loo, none, means, &n), TSEG_OK);
    CHECK_EQ(n, 0);
    CHECK(isnan(means[0]));
    tseg_eval_loo_destroy(loo);

    /* Seeds scaling every figure by 1, 2, 3: overall x (1, 2, 3); model i's values
       (i, 2i, 3i) have sample SD i, so the pooled SD is sqrt(mean of i^2). */
    tseg_eval_loo *seeds[3] = {scaled_run(1), scaled_run(2), scaled_run(3)};
    tseg_eval_seed_spread sp;
    CHECK_EQ(tseg_eval_seed_spread_compute((const tseg_eval_loo *const *)seeds, 3, NULL, &sp),
             TSEG_OK);
    double base = (3.5 + 3.0 + 5.0) / 3;
    CHECK_EQ(sp.n_seeds, 3);
    CHECK_EQ(sp.n_values, 2);
    CHECK_EQ(sp.n_models, 5);
    CHECK_NEAR(sp.mean[0], 2 * base, 1e-14);
    CHECK_NEAR(sp.min[0], base, 1e-14);
    CHECK_NEAR(sp.max[0], 3 * base, 1e-14);
    CHECK_NEAR(sp.model_sd[0], sqrt((1.0 + 4 + 16 + 25 + 36) / 5), 1e-12);
    /* the second value: model 4 undefined, SDs 10 i over 1, 2, 5, 6 */
    CHECK_NEAR(sp.model_sd[1], sqrt((100.0 + 400 + 2500 + 3600) / 4), 1e-10);
    CHECK_EQ(tseg_eval_seed_spread_compute((const tseg_eval_loo *const *)seeds, 3, odd, &sp),
             TSEG_OK);
    CHECK_EQ(sp.n_models, 2);
    CHECK_NEAR(sp.mean[0], 2 * 3.0, 1e-14);
    CHECK_NEAR(sp.model_sd[0], sqrt((1.0 + 25) / 2), 1e-12);
    double cup[2];
    tseg_eval_seed_category((const tseg_eval_loo *const *)seeds, 3, "Cup", cup, &n);
    CHECK_EQ(n, 2);
    CHECK_NEAR(cup[0], 2 * 3.5, 1e-14);
    tseg_eval_seed_category((const tseg_eval_loo *const *)seeds, 3, "Bust", cup, &n);
    CHECK(isnan(cup[0]));

    /* One seed: no spread; runners that do not match are refused. */
    CHECK_EQ(tseg_eval_seed_spread_compute((const tseg_eval_loo *const *)seeds, 1, NULL, &sp),
             TSEG_OK);
    CHECK_NEAR(sp.model_sd[0], 0, 0);
    CHECK_NEAR(sp.min[0], sp.max[0], 0);
    tseg_eval_loo *other = NULL;
    CHECK_EQ(tseg_eval_loo_create(2, &other), TSEG_OK);
    const tseg_eval_loo *mixed[2] = {seeds[0], other};
    CHECK_EQ(tseg_eval_seed_spread_compute(mixed, 2, NULL, &sp), TSEG_INVAL);
    CHECK_EQ(tseg_eval_seed_spread_compute(mixed, 0, NULL, &sp), TSEG_INVAL);
    tseg_eval_loo_destroy(other);
    for (int s = 0; s < 3; s++)
        tseg_eval_loo_destroy(seeds[s]);
}

int main(void)
{
    RUN(test_in_order);
    RUN(test_pools_give_the_same_result);
    RUN(test_pool_error_and_cancel);
    RUN(test_manual_and_limits);
    RUN(test_subset_and_seed_spread);
    return check_report();
}
