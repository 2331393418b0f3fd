/* main.c: the `mcvar` command: dispatch to the subcommands (commands.h). */
#include <stdio.h>
#include <string.h>

#include "bench/cli/commands.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *usage;
} command;

static const command commands[] = {
    {"sweep", mc_cmd_sweep,
     "sweep [-i SPEC]... [-e SPEC]... [-n LIST|A..B] [-m M] [-s SEED] [-t THREADS] [-o DIR] "
     "[--quick] | --resume DIR"},
    {"list", mc_cmd_list, "list [estimators|integrands|samplers|scenes|warps]"},
    {"warp", mc_cmd_warp, "warp SPEC -n N [-s SEED] [--samples FILE.csv] [--image FILE.png]"},
    {"points", mc_cmd_points, "points SAMPLER -n N -d D [-s SEED] [--padding groups|global] [--groups LIST] [--csv FILE] [--image FILE.png]"},
    {"render", mc_cmd_render, "render SCENE [-e SPEC] [--spp N] [-m M] [-s SEED] [-t THREADS] [-o DIR]"},
    {"reference", mc_cmd_reference, "reference SCENE [--spp N] -o FILE.exr"},
    {"info", mc_cmd_info, "info SCENE"},
    {"check", mc_cmd_check, "check --bounds FILE [SWEEP.csv]"},
    {"bounds", mc_cmd_bounds, "bounds SWEEP.csv --headroom X -o FILE"},
    {NULL, NULL, NULL},
};

static void usage(FILE *out)
{
    fprintf(out, "usage: mcvar COMMAND ...\n");
    for (const command *c = commands; c->name; c++)
        fprintf(out, "  mcvar %s\n", c->usage);
    fprintf(out, "exit codes: 0 ok, 1 a check failed, 2 usage or input error, 3 I/O or runtime failure\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    for (const command *c = commands; c->name; c++)
        if (!strcmp(argv[1], c->name))
            return c->run(argc - 1, argv + 1);
    fprintf(stderr, "mcvar: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
