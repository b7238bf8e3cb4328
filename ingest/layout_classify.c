/*
 * layout_classify.c - which entry of a source is what: the path patterns of the PSB
 * distribution, the labeled PSB and manifests, and the layout an archive entry decides.
 *
 * An entry name is split into '/'-separated components and matched from its end, so a
 * collection may sit under any prefix (the layout's root) inside the source.
 *
 * References: Chen et al. 2009 (the PSB distribution's folders); Kalogerakis et al. 2010
 * (labeled PSB layout).
 */
#include "layout_int.h"

#include <ctype.h>
#include <string.h>
#include <strings.h>

/* ---------------------------------------------------------------- path pieces */

#define MAX_COMPONENTS 64

typedef struct path_parts {
    int n;
    const char *start[MAX_COMPONENTS];
    size_t len[MAX_COMPONENTS];
} path_parts;

int tseg_layout_int_next_component(const char **p, const char **out_start, size_t *out_len)
{
    const char *q = *p;
    while (*q == '/') q++;
    *p = q;
    if (!*q) return 0;
    const char *s = q;
    while (*q && *q != '/') q++;
    *out_start = s;
    *out_len = (size_t)(q - s);
    *p = q;
    return 1;
}

/* Split on '/' (empty components dropped). Paths deeper than MAX_COMPONENTS keep only the
   last MAX_COMPONENTS components, which is all the patterns look at. */
static void split_path(const char *name, path_parts *out)
{
    out->n = 0;
    const char *p = name, *s;
    size_t len;
    while (tseg_layout_int_next_component(&p, &s, &len)) {
        if (out->n == MAX_COMPONENTS) {
            memmove(out->start, out->start + 1, (MAX_COMPONENTS - 1) * sizeof out->start[0]);
            memmove(out->len, out->len + 1, (MAX_COMPONENTS - 1) * sizeof out->len[0]);
            out->n--;
        }
        out->start[out->n] = s;
        out->len[out->n] = len;
        out->n++;
    }
}

static int comp_is(const path_parts *pp, int i, const char *text)
{
    return i >= 0 && i < pp->n && pp->len[i] == strlen(text) &&
           !memcmp(pp->start[i], text, pp->len[i]);
}

int tseg_layout_int_ends_with_ci(const char *s, size_t len, const char *suffix)
{
    size_t k = strlen(suffix);
    return len > k && !strncasecmp(s + len - k, suffix, k);
}

static int all_digits(const char *s, size_t len)
{
    if (!len) return 0;
    for (size_t i = 0; i < len; i++)
        if (!isdigit((unsigned char)s[i])) return 0;
    return 1;
}

long tseg_layout_int_id_of(const char *s, size_t len)
{
    if (!all_digits(s, len) || len > 9) return -1;
    long v = 0;
    for (size_t i = 0; i < len; i++) v = v * 10 + (s[i] - '0');
    return v;
}

const char *tseg_layout_int_base_name(const char *name)
{
    const char *slash = strrchr(name, '/');
    return slash ? slash + 1 : name;
}

/* The PSB distribution: <root>data/off/<id>.off, <root>data/seg/Benchmark/<id>/<id>_<k>.seg,
   <root>data/README.txt. */
int tseg_layout_int_classify_psb(const char *name, match *m)
{
    path_parts pp;
    split_path(name, &pp);
    memset(m, 0, sizeof *m);
    int n = pp.n;
    if (n >= 3 && comp_is(&pp, n - 3, "data") && comp_is(&pp, n - 2, "off") &&
        tseg_layout_int_ends_with_ci(pp.start[n - 1], pp.len[n - 1], ".off")) {
        m->role = ROLE_MESH;
        m->root_len = (size_t)(pp.start[n - 3] - name);
        m->key = pp.start[n - 1];
        m->key_len = pp.len[n - 1] - 4;
        return 1;
    }
    if (n >= 5 && comp_is(&pp, n - 5, "data") && comp_is(&pp, n - 4, "seg") &&
        comp_is(&pp, n - 3, "Benchmark") &&
        tseg_layout_int_ends_with_ci(pp.start[n - 1], pp.len[n - 1], ".seg")) {
        const char *file = pp.start[n - 1];
        size_t stem = pp.len[n - 1] - 4;
        const char *us = NULL;
        for (size_t i = 0; i < stem; i++)
            if (file[i] == '_') us = file + i;
        if (!us) return 0;
        size_t id_len = (size_t)(us - file);
        size_t k_len = stem - id_len - 1;
        if (id_len != pp.len[n - 2] || memcmp(file, pp.start[n - 2], id_len) != 0) return 0;
        if (!all_digits(us + 1, k_len) || k_len > 9) return 0;
        m->role = ROLE_SEG;
        m->root_len = (size_t)(pp.start[n - 5] - name);
        m->key = file;
        m->key_len = id_len;
        m->k = tseg_layout_int_id_of(us + 1, k_len);
        return 1;
    }
    if (n >= 2 && comp_is(&pp, n - 2, "data") && comp_is(&pp, n - 1, "README.txt")) {
        m->role = ROLE_README;
        m->root_len = (size_t)(pp.start[n - 2] - name);
        return 1;
    }
    return 0;
}

/* The labeled PSB: <root><Category>/<id>.off and <root><Category>/<id>_labels.txt. */
int tseg_layout_int_classify_labeled(const char *name, match *m)
{
    path_parts pp;
    split_path(name, &pp);
    memset(m, 0, sizeof *m);
    int n = pp.n;
    if (n < 2) return 0;
    const char *file = pp.start[n - 1];
    size_t len = pp.len[n - 1];
    if (tseg_layout_int_ends_with_ci(file, len, "_labels.txt")) {
        m->role = ROLE_LABELS;
        m->key_len = (size_t)(file - name) + len - strlen("_labels.txt");
    } else if (tseg_layout_int_ends_with_ci(file, len, ".off")) {
        m->role = ROLE_MESH;
        m->key_len = (size_t)(file - name) + len - 4;
    } else {
        return 0;
    }
    m->key = name;
    m->root_len = (size_t)(pp.start[n - 2] - name);
    m->category = pp.start[n - 2];
    m->category_len = pp.len[n - 2];
    return 1;
}

int tseg_layout_int_is_manifest(const char *name)
{
    return !strcmp(tseg_layout_int_base_name(name), "manifest.tsv");
}

/* Archive AUTO: does this entry decide the layout? */
int tseg_layout_int_detect_entry(const char *name, tseg_layout_kind *out)
{
    match m;
    if (tseg_layout_int_is_manifest(name)) {
        *out = TSEG_LAYOUT_MANIFEST;
        return 1;
    }
    if (tseg_layout_int_classify_psb(name, &m) && m.role != ROLE_README) {
        *out = TSEG_LAYOUT_PSB;
        return 1;
    }
    if (tseg_layout_int_classify_labeled(name, &m)) {
        *out = TSEG_LAYOUT_LABELED;
        return 1;
    }
    return 0;
}
