/*
 * Tests the transeg binary as a user meets it: every subcommand answers --help with exit 0,
 * misuse exits 2 with a message, and the demo runs end to end on a generated collection.
 */
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

static int run_cmd(const char *args, char *out, size_t out_size)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "'%s' %s 2>&1", TSEG_BINARY, args);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t n = 0;
    if (out && out_size) {
        n = fread(out, 1, out_size - 1, p);
        out[n] = '\0';
    } else {
        char buf[4096];
        while (fread(buf, 1, sizeof buf, p) > 0) {
        }
    }
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void test_help(void)
{
    static const char *cmds[] = {"",          "ingest",         "query",         "segment",
                                 "label",     "eval",           "bench",         "info",
                                 "generate",  "demo",           "bench retrieval", "bench segment",
                                 "bench label", "bench invariance", "bench speed", "params",
                                 "analyze",   "view",           "report"};
    char out[8192];
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        char args[256];
        snprintf(args, sizeof args, "%s --help", cmds[i]);
        int rc = run_cmd(args, out, sizeof out);
        if (rc != 0) fprintf(stderr, "'transeg %s' exited %d: %s\n", args, rc, out);
        CHECK_EQ(rc, 0);
        CHECK(strstr(out, "usage") != NULL);
    }
}

static void test_misuse(void)
{
    char out[4096];
    CHECK_EQ(run_cmd("no-such-command", out, sizeof out), 2);
    CHECK(strstr(out, "unknown command") != NULL);
    CHECK_EQ(run_cmd("", out, sizeof out), 2);
    CHECK_EQ(run_cmd("generate", out, sizeof out), 2);
    CHECK_EQ(run_cmd("generate x --seed notanumber", out, sizeof out), 2);
    CHECK_EQ(run_cmd("bench nothing", out, sizeof out), 2);
}

static void test_generate(void)
{
    char args[1024], out[4096];
    snprintf(args, sizeof args, "generate '%s/gen' --per-category 2 --subdivisions 2",
             TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 0);
    char path[1024];
    snprintf(path, sizeof path, "%s/gen/manifest.tsv", TSEG_TEST_TMP);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    int lines = 0;
    char line[2048];
    while (f && fgets(line, sizeof line, f))
        if (line[0] != '#') lines++;
    if (f) fclose(f);
    CHECK_EQ(lines, 8); /* 4 categories x 2 */
    /* .seg length equals the face count of the OFF header */
    snprintf(path, sizeof path, "%s/gen/Jack/Jack01.off", TSEG_TEST_TMP);
    f = fopen(path, "r");
    int nv = 0, nf = 0, ne = 0;
    CHECK(f && fscanf(f, "OFF %d %d %d", &nv, &nf, &ne) == 3);
    if (f) fclose(f);
    CHECK_EQ(nf, 320);
    snprintf(path, sizeof path, "%s/gen/Jack/Jack01_0.seg", TSEG_TEST_TMP);
    f = fopen(path, "r");
    int n = 0, v;
    while (f && fscanf(f, "%d", &v) == 1) n++;
    if (f) fclose(f);
    CHECK_EQ(n, nf);
}

static void test_demo(void)
{
    char args[1024];
    snprintf(args, sizeof args, "demo '%s/demo' --quick", TSEG_TEST_TMP);
    static char out[1 << 20];
    int rc = run_cmd(args, out, sizeof out);
    if (rc != 0) fprintf(stderr, "demo output:\n%s\n", out);
    CHECK_EQ(rc, 0);
    CHECK(strstr(out, "demo finished") != NULL);
}

/*
 * bench invariance on the demo's database: the repeated run must be identical (determinism),
 * and every variant must report a Rand-index distance in [0, 1].
 */
static void test_invariance(void)
{
    char args[1024];
    static char out[1 << 16];
    snprintf(args, sizeof args, "bench invariance '%s/demo/demo.db' --models Cross01,Jack01 --json -q",
             TSEG_TEST_TMP);
    int rc = run_cmd(args, out, sizeof out);
    if (rc != 0) fprintf(stderr, "bench invariance output:\n%s\n", out);
    CHECK_EQ(rc, 0);
    const char *rep = strstr(out, "\"repeat\"");
    CHECK(rep != NULL);
    double mean = -1, identical = -1;
    if (rep) {
        const char *m = strstr(rep, "\"mean_ri\":");
        const char *f = strstr(rep, "\"identical_fraction\":");
        CHECK(m && sscanf(m + strlen("\"mean_ri\":"), "%lf", &mean) == 1);
        CHECK(f && sscanf(f + strlen("\"identical_fraction\":"), "%lf", &identical) == 1);
    }
    CHECK(mean == 0.0);
    CHECK(identical == 1.0);
    static const char *variants[] = {"\"seed\"", "\"rotated\"", "\"scaled\"", "\"permuted\""};
    for (int v = 0; v < 4; v++) {
        const char *p = strstr(out, variants[v]);
        double ri = -1;
        CHECK(p != NULL);
        if (p) {
            const char *m = strstr(p, "\"mean_ri\":");
            CHECK(m && sscanf(m + strlen("\"mean_ri\":"), "%lf", &ri) == 1);
        }
        CHECK(ri >= 0.0 && ri <= 1.0);
    }
}

/* transeg params --json lists the parameter table (at most 40 tunables, each with a key,
   default, range and meaning), and a transfer command refuses an unknown or out-of-range
   --param before any work, naming the key. */
static void test_params(void)
{
    static char out[1 << 16];
    CHECK_EQ(run_cmd("params --json", out, sizeof out), 0);
    int n = 0;
    for (const char *p = out; (p = strstr(p, "\"key\":")) != NULL; p++) n++;
    CHECK(n >= 20 && n <= 48);
    const char *lambda = strstr(out, "\"key\":\"sparse.lambda\"");
    CHECK(lambda != NULL);
    if (lambda) {
        CHECK(strstr(lambda, "\"default\":") != NULL && strstr(lambda, "\"min\":") != NULL);
        CHECK(strstr(lambda, "\"max\":") != NULL && strstr(lambda, "\"doc\":") != NULL);
    }
    CHECK(strstr(out, "\"category_check\"") == NULL); /* removed experiments stay removed */
    CHECK_EQ(run_cmd("params", out, sizeof out), 0);
    CHECK(strstr(out, "tunables") != NULL);
    char args[2048];
    snprintf(args, sizeof args,
             "label '%s/demo/demo.db' '%s/demo/queries/Jack/Jack01.off' -q "
             "--param category_check=3",
             TSEG_TEST_TMP, TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 2);
    CHECK(strstr(out, "category_check") != NULL && strstr(out, "unknown") != NULL);
    snprintf(args, sizeof args,
             "segment '%s/demo/demo.db' '%s/demo/queries/Jack/Jack01.off' -q "
             "--param sparse.keep_fraction=2",
             TSEG_TEST_TMP, TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 2);
    CHECK(strstr(out, "sparse.keep_fraction") != NULL);
}

/* The overall "ri" of a bench segment JSON, -1 if absent. */
static double overall_ri(const char *json)
{
    const char *o = strstr(json, "\"overall\"");
    const char *r = o ? strstr(o, "\"ri\":") : NULL;
    double ri = -1;
    if (r && sscanf(r + strlen("\"ri\":"), "%lf", &ri) != 1) ri = -1;
    return ri;
}

/* bench segment --oracle on the demo's database: the best cover the kept candidates allow
   within the same k bounds can only match or beat the transfer's own selection (the same
   candidates, the same bounds), and it says what it is. */
static void test_bench_segment_oracle(void)
{
    char args[1024];
    static char out[1 << 16], oracle[1 << 16];
    snprintf(args, sizeof args, "bench segment '%s/demo/demo.db' --models Cross01,Jack01 --json -q",
             TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 0);
    snprintf(args, sizeof args,
             "bench segment '%s/demo/demo.db' --models Cross01,Jack01 --oracle --json -q",
             TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, oracle, sizeof oracle), 0);
    double ri = overall_ri(out), ri_oracle = overall_ri(oracle);
    fprintf(stderr, "demo 1-RI: selection %.4f, oracle %.4f\n", ri, ri_oracle);
    CHECK(ri >= 0 && ri <= 1);
    CHECK(ri_oracle >= 0 && ri_oracle <= ri + 1e-9);
    CHECK(strstr(oracle, "upper bound") != NULL);
}

/* bench segment --seeds on the demo's database: one run per seed, and the mean over seeds
   of the overall 1-RI is the mean of the runs' figures; bad lists are usage errors. */
static void test_bench_segment_seeds(void)
{
    char args[1024];
    static char out[1 << 17];
    snprintf(args, sizeof args,
             "bench segment '%s/demo/demo.db' --models Cross01,Jack01 --seeds 1,2 --json -q",
             TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 0);
    const char *runs = strstr(out, "\"runs\"");
    const char *second = runs ? strstr(runs, "\"seed\":2") : NULL;
    const char *over = strstr(out, "\"over_seeds\"");
    CHECK(runs && second && over);
    if (!runs || !second || !over) return;
    double ri1 = overall_ri(runs), ri2 = overall_ri(second), mean = -1, lo = -1, hi = -1;
    const char *m = strstr(over, "\"mean\"");
    const char *mn = strstr(over, "\"min\"");
    const char *mx = strstr(over, "\"max\"");
    CHECK(m && mn && mx);
    if (!m || !mn || !mx) return;
    CHECK_EQ(sscanf(strstr(m, "\"ri\":") + 5, "%lf", &mean), 1);
    CHECK_EQ(sscanf(strstr(mn, "\"ri\":") + 5, "%lf", &lo), 1);
    CHECK_EQ(sscanf(strstr(mx, "\"ri\":") + 5, "%lf", &hi), 1);
    CHECK(ri1 >= 0 && ri2 >= 0);
    CHECK_NEAR(mean, (ri1 + ri2) / 2, 1e-6);
    CHECK_NEAR(lo, ri1 < ri2 ? ri1 : ri2, 1e-9);
    CHECK_NEAR(hi, ri1 > ri2 ? ri1 : ri2, 1e-9);
    static const char *const bad[] = {"--seeds 2,2", "--seeds x", "--seeds 3-1", "--seeds 1,2 -o x"};
    for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
        snprintf(args, sizeof args, "bench segment '%s/demo/demo.db' %s -q", TSEG_TEST_TMP,
                 bad[b]);
        CHECK_EQ(run_cmd(args, out, sizeof out), 2);
        CHECK(strstr(out, "--seeds") != NULL);
    }
}

/* bench speed on the demo's database: one timed run of one model, as JSON with the run's
   wall-clock and CPU seconds and the stages it reported; bad options exit 2. */
static void test_bench_speed(void)
{
    char args[1024];
    static char out[1 << 16];
    snprintf(args, sizeof args, "bench speed '%s/demo/demo.db' --models Cross01 --repeat 1 --json -q",
             TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 0);
    CHECK(strstr(out, "\"name\":\"Cross01\"") != NULL || strstr(out, "\"name\": \"Cross01\"") != NULL);
    const char *w = strstr(out, "\"models\"");
    w = w ? strstr(w, "\"wall\":") : NULL;
    double wall = -1;
    if (w && sscanf(w + strlen("\"wall\":"), "%lf", &wall) != 1) wall = -1;
    CHECK(wall > 0);
    CHECK(strstr(out, "\"prepare\"") != NULL && strstr(out, "\"score\"") != NULL);
    snprintf(args, sizeof args, "bench speed '%s/demo/demo.db' --repeat 0", TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 2);
    snprintf(args, sizeof args, "bench speed '%s/demo/demo.db' --peer '%s/no-such-peer'",
             TSEG_TEST_TMP, TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 2);
    CHECK(strstr(out, "no-such-peer") != NULL);
}

/* The demo's ingest stored boundary statistics for every human segmentation (info --json). */
static void test_info_boundary_stats(void)
{
    char args[1024];
    static char out[1 << 16];
    snprintf(args, sizeof args, "info '%s/demo/demo.db' --json", TSEG_TEST_TMP);
    CHECK_EQ(run_cmd(args, out, sizeof out), 0);
    long long human = -1, stats = -2;
    const char *h = strstr(out, "\"human_segmentations\":");
    const char *b = strstr(out, "\"boundary_stats\":");
    CHECK(h != NULL && b != NULL);
    if (!h || !b) return;
    CHECK_EQ(sscanf(h, "\"human_segmentations\":%lld", &human), 1);
    CHECK_EQ(sscanf(b, "\"boundary_stats\":%lld", &stats), 1);
    CHECK(human > 0);
    CHECK_EQ(stats, human);
}

/* `transeg --version` prints "transeg MAJOR.MINOR.PATCH". */
static void test_version(void)
{
    char out[256];
    CHECK_EQ(run_cmd("--version", out, sizeof out), 0);
    int major = -1, minor = -1, patch = -1;
    CHECK_EQ(sscanf(out, "transeg %d.%d.%d", &major, &minor, &patch), 3);
    CHECK(major >= 0 && minor >= 0 && patch >= 0);
}

/*
 * The read commands on a copy of the demo's database in a folder made read-only: each
 * succeeds, and nothing appears beside the database (no -wal, -shm, .flann files), which
 * holds also when the tests run as root, whom chmod does not stop.
 */
static void test_readonly_database(void)
{
    char dir[600], db[700], cmd[4096], args[4096];
    static char out[1 << 16];
    snprintf(dir, sizeof dir, "%s/readonly_db", TSEG_TEST_TMP);
    snprintf(db, sizeof db, "%s/demo.db", dir);
    snprintf(cmd, sizeof cmd,
             "chmod -R u+w '%s' 2>/dev/null; rm -rf '%s' && mkdir '%s' && "
             "cp '%s/demo/demo.db' '%s' && chmod 555 '%s'",
             dir, dir, dir, TSEG_TEST_TMP, dir, dir);
    CHECK_EQ(system(cmd), 0);
    const char *mesh = "demo/queries/Jack/Jack01.off";
    static const char *const commands[] = {
        "info '%s' --json",
        "query '%s' '%s/%s' -k 3",
        "segment '%s' '%s/%s' -q -o '%s/readonly_out.seg'",
        "label '%s' '%s/%s' -q -o '%s/readonly_out_labels.txt'",
        "bench retrieval '%s' -q",
    };
    for (size_t c = 0; c < sizeof commands / sizeof commands[0]; c++) {
        snprintf(args, sizeof args, commands[c], db, TSEG_TEST_TMP, mesh, TSEG_TEST_TMP);
        int rc = run_cmd(args, out, sizeof out);
        if (rc != 0) fprintf(stderr, "transeg %s:\n%s\n", args, out);
        CHECK_EQ(rc, 0);
    }
    snprintf(cmd, sizeof cmd, "test \"$(ls -A '%s')\" = demo.db", dir);
    CHECK_EQ(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "chmod 755 '%s'", dir);
    CHECK_EQ(system(cmd), 0);
}

int main(int argc, char **argv)
{
    RUN(test_help);
    RUN(test_version);
    RUN(test_misuse);
    RUN(test_generate);
    if (argc < 2 || strcmp(argv[1], "--no-demo") != 0) {
        RUN(test_demo);
        RUN(test_invariance);
        RUN(test_params);
        RUN(test_bench_segment_oracle);
        RUN(test_bench_segment_seeds);
        RUN(test_bench_speed);
        RUN(test_info_boundary_stats);
        RUN(test_readonly_database);
    }
    return check_report();
}
