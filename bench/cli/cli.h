/* cli.h: command-line value parsing shared by the subcommands. */
#ifndef MC_CLI_H
#define MC_CLI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"

/* A whole decimal number: mc_parse_u64's rule (core/file.h). */
bool mc_cli_parse_u64(const char *s, uint64_t *out);
/* "16,64,256" or "A..B" (A, 2A, 4A, ... up to B); every n >= 1. Caller frees *ns. */
mc_status mc_cli_parse_n_list(const char *s, uint64_t **ns, size_t *count, mc_error *err);

#endif
