/*
 * compose.c - a shape made of parts of two categories of the generated collection: the
 * Dumbbell's body (two bulbs and the neck) carrying the Jack's limbs (spikes) on its bulbs.
 *
 * This is the cross-category query of the method paper's Fig. 6 (a sphinx: a human head on
 * an animal body) in the synthetic collection's terms. The dumbbell is the surface of
 * revolution of tseg_shape_dumbbell; every bulb vertex then moves away from its bulb's centre
 * c by the same radial bump the star figures (Jack, Cross, Tripod) use for their arms:
 * p' = c + (p - c) (1 + sum_k length_k max(0, d . a_k)^sharpness / |p - c|), d the unit
 * direction of p - c, the bump faded in smoothly from the flare (|x| = 1.4) to the bulb's
 * centre. Spikes point away from the neck, so the neck stays as it is and the surface stays
 * closed, manifold and outward-oriented.
 */
#include "tseg_mesh.h"

#include <math.h>
#include <string.h>

/* Bulb centres of tseg_shape_dumbbell (x = -2 and x = +2). */
static const double bulb_x[2] = {-2.0, 2.0};

/* The dominant spike of unit direction d from bulb b's centre and its bump, or -1. */
static int spike_of(const double *d, int bulb, int n_spikes, const int *spike_bulb,
                    const double *dirs, const double *lengths, double sharpness,
                    double *out_bump, double *out_best)
{
    double bump = 0, best = 0;
    int arg = -1;
    for (int k = 0; k < n_spikes; k++) {
        if (spike_bulb[k] != bulb) continue;
        double a[3] = {dirs[3 * k], dirs[3 * k + 1], dirs[3 * k + 2]};
        double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        double c = (d[0] * a[0] + d[1] * a[1] + d[2] * a[2]) / n;
        double part = c > 0 ? lengths[k] * pow(c, sharpness) : 0.0;
        bump += part;
        if (part > best) {
            best = part;
            arg = k;
        }
    }
    *out_bump = bump;
    *out_best = best;
    return arg;
}

/* Bulb (0 left, 1 right) of a point by its x, or -1 on the neck and flares (|x| <= 1.4). */
static int bulb_of(const double *p)
{
    return p[0] < -1.4 ? 0 : p[0] > 1.4 ? 1 : -1;
}

/* Weight of the bumps: 0 where the flare starts (|x| = 1.4) rising smoothly to 1 at the
   bulb's centre (|x| = 2), so the surface has no step where the moved vertices begin. */
static double bump_weight(const double *p)
{
    double u = (fabs(p[0]) - 1.4) / 0.6;
    u = u < 0 ? 0 : u > 1 ? 1 : u;
    return u * u * (3 - 2 * u);
}

tseg_status tseg_shape_spiked_dumbbell(int subdivisions, int n_spikes, const int *spike_bulb,
                                       const double *spike_dirs, const double *spike_lengths,
                                       double sharpness, double spike_threshold,
                                       tseg_mesh *out_mesh, int32_t **out_face_part)
{
    if (out_face_part) *out_face_part = NULL;
    int32_t *part = NULL;
    tseg_status rc = tseg_shape_dumbbell(subdivisions, out_mesh, &part);
    if (rc != TSEG_OK) return rc;
    /* Classify faces on the undeformed dumbbell: a spike's faces are those whose centroid's
       bump is dominated by that spike and exceeds the threshold. */
    for (int32_t f = 0; f < out_mesh->n_faces; f++) {
        double c[3] = {0, 0, 0};
        for (int e = 0; e < 3; e++)
            for (int k = 0; k < 3; k++)
                c[k] += out_mesh->vertices[3 * (size_t)out_mesh->faces[3 * f + e] + (size_t)k] / 3;
        int b = bulb_of(c);
        if (b < 0) continue;
        double d[3] = {c[0] - bulb_x[b], c[1], c[2]};
        double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!(r > 0)) continue;
        for (int k = 0; k < 3; k++)
            d[k] /= r;
        double bump, best;
        int s = spike_of(d, b, n_spikes, spike_bulb, spike_dirs, spike_lengths, sharpness, &bump,
                         &best);
        if (s >= 0 && best * bump_weight(c) > spike_threshold) part[f] = 3 + s;
    }
    for (int32_t i = 0; i < out_mesh->n_vertices; i++) {
        double *p = &out_mesh->vertices[3 * (size_t)i];
        int b = bulb_of(p);
        if (b < 0) continue;
        double d[3] = {p[0] - bulb_x[b], p[1], p[2]};
        double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!(r > 0)) continue;
        for (int k = 0; k < 3; k++)
            d[k] /= r;
        double bump, best;
        spike_of(d, b, n_spikes, spike_bulb, spike_dirs, spike_lengths, sharpness, &bump, &best);
        bump *= bump_weight(p);
        p[0] = bulb_x[b] + d[0] * (r + bump);
        p[1] = d[1] * (r + bump);
        p[2] = d[2] * (r + bump);
    }
    if (out_face_part)
        *out_face_part = part;
    else
        tseg_free(part);
    return TSEG_OK;
}
