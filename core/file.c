/*
 * file.c - read a whole file into memory (the one helper for .seg files, manifests and the
 * files of a folder source).
 *
 * The buffer always ends in one NUL byte past the contents, so text parsers can rely on a
 * terminator; binary readers use the returned size. A limit guards against reading a huge
 * file by mistake: a regular file is checked against it before any allocation, a pipe as it
 * is read.
 */
#include "tseg_core.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

/* Initial buffer for files whose size is not known in advance (pipes, devices). */
#define UNKNOWN_SIZE_START ((size_t)1 << 16)

/* Read f to its end into buf [*cap + 1], growing it; *n receives the bytes read. */
static tseg_status read_to_end(FILE *f, const char *path, int64_t max_bytes,
                               unsigned char **buf, size_t *cap, size_t *n, tseg_error *err)
{
    for (;;) {
        if (*n == *cap) {
            /* Full: probe for one more byte before growing (a regular file may have grown). */
            int c = fgetc(f);
            if (c == EOF) break;
            if (max_bytes > 0 && (int64_t)*cap + 1 > max_bytes)
                return tseg_error_set(err, TSEG_FORMAT, "%s: larger than the limit of %lld bytes",
                                      path, (long long)max_bytes);
            size_t grown = *cap * 2 + 1;
            unsigned char *bigger = tseg_realloc_array(*buf, grown + 1, 1);
            if (!bigger) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", path);
            *buf = bigger;
            *cap = grown;
            (*buf)[(*n)++] = (unsigned char)c;
            continue;
        }
        size_t got = fread(*buf + *n, 1, *cap - *n, f);
        *n += got;
        if (got == 0) break;
    }
    if (ferror(f)) return tseg_error_set(err, TSEG_IO, "%s: read error", path);
    return TSEG_OK;
}

tseg_status tseg_file_read(const char *path, int64_t max_bytes, unsigned char **out_data,
                           size_t *out_size, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    unsigned char *buf = NULL;
    if (!path || !out_data || !out_size)
        return tseg_error_set(err, TSEG_INVAL, "tseg_file_read: NULL argument");
    *out_data = NULL;
    *out_size = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return tseg_error_set(err, errno == ENOENT ? TSEG_NOTFOUND : TSEG_IO, "%s: %s", path,
                              strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || S_ISDIR(st.st_mode)) {
        rc = tseg_error_set(err, TSEG_IO, "%s: not a regular file", path);
        goto done;
    }
    size_t cap = UNKNOWN_SIZE_START, n = 0;
    if (S_ISREG(st.st_mode)) {
        if (max_bytes > 0 && (int64_t)st.st_size > max_bytes) {
            rc = tseg_error_set(err, TSEG_FORMAT, "%s: %lld bytes is more than the limit of %lld",
                                path, (long long)st.st_size, (long long)max_bytes);
            goto done;
        }
        cap = (size_t)st.st_size;
    } else if (max_bytes > 0 && (int64_t)cap > max_bytes) {
        cap = (size_t)max_bytes;
    }
    buf = tseg_malloc(cap + 1);
    if (!buf) {
        rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory for %zu bytes", path, cap);
        goto done;
    }
    rc = read_to_end(f, path, max_bytes, &buf, &cap, &n, err);
    if (rc != TSEG_OK) goto done;
    buf[n] = 0;
    *out_data = buf;
    *out_size = n;
    buf = NULL;
done:
    fclose(f);
    tseg_free(buf);
    return rc;
}
