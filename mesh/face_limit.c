/*
 * face_limit.c - the face limit (tseg_mesh_load_params.max_faces) applied before a mesh is
 * built: from what the file declares or must contain, so an oversized mesh is refused in a
 * fraction of a second in every format, before any per-face memory is allocated.
 *
 *   OFF          the header's face count
 *   PLY          the header's "element face N"
 *   binary STL   the triangle count at byte 80 (when 84 + 50 N is the file's size)
 *   ASCII STL    the "endfacet" keywords, counted in one pass over the bytes
 *   OBJ          the "f" statements (each gives at least one face), counted likewise
 *
 * Only a count over the limit is an answer here: a header this scan cannot read is left to
 * the format's reader, which names the problem. With only a prefix of the file at hand
 * (tseg_mesh_load_file checks its first block before reading the rest), the header-based
 * counts apply; for the counted formats tseg_mesh_load_file maps the file and counts over
 * the mapping (no copy), stopping at the first statement over the limit.
 */
#include "mesh_int.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>

/* Next line of data[*at..size) as [*line, *line + *len) without its end; 0 at the end. */
static int next_line(const char *data, size_t size, size_t *at, const char **line, size_t *len)
{
    if (*at >= size) return 0;
    const char *start = data + *at;
    const char *nl = memchr(start, '\n', size - *at);
    size_t n = nl ? (size_t)(nl - start) : size - *at;
    *line = start;
    *len = n;
    *at += n + (nl ? 1 : 0);
    return 1;
}

/* A non-negative decimal at *p (after blanks), or -1. Advances *p. */
static long long read_count(const char **p, const char *end)
{
    while (*p < end && (**p == ' ' || **p == '\t' || **p == '\r')) (*p)++;
    if (*p >= end || !isdigit((unsigned char)**p)) return -1;
    long long v = 0;
    while (*p < end && isdigit((unsigned char)**p)) {
        if (v < 1000000000000LL) v = v * 10 + (**p - '0');
        (*p)++;
    }
    return v;
}

/* OFF: the first non-comment line after the "OFF" keyword holds "n_vertices n_faces ...". */
static long long off_declared(const char *data, size_t size)
{
    size_t at = 0;
    const char *line;
    size_t len;
    int seen_magic = 0;
    while (next_line(data, size, &at, &line, &len)) {
        const char *p = line, *end = line + len;
        while (p < end && isspace((unsigned char)*p)) p++;
        if (p == end || *p == '#') continue;
        if (!seen_magic) {
            if (end - p < 3 || memcmp(p, "OFF", 3) != 0) return -1;
            seen_magic = 1;
            p += 3;
            while (p < end && isspace((unsigned char)*p)) p++;
            if (p == end || *p == '#') continue; /* counts on the next line */
        }
        if (read_count(&p, end) < 0) return -1;
        return read_count(&p, end);
    }
    return -1;
}

/* PLY: "element face N" in the header (before end_header). */
static long long ply_declared(const char *data, size_t size)
{
    size_t at = 0;
    const char *line;
    size_t len;
    while (next_line(data, size, &at, &line, &len)) {
        if (len >= 10 && memcmp(line, "end_header", 10) == 0) return -1;
        static const char key[] = "element face";
        size_t k = sizeof key - 1;
        if (len > k && memcmp(line, key, k) == 0 && (line[k] == ' ' || line[k] == '\t')) {
            const char *p = line + k;
            return read_count(&p, line + len);
        }
    }
    return -1;
}

/* Occurrences of word at the start of a line (after blanks), up to stop (then stop). */
static long long count_statements(const char *data, size_t size, const char *word,
                                  long long stop)
{
    size_t k = strlen(word);
    long long n = 0;
    size_t at = 0;
    const char *line;
    size_t len;
    while (next_line(data, size, &at, &line, &len)) {
        const char *p = line, *end = line + len;
        while (p < end && (*p == ' ' || *p == '\t')) p++;
        if ((size_t)(end - p) > k && memcmp(p, word, k) == 0 && isspace((unsigned char)p[k]))
            n++;
        else if ((size_t)(end - p) == k && memcmp(p, word, k) == 0)
            n++;
        if (n >= stop) break;
    }
    return n;
}

static int is_binary_stl(const char *data, size_t size, size_t file_size, long long *out_n)
{
    if (size < 84) return 0;
    const unsigned char *u = (const unsigned char *)data;
    uint32_t n = (uint32_t)u[80] | (uint32_t)u[81] << 8 | (uint32_t)u[82] << 16 |
                 (uint32_t)u[83] << 24;
    if ((uint64_t)file_size != 84 + 50 * (uint64_t)n) return 0;
    *out_n = n;
    return 1;
}

tseg_status tseg_mesh_int_check_declared_faces(const char *name, const char *data, size_t size,
                                               size_t file_size, int is_prefix,
                                               tseg_mesh_format format,
                                               const tseg_mesh_load_params *params,
                                               tseg_error *err)
{
    if (params->max_faces <= 0 || !data || size == 0) return TSEG_OK;
    long long n = -1;
    const char *counted = NULL; /* the keyword counted, for the message */
    switch (format) {
    case TSEG_MESH_FORMAT_OFF: n = off_declared(data, size); break;
    case TSEG_MESH_FORMAT_PLY: n = ply_declared(data, size); break;
    case TSEG_MESH_FORMAT_STL:
        if (!is_binary_stl(data, size, file_size, &n) && !is_prefix) {
            counted = "endfacet";
            n = count_statements(data, size, counted, (long long)params->max_faces + 1);
        }
        break;
    case TSEG_MESH_FORMAT_OBJ:
        if (!is_prefix) {
            counted = "f";
            n = count_statements(data, size, counted, (long long)params->max_faces + 1);
        }
        break;
    case TSEG_MESH_FORMAT_AUTO: break;
    }
    if (n < 0) return TSEG_OK;
    if (counted && n > params->max_faces)
        return tseg_error_set(err, TSEG_FORMAT,
                              "%s: more than the limit of %ld faces (its '%s' statements counted; "
                              "raise it with --max-faces, or tseg_mesh_load_params.max_faces)",
                              name, (long)params->max_faces, counted);
    return tseg_mesh_int_check_face_limit(name, n, params, err);
}
