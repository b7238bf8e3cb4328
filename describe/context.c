/*
 * context.c - the per-mesh describe context: face areas, filled and normalised SDF,
 * centricity, longest geodesic distance and the area-weighted surface samples.
 *
 * Everything a signature or a segment descriptor needs from the whole mesh is computed once
 * here, so describing one of the tens of thousands of candidate segments of a query mesh
 * costs only O(samples in the segment + pairs).
 *
 * Samples: systematic (stratified) sampling of the cumulative face-area distribution in the
 * canonical face order (tseg_mesh_canonical_order) with one seeded offset, so face f receives
 * floor or ceil of n * area_f / total area samples; each sample is a uniform point in its
 * triangle (seeded barycentric coordinates, drawn in the same order). The samples are then
 * stored grouped by face in face-index order. Drawn in the canonical order, the same mesh
 * with its faces or vertices renumbered gets the same points on the same faces.
 *
 * Threads: with params->sdf.n_threads > 1 the centricity runs on a thread of its own beside the
 * shape diameter's rays (which get the other threads); both are deterministic, so the context
 * does not depend on the number of threads.
 *
 * SDF at a budget: a mesh with more than params->sdf_max_faces faces casts its rays from that
 * many faces only, chosen by systematic sampling of the cumulative face area in the canonical
 * face order (so the choice covers the surface evenly by area and turns with the mesh); the
 * other faces are filled from their neighbours by tseg_sdf_fill_missing, as faces without a
 * valid ray are. The rays, hence the cost, stop growing with the face count; the value of
 * every cast face is the one casting from every face gives.
 *
 * From stored fields (tseg_describe_context_create_from_fields): the shape diameter, the
 * centricity and the longest geodesic distance come in; everything else is computed as above,
 * so the context's descriptors are those of a full one.
 *
 * SDF normalisation: x = sdf / q where q is the area-weighted sdf_scale_quantile of the SDF
 * values (a robust maximum: a few rays escaping through a crack do not squash every other
 * value), clamped to [0, 1], then log(1 + alpha x) / log(1 + alpha) (Shapira et al. 2008
 * Sec. 3.2), which spreads the thin parts where most of the discriminating detail is.
 *
 * References: Shapira, Shamir, Cohen-Or, "Consistent mesh partitioning and skeletonisation
 * using the shape diameter function", Visual Computer 2008 (SDF and its log normalisation);
 * Gal, Shamir, Cohen-Or 2007 (centricity); method paper Sec. 4.1 ("computed at sampled
 * points on the segment surface").
 */
#include "tseg_describe.h"

#include "describe_int.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* The centricity of a context on its own thread while the shape diameter's rays run on the
   others (the two read only the mesh and write disjoint arrays). */
typedef struct centricity_job {
    tseg_describe_context *ctx;
    tseg_status status;
    tseg_error err;
} centricity_job;

static void *centricity_main(void *arg)
{
    centricity_job *job = arg;
    tseg_describe_context *ctx = job->ctx;
    job->status = tseg_geodesic_centricity_fields(
        ctx->mesh, ctx->topology, &ctx->params.geodesic, ctx->centricity, &ctx->max_geodesic,
        TSEG_SIGNATURE_GEODESIC_SOURCES, ctx->geodesic_fields, &job->err);
    return NULL;
}

void tseg_describe_params_init(tseg_describe_params *params)
{
    memset(params, 0, sizeof *params);
    tseg_sdf_params_init(&params->sdf);
    tseg_geodesic_params_init(&params->geodesic);
    params->n_samples = 8192;
    params->d2_pairs = 4096;
    params->sdf_max_faces = 8192;
    params->seed = 0x5eed2007u;
    params->sdf_scale_quantile = 0.98;
    params->sdf_log_alpha = 4.0; /* Shapira et al. 2008: alpha = 4 */
    /* PSB leave-one-out, bench/RESULTS.md: x = sdf / (2 cbar), y = c / (2 cbar) */
    params->signature_sdf_over = 2.0;
    params->signature_centricity_over = 2.0;
    params->signature_smoothing = 0.0;
    params->min_segment_points = 24;
    params->max_box_ratio = 10.0;
}

void tseg_describe_context_destroy(tseg_describe_context *ctx)
{
    if (!ctx) return;
    tseg_free(ctx->face_areas);
    tseg_free(ctx->sdf);
    tseg_free(ctx->sdf_normalized);
    tseg_free(ctx->centricity);
    tseg_free(ctx->geodesic_fields);
    tseg_free(ctx->sample_face);
    tseg_free(ctx->sample_points);
    tseg_free(ctx->face_sample_start);
    tseg_free(ctx->face_order);
    tseg_free(ctx->face_rank);
    tseg_free(ctx->rank_sdf_bin);
    tseg_free(ctx->rank_area_units);
    tseg_free(ctx->rank_area_high);
    tseg_free(ctx->rank_count_high);
    tseg_free(ctx->rank_hash);
    tseg_free(ctx->rank_sample_start);
    tseg_free(ctx->rank_sample_points);
    tseg_free(ctx);
}

typedef struct weighted_value {
    double value, weight;
} weighted_value;

static int compare_weighted(const void *a, const void *b)
{
    const weighted_value *x = a, *y = b;
    return (x->value > y->value) - (x->value < y->value);
}

/* Area-weighted quantile q in [0, 1] of values [n]; NOMEM on failure. */
tseg_status tseg_describe_weighted_quantile(const double *values, const double *weights, int32_t n,
                                            double q, double *out)
{
    weighted_value *items = tseg_malloc_array((size_t)n, sizeof *items);
    if (!items) return TSEG_NOMEM;
    double total = 0;
    for (int32_t i = 0; i < n; i++) {
        items[i].value = values[i];
        items[i].weight = weights[i] > 0 ? weights[i] : 0;
        total += items[i].weight;
    }
    qsort(items, (size_t)n, sizeof *items, compare_weighted);
    double target = q * total, acc = 0;
    double result = n ? items[n - 1].value : 0;
    for (int32_t i = 0; i < n; i++) {
        acc += items[i].weight;
        if (acc >= target) {
            result = items[i].value;
            break;
        }
    }
    tseg_free(items);
    *out = result;
    return TSEG_OK;
}

double tseg_describe_log_map(double x, double alpha)
{
    if (x < 0) x = 0;
    if (x > 1) x = 1;
    if (alpha <= 0) return x;
    return log1p(alpha * x) / log1p(alpha);
}

static tseg_status normalise_sdf(tseg_describe_context *ctx)
{
    int32_t n = ctx->mesh->n_faces;
    double scale = 0;
    tseg_status st = tseg_describe_weighted_quantile(ctx->sdf, ctx->face_areas, n,
                                                     ctx->params.sdf_scale_quantile, &scale);
    if (st != TSEG_OK) return st;
    if (!(scale > 0)) {
        for (int32_t f = 0; f < n; f++)
            if (ctx->sdf[f] > scale) scale = ctx->sdf[f];
    }
    for (int32_t f = 0; f < n; f++) {
        double x = scale > 0 ? ctx->sdf[f] / scale : 0;
        ctx->sdf_normalized[f] = tseg_describe_log_map(x, ctx->params.sdf_log_alpha);
    }
    return TSEG_OK;
}

/* A uniform point in face f; the barycentric weights start at the face's lead corner, so the
   point does not depend on where the face's corner list starts. */
static void sample_in_face(const tseg_mesh *mesh, int32_t f, tseg_rng *rng, double *out)
{
    const int32_t *t = mesh->faces + 3 * (size_t)f;
    int lead = tseg_mesh_face_lead_corner(mesh, f);
    const double *a = mesh->vertices + 3 * (size_t)t[lead];
    const double *b = mesh->vertices + 3 * (size_t)t[(lead + 1) % 3];
    const double *c = mesh->vertices + 3 * (size_t)t[(lead + 2) % 3];
    double r1 = sqrt(tseg_rng_uniform(rng)), r2 = tseg_rng_uniform(rng);
    double wa = 1 - r1, wb = r1 * (1 - r2), wc = r1 * r2;
    for (int k = 0; k < 3; k++)
        out[k] = wa * a[k] + wb * b[k] + wc * c[k];
}

static tseg_status sample_surface(tseg_describe_context *ctx)
{
    const tseg_mesh *mesh = ctx->mesh;
    int32_t n_faces = mesh->n_faces;
    int32_t n = ctx->params.n_samples > 0 ? ctx->params.n_samples : 1;
    ctx->n_samples = n;
    ctx->sample_face = tseg_malloc_array((size_t)n, sizeof *ctx->sample_face);
    ctx->sample_points = tseg_malloc_array((size_t)n * 3, sizeof *ctx->sample_points);
    ctx->face_sample_start = tseg_calloc((size_t)n_faces + 1, sizeof *ctx->face_sample_start);
    if (!ctx->sample_face || !ctx->sample_points || !ctx->face_sample_start) return TSEG_NOMEM;

    double *drawn = tseg_malloc_array((size_t)n * 3, sizeof *drawn);
    int32_t *owner = tseg_malloc_array((size_t)n, sizeof *owner);
    if (!drawn || !owner) {
        tseg_free(drawn);
        tseg_free(owner);
        return TSEG_NOMEM;
    }
    tseg_rng rng;
    tseg_rng_seed(&rng, ctx->params.seed ^ 0x73616d706c6573ULL); /* "samples" */
    double step = ctx->total_area / (double)n;
    double offset = tseg_rng_uniform(&rng);
    /* The last face in the order takes whatever rounding left over. */
    double acc = 0;
    int32_t s = 0;
    for (int32_t i = 0; i < n_faces; i++) {
        int32_t f = ctx->face_order[i];
        acc += ctx->face_areas[f];
        while (s < n && (i == n_faces - 1 || step * ((double)s + offset) < acc)) {
            sample_in_face(mesh, f, &rng, drawn + 3 * (size_t)s);
            owner[s] = f;
            ctx->face_sample_start[f + 1]++;
            s++;
        }
    }
    for (int32_t f = 0; f < n_faces; f++)
        ctx->face_sample_start[f + 1] += ctx->face_sample_start[f];
    /* By rank: the samples were drawn in rank order. */
    ctx->rank_sdf_bin = tseg_malloc_array((size_t)n_faces, sizeof *ctx->rank_sdf_bin);
    ctx->rank_area_units = tseg_malloc_array((size_t)n_faces, sizeof *ctx->rank_area_units);
    ctx->rank_area_high = tseg_malloc_array((size_t)n_faces, sizeof *ctx->rank_area_high);
    ctx->rank_count_high = tseg_malloc_array((size_t)n_faces, sizeof *ctx->rank_count_high);
    ctx->rank_hash = tseg_malloc_array((size_t)n_faces, sizeof *ctx->rank_hash);
    ctx->rank_sample_start = tseg_malloc_array((size_t)n_faces + 1, sizeof *ctx->rank_sample_start);
    if (!ctx->rank_sdf_bin || !ctx->rank_area_units || !ctx->rank_area_high ||
        !ctx->rank_count_high || !ctx->rank_hash || !ctx->rank_sample_start) {
        tseg_free(drawn);
        tseg_free(owner);
        return TSEG_NOMEM;
    }
    ctx->rank_sample_start[0] = 0;
    for (int32_t r = 0; r < n_faces; r++) {
        int32_t f = ctx->face_order[r];
        double t;
        tseg_describe_soft_split(TSEG_DESCRIBE_SDF_BINS, ctx->sdf_normalized[f],
                                 &ctx->rank_sdf_bin[r], &t);
        double units = ctx->face_areas[f] > 0
                           ? floor(ctx->face_areas[f] / ctx->total_area * TSEG_DESCRIBE_AREA_UNITS +
                                   0.5)
                           : 0.0;
        ctx->rank_area_units[r] = (int64_t)units;
        ctx->rank_area_high[r] = (int64_t)floor(units * t + 0.5);
        ctx->rank_count_high[r] = (int64_t)floor((double)TSEG_DESCRIBE_COUNT_UNIT * t + 0.5);
        ctx->rank_hash[r] = tseg_describe_mix64((uint64_t)(uint32_t)r);
        ctx->rank_sample_start[r + 1] =
            ctx->rank_sample_start[r] + (ctx->face_sample_start[f + 1] - ctx->face_sample_start[f]);
    }
    /* Drawn samples of one face are consecutive: copy each run to its face's slot. */
    for (int32_t a = 0; a < n;) {
        int32_t f = owner[a], b = a;
        while (b < n && owner[b] == f)
            b++;
        int32_t at = ctx->face_sample_start[f];
        memcpy(ctx->sample_points + 3 * (size_t)at, drawn + 3 * (size_t)a,
               (size_t)(b - a) * 3 * sizeof *drawn);
        for (int32_t k = 0; k < b - a; k++)
            ctx->sample_face[at + k] = f;
        a = b;
    }
    ctx->rank_sample_points = drawn;
    tseg_free(owner);
    return TSEG_OK;
}

/*
 * The faces the shape diameter's rays leave from (file comment): every face within the budget,
 * else one face per step of total_area / budget along the cumulative area in canonical order
 * (a face that several steps land in is listed once). *out_faces NULL: every face.
 */
static tseg_status choose_cast_faces(const tseg_describe_context *ctx, int32_t **out_faces,
                                     int32_t *out_n)
{
    const int32_t n_faces = ctx->mesh->n_faces;
    const int32_t budget = ctx->params.sdf_max_faces;
    *out_faces = NULL;
    *out_n = n_faces;
    if (budget <= 0 || n_faces <= budget) return TSEG_OK;
    int32_t *faces = tseg_malloc_array((size_t)budget, sizeof *faces);
    if (!faces) return TSEG_NOMEM;
    tseg_rng rng;
    tseg_rng_seed(&rng, ctx->params.seed ^ 0x72617963617374ULL); /* "raycast" */
    const double step = ctx->total_area / (double)budget;
    const double offset = tseg_rng_uniform(&rng);
    double acc = 0;
    int32_t s = 0, n = 0;
    for (int32_t i = 0; i < n_faces && s < budget; i++) {
        int32_t f = ctx->face_order[i];
        acc += ctx->face_areas[f];
        int hit = 0;
        while (s < budget && step * ((double)s + offset) < acc) {
            s++;
            hit = 1;
        }
        if (hit) faces[n++] = f;
    }
    *out_faces = faces;
    *out_n = n;
    return TSEG_OK;
}

/*
 * Everything of the context but the centricity: the canonical face order, the shape diameter
 * (rays from the chosen faces and the fill step, unless ctx->sdf holds it already:
 * cast_rays = 0; then the normalisation) and the surface samples.
 */
static tseg_status shape_diameter_and_samples(tseg_describe_context *ctx,
                                              const tseg_sdf_params *sdf_params, int cast_rays,
                                              tseg_error *err)
{
    const tseg_mesh *mesh = ctx->mesh;
    const int32_t n = mesh->n_faces;
    ctx->face_order = tseg_malloc_array((size_t)n, sizeof *ctx->face_order);
    ctx->face_rank = tseg_malloc_array((size_t)n, sizeof *ctx->face_rank);
    if (!ctx->face_order || !ctx->face_rank)
        return tseg_error_set(err, TSEG_NOMEM, "describe: out of memory");
    tseg_status st =
        tseg_mesh_canonical_order(mesh, ctx->topology, ctx->face_order, ctx->face_rank, err);
    if (st != TSEG_OK) return st;
    if (cast_rays) {
        int32_t *cast = NULL, n_cast = 0;
        if (choose_cast_faces(ctx, &cast, &n_cast) != TSEG_OK)
            return tseg_error_set(err, TSEG_NOMEM, "describe: out of memory");
        tseg_raycaster *rc = NULL;
        st = tseg_raycaster_create(mesh, &rc, err);
        if (st == TSEG_OK)
            st = tseg_sdf_compute_faces(mesh, rc, sdf_params, cast, n_cast, ctx->sdf, err);
        tseg_raycaster_destroy(rc);
        tseg_free(cast);
        if (st != TSEG_OK) return st;
        tseg_sdf_fill_missing(mesh, ctx->topology, ctx->sdf);
    }
    for (int32_t f = 0; f < n; f++)
        if (!isfinite(ctx->sdf[f]) || ctx->sdf[f] < 0)
            return tseg_error_set(err, TSEG_NUMERIC,
                                  "describe: face %d has SDF %g after the fill step", f,
                                  ctx->sdf[f]);
    if (normalise_sdf(ctx) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "describe: out of memory normalising the SDF");
    if (sample_surface(ctx) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "describe: out of memory sampling the surface");
    return TSEG_OK;
}

/*
 * The checks and the allocations both constructors share, and the face areas. With
 * fields = 0 the geodesic fields stay NULL. On failure nothing is left allocated.
 */
static tseg_status context_begin(const tseg_mesh *mesh, const tseg_topology *topology,
                                 const tseg_describe_params *params, int fields,
                                 tseg_describe_context **out_ctx, tseg_describe_context **out,
                                 tseg_error *err)
{
    *out = NULL;
    if (!mesh || !topology || !out_ctx)
        return tseg_error_set(err, TSEG_INVAL, "tseg_describe_context_create: NULL argument");
    *out_ctx = NULL;
    if (mesh->n_faces <= 0 || mesh->n_vertices <= 0)
        return tseg_error_set(err, TSEG_INVAL, "describe: empty mesh");
    if (topology->n_faces != mesh->n_faces)
        return tseg_error_set(err, TSEG_INVAL, "describe: topology has %d faces, mesh %d",
                              topology->n_faces, mesh->n_faces);
    int32_t n = mesh->n_faces;
    tseg_describe_context *ctx = tseg_calloc(1, sizeof *ctx);
    if (!ctx) return tseg_error_set(err, TSEG_NOMEM, "describe: out of memory");
    ctx->mesh = mesh;
    ctx->topology = topology;
    ctx->params = *params;
    ctx->face_areas = tseg_malloc_array((size_t)n, sizeof(double));
    ctx->sdf = tseg_malloc_array((size_t)n, sizeof(double));
    ctx->sdf_normalized = tseg_malloc_array((size_t)n, sizeof(double));
    ctx->centricity = tseg_malloc_array((size_t)n, sizeof(double));
    if (fields)
        ctx->geodesic_fields = tseg_malloc_array(
            (size_t)TSEG_SIGNATURE_GEODESIC_SOURCES * (size_t)n, sizeof(double));
    if (!ctx->face_areas || !ctx->sdf || !ctx->sdf_normalized || !ctx->centricity ||
        (fields && !ctx->geodesic_fields)) {
        tseg_describe_context_destroy(ctx);
        return tseg_error_set(err, TSEG_NOMEM, "describe: out of memory");
    }
    tseg_mesh_face_areas(mesh, ctx->face_areas);
    ctx->total_area = 0;
    for (int32_t f = 0; f < n; f++)
        ctx->total_area += ctx->face_areas[f];
    if (!(ctx->total_area > 0) || !isfinite(ctx->total_area)) {
        tseg_describe_context_destroy(ctx);
        return tseg_error_set(err, TSEG_NUMERIC, "describe: the mesh has no surface area");
    }
    *out = ctx;
    return TSEG_OK;
}

/* The area-weighted mean of the (finite) centricity. */
static void set_mean_centricity(tseg_describe_context *ctx)
{
    ctx->mean_centricity = 0;
    for (int32_t f = 0; f < ctx->mesh->n_faces; f++)
        ctx->mean_centricity += ctx->face_areas[f] * ctx->centricity[f];
    ctx->mean_centricity /= ctx->total_area;
}

tseg_status tseg_describe_context_create(const tseg_mesh *mesh, const tseg_topology *topology,
                                         const tseg_describe_params *params,
                                         const tseg_reporter *rep, tseg_describe_context **out_ctx,
                                         tseg_error *err)
{
    tseg_status st = TSEG_OK;
    tseg_describe_context *ctx = NULL;
    tseg_describe_params defaults;
    if (!params) {
        tseg_describe_params_init(&defaults);
        params = &defaults;
    }
    st = context_begin(mesh, topology, params, 1, out_ctx, &ctx, err);
    if (st != TSEG_OK) return st;
    int32_t n = mesh->n_faces;

    tseg_report_progress(rep, "shape diameter", 0, 2);
    /* With more than one thread the centricity runs beside everything else of the context
       (canonical order, rays, samples), which keeps the other threads. */
    centricity_job cjob = {ctx, TSEG_OK, {0}};
    pthread_t cthread;
    int overlap =
        params->sdf.n_threads > 1 && pthread_create(&cthread, NULL, centricity_main, &cjob) == 0;
    tseg_sdf_params sdf_params = params->sdf;
    if (overlap) sdf_params.n_threads--;
    st = shape_diameter_and_samples(ctx, &sdf_params, 1, err);
    if (overlap)
        pthread_join(cthread, NULL);
    else if (st == TSEG_OK)
        centricity_main(&cjob);
    if (st != TSEG_OK) goto fail;
    if (cjob.status != TSEG_OK) {
        st = cjob.status;
        if (err) *err = cjob.err;
        goto fail;
    }
    if (tseg_report_progress(rep, "shape diameter", 1, 2)) {
        st = tseg_error_set(err, TSEG_CANCELED, "describe: canceled");
        goto fail;
    }

    for (int32_t f = 0; f < n; f++) {
        /* Faces of other components are unreachable: give them the largest finite value so
           they stay "peripheral" instead of poisoning histograms with inf. */
        if (!isfinite(ctx->centricity[f])) ctx->centricity[f] = -1;
    }
    double max_c = 0;
    for (int32_t f = 0; f < n; f++)
        if (ctx->centricity[f] > max_c) max_c = ctx->centricity[f];
    for (int32_t f = 0; f < n; f++)
        if (ctx->centricity[f] < 0) ctx->centricity[f] = max_c;
    set_mean_centricity(ctx);
    if (!(ctx->max_geodesic > 0) || !isfinite(ctx->max_geodesic)) {
        /* A single face or a degenerate strip: fall back to the bounding box diagonal. */
        ctx->max_geodesic = tseg_mesh_bbox_diagonal(mesh);
        if (!(ctx->max_geodesic > 0)) ctx->max_geodesic = 1;
    }
    tseg_report_progress(rep, "shape diameter", 2, 2);
    *out_ctx = ctx;
    return TSEG_OK;

fail:
    tseg_describe_context_destroy(ctx);
    return st;
}

uint64_t tseg_describe_fields_key(const tseg_describe_params *params)
{
    tseg_describe_params defaults;
    if (!params) {
        tseg_describe_params_init(&defaults);
        params = &defaults;
    }
    /* Only what the shape diameter and the longest geodesic distance depend on (not the
       thread counts), packed field by field (no struct padding in the hash). */
    uint64_t h = tseg_hash_bytes(0, "tseg-describe-fields", 20);
    const uint32_t version = TSEG_DESCRIBE_FIELDS_VERSION;
    h = tseg_hash_bytes(h, &version, sizeof version);
    h = tseg_hash_bytes(h, &params->sdf.n_rays, sizeof params->sdf.n_rays);
    h = tseg_hash_bytes(h, &params->sdf.cone_degrees, sizeof params->sdf.cone_degrees);
    h = tseg_hash_bytes(h, &params->sdf.outlier_sigma, sizeof params->sdf.outlier_sigma);
    h = tseg_hash_bytes(h, &params->sdf.seed, sizeof params->sdf.seed);
    h = tseg_hash_bytes(h, &params->sdf.uniform_weights, sizeof params->sdf.uniform_weights);
    h = tseg_hash_bytes(h, &params->sdf_max_faces, sizeof params->sdf_max_faces);
    h = tseg_hash_bytes(h, &params->geodesic.n_samples, sizeof params->geodesic.n_samples);
    h = tseg_hash_bytes(h, &params->geodesic.seed, sizeof params->geodesic.seed);
    return h;
}

tseg_status tseg_describe_context_create_from_fields(const tseg_mesh *mesh,
                                                     const tseg_topology *topology,
                                                     const tseg_describe_params *params,
                                                     const double *sdf,
                                                     const double *centricity,
                                                     double max_geodesic,
                                                     tseg_describe_context **out_ctx,
                                                     tseg_error *err)
{
    tseg_describe_params defaults;
    tseg_describe_context *ctx = NULL;
    if (!params) {
        tseg_describe_params_init(&defaults);
        params = &defaults;
    }
    if (!sdf || !centricity)
        return tseg_error_set(err, TSEG_INVAL, "tseg_describe_context_create_from_fields: "
                              "NULL argument");
    if (!(max_geodesic > 0) || !isfinite(max_geodesic))
        return tseg_error_set(err, TSEG_NUMERIC, "describe: longest geodesic distance %g",
                              max_geodesic);
    tseg_status st = context_begin(mesh, topology, params, 0, out_ctx, &ctx, err);
    if (st != TSEG_OK) return st;
    memcpy(ctx->sdf, sdf, (size_t)mesh->n_faces * sizeof *ctx->sdf);
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        if (!isfinite(centricity[f]) || centricity[f] < 0) {
            tseg_describe_context_destroy(ctx);
            return tseg_error_set(err, TSEG_NUMERIC, "describe: face %d has centricity %g",
                                  (int)f, centricity[f]);
        }
    }
    memcpy(ctx->centricity, centricity, (size_t)mesh->n_faces * sizeof *ctx->centricity);
    set_mean_centricity(ctx);
    ctx->max_geodesic = max_geodesic;
    st = shape_diameter_and_samples(ctx, &params->sdf, 0, err);
    if (st != TSEG_OK) {
        tseg_describe_context_destroy(ctx);
        return st;
    }
    *out_ctx = ctx;
    return TSEG_OK;
}
