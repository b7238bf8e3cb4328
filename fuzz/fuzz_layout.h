/*
 * fuzz_layout.h - a layout pass state without a source, for the targets that feed one
 * parser of ingest/layout_*.c directly (manifest, PSB README).
 */
#ifndef TSEG_FUZZ_LAYOUT_H
#define TSEG_FUZZ_LAYOUT_H

#include "layout_int.h"

#include <string.h>

static void fuzz_state_init(state *st, const tseg_layout_params *params)
{
    memset(st, 0, sizeof *st);
    st->params = params;
    tseg_vec_init(&st->pending, sizeof(pending));
    tseg_vec_init(&st->slots, sizeof(slot));
    tseg_vec_init(&st->early, sizeof(early_entry));
    tseg_vec_init(&st->ranges, sizeof(category_range));
}

#endif
