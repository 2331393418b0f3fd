/* main.c: the `mcvar` command: the top-level help and version, the folders of
 * the built-in scenes, and dispatch to the subcommands (commands.h), each of
 * which describes its own options (cli.h). */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <OpenEXRConfig.h>
#include <embree3/rtcore_config.h>
#include <gsl/gsl_version.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench/cli/commands.h"
#include "bench/harness/mpi.h"
#include "integrands/pixel/scenes_dir.h"

/* MC_HAVE_MPI: defined by a build with MPI; absent, mcvar runs in one process. */

static const mc_cli_command *const commands[] = {
    &mc_cli_sweep, &mc_cli_list,  &mc_cli_warp,  &mc_cli_points, &mc_cli_render,
    &mc_cli_reference, &mc_cli_info, &mc_cli_check, &mc_cli_bounds,
    &mc_cli_compare,
};
enum { N_COMMANDS = sizeof commands / sizeof *commands };

static void print_version(void)
{
    printf("mcvar %s\n", MC_VERSION);
    printf("Embree %s\n", RTC_VERSION_STRING);
    printf("OpenEXR %s\n", OPENEXR_VERSION_STRING);
    printf("GSL %s\n", GSL_VERSION);
#ifdef _OPENMP
    printf("OpenMP yes (_OPENMP %d, %d processors)\n", _OPENMP, omp_get_num_procs());
#else
    printf("OpenMP no\n");
#endif
#ifdef MC_HAVE_MPI
    printf("MPI yes\n");
#else
    printf("MPI no\n");
#endif
}

static void print_usage(FILE *out)
{
    fputs("usage: mcvar COMMAND [OPTION]... [OPERAND]...\n"
          "       mcvar COMMAND --help     (or: mcvar help COMMAND)\n"
          "       mcvar --help | --version\n\ncommands:\n", out);
    for (size_t k = 0; k < N_COMMANDS; k++) {
        fputs("  ", out);
        mc_cli_print_synopsis(out, commands[k], 2);
        fputc('\n', out);
    }
    fputs("\n  -h, --help, help          print this help on stdout and exit 0\n"
          "  -V, --version, version    print the versions of mcvar, Embree, OpenEXR and GSL,\n"
          "                            and whether OpenMP and MPI are built in\n"
          "\nA SPEC is NAME or NAME:key=value,key=value (vectors in brackets, e.g.\n"
          "genz-gaussian:d=2,a=[5,2]); mcvar list shows every name and key. An n range\n"
          "A..B runs A, 2A, 4A, ... while at most B (10..100 runs 10, 20, 40, 80).\n"
          "Exit codes: 0 ok, 1 a check failed, 2 usage or input error, 3 I/O or runtime\n"
          "failure. Environment: MCVAR_SCENES_DIR (a folder searched first for the built-in\n"
          "scenes), MCVAR_REFERENCE_DIR (NAME.ref.exr reference images). See mcvar(1).\n",
          out);
}

/* dir/rel (without its ".." where the folder exists) into buf, or nothing
 * when it does not fit. */
static void add_dir(const char **dirs, size_t *count, char *buf, size_t size, const char *dir,
                    const char *rel)
{
    int len = rel[0] == '/' ? snprintf(buf, size, "%s", rel)
                            : snprintf(buf, size, "%s/%s", dir, rel);
    if (len <= 0 || (size_t)len >= size)
        return;
    char *real = realpath(buf, NULL);
    if (real && strlen(real) < size)
        strcpy(buf, real);
    free(real);
    dirs[(*count)++] = buf;
}

/* The built-in scenes beside this executable: an install's
 * BINDIR/../share/mcvar/scenes (wherever the install was moved), then the
 * build tree's copy; $MCVAR_SCENES_DIR comes before both (scenes_dir.h). */
static mc_status set_scene_dirs(mc_error *err)
{
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0)
        return MC_OK;
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash)
        return MC_OK;
    *slash = '\0';
    static char installed[PATH_MAX], build[PATH_MAX];
    const char *dirs[2];
    size_t count = 0;
    add_dir(dirs, &count, installed, sizeof installed, exe, MC_SCENES_FROM_BINDIR);
    add_dir(dirs, &count, build, sizeof build, exe, MC_SCENES_FROM_BUILD_DIR);
    return mc_pixel_set_scene_dirs(dirs, count, err);
}

/* An unknown command: exit 2, naming the nearest one. */
static int unknown_command(const char *name)
{
    const char *names[N_COMMANDS + 4] = {"help", "version", "--help", "--version"};
    for (size_t k = 0; k < N_COMMANDS; k++)
        names[4 + k] = commands[k]->name;
    const char *near = mc_cli_nearest(name, names, N_COMMANDS + 4);
    if (near)
        fprintf(stderr, "mcvar: unknown command '%s'; did you mean '%s'?\n", name, near);
    else
        fprintf(stderr, "mcvar: unknown command '%s'\n", name);
    fputs("(mcvar --help lists the commands)\n", stderr);
    return MC_EUSAGE;
}

static const mc_cli_command *find_command(const char *name)
{
    for (size_t k = 0; k < N_COMMANDS; k++)
        if (!strcmp(name, commands[k]->name))
            return commands[k];
    return NULL;
}

static int run(int argc, char **argv)
{
    if (argc < 2) {
        print_usage(stderr);
        return MC_EUSAGE;
    }
    const char *name = argv[1];
    if (!strcmp(name, "-h") || !strcmp(name, "--help") || !strcmp(name, "help")) {
        if (argc == 2) {
            print_usage(stdout);
            return 0;
        }
        const mc_cli_command *cmd = find_command(argv[2]);
        if (!cmd)
            return unknown_command(argv[2]);
        mc_cli_print_help(stdout, cmd);
        return 0;
    }
    if (!strcmp(name, "-V") || !strcmp(name, "--version") || !strcmp(name, "version")) {
        print_version();
        return 0;
    }
    const mc_cli_command *cmd = find_command(name);
    if (!cmd)
        return unknown_command(name);
    mc_error err;
    if (set_scene_dirs(&err)) {
        fprintf(stderr, "mcvar: %s\n", err.msg);
        return MC_EIO;
    }
    return cmd->run(argc - 1, argv + 1);
}

/* Under mpirun or srun, rank 0 runs the command and the other ranks serve the
 * cells and tiles it hands out (bench/harness/mpi.h). */
int main(int argc, char **argv)
{
    if (mc_mpi_start(&argc, &argv) > 0) {
        mc_error err;
        if (set_scene_dirs(&err))
            return MC_EIO;
        return mc_mpi_serve();
    }
    return mc_mpi_stop(run(argc, argv));
}
