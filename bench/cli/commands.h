/* commands.h: the subcommands of `mcvar`, one file each (bench/cli/cmd_*.c).
 * Each takes the arguments after its name (argv[0] is the subcommand) and
 * returns the process exit code: 0 ok, 1 a check failed, 2 usage or input
 * error, 3 I/O or runtime failure. */
#ifndef MC_COMMANDS_H
#define MC_COMMANDS_H

#include <stdio.h>

#include "bench/cli/cli.h"
#include "bench/harness/image.h"
#include "core/exr.h"

int mc_cmd_sweep(int argc, char **argv);
int mc_cmd_list(int argc, char **argv);
int mc_cmd_warp(int argc, char **argv);
int mc_cmd_check(int argc, char **argv);
int mc_cmd_bounds(int argc, char **argv);
int mc_cmd_render(int argc, char **argv);
int mc_cmd_reference(int argc, char **argv);
int mc_cmd_info(int argc, char **argv);
int mc_cmd_points(int argc, char **argv);
int mc_cmd_compare(int argc, char **argv);

/* Each command's options, help and entry point (cli.h), in its own file. */
extern const mc_cli_command mc_cli_sweep, mc_cli_list, mc_cli_warp, mc_cli_points, mc_cli_check,
    mc_cli_bounds, mc_cli_render, mc_cli_reference, mc_cli_info, mc_cli_compare;

/* `mcvar list warps`: every warp with its parameters (bench/cli/cmd_warp.c). */
void mc_list_warps(FILE *out);
/* `mcvar list samplers` (bench/cli/cmd_points.c). */
void mc_list_samplers(FILE *out);

/* `render` and `reference` (bench/cli/cmd_render.c): parse SCENE and the
 * options of cmd's table (-e --spp -m -s -t -o, and --reference into
 * opt->reference_exr). Returns 0; -1 after printing the help; or MC_EUSAGE
 * after printing what is wrong. */
int mc_render_parse_common(const mc_cli_command *cmd, int argc, char **argv,
                           mc_render_options *opt, const char **out);
/* The string attributes of a render's or reference's EXR (cmd_render.c):
 * mcvar:version, mcvar:command (mcvar and argv[0..argc), shell-quoted,
 * without -t THREADS, so that the file is the same for any thread count),
 * mcvar:scene, mcvar:estimator (the canonical spec), mcvar:spp,
 * mcvar:replicates and mcvar:seed. False when out of memory. */
bool mc_render_set_attributes(mc_exr_image *img, const mc_render_options *opt,
                              const char *estimator, int argc, char **argv);

#endif
