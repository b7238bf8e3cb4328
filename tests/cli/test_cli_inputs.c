/*
 * Meshes and sources as they come, through the transeg binary, on a generated collection: a
 * zero-area face changes no query result; a quad mesh segments with one .seg line (and one
 * PLY face) per quad; a one-triangle mesh is refused naming the file; ingest follows symbolic
 * links (with a loop among them); a source without models fails and leaves no new database
 * (and an existing one byte for byte as it was); and an unprivileged user queries and
 * segments a read-only database in a read-only folder without changing the folder.
 */
#include "check.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char root[1024];

static int run_cmd(const char *prefix, const char *args, char *out, size_t out_size)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s '%s' %s 2>&1", prefix ? prefix : "", TSEG_BINARY, args);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t n = fread(out, 1, out_size - 1, p);
    out[n] = '\0';
    char sink[4096];
    while (fread(sink, 1, sizeof sink, p) > 0) {
    }
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static int sh(const char *fmt, const char *a, const char *b)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, fmt, a, b);
    return system(cmd);
}

static long count_lines(const char *path, const char *prefix)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[4096];
    long n = 0;
    while (fgets(line, sizeof line, f))
        if (!prefix || strncmp(line, prefix, strlen(prefix)) == 0) n++;
    fclose(f);
    return n;
}

/* The file's bytes (malloc'd, *size); NULL when unreadable. */
static char *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) buf = realloc(buf, cap *= 2);
    }
    fclose(f);
    *size = n;
    return buf;
}

/* Sorted names of a folder, one per line, into out. */
static void listing(const char *dir, char *out, size_t size)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "ls -a '%s'", dir);
    FILE *p = popen(cmd, "r");
    size_t n = p ? fread(out, 1, size - 1, p) : 0;
    out[n] = '\0';
    if (p) pclose(p);
}

static void setup(void)
{
    snprintf(root, sizeof root, "%s/inputs", TSEG_TEST_TMP);
    sh("chmod -R u+w '%s' 2>/dev/null; rm -rf '%s'", root, root);
    CHECK_EQ(mkdir(root, 0755), 0);
    char args[4096], out[8192];
    snprintf(args, sizeof args, "generate '%s/gen' --per-category 2 --subdivisions 2", root);
    CHECK_EQ(run_cmd(NULL, args, out, sizeof out), 0);
    snprintf(args, sizeof args, "ingest '%s/db/g.db' '%s/gen'", root, root);
    char dbdir[2048];
    snprintf(dbdir, sizeof dbdir, "%s/db", root);
    CHECK_EQ(mkdir(dbdir, 0755), 0);
    int rc = run_cmd(NULL, args, out, sizeof out);
    if (rc != 0) fprintf(stderr, "%s\n", out);
    CHECK_EQ(rc, 0);
}

/* gen/Jack/Jack01.off with "3 0 0 1" appended (the header's face count raised). */
static void write_with_zero_area_face(const char *src, const char *dst)
{
    FILE *in = fopen(src, "r"), *out = fopen(dst, "w");
    CHECK(in && out);
    if (!in || !out) return;
    char line[4096];
    int header = 0;
    while (fgets(line, sizeof line, in)) {
        int nv, nf, ne;
        if (header == 1 && sscanf(line, "%d %d %d", &nv, &nf, &ne) == 3) {
            fprintf(out, "%d %d %d\n", nv, nf + 1, ne);
            header = 2;
            continue;
        }
        if (header == 0 && strncmp(line, "OFF", 3) == 0) header = 1;
        fputs(line, out);
    }
    fputs("3 0 0 1\n", out);
    fclose(in);
    fclose(out);
}

static void test_zero_area_face(void)
{
    char mesh[2048], deg[2048], args[8192], a[8192], b[8192];
    snprintf(mesh, sizeof mesh, "%s/gen/Jack/Jack01.off", root);
    snprintf(deg, sizeof deg, "%s/jack_zero.off", root);
    write_with_zero_area_face(mesh, deg);
    snprintf(args, sizeof args, "query '%s/db/g.db' '%s' -k 8 -q", root, mesh);
    CHECK_EQ(run_cmd(NULL, args, a, sizeof a), 0);
    snprintf(args, sizeof args, "query '%s/db/g.db' '%s' -k 8 -q", root, deg);
    CHECK_EQ(run_cmd(NULL, args, b, sizeof b), 0);
    /* The table (the repair's warnings on stderr come before it). */
    const char *ta = strstr(a, "rank"), *tb = strstr(b, "rank");
    CHECK(ta && tb && strcmp(ta, tb) == 0);
    if (!ta || !tb || strcmp(ta, tb) != 0) fprintf(stderr, "without:\n%s\nwith:\n%s\n", a, b);
    CHECK(strstr(b, "jack_zero.off") != NULL); /* the repair is reported */
    /* The segmentation has one line per face of the file, the extra one included. */
    char seg[2048];
    snprintf(seg, sizeof seg, "%s/jack_zero.seg", root);
    snprintf(args, sizeof args, "segment '%s/db/g.db' '%s' -o '%s' -q", root, deg, seg);
    CHECK_EQ(run_cmd(NULL, args, a, sizeof a), 0);
    CHECK(strstr(a, "connected components") == NULL);
    int nv = 0, nf = 0, ne = 0;
    FILE *f = fopen(deg, "r");
    CHECK(f && fscanf(f, "OFF %d %d %d", &nv, &nf, &ne) == 3);
    if (f) fclose(f);
    CHECK_EQ(count_lines(seg, NULL), nf);
}

/* A closed box of n x n quads per side, written as OFF polygons. */
static int write_quad_box(const char *path, int n)
{
    FILE *f = fopen(path, "w");
    if (!f) return 0;
    int nq = 6 * n * n, nv = 6 * (n + 1) * (n + 1);
    fprintf(f, "OFF\n%d %d 0\n", nv, nq);
    /* Each side has its own grid of vertices (the seams repeat positions, which the method
       sees as boundaries: still one shape). */
    for (int side = 0; side < 6; side++)
        for (int i = 0; i <= n; i++)
            for (int j = 0; j <= n; j++) {
                double u = (double)i / n, v = (double)j / n, p[3];
                int axis = side / 2;
                p[axis] = side % 2 ? 1.0 : 0.0;
                p[(axis + 1) % 3] = u;
                p[(axis + 2) % 3] = v;
                fprintf(f, "%g %g %g\n", 3 * p[0], p[1], p[2]);
            }
    for (int side = 0; side < 6; side++)
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                int base = side * (n + 1) * (n + 1);
                int a = base + i * (n + 1) + j, b = a + (n + 1), c = b + 1, d = a + 1;
                if (side % 2)
                    fprintf(f, "4 %d %d %d %d\n", a, b, c, d);
                else
                    fprintf(f, "4 %d %d %d %d\n", a, d, c, b);
            }
    fclose(f);
    return nq;
}

static void test_quads_and_tiny_meshes(void)
{
    char quad[2048], seg[2048], ply[2048], args[8192], out[8192];
    snprintf(quad, sizeof quad, "%s/quadbox.off", root);
    snprintf(seg, sizeof seg, "%s/quadbox.seg", root);
    snprintf(ply, sizeof ply, "%s/quadbox.ply", root);
    int nq = write_quad_box(quad, 6);
    snprintf(args, sizeof args, "segment '%s/db/g.db' '%s' -o '%s' --ply '%s' -q", root, quad, seg,
             ply);
    int rc = run_cmd(NULL, args, out, sizeof out);
    if (rc != 0) fprintf(stderr, "%s\n", out);
    CHECK_EQ(rc, 0);
    CHECK_EQ(count_lines(seg, NULL), nq);
    CHECK_EQ(count_lines(ply, "4 "), nq);
    /* One triangle: refused with the file's name and why. */
    char one[2048];
    snprintf(one, sizeof one, "%s/one.off", root);
    FILE *f = fopen(one, "w");
    if (f) {
        fputs("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", f);
        fclose(f);
    }
    snprintf(args, sizeof args, "segment '%s/db/g.db' '%s' -o '%s/one.seg'", root, one, root);
    CHECK_EQ(run_cmd(NULL, args, out, sizeof out), 1);
    CHECK(strstr(out, "one.off") && strstr(out, "at least 4 faces"));
    snprintf(args, sizeof args, "query '%s/db/g.db' '%s'", root, one);
    CHECK_EQ(run_cmd(NULL, args, out, sizeof out), 1);
    CHECK(strstr(out, "one.off") && strstr(out, "at least 4 faces"));
}

static void test_symlinks_and_empty_sources(void)
{
    char links[2048], args[8192], out[8192];
    snprintf(links, sizeof links, "%s/links", root);
    CHECK_EQ(mkdir(links, 0755), 0);
    /* Every folder and the manifest as a link, plus a link back up (a loop). */
    CHECK_EQ(
        sh("cd '%s' && for d in ../gen/*; do ln -s \"$d\" .; done && ln -s .. up", links, NULL), 0);
    snprintf(args, sizeof args, "ingest '%s/linked.db' '%s'", root, links);
    int rc = run_cmd(NULL, args, out, sizeof out);
    if (rc != 0) fprintf(stderr, "%s\n", out);
    CHECK_EQ(rc, 0);
    CHECK(strstr(out, "8 models") != NULL);

    /* No model: exit 1 naming the source, no new database; an old one unchanged. */
    char empty[2048], db[2048];
    snprintf(empty, sizeof empty, "%s/empty", root);
    CHECK_EQ(mkdir(empty, 0755), 0);
    snprintf(db, sizeof db, "%s/new.db", root);
    snprintf(args, sizeof args, "ingest '%s' '%s'", db, empty);
    CHECK_EQ(run_cmd(NULL, args, out, sizeof out), 1);
    CHECK(strstr(out, empty) != NULL);
    CHECK(access(db, F_OK) != 0);
    snprintf(args, sizeof args, "ingest '%s' '%s/nothing-here.tar.xz'", db, root);
    CHECK_EQ(run_cmd(NULL, args, out, sizeof out), 1);
    CHECK(access(db, F_OK) != 0);
    snprintf(args, sizeof args, "ingest '%s' '%s/one.off'", db, root);
    CHECK_EQ(run_cmd(NULL, args, out, sizeof out), 1);
    CHECK(access(db, F_OK) != 0);
    snprintf(db, sizeof db, "%s/linked.db", root);
    size_t n_before = 0, n_after = 0;
    char *before = slurp(db, &n_before);
    snprintf(args, sizeof args, "ingest '%s' '%s'", db, empty);
    CHECK_EQ(run_cmd(NULL, args, out, sizeof out), 1);
    char *after = slurp(db, &n_after);
    CHECK(before && after && n_before == n_after && memcmp(before, after, n_before) == 0);
    free(before);
    free(after);
}

/* How to run a command as an unprivileged user; NULL when this process cannot. */
static const char *unprivileged_prefix(void)
{
    if (geteuid() != 0) return "";
    static const char *const candidates[] = {
        "setpriv --reuid=nobody --regid=nogroup --clear-groups",
        "runuser -u nobody --",
    };
    for (size_t i = 0; i < sizeof candidates / sizeof candidates[0]; i++) {
        char cmd[512];
        snprintf(cmd, sizeof cmd, "%s '%s' --version >/dev/null 2>&1", candidates[i], TSEG_BINARY);
        if (system(cmd) == 0) return candidates[i];
    }
    return NULL;
}

static void test_readonly_database(void)
{
    const char *prefix = unprivileged_prefix();
    if (!prefix) {
        fprintf(stderr, "test_readonly_database: skipped: running as root and neither setpriv "
                        "nor runuser can drop to user nobody\n");
        return;
    }
    char dbdir[2048], outdir[2048], seg[4096], args[8192], out[8192], before[8192], after[8192];
    snprintf(dbdir, sizeof dbdir, "%s/db", root);
    snprintf(outdir, sizeof outdir, "%s/out", root);
    CHECK_EQ(mkdir(outdir, 0777), 0);
    CHECK_EQ(chmod(outdir, 0777), 0);
    CHECK_EQ(sh("chmod 444 '%s/g.db' && chmod 555 '%s'", dbdir, dbdir), 0);
    listing(dbdir, before, sizeof before);
    snprintf(args, sizeof args, "query '%s/g.db' '%s/gen/Cross/Cross01.off' -q", dbdir, root);
    int rc = run_cmd(prefix, args, out, sizeof out);
    if (rc != 0) fprintf(stderr, "%s\n", out);
    CHECK_EQ(rc, 0);
    snprintf(args, sizeof args, "segment '%s/g.db' '%s/gen/Cross/Cross01.off' -o '%s/c.seg' -q",
             dbdir, root, outdir);
    rc = run_cmd(prefix, args, out, sizeof out);
    if (rc != 0) fprintf(stderr, "%s\n", out);
    CHECK_EQ(rc, 0);
    snprintf(seg, sizeof seg, "%s/c.seg", outdir);
    CHECK(count_lines(seg, NULL) > 0);
    listing(dbdir, after, sizeof after);
    if (strcmp(before, after) != 0) fprintf(stderr, "before:\n%s\nafter:\n%s\n", before, after);
    CHECK(strcmp(before, after) == 0);
    sh("chmod 755 '%s' && chmod 644 '%s/g.db'", dbdir, dbdir);
}

int main(void)
{
    RUN(setup);
    RUN(test_zero_area_face);
    RUN(test_quads_and_tiny_meshes);
    RUN(test_symlinks_and_empty_sources);
    RUN(test_readonly_database);
    return check_report();
}
