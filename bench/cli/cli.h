/* cli.h: the command line shared by the subcommands: one table per command
 * that both its parser (which options exist, which take a value) and its
 * --help read, so the help cannot drift from what is accepted; the nearest-
 * name suggestion for a mistyped option or command (edit distance with
 * transpositions: Damerau, "A technique for computer detection and correction
 * of spelling errors", 1964); and value parsing. */
#ifndef MC_CLI_H
#define MC_CLI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "core/error.h"

/* A macro's value as a string literal, for defaults shared by code and help. */
#define MC_CLI_STR_(x) #x
#define MC_CLI_STR(x) MC_CLI_STR_(x)

enum {
    MC_CLI_REPEAT = 1u << 0,   /* may be given more than once */
    MC_CLI_REQUIRED = 1u << 1, /* must be given */
};

/* One option of a command. The table ends with {NULL}. */
typedef struct mc_cli_option {
    const char *name;  /* "-n", "--spp" */
    const char *value; /* the value's placeholder ("N"); NULL for a flag */
    const char *def;   /* the default, as text; NULL when there is none */
    const char *help;  /* what it means */
    unsigned flags;    /* MC_CLI_REPEAT, MC_CLI_REQUIRED */
} mc_cli_option;

/* One subcommand: `mcvar NAME [OPTIONS] OPERANDS`. */
typedef struct mc_cli_command {
    const char *name;             /* "sweep" */
    const char *operands;         /* after the options in the synopsis ("SCENE"); may be NULL */
    const char *summary;          /* what it does, one sentence */
    const mc_cli_option *options; /* ends with {NULL}; -h/--help is implied */
    const char *details;          /* more paragraphs for --help (outputs, notes); may be NULL */
    int (*run)(int argc, char **argv);
} mc_cli_command;

/* What mc_cli_next found at argv[*i]. */
typedef enum mc_cli_arg {
    MC_CLI_OPERAND, /* *value is the argument itself */
    MC_CLI_OPTION,  /* *opt is its table entry; *value its value (NULL for a flag) */
    MC_CLI_HELP,    /* -h or --help: the help is printed on stdout; exit 0 */
    MC_CLI_ERROR,   /* an unknown option or a missing value: printed on stderr; exit 2 */
} mc_cli_arg;

/* Classify argv[*i] against cmd's table; an option's value is argv[*i + 1]
 * and *i steps over it. An argument starting with '-' (but "-" alone) is an
 * option; an unknown one is reported with the nearest known option. */
mc_cli_arg mc_cli_next(const mc_cli_command *cmd, int argc, char **argv, int *i,
                       const mc_cli_option **opt, const char **value);

/* "mcvar NAME [-a A] [-b]... OPERANDS" (no newline), printed from column
 * indent and wrapped at column 79 under the first option; on one line when
 * indent is negative. */
void mc_cli_print_synopsis(FILE *out, const mc_cli_command *cmd, int indent);
/* The full help: synopsis, summary, every option with its default, details. */
void mc_cli_print_help(FILE *out, const mc_cli_command *cmd);

/* "mcvar NAME: MESSAGE" and the synopsis on stderr; returns MC_EUSAGE (2). */
__attribute__((format(printf, 2, 3))) int mc_cli_usage_error(const mc_cli_command *cmd,
                                                             const char *fmt, ...);

/* The name in names[0..count) nearest to word, or NULL when none is near
 * enough to be a likely typo: an edit distance (insertions, deletions,
 * substitutions and swaps of neighbours) of at most a third of word's length,
 * or word a prefix of exactly one name. */
const char *mc_cli_nearest(const char *word, const char *const *names, size_t count);

/* The worker threads by default: the processor count with OpenMP, else 1. */
int mc_cli_default_threads(void);

/* A whole decimal number: mc_parse_u64's rule (core/file.h). */
bool mc_cli_parse_u64(const char *s, uint64_t *out);
/* "16,64,256" or "A..B" (A, 2A, 4A, ... up to B; 10..100 is 10,20,40,80);
 * every n >= 1. Caller frees *ns. */
mc_status mc_cli_parse_n_list(const char *s, uint64_t **ns, size_t *count, mc_error *err);

/* Create the folder of a file path and its parents (mc_mkdir_p; nothing to
 * do without a '/'). */
mc_status mc_cli_ensure_parent_dir(const char *path, mc_error *err);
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
