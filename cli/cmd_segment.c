/*
 * cmd_segment.c - `transeg segment DB MESH`: transfer a segmentation from the database onto a
 * mesh (method paper Sec. 3-4.2): retrieve the top 10 shapes, cut the mesh into patches and
 * randomized-cut candidates, score them by L1 sparse reconstruction over the retrieved
 * shapes' human segments and select a cover with the binary ILP. Writes a .seg file (one
 * segment id per face, in the mesh's face order), optionally a coloured PLY, and a summary
 * (or JSON) on stdout.
 */
#include "cli_int.h"
#include "transfer_cli.h"
#include "tseg_segment.h"

#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg segment DB MESH [options]\n\n"
            "Transfer a segmentation from the database DB onto MESH (.off/.obj/.ply/.stl).\n\n"
            "options:\n"
            "  -k N             exactly N segments (Eq. 5; default: automatic, Eq. 2 with N\n"
            "                   in [0.5, 1.5] x the retrieved shapes' segment count k~;\n"
            "                   --param auto_k=2 for N = k~, auto_k=0 for Eq. 2 unbounded)\n"
            "  -o OUT.seg       write the segmentation (one segment id per face)\n"
            "  --ply OUT.ply    write the mesh coloured by segment\n"
            "  --exclude NAME   leave the stored shape NAME and its stored twins (the same\n"
            "                   mesh) out of retrieval (leave-one-out)\n"
            "  --max-faces N    refuse meshes of more than N faces (default 1000000; 0 = no\n"
            "                   limit)\n"
            "  --alpha A        the per-segment reward of Eq. 2 (automatic k; default 1.5)\n"
            "  --seed S         random seed (default 1)\n"
            "  --json           results as JSON on stdout (with the per-face ids)\n"
            "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n");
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
    int urc = transfer_cli_parse_opts("segment", TRANSFER_CLI_MESH | TRANSFER_CLI_OUT, argc, argv,
                                      &state, &o, parse_extra, &x, usage);
    if (urc != 0) return urc;
    const char *mesh_path = o.mesh_path, *out_seg = o.out_path,
               *out_ply = o.ply_path;
    const char *const *param_args = o.params;
    int n_param_args = o.n_params, json_out = o.json;
    long k = x.k, seed = o.seed;
    double alpha = x.alpha;

    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_reporter rep = cli_reporter(&state);
    tseg_store *store = NULL;
    tseg_nn_index *index = NULL;
    tseg_mesh mesh = {0};
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    int32_t *input_segment = NULL;
    int64_t exclude_id = 0;
    int usage_error = 0;
    if (transfer_cli_open_inputs(&o, "segment", &rep, &store, &index, &mesh, &exclude_id,
                                 &usage_error, &err) != TSEG_OK) {
        if (!usage_error) goto fail;
        rc = TSEG_EXIT_USAGE;
        goto done;
    }
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, (uint64_t)seed);
    params.select.fixed_k = (int32_t)k;
    if (alpha >= 0) params.select.alpha = alpha;
    for (int p = 0; p < n_param_args; p++) transfer_cli_set_param(&params, param_args[p], NULL);
    if (tseg_transfer_init(&tx, &mesh, &params, &err) != TSEG_OK) goto fail;
    if (transfer_cli_run(&tx, store, index, exclude_id, 0, &rep, &err) != TSEG_OK) goto fail;
    cli_progress_done(&state);
    /* Outputs are per face of the file (polygons, faces without area: mesh/repair.c). */
    int32_t n_input = tseg_mesh_input_faces(&mesh);
    if (!(input_segment = tseg_mesh_input_values(&mesh, tx.face_segment, 1))) goto nomem;
    if (out_seg && transfer_cli_write_seg(out_seg, input_segment, n_input, &err) != TSEG_OK)
        goto fail;
    if (out_ply && transfer_cli_write_ply(&mesh, input_segment, out_ply, &err) != TSEG_OK)
        goto fail;
    double total = 0;
    for (int s = 0; s < TSEG_STAGE_COUNT; s++) total += tx.stage_seconds[s];
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "mesh", mesh_path);
        transfer_cli_json_transfer(&json, &tx);
        cli_json_begin_array(&json, "face_segment");
        for (int32_t f = 0; f < n_input; f++) cli_json_int(&json, NULL, input_segment[f]);
        cli_json_end_array(&json);
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        printf("%s: %d segments (%d faces) in %.2f s\n", mesh_path, (int)tx.n_segments,
               (int)mesh.n_faces, total);
        printf("  retrieved:");
        for (int32_t r = 0; r < tx.n_retrieved; r++) printf(" %s", tx.retrieval.shapes[r].name);
        printf("\n  %d patches, %d candidates, %d kept after L2 pruning, %d database segments\n",
               (int)tx.patches.n_patches, (int)tx.candidates.n_segments, (int)tx.n_kept,
               (int)tx.segments.n);
        printf("  seconds:");
        for (int s = 0; s < TSEG_STAGE_LABEL; s++)
            printf(" %s %.2f", tseg_transfer_stage_name((tseg_transfer_stage)s),
                   tx.stage_seconds[s]);
        printf("\n");
        if (out_seg) printf("  wrote %s\n", out_seg);
        if (out_ply) printf("  wrote %s\n", out_ply);
    }
    rc = TSEG_EXIT_OK;
    goto done;
nomem:
    tseg_error_set(&err, TSEG_NOMEM, "out of memory");
fail:
    cli_progress_done(&state);
    cli_errorf("segment: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_free(input_segment);
    tseg_transfer_free(&tx);
    tseg_nn_index_destroy(index);
    tseg_store_close(store);
    tseg_mesh_free(&mesh);
    return rc;
}
