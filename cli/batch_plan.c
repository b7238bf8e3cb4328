/*
 * batch_plan.c - the meshes of a batch run (batch.h): inputs expanded from files, folders and
 * @lists, each mesh's output files under --out-dir (or -o / --ply for one mesh), and the
 * checks made before any work: no two meshes writing the same file, every output writable.
 */
#include "batch.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const mesh_extensions[] = {".off", ".obj", ".ply", ".stl"};

static int ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (m > n) return 0;
    for (size_t i = 0; i < m; i++)
        if (tolower((unsigned char)s[n - m + i]) != tolower((unsigned char)suffix[i])) return 0;
    return 1;
}

/* A file name a folder's expansion takes: a mesh extension, not a dot-file. */
static int is_mesh_name(const char *name)
{
    if (name[0] == '.') return 0;
    for (size_t e = 0; e < sizeof mesh_extensions / sizeof mesh_extensions[0]; e++)
        if (ends_with_ci(name, mesh_extensions[e])) return 1;
    return 0;
}

static int push_copy(tseg_vec *paths, const char *path)
{
    char *s = tseg_strdup(path);
    if (!s || tseg_vec_push(paths, &s) != TSEG_OK) {
        tseg_free(s);
        return -1;
    }
    return 0;
}

static int compare_paths(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* A folder already being expanded (device and inode), so links cannot loop. */
typedef struct folder_id {
    dev_t dev;
    ino_t ino;
} folder_id;

/* Append dir's mesh files to paths (and with recursive its sub-folders'); 0 or -1 after the
   message. visited holds the folders on the way down. */
static int expand_folder(const char *command, const char *dir, int recursive, tseg_vec *paths,
                         tseg_vec *visited)
{
    struct stat st;
    if (stat(dir, &st) != 0) {
        cli_errorf("%s: %s: %s", command, dir, strerror(errno));
        return -1;
    }
    folder_id id = {st.st_dev, st.st_ino};
    const folder_id *seen = visited->data;
    for (size_t v = 0; v < visited->size; v++)
        if (seen[v].dev == id.dev && seen[v].ino == id.ino) return 0; /* a link back up */
    if (tseg_vec_push(visited, &id) != TSEG_OK) {
        cli_errorf("%s: out of memory", command);
        return -1;
    }
    DIR *d = opendir(dir);
    if (!d) {
        cli_errorf("%s: %s: cannot read the folder: %s", command, dir, strerror(errno));
        return -1;
    }
    int rc = 0;
    size_t len = strlen(dir);
    const char *sep = len > 0 && dir[len - 1] == '/' ? "" : "/";
    struct dirent *e;
    while (rc == 0 && (e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue; /* ., .., dot-files and hidden folders */
        size_t size = len + strlen(e->d_name) + 2;
        char *path = tseg_malloc(size);
        if (!path) {
            cli_errorf("%s: out of memory", command);
            rc = -1;
            break;
        }
        snprintf(path, size, "%s%s%s", dir, sep, e->d_name);
        if (stat(path, &st) == 0) {
            if (S_ISDIR(st.st_mode) && recursive) {
                rc = expand_folder(command, path, recursive, paths, visited);
            } else if (S_ISREG(st.st_mode) && is_mesh_name(e->d_name) &&
                       push_copy(paths, path) != 0) {
                cli_errorf("%s: out of memory", command);
                rc = -1;
            }
        }
        tseg_free(path);
    }
    closedir(d);
    visited->size--;
    return rc;
}

/* One input that is a folder: its meshes sorted by path; none is an error. */
static int add_folder(const char *command, const char *dir, int recursive, tseg_vec *paths)
{
    tseg_vec visited;
    tseg_vec_init(&visited, sizeof(folder_id));
    size_t first = paths->size;
    int rc = expand_folder(command, dir, recursive, paths, &visited);
    tseg_vec_free(&visited);
    if (rc != 0) return rc;
    if (paths->size == first) {
        cli_errorf("%s: %s: no mesh files (.off, .obj, .ply, .stl)%s", command, dir,
                   recursive ? "" : " (-r searches its sub-folders)");
        return -1;
    }
    qsort((char **)paths->data + first, paths->size - first, sizeof(char *), compare_paths);
    return 0;
}

static int is_folder(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* One input that is @LIST: its lines, folders among them expanded. */
static int add_list(const char *command, const char *list, int recursive, tseg_vec *paths)
{
    FILE *f = fopen(list, "r");
    if (!f) {
        cli_errorf("%s: @%s: cannot open the list: %s", command, list, strerror(errno));
        return -1;
    }
    int rc = 0;
    size_t first = paths->size;
    char line[4096];
    long line_no = 0;
    while (rc == 0 && fgets(line, sizeof line, f)) {
        line_no++;
        size_t n = strlen(line);
        if (n == sizeof line - 1 && line[n - 1] != '\n' && !feof(f)) {
            cli_errorf("%s: @%s:%ld: line too long", command, list, line_no);
            rc = -1;
            break;
        }
        while (n > 0 && isspace((unsigned char)line[n - 1]))
            line[--n] = '\0';
        char *p = line;
        while (isspace((unsigned char)*p))
            p++;
        if (!*p || *p == '#') continue;
        if (is_folder(p)) {
            rc = add_folder(command, p, recursive, paths);
        } else if (push_copy(paths, p) != 0) {
            cli_errorf("%s: out of memory", command);
            rc = -1;
        }
    }
    if (rc == 0 && ferror(f)) {
        cli_errorf("%s: @%s: read failed", command, list);
        rc = -1;
    }
    fclose(f);
    if (rc == 0 && paths->size == first) {
        cli_errorf("%s: @%s: no mesh listed", command, list);
        rc = -1;
    }
    return rc;
}

/* The file name of path without its folder and last extension (owned). */
static char *stem_of(const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    const char *dot = strrchr(base, '.');
    size_t n = dot && dot != base ? (size_t)(dot - base) : strlen(base);
    char *stem = tseg_malloc(n + 1);
    if (stem) {
        memcpy(stem, base, n);
        stem[n] = '\0';
    }
    return stem;
}

int batch_plan_expand(const char *command, const char *const *inputs, int n_inputs, int recursive,
                      batch_plan *plan)
{
    memset(plan, 0, sizeof *plan);
    tseg_vec paths;
    tseg_vec_init(&paths, sizeof(char *));
    int rc = 0;
    plan->is_batch = n_inputs != 1;
    for (int i = 0; i < n_inputs && rc == 0; i++) {
        const char *in = inputs[i];
        if (in[0] == '@' && in[1]) {
            plan->is_batch = 1;
            rc = add_list(command, in + 1, recursive, &paths);
        } else if (is_folder(in)) {
            plan->is_batch = 1;
            rc = add_folder(command, in, recursive, &paths);
        } else if (push_copy(&paths, in) != 0) {
            cli_errorf("%s: out of memory", command);
            rc = -1;
        }
    }
    char **p = paths.data;
    if (rc == 0) {
        plan->meshes = tseg_calloc(paths.size > 0 ? paths.size : 1, sizeof *plan->meshes);
        if (!plan->meshes) {
            cli_errorf("%s: out of memory", command);
            rc = -1;
        }
    }
    for (size_t i = 0; i < paths.size; i++) {
        if (rc == 0) {
            batch_mesh *m = &plan->meshes[plan->n++];
            m->path = p[i];
            m->stem = stem_of(p[i]);
            if (!m->stem) {
                cli_errorf("%s: out of memory", command);
                rc = -1;
            }
        } else {
            tseg_free(p[i]);
        }
    }
    tseg_vec_free(&paths);
    if (rc != 0) {
        batch_plan_free(plan);
        return TSEG_EXIT_FAIL;
    }
    return 0;
}

/* "<dir>/<stem><suffix>" (owned). */
static char *join(const char *dir, const char *stem, const char *suffix)
{
    size_t len = strlen(dir);
    const char *sep = len > 0 && dir[len - 1] == '/' ? "" : "/";
    size_t size = len + strlen(stem) + strlen(suffix) + 2;
    char *s = tseg_malloc(size);
    if (s) snprintf(s, size, "%s%s%s%s", dir, sep, stem, suffix);
    return s;
}

static int compare_stems(const void *a, const void *b)
{
    const batch_mesh *x = *(const batch_mesh *const *)a, *y = *(const batch_mesh *const *)b;
    return strcmp(x->stem, y->stem);
}

/* With --out-dir: no two meshes of one stem (they would write the same files). */
static int check_stems(const char *command, const batch_plan *plan, const char *out_dir)
{
    const batch_mesh **order = tseg_calloc((size_t)plan->n, sizeof *order);
    if (!order) {
        cli_errorf("%s: out of memory", command);
        return TSEG_EXIT_FAIL;
    }
    for (int32_t i = 0; i < plan->n; i++)
        order[i] = &plan->meshes[i];
    qsort(order, (size_t)plan->n, sizeof *order, compare_stems);
    int rc = 0;
    for (int32_t i = 1; i < plan->n && rc == 0; i++)
        if (!strcmp(order[i - 1]->stem, order[i]->stem)) {
            cli_errorf("%s: '%s' and '%s' have the same name '%s': their outputs in %s would "
                       "overwrite each other (rename one, or run them separately)",
                       command, order[i - 1]->path, order[i]->path, order[i]->stem, out_dir);
            rc = TSEG_EXIT_USAGE;
        }
    tseg_free(order);
    return rc;
}

/* --out-dir: an existing folder, or one created now. */
static int make_out_dir(const char *command, const char *dir)
{
    struct stat st;
    if (stat(dir, &st) == 0) {
        if (S_ISDIR(st.st_mode)) return 0;
        cli_errorf("%s: --out-dir %s: not a folder", command, dir);
        return TSEG_EXIT_FAIL;
    }
    if (mkdir(dir, 0777) != 0) {
        cli_errorf("%s: --out-dir %s: cannot create the folder: %s", command, dir, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    return 0;
}

static int check_writable(const char *command, const char *path)
{
    tseg_error err;
    tseg_error_clear(&err);
    if (!path || !strcmp(path, "-") || cli_outfile_check(path, &err) == TSEG_OK) return 0;
    cli_errorf("%s: %s", command, err.msg);
    return TSEG_EXIT_FAIL;
}

/* Usage errors of the output options, before anything is touched. */
static int check_output_options(const char *command, const batch_plan *plan, const batch_outputs *o)
{
    if (o->out_dir && o->out_path) {
        cli_errorf("%s: -o names one output file, --out-dir a folder for all; not both", command);
        return TSEG_EXIT_USAGE;
    }
    if (o->out_path && plan->n != 1) {
        cli_errorf("%s: -o names one output file, for one mesh (here %d); use --out-dir DIR",
                   command, (int)plan->n);
        return TSEG_EXIT_USAGE;
    }
    if (o->ply_path && o->ply_path[0] && plan->n != 1) {
        cli_errorf("%s: --ply FILE is for one mesh (here %d); with --out-dir DIR, --ply writes "
                   "DIR/<name>.ply for each",
                   command, (int)plan->n);
        return TSEG_EXIT_USAGE;
    }
    if (o->ply_path && !strcmp(o->ply_path, "-")) {
        cli_errorf("%s: --ply needs a file name ('-' is not a file)", command);
        return TSEG_EXIT_USAGE;
    }
    return 0;
}

int batch_plan_transfer_inputs(const char *command, const transfer_cli_opts *opts, batch_plan *plan)
{
    if (opts->json && opts->out_path && !strcmp(opts->out_path, "-")) {
        cli_errorf("%s: -o - and --json would both write to stdout", command);
        return TSEG_EXIT_USAGE;
    }
    int rc = batch_plan_expand(command, opts->inputs, opts->n_inputs, opts->recursive, plan);
    if (rc == 0 && opts->html_path && plan->n != 1) {
        cli_errorf("%s: --html OUT.html is the page of one mesh (here %d)", command, (int)plan->n);
        rc = TSEG_EXIT_USAGE;
    }
    return rc;
}

int batch_plan_outputs(const char *command, batch_plan *plan, const batch_outputs *o)
{
    int rc = check_output_options(command, plan, o);
    if (rc != 0) return rc;
    if (o->out_dir) {
        plan->is_batch = 1;
        if ((rc = check_stems(command, plan, o->out_dir)) != 0) return rc;
        if ((rc = make_out_dir(command, o->out_dir)) != 0) return rc;
    }
    for (int32_t i = 0; i < plan->n; i++) {
        batch_mesh *m = &plan->meshes[i];
        const char *out = o->out_path                            ? o->out_path
                          : o->stdout_default && !plan->is_batch ? "-"
                                                                 : NULL;
        if (o->out_dir && o->suffix)
            m->out = join(o->out_dir, m->stem, o->suffix);
        else if (out)
            m->out = tseg_strdup(out);
        if (o->ply_path && o->ply_path[0])
            m->ply = tseg_strdup(o->ply_path);
        else if (o->ply_path && o->out_dir)
            m->ply = join(o->out_dir, m->stem, ".ply");
        if ((!m->out && (out || (o->out_dir && o->suffix))) || (!m->ply && o->ply_path)) {
            cli_errorf("%s: out of memory", command);
            return TSEG_EXIT_FAIL;
        }
        if ((rc = check_writable(command, m->out)) != 0) return rc;
        if ((rc = check_writable(command, m->ply)) != 0) return rc;
    }
    return 0;
}

void batch_plan_free(batch_plan *plan)
{
    for (int32_t i = 0; plan->meshes && i < plan->n; i++) {
        tseg_free(plan->meshes[i].path);
        tseg_free(plan->meshes[i].stem);
        tseg_free(plan->meshes[i].out);
        tseg_free(plan->meshes[i].ply);
    }
    tseg_free(plan->meshes);
    memset(plan, 0, sizeof *plan);
}
