/* bounds_file.c: reading and writing the bounds file (bounds_file.h), RFC 4180
 * CSV with `#` comments; every error says FILE:LINE:COL. */
#include "reports/bounds_file.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/file.h"
#include "core/pareto.h"
#include "core/spec.h"
#include "reports/csv.h"

const char mc_bounds_header[] =
    "kind,integrand,estimator,other,n,replicates,seed,variance_bound,baseline_variance,"
    "baseline_replicates,kurtosis,other_kurtosis,tail_class,pareto_k";

/* Files from before the tail columns have the first 12 and read as light. */
enum { BOUNDS_COLUMNS = 14, BOUNDS_COLUMNS_WITHOUT_TAIL = 12 };

static char *dup_string(const char *s)
{
    size_t len = strlen(s) + 1;
    char *d = malloc(len);
    if (d)
        memcpy(d, s, len);
    return d;
}

void mc_bounds_free(mc_bounds *b)
{
    if (!b)
        return;
    for (size_t i = 0; i < b->count; i++) {
        free(b->items[i].integrand);
        free(b->items[i].estimator);
        free(b->items[i].other);
    }
    free(b->items);
    b->items = NULL;
    b->count = 0;
}

/* Reading ----------------------------------------------------------------- */

typedef struct bounds_reader {
    const char *path;
    const char *p;
    int line, col;
    size_t columns; /* the header's */
} bounds_reader;

typedef struct record {
    char *fields[BOUNDS_COLUMNS + 1];
    int cols[BOUNDS_COLUMNS + 1];
    size_t count;
    int line;
} record;

static void record_clear(record *rec)
{
    for (size_t i = 0; i < rec->count; i++)
        free(rec->fields[i]);
    rec->count = 0;
}

static void advance(bounds_reader *r)
{
    if (*r->p == '\n') {
        r->line++;
        r->col = 1;
    } else {
        r->col++;
    }
    r->p++;
}

/* Skip comment lines and blank lines at the start of a record. */
static void skip_comments(bounds_reader *r)
{
    for (;;) {
        if (*r->p == '#') {
            while (*r->p && *r->p != '\n')
                advance(r);
        }
        if (*r->p == '\r' && r->p[1] == '\n')
            advance(r);
        if (*r->p == '\n') {
            advance(r);
            continue;
        }
        return;
    }
}

/* One RFC 4180 record; *eof when there is none left. */
static mc_status read_record(bounds_reader *r, record *rec, bool *eof, mc_error *err)
{
    skip_comments(r);
    *eof = *r->p == '\0';
    rec->count = 0;
    rec->line = r->line;
    if (*eof)
        return MC_OK;
    for (;;) {
        int line = r->line, col = r->col;
        mc_strbuf field = {0};
        mc_strbuf_printf(&field, "%s", "");
        if (*r->p == '"') {
            advance(r);
            for (;;) {
                if (*r->p == '\0') {
                    mc_strbuf_free(&field);
                    return mc_error_set(err, MC_EUSAGE, "%s:%d:%d: unterminated quoted field",
                                        r->path, line, col);
                }
                if (*r->p == '"' && r->p[1] != '"')
                    break;
                if (*r->p == '"')
                    advance(r);
                mc_strbuf_printf(&field, "%c", *r->p);
                advance(r);
            }
            advance(r);
            if (*r->p && *r->p != ',' && *r->p != '\n' && *r->p != '\r') {
                mc_strbuf_free(&field);
                return mc_error_set(err, MC_EUSAGE,
                                    "%s:%d:%d: a comma or the end of the line must follow a "
                                    "quoted field",
                                    r->path, r->line, r->col);
            }
        } else {
            while (*r->p && *r->p != ',' && *r->p != '\n' && *r->p != '\r') {
                if (*r->p == '"') {
                    mc_strbuf_free(&field);
                    return mc_error_set(err, MC_EUSAGE,
                                        "%s:%d:%d: a quote inside an unquoted field (quote the "
                                        "whole field and double the quote)",
                                        r->path, r->line, r->col);
                }
                mc_strbuf_printf(&field, "%c", *r->p);
                advance(r);
            }
        }
        if (rec->count == BOUNDS_COLUMNS) {
            mc_strbuf_free(&field);
            return mc_error_set(err, MC_EUSAGE, "%s:%d:%d: more than %d fields (the header has %d)",
                                r->path, line, col, BOUNDS_COLUMNS, BOUNDS_COLUMNS);
        }
        rec->cols[rec->count] = col;
        rec->fields[rec->count++] = mc_strbuf_take(&field);
        if (*r->p == ',') {
            advance(r);
            continue;
        }
        if (*r->p == '\r')
            advance(r);
        if (*r->p == '\n')
            advance(r);
        return MC_OK;
    }
}

static mc_status field_error(const bounds_reader *r, const record *rec, size_t i, mc_error *err,
                             const char *what)
{
    static const char *const names[BOUNDS_COLUMNS] = {
        "kind", "integrand", "estimator", "other", "n", "replicates", "seed", "variance_bound",
        "baseline_variance", "baseline_replicates", "kurtosis", "other_kurtosis", "tail_class",
        "pareto_k"};
    return mc_error_set(err, MC_EUSAGE, "%s:%d:%d: %s: %s ('%s')", r->path, rec->line,
                        rec->cols[i], names[i], what, rec->fields[i]);
}

/* An optional real: empty gives def. */
static bool parse_optional_real(const char *s, double def, double *out)
{
    if (!*s) {
        *out = def;
        return true;
    }
    return mc_parse_real(s, out);
}

static mc_status parse_bound(const bounds_reader *r, const record *rec, mc_bound *b,
                             mc_error *err)
{
    char *const *f = rec->fields;
    *b = (mc_bound){.line = rec->line, .variance_bound = NAN, .baseline_variance = NAN,
                    .tail_class = MC_TAIL_LIGHT, .pareto_k = NAN};
    for (size_t i = 0; i < 3 && i + 1 < rec->count; i++)
        b->column[i] = rec->cols[i + 1];
    if (rec->count != r->columns)
        return mc_error_set(err, MC_EUSAGE, "%s:%d:%d: %zu fields, the header has %zu", r->path,
                            rec->line, rec->cols[rec->count - 1], rec->count, r->columns);
    if (!strcmp(f[0], "variance"))
        b->kind = MC_BOUND_VARIANCE;
    else if (!strcmp(f[0], "ordering"))
        b->kind = MC_BOUND_ORDERING;
    else
        return field_error(r, rec, 0, err, "must be 'variance' or 'ordering'");
    for (size_t i = 1; i <= 3; i++) {
        if (i == 3 && b->kind == MC_BOUND_VARIANCE) {
            if (*f[3])
                return field_error(r, rec, 3, err, "must be empty on a variance row");
            continue;
        }
        if (!*f[i])
            return field_error(r, rec, i, err, "a spec is required");
        mc_spec spec;
        mc_error spec_err;
        mc_status s = mc_spec_parse(f[i], &spec, &spec_err);
        mc_spec_free(&spec);
        if (s)
            return field_error(r, rec, i, err, spec_err.msg);
    }
    if (!mc_parse_u64(f[4], &b->n) || b->n < 1)
        return field_error(r, rec, 4, err, "must be a whole number >= 1");
    if (!mc_parse_u64(f[5], &b->replicates) || b->replicates < 2)
        return field_error(r, rec, 5, err, "must be a whole number >= 2");
    if (!mc_parse_u64(f[6], &b->seed))
        return field_error(r, rec, 6, err, "must be a whole number");
    if (b->kind == MC_BOUND_VARIANCE) {
        if (!mc_parse_real(f[7], &b->variance_bound) || !(b->variance_bound > 0.0))
            return field_error(r, rec, 7, err, "must be a finite number > 0");
        if (!parse_optional_real(f[8], NAN, &b->baseline_variance) ||
            (!isnan(b->baseline_variance) && b->baseline_variance < 0.0))
            return field_error(r, rec, 8, err, "must be empty or a number >= 0");
        if (*f[9] && !mc_parse_u64(f[9], &b->baseline_replicates))
            return field_error(r, rec, 9, err, "must be empty or a whole number");
        if (*f[11])
            return field_error(r, rec, 11, err, "must be empty on a variance row");
    } else {
        for (size_t i = 7; i <= 9; i++)
            if (*f[i])
                return field_error(r, rec, i, err, "must be empty on an ordering row");
    }
    /* Excess kurtosis is at least -2 for any distribution. */
    if (!parse_optional_real(f[10], 0.0, &b->kurtosis) || b->kurtosis < -2.0)
        return field_error(r, rec, 10, err, "must be empty or a number >= -2");
    if (!parse_optional_real(f[11], 0.0, &b->other_kurtosis) || b->other_kurtosis < -2.0)
        return field_error(r, rec, 11, err, "must be empty or a number >= -2");
    if (rec->count == BOUNDS_COLUMNS) {
        bool variance = b->kind == MC_BOUND_VARIANCE;
        int c = -1;
        for (int k = MC_TAIL_LIGHT; k <= MC_TAIL_INFINITE; k++)
            if (!strcmp(f[12], mc_tail_class_name((mc_tail_class)k)))
                c = k;
        if (*f[12] && (c < 0 || !variance))
            return field_error(r, rec, 12, err,
                               variance ? "must be empty, 'light', 'heavy' or 'infinite'"
                                        : "must be empty on an ordering row");
        b->tail_class = c < 0 ? MC_TAIL_LIGHT : (mc_tail_class)c;
        if (*f[13] && (!variance || !mc_parse_real(f[13], &b->pareto_k)))
            return field_error(r, rec, 13, err,
                               variance ? "must be empty or a finite number"
                                        : "must be empty on an ordering row");
        if (b->tail_class != MC_TAIL_LIGHT && !isfinite(b->pareto_k))
            return field_error(r, rec, 13, err, "a heavy or infinite tail needs its k-hat");
    }
    b->integrand = dup_string(f[1]);
    b->estimator = dup_string(f[2]);
    b->other = b->kind == MC_BOUND_ORDERING ? dup_string(f[3]) : NULL;
    if (!b->integrand || !b->estimator || (b->kind == MC_BOUND_ORDERING && !b->other))
        return mc_error_set(err, MC_EIO, "out of memory");
    return MC_OK;
}

static bool same_target(const mc_bound *a, const mc_bound *b)
{
    return a->kind == b->kind && a->n == b->n && !strcmp(a->integrand, b->integrand) &&
           !strcmp(a->estimator, b->estimator) &&
           (a->kind == MC_BOUND_VARIANCE || !strcmp(a->other, b->other));
}

static char *read_text(const char *path, mc_error *err)
{
    mc_file_text text;
    if (mc_read_file(path, &text, err))
        return NULL;
    if (text.nul < text.size) {
        size_t line, col;
        mc_text_position(text.data, text.nul, &line, &col);
        mc_error_set(err, MC_EUSAGE, "%s:%zu:%zu: a NUL byte: not a text file", path, line, col);
        free(text.data);
        return NULL;
    }
    return text.data;
}

mc_status mc_bounds_read(const char *path, mc_bounds *out, mc_error *err)
{
    *out = (mc_bounds){0};
    char *text = read_text(path, err);
    if (!text)
        return MC_EUSAGE;
    bounds_reader r = {.path = path, .p = text, .line = 1, .col = 1};
    record rec = {0};
    bool eof;
    mc_status s = read_record(&r, &rec, &eof, err);
    if (!s && eof)
        s = mc_error_set(err, MC_EUSAGE, "%s:1:1: empty: the header row is missing (%s)", path,
                         mc_bounds_header);
    if (!s) {
        /* The header, field by field, so the message points at the first difference. */
        const char *expect = mc_bounds_header;
        r.columns = rec.count == BOUNDS_COLUMNS_WITHOUT_TAIL ? BOUNDS_COLUMNS_WITHOUT_TAIL
                                                              : BOUNDS_COLUMNS;
        for (size_t i = 0; i < r.columns && !s; i++) {
            size_t len = strcspn(expect, ",");
            if (i >= rec.count || strlen(rec.fields[i]) != len ||
                strncmp(rec.fields[i], expect, len))
                s = mc_error_set(err, MC_EUSAGE, "%s:%d:%d: the header must be '%s'", path,
                                 rec.line, i < rec.count ? rec.cols[i] : 1, mc_bounds_header);
            expect += len + (expect[len] == ',');
        }
        if (!s && rec.count != r.columns)
            s = mc_error_set(err, MC_EUSAGE, "%s:%d:%d: the header must be '%s'", path, rec.line,
                             rec.cols[rec.count - 1], mc_bounds_header);
    }
    record_clear(&rec);
    while (!s) {
        s = read_record(&r, &rec, &eof, err);
        if (s || eof)
            break;
        mc_bound b;
        s = parse_bound(&r, &rec, &b, err);
        record_clear(&rec);
        if (s) {
            free(b.integrand);
            free(b.estimator);
            free(b.other);
            break;
        }
        for (size_t i = 0; i < out->count && !s; i++)
            if (same_target(&out->items[i], &b))
                s = mc_error_set(err, MC_EUSAGE, "%s:%d:1: the same bound as line %d", path,
                                 b.line, out->items[i].line);
        mc_bound *grown = s ? NULL : realloc(out->items, (out->count + 1) * sizeof *grown);
        if (!grown) {
            if (!s)
                s = mc_error_set(err, MC_EIO, "out of memory");
            free(b.integrand);
            free(b.estimator);
            free(b.other);
            break;
        }
        out->items = grown;
        out->items[out->count++] = b;
    }
    record_clear(&rec);
    free(text);
    return s;
}

/* Writing ----------------------------------------------------------------- */

/* A text field (mc_csv_write_field); NULL writes an empty field. */
static void put_text(FILE *f, const char *s)
{
    if (s)
        mc_csv_write_field(f, s);
}

static void put_real(FILE *f, double x)
{
    if (!isnan(x))
        fprintf(f, "%.17g", x);
}

mc_status mc_bounds_write(const char *path, const mc_bounds *b, const char *comment,
                          mc_error *err)
{
    char *tmp = NULL;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    for (const char *c = comment; c && *c;) {
        size_t len = strcspn(c, "\n");
        fprintf(f, "# %.*s\n", (int)len, c);
        c += len + (c[len] == '\n');
    }
    fprintf(f, "%s\n", mc_bounds_header);
    for (size_t i = 0; i < b->count; i++) {
        const mc_bound *x = &b->items[i];
        fputs(x->kind == MC_BOUND_VARIANCE ? "variance," : "ordering,", f);
        put_text(f, x->integrand);
        fputc(',', f);
        put_text(f, x->estimator);
        fputc(',', f);
        put_text(f, x->other);
        fprintf(f, ",%llu,%llu,%llu,", (unsigned long long)x->n,
                (unsigned long long)x->replicates, (unsigned long long)x->seed);
        put_real(f, x->variance_bound);
        fputc(',', f);
        put_real(f, x->baseline_variance);
        fputc(',', f);
        if (x->baseline_replicates)
            fprintf(f, "%llu", (unsigned long long)x->baseline_replicates);
        fputc(',', f);
        put_real(f, x->kurtosis);
        fputc(',', f);
        if (x->kind == MC_BOUND_ORDERING)
            put_real(f, x->other_kurtosis);
        fputc(',', f);
        if (x->kind == MC_BOUND_VARIANCE) {
            fputs(mc_tail_class_name(x->tail_class), f);
            fputc(',', f);
            put_real(f, x->pareto_k);
        } else {
            fputc(',', f);
        }
        fputc('\n', f);
    }
    return mc_atomic_commit(f, tmp, path, err);
}

mc_status mc_bounds_add(mc_bounds *out, const mc_bound *b, mc_error *err)
{
    mc_bound *grown = realloc(out->items, (out->count + 1) * sizeof *grown);
    if (!grown)
        return mc_error_set(err, MC_EIO, "out of memory");
    out->items = grown;
    mc_bound *x = &out->items[out->count];
    *x = *b;
    x->integrand = dup_string(b->integrand);
    x->estimator = dup_string(b->estimator);
    x->other = b->other ? dup_string(b->other) : NULL;
    out->count++;
    if (!x->integrand || !x->estimator || (b->other && !x->other))
        return mc_error_set(err, MC_EIO, "out of memory");
    return MC_OK;
}
