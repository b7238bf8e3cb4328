/*
 * centricity.c - per-face centricity (mean geodesic distance to the rest of the surface) and
 * the longest geodesic distance, estimated from farthest-point samples.
 *
 * Exact centricity needs one Dijkstra per face; we run one per sample source instead:
 *
 * 1. Sources are chosen per connected component, k_c = max(8, round(n_samples * area_c /
 *    area)) of them (never more than the component's faces). The first source of a component
 *    is the face whose centroid is nearest to the component's area-weighted centroid; each
 *    next one is the face farthest (in geodesic distance, geodesic.c) from all sources chosen
 *    so far (farthest-point sampling; ties go to the lower face index). So the choice uses no
 *    random numbers and, up to exact ties, does not depend on face or vertex order.
 * 2. Each face belongs to the Voronoi cell of its nearest source (ties: the earlier source).
 *    Source s gets the weight w_s = area(cell_s) / area(component).
 * 3. centricity(f) = sum over the sources s of f's component of w_s * d(s, f): a quadrature
 *    of (1/A) * integral of d(f, x) dA(x) over the component, each sample standing for its
 *    cell. A component of zero area weighs cells by face count instead.
 * 4. The longest geodesic distance is the largest finite distance in any sampled field.
 *    Farthest-point sampling makes the second source an extremity, so its field already
 *    holds (nearly) the diameter.
 *
 * 5. On request, the distance fields of the first n_fields sources of every component are
 *    handed out per face (field j of face f: its distance from the j-th source of its own
 *    component), so a caller needing farthest-point fields (the signature's geodesic block)
 *    does not march again.
 *
 * Cost: one fast-marching run per source over its own component only; memory: one distance
 * per source and face of its component.
 *
 * References: the method paper (../shared/papers/000_02cc4bd77a8444a1.txt), section 3
 * (centricity and the longest geodesic distance used to normalise descriptors); farthest-point
 * sampling: Y. Eldar et al., "The farthest point strategy for progressive image sampling",
 * IEEE TIP 6(9), 1997.
 */
#include "mesh_int.h"

#include <math.h>
#include <string.h>

#define CENTRICITY_MAX_SAMPLES 4096
/* A component with a single source would give that face centricity 0; a few sources per
   component keep small components sensible and cost little (their runs are small). */
#define CENTRICITY_MIN_PER_COMPONENT 8

void tseg_geodesic_params_init(tseg_geodesic_params *params)
{
    params->n_samples = 32; /* sources per mesh; the tests bound the error on a star shape */
    params->seed = 0;       /* reserved: the source choice above is deterministic */
}

/* The arrays of one centricity computation. */
typedef struct centricity_work {
    double *areas;       /* [nf] face areas */
    double *centroids;   /* [nf*3] face centroids */
    double *min_dist;    /* [nf] distance to the nearest source so far */
    int32_t *nearest;    /* [nf] that source, -1 before any */
    double *comp_area;   /* [nc] */
    double *comp_centre; /* [nc*3] area-weighted sum of the centroids */
    int32_t *comp_start; /* [nc+1] faces of component c: comp_faces[comp_start[c] ..] */
    int32_t *comp_faces; /* [nf] */
    int32_t *k_comp;     /* [nc] sources per component */
    double *field_dist;  /* per source, the distances of its component's faces */
    int32_t *src_comp;   /* [n_sources] component of each source */
    double *cell_area;   /* [n_sources] Voronoi cell areas */
    double *src_weight;  /* [n_sources] quadrature weights */
    double total_area;
} centricity_work;

static void work_free(centricity_work *w)
{
    tseg_free(w->areas);
    tseg_free(w->centroids);
    tseg_free(w->min_dist);
    tseg_free(w->nearest);
    tseg_free(w->comp_area);
    tseg_free(w->comp_centre);
    tseg_free(w->comp_start);
    tseg_free(w->comp_faces);
    tseg_free(w->k_comp);
    tseg_free(w->field_dist);
    tseg_free(w->src_comp);
    tseg_free(w->cell_area);
    tseg_free(w->src_weight);
}

/* Face areas and centroids, the components' areas, centres and face lists (face order). */
static tseg_status group_components(const tseg_mesh *mesh, const tseg_topology *topology,
                                    centricity_work *w)
{
    const int32_t nf = mesh->n_faces, nc = topology->n_components;
    w->areas = tseg_malloc_array((size_t)nf, sizeof *w->areas);
    w->centroids = tseg_malloc_array((size_t)nf * 3, sizeof *w->centroids);
    w->min_dist = tseg_malloc_array((size_t)nf, sizeof *w->min_dist);
    w->nearest = tseg_malloc_array((size_t)nf, sizeof *w->nearest);
    w->comp_area = tseg_calloc((size_t)nc, sizeof *w->comp_area);
    w->comp_centre = tseg_calloc((size_t)nc * 3, sizeof *w->comp_centre);
    w->comp_start = tseg_calloc((size_t)nc + 1, sizeof *w->comp_start);
    w->comp_faces = tseg_malloc_array((size_t)nf, sizeof *w->comp_faces);
    w->k_comp = tseg_malloc_array((size_t)nc, sizeof *w->k_comp);
    int32_t *fill = tseg_malloc_array((size_t)nc, sizeof *fill);
    if (!w->areas || !w->centroids || !w->min_dist || !w->nearest || !w->comp_area ||
        !w->comp_centre || !w->comp_start || !w->comp_faces || !w->k_comp || !fill) {
        tseg_free(fill);
        return TSEG_NOMEM;
    }
    tseg_mesh_face_areas(mesh, w->areas);
    tseg_mesh_face_centroids(mesh, w->centroids);
    w->total_area = 0;
    for (int32_t f = 0; f < nf; f++) {
        int32_t c = topology->face_component[f];
        double a = w->areas[f];
        for (int k = 0; k < 3; k++)
            w->comp_centre[3 * (size_t)c + (size_t)k] +=
                (a > 0 ? a : 0) * w->centroids[3 * (size_t)f + (size_t)k];
        w->comp_area[c] += a;
        w->total_area += a;
        w->comp_start[c + 1]++;
        w->min_dist[f] = INFINITY;
        w->nearest[f] = -1;
    }
    for (int32_t c = 0; c < nc; c++)
        w->comp_start[c + 1] += w->comp_start[c];
    memcpy(fill, w->comp_start, (size_t)nc * sizeof *fill);
    for (int32_t f = 0; f < nf; f++)
        w->comp_faces[fill[topology->face_component[f]]++] = f;
    tseg_free(fill);
    return TSEG_OK;
}

/* Samples per component (step 1) and the arrays sized by them. */
static tseg_status allocate_sources(int32_t nf, int32_t nc, int n_samples, centricity_work *w)
{
    int64_t n_sources = 0, field_total = 0;
    for (int32_t c = 0; c < nc; c++) {
        int32_t size = w->comp_start[c + 1] - w->comp_start[c];
        double share = w->total_area > 0 ? w->comp_area[c] / w->total_area : (double)size / nf;
        double k = floor(n_samples * share + 0.5);
        if (k < CENTRICITY_MIN_PER_COMPONENT) k = CENTRICITY_MIN_PER_COMPONENT;
        if (k > size) k = size;
        w->k_comp[c] = (int32_t)k;
        n_sources += w->k_comp[c];
        field_total += (int64_t)w->k_comp[c] * size;
    }
    w->field_dist = tseg_malloc_array((size_t)field_total, sizeof *w->field_dist);
    w->src_comp = tseg_malloc_array((size_t)n_sources, sizeof *w->src_comp);
    w->cell_area = tseg_calloc((size_t)n_sources, sizeof *w->cell_area);
    w->src_weight = tseg_malloc_array((size_t)n_sources, sizeof *w->src_weight);
    if (!w->field_dist || !w->src_comp || !w->cell_area || !w->src_weight) return TSEG_NOMEM;
    return TSEG_OK;
}

/*
 * Farthest-point sampling of component c, one fast-marching run per source over the
 * component. The field of source s holds the distances of the component's faces in
 * comp_faces order, at field_dist + *offset; *s and *offset advance.
 */
static void sample_component(centricity_work *w, tseg_mesh_int_fmm *fmm, int32_t c, int32_t *s,
                             size_t *offset)
{
    const int32_t *faces_c = w->comp_faces + w->comp_start[c];
    int32_t size = w->comp_start[c + 1] - w->comp_start[c];
    double centre[3];
    for (int k = 0; k < 3; k++)
        centre[k] = w->comp_area[c] > 0
                        ? w->comp_centre[3 * (size_t)c + (size_t)k] / w->comp_area[c]
                        : 0.0;
    int32_t source = faces_c[0];
    double best = INFINITY;
    for (int32_t i = 0; i < size; i++) {
        int32_t f = faces_c[i];
        const double *x = w->centroids + 3 * (size_t)f;
        double d2 = 0;
        for (int k = 0; k < 3; k++) d2 += (x[k] - centre[k]) * (x[k] - centre[k]);
        if (d2 < best) {
            best = d2;
            source = f;
        }
    }
    for (int32_t j = 0; j < w->k_comp[c]; j++) {
        tseg_mesh_int_fmm_run(fmm, &source, 1);
        w->src_comp[*s] = c;
        for (int32_t i = 0; i < size; i++) {
            int32_t f = faces_c[i];
            double d = tseg_mesh_int_fmm_face_distance(fmm, f);
            w->field_dist[*offset + (size_t)i] = d;
            if (d < w->min_dist[f]) {
                w->min_dist[f] = d;
                w->nearest[f] = *s;
            }
        }
        tseg_mesh_int_fmm_reset(fmm, &source, 1);
        *offset += (size_t)size;
        (*s)++;
        /* Next source: the face of this component farthest from all sources so far. */
        double far = -1;
        int32_t next = -1;
        for (int32_t i = 0; i < size; i++) {
            int32_t f = faces_c[i];
            if (w->min_dist[f] > far) {
                far = w->min_dist[f];
                next = f;
            }
        }
        if (next < 0 || !(far > 0)) break; /* every face is a source already */
        source = next;
    }
}

/* Voronoi cell weights (step 2), the quadrature (step 3) and the longest distance (step 4). */
static double quadrature(centricity_work *w, int32_t nf, int32_t n_used, double *out_centricity)
{
    for (int32_t f = 0; f < nf; f++)
        if (w->nearest[f] >= 0) w->cell_area[w->nearest[f]] += w->areas[f];
    for (int32_t k = 0; k < n_used; k++) {
        int32_t c = w->src_comp[k];
        if (w->comp_area[c] > 0) {
            w->src_weight[k] = w->cell_area[k] / w->comp_area[c];
        } else {
            int32_t members = 0;
            for (int32_t i = w->comp_start[c]; i < w->comp_start[c + 1]; i++)
                members += w->nearest[w->comp_faces[i]] == k;
            w->src_weight[k] = (double)members / (w->comp_start[c + 1] - w->comp_start[c]);
        }
    }
    for (int32_t f = 0; f < nf; f++)
        out_centricity[f] = 0.0;
    double longest = 0.0;
    size_t offset = 0;
    for (int32_t k = 0; k < n_used; k++) {
        int32_t c = w->src_comp[k];
        const int32_t *faces_c = w->comp_faces + w->comp_start[c];
        int32_t size = w->comp_start[c + 1] - w->comp_start[c];
        for (int32_t i = 0; i < size; i++) {
            double d = w->field_dist[offset + (size_t)i];
            if (!isfinite(d)) continue;
            out_centricity[faces_c[i]] += w->src_weight[k] * d;
            if (d > longest) longest = d;
        }
        offset += (size_t)size;
    }
    return longest;
}

/* The fields of the first n_fields sources of every component, per face (file comment). */
static void copy_fields(const centricity_work *w, int32_t nf, int32_t n_used, int n_fields,
                        double *out_fields)
{
    for (size_t i = 0; i < (size_t)n_fields * (size_t)nf; i++)
        out_fields[i] = INFINITY;
    size_t offset = 0;
    int32_t previous = -1, j = 0;
    for (int32_t k = 0; k < n_used; k++) {
        int32_t c = w->src_comp[k];
        j = c == previous ? j + 1 : 0;
        previous = c;
        const int32_t *faces_c = w->comp_faces + w->comp_start[c];
        int32_t size = w->comp_start[c + 1] - w->comp_start[c];
        if (j < n_fields)
            for (int32_t i = 0; i < size; i++)
                out_fields[(size_t)j * (size_t)nf + (size_t)faces_c[i]] =
                    w->field_dist[offset + (size_t)i];
        offset += (size_t)size;
    }
}

tseg_status tseg_geodesic_centricity(const tseg_mesh *mesh, const tseg_topology *topology,
                                     const tseg_geodesic_params *params, double *out_centricity,
                                     double *out_max_distance, tseg_error *err)
{
    return tseg_geodesic_centricity_fields(mesh, topology, params, out_centricity,
                                           out_max_distance, 0, NULL, err);
}

tseg_status tseg_geodesic_centricity_fields(const tseg_mesh *mesh, const tseg_topology *topology,
                                            const tseg_geodesic_params *params,
                                            double *out_centricity, double *out_max_distance,
                                            int n_fields, double *out_fields, tseg_error *err)
{
    tseg_geodesic_params defaults;
    tseg_mesh_int_fmm fmm;
    int have_fmm = 0;
    centricity_work w = {0};

    if (!params) {
        tseg_geodesic_params_init(&defaults);
        params = &defaults;
    }
    tseg_status rc = tseg_mesh_validate(mesh, "centricity", err);
    if (rc != TSEG_OK) return rc;
    if (!topology || !out_centricity || topology->n_faces != mesh->n_faces ||
        !topology->face_component)
        return tseg_error_set(err, TSEG_INVAL,
                              "centricity: missing output or a topology of "
                              "another mesh");
    if (n_fields < 0 || (n_fields > 0 && !out_fields))
        return tseg_error_set(err, TSEG_INVAL, "centricity: %d fields and no output for them",
                              n_fields);
    if (params->n_samples < 1 || params->n_samples > CENTRICITY_MAX_SAMPLES)
        return tseg_error_set(err, TSEG_INVAL, "centricity: n_samples %d not in 1..%d",
                              params->n_samples, CENTRICITY_MAX_SAMPLES);

    const int32_t nf = mesh->n_faces, nc = topology->n_components;
    if (group_components(mesh, topology, &w) != TSEG_OK) goto nomem;
    if (tseg_mesh_int_fmm_init(&fmm, mesh, topology) != TSEG_OK) goto nomem;
    have_fmm = 1;
    if (allocate_sources(nf, nc, params->n_samples, &w) != TSEG_OK) goto nomem;
    int32_t s = 0;
    size_t offset = 0;
    for (int32_t c = 0; c < nc; c++) sample_component(&w, &fmm, c, &s, &offset);
    double longest = quadrature(&w, nf, s, out_centricity);
    if (n_fields > 0) copy_fields(&w, nf, s, n_fields, out_fields);
    if (out_max_distance) *out_max_distance = longest;
    goto done;

nomem:
    rc = tseg_error_set(err, TSEG_NOMEM, "centricity: out of memory for %d faces",
                        (int)mesh->n_faces);
done:
    if (have_fmm) tseg_mesh_int_fmm_free(&fmm);
    work_free(&w);
    return rc;
}
