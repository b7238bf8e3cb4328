/*
 * outfile.c - output files written whole or not at all: each output is written to a temporary
 * file beside it ("<path>.<pid>.tmp", in the same folder so the rename stays on one file
 * system) and renamed over the final name once complete, so an interrupted or crashed run
 * leaves either the previous file or the new one, never a half-written one. An existing path
 * that is not a regular file (a device such as /dev/null, a pipe, a symbolic link) is written
 * in place instead, so that it stays what it is. Also the check, made before any work, that
 * an output can be written there.
 */
#include "cli_int.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

tseg_status cli_outfile_temp_name(const char *path, char *buf, size_t size, tseg_error *err)
{
    int n = snprintf(buf, size, "%s.%ld.tmp", path, (long)getpid());
    if (n < 0 || (size_t)n >= size)
        return tseg_error_set(err, TSEG_INVAL, "%s: output path too long", path);
    return TSEG_OK;
}

/* Create the temporary file tmp exclusively (a stale one of an earlier process with the same
   pid is replaced). Returns the descriptor or -1 with errno set. */
static int create_temp(const char *tmp)
{
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (fd < 0 && errno == EEXIST && unlink(tmp) == 0)
        fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
    return fd;
}

/* Is path there and something other than a regular file (written in place then)? */
static int is_special(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

tseg_status cli_outfile_check(const char *path, tseg_error *err)
{
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return tseg_error_set(err, TSEG_IO, "%s: cannot write: is a directory", path);
    if (is_special(path)) {
        int fd = open(path, O_WRONLY | O_NONBLOCK);
        if (fd < 0 && errno != ENXIO) /* ENXIO: a pipe with no reader yet */
            return tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", path, strerror(errno));
        if (fd >= 0) close(fd);
        return TSEG_OK;
    }
    char tmp[4200];
    tseg_status rc = cli_outfile_temp_name(path, tmp, sizeof tmp, err);
    if (rc != TSEG_OK) return rc;
    int fd = create_temp(tmp);
    if (fd < 0) return tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", path, strerror(errno));
    close(fd);
    unlink(tmp);
    return TSEG_OK;
}

FILE *cli_outfile_open(const char *path, char *tmp, size_t tmp_size, tseg_error *err)
{
    if (is_special(path)) {
        if (tmp_size > 0) tmp[0] = '\0';
        FILE *f = fopen(path, "w");
        if (!f) tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", path, strerror(errno));
        return f;
    }
    if (cli_outfile_temp_name(path, tmp, tmp_size, err) != TSEG_OK) return NULL;
    int fd = create_temp(tmp);
    if (fd < 0) {
        tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", path, strerror(errno));
        return NULL;
    }
    FILE *f = fdopen(fd, "w");
    if (!f) {
        tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", path, strerror(errno));
        close(fd);
        unlink(tmp);
    }
    return f;
}

tseg_status cli_outfile_rename(const char *tmp, const char *path, tseg_error *err)
{
    if (!tmp[0]) return TSEG_OK; /* written in place */
    if (rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        return tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", path, strerror(e));
    }
    return TSEG_OK;
}

tseg_status cli_outfile_commit(FILE *f, const char *tmp, const char *path, tseg_error *err)
{
    int failed = ferror(f) != 0;
    int e = errno;
    if (fclose(f) != 0 && !failed) {
        failed = 1;
        e = errno;
    }
    if (failed) {
        if (tmp[0]) unlink(tmp);
        return tseg_error_set(err, TSEG_IO, "%s: write failed: %s", path, strerror(e));
    }
    return cli_outfile_rename(tmp, path, err);
}

void cli_outfile_abort(FILE *f, const char *tmp)
{
    if (f) fclose(f);
    if (tmp[0]) unlink(tmp);
}

int cli_outfile_in_place(const char *path)
{
    return is_special(path);
}
