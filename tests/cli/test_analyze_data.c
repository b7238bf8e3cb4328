/*
 * Tests `transeg analyze` on the real benchmark (label: data): the human segmentations of
 * psb-mini.tar.xz (76 models, 914 segmentations) must show what Chen et al. 2009 Sec. 4.4
 * reports of them: about seven segments per segmentation, segment areas mostly below the mean
 * (a large body, small appendages: median normalized area well below 1), cut lengths close
 * to their mesh's mean (median near 1), segments nearly convex (small mean distance to the
 * hull), and hulls built for nearly every segment. Skips when the archive is absent.
 */
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

static char out[1 << 21];

static double number_after(const char *from, const char *key)
{
    char pat[128];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *s = from ? strstr(from, pat) : NULL;
    return s ? strtod(s + strlen(pat), NULL) : NAN;
}

/* The overall value of a summary ("mean", "median", ...) of property key. */
static double overall_of(const char *key, const char *summary)
{
    char pat[128];
    snprintf(pat, sizeof pat, "\"key\":\"%s\"", key);
    const char *p = strstr(out, pat);
    snprintf(pat, sizeof pat, "\"%s\":{", summary);
    p = p ? strstr(p, pat) : NULL;
    return number_after(p, "overall");
}

int main(void)
{
    char archive[1024], cmd[4096];
    snprintf(archive, sizeof archive, "%s/psb-mini.tar.xz", TSEG_DATA_DIR);
    struct stat st;
    if (stat(archive, &st) != 0) SKIP("../shared/data/psb-mini.tar.xz is absent");
    snprintf(cmd, sizeof cmd, "'%s' analyze --benchmark '%s' --algorithm human --json -q",
             TSEG_BINARY, archive);
    FILE *p = popen(cmd, "r");
    CHECK(p != NULL);
    if (!p) return check_report();
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = 0;
    int status = pclose(p);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    CHECK(strstr(out, "\"source\":\"psb-mini.tar.xz\"") != NULL);
    CHECK_EQ(number_after(out, "models"), 76);
    CHECK_EQ(number_after(out, "segmentations"), 914);
    double segs = overall_of("segments_per_model", "mean");
    fprintf(stderr, "segments %.2f, area median %.3f, cut median %.3f, convexity mean %.4f\n",
            segs, overall_of("segment_area", "median"), overall_of("cut_length", "median"),
            overall_of("convexity", "mean"));
    CHECK(segs > 6.0 && segs < 10.0);
    CHECK_NEAR(overall_of("segment_area", "mean"), 1.0, 1e-9); /* by construction */
    CHECK(overall_of("segment_area", "median") < 0.8);
    CHECK(fabs(overall_of("cut_length", "median") - 1.0) < 0.15);
    CHECK(overall_of("convexity", "mean") > 0.002 && overall_of("convexity", "mean") < 0.05);
    CHECK(number_after(out, "hull_failures") < 0.01 * 914 * 7);
    return check_report();
}
