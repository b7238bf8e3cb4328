/*
 * view_int.h - declarations shared inside view/: the SVG chart writers the report uses.
 */
#ifndef TSEG_VIEW_INT_H
#define TSEG_VIEW_INT_H

#include "tseg_view.h"

/* The colour of series s (a qualitative palette, repeating after 10): "#rrggbb". */
const char *view_series_color(int32_t s);

/*
 * Grouped bars (PSB Fig. 7 style): groups [n_groups] along x (e.g. categories), one bar per
 * series [n_series] in each group (e.g. algorithms), values [n_series*n_groups] (series
 * major; NaN = no bar). y starts at 0. Writes one <svg> element to out.
 */
void view_svg_grouped_bars(FILE *out, const char *title, const char *y_label,
                           const char *const *groups, int32_t n_groups, const char *const *series,
                           int32_t n_series, const double *values);

/*
 * A ranking (PSB Fig. 5 style): one horizontal bar per name [n] with its value, best first
 * (lower_is_better decides the order; NaN last, without a bar), coloured by series index
 * (the name's position in the input, so colours match the grouped charts).
 */
void view_svg_ranking(FILE *out, const char *title, const char *x_label, const char *const *names,
                      int32_t n, const double *values, int lower_is_better);

/*
 * Histograms overlaid (PSB Fig. 8-11 style): bins between edges [n_bins+1], one step outline
 * with a light fill per series [n_series], fractions [n_series*n_bins] (series major; a
 * series of NaN is left out).
 */
void view_svg_histograms(FILE *out, const char *title, const char *x_label, const double *edges,
                         int32_t n_bins, const char *const *series, int32_t n_series,
                         const double *fractions);

#endif /* TSEG_VIEW_INT_H */
