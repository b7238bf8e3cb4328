/*
 * transfer_params.c - the one table of the transfer's tunables: key, type, segmentation and
 * labeling defaults, range, one-line meaning and where it comes from. The params_init
 * functions, the range check, `--param KEY=VALUE` parsing and `transeg params` all read it;
 * no default is written anywhere else. What was measured for each value: bench/RESULTS.md;
 * every departure from the paper: docs/DESIGN.md.
 *
 * Settings that never change are constants in the file that uses them (sparse.c's path
 * steps, label.c's 1e3 of Eq. 7, the registration's point counts in segment_int.h); the
 * describe parameters are the ingest's (the stored descriptors must match) and not tunable.
 */
#include "segment_int.h"

#include <assert.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static_assert(sizeof(tseg_auto_k) == sizeof(int), "auto_k is stored as an int");

#define P(key, type, field, value, label_value, min, max, doc, section)                            \
    {                                                                                              \
        key, TSEG_PARAM_##type, offsetof(tseg_transfer_params, field), value, label_value, min,    \
            max, doc, section                                                                      \
    }

static const tseg_param_info param_table[] = {
    /* retrieval */
    P("n_retrieve", INT, n_retrieve, 10, 10, 1, 1000, "shapes retrieved", "Sec. 3"),
    P("category_retrieval", BOOL, category_retrieval, 0, 1, 0, 1,
      "keep only the nearest usable shape's category", "DESIGN: category retrieval"),
    P("unexplained_quantile", DOUBLE, unexplained_quantile, 0.99, 0.99, 0, 1,
      "warn when the nearest shape is beyond this quantile of NN distances (0 never)",
      "DESIGN: unexplained-mesh warning"),
    /* candidates */
    P("k_low", DOUBLE, k_low, 0.5, 0.5, 0.01, 100, "lowest target k as a factor of k_q", "Sec. 3"),
    P("k_high", DOUBLE, k_high, 1.5, 1.5, 0.01, 100, "highest target k as a factor of k_q",
      "Sec. 3"),
    P("patches.target_patches", INT, patches.target_patches, TSEG_PATCHES_TARGET,
      TSEG_PATCHES_TARGET, 1, 1000000, "patches of the initial over-segmentation", "Sec. 3"),
    P("candidates.cuts_per_k", INT, candidates.cuts_per_k, TSEG_CUTS_PER_K, TSEG_CUTS_PER_K, 1,
      100000, "randomized cuts per target k", "Sec. 3"),
    P("cut_prior_power", DOUBLE, cut_prior_power, 0.5, 0, 0, 100,
      "randomized cuts on edge weights x cut-likelihood ratio^-power (0 off)", "DESIGN: cut prior"),
    P("min_component_fraction", DOUBLE, min_component_fraction, 0.005, 0.005, 0, 1,
      "labeling: smallest label component kept, as a fraction of the area",
      "DESIGN: label components"),
    /* scoring */
    P("sparse.ridge", DOUBLE, sparse.ridge, 0.01, 0.01, 0, 1000,
      "L2 pruning ridge, as a fraction of the mean eigenvalue of X X^T", "Sec. 4.1"),
    P("sparse.keep_fraction", DOUBLE, sparse.keep_fraction, 0.1, 0.1, 0, 1,
      "fraction of the candidates the L2 pruning keeps", "Sec. 4.1"),
    P("sparse.keep_min", INT, sparse.keep_min, 50, 50, 0, 1000000000,
      "candidates the L2 pruning keeps at least", "Sec. 4.1"),
    P("sparse.lambda", DOUBLE, sparse.lambda, 0.02, 0.02, 0, 1000, "Eq. 1 lambda",
      "Sec. 4.1, Eq. 1"),
    /* selection */
    P("auto_k", AUTO_K, auto_k, TSEG_AUTO_K_BOUNDED, TSEG_AUTO_K_RETRIEVED, 0, 2,
      "automatic k: eq2, bounded (Eq. 2 within [k_low, k_high] k~) or retrieved (k_scale k~)",
      "DESIGN: automatic k"),
    P("k_scale", DOUBLE, k_scale, 1, 1.5, 0.01, 100, "auto_k retrieved: k = round(k_scale k~)",
      "DESIGN: automatic k"),
    P("select.alpha", DOUBLE, select.alpha, 1.5, 1.5, -1e9, 1e9, "Eq. 2 reward per segment",
      "Sec. 4.2, Eq. 2"),
    P("select.error_weight", DOUBLE, select.error_weight, 600, 600, 0, 1e12,
      "scale of the energies against alpha", "DESIGN: area-weighted energies"),
    P("select.time_limit", DOUBLE, select.time_limit, 5, 5, 0.001, 86400,
      "selection ILP time limit (s)", "Sec. 4.2"),
    P("boundary_weight", DOUBLE, boundary_weight, 0.05, 0.05, 0, 1e6,
      "boundary term: weight of the rarely cut boundary length (0 off)", "DESIGN: boundary term"),
    P("boundary_k_factor", DOUBLE, boundary_k_factor, 1.5, 0, 0, 1000,
      "boundary term: P(e) from cuts into at most f k~ segments (0 all)", "DESIGN: boundary term"),
    P("boundary_prior_weight", DOUBLE, boundary_prior_weight, 0.4, 0.4, 0, 1e6,
      "reward per mean cut-likelihood ratio along a segment's boundary (0 off)",
      "DESIGN: boundary prior"),
    P("boundary_prior_alpha", DOUBLE, boundary_prior_alpha, 0.4, 0.4, -1e9, 1e9,
      "Eq. 2 alpha while the boundary prior is on", "DESIGN: boundary prior"),
    P("boundary_prior_smoothing", DOUBLE, boundary_prior_smoothing, 0.002, 0.002, 0, 1e6,
      "boundary prior: cell smoothing per retrieved shape", "DESIGN: boundary prior"),
    P("contrast_weight", DOUBLE, contrast_weight, 1.5, 1.5, 0, 1e6,
      "reward per thickness contrast of a segment against its surroundings (0 off)",
      "DESIGN: thickness contrast"),
    /* large meshes */
    P("proxy_above", INT, proxy_above, 200000, 200000, 0, 2000000000,
      "meshes of more faces are segmented on a decimated proxy (0 never)",
      "DESIGN: large meshes"),
    P("proxy_faces", INT, proxy_faces, 20000, 20000, 100, 2000000000,
      "faces of the decimated proxy", "DESIGN: large meshes"),
    /* labeling */
    P("label.nonadjacent_penalty", DOUBLE, label.nonadjacent_penalty, 1, 1, 0, 1e6,
      "Eq. 7 W_ij^pq for labels never adjacent in the database", "Sec. 4.3, Eq. 7"),
    P("label.count_penalty", DOUBLE, label.count_penalty, 0.5, 0.5, 0, 1e6,
      "cost per segment beyond a label's most components in one shape (0 off)",
      "DESIGN: label counts"),
    P("label.position_weight", DOUBLE, label.position_weight, 1, 1, 0, 1e6,
      "weight of the centricity position values in the label codes (0 off)",
      "DESIGN: position values"),
    P("label.relation_weight", DOUBLE, label.relation_weight, 10, 10, 0, 1e6,
      "relational term: part-distance agreement with the retrieved shapes (0 off)",
      "DESIGN: relational term"),
    P("label.relation_min_segments", INT, label.relation_min_segments, 4, 4, 0, 1000000000,
      "relational term only for labelings of at least this many segments",
      "DESIGN: relational term"),
    P("label.sibling_ratio", DOUBLE, label.sibling_ratio, 1, 1, 0, 1e6,
      "look-alike labels are siblings within this distance ratio (0 off)",
      "DESIGN: sibling labels"),
    P("label.sibling_cost", DOUBLE, label.sibling_cost, 1, 1, 0, 1e6,
      "unary cost of an opened sibling label", "DESIGN: sibling labels"),
    P("label.sibling_min_group", INT, label.sibling_min_group, 3, 3, 0, 1000000000,
      "siblings open only in groups of at least this many look-alikes", "DESIGN: sibling labels"),
    P("label.nearest_tau", DOUBLE, label.nearest_tau, 0.25, 0.25, 1e-9, 1e6,
      "softness of the nearest-part votes", "DESIGN: nearest-part votes"),
    P("label.nearest_mix", DOUBLE, label.nearest_mix, 0.5, 0.5, 0, 1,
      "weight of the nearest-part votes against Eq. 7's costs", "DESIGN: nearest-part votes"),
    P("label.nearest_floor", DOUBLE, label.nearest_floor, 0.3, 0.3, 0, 1,
      "vote share that opens a label outside Eq. 7's two", "DESIGN: nearest-part votes"),
    P("label.spatial_weight", DOUBLE, label.spatial_weight, 0.5, 0.5, 0, 1,
      "weight of the rigid-registration votes in the unary (0 off)", "DESIGN: registration votes"),
    P("label.spatial_tau", DOUBLE, label.spatial_tau, 0.2, 0.2, 0, 1e6,
      "registration vote softness (0: the best-fitting shape alone)", "DESIGN: registration votes"),
    P("label.spatial_floor", DOUBLE, label.spatial_floor, 0.3, 0.3, 0, 1,
      "registration vote share that opens a label", "DESIGN: registration votes"),
    P("label.spatial_refine", DOUBLE, label.spatial_refine, 0.7, 0.7, 0, 1,
      "patch relabeling share after the ILP (0 off, else above 0.5)", "DESIGN: registration votes"),
    P("label.time_limit", DOUBLE, label.time_limit, 2, 2, 0.001, 86400,
      "labeling ILP time limit (s)", "Sec. 4.3"),
};

#define N_PARAMS ((int32_t)(sizeof param_table / sizeof param_table[0]))

static const char *const auto_k_names[] = {"eq2", "bounded", "retrieved"};

int32_t tseg_transfer_param_count(void)
{
    return N_PARAMS;
}

const tseg_param_info *tseg_transfer_param_at(int32_t i)
{
    return i >= 0 && i < N_PARAMS ? &param_table[i] : NULL;
}

const tseg_param_info *tseg_transfer_param_find(const char *key, size_t key_len)
{
    for (int32_t i = 0; key && i < N_PARAMS; i++)
        if (strlen(param_table[i].key) == key_len && !strncmp(param_table[i].key, key, key_len))
            return &param_table[i];
    return NULL;
}

const char *tseg_auto_k_name(int value)
{
    return value >= 0 && value < 3 ? auto_k_names[value] : "?";
}

double tseg_transfer_param_get(const tseg_transfer_params *params, const tseg_param_info *info)
{
    const char *field = (const char *)params + info->offset;
    if (info->type == TSEG_PARAM_DOUBLE) {
        double v;
        memcpy(&v, field, sizeof v);
        return v;
    }
    if (info->type == TSEG_PARAM_AUTO_K) {
        int v;
        memcpy(&v, field, sizeof v);
        return v;
    }
    int32_t v;
    memcpy(&v, field, sizeof v);
    return v;
}

static void param_put(tseg_transfer_params *params, const tseg_param_info *info, double value)
{
    char *field = (char *)params + info->offset;
    if (info->type == TSEG_PARAM_DOUBLE) {
        memcpy(field, &value, sizeof value);
    } else if (info->type == TSEG_PARAM_AUTO_K) {
        int v = (int)value;
        memcpy(field, &v, sizeof v);
    } else {
        int32_t v = (int32_t)value;
        memcpy(field, &v, sizeof v);
    }
}

/* Fill every table key from its segmentation (use_label 0) or labeling default. */
static void apply_defaults(tseg_transfer_params *params, int use_label)
{
    for (int32_t i = 0; i < N_PARAMS; i++)
        param_put(params, &param_table[i],
                  use_label ? param_table[i].label_value : param_table[i].value);
}

void tseg_transfer_params_init(tseg_transfer_params *params, uint64_t seed)
{
    memset(params, 0, sizeof *params);
    params->task = TSEG_TASK_SEGMENT;
    tseg_describe_params_init(&params->describe);
    tseg_patch_params_init(&params->patches);
    tseg_candidate_params_init(&params->candidates);
    apply_defaults(params, 0);
    /* Not a tunable of the method (the results do not depend on it), so not in the table:
       worker threads inside one transfer, both cores of a small machine. */
    params->threads = TSEG_TRANSFER_THREADS;
    /* Distinct streams per stage, all from the one seed. */
    params->describe.seed = seed ^ 0x9e3779b97f4a7c15ULL;
    params->describe.sdf.seed = seed ^ 0xbf58476d1ce4e5b9ULL;
    params->describe.geodesic.seed = seed ^ 0x94d049bb133111ebULL;
    params->patches.seed = seed ^ 0x2545f4914f6cdd1dULL;
    params->candidates.seed = seed ^ 0x5851f42d4c957f2dULL;
}

void tseg_transfer_params_for_labeling(tseg_transfer_params *params)
{
    params->task = TSEG_TASK_LABEL;
    apply_defaults(params, 1);
}

void tseg_sparse_params_init(tseg_sparse_params *params)
{
    tseg_transfer_params all;
    tseg_transfer_params_init(&all, 0);
    *params = all.sparse;
}

void tseg_select_params_init(tseg_select_params *params)
{
    tseg_transfer_params all;
    tseg_transfer_params_init(&all, 0);
    *params = all.select;
}

void tseg_label_params_init(tseg_label_params *params)
{
    tseg_transfer_params all;
    tseg_transfer_params_init(&all, 0);
    tseg_transfer_params_for_labeling(&all);
    *params = all.label;
}

static tseg_status check_value(const tseg_param_info *info, double v, tseg_error *err)
{
    if (!isfinite(v) || v < info->min || v > info->max)
        return tseg_error_set(err, TSEG_INVAL, "parameter %s = %g is outside [%g, %g]", info->key,
                              v, info->min, info->max);
    if (info->type != TSEG_PARAM_DOUBLE && v != floor(v))
        return tseg_error_set(err, TSEG_INVAL, "parameter %s = %g is not an integer", info->key, v);
    if (!strcmp(info->key, "label.spatial_refine") && v != 0 && !(v > 0.5))
        return tseg_error_set(err, TSEG_INVAL,
                              "parameter label.spatial_refine = %g must be 0 or above 0.5", v);
    return TSEG_OK;
}

tseg_status tseg_transfer_params_check(const tseg_transfer_params *params, tseg_error *err)
{
    if (params->task != TSEG_TASK_SEGMENT && params->task != TSEG_TASK_LABEL)
        return tseg_error_set(err, TSEG_INVAL, "parameters: unknown task %d", (int)params->task);
    for (int32_t i = 0; i < N_PARAMS; i++) {
        tseg_status rc =
            check_value(&param_table[i], tseg_transfer_param_get(params, &param_table[i]), err);
        if (rc != TSEG_OK) return rc;
    }
    if (params->select.fixed_k < 0)
        return tseg_error_set(err, TSEG_INVAL, "parameters: fixed k %d is negative",
                              (int)params->select.fixed_k);
    return TSEG_OK;
}

/* A number or, for auto_k, a mode name; NAN when the text is neither. */
static double parse_value(const tseg_param_info *info, const char *text)
{
    if (info->type == TSEG_PARAM_AUTO_K)
        for (int k = 0; k < 3; k++)
            if (!strcmp(text, auto_k_names[k])) return k;
    if (!*text) return NAN;
    errno = 0;
    char *end = NULL;
    double v = strtod(text, &end);
    if (errno != 0 || !end || *end != '\0') return NAN;
    return v;
}

tseg_status tseg_transfer_param_assign(tseg_transfer_params *params, const char *assignment,
                                       tseg_error *err)
{
    const char *eq = assignment ? strchr(assignment, '=') : NULL;
    if (!eq)
        return tseg_error_set(err, TSEG_INVAL, "--param '%s': expected key=value",
                              assignment ? assignment : "");
    const tseg_param_info *info = tseg_transfer_param_find(assignment, (size_t)(eq - assignment));
    if (!info)
        return tseg_error_set(err, TSEG_INVAL, "--param '%s': unknown key (see 'transeg params')",
                              assignment);
    double v = parse_value(info, eq + 1);
    if (isnan(v))
        return tseg_error_set(err, TSEG_INVAL, "--param '%s': '%s' is not a %s", assignment, eq + 1,
                              info->type == TSEG_PARAM_AUTO_K ? "mode (eq2, bounded, retrieved)"
                                                              : "number");
    tseg_status rc = check_value(info, v, err);
    if (rc != TSEG_OK) return rc;
    param_put(params, info, v);
    return TSEG_OK;
}
