/*
 * report.c - the benchmark report page: charts and tables of the JSON results of `transeg
 * bench segment|label|retrieval`, `transeg eval --benchmark` and `transeg analyze`.
 *
 * Result files ({"overall": {metric: value}, "categories": {name: {metric: value, "models":
 * n}}, optional "algorithm" and "per_model": [{name, category, ...}]}) are grouped by their
 * metric names, so a `bench segment` run and `eval --benchmark` runs of the human, none and
 * every segmentations are drawn together. Per group and metric: the ranking of the overall
 * values (Chen et al. 2009, Fig. 5) and the per-category bars (Fig. 7), then a sortable
 * table of the overall values and, for per-model runs, of the models. Analysis files
 * ({"command": "analyze", "algorithm", "properties": [{"key", "title", "x_label",
 * "bin_edges", "overall", "categories"}]}) give one histogram per property with the
 * algorithms overlaid (Sec. 4.4, Fig. 8-11), overall and per category.
 *
 * References: Chen, Golovinskiy, Funkhouser 2009, "A Benchmark for 3D Mesh Segmentation",
 * Sec. 4 (Fig. 5, 7, 8-11).
 */
#include "view_int.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

extern const char tseg_view_js_report[];

#define MAX_DOCS 64
#define MAX_METRICS 32
#define MAX_GROUPS 16
#define MAX_CATEGORIES 256

typedef struct doc {
    const char *path;
    char label[128]; /* the algorithm, unique within the report */
    tseg_json *root;
    int is_analysis;
    int group; /* result group, or -1 */
} doc;

typedef struct group {
    const char *metrics[MAX_METRICS]; /* borrowed from the first doc's "overall" keys */
    int32_t n_metrics;
    int32_t docs[MAX_DOCS];
    int32_t n_docs;
} group;

typedef struct report {
    FILE *out;
    const char *svg_dir;
    const char *views_dir;
    doc docs[MAX_DOCS];
    int32_t n_docs;
    group groups[MAX_GROUPS];
    int32_t n_groups;
    int32_t n_charts;
    tseg_error *err;
} report;

static const char *const lower_better[] = {"cd",  "hd",  "rm",   "rf",  "ri",
                                           "gce", "lce", "gcea", "lcea"};

static int is_lower_better(const char *metric)
{
    for (size_t i = 0; i < sizeof lower_better / sizeof lower_better[0]; i++)
        if (!strcmp(metric, lower_better[i])) return 1;
    return strstr(metric, "seconds") != NULL;
}

static double number_of(const tseg_json *v)
{
    return v && v->type == TSEG_JSON_NUMBER ? v->number : NAN;
}

static const char *string_of(const tseg_json *v)
{
    return v && v->type == TSEG_JSON_STRING ? v->string : NULL;
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* ---------------------------------------------------------------- loading */

static tseg_status load_doc(report *rp, const char *path)
{
    if (rp->n_docs == MAX_DOCS)
        return tseg_error_set(rp->err, TSEG_INVAL, "%s: more than %d result files", path, MAX_DOCS);
    unsigned char *data = NULL;
    size_t size = 0;
    tseg_status rc = tseg_file_read(path, 0, &data, &size, rp->err);
    if (rc != TSEG_OK) return rc;
    doc *d = &rp->docs[rp->n_docs];
    memset(d, 0, sizeof *d);
    d->path = path;
    d->group = -1;
    rc = tseg_json_parse(path, (const char *)data, size, &d->root, rp->err);
    tseg_free(data);
    if (rc != TSEG_OK) return rc;
    rp->n_docs++;
    const char *command = string_of(tseg_json_get(d->root, "command"));
    const tseg_json *overall = tseg_json_get(d->root, "overall");
    if (command && !strcmp(command, "analyze")) {
        const tseg_json *props = tseg_json_get(d->root, "properties");
        if (!props || props->type != TSEG_JSON_ARRAY)
            return tseg_error_set(rp->err, TSEG_FORMAT,
                                  "%s: an analysis without a "
                                  "\"properties\" array",
                                  path);
        d->is_analysis = 1;
    } else if (!overall || overall->type != TSEG_JSON_OBJECT || overall->n == 0) {
        return tseg_error_set(rp->err, TSEG_FORMAT,
                              "%s: not the JSON of transeg bench, eval --benchmark or analyze "
                              "(no \"overall\" object of metrics, no \"command\": \"analyze\")",
                              path);
    }
    /* The label: the algorithm, else the file name; made unique among the results (or the
       analyses) with the file name. */
    const char *algorithm = string_of(tseg_json_get(d->root, "algorithm"));
    if (!algorithm && tseg_json_get(d->root, "database")) algorithm = "retrieval";
    snprintf(d->label, sizeof d->label, "%s", algorithm ? algorithm : base_name(path));
    for (int32_t i = 0; i < rp->n_docs - 1; i++)
        if (rp->docs[i].is_analysis == d->is_analysis && !strcmp(rp->docs[i].label, d->label)) {
            snprintf(d->label, sizeof d->label, "%s (%s)", algorithm ? algorithm : "?",
                     base_name(path));
            break;
        }
    return TSEG_OK;
}

/* Put every result doc into the group of its metric names (in the order of "overall"). */
static tseg_status group_docs(report *rp)
{
    for (int32_t i = 0; i < rp->n_docs; i++) {
        doc *d = &rp->docs[i];
        if (d->is_analysis) continue;
        const tseg_json *overall = tseg_json_get(d->root, "overall");
        int32_t g = 0;
        for (; g < rp->n_groups; g++) {
            group *gr = &rp->groups[g];
            int same = gr->n_metrics == (overall->n < MAX_METRICS ? overall->n : MAX_METRICS);
            for (int32_t k = 0; same && k < gr->n_metrics; k++)
                same = !strcmp(gr->metrics[k], overall->keys[k]);
            if (same) break;
        }
        if (g == rp->n_groups) {
            if (rp->n_groups == MAX_GROUPS)
                return tseg_error_set(rp->err, TSEG_INVAL, "%s: more than %d kinds of results",
                                      d->path, MAX_GROUPS);
            group *gr = &rp->groups[rp->n_groups++];
            memset(gr, 0, sizeof *gr);
            for (int32_t k = 0; k < overall->n && k < MAX_METRICS; k++)
                gr->metrics[gr->n_metrics++] = overall->keys[k];
        }
        group *gr = &rp->groups[g];
        gr->docs[gr->n_docs++] = i;
        d->group = g;
    }
    return TSEG_OK;
}

/* ---------------------------------------------------------------- charts */

static void slug(char *dst, size_t cap, const char *a, const char *b, const char *c)
{
    size_t n = 0;
    const char *parts[3] = {a, b, c};
    for (int p = 0; p < 3; p++) {
        if (!parts[p]) continue;
        if (n && n + 1 < cap) dst[n++] = '-';
        for (const char *s = parts[p]; *s && n + 1 < cap; s++) {
            char ch = *s;
            int ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                     (ch >= '0' && ch <= '9') || ch == '_';
            dst[n++] = ok ? ch : '_';
        }
    }
    dst[n] = 0;
}

/* Start a chart: a memory stream its SVG is written into (finish_chart places it). */
static FILE *begin_chart(char **buf, size_t *size)
{
    *buf = NULL;
    *size = 0;
    return open_memstream(buf, size);
}

/* Inline the chart in the page (inside a figure named id) and save it as svg_dir/<id>.svg. */
static tseg_status finish_chart(report *rp, FILE *mem, char **bufp, const char *id)
{
    if (!mem) return tseg_error_set(rp->err, TSEG_NOMEM, "out of memory (chart %s)", id);
    int closed = fclose(mem); /* sets *bufp */
    char *buf = *bufp;
    if (closed != 0 || !buf) {
        free(buf);
        return tseg_error_set(rp->err, TSEG_NOMEM, "out of memory (chart %s)", id);
    }
    fprintf(rp->out, "<figure class=\"chart-fig\" id=\"%s\">\n%s</figure>\n", id, buf);
    rp->n_charts++;
    tseg_status rc = TSEG_OK;
    if (rp->svg_dir) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s.svg", rp->svg_dir, id);
        FILE *f = fopen(path, "w");
        if (!f) {
            rc = tseg_error_set(rp->err, TSEG_IO, "%s: cannot write: %s", path, strerror(errno));
        } else {
            /* A standalone SVG file names its namespace; the inline copy needs none. */
            fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\"",
                  f);
            fputs(buf + 4, f);
            if (fclose(f) != 0)
                rc =
                    tseg_error_set(rp->err, TSEG_IO, "%s: write failed: %s", path, strerror(errno));
        }
    }
    free(buf);
    return rc;
}

/* The categories of a group's docs, in order of first appearance. */
static int32_t group_categories(const report *rp, const group *gr, const char **names)
{
    int32_t n = 0;
    for (int32_t i = 0; i < gr->n_docs; i++) {
        const tseg_json *cats = tseg_json_get(rp->docs[gr->docs[i]].root, "categories");
        if (!cats || cats->type != TSEG_JSON_OBJECT) continue;
        for (int32_t c = 0; c < cats->n; c++) {
            int32_t j = 0;
            while (j < n && strcmp(names[j], cats->keys[c]))
                j++;
            if (j == n && n < MAX_CATEGORIES) names[n++] = cats->keys[c];
        }
    }
    return n;
}

static const char *group_kind(const group *gr)
{
    for (int32_t k = 0; k < gr->n_metrics; k++) {
        if (!strcmp(gr->metrics[k], "ri")) return "segmentation";
        if (!strcmp(gr->metrics[k], "accuracy")) return "labeling";
        if (!strcmp(gr->metrics[k], "nn")) return "retrieval";
    }
    return "results";
}

static tseg_status metric_charts(report *rp, const group *gr, int32_t g, int32_t k,
                                 const char **categories, int32_t n_categories)
{
    const char *metric = gr->metrics[k], *names[MAX_DOCS];
    double overall[MAX_DOCS];
    for (int32_t i = 0; i < gr->n_docs; i++) {
        const doc *d = &rp->docs[gr->docs[i]];
        names[i] = d->label;
        overall[i] = number_of(tseg_json_get(tseg_json_get(d->root, "overall"), metric));
    }
    char id[256], title[256], gname[32];
    int shared_kind = 0;
    for (int32_t h = 0; h < rp->n_groups; h++)
        shared_kind |= h != g && !strcmp(group_kind(&rp->groups[h]), group_kind(gr));
    if (shared_kind)
        snprintf(gname, sizeof gname, "%s%d", group_kind(gr), (int)g + 1);
    else
        snprintf(gname, sizeof gname, "%s", group_kind(gr));
    char *buf;
    size_t size;
    FILE *mem = begin_chart(&buf, &size);
    if (mem) {
        snprintf(title, sizeof title, "%s: overall (mean over categories)", metric);
        view_svg_ranking(mem, title, metric, names, gr->n_docs, overall, is_lower_better(metric));
    }
    slug(id, sizeof id, gname, metric, "ranking");
    tseg_status rc = finish_chart(rp, mem, &buf, id);
    if (rc != TSEG_OK || n_categories == 0) return rc;
    double *values = tseg_malloc_array((size_t)gr->n_docs * (size_t)n_categories, sizeof *values);
    if (!values) return tseg_error_set(rp->err, TSEG_NOMEM, "out of memory");
    for (int32_t i = 0; i < gr->n_docs; i++) {
        const tseg_json *cats = tseg_json_get(rp->docs[gr->docs[i]].root, "categories");
        for (int32_t c = 0; c < n_categories; c++)
            values[(size_t)i * (size_t)n_categories + (size_t)c] =
                number_of(tseg_json_get(tseg_json_get(cats, categories[c]), metric));
    }
    mem = begin_chart(&buf, &size);
    if (mem) {
        snprintf(title, sizeof title, "%s per category", metric);
        view_svg_grouped_bars(mem, title, metric, categories, n_categories, names, gr->n_docs,
                              values);
    }
    tseg_free(values);
    slug(id, sizeof id, gname, metric, "categories");
    return finish_chart(rp, mem, &buf, id);
}

/* ---------------------------------------------------------------- tables */

static void cell_number(FILE *out, double v)
{
    if (isfinite(v))
        fprintf(out, "<td data-v=\"%.10g\">%.4g</td>", v, v);
    else
        fputs("<td data-v=\"\">-</td>", out);
}

static void overall_table(report *rp, const group *gr)
{
    FILE *out = rp->out;
    fputs("<table class=\"sortable\"><thead><tr><th>algorithm</th><th>models</th>", out);
    for (int32_t k = 0; k < gr->n_metrics; k++) {
        fputs("<th>", out);
        tseg_view_html_text(out, gr->metrics[k]);
        fputs("</th>", out);
    }
    fputs("</tr></thead><tbody>\n", out);
    for (int32_t i = 0; i < gr->n_docs; i++) {
        const doc *d = &rp->docs[gr->docs[i]];
        fputs("<tr><td>", out);
        tseg_view_html_text(out, d->label);
        fputs("</td>", out);
        double models = number_of(tseg_json_get(d->root, "models"));
        if (!isfinite(models)) models = number_of(tseg_json_get(d->root, "queries"));
        cell_number(out, models);
        const tseg_json *overall = tseg_json_get(d->root, "overall");
        for (int32_t k = 0; k < gr->n_metrics; k++)
            cell_number(out, number_of(tseg_json_get(overall, gr->metrics[k])));
        fputs("</tr>\n", out);
    }
    fputs("</tbody></table>\n", out);
}

static void per_model_table(report *rp, const doc *d, const tseg_json *rows)
{
    FILE *out = rp->out;
    const tseg_json *first = NULL;
    for (int32_t r = 0; r < rows->n && !first; r++)
        if (rows->items[r].type == TSEG_JSON_OBJECT) first = &rows->items[r];
    if (!first) return;
    fputs("<details open><summary>", out);
    tseg_view_html_text(out, d->label);
    fprintf(out,
            ": %d models</summary>\n<table class=\"sortable\"><thead><tr>"
            "<th>model</th><th>category</th>",
            (int)rows->n);
    const char *columns[MAX_METRICS];
    int32_t n_columns = 0;
    for (int32_t k = 0; k < first->n && n_columns < MAX_METRICS; k++)
        if (first->items[k].type == TSEG_JSON_NUMBER) columns[n_columns++] = first->keys[k];
    for (int32_t k = 0; k < n_columns; k++) {
        fputs("<th>", out);
        tseg_view_html_text(out, columns[k]);
        fputs("</th>", out);
    }
    fputs("<th>error</th></tr></thead><tbody>\n", out);
    for (int32_t r = 0; r < rows->n; r++) {
        const tseg_json *row = &rows->items[r];
        const char *name = string_of(tseg_json_get(row, "name"));
        const char *category = string_of(tseg_json_get(row, "category"));
        fputs("<tr><td>", out);
        char view[4096];
        view[0] = 0;
        if (name && rp->views_dir) {
            snprintf(view, sizeof view, "%s/%s.html", rp->views_dir, name);
            if (access(view, R_OK) != 0) view[0] = 0;
        }
        if (view[0]) {
            fputs("<a href=\"", out);
            tseg_view_html_text(out, view);
            fputs("\">", out);
        }
        tseg_view_html_text(out, name ? name : "?");
        if (view[0]) fputs("</a>", out);
        fputs("</td><td>", out);
        tseg_view_html_text(out, category ? category : "");
        fputs("</td>", out);
        for (int32_t k = 0; k < n_columns; k++)
            cell_number(out, number_of(tseg_json_get(row, columns[k])));
        fputs("<td>", out);
        tseg_view_html_text(out, string_of(tseg_json_get(row, "error")));
        fputs("</td></tr>\n", out);
    }
    fputs("</tbody></table></details>\n", out);
}

static tseg_status write_group(report *rp, int32_t g)
{
    const group *gr = &rp->groups[g];
    const char *categories[MAX_CATEGORIES];
    int32_t n_categories = group_categories(rp, gr, categories);
    FILE *out = rp->out;
    fprintf(out, "<section><h2>%c%s: ", group_kind(gr)[0] - 32, group_kind(gr) + 1);
    for (int32_t i = 0; i < gr->n_docs; i++) {
        if (i) fputs(", ", out);
        tseg_view_html_text(out, rp->docs[gr->docs[i]].label);
    }
    fputs("</h2>\n<p class=\"files\">from ", out);
    for (int32_t i = 0; i < gr->n_docs; i++) {
        if (i) fputs(", ", out);
        tseg_view_html_text(out, rp->docs[gr->docs[i]].path);
    }
    fputs("</p>\n<h3>Overall</h3>\n", out);
    overall_table(rp, gr);
    fputs("<div class=\"charts\">\n", out);
    for (int32_t k = 0; k < gr->n_metrics; k++) {
        tseg_status rc = metric_charts(rp, gr, g, k, categories, n_categories);
        if (rc != TSEG_OK) return rc;
    }
    fputs("</div>\n", out);
    int header = 0;
    for (int32_t i = 0; i < gr->n_docs; i++) {
        const doc *d = &rp->docs[gr->docs[i]];
        const tseg_json *rows = tseg_json_get(d->root, "per_model");
        if (!rows || rows->type != TSEG_JSON_ARRAY || rows->n == 0) continue;
        if (!header) fputs("<h3>Models</h3>\n", out);
        header = 1;
        per_model_table(rp, d, rows);
    }
    fputs("</section>\n", out);
    return TSEG_OK;
}

/* ---------------------------------------------------------------- analysis */

/* The fractions of one histogram ([n_bins] numbers) into dst, NaN when absent or mis-sized. */
static void read_fractions(const tseg_json *array, int32_t n_bins, double *dst)
{
    int ok = array && array->type == TSEG_JSON_ARRAY && array->n == n_bins;
    for (int32_t b = 0; b < n_bins; b++)
        dst[b] = ok ? number_of(&array->items[b]) : NAN;
}

static const tseg_json *find_property(const tseg_json *root, const char *key)
{
    const tseg_json *props = tseg_json_get(root, "properties");
    for (int32_t p = 0; props && p < props->n; p++)
        if (string_of(tseg_json_get(&props->items[p], "key")) &&
            !strcmp(string_of(tseg_json_get(&props->items[p], "key")), key))
            return &props->items[p];
    return NULL;
}

/* One histogram of property `key` over the analysis docs [n]: overall (category NULL). */
static tseg_status property_chart(report *rp, const int32_t *docs, int32_t n, const char *key,
                                  const tseg_json *model, const char *category)
{
    const tseg_json *edges_json = tseg_json_get(model, "bin_edges");
    if (!edges_json || edges_json->type != TSEG_JSON_ARRAY || edges_json->n < 2)
        return tseg_error_set(rp->err, TSEG_FORMAT, "property \"%s\": no \"bin_edges\" array", key);
    int32_t n_bins = edges_json->n - 1;
    double *edges = tseg_malloc_array((size_t)n_bins + 1, sizeof *edges);
    double *fractions = tseg_malloc_array((size_t)n * (size_t)n_bins, sizeof *fractions);
    const char *names[MAX_DOCS];
    if (!edges || !fractions) {
        tseg_free(edges);
        tseg_free(fractions);
        return tseg_error_set(rp->err, TSEG_NOMEM, "out of memory");
    }
    for (int32_t b = 0; b <= n_bins; b++)
        edges[b] = number_of(&edges_json->items[b]);
    for (int32_t i = 0; i < n; i++) {
        const doc *d = &rp->docs[docs[i]];
        const tseg_json *prop = find_property(d->root, key);
        names[i] = d->label;
        const tseg_json *h = category ? tseg_json_get(tseg_json_get(prop, "categories"), category)
                                      : tseg_json_get(prop, "overall");
        read_fractions(h, n_bins, fractions + (size_t)i * (size_t)n_bins);
    }
    const char *title = string_of(tseg_json_get(model, "title"));
    const char *x_label = string_of(tseg_json_get(model, "x_label"));
    char heading[256], id[256];
    snprintf(heading, sizeof heading, "%s%s%s", title ? title : key, category ? ": " : "",
             category ? category : "");
    char *buf;
    size_t size;
    FILE *mem = begin_chart(&buf, &size);
    if (mem)
        view_svg_histograms(mem, heading, x_label ? x_label : key, edges, n_bins, names, n,
                            fractions);
    tseg_free(edges);
    tseg_free(fractions);
    slug(id, sizeof id, "analysis", key, category);
    return finish_chart(rp, mem, &buf, id);
}

static tseg_status write_analysis(report *rp)
{
    int32_t docs[MAX_DOCS], n = 0;
    for (int32_t i = 0; i < rp->n_docs; i++)
        if (rp->docs[i].is_analysis) docs[n++] = i;
    if (!n) return TSEG_OK;
    FILE *out = rp->out;
    fputs("<section><h2>Segmentation properties: ", out);
    for (int32_t i = 0; i < n; i++) {
        if (i) fputs(", ", out);
        tseg_view_html_text(out, rp->docs[docs[i]].label);
    }
    fputs("</h2>\n", out);
    /* Properties in the order of the first file that has them. */
    for (int32_t i = 0; i < n; i++) {
        const tseg_json *props = tseg_json_get(rp->docs[docs[i]].root, "properties");
        for (int32_t p = 0; p < props->n; p++) {
            const tseg_json *prop = &props->items[p];
            const char *key = string_of(tseg_json_get(prop, "key"));
            if (!key)
                return tseg_error_set(rp->err, TSEG_FORMAT, "%s: property %d has no \"key\"",
                                      rp->docs[docs[i]].path, (int)p);
            int seen = 0;
            for (int32_t j = 0; j < i && !seen; j++)
                seen = find_property(rp->docs[docs[j]].root, key) != NULL;
            if (seen) continue;
            fputs("<div class=\"charts\">\n", out);
            tseg_status rc = property_chart(rp, docs, n, key, prop, NULL);
            fputs("</div>\n", out);
            if (rc != TSEG_OK) return rc;
            const tseg_json *cats = tseg_json_get(prop, "categories");
            if (!cats || cats->type != TSEG_JSON_OBJECT || cats->n == 0) continue;
            fputs("<details><summary>per category</summary><div class=\"charts\">\n", out);
            for (int32_t c = 0; c < cats->n && rc == TSEG_OK; c++)
                rc = property_chart(rp, docs, n, key, prop, cats->keys[c]);
            fputs("</div></details>\n", out);
            if (rc != TSEG_OK) return rc;
        }
    }
    fputs("</section>\n", out);
    return TSEG_OK;
}

/* ---------------------------------------------------------------- page */

static void write_head(FILE *out, const char *title)
{
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>", out);
    tseg_view_html_text(out, title);
    fputs("</title>\n<style>\n"
          "body{font:14px/1.4 system-ui,sans-serif;margin:16px;color:#222;background:#fafafa}\n"
          "h1{font-size:20px}h2{font-size:17px;margin-top:28px}h3{font-size:15px}\n"
          ".files{color:#777;font-size:12px;word-break:break-all}\n"
          ".charts{display:flex;flex-wrap:wrap;gap:10px;align-items:flex-start}\n"
          ".chart-fig{margin:0;border:1px solid #ddd;background:#fff}\n"
          "table{border-collapse:collapse;background:#fff;font-size:13px;margin:6px 0}\n"
          "th,td{border:1px solid #ddd;padding:2px 7px;text-align:right}\n"
          "td:first-child,th:first-child{text-align:left}\n"
          "th{background:#f0f0f0;cursor:pointer;user-select:none}\n"
          "th.asc::after{content:' \\25B2'}th.desc::after{content:' \\25BC'}\n"
          "#status{color:#888;font-size:12px;margin-top:16px}\n"
          "</style>\n</head>\n<body>\n<h1>",
          out);
    tseg_view_html_text(out, title);
    fputs("</h1>\n", out);
}

tseg_status tseg_view_write_report(const char *out_path, const char *title,
                                   const char *const *paths, int32_t n_paths, const char *views_dir,
                                   const char *svg_dir, int32_t *out_n_charts, tseg_error *err)
{
    if (out_n_charts) *out_n_charts = 0;
    if (n_paths < 1) return tseg_error_set(err, TSEG_INVAL, "no result files");
    report *rp = tseg_calloc(1, sizeof *rp);
    if (!rp) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    rp->svg_dir = svg_dir;
    rp->views_dir = views_dir;
    rp->err = err;
    tseg_status rc = TSEG_OK;
    for (int32_t i = 0; i < n_paths && rc == TSEG_OK; i++)
        rc = load_doc(rp, paths[i]);
    if (rc == TSEG_OK) rc = group_docs(rp);
    if (rc != TSEG_OK) goto done;
    rp->out = fopen(out_path, "w");
    if (!rp->out) {
        rc = tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", out_path, strerror(errno));
        goto done;
    }
    write_head(rp->out, title ? title : "transeg report");
    for (int32_t g = 0; g < rp->n_groups && rc == TSEG_OK; g++)
        rc = write_group(rp, g);
    if (rc == TSEG_OK) rc = write_analysis(rp);
    if (rc != TSEG_OK) goto done;
    fprintf(rp->out,
            "<div id=\"status\" data-status=\"loading\" data-charts=\"%d\">%d charts</div>\n"
            "<script>\n%s</script>\n</body>\n</html>\n",
            (int)rp->n_charts, (int)rp->n_charts, tseg_view_js_report);
    FILE *closing = rp->out;
    rp->out = NULL;
    if (fclose(closing) != 0)
        rc = tseg_error_set(err, TSEG_IO, "%s: write failed: %s", out_path, strerror(errno));
    if (out_n_charts) *out_n_charts = rp->n_charts;
done:
    if (rp->out) fclose(rp->out);
    for (int32_t i = 0; i < rp->n_docs; i++)
        tseg_json_free(rp->docs[i].root);
    tseg_free(rp);
    return rc;
}
