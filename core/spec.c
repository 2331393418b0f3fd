/* spec.c: parser and typed accessors for `name:key=value,...` specs (spec.h). */
#include "spec.h"

#include <assert.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void *xrealloc(void *p, size_t n)
{
    void *q = realloc(p, n ? n : 1);
    if (!q) {
        fputs("mcvar: out of memory\n", stderr);
        abort();
    }
    return q;
}

static char *dup_range(const char *s, size_t n)
{
    char *r = xrealloc(NULL, n + 1);
    memcpy(r, s, n);
    r[n] = '\0';
    return r;
}

static bool is_blank(char c) { return c == ' ' || c == '\t'; }

/* The next item: characters up to one of ",[]=" or the end, blanks trimmed. */
static const char *scan_item(const char *p, char **item)
{
    while (is_blank(*p))
        p++;
    const char *start = p;
    while (*p && !strchr(",[]=", *p))
        p++;
    const char *end = p;
    while (end > start && is_blank(end[-1]))
        end--;
    *item = dup_range(start, (size_t)(end - start));
    return p;
}

mc_status mc_spec_parse(const char *text, mc_spec *spec, mc_error *err)
{
    memset(spec, 0, sizeof *spec);
    spec->text = dup_range(text, strlen(text));
    const char *colon = strchr(text, ':');
    size_t name_len = colon ? (size_t)(colon - text) : strlen(text);
    spec->name = dup_range(text, name_len);
    if (name_len == 0)
        return mc_error_set(err, MC_EUSAGE, "spec '%s': empty name", text);
    for (size_t i = 0; i < name_len; i++)
        if (strchr(",[]= \t", text[i]))
            return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: unexpected '%c' in the name", text,
                                i + 1, text[i]);
    if (!colon)
        return MC_OK;

    const char *p = colon + 1;
    for (;;) {
        while (is_blank(*p))
            p++;
        size_t column = (size_t)(p - text) + 1;
        char *key;
        p = scan_item(p, &key);
        spec->params = xrealloc(spec->params, (spec->count + 1) * sizeof *spec->params);
        mc_spec_param *param = &spec->params[spec->count++];
        memset(param, 0, sizeof *param);
        param->key = key;
        param->column = column;
        if (!*key)
            return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: expected a key", text, column);
        if (*p != '=')
            return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: expected '=' after key '%s'",
                                text, (size_t)(p - text) + 1, key);
        for (size_t i = 0; i + 1 < spec->count; i++)
            if (!strcmp(spec->params[i].key, key))
                return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: key '%s' given twice", text,
                                    column, key);
        p++;
        while (is_blank(*p))
            p++;
        if (*p == '[') {
            param->is_vector = true;
            p++;
            for (;;) {
                char *item;
                size_t item_col = (size_t)(p - text) + 1;
                p = scan_item(p, &item);
                param->items = xrealloc(param->items, (param->count + 1) * sizeof(char *));
                param->items[param->count++] = item;
                if (!*item)
                    return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: empty item in '%s'", text,
                                        item_col, key);
                if (*p == ',') {
                    p++;
                    continue;
                }
                if (*p == ']') {
                    p++;
                    break;
                }
                return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: expected ',' or ']' in '%s'",
                                    text, (size_t)(p - text) + 1, key);
            }
            while (is_blank(*p))
                p++;
        } else {
            char *item;
            size_t item_col = (size_t)(p - text) + 1;
            p = scan_item(p, &item);
            param->items = xrealloc(NULL, sizeof(char *));
            param->items[0] = item;
            param->count = 1;
            if (!*item)
                return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: key '%s' has no value", text,
                                    item_col, key);
        }
        if (*p == '\0')
            return MC_OK;
        if (*p != ',')
            return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: expected ',' after the value of '%s'",
                                text, (size_t)(p - text) + 1, key);
        p++;
    }
}

void mc_spec_free(mc_spec *spec)
{
    if (!spec)
        return;
    for (size_t i = 0; i < spec->count; i++) {
        for (size_t j = 0; j < spec->params[i].count; j++)
            free(spec->params[i].items[j]);
        free(spec->params[i].items);
        free(spec->params[i].key);
    }
    free(spec->params);
    free(spec->name);
    free(spec->text);
    memset(spec, 0, sizeof *spec);
}

const mc_spec_param *mc_spec_find(const mc_spec *spec, const char *key)
{
    for (size_t i = 0; i < spec->count; i++)
        if (!strcmp(spec->params[i].key, key))
            return &spec->params[i];
    return NULL;
}

mc_status mc_spec_check_keys(const mc_spec *spec, const mc_param *params, const char *what,
                             mc_error *err)
{
    for (size_t i = 0; i < spec->count; i++) {
        bool known = false;
        for (const mc_param *p = params; p && p->key; p++)
            known = known || !strcmp(p->key, spec->params[i].key);
        if (known)
            continue;
        mc_strbuf keys = {0};
        for (const mc_param *p = params; p && p->key; p++)
            mc_strbuf_printf(&keys, "%s%s", keys.len ? ", " : "", p->key);
        mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: unknown key '%s' for %s (%s%s)", spec->text,
                     spec->params[i].column, spec->params[i].key, what,
                     keys.len ? "keys: " : "it takes no keys", keys.len ? keys.data : "");
        mc_strbuf_free(&keys);
        return MC_EUSAGE;
    }
    return MC_OK;
}

void mc_spec_name_of(const char *spec, char *buf, size_t size)
{
    size_t len = strcspn(spec, ":");
    if (len >= size)
        len = size - 1;
    memcpy(buf, spec, len);
    buf[len] = '\0';
}

bool mc_spec_named(const char *spec, const char *name)
{
    size_t len = strlen(name);
    return !strncmp(spec, name, len) && (spec[len] == '\0' || spec[len] == ':');
}

bool mc_parse_real(const char *s, double *out)
{
    if (!*s)
        return false;
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (*end || errno == ERANGE || !isfinite(x))
        return false;
    *out = x;
    return true;
}

static mc_status bad_value(const mc_spec *spec, const mc_spec_param *p, const char *why,
                           mc_error *err)
{
    return mc_error_set(err, MC_EUSAGE, "spec '%s':%zu: %s '%s' %s", spec->text, p->column,
                        "key", p->key, why);
}

static mc_status parse_checked(const mc_spec *spec, const mc_spec_param *p, const char *item,
                               double lo, double hi, double *out, mc_error *err)
{
    double x;
    if (!mc_parse_real(item, &x)) {
        char why[256];
        snprintf(why, sizeof why, "needs a finite number, not '%s'", item);
        return bad_value(spec, p, why, err);
    }
    if (!(x >= lo && x <= hi)) {
        char why[256], a[32], b[32];
        mc_format_real(a, sizeof a, lo);
        mc_format_real(b, sizeof b, hi);
        snprintf(why, sizeof why, "is %s, out of range [%s, %s]", item, a, b);
        return bad_value(spec, p, why, err);
    }
    *out = x;
    return MC_OK;
}

mc_status mc_spec_real(const mc_spec *spec, const char *key, double def, double lo, double hi,
                       double *out, mc_error *err)
{
    const mc_spec_param *p = mc_spec_find(spec, key);
    if (!p) {
        *out = def;
        return MC_OK;
    }
    if (p->is_vector)
        return bad_value(spec, p, "takes one number, not a vector", err);
    return parse_checked(spec, p, p->items[0], lo, hi, out, err);
}

mc_status mc_spec_int(const mc_spec *spec, const char *key, long def, long lo, long hi, long *out,
                      mc_error *err)
{
    const mc_spec_param *p = mc_spec_find(spec, key);
    if (!p) {
        *out = def;
        return MC_OK;
    }
    if (p->is_vector)
        return bad_value(spec, p, "takes one integer, not a vector", err);
    char *end;
    errno = 0;
    long v = strtol(p->items[0], &end, 10);
    if (*end || errno == ERANGE || end == p->items[0]) {
        char why[256];
        snprintf(why, sizeof why, "needs an integer, not '%s'", p->items[0]);
        return bad_value(spec, p, why, err);
    }
    if (v < lo || v > hi) {
        char why[256];
        snprintf(why, sizeof why, "is %ld, out of range [%ld, %ld]", v, lo, hi);
        return bad_value(spec, p, why, err);
    }
    *out = v;
    return MC_OK;
}

mc_status mc_spec_reals(const mc_spec *spec, const char *key, size_t d, double def, double lo,
                        double hi, double *out, mc_error *err)
{
    const mc_spec_param *p = mc_spec_find(spec, key);
    if (!p) {
        for (size_t i = 0; i < d; i++)
            out[i] = def;
        return MC_OK;
    }
    if (p->is_vector && p->count != d) {
        char why[256];
        snprintf(why, sizeof why, "has %zu items; it needs %zu (or one number, broadcast)",
                 p->count, d);
        return bad_value(spec, p, why, err);
    }
    for (size_t i = 0; i < d; i++) {
        mc_status s = parse_checked(spec, p, p->items[p->is_vector ? i : 0], lo, hi, &out[i], err);
        if (s)
            return s;
    }
    return MC_OK;
}

mc_status mc_spec_word(const mc_spec *spec, const char *key, const char *def,
                       const char *const *choices, const char **out, mc_error *err)
{
    const mc_spec_param *p = mc_spec_find(spec, key);
    if (!p) {
        *out = def;
        return MC_OK;
    }
    if (p->is_vector)
        return bad_value(spec, p, "takes one word, not a vector", err);
    if (choices) {
        bool ok = false;
        for (const char *const *c = choices; *c; c++)
            ok = ok || !strcmp(*c, p->items[0]);
        if (!ok) {
            mc_strbuf sb = {0};
            mc_strbuf_printf(&sb, "is '%s'; it must be one of:", p->items[0]);
            for (const char *const *c = choices; *c; c++)
                mc_strbuf_printf(&sb, " %s", *c);
            mc_status s = bad_value(spec, p, sb.data, err);
            mc_strbuf_free(&sb);
            return s;
        }
    }
    *out = p->items[0];
    return MC_OK;
}

mc_status mc_spec_words(const mc_spec *spec, const char *key, char *const **items, size_t *count,
                        mc_error *err)
{
    (void)err;
    const mc_spec_param *p = mc_spec_find(spec, key);
    *items = p ? p->items : NULL;
    *count = p ? p->count : 0;
    return MC_OK;
}

mc_status mc_spec_real_list(const mc_spec *spec, const char *key, double lo, double hi,
                            double **out, size_t *count, mc_error *err)
{
    const mc_spec_param *p = mc_spec_find(spec, key);
    *out = NULL;
    *count = 0;
    if (!p)
        return MC_OK;
    double *v = xrealloc(NULL, p->count * sizeof *v);
    for (size_t i = 0; i < p->count; i++) {
        mc_status s = parse_checked(spec, p, p->items[i], lo, hi, &v[i], err);
        if (s) {
            free(v);
            return s;
        }
    }
    *out = v;
    *count = p->count;
    return MC_OK;
}

void mc_format_real(char *buf, size_t size, double x)
{
    assert(size >= 32);
    if (x == floor(x) && fabs(x) < 1e15) { /* integers without an exponent: 20, not 2e+01 */
        snprintf(buf, size, "%.0f", x);
        return;
    }
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            return;
    }
}

void mc_strbuf_printf(mc_strbuf *sb, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    assert(n >= 0);
    if (sb->len + (size_t)n + 1 > sb->cap) {
        sb->cap = 2 * (sb->len + (size_t)n + 1);
        sb->data = xrealloc(sb->data, sb->cap);
    }
    va_start(ap, fmt);
    vsnprintf(sb->data + sb->len, sb->cap - sb->len, fmt, ap);
    va_end(ap);
    sb->len += (size_t)n;
}

void mc_strbuf_real(mc_strbuf *sb, double x)
{
    char buf[40];
    mc_format_real(buf, sizeof buf, x);
    mc_strbuf_printf(sb, "%s", buf);
}

void mc_strbuf_reals(mc_strbuf *sb, const double *x, size_t n, bool broadcast)
{
    bool all_equal = true;
    for (size_t i = 1; i < n; i++)
        all_equal = all_equal && x[i] == x[0];
    if (broadcast && all_equal && n > 0) {
        mc_strbuf_real(sb, x[0]);
        return;
    }
    mc_strbuf_printf(sb, "[");
    for (size_t i = 0; i < n; i++) {
        if (i)
            mc_strbuf_printf(sb, ",");
        mc_strbuf_real(sb, x[i]);
    }
    mc_strbuf_printf(sb, "]");
}

char *mc_strbuf_take(mc_strbuf *sb)
{
    char *s = sb->data;
    if (!s) {
        s = xrealloc(NULL, 1);
        s[0] = '\0';
    }
    memset(sb, 0, sizeof *sb);
    return s;
}

void mc_strbuf_free(mc_strbuf *sb)
{
    free(sb->data);
    memset(sb, 0, sizeof *sb);
}
