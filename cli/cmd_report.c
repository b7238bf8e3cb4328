/*
 * cmd_report.c - `transeg report RESULT.json... -o OUT.html`: a page of charts and tables of
 * benchmark results (tseg_view_write_report), each chart also saved as SVG on request.
 */
#include "cli_int.h"
#include "tseg_view.h"

#include <errno.h>
#include <string.h>
#include <sys/stat.h>

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg report RESULT.json... -o OUT.html [--title T] [--svg-dir DIR]\n"
                 "                      [--views DIR]\n\n"
                 "Draw the JSON of 'transeg bench segment|label|retrieval --json [--per-model]',\n"
                 "'transeg eval --benchmark ... --json' and 'transeg analyze' as one HTML page.\n"
                 "Results with the same metrics are drawn together (e.g. bench segment with eval\n"
                 "--benchmark --algorithm human, none, every): per metric, the ranking of the\n"
                 "overall values and the per-category bars of each algorithm side by side, a\n"
                 "sortable table of the overall values and, for --per-model runs, of the models.\n"
                 "Analysis files give one histogram per property with the algorithms overlaid.\n"
                 "The page opens offline (no external script, style sheet or font).\n\n"
                 "options:\n"
                 "  -o OUT.html     the page to write (required)\n"
                 "  --title T       the page's title (default \"transeg report\")\n"
                 "  --svg-dir DIR   also save every chart as DIR/<chart>.svg (DIR is created)\n"
                 "  --views DIR     link each model of a per-model table to DIR/<model>.html\n"
                 "                  when that file exists (e.g. pages of 'transeg view')\n"
                 "  -q              no summary line on stdout\n");
}

int tseg_cli_report(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    const char *out_path = NULL, *title = NULL, *svg_dir = NULL, *views_dir = NULL;
    const char *files[64];
    int n_files = 0, quiet = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char **value = !strcmp(a, "-o")          ? &out_path
                             : !strcmp(a, "--title")   ? &title
                             : !strcmp(a, "--svg-dir") ? &svg_dir
                             : !strcmp(a, "--views")   ? &views_dir
                                                       : NULL;
        if (value) {
            if (i + 1 >= argc) {
                cli_errorf("report: %s needs a value", a);
                usage(stderr);
                return TSEG_EXIT_USAGE;
            }
            *value = argv[++i];
        } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) {
            quiet = 1;
        } else if (a[0] == '-' && a[1]) {
            cli_errorf("report: unknown option '%s'", a);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else if (n_files == (int)(sizeof files / sizeof files[0])) {
            cli_errorf("report: at most %d result files", (int)(sizeof files / sizeof files[0]));
            return TSEG_EXIT_USAGE;
        } else {
            files[n_files++] = a;
        }
    }
    if (n_files < 1 || !out_path) {
        cli_errorf("report: %s", n_files < 1 ? "no RESULT.json given" : "no -o OUT.html given");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    if (svg_dir && mkdir(svg_dir, 0755) != 0 && errno != EEXIST) {
        cli_errorf("report: cannot create '%s': %s", svg_dir, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    tseg_error err;
    tseg_error_clear(&err);
    int32_t n_charts = 0;
    if (tseg_view_write_report(out_path, title, files, n_files, views_dir, svg_dir, &n_charts,
                               &err) != TSEG_OK) {
        cli_errorf("report: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
        return TSEG_EXIT_FAIL;
    }
    if (!quiet) {
        printf("wrote %s (%d charts from %d file%s)\n", out_path, (int)n_charts, n_files,
               n_files == 1 ? "" : "s");
        if (svg_dir) printf("  charts as SVG in %s/\n", svg_dir);
    }
    return TSEG_EXIT_OK;
}
