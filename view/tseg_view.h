/*
 * tseg_view.h - pictures of results: the self-contained mesh viewer page, the benchmark
 * report page with its SVG charts, the colour legend of a coloured PLY, and the small JSON
 * reader the report uses.
 *
 * A view page (tseg_view_write_html) is one HTML file that opens offline in a browser: the
 * mesh and each result as base64 typed arrays, three.js (the pinned npm package, embedded
 * into the binary at build time) served to the page's own module script through an import
 * map of data: URLs, since browsers refuse module imports of file:// URLs. Nothing in a page
 * refers to the network.
 *
 * Colours: face ids (segment ids, or label indices) map to colours by tseg_view_color, the
 * same palette the coloured PLY files use, so a page, a PLY and its legend agree.
 *
 * Thread safety: every function is reentrant; nothing is kept between calls.
 */
#ifndef TSEG_VIEW_H
#define TSEG_VIEW_H

#include "tseg_core.h"
#include "tseg_mesh.h"

#include <stdint.h>
#include <stdio.h>

/* ---------------------------------------------------------------- palette */

/* A well-spread colour for id >= 0 (golden-angle hue, two saturation/value levels): rgb[3]. */
void tseg_view_color(int32_t id, uint8_t *rgb);

/* ---------------------------------------------------------------- view page */

/* One result of a mesh, drawn in its own panel. */
typedef struct tseg_view_result {
    const char *title;        /* panel heading, e.g. the file it came from */
    const int32_t *face_ids;  /* [n_faces]: a segment id >= 0, or an index into label_names */
    char *const *label_names; /* NULL: face_ids are segment ids; else [n_labels] label names */
    int32_t n_labels;
} tseg_view_result;

/*
 * Write the viewer page for mesh and results [n_results] (1..TSEG_VIEW_MAX_RESULTS, all of
 * mesh->n_faces faces) to path: one panel per result, side by side with one shared camera
 * (orbit, zoom), flat / smooth / unlit shading, a boundaries toggle, and a legend per panel
 * (colour, segment or label name, face count). Labels get one colour per name across the
 * panels, so a transferred labeling and the human one compare colour for colour. title may be
 * NULL (the page is then titled "transeg view"). TSEG_INVAL for a bad argument (a face id < 0
 * or a label index out of range, naming the result), TSEG_IO naming path.
 */
#define TSEG_VIEW_MAX_RESULTS 16
tseg_status tseg_view_write_html(const char *path, const char *title, const tseg_mesh *mesh,
                                 const tseg_view_result *results, int32_t n_results,
                                 tseg_error *err);

/*
 * The legend of a coloured PLY as JSON at path (conventionally "<ply>.json"):
 *   {"ply": ply_name, "kind": "segment"|"label", "entries":
 *     [{"id": id, "name": "segment 3" | label, "color": "#rrggbb", "rgb": [r,g,b],
 *       "faces": count}, ...]}
 * one entry per id that occurs in face_ids [n_faces], in id order. label_names [n_labels]
 * NULL means face_ids are segment ids. TSEG_IO naming path.
 */
tseg_status tseg_view_write_legend(const char *path, const char *ply_name, const int32_t *face_ids,
                                   int32_t n_faces, char *const *label_names, int32_t n_labels,
                                   tseg_error *err);

/* ---------------------------------------------------------------- report page */

/*
 * Write the report page for the result files paths [n_paths] (JSON of `transeg bench
 * segment|label|retrieval --json [--per-model]`, `transeg eval --benchmark ... --json` and
 * `transeg analyze`) to out_path. Results with the same metrics are charted together: per
 * metric, the overall ranking of the algorithms (PSB Fig. 5 style) and per-category bars with
 * the algorithms side by side (Fig. 7 style); a sortable table of the overall values; for
 * per-model runs a sortable table of models, each linked to views_dir/<name>.html when that
 * file exists (views_dir may be NULL). Analysis files give one histogram per property with
 * the algorithms overlaid (overall, and per category). When svg_dir is not NULL every chart
 * is also written there as <chart>.svg (the directory must exist). title may be NULL.
 * *out_n_charts (may be NULL) receives the number of charts. TSEG_FORMAT naming the file for
 * input that is not one of those JSON shapes, TSEG_IO naming the file.
 */
tseg_status tseg_view_write_report(const char *out_path, const char *title,
                                   const char *const *paths, int32_t n_paths, const char *views_dir,
                                   const char *svg_dir, int32_t *out_n_charts, tseg_error *err);

/* ---------------------------------------------------------------- JSON reader */

typedef enum tseg_json_type {
    TSEG_JSON_NULL = 0,
    TSEG_JSON_FALSE,
    TSEG_JSON_TRUE,
    TSEG_JSON_NUMBER,
    TSEG_JSON_STRING,
    TSEG_JSON_ARRAY,
    TSEG_JSON_OBJECT
} tseg_json_type;

/* A parsed JSON value. Arrays and objects own their items; objects keep the file's order. */
typedef struct tseg_json {
    tseg_json_type type;
    double number;           /* TSEG_JSON_NUMBER */
    char *string;            /* TSEG_JSON_STRING: UTF-8, NUL-terminated */
    int32_t n;               /* items of an array or object */
    struct tseg_json *items; /* [n] */
    char **keys;             /* [n] for an object */
} tseg_json;

/*
 * Parse the JSON text data [size] (RFC 8259; nesting up to 64 deep). *out (free with
 * tseg_json_free) on success; TSEG_FORMAT naming `name`, the line and column and what was
 * wrong, TSEG_NOMEM on allocation failure (nothing returned on failure).
 */
tseg_status tseg_json_parse(const char *name, const char *data, size_t size, tseg_json **out,
                            tseg_error *err);
void tseg_json_free(tseg_json *value);

/* The member key of an object (the first one when repeated), or NULL (also for a non-object). */
const tseg_json *tseg_json_get(const tseg_json *object, const char *key);

/* ---------------------------------------------------------------- writing helpers */

/* Write data [size] as standard base64 (RFC 4648, with padding) to out. */
void tseg_view_base64(FILE *out, const void *data, size_t size);

/* Write text for HTML content or an attribute value (& < > " ' escaped). */
void tseg_view_html_text(FILE *out, const char *text);

/* Write text as a JSON string literal, with '<' escaped so it is safe inside <script>. */
void tseg_view_json_string(FILE *out, const char *text);

#endif /* TSEG_VIEW_H */
