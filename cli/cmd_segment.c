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
            "  --exclude NAME   leave the stored shape NAME out of retrieval (leave-one-out)\n"
            "  --alpha A        the per-segment reward of Eq. 2 (automatic k; default 1.5)\n"
            "  --seed S         random seed (default 1)\n"
            "  --json           results as JSON on stdout (with the per-face ids)\n"
            "  --param KEY=VAL  set a transfer parameter (repeatable); keys:\n");
    transfer_cli_param_help(out);
    fprintf(out, "  -v, -q           more / less logging on stderr\n");
}

int tseg_cli_segment(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    const char *param_args[32];
    int n_param_args = 0;
    const char *db_path = NULL, *mesh_path = NULL, *out_seg = NULL, *out_ply = NULL,
               *exclude = NULL;
    long k = 0, seed = 1;
    double alpha = -1;
    int json_out = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--json")) {
            json_out = 1;
        } else if (!strcmp(a, "-v")) {
            state.verbose++;
        } else if (!strcmp(a, "-q")) {
            state.quiet = 1;
        } else if (!strcmp(a, "-k") || !strcmp(a, "-o") || !strcmp(a, "--ply") ||
                   !strcmp(a, "--seed") || !strcmp(a, "--exclude") || !strcmp(a, "--alpha")) {
            if (i + 1 >= argc) {
                cli_errorf("segment: %s needs a value", a);
                return TSEG_EXIT_USAGE;
            }
            const char *v = argv[++i];
            if (!strcmp(a, "-o")) {
                out_seg = v;
            } else if (!strcmp(a, "--ply")) {
                out_ply = v;
            } else if (!strcmp(a, "--exclude")) {
                exclude = v;
            } else if (!strcmp(a, "-k")) {
                if (cli_parse_long(v, &k) != 0 || k < 1 || k > 100000) {
                    cli_errorf("segment: -k needs a positive integer, not '%s'", v);
                    return TSEG_EXIT_USAGE;
                }
            } else if (!strcmp(a, "--alpha")) {
                if (cli_parse_double(v, &alpha) != 0 || alpha < 0) {
                    cli_errorf("segment: --alpha needs a number >= 0, not '%s'", v);
                    return TSEG_EXIT_USAGE;
                }
            } else if (cli_parse_long(v, &seed) != 0 || seed < 0) {
                cli_errorf("segment: --seed needs a non-negative integer, not '%s'", v);
                return TSEG_EXIT_USAGE;
            }
        } else if (!strcmp(a, "--param")) {
            if (i + 1 >= argc || n_param_args >= 32) {
                cli_errorf("segment: --param needs KEY=VALUE (at most 32)");
                return TSEG_EXIT_USAGE;
            }
            param_args[n_param_args++] = argv[++i];
        } else if (a[0] == '-' && a[1]) {
            cli_errorf("segment: unknown option '%s'", a);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else if (!db_path) {
            db_path = a;
        } else if (!mesh_path) {
            mesh_path = a;
        } else {
            cli_errorf("segment: unexpected argument '%s'", a);
            return TSEG_EXIT_USAGE;
        }
    }
    if (!db_path || !mesh_path) {
        cli_errorf("segment: need a database and a mesh");
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }

    if (transfer_cli_check_params("segment", param_args, n_param_args) != 0)
        return TSEG_EXIT_USAGE;
    int rc = TSEG_EXIT_FAIL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_reporter rep = cli_reporter(&state);
    tseg_store *store = NULL;
    tseg_nn_index *index = NULL;
    tseg_mesh mesh = {0};
    tseg_transfer tx;
    memset(&tx, 0, sizeof tx);
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.reporter = &rep;
    if (tseg_store_open(db_path, 0, &store, &err) != TSEG_OK ||
        tseg_mesh_load_file(mesh_path, &lp, &mesh, &err) != TSEG_OK)
        goto fail;
    int64_t exclude_id = 0;
    if (exclude) {
        tseg_status st = tseg_store_find_shape_by_name(store, exclude, &exclude_id, &err);
        if (st == TSEG_NOTFOUND) {
            cli_errorf("segment: --exclude: %s", err.msg);
            rc = TSEG_EXIT_USAGE;
            goto done;
        }
        if (st != TSEG_OK) goto fail;
    }
    if (tseg_nn_index_open(store, &rep, &index, &err) != TSEG_OK) goto fail;
    tseg_transfer_params params;
    tseg_transfer_params_init(&params, (uint64_t)seed);
    params.select.fixed_k = (int32_t)k;
    if (alpha >= 0) params.select.alpha = alpha;
    for (int p = 0; p < n_param_args; p++) transfer_cli_set_param(&params, param_args[p], NULL);
    if (tseg_transfer_init(&tx, &mesh, &params, &err) != TSEG_OK) goto fail;
    if (tseg_transfer_run(&tx, store, index, exclude_id, 0, &rep, &err) != TSEG_OK) goto fail;
    cli_progress_done(&state);
    if (out_seg && transfer_cli_write_seg(out_seg, tx.face_segment, mesh.n_faces, &err) != TSEG_OK)
        goto fail;
    if (out_ply && transfer_cli_write_ply(&mesh, tx.face_segment, out_ply, &err) != TSEG_OK)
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
        for (int32_t f = 0; f < mesh.n_faces; f++) cli_json_int(&json, NULL, tx.face_segment[f]);
        cli_json_end_array(&json);
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        printf("%s: %d segments (%d faces) in %.2f s\n", mesh_path, (int)tx.n_segments,
               (int)mesh.n_faces, total);
        printf("  retrieved:");
        for (int32_t r = 0; r < tx.n_retrieved; r++) printf(" %s", tx.retrieved_names[r]);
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
fail:
    cli_progress_done(&state);
    cli_errorf("segment: %s", err.msg[0] ? err.msg : tseg_status_str(err.status));
done:
    tseg_transfer_free(&tx);
    tseg_nn_index_destroy(index);
    tseg_store_close(store);
    tseg_mesh_free(&mesh);
    return rc;
}
