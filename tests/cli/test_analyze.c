/*
 * Tests `transeg analyze` (cli/cmd_analyze.c) on a generated collection: the JSON has the
 * documented shape (five properties with bin edges, overall and per-category fractions that
 * sum to 1, means), the human segment counts are the generator's (a Jack has a body and six
 * spikes), an algorithm folder is read in both layouts (DIR/<id>.seg and
 * DIR/<id>/<id>_<k>.seg), a model without a segmentation there is reported (exit 3), and
 * usage errors exit 2.
 */
#include "check.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

static char out[1 << 20];

/* Run the binary with printf-built arguments, stdout into out; its exit status. */
static int run(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static int run(const char *fmt, ...)
{
    char args[4096], cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(cmd, sizeof cmd, "'%s' %s", TSEG_BINARY, args);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = 0;
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* The number after "key": at or after from (NaN when absent). */
static double number_after(const char *from, const char *key)
{
    char pat[128];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *s = strstr(from, pat);
    return s ? strtod(s + strlen(pat), NULL) : NAN;
}

/* Sum of the numbers of the JSON array that follows "key": at or after from. */
static double array_sum(const char *from, const char *key, int *out_n)
{
    char pat[128];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *s = strstr(from, pat);
    *out_n = 0;
    if (!s) return NAN;
    s = strchr(s, '[');
    double sum = 0;
    for (s++; *s && *s != ']';) {
        char *end;
        double v = strtod(s, &end);
        if (end == s) {
            s++;
            continue;
        }
        sum += v;
        (*out_n)++;
        s = end;
    }
    return sum;
}

static void test_generated(void)
{
    char dir[1024], cmd[8192];
    snprintf(dir, sizeof dir, "%s/analyze", TSEG_TEST_TMP);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s/algo/Cross01'", dir, dir);
    CHECK_EQ(system(cmd), 0);
    CHECK_EQ(run("generate '%s/coll' --per-category 2 --subdivisions 2 2>/dev/null", dir), 0);
    CHECK_EQ(run("analyze --benchmark '%s/coll' --algorithm human --json -q", dir), 0);
    CHECK(strstr(out, "\"command\":\"analyze\"") != NULL);
    CHECK(strstr(out, "\"algorithm\":\"human\"") != NULL);
    CHECK(strstr(out, "\"source\":\"coll\"") != NULL);
    CHECK_EQ(number_after(out, "models"), 8);
    CHECK_EQ(number_after(out, "segmentations"), 16);
    static const char *keys[] = {"segments_per_model", "segment_area", "convexity", "cut_length",
                                 "area_fraction"};
    for (int k = 0; k < 5; k++) {
        char pat[64];
        snprintf(pat, sizeof pat, "\"key\":\"%s\"", keys[k]);
        const char *p = strstr(out, pat);
        CHECK(p != NULL);
        if (!p) continue;
        int n_edges = 0, n_overall = 0, n_jack = 0;
        array_sum(p, "bin_edges", &n_edges);
        CHECK_NEAR(array_sum(p, "overall", &n_overall), 1.0, 1e-9);
        CHECK_EQ(n_overall, n_edges - 1);
        CHECK_NEAR(array_sum(p, "Jack", &n_jack), 1.0, 1e-9);
        CHECK_EQ(n_jack, n_overall);
        CHECK(strstr(p, "\"mean\":{") != NULL);
    }
    /* the Jack's human segmentations: a body and six spikes */
    const char *segs = strstr(out, "\"key\":\"segments_per_model\"");
    const char *mean = segs ? strstr(segs, "\"mean\":{") : NULL;
    CHECK(mean != NULL);
    if (mean) CHECK_NEAR(number_after(mean, "Jack"), 7.0, 1e-9);

    /* an algorithm folder: one model as DIR/<id>.seg, one as DIR/<id>/<id>_<k>.seg */
    snprintf(cmd, sizeof cmd,
             "cp '%s/coll/Jack/Jack01_0.seg' '%s/algo/Jack01.seg' && "
             "cp '%s/coll/Cross/Cross01_0.seg' '%s/algo/Cross01/Cross01_0.seg' && "
             "cp '%s/coll/Cross/Cross01_1.seg' '%s/algo/Cross01/Cross01_3.seg'",
             dir, dir, dir, dir, dir, dir);
    CHECK_EQ(system(cmd), 0);
    CHECK_EQ(run("analyze --benchmark '%s/coll' --algorithm '%s/algo' -o '%s/a.json' -q", dir,
                 dir, dir), 3);
    CHECK(strstr(out, "overall") != NULL); /* the table */
    snprintf(cmd, sizeof cmd, "%s/a.json", dir);
    FILE *f = fopen(cmd, "r");
    CHECK(f != NULL);
    if (f) {
        size_t n = fread(out, 1, sizeof out - 1, f);
        out[n] = 0;
        fclose(f);
        CHECK_EQ(number_after(out, "models"), 2);
        CHECK_EQ(number_after(out, "failed"), 6);
        CHECK_EQ(number_after(out, "segmentations"), 3);
    }
    CHECK_EQ(run("analyze --benchmark '%s/coll' 2>&1", dir), 2);
    CHECK(strstr(out, "--algorithm are required") != NULL);
    CHECK_EQ(run("analyze --bogus 2>&1"), 2);
    CHECK_EQ(run("analyze --benchmark '%s/nothing' --algorithm human -q 2>&1", dir), 1);
    CHECK(strstr(out, "nothing") != NULL);
    CHECK_EQ(run("analyze --help"), 0);
    CHECK(strstr(out, "convexity") != NULL);
}

int main(void)
{
    RUN(test_generated);
    return check_report();
}
