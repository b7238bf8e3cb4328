/*
 * canonical.c - a face order that depends on the mesh's geometry and connectivity only, not
 * on how its faces and vertices happen to be numbered, its pose or its scale.
 *
 * Stages that make discrete, order-dependent choices (the patch graph's matching and
 * normalized cuts, the surface samples of the descriptors) process faces in this order, so a
 * mesh with permuted faces or vertices gives the same result (`transeg bench invariance`
 * checks it).
 *
 * Method (colour refinement, as in the Weisfeiler-Lehman graph-isomorphism test, on the face
 * dual graph):
 *   1. Each face gets a 64-bit hash of invariant quantities on a coarse grid (2^-12): its area
 *      over the mean face area; the distance of its centroid from the mesh's area-weighted
 *      centroid over the RMS radius (a global quantity: colour refinement alone only sees
 *      CANONICAL_ROUNDS rings, and faces whose neighbourhoods are locally mirror images would
 *      tie and fall back to their input numbering, as on a star with unequal arms); and,
 *      sorted, its three (edge length over the mean edge
 *      length, dihedral angle in radians) pairs. Rounding noise (~1e-16 relative after a
 *      rotation, scaling or a different summation order) almost never crosses a grid step.
 *   2. CANONICAL_ROUNDS times: h'(f) = mix(h(f), sum over neighbours g of mix(h(g) + edge
 *      hash)), a commutative sum, so the neighbours' order does not matter.
 *   3. A breadth-first traversal of the dual graph: each connected component from its face
 *      with the smallest (h, original index), components in that order, the neighbours of a
 *      face queued by increasing (h, original index). Faces with equal hashes are
 *      geometrically indistinguishable up to the grid (exact mirror or rotational symmetry);
 *      only between them does the input numbering still decide. The traversal keeps
 *      neighbouring faces near each other in the order, as a mesh's own numbering usually
 *      does: sorting by hash alone scatters them, and the patch stage's matching, which
 *      breaks ties by position, then makes coarser nodes.
 *
 * Reference: B. Weisfeiler, A. Leman 1968 (colour refinement); N. Shervashidze et al.,
 * "Weisfeiler-Lehman graph kernels", JMLR 12, 2011.
 */
#include "mesh_int.h"

#include <math.h>
#include <stdlib.h>

#define CANONICAL_GRID 4096.0 /* 2^12 */
#define CANONICAL_ROUNDS 6

static uint64_t mix64(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static int64_t grid(double x)
{
    if (!isfinite(x)) return INT64_MIN;
    double q = nearbyint(x * CANONICAL_GRID);
    if (q > 9e15) q = 9e15;
    if (q < -9e15) q = -9e15;
    return (int64_t)q;
}

typedef struct face_key {
    uint64_t hash;
    int32_t face;
} face_key;

static int compare_keys(const void *a, const void *b)
{
    const face_key *x = a, *y = b;
    if (x->hash != y->hash) return x->hash < y->hash ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

static double squared_distance(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

tseg_status tseg_mesh_canonical_order(const tseg_mesh *mesh, const tseg_topology *topology,
                                      int32_t *out_order, int32_t *out_rank, tseg_error *err)
{
    if (!mesh || !topology || !out_order)
        return tseg_error_set(err, TSEG_INVAL, "canonical order: NULL argument");
    int32_t nf = mesh->n_faces;
    if (nf < 0 || topology->n_faces != nf || (nf > 0 && (!topology->face_neighbors ||
                                                          !topology->edge_length ||
                                                          !topology->dihedral)))
        return tseg_error_set(err, TSEG_INVAL,
                              "canonical order: topology does not match the mesh (%d vs %d faces)",
                              (int)topology->n_faces, (int)nf);
    if (nf == 0) return TSEG_OK;
    uint64_t *h = tseg_malloc_array((size_t)nf, sizeof *h);
    uint64_t *next = tseg_malloc_array((size_t)nf, sizeof *next);
    uint64_t *edge = tseg_malloc_array((size_t)nf * 3, sizeof *edge);
    face_key *keys = tseg_malloc_array((size_t)nf, sizeof *keys);
    double *areas = tseg_malloc_array((size_t)nf, sizeof *areas);
    double *centroids = tseg_malloc_array((size_t)nf * 3, sizeof *centroids);
    tseg_status st = TSEG_OK;
    if (!h || !next || !edge || !keys || !areas || !centroids) {
        st = tseg_error_set(err, TSEG_NOMEM, "canonical order: out of memory (%d faces)",
                            (int)nf);
        goto done;
    }
    tseg_mesh_face_areas(mesh, areas);
    tseg_mesh_face_centroids(mesh, centroids);
    double sum_area = 0, sum_len = 0;
    for (int32_t f = 0; f < nf; f++) {
        if (!isfinite(areas[f])) areas[f] = 0;
        sum_area += areas[f];
        for (int e = 0; e < 3; e++) {
            double len = topology->edge_length[3 * (size_t)f + (size_t)e];
            if (isfinite(len) && len > 0) sum_len += len;
        }
    }
    double mean_area = sum_area > 0 ? sum_area / nf : 1.0;
    double mean_len = sum_len > 0 ? sum_len / (3.0 * nf) : 1.0;
    /* Area-weighted centroid and RMS radius of the face centroids. */
    double centre[3] = {0, 0, 0}, radius = 0;
    for (int32_t f = 0; f < nf; f++)
        for (int k = 0; k < 3; k++) centre[k] += areas[f] * centroids[3 * (size_t)f + (size_t)k];
    for (int k = 0; k < 3; k++) centre[k] = sum_area > 0 ? centre[k] / sum_area : 0.0;
    for (int32_t f = 0; f < nf; f++)
        radius += areas[f] * squared_distance(centroids + 3 * (size_t)f, centre);
    radius = sum_area > 0 && radius > 0 ? sqrt(radius / sum_area) : 1.0;
    for (int32_t f = 0; f < nf; f++) {
        uint64_t e_hash[3];
        for (int e = 0; e < 3; e++) {
            size_t k = 3 * (size_t)f + (size_t)e;
            uint64_t hl = (uint64_t)grid(topology->edge_length[k] / mean_len);
            uint64_t hd = (uint64_t)grid(topology->dihedral[k]);
            e_hash[e] = mix64(hl * 0x9e3779b97f4a7c15ULL ^ mix64(hd));
            edge[k] = e_hash[e];
        }
        /* sort the three edge hashes: the corner order must not matter */
        for (int i = 1; i < 3; i++)
            for (int j = i; j > 0 && e_hash[j] < e_hash[j - 1]; j--) {
                uint64_t t = e_hash[j];
                e_hash[j] = e_hash[j - 1];
                e_hash[j - 1] = t;
            }
        const double *c = centroids + 3 * (size_t)f;
        uint64_t x = mix64((uint64_t)grid(areas[f] / mean_area));
        x = mix64(x ^ mix64((uint64_t)grid(sqrt(squared_distance(c, centre)) / radius)));
        for (int e = 0; e < 3; e++) x = mix64(x ^ e_hash[e]);
        h[f] = x;
    }
    for (int round = 0; round < CANONICAL_ROUNDS; round++) {
        for (int32_t f = 0; f < nf; f++) {
            uint64_t sum = 0;
            for (int e = 0; e < 3; e++) {
                size_t k = 3 * (size_t)f + (size_t)e;
                int32_t g = topology->face_neighbors[k];
                if (g < 0 || g >= nf) continue;
                sum += mix64(h[g] + edge[k]);
            }
            next[f] = mix64(h[f] ^ mix64(sum + 0x632be59bd9b4e019ULL));
        }
        uint64_t *t = h;
        h = next;
        next = t;
    }
    for (int32_t f = 0; f < nf; f++) {
        keys[f].hash = h[f];
        keys[f].face = f;
    }
    qsort(keys, (size_t)nf, sizeof *keys, compare_keys);
    /* Breadth-first from each component's smallest key; next[] marks visited faces. */
    for (int32_t f = 0; f < nf; f++) next[f] = 0;
    int32_t head = 0, tail = 0;
    for (int32_t r = 0; r < nf; r++) {
        int32_t root = keys[r].face;
        if (next[root]) continue;
        next[root] = 1;
        out_order[tail++] = root;
        while (head < tail) {
            int32_t f = out_order[head++];
            face_key nb[3];
            int n_nb = 0;
            for (int e = 0; e < 3; e++) {
                int32_t g = topology->face_neighbors[3 * (size_t)f + (size_t)e];
                if (g < 0 || g >= nf || next[g]) continue;
                next[g] = 1;
                nb[n_nb].hash = h[g];
                nb[n_nb].face = g;
                n_nb++;
            }
            for (int i = 1; i < n_nb; i++)
                for (int j = i; j > 0 && compare_keys(&nb[j], &nb[j - 1]) < 0; j--) {
                    face_key t = nb[j];
                    nb[j] = nb[j - 1];
                    nb[j - 1] = t;
                }
            for (int i = 0; i < n_nb; i++) out_order[tail++] = nb[i].face;
        }
    }
    for (int32_t i = 0; out_rank && i < nf; i++) out_rank[out_order[i]] = i;
done:
    tseg_free(h);
    tseg_free(next);
    tseg_free(edge);
    tseg_free(keys);
    tseg_free(areas);
    tseg_free(centroids);
    return st;
}
