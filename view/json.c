/*
 * json.c - a small JSON reader (RFC 8259) for the result files the report draws.
 *
 * Recursive descent over the whole text into a tree of tseg_json values; nesting is bounded
 * (MAX_DEPTH) so hostile input cannot exhaust the stack. Strings are decoded to UTF-8
 * (\uXXXX escapes, surrogate pairs combined; a lone surrogate becomes U+FFFD). Errors name
 * the file, the line and column, and what was expected.
 */
#include "tseg_view.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_DEPTH 64

typedef struct parser {
    const char *name;
    const char *p, *end, *start;
    tseg_error *err;
} parser;

static tseg_status fail(parser *ps, const char *what)
{
    long line = 1, col = 1;
    for (const char *c = ps->start; c < ps->p; c++) {
        if (*c == '\n') {
            line++;
            col = 1;
        } else {
            col++;
        }
    }
    return tseg_error_set(ps->err, TSEG_FORMAT, "%s:%ld:%ld: %s", ps->name, line, col, what);
}

static void skip_space(parser *ps)
{
    while (ps->p < ps->end && (*ps->p == ' ' || *ps->p == '\t' || *ps->p == '\n' || *ps->p == '\r'))
        ps->p++;
}

static int literal(parser *ps, const char *word)
{
    size_t n = strlen(word);
    if ((size_t)(ps->end - ps->p) < n || memcmp(ps->p, word, n)) return 0;
    ps->p += n;
    return 1;
}

static void put_utf8(char *dst, size_t *n, uint32_t cp)
{
    if (cp < 0x80) {
        dst[(*n)++] = (char)cp;
    } else if (cp < 0x800) {
        dst[(*n)++] = (char)(0xC0 | (cp >> 6));
        dst[(*n)++] = (char)(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        dst[(*n)++] = (char)(0xE0 | (cp >> 12));
        dst[(*n)++] = (char)(0x80 | ((cp >> 6) & 0x3F));
        dst[(*n)++] = (char)(0x80 | (cp & 0x3F));
    } else {
        dst[(*n)++] = (char)(0xF0 | (cp >> 18));
        dst[(*n)++] = (char)(0x80 | ((cp >> 12) & 0x3F));
        dst[(*n)++] = (char)(0x80 | ((cp >> 6) & 0x3F));
        dst[(*n)++] = (char)(0x80 | (cp & 0x3F));
    }
}

static int hex4(const char *p, uint32_t *out)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++) {
        char c = p[i];
        v <<= 4;
        if (c >= '0' && c <= '9')
            v |= (uint32_t)(c - '0');
        else if (c >= 'a' && c <= 'f')
            v |= (uint32_t)(c - 'a' + 10);
        else if (c >= 'A' && c <= 'F')
            v |= (uint32_t)(c - 'A' + 10);
        else
            return 0;
    }
    *out = v;
    return 1;
}

/* At the opening quote: *out is the decoded string (tseg_free). */
static tseg_status parse_string(parser *ps, char **out)
{
    const char *q = ps->p + 1;
    while (q < ps->end && *q != '"')
        q += *q == '\\' ? 2 : 1;
    if (q >= ps->end) return fail(ps, "unterminated string");
    ps->p++;
    /* Decoded UTF-8 is never longer than the escaped text. */
    char *dst = tseg_malloc_array((size_t)(q - ps->p) + 1, 1);
    if (!dst) return tseg_error_set(ps->err, TSEG_NOMEM, "%s: out of memory", ps->name);
    size_t n = 0;
    while (*ps->p != '"') {
        unsigned char c = (unsigned char)*ps->p;
        if (c < 0x20) {
            tseg_free(dst);
            return fail(ps, "control character in a string");
        }
        if (c != '\\') {
            dst[n++] = (char)c;
            ps->p++;
            continue;
        }
        char e = ps->p[1];
        ps->p += 2;
        const char *simple = strchr("\"\\/bfnrt", e);
        if (e && simple) {
            dst[n++] = "\"\\/\b\f\n\r\t"[simple - "\"\\/bfnrt"];
            continue;
        }
        uint32_t cp;
        if (e != 'u' || ps->end - ps->p < 4 || !hex4(ps->p, &cp)) {
            ps->p -= 2;
            tseg_free(dst);
            return fail(ps, "bad escape in a string");
        }
        ps->p += 4;
        if (cp >= 0xD800 && cp < 0xDC00) {
            uint32_t lo;
            if (ps->end - ps->p >= 6 && ps->p[0] == '\\' && ps->p[1] == 'u' &&
                hex4(ps->p + 2, &lo) && lo >= 0xDC00 && lo < 0xE000) {
                cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                ps->p += 6;
            } else {
                cp = 0xFFFD;
            }
        } else if (cp >= 0xDC00 && cp < 0xE000) {
            cp = 0xFFFD;
        }
        put_utf8(dst, &n, cp);
    }
    ps->p++;
    dst[n] = 0;
    *out = dst;
    return TSEG_OK;
}

static tseg_status parse_number(parser *ps, double *out)
{
    const char *q = ps->p;
    if (q < ps->end && *q == '-') q++;
    if (q >= ps->end || *q < '0' || *q > '9') return fail(ps, "expected a value");
    if (*q == '0')
        q++;
    else
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    if (q < ps->end && *q == '.') {
        q++;
        if (q >= ps->end || *q < '0' || *q > '9') return fail(ps, "bad number");
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    }
    if (q < ps->end && (*q == 'e' || *q == 'E')) {
        q++;
        if (q < ps->end && (*q == '+' || *q == '-')) q++;
        if (q >= ps->end || *q < '0' || *q > '9') return fail(ps, "bad number");
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    }
    char buf[64];
    size_t len = (size_t)(q - ps->p);
    if (len >= sizeof buf) return fail(ps, "number too long");
    memcpy(buf, ps->p, len);
    buf[len] = 0;
    *out = strtod(buf, NULL);
    ps->p = q;
    return TSEG_OK;
}

static tseg_status parse_value(parser *ps, tseg_json *out, int depth);

/* Append a zeroed item to an array or object value (keys too for an object). */
static tseg_json *grow(parser *ps, tseg_json *v, int32_t *cap)
{
    if (v->n == *cap) {
        int32_t c = *cap ? 2 * *cap : 8;
        tseg_json *items = tseg_realloc_array(v->items, (size_t)c, sizeof *items);
        if (!items) return NULL;
        v->items = items;
        if (v->type == TSEG_JSON_OBJECT) {
            char **keys = tseg_realloc_array(v->keys, (size_t)c, sizeof *keys);
            if (!keys) return NULL;
            v->keys = keys;
        }
        *cap = c;
    }
    (void)ps;
    memset(&v->items[v->n], 0, sizeof v->items[0]);
    if (v->type == TSEG_JSON_OBJECT) v->keys[v->n] = NULL;
    return &v->items[v->n++];
}

static tseg_status parse_container(parser *ps, tseg_json *out, int depth)
{
    int is_object = *ps->p == '{';
    char close = is_object ? '}' : ']';
    out->type = is_object ? TSEG_JSON_OBJECT : TSEG_JSON_ARRAY;
    ps->p++;
    skip_space(ps);
    if (ps->p < ps->end && *ps->p == close) {
        ps->p++;
        return TSEG_OK;
    }
    int32_t cap = 0;
    for (;;) {
        skip_space(ps);
        char *key = NULL;
        if (is_object) {
            if (ps->p >= ps->end || *ps->p != '"') return fail(ps, "expected a member name");
            tseg_status rc = parse_string(ps, &key);
            if (rc != TSEG_OK) return rc;
            skip_space(ps);
            if (ps->p >= ps->end || *ps->p != ':') {
                tseg_free(key);
                return fail(ps, "expected ':'");
            }
            ps->p++;
        }
        tseg_json *item = grow(ps, out, &cap);
        if (!item) {
            tseg_free(key);
            return tseg_error_set(ps->err, TSEG_NOMEM, "%s: out of memory", ps->name);
        }
        if (is_object) out->keys[out->n - 1] = key;
        tseg_status rc = parse_value(ps, item, depth + 1);
        if (rc != TSEG_OK) return rc;
        skip_space(ps);
        if (ps->p < ps->end && *ps->p == ',') {
            ps->p++;
            continue;
        }
        if (ps->p < ps->end && *ps->p == close) {
            ps->p++;
            return TSEG_OK;
        }
        return fail(ps, is_object ? "expected ',' or '}'" : "expected ',' or ']'");
    }
}

static tseg_status parse_value(parser *ps, tseg_json *out, int depth)
{
    if (depth > MAX_DEPTH) return fail(ps, "nested too deeply");
    skip_space(ps);
    if (ps->p >= ps->end) return fail(ps, "unexpected end of the text");
    switch (*ps->p) {
    case '{':
    case '[': return parse_container(ps, out, depth);
    case '"': out->type = TSEG_JSON_STRING; return parse_string(ps, &out->string);
    case 't':
        out->type = TSEG_JSON_TRUE;
        return literal(ps, "true") ? TSEG_OK : fail(ps, "expected a value");
    case 'f':
        out->type = TSEG_JSON_FALSE;
        return literal(ps, "false") ? TSEG_OK : fail(ps, "expected a value");
    case 'n':
        out->type = TSEG_JSON_NULL;
        return literal(ps, "null") ? TSEG_OK : fail(ps, "expected a value");
    default: out->type = TSEG_JSON_NUMBER; return parse_number(ps, &out->number);
    }
}

static void free_members(tseg_json *v)
{
    for (int32_t i = 0; i < v->n; i++) {
        free_members(&v->items[i]);
        if (v->keys) tseg_free(v->keys[i]);
    }
    tseg_free(v->items);
    tseg_free(v->keys);
    tseg_free(v->string);
}

tseg_status tseg_json_parse(const char *name, const char *data, size_t size, tseg_json **out,
                            tseg_error *err)
{
    *out = NULL;
    tseg_json *root = tseg_calloc(1, sizeof *root);
    if (!root) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", name);
    parser ps = {name, data, data + size, data, err};
    tseg_status rc = parse_value(&ps, root, 0);
    if (rc == TSEG_OK) {
        skip_space(&ps);
        if (ps.p != ps.end) rc = fail(&ps, "text after the value");
    }
    if (rc != TSEG_OK) {
        tseg_json_free(root);
        return rc;
    }
    *out = root;
    return TSEG_OK;
}

void tseg_json_free(tseg_json *value)
{
    if (!value) return;
    free_members(value);
    tseg_free(value);
}

const tseg_json *tseg_json_get(const tseg_json *object, const char *key)
{
    if (!object || object->type != TSEG_JSON_OBJECT) return NULL;
    for (int32_t i = 0; i < object->n; i++)
        if (!strcmp(object->keys[i], key)) return &object->items[i];
    return NULL;
}
