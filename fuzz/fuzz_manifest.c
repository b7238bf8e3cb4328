/*
 * fuzz_manifest.c - libFuzzer target: the TSV manifest parser
 * (tseg_layout_int_parse_manifest, ingest/layout_manifest.c), at the source root and in a
 * subfolder.
 *
 * Contract: TSEG_OK, or TSEG_FORMAT naming the manifest; every listed path maps to a slot of
 * an existing model and no normalised path leaves the root.
 */
#include "fuzz_layout.h"

#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_one(const char *text, size_t size, const char *base)
{
    tseg_layout_params params;
    tseg_layout_params_init(&params);
    state st;
    fuzz_state_init(&st, &params);
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status rc = tseg_layout_int_parse_manifest(&st, "fuzz.tsv", text, size, base, &err);
    if (rc != TSEG_OK) {
        if (rc != TSEG_FORMAT && rc != TSEG_NOMEM) abort();
        if (!strstr(err.msg, "fuzz.tsv")) abort();
    }
    for (size_t i = 0; i < st.slot_of_path.cap; i++) {
        const char *key = st.slot_of_path.keys[i];
        if (!key) continue;
        if (!strncmp(key, "../", 3) || !strcmp(key, "..") || key[0] == '/') abort();
        int32_t s = st.slot_of_path.vals[i];
        if (s < 0 || (size_t)s >= st.slots.size) abort();
        const slot *sl = &TSEG_VEC_AT(&st.slots, slot, (size_t)s);
        if (sl->model < 0 || (size_t)sl->model >= st.pending.size) abort();
    }
    tseg_layout_int_state_free(&st);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size ? size : 1); /* exactly the bytes, no NUL */
    if (!text) return 0;
    memcpy(text, data, size);
    check_one(text, size, "");
    check_one(text, size, "sub/dir/");
    free(text);
    return 0;
}
