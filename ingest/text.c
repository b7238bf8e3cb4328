/*
 * text.c - the text scanner of the ingest parsers: line cursor, blanks, unsigned decimals,
 * excerpts for error messages.
 *
 * Every parser of ingest/ reads lines the same way (LF-terminated, an optional CR before the
 * LF, an unterminated last line allowed), so a file written on Windows or without a final
 * newline parses like any other.
 */
#include "text_int.h"

#include <ctype.h>
#include <string.h>

int tseg_text_next_line(tseg_text_lines *cur, const char **out_start, const char **out_end)
{
    if (cur->pos >= cur->size) return 0;
    const char *start = cur->data + cur->pos;
    const char *nl = memchr(start, '\n', cur->size - cur->pos);
    const char *end = nl ? nl : cur->data + cur->size;
    cur->pos = (size_t)(end - cur->data) + (nl ? 1 : 0);
    if (end > start && end[-1] == '\r') end--;
    cur->line++;
    *out_start = start;
    *out_end = end;
    return 1;
}

int tseg_text_is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

int tseg_text_is_empty(const char *p, const char *end)
{
    while (p < end && tseg_text_is_blank(*p)) p++;
    return p == end;
}

int tseg_text_rest_is_empty(tseg_text_lines *cur)
{
    const char *s, *e;
    while (tseg_text_next_line(cur, &s, &e))
        if (!tseg_text_is_empty(s, e)) return 0;
    return 1;
}

int tseg_text_parse_uint(const char **p, const char *end, int64_t *out)
{
    const char *q = *p;
    int64_t v = 0;
    if (q >= end || !isdigit((unsigned char)*q)) return 0;
    while (q < end && isdigit((unsigned char)*q)) {
        v = v * 10 + (*q - '0');
        if (v > INT32_MAX) return -1;
        q++;
    }
    *p = q;
    *out = v;
    return 1;
}

void tseg_text_excerpt(const char *s, const char *e, char *out, size_t out_size)
{
    size_t n = 0;
    while (s < e && n + 1 < out_size) {
        unsigned char c = (unsigned char)*s++;
        out[n++] = (c >= 32 && c < 127) ? (char)c : '?';
    }
    out[n] = 0;
}

char *tseg_text_dup(const char *s, size_t len)
{
    char *out = tseg_malloc(len + 1);
    if (!out) return NULL;
    memcpy(out, s, len);
    out[len] = 0;
    return out;
}
