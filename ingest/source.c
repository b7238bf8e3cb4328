/*
 * source.c - one forward pass over the regular files of an archive (libarchive) or a folder.
 *
 * Archives are decoded as a stream (archive_read_support_filter_all / format_all), never
 * unpacked: an entry's bytes are pulled into memory only when tseg_source_read asks, and an
 * unread entry is skipped by libarchive when the walk moves on. Folders are listed once,
 * recursively and without following symlinks, into a sorted list of relative names, so the
 * walk order is deterministic and random access (tseg_source_read_file) is possible.
 *
 * Invariants: `entry` describes the current file while has_entry is set; after a failure
 * `failed` holds the status and `fail` the message, and every later call repeats them.
 *
 * References: libarchive's archive_read(3) streaming model.
 */
#include "tseg_source.h"

#include <archive.h>
#include <archive_entry.h>

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

struct tseg_source {
    tseg_source_kind kind;
    char *path;
    tseg_source_params params;
    int64_t n_regular;   /* regular files returned so far */
    tseg_source_entry entry;
    char *entry_name;    /* owned storage for entry.name */
    int has_entry;
    int entry_read;
    int at_end;          /* the archive reported EOF: never call libarchive again */
    tseg_status failed;
    tseg_error fail;
    /* archive */
    struct archive *ar;
    int64_t archive_size;
    int64_t reported;    /* compressed bytes last reported as progress */
    /* folder */
    char **names;       /* [n_names] sorted relative paths */
    int64_t *sizes;     /* [n_names] */
    int64_t n_names;
    int64_t next_index;
};

void tseg_source_params_init(tseg_source_params *params)
{
    memset(params, 0, sizeof *params);
    params->max_entry_bytes = (int64_t)1 << 30; /* 1 GiB: far above any benchmark file */
    params->reporter = NULL;
}

tseg_source_kind tseg_source_kind_of(const tseg_source *source)
{
    return source->kind;
}

const char *tseg_source_path(const tseg_source *source)
{
    return source->path;
}

/* Remember a failure so that every later call reports it again. */
static tseg_status fail_source(tseg_source *src, tseg_error *err)
{
    src->failed = err ? err->status : TSEG_FORMAT;
    if (err)
        src->fail = *err;
    else
        tseg_error_set(&src->fail, src->failed, "%s: read failed", src->path);
    src->has_entry = 0;
    return src->failed;
}

/* libarchive reports decoding problems (corrupt, truncated, unsupported) with its own errno
   codes; real OS errors mean the file could not be read. */
static tseg_status archive_status(struct archive *ar)
{
    int e = archive_errno(ar);
    if (e == ENOENT) return TSEG_NOTFOUND;
    if (e == EIO || e == EACCES || e == EISDIR || e == ENXIO || e == EBADF || e == ENOMEM)
        return e == ENOMEM ? TSEG_NOMEM : TSEG_IO;
    return TSEG_FORMAT;
}

static const char *archive_message(struct archive *ar)
{
    const char *m = archive_error_string(ar);
    return m ? m : "unknown libarchive error";
}

/* ---------------------------------------------------------------- folder listing */

typedef struct name_size {
    char *name;
    int64_t size;
} name_size;

static int cmp_name_size(const void *a, const void *b)
{
    return strcmp(((const name_size *)a)->name, ((const name_size *)b)->name);
}

typedef struct listing {
    tseg_vec names;   /* char* */
    tseg_vec sizes;   /* int64_t */
    tseg_vec visited; /* folder_id of the folders being listed: the current one's ancestors */
} listing;

/* A folder by device and inode, so that symbolic links cannot make a loop. */
typedef struct folder_id {
    dev_t dev;
    ino_t ino;
} folder_id;

static tseg_status list_folder(const char *root, const char *rel, listing *out, int depth,
                               tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    char *dir_path = NULL, *child = NULL, *child_rel = NULL;
    DIR *dir = NULL;
    if (depth > 64)
        return tseg_error_set(err, TSEG_FORMAT, "%s/%s: folders nested too deeply", root, rel);
    size_t root_len = strlen(root), rel_len = strlen(rel);
    dir_path = tseg_malloc(root_len + rel_len + 2);
    if (!dir_path) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", root);
    memcpy(dir_path, root, root_len);
    if (rel_len) {
        dir_path[root_len] = '/';
        memcpy(dir_path + root_len + 1, rel, rel_len + 1);
    } else {
        dir_path[root_len] = 0;
    }
    /* Symbolic links are followed (stat, not lstat); a folder that is its own ancestor (a
       link loop) is not entered again. */
    struct stat dst;
    int pushed = 0;
    if (stat(dir_path, &dst) == 0) {
        for (size_t i = 0; i < out->visited.size; i++) {
            const folder_id *seen = &TSEG_VEC_AT(&out->visited, folder_id, i);
            if (seen->dev == dst.st_dev && seen->ino == dst.st_ino) goto done;
        }
        folder_id here = {dst.st_dev, dst.st_ino};
        if (tseg_vec_push(&out->visited, &here) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", root);
            goto done;
        }
        pushed = 1;
    }
    dir = opendir(dir_path);
    if (!dir) {
        rc = tseg_error_set(err, errno == ENOENT ? TSEG_NOTFOUND : TSEG_IO,
                            "%s: cannot open folder: %s", dir_path, strerror(errno));
        goto done;
    }
    struct dirent *de;
    while ((errno = 0, de = readdir(dir)) != NULL) {
        const char *nm = de->d_name;
        if (!strcmp(nm, ".") || !strcmp(nm, "..")) continue;
        size_t nm_len = strlen(nm);
        child_rel = tseg_malloc(rel_len + nm_len + 2);
        child = tseg_malloc(root_len + rel_len + nm_len + 3);
        if (!child_rel || !child) {
            rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", root);
            goto done;
        }
        if (rel_len)
            snprintf(child_rel, rel_len + nm_len + 2, "%s/%s", rel, nm);
        else
            memcpy(child_rel, nm, nm_len + 1);
        snprintf(child, root_len + rel_len + nm_len + 3, "%s/%s", root, child_rel);
        struct stat st;
        if (stat(child, &st) != 0) {
            rc = tseg_error_set(err, TSEG_IO, "%s: cannot stat: %s%s", child, strerror(errno),
                                lstat(child, &st) == 0 && S_ISLNK(st.st_mode)
                                    ? " (a symbolic link to nothing)"
                                    : "");
            goto done;
        }
        if (S_ISDIR(st.st_mode)) {
            rc = list_folder(root, child_rel, out, depth + 1, err);
            if (rc != TSEG_OK) goto done;
        } else if (S_ISREG(st.st_mode)) {
            int64_t sz = (int64_t)st.st_size;
            if (tseg_vec_push(&out->names, &child_rel) != TSEG_OK) {
                rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", root);
                goto done;
            }
            child_rel = NULL; /* owned by the listing now */
            if (tseg_vec_push(&out->sizes, &sz) != TSEG_OK) {
                rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", root);
                goto done;
            }
        }
        tseg_free(child);
        tseg_free(child_rel);
        child = child_rel = NULL;
    }
    if (errno != 0)
        rc = tseg_error_set(err, TSEG_IO, "%s: cannot read folder: %s", dir_path,
                            strerror(errno));
done:
    if (pushed) out->visited.size--;
    if (dir) closedir(dir);
    tseg_free(dir_path);
    tseg_free(child);
    tseg_free(child_rel);
    return rc;
}

/* List the folder and sort the (name, size) pairs by name. */
static tseg_status open_folder(tseg_source *src, tseg_error *err)
{
    listing ls;
    tseg_vec_init(&ls.names, sizeof(char *));
    tseg_vec_init(&ls.sizes, sizeof(int64_t));
    tseg_vec_init(&ls.visited, sizeof(folder_id));
    tseg_status rc = list_folder(src->path, "", &ls, 0, err);
    tseg_vec_free(&ls.visited);
    if (rc == TSEG_OK && ls.names.size) {
        /* Sort (name, size) pairs by name: sort an index permutation. */
        size_t n = ls.names.size;
        char **names = ls.names.data;
        int64_t *sizes = ls.sizes.data;
        name_size *pairs = tseg_malloc_array(n, sizeof *pairs);
        if (!pairs) {
            rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", src->path);
        } else {
            for (size_t i = 0; i < n; i++) {
                pairs[i].name = names[i];
                pairs[i].size = sizes[i];
            }
            qsort(pairs, n, sizeof *pairs, cmp_name_size);
            for (size_t i = 0; i < n; i++) {
                names[i] = pairs[i].name;
                sizes[i] = pairs[i].size;
            }
            tseg_free(pairs);
        }
    }
    if (rc != TSEG_OK) {
        for (size_t i = 0; i < ls.names.size; i++) tseg_free(TSEG_VEC_AT(&ls.names, char *, i));
        tseg_vec_free(&ls.names);
        tseg_vec_free(&ls.sizes);
        return rc;
    }
    src->n_names = (int64_t)ls.names.size;
    src->names = tseg_vec_release(&ls.names);
    src->sizes = tseg_vec_release(&ls.sizes);
    src->next_index = 0;
    return TSEG_OK;
}

/* ---------------------------------------------------------------- archives */

static tseg_status open_archive(tseg_source *src, tseg_error *err)
{
    struct archive *ar = archive_read_new();
    if (!ar) return tseg_error_set(err, TSEG_NOMEM, "%s: cannot create an archive reader",
                                   src->path);
    archive_read_support_filter_all(ar);
    archive_read_support_format_all(ar);
    if (archive_read_open_filename(ar, src->path, 1 << 16) != ARCHIVE_OK) {
        tseg_status st = archive_status(ar);
        tseg_error_set(err, st, "%s: cannot open archive: %s", src->path, archive_message(ar));
        archive_read_free(ar);
        return st;
    }
    src->ar = ar;
    return TSEG_OK;
}

static void close_parts(tseg_source *src)
{
    if (src->ar) archive_read_free(src->ar);
    src->ar = NULL;
    for (int64_t i = 0; i < src->n_names; i++) tseg_free(src->names[i]);
    tseg_free(src->names);
    tseg_free(src->sizes);
    src->names = NULL;
    src->sizes = NULL;
    src->n_names = 0;
    tseg_free(src->entry_name);
    src->entry_name = NULL;
    src->has_entry = 0;
}

tseg_status tseg_source_open(const char *path, const tseg_source_params *params,
                             tseg_source **out_source, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_source *src = NULL;
    if (!path || !out_source)
        return tseg_error_set(err, TSEG_INVAL, "tseg_source_open: NULL argument");
    *out_source = NULL;
    struct stat st;
    if (stat(path, &st) != 0)
        return tseg_error_set(err, errno == ENOENT ? TSEG_NOTFOUND : TSEG_IO, "%s: %s", path,
                              strerror(errno));
    src = tseg_calloc(1, sizeof *src);
    if (!src) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", path);
    if (params)
        src->params = *params;
    else
        tseg_source_params_init(&src->params);
    src->path = tseg_strdup(path);
    if (!src->path) {
        rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", path);
        goto done;
    }
    tseg_error_clear(&src->fail);
    if (S_ISDIR(st.st_mode)) {
        src->kind = TSEG_SOURCE_FOLDER;
        rc = open_folder(src, err);
    } else {
        src->kind = TSEG_SOURCE_ARCHIVE;
        src->archive_size = (int64_t)st.st_size;
        rc = open_archive(src, err);
    }
done:
    if (rc != TSEG_OK) {
        tseg_source_close(src);
        return rc;
    }
    *out_source = src;
    return TSEG_OK;
}

void tseg_source_close(tseg_source *source)
{
    if (!source) return;
    close_parts(source);
    tseg_free(source->path);
    tseg_free(source);
}

tseg_status tseg_source_rewind(tseg_source *source, tseg_error *err)
{
    if (!source) return tseg_error_set(err, TSEG_INVAL, "tseg_source_rewind: NULL source");
    tseg_free(source->entry_name);
    source->entry_name = NULL;
    source->has_entry = 0;
    source->n_regular = 0;
    source->at_end = 0;
    source->reported = 0;
    source->failed = TSEG_OK;
    tseg_error_clear(&source->fail);
    if (source->kind == TSEG_SOURCE_FOLDER) {
        source->next_index = 0;
        return TSEG_OK;
    }
    if (source->ar) archive_read_free(source->ar);
    source->ar = NULL;
    tseg_status rc = open_archive(source, err);
    if (rc != TSEG_OK) return fail_source(source, err);
    return TSEG_OK;
}

/* Entry names relative to the root: drop leading "/" and "./" (repeatedly). */
static const char *strip_prefix(const char *name)
{
    for (;;) {
        if (name[0] == '/')
            name++;
        else if (name[0] == '.' && name[1] == '/')
            name += 2;
        else
            return name;
    }
}

static tseg_status set_entry(tseg_source *src, const char *name, int64_t size, tseg_error *err)
{
    char *copy = tseg_strdup(name);
    if (!copy) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", src->path);
    tseg_free(src->entry_name);
    src->entry_name = copy;
    src->entry.name = copy;
    src->entry.size = size;
    src->entry.index = src->n_regular++;
    src->has_entry = 1;
    src->entry_read = 0;
    return TSEG_OK;
}

tseg_status tseg_source_next(tseg_source *source, const tseg_source_entry **out_entry,
                             tseg_error *err)
{
    tseg_source *src = source;
    if (!src || !out_entry) return tseg_error_set(err, TSEG_INVAL, "tseg_source_next: NULL");
    *out_entry = NULL;
    if (src->failed) {
        if (err) *err = src->fail;
        return src->failed;
    }
    if (src->kind == TSEG_SOURCE_FOLDER) {
        src->has_entry = 0;
        if (src->next_index >= src->n_names) return TSEG_OK;
        int64_t i = src->next_index++;
        tseg_status rc = set_entry(src, src->names[i], src->sizes[i], err);
        if (rc != TSEG_OK) return fail_source(src, err);
        tseg_report_progress(src->params.reporter, "reading", (long)src->next_index,
                             (long)src->n_names);
        *out_entry = &src->entry;
        return TSEG_OK;
    }

    if (src->at_end) return TSEG_OK;
    const char *last = src->has_entry ? src->entry.name : NULL;
    for (;;) {
        struct archive_entry *ae = NULL;
        int r = archive_read_next_header(src->ar, &ae);
        if (r == ARCHIVE_EOF) {
            src->has_entry = 0;
            src->at_end = 1;
            if (src->reported < src->archive_size)
                tseg_report_progress(src->params.reporter, "reading", (long)src->archive_size,
                                     (long)src->archive_size);
            src->reported = src->archive_size;
            return TSEG_OK;
        }
        if (r < ARCHIVE_WARN) {
            tseg_status st = archive_status(src->ar);
            if (last)
                tseg_error_set(err, st, "%s: after entry '%s': %s", src->path, last,
                               archive_message(src->ar));
            else
                tseg_error_set(err, st, "%s: at the first entry: %s", src->path,
                               archive_message(src->ar));
            return fail_source(src, err);
        }
        if (archive_entry_filetype(ae) != AE_IFREG) continue;
        const char *nm = archive_entry_pathname_utf8(ae);
        if (!nm) nm = archive_entry_pathname(ae);
        if (!nm || !*strip_prefix(nm)) continue;
        int64_t size = archive_entry_size_is_set(ae) ? (int64_t)archive_entry_size(ae) : -1;
        tseg_status rc = set_entry(src, strip_prefix(nm), size, err);
        if (rc != TSEG_OK) return fail_source(src, err);
        int64_t done = (int64_t)archive_filter_bytes(src->ar, -1);
        if (done > src->archive_size) done = src->archive_size;
        if (done > src->reported) {
            /* The whole file may be consumed before EOF is seen: report the end only once. */
            if (done >= src->archive_size) done = src->archive_size - 1;
            tseg_report_progress(src->params.reporter, "reading", (long)done,
                                 (long)src->archive_size);
            src->reported = done;
        }
        *out_entry = &src->entry;
        return TSEG_OK;
    }
}

static char *join_path(const char *root, const char *name)
{
    size_t a = strlen(root), b = strlen(name);
    char *p = tseg_malloc(a + b + 2);
    if (!p) return NULL;
    memcpy(p, root, a);
    p[a] = '/';
    memcpy(p + a + 1, name, b + 1);
    return p;
}

tseg_status tseg_source_read(tseg_source *source, unsigned char **out_data, size_t *out_size,
                             tseg_error *err)
{
    tseg_source *src = source;
    tseg_status rc = TSEG_OK;
    unsigned char *buf = NULL;
    if (!src || !out_data || !out_size)
        return tseg_error_set(err, TSEG_INVAL, "tseg_source_read: NULL argument");
    *out_data = NULL;
    *out_size = 0;
    if (src->failed) {
        if (err) *err = src->fail;
        return src->failed;
    }
    if (!src->has_entry)
        return tseg_error_set(err, TSEG_INVAL, "%s: no current entry to read", src->path);
    if (src->kind == TSEG_SOURCE_FOLDER) {
        char *full = join_path(src->path, src->entry.name);
        if (!full) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", src->path);
        rc = tseg_file_read(full, src->params.max_entry_bytes, out_data, out_size, err);
        tseg_free(full);
        return rc;
    }
    if (src->entry_read)
        return tseg_error_set(err, TSEG_INVAL,
                              "%s: entry '%s' was already read (archives stream)", src->path,
                              src->entry.name);
    src->entry_read = 1;
    int64_t max = src->params.max_entry_bytes;
    if (src->entry.size > max) {
        rc =
            tseg_error_set(err, TSEG_FORMAT, "%s: entry '%s': %lld bytes exceeds the limit of %lld",
                           src->path, src->entry.name, (long long)src->entry.size, (long long)max);
        return rc; /* the entry can still be skipped: the source is not broken */
    }
    size_t cap = src->entry.size >= 0 ? (size_t)src->entry.size : (size_t)1 << 16;
    size_t n = 0;
    buf = tseg_malloc(cap + 1);
    if (!buf) return tseg_error_set(err, TSEG_NOMEM, "%s: entry '%s': out of memory for %zu bytes",
                                    src->path, src->entry.name, cap);
    for (;;) {
        if (n == cap) {
            if ((int64_t)cap >= max) {
                /* Probe for one more byte before calling it too large. */
                char probe;
                la_ssize_t got = archive_read_data(src->ar, &probe, 1);
                if (got == 0) break;
                rc = tseg_error_set(err, TSEG_FORMAT, "%s: entry '%s': larger than the limit",
                                    src->path, src->entry.name);
                goto fail;
            }
            size_t grow = cap * 2 + 1;
            if ((int64_t)grow > max) grow = (size_t)max;
            unsigned char *bigger = tseg_realloc_array(buf, grow + 1, 1);
            if (!bigger) {
                rc = tseg_error_set(err, TSEG_NOMEM, "%s: entry '%s': out of memory", src->path,
                                    src->entry.name);
                goto done; /* the archive itself is fine; this entry is unread */
            }
            buf = bigger;
            cap = grow;
        }
        la_ssize_t got = archive_read_data(src->ar, buf + n, cap - n);
        if (got < 0) {
            tseg_status st = archive_status(src->ar);
            rc = tseg_error_set(err, st, "%s: entry '%s': %s", src->path, src->entry.name,
                                archive_message(src->ar));
            goto fail;
        }
        if (got == 0) break;
        n += (size_t)got;
    }
    if (src->entry.size >= 0 && (int64_t)n != src->entry.size) {
        rc = tseg_error_set(err, TSEG_FORMAT, "%s: entry '%s': %zu bytes read, %lld declared",
                            src->path, src->entry.name, n, (long long)src->entry.size);
        goto fail;
    }
    buf[n] = 0;
    *out_data = buf;
    *out_size = n;
    return TSEG_OK;
fail:
    tseg_free(buf);
    return fail_source(src, err);
done:
    tseg_free(buf);
    return rc;
}

tseg_status tseg_source_read_file(tseg_source *source, const char *name,
                                  unsigned char **out_data, size_t *out_size, tseg_error *err)
{
    if (!source || !name || !out_data || !out_size)
        return tseg_error_set(err, TSEG_INVAL, "tseg_source_read_file: NULL argument");
    *out_data = NULL;
    *out_size = 0;
    if (source->kind != TSEG_SOURCE_FOLDER)
        return tseg_error_set(err, TSEG_INVAL,
                              "%s: archives stream; '%s' can only be read while it is the "
                              "current entry",
                              source->path, name);
    name = strip_prefix(name);
    char *full = join_path(source->path, name);
    if (!full) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", source->path);
    tseg_status rc = tseg_file_read(full, source->params.max_entry_bytes, out_data, out_size, err);
    tseg_free(full);
    return rc;
}
