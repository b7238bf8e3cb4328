/*
 * cmd_analyze.c - `transeg analyze`: the benchmark's property analysis of a set of
 * segmentations (the humans', or an algorithm's) as histograms per category and overall.
 *
 *   transeg analyze --benchmark ARCHIVE_OR_DIR --algorithm DIR|human [-o OUT.json] [--json]
 *
 * The collection is read in one pass (tseg_layout_read); each model is queued to worker
 * threads, which parse the mesh and the segmentations and compute every segmentation's
 * properties (tseg_eval_properties_compute: segment count, normalized segment area,
 * convexity, normalized cut length, area fraction). The main thread pools the values per
 * category and over all models in delivery order, so the result does not depend on the
 * number of threads. Segment areas and cut lengths are normalized per mesh, by their means
 * over all of the model's segmentations (the paper's "for its mesh"). As in the paper's Fig. 6 every segmentation counts once: a model with
 * eleven human segmentations adds eleven segment counts and all their segments.
 *
 * References: Chen et al. 2009, Sec. 4.4-4.5 and Fig. 6.
 */
#include "cli_int.h"
#include "model_pool.h"
#include "tseg_eval.h"
#include "tseg_mesh.h"
#include "tseg_source.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg analyze --benchmark ARCHIVE_OR_DIR --algorithm DIR|human\n"
            "                       [-o OUT.json] [--json] [--threads N] [--layout KIND] [-q|-v]\n"
            "\n"
            "The benchmark's analysis of segmentation properties (Chen et al. 2009, Sec. 4.4,\n"
            "Fig. 6): histograms, per category and over all models, of\n"
            "  segments_per_model  segments in each segmentation\n"
            "  segment_area        a segment's area / the mean segment area of its mesh (over\n"
            "                      all the model's segmentations analyzed)\n"
            "  convexity           area-weighted mean distance of a segment's surface to its\n"
            "                      convex hull / the mesh's average radius (0 = convex)\n"
            "  cut_length          the length of the cut between two adjacent segments / the\n"
            "                      mean cut length of its mesh (over all its segmentations)\n"
            "  area_fraction       a segment's area / the mesh's area\n"
            "with their mean, median and standard deviation.\n"
            "\n"
            "--algorithm human analyzes the collection's own (human) segmentations; DIR reads\n"
            "DIR/<id>.seg, or every DIR/<id>/<id>_<k>.seg when there is no DIR/<id>.seg (the\n"
            "layout of `transeg bench segment -o DIR` and of the benchmark's own folders). A\n"
            "model without a segmentation in DIR is reported and left out (exit status 3).\n"
            "\n"
            "options:\n"
            "  -o FILE        write the JSON to FILE (a table of the means goes to stdout)\n"
            "  --json         the JSON on stdout instead of the table\n"
            "  --threads N    worker threads (default 2)\n"
            "  --layout KIND  auto (default), psb, labeled or manifest\n"
            "  -q, -v         less / more on stderr\n");
}

/* ---------------------------------------------------------------- the properties */

enum { P_SEGMENTS, P_AREA, P_CONVEXITY, P_CUT, P_FRACTION, N_PROPS };

typedef struct property_spec {
    const char *key, *title, *x_label;
    double lo, hi; /* bin range; values outside count in the end bins */
    int32_t n_bins;
} property_spec;

/* Ranges cover the bulk of the benchmark's human values (the end bins hold the rest);
   segment counts get one bin per integer. */
static const property_spec props[N_PROPS] = {
    {"segments_per_model", "Segments per model", "segments", 0.5, 30.5, 30},
    {"segment_area", "Normalized segment area", "segment area / mean segment area", 0.0, 4.0,
     40},
    {"convexity", "Segment convexity", "mean distance to convex hull / average radius", 0.0,
     0.08, 40},
    {"cut_length", "Normalized cut length", "cut length / mean cut length", 0.0, 3.0, 30},
    {"area_fraction", "Segment area fraction", "segment area / mesh area", 0.0, 1.0, 40},
};

/* ---------------------------------------------------------------- per-model results */

typedef struct model_result {
    char *name, *category;
    int32_t n_segmentations;
    int32_t n_hull_failures;
    int ok;
    char *message; /* failure, NULL when ok */
    tseg_vec values[N_PROPS]; /* doubles */
} model_result;

static void model_result_free(model_result *r)
{
    tseg_free(r->name);
    tseg_free(r->category);
    tseg_free(r->message);
    for (int k = 0; k < N_PROPS; k++)
        tseg_vec_free(&r->values[k]);
}

static char *dup_string(const char *s)
{
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = tseg_malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

static tseg_status add_properties(model_result *r, const tseg_eval_properties *p)
{
    double n = p->n_segments;
    tseg_status rc = tseg_vec_push(&r->values[P_SEGMENTS], &n);
    /* areas and cut lengths raw (area fractions, mesh units) until the model is complete:
       normalize_per_mesh divides them by the means over all its segmentations */
    if (rc == TSEG_OK)
        rc = tseg_vec_append(&r->values[P_AREA], p->area_fraction, (size_t)p->n_segments);
    if (rc == TSEG_OK)
        rc = tseg_vec_append(&r->values[P_CONVEXITY], p->convexity, (size_t)p->n_segments);
    if (rc == TSEG_OK && p->n_cuts > 0)
        rc = tseg_vec_append(&r->values[P_CUT], p->cut_length_raw, (size_t)p->n_cuts);
    if (rc == TSEG_OK)
        rc = tseg_vec_append(&r->values[P_FRACTION], p->area_fraction, (size_t)p->n_segments);
    r->n_hull_failures += p->n_hull_failures;
    r->n_segmentations++;
    return rc;
}

/*
 * The paper's normalizations are per mesh (Sec. 4.4: "normalized by the average segment area
 * for its mesh", "by the average of all cuts for its mesh"): divide the model's segment areas
 * and cut lengths by their means over all of its segmentations (for a single segmentation
 * these are its own means).
 */
static void normalize_per_mesh(model_result *r)
{
    static const int which[2] = {P_AREA, P_CUT};
    for (int w = 0; w < 2; w++) {
        double *v = r->values[which[w]].data, sum = 0;
        size_t n = r->values[which[w]].size, m = 0;
        for (size_t i = 0; i < n; i++)
            if (!isnan(v[i])) {
                sum += v[i];
                m++;
            }
        double mean = m ? sum / (double)m : NAN;
        for (size_t i = 0; i < n; i++)
            v[i] = mean > 0 ? v[i] / mean : NAN;
    }
}

/* ---------------------------------------------------------------- reading segmentations */

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

/* The k of every DIR/<name>/<name>_<k>.seg, ascending, in *out_ks (tseg_free). */
static tseg_status list_numbered(const char *dir, const char *name, long **out_ks,
                                 int32_t *out_n, tseg_error *err)
{
    *out_ks = NULL;
    *out_n = 0;
    DIR *d = opendir(dir);
    if (!d) return TSEG_NOTFOUND;
    tseg_vec ks;
    tseg_vec_init(&ks, sizeof(long));
    size_t len = strlen(name);
    tseg_status rc = TSEG_OK;
    for (struct dirent *e = readdir(d); e && rc == TSEG_OK; e = readdir(d)) {
        const char *s = e->d_name;
        if (strncmp(s, name, len) != 0 || s[len] != '_') continue;
        char *end = NULL;
        errno = 0;
        long k = strtol(s + len + 1, &end, 10);
        if (errno || end == s + len + 1 || strcmp(end, ".seg") != 0) continue;
        rc = tseg_vec_push(&ks, &k);
    }
    closedir(d);
    if (rc != TSEG_OK) {
        tseg_vec_free(&ks);
        return tseg_error_set(err, rc, "out of memory");
    }
    qsort(ks.data, ks.size, sizeof(long), cmp_long);
    *out_n = (int32_t)ks.size;
    *out_ks = tseg_vec_release(&ks);
    return TSEG_OK;
}

/* ---------------------------------------------------------------- one model */

typedef struct analysis {
    const char *algo_dir; /* NULL = the humans */
    tseg_eval_properties_params params;
} analysis;

static tseg_status analyze_ids(model_result *r, const tseg_eval_mesh *em, const tseg_mesh *mesh,
                               const int32_t *ids, const tseg_eval_properties_params *params,
                               tseg_error *err)
{
    tseg_eval_properties p;
    tseg_status rc = tseg_eval_properties_compute(em, mesh, ids, params, &p, err);
    if (rc == TSEG_OK) rc = add_properties(r, &p);
    if (rc == TSEG_NOMEM) tseg_error_set(err, rc, "out of memory");
    tseg_eval_properties_free(&p);
    return rc;
}

/* The algorithm's segmentations of the model from DIR (see usage). */
static tseg_status analyze_dir(const analysis *an, const tseg_model *model, model_result *r,
                               const tseg_eval_mesh *em, const tseg_mesh *mesh, tseg_error *err)
{
    size_t len = strlen(an->algo_dir) + 2 * strlen(model->name) + 48;
    char *path = tseg_malloc(len);
    long *ks = NULL;
    int32_t n_ks = 0, *ids = NULL;
    if (!path) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    snprintf(path, len, "%s/%s.seg", an->algo_dir, model->name);
    tseg_status rc = model_pool_read_seg_file(path, mesh->n_faces, &ids, err);
    if (rc == TSEG_OK) {
        rc = analyze_ids(r, em, mesh, ids, &an->params, err);
        goto done;
    }
    if (rc != TSEG_NOTFOUND) goto done;
    snprintf(path, len, "%s/%s", an->algo_dir, model->name);
    rc = list_numbered(path, model->name, &ks, &n_ks, err);
    if (rc == TSEG_NOTFOUND || (rc == TSEG_OK && n_ks == 0)) {
        rc = tseg_error_set(err, TSEG_NOTFOUND, "no %s/%s.seg and no %s/%s/%s_<k>.seg",
                            an->algo_dir, model->name, an->algo_dir, model->name, model->name);
        goto done;
    }
    for (int32_t i = 0; i < n_ks && rc == TSEG_OK; i++) {
        snprintf(path, len, "%s/%s/%s_%ld.seg", an->algo_dir, model->name, model->name, ks[i]);
        tseg_free(ids);
        ids = NULL;
        rc = model_pool_read_seg_file(path, mesh->n_faces, &ids, err);
        if (rc == TSEG_OK) rc = analyze_ids(r, em, mesh, ids, &an->params, err);
    }
done:
    tseg_free(ids);
    tseg_free(ks);
    tseg_free(path);
    return rc;
}

static tseg_status analyze_model(const analysis *an, const tseg_model *model, model_result *r,
                                 tseg_error *err)
{
    tseg_mesh mesh = {0};
    tseg_eval_mesh *em = NULL;
    int32_t *ids = NULL;
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    tseg_status rc = tseg_mesh_load_memory(model->mesh.name, model->mesh.data, model->mesh.size,
                                           &lp, &mesh, err);
    if (rc == TSEG_OK) rc = tseg_eval_mesh_create(&mesh, &em, err);
    if (rc != TSEG_OK) goto done;
    if (an->algo_dir) {
        rc = analyze_dir(an, model, r, em, &mesh, err);
        goto done;
    }
    if (model->n_segs == 0) {
        rc = tseg_error_set(err, TSEG_NOTFOUND, "no human segmentation");
        goto done;
    }
    for (int32_t i = 0; i < model->n_segs && rc == TSEG_OK; i++) {
        int32_t n = 0;
        tseg_free(ids);
        ids = NULL;
        rc = tseg_seg_parse(model->segs[i].name, (const char *)model->segs[i].data,
                            model->segs[i].size, mesh.n_faces, &ids, &n, err);
        if (rc == TSEG_OK) rc = analyze_ids(r, em, &mesh, ids, &an->params, err);
    }
done:
    tseg_free(ids);
    tseg_eval_mesh_destroy(em);
    tseg_mesh_free(&mesh);
    return rc;
}

/* ---------------------------------------------------------------- the worker pool */

typedef struct pool {
    analysis an;
    pthread_mutex_t lock;
    tseg_vec results; /* model_result by seq; grown and written under lock */
    int out_of_memory;
    model_pool *models;
} pool;

/* The pool's model function (worker thread): analyze the model into its result seq. */
static void analyze_one(void *user, tseg_model *model, int32_t seq)
{
    pool *pl = user;
    pthread_mutex_lock(&pl->lock);
    model_result r = TSEG_VEC_AT(&pl->results, model_result, (size_t)seq);
    pthread_mutex_unlock(&pl->lock);

    tseg_error err;
    tseg_error_clear(&err);
    tseg_status rc = analyze_model(&pl->an, model, &r, &err);
    r.ok = rc == TSEG_OK;
    if (r.ok) normalize_per_mesh(&r);
    if (!r.ok) r.message = dup_string(err.msg[0] ? err.msg : tseg_status_str(rc));

    pthread_mutex_lock(&pl->lock);
    TSEG_VEC_AT(&pl->results, model_result, (size_t)seq) = r;
    pl->out_of_memory |= rc == TSEG_NOMEM || (!r.ok && !r.message);
    pthread_mutex_unlock(&pl->lock);
}

/* Layout callback (main thread): record the model, queue it. */
static tseg_status on_model(void *user, tseg_model *model, tseg_error *err)
{
    pool *pl = user;
    model_result r;
    memset(&r, 0, sizeof r);
    for (int k = 0; k < N_PROPS; k++)
        tseg_vec_init(&r.values[k], sizeof(double));
    r.name = dup_string(model->name);
    r.category = dup_string(model->category ? model->category : "(uncategorized)");
    pthread_mutex_lock(&pl->lock);
    tseg_status rc = r.name && r.category ? tseg_vec_push(&pl->results, &r) : TSEG_NOMEM;
    int32_t seq = (int32_t)pl->results.size - 1;
    pthread_mutex_unlock(&pl->lock);
    if (rc != TSEG_OK) {
        model_result_free(&r);
        return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    }
    model_pool_push(pl->models, model, seq);
    return TSEG_OK;
}

/* ---------------------------------------------------------------- pooling and output */

/* Pooled values of one property for one group (a category, or everything). */
typedef struct prop_summary {
    int64_t n;
    double mean, median, sd;
    double *fractions; /* [n_bins] */
} prop_summary;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Summarize values [n] (NaN skipped; values is reordered). */
static tseg_status summarize(double *values, size_t n, const property_spec *ps,
                             const double *edges, prop_summary *out)
{
    out->fractions = tseg_malloc_array((size_t)ps->n_bins, sizeof(double));
    if (!out->fractions) return TSEG_NOMEM;
    out->n = tseg_eval_histogram((int64_t)n, values, ps->n_bins, edges, out->fractions);
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (!isnan(values[i])) values[m++] = values[i];
    qsort(values, m, sizeof *values, cmp_double);
    double sum = 0, sq = 0;
    for (size_t i = 0; i < m; i++)
        sum += values[i];
    out->mean = m ? sum / (double)m : NAN;
    for (size_t i = 0; i < m; i++)
        sq += (values[i] - out->mean) * (values[i] - out->mean);
    out->sd = m ? sqrt(sq / (double)m) : NAN;
    out->median = !m ? NAN : m % 2 ? values[m / 2] : 0.5 * (values[m / 2 - 1] + values[m / 2]);
    return TSEG_OK;
}

/* Order categories as the benchmark's README lists them; unknown ones after, by name. */
static int category_rank(const char *name)
{
    for (int i = 0; i < TSEG_PSB_N_CATEGORIES; i++)
        if (!strcmp(name, tseg_psb_category_name(i))) return i;
    return TSEG_PSB_N_CATEGORIES;
}

static int cmp_category(const void *a, const void *b)
{
    const char *x = *(const char *const *)a, *y = *(const char *const *)b;
    int rx = category_rank(x), ry = category_rank(y);
    if (rx != ry) return rx < ry ? -1 : 1;
    return strcmp(x, y);
}

typedef struct report {
    const char *algorithm, *source;
    int32_t n_categories;
    const char **categories; /* sorted */
    int32_t *cat_models, *cat_segmentations;
    prop_summary *sums; /* [N_PROPS * (n_categories + 1)], the last of each row = overall */
    double *edges; /* [N_PROPS][max bins + 1] */
    int32_t edge_stride;
    long n_models, n_failed, n_segmentations, n_hull_failures;
    double seconds;
} report;

static const double *edges_of(const report *rp, int k)
{
    return &rp->edges[(size_t)k * (size_t)rp->edge_stride];
}

static void json_summary_map(cli_json *json, const report *rp, int k, const char *key, int what)
{
    cli_json_begin_object(json, key);
    for (int32_t c = 0; c <= rp->n_categories; c++) {
        const prop_summary *s = &rp->sums[(size_t)k * (size_t)(rp->n_categories + 1) + (size_t)c];
        const char *name = c < rp->n_categories ? rp->categories[c] : "overall";
        double v = what == 0 ? s->mean : what == 1 ? s->median : what == 2 ? s->sd : (double)s->n;
        if (what == 3)
            cli_json_int(json, name, s->n);
        else
            cli_json_number(json, name, v);
    }
    cli_json_end_object(json);
}

static void write_json(FILE *out, const report *rp)
{
    cli_json json;
    cli_json_init(&json, out);
    cli_json_begin_object(&json, NULL);
    cli_json_string(&json, "command", "analyze");
    cli_json_string(&json, "algorithm", rp->algorithm);
    cli_json_string(&json, "source", rp->source);
    cli_json_int(&json, "models", rp->n_models);
    cli_json_int(&json, "failed", rp->n_failed);
    cli_json_int(&json, "segmentations", rp->n_segmentations);
    cli_json_int(&json, "hull_failures", rp->n_hull_failures);
    cli_json_number(&json, "seconds", rp->seconds);
    cli_json_begin_array(&json, "properties");
    for (int k = 0; k < N_PROPS; k++) {
        const property_spec *ps = &props[k];
        size_t row = (size_t)k * (size_t)(rp->n_categories + 1);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "key", ps->key);
        cli_json_string(&json, "title", ps->title);
        cli_json_string(&json, "x_label", ps->x_label);
        cli_json_begin_array(&json, "bin_edges");
        for (int32_t b = 0; b <= ps->n_bins; b++)
            cli_json_number(&json, NULL, edges_of(rp, k)[b]);
        cli_json_end_array(&json);
        cli_json_begin_array(&json, "overall");
        for (int32_t b = 0; b < ps->n_bins; b++)
            cli_json_number(&json, NULL, rp->sums[row + (size_t)rp->n_categories].fractions[b]);
        cli_json_end_array(&json);
        cli_json_begin_object(&json, "categories");
        for (int32_t c = 0; c < rp->n_categories; c++) {
            cli_json_begin_array(&json, rp->categories[c]);
            for (int32_t b = 0; b < ps->n_bins; b++)
                cli_json_number(&json, NULL, rp->sums[row + (size_t)c].fractions[b]);
            cli_json_end_array(&json);
        }
        cli_json_end_object(&json);
        json_summary_map(&json, rp, k, "mean", 0);
        json_summary_map(&json, rp, k, "median", 1);
        json_summary_map(&json, rp, k, "sd", 2);
        json_summary_map(&json, rp, k, "count", 3);
        cli_json_end_object(&json);
    }
    cli_json_end_array(&json);
    cli_json_end_object(&json);
    cli_json_finish(&json);
}

static void print_table(const report *rp)
{
    printf("%-16s %6s %6s %8s %8s %8s %8s %8s\n", "category", "models", "segs", "segments",
           "area", "convex", "convex", "cut");
    printf("%-16s %6s %6s %8s %8s %8s %8s %8s\n", "", "", "", "mean", "median", "mean",
           "median", "sd");
    for (int32_t c = 0; c <= rp->n_categories; c++) {
        size_t n1 = (size_t)(rp->n_categories + 1);
        const prop_summary *seg = &rp->sums[P_SEGMENTS * n1 + (size_t)c];
        const prop_summary *area = &rp->sums[P_AREA * n1 + (size_t)c];
        const prop_summary *cv = &rp->sums[P_CONVEXITY * n1 + (size_t)c];
        const prop_summary *cut = &rp->sums[P_CUT * n1 + (size_t)c];
        int overall = c == rp->n_categories;
        printf("%-16s %6ld %6ld %8.2f %8.3f %8.4f %8.4f %8.3f\n",
               overall ? "overall" : rp->categories[c],
               overall ? rp->n_models : (long)rp->cat_models[c],
               overall ? rp->n_segmentations : (long)rp->cat_segmentations[c], seg->mean,
               area->median, cv->mean, cv->median, cut->sd);
    }
    printf("(%s, %ld models, %ld segmentations, %ld failed, %.1f s)\n", rp->algorithm,
           rp->n_models, rp->n_segmentations, rp->n_failed, rp->seconds);
}

/* Pool the successful models' values per category and overall, in model order. */
static tseg_status build_report(const pool *pl, report *rp)
{
    size_t n_res = pl->results.size;
    const model_result *res = pl->results.data;
    rp->categories = tseg_malloc_array(n_res ? n_res : 1, sizeof(char *));
    if (!rp->categories) return TSEG_NOMEM;
    for (size_t i = 0; i < n_res; i++) {
        if (!res[i].ok) {
            rp->n_failed++;
            continue;
        }
        rp->n_models++;
        rp->n_segmentations += res[i].n_segmentations;
        rp->n_hull_failures += res[i].n_hull_failures;
        int32_t c = 0;
        while (c < rp->n_categories && strcmp(rp->categories[c], res[i].category) != 0)
            c++;
        if (c == rp->n_categories) rp->categories[rp->n_categories++] = res[i].category;
    }
    qsort(rp->categories, (size_t)rp->n_categories, sizeof(char *), cmp_category);
    int32_t nc = rp->n_categories;
    rp->cat_models = tseg_calloc((size_t)nc + 1, sizeof(int32_t));
    rp->cat_segmentations = tseg_calloc((size_t)nc + 1, sizeof(int32_t));
    rp->sums = tseg_calloc((size_t)N_PROPS * ((size_t)nc + 1), sizeof(prop_summary));
    rp->edge_stride = 0;
    for (int k = 0; k < N_PROPS; k++)
        if (props[k].n_bins + 1 > rp->edge_stride) rp->edge_stride = props[k].n_bins + 1;
    rp->edges = tseg_malloc_array((size_t)N_PROPS * (size_t)rp->edge_stride, sizeof(double));
    if (!rp->cat_models || !rp->cat_segmentations || !rp->sums || !rp->edges) return TSEG_NOMEM;
    for (int k = 0; k < N_PROPS; k++)
        for (int32_t b = 0; b <= props[k].n_bins; b++)
            rp->edges[(size_t)k * (size_t)rp->edge_stride + (size_t)b] =
                props[k].lo + (props[k].hi - props[k].lo) * b / props[k].n_bins;
    tseg_status rc = TSEG_OK;
    for (int k = 0; k < N_PROPS && rc == TSEG_OK; k++)
        for (int32_t c = 0; c <= nc && rc == TSEG_OK; c++) {
            tseg_vec pooled;
            tseg_vec_init(&pooled, sizeof(double));
            for (size_t i = 0; i < n_res && rc == TSEG_OK; i++) {
                if (!res[i].ok || (c < nc && strcmp(res[i].category, rp->categories[c]) != 0))
                    continue;
                rc = tseg_vec_append(&pooled, res[i].values[k].data, res[i].values[k].size);
                if (k == 0) {
                    rp->cat_models[c]++;
                    rp->cat_segmentations[c] += res[i].n_segmentations;
                }
            }
            if (rc == TSEG_OK)
                rc = summarize(pooled.data, pooled.size, &props[k], edges_of(rp, k),
                               &rp->sums[(size_t)k * ((size_t)nc + 1) + (size_t)c]);
            tseg_vec_free(&pooled);
        }
    return rc;
}

static void report_free(report *rp)
{
    if (rp->sums)
        for (size_t i = 0; i < (size_t)N_PROPS * (size_t)(rp->n_categories + 1); i++)
            tseg_free(rp->sums[i].fractions);
    tseg_free(rp->sums);
    tseg_free(rp->categories);
    tseg_free(rp->cat_models);
    tseg_free(rp->cat_segmentations);
    tseg_free(rp->edges);
}

static const char *base_name(const char *path)
{
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/') n--; /* a folder given as DIR/ */
    const char *slash = NULL;
    for (size_t i = 0; i + 1 < n; i++)
        if (path[i] == '/') slash = &path[i];
    return slash ? slash + 1 : path;
}

/* ---------------------------------------------------------------- the command */

typedef struct analyze_opts {
    const char *source, *algorithm, *out_path;
    int json_out;
    long n_threads;
    tseg_layout_kind kind;
} analyze_opts;

/* Print or write the results; returns the exit status. */
static int emit(const pool *pl, const analyze_opts *o, double t0, cli_state *cli)
{
    report rp;
    memset(&rp, 0, sizeof rp);
    rp.algorithm = o->algorithm;
    char source[256];
    snprintf(source, sizeof source, "%s", base_name(o->source));
    size_t sl = strlen(source);
    if (sl > 0 && source[sl - 1] == '/') source[sl - 1] = 0;
    rp.source = source;
    int status = TSEG_EXIT_FAIL;
    if (build_report(pl, &rp) != TSEG_OK) {
        cli_errorf("analyze: out of memory");
        goto done;
    }
    rp.seconds = tseg_time_now() - t0;
    const model_result *res = pl->results.data;
    for (size_t i = 0; i < pl->results.size; i++)
        if (!res[i].ok)
            cli_errorf("analyze: warning: model %s: %s", res[i].name,
                       res[i].message ? res[i].message : "failed");
    if (rp.n_models == 0) {
        cli_errorf("analyze: no model could be analyzed");
        goto done;
    }
    if (o->out_path) {
        FILE *f = fopen(o->out_path, "w");
        if (!f) {
            cli_errorf("analyze: cannot write '%s': %s", o->out_path, strerror(errno));
            goto done;
        }
        write_json(f, &rp);
        if (fclose(f) != 0) {
            cli_errorf("analyze: writing '%s' failed", o->out_path);
            goto done;
        }
    }
    if (o->json_out)
        write_json(stdout, &rp);
    else
        print_table(&rp);
    if (!cli->quiet)
        fprintf(stderr, "transeg: analyze: %ld models (%ld segmentations), %ld failed, %ld "
                "hulls not built, %.1f s%s%s\n", rp.n_models, rp.n_segmentations, rp.n_failed,
                rp.n_hull_failures, rp.seconds, o->out_path ? "; wrote " : "",
                o->out_path ? o->out_path : "");
    status = rp.n_failed ? TSEG_EXIT_PARTIAL : TSEG_EXIT_OK;
done:
    report_free(&rp);
    return status;
}

static int run_analysis(const analyze_opts *o, cli_state *cli)
{
    int status = TSEG_EXIT_FAIL;
    double t0 = tseg_time_now();
    pool pl;
    memset(&pl, 0, sizeof pl);
    tseg_vec_init(&pl.results, sizeof(model_result));
    pl.an.algo_dir = strcmp(o->algorithm, "human") ? o->algorithm : NULL;
    tseg_eval_properties_params_init(&pl.an.params);
    pthread_mutex_init(&pl.lock, NULL);
    tseg_error err;
    tseg_error_clear(&err);
    if (model_pool_create(o->n_threads, analyze_one, &pl, cli, "analyzing models", &pl.models,
                          &err) != TSEG_OK) {
        cli_errorf("analyze: %s", err.msg);
        goto cleanup;
    }
    tseg_layout_summary summary;
    tseg_status rc =
        model_pool_read(pl.models, "analyze", o->source, o->kind, on_model, &pl, &summary);
    if (rc != TSEG_OK && pl.results.size == 0) goto cleanup;
    if (pl.out_of_memory) {
        cli_errorf("analyze: out of memory");
        goto cleanup;
    }
    status = emit(&pl, o, t0, cli);
    if (rc != TSEG_OK && status == TSEG_EXIT_OK) status = TSEG_EXIT_PARTIAL;
cleanup:
    model_pool_destroy(pl.models);
    for (size_t i = 0; i < pl.results.size; i++)
        model_result_free(&TSEG_VEC_AT(&pl.results, model_result, i));
    tseg_vec_free(&pl.results);
    pthread_mutex_destroy(&pl.lock);
    return status;
}

/* The options into *o, the output flags into cli: 0, or TSEG_EXIT_USAGE after the message. */
static int parse_args(int argc, char **argv, cli_state *cli, analyze_opts *o)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (cli_parse_output_flag(cli, a, &o->json_out)) continue;
        if (strcmp(a, "--benchmark") && strcmp(a, "--algorithm") && strcmp(a, "-o") &&
            strcmp(a, "--threads") && strcmp(a, "--layout")) {
            cli_errorf("analyze: %s '%s'", a[0] == '-' ? "unknown option" : "unexpected argument",
                       a);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        }
        if (i + 1 >= argc) {
            cli_errorf("analyze: %s needs a value", a);
            return TSEG_EXIT_USAGE;
        }
        const char *v = argv[++i];
        if (!strcmp(a, "--benchmark")) {
            o->source = v;
        } else if (!strcmp(a, "--algorithm")) {
            o->algorithm = v;
        } else if (!strcmp(a, "-o")) {
            o->out_path = v;
        } else if (model_pool_parse_option("analyze", a, v, &o->n_threads, &o->kind) != 1) {
            return TSEG_EXIT_USAGE;
        }
    }
    if (!o->source || !o->algorithm) {
        cli_errorf("analyze: --benchmark and --algorithm are required");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    return 0;
}

int tseg_cli_analyze(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state cli;
    cli_state_init(&cli);
    analyze_opts o = {NULL, NULL, NULL, 0, 2, TSEG_LAYOUT_AUTO};
    int rc = parse_args(argc, argv, &cli, &o);
    return rc != 0 ? rc : run_analysis(&o, &cli);
}
