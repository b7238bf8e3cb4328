/*
 * common.c - stderr logging, progress bars, argument helpers and the JSON writer shared by
 * all subcommands.
 */
#include "cli_int.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void cli_state_init(cli_state *state)
{
    memset(state, 0, sizeof *state);
    state->is_tty = isatty(STDERR_FILENO);
}

void cli_errorf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("transeg: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

void cli_log(void *user, tseg_log_level level, const char *msg)
{
    cli_state *state = user;
    if (state) {
        if (level == TSEG_LOG_DEBUG && state->verbose < 2) return;
        if (level == TSEG_LOG_INFO && (state->quiet || state->verbose < 1)) return;
        if (state->is_tty && state->progress_stage[0]) fputs("\r\033[K", stderr);
    }
    const char *tag = level == TSEG_LOG_ERROR  ? "error: "
                      : level == TSEG_LOG_WARN ? "warning: "
                                               : "";
    fprintf(stderr, "transeg: %s%s\n", tag, msg);
}

static void format_seconds(double s, char *buf, size_t size)
{
    if (!isfinite(s) || s < 0) {
        snprintf(buf, size, "--:--");
        return;
    }
    long t = (long)(s + 0.5);
    if (t >= 3600)
        snprintf(buf, size, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    else
        snprintf(buf, size, "%02ld:%02ld", t / 60, t % 60);
}

/*
 * Plain-line progress: the last line of the current stage, printed when CLI_PROGRESS_SECONDS
 * have passed since the previous one, by cli_progress or, between its calls, by a ticker
 * thread. The block is allocated once per cli_state and never freed: the detached ticker may
 * outlive the state (a command that returns without cli_progress_done).
 */
typedef struct cli_ticker {
    pthread_mutex_t lock;
    char line[256];
    double stage_started; /* of the current stage */
    double last_print;    /* 0: none in this stage yet */
    int active;           /* a stage is under way */
} cli_ticker;

static void ticker_print(cli_ticker *t, double now, const char *suffix)
{
    fprintf(stderr, "transeg: %s%s\n", t->line, suffix);
    fflush(stderr);
    t->last_print = now;
}

static void *ticker_main(void *arg)
{
    cli_ticker *t = arg;
    for (;;) {
        sleep(1);
        pthread_mutex_lock(&t->lock);
        double now = tseg_time_now();
        double since = t->last_print > 0 ? t->last_print : t->stage_started;
        if (t->active && now - since >= CLI_PROGRESS_SECONDS) {
            char suffix[64];
            char elapsed[32];
            format_seconds(now - t->stage_started, elapsed, sizeof elapsed);
            snprintf(suffix, sizeof suffix, "; still working at %s", elapsed);
            ticker_print(t, now, suffix);
        }
        pthread_mutex_unlock(&t->lock);
    }
    return NULL;
}

static void ticker_update(cli_state *state, const char *line, double now, int final)
{
    if (!state->ticker) {
        cli_ticker *t = calloc(1, sizeof *t);
        if (!t) return;
        pthread_mutex_init(&t->lock, NULL);
        pthread_t tid;
        if (pthread_create(&tid, NULL, ticker_main, t) == 0) pthread_detach(tid);
        state->ticker = t;
    }
    cli_ticker *t = state->ticker;
    pthread_mutex_lock(&t->lock);
    if (!t->active) {
        t->active = 1;
        t->stage_started = state->progress_started;
        t->last_print = 0;
    }
    snprintf(t->line, sizeof t->line, "%s", line);
    double since = t->last_print > 0 ? t->last_print : t->stage_started;
    if (final || now - since >= CLI_PROGRESS_SECONDS) ticker_print(t, now, "");
    if (final) t->active = 0;
    pthread_mutex_unlock(&t->lock);
}

int cli_progress(void *user, const char *stage, long done, long total)
{
    cli_state *state = user;
    if (!state || state->quiet) return 0;
    double now = tseg_time_now();
    if (strncmp(state->progress_stage, stage, sizeof state->progress_stage - 1) != 0) {
        cli_progress_done(state);
        snprintf(state->progress_stage, sizeof state->progress_stage, "%s", stage);
        state->progress_started = now;
        state->progress_last_draw = 0;
    }
    int final = total > 0 && done >= total;
    double elapsed = now - state->progress_started;
    double rate = elapsed > 0 ? (double)done / elapsed : 0;
    double eta = (rate > 0 && total > 0) ? (double)(total - done) / rate : -1;
    char eta_text[32], elapsed_text[32];
    format_seconds(eta, eta_text, sizeof eta_text);
    format_seconds(elapsed, elapsed_text, sizeof elapsed_text);
    if (state->is_tty) {
        if (!final && now - state->progress_last_draw < 0.1) return 0;
        state->progress_last_draw = now;
        int width = 30;
        int filled = total > 0 ? (int)((double)width * (double)done / (double)total) : 0;
        if (filled > width) filled = width;
        char bar[64];
        for (int i = 0; i < width; i++)
            bar[i] = i < filled ? '#' : '.';
        bar[width] = '\0';
        if (total > 0)
            fprintf(stderr, "\r\033[K%s [%s] %ld/%ld %.1f/s ETA %s", stage, bar, done, total, rate,
                    eta_text);
        else
            fprintf(stderr, "\r\033[K%s %ld %.1f/s %s", stage, done, rate, elapsed_text);
        if (final) cli_progress_done(state);
        fflush(stderr);
    } else {
        char line[sizeof state->progress_stage + 160];
        if (total > 0)
            snprintf(line, sizeof line, "%s %ld/%ld (%.1f/s, elapsed %s, ETA %s)", stage, done,
                     total, rate, elapsed_text, eta_text);
        else
            snprintf(line, sizeof line, "%s %ld so far (%.1f/s, elapsed %s)", stage, done, rate,
                     elapsed_text);
        ticker_update(state, line, now, final);
        if (final) state->progress_stage[0] = '\0';
    }
    return 0;
}

void cli_progress_done(cli_state *state)
{
    if (state->ticker) {
        pthread_mutex_lock(&state->ticker->lock);
        state->ticker->active = 0;
        pthread_mutex_unlock(&state->ticker->lock);
    }
    if (state->is_tty && state->progress_stage[0]) fputc('\n', stderr);
    state->progress_stage[0] = '\0';
}

tseg_reporter cli_reporter(cli_state *state)
{
    tseg_reporter rep = {cli_log, cli_progress, state};
    return rep;
}

int cli_wants_help(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) return 1;
    return 0;
}

int cli_parse_output_flag(cli_state *state, const char *arg, int *json_out)
{
    if (!strcmp(arg, "--json"))
        *json_out = 1;
    else if (!strcmp(arg, "-q") || !strcmp(arg, "--quiet"))
        state->quiet = 1;
    else if (!strcmp(arg, "-v") || !strcmp(arg, "--verbose"))
        state->verbose++;
    else if (!strcmp(arg, "-vv"))
        state->verbose += 2;
    else
        return 0;
    return 1;
}

int cli_parse_db_args(const char *command, int argc, char **argv, cli_state *state,
                      const char **out_db_path, int *out_json, void (*usage)(FILE *out))
{
    *out_db_path = NULL;
    for (int i = 1; i < argc; i++) {
        if (cli_parse_output_flag(state, argv[i], out_json)) continue;
        if (argv[i][0] == '-' && argv[i][1]) {
            cli_errorf("%s: unknown option '%s'", command, argv[i]);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        }
        if (*out_db_path) {
            cli_errorf("%s: unexpected argument '%s'", command, argv[i]);
            return TSEG_EXIT_USAGE;
        }
        *out_db_path = argv[i];
    }
    if (!*out_db_path) {
        cli_errorf("%s: need a database", command);
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    return 0;
}

int cli_parse_long(const char *text, long *out)
{
    if (!text || !*text) return -1;
    char *end = NULL;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || *end) return -1;
    *out = v;
    return 0;
}

int cli_parse_double(const char *text, double *out)
{
    if (!text || !*text) return -1;
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || *end || !isfinite(v)) return -1;
    *out = v;
    return 0;
}

/* ---- JSON ---- */

void cli_json_init(cli_json *json, FILE *out)
{
    memset(json, 0, sizeof *json);
    json->out = out;
}

static void json_escape(FILE *out, const char *s)
{
    fputc('"', out);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '"': fputs("\\\"", out); break;
        case '\\': fputs("\\\\", out); break;
        case '\n': fputs("\\n", out); break;
        case '\r': fputs("\\r", out); break;
        case '\t': fputs("\\t", out); break;
        default:
            if (*p < 0x20)
                fprintf(out, "\\u%04x", *p);
            else
                fputc(*p, out);
        }
    }
    fputc('"', out);
}

/* Comma before every member/element but the first; then the quoted key, if any. */
static void json_key(cli_json *json, const char *key)
{
    if (json->need_comma[json->depth]) fputc(',', json->out);
    json->need_comma[json->depth] = 1;
    if (key) {
        json_escape(json->out, key);
        fputc(':', json->out);
    }
}

void cli_json_string(cli_json *json, const char *key, const char *value)
{
    json_key(json, key);
    if (!value)
        fputs("null", json->out);
    else
        json_escape(json->out, value);
}

void cli_json_begin_object(cli_json *json, const char *key)
{
    json_key(json, key);
    fputc('{', json->out);
    if (json->depth < 31) json->depth++;
    json->need_comma[json->depth] = 0;
}

void cli_json_end_object(cli_json *json)
{
    fputc('}', json->out);
    if (json->depth > 0) json->depth--;
}

void cli_json_begin_array(cli_json *json, const char *key)
{
    json_key(json, key);
    fputc('[', json->out);
    if (json->depth < 31) json->depth++;
    json->need_comma[json->depth] = 0;
}

void cli_json_end_array(cli_json *json)
{
    fputc(']', json->out);
    if (json->depth > 0) json->depth--;
}

void cli_json_number(cli_json *json, const char *key, double value)
{
    json_key(json, key);
    if (!isfinite(value))
        fputs("null", json->out);
    else
        fprintf(json->out, "%.10g", value);
}

void cli_json_int(cli_json *json, const char *key, long long value)
{
    json_key(json, key);
    fprintf(json->out, "%lld", value);
}

void cli_json_bool(cli_json *json, const char *key, int value)
{
    json_key(json, key);
    fputs(value ? "true" : "false", json->out);
}

void cli_json_null(cli_json *json, const char *key)
{
    json_key(json, key);
    fputs("null", json->out);
}

void cli_json_finish(cli_json *json)
{
    fputc('\n', json->out);
    fflush(json->out);
}
