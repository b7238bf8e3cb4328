/*
 * Tests batch runs of segment, label and query (cli/batch.h) on a small generated collection:
 * several meshes on two threads give byte for byte what single runs give; folders and @lists
 * expand; a bad mesh fails alone (exit 3) while the others are written; -o - writes to
 * stdout; an unwritable output or two meshes of one name are refused before any work.
 */
#include "check.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

static char root[1024], db[1100];
static const char *const names[3] = {"Cross01", "Jack01", "Tripod01"};

/* Run transeg with args; its stdout (and stderr too when with_stderr) into out [size]. */
static int run(const char *args, int with_stderr, char *out, size_t size)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s %s", root, TSEG_BINARY, args,
             with_stderr ? "2>&1" : "2>/dev/null");
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t n = 0, got;
    char sink[4096];
    while ((got = fread(out && n + 1 < size ? out + n : sink, 1,
                        out && n + 1 < size ? size - 1 - n : sizeof sink, p)) > 0)
        if (out && n + 1 < size) n += got;
    if (out) out[n] = '\0';
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* Run a shell command (printf format) in root. */
static int sh(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static int sh(const char *fmt, ...)
{
    char cmd[6144];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    char full[8400];
    snprintf(full, sizeof full, "cd '%s' && %s", root, cmd);
    return system(full);
}

/* Do files a and b (relative to root) hold the same bytes? */
static int same_file(const char *a, const char *b)
{
    return sh("cmp -s '%s' '%s'", a, b) == 0;
}

static int exists(const char *rel)
{
    char path[2200];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    struct stat st;
    return stat(path, &st) == 0;
}

/* A collection of 8 shapes, three unseen query meshes in meshes/ and their single runs. */
static int setup(void)
{
    snprintf(root, sizeof root, "%s/batch", TSEG_TEST_TMP);
    snprintf(db, sizeof db, "%s/t.db", root);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s/meshes'", root, root);
    if (system(cmd) != 0) return -1;
    static char out[1 << 16];
    if (run("generate gen --per-category 2 --subdivisions 2 --seed 1", 1, out, sizeof out) ||
        run("generate queries --per-category 1 --subdivisions 2 --seed 2", 1, out, sizeof out) ||
        run("ingest t.db gen/manifest.tsv -q", 1, out, sizeof out)) {
        fprintf(stderr, "setup failed:\n%s\n", out);
        return -1;
    }
    char args[1024];
    for (int i = 0; i < 3; i++) {
        char category[64];
        snprintf(category, sizeof category, "%.*s", (int)strlen(names[i]) - 2, names[i]);
        snprintf(cmd, sizeof cmd, "cp 'queries/%s/%s.off' meshes/", category, names[i]);
        if (sh("%s", cmd) != 0) return -1;
        snprintf(args, sizeof args, "segment t.db meshes/%s.off -q -o single_%s.seg", names[i],
                 names[i]);
        if (run(args, 1, out, sizeof out) != 0) return -1;
        if (i == 2) continue; /* label is compared on two meshes */
        snprintf(args, sizeof args, "label t.db meshes/%s.off -q -o single_%s_labels.txt", names[i],
                 names[i]);
        if (run(args, 1, out, sizeof out) != 0) return -1;
    }
    return 0;
}

/* Three meshes on two threads equal three single runs, byte for byte (segment and label). */
static void test_parallel_equals_single(void)
{
    static char out[1 << 16];
    int rc = run("segment t.db meshes/Cross01.off meshes/Jack01.off meshes/Tripod01.off "
                 "--out-dir D -j 2 --ply",
                 1, out, sizeof out);
    if (rc != 0) fprintf(stderr, "%s\n", out);
    CHECK_EQ(rc, 0);
    rc =
        run("label t.db meshes/Cross01.off meshes/Jack01.off --out-dir D -j 2", 1, out, sizeof out);
    CHECK_EQ(rc, 0);
    char a[256], b[256];
    for (int i = 0; i < 3; i++) {
        snprintf(a, sizeof a, "D/%s.seg", names[i]);
        snprintf(b, sizeof b, "single_%s.seg", names[i]);
        CHECK(same_file(a, b));
        snprintf(a, sizeof a, "D/%s.ply", names[i]);
        CHECK(exists(a));
        if (i == 2) continue;
        snprintf(a, sizeof a, "D/%s_labels.txt", names[i]);
        snprintf(b, sizeof b, "single_%s_labels.txt", names[i]);
        CHECK(same_file(a, b));
    }
    /* the single run's PLY equals the batch's */
    CHECK_EQ(run("segment t.db meshes/Jack01.off -q -o /dev/null --ply single_Jack01.ply", 1, out,
                 sizeof out),
             0);
    CHECK(same_file("D/Jack01.ply", "single_Jack01.ply"));
    CHECK(sh("ls D | grep -q '\\.tmp$'") != 0); /* no temporary file left */
}

/* A folder and an @list (with a comment and a blank line) expand to their meshes. */
static void test_folder_and_list(void)
{
    static char out[1 << 16];
    CHECK_EQ(sh("printf '# two of them\\nmeshes/Tripod01.off\\n\\n  meshes/Cross01.off\\n' > "
                "list.txt"),
             0);
    CHECK_EQ(run("segment t.db @list.txt --out-dir L -q", 1, out, sizeof out), 0);
    CHECK(same_file("L/Tripod01.seg", "single_Tripod01.seg"));
    CHECK(same_file("L/Cross01.seg", "single_Cross01.seg"));
    CHECK(!exists("L/Jack01.seg"));
    /* a folder: its meshes sorted by name; one JSON array entry per mesh, in input order
       whatever the threads */
    static char json[1 << 16];
    CHECK_EQ(run("query t.db meshes -k 2 --json -j 2", 0, json, sizeof json), 0);
    CHECK(json[0] == '[');
    const char *c = strstr(json, "\"query\":\"meshes/Cross01.off\"");
    const char *j = strstr(json, "\"query\":\"meshes/Jack01.off\"");
    const char *t = strstr(json, "\"query\":\"meshes/Tripod01.off\"");
    CHECK(c && j && t && c < j && j < t);
    /* a folder without meshes is an error naming it */
    CHECK_EQ(sh("mkdir -p empty"), 0);
    CHECK_EQ(run("query t.db empty", 1, out, sizeof out), 1);
    CHECK(strstr(out, "empty") && strstr(out, "no mesh"));
}

/* A bad mesh among good ones: exit 3, the good outputs written, the bad one named. */
static void test_bad_mesh(void)
{
    CHECK_EQ(sh("mkdir -p mixed && cp meshes/*.off mixed/ && "
                "printf 'OFF\\n3 1 0\\n0 0 0\\n1 0 0\\n' > mixed/Broken.off"),
             0);
    static char out[1 << 16];
    CHECK_EQ(run("segment t.db mixed --out-dir B -j 2", 1, out, sizeof out), 3);
    CHECK(strstr(out, "1 of 4 meshes failed") != NULL);
    CHECK(strstr(out, "mixed/Broken.off") != NULL);
    char a[256], b[256];
    for (int i = 0; i < 3; i++) {
        snprintf(a, sizeof a, "B/%s.seg", names[i]);
        snprintf(b, sizeof b, "single_%s.seg", names[i]);
        CHECK(same_file(a, b));
    }
    CHECK(!exists("B/Broken.seg"));
    static char json[1 << 18];
    CHECK_EQ(run("query t.db mixed --json -q -j 2", 0, json, sizeof json), 3);
    const char *e = strstr(json, "{\"query\":\"mixed/Broken.off\",\"error\":");
    CHECK(e != NULL);
    int entries = 0;
    for (const char *p = json; (p = strstr(p, "{\"query\":")) != NULL; p++)
        entries++;
    CHECK_EQ(entries, 4);
    /* only failures: exit 1 */
    CHECK_EQ(run("segment t.db mixed/Broken.off @list.txt --json -q --max-faces 1", 0, json,
                 sizeof json),
             1);
}

/* -o - (and segment without -o) writes the .seg to stdout, the summary to stderr. */
static void test_stdout(void)
{
    CHECK_EQ(sh("'%s' segment t.db meshes/Jack01.off -o - > stdout.seg 2> stdout.err", TSEG_BINARY),
             0);
    CHECK(same_file("stdout.seg", "single_Jack01.seg"));
    CHECK_EQ(sh("grep -q 'segments (320 faces)' stdout.err"), 0);
    CHECK_EQ(sh("'%s' segment t.db meshes/Jack01.off -q > default.seg", TSEG_BINARY), 0);
    CHECK(same_file("default.seg", "single_Jack01.seg"));
    CHECK(!exists("-"));
    CHECK_EQ(sh("'%s' label t.db meshes/Jack01.off -q -o - > stdout_labels.txt", TSEG_BINARY), 0);
    CHECK(same_file("stdout_labels.txt", "single_Jack01_labels.txt"));
}

/* Outputs that cannot be written are refused before any transfer starts: no progress line. */
static void test_unwritable(void)
{
    static char out[1 << 16];
    CHECK_EQ(sh("touch plainfile"), 0);
    /* a file where the folder should be: unwritable even for root */
    CHECK_EQ(run("segment t.db meshes/Jack01.off -o plainfile/x.seg", 1, out, sizeof out), 1);
    CHECK(strstr(out, "plainfile/x.seg") != NULL);
    CHECK(strstr(out, "shape diameter") == NULL && strstr(out, "segments (") == NULL);
    CHECK_EQ(run("segment t.db meshes --out-dir plainfile/sub", 1, out, sizeof out), 1);
    CHECK(strstr(out, "plainfile/sub") != NULL);
    CHECK(strstr(out, "segment 1/3") == NULL);
    CHECK_EQ(run("label t.db meshes/Jack01.off --ply plainfile/x.ply", 1, out, sizeof out), 1);
    CHECK(strstr(out, "plainfile/x.ply") != NULL && strstr(out, "labeled") == NULL);
    /* misuse, also before any work */
    CHECK_EQ(run("segment t.db meshes/Jack01.off meshes/Cross01.off -o x.seg", 1, out, sizeof out),
             2);
    CHECK_EQ(run("segment t.db meshes", 1, out, sizeof out), 2);
    CHECK(strstr(out, "--out-dir") != NULL);
    CHECK_EQ(run("segment t.db meshes --out-dir X --ply X.ply", 1, out, sizeof out), 2);
    CHECK(!exists("X"));
    CHECK_EQ(run("segment t.db meshes/Jack01.off -o - --json", 1, out, sizeof out), 2);
}

/* Two meshes of one name in an output folder are refused before anything is written. */
static void test_duplicate_stems(void)
{
    CHECK_EQ(sh("mkdir -p other && cp meshes/Jack01.off other/"), 0);
    static char out[1 << 16];
    CHECK_EQ(run("segment t.db meshes other --out-dir Dup -j 2", 1, out, sizeof out), 2);
    CHECK(strstr(out, "Jack01") != NULL && strstr(out, "same name") != NULL);
    CHECK(!exists("Dup"));
}

int main(void)
{
    if (setup() != 0) {
        fprintf(stderr, "test_batch: could not build the generated collection\n");
        return 1;
    }
    RUN(test_parallel_equals_single);
    RUN(test_folder_and_list);
    RUN(test_bad_mesh);
    RUN(test_stdout);
    RUN(test_unwritable);
    RUN(test_duplicate_stems);
    return check_report();
}
