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

#endif /* TSEG_SEGMENT_INT_H */
