/*
 * fuzz_archive.c - libFuzzer target: a whole layout pass (tseg_layout_read) over an archive
 * of any format libarchive reads (tar, zip, 7z, cpio, ... with any compression), so the
 * archive reader (ingest/source.c), the layout detection and classification, the PSB and
 * labeled handlers, in-archive manifests and README tables all see hostile input.
 *
 * The bytes are handed over as an in-memory file (memfd) named by /proc/self/fd/N: nothing
 * touches the disk. Contract: the pass returns TSEG_OK, TSEG_FORMAT, TSEG_IO or
 * TSEG_NOTFOUND (message set); every delivered model has a name and a mesh entry.
 */
#define _GNU_SOURCE /* memfd_create */
#include "tseg_source.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static tseg_status on_model(void *user, tseg_model *model, tseg_error *err)
{
    long *n = user;
    (void)err;
    if (!model->name || !model->mesh.name) abort();
    if (model->n_segs < 0 || (model->n_segs > 0 && !model->segs)) abort();
    (*n)++;
    return TSEG_OK;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int fd = -1;
    if (fd < 0) fd = memfd_create("fuzz_archive", 0);
    if (fd < 0 || ftruncate(fd, 0) != 0) abort();
    for (size_t done = 0; done < size;) {
        ssize_t got = pwrite(fd, data + done, size - done, (off_t)done);
        if (got <= 0) abort();
        done += (size_t)got;
    }
    char path[64];
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    tseg_layout_kind kinds[2] = {TSEG_LAYOUT_AUTO, TSEG_LAYOUT_PSB};
    for (int k = 0; k < 2; k++) {
        tseg_layout_params params;
        tseg_layout_params_init(&params);
        params.kind = kinds[k];
        params.source.max_entry_bytes = 1 << 20;
        long n = 0;
        tseg_layout_summary sum;
        tseg_error err;
        tseg_error_clear(&err);
        tseg_status rc = tseg_layout_read(path, &params, on_model, &n, &sum, &err);
        if (rc != TSEG_OK && rc != TSEG_FORMAT && rc != TSEG_IO && rc != TSEG_NOTFOUND &&
            rc != TSEG_NOMEM)
            abort();
        if (rc != TSEG_OK && !err.msg[0]) abort();
        if (n != sum.n_models) abort();
    }
    return 0;
}
