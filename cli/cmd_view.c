/*
 * cmd_view.c - `transeg view MESH SEG|LABELS [SEG|LABELS...] -o OUT.html`: a self-contained
 * HTML page showing the mesh coloured by each segmentation (.seg) or labeling (_labels.txt)
 * side by side, with linked cameras (tseg_view_write_html).
 */
#include "cli_int.h"
#include "tseg_source.h"
#include "tseg_view.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg view MESH SEG|LABELS [SEG|LABELS...] -o OUT.html [--title T]\n\n"
            "Write one HTML page that shows MESH (.off/.obj/.ply/.stl) coloured by each result,\n"
            "side by side with one shared camera (drag to orbit, wheel to zoom), flat, smooth or\n"
            "unlit shading, a boundaries toggle and a legend per result. A result is a .seg\n"
            "file (one segment id per face) or a labels file (labeled-PSB format: a label\n"
            "name line, then its 1-based faces); which one is told from the content. Labels\n"
            "keep one colour per name across the results. The page opens offline: three.js is\n"
            "inside it, nothing is fetched. At most %d results.\n\n"
            "options:\n"
            "  -o OUT.html   the page to write (required)\n"
            "  --title T     the page's title (default: the mesh file name)\n"
            "  -q            no summary line on stdout\n",
            TSEG_VIEW_MAX_RESULTS);
}

/* A labels file starts with a name line; a .seg file's first non-blank line is a number. */
static int looks_like_seg(const unsigned char *data, size_t size)
{
    size_t i = 0;
    while (i < size && (data[i] == ' ' || data[i] == '\t' || data[i] == '\r' || data[i] == '\n'))
        i++;
    if (i == size) return 1;
    while (i < size && data[i] >= '0' && data[i] <= '9')
        i++;
    return i == size || data[i] == '\n' || data[i] == '\r' || data[i] == ' ' || data[i] == '\t';
}

typedef struct loaded_result {
    int32_t *ids;
    tseg_labels labels;
} loaded_result;

static tseg_status load_result(const char *path, int32_t n_faces, loaded_result *res,
                               tseg_view_result *view, tseg_error *err)
{
    unsigned char *data = NULL;
    size_t size = 0;
    tseg_status rc = tseg_file_read(path, 0, &data, &size, err);
    if (rc != TSEG_OK) return rc;
    const char *title = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    if (looks_like_seg(data, size)) {
        int32_t n = 0;
        rc = tseg_seg_parse(path, (const char *)data, size, n_faces, &res->ids, &n, err);
        *view = (tseg_view_result){title, res->ids, NULL, 0};
    } else {
        rc = tseg_labels_parse(path, (const char *)data, size, NULL, n_faces, &res->labels, err);
        *view = (tseg_view_result){title, res->labels.face_label, res->labels.raw_names,
                                   res->labels.n_labels};
    }
    tseg_free(data);
    return rc;
}

int tseg_cli_view(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    const char *out_path = NULL, *title = NULL, *files[TSEG_VIEW_MAX_RESULTS + 1];
    int n_files = 0, quiet = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-o") || !strcmp(a, "--title")) {
            if (i + 1 >= argc) {
                cli_errorf("view: %s needs a value", a);
                usage(stderr);
                return TSEG_EXIT_USAGE;
            }
            *(!strcmp(a, "-o") ? &out_path : &title) = argv[++i];
        } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) {
            quiet = 1;
        } else if (a[0] == '-' && a[1]) {
            cli_errorf("view: unknown option '%s'", a);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else if (n_files == TSEG_VIEW_MAX_RESULTS + 1) {
            cli_errorf("view: at most %d results", TSEG_VIEW_MAX_RESULTS);
            return TSEG_EXIT_USAGE;
        } else {
            files[n_files++] = a;
        }
    }
    if (n_files < 2 || !out_path) {
        cli_errorf("view: %s", n_files < 1   ? "no MESH given"
                               : n_files < 2 ? "no SEG or LABELS file given"
                                             : "no -o OUT.html given");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    const char *mesh_path = files[0];
    int n_results = n_files - 1;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_mesh mesh = {0};
    loaded_result loaded[TSEG_VIEW_MAX_RESULTS];
    tseg_view_result views[TSEG_VIEW_MAX_RESULTS];
    memset(loaded, 0, sizeof loaded);
    int rc = TSEG_EXIT_FAIL;
    tseg_mesh_load_params params;
    tseg_mesh_load_params_init(&params);
    params.max_faces = 0;
    if (tseg_mesh_load_file(mesh_path, &params, &mesh, &err) != TSEG_OK) goto done;
    for (int r = 0; r < n_results; r++)
        if (load_result(files[r + 1], mesh.n_faces, &loaded[r], &views[r], &err) != TSEG_OK)
            goto done;
    if (!title) title = strrchr(mesh_path, '/') ? strrchr(mesh_path, '/') + 1 : mesh_path;
    if (tseg_view_write_html(out_path, title, &mesh, views, n_results, &err) != TSEG_OK) goto done;
    if (!quiet)
        printf("wrote %s (%d faces, %d result%s)\n", out_path, (int)mesh.n_faces, n_results,
               n_results == 1 ? "" : "s");
    rc = TSEG_EXIT_OK;
done:
    if (rc != TSEG_EXIT_OK)
        cli_errorf("view: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
    for (int r = 0; r < n_results; r++) {
        tseg_free(loaded[r].ids);
        tseg_labels_free(&loaded[r].labels);
    }
    tseg_mesh_free(&mesh);
    return rc;
}
