/*
 * cmd_label.c - `transeg label DB MESH`: transfer semantic labels onto a mesh (method paper
 * Sec. 4.3). With --seg the given segmentation is labeled; otherwise a segmentation is
 * transferred first (as `transeg segment` does, but reconstructing from the labeled database
 * segments). Each segment takes a label from its two largest L1 reconstruction weights,
 * made consistent with the label adjacency seen in the database by the labeling ILP.
 * Writes the labeled-PSB format (a label line, then its 1-based faces), optionally a PLY
 * coloured by label, and JSON with the per-face labels.
 */
#include "cli_int.h"
#include "transfer_cli.h"
#include "tseg_segment.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg label DB MESH [options]\n\n"
            "Transfer semantic labels from the database DB onto MESH.\n\n"
            "options:\n"
            "  --seg IN.seg     label this segmentation (default: transfer one first)\n"
            "  -o OUT.txt       write the labels (labeled-PSB format: name line, faces line)\n"
            "  --ply OUT.ply    write the mesh coloured by label\n"
            "  --exclude NAME   leave the stored shape NAME and its stored twins (the same\n"
            "                   mesh) out of retrieval (leave-one-out)\n"
            "  --max-faces N    refuse meshes of more than N faces (default 1000000; 0 = no\n"
            "                   limit)\n"
            "  --seed S         random seed (default 1)\n"
            "  --json           results as JSON on stdout (with the per-face labels)\n"
            "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n");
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
    transfer_cli_opts o;
    const char *in_seg = NULL;
    int urc = transfer_cli_parse_opts("label", TRANSFER_CLI_MESH | TRANSFER_CLI_OUT, argc, argv,
                                      &state, &o, parse_seg, &in_seg, usage);
    if (urc != 0) return urc;
    const char *mesh_path = o.mesh_path, *out_labels = o.out_path,
               *out_ply = o.ply_path;
    const char *const *param_args = o.params;
    int n_param_args = o.n_params, json_out = o.json;
    long seed = o.seed;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_reporter rep = cli_reporter(&state);
    tseg_store *store = NULL;
    tseg_nn_index *index = NULL;
    tseg_mesh mesh = {0};
    int32_t *given = NULL, n_given = 0;
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    int32_t *input_segment = NULL, *input_label = NULL;
    int64_t exclude_id = 0;
    int usage_error = 0;
    if (transfer_cli_open_inputs(&o, "label", &rep, &store, &index, &mesh, &exclude_id,
                                 &usage_error, &err) != TSEG_OK) {
        if (!usage_error) goto fail;
        rc = TSEG_EXIT_USAGE;
        goto done;
    }
    /* Segmentations in and labels out are per face of the file (mesh/repair.c). */
    int32_t n_input = tseg_mesh_input_faces(&mesh);
    if (in_seg && transfer_cli_read_seg(in_seg, n_input, &given, &n_given, &err) != TSEG_OK)
        goto fail;
    if (given && mesh.origin) {
        int32_t *per_triangle = tseg_malloc_array((size_t)mesh.n_faces, sizeof *per_triangle);
        if (!per_triangle) goto nomem;
        tseg_mesh_from_input(&mesh, given, per_triangle);
        tseg_free(given);
        given = per_triangle;
    }
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, (uint64_t)seed);
    tseg_transfer_params_for_labeling(&params);
    for (int p = 0; p < n_param_args; p++) transfer_cli_set_param(&params, param_args[p], NULL);
    if (tseg_transfer_init(&tx, &mesh, &params, &err) != TSEG_OK) goto fail;
    if (given) {
        if (tseg_transfer_prepare(&tx, &rep, &err) != TSEG_OK ||
            transfer_cli_retrieve(&tx, store, index, exclude_id, &rep, &err) != TSEG_OK ||
            tseg_transfer_set_segmentation(&tx, given, n_given, &rep, &err) != TSEG_OK ||
            tseg_transfer_label(&tx, &rep, &err) != TSEG_OK)
            goto fail;
    } else if (transfer_cli_run(&tx, store, index, exclude_id, 1, &rep, &err) != TSEG_OK) {
        goto fail;
    }
    cli_progress_done(&state);
    input_segment = tseg_mesh_input_values(&mesh, tx.face_segment, 0); /* ids of tx */
    input_label = tseg_mesh_input_values(&mesh, tx.face_label, 0);
    if (!input_segment || !input_label) goto nomem;
    if (out_labels && transfer_cli_write_labels(out_labels, input_label, n_input,
                                                tx.label_names, tx.n_labels, &err) != TSEG_OK)
        goto fail;
    if (out_ply && transfer_cli_write_ply(&mesh, input_label, out_ply, &err) != TSEG_OK)
        goto fail;
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "mesh", mesh_path);
        if (in_seg) cli_json_string(&json, "segmentation", in_seg);
        transfer_cli_json_transfer(&json, &tx);
        cli_json_number(&json, "label_energy", tx.label_energy);
        cli_json_number(&json, "label_ilp_seconds", tx.label_ilp_seconds);
        cli_json_begin_array(&json, "labels");
        for (int32_t l = 0; l < tx.n_labels; l++) cli_json_string(&json, NULL, tx.label_names[l]);
        cli_json_end_array(&json);
        cli_json_begin_array(&json, "segment_labels");
        for (int32_t s = 0; s < tx.n_segments; s++)
            cli_json_string(&json, NULL, tx.label_names[tx.segment_label[s]]);
        cli_json_end_array(&json);
        cli_json_begin_array(&json, "face_segment");
        for (int32_t f = 0; f < n_input; f++) cli_json_int(&json, NULL, input_segment[f]);
        cli_json_end_array(&json);
        cli_json_begin_array(&json, "face_labels");
        for (int32_t f = 0; f < n_input; f++)
            cli_json_string(&json, NULL, tx.label_names[input_label[f]]);
        cli_json_end_array(&json);
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        printf("%s: %d segments labeled (labeling ILP %.3f s)\n", mesh_path,
               (int)tx.n_segments, tx.label_ilp_seconds);
        for (int32_t s = 0; s < tx.n_segments; s++) {
            int32_t faces = 0;
            for (int32_t f = 0; f < mesh.n_faces; f++) faces += tx.face_segment[f] == s;
            printf("  segment %d (%d faces): %s\n", (int)s, (int)faces,
                   tx.label_names[tx.segment_label[s]]);
        }
        if (out_labels) printf("  wrote %s\n", out_labels);
        if (out_ply) printf("  wrote %s\n", out_ply);
    }
    rc = TSEG_EXIT_OK;
    goto done;
nomem:
    tseg_error_set(&err, TSEG_NOMEM, "out of memory");
fail:
    cli_progress_done(&state);
    cli_errorf("label: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_free(input_segment);
    tseg_free(input_label);
    tseg_transfer_free(&tx);
    tseg_nn_index_destroy(index);
    tseg_store_close(store);
    tseg_mesh_free(&mesh);
    tseg_free(given);
    return rc;
}
