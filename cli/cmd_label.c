/*
 * cmd_label.c - `transeg label DB MESH`: transfer semantic labels onto a mesh (method paper
 * Sec. 4.3). With --seg the given segmentation is labeled; otherwise a segmentation is
 * transferred first (as `transeg segment` does, but reconstructing from the labeled database
 * segments). Each segment takes a label from its two largest L1 reconstruction weights,
 * made consistent with the label adjacency seen in the database by the labeling ILP.
 * Writes the labeled-PSB format (a label line, then its 1-based faces), optionally a PLY
 * coloured by label, and JSON with the per-face labels; for many meshes at once (batch.h)
 * into an output folder.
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
            "usage: transeg label DB MESH [options]\n"
            "       transeg label DB MESH... [--out-dir DIR] [-j N] [options]\n\n"
            "Transfer semantic labels from the database DB onto MESH. Each MESH may also be a\n"
            "folder (its mesh files, sorted; -r: and its sub-folders') or @LIST (a text file\n"
            "of paths, one per line, # comments).\n\n"
            "options:\n"
            "  --seg IN.seg     label this segmentation (one mesh; default: transfer one first)\n"
            "  -o OUT.txt       write the labels (labeled-PSB format: name line, faces line);\n"
            "                   '-': to stdout (the summary then goes to stderr)\n"
            "  --out-dir DIR    write DIR/<name>_labels.txt for every mesh (DIR is created; two\n"
            "                   meshes of the same <name> are refused)\n"
            "  -j, --jobs N     meshes in parallel on N threads (default 1; same results)\n"
            "  -r, --recursive  folders: also their sub-folders\n"
            "  --ply OUT.ply    write the mesh coloured by label; with --out-dir a switch:\n"
            "                   DIR/<name>.ply (its legend: OUT.ply.json)\n");
    transfer_cli_usage_mesh_options(out);
    fprintf(out,
            "  --seed S         random seed (default 1)\n"
            "  --json           results as JSON on stdout (with the per-face labels); several\n"
            "                   meshes: an array, one entry per mesh\n"
            "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n\n"
                 "Without -o or --out-dir the labels are shown in the summary only. Outputs are\n"
                 "checked before any work and written whole (temporary file, then renamed).\n"
                 "Several meshes: a line per mesh on stderr; a mesh that fails is reported and\n"
                 "the rest go on. Exit 0 all done, 3 some failed, 1 none done, 2 usage.\n");
}

/* What every mesh of a run shares. */
typedef struct label_run {
    const transfer_cli_opts *opts;
    const char *in_seg; /* --seg (one mesh) or NULL */
    int64_t exclude_id; /* --exclude, resolved once the database is open */
} label_run;

static void print_summary(FILE *out, const batch_mesh *m, const tseg_transfer *tx)
{
    fprintf(out, "%s: %d segments labeled (labeling ILP %.3f s)\n", m->path, (int)tx->n_segments,
            tx->label_ilp_seconds);
    for (int32_t s = 0; s < tx->n_segments; s++) {
        int32_t faces = 0;
        for (int32_t f = 0; f < tx->mesh->n_faces; f++) faces += tx->face_segment[f] == s;
        fprintf(out, "  segment %d (%d faces): %s\n", (int)s, (int)faces,
                tx->label_names[tx->segment_label[s]]);
    }
    if (m->out && strcmp(m->out, "-")) fprintf(out, "  wrote %s\n", m->out);
    if (m->ply) fprintf(out, "  wrote %s\n", m->ply);
}

static void print_json(FILE *out, const batch_mesh *m, const char *in_seg,
                       const tseg_transfer *tx, const int32_t *input_segment,
                       const int32_t *input_label, int32_t n_faces)
{
    cli_json json;
    cli_json_init(&json, out);
    cli_json_begin_object(&json, NULL);
    cli_json_string(&json, "mesh", m->path);
    if (in_seg) cli_json_string(&json, "segmentation", in_seg);
    if (m->out) cli_json_string(&json, "output", m->out);
    if (m->ply) cli_json_string(&json, "ply", m->ply);
    transfer_cli_json_transfer(&json, tx);
    cli_json_number(&json, "label_energy", tx->label_energy);
    cli_json_number(&json, "label_ilp_seconds", tx->label_ilp_seconds);
    cli_json_begin_array(&json, "labels");
    for (int32_t l = 0; l < tx->n_labels; l++) cli_json_string(&json, NULL, tx->label_names[l]);
    cli_json_end_array(&json);
    cli_json_begin_array(&json, "segment_labels");
    for (int32_t s = 0; s < tx->n_segments; s++)
        cli_json_string(&json, NULL, tx->label_names[tx->segment_label[s]]);
    cli_json_end_array(&json);
    cli_json_begin_array(&json, "face_segment");
    for (int32_t f = 0; f < n_faces; f++) cli_json_int(&json, NULL, input_segment[f]);
    cli_json_end_array(&json);
    cli_json_begin_array(&json, "face_labels");
    for (int32_t f = 0; f < n_faces; f++)
        cli_json_string(&json, NULL, tx->label_names[input_label[f]]);
    cli_json_end_array(&json);
    cli_json_end_object(&json);
    cli_json_finish(&json);
}

/* The transfer of one mesh: label the given segmentation, or transfer one and label it. */
static tseg_status label_transfer(const label_run *run, batch_item *item, tseg_transfer *tx,
                                  tseg_error *err)
{
    if (!run->in_seg)
        return transfer_cli_worker_run(tx, item->worker, run->exclude_id, 1, item->rep, err);
    int32_t *given = NULL, n_given = 0;
    /* One line per face of the file, onto the repaired mesh's triangles (mesh/repair.c). */
    tseg_status st = transfer_cli_read_seg(run->in_seg, tseg_mesh_input_faces(tx->mesh), &given,
                                           &n_given, err);
    if (st == TSEG_OK && tx->mesh->origin) {
        int32_t *per_triangle = tseg_malloc_array((size_t)tx->mesh->n_faces, sizeof *per_triangle);
        if (per_triangle) tseg_mesh_from_input(tx->mesh, given, per_triangle);
        tseg_free(given);
        given = per_triangle;
        if (!given) st = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", run->in_seg);
    }
    if (st == TSEG_OK) st = tseg_transfer_prepare(tx, item->rep, err);
    if (st == TSEG_OK)
        st = transfer_cli_worker_retrieve(tx, item->worker, run->exclude_id, item->rep, err);
    if (st == TSEG_OK) st = tseg_transfer_set_segmentation(tx, given, n_given, item->rep, err);
    if (st == TSEG_OK) st = tseg_transfer_label(tx, item->rep, err);
    tseg_free(given);
    return st;
}

/* One mesh: load, transfer, write its files, print its result (batch_fn). */
static tseg_status label_one(void *user, batch_item *item, tseg_error *err)
{
    const label_run *run = user;
    const batch_mesh *m = item->mesh;
    transfer_cli_mesh tm;
    tseg_status st = transfer_cli_mesh_begin(run->opts, item->worker, m->path, item->rep, 1, 0, -1,
                                             &tm, err);
    if (st == TSEG_OK) st = label_transfer(run, item, &tm.tx, err);
    /* Outputs are per face of the file (segment ids those of tx, for segment_labels). */
    const tseg_transfer *tx = &tm.tx;
    int32_t n_input = tseg_mesh_input_faces(&tm.mesh), *input_segment = NULL, *input_label = NULL;
    if (st == TSEG_OK) {
        input_segment = tseg_mesh_input_values(&tm.mesh, tx->face_segment, 0);
        input_label = tseg_mesh_input_values(&tm.mesh, tx->face_label, 0);
        if (!input_segment || !input_label)
            st = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", m->path);
    }
    if (st == TSEG_OK && m->out) {
        if (!strcmp(m->out, "-"))
            transfer_cli_print_labels(item->out, input_label, n_input, tx->label_names,
                                      tx->n_labels);
        else
            st = transfer_cli_write_labels(m->out, input_label, n_input, tx->label_names,
                                           tx->n_labels, err);
    }
    if (st == TSEG_OK)
        st = transfer_cli_mesh_write_views(&tm, input_label, tx->label_names, tx->n_labels, 1,
                                           m->path, m->ply, run->opts->html_path, err);
    if (st == TSEG_OK) {
        if (run->opts->json)
            print_json(item->out, m, run->in_seg, tx, input_segment, input_label, n_input);
        else if (item->info)
            print_summary(item->info, m, tx);
        const char *wrote = m->out && strcmp(m->out, "-") ? m->out : NULL;
        snprintf(item->note, sizeof item->note, "%d segments labeled%s%s", (int)tx->n_segments,
                 wrote ? " -> " : "", wrote ? wrote : "");
    }
    tseg_free(input_segment);
    tseg_free(input_label);
    transfer_cli_mesh_free(&tm);
    return st;
}

/* label's own option: --seg IN.seg. */
static int parse_seg(void *user, int argc, char **argv, int *i)
{
    if (strcmp(argv[*i], "--seg")) return 0;
    if (*i + 1 >= argc) {
        cli_errorf("label: --seg needs a value");
        return -1;
    }
    *(const char **)user = argv[++*i];
    return 1;
}

int tseg_cli_label(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    const char *in_seg = NULL;
    transfer_cli_opts o;
    batch_plan plan = {0};
    int rc = transfer_cli_parse_opts("label", TRANSFER_CLI_BATCH | TRANSFER_CLI_OUT, argc, argv,
                                     &state, &o, parse_seg, &in_seg, usage);
    if (rc == 0) rc = batch_plan_transfer_inputs("label", &o, &plan);
    if (rc == 0 && in_seg && plan.n != 1) {
        cli_errorf("label: --seg IN.seg is the segmentation of one mesh (here %d)", (int)plan.n);
        rc = TSEG_EXIT_USAGE;
    }
    batch_outputs outputs = {o.out_dir, "_labels.txt", o.out_path, o.ply_path, 0};
    if (rc == 0) rc = batch_plan_outputs("label", &plan, &outputs);
    if (rc == 0) {
        label_run run = {&o, in_seg, 0};
        batch_run_opts ro = {"label", (int)o.jobs, o.json, "mesh"};
        rc = batch_run_transfer(&o, &plan, &ro, &state, label_one, &run, &run.exclude_id);
    }
    batch_plan_free(&plan);
    transfer_cli_opts_free(&o);
    return rc;
}
