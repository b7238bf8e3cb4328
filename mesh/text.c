/*
 * text.c - line and token scanning shared by the text mesh readers (off.c, format_check.c).
 *
 * A scanner walks a buffer line by line, counting lines from 1 for the error messages
 * ("<name>: line <n>: <problem>"). Outside '#' comments only printable ASCII and ordinary
 * white space are accepted, so a binary file is refused on its first bad byte instead of
 * being parsed as numbers. Tokens are runs of non-blank bytes; numbers are read in the "C"
 * locale that tseg_mesh_int_c_locale_enter selects for the calling thread only (uselocale),
 * so the readers stay reentrant whatever the process locale.
 */
#include "mesh_int.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int tseg_mesh_int_is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

tseg_status tseg_mesh_int_text_fail(const tseg_mesh_int_text *t, const char *fmt, ...)
{
    char msg[TSEG_ERROR_MSG_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return tseg_error_set(t->err, TSEG_FORMAT, "%s: line %ld: %.400s", t->name, t->line, msg);
}

int tseg_mesh_int_text_raw_line(tseg_mesh_int_text *t, const char **ls, const char **le)
{
    if (t->p >= t->end) return 0;
    const char *s = t->p;
    const char *nl = memchr(s, '\n', (size_t)(t->end - s));
    const char *e = nl ? nl : t->end;
    t->p = nl ? nl + 1 : t->end;
    t->line++;
    for (const char *q = s; q < e; q++) {
        unsigned char c = (unsigned char)*q;
        if (c == '#') break; /* comments may hold any text */
        if (!((c >= 0x20 && c < 0x7f) || tseg_mesh_int_is_blank((char)c))) {
            tseg_mesh_int_text_fail(t, "unexpected byte 0x%02x (%s)", (unsigned)c,
                                    t->binary_hint ? t->binary_hint : "not a text file?");
            return -1;
        }
    }
    *ls = s;
    *le = e;
    return 1;
}

int tseg_mesh_int_next_token(const char **cur, const char *end, tseg_mesh_int_token *out)
{
    const char *s = *cur;
    while (s < end && tseg_mesh_int_is_blank(*s))
        s++;
    if (s >= end) {
        *cur = s;
        return 0;
    }
    const char *e = s;
    while (e < end && !tseg_mesh_int_is_blank(*e))
        e++;
    out->s = s;
    out->n = (size_t)(e - s);
    *cur = e;
    return 1;
}

int tseg_mesh_int_token_real(const tseg_mesh_int_token *t, double *out)
{
    char buf[80];
    if (t->n == 0 || t->n >= sizeof buf) return -1;
    memcpy(buf, t->s, t->n);
    buf[t->n] = '\0';
    char *endp = NULL;
    double v = strtod(buf, &endp);
    if (endp != buf + t->n) return -1;
    if (!isfinite(v)) return -2;
    if (out) *out = v;
    return 0;
}

int tseg_mesh_int_token_int(const tseg_mesh_int_token *t, long long limit, long long *out)
{
    size_t i = 0;
    int neg = 0;
    if (t->n > 0 && (t->s[0] == '-' || t->s[0] == '+')) {
        neg = t->s[0] == '-';
        i = 1;
    }
    if (i == t->n) return -1;
    long long v = 0;
    for (; i < t->n; i++) {
        char c = t->s[i];
        if (c < '0' || c > '9') return -1;
        v = v * 10 + (c - '0');
        if (v > limit) return -2;
    }
    *out = neg ? -v : v;
    return 0;
}

void tseg_mesh_int_token_show(const tseg_mesh_int_token *t, char *buf, size_t size)
{
    size_t n = t->n < size - 1 ? t->n : size - 1;
    memcpy(buf, t->s, n);
    buf[n] = '\0';
}

locale_t tseg_mesh_int_c_locale_enter(locale_t *old)
{
    locale_t c_locale = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    *old = c_locale ? uselocale(c_locale) : (locale_t)0;
    return c_locale;
}

void tseg_mesh_int_c_locale_leave(locale_t c_locale, locale_t old)
{
    if (!c_locale) return;
    uselocale(old);
    freelocale(c_locale);
}
