/*
 * Tests mesh/text.c: lines are counted from 1 and returned without their newline (CRLF keeps
 * its CR for the callers' blank trimming), a binary byte before a comment fails with the
 * line number and the reader's hint while comments may hold any byte, tokens split on
 * blanks, integers and reals are read whole with their limits, shown tokens are cut to the
 * buffer, and numbers parse in the C locale.
 */
#include "check.h"
#include "mesh_int.h"

#include <string.h>

static tseg_mesh_int_token tok(const char *s)
{
    tseg_mesh_int_token t = {s, strlen(s)};
    return t;
}

static void test_lines(void)
{
    const char data[] = "first\r\n\n# caf\xc3\xa9 in a comment\nlast";
    tseg_error err = {0};
    tseg_mesh_int_text t = {"x.off", data, data + sizeof data - 1, 0, NULL, &err};
    const char *ls, *le;
    CHECK_EQ(tseg_mesh_int_text_raw_line(&t, &ls, &le), 1);
    CHECK_EQ(t.line, 1);
    CHECK_EQ((int)(le - ls), 6); /* "first\r" */
    CHECK_EQ(tseg_mesh_int_text_raw_line(&t, &ls, &le), 1);
    CHECK_EQ((int)(le - ls), 0);
    CHECK_EQ(tseg_mesh_int_text_raw_line(&t, &ls, &le), 1); /* the comment's bytes are free */
    CHECK_EQ(tseg_mesh_int_text_raw_line(&t, &ls, &le), 1);
    CHECK(le - ls == 4 && memcmp(ls, "last", 4) == 0);
    CHECK_EQ(t.line, 4);
    CHECK_EQ(tseg_mesh_int_text_raw_line(&t, &ls, &le), 0);
}

static void test_binary_byte(void)
{
    const char data[] = "ok\nbad \x01 byte\n";
    tseg_error err = {0};
    tseg_mesh_int_text t = {"m.obj", data, data + sizeof data - 1, 0, NULL, &err};
    const char *ls, *le;
    CHECK_EQ(tseg_mesh_int_text_raw_line(&t, &ls, &le), 1);
    CHECK_EQ(tseg_mesh_int_text_raw_line(&t, &ls, &le), -1);
    CHECK_EQ(err.status, TSEG_FORMAT);
    CHECK(strstr(err.msg, "m.obj: line 2: unexpected byte 0x01 (not a text file?)") != NULL);
    memset(&err, 0, sizeof err);
    tseg_mesh_int_text u = {"m.off", data, data + sizeof data - 1, 0, "not an ASCII OFF file?",
                            &err};
    tseg_mesh_int_text_raw_line(&u, &ls, &le);
    CHECK_EQ(tseg_mesh_int_text_raw_line(&u, &ls, &le), -1);
    CHECK(strstr(err.msg, "(not an ASCII OFF file?)") != NULL);
}

static void test_tokens(void)
{
    const char line[] = "  v\t1.5  -2 \f";
    const char *cur = line, *end = line + sizeof line - 1;
    tseg_mesh_int_token t;
    CHECK_EQ(tseg_mesh_int_next_token(&cur, end, &t), 1);
    CHECK(t.n == 1 && t.s[0] == 'v');
    CHECK_EQ(tseg_mesh_int_next_token(&cur, end, &t), 1);
    double x = 0;
    CHECK_EQ(tseg_mesh_int_token_real(&t, &x), 0);
    CHECK_EQ(x, 1.5);
    CHECK_EQ(tseg_mesh_int_next_token(&cur, end, &t), 1);
    long long v = 0;
    CHECK_EQ(tseg_mesh_int_token_int(&t, 10, &v), 0);
    CHECK_EQ(v, -2);
    CHECK_EQ(tseg_mesh_int_next_token(&cur, end, &t), 0);
    CHECK(tseg_mesh_int_is_blank('\v') && !tseg_mesh_int_is_blank('\n'));
}

static void test_numbers(void)
{
    long long v = 0;
    tseg_mesh_int_token t = tok("+17");
    CHECK_EQ(tseg_mesh_int_token_int(&t, 100, &v), 0);
    CHECK_EQ(v, 17);
    t = tok("101");
    CHECK_EQ(tseg_mesh_int_token_int(&t, 100, &v), -2);
    t = tok("-");
    CHECK_EQ(tseg_mesh_int_token_int(&t, 100, &v), -1);
    t = tok("1x");
    CHECK_EQ(tseg_mesh_int_token_int(&t, 100, &v), -1);
    double x;
    t = tok("nan");
    CHECK_EQ(tseg_mesh_int_token_real(&t, &x), -2);
    t = tok("1e999");
    CHECK_EQ(tseg_mesh_int_token_real(&t, &x), -2);
    t = tok("1.0.0");
    CHECK_EQ(tseg_mesh_int_token_real(&t, &x), -1);
    t = tok("2.5e-1");
    CHECK_EQ(tseg_mesh_int_token_real(&t, NULL), 0);
    char shown[4];
    t = tok("abcdef");
    tseg_mesh_int_token_show(&t, shown, sizeof shown);
    CHECK(strcmp(shown, "abc") == 0);
}

static void test_c_locale(void)
{
    locale_t old;
    locale_t c = tseg_mesh_int_c_locale_enter(&old);
    double x = 0;
    tseg_mesh_int_token t = tok("0.25");
    CHECK_EQ(tseg_mesh_int_token_real(&t, &x), 0);
    CHECK_EQ(x, 0.25);
    tseg_mesh_int_c_locale_leave(c, old);
    tseg_mesh_int_c_locale_leave((locale_t)0, old); /* nothing to undo */
}

int main(void)
{
    RUN(test_lines);
    RUN(test_binary_byte);
    RUN(test_tokens);
    RUN(test_numbers);
    RUN(test_c_locale);
    return check_report();
}
