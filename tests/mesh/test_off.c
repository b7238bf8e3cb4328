/* Tests mesh/off.c: the strict OFF reader, its line-numbered errors and its repairs. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *cube_off = "OFF\n"
                              "# a unit cube, faces deliberately not sorted\n"
                              "8 12 18\n"
                              "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                              "3 4 5 6\n3 0 2 1\n3 4 6 7\n3 0 3 2\n3 0 1 5\n3 0 5 4\n"
                              "3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";

static tseg_status load_text(const char *name, const char *text, tseg_mesh *m, tseg_error *err)
{
    tseg_mesh_load_params p;
    tseg_mesh_load_params_init(&p);
    tseg_error_clear(err);
    return tseg_mesh_load_memory(name, text, strlen(text), &p, m, err);
}

static void test_cube_order(void)
{
    tseg_mesh m = {0};
    tseg_error err;
    CHECK_EQ(load_text("cube.off", cube_off, &m, &err), TSEG_OK);
    CHECK_EQ(m.n_vertices, 8);
    CHECK_EQ(m.n_faces, 12);
    /* Exact file order. */
    CHECK_EQ(m.faces[0], 4);
    CHECK_EQ(m.faces[1], 5);
    CHECK_EQ(m.faces[2], 6);
    CHECK_EQ(m.faces[3], 0);
    CHECK_EQ(m.faces[4], 2);
    CHECK_EQ(m.faces[35], 7);
    CHECK(m.vertices[3 * 6 + 2] == 1.0);
    CHECK_NEAR(tseg_mesh_total_area(&m), 6.0, 1e-12);
    tseg_mesh_free(&m);
}

static void test_variants_accepted(void)
{
    tseg_mesh m = {0};
    tseg_error err;
    /* Counts on the header line, CRLF, BOM, comments, blank lines, no final newline. */
    const char *t = "\xEF\xBB\xBFOFF 3 1 0\r\n\r\n# c\r\n0 0 0\r\n1 0 0 # x\r\n0 1 0\r\n3 0 1 2";
    CHECK_EQ(load_text("a.off", t, &m, &err), TSEG_OK);
    CHECK_EQ(m.n_faces, 1);
    CHECK(m.vertices[3] == 1.0);
    tseg_mesh_free(&m);
    /* Exponents and signs. */
    t = "OFF\n3 1 0\n-1e-3 +2.5E2 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    CHECK_EQ(load_text("b.off", t, &m, &err), TSEG_OK);
    CHECK(m.vertices[0] == -1e-3 && m.vertices[1] == 250.0);
    tseg_mesh_free(&m);
    /* COFF (a colour per vertex, 3 or 4 values), NOFF (normals), colours after the indices. */
    t = "COFF\n3 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0 255\n0 1 0 0 0 1\n3 0 1 2 0.5 0.5 0.5\n";
    CHECK_EQ(load_text("c.off", t, &m, &err), TSEG_OK);
    CHECK(m.n_faces == 1 && m.vertices[3] == 1.0 && m.vertices[7] == 1.0);
    tseg_mesh_free(&m);
    t = "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2 7\n";
    CHECK_EQ(load_text("n.off", t, &m, &err), TSEG_OK);
    CHECK(m.n_faces == 1 && m.faces[2] == 2);
    tseg_mesh_free(&m);
    t = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0 255\n";
    CHECK_EQ(load_text("f.off", t, &m, &err), TSEG_OK);
    tseg_mesh_free(&m);
    CHECK_EQ(load_text("cx.off", "COFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", &m, &err),
             TSEG_FORMAT);
    CHECK(strstr(err.msg, "line 3") && strstr(err.msg, "6 to 7"));
}

/* Expect TSEG_FORMAT and a message containing every needle. */
static void expect_error(const char *text, const char *needle1, const char *needle2)
{
    tseg_mesh m = {0};
    tseg_error err;
    tseg_status rc = load_text("bad.off", text, &m, &err);
    CHECK_EQ(rc, TSEG_FORMAT);
    CHECK(m.n_faces == 0 && m.faces == NULL && m.vertices == NULL);
    CHECK(strstr(err.msg, "bad.off") != NULL);
    if (needle1 && !strstr(err.msg, needle1)) {
        fprintf(stderr, "  message '%s' lacks '%s'\n", err.msg, needle1);
        CHECK(0);
    }
    if (needle2 && !strstr(err.msg, needle2)) {
        fprintf(stderr, "  message '%s' lacks '%s'\n", err.msg, needle2);
        CHECK(0);
    }
    tseg_mesh_free(&m);
}

static void test_errors(void)
{
    expect_error("", "empty", NULL);
    expect_error("\n\n  \n", "no content", NULL);
    expect_error("4OFF\n3 1 0\n", "variant", "line 1");
    expect_error("OFF BINARY\n", "variant", NULL);
    expect_error("PLY\n", "'OFF'", "line 1");
    expect_error("OFF\n", "counts line is missing", NULL);
    expect_error("OFF\n3 1\n", "3 counts", "line 2");
    expect_error("OFF\n3 1 0 7\n", "3 counts", "line 2");
    expect_error("OFF\n-3 1 0\n", "non-negative", "line 2");
    expect_error("OFF\n0 0 0\n", "empty mesh", "line 2");
    expect_error("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "empty mesh", NULL);
    expect_error("OFF\n99999999999 1 0\n", "too large", NULL);
    expect_error("OFF\n100000 100000 0\n0 0 0\n", "truncated", "line 2");
    /* Comment padding gets past the byte-count precheck to the line-level truncation test. */
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n# padding padding padding padding\n", "truncated",
                 "expected 3 vertices, found 2");
    expect_error("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n# padding padding\n", "truncated",
                 "found 1");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n", "non-finite", "line 4");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", "non-finite", "line 4");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 1e999\n0 1 0\n3 0 1 2\n", "non-finite", NULL);
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0x\n0 1 0\n3 0 1 2\n", "malformed", "line 4");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "3 coordinates", "line 4");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0 1\n0 1 0\n3 0 1 2\n", "3 coordinates", "line 4");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "out of range", "line 6");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "out of range", "line 6");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", "malformed", "line 6");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "at least 3", "line 6");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "expected 3 vertex", "line 6");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0\n", "unexpected token", "line 6");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n", "after the last face",
                 "line 7");
    expect_error("OFF\n3 1 0\n0 0 0\n1 0\x01 0\n0 1 0\n3 0 1 2\n", "byte 0x01", "line 4");
    /* A corner count the line cannot hold (a fuzzer's find: it was allocated first). */
    expect_error("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n700000000 0 1 2\n",
                 "expected 700000000 vertex indices, found 3", "line 7");
    /* A NUL byte inside a buffer (binary garbage). */
    static const char with_nul[] = "OFF\n3 1 0\n0 0 0\n1 \0 0\n0 1 0\n3 0 1 2\n";
    tseg_mesh m = {0};
    tseg_error err;
    tseg_mesh_load_params p;
    tseg_mesh_load_params_init(&p);
    CHECK_EQ(tseg_mesh_load_memory("nul.off", with_nul, sizeof with_nul - 1, &p, &m, &err),
             TSEG_FORMAT);
    CHECK(strstr(err.msg, "line 4") != NULL);
}

/* A 40-corner polygon (a convex circle of vertices): read without a repeat, refused as
   degenerate with one when degenerate faces are refused (the long-polygon repeat check). */
static void test_long_polygon_repeat(void)
{
    enum { N = 40 };
    char text[4096];
    for (int repeat = 0; repeat < 2; repeat++) {
        int at = snprintf(text, sizeof text, "OFF\n%d 1 0\n", N);
        for (int i = 0; i < N; i++)
            at += snprintf(text + at, sizeof text - (size_t)at, "%.6f %.6f 0\n",
                           cos(2 * 3.14159265358979 * i / N), sin(2 * 3.14159265358979 * i / N));
        at += snprintf(text + at, sizeof text - (size_t)at, "%d", N);
        for (int i = 0; i < N; i++)
            at += snprintf(text + at, sizeof text - (size_t)at, " %d",
                           repeat && i == N - 1 ? 7 : i);
        snprintf(text + at, sizeof text - (size_t)at, "\n");
        tseg_mesh m = {0};
        tseg_error err;
        tseg_mesh_load_params p;
        tseg_mesh_load_params_init(&p);
        p.keep_degenerate = 0;
        tseg_status rc = tseg_mesh_load_memory("circle.off", text, strlen(text), &p, &m, &err);
        if (repeat) {
            CHECK_EQ(rc, TSEG_FORMAT);
            CHECK(strstr(err.msg, "degenerate") != NULL);
        } else {
            CHECK_EQ(rc, TSEG_OK);
            CHECK_EQ(m.n_faces, N - 2);
        }
        tseg_mesh_free(&m);
    }
}

static int n_warnings;
static void count_log(void *user, tseg_log_level level, const char *msg)
{
    (void)user;
    (void)msg;
    if (level == TSEG_LOG_WARN) n_warnings++;
}

static void test_repairs(void)
{
    tseg_mesh m = {0};
    tseg_error err;
    tseg_reporter rep = {count_log, NULL, NULL};
    tseg_mesh_load_params p;
    tseg_mesh_load_params_init(&p);
    p.reporter = &rep;
    const char *degenerate = "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 0 2\n";
    n_warnings = 0;
    CHECK_EQ(tseg_mesh_load_memory("d.off", degenerate, strlen(degenerate), &p, &m, &err), TSEG_OK);
    CHECK_EQ(m.n_faces, 2);
    CHECK_EQ(n_warnings, 1);
    tseg_mesh_free(&m);
    p.keep_degenerate = 0;
    CHECK_EQ(tseg_mesh_load_memory("d.off", degenerate, strlen(degenerate), &p, &m, &err),
             TSEG_FORMAT);
    CHECK(strstr(err.msg, "line 7") && strstr(err.msg, "degenerate"));
    /* Fan triangulation of a quad, in order, unless turned off. */
    p.keep_degenerate = 1;
    const char *quad = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n3 0 2 3\n";
    p.triangulate = 0;
    CHECK_EQ(tseg_mesh_load_memory("q.off", quad, strlen(quad), &p, &m, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "polygon") && strstr(err.msg, "line 7"));
    p.triangulate = 1;
    n_warnings = 0;
    CHECK_EQ(tseg_mesh_load_memory("q.off", quad, strlen(quad), &p, &m, &err), TSEG_OK);
    CHECK_EQ(m.n_faces, 3);
    CHECK_EQ(m.faces[3], 0);
    CHECK_EQ(m.faces[4], 2);
    CHECK_EQ(m.faces[5], 3);
    CHECK(m.origin != NULL);
    CHECK_EQ(tseg_mesh_input_faces(&m), 2);
    CHECK_EQ(m.origin->triangle_face[1], 0);
    CHECK_EQ(m.origin->triangle_face[2], 1);
    CHECK_EQ(n_warnings, 0);
    tseg_mesh_free(&m);
}

static void test_alloc_failures(void)
{
    tseg_mesh_load_params p;
    tseg_mesh_load_params_init(&p);
    int ok = 0;
    for (long n = 0; n < 100 && !ok; n++) {
        tseg_mesh m = {0};
        tseg_error err;
        tseg_alloc_fail_after(n);
        tseg_status rc =
            tseg_mesh_load_memory("cube.off", cube_off, strlen(cube_off), &p, &m, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK) {
            ok = 1;
            CHECK_EQ(m.n_faces, 12);
        } else {
            CHECK_EQ(rc, TSEG_NOMEM);
            CHECK(m.faces == NULL && m.vertices == NULL);
        }
        tseg_mesh_free(&m);
    }
    CHECK(ok);
}

int main(void)
{
    RUN(test_cube_order);
    RUN(test_variants_accepted);
    RUN(test_errors);
    RUN(test_long_polygon_repeat);
    RUN(test_repairs);
    RUN(test_alloc_failures);
    return check_report();
}
