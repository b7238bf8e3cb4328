/*
 * svg.c - the report's charts as standalone SVG elements: grouped bars, rankings and
 * overlaid histograms, with axes, ticks at round numbers and a legend.
 *
 * Every chart is one <svg> element with its size in its viewBox, so the same text is inlined
 * in the page and, given the SVG namespace (report.c adds it), saved as a .svg file. Text is
 * escaped for XML.
 */
#include "view_int.h"

#include <math.h>
#include <string.h>

#define FONT "font-family=\"sans-serif\""

static const char *const series_colors[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                            "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

const char *view_series_color(int32_t s)
{
    return series_colors[(s < 0 ? 0 : s) % 10];
}

/* A round step for about n ticks between 0 and max. */
static double nice_step(double max, int n)
{
    if (!(max > 0)) return 1;
    double raw = max / n, mag = pow(10, floor(log10(raw))), f = raw / mag;
    return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10) * mag;
}

static void begin_svg(FILE *out, int width, int height, const char *title)
{
    fprintf(out,
            "<svg width=\"%d\" height=\"%d\" "
            "viewBox=\"0 0 %d %d\" class=\"chart\">\n<rect width=\"%d\" height=\"%d\" "
            "fill=\"#ffffff\"/>\n<text x=\"%d\" y=\"18\" text-anchor=\"middle\" " FONT
            " font-size=\"14\" font-weight=\"bold\">",
            width, height, width, height, width, height, width / 2);
    tseg_view_html_text(out, title);
    fputs("</text>\n", out);
}

/* The y axis from 0 to top at x0, between y_bottom and y_top, with gridlines to x1. */
static void y_axis(FILE *out, double top, double step, double x0, double x1, double y_bottom,
                   double y_top, const char *label)
{
    for (double v = 0; v <= top * (1 + 1e-9); v += step) {
        double y = y_bottom - (y_bottom - y_top) * v / top;
        fprintf(out,
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#e4e4e4\"/>\n"
                "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\" " FONT
                " font-size=\"11\">%g</text>\n",
                x0, y, x1, y, x0 - 4, y + 4, v);
    }
    fprintf(out,
            "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#444\"/>\n"
            "<text transform=\"translate(14,%.1f) rotate(-90)\" text-anchor=\"middle\" " FONT
            " font-size=\"12\">",
            x0, y_bottom, x0, y_top, (y_bottom + y_top) / 2);
    tseg_view_html_text(out, label);
    fputs("</text>\n", out);
}

/* The width a legend entry takes (its swatch, its text at about 6.5 px a character). */
static double legend_entry_width(const char *name)
{
    return 24 + 6.5 * (double)strlen(name);
}

/* The rows a legend of series [n] needs within width. */
static int legend_rows(const char *const *series, int32_t n, double width)
{
    int rows = 1;
    double x = 0;
    for (int32_t s = 0; s < n; s++) {
        double w = legend_entry_width(series[s]);
        if (x > 0 && x + w > width) {
            rows++;
            x = 0;
        }
        x += w;
    }
    return rows;
}

/* A legend of series [n] from (x, y), wrapped into rows of 16 px within width. */
static void legend(FILE *out, const char *const *series, int32_t n, double x, double y,
                   double width)
{
    double x0 = x;
    for (int32_t s = 0; s < n; s++) {
        double w = legend_entry_width(series[s]);
        if (x > x0 && x + w > x0 + width) {
            x = x0;
            y += 16;
        }
        fprintf(out,
                "<rect x=\"%.1f\" y=\"%.1f\" width=\"10\" height=\"10\" fill=\"%s\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" " FONT " font-size=\"11\">",
                x, y - 9, view_series_color(s), x + 14, y);
        tseg_view_html_text(out, series[s]);
        fputs("</text>\n", out);
        x += w;
    }
}

static double max_value(const double *v, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(v[i]) && v[i] > m) m = v[i];
    return m;
}

void view_svg_grouped_bars(FILE *out, const char *title, const char *y_label,
                           const char *const *groups, int32_t n_groups, const char *const *series,
                           int32_t n_series, const double *values)
{
    double bar = n_series > 4 ? 8 : 12, gap = 10;
    double group_w = bar * n_series + gap;
    double left = 60, right = 16, bottom = 96;
    int width = (int)fmax(420, left + right + group_w * n_groups);
    double top = 30 + 16 * legend_rows(series, n_series, width - left - right);
    int height = (int)(top + 220 + bottom);
    double plot_bottom = height - bottom, plot_right = width - right;
    double vmax = max_value(values, (size_t)n_series * (size_t)n_groups);
    double step = nice_step(vmax, 5), axis_top = step * ceil(vmax / step);
    if (!(axis_top > 0)) axis_top = step;
    begin_svg(out, width, height, title);
    legend(out, series, n_series, left, 36, plot_right - left);
    y_axis(out, axis_top, step, left, plot_right, plot_bottom, top, y_label);
    double x = left + gap / 2;
    for (int32_t g = 0; g < n_groups; g++) {
        for (int32_t s = 0; s < n_series; s++) {
            double v = values[(size_t)s * (size_t)n_groups + (size_t)g];
            if (!isfinite(v)) continue;
            double h = (plot_bottom - top) * fmax(v, 0) / axis_top;
            fprintf(out,
                    "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\">"
                    "<title>",
                    x + bar * s, plot_bottom - h, bar - 1, h, view_series_color(s));
            tseg_view_html_text(out, series[s]);
            fputs(", ", out);
            tseg_view_html_text(out, groups[g]);
            fprintf(out, ": %.4g</title></rect>\n", v);
        }
        fprintf(out,
                "<text transform=\"translate(%.1f,%.1f) rotate(-40)\" text-anchor=\"end\" " FONT
                " font-size=\"11\">",
                x + bar * n_series / 2, plot_bottom + 14);
        tseg_view_html_text(out, groups[g]);
        fputs("</text>\n", out);
        x += group_w;
    }
    fprintf(out,
            "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#444\"/>\n</svg>\n",
            left, plot_bottom, plot_right, plot_bottom);
}

void view_svg_ranking(FILE *out, const char *title, const char *x_label, const char *const *names,
                      int32_t n, const double *values, int lower_is_better)
{
    int32_t order[64];
    if (n > 64) n = 64;
    for (int32_t i = 0; i < n; i++)
        order[i] = i;
    /* Insertion sort, best first, NaN last; ties keep the input order. */
    for (int32_t i = 1; i < n; i++) {
        int32_t o = order[i], j = i;
        for (; j > 0; j--) {
            double a = values[o], b = values[order[j - 1]];
            int better = isfinite(a) && (!isfinite(b) || (lower_is_better ? a < b : a > b));
            if (!better) break;
            order[j] = order[j - 1];
        }
        order[j] = o;
    }
    size_t longest = 4;
    for (int32_t i = 0; i < n; i++)
        longest = strlen(names[i]) > longest ? strlen(names[i]) : longest;
    double left = 16 + 6.5 * (double)(longest > 40 ? 40 : longest), right = 60, top = 34;
    double row = 22;
    int width = 560, height = (int)(top + row * n + 44);
    double vmax = max_value(values, (size_t)n), step = nice_step(vmax, 5);
    double axis_right = step * ceil(vmax / step);
    if (!(axis_right > 0)) axis_right = step;
    double plot_w = width - left - right, bottom = top + row * n;
    begin_svg(out, width, height, title);
    for (double v = 0; v <= axis_right * (1 + 1e-9); v += step) {
        double x = left + plot_w * v / axis_right;
        fprintf(out,
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#e4e4e4\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" " FONT
                " font-size=\"11\">%g</text>\n",
                x, top, x, bottom, x, bottom + 14, v);
    }
    for (int32_t r = 0; r < n; r++) {
        int32_t i = order[r];
        double y = top + row * r;
        fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\" " FONT " font-size=\"12\">",
                left - 6, y + row * 0.65);
        tseg_view_html_text(out, names[i]);
        fputs("</text>\n", out);
        if (!isfinite(values[i])) continue;
        double w = plot_w * fmax(values[i], 0) / axis_right;
        fprintf(out,
                "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" " FONT " font-size=\"11\">%.4g</text>\n",
                left, y + 3, w, row - 6, view_series_color(i), left + w + 4, y + row * 0.65,
                values[i]);
    }
    fprintf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" " FONT " font-size=\"12\">",
            left + plot_w / 2, bottom + 32);
    tseg_view_html_text(out, x_label);
    fprintf(out, " (%s is better)</text>\n</svg>\n", lower_is_better ? "lower" : "higher");
}

void view_svg_histograms(FILE *out, const char *title, const char *x_label, const double *edges,
                         int32_t n_bins, const char *const *series, int32_t n_series,
                         const double *fractions)
{
    double left = 60, right = 16, bottom = 50;
    int width = 560;
    double top = 30 + 16 * legend_rows(series, n_series, width - left - right);
    int height = (int)(top + 230 + bottom);
    double plot_bottom = height - bottom, plot_w = width - left - right;
    double vmax = max_value(fractions, (size_t)n_series * (size_t)n_bins);
    double step = nice_step(vmax, 5), axis_top = step * ceil(vmax / step);
    if (!(axis_top > 0)) axis_top = step;
    double lo = edges[0], hi = edges[n_bins];
    if (!(hi > lo)) hi = lo + 1;
    begin_svg(out, width, height, title);
    legend(out, series, n_series, left, 36, plot_w);
    y_axis(out, axis_top, step, left, left + plot_w, plot_bottom, top, "fraction");
#define X_OF(v) (left + plot_w * ((v)-lo) / (hi - lo))
#define Y_OF(v) (plot_bottom - (plot_bottom - top) * fmax((v), 0) / axis_top)
    for (int32_t s = 0; s < n_series; s++) {
        const double *f = fractions + (size_t)s * (size_t)n_bins;
        int any = 0;
        for (int32_t b = 0; b < n_bins; b++)
            any |= isfinite(f[b]);
        if (!any) continue;
        fprintf(out,
                "<path fill=\"%s\" fill-opacity=\"0.18\" stroke=\"%s\" stroke-width=\"2\" "
                "d=\"M%.1f,%.1f",
                view_series_color(s), view_series_color(s), X_OF(edges[0]), plot_bottom);
        for (int32_t b = 0; b < n_bins; b++) {
            double v = isfinite(f[b]) ? f[b] : 0;
            fprintf(out, " L%.1f,%.1f L%.1f,%.1f", X_OF(edges[b]), Y_OF(v), X_OF(edges[b + 1]),
                    Y_OF(v));
        }
        fprintf(out, " L%.1f,%.1f Z\"><title>", X_OF(edges[n_bins]), plot_bottom);
        tseg_view_html_text(out, series[s]);
        fputs("</title></path>\n", out);
    }
    /* x ticks at the bin edges (at most about 10 labels). */
    int32_t every = n_bins > 10 ? (n_bins + 9) / 10 : 1;
    for (int32_t b = 0; b <= n_bins; b += every)
        fprintf(out,
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#444\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" " FONT
                " font-size=\"11\">%.3g</text>\n",
                X_OF(edges[b]), plot_bottom, X_OF(edges[b]), plot_bottom + 4, X_OF(edges[b]),
                plot_bottom + 16, edges[b]);
#undef X_OF
#undef Y_OF
    fprintf(out,
            "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#444\"/>\n"
            "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" " FONT " font-size=\"12\">",
            left, plot_bottom, left + plot_w, plot_bottom, left + plot_w / 2, plot_bottom + 36);
    tseg_view_html_text(out, x_label);
    fputs("</text>\n</svg>\n", out);
}
