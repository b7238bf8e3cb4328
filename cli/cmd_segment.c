/*
 * cmd_segment.c - `transeg segment DB MESH`: transfer a segmentation from the database onto a
 * mesh (method paper Sec. 3-4.2): retrieve the top 10 shapes, cut the mesh into patches and
 * randomized-cut candidates, score them by L1 sparse reconstruction over the retrieved
 * shapes' human segments and select a cover with the binary ILP. Writes a .seg file (one
 * segment id per face, in the mesh's face order), optionally a coloured PLY, and a summary
 * (or JSON) on stdout; for many meshes at once (batch.h) into an output folder.
 */
#include "batch.h"
#include "cli_int.h"
#include "transfer_cli.h"
#include "tseg_segment.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg segment DB MESH [options]\n"
            "       transeg segment DB MESH... --out-dir DIR [-j N] [options]\n\n"
            "Transfer a segmentation from the database DB onto MESH (.off/.obj/.ply/.stl).\n"
            "Each MESH may also be a folder (its mesh files, sorted; -r: and its sub-folders')\n"
            "or @LIST (a text file of paths, one per line, # comments).\n\n"
            "options:\n"
            "  -k N             exactly N segments (Eq. 5; default: automatic, Eq. 2 with N\n"
            "                   in [0.5, 1.5] x the retrieved shapes' segment count k~;\n"
            "                   --param auto_k=2 for N = k~, auto_k=0 for Eq. 2 unbounded)\n"
            "  -o OUT.seg       write the segmentation (one segment id per face); '-' or no -o:\n"
            "                   to stdout (the summary then goes to stderr)\n"
            "  --out-dir DIR    write DIR/<name>.seg for every mesh (DIR is created; two meshes\n"
            "                   of the same <name> are refused)\n"
            "  -j, --jobs N     meshes in parallel on N threads (default 1; same results)\n"
            "  -r, --recursive  folders: also their sub-folders\n"
            "  --ply OUT.ply    write the mesh coloured by segment; with --out-dir a switch:\n"
            "                   DIR/<name>.ply (its legend: OUT.ply.json)\n");
    transfer_cli_usage_mesh_options(out);
    fprintf(out,
            "  --alpha A        the per-segment reward of Eq. 2 (automatic k; default 1.5)\n"
            "  --seed S         random seed (default 1)\n"
            "  --json           results as JSON on stdout (with the per-face ids); several\n"
            "                   meshes: an array, one entry per mesh\n"
            "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n\n"
                 "Outputs are checked before any work and written whole (temporary file, then\n"
                 "renamed). Several meshes: a line per mesh on stderr; a mesh that fails is\n"
                 "reported and the rest go on. Exit 0 all done, 3 some failed, 1 none done, 2\n"
                 "usage.\n");
}

/* segment's own options: -k N, --alpha A. */
typedef struct segment_extra {
    long k;       /* 0: automatic */
    double alpha; /* < 0: the default */
} segment_extra;

static int parse_extra(void *user, int argc, char **argv, int *i)
{
    segment_extra *x = user;
    const char *a = argv[*i];
    if (strcmp(a, "-k") && strcmp(a, "--alpha")) return 0;
    if (*i + 1 >= argc) {
        cli_errorf("segment: %s needs a value", a);
        return -1;
    }
    const char *v = argv[++*i];
    if (!strcmp(a, "-k")) {
        if (cli_parse_long(v, &x->k) != 0 || x->k < 1 || x->k > 100000) {
            cli_errorf("segment: -k needs a positive integer, not '%s'", v);
            return -1;
        }
    } else if (cli_parse_double(v, &x->alpha) != 0 || x->alpha < 0) {
        cli_errorf("segment: --alpha needs a number >= 0, not '%s'", v);
        return -1;
    }
    return 1;
}

/* What every mesh of a run shares. */
typedef struct segment_run {
    const transfer_cli_opts *opts;
    const segment_extra *extra;
    int64_t exclude_id; /* --exclude, resolved once the database is open */
} segment_run;

static void print_summary(FILE *out, const batch_mesh *m, const tseg_transfer *tx)
{
    double total = 0;
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) total += tx->stage_seconds[s];
    fprintf(out, "%s: %d segments (%d faces) in %.2f s\n", m->path, (int)tx->n_segments,
            (int)tx->mesh->n_faces, total);
    fprintf(out, "  retrieved:");
    for (int32_t r = 0; r < tx->n_retrieved; r++) fprintf(out, " %s", tx->retrieval.shapes[r].name);
    fprintf(out, "\n  %d patches, %d candidates, %d kept after L2 pruning, %d database segments\n",
            (int)tx->patches.n_patches, (int)tx->candidates.n_segments, (int)tx->n_kept,
            (int)tx->segments.n);
    fprintf(out, "  seconds:");
    for (int s = 0; s < TSEG_STAGE_LABEL; s++)
        fprintf(out, " %s %.2f", tseg_transfer_stage_name((tseg_transfer_stage)s),
                tx->stage_seconds[s]);
    fprintf(out, "\n");
    if (m->out && strcmp(m->out, "-")) fprintf(out, "  wrote %s\n", m->out);
    if (m->ply) fprintf(out, "  wrote %s\n", m->ply);
}

static void print_json(FILE *out, const batch_mesh *m, const tseg_transfer *tx,
                       const int32_t *input_segment, int32_t n_input)
{
    cli_json json;
    cli_json_init(&json, out);
    cli_json_begin_object(&json, NULL);
    cli_json_string(&json, "mesh", m->path);
    if (m->out) cli_json_string(&json, "output", m->out);
    if (m->ply) cli_json_string(&json, "ply", m->ply);
    transfer_cli_json_transfer(&json, tx);
    cli_json_begin_array(&json, "face_segment");
    for (int32_t f = 0; f < n_input; f++) cli_json_int(&json, NULL, input_segment[f]);
    cli_json_end_array(&json);
    cli_json_end_object(&json);
    cli_json_finish(&json);
}

/* One mesh: load, transfer, write its files, print its result (batch_fn). */
static tseg_status segment_one(void *user, batch_item *item, tseg_error *err)
{
    const segment_run *run = user;
    const transfer_cli_opts *o = run->opts;
    const batch_mesh *m = item->mesh;
    transfer_cli_mesh tm;
    tseg_status st = transfer_cli_mesh_begin(o, item->worker, m->path, item->rep, 0,
                                             (int32_t)run->extra->k, run->extra->alpha, &tm, err);
    if (st == TSEG_OK)
        st = transfer_cli_worker_run(&tm.tx, item->worker, run->exclude_id, 0, item->rep, err);
    /* Outputs are per face of the file (polygons, faces without area: mesh/repair.c). */
    int32_t n_input = tseg_mesh_input_faces(&tm.mesh), *input_segment = NULL;
    if (st == TSEG_OK && !(input_segment = tseg_mesh_input_values(&tm.mesh, tm.tx.face_segment, 1)))
        st = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", m->path);
    if (st == TSEG_OK && m->out) {
        if (!strcmp(m->out, "-"))
            transfer_cli_print_seg(item->out, input_segment, n_input);
        else
            st = transfer_cli_write_seg(m->out, input_segment, n_input, err);
    }
    if (st == TSEG_OK)
        st = transfer_cli_mesh_write_views(&tm, input_segment, NULL, 0, 0, m->path, m->ply,
                                           o->html_path, err);
    if (st == TSEG_OK) {
        if (o->json)
            print_json(item->out, m, &tm.tx, input_segment, n_input);
        else if (item->info)
            print_summary(item->info, m, &tm.tx);
        int wrote = m->out && strcmp(m->out, "-");
        snprintf(item->note, sizeof item->note, "%d segments, %d faces%s%s",
                 (int)tm.tx.n_segments, (int)tm.mesh.n_faces, wrote ? " -> " : "",
                 wrote ? m->out : "");
    }
    tseg_free(input_segment);
    transfer_cli_mesh_free(&tm);
    return st;
}

int tseg_cli_segment(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    transfer_cli_opts o;
    segment_extra x = {0, -1};
    batch_plan plan = {0};
    int rc = transfer_cli_parse_opts("segment", TRANSFER_CLI_BATCH | TRANSFER_CLI_OUT, argc, argv,
                                     &state, &o, parse_extra, &x, usage);
    if (rc == 0) rc = batch_plan_transfer_inputs("segment", &o, &plan);
    if (rc == 0 && plan.is_batch && !o.out_dir && !o.out_path && !o.json) {
        cli_errorf("segment: %d meshes: say where the segmentations go: --out-dir DIR (or "
                   "--json)",
                   (int)plan.n);
        rc = TSEG_EXIT_USAGE;
    }
    batch_outputs outputs = {o.out_dir, ".seg", o.out_path, o.ply_path, !o.json};
    if (rc == 0) rc = batch_plan_outputs("segment", &plan, &outputs);
    if (rc == 0) {
        segment_run run = {&o, &x, 0};
        batch_run_opts ro = {"segment", (int)o.jobs, o.json, "mesh"};
        rc = batch_run_transfer(&o, &plan, &ro, &state, segment_one, &run, &run.exclude_id);
    }
    batch_plan_free(&plan);
    transfer_cli_opts_free(&o);
    return rc;
}
