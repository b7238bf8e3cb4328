/*
 * batch_run.c - running a batch plan (batch.h): the meshes go to the transfer pool's workers
 * (transfer_cli_run_pool_shared: one read-only store and index for the process, used under a
 * lock), each mesh's stdout is collected in memory and printed in input order as soon as the
 * meshes before it are done, so the output does not depend on the number of threads; one
 * progress line per mesh and a closing summary go to stderr.
 */
#include "batch.h"

#include <stdlib.h>
#include <string.h>

/* What became of one mesh. */
typedef struct item_result {
    char *text; /* its stdout (owned, from open_memstream) */
    size_t len;
    tseg_status status;
    char msg[TSEG_ERROR_MSG_SIZE];
    int done;
} item_result;

typedef struct runner {
    const batch_plan *plan;
    const batch_run_opts *opts;
    cli_state *state;
    batch_fn fn;
    void *user;
    item_result *results;
    pthread_mutex_t lock; /* results, stdout and the progress lines */
    int32_t n_done, next_print, n_printed;
    double started;
} runner;

static void format_elapsed(double s, char *buf, size_t size)
{
    long t = s > 0 ? (long)(s + 0.5) : 0;
    if (t >= 3600)
        snprintf(buf, size, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    else
        snprintf(buf, size, "%02ld:%02ld", t / 60, t % 60);
}

/* Print the finished meshes' stdout that are next in input order (lock held). */
static void print_ready(runner *r)
{
    while (r->next_print < r->plan->n && r->results[r->next_print].done) {
        item_result *res = &r->results[r->next_print++];
        size_t len = res->len;
        if (r->opts->json && r->plan->is_batch) {
            while (len > 0 && res->text[len - 1] == '\n')
                len--;
            if (len > 0) fputs(r->n_printed++ ? ",\n" : "\n", stdout);
        }
        if (len > 0) fwrite(res->text, 1, len, stdout);
        free(res->text);
        res->text = NULL;
        fflush(stdout);
    }
}

/* The JSON entry of a mesh that failed. */
static void failure_entry(runner *r, const batch_mesh *m, item_result *res)
{
    free(res->text);
    res->text = NULL;
    res->len = 0;
    FILE *out = open_memstream(&res->text, &res->len);
    if (!out) return;
    cli_json json;
    cli_json_init(&json, out);
    cli_json_begin_object(&json, NULL);
    cli_json_string(&json, r->opts->json_key, m->path);
    cli_json_string(&json, "error", res->msg);
    cli_json_end_object(&json);
    cli_json_finish(&json);
    fclose(out);
}

/* Does msg already start with "<path>:"? Then a line about path need not repeat it. */
static int names_path(const char *msg, const char *path)
{
    size_t n = strlen(path);
    return !strncmp(msg, path, n) && msg[n] == ':';
}

/* A batch's log: each message names its mesh (threads interleave them). */
typedef struct mesh_log {
    cli_state *state;
    const char *path;
} mesh_log;

static void log_with_mesh(void *user, tseg_log_level level, const char *msg)
{
    const mesh_log *ml = user;
    if (names_path(msg, ml->path)) {
        cli_log(ml->state, level, msg);
        return;
    }
    char buf[TSEG_ERROR_MSG_SIZE + 1024];
    snprintf(buf, sizeof buf, "%s: %s", ml->path, msg);
    cli_log(ml->state, level, buf);
}

static void job(void *user, transfer_worker *worker, int32_t i)
{
    runner *r = user;
    const batch_mesh *m = &r->plan->meshes[i];
    item_result *res = &r->results[i];
    const int single = !r->plan->is_batch;
    tseg_error err;
    tseg_error_clear(&err);
    batch_item item;
    memset(&item, 0, sizeof item);
    item.mesh = m;
    item.worker = worker;
    /* Stage progress bars only for one mesh: threads would interleave them. */
    tseg_reporter rep = cli_reporter(r->state);
    mesh_log ml = {r->state, m->path};
    if (!single) {
        rep.log = log_with_mesh;
        rep.progress = NULL;
        rep.user = &ml;
    }
    item.rep = &rep;
    double t0 = tseg_time_now();
    item.out = open_memstream(&res->text, &res->len);
    int main_on_stdout = m->out && !strcmp(m->out, "-");
    item.info = !main_on_stdout ? item.out : r->state->quiet ? NULL : stderr;
    tseg_status st =
        item.out ? r->fn(r->user, &item, &err) : tseg_error_set(&err, TSEG_NOMEM, "out of memory");
    if (item.out) fclose(item.out);
    double seconds = tseg_time_now() - t0;
    if (single) cli_progress_done(r->state);
    res->status = st;
    if (st != TSEG_OK) {
        snprintf(res->msg, sizeof res->msg, "%s", err.msg[0] ? err.msg : tseg_status_str(st));
        if (r->opts->json && !single) {
            failure_entry(r, m, res);
        } else {
            free(res->text); /* nothing half-printed for a mesh that failed */
            res->text = NULL;
            res->len = 0;
        }
    }

    pthread_mutex_lock(&r->lock);
    res->done = 1;
    r->n_done++;
    if (!single && (st != TSEG_OK || !r->state->quiet)) {
        char elapsed[32];
        format_elapsed(tseg_time_now() - r->started, elapsed, sizeof elapsed);
        if (st == TSEG_OK)
            fprintf(stderr, "transeg: %s %d/%d %s: %s (%.2f s, elapsed %s)\n", r->opts->command,
                    (int)r->n_done, (int)r->plan->n, m->path, item.note[0] ? item.note : "done",
                    seconds, elapsed);
        else if (names_path(res->msg, m->path))
            fprintf(stderr, "transeg: %s %d/%d failed: %s\n", r->opts->command, (int)r->n_done,
                    (int)r->plan->n, res->msg);
        else
            fprintf(stderr, "transeg: %s %d/%d %s: failed: %s\n", r->opts->command, (int)r->n_done,
                    (int)r->plan->n, m->path, res->msg);
    } else if (single && st != TSEG_OK) {
        cli_errorf("%s: %s", r->opts->command, res->msg);
    }
    print_ready(r);
    pthread_mutex_unlock(&r->lock);
}

/* The closing lines of a batch: which meshes failed and why, or how long it took. */
static void summary(const runner *r)
{
    int32_t n_failed = 0;
    for (int32_t i = 0; i < r->plan->n; i++)
        n_failed += r->results[i].status != TSEG_OK;
    const char *command = r->opts->command;
    if (n_failed > 0) {
        cli_errorf("%s: %d of %d meshes failed:", command, (int)n_failed, (int)r->plan->n);
        for (int32_t i = 0; i < r->plan->n; i++) {
            const char *path = r->plan->meshes[i].path, *msg = r->results[i].msg;
            if (r->results[i].status == TSEG_OK) continue;
            if (names_path(msg, path))
                fprintf(stderr, "transeg:   %s\n", msg);
            else
                fprintf(stderr, "transeg:   %s: %s\n", path, msg);
        }
    } else if (!r->state->quiet) {
        char elapsed[32];
        format_elapsed(tseg_time_now() - r->started, elapsed, sizeof elapsed);
        cli_errorf("%s: %d meshes done in %s", command, (int)r->plan->n, elapsed);
    }
}

int batch_run(const batch_plan *plan, tseg_store *store, tseg_nn_index *index,
              const batch_run_opts *opts, cli_state *state, batch_fn fn, void *user)
{
    runner r;
    memset(&r, 0, sizeof r);
    r.plan = plan;
    r.opts = opts;
    r.state = state;
    r.fn = fn;
    r.user = user;
    r.started = tseg_time_now();
    r.results = tseg_calloc((size_t)(plan->n > 0 ? plan->n : 1), sizeof *r.results);
    if (!r.results) {
        cli_errorf("%s: out of memory", opts->command);
        return TSEG_EXIT_FAIL;
    }
    pthread_mutex_init(&r.lock, NULL);
    const int json_array = opts->json && plan->is_batch;
    if (json_array) fputc('[', stdout);
    int n_jobs = opts->n_jobs < 1 ? 1 : opts->n_jobs;
    if (n_jobs > plan->n) n_jobs = plan->n;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status st = transfer_cli_run_pool_shared(store, index, n_jobs, plan->n, job, &r, &err);
    if (json_array) fputs(r.n_printed ? "\n]\n" : "]\n", stdout);
    fflush(stdout);
    int rc;
    if (st != TSEG_OK) {
        cli_errorf("%s: %s", opts->command, err.msg[0] ? err.msg : tseg_status_str(st));
        rc = TSEG_EXIT_FAIL;
    } else {
        int32_t n_failed = 0;
        for (int32_t i = 0; i < plan->n; i++)
            n_failed += r.results[i].status != TSEG_OK;
        if (plan->is_batch) summary(&r);
        rc = n_failed == 0 ? TSEG_EXIT_OK : n_failed < plan->n ? TSEG_EXIT_PARTIAL : TSEG_EXIT_FAIL;
    }
    for (int32_t i = 0; i < plan->n; i++)
        free(r.results[i].text);
    tseg_free(r.results);
    pthread_mutex_destroy(&r.lock);
    return rc;
}

int batch_run_transfer(const transfer_cli_opts *o, const batch_plan *plan,
                       const batch_run_opts *opts, cli_state *state, batch_fn fn, void *user,
                       int64_t *out_exclude_id)
{
    tseg_error err;
    tseg_error_clear(&err);
    tseg_reporter rep = cli_reporter(state);
    tseg_store *store = NULL;
    tseg_nn_index *index = NULL;
    int usage_error = 0, rc;
    if (transfer_cli_open_db(o, opts->command, &rep, &store, &index, out_exclude_id, &usage_error,
                             &err) != TSEG_OK) {
        cli_progress_done(state);
        if (usage_error) {
            rc = TSEG_EXIT_USAGE;
        } else {
            cli_errorf("%s: %s", opts->command, err.msg[0] ? err.msg : tseg_status_str(err.status));
            rc = TSEG_EXIT_FAIL;
        }
    } else {
        cli_progress_done(state);
        rc = batch_run(plan, store, index, opts, state, fn, user);
    }
    tseg_nn_index_destroy(index);
    tseg_store_close(store);
    return rc;
}
