/*
 * test_cmd_view.c - cli/cmd_view.c and cli/cmd_report.c as a user meets them: --help, usage
 * errors (exit 2), errors that name the file (exit 1), and a page written from files on disk
 * (a .seg and a labels file told apart by their content).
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
    size_t n = fread(out, 1, out_size - 1, p);
    out[n] = '\0';
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f) return;
    fputs(text, f);
    fclose(f);
}

static void test_help_and_usage(void)
{
    char out[8192];
    CHECK_EQ(run_cmd("view --help", out, sizeof out), 0);
    CHECK(strstr(out, "usage: transeg view") != NULL);
    CHECK_EQ(run_cmd("report --help", out, sizeof out), 0);
    CHECK(strstr(out, "usage: transeg report") != NULL);
    CHECK_EQ(run_cmd("segment --help", out, sizeof out), 0);
    CHECK(strstr(out, "--html OUT.html") != NULL);
    CHECK_EQ(run_cmd("label --help", out, sizeof out), 0);
    CHECK(strstr(out, "--html OUT.html") != NULL);
    CHECK_EQ(run_cmd("view", out, sizeof out), 2);
    CHECK(strstr(out, "no MESH given") != NULL);
    CHECK_EQ(run_cmd("view a.off b.seg", out, sizeof out), 2);
    CHECK(strstr(out, "no -o OUT.html") != NULL);
    CHECK_EQ(run_cmd("view a.off b.seg -o x.html --bogus", out, sizeof out), 2);
    CHECK_EQ(run_cmd("report -o x.html", out, sizeof out), 2);
    CHECK(strstr(out, "no RESULT.json") != NULL);
}

static void test_files(void)
{
    const char *dir = TSEG_TEST_TMP;
    char path[1024], args[4096], out[8192];
    /* A tetrahedron, a .seg of it, a labels file, and a .seg of the wrong length. */
    snprintf(path, sizeof path, "%s/cmd_view_tet.off", dir);
    write_file(path, "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n"
                     "3 1 2 3\n");
    snprintf(path, sizeof path, "%s/cmd_view_tet.seg", dir);
    write_file(path, "0\n0\n1\n2\n");
    snprintf(path, sizeof path, "%s/cmd_view_tet_labels.txt", dir);
    write_file(path, "top\n1 2\nbottom\n3 4\n");
    snprintf(path, sizeof path, "%s/cmd_view_short.seg", dir);
    write_file(path, "0\n1\n");
    snprintf(args, sizeof args,
             "view '%s/cmd_view_tet.off' '%s/cmd_view_tet.seg' '%s/cmd_view_tet_labels.txt' "
             "-o '%s/cmd_view_tet.html'",
             dir, dir, dir, dir);
    CHECK_EQ(run_cmd(args, out, sizeof out), 0);
    CHECK(strstr(out, "4 faces, 2 results") != NULL);
    snprintf(path, sizeof path, "%s/cmd_view_tet.html", dir);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    if (f) {
        static char page[4 << 20];
        size_t n = fread(page, 1, sizeof page - 1, f);
        page[n] = 0;
        fclose(f);
        CHECK(strstr(page, "(3 segments)") != NULL);
        CHECK(strstr(page, "(2 labels)") != NULL);
        CHECK(strstr(page, ">top <small>(2)</small>") != NULL);
    }
    snprintf(args, sizeof args,
             "view '%s/cmd_view_tet.off' '%s/cmd_view_short.seg' -o '%s/cmd_view_x.html'", dir, dir,
             dir);
    CHECK_EQ(run_cmd(args, out, sizeof out), 1);
    CHECK(strstr(out, "cmd_view_short.seg") != NULL);
    snprintf(args, sizeof args,
             "view '%s/cmd_view_tet.off' '%s/cmd_view_none.seg' -o '%s/cmd_view_x.html'", dir, dir,
             dir);
    CHECK_EQ(run_cmd(args, out, sizeof out), 1);
    CHECK(strstr(out, "cmd_view_none.seg") != NULL);
    snprintf(path, sizeof path, "%s/cmd_view_bad.json", dir);
    write_file(path, "{\"overall\": [}");
    snprintf(args, sizeof args, "report '%s' -o '%s/cmd_view_r.html'", path, dir);
    CHECK_EQ(run_cmd(args, out, sizeof out), 1);
    CHECK(strstr(out, "cmd_view_bad.json:1:") != NULL);
}

int main(void)
{
    RUN(test_help_and_usage);
    RUN(test_files);
    return check_report();
}
