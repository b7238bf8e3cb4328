/*
 * Tests the cross-category composition end to end (method paper Fig. 6) with the binary:
 * `transeg generate --compose` writes a shape made of the Dumbbell's body and the Jack's
 * spikes; a database holding the generated Jack and Dumbbell shapes segments it and labels
 * the segments (category_retrieval=0: labels from every retrieved shape, as in the paper's
 * hand-picked database); each part must get the label of its own category: the neck the
 * Dumbbell's "neck", the spikes the Jack's "spike", and both categories' labels appear.
 */
#include "check.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

/* Run the binary with printf-built arguments; its exit status. */
static int run(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static int run(const char *fmt, ...)
{
    char args[2048], cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(cmd, sizeof cmd, "'%s' %s", TSEG_BINARY, args);
    int status = system(cmd);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* Per-face label index (into names [n_names], -1 = other) of a labeled-PSB labels file. */
static int read_labels(const char *path, int32_t n_faces, const char *const *names, int n_names,
                       int *out)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    static char line[1 << 20];
    int current = -1, n_read = 0;
    for (int32_t i = 0; i < n_faces; i++) out[i] = -2;
    for (int is_name = 1; fgets(line, sizeof line, f); is_name = !is_name) {
        if (is_name) {
            line[strcspn(line, "\r\n")] = 0;
            current = -1;
            for (int k = 0; k < n_names; k++)
                if (!strcmp(line, names[k])) current = k;
            continue;
        }
        for (char *t = strtok(line, " \r\n"); t; t = strtok(NULL, " \r\n")) {
            long face = strtol(t, NULL, 10) - 1;
            if (face >= 0 && face < n_faces) {
                out[face] = current;
                n_read++;
            }
        }
    }
    fclose(f);
    return n_read;
}

static void test_composed_labels(void)
{
    char dir[1024], manifest[1200];
    snprintf(dir, sizeof dir, "%s/compose", TSEG_TEST_TMP);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir);
    CHECK_EQ(system(cmd), 0);
    CHECK_EQ(run("generate '%s/coll' --per-category 4 --subdivisions 4 --seed 1", dir), 0);
    CHECK_EQ(run("generate '%s/q' --compose --per-category 1 --subdivisions 4 --seed 2", dir), 0);
    /* the database: the Jack and Dumbbell shapes of the collection */
    snprintf(manifest, sizeof manifest, "%s/coll/jd.tsv", dir);
    snprintf(cmd, sizeof cmd, "grep -P '\\t(Jack|Dumbbell)\\t' '%s/coll/manifest.tsv' > '%s'",
             dir, manifest);
    CHECK_EQ(system(cmd), 0);
    CHECK_EQ(run("ingest '%s/jd.db' '%s' -q", dir, manifest), 0);
    CHECK_EQ(run("segment '%s/jd.db' '%s/q/Composed/Composed01.off' -o '%s/c.seg' -q", dir, dir,
                 dir), 0);
    CHECK_EQ(run("label '%s/jd.db' '%s/q/Composed/Composed01.off' --seg '%s/c.seg' -o "
                 "'%s/c_labels.txt' --param category_retrieval=0 -q", dir, dir, dir, dir), 0);

    /* the face count from the OFF header */
    char path[1200];
    snprintf(path, sizeof path, "%s/q/Composed/Composed01.off", dir);
    FILE *off = fopen(path, "r");
    CHECK(off != NULL);
    if (!off) return;
    char magic[8];
    int nv = 0, nf = 0, ne = 0;
    CHECK_EQ(fscanf(off, "%7s %d %d %d", magic, &nv, &nf, &ne), 4);
    fclose(off);
    CHECK(nf > 1000);
    static const char *const names[] = {"bulb", "neck", "spike", "body", "arm"};
    int *truth = malloc((size_t)nf * sizeof *truth), *pred = malloc((size_t)nf * sizeof *pred);
    snprintf(path, sizeof path, "%s/q/Composed/Composed01_labels.txt", dir);
    CHECK_EQ(read_labels(path, nf, names, 5, truth), nf);
    snprintf(path, sizeof path, "%s/c_labels.txt", dir);
    CHECK_EQ(read_labels(path, nf, names, 5, pred), nf);
    long n[3] = {0, 0, 0}, hit[3] = {0, 0, 0}, used[5] = {0, 0, 0, 0, 0};
    for (int f = 0; f < nf; f++) {
        CHECK(truth[f] >= 0 && truth[f] < 3);
        if (truth[f] < 0 || truth[f] > 2) continue;
        n[truth[f]]++;
        hit[truth[f]] += pred[f] == truth[f];
        if (pred[f] >= 0) used[pred[f]]++;
    }
    fprintf(stderr, "neck %ld/%ld neck, spike %ld/%ld spike, bulb %ld/%ld bulb\n", hit[1], n[1],
            hit[2], n[2], hit[0], n[0]);
    /* the Dumbbell's part gets the Dumbbell's label, the Jack's parts the Jack's */
    CHECK(10 * hit[1] > 8 * n[1]);
    CHECK(10 * hit[2] > 4 * n[2]);
    long spike_as_other = 0;
    for (int f = 0; f < nf; f++)
        spike_as_other += truth[f] == 2 && pred[f] != 2;
    CHECK(2 * hit[2] > spike_as_other); /* no other label covers as many spike faces */
    CHECK(used[1] > 0 && used[2] > 0);  /* labels of both categories in one result */
    free(truth);
    free(pred);
}

int main(void)
{
    RUN(test_composed_labels);
    return check_report();
}
