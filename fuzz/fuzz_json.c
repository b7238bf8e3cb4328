/*
 * fuzz_json.c - libFuzzer target: the JSON reader of the report (tseg_json_parse,
 * view/json.c).
 *
 * Contract: either TSEG_OK with a tree whose every value has a valid type, every string and
 * object key is NUL-terminated within its decoded length and every member lookup finds the
 * first of its key; or TSEG_FORMAT / TSEG_NOMEM naming the input with nothing returned. The
 * input is not NUL-terminated, so a read past its end is caught by the address sanitizer.
 * Any breach aborts.
 */
#include "tseg_view.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_value(const tseg_json *v, size_t input_size)
{
    switch (v->type) {
    case TSEG_JSON_NULL:
    case TSEG_JSON_FALSE:
    case TSEG_JSON_TRUE:
    case TSEG_JSON_NUMBER: break;
    case TSEG_JSON_STRING:
        if (!v->string || strlen(v->string) > input_size) abort();
        break;
    case TSEG_JSON_ARRAY:
    case TSEG_JSON_OBJECT:
        if (v->n < 0 || (v->n > 0 && !v->items)) abort();
        for (int32_t i = 0; i < v->n; i++) {
            if (v->type == TSEG_JSON_OBJECT) {
                if (!v->keys || !v->keys[i] || strlen(v->keys[i]) > input_size) abort();
                const tseg_json *first = tseg_json_get(v, v->keys[i]);
                if (!first || first > &v->items[i]) abort();
            }
            check_value(&v->items[i], input_size);
        }
        break;
    default: abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *copy = malloc(size ? size : 1); /* exactly size bytes: no terminator to lean on */
    if (!copy) return 0;
    memcpy(copy, data, size);
    tseg_json *root = (tseg_json *)1;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status st = tseg_json_parse("fuzz.json", copy, size, &root, &err);
    if (st == TSEG_OK) {
        if (!root) abort();
        check_value(root, size);
    } else if ((st != TSEG_FORMAT && st != TSEG_NOMEM) || root || !strstr(err.msg, "fuzz.json")) {
        abort();
    }
    tseg_json_free(root);
    free(copy);
    return 0;
}
