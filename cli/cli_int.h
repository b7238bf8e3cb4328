/*
 * cli_int.h - shared pieces of the transeg subcommands: the command table, stderr logging and
 * progress bars, a small JSON writer, and argument helpers.
 *
 * Each subcommand lives in cli/cmd_<name>.c and has the signature
 *     int tseg_cli_<name>(int argc, char **argv);
 * where argv[0] is the subcommand name. It returns the process exit status:
 * 0 success, 1 failure, 2 usage error (also what --help-less misuse returns), 3 partial
 * success (some input skipped; see the summary).
 */
#ifndef TSEG_CLI_INT_H
#define TSEG_CLI_INT_H

#include "tseg_core.h"

#include <stdio.h>

#define TSEG_EXIT_OK 0
#define TSEG_EXIT_FAIL 1
#define TSEG_EXIT_USAGE 2
#define TSEG_EXIT_PARTIAL 3

int tseg_cli_ingest(int argc, char **argv);
int tseg_cli_query(int argc, char **argv);
int tseg_cli_segment(int argc, char **argv);
int tseg_cli_label(int argc, char **argv);
int tseg_cli_eval(int argc, char **argv);
int tseg_cli_analyze(int argc, char **argv);
int tseg_cli_bench(int argc, char **argv);
int tseg_cli_demo(int argc, char **argv);
int tseg_cli_generate(int argc, char **argv);
int tseg_cli_info(int argc, char **argv);
int tseg_cli_params(int argc, char **argv);
int tseg_cli_view(int argc, char **argv);
int tseg_cli_report(int argc, char **argv);

/* bench sub-subcommands (argv[0] = "retrieval", "segment", ...) */
int tseg_cli_bench_retrieval(int argc, char **argv);
int tseg_cli_bench_segment(int argc, char **argv);
int tseg_cli_bench_label(int argc, char **argv);
int tseg_cli_bench_invariance(int argc, char **argv);
int tseg_cli_bench_speed(int argc, char **argv);

/* ---- logging and progress on stderr ---- */

/* Global verbosity for the process (set by -v / -q); read by cli_log. */
typedef struct cli_state {
    int verbose; /* 0 normal, 1 -v, 2 -vv */
    int quiet;
    int is_tty; /* stderr is a terminal: draw a progress bar, else plain lines */
    double progress_started;
    double progress_last_draw;
    char progress_stage[64];
    struct cli_ticker *ticker; /* plain-line progress (not a terminal); common.c */
} cli_state;

/* Initialise a cli_state (detects the terminal). */
void cli_state_init(cli_state *state);

/* tseg_log_fn for a cli_state* user pointer: "transeg: warning: ..." on stderr. */
void cli_log(void *user, tseg_log_level level, const char *msg);

/*
 * tseg_progress_fn for a cli_state* user pointer: on a terminal a bar with count, rate and
 * ETA (redrawn at most 10 times a second); otherwise plain lines, at most and (while a stage
 * is under way, from a ticker thread that repeats the last count) at least every
 * CLI_PROGRESS_SECONDS, whether or not the total is known yet, and one at a stage's end.
 */
#define CLI_PROGRESS_SECONDS 10.0
int cli_progress(void *user, const char *stage, long done, long total);

/* End the current progress bar line (if any). */
void cli_progress_done(cli_state *state);

/* A reporter wired to the two functions above. */
tseg_reporter cli_reporter(cli_state *state);

/* printf to stderr with the "transeg: " prefix and a newline. */
void cli_errorf(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* ---- argument helpers ---- */

/* Does argv contain -h or --help? */
int cli_wants_help(int argc, char **argv);
/* The output flags every subcommand takes: --json (sets *json_out), -q / --quiet, -v /
   --verbose, -vv. Returns 1 when arg is one of them, 0 otherwise. */
int cli_parse_output_flag(cli_state *state, const char *arg, int *json_out);
/* The arguments of a command that takes one database and the output flags only
   ("<command> DB [--json] [-q] [-v]"): 0, or TSEG_EXIT_USAGE after printing
   "<command>: <why>" (and usage to stderr). */
int cli_parse_db_args(const char *command, int argc, char **argv, cli_state *state,
                      const char **out_db_path, int *out_json, void (*usage)(FILE *out));
/* Parse a whole decimal integer / double; 0 on success. */
int cli_parse_long(const char *text, long *out);
int cli_parse_double(const char *text, double *out);

/* ---- output files written whole or not at all (outfile.c) ---- */

/* The temporary name of path's output, "<path>.<pid>.tmp", into buf [size]. */
tseg_status cli_outfile_temp_name(const char *path, char *buf, size_t size, tseg_error *err);
/* Before any work: can path be written (its folder exists and takes a new file, path is not
   a folder)? Creates and removes the temporary file. TSEG_IO naming path and the reason. */
tseg_status cli_outfile_check(const char *path, tseg_error *err);
/* Open the temporary file of path for writing (its name into tmp [tmp_size]; "" when path is
   an existing non-regular file, e.g. /dev/null, written in place); NULL with err set. Finish
   with cli_outfile_commit or cli_outfile_abort. */
FILE *cli_outfile_open(const char *path, char *tmp, size_t tmp_size, tseg_error *err);
/* Close f and rename tmp over path; on any write error remove tmp and return TSEG_IO. */
tseg_status cli_outfile_commit(FILE *f, const char *tmp, const char *path, tseg_error *err);
/* Rename a temporary file written by other means (removed on failure; tmp "" : nothing). */
tseg_status cli_outfile_rename(const char *tmp, const char *path, tseg_error *err);
/* 1 when path is written in place (an existing non-regular file), not through a temporary. */
int cli_outfile_in_place(const char *path);
/* Close f (may be NULL) and remove tmp. */
void cli_outfile_abort(FILE *f, const char *tmp);

/* ---- JSON writer (no allocation; writes straight to a FILE) ---- */

typedef struct cli_json {
    FILE *out;
    int depth;
    int need_comma[32];
    int pretty;
} cli_json;

void cli_json_init(cli_json *json, FILE *out);
void cli_json_begin_object(cli_json *json, const char *key); /* key NULL inside arrays/top */
void cli_json_end_object(cli_json *json);
void cli_json_begin_array(cli_json *json, const char *key);
void cli_json_end_array(cli_json *json);
void cli_json_string(cli_json *json, const char *key, const char *value);
void cli_json_number(cli_json *json, const char *key, double value); /* NaN/inf -> null */
void cli_json_int(cli_json *json, const char *key, long long value);
void cli_json_bool(cli_json *json, const char *key, int value);
void cli_json_null(cli_json *json, const char *key);
/* Finish: newline at top level. */
void cli_json_finish(cli_json *json);

#endif /* TSEG_CLI_INT_H */
