/*
 * fuzz_param.c - libFuzzer target: `--param key=value` parsing
 * (tseg_transfer_param_assign, segment/transfer_params.c) from the parameter table.
 *
 * Contract: TSEG_OK with every value finite and inside its key's range, or TSEG_INVAL with a
 * message and every parameter unchanged.
 */
#include "tseg_segment.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = 0;
    tseg_transfer_params params, defaults;
    tseg_transfer_params_init(&params, 1);
    tseg_transfer_params_init(&defaults, 1);
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status st = tseg_transfer_param_assign(&params, text, &err);
    if (st != TSEG_OK && (st != TSEG_INVAL || !err.msg[0])) abort();
    int32_t changed = 0;
    for (int32_t i = 0; i < tseg_transfer_param_count(); i++) {
        const tseg_param_info *info = tseg_transfer_param_at(i);
        double now = tseg_transfer_param_get(&params, info);
        double before = tseg_transfer_param_get(&defaults, info);
        if (!isfinite(now) || now < info->min || now > info->max) abort();
        if (now != before) changed++;
    }
    if (st != TSEG_OK && changed) abort();
    free(text);
    return 0;
}
