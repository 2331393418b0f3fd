/* summary.c: DIR/summary.csv (summary.h), one line per series of an analysis
 * (reports/analysis.c computes every figure; report.md prints the same ones).
 * Unknown or inapplicable figures are empty fields, never a made-up number;
 * "inf" is a time the bias floor makes unreachable. */
#include "reports/summary.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/file.h"
#include "core/spec.h"
#include "reports/csv.h"

const char mc_summary_header[] =
    "integrand,estimator,points,slope,slope_lo,slope_hi,theory_slope,n,variance,variance_lo,"
    "variance_hi,efficiency,rel_efficiency,time_to_1pct_s,time_to_1pct_lo_s,time_to_1pct_hi_s,"
    "time_to_1pct_kind,time_to_01pct_s,time_to_01pct_lo_s,time_to_01pct_hi_s,"
    "time_to_01pct_kind,compare_n,rank,tie_group,tie_set,time_rank,infinite_variance,"
    "undefined_variance,bias,unreliable_variance,zero_integral,pareto_k";

static void put_real(FILE *f, double x)
{
    if (isnan(x))
        fputs(",", f);
    else if (isinf(x))
        fputs(x > 0 ? ",inf" : ",-inf", f);
    else
        fprintf(f, ",%.17g", x);
}

/* A count or rank that is 0 when it does not apply: an empty field then. */
static void put_positive(FILE *f, unsigned long long x)
{
    if (x)
        fprintf(f, ",%llu", x);
    else
        fputs(",", f);
}

static const mc_group *group_of(const mc_analysis *a, const mc_series *se)
{
    for (size_t g = 0; g < a->group_count; g++)
        if (!strcmp(a->groups[g].integrand, se->integrand))
            return &a->groups[g];
    return NULL;
}

/* The estimators of se's tie group, separated by ';' (specs hold commas, never ';'). */
static void put_tie_set(FILE *f, const mc_analysis *a, const mc_series *se)
{
    fputc(',', f);
    if (!se->tie_group)
        return;
    const mc_group *gr = group_of(a, se);
    mc_strbuf set = {0};
    for (size_t i = 0; gr && i < gr->count; i++) {
        const mc_series *o = &a->series[gr->series[i]];
        if (o->tie_group == se->tie_group)
            mc_strbuf_printf(&set, "%s%s", set.len ? ";" : "", o->estimator);
    }
    mc_csv_write_field(f, set.data ? set.data : "");
    mc_strbuf_free(&set);
}

static void put_series(FILE *f, const mc_analysis *a, const mc_series *se)
{
    const mc_row *at = &a->rows[se->at];
    mc_csv_write_field(f, se->integrand);
    fputc(',', f);
    mc_csv_write_field(f, se->estimator);
    fprintf(f, ",%zu", se->has_fit ? se->fit.points : (size_t)0);
    put_real(f, se->has_fit ? se->fit.slope : (double)NAN);
    put_real(f, se->has_fit ? se->fit.slope_lo : (double)NAN);
    put_real(f, se->has_fit ? se->fit.slope_hi : (double)NAN);
    put_real(f, se->theory_slope);
    fprintf(f, ",%llu", (unsigned long long)at->n);
    put_real(f, at->variance);
    put_real(f, at->variance_lo);
    put_real(f, at->variance_hi);
    put_real(f, se->efficiency);
    put_real(f, se->rel_efficiency);
    for (int k = 0; k < 2; k++) {
        const mc_time_estimate *t = &se->time[k];
        put_real(f, t->seconds);
        put_real(f, t->lo);
        put_real(f, t->hi);
        fprintf(f, ",%s", mc_time_kind_name(t->kind));
    }
    const mc_group *gr = group_of(a, se);
    put_positive(f, gr ? gr->compare_n : 0);
    put_positive(f, (unsigned long long)se->rank);
    put_positive(f, (unsigned long long)se->tie_group);
    put_tie_set(f, a, se);
    put_positive(f, (unsigned long long)se->time_rank);
    fprintf(f, ",%d,%d,%d,%d,%d", se->infinite_variance, se->undefined_variance,
            se->bias_rows > 0, se->unreliable_rows > 0, se->zero_integral);
    put_real(f, se->pareto_k);
    fputc('\n', f);
}

mc_status mc_summary_write(const char *dir, const mc_analysis *a, mc_error *err)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        return mc_error_set(err, MC_EIO, "out of memory");
    fprintf(f, "%s\n", mc_summary_header);
    /* Integrand by integrand, each in rank order (unranked last). */
    for (size_t g = 0; g < a->group_count; g++)
        for (size_t i = 0; i < a->groups[g].count; i++)
            put_series(f, a, &a->series[a->groups[g].series[i]]);
    if (fclose(f) != 0) {
        free(text);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    mc_strbuf path = {0};
    mc_strbuf_printf(&path, "%s/summary.csv", dir);
    mc_status s = mc_write_file_atomic(path.data, text, len, err);
    mc_strbuf_free(&path);
    free(text);
    return s;
}
