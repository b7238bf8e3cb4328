/*
 * transfer_cli.h - pieces shared by the transfer subcommands (segment, label, bench segment,
 * bench label): output writers, the JSON record of a transfer, model lists, the start of one
 * mesh's transfer, and the worker pool that runs leave-one-out models on threads (one store
 * handle and index per thread) or the meshes of a batch (one shared store and index, used
 * under a lock).
 */
#ifndef TSEG_TRANSFER_CLI_H
#define TSEG_TRANSFER_CLI_H

#include "cli_int.h"
#include "tseg_index.h"
#include "tseg_segment.h"

#include <pthread.h>
#include <stdint.h>

/* A well-spread colour for id (golden-angle hue); rgb[3]. */
void transfer_cli_color(int32_t id, uint8_t *rgb);

/* Write a .seg file: one line per face, its segment id (written whole or not at all:
   cli_outfile_open). transfer_cli_print_seg writes the same lines to out. */
void transfer_cli_print_seg(FILE *out, const int32_t *face_segment, int32_t n_faces);
tseg_status transfer_cli_write_seg(const char *path, const int32_t *face_segment, int32_t n_faces,
                                   tseg_error *err);

/* Read a .seg file for a mesh of n_faces faces: *out [n_faces] (tseg_free), *out_n_segments. */
tseg_status transfer_cli_read_seg(const char *path, int32_t n_faces, int32_t **out,
                                  int32_t *out_n_segments, tseg_error *err);

/*
 * Write a labels file in the labeled-PSB format: for every label that occurs, a line with its
 * name and a line with the 1-based indices of its faces (written whole or not at all);
 * transfer_cli_print_labels writes the same to out.
 */
void transfer_cli_print_labels(FILE *out, const int32_t *face_label, int32_t n_faces,
                               char *const *label_names, int32_t n_labels);
tseg_status transfer_cli_write_labels(const char *path, const int32_t *face_label,
                                      int32_t n_faces, char *const *label_names, int32_t n_labels,
                                      tseg_error *err);

/*
 * Coloured PLY: one colour per id in face_ids [n_faces] (tseg_view_color), and its legend
 * beside it as path + ".json" (tseg_view_write_legend): the segment or, with label_names
 * [n_labels] (NULL for segments), the label each colour stands for.
 */
tseg_status transfer_cli_write_ply(const tseg_mesh *mesh, const int32_t *face_ids,
                                   char *const *label_names, int32_t n_labels, const char *path,
                                   tseg_error *err);

/*
 * The view page of a transfer (tseg_view_write_html) at path: the segmentation tx->face_segment
 * and, when labels is non-zero, the labeling tx->face_label beside it. mesh_path names the
 * page and the panels.
 */
tseg_status transfer_cli_write_html(const tseg_mesh *mesh, const tseg_transfer *tx, int labels,
                                    const char *mesh_path, const char *path, tseg_error *err);

/* The fields every transfer JSON carries: counts, retrieved shapes, ks, per-stage seconds,
   selection status, warnings (inside the current object). */
void transfer_cli_json_transfer(cli_json *json, const tseg_transfer *tx);


/*
 * Set one transfer parameter from "key=value" (e.g. "select.alpha=2", "sparse.lambda=0.01",
 * "energy_quantile=0.3"); the keys are listed by transfer_cli_param_help. Returns 0, or -1
 * with a message in err for an unknown key or a bad value.
 */
int transfer_cli_set_param(tseg_transfer_params *params, const char *assignment, tseg_error *err);
/* One line per settable key, for --help. */
void transfer_cli_param_help(FILE *out);
/* Validate --param KEY=VALUE assignments [n] before any work starts: on the first bad one
   print "<command>: <why>" and return non-zero. */
int transfer_cli_check_params(const char *command, const char *const *assignments, int n);

/* The most frequent of counts [n], the smallest on ties (the "mode of the human segment
   counts" of --k mode); 0 when n == 0. */
int32_t transfer_cli_mode(const int32_t *counts, int32_t n);

/* Median of values [n] (sorted in place); NaN when n == 0. */
double transfer_cli_median(double *values, int32_t n);

/*
 * Parse a model list "1-20,41,Human3": comma-separated names, and numeric ranges a-b that
 * expand to the names a..b. Returns an owned array of owned strings (free with
 * transfer_cli_free_names) or NULL on a syntax error (message in err).
 */
char **transfer_cli_parse_models(const char *text, int32_t *out_n, tseg_error *err);
void transfer_cli_free_names(char **names, int32_t n);

/* One worker's resources: its own store and index, or the process's shared ones (then
   db_lock is set, and every call on store or index must hold it: transfer_cli_lock_db). */
typedef struct transfer_worker {
    tseg_store *store;
    tseg_nn_index *index;
    pthread_mutex_t *db_lock; /* NULL: store and index are this worker's own */
    int id;
    int single_threaded; /* 1 in a pool of several workers: each transfer runs on one thread
                            (params.threads = 1), so the pool does not oversubscribe the CPUs */
} transfer_worker;

/* Take / release worker's database lock (no-op when the store is its own). */
void transfer_cli_lock_db(const transfer_worker *worker);
void transfer_cli_unlock_db(const transfer_worker *worker);

/*
 * Run job(user, worker, i) for i in 0..n_jobs-1 on n_threads threads (each opens its own
 * read-only store and index on db_path). Jobs are handed out in order; job results must be
 * written by the job into per-i slots so the output is deterministic. progress (may be NULL)
 * is called under a lock after every job. Returns TSEG_OK or the first open failure.
 */
typedef void (*transfer_job_fn)(void *user, transfer_worker *worker, int32_t i);
tseg_status transfer_cli_run_pool(const char *db_path, int n_threads, int32_t n_jobs,
                                  transfer_job_fn job, void *user, cli_state *state,
                                  const char *stage, tseg_error *err);
/*
 * The same pool on one store and index opened by the caller (read-only, opened once for the
 * process): every worker gets store and index with a db_lock and holds it for each call on
 * them (transfer_cli_worker_run does), so the database is read by one thread at a time while
 * the rest of the transfers run in parallel. No progress of its own.
 */
tseg_status transfer_cli_run_pool_shared(tseg_store *store, tseg_nn_index *index, int n_threads,
                                         int32_t n_jobs, transfer_job_fn job, void *user,
                                         tseg_error *err);


/*
 * The options the transfer commands share, parsed in one place. Always: the positional DB,
 * --seed S, --param KEY=VALUE (repeatable, validated with transfer_cli_check_params), --json,
 * -v, -q. With the bits of `accept`:
 *   TRANSFER_CLI_BENCH  --models LIST, --fold dev|test, --threads N (1..64), --per-model
 *   TRANSFER_CLI_K      --k auto|mode
 *   TRANSFER_CLI_MESH   a second positional MESH (required), --exclude NAME, --ply OUT.ply,
 *                       --html OUT.html
 *   TRANSFER_CLI_OUT    -o PATH
 *   TRANSFER_CLI_BATCH  like MESH, but every positional after DB is an input (a mesh, a
 *                       folder or @LIST: batch.h) kept in inputs [n_inputs], and --out-dir
 *                       DIR, -j/--jobs N (1..64, default 1), -r/--recursive; with --out-dir
 *                       anywhere on the line --ply takes no value (ply_path is then "")
 * Free with transfer_cli_opts_free (after TRANSFER_CLI_BATCH).
 * A command's own options go to extra(user, argc, argv, &i) first: it returns 1 when it
 * consumed argv[i] (and advanced i past any value), 0 when argv[i] is not its option, -1
 * after printing a usage error. extra may be NULL.
 */
#define TRANSFER_CLI_MAX_PARAMS 32
#define TRANSFER_CLI_BENCH 1u
#define TRANSFER_CLI_MESH 2u
#define TRANSFER_CLI_OUT 4u
#define TRANSFER_CLI_K 8u
#define TRANSFER_CLI_BATCH 16u
typedef struct transfer_cli_opts {
    const char *db_path;
    const char *mesh_path;   /* TRANSFER_CLI_MESH */
    const char *exclude;     /* --exclude NAME or NULL */
    const char *out_path;    /* -o or NULL */
    const char *ply_path;    /* --ply or NULL */
    const char *html_path;   /* --html or NULL */
    long max_faces;          /* --max-faces N (0 = no limit), -1 = the loader's default */
    const char *models_text; /* NULL = every model */
    int use_mode_k;          /* --k mode */
    long threads, seed;      /* defaults 2 and 1 */
    int json, per_model;
    int fold;                /* --fold: 0 every model, 1 dev (odd ids), 2 test (even ids) */
    const char *params[TRANSFER_CLI_MAX_PARAMS];
    int n_params;
    const char **inputs;     /* TRANSFER_CLI_BATCH: the positionals after DB [n_inputs] */
    int n_inputs;
    const char *out_dir;     /* --out-dir DIR or NULL */
    long jobs;               /* -j N, default 1 */
    int recursive;           /* -r */
    int ply_in_dir;          /* --out-dir given: --ply is a switch */
} transfer_cli_opts;

typedef int (*transfer_cli_extra_fn)(void *user, int argc, char **argv, int *i);

/* Returns 0, or TSEG_EXIT_USAGE after printing "<command>: <why>" (and usage to stderr). */
int transfer_cli_parse_opts(const char *command, unsigned accept, int argc, char **argv,
                            cli_state *state, transfer_cli_opts *opts, transfer_cli_extra_fn extra,
                            void *user, void (*usage)(FILE *out));
void transfer_cli_opts_free(transfer_cli_opts *opts);

/*
 * Resolve --exclude NAME to a stored shape id (0 when name is NULL). An unknown name prints
 * "<command>: --exclude: ..." and returns TSEG_NOTFOUND; other failures leave err set.
 */
tseg_status transfer_cli_exclude_id(tseg_store *store, const char *command, const char *name,
                                    int64_t *out_id, tseg_error *err);

/*
 * What segment and label read from the database, opened once for the process: the store
 * (opts->db_path, read-only), the --exclude id and the signature index (progress through
 * rep). On failure what was opened stays set for the caller to release; *out_usage_error = 1
 * when the failure is an unknown --exclude name (already reported on stderr).
 */
tseg_status transfer_cli_open_db(const transfer_cli_opts *opts, const char *command,
                                 const tseg_reporter *rep, tseg_store **out_store,
                                 tseg_nn_index **out_index, int64_t *out_exclude_id,
                                 int *out_usage_error, tseg_error *err);

/*
 * The models a benchmark runs on: the stored shapes named in models_text (NULL = every shape
 * with at least one segmentation of kind), in id order. Names not stored are reported on
 * stderr as warnings. *out_models [n] point into list (keep it alive); free with tseg_free.
 * TSEG_NOTFOUND when nothing matches.
 */
typedef struct transfer_cli_model {
    const char *name;
    const char *category; /* NULL when the shape has none */
    int64_t shape_id;
} transfer_cli_model;

tseg_status transfer_cli_select_models(tseg_store *store, const char *db_path,
                                       const char *command, const char *models_text, int fold,
                                       tseg_segmentation_kind kind, tseg_shape_list *list,
                                       transfer_cli_model **out_models, int32_t *out_n,
                                       tseg_error *err);

/*
 * The retrieve stage from the database: the retrieval request from tx->params (task, number
 * of shapes, category filter, spread quantile), tseg_index_retrieve with tx->signature
 * (prepare must have run), then tseg_transfer_retrieve. exclude_shape_id: leave-one-out.
 */
tseg_status transfer_cli_retrieve(tseg_transfer *tx, tseg_store *store,
                                  const tseg_nn_index *index, int64_t exclude_shape_id,
                                  const tseg_reporter *rep, tseg_error *err);
/* prepare, transfer_cli_retrieve, patches .. select, and label when with_labels != 0. */
tseg_status transfer_cli_run(tseg_transfer *tx, tseg_store *store, const tseg_nn_index *index,
                             int64_t exclude_shape_id, int with_labels, const tseg_reporter *rep,
                             tseg_error *err);
/* transfer_cli_retrieve / transfer_cli_run on a worker's store and index, holding its
   database lock for the database's part only. */
tseg_status transfer_cli_worker_retrieve(tseg_transfer *tx, const transfer_worker *worker,
                                         int64_t exclude_shape_id, const tseg_reporter *rep,
                                         tseg_error *err);
tseg_status transfer_cli_worker_run(tseg_transfer *tx, const transfer_worker *worker,
                                    int64_t exclude_shape_id, int with_labels,
                                    const tseg_reporter *rep, tseg_error *err);

/* ------------------------------------------------ one mesh of segment / label */

/* A mesh given on the command line and the transfer onto it. */
typedef struct transfer_cli_mesh {
    tseg_mesh mesh;
    tseg_transfer tx;
} transfer_cli_mesh;

/*
 * Load path (repaired: tseg_mesh_load_repaired; progress through rep, --max-faces from opts)
 * into out->mesh and initialise out->tx on it. The transfer's params: opts' seed, for
 * labeling when labeling is non-zero, select.fixed_k = fixed_k when > 0 (-k N), select.alpha
 * = alpha when >= 0 (--alpha A), then opts' --param assignments, and one thread per transfer
 * on a worker of a pool of several. out is zeroed first; free it with transfer_cli_mesh_free,
 * also on failure.
 */
tseg_status transfer_cli_mesh_begin(const transfer_cli_opts *opts, const transfer_worker *worker,
                                    const char *path, const tseg_reporter *rep, int labeling,
                                    int32_t fixed_k, double alpha, transfer_cli_mesh *out,
                                    tseg_error *err);

/*
 * The pictures of a transfer, each when its path is not NULL: the PLY at ply_path coloured by
 * face_ids [input faces] (transfer_cli_write_ply with label_names [n_labels], NULL for
 * segments) and the view page at html_path (transfer_cli_write_html; labels as there).
 */
tseg_status transfer_cli_mesh_write_views(const transfer_cli_mesh *tm, const int32_t *face_ids,
                                          char *const *label_names, int32_t n_labels,
                                          int labels, const char *mesh_path,
                                          const char *ply_path, const char *html_path,
                                          tseg_error *err);

void transfer_cli_mesh_free(transfer_cli_mesh *tm);

/* The --html, --exclude and --max-faces lines of segment's and label's --help. */
void transfer_cli_usage_mesh_options(FILE *out);

#endif /* TSEG_TRANSFER_CLI_H */
