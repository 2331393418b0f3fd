/* pbrt_params.c: the parameter lists of pbrt-v4's entity directives, as
 * pbrt-v4's ParameterDictionary (src/pbrt/paramdict.cpp) holds them:
 * `"type name" value` or `"type name" [ values ]`, typed lookups with
 * defaults and ranges, spectra as rgb, and the check that every parameter a
 * directive does not read is either harmless (a warning) or an error that
 * names it. Messages point at the declaration or the value, at FILE:LINE:COL. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/spec.h"
#include "integrands/pixel/pbrt_internal.h"

/* ---------------------------------------------------------------- parameter lists */

static const struct {
    const char *name;
    ptype type;
    int arity;
} param_types[] = {
    {"integer", PT_INT, 1},     {"float", PT_FLOAT, 1},     {"point2", PT_POINT2, 2},
    {"vector2", PT_VECTOR2, 2}, {"point3", PT_POINT3, 3},   {"point", PT_POINT3, 3},
    {"vector3", PT_VECTOR3, 3}, {"vector", PT_VECTOR3, 3},  {"normal3", PT_NORMAL3, 3},
    {"normal", PT_NORMAL3, 3},  {"rgb", PT_RGB, 3},         {"color", PT_RGB, 3},
    {"spectrum", PT_SPECTRUM, 1}, {"blackbody", PT_BLACKBODY, 1}, {"bool", PT_BOOL, 1},
    {"string", PT_STRING, 1},   {"texture", PT_TEXTURE, 1}, {NULL, PT_INT, 0},
};

void pbrt_params_clear(parser *p)
{
    for (size_t i = 0; i < p->n_params; i++) {
        free(p->params[i].nums);
        free(p->params[i].strs);
    }
    p->n_params = 0;
}

static bool ptype_numeric(ptype t)
{
    return t != PT_BOOL && t != PT_STRING && t != PT_TEXTURE && t != PT_SPECTRUM;
}

static mc_status add_value(parser *p, param *q, const token *v)
{
    char show[64];
    if (!q->n_nums && !q->n_strs) {
        q->vline = v->line;
        q->vcol = v->col;
    }
    bool want_string = q->type == PT_STRING || q->type == PT_TEXTURE ||
                       (q->type == PT_SPECTRUM && !q->n_nums);
    bool want_number = ptype_numeric(q->type) || (q->type == PT_SPECTRUM && !q->n_strs);
    if (v->kind == TOK_STRING) {
        if (q->type == PT_BOOL) {
            /* pbrt-v4 also takes "true" and "false" quoted */
            if (strcmp(v->text, "true") && strcmp(v->text, "false"))
                return pbrt_fail_pos(p, v->line, v->col,
                                     "\"%s %s\" takes true or false, not \"%s\"", q->type_name,
                                     q->name, pbrt_tok_show(v, show));
            if (!pbrt_grow((void **)&q->nums, &q->cap_nums, q->n_nums + 1, sizeof *q->nums))
                return pbrt_out_of_memory(p);
            q->nums[q->n_nums++] = !strcmp(v->text, "true");
            return MC_OK;
        }
        if (!want_string)
            return pbrt_fail_pos(p, v->line, v->col,
                                 "\"%s %s\" takes numbers, not the string \"%s\"", q->type_name,
                                 q->name, pbrt_tok_show(v, show));
        if (!pbrt_grow((void **)&q->strs, &q->cap_strs, q->n_strs + 1, sizeof *q->strs))
            return pbrt_out_of_memory(p);
        q->strs[q->n_strs++] = v->text;
        return MC_OK;
    }
    if (v->kind != TOK_WORD)
        return pbrt_fail_pos(p, v->line, v->col, "unexpected '%s' in the values of \"%s %s\"",
                             pbrt_tok_show(v, show), q->type_name, q->name);
    if (pbrt_tok_is(v, "true") || pbrt_tok_is(v, "false")) {
        if (q->type != PT_BOOL)
            return pbrt_fail_pos(p, v->line, v->col, "\"%s %s\" does not take %s", q->type_name,
                                 q->name, pbrt_tok_show(v, show));
        if (!pbrt_grow((void **)&q->nums, &q->cap_nums, q->n_nums + 1, sizeof *q->nums))
            return pbrt_out_of_memory(p);
        q->nums[q->n_nums++] = pbrt_tok_is(v, "true");
        return MC_OK;
    }
    if (pbrt_looks_numeric(v) || pbrt_is_nan_or_inf(v)) {
        if (q->type == PT_BOOL)
            return pbrt_fail_pos(p, v->line, v->col, "\"%s %s\" takes true or false, not '%s'",
                                 q->type_name, q->name, pbrt_tok_show(v, show));
        if (!want_number)
            return pbrt_fail_pos(p, v->line, v->col, "\"%s %s\" takes quoted strings, not '%s'",
                                 q->type_name, q->name, pbrt_tok_show(v, show));
        double x;
        mc_status s = q->type == PT_INT ? pbrt_parse_integer(p, v, &x) : pbrt_parse_real(p, v, &x);
        if (s)
            return s;
        if (!pbrt_grow((void **)&q->nums, &q->cap_nums, q->n_nums + 1, sizeof *q->nums))
            return pbrt_out_of_memory(p);
        q->nums[q->n_nums++] = x;
        return MC_OK;
    }
    return pbrt_fail_pos(p, v->line, v->col,
                         "'%s' is not a value (values are numbers, \"strings\", true or false)",
                         pbrt_tok_show(v, show));
}

/* Split "type name" in place: blanks around, exactly two words. */
static bool split_decl(char *s, const char **type, const char **name)
{
    while (*s == ' ' || *s == '\t')
        s++;
    *type = s;
    while (*s && *s != ' ' && *s != '\t')
        s++;
    if (!*s || s == *type)
        return false;
    *s++ = 0;
    while (*s == ' ' || *s == '\t')
        s++;
    *name = s;
    while (*s && *s != ' ' && *s != '\t')
        s++;
    if (s == *name)
        return false;
    char *end = s;
    while (*s == ' ' || *s == '\t')
        s++;
    if (*s)
        return false;
    *end = 0;
    return true;
}

/* The parameter list after an entity directive: `"type name" value` or
 * `"type name" [ values ]`, repeated; it ends at the first token that is not a
 * quoted string. */
mc_status pbrt_parse_params(parser *p)
{
    char show[64];
    pbrt_params_clear(p);
    for (;;) {
        token t;
        mc_status s = pbrt_peek(p, &t);
        if (s)
            return s;
        if (t.kind != TOK_STRING)
            return MC_OK;
        pbrt_lex(p, &t);
        if (p->n_params == MAX_PARAMS)
            return pbrt_fail_pos(p, t.line, t.col, "more than %d parameters in one directive",
                                 MAX_PARAMS);
        param q = {0};
        q.line = t.line;
        q.col = t.col;
        char decl[64];
        pbrt_tok_show(&t, decl);
        if (!split_decl((char *)t.text, &q.type_name, &q.name))
            return pbrt_fail_pos(p, t.line, t.col,
                                 "parameter \"%s\" must be declared as \"TYPE NAME\", e.g. \"float "
                                 "radius\"",
                                 decl);
        int k = 0;
        while (param_types[k].name && strcmp(param_types[k].name, q.type_name))
            k++;
        if (!param_types[k].name)
            return pbrt_fail_pos(p, t.line, t.col, "unknown parameter type '%s' in \"%s %s\"",
                                 q.type_name, q.type_name, q.name);
        q.type = param_types[k].type;
        q.arity = param_types[k].arity;
        for (size_t i = 0; i < p->n_params; i++)
            if (!strcmp(p->params[i].name, q.name))
                return pbrt_fail_pos(p, t.line, t.col, "parameter '%s' is given twice", q.name);
        /* one block of MAX_PARAMS, so that pointers into it stay valid */
        if (!p->params && !(p->params = calloc(MAX_PARAMS, sizeof *p->params)))
            return pbrt_out_of_memory(p);
        p->params[p->n_params++] = q;
        param *qp = &p->params[p->n_params - 1];

        token v;
        if ((s = pbrt_lex(p, &v)))
            return s;
        if (v.kind == TOK_OPEN) {
            int oline = v.line, ocol = v.col;
            for (;;) {
                if ((s = pbrt_lex(p, &v)))
                    return s;
                if (v.kind == TOK_CLOSE)
                    break;
                if (v.kind == TOK_END)
                    return pbrt_fail_pos(p, oline, ocol,
                                         "the '[' here is not closed before the end of the file");
                if (v.kind == TOK_OPEN)
                    return pbrt_fail_pos(p, v.line, v.col,
                                         "'[' inside a value list (the '[' at "
                                         "%d:%d is not closed)",
                                         oline, ocol);
                if (v.kind == TOK_WORD && pbrt_find_directive(&v))
                    return pbrt_fail_pos(p, v.line, v.col,
                                         "missing ']': the '[' at %d:%d is not closed before %s",
                                         oline, ocol, pbrt_tok_show(&v, show));
                if ((s = add_value(p, qp, &v)))
                    return s;
            }
        } else if (v.kind == TOK_END || v.kind == TOK_CLOSE ||
                   (v.kind == TOK_WORD && pbrt_find_directive(&v))) {
            if (v.kind == TOK_CLOSE)
                return pbrt_fail_pos(p, v.line, v.col, "unexpected ']' (no '[' before it)");
            return pbrt_fail_pos(p, qp->line, qp->col, "parameter \"%s %s\" has no value",
                                 qp->type_name, qp->name);
        } else if ((s = add_value(p, qp, &v))) {
            return s;
        }
        size_t n = qp->n_nums + qp->n_strs;
        if (qp->type == PT_SPECTRUM && qp->n_nums && qp->n_nums % 2)
            return pbrt_fail_pos(
                p, qp->line, qp->col,
                "\"spectrum %s\" has %zu numbers; it takes (wavelength, value) pairs", qp->name,
                qp->n_nums);
        if (qp->arity > 1 && n % (size_t)qp->arity)
            return pbrt_fail_pos(p, qp->line, qp->col,
                                 "\"%s %s\" has %zu values; it takes a multiple of %d",
                                 qp->type_name, qp->name, n, qp->arity);
    }
}

param *pbrt_find_param(parser *p, const char *name)
{
    for (size_t i = 0; i < p->n_params; i++)
        if (!strcmp(p->params[i].name, name)) {
            p->params[i].used = true;
            return &p->params[i];
        }
    return NULL;
}

size_t pbrt_param_count(const param *q) { return q->n_nums + q->n_strs; }

/* The parameter must have type t (or t2, when t2 != t). */
static mc_status want_type(parser *p, const param *q, ptype t, ptype t2, const char *expect)
{
    if (q->type == t || q->type == t2)
        return MC_OK;
    return pbrt_fail_pos(p, q->line, q->col, "parameter '%s' must be %s, not %s", q->name, expect,
                         q->type_name);
}

static mc_status want_one(parser *p, const param *q)
{
    size_t n = pbrt_param_count(q) / (size_t)(q->arity > 1 ? q->arity : 1);
    if (n == 1)
        return MC_OK;
    return pbrt_fail_pos(p, q->line, q->col, "\"%s %s\" takes one value, got %zu", q->type_name,
                         q->name, n);
}

/* A value out of its range: at the value's position. */
static mc_status range_error(parser *p, const param *q, double x, const char *range)
{
    char a[32];
    mc_format_real(a, sizeof a, x);
    return pbrt_fail_pos(p, q->vline, q->vcol, "\"%s %s\" is %s; it must be %s", q->type_name,
                         q->name, a, range);
}


/* A float parameter (or a constant float texture when tex is true). */
mc_status pbrt_get_float(parser *p, const char *name, double def, bool tex, double *out,
                         const param **where)
{
    param *q = pbrt_find_param(p, name);
    if (where)
        *where = q;
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if (tex && q->type == PT_TEXTURE) {
        if ((s = want_one(p, q)))
            return s;
        double v[3];
        if ((s = pbrt_texture_value(p, q, true, v)))
            return s;
        *out = v[0];
        return MC_OK;
    }
    if ((s = want_type(p, q, PT_FLOAT, PT_FLOAT, tex ? "float or texture" : "float")) ||
        (s = want_one(p, q)))
        return s;
    *out = q->nums[0];
    return MC_OK;
}

mc_status pbrt_get_float_range(parser *p, const char *name, double def, double lo, double hi,
                               int open, const char *range, double *out)
{
    const param *q;
    mc_status s = pbrt_get_float(p, name, def, false, out, &q);
    if (s || !q)
        return s;
    double x = *out;
    if (x < lo || x > hi || ((open & OPEN_LO) && x == lo) || ((open & OPEN_HI) && x == hi))
        return range_error(p, q, x, range);
    return MC_OK;
}

mc_status pbrt_get_int(parser *p, const char *name, int def, int lo, int hi, const char *range,
                       int *out)
{
    param *q = pbrt_find_param(p, name);
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if ((s = want_type(p, q, PT_INT, PT_INT, "integer")) || (s = want_one(p, q)))
        return s;
    if (q->nums[0] < lo || q->nums[0] > hi)
        return range_error(p, q, q->nums[0], range);
    *out = (int)q->nums[0];
    return MC_OK;
}

mc_status pbrt_get_bool(parser *p, const char *name, bool def, bool *out)
{
    param *q = pbrt_find_param(p, name);
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if ((s = want_type(p, q, PT_BOOL, PT_BOOL, "bool")) || (s = want_one(p, q)))
        return s;
    *out = q->nums[0] != 0;
    return MC_OK;
}

mc_status pbrt_get_string(parser *p, const char *name, const char **out, const param **where)
{
    param *q = pbrt_find_param(p, name);
    if (where)
        *where = q;
    *out = NULL;
    if (!q)
        return MC_OK;
    mc_status s;
    if ((s = want_type(p, q, PT_STRING, PT_STRING, "string")) || (s = want_one(p, q)))
        return s;
    *out = q->strs[0];
    return MC_OK;
}

mc_status pbrt_get_point3(parser *p, const char *name, mc_vec3 def, mc_vec3 *out)
{
    param *q = pbrt_find_param(p, name);
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if ((s = want_type(p, q, PT_POINT3, PT_POINT3, "point3")) || (s = want_one(p, q)))
        return s;
    *out = mc_vec3_make(q->nums[0], q->nums[1], q->nums[2]);
    return MC_OK;
}

/* Named spectra of pbrt-v4 that a conductor takes, as rgb (eta, k) at about
 * 650, 550 and 450 nm (the values that renderers with rgb conductors commonly
 * use, from the measured data pbrt ships). */
static const struct {
    const char *name;
    double rgb[3];
} named_spectra[] = {
    {"metal-Ag-eta", {0.15943, 0.14512, 0.13547}}, {"metal-Ag-k", {3.92910, 3.19000, 2.38080}},
    {"metal-Al-eta", {1.65740, 0.88036, 0.52122}}, {"metal-Al-k", {9.22380, 6.26950, 4.83700}},
    {"metal-Au-eta", {0.18299, 0.42108, 1.37340}}, {"metal-Au-k", {3.42420, 2.34590, 1.77040}},
    {"metal-Cu-eta", {0.27105, 0.67693, 1.31640}}, {"metal-Cu-k", {3.60920, 2.62480, 2.29210}},
    {NULL, {0, 0, 0}},
};


/* A spectrum parameter as rgb: "rgb", a named "spectrum" (metals), or a
 * constant texture when tex is true. *given tells whether it was there. */
mc_status pbrt_get_rgb(parser *p, const char *name, const double def[3], spectrum_kind kind,
                       bool tex, double out[3], bool *given)
{
    param *q = pbrt_find_param(p, name);
    if (given)
        *given = q != NULL;
    if (!q) {
        memcpy(out, def, 3 * sizeof *out);
        return MC_OK;
    }
    mc_status s;
    if (q->type == PT_BLACKBODY)
        return pbrt_fail_pos(p, q->line, q->col,
                             "\"blackbody %s\" is not supported: give the color as \"rgb %s\"",
                             q->name, q->name);
    if (q->type == PT_SPECTRUM) {
        if (q->n_nums)
            return pbrt_fail_pos(p, q->line, q->col,
                                 "sampled spectra (\"spectrum %s\" with wavelength pairs) are not "
                                 "supported: give the color as \"rgb %s\"",
                                 q->name, q->name);
        if ((s = want_one(p, q)))
            return s;
        for (int i = 0; named_spectra[i].name; i++)
            if (!strcmp(named_spectra[i].name, q->strs[0])) {
                if (kind != SPEC_UNBOUNDED)
                    break;
                memcpy(out, named_spectra[i].rgb, 3 * sizeof *out);
                return MC_OK;
            }
        char show[64];
        snprintf(show, sizeof show, "%.40s", q->strs[0]);
        return pbrt_fail_pos(p, q->vline, q->vcol,
                             "the named spectrum \"%s\" is not supported here (supported: "
                             "metal-{Ag,Al,Au,Cu}-{eta,k} for a conductor's eta and k)",
                             show);
    }
    if (tex && q->type == PT_TEXTURE) {
        if ((s = want_one(p, q)))
            return s;
        return pbrt_texture_value(p, q, false, out);
    }
    if ((s = want_type(p, q, PT_RGB, PT_RGB,
                       tex ? "rgb, spectrum or texture" : "rgb or spectrum")) ||
        (s = want_one(p, q)))
        return s;
    for (int c = 0; c < 3; c++) {
        double x = q->nums[c];
        if (kind == SPEC_ALBEDO && (x < 0 || x > 1))
            return range_error(p, q, x, "in [0, 1] (a reflectance)");
        if (kind != SPEC_ALBEDO && x < 0)
            return range_error(p, q, x, "at least 0");
        out[c] = x;
    }
    return MC_OK;
}

/* The numbers of an array parameter (P, indices, N, uv). */
mc_status pbrt_get_array(parser *p, const char *name, ptype t, ptype t2, const char *expect,
                         const param **out)
{
    param *q = pbrt_find_param(p, name);
    *out = q;
    if (!q)
        return MC_OK;
    return want_type(p, q, t, t2, expect);
}


/* After a directive has read what it needs: every other parameter is ignored
 * by a rule, or an error. `what` names the directive, e.g. `Shape "sphere"`. */
mc_status pbrt_check_unused(parser *p, const char *what, const param_rule *rules)
{
    for (size_t i = 0; i < p->n_params; i++) {
        param *q = &p->params[i];
        if (q->used)
            continue;
        const param_rule *r = rules;
        while (r && r->name && strcmp(r->name, q->name))
            r++;
        if (r && r->name && r->harmless) {
            pbrt_warn_pos(p, q->line, q->col, "%s: parameter \"%s\" is ignored (%s)", what, q->name,
                          r->why);
            continue;
        }
        if (r && r->name)
            return pbrt_fail_pos(p, q->line, q->col, "%s: parameter \"%s\" is not supported (%s)",
                                 what, q->name, r->why);
        return pbrt_fail_pos(p, q->line, q->col, "%s has no parameter \"%s %s\"", what,
                             q->type_name, q->name);
    }
    return MC_OK;
}
