/*
 * pipeline.c - the segment transfer: query preparation, retrieval of the top-k database
 * shapes and their segments, patches, randomized-cut candidates, candidate descriptors,
 * L2/L1 scoring, the selection ILP and the labeling ILP, as separate stages whose results
 * stay in a tseg_transfer.
 *
 * Invariants: tx->face_segment is in the mesh's original face order; candidate indices refer
 * to tx->candidates; selection indices are candidate indices; column indices refer to
 * tx->segments (X of Eq. 1) and column_labels maps them to local labels 0..n_labels-1 whose
 * store ids are label_global. Warnings raised by any stage are kept in tx->warnings (the
 * first TSEG_TRANSFER_MAX_WARNINGS) and forwarded to the caller's reporter.
 *
 * What X holds (segmentation): the segments of the retrieved shapes' human segmentations
 * whose segment count equals that shape's mode count (columns_mode_only). With all ~110
 * human segmentations of the top 10, some annotator's segmentation contains nearly any
 * plausible piece, every candidate reconstructs (E within 0.5% of lambda) and the scores
 * carry no information: the query's own human segments then sat at the 46th percentile of
 * the candidates' energies. The consensus columns made E informative (fixed-k RI on 19 PSB
 * models 0.179 -> 0.133). Labeling instead uses the connected components of the retrieved
 * shapes' labels (label_components, tseg_transfer_params_for_labeling): the stored labeled
 * segments are one per label (both arms together), which no connected candidate resembles.
 * (infer_column_labels can still label human columns from the same shape's labels.) With
 * label.category_vote the label stage re-solves the segments' codes over the columns of one
 * retrieved category (label_category_columns; measurements in label.c).
 *
 * Selection energies (energy_area_power = 1): candidate i costs (area_i / area) * E_i, so a
 * cover's cost is the area-weighted reconstruction error of the surface. With the paper's
 * unweighted sum, covers of small well-reconstructed pieces plus one big leftover win; a
 * power below 1 makes that worse (concave), above 1 forces equal areas. Fixed-k RI on 19
 * models: p = 0: 0.133, 0.5: 0.216, 1: 0.126, 2: 0.186.
 *
 * Automatic k (auto_k): with area weights the Eq. 2 reward alpha always pushes k to the
 * largest cover, and without them no single threshold alpha / w worked across PSB models (the
 * best one varied tenfold and small ones collapse to k = 1, RI 0.7). The retrieved shapes'
 * segment counts are the available evidence (Sec. 3 already uses them for the candidates):
 * k~ = rank-weighted mean of their mode counts, then Eq. 5 (the default until the boundary
 * term below made Eq. 2 within [0.5 k~, 1.5 k~] better). On 57 leave-one-out models the
 * RI at k~ was 0.145, at the mode of the model's own human counts 0.149, at the per-model
 * best k 0.113. Eq. 2 proper stays available (auto_k = TSEG_AUTO_K_EQ2, optionally bounded).
 *
 * Boundary term (boundary_weight, an extension of Eq. 2): candidate i costs
 *   (area_i / area) E_i + gamma B_i,  B_i = sum_{e in boundary(i)} len(e) (1 - P(e)) / L,
 * where e runs over the patch-graph edges leaving i, L is the total patch-graph edge length
 * and P(e) is the fraction of the generated segmentations (randomized cuts and
 * highest-min-cut, Sec. 3) that cut e - the partition function of Golovinskiy & Funkhouser
 * 2008 over our segmentations. A cover pays 2 gamma times the normalised length of its
 * boundary that the randomized cuts rarely agree on, so parts whose boundary runs where the
 * cuts concentrate (concave creases) are preferred; E alone hardly ranks the query's own
 * human segments (~41st percentile). It also gives Eq. 2 the counterweight it lacked: every
 * extra segment adds boundary, so the alpha reward no longer always drives k to the largest
 * cover. Measured, 57 PSB models (3 per category) leave-one-out, 1-RI (bench segment):
 *   k = mode of the human counts (Eq. 5): gamma 0: 0.142, 0.003: 0.137, 0.005: 0.133,
 *     0.01: 0.133, 0.02: 0.133, 0.03: 0.137, 0.05: 0.137, 0.1: 0.141, boundary only
 *     (gamma 100): 0.160; at 0.01 (1 - P)^2: 0.133, ^0.5: 0.136, length only: 0.146;
 *   automatic k, Eq. 5 with k = k~ (the previous default): gamma 0: 0.142, 0.01: 0.141
 *     (k~ - 1: 0.182, k~ + 1: 0.140, k~ + 2: 0.141, k~ + 3: 0.154);
 *   automatic k, Eq. 2 bounded to [round(0.5 k~), round(1.5 k~)] (TSEG_AUTO_K_BOUNDED),
 *     (gamma, alpha / w * 60): (0.01, 0.03) 0.133, (0.015, 0.045) 0.130, (0.02, 0.05) 0.127,
 *     (0.03, 0.06) 0.126, (0.05, 0.1) 0.125, (0.05, 0.15) 0.125, (0.1, 0.3) 0.134,
 *     (0.2, 0.4) 0.135; at (0.05, 0.1): (1 - P)^0.75 0.139, ^0.5 0.151, ^1.5 (gamma 0.02)
 *     0.143, area power 1.5 0.145; Eq. 2 unbounded (auto_k = 0) at best 0.129 (0.03, 0.06)
 *     with k off the human mode by 4.7 on average (3.1 bounded). The bounded choice lands
 *     on the upper bound for ~60% of the models: over-segmenting costs 1-RI less than
 *     under-segmenting, but k~ + 1 or + 2 alone does not give the gain, the ILP's choice does.
 * Default gamma = 0.05, auto_k = bounded, alpha / w = 0.15 / 60 (alpha 1.5, w 600): 0.1 / 60
 * scores the same on PSB but gives test_pipeline.c's synthetic cross a wrong 5-segment cover
 * (1-RI 0.22, against 0.11 with 6 segments at 0.15 / 60).
 * Not helping on top of it (bounded Eq. 2): L2 pruning keeping 20% (0.133 against 0.127 at
 * gamma 0.02) or 5% (0.129); context block weight 1.5 / 2 (0.132 / 0.135 against 0.125);
 * on 41 of the models at gamma 0.02 (0.111 there): lambda 0.005 / 0.08 and standardize
 * (within 0.001), context weight 0.5 (0.124), SDF weight 2 (0.124), D2 weight 2 (0.115),
 * ridge 0.1 (0.124) or 0.001 (0.115).
 *
 * What the candidates allow (2026-12-17, `bench segment --oracle`: the kept candidates scored
 * by their Rand disagreement with the model's own human segmentations, same k bounds): 1-RI
 * 0.094 on the 57-model subset (0.079 over all candidates, not only the kept 20%), against
 * 0.149 selected by the costs above. The selection costs, not the candidates, lose most.
 * Consensus selection (params.consensus, segment/consensus.c: each candidate's expected Rand
 * disagreement with the generated segmentations, weighted by their L2 reconstruction error),
 * full PSB, leave-one-out, bounded k: alone 0.155 at T = 1 (0.157 at T = 2; the subset had
 * shown 0.134: tables' tops are cut in halves, Table 0.221 -> 0.307, Cup 0.167 -> 0.240),
 * added to the Eq. 2 cost (consensus 2) 0.1455 at weight 3, 0.1458 at 10, against 0.1460:
 * off.
 * The boundary term's P(e) from the cuts of at most f k~ segments only (boundary_k_factor;
 * the randomized cuts run up to 1.5 k_q for every retrieved count k_q, and the cuts into more
 * segments than the selection may keep had to split something: a table top), full PSB, same
 * runs: f = 1 / 1.25 / 1.5: 1-RI 0.1451 / 0.1439 / 0.1433 against 0.1460 with every cut
 * (Table 0.221 -> 0.100, Chair 0.104 -> 0.097; Mech 0.200 -> 0.235, Fourleg 0.240 ->
 * 0.247); 1.25 with gamma 0.1: 0.176 (too few segments). Default f = 1.5, the bounded Eq. 2's
 * own upper bound.
 *
 * Boundary prior (boundary_prior_weight; describe/boundary.c; load_boundary_prior,
 * boundary_prior_scores): the partition function above only says where our own randomized
 * cuts agree. Where the humans of similar shapes cut is stored at ingest: per human
 * segmentation, over 288 edge cells (dihedral angle x shape diameter x centricity, all
 * pose-oblivious), the mesh's edge length and the cut length per cell. For a query the top
 * 10's statistics give each cell a cut likelihood ratio P(c) / p0 (smoothed towards the overall
 * rate p0), and candidate i's cost becomes
 *   w ((area_i / area) E_i + gamma B_i) - alpha' - beta r_i,
 * r_i the length-weighted mean ratio along its boundary (0 for a whole component): a segment
 * pays off when its boundary runs where such shapes are cut. Where the oracle selection beat
 * ours by more than 0.01 at the same k (147 of 380 models) its cover had the higher
 * partition-function cost B in 139 and the less concentrated areas in 116: the humans' cuts
 * are not where our cuts agree. Chosen offline (throwaway dumps of every kept candidate's cost
 * terms and its exact Rand disagreement, the ILP re-solved in a loop; two folds by model id):
 * coordinate searches with the prior's terms, run on one fold, also gained on the other
 * (0.1417 -> 0.1317 and 0.1449 -> 0.1421); beta 0.4, alpha' 0.75 were then picked on a grid
 * over all models, where both folds gain alike (0.1417 -> 0.1285, 0.1449 -> 0.1258);
 * measured with this code: full PSB leave-one-out 1-RI
 * 0.1433 -> 0.1268 (CD 0.280 -> 0.212, GCE 0.110 -> 0.100; Bearing 0.192 -> 0.096, Mech 0.235
 * -> 0.172, Octopus 0.049 -> 0.031; Chair 0.097 -> 0.118, Table 0.100 -> 0.125 lose). Offline,
 * not better (within 0.001-0.003, both folds): smoothing 0.0005 / 0.008, 10 centricity or 10
 * shape-diameter or 12 angle bins, the top 3 or 5 shapes only, the mean log ratio, the
 * fraction of the boundary above ratio 2, the weakest patch edge, or re-weighting the other
 * terms (area concentration, consensus, nearest parts, L2 error) around the new optimum; k
 * bounds 1.25 / 1.75 k~ worse. Labeling (fixed k = k~, so only beta acts) with the same
 * weight: 79.87% -> 80.34%, kept on.
 *
 * Cut prior (cut_prior_power gamma; cut_prior_weights): the same ratios steer the candidates.
 * The randomized cuts run on the patch graph with each edge's weight times r^-gamma (r its
 * mean ratio), so cuts where the retrieved shapes' humans cut are cheaper; the selection
 * still sees the original graph. Full PSB leave-one-out (2026-12-18, `transeg bench segment
 * /work/db/psb5.db --json --per-model -q`; folds = odd / even model ids, chosen on neither):
 * 1-RI 0.1268 -> 0.1169 at gamma 0.5 (the first value tried; folds 0.1285 -> 0.1180, 0.1251
 * -> 0.1158; CD 0.212 -> 0.186; Cup 0.162 -> 0.123, Glasses 0.141 -> 0.099, Plier 0.092 ->
 * 0.073, Bird 0.118 -> 0.094; Bearing 0.096 -> 0.115 loses), 0.1176 at gamma 1 (folds
 * 0.1146 / 0.1206). Default 0.5. The same on the patches' face graph (patch_prior_power, on
 * top of it): 0.1166 at 0.5, one fold better (0.1133), the other worse (0.1200): off.
 *
 * Thickness contrast (contrast_weight beta_c; contrast_scores): cost - beta_c c_i with c_i the
 * |difference| of the candidate's area-weighted mean log shape diameter and that of the
 * patches just outside it. Found with the offline dump (every kept candidate's terms and
 * exact Rand disagreement, the ILP re-solved in a loop): coordinate searches on either fold
 * picked it, at the same weight, among their largest steps (0.1275 -> 0.1265, 0.1249 ->
 * 0.1231); beta_c 1.5 with Eq. 2's alpha' 0.75 -> 0.4 was then the best point of a grid over
 * all models (both folds gaining: 0.1285 -> 0.1265, 0.1251 -> 0.1218), so chosen on the
 * models it is measured on.
 * Measured with this code on top of the cut prior: 0.1169 -> 0.1145 (folds 0.1180 -> 0.1157,
 * 0.1158 -> 0.1132), as the dump of the cut-prior candidates had predicted (0.1145). Other
 * thickness terms offline (the length-weighted contrast along the boundary, the candidate's
 * internal spread, the extremes along the boundary, area-weighted forms, a cap) did not gain
 * on both folds.
 *
 * References: method paper Sec. 3 (top 10 retrieval, k in [0.5 k_q, 1.5 k_q], 80 cuts per
 * k), Sec. 4.1-4.3 (Eq. 1-8); tseg_oversegment.h for the patch and candidate stages.
 */
#include "tseg_segment.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const stage_names[TSEG_STAGE_COUNT] = {
    "prepare", "retrieve", "patches", "candidates", "describe", "score", "select", "label"};

const char *tseg_transfer_stage_name(tseg_transfer_stage stage)
{
    if ((int)stage < 0 || stage >= TSEG_STAGE_COUNT) return "unknown";
    return stage_names[stage];
}

void tseg_transfer_params_init(tseg_transfer_params *params, uint64_t seed)
{
    memset(params, 0, sizeof *params);
    params->n_retrieve = 10; /* Sec. 3: "The shapes ranked in top 10" */
    /* A sphere against the PSB: nearest distance 0.827, the stored shapes' 0.99 quantile
       0.647 (`transeg segment`, `transeg query`); by definition about 1% of the stored
       shapes themselves would warn in leave-one-out. */
    params->unexplained_quantile = 0.99;
    params->category_retrieval = 0;
    /* Category check (tseg_transfer_params): on the 194 leave-one-out PSB models whose top
       10 hold several categories the best-reconstructed category was the model's own for 159
       (132 with one shape per category), the nearest shape's for 172; recognition 74.5% ->
       71.6% on them (bench/RESULTS.md). Off. */
    params->category_check = 0;
    params->category_rank = 0;
    params->category_check_shapes = 0;
    params->category_shape_limit = 0;
    params->kind_mask = 1u << TSEG_SEGMENTATION_HUMAN;
    params->infer_column_labels = 1;
    params->k_low = 0.5; /* Sec. 3: range {0.5 k_q, 1.5 k_q} */
    params->k_high = 1.5;
    params->max_k = 0;
    params->ks_from_modes = 1;
    params->columns_mode_only = 1;
    params->label_components = 0;
    params->min_component_fraction = 0.005;
    params->energy_quantile = 0.0;
    params->energy_area_power = 1.0;
    /* Boundary term and automatic k: measurements in the file comment. */
    params->boundary_weight = 0.05;
    params->boundary_power = 1.0;
    /* P(e) from the cuts of at most 1.5 k~ segments, the bounded Eq. 2's upper bound (the
       cuts for larger k~ of other retrieved shapes had to split something: a table top);
       full PSB 1-RI 0.1460 (all cuts) -> 0.1451 / 0.1439 / 0.1433 at 1 / 1.25 / 1.5 (file
       comment). */
    params->boundary_k_factor = 1.5;
    /* Boundary prior (describe/boundary.c, load_boundary_prior, boundary_prior_scores):
       measurements in the file comment. */
    params->boundary_prior_weight = 0.4;
    params->boundary_prior_alpha = 0.4;
    params->boundary_prior_smoothing = 0.002;
    /* Cut prior and thickness contrast: measurements in the file comment. */
    params->cut_prior_power = 0.5;
    params->contrast_weight = 1.5;
    params->patch_prior_power = 0.0;
    params->consensus = 0;
    params->consensus_temperature = 1.0;
    params->consensus_theta = 0.5;
    params->consensus_weight = 1.0;
    params->k_scale = 1.0;
    params->k_rank_power = 1.0;
    params->auto_k = TSEG_AUTO_K_BOUNDED;
    tseg_describe_params_init(&params->describe);
    tseg_patch_params_init(&params->patches);
    tseg_candidate_params_init(&params->candidates);
    tseg_sparse_params_init(&params->sparse);
    tseg_select_params_init(&params->select);
    /* The Eq. 2 threshold for the area-weighted cost with the boundary term: alpha / w =
       1.5 / 600 = 1/400 (file comment); select.c's w = 60 is for unweighted energies. */
    params->select.error_weight = 600.0;
    tseg_label_params_init(&params->label);
    /* Distinct streams per stage, all from the one seed. */
    params->describe.seed = seed ^ 0x9e3779b97f4a7c15ULL;
    params->describe.sdf.seed = seed ^ 0xbf58476d1ce4e5b9ULL;
    params->describe.geodesic.seed = seed ^ 0x94d049bb133111ebULL;
    params->patches.seed = seed ^ 0x2545f4914f6cdd1dULL;
    params->candidates.seed = seed ^ 0x5851f42d4c957f2dULL;
}

void tseg_transfer_params_for_labeling(tseg_transfer_params *params)
{
    /* X = the connected components of the retrieved shapes' labels (see
       build_label_components); shapes without labels are not retrieved. Automatic k is
       k~ itself (TSEG_AUTO_K_RETRIEVED), not the segmentation's bounded Eq. 2: full labeled-PSB
       leave-one-out (/work/db/psb2.db, `transeg bench label`) 70.8% with k~, 69.1% with the
       bounded Eq. 2, although the 57-model subset had pointed the other way (0.746 / 0.757). */
    params->auto_k = TSEG_AUTO_K_RETRIEVED;
    /* The boundary term's P(e) from every cut, as measured for labeling (the low-k P(e) of
       the segmentation default was measured there at 1.25 k~ only: bench/RESULTS.md). */
    params->boundary_k_factor = 0.0;
    /* The boundary prior stays on (weight 0.4 as for segmentation, not tuned here): full
       labeled-PSB leave-one-out 79.87% -> 80.34% (Fourleg 67.8 -> 71.2%, Ant 88.2 -> 91.0%,
       Armadillo 68.5 -> 70.3%; Bearing 83.0 -> 81.0%; bench/RESULTS.md). */
    /* The cut prior off, the thickness contrast on (1.5, as for segmentation, not tuned here;
       with k fixed alpha does not act). Full labeled-PSB leave-one-out (2026-12-18,
       `transeg bench label /work/db/psb5.db --param ...`, bench/RESULTS.md): 80.34% without
       either, 80.14% with both (Ant 91.0 -> 96.7%, Airplane 81.9 -> 85.6%; Bust 46.8 ->
       40.3%, Table 98.5 -> 93.3%), 79.21% with the cut prior alone, 80.46% with the contrast
       alone (42 models up, 31 down; Ant 91.0 -> 96.7%, Teddy 94.2 -> 96.1%; Armadillo 70.3 ->
       66.5%, Human 71.6 -> 69.6%). The bound falls with the contrast alone (90.5% -> 90.45%)
       and rises with both (90.9%): the cut prior's candidates fit the human segmentations,
       not the labeled parts. */
    params->cut_prior_power = 0.0;
    /* k = 1.5 k~ (k_scale): with the registration votes (label.spatial_weight) smaller
       segments are labeled from where they lie, so a finer segmentation loses fewer part
       boundaries; 76-model screen 82.5% -> 84.7% (2 k~ 82.7%; label.c). */
    params->k_scale = 1.5;
    /* Category consensus (category_retrieval): of the top 10, only the shapes of the nearest
       one's stored category. Full labeled-PSB leave-one-out 76.2% -> 78.3% (91 models up, 32
       down; Bearing 74 -> 81%, Octopus 88 -> 96%, Bird 73 -> 81%). Refilling to ten shapes
       of that category from farther down the ranking gave 76.7%: the PSB's bearings and
       busts are labeled differently from one model to the next, and the far ones outvoted
       the near twin. A rank-weighted vote (weight (rank + 1)^-p over the top 10) picks the
       right category less often than the nearest shape alone: offline on the stored
       signatures (leave-one-out, mean of the category means) 0.889 / 0.908 / 0.934 at
       p = 0 / 0.5 / 1 against 0.942. Segmentation keeps the plain top 10 (1-RI 0.1476
       either way, 0.1469 with the refill; bench/RESULTS.md). */
    params->category_retrieval = 1;
    params->kind_mask = 1u << TSEG_SEGMENTATION_LABELS;
    params->label_components = 1;
    params->infer_column_labels = 0;
}

/* --------------------------------------------------------------- warnings and timing */

typedef struct stage_reporter {
    tseg_reporter rep; /* what the stage functions receive */
    tseg_transfer *tx;
    const tseg_reporter *outer;
} stage_reporter;

static void add_warning(tseg_transfer *tx, const char *msg)
{
    if (tx->n_warnings >= TSEG_TRANSFER_MAX_WARNINGS) return;
    snprintf(tx->warnings[tx->n_warnings], TSEG_TRANSFER_WARNING_SIZE, "%s", msg);
    tx->n_warnings++;
}

static void stage_log(void *user, tseg_log_level level, const char *msg)
{
    stage_reporter *sr = user;
    if (level >= TSEG_LOG_WARN) add_warning(sr->tx, msg);
    if (sr->outer && sr->outer->log) sr->outer->log(sr->outer->user, level, msg);
}

static int stage_progress(void *user, const char *stage, long done, long total)
{
    stage_reporter *sr = user;
    return tseg_report_progress(sr->outer, stage, done, total);
}

static void stage_reporter_init(stage_reporter *sr, tseg_transfer *tx, const tseg_reporter *outer)
{
    sr->tx = tx;
    sr->outer = outer;
    sr->rep.log = stage_log;
    sr->rep.progress = stage_progress;
    sr->rep.user = sr;
}

static void warnf(stage_reporter *sr, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void warnf(stage_reporter *sr, const char *fmt, ...)
{
    char buf[TSEG_TRANSFER_WARNING_SIZE * 2];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    stage_log(sr, TSEG_LOG_WARN, buf);
}

static tseg_status require(const tseg_transfer *tx, tseg_transfer_stage stage, tseg_error *err)
{
    if (!tx || !tx->mesh) return tseg_error_set(err, TSEG_INVAL, "transfer: not initialised");
    for (int s = 0; s < (int)stage; s++) {
        if (s == TSEG_STAGE_LABEL) continue;
        /* set_segmentation stands in for patches..select */
        if (tx->face_segment && s >= TSEG_STAGE_PATCHES && stage >= TSEG_STAGE_LABEL) continue;
        if (!tx->stage_done[s])
            return tseg_error_set(err, TSEG_INVAL, "transfer: stage '%s' needs '%s' first",
                                  stage_names[stage], stage_names[s]);
    }
    return TSEG_OK;
}

/* --------------------------------------------------------------- init / free */

tseg_status tseg_transfer_init(tseg_transfer *tx, const tseg_mesh *mesh,
                               const tseg_transfer_params *params, tseg_error *err)
{
    memset(tx, 0, sizeof *tx);
    if (!mesh || mesh->n_faces < 1 || mesh->n_vertices < 3)
        return tseg_error_set(err, TSEG_INVAL, "transfer: empty mesh");
    if (params)
        tx->params = *params;
    else
        tseg_transfer_params_init(&tx->params, 1);
    const tseg_transfer_params *p = &tx->params;
    if (p->consensus < 0 || p->consensus > 2)
        return tseg_error_set(err, TSEG_INVAL, "transfer: consensus must be 0, 1 or 2 (got %d)",
                              p->consensus);
    if (!isfinite(p->consensus_theta) || !isfinite(p->consensus_temperature) ||
        !isfinite(p->consensus_weight) || !(p->boundary_k_factor >= 0) ||
        !isfinite(p->boundary_k_factor))
        return tseg_error_set(err, TSEG_INVAL,
                              "transfer: consensus_theta / _temperature / _weight must be finite "
                              "and boundary_k_factor finite and >= 0");
    if (!(p->boundary_prior_weight >= 0) || !isfinite(p->boundary_prior_weight) ||
        !isfinite(p->boundary_prior_alpha) || !(p->boundary_prior_smoothing >= 0) ||
        !isfinite(p->boundary_prior_smoothing))
        return tseg_error_set(err, TSEG_INVAL,
                              "transfer: boundary_prior_weight and boundary_prior_smoothing must "
                              "be finite and >= 0, boundary_prior_alpha finite");
    if (!(p->contrast_weight >= 0) || !isfinite(p->contrast_weight) ||
        !(p->cut_prior_power >= 0) || !isfinite(p->cut_prior_power) ||
        !(p->patch_prior_power >= 0) || !isfinite(p->patch_prior_power))
        return tseg_error_set(err, TSEG_INVAL,
                              "transfer: contrast_weight, cut_prior_power and patch_prior_power "
                              "must be finite and >= 0");
    if (!(p->label.spatial_weight >= 0 && p->label.spatial_weight <= 1) ||
        !isfinite(p->label.spatial_tau) || !isfinite(p->label.spatial_floor) ||
        !(p->label.spatial_refine == 0 ||
          (p->label.spatial_refine > 0.5 && p->label.spatial_refine <= 1)))
        return tseg_error_set(err, TSEG_INVAL,
                              "transfer: label.spatial_weight must lie in [0, 1], "
                              "label.spatial_refine be 0 or in (0.5, 1], label.spatial_tau "
                              "and label.spatial_floor be finite");
    tx->mesh = mesh;
    tx->category_chosen = -1;
    return TSEG_OK;
}

static void free_names(char **names, int32_t n)
{
    if (!names) return;
    for (int32_t i = 0; i < n; i++) tseg_free(names[i]);
    tseg_free(names);
}

static void free_segment_codes(tseg_transfer *tx)
{
    if (tx->segment_codes) tseg_sparse_codes_free(tx->segment_codes, tx->n_segments);
    tseg_free(tx->segment_codes);
    tx->segment_codes = NULL;
}

static void free_output(tseg_transfer *tx)
{
    free_segment_codes(tx);
    tseg_selection_free(&tx->selection);
    tseg_free(tx->face_segment);
    tseg_free(tx->segment_candidate);
    tseg_free(tx->boundary_weakness);
    tx->boundary_weakness = NULL;
    tseg_free(tx->boundary_prior);
    tx->boundary_prior = NULL;
    tseg_free(tx->contrast);
    tx->contrast = NULL;
    tseg_free(tx->segment_label);
    tseg_free(tx->face_label);
    tx->face_segment = NULL;
    tx->segment_candidate = NULL;
    tx->segment_label = NULL;
    tx->face_label = NULL;
    tx->n_segments = 0;
    tx->stage_done[TSEG_STAGE_SELECT] = 0;
    tx->stage_done[TSEG_STAGE_LABEL] = 0;
}

static void free_spatial(tseg_transfer *tx)
{
    for (int32_t r = 0; tx->spatial && r < tx->n_spatial; r++)
        tseg_spatial_cloud_free(&tx->spatial[r]);
    tseg_free(tx->spatial);
    tx->spatial = NULL;
    tx->n_spatial = 0;
}

/* Free every result from retrieve on, keeping prepare's (the category check's next trial). */
static void reset_to_prepared(tseg_transfer *tx)
{
    free_output(tx);
    tseg_free(tx->retrieved_ids);
    tseg_free(tx->retrieved_distances);
    free_names(tx->retrieved_names, tx->n_retrieved);
    tseg_segment_set_free(&tx->segments);
    memset(&tx->segments, 0, sizeof tx->segments);
    tseg_free(tx->column_position);
    tseg_free(tx->column_area);
    tseg_free(tx->column_relation);
    free_spatial(tx);
    tseg_free(tx->column_labels);
    tseg_free(tx->label_global);
    free_names(tx->label_names, tx->n_labels);
    tseg_free(tx->ks);
    tseg_free(tx->kq);
    tseg_free(tx->boundary_ratio);
    tx->boundary_ratio = NULL;
    tx->n_prior_shapes = 0;
    /* Codes first: their count is the candidates' segment count, zeroed by candidates_free. */
    if (tx->codes) tseg_sparse_codes_free(tx->codes, tx->candidates.n_segments);
    tseg_free(tx->codes);
    tseg_patches_free(&tx->patches);
    tseg_candidates_free(&tx->candidates);
    tseg_free(tx->candidate_descriptors);
    tseg_sparse_dictionary_destroy(tx->dictionary);
    tseg_free(tx->l2_errors);
    tseg_free(tx->is_kept);
    tx->n_retrieved = tx->n_categories_seen = tx->n_labels = tx->n_ks = tx->n_kept = 0;
    tx->retrieved_category[0] = '\0';
    tx->retrieved_ids = NULL;
    tx->retrieved_distances = NULL;
    tx->retrieved_names = NULL;
    tx->excluded_shape_id = 0;
    tx->column_position = tx->column_area = tx->column_relation = NULL;
    tx->column_labels = tx->label_global = tx->ks = tx->kq = NULL;
    tx->label_names = NULL;
    tx->codes = NULL;
    tx->candidate_descriptors = NULL;
    tx->dictionary = NULL;
    tx->l2_errors = NULL;
    tx->is_kept = NULL;
    tx->error_weight_used = 0;
    tx->k_retrieved = 0;
    tx->label_energy = tx->label_ilp_seconds = 0;
    for (int s = TSEG_STAGE_RETRIEVE; s < TSEG_STAGE_COUNT; s++) {
        tx->stage_done[s] = 0;
        tx->stage_seconds[s] = 0;
    }
}

void tseg_transfer_free(tseg_transfer *tx)
{
    if (!tx) return;
    reset_to_prepared(tx);
    tseg_topology_free(&tx->topology);
    tseg_describe_context_destroy(tx->context);
    memset(tx, 0, sizeof *tx);
}

/* --------------------------------------------------------------- prepare */

tseg_status tseg_transfer_prepare(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_PREPARE, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_PREPARE]) return TSEG_OK;
    double t0 = tseg_time_now();
    stage_reporter sr;
    stage_reporter_init(&sr, tx, rep);
    rc = tseg_topology_build(tx->mesh, &tx->topology, err);
    if (rc != TSEG_OK) return rc;
    if (tx->topology.n_components > 1)
        warnf(&sr, "the mesh has %d connected components; each is segmented on its own",
              (int)tx->topology.n_components);
    if (tx->topology.n_nonmanifold_edges > 0)
        warnf(&sr, "the mesh has %d non-manifold edges (treated as boundary)",
              (int)tx->topology.n_nonmanifold_edges);
    rc = tseg_describe_context_create(tx->mesh, &tx->topology, &tx->params.describe, &sr.rep,
                                      &tx->context, err);
    if (rc != TSEG_OK) return rc;
    rc = tseg_describe_signature(tx->context, tx->signature);
    if (rc != TSEG_OK) return tseg_error_set(err, rc, "transfer: signature: %s",
                                             tseg_status_str(rc));
    tx->stage_done[TSEG_STAGE_PREPARE] = 1;
    tx->stage_seconds[TSEG_STAGE_PREPARE] = tseg_time_now() - t0;
    return TSEG_OK;
}

/* --------------------------------------------------------------- retrieve */

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int compare_int32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

/* Mode of counts [n] (smallest on ties). */
static int32_t mode_of(int32_t *counts, int32_t n)
{
    if (n <= 0) return 0;
    qsort(counts, (size_t)n, sizeof *counts, compare_int32);
    int32_t best = counts[0], best_run = 0;
    for (int32_t i = 0; i < n;) {
        int32_t j = i;
        while (j < n && counts[j] == counts[i]) j++;
        if (j - i > best_run) {
            best_run = j - i;
            best = counts[i];
        }
        i = j;
    }
    return best;
}

/*
 * Labels for the human columns of shape `shape_id`: the majority label (by faces) of each
 * human segment in that shape's labeled segmentation. Writes into label_of_column (global
 * label ids) for columns of this shape that have no label yet.
 */
static tseg_status infer_labels_for_shape(tseg_store *store, tseg_transfer *tx, int64_t shape_id,
                                          const tseg_segmentation_info *segms, int32_t n_segms,
                                          int32_t *label_of_column, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    const tseg_segmentation_info *labeled = NULL;
    for (int32_t s = 0; s < n_segms && !labeled; s++)
        if (segms[s].kind == TSEG_SEGMENTATION_LABELS) labeled = &segms[s];
    if (!labeled) return TSEG_OK;
    tseg_segment_set lab_set;
    int32_t *lab_faces = NULL, *human_faces = NULL, *counts = NULL, *seg_label = NULL;
    int32_t n_faces = 0, n_faces_h = 0;
    memset(&lab_set, 0, sizeof lab_set);
    rc = tseg_store_load_segments(store, &shape_id, 1, 1u << TSEG_SEGMENTATION_LABELS, &lab_set,
                                  err);
    if (rc != TSEG_OK) goto done;
    rc = tseg_store_load_face_segments(store, labeled->id, &lab_faces, &n_faces, err);
    if (rc != TSEG_OK) goto done;
    /* label of every labeled segment index */
    int32_t n_lab_segments = labeled->n_segments;
    seg_label = tseg_malloc_array((size_t)(n_lab_segments > 0 ? n_lab_segments : 1),
                                  sizeof(int32_t));
    if (!seg_label) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t i = 0; i < n_lab_segments; i++) seg_label[i] = -1;
    for (int64_t c = 0; c < lab_set.n; c++)
        if (lab_set.segmentation_ids[c] == labeled->id && lab_set.segment_index[c] >= 0 &&
            lab_set.segment_index[c] < n_lab_segments)
            seg_label[lab_set.segment_index[c]] = lab_set.label_ids[c];
    int32_t n_global = lab_set.n_labels;
    for (int32_t s = 0; s < n_segms; s++) {
        if (segms[s].kind != TSEG_SEGMENTATION_HUMAN) continue;
        /* Does X hold columns of this segmentation that still lack a label? */
        int any = 0;
        for (int64_t c = 0; c < tx->segments.n && !any; c++)
            any = tx->segments.segmentation_ids[c] == segms[s].id && label_of_column[c] < 0;
        if (!any) continue;
        tseg_free(human_faces);
        human_faces = NULL;
        rc = tseg_store_load_face_segments(store, segms[s].id, &human_faces, &n_faces_h, err);
        if (rc != TSEG_OK) goto done;
        if (n_faces_h != n_faces) continue; /* cannot happen for one shape; be safe */
        int32_t k = segms[s].n_segments;
        tseg_free(counts);
        counts = tseg_calloc((size_t)k * (size_t)(n_global > 0 ? n_global : 1), sizeof(int32_t));
        if (!counts) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        for (int32_t f = 0; f < n_faces; f++) {
            int32_t hs = human_faces[f], ls = lab_faces[f];
            if (hs < 0 || hs >= k || ls < 0 || ls >= n_lab_segments) continue;
            int32_t lab = seg_label[ls];
            if (lab < 0 || lab >= n_global) continue;
            counts[(size_t)hs * (size_t)n_global + (size_t)lab]++;
        }
        for (int64_t c = 0; c < tx->segments.n; c++) {
            if (tx->segments.segmentation_ids[c] != segms[s].id || label_of_column[c] >= 0)
                continue;
            int32_t hs = tx->segments.segment_index[c];
            if (hs < 0 || hs >= k) continue;
            int32_t best = -1, best_count = 0;
            for (int32_t l = 0; l < n_global; l++) {
                int32_t v = counts[(size_t)hs * (size_t)n_global + (size_t)l];
                if (v > best_count) {
                    best_count = v;
                    best = l;
                }
            }
            label_of_column[c] = best;
        }
    }
done:
    tseg_segment_set_free(&lab_set);
    tseg_free(lab_faces);
    tseg_free(human_faces);
    tseg_free(counts);
    tseg_free(seg_label);
    return rc;
}

/*
 * Keep only the columns of human segmentations whose segment count is their shape's mode
 * (the annotators' consensus granularity); labeled segmentations are always kept.
 */
static tseg_status keep_mode_columns(tseg_store *store, tseg_transfer *tx, tseg_error *err)
{
    tseg_segment_set *set = &tx->segments;
    tseg_vec keep_ids;
    tseg_vec_init(&keep_ids, sizeof(int64_t));
    tseg_status rc = TSEG_OK;
    for (int32_t r = 0; r < tx->n_retrieved && rc == TSEG_OK; r++) {
        tseg_segmentation_info *segms = NULL;
        int32_t n_segms = 0;
        rc = tseg_store_list_segmentations(store, tx->retrieved_ids[r], &segms, &n_segms, err);
        for (int32_t s = 0; rc == TSEG_OK && s < n_segms; s++)
            if (segms[s].kind != TSEG_SEGMENTATION_HUMAN || segms[s].n_segments == tx->kq[r])
                if (tseg_vec_push(&keep_ids, &segms[s].id) != TSEG_OK)
                    rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        tseg_free(segms);
    }
    if (rc == TSEG_OK) {
        int64_t m = 0;
        const int64_t *ids = keep_ids.data;
        for (int64_t c = 0; c < set->n; c++) {
            int keep = 0;
            for (size_t k = 0; k < keep_ids.size && !keep; k++) keep = ids[k] == set->segmentation_ids[c];
            if (!keep) continue;
            if (m != c) {
                memmove(set->descriptors + (size_t)m * (size_t)set->dims,
                        set->descriptors + (size_t)c * (size_t)set->dims,
                        (size_t)set->dims * sizeof(double));
                set->segment_ids[m] = set->segment_ids[c];
                set->shape_ids[m] = set->shape_ids[c];
                set->segmentation_ids[m] = set->segmentation_ids[c];
                set->segment_index[m] = set->segment_index[c];
                set->label_ids[m] = set->label_ids[c];
            }
            m++;
        }
        set->n = m;
    }
    tseg_vec_free(&keep_ids);
    return rc;
}

/*
 * X for labeling: every connected component (over face adjacency) of every label in the
 * retrieved shapes' labeled segmentations, described with that shape's own context. The
 * stored labeled segments are one per label (both arms of a figure are one segment), which a
 * connected candidate can never resemble; the components are the labeled parts themselves.
 * Components smaller than min_component_fraction of the surface (stray islands) are left out.
 * tx->kq[r] becomes the number of components of shape r. Costs one describe context per
 * retrieved shape (the SDF rays dominate).
 */
/*
 * Position of a face set on its mesh (label.position_weight), out[TSEG_LABEL_POSITION_DIMS]:
 * area-weighted mean and standard deviation of centricity / the mesh's mean centricity. Pose-
 * and scale-invariant like the signature's centricity axis.
 */
static void segment_position(const tseg_describe_context *ctx, const int32_t *faces, int32_t n,
                             double *out)
{
    double cbar = ctx->mean_centricity > 0 ? ctx->mean_centricity : 1.0;
    double a = 0, m1 = 0, m2 = 0;
    for (int32_t i = 0; i < n; i++) {
        double w = ctx->face_areas[faces[i]], c = ctx->centricity[faces[i]] / cbar;
        a += w;
        m1 += w * c;
        m2 += w * c * c;
    }
    double mean = a > 0 ? m1 / a : 0, var = a > 0 ? m2 / a - mean * mean : 0;
    out[0] = mean;
    out[1] = var > 0 ? sqrt(var) : 0;
}

/*
 * Centre face of a face set (label.relation_weight): the face whose centroid (centroids
 * [n_faces * 3], tseg_mesh_face_centroids) lies nearest the set's area-weighted centroid
 * (ties: the earlier face in faces[]); -1 for an empty set.
 */
static int32_t centre_face(const double *centroids, const double *face_areas,
                           const int32_t *faces, int32_t n)
{
    double c[3] = {0, 0, 0}, a = 0;
    for (int32_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++)
            c[k] += face_areas[faces[i]] * centroids[3 * (size_t)faces[i] + (size_t)k];
        a += face_areas[faces[i]];
    }
    for (int k = 0; k < 3 && a > 0; k++) c[k] /= a;
    int32_t best = n > 0 ? faces[0] : -1;
    double best_d = INFINITY;
    for (int32_t i = 0; i < n; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++) {
            double x = centroids[3 * (size_t)faces[i] + (size_t)k] - c[k];
            d += x * x;
        }
        if (d < best_d) {
            best_d = d;
            best = faces[i];
        }
    }
    return best;
}

/*
 * Geodesic distances between n parts of one mesh (label.relation_weight), part a's faces
 * faces[start[a] .. start[a + 1]), over the mesh's mean centricity (scale-free), into
 * out[a * stride + b]: mode 0, between the parts' centre faces (centre_face); mode 1
 * (relation_mode), the area-weighted mean over part a's faces of the distance to the nearest
 * face of part b (0 on the diagonal; one joint march from part b's faces). A large finite
 * value (1e3) across connected components. One fast-marching run per part.
 */
static tseg_status part_distances(const tseg_mesh *mesh, const tseg_topology *topo,
                                  const double *face_areas, double mean_centricity,
                                  const int32_t *start, const int32_t *faces, int32_t n, int mode,
                                  double *out, size_t stride, tseg_error *err)
{
    double *dist = tseg_malloc_array((size_t)(mesh->n_faces > 0 ? mesh->n_faces : 1),
                                     sizeof(double));
    int32_t *centres = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(int32_t));
    double *centroids = mode == 1 ? NULL : tseg_malloc_array((size_t)mesh->n_faces * 3u + 1u,
                                                             sizeof(double));
    if (!dist || !centres || (mode != 1 && !centroids)) {
        tseg_free(dist);
        tseg_free(centres);
        tseg_free(centroids);
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    }
    double scale = mean_centricity > 0 ? mean_centricity : 1.0;
    if (centroids) {
        tseg_mesh_face_centroids(mesh, centroids);
        for (int32_t a = 0; a < n; a++)
            centres[a] = centre_face(centroids, face_areas, faces + start[a],
                                     start[a + 1] - start[a]);
        tseg_free(centroids);
    }
    tseg_status rc = TSEG_OK;
    for (int32_t b = 0; b < n && rc == TSEG_OK; b++) {
        if (mode == 1)
            rc = tseg_geodesic_from_faces(mesh, topo, faces + start[b], start[b + 1] - start[b],
                                          dist);
        else
            rc = tseg_geodesic_from_faces(mesh, topo, &centres[b], 1, dist);
        if (rc != TSEG_OK) break;
        for (int32_t a = 0; a < n; a++) {
            double d = 0;
            if (mode == 1) {
                double area = 0;
                for (int32_t u = start[a]; u < start[a + 1]; u++) {
                    d += face_areas[faces[u]] * dist[faces[u]];
                    area += face_areas[faces[u]];
                }
                d = area > 0 ? d / area : 0;
            } else {
                d = dist[centres[a]];
            }
            d /= scale;
            out[(size_t)a * stride + (size_t)b] = isfinite(d) ? d : 1e3;
        }
    }
    tseg_free(dist);
    tseg_free(centres);
    if (rc != TSEG_OK)
        return tseg_error_set(err, rc, "transfer: geodesic distances between parts: %s",
                              tseg_status_str(rc));
    return TSEG_OK;
}

static tseg_status build_label_components(tseg_store *store, tseg_transfer *tx, tseg_error *err)
{
    tseg_status rc = TSEG_OK;
    tseg_segment_set lab;
    tseg_segment_set *set = &tx->segments;
    tseg_vec desc, shp, segm, idx, labv, posv, areav, partf, parts, relv, reln;
    int32_t *face_seg = NULL, *comp = NULL, *stack = NULL, *faces = NULL, *seg_label = NULL;
    int with_relation = tx->params.label.relation_weight > 0;
    tseg_mesh mesh;
    tseg_topology topo;
    tseg_describe_context *ctx = NULL;
    memset(&lab, 0, sizeof lab);
    memset(&mesh, 0, sizeof mesh);
    memset(&topo, 0, sizeof topo);
    tseg_vec_init(&desc, sizeof(double));
    tseg_vec_init(&shp, sizeof(int64_t));
    tseg_vec_init(&segm, sizeof(int64_t));
    tseg_vec_init(&idx, sizeof(int32_t));
    tseg_vec_init(&labv, sizeof(int32_t));
    tseg_vec_init(&posv, sizeof(double));
    tseg_vec_init(&areav, sizeof(double));
    tseg_vec_init(&partf, sizeof(int32_t)); /* the kept components' faces, */
    tseg_vec_init(&parts, sizeof(int32_t)); /* and where each one's start */
    /* each shape's n_kept x n_kept distance block, in column order, and its n_kept */
    tseg_vec_init(&relv, sizeof(double));
    tseg_vec_init(&reln, sizeof(int32_t));
    memset(set, 0, sizeof *set);
    free_spatial(tx);
    if ((tx->params.label.spatial_weight > 0 || tx->params.label.spatial_refine > 0) &&
        tx->n_retrieved > 0) {
        tx->spatial = tseg_calloc((size_t)tx->n_retrieved, sizeof *tx->spatial);
        if (!tx->spatial) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        tx->n_spatial = tx->n_retrieved;
    }
    rc = tseg_store_load_segments(store, tx->retrieved_ids, tx->n_retrieved,
                                  1u << TSEG_SEGMENTATION_LABELS, &lab, err);
    if (rc != TSEG_OK) goto done;
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        int64_t segmentation = 0;
        int32_t n_lab = 0;
        for (int64_t c = 0; c < lab.n; c++)
            if (lab.shape_ids[c] == tx->retrieved_ids[r]) {
                if (!segmentation) segmentation = lab.segmentation_ids[c];
                if (lab.segmentation_ids[c] == segmentation && lab.segment_index[c] + 1 > n_lab)
                    n_lab = lab.segment_index[c] + 1;
            }
        if (!segmentation) continue; /* no labels: contributes no column */
        int32_t n_faces = 0;
        tseg_free(face_seg);
        face_seg = NULL;
        tseg_mesh_free(&mesh);
        rc = tseg_store_load_face_segments(store, segmentation, &face_seg, &n_faces, err);
        if (rc == TSEG_OK) rc = tseg_store_load_mesh(store, tx->retrieved_ids[r], &mesh, err);
        if (rc != TSEG_OK) goto done;
        if (mesh.n_faces != n_faces) {
            rc = tseg_error_set(err, TSEG_DB, "transfer: labels of shape %lld cover %d faces, "
                                "the mesh has %d", (long long)tx->retrieved_ids[r], (int)n_faces,
                                (int)mesh.n_faces);
            goto done;
        }
        tseg_topology_free(&topo);
        tseg_describe_context_destroy(ctx);
        ctx = NULL;
        rc = tseg_topology_build(&mesh, &topo, err);
        if (rc == TSEG_OK)
            rc = tseg_describe_context_create(&mesh, &topo, &tx->params.describe, NULL, &ctx, err);
        if (rc != TSEG_OK) goto done;
        tseg_free(seg_label);
        tseg_free(comp);
        tseg_free(stack);
        tseg_free(faces);
        seg_label = tseg_malloc_array((size_t)(n_lab > 0 ? n_lab : 1), sizeof(int32_t));
        comp = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
        stack = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
        faces = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
        if (!seg_label || !comp || !stack || !faces) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        for (int32_t i = 0; i < n_lab; i++) seg_label[i] = -1;
        for (int64_t c = 0; c < lab.n; c++)
            if (lab.segmentation_ids[c] == segmentation && lab.segment_index[c] >= 0 &&
                lab.segment_index[c] < n_lab)
                seg_label[lab.segment_index[c]] = lab.label_ids[c];
        if (tx->spatial) {
            /* the shape's labeled cloud for the registration votes (comp as scratch) */
            for (int32_t f = 0; f < n_faces; f++)
                comp[f] = face_seg[f] >= 0 && face_seg[f] < n_lab ? seg_label[face_seg[f]] : -1;
            rc = tseg_spatial_cloud_build(ctx, comp, TSEG_SPATIAL_REFERENCE_POINTS,
                                          &tx->spatial[r], err);
            if (rc == TSEG_NUMERIC) { /* samples spanning no volume: this shape does not vote */
                tseg_error_clear(err);
                rc = TSEG_OK;
            }
            if (rc != TSEG_OK) goto done;
        }
        for (int32_t f = 0; f < n_faces; f++) comp[f] = -1;
        int32_t n_comp = 0, n_kept = 0;
        partf.size = parts.size = 0;
        for (int32_t f0 = 0; f0 < n_faces; f0++) {
            if (comp[f0] >= 0) continue;
            int32_t s = face_seg[f0], top = 0, n = 0;
            double area = 0;
            comp[f0] = n_comp;
            stack[top++] = f0;
            while (top > 0) {
                int32_t f = stack[--top];
                faces[n++] = f;
                area += ctx->face_areas[f];
                for (int e = 0; e < 3; e++) {
                    int32_t g = topo.face_neighbors[3 * (size_t)f + (size_t)e];
                    if (g >= 0 && comp[g] < 0 && face_seg[g] == s) {
                        comp[g] = n_comp;
                        stack[top++] = g;
                    }
                }
            }
            n_comp++;
            int32_t label = s >= 0 && s < n_lab ? seg_label[s] : -1;
            if (label < 0 || area < tx->params.min_component_fraction * ctx->total_area) continue;
            double d[TSEG_DESCRIBE_DIMS];
            rc = tseg_describe_segment(ctx, faces, n, d);
            if (rc != TSEG_OK) {
                rc = tseg_error_set(err, rc, "transfer: describing a label component: %s",
                                    tseg_status_str(rc));
                goto done;
            }
            double pos[TSEG_LABEL_POSITION_DIMS];
            segment_position(ctx, faces, n, pos);
            double fraction = ctx->total_area > 0 ? area / ctx->total_area : 0;
            if (tseg_vec_append(&desc, d, TSEG_DESCRIBE_DIMS) != TSEG_OK ||
                tseg_vec_push(&areav, &fraction) != TSEG_OK ||
                tseg_vec_append(&posv, pos, TSEG_LABEL_POSITION_DIMS) != TSEG_OK ||
                tseg_vec_push(&shp, &tx->retrieved_ids[r]) != TSEG_OK ||
                tseg_vec_push(&segm, &segmentation) != TSEG_OK ||
                tseg_vec_push(&idx, &n_kept) != TSEG_OK || tseg_vec_push(&labv, &label) != TSEG_OK) {
                rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
                goto done;
            }
            if (with_relation) {
                int32_t at = (int32_t)partf.size;
                if (tseg_vec_push(&parts, &at) != TSEG_OK ||
                    tseg_vec_append(&partf, faces, (size_t)n) != TSEG_OK) {
                    rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
                    goto done;
                }
            }
            n_kept++;
        }
        if (with_relation && n_kept > 0) {
            size_t nk = (size_t)n_kept, at_block = relv.size;
            int32_t at = (int32_t)partf.size;
            if (tseg_vec_push(&parts, &at) != TSEG_OK || tseg_vec_push(&reln, &n_kept) != TSEG_OK ||
                tseg_vec_reserve(&relv, at_block + nk * nk) != TSEG_OK) {
                rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
                goto done;
            }
            relv.size = at_block + nk * nk; /* part_distances writes every entry */
            rc = part_distances(&mesh, &topo, ctx->face_areas, ctx->mean_centricity,
                                (const int32_t *)parts.data, (const int32_t *)partf.data, n_kept,
                                tx->params.label.relation_mode,
                                (double *)relv.data + at_block, nk, err);
            if (rc != TSEG_OK) goto done;
        }
        tx->kq[r] = n_kept > 0 ? n_kept : 1;
    }
    size_t n = shp.size;
    set->n = (int64_t)n;
    set->dims = TSEG_DESCRIBE_DIMS;
    set->descriptors = n ? tseg_vec_release(&desc) : tseg_calloc(1, sizeof(double));
    set->shape_ids = n ? tseg_vec_release(&shp) : tseg_calloc(1, sizeof(int64_t));
    set->segmentation_ids = n ? tseg_vec_release(&segm) : tseg_calloc(1, sizeof(int64_t));
    set->segment_index = n ? tseg_vec_release(&idx) : tseg_calloc(1, sizeof(int32_t));
    set->label_ids = n ? tseg_vec_release(&labv) : tseg_calloc(1, sizeof(int32_t));
    tseg_free(tx->column_position);
    tx->column_position = n ? tseg_vec_release(&posv) : NULL;
    tseg_free(tx->column_area);
    tx->column_area = n ? tseg_vec_release(&areav) : NULL;
    tseg_free(tx->column_relation);
    tx->column_relation = NULL;
    if (with_relation && n > 0) {
        tx->column_relation = tseg_malloc_array(n * n, sizeof(double));
        if (!tx->column_relation) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        for (size_t t = 0; t < n * n; t++) tx->column_relation[t] = NAN;
        /* the blocks lie on the diagonal: each shape's columns are consecutive */
        const double *blk = relv.data;
        size_t first = 0;
        for (size_t k = 0; k < reln.size; k++) {
            size_t nk = (size_t)((const int32_t *)reln.data)[k];
            for (size_t a = 0; a < nk; a++)
                for (size_t b = 0; b < nk; b++)
                    tx->column_relation[(first + a) * n + first + b] = *blk++;
            first += nk;
        }
    }
    set->segment_ids = tseg_calloc(n ? n : 1, sizeof(int64_t)); /* not stored rows: 0 */
    set->n_labels = lab.n_labels;
    set->label_names = lab.label_names; /* the vocabulary moves over */
    lab.label_names = NULL;
    lab.n_labels = 0;
    if (!set->descriptors || !set->shape_ids || !set->segmentation_ids || !set->segment_index ||
        !set->label_ids || !set->segment_ids)
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
done:
    tseg_segment_set_free(&lab);
    tseg_vec_free(&desc);
    tseg_vec_free(&shp);
    tseg_vec_free(&segm);
    tseg_vec_free(&idx);
    tseg_vec_free(&labv);
    tseg_vec_free(&posv);
    tseg_vec_free(&areav);
    tseg_vec_free(&partf);
    tseg_vec_free(&parts);
    tseg_vec_free(&relv);
    tseg_vec_free(&reln);
    tseg_free(face_seg);
    tseg_free(comp);
    tseg_free(stack);
    tseg_free(faces);
    tseg_free(seg_label);
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    tseg_mesh_free(&mesh);
    if (rc != TSEG_OK) {
        tseg_segment_set_free(set);
        free_spatial(tx);
        tseg_free(tx->column_position);
        tx->column_position = NULL;
        tseg_free(tx->column_area);
        tx->column_area = NULL;
        tseg_free(tx->column_relation);
        tx->column_relation = NULL;
    }
    return rc;
}

static const char *shape_category(const tseg_shape_list *shapes, int64_t id)
{
    for (int64_t k = 0; k < shapes->n; k++)
        if (shapes->shapes[k].id == id)
            return shapes->shapes[k].category && shapes->shapes[k].category[0]
                       ? shapes->shapes[k].category
                       : NULL;
    return NULL;
}

/*
 * The boundary prior's likelihood ratios (params.boundary_prior_weight; describe/boundary.c):
 * pooled over the retrieved shapes, the length their humans cut in each edge cell over the
 * length the cell has there, P(c) = (B_c + m p0) / (L_c + m) with m = boundary_prior_smoothing
 * per shape (a cell the retrieved shapes barely have is pulled to the overall rate
 * p0 = sum B / sum L), stored as P(c) / p0. Left NULL (prior off, with a warning) when no
 * retrieved shape has statistics or their humans never cut.
 */
static tseg_status load_boundary_prior(tseg_transfer *tx, tseg_store *store, stage_reporter *sr,
                                       tseg_error *err)
{
    tseg_free(tx->boundary_ratio);
    tx->boundary_ratio = NULL;
    tx->n_prior_shapes = 0;
    if (!(tx->params.boundary_prior_weight > 0) && !(tx->params.cut_prior_power > 0) &&
        !(tx->params.patch_prior_power > 0))
        return TSEG_OK;
    if (tx->n_retrieved < 1) return TSEG_OK;
    double length[TSEG_BOUNDARY_CELLS], boundary[TSEG_BOUNDARY_CELLS];
    int32_t n_shapes = 0;
    tseg_status rc = tseg_store_load_boundary_stats(store, tx->retrieved_ids, tx->n_retrieved,
                                                    TSEG_BOUNDARY_CELLS, length, boundary,
                                                    &n_shapes, err);
    if (rc != TSEG_OK) return rc;
    double sum_l = 0, sum_b = 0;
    for (int32_t c = 0; c < TSEG_BOUNDARY_CELLS; c++) {
        sum_l += length[c];
        sum_b += boundary[c];
    }
    if (n_shapes == 0 || !(sum_l > 0) || !(sum_b > 0)) {
        warnf(sr, n_shapes == 0
                      ? "no retrieved shape has boundary statistics (a database written before "
                        "migration 003: run 'transeg ingest' on its sources again to add them); "
                        "the boundary prior is off"
                      : "the retrieved shapes' human segmentations never cut: the boundary "
                        "prior is off");
        return TSEG_OK;
    }
    tx->boundary_ratio = tseg_malloc_array(TSEG_BOUNDARY_CELLS, sizeof(double));
    if (!tx->boundary_ratio) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    double p0 = sum_b / sum_l, m = tx->params.boundary_prior_smoothing * (double)n_shapes;
    for (int32_t c = 0; c < TSEG_BOUNDARY_CELLS; c++)
        tx->boundary_ratio[c] = length[c] + m > 0
                                    ? (boundary[c] + m * p0) / (length[c] + m) / p0
                                    : 1.0;
    tx->n_prior_shapes = n_shapes;
    return TSEG_OK;
}

tseg_status tseg_transfer_retrieve(tseg_transfer *tx, tseg_store *store,
                                   const tseg_nn_index *index, int64_t exclude_shape_id,
                                   const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_RETRIEVE, err);
    if (rc != TSEG_OK) return rc;
    if (!store || !index) return tseg_error_set(err, TSEG_INVAL, "transfer: no store or index");
    if (tx->stage_done[TSEG_STAGE_RETRIEVE]) return TSEG_OK;
    double t0 = tseg_time_now();
    stage_reporter sr;
    stage_reporter_init(&sr, tx, rep);
    const tseg_transfer_params *p = &tx->params;
    int32_t want = p->n_retrieve > 0 ? p->n_retrieve : 10;
    int32_t ask = want * 4; /* room to skip shapes without usable segmentations */
    int64_t *ids = NULL;
    double *dists = NULL;
    int32_t *label_of_column = NULL, *global_to_local = NULL;
    const char **seen = NULL;
    tseg_segmentation_info *segms = NULL;
    tseg_shape_list shapes;
    tseg_vec kept_ids, kept_dists, all_counts, ks;
    memset(&shapes, 0, sizeof shapes);
    tseg_vec_init(&kept_ids, sizeof(int64_t));
    tseg_vec_init(&kept_dists, sizeof(double));
    tseg_vec_init(&all_counts, sizeof(int32_t));
    tseg_vec_init(&ks, sizeof(int32_t));
    ids = tseg_malloc_array((size_t)ask, sizeof *ids);
    dists = tseg_malloc_array((size_t)ask, sizeof *dists);
    tx->kq = tseg_malloc_array((size_t)want, sizeof(int32_t));
    seen = tseg_malloc_array((size_t)want, sizeof *seen);
    if (!ids || !dists || !tx->kq || !seen) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    rc = tseg_nn_index_require_dims(index, tseg_store_path(store), TSEG_SIGNATURE_DIMS, err);
    if (rc != TSEG_OK) goto done;
    int32_t n_found = 0;
    rc = tseg_nn_index_query(index, tx->signature, ask, exclude_shape_id, ids, dists, &n_found,
                             err);
    if (rc != TSEG_OK) goto done;
    rc = tseg_store_list_shapes(store, &shapes, err);
    if (rc != TSEG_OK) goto done;

    int32_t skipped = 0, n_usable = 0;
    /* category_retrieval: the distinct categories among the usable shapes, in ranking order
       (at most one per usable shape, so want entries) */
    int32_t n_seen = 0;
    for (int32_t r = 0; r < n_found && n_usable < want; r++) {
        int32_t n_segms = 0;
        tseg_free(segms);
        segms = NULL;
        rc = tseg_store_list_segmentations(store, ids[r], &segms, &n_segms, err);
        if (rc != TSEG_OK) goto done;
        size_t before = all_counts.size;
        for (int32_t s = 0; s < n_segms; s++) {
            unsigned bit = 1u << (unsigned)segms[s].kind;
            if (p->kind_mask && !(p->kind_mask & bit)) continue;
            if (tseg_vec_push(&all_counts, &segms[s].n_segments) != TSEG_OK) {
                rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
                goto done;
            }
        }
        if (all_counts.size == before) {
            skipped++;
            continue;
        }
        n_usable++;
        if (p->category_retrieval) {
            /* Keep the category_rank-th distinct category in ranking order (0 = the nearest
               usable shape's); uncategorized shapes are always kept. */
            const char *c = shape_category(&shapes, ids[r]);
            if (c) {
                int32_t q = 0;
                while (q < n_seen && strcmp(seen[q], c)) q++;
                if (q == n_seen) seen[n_seen++] = c;
                if (q != p->category_rank) { /* another category: leave it out */
                    all_counts.size = before;
                    continue;
                }
            }
        }
        if (p->category_shape_limit > 0 && (int32_t)kept_ids.size >= p->category_shape_limit) {
            all_counts.size = before;
            continue;
        }
        int32_t n_here = (int32_t)(all_counts.size - before);
        int32_t *here = tseg_malloc_array((size_t)n_here, sizeof(int32_t));
        if (!here) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        memcpy(here, (int32_t *)all_counts.data + before, (size_t)n_here * sizeof(int32_t));
        tx->kq[kept_ids.size] = mode_of(here, n_here);
        tseg_free(here);
        if (tseg_vec_push(&kept_ids, &ids[r]) != TSEG_OK ||
            tseg_vec_push(&kept_dists, &dists[r]) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
    tx->n_categories_seen = n_seen;
    tx->retrieved_category[0] = '\0';
    if (p->category_retrieval && p->category_rank >= 0 && p->category_rank < n_seen)
        snprintf(tx->retrieved_category, sizeof tx->retrieved_category, "%s",
                 seen[p->category_rank]);
    if (skipped > 0)
        warnf(&sr, "%d retrieved shapes have no segmentation of the wanted kind and were skipped",
              (int)skipped);
    if (kept_ids.size == 0) {
        rc = tseg_error_set(err, TSEG_NOTFOUND,
                            "transfer: no retrieved shape (of %d) has a segmentation of the "
                            "wanted kind",
                            (int)n_found);
        goto done;
    }
    if (n_usable < want)
        warnf(&sr, "only %d shapes with segmentations could be retrieved (wanted %d)",
              (int)n_usable, (int)want);
    tx->n_retrieved = (int32_t)kept_ids.size;
    tx->retrieved_ids = tseg_vec_release(&kept_ids);
    tx->excluded_shape_id = exclude_shape_id;
    tx->retrieved_distances = tseg_vec_release(&kept_dists);
    if (tx->params.unexplained_quantile > 0) {
        double typical = tseg_nn_index_spread(index, tx->params.unexplained_quantile);
        if (isfinite(typical) && tx->retrieved_distances[0] > typical)
            warnf(&sr,
                  "the nearest database shape is at signature distance %.3f, farther than "
                  "%.0f%% of the stored shapes are from their own nearest neighbour (%.3f): the "
                  "database may not explain this mesh, and the segmentation is a best effort",
                  tx->retrieved_distances[0], 100 * tx->params.unexplained_quantile, typical);
    }
    tx->retrieved_names = tseg_calloc((size_t)tx->n_retrieved, sizeof(char *));
    if (!tx->retrieved_names) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        const char *name = "?";
        for (int64_t s = 0; s < shapes.n; s++)
            if (shapes.shapes[s].id == tx->retrieved_ids[r]) name = shapes.shapes[s].name;
        tx->retrieved_names[r] = tseg_strdup(name ? name : "?");
        if (!tx->retrieved_names[r]) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }

    /* X: the segments of the retrieved shapes. */
    if (p->label_components) {
        rc = build_label_components(store, tx, err);
        if (rc != TSEG_OK) goto done;
    } else {
        rc = tseg_store_load_segments(store, tx->retrieved_ids, tx->n_retrieved, p->kind_mask,
                                      &tx->segments, err);
        if (rc != TSEG_OK) goto done;
    }
    if (p->columns_mode_only && !p->label_components) {
        rc = keep_mode_columns(store, tx, err);
        if (rc != TSEG_OK) goto done;
    }
    if (tx->segments.n < 1 || tx->segments.dims != TSEG_DESCRIBE_DIMS) {
        rc = tseg_error_set(err, TSEG_NOTFOUND,
                            "transfer: the retrieved shapes hold %lld segments of %d dims",
                            (long long)tx->segments.n, (int)tx->segments.dims);
        goto done;
    }

    /* Column labels (global ids), inferred for human columns when asked. */
    size_t n_cols = (size_t)tx->segments.n;
    label_of_column = tseg_malloc_array(n_cols, sizeof(int32_t));
    tx->column_labels = tseg_malloc_array(n_cols, sizeof(int32_t));
    if (!label_of_column || !tx->column_labels) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (size_t c = 0; c < n_cols; c++) label_of_column[c] = tx->segments.label_ids[c];
    if (p->infer_column_labels) {
        for (int32_t r = 0; r < tx->n_retrieved; r++) {
            int32_t n_segms = 0;
            tseg_free(segms);
            segms = NULL;
            rc = tseg_store_list_segmentations(store, tx->retrieved_ids[r], &segms, &n_segms, err);
            if (rc != TSEG_OK) goto done;
            rc = infer_labels_for_shape(store, tx, tx->retrieved_ids[r], segms, n_segms,
                                        label_of_column, err);
            if (rc != TSEG_OK) goto done;
        }
    }
    int32_t n_global = tx->segments.n_labels;
    global_to_local = tseg_malloc_array((size_t)(n_global > 0 ? n_global : 1), sizeof(int32_t));
    if (!global_to_local) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t l = 0; l < n_global; l++) global_to_local[l] = -1;
    int32_t n_local = 0;
    for (size_t c = 0; c < n_cols; c++) {
        int32_t g = label_of_column[c];
        if (g >= 0 && g < n_global && global_to_local[g] < 0) global_to_local[g] = n_local++;
    }
    tx->n_labels = n_local;
    tx->label_global = tseg_malloc_array((size_t)(n_local > 0 ? n_local : 1), sizeof(int32_t));
    tx->label_names = tseg_calloc((size_t)(n_local > 0 ? n_local : 1), sizeof(char *));
    if (!tx->label_global || !tx->label_names) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t g = 0; g < n_global; g++) {
        int32_t l = global_to_local[g];
        if (l < 0) continue;
        tx->label_global[l] = g;
        tx->label_names[l] = tseg_strdup(tx->segments.label_names[g] ? tx->segments.label_names[g]
                                                                     : "?");
        if (!tx->label_names[l]) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
    for (size_t c = 0; c < n_cols; c++) {
        int32_t g = label_of_column[c];
        tx->column_labels[c] = (g >= 0 && g < n_global) ? global_to_local[g] : -1;
    }

    /*
     * ks: for every k_q, round(k_low k_q)..round(k_high k_q). With ks_from_modes, k_q is each
     * retrieved shape's mode segment count (10 values); otherwise every usable segmentation's
     * count (all_counts), where one annotator's 100-segment segmentation would stretch the
     * range to 150.
     */
    size_t n_kq = p->ks_from_modes ? (size_t)tx->n_retrieved : all_counts.size;
    for (size_t c = 0; c < n_kq; c++) {
        int32_t kq = p->ks_from_modes ? tx->kq[c] : TSEG_VEC_AT(&all_counts, int32_t, c);
        int32_t lo = (int32_t)lround(p->k_low * (double)kq);
        int32_t hi = (int32_t)lround(p->k_high * (double)kq);
        if (lo < 1) lo = 1;
        if (hi < lo) hi = lo;
        for (int32_t k = lo; k <= hi; k++) {
            if (p->max_k > 0 && k > p->max_k) break;
            if (tseg_vec_push(&ks, &k) != TSEG_OK) {
                rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
                goto done;
            }
        }
    }
    if (p->select.fixed_k > 0 && tseg_vec_push(&ks, &p->select.fixed_k) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    if (ks.size == 0) {
        int32_t one = 1;
        if (tseg_vec_push(&ks, &one) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
    qsort(ks.data, ks.size, sizeof(int32_t), compare_int32);
    {
        int32_t *k = ks.data;
        size_t u = 0;
        for (size_t i = 0; i < ks.size; i++)
            if (u == 0 || k[i] != k[u - 1]) k[u++] = k[i];
        ks.size = u;
    }
    tx->n_ks = (int32_t)ks.size;
    tx->ks = tseg_vec_release(&ks);
    rc = load_boundary_prior(tx, store, &sr, err);
    if (rc != TSEG_OK) goto done;
    tx->stage_done[TSEG_STAGE_RETRIEVE] = 1;
    tx->stage_seconds[TSEG_STAGE_RETRIEVE] = tseg_time_now() - t0;
done:
    tseg_free(ids);
    tseg_free(dists);
    tseg_free(seen);
    tseg_free(label_of_column);
    tseg_free(global_to_local);
    tseg_free(segms);
    tseg_shape_list_free(&shapes);
    tseg_vec_free(&kept_ids);
    tseg_vec_free(&kept_dists);
    tseg_vec_free(&all_counts);
    tseg_vec_free(&ks);
    return rc;
}

/* --------------------------------------------------------------- patches, candidates */

tseg_status tseg_transfer_patches(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_PATCHES, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_PATCHES]) return TSEG_OK;
    double t0 = tseg_time_now();
    stage_reporter sr;
    stage_reporter_init(&sr, tx, rep);
    /* The describe context already holds the canonical face order: reuse it. */
    tseg_patch_params pp = tx->params.patches;
    pp.face_order = tx->context->face_order;
    /* The patch prior: every mesh edge's affinity times r^-gamma, r its cell's likelihood
       ratio (load_boundary_prior; floored at 0.05), so patch boundaries follow where the
       retrieved shapes' humans cut. */
    double *scale = NULL;
    if (tx->params.patch_prior_power > 0 && tx->boundary_ratio) {
        int32_t nf = tx->mesh->n_faces;
        scale = tseg_malloc_array((size_t)(nf > 0 ? 3 * (size_t)nf : 1), sizeof(double));
        if (!scale) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        for (int32_t f = 0; f < nf; f++)
            for (int e = 0; e < 3; e++) {
                int32_t cell = tseg_describe_edge_cell(tx->context, f, e);
                double r = cell >= 0 ? tx->boundary_ratio[cell] : 1.0;
                if (!(r >= 0.05)) r = 0.05;
                scale[3 * (size_t)f + (size_t)e] = pow(r, -tx->params.patch_prior_power);
            }
        pp.edge_scale = scale;
    }
    rc = tseg_patches_compute(tx->mesh, &tx->topology, &pp, &sr.rep, &tx->patches, err);
    tseg_free(scale);
    if (rc != TSEG_OK) return rc;
    if (tx->patches.n_patches < 1 || tx->patches.n_faces != tx->mesh->n_faces)
        return tseg_error_set(err, TSEG_SOLVER, "transfer: patches: %d patches over %d faces",
                              (int)tx->patches.n_patches, (int)tx->patches.n_faces);
    tx->stage_done[TSEG_STAGE_PATCHES] = 1;
    tx->stage_seconds[TSEG_STAGE_PATCHES] = tseg_time_now() - t0;
    return TSEG_OK;
}

/*
 * Per patch-graph entry a (pt->adj), the length len[a] of the mesh edges between the two
 * patches and the length-weighted sum ratio_len[a] of their cells' likelihood ratios
 * (tx->boundary_ratio). Each interior mesh edge between two patches is seen once from each
 * side and goes to the entry of that side. Both arrays [n_adj], zeroed by the caller.
 */
static void patch_edge_ratio_sums(const tseg_transfer *tx, double *len, double *ratio_len)
{
    const tseg_patches *pt = &tx->patches;
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = tx->topology.face_neighbors[3 * f + e];
            if (g < 0) continue;
            int32_t p = pt->face_patch[f], q = pt->face_patch[g];
            if (p == q) continue;
            int32_t cell = tseg_describe_edge_cell(tx->context, f, e);
            double l = tx->topology.edge_length[3 * f + e];
            if (cell < 0 || !(l > 0) || !isfinite(l)) continue;
            for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++)
                if (pt->adj[a] == q) {
                    len[a] += l;
                    ratio_len[a] += l * tx->boundary_ratio[cell];
                    break;
                }
        }
}

/*
 * x on a 2^-24 grid (as patches.c's inputs): the same mesh rotated, scaled or with its faces
 * permuted sums in another order, and discrete decisions downstream (the randomized cuts, the
 * ILP) would amplify that rounding; on the grid the values are bit-identical but for one
 * straddling a grid point.
 */
static double on_grid(double x)
{
    return nearbyint(x * 16777216.0) / 16777216.0;
}

/*
 * The cut prior (params.cut_prior_power gamma): the patch graph the randomized cuts see, with
 * every edge's affinity weight times r^-gamma, r the length-weighted mean likelihood ratio of
 * its mesh edges' cells (load_boundary_prior; floored at 0.05, 1 where no edge has a cell), the
 * two directions of an edge averaged so the graph stays symmetric. Where the retrieved
 * shapes' humans cut, the cuts become cheaper, so the candidates follow them. out_weight
 * [n_adj].
 */
static tseg_status cut_prior_weights(const tseg_transfer *tx, double *out_weight)
{
    const tseg_patches *pt = &tx->patches;
    int32_t np = pt->n_patches, n_adj = pt->adj_start[np];
    double *len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    double *ratio_len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    if (!len || !ratio_len) {
        tseg_free(len);
        tseg_free(ratio_len);
        return TSEG_NOMEM;
    }
    patch_edge_ratio_sums(tx, len, ratio_len);
    for (int32_t a = 0; a < n_adj; a++) {
        double r = len[a] > 0 ? ratio_len[a] / len[a] : 1.0;
        if (r < 0.05) r = 0.05;
        r = on_grid(r);
        out_weight[a] = pt->adj_weight[a] * pow(r, -tx->params.cut_prior_power);
    }
    for (int32_t p = 0; p < np; p++)
        for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++) {
            int32_t q = pt->adj[a];
            if (q < p) continue;
            for (int32_t b = pt->adj_start[q]; b < pt->adj_start[q + 1]; b++)
                if (pt->adj[b] == p) {
                    double v = 0.5 * (out_weight[a] + out_weight[b]);
                    out_weight[a] = out_weight[b] = v;
                    break;
                }
        }
    tseg_free(len);
    tseg_free(ratio_len);
    return TSEG_OK;
}

tseg_status tseg_transfer_candidates(tseg_transfer *tx, const tseg_reporter *rep,
                                     tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_CANDIDATES, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_CANDIDATES]) return TSEG_OK;
    double t0 = tseg_time_now();
    stage_reporter sr;
    stage_reporter_init(&sr, tx, rep);
    /* With the cut prior the randomized cuts run on re-weighted patch-graph edges
       (cut_prior_weights); everything after them sees the original graph. */
    tseg_patches graph = tx->patches;
    double *weight = NULL;
    if (tx->params.cut_prior_power > 0 && tx->boundary_ratio) {
        int32_t n_adj = tx->patches.adj_start[tx->patches.n_patches];
        weight = tseg_malloc_array((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
        if (!weight || cut_prior_weights(tx, weight) != TSEG_OK) {
            tseg_free(weight);
            return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        }
        graph.adj_weight = weight;
    }
    rc = tseg_candidates_generate(&graph, tx->ks, tx->n_ks, &tx->params.candidates, &sr.rep,
                                  &tx->candidates, err);
    tseg_free(weight);
    if (rc != TSEG_OK) return rc;
    if (tx->candidates.n_segments < 1)
        return tseg_error_set(err, TSEG_SOLVER, "transfer: no candidate segments");
    tx->stage_done[TSEG_STAGE_CANDIDATES] = 1;
    tx->stage_seconds[TSEG_STAGE_CANDIDATES] = tseg_time_now() - t0;
    return TSEG_OK;
}

/* --------------------------------------------------------------- describe */

/* Faces of every patch, CSR: faces of p are out_faces[start[p] .. start[p+1]). */
/* Faces grouped by their group id (face_group [n_faces], ids 0..n_groups-1) in CSR form:
   group g holds faces[start[g] .. start[g + 1]), ascending. */
static tseg_status group_faces(int32_t n_groups, int32_t n_faces, const int32_t *face_group,
                               int32_t **out_start, int32_t **out_faces)
{
    int32_t *start = tseg_calloc((size_t)n_groups + 1, sizeof(int32_t));
    int32_t *faces = tseg_malloc_array((size_t)(n_faces > 0 ? n_faces : 1), sizeof(int32_t));
    int32_t *fill = tseg_calloc((size_t)n_groups + 1, sizeof(int32_t));
    if (!start || !faces || !fill) {
        tseg_free(start);
        tseg_free(faces);
        tseg_free(fill);
        return TSEG_NOMEM;
    }
    for (int32_t f = 0; f < n_faces; f++) start[face_group[f] + 1]++;
    for (int32_t g = 0; g < n_groups; g++) start[g + 1] += start[g];
    for (int32_t f = 0; f < n_faces; f++) {
        int32_t g = face_group[f];
        faces[start[g] + fill[g]++] = f;
    }
    tseg_free(fill);
    *out_start = start;
    *out_faces = faces;
    return TSEG_OK;
}

tseg_status tseg_transfer_describe(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_DESCRIBE, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_DESCRIBE]) return TSEG_OK;
    double t0 = tseg_time_now();
    const tseg_candidates *cand = &tx->candidates;
    int32_t *pstart = NULL, *pfaces = NULL, *faces = NULL;
    for (int32_t f = 0; f < tx->patches.n_faces; f++)
        if (tx->patches.face_patch[f] < 0 || tx->patches.face_patch[f] >= tx->patches.n_patches)
            return tseg_error_set(err, TSEG_SOLVER, "transfer: face %d has patch %d of %d",
                                  (int)f, (int)tx->patches.face_patch[f],
                                  (int)tx->patches.n_patches);
    if (group_faces(tx->patches.n_patches, tx->patches.n_faces, tx->patches.face_patch, &pstart,
                    &pfaces) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    faces = tseg_malloc_array((size_t)tx->mesh->n_faces, sizeof(int32_t));
    tx->candidate_descriptors =
        tseg_malloc_array((size_t)cand->n_segments * TSEG_DESCRIBE_DIMS, sizeof(double));
    if (!faces || !tx->candidate_descriptors) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory (%d candidates)",
                            (int)cand->n_segments);
        goto done;
    }
    for (int32_t i = 0; i < cand->n_segments; i++) {
        int32_t n = 0;
        for (int32_t t = cand->seg_start[i]; t < cand->seg_start[i + 1]; t++) {
            int32_t p = cand->seg_patches[t];
            if (p < 0 || p >= tx->patches.n_patches) {
                rc = tseg_error_set(err, TSEG_SOLVER, "transfer: candidate %d has patch %d",
                                    (int)i, (int)p);
                goto done;
            }
            memcpy(faces + n, pfaces + pstart[p], (size_t)(pstart[p + 1] - pstart[p]) * 4u);
            n += pstart[p + 1] - pstart[p];
        }
        rc = tseg_describe_segment(tx->context, faces, n,
                                   tx->candidate_descriptors + (size_t)i * TSEG_DESCRIBE_DIMS);
        if (rc != TSEG_OK) {
            rc = tseg_error_set(err, rc, "transfer: describing candidate %d (%d faces): %s",
                                (int)i, (int)n, tseg_status_str(rc));
            goto done;
        }
        if ((i & 63) == 63 && tseg_report_progress(rep, "describe", i + 1, cand->n_segments)) {
            rc = tseg_error_set(err, TSEG_CANCELED, "transfer: canceled");
            goto done;
        }
    }
    tseg_report_progress(rep, "describe", cand->n_segments, cand->n_segments);
    tx->stage_done[TSEG_STAGE_DESCRIBE] = 1;
    tx->stage_seconds[TSEG_STAGE_DESCRIBE] = tseg_time_now() - t0;
done:
    tseg_free(pstart);
    tseg_free(pfaces);
    tseg_free(faces);
    if (rc != TSEG_OK) {
        tseg_free(tx->candidate_descriptors);
        tx->candidate_descriptors = NULL;
    }
    return rc;
}

/* --------------------------------------------------------------- score */

static tseg_status ensure_dictionary(tseg_transfer *tx, tseg_error *err)
{
    if (tx->dictionary) return TSEG_OK;
    return tseg_sparse_dictionary_create(tx->segments.descriptors, (int32_t)tx->segments.n,
                                         tx->segments.dims, &tx->params.sparse, &tx->dictionary,
                                         err);
}

tseg_status tseg_transfer_score(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_SCORE, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_SCORE]) return TSEG_OK;
    double t0 = tseg_time_now();
    const tseg_candidates *cand = &tx->candidates;
    int32_t n = cand->n_segments;
    double *y = NULL;
    int32_t *kept_index = NULL;
    tseg_sparse_code *kept_codes = NULL;
    rc = ensure_dictionary(tx, err);
    if (rc != TSEG_OK) return rc;
    tx->l2_errors = tseg_malloc_array((size_t)n, sizeof(double));
    tx->is_kept = tseg_calloc((size_t)n, 1);
    tx->codes = tseg_calloc((size_t)n, sizeof(tseg_sparse_code));
    if (!tx->l2_errors || !tx->is_kept || !tx->codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    rc = tseg_sparse_l2_errors(tx->dictionary, tx->candidate_descriptors, n, tx->l2_errors, err);
    if (rc != TSEG_OK) goto done;
    tx->n_kept = tseg_sparse_prefilter(tx->l2_errors, cand->is_forced, n, &tx->params.sparse,
                                       tx->is_kept);
    /* The whole-component segmentation (segmentation 0) must survive: it is the fallback
       cover of the selection ILP. */
    if (cand->n_segmentations > 0 && cand->segm_start)
        for (int32_t t = cand->segm_start[0]; t < cand->segm_start[1]; t++) {
            int32_t s = cand->segm_segments[t];
            if (s >= 0 && s < n && !tx->is_kept[s]) {
                tx->is_kept[s] = 1;
                tx->n_kept++;
            }
        }
    y = tseg_malloc_array((size_t)tx->n_kept * TSEG_DESCRIBE_DIMS, sizeof(double));
    kept_index = tseg_malloc_array((size_t)tx->n_kept, sizeof(int32_t));
    kept_codes = tseg_calloc((size_t)tx->n_kept, sizeof(tseg_sparse_code));
    if (!y || !kept_index || !kept_codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    int32_t k = 0;
    for (int32_t i = 0; i < n; i++)
        if (tx->is_kept[i]) {
            kept_index[k] = i;
            memcpy(y + (size_t)k * TSEG_DESCRIBE_DIMS,
                   tx->candidate_descriptors + (size_t)i * TSEG_DESCRIBE_DIMS,
                   TSEG_DESCRIBE_DIMS * sizeof(double));
            k++;
        }
    /* Solve in chunks so progress can be reported (and canceled). */
    const int32_t chunk = 64;
    for (int32_t s = 0; s < tx->n_kept; s += chunk) {
        int32_t m = tx->n_kept - s < chunk ? tx->n_kept - s : chunk;
        rc = tseg_sparse_l1_solve(tx->dictionary, y + (size_t)s * TSEG_DESCRIBE_DIMS, m,
                                  kept_codes + s, err);
        if (rc != TSEG_OK) goto done;
        if (tseg_report_progress(rep, "score", s + m, tx->n_kept)) {
            rc = tseg_error_set(err, TSEG_CANCELED, "transfer: canceled");
            goto done;
        }
    }
    for (int32_t t = 0; t < tx->n_kept; t++) {
        tx->codes[kept_index[t]] = kept_codes[t];
        memset(&kept_codes[t], 0, sizeof kept_codes[t]);
    }
    tx->stage_done[TSEG_STAGE_SCORE] = 1;
    tx->stage_seconds[TSEG_STAGE_SCORE] = tseg_time_now() - t0;
done:
    if (kept_codes) tseg_sparse_codes_free(kept_codes, tx->n_kept);
    tseg_free(kept_codes);
    tseg_free(y);
    tseg_free(kept_index);
    if (rc != TSEG_OK) {
        if (tx->codes) tseg_sparse_codes_free(tx->codes, n);
        tseg_free(tx->codes);
        tseg_free(tx->l2_errors);
        tseg_free(tx->is_kept);
        tx->codes = NULL;
        tx->l2_errors = NULL;
        tx->is_kept = NULL;
        tx->n_kept = 0;
    }
    return rc;
}

/* --------------------------------------------------------------- select */

static tseg_status copy_code(const tseg_sparse_code *src, tseg_sparse_code *dst)
{
    *dst = *src;
    dst->indices = NULL;
    dst->weights = NULL;
    if (src->n_nonzero > 0) {
        dst->indices = tseg_malloc_array((size_t)src->n_nonzero, sizeof(int32_t));
        dst->weights = tseg_malloc_array((size_t)src->n_nonzero, sizeof(double));
        if (!dst->indices || !dst->weights) {
            tseg_free(dst->indices);
            tseg_free(dst->weights);
            memset(dst, 0, sizeof *dst);
            return TSEG_NOMEM;
        }
        memcpy(dst->indices, src->indices, (size_t)src->n_nonzero * sizeof(int32_t));
        memcpy(dst->weights, src->weights, (size_t)src->n_nonzero * sizeof(double));
    }
    return TSEG_OK;
}

/* Renumber face ids so segments are numbered by their first face (deterministic, compact). */
static int32_t renumber_by_first_face(int32_t n_faces, int32_t n_ids, int32_t *face_ids,
                                      int32_t *out_old_of_new)
{
    int32_t *map = tseg_malloc_array((size_t)(n_ids > 0 ? n_ids : 1), sizeof(int32_t));
    if (!map) return -1;
    for (int32_t i = 0; i < n_ids; i++) map[i] = -1;
    int32_t next = 0;
    for (int32_t f = 0; f < n_faces; f++) {
        int32_t old = face_ids[f];
        if (map[old] < 0) {
            map[old] = next;
            if (out_old_of_new) out_old_of_new[next] = old;
            next++;
        }
        face_ids[f] = map[old];
    }
    tseg_free(map);
    return next;
}

/* Sums over the patch-graph entries leaving candidate i (from one of its patches to a patch
   outside it) of values[k][a], for nv per-entry arrays; in [n_patches] is scratch, all 0 on
   entry and on return. */
static void candidate_boundary_sums(const tseg_patches *pt, const tseg_candidates *cand,
                                    int32_t i, uint8_t *in, int nv,
                                    const double *const *values, double *out_sums)
{
    for (int k = 0; k < nv; k++) out_sums[k] = 0;
    for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
        in[cand->seg_patches[q]] = 1;
    for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++) {
        int32_t p = cand->seg_patches[q];
        for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++)
            if (!in[pt->adj[a]])
                for (int k = 0; k < nv; k++) out_sums[k] += values[k][a];
    }
    for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
        in[cand->seg_patches[q]] = 0;
}

/*
 * Boundary weakness of every candidate (tseg_transfer_params.boundary_weight): P(e) = the
 * fraction of the generated segmentations except the whole-component one (the randomized
 * cuts and the highest-min-cut ones, Sec. 3) whose segments lie on different sides of
 * patch-graph edge e - the partition function of [GF08] Sec. 3 over our segmentations. Then
 * out_b[i] = sum over edges e leaving candidate i of length(e) (1 - P(e))^power / L, L = the
 * total patch-graph edge length, so a cover's sum is twice the normalised length of its
 * rarely-cut boundary. NULL-safe only for valid candidates (as the describe stage checked).
 */
static tseg_status boundary_weakness(const tseg_patches *pt, const tseg_candidates *cand,
                                     double power, int32_t k_max, double *out_b)
{
    int32_t np = pt->n_patches, n = cand->n_segments;
    int32_t n_adj = pt->adj_start[np];
    double *cut = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    int32_t *label = tseg_malloc_array((size_t)np, sizeof(int32_t));
    uint8_t *in = tseg_calloc((size_t)np, 1);
    if (!cut || !label || !in) {
        tseg_free(cut);
        tseg_free(label);
        tseg_free(in);
        return TSEG_NOMEM;
    }
    int32_t n_used = 0;
    for (int32_t j = 1; j < cand->n_segmentations; j++) {
        if (k_max > 0 && cand->segm_k && cand->segm_k[j] > k_max) continue;
        for (int32_t p = 0; p < np; p++) label[p] = -1;
        for (int32_t t = cand->segm_start[j]; t < cand->segm_start[j + 1]; t++) {
            int32_t s = cand->segm_segments[t];
            for (int32_t q = cand->seg_start[s]; q < cand->seg_start[s + 1]; q++)
                label[cand->seg_patches[q]] = t;
        }
        for (int32_t p = 0; p < np; p++)
            for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++)
                if (label[p] != label[pt->adj[a]]) cut[a] += 1.0;
        n_used++;
    }
    double total_length = 0;
    for (int32_t a = 0; a < n_adj; a++) {
        cut[a] = n_used > 0 ? cut[a] / (double)n_used : 0.0;
        total_length += 0.5 * pt->adj_length[a]; /* each edge appears twice in the CSR */
    }
    /* cut[a] becomes the entry's weakness len(e) (1 - P(e))^power */
    for (int32_t a = 0; a < n_adj; a++) cut[a] = pt->adj_length[a] * pow(1.0 - cut[a], power);
    const double *values[1] = {cut};
    for (int32_t i = 0; i < n; i++) {
        double b = 0;
        candidate_boundary_sums(pt, cand, i, in, 1, values, &b);
        out_b[i] = total_length > 0 ? b / total_length : 0.0;
    }
    tseg_free(cut);
    tseg_free(label);
    tseg_free(in);
    return TSEG_OK;
}

/* Consensus costs of all candidates (params.consensus; segment/consensus.c): the generated
   segmentations weighted by their L2 reconstruction errors. *out [n_candidates], owned by the
   caller. */
static tseg_status consensus_costs(const tseg_transfer *tx, double **out, tseg_error *err)
{
    const tseg_candidates *cand = &tx->candidates;
    *out = NULL;
    double *weights = tseg_malloc_array((size_t)cand->n_segmentations, sizeof(double));
    double *costs = tseg_malloc_array((size_t)(cand->n_segments > 0 ? cand->n_segments : 1),
                                      sizeof(double));
    tseg_status rc = TSEG_OK;
    if (!weights || !costs) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    rc = tseg_consensus_weights(&tx->patches, cand, tx->l2_errors,
                                tx->params.consensus_temperature, weights, err);
    if (rc == TSEG_OK)
        rc = tseg_consensus_costs(&tx->patches, cand, weights, tx->params.consensus_theta,
                                  costs, err);
    if (rc == TSEG_OK) {
        *out = costs;
        costs = NULL;
    }
done:
    tseg_free(weights);
    tseg_free(costs);
    return rc;
}

/*
 * The boundary prior of every candidate (params.boundary_prior_weight): the length-weighted
 * mean, over the mesh edges on the candidate's boundary (between one of its patches and a
 * patch outside it), of the likelihood ratio P(c) / p0 of the edge's cell
 * (load_boundary_prior): above 1 where the retrieved shapes' humans cut more often than on
 * average. A candidate without boundary (a whole component) scores 0. out_score
 * [n_candidates].
 */
static tseg_status boundary_prior_scores(const tseg_transfer *tx, double *out_score)
{
    const tseg_patches *pt = &tx->patches;
    const tseg_candidates *cand = &tx->candidates;
    int32_t np = pt->n_patches, n_adj = pt->adj_start[np];
    double *len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    double *ratio_len = tseg_calloc((size_t)(n_adj > 0 ? n_adj : 1), sizeof(double));
    uint8_t *in = tseg_calloc((size_t)np, 1);
    if (!len || !ratio_len || !in) {
        tseg_free(len);
        tseg_free(ratio_len);
        tseg_free(in);
        return TSEG_NOMEM;
    }
    patch_edge_ratio_sums(tx, len, ratio_len);
    const double *values[2] = {len, ratio_len};
    for (int32_t i = 0; i < cand->n_segments; i++) {
        double sums[2];
        candidate_boundary_sums(pt, cand, i, in, 2, values, sums);
        out_score[i] = sums[0] > 0 ? sums[1] / sums[0] : 0.0;
    }
    tseg_free(len);
    tseg_free(ratio_len);
    tseg_free(in);
    return TSEG_OK;
}

/*
 * Thickness contrast of every candidate (params.contrast_weight): |mean log SDF of the
 * candidate - mean log SDF of the patches adjacent to it from outside|, both area-weighted
 * over the patches' faces (ctx->sdf, the filled shape diameter; faces without a positive
 * value are left out). A log ratio, so unchanged by scale; pose-oblivious as the SDF is. A
 * candidate without outside neighbours (a whole component) scores 0. out_c [n_candidates].
 */
static tseg_status contrast_scores(const tseg_transfer *tx, double *out_c)
{
    const tseg_patches *pt = &tx->patches;
    const tseg_candidates *cand = &tx->candidates;
    int32_t np = pt->n_patches;
    double *log_sdf = tseg_calloc((size_t)np, sizeof(double));
    double *area = tseg_calloc((size_t)np, sizeof(double));
    int32_t *mark = tseg_malloc_array((size_t)np, sizeof(int32_t));
    if (!log_sdf || !area || !mark) {
        tseg_free(log_sdf);
        tseg_free(area);
        tseg_free(mark);
        return TSEG_NOMEM;
    }
    for (int32_t f = 0; f < tx->mesh->n_faces; f++) {
        double v = tx->context->sdf[f], a = tx->context->face_areas[f];
        if (!(v > 0) || !isfinite(v) || !(a > 0) || !isfinite(a)) continue;
        int32_t p = pt->face_patch[f];
        log_sdf[p] += a * log(v);
        area[p] += a;
    }
    for (int32_t p = 0; p < np; p++) {
        if (area[p] > 0) log_sdf[p] /= area[p];
        mark[p] = -1;
    }
    /* mark[p] = i: patch p is inside candidate i (2 i) or already counted outside (2 i + 1). */
    for (int32_t i = 0; i < cand->n_segments; i++) {
        double in_sum = 0, in_area = 0, out_sum = 0, out_area = 0;
        for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
            mark[cand->seg_patches[q]] = 2 * i;
        for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++) {
            int32_t p = cand->seg_patches[q];
            in_sum += area[p] * log_sdf[p];
            in_area += area[p];
            for (int32_t a = pt->adj_start[p]; a < pt->adj_start[p + 1]; a++) {
                int32_t o = pt->adj[a];
                if (mark[o] == 2 * i || mark[o] == 2 * i + 1) continue;
                mark[o] = 2 * i + 1;
                out_sum += area[o] * log_sdf[o];
                out_area += area[o];
            }
        }
        out_c[i] = in_area > 0 && out_area > 0
                       ? on_grid(fabs(in_sum / in_area - out_sum / out_area))
                       : 0.0;
    }
    tseg_free(log_sdf);
    tseg_free(area);
    tseg_free(mark);
    return TSEG_OK;
}

tseg_status tseg_transfer_select(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_SELECT, err);
    if (rc != TSEG_OK) return rc;
    if (tx->stage_done[TSEG_STAGE_SELECT]) return TSEG_OK;
    double t0 = tseg_time_now();
    stage_reporter sr;
    stage_reporter_init(&sr, tx, rep);
    const tseg_candidates *cand = &tx->candidates;
    int32_t n = cand->n_segments, m = tx->n_kept;
    int32_t *kept = NULL, *local_of = NULL, *start = NULL, *fallback = NULL, *patch_seg = NULL,
            *old_of_new = NULL;
    double *energy = NULL;
    double *rand_cost = NULL; /* [n] Rand-disagreement costs (oracle or params.consensus) */
    int32_t n_fallback = 0;
    free_output(tx);
    kept = tseg_malloc_array((size_t)m, sizeof(int32_t));
    local_of = tseg_malloc_array((size_t)n, sizeof(int32_t));
    start = tseg_malloc_array((size_t)m + 1, sizeof(int32_t));
    energy = tseg_malloc_array((size_t)m, sizeof(double));
    fallback = tseg_malloc_array((size_t)tx->patches.n_patches, sizeof(int32_t));
    patch_seg = tseg_malloc_array((size_t)tx->patches.n_patches, sizeof(int32_t));
    if (!kept || !local_of || !start || !energy || !fallback || !patch_seg) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    /* The kept candidates as a CSR over the original seg_patches array: kept candidate t
       covers seg_patches[seg_start[kept[t]] ..]; build a compact copy. */
    int32_t total = 0, k = 0;
    double mesh_area = 0;
    {
        /* k~ = round(sum_r w_r k_q(r) / sum_r w_r), w_r = 1 / (rank + 1): on 57 PSB models
           (leave-one-out, RI at the resulting k) it beat the plain mean (0.149), the median
           (0.166), top-1 (0.151) and other order statistics, at 0.145, and even the mode of
           the model's own human counts (0.149). Labeling (full labeled PSB, category
           consensus): k_rank_power 0 / 1 / 4 -> 78.2% / 78.3% / 78.0%. */
        double sum = 0, wsum = 0;
        for (int32_t r = 0; r < tx->n_retrieved; r++) {
            double kp = tx->params.k_rank_power;
            double w = kp == 1.0 ? 1.0 / (double)(r + 1) : pow((double)(r + 1), -kp);
            sum += w * tx->kq[r];
            wsum += w;
        }
        tx->k_retrieved = wsum > 0 ? (int32_t)lround(sum / wsum) : 1;
        if (tx->k_retrieved < 1) tx->k_retrieved = 1;
    }
    /* Rand-disagreement costs replace Eq. 2's: against the oracle references when set, else
       against the generated segmentations (params.consensus 1). */
    int use_rand_cost = tx->n_references > 0 || tx->params.consensus == 1;
    if (tx->n_references > 0) {
        rand_cost = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!rand_cost) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        rc = tseg_consensus_reference_costs(&tx->patches, cand, tx->n_references,
                                            tx->references, rand_cost, err);
        if (rc != TSEG_OK) goto done;
    } else if (tx->params.consensus == 1 || tx->params.consensus == 2) {
        rc = consensus_costs(tx, &rand_cost, err);
        if (rc != TSEG_OK) goto done;
    }
    if (!use_rand_cost && tx->params.boundary_weight != 0) {
        tx->boundary_weakness = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!tx->boundary_weakness ||
            boundary_weakness(&tx->patches, cand, tx->params.boundary_power,
                              tx->params.boundary_k_factor > 0
                                  ? (int32_t)lround(tx->params.boundary_k_factor *
                                                    (double)tx->k_retrieved)
                                  : 0,
                              tx->boundary_weakness) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
    const double *weakness = tx->boundary_weakness;
    for (int32_t q = 0; q < tx->patches.n_patches; q++) mesh_area += tx->patches.patch_area[q];
    for (int32_t i = 0; i < n; i++) {
        local_of[i] = -1;
        if (!tx->is_kept[i]) continue;
        local_of[i] = k;
        kept[k] = i;
        if (use_rand_cost) {
            energy[k] = rand_cost[i];
        } else {
            energy[k] = tx->codes[i].energy;
            if (tx->params.energy_area_power != 0 && mesh_area > 0) {
                double area = 0;
                for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
                    area += tx->patches.patch_area[cand->seg_patches[q]];
                energy[k] *= pow(area / mesh_area, tx->params.energy_area_power);
            }
            if (weakness) energy[k] += tx->params.boundary_weight * weakness[i];
        }
        k++;
        total += cand->seg_start[i + 1] - cand->seg_start[i];
    }
    int32_t *patches_csr = tseg_malloc_array((size_t)(total > 0 ? total : 1), sizeof(int32_t));
    if (!patches_csr) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    start[0] = 0;
    for (int32_t t = 0; t < m; t++) {
        int32_t i = kept[t];
        int32_t len = cand->seg_start[i + 1] - cand->seg_start[i];
        memcpy(patches_csr + start[t], cand->seg_patches + cand->seg_start[i],
               (size_t)len * sizeof(int32_t));
        start[t + 1] = start[t] + len;
    }
    if (cand->n_segmentations > 0 && cand->segm_start)
        for (int32_t t = cand->segm_start[0]; t < cand->segm_start[1]; t++) {
            int32_t s = cand->segm_segments[t];
            if (s >= 0 && s < n && local_of[s] >= 0 && n_fallback < tx->patches.n_patches)
                fallback[n_fallback++] = local_of[s];
        }
    tseg_select_params sp = tx->params.select;
    if (use_rand_cost) {
        /* The costs are expected Rand disagreements: no reward per segment (Eq. 2's alpha). */
        sp.alpha = 0;
        sp.error_weight = 1;
    } else if (tx->params.energy_quantile > 0 && tx->params.energy_quantile < 1 && m > 0) {
        double *sorted = tseg_malloc_array((size_t)m, sizeof(double));
        if (!sorted) {
            tseg_free(patches_csr);
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        memcpy(sorted, energy, (size_t)m * sizeof(double));
        qsort(sorted, (size_t)m, sizeof(double), compare_double);
        double q = sorted[(size_t)(tx->params.energy_quantile * (double)(m - 1) + 0.5)];
        tseg_free(sorted);
        if (q > 0) sp.error_weight = sp.alpha / q;
    }
    tx->error_weight_used = sp.error_weight;
    /* The boundary prior: a segment whose boundary runs where the retrieved shapes' humans
       cut is worth more, cost ew E'_i - alpha_prior - w r_i with r_i its mean likelihood
       ratio (boundary_prior_scores); alpha_prior replaces Eq. 2's alpha. */
    if (!use_rand_cost && tx->boundary_ratio && tx->params.boundary_prior_weight > 0 &&
        sp.error_weight > 0) {
        tx->boundary_prior = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!tx->boundary_prior || boundary_prior_scores(tx, tx->boundary_prior) != TSEG_OK) {
            tseg_free(patches_csr);
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        sp.alpha = tx->params.boundary_prior_alpha;
        for (int32_t t = 0; t < m; t++)
            energy[t] -= tx->params.boundary_prior_weight * tx->boundary_prior[kept[t]] /
                         sp.error_weight;
    }
    /* The thickness contrast: a segment that differs in thickness from its surroundings is
       worth more, cost - w_c c_i (contrast_scores). */
    if (!use_rand_cost && tx->params.contrast_weight > 0 && sp.error_weight > 0) {
        tx->contrast = tseg_malloc_array((size_t)(n > 0 ? n : 1), sizeof(double));
        if (!tx->contrast || contrast_scores(tx, tx->contrast) != TSEG_OK) {
            tseg_free(patches_csr);
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        for (int32_t t = 0; t < m; t++)
            energy[t] -= tx->params.contrast_weight * tx->contrast[kept[t]] / sp.error_weight;
    }
    if (!use_rand_cost && tx->params.consensus == 2 && sp.error_weight > 0)
        for (int32_t t = 0; t < m; t++)
            energy[t] += tx->params.consensus_weight * rand_cost[kept[t]] / sp.error_weight;
    if (sp.fixed_k <= 0 && tx->params.auto_k == TSEG_AUTO_K_RETRIEVED) {
        sp.fixed_k = (int32_t)lround(tx->params.k_scale * (double)tx->k_retrieved);
        if (sp.fixed_k < 1) sp.fixed_k = 1;
    } else if (sp.fixed_k <= 0 && tx->params.auto_k == TSEG_AUTO_K_BOUNDED) {
        sp.k_lower = (int32_t)lround(tx->params.k_low * (double)tx->k_retrieved);
        sp.k_upper = (int32_t)lround(tx->params.k_high * (double)tx->k_retrieved);
        if (sp.k_lower < 1) sp.k_lower = 1;
        if (sp.k_upper < sp.k_lower) sp.k_upper = sp.k_lower;
    }
    rc = tseg_select_solve(tx->patches.n_patches, m, start, patches_csr, energy, fallback,
                           n_fallback, &sp, &sr.rep, &tx->selection, err);
    tseg_free(patches_csr);
    if (rc != TSEG_OK) goto done;
    /* selection -> candidate indices */
    for (int32_t t = 0; t < tx->selection.n_selected; t++)
        tx->selection.selected[t] = kept[tx->selection.selected[t]];
    /* per-face ids */
    for (int32_t p = 0; p < tx->patches.n_patches; p++) patch_seg[p] = -1;
    for (int32_t t = 0; t < tx->selection.n_selected; t++) {
        int32_t i = tx->selection.selected[t];
        for (int32_t q = cand->seg_start[i]; q < cand->seg_start[i + 1]; q++)
            patch_seg[cand->seg_patches[q]] = t;
    }
    tx->face_segment = tseg_malloc_array((size_t)tx->mesh->n_faces, sizeof(int32_t));
    old_of_new = tseg_malloc_array((size_t)(tx->selection.n_selected + 1), sizeof(int32_t));
    if (!tx->face_segment || !old_of_new) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t f = 0; f < tx->mesh->n_faces; f++) {
        int32_t s = patch_seg[tx->patches.face_patch[f]];
        if (s < 0) {
            rc = tseg_error_set(err, TSEG_SOLVER, "transfer: face %d is in no selected segment",
                                (int)f);
            goto done;
        }
        tx->face_segment[f] = s;
    }
    tx->n_segments = renumber_by_first_face(tx->mesh->n_faces, tx->selection.n_selected,
                                            tx->face_segment, old_of_new);
    if (tx->n_segments < 0) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    tx->segment_candidate = tseg_malloc_array((size_t)tx->n_segments, sizeof(int32_t));
    tx->segment_codes = tseg_calloc((size_t)tx->n_segments, sizeof(tseg_sparse_code));
    if (!tx->segment_candidate || !tx->segment_codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t s = 0; s < tx->n_segments; s++) {
        int32_t i = tx->selection.selected[old_of_new[s]];
        tx->segment_candidate[s] = i;
        if (copy_code(&tx->codes[i], &tx->segment_codes[s]) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
    }
    if (tx->n_segments == 1 && tx->params.select.fixed_k != 1)
        warnf(&sr, "the selection kept the whole mesh as one segment");
    tx->stage_done[TSEG_STAGE_SELECT] = 1;
    tx->stage_seconds[TSEG_STAGE_SELECT] = tseg_time_now() - t0;
done:
    tseg_free(kept);
    tseg_free(local_of);
    tseg_free(start);
    tseg_free(energy);
    tseg_free(rand_cost);
    tseg_free(fallback);
    tseg_free(patch_seg);
    tseg_free(old_of_new);
    if (rc != TSEG_OK) free_output(tx);
    return rc;
}

tseg_status tseg_transfer_set_references(tseg_transfer *tx, int32_t n_references,
                                         const int32_t *const *references, tseg_error *err)
{
    if (!tx || n_references < 0 || (n_references > 0 && !references))
        return tseg_error_set(err, TSEG_INVAL, "transfer: bad references");
    tx->n_references = n_references;
    tx->references = n_references > 0 ? references : NULL;
    free_output(tx);
    return TSEG_OK;
}

/* --------------------------------------------------------------- given segmentation */

tseg_status tseg_transfer_set_segmentation(tseg_transfer *tx, const int32_t *face_segment,
                                           int32_t n_segments, const tseg_reporter *rep,
                                           tseg_error *err)
{
    (void)rep;
    tseg_status rc = require(tx, TSEG_STAGE_PATCHES, err);
    if (rc != TSEG_OK) return rc;
    int32_t n_faces = tx->mesh->n_faces;
    double *desc = NULL;
    if (!face_segment || n_segments < 1)
        return tseg_error_set(err, TSEG_INVAL, "transfer: empty segmentation");
    for (int32_t f = 0; f < n_faces; f++)
        if (face_segment[f] < 0 || face_segment[f] >= n_segments)
            return tseg_error_set(err, TSEG_FORMAT, "segmentation: face %d has segment %d of %d",
                                  (int)f, (int)face_segment[f], (int)n_segments);
    free_output(tx);
    double t0 = tseg_time_now();
    tx->face_segment = tseg_malloc_array((size_t)n_faces, sizeof(int32_t));
    if (!tx->face_segment) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    memcpy(tx->face_segment, face_segment, (size_t)n_faces * sizeof(int32_t));
    /* compact ids (a .seg file may skip ids) */
    tx->n_segments = renumber_by_first_face(n_faces, n_segments, tx->face_segment, NULL);
    if (tx->n_segments < 0) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    desc = tseg_malloc_array((size_t)tx->n_segments * TSEG_DESCRIBE_DIMS, sizeof(double));
    tx->segment_candidate = tseg_malloc_array((size_t)tx->n_segments, sizeof(int32_t));
    tx->segment_codes = tseg_calloc((size_t)tx->n_segments, sizeof(tseg_sparse_code));
    if (!desc || !tx->segment_candidate || !tx->segment_codes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t s = 0; s < tx->n_segments; s++) tx->segment_candidate[s] = -1;
    rc = tseg_describe_segmentation(tx->context, tx->face_segment, tx->n_segments, desc);
    if (rc != TSEG_OK) {
        rc = tseg_error_set(err, rc, "transfer: describing the given segments: %s",
                            tseg_status_str(rc));
        goto done;
    }
    rc = ensure_dictionary(tx, err);
    if (rc != TSEG_OK) goto done;
    rc = tseg_sparse_l1_solve(tx->dictionary, desc, tx->n_segments, tx->segment_codes, err);
    if (rc != TSEG_OK) goto done;
    tx->stage_seconds[TSEG_STAGE_SCORE] = tseg_time_now() - t0;
done:
    tseg_free(desc);
    if (rc != TSEG_OK) free_output(tx);
    return rc;
}

/* --------------------------------------------------------------- labeling */

static int compare_int64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

tseg_status tseg_segment_adjacency(const tseg_topology *topology, const int32_t *face_segment,
                                   int32_t n_segments, int32_t **out_edges,
                                   int32_t *out_n_edges)
{
    *out_edges = NULL;
    *out_n_edges = 0;
    if (n_segments < 1) return TSEG_OK;
    /* Every cut edge gives a (a < b) key; sorted and made unique. */
    tseg_vec pairs;
    tseg_vec_init(&pairs, sizeof(int64_t));
    for (int32_t f = 0; f < topology->n_faces; f++)
        for (int e = 0; e < 3; e++) {
            int32_t g = topology->face_neighbors[3 * (size_t)f + (size_t)e];
            if (g <= f) continue; /* each edge once; -1 = boundary */
            int32_t a = face_segment[f], b = face_segment[g];
            if (a == b) continue;
            if (a > b) {
                int32_t t = a;
                a = b;
                b = t;
            }
            int64_t key = (int64_t)a * (int64_t)n_segments + b;
            if (tseg_vec_push(&pairs, &key) != TSEG_OK) {
                tseg_vec_free(&pairs);
                return TSEG_NOMEM;
            }
        }
    int64_t *keys = pairs.data;
    size_t n = pairs.size;
    if (n > 1) qsort(keys, n, sizeof *keys, compare_int64);
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (u == 0 || keys[i] != keys[u - 1]) keys[u++] = keys[i];
    int32_t *edges = tseg_malloc_array(u > 0 ? 2 * u : 1, sizeof(int32_t));
    if (!edges) {
        tseg_vec_free(&pairs);
        return TSEG_NOMEM;
    }
    for (size_t i = 0; i < u; i++) {
        edges[2 * i] = (int32_t)(keys[i] / n_segments);
        edges[2 * i + 1] = (int32_t)(keys[i] % n_segments);
    }
    tseg_vec_free(&pairs);
    *out_edges = edges;
    *out_n_edges = (int32_t)u;
    return TSEG_OK;
}

/*
 * The pairwise costs of Eq. 7 per segment pair, and the per-column weight scale.
 * Adjacent pairs (*edges on entry): nonadjacent_penalty where `compat` says the labels never
 * touch in the database, same_label_penalty for equal labels. With cooccur_penalty > 0 every
 * other segment pair is appended to *edges and every pair (adjacent or not) also pays
 * cooccur_penalty for labels p != q that no retrieved shape's labeling holds together.
 * With relation_weight > 0 (tseg_label_params) every pair is appended likewise and pays the
 * relational cost (relation_costs).
 * column_scale: 1 / (rank + 1)^rank_power of the column's shape (NULL when rank_power = 0).
 */
/*
 * The relational term (label.relation_weight) added to cost[n_edges][L][L]: for segment pair
 * t = (i, j) and labels (p, q), w / (S - 1) times the mean over the retrieved shapes that hold
 * two distinct components a (label p) and b (label q) of min |d_ij - D_ab|, d and D the
 * geodesic distances between the parts over the mean centricity (part_distances, each
 * symmetrized; D from build_label_components), each difference capped at 1 (parts on
 * different connected components are 1e3 apart, which would otherwise outweigh everything
 * else). Label pairs p != q that no retrieved shape holds pay nothing here (cooccur_penalty
 * is the term for them). p == q with no shape holding two components of the label: nothing
 * for adjacent segments (two pieces of one over-cut part, e.g. a table top cut in two), and
 * w min(d, 1) for segments apart, as if D = 0: otherwise one label that never pairs with
 * itself would be free of every relational cost, and giving it to many segments the
 * cheapest way out (both lenses of a pair of glasses labeled "middle"). Dividing by S - 1
 * keeps one segment's relational cost, summed over its partners, on the scale of its unary
 * cost (<= 1).
 */
static tseg_status relation_costs(const tseg_transfer *tx, int32_t n_edges, int32_t n_adjacent,
                                  const int32_t *edges, double *cost, tseg_error *err)
{
    int32_t L = tx->n_labels, S = tx->n_segments, R = tx->n_retrieved;
    size_t n_cols = (size_t)tx->segments.n, per = (size_t)L * (size_t)L;
    double w = tx->params.label.relation_weight / (double)(S > 1 ? S - 1 : 1);
    int32_t *start = NULL, *faces = NULL, *order = NULL, *shape_start = NULL;
    double *dseg = NULL, *sum = NULL, *best = NULL;
    int32_t *cnt = NULL;
    tseg_status rc = TSEG_OK;
    if (!tx->column_relation || S < 2 || n_edges < 1) return TSEG_OK;
    if (group_faces(S, tx->mesh->n_faces, tx->face_segment, &start, &faces) != TSEG_OK)
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    dseg = tseg_malloc_array((size_t)S * (size_t)S, sizeof(double));
    order = tseg_malloc_array(n_cols ? n_cols : 1, sizeof(int32_t));
    shape_start = tseg_calloc((size_t)R + 1, sizeof(int32_t));
    sum = tseg_malloc_array(per, sizeof(double));
    best = tseg_malloc_array(per, sizeof(double));
    cnt = tseg_malloc_array(per, sizeof(int32_t));
    if (!dseg || !order || !shape_start || !sum || !best || !cnt) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t i = 0; i < S; i++)
        if (start[i + 1] == start[i]) goto done; /* an empty segment: no relations at all */
    rc = part_distances(tx->mesh, &tx->topology, tx->context->face_areas,
                        tx->context->mean_centricity, start, faces, S,
                        tx->params.label.relation_mode, dseg, (size_t)S, err);
    if (rc != TSEG_OK) goto done;
    /* the labeled columns grouped by retrieved shape, in rank order */
    int32_t n_order = 0;
    for (int32_t r = 0; r < R; r++) {
        shape_start[r] = n_order;
        for (size_t c = 0; c < n_cols; c++)
            if (tx->segments.shape_ids[c] == tx->retrieved_ids[r] && tx->column_labels[c] >= 0 &&
                tx->column_labels[c] < L)
                order[n_order++] = (int32_t)c;
    }
    shape_start[R] = n_order;
    for (int32_t t = 0; t < n_edges; t++) {
        int32_t i = edges[2 * t], j = edges[2 * t + 1];
        double d = 0.5 * (dseg[(size_t)i * (size_t)S + (size_t)j] +
                          dseg[(size_t)j * (size_t)S + (size_t)i]);
        for (size_t pq = 0; pq < per; pq++) sum[pq] = 0, cnt[pq] = 0;
        for (int32_t r = 0; r < R; r++) {
            for (size_t pq = 0; pq < per; pq++) best[pq] = INFINITY;
            for (int32_t u = shape_start[r]; u < shape_start[r + 1]; u++)
                for (int32_t v = shape_start[r]; v < shape_start[r + 1]; v++) {
                    if (u == v) continue;
                    size_t a = (size_t)order[u], b = (size_t)order[v];
                    double D = 0.5 * (tx->column_relation[a * n_cols + b] +
                                      tx->column_relation[b * n_cols + a]);
                    if (!isfinite(D)) continue;
                    size_t pq = (size_t)tx->column_labels[a] * (size_t)L +
                                (size_t)tx->column_labels[b];
                    double e = fmin(fabs(d - D), 1.0);
                    if (e < best[pq]) best[pq] = e;
                }
            for (size_t pq = 0; pq < per; pq++)
                if (isfinite(best[pq])) sum[pq] += best[pq], cnt[pq]++;
        }
        for (size_t pq = 0; pq < per; pq++) {
            if (cnt[pq] > 0)
                cost[(size_t)t * per + pq] += w * sum[pq] / (double)cnt[pq];
            else if (pq % ((size_t)L + 1) == 0 && t >= n_adjacent) /* p == q, apart */
                cost[(size_t)t * per + pq] += w * fmin(d, 1.0);
        }
    }
done:
    tseg_free(start);
    tseg_free(faces);
    tseg_free(dseg);
    tseg_free(order);
    tseg_free(shape_start);
    tseg_free(sum);
    tseg_free(best);
    tseg_free(cnt);
    return rc;
}

static tseg_status label_pair_costs(const tseg_transfer *tx, const uint8_t *compat,
                                    int32_t **edges, int32_t *n_edges, double **out_cost,
                                    double **out_scale, tseg_error *err)
{
    const tseg_label_params *lp = &tx->params.label;
    int32_t L = tx->n_labels, S = tx->n_segments, R = tx->n_retrieved;
    size_t n_cols = (size_t)tx->segments.n;
    uint8_t *cooc = NULL, *has = NULL, *adjacent = NULL;
    *out_cost = NULL;
    *out_scale = NULL;
    int use_cooc = lp->cooccur_penalty > 0 && S > 1;
    int use_rel = lp->relation_weight > 0 && S > 1 && S >= lp->relation_min_segments &&
                  tx->column_relation;
    int32_t n_adjacent = *n_edges; /* the adjacent pairs stay first */
    if (lp->rank_power != 0 && n_cols > 0) {
        double *scale = tseg_malloc_array(n_cols, sizeof(double));
        if (!scale) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        for (size_t c = 0; c < n_cols; c++) {
            int32_t rank = R;
            for (int32_t r = 0; r < R; r++)
                if (tx->retrieved_ids[r] == tx->segments.shape_ids[c]) {
                    rank = r;
                    break;
                }
            scale[c] = pow(1.0 + (double)rank, -lp->rank_power);
        }
        *out_scale = scale;
    }
    if (use_cooc) {
        cooc = tseg_calloc((size_t)L * (size_t)L, 1);
        has = tseg_calloc((size_t)L, 1);
        if (!cooc || !has) goto nomem;
        for (int32_t r = 0; r < R; r++) {
            memset(has, 0, (size_t)L);
            for (size_t c = 0; c < n_cols; c++) {
                int32_t l = tx->column_labels[c];
                if (tx->segments.shape_ids[c] == tx->retrieved_ids[r] && l >= 0 && l < L) has[l] = 1;
            }
            for (int32_t a = 0; a < L; a++)
                for (int32_t b = 0; b < L && has[a]; b++)
                    if (has[b]) cooc[(size_t)a * (size_t)L + (size_t)b] = 1;
        }
    }
    if (use_cooc || use_rel) {
        adjacent = tseg_calloc((size_t)S * (size_t)S, 1);
        if (!adjacent) goto nomem;
        for (int32_t t = 0; t < *n_edges; t++) {
            int32_t i = (*edges)[2 * t], j = (*edges)[2 * t + 1];
            adjacent[(size_t)i * (size_t)S + (size_t)j] = adjacent[(size_t)j * (size_t)S + (size_t)i] = 1;
        }
        int32_t n_all = (int32_t)((int64_t)S * (S - 1) / 2);
        int32_t *grown = tseg_realloc_array(*edges, (size_t)n_all * 2u, sizeof(int32_t));
        if (!grown) goto nomem;
        *edges = grown;
        int32_t t = *n_edges;
        for (int32_t i = 0; i < S; i++)
            for (int32_t j = i + 1; j < S; j++)
                if (!adjacent[(size_t)i * (size_t)S + (size_t)j]) {
                    grown[2 * t] = i;
                    grown[2 * t + 1] = j;
                    t++;
                }
        *n_edges = t;
    }
    size_t per = (size_t)L * (size_t)L;
    double *cost = tseg_malloc_array(*n_edges > 0 ? (size_t)*n_edges * per : 1, sizeof(double));
    if (!cost) goto nomem;
    for (int32_t t = 0; t < *n_edges; t++)
        for (int32_t p = 0; p < L; p++)
            for (int32_t q = 0; q < L; q++) {
                double w = 0;
                size_t pq = (size_t)p * (size_t)L + (size_t)q;
                if (t < n_adjacent) {
                    if (p == q) w = lp->same_label_penalty;
                    else if (!compat[pq]) w = lp->nonadjacent_penalty;
                }
                if (use_cooc && p != q && !cooc[pq]) w += lp->cooccur_penalty;
                cost[(size_t)t * per + pq] = w;
            }
    if (use_rel) {
        tseg_status rc = relation_costs(tx, *n_edges, n_adjacent, *edges, cost, err);
        if (rc != TSEG_OK) {
            tseg_free(cost);
            tseg_free(cooc);
            tseg_free(has);
            tseg_free(adjacent);
            tseg_free(*out_scale);
            *out_scale = NULL;
            return rc;
        }
    }
    *out_cost = cost;
    tseg_free(cooc);
    tseg_free(has);
    tseg_free(adjacent);
    return TSEG_OK;
nomem:
    tseg_free(cooc);
    tseg_free(has);
    tseg_free(adjacent);
    tseg_free(*out_scale);
    *out_scale = NULL;
    return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
}

/* The output segments' codes (Eq. 1) re-solved with the label stage's own lambda,
   standardization and block weights, over the columns with keep[c] != 0 (keep NULL: all),
   for the unary costs only; the selection keeps its own codes. Indices in the result refer
   to tx->segments as always. */
/*
 * The labeling's descriptors (built once per labeling for the label codes and then the
 * nearest-part votes, which scale them to unit length): cols [n_keep * dims] the columns kept (keep[c],
 * all when keep is NULL), orig [n_keep] their column indices, desc [S * dims] the output
 * segments; with label.position_weight each grows by the position values times the weight.
 */
typedef struct label_descriptors {
    double *cols, *desc;
    int32_t *orig;
    int32_t n_keep;
    size_t dims;
} label_descriptors;

static void label_descriptors_free(label_descriptors *ld)
{
    tseg_free(ld->cols);
    tseg_free(ld->desc);
    tseg_free(ld->orig);
    memset(ld, 0, sizeof *ld);
}

static tseg_status label_descriptors_build(const tseg_transfer *tx, const uint8_t *keep,
                                           label_descriptors *ld, tseg_error *err)
{
    memset(ld, 0, sizeof *ld);
    int32_t S = tx->n_segments;
    const tseg_label_params *lp = &tx->params.label;
    int with_position = lp->position_weight > 0 && tx->column_position;
    size_t n_cols = (size_t)tx->segments.n, src_dims = (size_t)tx->segments.dims;
    size_t dims = src_dims + (with_position ? TSEG_LABEL_POSITION_DIMS : 0);
    double *seg_desc = tseg_malloc_array((size_t)S * TSEG_DESCRIBE_DIMS, sizeof(double));
    ld->desc = tseg_malloc_array((size_t)S * dims, sizeof(double));
    ld->cols = tseg_malloc_array(n_cols ? n_cols * dims : 1, sizeof(double));
    ld->orig = tseg_malloc_array(n_cols ? n_cols : 1, sizeof(int32_t));
    ld->dims = dims;
    int32_t *seg_faces = NULL, *seg_start = NULL;
    tseg_status rc = TSEG_OK;
    if (!seg_desc || !ld->desc || !ld->cols || !ld->orig) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (size_t c = 0; c < n_cols; c++)
        if (!keep || keep[c]) {
            double *dst = ld->cols + (size_t)ld->n_keep * dims;
            memcpy(dst, tx->segments.descriptors + c * src_dims, src_dims * sizeof(double));
            if (with_position)
                for (int k = 0; k < TSEG_LABEL_POSITION_DIMS; k++)
                    dst[src_dims + (size_t)k] =
                        lp->position_weight *
                        tx->column_position[c * TSEG_LABEL_POSITION_DIMS + (size_t)k];
            ld->orig[ld->n_keep++] = (int32_t)c;
        }
    rc = tseg_describe_segmentation(tx->context, tx->face_segment, S, seg_desc);
    if (rc != TSEG_OK) {
        rc = tseg_error_set(err, rc, "transfer: describing the segments: %s", tseg_status_str(rc));
        goto done;
    }
    if (with_position &&
        group_faces(S, tx->mesh->n_faces, tx->face_segment, &seg_start, &seg_faces) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t i = 0; i < S; i++) {
        double *dst = ld->desc + (size_t)i * dims;
        memcpy(dst, seg_desc + (size_t)i * TSEG_DESCRIBE_DIMS, src_dims * sizeof(double));
        if (!with_position) continue;
        segment_position(tx->context, seg_faces + seg_start[i], seg_start[i + 1] - seg_start[i],
                         dst + src_dims);
        for (int k = 0; k < TSEG_LABEL_POSITION_DIMS; k++)
            dst[src_dims + (size_t)k] *= lp->position_weight;
    }
done:
    tseg_free(seg_desc);
    tseg_free(seg_faces);
    tseg_free(seg_start);
    if (rc != TSEG_OK) label_descriptors_free(ld);
    return rc;
}

/* The label codes over the columns kept (keep, all when NULL); given = the descriptors
   already built for that keep (label_descriptors_build), or NULL to build them here. */
static tseg_status label_codes(const tseg_transfer *tx, const uint8_t *keep,
                               const label_descriptors *given, tseg_sparse_code **out_codes,
                               tseg_error *err)
{
    int32_t S = tx->n_segments;
    const tseg_label_params *lp = &tx->params.label;
    tseg_sparse_params sp = tx->params.sparse;
    if (lp->lambda > 0) sp.lambda = lp->lambda;
    if (lp->standardize) sp.standardize = 1;
    for (int b = 0; b < 3; b++)
        if (lp->block_weight[b] >= 0) sp.block_weight[b] = lp->block_weight[b];
    tseg_sparse_dictionary *dict = NULL;
    label_descriptors own;
    memset(&own, 0, sizeof own);
    *out_codes = NULL;
    tseg_sparse_code *codes = tseg_calloc((size_t)S, sizeof(tseg_sparse_code));
    if (!codes) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    tseg_status rc = given ? TSEG_OK : label_descriptors_build(tx, keep, &own, err);
    const label_descriptors *ld = given ? given : &own;
    if (rc == TSEG_OK)
        rc = tseg_sparse_dictionary_create(ld->cols, ld->n_keep, (int32_t)ld->dims, &sp, &dict,
                                           err);
    if (rc == TSEG_OK) rc = tseg_sparse_l1_solve(dict, ld->desc, S, codes, err);
    if (rc == TSEG_OK)
        for (int32_t i = 0; i < S; i++)
            for (int32_t e = 0; e < codes[i].n_nonzero; e++)
                codes[i].indices[e] = ld->orig[codes[i].indices[e]];
    tseg_sparse_dictionary_destroy(dict);
    label_descriptors_free(&own);
    if (rc != TSEG_OK) {
        tseg_sparse_codes_free(codes, S);
        tseg_free(codes);
        return rc;
    }
    *out_codes = codes;
    return TSEG_OK;
}

static void unit_rows(double *x, size_t n, size_t dims)
{
    for (size_t r = 0; r < n; r++) {
        double *v = x + r * dims, norm = 0;
        for (size_t k = 0; k < dims; k++) norm += v[k] * v[k];
        norm = norm > 0 ? sqrt(norm) : 1.0;
        for (size_t k = 0; k < dims; k++) v[k] /= norm;
    }
}

/*
 * Nearest-part vote shares (label.unary_mode, departure from Eq. 7's two largest weights):
 * every retrieved shape votes for the labels of its parts nearest to the segment. With d_rl
 * the smallest distance (unit-length label descriptors, as the codes use) from segment i to a
 * part of shape r labeled l, and d_r the smallest over l, shape r gives label l the vote
 * exp(-(d_rl / d_r - 1) / tau) / sum over r's labels; shares [S * L] = the summed votes over
 * their total. ldp: the labeling's descriptors, scaled to unit length here (in place). One shape, one vote: a label is not favoured because one shape holds many
 * parts of it, nor lost because the L1 code spent its weight on a single column. Counts in
 * out_unvoted the segments no shape voted for (shares 0).
 */
static tseg_status nearest_part_shares(const tseg_transfer *tx, label_descriptors *ldp,
                                       double *shares, int32_t *out_unvoted, tseg_error *err)
{
    int32_t S = tx->n_segments, L = tx->n_labels, R = tx->n_retrieved;
    double tau = tx->params.label.nearest_tau > 0 ? tx->params.label.nearest_tau : 0.25;
    const label_descriptors ld = *ldp;
    *out_unvoted = 0;
    tseg_status rc = TSEG_OK;
    unit_rows(ld.cols, (size_t)ld.n_keep, ld.dims);
    unit_rows(ld.desc, (size_t)S, ld.dims);
    int32_t *shape_of = tseg_malloc_array(ld.n_keep ? (size_t)ld.n_keep : 1, sizeof(int32_t));
    double *d = tseg_malloc_array((size_t)R * (size_t)L, sizeof(double));
    double *votes = tseg_malloc_array((size_t)L, sizeof(double));
    if (!shape_of || !d || !votes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t k = 0; k < ld.n_keep; k++) {
        int32_t c = ld.orig[k];
        shape_of[k] = -1;
        for (int32_t r = 0; r < R; r++)
            if (tx->segments.shape_ids[c] == tx->retrieved_ids[r]) shape_of[k] = r;
    }
    for (int32_t i = 0; i < S; i++) {
        const double *y = ld.desc + (size_t)i * ld.dims;
        double *w = shares + (size_t)i * (size_t)L;
        for (size_t t = 0; t < (size_t)R * (size_t)L; t++) d[t] = INFINITY;
        for (int32_t k = 0; k < ld.n_keep; k++) {
            int32_t l = tx->column_labels[ld.orig[k]], r = shape_of[k];
            if (l < 0 || l >= L || r < 0) continue;
            const double *x = ld.cols + (size_t)k * ld.dims;
            double s = 0;
            for (size_t t = 0; t < ld.dims; t++) s += (x[t] - y[t]) * (x[t] - y[t]);
            s = sqrt(s);
            if (s < d[(size_t)r * (size_t)L + (size_t)l]) d[(size_t)r * (size_t)L + (size_t)l] = s;
        }
        for (int32_t l = 0; l < L; l++) votes[l] = 0;
        for (int32_t r = 0; r < R; r++) {
            const double *dr = d + (size_t)r * (size_t)L;
            double best = INFINITY, sum = 0;
            for (int32_t l = 0; l < L; l++)
                if (dr[l] < best) best = dr[l];
            if (!isfinite(best)) continue;
            double unit = best > 1e-12 ? best : 1e-12;
            for (int32_t l = 0; l < L; l++)
                if (isfinite(dr[l])) sum += exp(-(dr[l] / unit - 1.0) / tau);
            for (int32_t l = 0; l < L; l++)
                if (isfinite(dr[l])) votes[l] += exp(-(dr[l] / unit - 1.0) / tau) / sum;
        }
        double total = 0;
        for (int32_t l = 0; l < L; l++) total += votes[l];
        if (!(total > 0)) (*out_unvoted)++;
        for (int32_t l = 0; l < L; l++) w[l] = total > 0 ? votes[l] / total : 0.0;
    }
done:
    tseg_free(shape_of);
    tseg_free(d);
    tseg_free(votes);
    return rc;
}

/*
 * The unary of label.unary_mode 1-3 (tseg_label_params) from unary [S * L], Eq. 7's costs on
 * entry, and the nearest-part vote shares over ld (scaled to unit length in place). *n_unlabeled: with mode 1, the segments no shape
 * voted for.
 */
static tseg_status nearest_part_unary(const tseg_transfer *tx, label_descriptors *ld,
                                      double *unary, int32_t *n_unlabeled, tseg_error *err)
{
    const tseg_label_params *lpar = &tx->params.label;
    int32_t S = tx->n_segments, L = tx->n_labels;
    double *share = tseg_malloc_array((size_t)S * (size_t)L, sizeof(double));
    int32_t n_unvoted = 0;
    if (!share) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    tseg_status rc = nearest_part_shares(tx, ld, share, &n_unvoted, err);
    if (rc != TSEG_OK) {
        tseg_free(share);
        return rc;
    }
    double mix = lpar->nearest_mix, big = lpar->other_label_cost;
    for (int32_t i = 0; i < S; i++) {
        double *w = unary + (size_t)i * (size_t)L;
        const double *v = share + (size_t)i * (size_t)L;
        if (lpar->unary_mode == 2) {
            /* Eq. 7's allowed labels, their costs blended with 1 - the vote share */
            for (int32_t l = 0; l < L; l++)
                if (w[l] < big) w[l] = (1 - mix) * w[l] + mix * (1 - v[l]);
            continue;
        }
        /* the two largest shares (mode 3: of at least nearest_floor) */
        double min_share = lpar->unary_mode == 3 ? lpar->nearest_floor : 0.0;
        int32_t m1 = -1, m2 = -1;
        for (int32_t l = 0; l < L; l++) {
            if (!(v[l] > 0) || !(v[l] >= min_share)) continue;
            if (m1 < 0 || v[l] > v[m1]) {
                m2 = m1;
                m1 = l;
            } else if (m2 < 0 || v[l] > v[m2]) {
                m2 = l;
            }
        }
        if (lpar->unary_mode == 3) {
            /* Eq. 7's labels and those two: (1 - mix) * Eq. 7's cost (1 outside its two)
               + mix * (1 - share) */
            for (int32_t l = 0; l < L; l++) {
                int in_b = w[l] < big, in_n = l == m1 || l == m2;
                if (in_b || in_n) w[l] = (1 - mix) * (in_b ? w[l] : 1.0) + mix * (1 - v[l]);
            }
            continue;
        }
        /* mode 1: Eq. 7's top-two form over the two largest shares */
        for (int32_t l = 0; l < L; l++) w[l] = big;
        if (m1 >= 0 && m2 >= 0) {
            w[m1] = v[m2] / (v[m1] + v[m2]);
            w[m2] = v[m1] / (v[m1] + v[m2]);
        } else if (m1 >= 0) {
            w[m1] = 0.0;
        }
    }
    tseg_free(share);
    if (lpar->unary_mode == 1) *n_unlabeled = n_unvoted;
    return TSEG_OK;
}

/*
 * Sibling labels (label.sibling_ratio): out_sibling [L*L] (zeroed by the caller) is 1 for
 * labels p != q when cross(p, q) <= ratio * (self(p) + self(q)) / 2, where cross(p, q) is the
 * mean over the retrieved shapes holding both labels of the smallest descriptor distance
 * between a part labeled p and a part labeled q of that shape, and self(l) the mean over
 * pairs of different shapes holding l of the smallest distance between their parts labeled l.
 * Descriptors are the columns' 79-D descriptors scaled to unit length. A label held by one
 * shape only has no self distance and no siblings.
 */
static tseg_status sibling_labels(const tseg_transfer *tx, double ratio, uint8_t *out_sibling)
{
    int32_t L = tx->n_labels, R = tx->n_retrieved;
    int64_t n = tx->segments.n;
    size_t dims = (size_t)tx->segments.dims;
    if (L < 2 || n < 2) return TSEG_OK;
    double *unit = tseg_malloc_array((size_t)n * dims, sizeof(double));
    int32_t *shape_of = tseg_malloc_array((size_t)n, sizeof(int32_t));
    /* best[(r * L + p) * L + q]: the smallest p-q distance within shape r (cross) */
    double *best = tseg_malloc_array((size_t)R * (size_t)L * (size_t)L, sizeof(double));
    double *self_sum = tseg_calloc((size_t)L, sizeof(double));
    double *self_n = tseg_calloc((size_t)L, sizeof(double));
    double *pair_best = tseg_malloc_array((size_t)R * (size_t)R, sizeof(double));
    tseg_status rc = TSEG_NOMEM;
    if (!unit || !shape_of || !best || !self_sum || !self_n || !pair_best) goto done;
    memcpy(unit, tx->segments.descriptors, (size_t)n * dims * sizeof(double));
    unit_rows(unit, (size_t)n, dims);
    for (int64_t c = 0; c < n; c++) {
        shape_of[c] = -1;
        for (int32_t r = 0; r < R; r++)
            if (tx->segments.shape_ids[c] == tx->retrieved_ids[r]) shape_of[c] = r;
    }
    for (size_t i = 0; i < (size_t)R * (size_t)L * (size_t)L; i++) best[i] = INFINITY;
    for (int32_t l = 0; l < L; l++) {
        for (size_t i = 0; i < (size_t)R * (size_t)R; i++) pair_best[i] = INFINITY;
        for (int64_t a = 0; a < n; a++) {
            if (tx->column_labels[a] != l || shape_of[a] < 0) continue;
            for (int64_t b = 0; b < n; b++) {
                int32_t q = tx->column_labels[b];
                if (b == a || q < 0 || shape_of[b] < 0) continue;
                int32_t ra = shape_of[a], rb = shape_of[b];
                if (q != l && ra != rb) continue;
                if (q == l && ra == rb) continue;
                double d2 = 0;
                for (size_t k = 0; k < dims; k++) {
                    double t = unit[(size_t)a * dims + k] - unit[(size_t)b * dims + k];
                    d2 += t * t;
                }
                double d = sqrt(d2);
                double *slot = q == l ? &pair_best[(size_t)ra * (size_t)R + (size_t)rb]
                                      : &best[((size_t)ra * (size_t)L + (size_t)l) * (size_t)L +
                                              (size_t)q];
                if (d < *slot) *slot = d;
            }
        }
        for (int32_t ra = 0; ra < R; ra++)
            for (int32_t rb = ra + 1; rb < R; rb++) {
                double d = pair_best[(size_t)ra * (size_t)R + (size_t)rb];
                if (isfinite(d)) {
                    self_sum[l] += d;
                    self_n[l] += 1;
                }
            }
    }
    for (int32_t p = 0; p < L; p++)
        for (int32_t q = 0; q < L; q++) {
            if (p == q || !(self_n[p] > 0) || !(self_n[q] > 0)) continue;
            double sum = 0, cnt = 0;
            for (int32_t r = 0; r < R; r++) {
                double d = best[((size_t)r * (size_t)L + (size_t)p) * (size_t)L + (size_t)q];
                if (isfinite(d)) {
                    sum += d;
                    cnt += 1;
                }
            }
            if (!(cnt > 0)) continue;
            double self = 0.5 * (self_sum[p] / self_n[p] + self_sum[q] / self_n[q]);
            out_sibling[(size_t)p * (size_t)L + (size_t)q] = sum / cnt <= ratio * self;
        }
    rc = TSEG_OK;
done:
    tseg_free(unit);
    tseg_free(shape_of);
    tseg_free(best);
    tseg_free(self_sum);
    tseg_free(self_n);
    tseg_free(pair_best);
    return rc;
}

/* Open, for every segment, the siblings of the labels its unary allows (those below
   other_label_cost) at sibling_cost (label.sibling_ratio). */
static tseg_status open_sibling_labels(const tseg_transfer *tx, double *unary)
{
    const tseg_label_params *lp = &tx->params.label;
    int32_t L = tx->n_labels, S = tx->n_segments;
    if (!(lp->sibling_ratio > 0) || !(lp->relation_weight > 0) ||
        S < lp->relation_min_segments || L < 2 || !(lp->sibling_cost < lp->other_label_cost))
        return TSEG_OK;
    uint8_t *sib = tseg_calloc((size_t)L * (size_t)L, 1);
    uint8_t *open = tseg_malloc_array((size_t)L, 1);
    if (!sib || !open) {
        tseg_free(sib);
        tseg_free(open);
        return TSEG_NOMEM;
    }
    tseg_status rc = sibling_labels(tx, lp->sibling_ratio, sib);
    /* a label with fewer than sibling_min_group - 1 siblings keeps them closed */
    for (int32_t p = 0; p < L; p++) {
        int32_t n_sib = 0;
        for (int32_t q = 0; q < L; q++) n_sib += sib[(size_t)p * (size_t)L + (size_t)q];
        if (n_sib + 1 < lp->sibling_min_group)
            for (int32_t q = 0; q < L; q++) sib[(size_t)p * (size_t)L + (size_t)q] = 0;
    }
    for (int32_t i = 0; i < S && rc == TSEG_OK; i++) {
        double *w = unary + (size_t)i * (size_t)L;
        memset(open, 0, (size_t)L);
        for (int32_t p = 0; p < L; p++) {
            if (!(w[p] < lp->other_label_cost)) continue;
            for (int32_t q = 0; q < L; q++)
                if (sib[(size_t)p * (size_t)L + (size_t)q] && !(w[q] < lp->other_label_cost))
                    open[q] = 1;
        }
        for (int32_t q = 0; q < L; q++)
            if (open[q]) w[q] = lp->sibling_cost;
    }
    tseg_free(sib);
    tseg_free(open);
    return rc;
}

/*
 * Rigid-registration votes (label.spatial_weight; spatial.c): every retrieved labeled shape
 * is registered onto the query's cloud (all of its surface samples, *out_query) and gives
 * each sample the label of its nearest point, with weight exp(-(fit_r / best fit - 1) / tau)
 * (tau <= 0: the best-fitting shape alone). out_votes [query n * n_labels] (owned): the
 * weight each sample gives each local label; NULL (TSEG_OK) when no retrieved shape has a
 * cloud.
 */
static tseg_status spatial_votes(const tseg_transfer *tx, tseg_spatial_cloud *out_query,
                                 double **out_votes, tseg_error *err)
{
    const tseg_label_params *lpar = &tx->params.label;
    int32_t L = tx->n_labels, R = tx->n_spatial, n_global = tx->segments.n_labels;
    *out_votes = NULL;
    memset(out_query, 0, sizeof *out_query);
    if (!tx->spatial || R < 1 || L < 1) return TSEG_OK;
    tseg_status rc = tseg_spatial_cloud_build(tx->context, NULL, 0, out_query, err);
    if (rc == TSEG_NUMERIC) { /* a query whose samples span no volume: no votes */
        tseg_error_clear(err);
        return TSEG_OK;
    }
    if (rc != TSEG_OK) return rc;
    size_t nq = (size_t)out_query->n;
    double *fit = tseg_malloc_array((size_t)R, sizeof(double));
    double *maps = tseg_malloc_array((size_t)R * 12, sizeof(double));
    int32_t *lab = tseg_malloc_array((size_t)R * nq, sizeof(int32_t));
    int32_t *to_local = tseg_malloc_array((size_t)(n_global > 0 ? n_global : 1), sizeof(int32_t));
    double *votes = tseg_calloc(nq * (size_t)L, sizeof(double));
    if (!fit || !maps || !lab || !to_local || !votes) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t g = 0; g < n_global; g++) to_local[g] = -1;
    for (int32_t l = 0; l < L; l++)
        if (tx->label_global[l] >= 0 && tx->label_global[l] < n_global)
            to_local[tx->label_global[l]] = l;
    double best = INFINITY;
    for (int32_t r = 0; r < R; r++) {
        fit[r] = INFINITY;
        if (tx->spatial[r].n < 1 || !tx->spatial[r].labels) continue;
        rc = tseg_spatial_register(out_query, &tx->spatial[r], maps + 12 * (size_t)r, &fit[r],
                                   err);
        if (rc == TSEG_OK)
            rc = tseg_spatial_transfer(out_query, maps + 12 * (size_t)r, &tx->spatial[r],
                                       lab + (size_t)r * nq, err);
        if (rc != TSEG_OK) goto done;
        if (!isfinite(fit[r])) fit[r] = INFINITY;
        if (fit[r] < best) best = fit[r];
    }
    if (!isfinite(best)) goto done; /* no retrieved shape had a cloud: no votes */
    for (int32_t r = 0; r < R; r++) {
        if (!isfinite(fit[r])) continue;
        double w = lpar->spatial_tau > 0 ? (best > 0 ? exp(-(fit[r] / best - 1) / lpar->spatial_tau)
                                                     : (fit[r] == 0 ? 1.0 : 0.0))
                                         : (fit[r] == best ? 1.0 : 0.0);
        if (!(w > 0)) continue;
        for (size_t i = 0; i < nq; i++) {
            int32_t g = lab[(size_t)r * nq + i];
            if (g >= 0 && g < n_global && to_local[g] >= 0)
                votes[i * (size_t)L + (size_t)to_local[g]] += w;
        }
    }
    *out_votes = votes;
    votes = NULL;
done:
    tseg_free(fit);
    tseg_free(maps);
    tseg_free(lab);
    tseg_free(to_local);
    tseg_free(votes);
    if (rc != TSEG_OK) tseg_spatial_cloud_free(out_query);
    return rc;
}

/* share [n_groups * L] (zeroed by the caller): each group's fraction of its samples' votes
   per label, group_of_face [n_faces] -> 0..n_groups-1 (others skipped); a group without
   votes stays 0. */
static void spatial_group_shares(const tseg_transfer *tx, const tseg_spatial_cloud *query,
                                 const double *votes, const int32_t *group_of_face,
                                 int32_t n_groups, double *share, double *mass)
{
    size_t L = (size_t)tx->n_labels;
    for (int32_t i = 0; i < query->n; i++) {
        int32_t g = group_of_face[query->faces[i]];
        if (g < 0 || g >= n_groups) continue;
        for (size_t l = 0; l < L; l++) {
            share[(size_t)g * L + l] += votes[(size_t)i * L + l];
            mass[g] += votes[(size_t)i * L + l];
        }
    }
    for (int32_t g = 0; g < n_groups; g++)
        for (size_t l = 0; l < L && mass[g] > 0; l++) share[(size_t)g * L + l] /= mass[g];
}

/*
 * The votes in the unary: a segment's share s_l of label l is the weight its samples give l
 * over all the weight they got; a segment without votes keeps its costs. Costs:
 * (1 - w) * the cost so far (1 for a label outside the allowed ones) + w * (1 - s_l) for the
 * labels allowed so far and those with s_l >= spatial_floor.
 */
static tseg_status spatial_unary(const tseg_transfer *tx, const tseg_spatial_cloud *query,
                                 const double *votes, double *unary)
{
    const tseg_label_params *lpar = &tx->params.label;
    int32_t S = tx->n_segments, L = tx->n_labels;
    double *share = tseg_calloc((size_t)S * (size_t)L, sizeof(double));
    double *mass = tseg_calloc((size_t)S, sizeof(double));
    if (!share || !mass) {
        tseg_free(share);
        tseg_free(mass);
        return TSEG_NOMEM;
    }
    spatial_group_shares(tx, query, votes, tx->face_segment, S, share, mass);
    double wsp = lpar->spatial_weight, big = lpar->other_label_cost;
    for (int32_t i = 0; i < S; i++) {
        if (!(mass[i] > 0)) continue;
        double *u = unary + (size_t)i * (size_t)L;
        const double *v = share + (size_t)i * (size_t)L;
        for (int32_t l = 0; l < L; l++) {
            int in_b = u[l] < big, in_s = v[l] > 0 && v[l] >= lpar->spatial_floor;
            if (in_b || in_s) u[l] = (1 - wsp) * (in_b ? u[l] : 1.0) + wsp * (1 - v[l]);
        }
    }
    tseg_free(share);
    tseg_free(mass);
    return TSEG_OK;
}

/*
 * Patch refinement (label.spatial_refine > 0): after the ILP, a patch of the initial
 * segmentation (tx->patches) whose votes give its current label (the one most of its area
 * carries) a share of at most 1 - spatial_refine and one other label a share of at least
 * spatial_refine takes that label (face labels only; the segment keeps its own). The patches follow the surface's creases
 * more closely than the selected segments, so a segment that swallowed part of a neighbour
 * gives it back. No patches (a given segmentation): nothing changes.
 */
static tseg_status spatial_refine(tseg_transfer *tx, const tseg_spatial_cloud *query,
                                  const double *votes, int32_t *out_n_changed)
{
    const tseg_patches *pt = &tx->patches;
    int32_t P = pt->n_patches, L = tx->n_labels;
    *out_n_changed = 0;
    if (!pt->face_patch || P < 1 || pt->n_faces != tx->mesh->n_faces) return TSEG_OK;
    double *share = tseg_calloc((size_t)P * (size_t)L, sizeof(double));
    double *mass = tseg_calloc((size_t)P, sizeof(double));
    int32_t *relabel = tseg_malloc_array((size_t)P, sizeof(int32_t));
    double *label_area = tseg_calloc((size_t)P * (size_t)L, sizeof(double));
    if (!share || !mass || !relabel || !label_area) {
        tseg_free(share);
        tseg_free(mass);
        tseg_free(relabel);
        tseg_free(label_area);
        return TSEG_NOMEM;
    }
    spatial_group_shares(tx, query, votes, pt->face_patch, P, share, mass);
    /* the label most of each patch's area carries now */
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        label_area[(size_t)pt->face_patch[f] * (size_t)L + (size_t)tx->face_label[f]] +=
            tx->context->face_areas[f];
    double hi = tx->params.label.spatial_refine;
    for (int32_t p = 0; p < P; p++) {
        const double *v = share + (size_t)p * (size_t)L;
        const double *a = label_area + (size_t)p * (size_t)L;
        int32_t now = 0, top = 0;
        for (int32_t l = 1; l < L; l++) {
            if (a[l] > a[now]) now = l;
            if (v[l] > v[top]) top = l;
        }
        relabel[p] = -1;
        if (mass[p] > 0 && top != now && v[top] >= hi && v[now] <= 1 - hi) relabel[p] = top;
    }
    for (int32_t f = 0; f < tx->mesh->n_faces; f++) {
        int32_t l = relabel[pt->face_patch[f]];
        if (l >= 0 && tx->face_label[f] != l) {
            tx->face_label[f] = l;
            (*out_n_changed)++;
        }
    }
    tseg_free(share);
    tseg_free(mass);
    tseg_free(relabel);
    tseg_free(label_area);
    return TSEG_OK;
}

/* out [n_segments] (zeroed by the caller): the surface area of each output segment */
static void output_segment_areas(const tseg_transfer *tx, double *out)
{
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        out[tx->face_segment[f]] += tx->context->face_areas[f];
}

/*
 * What the labeling ILP's global terms expect of each local label, from the label
 * components of the retrieved shapes (either output may be NULL, both [n_labels] zeroed):
 * target[l] = the mean over the retrieved labeled shapes of label l's area fraction
 * (label.area_prior; needs tx->column_area), count[l] = the most components of label l in
 * one retrieved shape (label.count_penalty).
 */
static tseg_status retrieved_label_stats(const tseg_transfer *tx, double *target, double *count)
{
    int32_t L = tx->n_labels, n_shapes = 0;
    if (!target && !count) return TSEG_OK;
    double *in_shape = tseg_calloc((size_t)(L > 0 ? L : 1), sizeof(double));
    if (!in_shape) return TSEG_NOMEM;
    for (int32_t r = 0; r < tx->n_retrieved; r++) {
        int any = 0;
        memset(in_shape, 0, (size_t)L * sizeof(double));
        for (int64_t c = 0; c < tx->segments.n; c++) {
            int32_t l = tx->column_labels[c];
            if (tx->segments.shape_ids[c] != tx->retrieved_ids[r] || l < 0) continue;
            if (target) target[l] += tx->column_area[c];
            in_shape[l] += 1.0;
            any = 1;
        }
        n_shapes += any;
        for (int32_t l = 0; count && l < L; l++)
            if (in_shape[l] > count[l]) count[l] = in_shape[l];
    }
    for (int32_t l = 0; target && l < L && n_shapes > 0; l++) target[l] /= n_shapes;
    tseg_free(in_shape);
    return TSEG_OK;
}

/*
 * Category vote (label.category_vote): the retrieved shapes are grouped by their stored
 * category; each group scores the reconstruction weight its columns receive in the output
 * segments' codes, weighted by segment area: sum_s area_s * sum_{c in group} |beta_sc|
 * (vote 1), or the area-weighted energy sum_s area_s E_s of codes over its columns alone
 * (vote 2, lowest wins). keep[c] = 1 for the columns of the winner and of shapes without a
 * category (never voted out). Returns 0 when there is nothing to choose (< 2 categories).
 */
static int label_category_columns(const tseg_transfer *tx, tseg_store *store, uint8_t *keep,
                                  tseg_error *err, tseg_status *out_rc)
{
    int32_t R = tx->n_retrieved, S = tx->n_segments;
    size_t n_cols = (size_t)tx->segments.n;
    tseg_shape_list shapes;
    memset(&shapes, 0, sizeof shapes);
    *out_rc = tseg_store_list_shapes(store, &shapes, err);
    if (*out_rc != TSEG_OK) return 0;
    int32_t *group = tseg_malloc_array((size_t)R, sizeof(int32_t));
    const char **cat = tseg_calloc((size_t)R, sizeof(char *));
    double *mass = tseg_calloc((size_t)R, sizeof(double));
    double *seg_area = tseg_calloc((size_t)S, sizeof(double));
    int32_t *col_group = tseg_malloc_array(n_cols ? n_cols : 1, sizeof(int32_t));
    int chosen = 0;
    if (!group || !cat || !mass || !seg_area || !col_group) {
        *out_rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    int32_t n_groups = 0;
    for (int32_t r = 0; r < R; r++) {
        cat[r] = shape_category(&shapes, tx->retrieved_ids[r]);
        group[r] = -1;
        if (!cat[r]) continue; /* uncategorized: never voted out */
        for (int32_t q = 0; q < r && group[r] < 0; q++)
            if (cat[q] && !strcmp(cat[q], cat[r])) group[r] = group[q];
        if (group[r] < 0) group[r] = n_groups++;
    }
    if (n_groups < 2) goto done;
    for (size_t c = 0; c < n_cols; c++) {
        col_group[c] = -1;
        for (int32_t r = 0; r < R; r++)
            if (tx->retrieved_ids[r] == tx->segments.shape_ids[c]) col_group[c] = group[r];
    }
    /* in the energy criterion below the uncategorized columns join every group */
    output_segment_areas(tx, seg_area);
    for (int32_t i = 0; i < S; i++) {
        const tseg_sparse_code *code = &tx->segment_codes[i];
        for (int32_t e = 0; e < code->n_nonzero; e++) {
            int32_t g = col_group[code->indices[e]];
            if (g >= 0 && tx->column_labels[code->indices[e]] >= 0)
                mass[g] += seg_area[i] * fabs(code->weights[e]);
        }
    }
    int32_t best = 0;
    if (tx->params.label.category_vote == 2) {
        /* the group whose columns alone reconstruct the segments best (area-weighted E) */
        for (int32_t g = 0; g < n_groups; g++) {
            tseg_sparse_code *codes = NULL;
            int any = 0;
            for (size_t c = 0; c < n_cols; c++) {
                keep[c] = col_group[c] == g || col_group[c] < 0;
                any |= col_group[c] == g;
            }
            mass[g] = INFINITY;
            if (!any) continue;
            *out_rc = label_codes(tx, keep, NULL, &codes, err);
            if (*out_rc != TSEG_OK) goto done;
            double e = 0;
            for (int32_t i = 0; i < S; i++) e += seg_area[i] * codes[i].energy;
            tseg_sparse_codes_free(codes, S);
            tseg_free(codes);
            mass[g] = e;
            if (mass[g] < mass[best]) best = g;
        }
    } else {
        double total = 0;
        for (int32_t g = 0; g < n_groups; g++) total += mass[g];
        for (int32_t g = 1; g < n_groups; g++)
            if (mass[g] > mass[best]) best = g;
        if (!(total > 0) || mass[best] < tx->params.label.category_min_share * total) goto done;
    }
    for (size_t c = 0; c < n_cols; c++) keep[c] = col_group[c] == best || col_group[c] < 0;
    chosen = 1;
done:
    tseg_free(group);
    tseg_free(cat);
    tseg_free(mass);
    tseg_free(seg_area);
    tseg_free(col_group);
    tseg_shape_list_free(&shapes);
    return chosen;
}

tseg_status tseg_transfer_label(tseg_transfer *tx, tseg_store *store, const tseg_reporter *rep,
                                tseg_error *err)
{
    tseg_status rc = require(tx, TSEG_STAGE_LABEL, err);
    if (rc != TSEG_OK) return rc;
    if (!tx->face_segment || !tx->segment_codes)
        return tseg_error_set(err, TSEG_INVAL, "transfer: label needs a segmentation first");
    if (!store) return tseg_error_set(err, TSEG_INVAL, "transfer: label needs the store");
    if (tx->n_labels < 1)
        return tseg_error_set(err, TSEG_NOTFOUND,
                              "transfer: none of the %d retrieved shapes' segments carries a "
                              "label (ingest a labeled collection)",
                              (int)tx->n_retrieved);
    double t0 = tseg_time_now();
    stage_reporter sr;
    stage_reporter_init(&sr, tx, rep);
    uint8_t *global_adj = NULL, *compat = NULL;
    int32_t n_global = 0, n_edges = 0;
    int32_t *edges = NULL;
    double *unary = NULL, *edge_cost = NULL, *column_scale = NULL;
    double *label_target = NULL, *segment_area = NULL, *label_count = NULL;
    tseg_sparse_code *relabel_codes = NULL;
    uint8_t *keep_cols = NULL;
    label_descriptors ld;
    memset(&ld, 0, sizeof ld);
    tseg_spatial_cloud spatial_query;
    memset(&spatial_query, 0, sizeof spatial_query);
    double *spatial_vote = NULL;
    int32_t L = tx->n_labels, S = tx->n_segments;
    tseg_free(tx->segment_label);
    tseg_free(tx->face_label);
    tx->segment_label = NULL;
    tx->face_label = NULL;
    rc = tseg_store_label_adjacency(store, tx->excluded_shape_id, &global_adj, &n_global, err);
    if (rc != TSEG_OK) goto done;
    compat = tseg_malloc_array((size_t)L * (size_t)L, 1);
    unary = tseg_malloc_array((size_t)S * (size_t)L, sizeof(double));
    tx->segment_label = tseg_malloc_array((size_t)S, sizeof(int32_t));
    tx->face_label = tseg_malloc_array((size_t)tx->mesh->n_faces, sizeof(int32_t));
    if (!compat || !unary || !tx->segment_label || !tx->face_label) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    for (int32_t a = 0; a < L; a++)
        for (int32_t b = 0; b < L; b++) {
            int32_t ga = tx->label_global[a], gb = tx->label_global[b];
            uint8_t c = a == b;
            if (!c && ga < n_global && gb < n_global)
                c = global_adj[(size_t)ga * (size_t)n_global + (size_t)gb] ||
                    global_adj[(size_t)gb * (size_t)n_global + (size_t)ga];
            compat[(size_t)a * (size_t)L + (size_t)b] = c;
        }
    if (tseg_segment_adjacency(&tx->topology, tx->face_segment, S, &edges, &n_edges) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    rc = label_pair_costs(tx, compat, &edges, &n_edges, &edge_cost, &column_scale, err);
    if (rc != TSEG_OK) goto done;
    const tseg_sparse_code *codes = tx->segment_codes;
    const tseg_label_params *lpar = &tx->params.label;
    int chosen = 0;
    if (lpar->category_vote) {
        keep_cols = tseg_malloc_array(tx->segments.n > 0 ? (size_t)tx->segments.n : 1, 1);
        if (!keep_cols) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        chosen = label_category_columns(tx, store, keep_cols, err, &rc);
        if (rc != TSEG_OK) goto done;
    }
    int need_codes = chosen || lpar->lambda > 0 || lpar->standardize ||
                     lpar->position_weight > 0 || lpar->block_weight[0] >= 0 ||
                     lpar->block_weight[1] >= 0 || lpar->block_weight[2] >= 0;
    int need_votes = lpar->unary_mode >= 1 && lpar->unary_mode <= 3;
    /* one set of label descriptors serves the codes and then the votes */
    if (need_codes || need_votes) {
        rc = label_descriptors_build(tx, chosen ? keep_cols : NULL, &ld, err);
        if (rc != TSEG_OK) goto done;
    }
    if (need_codes) {
        rc = label_codes(tx, chosen ? keep_cols : NULL, &ld, &relabel_codes, err);
        if (rc != TSEG_OK) goto done;
        codes = relabel_codes;
    }
    int32_t n_unlabeled = tseg_label_unary_scaled(codes, S, tx->column_labels, column_scale, L,
                                                  &tx->params.label, unary);
    if (need_votes) {
        rc = nearest_part_unary(tx, &ld, unary, &n_unlabeled, err);
        if (rc != TSEG_OK) goto done;
    }
    if (n_unlabeled > 0)
        warnf(&sr, "%d of %d segments reconstruct from no labeled database segment; their label "
                   "comes from their neighbours",
              (int)n_unlabeled, (int)S);
    if (lpar->spatial_weight > 0 || lpar->spatial_refine > 0) {
        rc = spatial_votes(tx, &spatial_query, &spatial_vote, err);
        if (rc != TSEG_OK) goto done;
    }
    if (spatial_vote && lpar->spatial_weight > 0 &&
        spatial_unary(tx, &spatial_query, spatial_vote, unary) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    if (open_sibling_labels(tx, unary) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    if (lpar->area_prior > 0 && tx->column_area) {
        label_target = tseg_calloc((size_t)L, sizeof(double));
        segment_area = tseg_calloc((size_t)S, sizeof(double));
    }
    if (lpar->count_penalty > 0) label_count = tseg_calloc((size_t)L, sizeof(double));
    if ((lpar->area_prior > 0 && tx->column_area && (!label_target || !segment_area)) ||
        (lpar->count_penalty > 0 && !label_count) ||
        retrieved_label_stats(tx, label_target, label_count) != TSEG_OK) {
        rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        goto done;
    }
    if (segment_area) {
        output_segment_areas(tx, segment_area);
        for (int32_t i = 0; i < S && tx->context->total_area > 0; i++)
            segment_area[i] /= tx->context->total_area;
    }
    tseg_label_globals globals = {segment_area, label_target, label_count};
    double t_ilp = tseg_time_now();
    rc = tseg_label_solve_global(S, L, unary, n_edges, edges, edge_cost, &globals,
                                 &tx->params.label, &sr.rep, tx->segment_label,
                                 &tx->label_energy, err);
    tx->label_ilp_seconds = tseg_time_now() - t_ilp;
    if (rc != TSEG_OK) goto done;
    for (int32_t f = 0; f < tx->mesh->n_faces; f++)
        tx->face_label[f] = tx->segment_label[tx->face_segment[f]];
    if (spatial_vote && lpar->spatial_refine > 0) {
        int32_t n_changed = 0;
        if (spatial_refine(tx, &spatial_query, spatial_vote, &n_changed) != TSEG_OK) {
            rc = tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
            goto done;
        }
        if (n_changed > 0)
            tseg_report_log(&sr.rep, TSEG_LOG_INFO, "label: %d faces relabeled by their patches' "
                     "registration votes", (int)n_changed);
    }
    tx->stage_done[TSEG_STAGE_LABEL] = 1;
    tx->stage_seconds[TSEG_STAGE_LABEL] = tseg_time_now() - t0;
done:
    tseg_free(global_adj);
    tseg_free(compat);
    tseg_free(unary);
    tseg_free(edges);
    tseg_free(edge_cost);
    tseg_free(column_scale);
    tseg_free(label_target);
    tseg_free(segment_area);
    tseg_free(label_count);
    tseg_free(keep_cols);
    label_descriptors_free(&ld);
    tseg_spatial_cloud_free(&spatial_query);
    tseg_free(spatial_vote);
    if (relabel_codes) tseg_sparse_codes_free(relabel_codes, S);
    tseg_free(relabel_codes);
    if (rc != TSEG_OK) {
        tseg_free(tx->segment_label);
        tseg_free(tx->face_label);
        tx->segment_label = NULL;
        tx->face_label = NULL;
    }
    return rc;
}

/* --------------------------------------------------------------- everything */

/* retrieve..select: the part of the transfer that depends on the retrieved shapes */
static tseg_status run_from_retrieve(tseg_transfer *tx, tseg_store *store,
                                     const tseg_nn_index *index, int64_t exclude_shape_id,
                                     const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_transfer_retrieve(tx, store, index, exclude_shape_id, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_patches(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_candidates(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_describe(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_score(tx, rep, err);
    if (rc == TSEG_OK) rc = tseg_transfer_select(tx, rep, err);
    return rc;
}

/* The category check's record of the selection now in tx. */
static tseg_status record_trial(const tseg_transfer *tx, tseg_category_trial *t)
{
    memset(t, 0, sizeof *t);
    snprintf(t->category, sizeof t->category, "%s", tx->retrieved_category);
    t->n_retrieved = tx->n_retrieved;
    t->distance = tx->n_retrieved > 0 ? tx->retrieved_distances[0] : NAN;
    t->n_segments = tx->n_segments;
    t->objective = tx->selection.objective;
    double *area = tseg_calloc((size_t)(tx->n_segments > 0 ? tx->n_segments : 1), sizeof *area);
    if (!area) return TSEG_NOMEM;
    output_segment_areas(tx, area);
    double total = 0;
    for (int32_t i = 0; i < tx->n_segments; i++) total += area[i];
    for (int32_t i = 0; i < tx->n_segments; i++) {
        double w = total > 0 ? area[i] / total : 1.0 / tx->n_segments;
        t->area_energy += w * tx->segment_codes[i].energy;
        t->area_residual += w * tx->segment_codes[i].residual;
        t->mean_energy += tx->segment_codes[i].energy / tx->n_segments;
    }
    tseg_free(area);
    t->ok = 1;
    return TSEG_OK;
}

/* Clear tx for the check's next run of retrieve..select: its stage times so far go to spent,
   its warnings back to those of prepare (and of failed trials). */
static void next_trial(tseg_transfer *tx, double *spent, int32_t n_warnings)
{
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) spent[s] += tx->stage_seconds[s];
    reset_to_prepared(tx);
    tx->n_warnings = n_warnings;
}

/*
 * The category check (tseg_transfer_params.category_check): one trial of retrieve..select
 * per category, the best by its selected segments' area-weighted Eq. 1 energy (the
 * categories whose parts explain the mesh's parts best), then that category's result
 * again in tx (a rerun: the pipeline is deterministic). Needs prepare done.
 */
static tseg_status run_category_check(tseg_transfer *tx, tseg_store *store,
                                      const tseg_nn_index *index, int64_t exclude_shape_id,
                                      const tseg_reporter *rep, tseg_error *err)
{
    int32_t n_try = tx->params.category_check;
    if (n_try > TSEG_TRANSFER_MAX_CATEGORY_TRIALS) n_try = TSEG_TRANSFER_MAX_CATEGORY_TRIALS;
    int32_t warnings_after_prepare = tx->n_warnings, best = -1;
    double spent[TSEG_STAGE_COUNT] = {0};
    tx->n_category_trials = 0;
    tx->params.category_retrieval = 1; /* each trial retrieves one category */
    for (int32_t c = 0; c < n_try; c++) {
        if (c > 0) next_trial(tx, spent, warnings_after_prepare);
        tx->params.category_rank = c;
        tx->params.category_shape_limit = tx->params.category_check_shapes;
        tseg_category_trial *t = &tx->category_trials[c];
        tseg_error trial_err;
        tseg_error_clear(&trial_err);
        tseg_status rc = run_from_retrieve(tx, store, index, exclude_shape_id, rep,
                                           c == 0 ? err : &trial_err);
        if (rc != TSEG_OK && c == 0) return rc;
        tx->n_category_trials = c + 1;
        if (c == 0 && tx->n_categories_seen < n_try) n_try = tx->n_categories_seen;
        if (rc != TSEG_OK) {
            memset(t, 0, sizeof *t);
            snprintf(t->category, sizeof t->category, "%s", tx->retrieved_category);
            char msg[TSEG_TRANSFER_WARNING_SIZE];
            snprintf(msg, sizeof msg, "category check: the trial with category %d failed: %.120s",
                     (int)c + 1, trial_err.msg);
            add_warning(tx, msg);
            warnings_after_prepare = tx->n_warnings;
            continue;
        }
        if (record_trial(tx, t) != TSEG_OK)
            return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        if (best < 0 || t->area_energy < tx->category_trials[best].area_energy) best = c;
    }
    int32_t last = tx->n_category_trials - 1;
    tx->params.category_shape_limit = 0;
    if (best != last || !tx->category_trials[last].ok || tx->params.category_check_shapes > 0) {
        next_trial(tx, spent, warnings_after_prepare);
        tx->params.category_rank = best;
        tseg_status rc = run_from_retrieve(tx, store, index, exclude_shape_id, rep, err);
        if (rc != TSEG_OK) return rc;
    }
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) tx->stage_seconds[s] += spent[s];
    tx->category_chosen = best;
    return TSEG_OK;
}

tseg_status tseg_transfer_run(tseg_transfer *tx, tseg_store *store, const tseg_nn_index *index,
                              int64_t exclude_shape_id, int with_labels,
                              const tseg_reporter *rep, tseg_error *err)
{
    tseg_status rc = tseg_transfer_prepare(tx, rep, err);
    if (rc == TSEG_OK) {
        if (tx->params.category_check > 1 && !tx->stage_done[TSEG_STAGE_RETRIEVE])
            rc = run_category_check(tx, store, index, exclude_shape_id, rep, err);
        else
            rc = run_from_retrieve(tx, store, index, exclude_shape_id, rep, err);
    }
    if (rc == TSEG_OK && with_labels) rc = tseg_transfer_label(tx, store, rep, err);
    return rc;
}
