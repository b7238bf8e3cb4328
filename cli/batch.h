/*
 * batch.h - many meshes in one run of segment, label or query: the inputs (mesh files,
 * folders, @lists) expanded into a plan with each mesh's output files, checked before any
 * work, and a runner that handles the meshes on worker threads sharing the process's one
 * read-only store and index, reports one line per mesh on stderr, prints every mesh's stdout
 * in input order, goes on past a mesh that fails and ends with a summary.
 *
 * Inputs, in order, each one of:
 *   a mesh file      taken as it is (a missing or bad one fails when it is loaded)
 *   a folder         its mesh files (.off .obj .ply .stl, any case; dot-files skipped),
 *                    sorted by name; with recursive also those of its sub-folders (sorted
 *                    by path; symbolic links followed, each folder visited once)
 *   @LIST            the paths in the text file LIST, one per line (relative to the current
 *                    folder, like the command line); blank lines and lines starting with #
 *                    skipped; a listed folder is expanded as above
 * A run is a batch (one JSON array entry per mesh, a progress line per mesh, exit 3 when
 * some meshes fail) unless it is exactly one mesh file given on the command line without
 * --out-dir; that single run prints what the one-mesh command always printed.
 */
#ifndef TSEG_CLI_BATCH_H
#define TSEG_CLI_BATCH_H

#include "transfer_cli.h"

/* One mesh of a run and where its results go. Strings owned by the plan. */
typedef struct batch_mesh {
    char *path;
    char *stem; /* the file name without folder and last extension: "Jack01" */
    char *out;  /* the main output file, "-" for stdout, NULL for none */
    char *ply;  /* the coloured PLY, or NULL */
} batch_mesh;

typedef struct batch_plan {
    batch_mesh *meshes;
    int32_t n;
    int is_batch; /* see above */
} batch_plan;

/*
 * Expand inputs [n_inputs] into plan->meshes (no outputs yet). 0, or TSEG_EXIT_FAIL after
 * printing "<command>: <why>" (a folder or list that cannot be read, a folder or list with
 * no mesh).
 */
int batch_plan_expand(const char *command, const char *const *inputs, int n_inputs, int recursive,
                      batch_plan *plan);

/*
 * The meshes of segment or label: refuse -o - with --json (both would write to stdout), expand
 * opts' inputs (batch_plan_expand) and refuse --html for more than one mesh. 0, or the exit
 * status after printing "<command>: <why>".
 */
int batch_plan_transfer_inputs(const char *command, const transfer_cli_opts *opts,
                               batch_plan *plan);

/* Where the outputs go (batch_plan_outputs). */
typedef struct batch_outputs {
    const char *out_dir;  /* --out-dir DIR or NULL; created when missing (one level) */
    const char *suffix;   /* DIR/<stem><suffix>: ".seg", "_labels.txt"; NULL: no main file */
    const char *out_path; /* -o FILE (one mesh only): a file or "-" */
    const char *ply_path; /* --ply FILE (one mesh), "" = DIR/<stem>.ply, NULL = none */
    int stdout_default;   /* a single run without -o writes the main output to stdout */
} batch_outputs;

/*
 * Give every mesh its output files and check them before any work: -o and --ply only for
 * one mesh, with --out-dir no two meshes of the same stem, every output file writable
 * (cli_outfile_check). 0, or the exit status after the message (TSEG_EXIT_USAGE for misuse,
 * TSEG_EXIT_FAIL for a path that cannot be written).
 */
int batch_plan_outputs(const char *command, batch_plan *plan, const batch_outputs *outputs);

void batch_plan_free(batch_plan *plan);

/* What one mesh's job gets and gives back. */
typedef struct batch_item {
    const batch_mesh *mesh;
    transfer_worker *worker;  /* the shared store and index (hold its lock to use them) */
    const tseg_reporter *rep; /* logging; stage progress only in a single run */
    FILE *out;                /* this mesh's stdout, printed in input order */
    FILE *info;               /* where a human summary goes: stdout, or stderr when the
                                 main output is on stdout (NULL with -q then) */
    char note[160];           /* a few words for the progress line: "7 segments" */
} batch_item;

/* One mesh's work: TSEG_OK, or a status with err naming what failed. Called concurrently for
   distinct meshes. */
typedef tseg_status (*batch_fn)(void *user, batch_item *item, tseg_error *err);

/* How to run a plan. */
typedef struct batch_run_opts {
    const char *command;  /* "segment" */
    int n_jobs;           /* threads (>= 1) */
    int json;             /* --json: the entries form an array in a batch */
    const char *json_key; /* the key naming the mesh in a failure's entry: "mesh" */
} batch_run_opts;

/*
 * Run fn on every mesh of plan on n_jobs threads sharing store and index. A batch prints a
 * line per mesh done on stderr ("transeg: segment 2/3 b.off: 7 segments, 1.20 s, elapsed
 * 00:03"; failures even with -q), the JSON entries as one array, and a summary; a failed mesh
 * becomes {"<json_key>": path, "error": message}. Returns the exit status: 0 when every mesh
 * succeeded, TSEG_EXIT_PARTIAL when some failed, TSEG_EXIT_FAIL when all did (a single run:
 * 0 or 1, the error printed as "transeg: <command>: <message>").
 */
int batch_run(const batch_plan *plan, tseg_store *store, tseg_nn_index *index,
              const batch_run_opts *opts, cli_state *state, batch_fn fn, void *user);

/*
 * segment's and label's run: open the database once (transfer_cli_open_db: the store
 * read-only, the --exclude id into *out_exclude_id before any job starts, the index), then
 * batch_run. Returns the exit status (TSEG_EXIT_USAGE for an unknown --exclude name).
 */
int batch_run_transfer(const transfer_cli_opts *o, const batch_plan *plan,
                       const batch_run_opts *opts, cli_state *state, batch_fn fn, void *user,
                       int64_t *out_exclude_id);

#endif /* TSEG_CLI_BATCH_H */
