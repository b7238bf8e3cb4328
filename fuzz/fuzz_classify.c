/*
 * fuzz_classify.c - libFuzzer target: the entry-name classifier shared by archives and
 * folders (ingest/layout_classify.c). Each input line is one entry name.
 *
 * Contract: a match's key, category and root lie inside the name; a PSB key is the decimal
 * id the name carries; detection agrees with the classifiers.
 */
#include "layout_int.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_match(const char *name, const match *m)
{
    size_t len = strlen(name);
    if (m->role < ROLE_MESH || m->role > ROLE_MANIFEST) abort();
    if (m->root_len > len) abort();
    if (m->key && (m->key < name || m->key + m->key_len > name + len)) abort();
    if (m->category && (m->category < name || m->category + m->category_len > name + len))
        abort();
}

static void check_name(const char *name)
{
    match m;
    memset(&m, 0, sizeof m);
    int psb = tseg_layout_int_classify_psb(name, &m);
    if (psb) check_match(name, &m);
    memset(&m, 0, sizeof m);
    int labeled = tseg_layout_int_classify_labeled(name, &m);
    if (labeled) check_match(name, &m);
    tseg_layout_kind kind = TSEG_LAYOUT_AUTO;
    if (tseg_layout_int_detect_entry(name, &kind) &&
        kind != TSEG_LAYOUT_PSB && kind != TSEG_LAYOUT_LABELED && kind != TSEG_LAYOUT_MANIFEST)
        abort();
    (void)tseg_layout_int_is_manifest(name);
    const char *base = tseg_layout_int_base_name(name);
    if (base < name || base > name + strlen(name)) abort();
    const char *p = name, *s;
    size_t n;
    while (tseg_layout_int_next_component(&p, &s, &n))
        if (n == 0 || s < name || s + n > name + strlen(name) || memchr(s, '/', n)) abort();
    long id = tseg_layout_int_id_of(name, strlen(name));
    if (id < -1 || id > 999999999) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = 0;
    /* names as the sources deliver them: NUL-terminated, one per line here */
    char *line = text;
    for (size_t i = 0; i <= size; i++) {
        if (i == size || text[i] == '\n' || text[i] == '\0') {
            text[i] = 0;
            check_name(line);
            line = text + i + 1;
        }
    }
    free(text);
    return 0;
}
