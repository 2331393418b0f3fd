/* spec.h: the spec syntax shared by integrands, estimators and warps.
 *
 *   spec  := name [ ':' param { ',' param } ]
 *   param := key '=' value
 *   value := item | '[' item { ',' item } ']'
 *
 * e.g. `genz-gaussian:d=4,a=[5,5,2,2],u=0.5` or `mis:heuristic=power,techniques=[a,b]`.
 * An item is any run of characters other than `,[]=` with surrounding blanks
 * trimmed, so paths (`scene=scenes/veach-mis.pbrt`) are items too. Typed accessors check
 * ranges and say which key is wrong; mc_spec_check_keys rejects unknown keys.
 * Every thing built from a spec writes a canonical spec back (every parameter
 * spelled out, reals in shortest round-trip form) through mc_strbuf, so that a
 * CSV row can be re-run exactly. */
#ifndef MC_SPEC_H
#define MC_SPEC_H

#include <stdbool.h>
#include <stddef.h>

#include "error.h"

/* One documented parameter of a spec'd thing: listed by `mcvar list`. */
typedef struct mc_param {
    const char *key;
    const char *type;    /* "int", "real", "real[d]", "name", "name[]", "path" ... */
    const char *def;     /* default, as text */
    const char *help;
} mc_param;

typedef struct mc_spec_param {
    char *key;
    char **items;
    size_t count;
    bool is_vector;
    size_t column; /* 1-based column of the key in the spec text */
} mc_spec_param;

typedef struct mc_spec {
    char *text; /* the spec as given */
    char *name;
    mc_spec_param *params;
    size_t count;
} mc_spec;

/* Parse text into spec (caller frees with mc_spec_free, also after a failure). */
mc_status mc_spec_parse(const char *text, mc_spec *spec, mc_error *err);
void mc_spec_free(mc_spec *spec);

const mc_spec_param *mc_spec_find(const mc_spec *spec, const char *key);

/* Reject keys that are not in params (a table ending in {NULL}); `what` names
 * the thing for the message, e.g. "integrand 'poly'". */
mc_status mc_spec_check_keys(const mc_spec *spec, const mc_param *params, const char *what,
                             mc_error *err);

/* A scalar real in [lo, hi], or def when the key is absent. */
mc_status mc_spec_real(const mc_spec *spec, const char *key, double def, double lo, double hi,
                       double *out, mc_error *err);
/* A scalar integer in [lo, hi], or def when absent. */
mc_status mc_spec_int(const mc_spec *spec, const char *key, long def, long lo, long hi, long *out,
                      mc_error *err);
/* d reals in [lo, hi]: a scalar is broadcast, a vector must have d items;
 * def fills all d when the key is absent. */
mc_status mc_spec_reals(const mc_spec *spec, const char *key, size_t d, double def, double lo,
                        double hi, double *out, mc_error *err);
/* A word: one of choices (NULL-terminated) when choices is non-NULL. The
 * returned pointer lives as long as spec (or is def). */
mc_status mc_spec_word(const mc_spec *spec, const char *key, const char *def,
                       const char *const *choices, const char **out, mc_error *err);
/* A list of words (a scalar is a list of one); *items lives as long as spec.
 * *count is 0 when the key is absent. */
mc_status mc_spec_words(const mc_spec *spec, const char *key, char *const **items, size_t *count,
                        mc_error *err);
/* A list of reals in [lo, hi]; *count is 0 when absent. Caller frees *out. */
mc_status mc_spec_real_list(const mc_spec *spec, const char *key, double lo, double hi,
                            double **out, size_t *count, mc_error *err);

/* The name part of a spec ("mis" for "mis:heuristic=power"), into buf. */
void mc_spec_name_of(const char *spec, char *buf, size_t size);
/* Whether spec's name part is name. */
bool mc_spec_named(const char *spec, const char *name);

/* Parse one real (the whole string, finite); false if it is not one. */
bool mc_parse_real(const char *s, double *out);

/* A growable string, for canonical specs and messages. */
typedef struct mc_strbuf {
    char *data;
    size_t len, cap;
} mc_strbuf;

void mc_strbuf_printf(mc_strbuf *sb, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Append x in the shortest form that reads back to the same double. */
void mc_strbuf_real(mc_strbuf *sb, double x);
/* Append `[x0,x1,...]`, or `x0` when all n are equal and broadcast is true. */
void mc_strbuf_reals(mc_strbuf *sb, const double *x, size_t n, bool broadcast);
/* Hand over the string (caller frees) and reset sb. */
char *mc_strbuf_take(mc_strbuf *sb);
void mc_strbuf_free(mc_strbuf *sb);

/* Format x shortest-round-trip into buf (at least 32 bytes). */
void mc_format_real(char *buf, size_t size, double x);

#endif
