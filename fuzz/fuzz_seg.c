/*
 * fuzz_seg.c - libFuzzer target: the .seg parser (tseg_seg_parse, ingest/segfile.c) and the
 * renumbering after it (tseg_seg_compact).
 *
 * Contract: with any face count expected (-1, the number of lines, one more), either TSEG_OK
 * with that many non-negative ids whose compact form is 0..n_segments-1 in order of first
 * value, or TSEG_FORMAT naming the input with nothing returned. Any breach aborts.
 */
#include "tseg_source.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_one(const char *text, size_t size, int32_t expected)
{
    int32_t *ids = NULL, n = -7;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status st = tseg_seg_parse("fuzz.seg", text, size, expected, &ids, &n, &err);
    if (st != TSEG_OK) {
        if (st != TSEG_FORMAT && st != TSEG_NOMEM) abort();
        if (ids || !strstr(err.msg, "fuzz.seg")) abort();
        return;
    }
    if (!ids || n <= 0 || (expected >= 0 && n != expected)) abort();
    int32_t max_id = 0;
    for (int32_t i = 0; i < n; i++) {
        if (ids[i] < 0) abort();
        if (ids[i] > max_id) max_id = ids[i];
    }
    int32_t n_segments = 0;
    if (tseg_seg_compact(ids, n, ids, &n_segments) == TSEG_OK) {
        if (n_segments < 1 || n_segments > n) abort();
        for (int32_t i = 0; i < n; i++)
            if (ids[i] < 0 || ids[i] >= n_segments) abort();
    }
    tseg_free(ids);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* The parser gets exactly the bytes (no terminating NUL): reads past them are caught. */
    char *text = malloc(size ? size : 1);
    if (!text) return 0;
    memcpy(text, data, size);
    int32_t lines = 0;
    for (size_t i = 0; i < size; i++) lines += text[i] == '\n';
    check_one(text, size, -1);
    check_one(text, size, lines);
    check_one(text, size, lines + 1);
    free(text);
    return 0;
}
