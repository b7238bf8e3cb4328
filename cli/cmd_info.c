/*
 * cmd_info.c - `transeg info DB`: what a database holds: shapes, segmentations and segments
 * per collection and category, and the label vocabulary with its use.
 */
#include "cli_int.h"
#include "tseg_index.h"

#include <string.h>

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg info DB [--json]\n\n"
                 "Counts per collection and category (shapes, human and labels segmentations,\n"
                 "segments) and the label vocabulary.\n");
}

int tseg_cli_info(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    cli_state state;
    cli_state_init(&state);
    const char *db_path = NULL;
    int json_out = 0;
    int urc = cli_parse_db_args("info", argc, argv, &state, &db_path, &json_out, usage);
    if (urc != 0) return urc;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_store *store = NULL;
    tseg_store_summary sum;
    if (tseg_store_open(db_path, TSEG_STORE_READONLY, &store, &err) != TSEG_OK ||
        tseg_store_summarize(store, &sum, &err) != TSEG_OK) {
        cli_errorf("info: %s", err.msg);
        tseg_store_close(store);
        return TSEG_EXIT_FAIL;
    }
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_object(&json, NULL);
        cli_json_string(&json, "database", db_path);
        cli_json_int(&json, "schema_version", sum.schema_version);
        cli_json_int(&json, "shapes", sum.n_shapes);
        cli_json_int(&json, "segmentations", sum.n_segmentations);
        cli_json_int(&json, "segments", sum.n_segments);
        cli_json_int(&json, "human_segmentations", sum.n_human);
        cli_json_int(&json, "boundary_stats", sum.n_boundary_stats);
        cli_json_begin_array(&json, "categories");
        for (int32_t i = 0; i < sum.n_categories; i++) {
            const tseg_category_count *c = &sum.categories[i];
            cli_json_begin_object(&json, NULL);
            cli_json_string(&json, "collection", c->collection);
            cli_json_string(&json, "category", c->category);
            cli_json_int(&json, "shapes", c->n_shapes);
            cli_json_int(&json, "human_segmentations", c->n_human);
            cli_json_int(&json, "label_segmentations", c->n_labeled);
            cli_json_int(&json, "segments", c->n_segments);
            cli_json_end_object(&json);
        }
        cli_json_end_array(&json);
        cli_json_begin_array(&json, "labels");
        for (int32_t i = 0; i < sum.n_labels; i++) {
            cli_json_begin_object(&json, NULL);
            cli_json_int(&json, "id", i);
            cli_json_string(&json, "name", sum.labels[i].name);
            cli_json_int(&json, "segments", sum.labels[i].n_segments);
            cli_json_int(&json, "shapes", sum.labels[i].n_shapes);
            cli_json_end_object(&json);
        }
        cli_json_end_array(&json);
        cli_json_end_object(&json);
        cli_json_finish(&json);
    } else {
        printf("%s: schema %d, %lld shapes, %lld segmentations, %lld segments, %d labels\n\n",
               db_path, sum.schema_version, (long long)sum.n_shapes, (long long)sum.n_segmentations,
               (long long)sum.n_segments, sum.n_labels);
        if (sum.n_boundary_stats < sum.n_human)
            printf("%lld of %lld human segmentations have boundary statistics (the transfer's "
                   "boundary prior): run 'transeg ingest' on their sources again to add the "
                   "rest\n\n",
                   (long long)sum.n_boundary_stats, (long long)sum.n_human);
        printf("%-16s %-14s %7s %7s %7s %9s\n", "collection", "category", "shapes", "human",
               "labels", "segments");
        for (int32_t i = 0; i < sum.n_categories; i++) {
            const tseg_category_count *c = &sum.categories[i];
            printf("%-16s %-14s %7lld %7lld %7lld %9lld\n", c->collection,
                   c->category[0] ? c->category : "-", (long long)c->n_shapes,
                   (long long)c->n_human, (long long)c->n_labeled, (long long)c->n_segments);
        }
        if (sum.n_labels > 0) {
            printf("\n%-4s %-20s %9s %7s\n", "id", "label", "segments", "shapes");
            for (int32_t i = 0; i < sum.n_labels; i++)
                printf("%-4d %-20s %9lld %7lld\n", i, sum.labels[i].name,
                       (long long)sum.labels[i].n_segments, (long long)sum.labels[i].n_shapes);
        }
    }
    tseg_store_summary_free(&sum);
    tseg_store_close(store);
    return TSEG_EXIT_OK;
}
