/* cli.c: the command-line tables, help, suggestions and value parsing of
 * cli.h, and the reference images of $MCVAR_REFERENCE_DIR. */
#include "bench/cli/cli.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/file.h"
#include "core/spec.h"
#include "integrands/pixel/pixel.h"

enum {
    HELP_WIDTH = 79,  /* the right margin of --help */
    HELP_INDENT = 24, /* where an option's meaning starts */
    MAX_OPTIONS = 32, /* options of one command, -h and --help included */
};

static bool is_help(const char *arg)
{
    return !strcmp(arg, "-h") || !strcmp(arg, "--help");
}

static const mc_cli_option *find_option(const mc_cli_command *cmd, const char *name)
{
    for (const mc_cli_option *o = cmd->options; o->name; o++)
        if (!strcmp(o->name, name))
            return o;
    return NULL;
}

mc_cli_arg mc_cli_next(const mc_cli_command *cmd, int argc, char **argv, int *i,
                       const mc_cli_option **opt, const char **value)
{
    const char *arg = argv[*i];
    *opt = NULL;
    *value = arg;
    if (arg[0] != '-' || !arg[1])
        return MC_CLI_OPERAND;
    if (is_help(arg)) {
        mc_cli_print_help(stdout, cmd);
        return MC_CLI_HELP;
    }
    const mc_cli_option *o = find_option(cmd, arg);
    if (!o) {
        const char *names[MAX_OPTIONS];
        size_t n = 0;
        for (const mc_cli_option *p = cmd->options; p->name && n < MAX_OPTIONS - 2; p++)
            names[n++] = p->name;
        names[n++] = "-h";
        names[n++] = "--help";
        const char *near = mc_cli_nearest(arg, names, n);
        if (near)
            fprintf(stderr, "mcvar %s: unknown option '%s'; did you mean '%s'?\n", cmd->name, arg,
                    near);
        else
            fprintf(stderr, "mcvar %s: unknown option '%s'\n", cmd->name, arg);
        fprintf(stderr, "(mcvar %s --help describes every option)\n", cmd->name);
        return MC_CLI_ERROR;
    }
    *opt = o;
    *value = NULL;
    if (!o->value)
        return MC_CLI_OPTION;
    if (*i + 1 >= argc) {
        mc_cli_usage_error(cmd, "option '%s' needs a value (%s)", arg, o->value);
        return MC_CLI_ERROR;
    }
    *value = argv[++*i];
    return MC_CLI_OPTION;
}

void mc_cli_print_synopsis(FILE *out, const mc_cli_command *cmd, int indent)
{
    int column = indent + fprintf(out, "mcvar %s", cmd->name);
    int continued = indent + 7 + (int)strlen(cmd->name);
    for (const mc_cli_option *o = cmd->options;; o++) {
        char token[128];
        bool optional = o->name && !(o->flags & MC_CLI_REQUIRED);
        if (o->name)
            snprintf(token, sizeof token, "%s%s%s%s%s%s", optional ? "[" : "", o->name,
                     o->value ? " " : "", o->value ? o->value : "", optional ? "]" : "",
                     o->flags & MC_CLI_REPEAT ? "..." : "");
        else if (cmd->operands)
            snprintf(token, sizeof token, "%s", cmd->operands);
        else
            break;
        /* an option and its value stay on one line */
        int len = (int)strlen(token);
        if (indent >= 0 && column + 1 + len > HELP_WIDTH) {
            fprintf(out, "\n%*s%s", continued, "", token);
            column = continued + len;
        } else {
            fprintf(out, " %s", token);
            column += 1 + len;
        }
        if (!o->name)
            break;
    }
}

/* text from column `column` on, wrapped at HELP_WIDTH, continued at `indent`. */
static void print_wrapped(FILE *out, const char *text, int column, int indent)
{
    const char *p = text;
    while (*p) {
        size_t word = strcspn(p, " ");
        if (column > indent && column + 1 + (int)word > HELP_WIDTH) {
            fprintf(out, "\n%*s", indent, "");
            column = indent;
        } else if (column > indent) {
            fputc(' ', out);
            column++;
        }
        fprintf(out, "%.*s", (int)word, p);
        column += (int)word;
        p += word;
        while (*p == ' ')
            p++;
    }
    fputc('\n', out);
}

static void print_option(FILE *out, const char *name, const char *value, const char *help,
                         const char *def)
{
    char head[64], text[1024];
    snprintf(head, sizeof head, "  %s%s%s", name, value ? " " : "", value ? value : "");
    snprintf(text, sizeof text, "%s%s%s%s", help, def ? " (default: " : "", def ? def : "",
             def ? ")" : "");
    int column = (int)strlen(head);
    fputs(head, out);
    if (column + 2 > HELP_INDENT) {
        fprintf(out, "\n%*s", HELP_INDENT, "");
    } else {
        fprintf(out, "%*s", HELP_INDENT - column, "");
    }
    print_wrapped(out, text, HELP_INDENT, HELP_INDENT);
}

void mc_cli_print_help(FILE *out, const mc_cli_command *cmd)
{
    fputs("usage: ", out);
    mc_cli_print_synopsis(out, cmd, 7);
    fputs("\n\n", out);
    print_wrapped(out, cmd->summary, 0, 0);
    fputs("\noptions:\n", out);
    for (const mc_cli_option *o = cmd->options; o->name; o++)
        print_option(out, o->name, o->value, o->help, o->def);
    print_option(out, "-h, --help", NULL, "print this help on stdout and exit 0", NULL);
    if (cmd->details) {
        /* paragraphs are separated by "\n" */
        fputc('\n', out);
        const char *p = cmd->details;
        while (*p) {
            size_t len = strcspn(p, "\n");
            char *para = strndup(p, len);
            print_wrapped(out, para, 0, 0);
            free(para);
            p += len;
            if (*p == '\n')
                p++;
        }
    }
}

int mc_cli_usage_error(const mc_cli_command *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "mcvar %s: ", cmd->name);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\nusage: ", stderr);
    mc_cli_print_synopsis(stderr, cmd, -1);
    fputc('\n', stderr);
    return MC_EUSAGE;
}

/* The optimal-string-alignment distance: Levenshtein's insertions, deletions
 * and substitutions, plus Damerau's swap of two neighbours, each costing 1. */
static size_t edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    size_t *d = malloc((la + 1) * (lb + 1) * sizeof *d);
    if (!d)
        return SIZE_MAX;
#define D(i, j) d[(i) * (lb + 1) + (j)]
    for (size_t i = 0; i <= la; i++)
        D(i, 0) = i;
    for (size_t j = 0; j <= lb; j++)
        D(0, j) = j;
    for (size_t i = 1; i <= la; i++)
        for (size_t j = 1; j <= lb; j++) {
            size_t best = D(i - 1, j - 1) + (a[i - 1] != b[j - 1]);
            if (D(i - 1, j) + 1 < best)
                best = D(i - 1, j) + 1;
            if (D(i, j - 1) + 1 < best)
                best = D(i, j - 1) + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                D(i - 2, j - 2) + 1 < best)
                best = D(i - 2, j - 2) + 1;
            D(i, j) = best;
        }
    size_t result = D(la, lb);
#undef D
    free(d);
    return result;
}

const char *mc_cli_nearest(const char *word, const char *const *names, size_t count)
{
    const char *best = NULL, *prefix_of = NULL;
    size_t best_distance = SIZE_MAX, prefixes = 0, len = strlen(word);
    for (size_t k = 0; k < count; k++) {
        if (!strncmp(names[k], word, len)) {
            prefixes++;
            prefix_of = names[k];
        }
        size_t d = edit_distance(word, names[k]);
        if (d < best_distance) {
            best_distance = d;
            best = names[k];
        }
    }
    if (best_distance > 0 && best_distance <= len / 3)
        return best;
    return prefixes == 1 ? prefix_of : NULL;
}

int mc_cli_default_threads(void)
{
#ifdef _OPENMP
    return omp_get_num_procs();
#else
    return 1;
#endif
}

bool mc_cli_parse_u64(const char *s, uint64_t *out) { return mc_parse_u64(s, out); }

enum { MAX_N = 1u << 30 };

mc_status mc_cli_parse_n_list(const char *s, uint64_t **ns, size_t *count, mc_error *err)
{
    *ns = NULL;
    *count = 0;
    const char *dots = strstr(s, "..");
    if (dots) {
        char first[32];
        size_t len = (size_t)(dots - s);
        uint64_t a, b;
        if (len >= sizeof first)
            return mc_error_set(err, MC_EUSAGE, "'%s' is not a range A..B", s);
        memcpy(first, s, len);
        first[len] = '\0';
        if (!mc_cli_parse_u64(first, &a) || !mc_cli_parse_u64(dots + 2, &b))
            return mc_error_set(err, MC_EUSAGE, "'%s' is not a range A..B of whole numbers", s);
        if (a < 1 || b < a || b > MAX_N)
            return mc_error_set(err, MC_EUSAGE,
                                "range '%s' needs 1 <= A <= B <= %u (n is the samples per estimate)",
                                s, MAX_N);
        for (uint64_t n = a; n <= b; n *= 2) {
            *ns = realloc(*ns, (*count + 1) * sizeof **ns);
            (*ns)[(*count)++] = n;
        }
        return MC_OK;
    }
    if (!*s || *s == ',' || s[strlen(s) - 1] == ',' || strstr(s, ",,"))
        return mc_error_set(err, MC_EUSAGE, "'%s' has an empty element (n list: 16,64,256)", s);
    char *copy = strdup(s);
    mc_status status = MC_OK;
    for (char *tok = strtok(copy, ","); tok && !status; tok = strtok(NULL, ",")) {
        uint64_t n;
        if (!mc_cli_parse_u64(tok, &n) || n < 1 || n > MAX_N)
            status = mc_error_set(err, MC_EUSAGE, "n must be a whole number from 1 to %u, not '%s'",
                                  MAX_N, tok);
        else {
            *ns = realloc(*ns, (*count + 1) * sizeof **ns);
            (*ns)[(*count)++] = n;
        }
    }
    if (!status && *count == 0)
        status = mc_error_set(err, MC_EUSAGE, "empty n list '%s'", s);
    free(copy);
    if (status) {
        free(*ns);
        *ns = NULL;
        *count = 0;
    }
    return status;
}

mc_status mc_cli_register_reference_dir(const char *scene, mc_error *err)
{
    const char *dir = getenv("MCVAR_REFERENCE_DIR");
    if (!dir || !*dir)
        return MC_OK;
    char *name = mc_pixel_scene_short_name(scene);
    if (!name)
        return mc_error_set(err, MC_EIO, "out of memory");
    mc_strbuf path = {0};
    mc_strbuf_printf(&path, "%s/%s.ref.exr", dir, name);
    free(name);
    mc_status s = access(path.data, F_OK) ? MC_OK : mc_pixel_set_reference(scene, path.data, err);
    mc_strbuf_free(&path);
    return s;
}

mc_status mc_cli_register_references(const char *const *specs, size_t count, mc_error *err)
{
    mc_status s = MC_OK;
    for (size_t i = 0; i < count && !s; i++) {
        mc_spec spec;
        if (mc_spec_parse(specs[i], &spec, NULL) == MC_OK && !strcmp(spec.name, "pixel")) {
            const mc_spec_param *scene = mc_spec_find(&spec, "scene");
            if (scene && scene->count == 1 && !scene->is_vector)
                s = mc_cli_register_reference_dir(scene->items[0], err);
        }
        mc_spec_free(&spec);
    }
    return s;
}

mc_status mc_cli_ensure_parent_dir(const char *path, mc_error *err)
{
    const char *slash = strrchr(path, '/');
    if (!slash || slash == path)
        return MC_OK;
    char *folder = strndup(path, (size_t)(slash - path));
    mc_status s = folder ? mc_mkdir_p(folder, err)
                         : mc_error_set(err, MC_EIO, "out of memory");
    free(folder);
    return s;
}
