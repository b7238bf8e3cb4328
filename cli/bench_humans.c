/*
 * bench_humans.c - a benchmark model's stored mesh and human segmentations (bench_int.h), and
 * those segmentations carried over to another tessellation of the same surface: to the
 * faces of a finer mesh through each face's parent, to a coarser mesh by the majority (by
 * area) of the fine faces that map to each coarse face.
 */
#include "bench_int.h"

#include <string.h>

void bench_humans_free(bench_humans *h)
{
    for (int32_t k = 0; h->humans && k < h->n_humans; k++)
        tseg_free(h->humans[k]);
    tseg_free(h->humans);
    tseg_free(h->counts);
    tseg_mesh_free(&h->mesh);
    memset(h, 0, sizeof *h);
}

tseg_status bench_load_humans(tseg_store *store, int64_t shape_id, bench_humans *h, tseg_error *err)
{
    memset(h, 0, sizeof *h);
    tseg_segmentation_info *segms = NULL;
    int32_t n_segms = 0;
    tseg_status status = tseg_store_list_segmentations(store, shape_id, &segms, &n_segms, err);
    if (status == TSEG_OK) status = tseg_store_load_mesh(store, shape_id, &h->mesh, err);
    if (status != TSEG_OK) goto done;
    h->humans = tseg_calloc((size_t)(n_segms > 0 ? n_segms : 1), sizeof *h->humans);
    h->counts = tseg_calloc((size_t)(n_segms > 0 ? n_segms : 1), sizeof *h->counts);
    if (!h->humans || !h->counts) {
        status = tseg_error_set(err, TSEG_NOMEM, "out of memory");
        goto done;
    }
    for (int32_t s = 0; s < n_segms; s++) {
        if (segms[s].kind != TSEG_SEGMENTATION_HUMAN) continue;
        int32_t nf = 0;
        status =
            tseg_store_load_face_segments(store, segms[s].id, &h->humans[h->n_humans], &nf, err);
        if (status != TSEG_OK) goto done;
        if (nf != h->mesh.n_faces) {
            status = tseg_error_set(err, TSEG_DB, "segmentation %lld has %d faces, the mesh %d",
                                    (long long)segms[s].id, (int)nf, (int)h->mesh.n_faces);
            goto done;
        }
        h->counts[h->n_humans] = segms[s].n_segments;
        h->n_humans++;
    }
    if (h->n_humans == 0) status = tseg_error_set(err, TSEG_NOTFOUND, "no human segmentation");
done:
    tseg_free(segms);
    return status;
}

/* An empty set for mesh (moved in) with room for n humans. */
static tseg_status start_set(tseg_mesh *mesh, int32_t n, bench_humans *out, tseg_error *err)
{
    memset(out, 0, sizeof *out);
    out->mesh = *mesh;
    memset(mesh, 0, sizeof *mesh);
    out->humans = tseg_calloc((size_t)(n > 0 ? n : 1), sizeof *out->humans);
    out->counts = tseg_calloc((size_t)(n > 0 ? n : 1), sizeof *out->counts);
    if (!out->humans || !out->counts) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
    return TSEG_OK;
}

tseg_status bench_humans_to_children(const bench_humans *h, tseg_mesh *fine, const int32_t *parent,
                                     bench_humans *out, tseg_error *err)
{
    int32_t n_fine = fine->n_faces;
    tseg_status status = start_set(fine, h->n_humans, out, err);
    for (int32_t k = 0; status == TSEG_OK && k < h->n_humans; k++) {
        int32_t *seg = tseg_malloc_array((size_t)(n_fine > 0 ? n_fine : 1), sizeof *seg);
        if (!seg) return tseg_error_set(err, TSEG_NOMEM, "out of memory");
        for (int32_t f = 0; f < n_fine; f++)
            seg[f] = h->humans[k][parent[f]];
        out->humans[k] = seg;
        out->counts[k] = h->counts[k];
        out->n_humans = k + 1;
    }
    return status;
}

/* Coarse faces that no fine face maps to take a labelled neighbour's segment, in passes over
   the coarse faces in order until none is left that has a labelled neighbour. */
static void fill_unlabelled(const tseg_topology *topo, int32_t *seg)
{
    for (int changed = 1; changed;) {
        changed = 0;
        for (int32_t f = 0; f < topo->n_faces; f++) {
            if (seg[f] >= 0) continue;
            for (int e = 0; e < 3 && seg[f] < 0; e++) {
                int32_t g = topo->face_neighbors[3 * f + e];
                if (g >= 0 && seg[g] >= 0) seg[f] = seg[g];
            }
            changed |= seg[f] >= 0;
        }
    }
    for (int32_t f = 0; f < topo->n_faces; f++)
        if (seg[f] < 0) seg[f] = 0;
}

/* The area-weighted majority segment per coarse face of one fine segmentation. */
static tseg_status majority(const bench_humans *h, int32_t k, const int32_t *fine_to_coarse,
                            const double *fine_area, const tseg_topology *topo, int32_t *seg)
{
    int32_t n_seg = 0;
    for (int32_t f = 0; f < h->mesh.n_faces; f++)
        if (h->humans[k][f] + 1 > n_seg) n_seg = h->humans[k][f] + 1;
    int32_t n_coarse = topo->n_faces;
    double *votes = tseg_calloc((size_t)n_coarse * (size_t)(n_seg > 0 ? n_seg : 1), sizeof *votes);
    if (!votes) return TSEG_NOMEM;
    for (int32_t f = 0; f < h->mesh.n_faces; f++) {
        int32_t s = h->humans[k][f], c = fine_to_coarse[f];
        if (s >= 0 && c >= 0 && c < n_coarse)
            votes[(size_t)c * (size_t)n_seg + (size_t)s] +=
                fine_area[f] > 0 ? fine_area[f] : 1e-300;
    }
    for (int32_t c = 0; c < n_coarse; c++) {
        seg[c] = -1;
        double best = 0;
        for (int32_t s = 0; s < n_seg; s++)
            if (votes[(size_t)c * (size_t)n_seg + (size_t)s] > best) {
                best = votes[(size_t)c * (size_t)n_seg + (size_t)s];
                seg[c] = s;
            }
    }
    tseg_free(votes);
    fill_unlabelled(topo, seg);
    return TSEG_OK;
}

tseg_status bench_humans_to_coarse(const bench_humans *h, tseg_mesh *coarse,
                                   const int32_t *fine_to_coarse, bench_humans *out,
                                   tseg_error *err)
{
    tseg_topology topo;
    memset(&topo, 0, sizeof topo);
    double *area =
        tseg_malloc_array((size_t)(h->mesh.n_faces > 0 ? h->mesh.n_faces : 1), sizeof *area);
    tseg_status status = area ? tseg_topology_build(coarse, &topo, err)
                              : tseg_error_set(err, TSEG_NOMEM, "out of memory");
    if (status == TSEG_OK) {
        tseg_mesh_face_areas(&h->mesh, area);
        status = start_set(coarse, h->n_humans, out, err);
    }
    for (int32_t k = 0; status == TSEG_OK && k < h->n_humans; k++) {
        int32_t *seg =
            tseg_malloc_array((size_t)(topo.n_faces > 0 ? topo.n_faces : 1), sizeof *seg);
        if (!seg || majority(h, k, fine_to_coarse, area, &topo, seg) != TSEG_OK) {
            tseg_free(seg);
            status = tseg_error_set(err, TSEG_NOMEM, "out of memory");
            break;
        }
        out->humans[k] = seg;
        out->counts[k] = h->counts[k];
        out->n_humans = k + 1;
    }
    tseg_topology_free(&topo);
    tseg_free(area);
    return status;
}
