/*
 * proxy.c - large meshes: a mesh of more than params.proxy_above faces is segmented (and
 * labeled) on a decimated proxy of about params.proxy_faces faces, and every per-face result
 * is mapped back to each original face.
 *
 * tseg_transfer_init calls tseg_tx_proxy_init: tx->mesh then points at the proxy (tx->proxy,
 * owned) and tx->proxy_fine at the caller's mesh, and every stage runs on the proxy as on
 * any other mesh. tseg_mesh_decimate gives, for every original face, the proxy face nearest
 * to it (proxy_map). Between public calls tx->face_segment and tx->face_label are per
 * original face, as the header promises: the three stages that write or read them (select,
 * label, set_segmentation) enter through the functions below, which put the proxy's arrays
 * back in place (kept in proxy_segment / proxy_label), run the stage on the proxy alone
 * (proxy_fine cleared for the call) and expand the results through the map again. A given
 * segmentation of the original faces goes onto the proxy by a majority of the original
 * faces mapped to each proxy face; a proxy face no original face maps to takes the value
 * of a neighbour.
 */
#include "segment_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

tseg_status tseg_tx_proxy_init(tseg_transfer *tx, const tseg_mesh *mesh, tseg_error *err)
{
    tx->mesh = mesh;
    if (tx->params.proxy_above <= 0 || mesh->n_faces <= tx->params.proxy_above) return TSEG_OK;
    tseg_status rc = tseg_mesh_decimate(mesh, tx->params.proxy_faces, &tx->proxy, &tx->proxy_map,
                                        err);
    if (rc != TSEG_OK) {
        char why[sizeof err->msg];
        snprintf(why, sizeof why, "%s", err->msg);
        tseg_tx_proxy_free(tx);
        tx->mesh = mesh;
        return tseg_error_set(err, rc, "transfer: a proxy of %d faces for the %d-face mesh: %s",
                              (int)tx->params.proxy_faces, (int)mesh->n_faces, why);
    }
    tx->proxy_fine = mesh;
    tx->mesh = &tx->proxy;
    return TSEG_OK;
}

void tseg_tx_proxy_free(tseg_transfer *tx)
{
    tseg_mesh_free(&tx->proxy);
    tseg_free(tx->proxy_map);
    tx->proxy_map = NULL;
    tx->proxy_fine = NULL;
}

/* Per-original-face copy of a per-proxy-face array, or NULL when out of memory. */
static int32_t *expand_one(const tseg_transfer *tx, const int32_t *coarse)
{
    int32_t n = tx->proxy_fine->n_faces;
    int32_t *fine = tseg_malloc_array((size_t)n, sizeof *fine);
    if (!fine) return NULL;
    for (int32_t f = 0; f < n; f++)
        fine[f] = coarse[tx->proxy_map[f]];
    return fine;
}

/* The proxy's arrays back into face_segment / face_label (the expanded ones freed). */
static void to_proxy_view(tseg_transfer *tx)
{
    if (tx->proxy_segment) {
        tseg_free(tx->face_segment);
        tx->face_segment = tx->proxy_segment;
        tx->proxy_segment = NULL;
    }
    if (tx->proxy_label) {
        tseg_free(tx->face_label);
        tx->face_label = tx->proxy_label;
        tx->proxy_label = NULL;
    }
}

/* face_segment / face_label per original face; the proxy's kept aside. */
static tseg_status to_fine_view(tseg_transfer *tx, tseg_error *err)
{
    int32_t **arrays[2] = {&tx->face_segment, &tx->face_label};
    int32_t **kept[2] = {&tx->proxy_segment, &tx->proxy_label};
    for (int a = 0; a < 2; a++) {
        if (!*arrays[a] || *kept[a]) continue;
        int32_t *fine = expand_one(tx, *arrays[a]);
        if (!fine) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
        *kept[a] = *arrays[a];
        *arrays[a] = fine;
    }
    return TSEG_OK;
}

void tseg_tx_proxy_free_output(tseg_transfer *tx)
{
    tseg_free(tx->proxy_segment);
    tseg_free(tx->proxy_label);
    tx->proxy_segment = tx->proxy_label = NULL;
}

tseg_status tseg_tx_proxy_select(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    const tseg_mesh *fine = tx->proxy_fine;
    to_proxy_view(tx);
    tx->proxy_fine = NULL;
    tseg_status rc = tseg_transfer_select(tx, rep, err);
    tx->proxy_fine = fine;
    tseg_status rc2 = to_fine_view(tx, err);
    return rc != TSEG_OK ? rc : rc2;
}

tseg_status tseg_tx_proxy_label(tseg_transfer *tx, const tseg_reporter *rep, tseg_error *err)
{
    const tseg_mesh *fine = tx->proxy_fine;
    to_proxy_view(tx);
    tx->proxy_fine = NULL;
    tseg_status rc = tseg_transfer_label(tx, rep, err);
    tx->proxy_fine = fine;
    tseg_status rc2 = to_fine_view(tx, err); /* the segmentation is still there on failure */
    return rc != TSEG_OK ? rc : rc2;
}

/*
 * A segmentation of the original faces onto the proxy: each proxy face takes the segment
 * most of its original faces have (ties: the lower id); proxy faces without original faces
 * take a neighbour's, sweeping over the proxy's face adjacency until all have one (faces of a
 * component that no original face reaches take segment 0).
 */
static tseg_status contract(const tseg_transfer *tx, const int32_t *fine_segment,
                            int32_t n_segments, int32_t *out, tseg_error *err)
{
    int32_t n_fine = tx->proxy_fine->n_faces, n = tx->mesh->n_faces;
    int32_t *start = tseg_calloc((size_t)n + 1, sizeof *start);
    int32_t *order = tseg_malloc_array((size_t)n_fine, sizeof *order);
    int32_t *count = tseg_calloc((size_t)n_segments, sizeof *count);
    if (!start || !order || !count) {
        tseg_free(start);
        tseg_free(order);
        tseg_free(count);
        return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    }
    for (int32_t f = 0; f < n_fine; f++)
        start[tx->proxy_map[f] + 1]++;
    for (int32_t c = 0; c < n; c++)
        start[c + 1] += start[c];
    for (int32_t f = 0; f < n_fine; f++)
        order[start[tx->proxy_map[f]]++] = f;
    for (int32_t c = n; c > 0; c--)
        start[c] = start[c - 1];
    start[0] = 0;
    for (int32_t c = 0; c < n; c++) {
        out[c] = -1;
        int32_t best = 0;
        for (int32_t i = start[c]; i < start[c + 1]; i++) {
            int32_t s = fine_segment[order[i]];
            count[s]++;
            if (count[s] > best || (count[s] == best && s < out[c])) {
                best = count[s];
                out[c] = s;
            }
        }
        for (int32_t i = start[c]; i < start[c + 1]; i++)
            count[fine_segment[order[i]]] = 0;
    }
    for (int changed = 1; changed;) {
        changed = 0;
        for (int32_t c = 0; c < n; c++) {
            if (out[c] >= 0) continue;
            for (int e = 0; e < 3; e++) {
                int32_t g = tx->topology.face_neighbors[3 * (size_t)c + (size_t)e];
                if (g >= 0 && out[g] >= 0) {
                    out[c] = out[g];
                    changed = 1;
                    break;
                }
            }
        }
    }
    for (int32_t c = 0; c < n; c++)
        if (out[c] < 0) out[c] = 0;
    tseg_free(start);
    tseg_free(order);
    tseg_free(count);
    return TSEG_OK;
}

tseg_status tseg_tx_proxy_set_segmentation(tseg_transfer *tx, const int32_t *face_segment,
                                           int32_t n_segments, const tseg_reporter *rep,
                                           tseg_error *err)
{
    tseg_status rc = tseg_tx_require(tx, TSEG_STAGE_PATCHES, err);
    if (rc != TSEG_OK) return rc;
    if (!face_segment || n_segments < 1)
        return tseg_error_set(err, TSEG_INVAL, "transfer: empty segmentation");
    for (int32_t f = 0; f < tx->proxy_fine->n_faces; f++)
        if (face_segment[f] < 0 || face_segment[f] >= n_segments)
            return tseg_error_set(err, TSEG_FORMAT, "segmentation: face %d has segment %d of %d",
                                  (int)f, (int)face_segment[f], (int)n_segments);
    int32_t *coarse = tseg_malloc_array((size_t)tx->mesh->n_faces, sizeof *coarse);
    if (!coarse) return tseg_error_set(err, TSEG_NOMEM, "transfer: out of memory");
    rc = contract(tx, face_segment, n_segments, coarse, err);
    if (rc == TSEG_OK) {
        const tseg_mesh *fine = tx->proxy_fine;
        to_proxy_view(tx);
        tx->proxy_fine = NULL;
        rc = tseg_transfer_set_segmentation(tx, coarse, n_segments, rep, err);
        tx->proxy_fine = fine;
        tseg_status rc2 = to_fine_view(tx, err);
        if (rc == TSEG_OK) rc = rc2;
    }
    tseg_free(coarse);
    return rc;
}
