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

/* The reference images of $MCVAR_REFERENCE_DIR: for each pixel integrand among
 * specs[count] whose scene NAME has a file $MCVAR_REFERENCE_DIR/NAME.ref.exr
 * (as `mcvar reference` names it), register that file for the scene
 * (mc_pixel_set_reference), before any of the integrands is created. Nothing
 * happens without the variable; a spec that does not parse is left for the
 * integrand to report. */
mc_status mc_cli_register_references(const char *const *specs, size_t count, mc_error *err);
/* The same for one scene (a name or a .pbrt path). */
mc_status mc_cli_register_reference_dir(const char *scene, mc_error *err);

#endif
