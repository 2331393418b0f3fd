/* csv.c: sweep.csv (csv.h). RFC 4180: fields with a comma, quote or newline
 * are quoted, quotes doubled; measurements %.17g, so a double reads back to the
 * same bits; NaN is written `nan`, infinities `inf` and `-inf` (pandas, R and
 * gnuplot read all three). */
#include "reports/csv.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/file.h"

const char mc_csv_header[] =
    "integrand,estimator,dim,n,replicates,seed,reference,mean,bias,bias_stderr,bias_t,"
    "variance,variance_lo,variance_hi,per_sample_variance,rmse,rel_rmse,ns_per_sample,"
    "efficiency,time_to_1pct_s,nonfinite,threads,"
    "kurtosis,max_weight,variance_unreliable,rays_camera,rays_shadow,rays_brdf,theory_slope,"
    "pareto_k";

/* The columns added last, newest last: files written before them end earlier
 * (at rays_brdf, or at theory_slope), and their rows read with the missing
 * ones NaN (unknown, not fitted). */
static const char *const late_columns[] = {",pareto_k", ",theory_slope"};

void mc_row_free(mc_row *row)
{
    if (!row)
        return;
    free(row->integrand);
    free(row->estimator);
    row->integrand = row->estimator = NULL;
}

void mc_csv_write_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

static void write_real(FILE *f, double x)
{
    if (isnan(x))
        fputs(",nan", f);
    else if (isinf(x))
        fputs(x > 0 ? ",inf" : ",-inf", f);
    else
        fprintf(f, ",%.17g", x);
}

void mc_csv_write_row(FILE *f, const mc_row *r)
{
    mc_csv_write_field(f, r->integrand);
    fputc(',', f);
    mc_csv_write_field(f, r->estimator);
    fprintf(f, ",%d,%llu,%llu,%llu", r->dim, (unsigned long long)r->n,
            (unsigned long long)r->replicates, (unsigned long long)r->seed);
    const double reals[] = {r->reference, r->mean, r->bias, r->bias_stderr, r->bias_t,
                            r->variance, r->variance_lo, r->variance_hi,
                            r->per_sample_variance, r->rmse, r->rel_rmse, r->ns_per_sample,
                            r->efficiency, r->time_to_1pct_s};
    for (size_t i = 0; i < sizeof reals / sizeof reals[0]; i++)
        write_real(f, reals[i]);
    fprintf(f, ",%llu,%d", (unsigned long long)r->nonfinite, r->threads);
    write_real(f, r->kurtosis);
    write_real(f, r->max_weight);
    fprintf(f, ",%d,%llu,%llu,%llu", r->variance_unreliable ? 1 : 0,
            (unsigned long long)r->rays_camera, (unsigned long long)r->rays_shadow,
            (unsigned long long)r->rays_brdf);
    write_real(f, r->theory_slope);
    write_real(f, r->pareto_k);
    fputc('\n', f);
}

mc_status mc_csv_write(const char *path, const mc_row *rows, size_t count, mc_error *err)
{
    char *tmp;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    fprintf(f, "%s\n", mc_csv_header);
    for (size_t i = 0; i < count; i++)
        mc_csv_write_row(f, &rows[i]);
    return mc_atomic_commit(f, tmp, path, err);
}

/* Reading ----------------------------------------------------------------- */

typedef struct csv_reader {
    const char *path;
    const char *p;
    int line, col;
} csv_reader;

/* One field into *out (caller frees); *end_of_line is set at a newline or EOF. */
static mc_status read_field(csv_reader *r, char **out, bool *end_of_line, mc_error *err)
{
    size_t cap = 32, len = 0;
    char *buf = malloc(cap);
    int start_col = r->col;
    bool quoted = *r->p == '"';
    if (quoted) {
        r->p++;
        r->col++;
    }
    for (;;) {
        char c = *r->p;
        if (quoted) {
            if (c == '\0') {
                free(buf);
                return mc_error_set(err, MC_EUSAGE, "%s:%d:%d: unterminated quoted field",
                                    r->path, r->line, start_col);
            }
            if (c == '"') {
                if (r->p[1] == '"') {
                    r->p++;
                    r->col++;
                } else {
                    r->p++;
                    r->col++;
                    quoted = false;
                    continue;
                }
            }
        } else if (c == ',' || c == '\n' || c == '\r' || c == '\0') {
            break;
        }
        if (len + 2 > cap)
            buf = realloc(buf, cap *= 2);
        buf[len++] = c;
        if (c == '\n') {
            r->line++;
            r->col = 0;
        }
        r->p++;
        r->col++;
    }
    buf[len] = '\0';
    *end_of_line = *r->p != ',';
    if (*r->p == ',') {
        r->p++;
        r->col++;
    } else {
        if (*r->p == '\r')
            r->p++;
        if (*r->p == '\n')
            r->p++;
        r->line++;
        r->col = 1;
    }
    *out = buf;
    return MC_OK;
}

static bool parse_double_field(const char *s, double *out)
{
    if (!strcmp(s, "nan") || !strcmp(s, "")) {
        *out = NAN;
        return true;
    }
    if (!strcmp(s, "inf")) {
        *out = INFINITY;
        return true;
    }
    if (!strcmp(s, "-inf")) {
        *out = -INFINITY;
        return true;
    }
    char *end;
    *out = strtod(s, &end);
    return *s && !*end;
}

enum { CSV_COLUMNS = 30 };

mc_status mc_csv_read(const char *path, mc_row **rows_out, size_t *count_out, mc_error *err)
{
    *rows_out = NULL;
    *count_out = 0;
    mc_file_text text;
    mc_status s = mc_read_file(path, &text, err);
    if (!s)
        s = mc_csv_parse(path, text.data, text.size, rows_out, count_out, err);
    free(text.data);
    return s;
}

mc_status mc_csv_parse(const char *path, const char *text, size_t len, mc_row **rows_out,
                       size_t *count_out, mc_error *err)
{
    *rows_out = NULL;
    *count_out = 0;
    if (strlen(text) != len) {
        size_t line, col;
        mc_text_position(text, strlen(text), &line, &col);
        return mc_error_set(err, MC_EUSAGE, "%s:%zu:%zu: a NUL byte; not a CSV file", path, line,
                            col);
    }
    size_t header_len = strlen(mc_csv_header);
    int columns = CSV_COLUMNS;
    for (size_t k = 0; k < sizeof late_columns / sizeof *late_columns; k++) {
        if (strncmp(text, mc_csv_header, header_len) == 0 && strchr("\r\n", text[header_len]))
            break;
        header_len -= strlen(late_columns[k]);
        columns--;
    }
    if (strncmp(text, mc_csv_header, header_len) != 0 ||
        !strchr("\r\n", text[header_len])) { /* strchr matches the final NUL too */
        size_t col = 0;
        while (text[col] && text[col] == mc_csv_header[col])
            col++;
        return mc_error_set(err, MC_EUSAGE,
                            "%s:1:%zu: not a sweep.csv header (expected: %s)", path, col + 1,
                            mc_csv_header);
    }
    csv_reader r = {path, text + header_len, 1, 1};
    if (*r.p == '\r')
        r.p++;
    if (*r.p == '\n')
        r.p++;
    r.line = 2;
    mc_row *rows = NULL;
    size_t count = 0, rows_cap = 0;
    mc_status status = MC_OK;
    while (*r.p && !status) {
        mc_row row = {.theory_slope = NAN, .pareto_k = NAN};
        int line = r.line;
        bool eol = false;
        for (int c = 0; c < columns && !status; c++) {
            int col = r.col;
            if (eol) {
                status = mc_error_set(err, MC_EUSAGE, "%s:%d:%d: %d fields; a row has %d",
                                      path, line, col, c, columns);
                break;
            }
            char *field = NULL;
            status = read_field(&r, &field, &eol, err);
            if (status)
                break;
            bool ok = true;
            double x = 0;
            uint64_t u = 0;
            switch (c) {
            case 0: row.integrand = field; field = NULL; break;
            case 1: row.estimator = field; field = NULL; break;
            case 2: ok = mc_parse_u64(field, &u); row.dim = (int)u; break;
            case 3: ok = mc_parse_u64(field, &row.n); break;
            case 4: ok = mc_parse_u64(field, &row.replicates); break;
            case 5: ok = mc_parse_u64(field, &row.seed); break;
            case 20: ok = mc_parse_u64(field, &row.nonfinite); break;
            case 21: ok = mc_parse_u64(field, &u); row.threads = (int)u; break;
            case 24: ok = mc_parse_u64(field, &u) && u <= 1; row.variance_unreliable = u; break;
            case 25: ok = mc_parse_u64(field, &row.rays_camera); break;
            case 26: ok = mc_parse_u64(field, &row.rays_shadow); break;
            case 27: ok = mc_parse_u64(field, &row.rays_brdf); break;
            default: {
                ok = parse_double_field(field, &x);
                double *dst[] = {[6] = &row.reference, [7] = &row.mean, [8] = &row.bias,
                                 [9] = &row.bias_stderr, [10] = &row.bias_t,
                                 [11] = &row.variance, [12] = &row.variance_lo,
                                 [13] = &row.variance_hi, [14] = &row.per_sample_variance,
                                 [15] = &row.rmse, [16] = &row.rel_rmse,
                                 [17] = &row.ns_per_sample, [18] = &row.efficiency,
                                 [19] = &row.time_to_1pct_s, [22] = &row.kurtosis,
                                 [23] = &row.max_weight, [28] = &row.theory_slope,
                                 [29] = &row.pareto_k};
                *dst[c] = x;
            }
            }
            if (!ok) {
                const char *name = mc_csv_header;
                for (int k = 0; k < c; k++)
                    name = strchr(name, ',') + 1;
                status = mc_error_set(err, MC_EUSAGE, "%s:%d:%d: bad value '%s' in column %.*s",
                                      path, line, col, field ? field : "",
                                      (int)strcspn(name, ","), name);
            }
            free(field);
        }
        if (!status && !eol)
            status = mc_error_set(err, MC_EUSAGE, "%s:%d:%d: more than %d fields", path, line,
                                  r.col, columns);
        if (status) {
            mc_row_free(&row);
            break;
        }
        if (count == rows_cap)
            rows = realloc(rows, (rows_cap = rows_cap ? 2 * rows_cap : 64) * sizeof *rows);
        rows[count++] = row;
    }
    if (status) {
        for (size_t i = 0; i < count; i++)
            mc_row_free(&rows[i]);
        free(rows);
        return status;
    }
    *rows_out = rows;
    *count_out = count;
    return MC_OK;
}
