/*
 * cmd_demo.c - `transeg demo [DIR]`: the whole pipeline on a generated collection.
 *
 * Runs, in this process and in order, the same subcommands a user would type (each is echoed
 * as a `$ transeg ...` line first): generate a database collection and a few unseen query
 * shapes, ingest the collection, benchmark retrieval, then for every query shape retrieve its
 * neighbours, transfer a segmentation, score it against the shape's own ground truth with the
 * benchmark metrics, and transfer labels; a cross-category shape (Dumbbell body, Jack spikes)
 * segmented and labeled against the two categories (its view page: DIR/composed.html);
 * finally the leave-one-out segment and label benchmarks over the demo database, whose JSON
 * (with the benchmark's human / none / every references) `transeg report` draws as a page of
 * charts. Every query shape also gets a
 * view page: its transferred segmentation beside its ground truth, and the transferred labels.
 * Needs nothing outside the repository.
 */
#include "cli_int.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_ARGS 16

/* Run one subcommand with an argument list (ap, up to a NULL); echo it first. With out_path,
   its stdout goes to that file (echoed as "> out_path"). */
static int run_list(const char *out_path, int (*fn)(int, char **), const char *first,
                    va_list ap)
{
    static char storage[MAX_ARGS][1024];
    char *argv[MAX_ARGS + 1];
    int argc = 0;
    for (const char *a = first; a && argc < MAX_ARGS; a = va_arg(ap, const char *)) {
        snprintf(storage[argc], sizeof storage[argc], "%s", a);
        argv[argc] = storage[argc];
        argc++;
    }
    argv[argc] = NULL;
    fflush(stdout);
    fprintf(stderr, "\n$ transeg");
    for (int i = 0; i < argc; i++) fprintf(stderr, " %s", argv[i]);
    if (out_path) fprintf(stderr, " > %s", out_path);
    fprintf(stderr, "\n");
    int saved = -1;
    if (out_path) {
        int fd = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd < 0) {
            cli_errorf("demo: cannot write '%s': %s", out_path, strerror(errno));
            return TSEG_EXIT_FAIL;
        }
        saved = dup(STDOUT_FILENO);
        dup2(fd, STDOUT_FILENO);
        close(fd);
    }
    int rc = fn(argc, argv);
    fflush(stdout);
    if (saved >= 0) {
        dup2(saved, STDOUT_FILENO);
        close(saved);
    }
    if (rc != TSEG_EXIT_OK) cli_errorf("demo: 'transeg %s' exited with %d", argv[0], rc);
    return rc;
}

static int run(int (*fn)(int, char **), const char *first, ...)
{
    va_list ap;
    va_start(ap, first);
    int rc = run_list(NULL, fn, first, ap);
    va_end(ap);
    return rc;
}

/* run, with stdout into out_path. */
static int run_to(const char *out_path, int (*fn)(int, char **), const char *first, ...)
{
    va_list ap;
    va_start(ap, first);
    int rc = run_list(out_path, fn, first, ap);
    va_end(ap);
    return rc;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg demo [DIR] [--quick]\n\n"
            "End-to-end demo on a synthetic labeled collection written to DIR (default\n"
            "demo-out): generate, ingest, retrieval benchmark, segment + eval + label of unseen\n"
            "query shapes, a cross-category shape labeled from two categories, the\n"
            "leave-one-out segment and label benchmarks, and the invariance\n"
            "benchmark on a few of the shapes. Writes a view page per query shape\n"
            "(DIR/query-<shape>.html), one of the composed shape (DIR/composed.html) and a\n"
            "report page of the benchmarks (DIR/report.html, its charts as SVG in DIR/charts/).\n"
            "  --quick   fewer, coarser shapes (used by the test suite)\n");
}

static const char *query_categories[] = {"Jack", "Cross", "Tripod", "Dumbbell"};

/* Copy the manifest lines of the Jack and Dumbbell shapes (and its comment) to out. */
static int write_two_category_manifest(const char *in, const char *out)
{
    FILE *f = fopen(in, "r"), *g = f ? fopen(out, "w") : NULL;
    if (!f || !g) {
        if (f) fclose(f);
        cli_errorf("demo: cannot copy '%s' to '%s': %s", in, out, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    char line[4096];
    while (fgets(line, sizeof line, f))
        if (line[0] == '#' || strstr(line, "\tJack\t") || strstr(line, "\tDumbbell\t"))
            fputs(line, g);
    fclose(f);
    return fclose(g) == 0 ? TSEG_EXIT_OK : TSEG_EXIT_FAIL;
}

/*
 * The cross-category query (method paper Fig. 6): a shape made of the Dumbbell's body and the
 * Jack's spikes, segmented and labeled against a database of the Jack and Dumbbell shapes,
 * with labels taken from every retrieved shape (category_retrieval=0), so each part can get
 * its own category's label; then scored against its own ground truth.
 */
static int run_composition(const char *dir, const char *db_dir, const char *subdiv)
{
    char c_dir[1024], manifest[1100], two[1100], db[1100], mesh[1200], truth[1200], seg[1200],
        ply[1200], labels[1200], page[1200];
    snprintf(c_dir, sizeof c_dir, "%s/composed", dir);
    snprintf(manifest, sizeof manifest, "%s/manifest.tsv", db_dir);
    snprintf(two, sizeof two, "%s/manifest-jack-dumbbell.tsv", db_dir);
    snprintf(db, sizeof db, "%s/jack-dumbbell.db", dir);
    snprintf(mesh, sizeof mesh, "%s/Composed/Composed01.off", c_dir);
    snprintf(truth, sizeof truth, "%s/Composed/Composed01_0.seg", c_dir);
    snprintf(seg, sizeof seg, "%s/Composed01.transeg.seg", dir);
    snprintf(ply, sizeof ply, "%s/Composed01.transeg.ply", dir);
    snprintf(labels, sizeof labels, "%s/Composed01.transeg_labels.txt", dir);
    snprintf(page, sizeof page, "%s/composed.html", dir);
    unlink(db);
    int rc;
    if ((rc = write_two_category_manifest(manifest, two))) return rc;
    if ((rc = run(tseg_cli_generate, "generate", c_dir, "--compose", "--per-category", "1",
                  "--subdivisions", subdiv, "--seed", "2", NULL)))
        return rc;
    if ((rc = run(tseg_cli_ingest, "ingest", db, two, NULL))) return rc;
    if ((rc = run(tseg_cli_segment, "segment", db, mesh, "-o", seg, "--ply", ply, NULL)))
        return rc;
    if ((rc = run(tseg_cli_eval, "eval", mesh, seg, truth, NULL))) return rc;
    if ((rc = run(tseg_cli_label, "label", db, mesh, "--seg", seg, "-o", labels, "--param",
                  "category_retrieval=0", NULL)))
        return rc;
    return run(tseg_cli_view, "view", mesh, seg, truth, labels, "-o", page, "--title",
               "a composed shape: transeg (left), its ground truth, the transferred labels",
               NULL);
}

int tseg_cli_demo(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    const char *dir = "demo-out";
    int quick = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else if (argv[i][0] == '-') {
            cli_errorf("demo: unknown option '%s'", argv[i]);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else
            dir = argv[i];
    }
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        cli_errorf("demo: cannot create '%s': %s", dir, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    char db_dir[1024], q_dir[1024], db[1024], manifest[1100];
    snprintf(db_dir, sizeof db_dir, "%s/collection", dir);
    snprintf(q_dir, sizeof q_dir, "%s/queries", dir);
    snprintf(db, sizeof db, "%s/demo.db", dir);
    snprintf(manifest, sizeof manifest, "%s/manifest.tsv", db_dir);
    /* A fresh database each run: the demo shows a first ingest. */
    unlink(db);
    char side[1100];
    snprintf(side, sizeof side, "%s-wal", db);
    unlink(side);
    snprintf(side, sizeof side, "%s-shm", db);
    unlink(side);
    snprintf(side, sizeof side, "%s.flann", db);
    unlink(side);

    const char *per_cat = quick ? "4" : "6";
    const char *subdiv = quick ? "3" : "4";
    int rc;
    if ((rc = run(tseg_cli_generate, "generate", db_dir, "--per-category", per_cat,
                  "--subdivisions", subdiv, "--seed", "1", NULL)))
        return rc;
    if ((rc = run(tseg_cli_generate, "generate", q_dir, "--per-category", "1", "--subdivisions",
                  subdiv, "--seed", "2", NULL)))
        return rc;
    if ((rc = run(tseg_cli_ingest, "ingest", db, manifest, NULL))) return rc;
    if ((rc = run(tseg_cli_info, "info", db, NULL))) return rc;
    if ((rc = run(tseg_cli_bench, "bench", "retrieval", db, NULL))) return rc;

    size_t n_q = sizeof query_categories / sizeof query_categories[0];
    if (quick) n_q = 2;
    for (size_t i = 0; i < n_q; i++) {
        const char *c = query_categories[i];
        char mesh[1200], truth[1200], out_seg[1200], out_ply[1200], out_labels[1200],
            page[1200];
        snprintf(mesh, sizeof mesh, "%s/%s/%s01.off", q_dir, c, c);
        snprintf(truth, sizeof truth, "%s/%s/%s01_0.seg", q_dir, c, c);
        snprintf(out_seg, sizeof out_seg, "%s/%s01.transeg.seg", dir, c);
        snprintf(out_ply, sizeof out_ply, "%s/%s01.transeg.ply", dir, c);
        snprintf(out_labels, sizeof out_labels, "%s/%s01.transeg_labels.txt", dir, c);
        snprintf(page, sizeof page, "%s/query-%s01.html", dir, c);
        if ((rc = run(tseg_cli_query, "query", db, mesh, NULL))) return rc;
        if ((rc = run(tseg_cli_segment, "segment", db, mesh, "-o", out_seg, "--ply", out_ply,
                      NULL)))
            return rc;
        if ((rc = run(tseg_cli_eval, "eval", mesh, out_seg, truth, NULL))) return rc;
        if ((rc = run(tseg_cli_label, "label", db, mesh, "--seg", out_seg, "-o", out_labels,
                      NULL)))
            return rc;
        if ((rc = run(tseg_cli_view, "view", mesh, out_seg, truth, out_labels, "-o", page,
                      "--title", "transeg (left) and the ground truth (right)", NULL)))
            return rc;
    }
    if ((rc = run_composition(dir, db_dir, subdiv))) return rc;
    /* The benchmarks as JSON, with the benchmark's references (the generated ground truth
       as "human", one segment, one face per segment), drawn by `transeg report`. */
    static const char *const refs[] = {"human", "none", "every"};
    char json[5][1100], report[1100], charts[1100];
    snprintf(json[0], sizeof json[0], "%s/bench-segment.json", dir);
    snprintf(json[1], sizeof json[1], "%s/bench-label.json", dir);
    for (int r = 0; r < 3; r++)
        snprintf(json[2 + r], sizeof json[2 + r], "%s/eval-%s.json", dir, refs[r]);
    snprintf(report, sizeof report, "%s/report.html", dir);
    snprintf(charts, sizeof charts, "%s/charts", dir);
    if ((rc = run_to(json[0], tseg_cli_bench, "bench", "segment", db, "--json", "--per-model",
                     NULL)))
        return rc;
    if ((rc = run_to(json[1], tseg_cli_bench, "bench", "label", db, "--json", "--per-model",
                     NULL)))
        return rc;
    for (int r = 0; r < 3; r++)
        if ((rc = run_to(json[2 + r], tseg_cli_eval, "eval", "--benchmark", db_dir,
                         "--algorithm", refs[r], "--json", "-q", NULL)))
            return rc;
    if ((rc = run(tseg_cli_report, "report", json[0], json[2], json[3], json[4], json[1], "-o",
                  report, "--svg-dir", charts, "--title", "transeg demo: leave-one-out benchmarks",
                  NULL)))
        return rc;
    if ((rc = run(tseg_cli_bench, "bench", "invariance", db, "--models",
                  quick ? "Cross01,Jack01" : "Cross01,Jack01,Tripod01,Dumbbell01",
                  NULL)))
        return rc;
    fprintf(stderr,
            "\ntranseg: demo finished; outputs (.seg, coloured .ply with its .ply.json legend,\n"
            "labels) in %s/; open in a browser (offline):\n"
            "  %s/query-*.html   each query shape: transferred vs ground truth, and labels\n"
            "  %s/composed.html   the cross-category shape: transferred, truth, labels\n"
            "  %s   the benchmarks' charts (as SVG in %s/)\n",
            dir, dir, dir, report, charts);
    return TSEG_EXIT_OK;
}
