/* Tests ingest/text.c: the line cursor (LF, CR LF, unterminated last line), blanks, unsigned
   decimals with overflow, excerpts and copies. */
#include "check.h"
#include "text_int.h"

#include <string.h>

static void test_lines(void)
{
    const char text[] = "one\r\ntwo\n\n  \nlast";
    tseg_text_lines cur = {text, sizeof text - 1, 0, 0};
    const char *s, *e;
    CHECK(tseg_text_next_line(&cur, &s, &e));
    CHECK_EQ(e - s, 3);
    CHECK(!strncmp(s, "one", 3)); /* the CR is not part of the line */
    CHECK_EQ(cur.line, 1);
    CHECK(tseg_text_next_line(&cur, &s, &e));
    CHECK(!strncmp(s, "two", 3));
    CHECK(tseg_text_next_line(&cur, &s, &e));
    CHECK(tseg_text_is_empty(s, e));
    CHECK(tseg_text_next_line(&cur, &s, &e));
    CHECK(tseg_text_is_empty(s, e)); /* blanks only */
    CHECK(!tseg_text_rest_is_empty(&cur)); /* "last" follows */
    CHECK_EQ(cur.line, 5);
    CHECK(!tseg_text_next_line(&cur, &s, &e));

    const char tail[] = "x\n\n \r\n";
    tseg_text_lines t = {tail, sizeof tail - 1, 0, 0};
    CHECK(tseg_text_next_line(&t, &s, &e));
    CHECK(tseg_text_rest_is_empty(&t));
    tseg_text_lines none = {"", 0, 0, 0};
    CHECK(!tseg_text_next_line(&none, &s, &e));
    CHECK(tseg_text_is_blank('\t'));
    CHECK(!tseg_text_is_blank('x'));
}

static void test_numbers(void)
{
    const char *text = "0042 x", *p = text;
    int64_t v = -1;
    CHECK_EQ(tseg_text_parse_uint(&p, text + 6, &v), 1);
    CHECK_EQ(v, 42);
    CHECK_EQ(p - text, 4);
    CHECK_EQ(tseg_text_parse_uint(&p, text + 6, &v), 0); /* a blank: no digit */
    const char *big = "2147483648", *q = big;
    CHECK_EQ(tseg_text_parse_uint(&q, big + strlen(big), &v), -1);
    const char *max = "2147483647";
    q = max;
    CHECK_EQ(tseg_text_parse_uint(&q, max + strlen(max), &v), 1);
    CHECK_EQ(v, INT32_MAX);
}

static void test_copies(void)
{
    char out[6];
    const char text[] = "ab\001cdefgh";
    tseg_text_excerpt(text, text + sizeof text - 1, out, sizeof out);
    CHECK(!strcmp(out, "ab?cd"));
    char *copy = tseg_text_dup("hello", 4);
    CHECK(copy && !strcmp(copy, "hell"));
    tseg_free(copy);
    tseg_alloc_fail_after(0);
    copy = tseg_text_dup("hello", 4);
    tseg_alloc_fail_after(-1);
    CHECK(copy == NULL);
}

int main(void)
{
    RUN(test_lines);
    RUN(test_numbers);
    RUN(test_copies);
    return check_report();
}
