/*
 * cmd_bench_speed.c - `transeg bench speed DB`: the time a batch user pays per mesh, measured
 * the way they pay it.
 *
 * For every model of a fixed list the stored mesh is written to a temporary .off file and
 * `transeg segment DB MESH --json -q -o OUT.seg` is spawned as a separate process (this very
 * binary unless --binary names another), --repeat times. Each run's wall-clock time, its CPU
 * time (user + system, from wait4) and the per-stage seconds that the child reports in its
 * JSON are kept; per model the medians over the repeats are printed, and over the models the
 * medians of those. When --peer names a program it is timed on the same .off files in the same
 * run, interleaved with transeg's runs, as `PEER MESH.off OUT.seg` (bench/peer/ builds CGAL's
 * shape-diameter segmentation to that interface). Nothing here is scored; bench segment is
 * the quality benchmark.
 *
 * The default model list takes one model from each PSB category, with PSB 394 (the median
 * face count of the benchmark) for Fourleg.
 */
#define _DEFAULT_SOURCE /* wait4, P_tmpdir */
#include "transfer_cli.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define SPEED_DEFAULT_MODELS \
    "3,24,44,63,84,103,124,143,164,184,204,224,244,284,304,324,344,364,394"
#define SPEED_MAX_REPEAT 50

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg bench speed DB [options]\n\n"
            "Whole-process time of `transeg segment DB MESH -o OUT.seg` on stored meshes,\n"
            "each run a separate process: wall-clock and CPU (user + system) seconds and the\n"
            "per-stage seconds the run reports, as medians over the repeats and over the\n"
            "models.\n\n"
            "options:\n"
            "  --models LIST    these models (names, ranges: 1-20,41; default one per PSB\n"
            "                   category with 394 for Fourleg:\n"
            "                   " SPEED_DEFAULT_MODELS ")\n"
            "  --repeat N       runs per model and program (default 3)\n"
            "  --peer PATH      also time `PATH MESH.off OUT.seg` on the same meshes\n"
            "                   (bench/peer/build.sh builds CGAL's SDF segmentation)\n"
            "  --binary PATH    the transeg binary to time (default: this one)\n"
            "  --seed S         random seed passed to segment (default 1)\n"
            "  --json           results as JSON on stdout\n"
            "  -v, -q           more / less logging on stderr\n");
}

/* One program's medians on one model. */
typedef struct timing {
    double wall, cpu;
    double stages[TSEG_STAGE_COUNT];
    int ok;
} timing;

typedef struct model_times {
    const char *name;
    int32_t n_faces;
    timing self, peer;
} model_times;

typedef struct speed_opts {
    long repeat;
    const char *peer;
    const char *binary;
} speed_opts;

static int parse_extra(void *user, int argc, char **argv, int *i)
{
    speed_opts *o = user;
    const char *a = argv[*i];
    if (strcmp(a, "--repeat") && strcmp(a, "--peer") && strcmp(a, "--binary")) return 0;
    if (*i + 1 >= argc) {
        cli_errorf("bench speed: %s needs a value", a);
        return -1;
    }
    const char *v = argv[++*i];
    if (!strcmp(a, "--peer")) {
        o->peer = v;
    } else if (!strcmp(a, "--binary")) {
        o->binary = v;
    } else if (cli_parse_long(v, &o->repeat) != 0 || o->repeat < 1 ||
               o->repeat > SPEED_MAX_REPEAT) {
        cli_errorf("bench speed: --repeat wants 1..%d, not '%s'", SPEED_MAX_REPEAT, v);
        return -1;
    }
    return 1;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/*
 * Spawn argv with stdout to out_path (NULL: /dev/null) and stderr to /dev/null, wait for it;
 * *wall and *cpu are its wall-clock and user + system seconds. Returns 0 when it exited 0.
 */
static int run_timed(char *const *argv, const char *out_path, double *wall, double *cpu)
{
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path ? out_path : "/dev/null",
                                     O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    double start = now_seconds();
    pid_t pid;
    int rc = posix_spawn(&pid, argv[0], &actions, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
        cli_errorf("bench speed: cannot run %s: %s", argv[0], strerror(rc));
        return -1;
    }
    int status = 0;
    struct rusage usage;
    memset(&usage, 0, sizeof usage);
    while (wait4(pid, &status, 0, &usage) < 0)
        if (errno != EINTR) return -1;
    *wall = now_seconds() - start;
    *cpu = (double)usage.ru_utime.tv_sec + 1e-6 * (double)usage.ru_utime.tv_usec +
           (double)usage.ru_stime.tv_sec + 1e-6 * (double)usage.ru_stime.tv_usec;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        cli_errorf("bench speed: %s failed (status %d)", argv[0], status);
        return -1;
    }
    return 0;
}

/* The per-stage seconds of a segment --json output file (the "seconds" object); 0 when all
   were found. */
static int read_stage_seconds(const char *path, double *stages)
{
    /* The object comes before the per-face ids, well inside the first 64 KiB. */
    enum { HEAD = 1 << 16 };
    FILE *f = fopen(path, "rb");
    char *text = f ? tseg_malloc_array(HEAD, 1) : NULL;
    if (!text) {
        if (f) fclose(f);
        return -1;
    }
    size_t n = fread(text, 1, HEAD - 1, f);
    fclose(f);
    text[n] = '\0';
    const char *obj = strstr(text, "\"seconds\"");
    int rc = obj ? 0 : -1;
    for (int s = 0; rc == 0 && s < TSEG_STAGE_COUNT; s++) {
        char key[64];
        snprintf(key, sizeof key, "\"%s\":", tseg_transfer_stage_name((tseg_transfer_stage)s));
        const char *at = strstr(obj, key);
        if (!at) rc = -1;
        else stages[s] = strtod(at + strlen(key), NULL);
    }
    tseg_free(text);
    return rc;
}

typedef struct run_set {
    double wall[SPEED_MAX_REPEAT], cpu[SPEED_MAX_REPEAT];
    double stages[TSEG_STAGE_COUNT][SPEED_MAX_REPEAT];
    int32_t n;
} run_set;

static void run_set_medians(run_set *r, timing *out)
{
    out->ok = r->n > 0;
    out->wall = transfer_cli_median(r->wall, r->n);
    out->cpu = transfer_cli_median(r->cpu, r->n);
    for (int s = 0; s < TSEG_STAGE_COUNT; s++)
        out->stages[s] = transfer_cli_median(r->stages[s], r->n);
}

/* Time self (and the peer) on one mesh file, interleaving the two programs' repeats. */
static void time_model(const transfer_cli_opts *opts, const speed_opts *so, const char *dir,
                       const char *mesh_path, model_times *m)
{
    char seg_path[4096], json_path[4096], seed[32];
    if (snprintf(seg_path, sizeof seg_path, "%s/out.seg", dir) >= (int)sizeof seg_path ||
        snprintf(json_path, sizeof json_path, "%s/out.json", dir) >= (int)sizeof json_path)
        return;
    snprintf(seed, sizeof seed, "%ld", opts->seed);
    char *self_argv[] = {(char *)so->binary, "segment", (char *)opts->db_path, (char *)mesh_path,
                         "--json", "-q", "-o", seg_path, "--seed", seed, NULL};
    char *peer_argv[] = {(char *)so->peer, (char *)mesh_path, seg_path, NULL};
    run_set self, peer;
    memset(&self, 0, sizeof self);
    memset(&peer, 0, sizeof peer);
    for (long r = 0; r < so->repeat; r++) {
        double wall, cpu, stages[TSEG_STAGE_COUNT];
        if (run_timed(self_argv, json_path, &wall, &cpu) == 0 &&
            read_stage_seconds(json_path, stages) == 0) {
            self.wall[self.n] = wall;
            self.cpu[self.n] = cpu;
            for (int s = 0; s < TSEG_STAGE_COUNT; s++)
                self.stages[s][self.n] = stages[s];
            self.n++;
        }
        if (so->peer && run_timed(peer_argv, NULL, &wall, &cpu) == 0) {
            peer.wall[peer.n] = wall;
            peer.cpu[peer.n] = cpu;
            peer.n++;
        }
    }
    run_set_medians(&self, &m->self);
    run_set_medians(&peer, &m->peer);
    remove(seg_path);
    remove(json_path);
}

/* Median over the models of field(timing) for the models where it ran. */
static double median_over(const model_times *m, int32_t n, int peer, int what)
{
    double *v = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof *v);
    int32_t k = 0;
    for (int32_t i = 0; v && i < n; i++) {
        const timing *t = peer ? &m[i].peer : &m[i].self;
        if (!t->ok) continue;
        v[k++] = what == -1 ? t->wall : what == -2 ? t->cpu : t->stages[what];
    }
    double med = v ? transfer_cli_median(v, k) : NAN;
    tseg_free(v);
    return med;
}

static void print_json(const model_times *m, int32_t n, const speed_opts *so)
{
    cli_json json;
    cli_json_init(&json, stdout);
    cli_json_begin_object(&json, NULL);
    cli_json_int(&json, "repeat", so->repeat);
    cli_json_begin_object(&json, "median");
    cli_json_number(&json, "wall", median_over(m, n, 0, -1));
    cli_json_number(&json, "cpu", median_over(m, n, 0, -2));
    cli_json_begin_object(&json, "stages");
    for (int s = 0; s < TSEG_STAGE_COUNT; s++)
        cli_json_number(&json, tseg_transfer_stage_name((tseg_transfer_stage)s),
                        median_over(m, n, 0, s));
    cli_json_end_object(&json);
    if (so->peer) {
        cli_json_number(&json, "peer_wall", median_over(m, n, 1, -1));
        cli_json_number(&json, "peer_cpu", median_over(m, n, 1, -2));
    }
    cli_json_end_object(&json);
    cli_json_begin_array(&json, "models");
    for (int32_t i = 0; i < n; i++) {
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "name", m[i].name);
        cli_json_int(&json, "faces", m[i].n_faces);
        cli_json_number(&json, "wall", m[i].self.ok ? m[i].self.wall : NAN);
        cli_json_number(&json, "cpu", m[i].self.ok ? m[i].self.cpu : NAN);
        cli_json_begin_object(&json, "stages");
        for (int s = 0; s < TSEG_STAGE_COUNT; s++)
            cli_json_number(&json, tseg_transfer_stage_name((tseg_transfer_stage)s),
                            m[i].self.ok ? m[i].self.stages[s] : NAN);
        cli_json_end_object(&json);
        if (so->peer) {
            cli_json_number(&json, "peer_wall", m[i].peer.ok ? m[i].peer.wall : NAN);
            cli_json_number(&json, "peer_cpu", m[i].peer.ok ? m[i].peer.cpu : NAN);
        }
        cli_json_end_object(&json);
    }
    cli_json_end_array(&json);
    cli_json_end_object(&json);
    cli_json_finish(&json);
}

static void print_row(const char *name, long faces, double wall, double cpu, const double *st,
                      const speed_opts *so, double peer_wall, double peer_cpu)
{
    if (faces > 0)
        printf("%-8s %7ld %6.2f %6.2f", name, faces, wall, cpu);
    else
        printf("%-8s %7s %6.2f %6.2f", name, "-", wall, cpu);
    for (int s = 0; s < TSEG_STAGE_COUNT; s++)
        if (s != TSEG_STAGE_LABEL) printf(" %6.2f", st[s]);
    if (so->peer) printf(" %6.2f %6.2f %5.2f", peer_wall, peer_cpu, wall / peer_wall);
    printf("\n");
}

static void print_table(const model_times *m, int32_t n, const speed_opts *so)
{
    printf("%-8s %7s %6s %6s", "model", "faces", "wall", "cpu");
    for (int s = 0; s < TSEG_STAGE_COUNT; s++)
        if (s != TSEG_STAGE_LABEL)
            printf(" %6.6s", tseg_transfer_stage_name((tseg_transfer_stage)s));
    if (so->peer) printf(" %6s %6s %5s", "p.wall", "p.cpu", "ratio");
    printf("\n");
    for (int32_t i = 0; i < n; i++) {
        if (!m[i].self.ok) {
            printf("%-8s %7ld failed\n", m[i].name, (long)m[i].n_faces);
            continue;
        }
        print_row(m[i].name, m[i].n_faces, m[i].self.wall, m[i].self.cpu, m[i].self.stages, so,
                  m[i].peer.ok ? m[i].peer.wall : NAN, m[i].peer.ok ? m[i].peer.cpu : NAN);
    }
    double st[TSEG_STAGE_COUNT];
    for (int s = 0; s < TSEG_STAGE_COUNT; s++)
        st[s] = median_over(m, n, 0, s);
    print_row("median", 0, median_over(m, n, 0, -1), median_over(m, n, 0, -2), st, so,
              median_over(m, n, 1, -1), median_over(m, n, 1, -2));
    printf("(seconds; medians over %ld runs per model, stage columns as the runs report them)\n",
           so->repeat);
}

/* Write every model's stored mesh into dir/<name>.off and time it; m [n] filled in. */
static tseg_status time_models(const transfer_cli_opts *opts, const speed_opts *so,
                               const transfer_cli_model *models, int32_t n, const char *dir,
                               model_times *m, cli_state *state, tseg_error *err)
{
    tseg_store *store = NULL;
    tseg_status status = tseg_store_open(opts->db_path, TSEG_STORE_READONLY, &store, err);
    for (int32_t i = 0; status == TSEG_OK && i < n; i++) {
        tseg_mesh mesh;
        memset(&mesh, 0, sizeof mesh);
        char path[4096];
        if (snprintf(path, sizeof path, "%s/%s.off", dir, models[i].name) >= (int)sizeof path) {
            status = tseg_error_set(err, TSEG_INVAL, "model name too long: %s", models[i].name);
            break;
        }
        status = tseg_store_load_mesh(store, models[i].shape_id, &mesh, err);
        if (status == TSEG_OK) status = tseg_mesh_save_off(&mesh, path, err);
        m[i].name = models[i].name;
        m[i].n_faces = mesh.n_faces;
        tseg_mesh_free(&mesh);
        if (status != TSEG_OK) break;
        time_model(opts, so, dir, path, &m[i]);
        remove(path);
        cli_progress(state, "bench speed", i + 1, n);
    }
    cli_progress_done(state);
    tseg_store_close(store);
    return status;
}

int tseg_cli_bench_speed(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    transfer_cli_opts opts;
    speed_opts so = {3, NULL, NULL};
    int rc = transfer_cli_parse_opts("bench speed", TRANSFER_CLI_BENCH, argc, argv, &state, &opts,
                                     parse_extra, &so, usage);
    if (rc != 0) return rc;
    char self_path[4096];
    if (!so.binary) {
        ssize_t len = readlink("/proc/self/exe", self_path, sizeof self_path - 1);
        if (len <= 0) {
            cli_errorf("bench speed: cannot find this binary; name it with --binary");
            return TSEG_EXIT_FAIL;
        }
        self_path[len] = '\0';
        so.binary = self_path;
    }
    if (so.peer && access(so.peer, X_OK) != 0) {
        cli_errorf("bench speed: --peer %s: not an executable program", so.peer);
        return TSEG_EXIT_USAGE;
    }
    tseg_error err = {0};
    tseg_store *store = NULL;
    tseg_shape_list list = {0};
    transfer_cli_model *models = NULL;
    model_times *times = NULL;
    int32_t n = 0;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/transeg-speed-XXXXXX", P_tmpdir);
    int have_dir = mkdtemp(dir) != NULL;
    tseg_status status = have_dir ? tseg_store_open(opts.db_path, TSEG_STORE_READONLY, &store,
                                                    &err)
                                  : tseg_error_set(&err, TSEG_IO, "cannot make a temporary folder "
                                                   "in %s", P_tmpdir);
    if (status == TSEG_OK)
        status = transfer_cli_select_models(
            store, opts.db_path, "bench speed",
            opts.models_text ? opts.models_text : SPEED_DEFAULT_MODELS, opts.fold,
            TSEG_SEGMENTATION_HUMAN, &list, &models, &n, &err);
    tseg_store_close(store);
    if (status == TSEG_OK) {
        times = tseg_calloc((size_t)(n > 0 ? n : 1), sizeof *times);
        if (!times) status = tseg_error_set(&err, TSEG_NOMEM, "out of memory");
    }
    if (status == TSEG_OK)
        status = time_models(&opts, &so, models, n, dir, times, &state, &err);
    if (status == TSEG_OK) {
        if (opts.json)
            print_json(times, n, &so);
        else
            print_table(times, n, &so);
    } else {
        cli_errorf("bench speed: %s", err.msg);
    }
    if (have_dir) rmdir(dir);
    tseg_free(times);
    tseg_free(models);
    tseg_shape_list_free(&list);
    return status == TSEG_OK ? TSEG_EXIT_OK : TSEG_EXIT_FAIL;
}
