/*
 * fuzz_labels.c - libFuzzer target: the labels-file parser (tseg_labels_parse,
 * ingest/segfile.c), with no category, "Human" and "Armadillo" (whose names are normalised).
 *
 * Contract: either TSEG_OK with every face carrying one label in 0..n_labels-1 and a
 * non-empty name per label, or TSEG_FORMAT naming the input with the output left empty.
 */
#include "tseg_source.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_one(const char *text, size_t size, const char *category, int32_t n_faces)
{
    tseg_labels labels;
    memset(&labels, 0, sizeof labels);
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status st = tseg_labels_parse("fuzz_labels.txt", text, size, category, n_faces,
                                       &labels, &err);
    if (st != TSEG_OK) {
        if (st != TSEG_FORMAT && st != TSEG_NOMEM) abort();
        if (labels.face_label || labels.names || labels.n_labels || labels.n_faces) abort();
        if (!strstr(err.msg, "fuzz_labels.txt")) abort();
        return;
    }
    if (labels.n_faces <= 0 || labels.n_labels <= 0 || !labels.face_label) abort();
    if (n_faces > 0 && labels.n_faces != n_faces) abort();
    for (int32_t f = 0; f < labels.n_faces; f++)
        if (labels.face_label[f] < 0 || labels.face_label[f] >= labels.n_labels) abort();
    for (int32_t l = 0; l < labels.n_labels; l++)
        if (!labels.names[l] || !labels.raw_names[l]) abort();
    tseg_labels_free(&labels);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const categories[3] = {NULL, "Human", "Armadillo"};
    char *text = malloc(size ? size : 1); /* exactly the bytes, no NUL */
    if (!text) return 0;
    memcpy(text, data, size);
    int32_t n_faces = size ? (int32_t)(data[0] % 32) + 1 : 1;
    for (int c = 0; c < 3; c++) check_one(text, size, categories[c], -1);
    check_one(text, size, "Human", n_faces);
    free(text);
    return 0;
}
