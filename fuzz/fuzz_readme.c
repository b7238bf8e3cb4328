/*
 * fuzz_readme.c - libFuzzer target: the category table of the PSB's data/README.txt
 * (tseg_layout_int_parse_readme, ingest/layout_psb.c) and the look-up over it.
 *
 * Contract: TSEG_OK (lines of another shape are ignored); every range has first <= last and
 * a non-empty name; looking ids up returns a listed name or NULL.
 */
#include "fuzz_layout.h"

#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size ? size : 1); /* exactly the bytes, no NUL */
    if (!text) return 0;
    memcpy(text, data, size);
    tseg_layout_params params;
    tseg_layout_params_init(&params);
    state st;
    fuzz_state_init(&st, &params);
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status rc = tseg_layout_int_parse_readme(&st, text, size, &err);
    if (rc != TSEG_OK && rc != TSEG_NOMEM) abort();
    for (size_t i = 0; i < st.ranges.size; i++) {
        const category_range *r = &TSEG_VEC_AT(&st.ranges, category_range, i);
        if (r->first < 0 || r->last < r->first || !r->name || !r->name[0]) abort();
    }
    static const long ids[] = {-1, 0, 1, 20, 21, 261, 280, 400, 401, 999999999};
    for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
        int excluded = -1;
        const char *name = tseg_layout_int_psb_category(&st, ids[i], &excluded);
        if (excluded != 0 && excluded != 1) abort();
        if (name && !name[0]) abort();
    }
    tseg_layout_int_state_free(&st);
    free(text);
    return 0;
}
