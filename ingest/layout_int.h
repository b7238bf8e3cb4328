/*
 * layout_int.h - declarations shared by the layout files of ingest/ (not public): the pass
 * state, pending models, entry classification and the per-layout entry handlers.
 *
 * layout.c runs the pass; layout_classify.c matches entry names to (model, role);
 * layout_pending.c keeps the pending models and delivers them; layout_psb.c and
 * layout_manifest.c handle the entries of their layouts.
 */
#ifndef TSEG_INGEST_LAYOUT_INT_H
#define TSEG_INGEST_LAYOUT_INT_H

#include "text_int.h"
#include "tseg_source.h"

#include <stddef.h>
#include <stdint.h>

/* String -> index hash map (open addressing; keys owned). */
typedef struct strmap {
    char **keys;   /* [cap], NULL = empty slot */
    int32_t *vals; /* [cap] */
    size_t cap;
    size_t n;
} strmap;

/* ---------------------------------------------------------------- entry classification */

typedef enum role {
    ROLE_NONE = 0,
    ROLE_MESH,
    ROLE_SEG,
    ROLE_LABELS,
    ROLE_README,
    ROLE_MANIFEST
} role;

typedef struct match {
    role role;
    size_t root_len;       /* bytes of the entry name before the layout's root folder */
    const char *key;       /* model key within the entry name (PSB: id) */
    size_t key_len;
    const char *category;  /* labeled: the folder name */
    size_t category_len;
    long k;                /* PSB .seg: the k of <id>_<k>.seg */
} match;
typedef struct pending {
    tseg_model model; /* name, id, category, mesh and labels as they arrive */
    tseg_vec segs;    /* tseg_file */
    tseg_vec seg_k;   /* int32_t */
    int32_t n_expected; /* manifest: files listed */
    int32_t n_seen;
    int delivered;
} pending;

/* Manifest: where a listed path goes. */
typedef struct slot {
    int32_t model;
    role role;
    int32_t index; /* seg position */
    int seen;
} slot;

typedef struct category_range {
    long first, last;
    char *name;
    int excluded;
} category_range;

/* Entries buffered before an in-archive manifest is read. */
typedef struct early_entry {
    char *name;
    unsigned char *data;
    size_t size;
} early_entry;

typedef struct state {
    const tseg_layout_params *params;
    const tseg_reporter *rep;
    tseg_source *src;
    int is_archive;
    tseg_layout_kind kind;
    int locked;      /* kind and root decided */
    int read_failed; /* reading an entry's bytes failed (corrupt or unreadable source) */
    char root[256];
    size_t root_len;
    tseg_vec pending; /* pending */
    strmap keys;
    /* manifest */
    int manifest_ready;
    char *manifest_entry; /* the in-source manifest that was parsed (not counted as skipped) */
    strmap slot_of_path;
    tseg_vec slots; /* slot */
    tseg_vec early; /* early_entry */
    /* PSB README ranges */
    tseg_vec ranges; /* category_range */
    tseg_model_fn fn;
    void *user;
    tseg_layout_summary sum;
} state;

/* ---------------------------------------------------------------- layout.c */

/* Free a file's name and data and zero it. */
void tseg_layout_int_file_free(tseg_file *f);

/* ---------------------------------------------------------------- layout_classify.c */

/* The next '/'-separated component of the path at *p, empty ones skipped: 1 with
   [*out_start, *out_start + *out_len) and *p advanced past it, 0 at the end. */
int tseg_layout_int_next_component(const char **p, const char **out_start, size_t *out_len);
/* Does s [len] end in suffix (case-insensitive), with at least one byte before it? */
int tseg_layout_int_ends_with_ci(const char *s, size_t len, const char *suffix);
/* The decimal number s [len] (at most 9 digits), or -1 when it is not one. */
long tseg_layout_int_id_of(const char *s, size_t len);
/* The part of name after its last '/'. */
const char *tseg_layout_int_base_name(const char *name);
/* Match an entry name against the PSB / labeled PSB patterns; 1 with *m filled on a match. */
int tseg_layout_int_classify_psb(const char *name, match *m);
int tseg_layout_int_classify_labeled(const char *name, match *m);
/* Is the entry a manifest.tsv (in any folder)? */
int tseg_layout_int_is_manifest(const char *name);
/* Archive AUTO: does this entry decide the layout? 1 with *out set when it does. */
int tseg_layout_int_detect_entry(const char *name, tseg_layout_kind *out);

/* ---------------------------------------------------------------- layout_pending.c */

/* -1 when key is absent. */
int32_t tseg_layout_int_map_get(const strmap *m, const char *key);
/* Insert or replace; TSEG_NOMEM on allocation failure (the map is unchanged then). */
tseg_status tseg_layout_int_map_put(strmap *m, const char *key, int32_t val);
void tseg_layout_int_map_free(strmap *m);

void tseg_layout_int_state_free(state *st);
/* TSEG_NOMEM naming the source. */
tseg_status tseg_layout_int_nomem(state *st, tseg_error *err);
/* Find or create the pending record for key [key_len]; *out_index receives its index. */
tseg_status tseg_layout_int_get_pending(state *st, const char *key, size_t key_len,
                                        int32_t *out_index, int *out_created, tseg_error *err);
pending *tseg_layout_int_pending_at(state *st, int32_t idx);
/* Name the file after the current entry and, for archives, read it when load is set. */
tseg_status tseg_layout_int_take_entry(state *st, const tseg_source_entry *entry, int load,
                                       tseg_file *out, tseg_error *err);
/* Count and log an entry that repeats a file already seen. */
void tseg_layout_int_count_duplicate(state *st, const char *name);
/* Count and log an entry that belongs to no model of the layout. */
void tseg_layout_int_skip_entry(state *st, const char *name);
/* Set the model's name, numeric id and canonical category once (first entry wins). */
tseg_status tseg_layout_int_set_identity(state *st, pending *p, const char *name, size_t len,
                                         const char *category, size_t category_len,
                                         tseg_error *err);
/* Is the pending model complete (LABELED, MANIFEST; PSB models never are before the end)? */
int tseg_layout_int_is_complete(const state *st, const pending *p);
/* Hand pending[idx] to the callback (or drop it when incomplete / excluded). */
tseg_status tseg_layout_int_deliver(state *st, int32_t idx, tseg_error *err);
/* End of the pass: deliver every model not yet delivered, numeric ids first, ascending. */
tseg_status tseg_layout_int_deliver_remaining(state *st, tseg_error *err);

/* ---------------------------------------------------------------- layout_psb.c */

/*
 * Parse the category table of the PSB's data/README.txt into st->ranges: lines
 * "  1 -  20  Human" and "(261 - 280) Spring (excluded from our study)" (parentheses =
 * excluded). Lines that do not have this shape are ignored.
 */
tseg_status tseg_layout_int_parse_readme(state *st, const char *text, size_t size,
                                         tseg_error *err);
/* The category of PSB model id: README ranges when read, else the built-in table. */
const char *tseg_layout_int_psb_category(const state *st, long id, int *out_excluded);
tseg_status tseg_layout_int_handle_psb(state *st, const tseg_source_entry *entry,
                                       tseg_error *err);
tseg_status tseg_layout_int_handle_labeled(state *st, const tseg_source_entry *entry,
                                           tseg_error *err);

/* ---------------------------------------------------------------- layout_manifest.c */

/*
 * Parse a manifest: "<mesh> TAB <category> [TAB <file>]...". base is prefixed to every path
 * ("" or "dir/"). Creates a pending record per line and the path -> slot map.
 */
tseg_status tseg_layout_int_parse_manifest(state *st, const char *manifest_name,
                                           const char *text, size_t size, const char *base,
                                           tseg_error *err);
/* Parse the manifest found inside the source (entry `name`, contents text). */
tseg_status tseg_layout_int_manifest_from_source(state *st, const char *name,
                                                 const unsigned char *text, size_t size,
                                                 tseg_error *err);
tseg_status tseg_layout_int_handle_manifest(state *st, const tseg_source_entry *entry,
                                            tseg_error *err);

#endif /* TSEG_INGEST_LAYOUT_INT_H */
