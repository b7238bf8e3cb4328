/*
 * cmd_params.c - `transeg params [--json]`: the transfer's parameter table (segment/
 * transfer_params.c): every tunable's key, type, segmentation and labeling default, range,
 * meaning and source, as a table or as JSON for scripts.
 */
#include "cli_int.h"
#include "tseg_segment.h"

#include <string.h>

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg params [--json]\n\n"
                 "The transfer's tunables, as set with --param KEY=VALUE on segment, label and\n"
                 "bench: key, default for segmentation and for labeling, allowed range, meaning\n"
                 "and the paper section or docs/DESIGN.md departure it comes from.\n\n"
                 "options:\n"
                 "  --json           a JSON list of {key, type, default, label_default, min,\n"
                 "                   max, doc, section}\n");
}

static const char *type_name(tseg_param_type type)
{
    switch (type) {
    case TSEG_PARAM_DOUBLE: return "number";
    case TSEG_PARAM_INT: return "integer";
    case TSEG_PARAM_BOOL: return "bool";
    case TSEG_PARAM_AUTO_K: return "auto_k";
    }
    return "?";
}

/* A default as JSON: auto_k by name, integers and bools as integers. */
static void json_value(cli_json *json, const char *key, const tseg_param_info *p, double v)
{
    if (p->type == TSEG_PARAM_AUTO_K)
        cli_json_string(json, key, tseg_auto_k_name((int)v));
    else if (p->type == TSEG_PARAM_DOUBLE)
        cli_json_number(json, key, v);
    else
        cli_json_int(json, key, (long long)v);
}

static void text_value(char *buf, size_t size, const tseg_param_info *p, double v)
{
    if (p->type == TSEG_PARAM_AUTO_K)
        snprintf(buf, size, "%s", tseg_auto_k_name((int)v));
    else
        snprintf(buf, size, "%g", v);
}

int tseg_cli_params(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    int json_out = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--json")) {
            json_out = 1;
        } else {
            cli_errorf("params: unexpected argument '%s'", argv[i]);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        }
    }
    int32_t n = tseg_transfer_param_count();
    if (json_out) {
        cli_json json;
        cli_json_init(&json, stdout);
        cli_json_begin_array(&json, NULL);
        for (int32_t i = 0; i < n; i++) {
            const tseg_param_info *p = tseg_transfer_param_at(i);
            cli_json_begin_object(&json, NULL);
            cli_json_string(&json, "key", p->key);
            cli_json_string(&json, "type", type_name(p->type));
            json_value(&json, "default", p, p->value);
            json_value(&json, "label_default", p, p->label_value);
            cli_json_number(&json, "min", p->min);
            cli_json_number(&json, "max", p->max);
            cli_json_string(&json, "doc", p->doc);
            cli_json_string(&json, "section", p->section);
            cli_json_end_object(&json);
        }
        cli_json_end_array(&json);
        cli_json_finish(&json);
        return TSEG_EXIT_OK;
    }
    printf("%-27s %-10s %-10s %-21s %s\n", "key", "segment", "label", "range", "meaning");
    for (int32_t i = 0; i < n; i++) {
        const tseg_param_info *p = tseg_transfer_param_at(i);
        char seg[32], lab[32], range[48];
        text_value(seg, sizeof seg, p, p->value);
        text_value(lab, sizeof lab, p, p->label_value);
        if (p->type == TSEG_PARAM_AUTO_K)
            snprintf(range, sizeof range, "eq2|bounded|retrieved");
        else
            snprintf(range, sizeof range, "[%g, %g]", p->min, p->max);
        printf("%-27s %-10s %-10s %-21s %s (%s)\n", p->key, seg, lab, range, p->doc, p->section);
    }
    printf("\n%d tunables; set one with --param KEY=VALUE.\n", (int)n);
    return TSEG_EXIT_OK;
}
