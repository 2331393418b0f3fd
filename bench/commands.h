/* commands.h: the subcommands of `mcvar`, one file each (bench/cmd_*.c).
 * Each takes the arguments after its name (argv[0] is the subcommand) and
 * returns the process exit code: 0 ok, 1 a check failed, 2 usage or input
 * error, 3 I/O or runtime failure. */
#ifndef MC_COMMANDS_H
#define MC_COMMANDS_H

#include <stdio.h>

int mc_cmd_sweep(int argc, char **argv);
int mc_cmd_list(int argc, char **argv);
int mc_cmd_warp(int argc, char **argv);
int mc_cmd_check(int argc, char **argv);  /* bench/cmd_check.c */
int mc_cmd_bounds(int argc, char **argv); /* bench/cmd_bounds.c */
int mc_cmd_render(int argc, char **argv);    /* bench/cmd_render.c */
int mc_cmd_reference(int argc, char **argv); /* bench/cmd_reference.c */
int mc_cmd_info(int argc, char **argv);      /* bench/cmd_info.c */

/* `mcvar list warps`: every warp with its parameters (bench/cmd_warp.c). */
void mc_list_warps(FILE *out);

#endif
