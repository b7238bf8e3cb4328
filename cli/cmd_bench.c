/*
 * cmd_bench.c - `transeg bench <what>`: dispatch to the leave-one-out benchmarks.
 */
#include "cli_int.h"

#include <string.h>

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg bench <what> DB [options]\n\n"
            "  retrieval DB   leave-one-out retrieval: nn, precision@10, first/second tier\n"
            "  segment DB     leave-one-out segment transfer scored with the PSB metrics\n"
            "  label DB       leave-one-out labeling recognition rate (Eq. 9)\n"
            "  invariance DB  the transfer on rotated, scaled and face-permuted copies\n\n"
            "'transeg bench <what> --help' for the options of each.\n");
}

int tseg_cli_bench(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    if (!strcmp(argv[1], "retrieval")) return tseg_cli_bench_retrieval(argc - 1, argv + 1);
    if (!strcmp(argv[1], "segment")) return tseg_cli_bench_segment(argc - 1, argv + 1);
    if (!strcmp(argv[1], "label")) return tseg_cli_bench_label(argc - 1, argv + 1);
    if (!strcmp(argv[1], "invariance")) return tseg_cli_bench_invariance(argc - 1, argv + 1);
    cli_errorf("unknown benchmark '%s'", argv[1]);
    usage(stderr);
    return TSEG_EXIT_USAGE;
}
