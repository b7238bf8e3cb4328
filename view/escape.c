/*
 * escape.c - writing text into pages: base64 (RFC 4648), HTML escaping and JSON string
 * literals that are safe inside a <script> element.
 */
#include "tseg_view.h"

void tseg_view_base64(FILE *out, const void *data, size_t size)
{
    static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const unsigned char *p = data;
    char buf[4096];
    size_t n = 0;
    for (size_t i = 0; i < size; i += 3) {
        unsigned v = (unsigned)p[i] << 16;
        if (i + 1 < size) v |= (unsigned)p[i + 1] << 8;
        if (i + 2 < size) v |= p[i + 2];
        buf[n++] = digits[(v >> 18) & 63];
        buf[n++] = digits[(v >> 12) & 63];
        buf[n++] = i + 1 < size ? digits[(v >> 6) & 63] : '=';
        buf[n++] = i + 2 < size ? digits[v & 63] : '=';
        if (n + 4 > sizeof buf) {
            fwrite(buf, 1, n, out);
            n = 0;
        }
    }
    fwrite(buf, 1, n, out);
}

void tseg_view_html_text(FILE *out, const char *text)
{
    for (const char *c = text ? text : ""; *c; c++) {
        switch (*c) {
        case '&': fputs("&amp;", out); break;
        case '<': fputs("&lt;", out); break;
        case '>': fputs("&gt;", out); break;
        case '"': fputs("&quot;", out); break;
        case '\'': fputs("&#39;", out); break;
        default: fputc(*c, out);
        }
    }
}

void tseg_view_json_string(FILE *out, const char *text)
{
    fputc('"', out);
    for (const unsigned char *c = (const unsigned char *)(text ? text : ""); *c; c++) {
        if (*c == '"' || *c == '\\')
            fprintf(out, "\\%c", *c);
        else if (*c < 0x20 || *c == '<' || *c == '>' || *c == '&')
            fprintf(out, "\\u%04x", *c);
        else
            fputc(*c, out);
    }
    fputc('"', out);
}
