/*
 * test_json.c - view/json.c: values, escapes, nesting, errors naming the line and column, and
 * clean failure under allocation faults.
 */
#include "check.h"
#include "tseg_view.h"

#include <string.h>

static tseg_json *parse(const char *text, tseg_error *err)
{
    tseg_json *v = NULL;
    tseg_error_clear(err);
    if (tseg_json_parse("t.json", text, strlen(text), &v, err) != TSEG_OK) return NULL;
    return v;
}

static void test_values(void)
{
    tseg_error err;
    tseg_json *v = parse(" {\"a\": [1, -2.5e2, true, false, null], \"b\": {\"c\": \"x\"},"
                         " \"a\": 7, \"e\": {}, \"f\": []}\n",
                         &err);
    CHECK(v != NULL);
    if (!v) return;
    CHECK_EQ(v->type, TSEG_JSON_OBJECT);
    CHECK_EQ(v->n, 5);
    const tseg_json *a = tseg_json_get(v, "a"); /* the first of a repeated key */
    CHECK(a && a->type == TSEG_JSON_ARRAY && a->n == 5);
    if (a && a->n == 5) {
        CHECK_NEAR(a->items[0].number, 1, 0);
        CHECK_NEAR(a->items[1].number, -250, 0);
        CHECK_EQ(a->items[2].type, TSEG_JSON_TRUE);
        CHECK_EQ(a->items[3].type, TSEG_JSON_FALSE);
        CHECK_EQ(a->items[4].type, TSEG_JSON_NULL);
    }
    const tseg_json *c = tseg_json_get(tseg_json_get(v, "b"), "c");
    CHECK(c && c->type == TSEG_JSON_STRING && !strcmp(c->string, "x"));
    CHECK(tseg_json_get(v, "missing") == NULL);
    CHECK(tseg_json_get(a, "x") == NULL); /* not an object */
    CHECK_EQ(tseg_json_get(v, "e")->n, 0);
    CHECK_EQ(tseg_json_get(v, "f")->type, TSEG_JSON_ARRAY);
    tseg_json_free(v);
}

static void test_strings(void)
{
    tseg_error err;
    tseg_json *v = parse("[\"q\\\"b\\\\s\\/n\\n\", \"\\u00e9\\u20ac\", \"\\ud83d\\ude00\", "
                         "\"\\ud800x\"]",
                         &err);
    CHECK(v != NULL);
    if (!v) return;
    CHECK(!strcmp(v->items[0].string, "q\"b\\s/n\n"));
    CHECK(!strcmp(v->items[1].string, "\xc3\xa9\xe2\x82\xac"));
    CHECK(!strcmp(v->items[2].string, "\xf0\x9f\x98\x80"));
    CHECK(!strcmp(v->items[3].string, "\xef\xbf\xbdx")); /* lone surrogate -> U+FFFD */
    tseg_json_free(v);
}

static void test_errors(void)
{
    static const struct {
        const char *text, *message;
    } bad[] = {
        {"", "t.json:1:1: unexpected end"},
        {"{\"a\" 1}", "t.json:1:6: expected ':'"},
        {"[1,\n 2,\n x]", "t.json:3:2: expected a value"},
        {"[1 2]", "t.json:1:4: expected ',' or ']'"},
        {"\"abc", "t.json:1:1: unterminated string"},
        {"[\"a\\qb\"]", "t.json:1:4: bad escape"},
        {"01", "t.json:1:2: text after the value"},
        {"1.", "t.json:1:1: bad number"},
        {"{\"a\":1,}", "t.json:1:8: expected a member name"},
        {"tru", "t.json:1:1: expected a value"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tseg_error err;
        tseg_json *v = parse(bad[i].text, &err);
        CHECK(v == NULL);
        CHECK_EQ(err.status, TSEG_FORMAT);
        if (strncmp(err.msg, bad[i].message, strlen(bad[i].message)))
            fprintf(stderr, "  got '%s', expected '%s...'\n", err.msg, bad[i].message);
        CHECK(!strncmp(err.msg, bad[i].message, strlen(bad[i].message)));
        tseg_json_free(v);
    }
    /* Nesting is bounded. */
    char deep[200];
    memset(deep, '[', sizeof deep - 1);
    deep[sizeof deep - 1] = 0;
    tseg_error err;
    CHECK(parse(deep, &err) == NULL);
    CHECK(strstr(err.msg, "nested too deeply") != NULL);
}

static void test_alloc_failures(void)
{
    const char *text = "{\"overall\": {\"ri\": 0.1, \"cd\": null}, \"per_model\": "
                       "[{\"name\": \"1\", \"v\": [1, 2, 3]}, {\"name\": \"\\u00e9\"}]}";
    tseg_alloc_fail_after(-1);
    int ok_seen = 0;
    for (long n = 0; n < 200 && !ok_seen; n++) {
        tseg_json *v = NULL;
        tseg_error err;
        tseg_error_clear(&err);
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_json_parse("t.json", text, strlen(text), &v, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK) {
            ok_seen = 1;
            CHECK(v != NULL);
        } else {
            CHECK_EQ(rc, TSEG_NOMEM);
            CHECK(v == NULL);
        }
        tseg_json_free(v);
    }
    CHECK(ok_seen);
}

int main(void)
{
    RUN(test_values);
    RUN(test_strings);
    RUN(test_errors);
    RUN(test_alloc_failures);
    return check_report();
}
