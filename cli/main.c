/*
 * main.c - the transeg binary: dispatch to subcommands; --version.
 */
#include "cli_int.h"
#include "transeg.h"

#include <stdio.h>
#include <string.h>

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"ingest", tseg_cli_ingest, "store meshes, segmentations and labels in a database"},
    {"query", tseg_cli_query, "the k database shapes most like a mesh"},
    {"segment", tseg_cli_segment, "transfer a segmentation onto a new mesh"},
    {"label", tseg_cli_label, "transfer semantic labels onto a (segmented) mesh"},
    {"eval", tseg_cli_eval, "benchmark metrics for one pair or a whole benchmark"},
    {"analyze", tseg_cli_analyze, "the benchmark's segmentation property histograms"},
    {"bench", tseg_cli_bench, "leave-one-out benchmarks (retrieval, segment, label)"},
    {"info", tseg_cli_info, "what a database holds"},
    {"view", tseg_cli_view, "an HTML page showing a mesh coloured by its segmentations"},
    {"report", tseg_cli_report, "an HTML page of benchmark charts (and SVG files)"},
    {"params", tseg_cli_params, "the transfer's tunables: defaults, ranges, meaning"},
    {"generate", tseg_cli_generate, "write a small synthetic labeled collection"},
    {"demo", tseg_cli_demo, "end-to-end demo on a generated collection"},
};

static void usage(FILE *out)
{
    fprintf(out, "usage: transeg <command> [options]\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-9s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\n'transeg <command> --help' describes each command; 'transeg --version' "
                 "prints the version.\n");
}

/* OpenBLAS (behind segment/'s eigen-solver) would split its small products (a few thousand x
   60) over its own threads, which only contend with the transfer's worker threads and with
   other processes. Its pool threads, started when the library loads, also spin (sched_yield)
   for a while before they sleep: they are shut down at once, and with one thread OpenBLAS
   never starts them again. */
void openblas_set_num_threads(int n_threads);
int blas_thread_shutdown_(void);

int main(int argc, char **argv)
{
    openblas_set_num_threads(1);
    blas_thread_shutdown_();
    if (argc < 2) {
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "version")) {
        printf("transeg %s\n", transeg_version());
        return TSEG_EXIT_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name)) return commands[i].run(argc - 1, argv + 1);
    cli_errorf("unknown command '%s'", argv[1]);
    usage(stderr);
    return TSEG_EXIT_USAGE;
}
