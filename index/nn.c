/*
 * nn.c - the FLANN nearest-neighbour index over the stored shape signatures.
 *
 * Feature map: a signature h (an L1-normalised histogram) is indexed as sqrt(max(h, 0)), so
 * FLANN's Euclidean distance is sqrt(2) x the Hellinger distance between histograms, which
 * ranks histograms better than plain L2 (small bins count as much as large ones) at no cost.
 *
 * FLANN sees float copies of the features (its borrowed dataset lives in this struct for the
 * index's lifetime) and returns squared float distances; both stay inside this file. Every
 * answer is re-ranked in double precision with ties broken by shape id, and when float
 * rounding could have hidden a closer shape outside FLANN's candidate list the query falls
 * back to an exact linear scan, so results always equal exact search.
 *
 * Persistence: <db>.flann is FLANN's own index file (a single kd-tree), <db>.flann.stamp a
 * small text file naming the format, the number of shapes, the dimensions, a hash of the ids
 * and signature values, and a hash + size of the .flann file. Both are written to temporary
 * names and renamed, the stamp last; anything that does not match is rebuilt. A store opened
 * read-only loads a matching index file but never writes one.
 *
 * References: Muja & Lowe, FLANN (VISAPP 2009); Gal, Shamir, Cohen-Or 2007 (the signature).
 */
#include "tseg_index.h"

#include "store_int.h"

#include <flann/flann.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define STAMP_FORMAT "transeg-flann-stamp 1 sqrt-kdtree-single"
/* Extra FLANN candidates beyond k + 1 (the + 1 covers the excluded shape). */
#define CANDIDATE_MARGIN 8
/* Relative bound on the float-vs-double discrepancy of a squared distance (features are in
   [0, 1] and dims <= a few thousand: float rounding is ~1e-7 relative per term). */
#define FLOAT_SLACK 1e-4

struct tseg_nn_index {
    int64_t n;
    int32_t dims;
    int64_t *ids;       /* [n] ascending shape ids */
    double *features;   /* [n*dims] sqrt-signatures, for exact re-ranking */
    float *data;        /* [n*dims] FLANN's dataset (borrowed by the FLANN index) */
    flann_index_t flann;
    struct FLANNParameters params;
    int loaded;
    int64_t n_spread;
    double *spread;     /* [n_spread] ascending: stored shapes' distances to their nearest
                           other stored shape (a deterministic sample of at most
                           SPREAD_SAMPLE shapes) */
};

#define SPREAD_SAMPLE 2000

typedef struct candidate {
    double dist2;
    int64_t id;
    int64_t row;
} candidate;

static int compare_candidates(const void *a, const void *b)
{
    const candidate *x = a, *y = b;
    if (x->dist2 != y->dist2) return x->dist2 < y->dist2 ? -1 : 1;
    return (x->id > y->id) - (x->id < y->id);
}

static void flann_setup(struct FLANNParameters *params)
{
    *params = DEFAULT_FLANN_PARAMETERS;
    params->algorithm = FLANN_INDEX_KDTREE_SINGLE;
    params->leaf_max_size = 8;
    params->checks = FLANN_CHECKS_UNLIMITED; /* exact search over the tree */
    params->cores = 1;
    params->log_level = FLANN_LOG_NONE;
    params->random_seed = 20070301;
    flann_log_verbosity(FLANN_LOG_NONE);
}

static uint64_t data_stamp(const int64_t *ids, const double *signatures, int64_t n, int32_t dims)
{
    uint64_t h = tseg_hash_bytes(TSEG_HASH_INIT, STAMP_FORMAT, sizeof STAMP_FORMAT);
    h = tseg_hash_bytes(h, &n, sizeof n);
    h = tseg_hash_bytes(h, &dims, sizeof dims);
    if (n > 0) {
        h = tseg_hash_bytes(h, ids, (size_t)n * sizeof *ids);
        h = tseg_hash_bytes(h, signatures, (size_t)n * (size_t)dims * sizeof *signatures);
    }
    return h;
}

/* Hash and size of a whole file; -1 when it cannot be read. */
static int hash_file(const char *path, uint64_t *out_hash, long long *out_size)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    unsigned char buf[65536];
    uint64_t h = TSEG_HASH_INIT;
    long long size = 0;
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
        h = tseg_hash_bytes(h, buf, got);
        size += (long long)got;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) return -1;
    *out_hash = h;
    *out_size = size;
    return 0;
}

static char *path_with_suffix(const char *base, const char *suffix)
{
    size_t a = strlen(base), b = strlen(suffix);
    char *p = tseg_malloc(a + b + 1);
    if (!p) return NULL;
    memcpy(p, base, a);
    memcpy(p + a, suffix, b + 1);
    return p;
}

/* Does the stamp file say the .flann file is the index of exactly this data? */
static int stamp_matches(const char *stamp_path, const char *flann_path, uint64_t data_hash,
                         int64_t n, int32_t dims)
{
    FILE *f = fopen(stamp_path, "r");
    if (!f) return 0;
    char format[128] = {0};
    long long sn = -1, ssize = -1;
    int sdims = -1;
    unsigned long long sdata = 0, sfile = 0;
    int ok = fgets(format, sizeof format, f) != NULL &&
             fscanf(f, "n %lld\ndims %d\ndata %llx\nindex %llx %lld", &sn, &sdims, &sdata,
                    &sfile, &ssize) == 5;
    fclose(f);
    if (!ok) return 0;
    format[strcspn(format, "\n")] = '\0';
    if (strcmp(format, STAMP_FORMAT) || sn != n || sdims != dims || sdata != data_hash) return 0;
    uint64_t fh = 0;
    long long fsize = 0;
    if (hash_file(flann_path, &fh, &fsize) != 0) return 0;
    return fh == sfile && fsize == ssize;
}

/* Save index + stamp via temporary files and renames; 0 on success. */
static int save_index(tseg_nn_index *index, const char *flann_path, const char *stamp_path,
                      uint64_t data_hash)
{
    char suffix[48];
    snprintf(suffix, sizeof suffix, ".tmp.%ld", (long)getpid());
    char *tmp_flann = path_with_suffix(flann_path, suffix);
    char *tmp_stamp = path_with_suffix(stamp_path, suffix);
    int rc = -1;
    if (!tmp_flann || !tmp_stamp) goto done;
    if (flann_save_index_float(index->flann, tmp_flann) != 0) goto done;
    uint64_t fh = 0;
    long long fsize = 0;
    if (hash_file(tmp_flann, &fh, &fsize) != 0) goto done;
    FILE *f = fopen(tmp_stamp, "w");
    if (!f) goto done;
    int wrote = fprintf(f, "%s\nn %lld\ndims %d\ndata %016llx\nindex %016llx %lld\n",
                        STAMP_FORMAT, (long long)index->n, index->dims,
                        (unsigned long long)data_hash, (unsigned long long)fh, fsize);
    if (fclose(f) != 0 || wrote < 0) goto done;
    if (rename(tmp_flann, flann_path) != 0) goto done;
    if (rename(tmp_stamp, stamp_path) != 0) goto done;
    rc = 0;
done:
    if (tmp_flann) remove(tmp_flann);
    if (tmp_stamp) remove(tmp_stamp);
    tseg_free(tmp_flann);
    tseg_free(tmp_stamp);
    return rc;
}

void tseg_nn_index_destroy(tseg_nn_index *index)
{
    if (!index) return;
    if (index->flann) flann_free_index_float(index->flann, &index->params);
    tseg_free(index->ids);
    tseg_free(index->features);
    tseg_free(index->data);
    tseg_free(index->spread);
    tseg_free(index);
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* index->spread: every step-th stored shape's distance to its nearest other stored shape. */
static tseg_status measure_spread(tseg_nn_index *index, tseg_error *err)
{
    if (index->n < 2) return TSEG_OK;
    int64_t step = (index->n + SPREAD_SAMPLE - 1) / SPREAD_SAMPLE;
    int64_t count = (index->n + step - 1) / step;
    double *sig = tseg_malloc_array((size_t)index->dims, sizeof *sig);
    index->spread = tseg_malloc_array((size_t)count, sizeof *index->spread);
    if (!sig || !index->spread) {
        tseg_free(sig);
        return tseg_error_set(err, TSEG_NOMEM, "out of memory opening the index");
    }
    index->n_spread = 0;
    for (int64_t row = 0; row < index->n; row += step) {
        const double *feature = index->features + (size_t)row * (size_t)index->dims;
        for (int32_t d = 0; d < index->dims; d++) sig[d] = feature[d] * feature[d];
        int64_t id;
        double dist;
        int32_t got = 0;
        tseg_status st =
            tseg_nn_index_query(index, sig, 1, index->ids[row], &id, &dist, &got, err);
        if (st != TSEG_OK) {
            tseg_free(sig);
            return st;
        }
        if (got == 1) index->spread[index->n_spread++] = dist;
    }
    tseg_free(sig);
    qsort(index->spread, (size_t)index->n_spread, sizeof *index->spread, compare_doubles);
    return TSEG_OK;
}

double tseg_nn_index_spread(const tseg_nn_index *index, double quantile)
{
    if (!index || index->n_spread == 0 || !(quantile >= 0 && quantile <= 1)) return NAN;
    double at = quantile * (double)(index->n_spread - 1);
    int64_t lo = (int64_t)floor(at);
    int64_t hi = lo + 1 < index->n_spread ? lo + 1 : lo;
    return index->spread[lo] + (at - (double)lo) * (index->spread[hi] - index->spread[lo]);
}

tseg_status tseg_nn_index_open(tseg_store *store, const tseg_reporter *rep,
                               tseg_nn_index **out_index, tseg_error *err)
{
    tseg_status st = TSEG_OK;
    tseg_nn_index *index = NULL;
    double *signatures = NULL;
    char *flann_path = NULL, *stamp_path = NULL;
    if (!store || !out_index) return tseg_error_set(err, TSEG_INVAL, "tseg_nn_index_open: NULL");
    *out_index = NULL;

    index = tseg_calloc(1, sizeof *index);
    if (!index) return tseg_error_set(err, TSEG_NOMEM, "out of memory opening the index");
    flann_setup(&index->params);
    st = tseg_store_load_signatures(store, &index->ids, &signatures, &index->n, &index->dims,
                                    err);
    if (st != TSEG_OK) goto fail;
    if (index->n == 0) goto ok;
    if (index->n > INT32_MAX / (index->dims > 0 ? index->dims : 1)) {
        st = tseg_error_set(err, TSEG_INVAL, "too many signatures for FLANN (%lld)",
                            (long long)index->n);
        goto fail;
    }
    size_t count = (size_t)index->n * (size_t)index->dims;
    index->features = tseg_malloc_array(count, sizeof(double));
    index->data = tseg_malloc_array(count, sizeof(float));
    flann_path = path_with_suffix(tseg_store_path(store), ".flann");
    stamp_path = path_with_suffix(tseg_store_path(store), ".flann.stamp");
    if (!index->features || !index->data || !flann_path || !stamp_path) {
        st = tseg_error_set(err, TSEG_NOMEM, "out of memory opening the index");
        goto fail;
    }
    for (size_t i = 0; i < count; i++) {
        double v = signatures[i] > 0 ? sqrt(signatures[i]) : 0.0;
        index->features[i] = v;
        index->data[i] = (float)v;
    }
    uint64_t stamp = data_stamp(index->ids, signatures, index->n, index->dims);
    if (stamp_matches(stamp_path, flann_path, stamp, index->n, index->dims)) {
        index->flann = flann_load_index_float(flann_path, index->data, (int)index->n,
                                              (int)index->dims);
        if (index->flann) index->loaded = 1;
    }
    if (!index->flann) {
        float speedup = 0;
        tseg_report_log(rep, TSEG_LOG_INFO, "building the signature index of %lld shapes",
                        (long long)index->n);
        index->flann = flann_build_index_float(index->data, (int)index->n, (int)index->dims,
                                               &speedup, &index->params);
        if (!index->flann) {
            st = tseg_error_set(err, TSEG_NOMEM, "FLANN could not build the index of %lld "
                                "signatures", (long long)index->n);
            goto fail;
        }
        /* A read-only store writes nothing beside the database: the index stays in memory. */
        if (!tseg_store_is_readonly(store) &&
            save_index(index, flann_path, stamp_path, stamp) != 0)
            tseg_report_log(rep, TSEG_LOG_WARN, "could not save the signature index to %s; "
                            "it will be rebuilt next time", flann_path);
    }
ok:
    st = measure_spread(index, err);
    if (st != TSEG_OK) goto fail;
    tseg_free(signatures);
    tseg_free(flann_path);
    tseg_free(stamp_path);
    *out_index = index;
    return TSEG_OK;
fail:
    tseg_free(signatures);
    tseg_free(flann_path);
    tseg_free(stamp_path);
    tseg_nn_index_destroy(index);
    return st;
}

int64_t tseg_nn_index_size(const tseg_nn_index *index)
{
    return index ? index->n : 0;
}

int32_t tseg_nn_index_dims(const tseg_nn_index *index)
{
    return index ? index->dims : 0;
}

tseg_status tseg_nn_index_require_dims(const tseg_nn_index *index, const char *db_path,
                                       int32_t dims, tseg_error *err)
{
    if (!index) return tseg_error_set(err, TSEG_INVAL, "no index");
    if (index->n == 0 || index->dims == dims) return TSEG_OK;
    return tseg_index_dims_mismatch(err, db_path, index->dims, dims);
}

int tseg_nn_index_was_loaded(const tseg_nn_index *index)
{
    return index ? index->loaded : 0;
}

static double exact_dist2(const double *a, const double *b, int32_t dims)
{
    double s = 0;
    for (int32_t d = 0; d < dims; d++) {
        double t = a[d] - b[d];
        s += t * t;
    }
    return s;
}

tseg_status tseg_nn_index_query(const tseg_nn_index *index, const double *signature,
                                int32_t k, int64_t exclude_shape_id, int64_t *out_shape_ids,
                                double *out_distances, int32_t *out_n, tseg_error *err)
{
    tseg_status st = TSEG_OK;
    double *query = NULL;
    float *query_f = NULL;
    int *rows = NULL;
    float *dists = NULL;
    candidate *cands = NULL;
    if (!index || !signature || k < 0 || (k > 0 && (!out_shape_ids || !out_distances)) || !out_n)
        return tseg_error_set(err, TSEG_INVAL, "tseg_nn_index_query: bad argument");
    *out_n = 0;
    if (k == 0 || index->n == 0) return TSEG_OK;

    int32_t dims = index->dims;
    query = tseg_malloc_array((size_t)dims, sizeof *query);
    query_f = tseg_malloc_array((size_t)dims, sizeof *query_f);
    if (!query || !query_f) {
        st = tseg_error_set(err, TSEG_NOMEM, "out of memory in a nearest-neighbour query");
        goto done;
    }
    for (int32_t d = 0; d < dims; d++) {
        if (!isfinite(signature[d])) {
            st = tseg_error_set(err, TSEG_NUMERIC, "query signature has a non-finite value at "
                                "%d", d);
            goto done;
        }
        query[d] = signature[d] > 0 ? sqrt(signature[d]) : 0.0;
        query_f[d] = (float)query[d];
    }

    int64_t m = (int64_t)k + 1 + CANDIDATE_MARGIN;
    if (m > index->n) m = index->n;
    rows = tseg_malloc_array((size_t)m, sizeof *rows);
    dists = tseg_malloc_array((size_t)m, sizeof *dists);
    cands = tseg_malloc_array((size_t)index->n, sizeof *cands);
    if (!rows || !dists || !cands) {
        st = tseg_error_set(err, TSEG_NOMEM, "out of memory in a nearest-neighbour query");
        goto done;
    }
    struct FLANNParameters params = index->params;
    int got = flann_find_nearest_neighbors_index_float(index->flann, query_f, 1, rows, dists,
                                                       (int)m, &params);
    int64_t n_cands = 0;
    int exact = got == 0;
    double worst_float = 0;
    if (exact) {
        for (int64_t i = 0; i < m; i++) {
            if (rows[i] < 0 || rows[i] >= index->n) {
                exact = 0;
                break;
            }
            if ((double)dists[i] > worst_float) worst_float = (double)dists[i];
            int64_t row = rows[i];
            if (index->ids[row] == exclude_shape_id) continue;
            cands[n_cands].row = row;
            cands[n_cands].id = index->ids[row];
            cands[n_cands].dist2 =
                exact_dist2(query, index->features + (size_t)row * (size_t)dims, dims);
            n_cands++;
        }
    }
    if (exact && m < index->n) {
        /* Everything FLANN did not return has float distance >= worst_float, so double
           distance >= worst_float * (1 - slack). The k-th candidate must beat that bound. */
        qsort(cands, (size_t)n_cands, sizeof *cands, compare_candidates);
        if (n_cands < k) {
            exact = 0;
        } else {
            double bound = worst_float * (1.0 - FLOAT_SLACK) - 1e-12;
            if (!(cands[k - 1].dist2 < bound)) exact = 0;
        }
    }
    if (!exact || m == index->n) {
        /* Full scan (also the cheap path when every shape is a candidate anyway). */
        n_cands = 0;
        for (int64_t row = 0; row < index->n; row++) {
            if (index->ids[row] == exclude_shape_id) continue;
            cands[n_cands].row = row;
            cands[n_cands].id = index->ids[row];
            cands[n_cands].dist2 =
                exact_dist2(query, index->features + (size_t)row * (size_t)dims, dims);
            n_cands++;
        }
        qsort(cands, (size_t)n_cands, sizeof *cands, compare_candidates);
    }
    int32_t n_out = n_cands < k ? (int32_t)n_cands : k;
    for (int32_t i = 0; i < n_out; i++) {
        out_shape_ids[i] = cands[i].id;
        out_distances[i] = sqrt(cands[i].dist2);
    }
    *out_n = n_out;
done:
    tseg_free(query);
    tseg_free(query_f);
    tseg_free(rows);
    tseg_free(dists);
    tseg_free(cands);
    return st;
}
