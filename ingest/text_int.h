/*
 * text_int.h - the text scanner shared by the parsers of ingest/ (not public): .seg and
 * labels files (segfile.c), the PSB's data/README.txt (layout_psb.c) and manifests
 * (layout_manifest.c).
 *
 * Text is a byte range [data, data + size), not necessarily NUL-terminated. Lines end at LF;
 * a CR before the LF (or before the end of the data) is not part of the line.
 */
#ifndef TSEG_INGEST_TEXT_INT_H
#define TSEG_INGEST_TEXT_INT_H

#include "tseg_core.h"

#include <stddef.h>
#include <stdint.h>

/* A forward cursor over the lines of a text buffer. Initialise as {data, size, 0, 0}. */
typedef struct tseg_text_lines {
    const char *data;
    size_t size;
    size_t pos;
    long line; /* 1-based number of the line last returned */
} tseg_text_lines;

/* The next line as [*out_start, *out_end) without the LF and a trailing CR; 0 at the end. */
int tseg_text_next_line(tseg_text_lines *cur, const char **out_start, const char **out_end);

/* Space, tab, CR, VT or FF. */
int tseg_text_is_blank(char c);

/* Is [p, end) empty or blank only? */
int tseg_text_is_empty(const char *p, const char *end);

/* Are all remaining lines of cur empty? (Consumes them.) */
int tseg_text_rest_is_empty(tseg_text_lines *cur);

/*
 * Parse an unsigned decimal at *p (no sign) into *out, capped at INT32_MAX. Returns 1 on
 * success (advancing *p), 0 when there is no digit, -1 on overflow.
 */
int tseg_text_parse_uint(const char **p, const char *end, int64_t *out);

/* Copy [s, e) into out [out_size] for an error message (truncated, non-printables '?'). */
void tseg_text_excerpt(const char *s, const char *e, char *out, size_t out_size);

/* An owned NUL-terminated copy of [s, s + len) (tseg_free); NULL when out of memory. */
char *tseg_text_dup(const char *s, size_t len);

#endif /* TSEG_INGEST_TEXT_INT_H */
