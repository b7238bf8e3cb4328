/*
 * segment_int.h - declarations shared between the segment/ sources (not part of the public
 * API).
 *
 * Internal names carry the prefix tseg_segment_int_ so that they cannot collide with other
 * modules inside the one static link.
 */
#ifndef TSEG_SEGMENT_INT_H
#define TSEG_SEGMENT_INT_H

#include "tseg_core.h"

#include <stdint.h>

/* ------------------------------------------------ symmetric eigenvectors (eigen.c) */

/* y [n] = A x [n] for a symmetric operator A of order n; x and y do not overlap. */
typedef void (*tseg_segment_int_matvec)(void *user, const double *x, double *y);

/*
 * Unit eigenvector of the largest eigenvalue of A restricted to the orthogonal complement of
 * the unit vector deflate [n] (an eigenvector of A already known), by restarted Lanczos with
 * full reorthogonalisation against deflate and the Krylov basis. The start vector comes from
 * rng. out_v [n] receives the Ritz vector of the last cycle (already orthogonal to deflate);
 * for n == 1 it holds the start vector minus its deflate component. Returns TSEG_NOMEM, or
 * TSEG_NUMERIC when LAPACK fails on the tridiagonal eigenproblem.
 */
tseg_status tseg_segment_int_eigen_top(int32_t n, tseg_segment_int_matvec matvec, void *user,
                                       const double *deflate, tseg_rng *rng, double *out_v);

/* ------------------------------------------------ weighted graphs (patches.c, ncut.c) */

/* Symmetric weighted graph in CSR form; each undirected edge is stored in both rows. */
typedef struct tseg_segment_int_wgraph {
    int32_t n;
    int32_t *xadj;  /* [n+1] */
    int32_t *adj;   /* [xadj[n]] */
    double *w;      /* [xadj[n]] affinity * length (summed over merged edges) */
    double *len;    /* [xadj[n]] shared boundary length */
    double *self;   /* [n] volume inside the node: twice the internal affinity */
    double *area;   /* [n] */
    int32_t *count; /* [n] original faces in the node */
} tseg_segment_int_wgraph;

/* A value and its index; tseg_segment_int_keyed_cmp (ncut.c) orders by value, then index, so
   qsort gives one order for ties. */
typedef struct tseg_segment_int_keyed {
    double key;
    int32_t index;
} tseg_segment_int_keyed;

int tseg_segment_int_keyed_cmp(const void *pa, const void *pb);

/*
 * Recursive normalized cuts on graph g (ncut.c). region [g->n] must hold the initial regions
 * (the connected components), ids 0..*n_regions-1; the largest region is split in two at its
 * best Ncut threshold and each side into its connected pieces, until target regions exist or
 * nothing can be split (a side would get less than min_side_area). *n_regions gets the
 * count. rep receives progress and may cancel (TSEG_CANCELED). Returns TSEG_NOMEM, or
 * TSEG_NUMERIC from the eigen-solver.
 */
tseg_status tseg_segment_int_recursive_ncut(const tseg_segment_int_wgraph *g, int32_t target,
                                            double min_side_area, tseg_rng *rng,
                                            const tseg_reporter *rep, int32_t *region,
                                            int32_t *n_regions);

#endif /* TSEG_SEGMENT_INT_H */
