/* analysis.c: convergence fits, efficiency, time to an accuracy and rankings
 * (analysis.h gives the formulas).
 *
 * The slope fit is ordinary least squares; the interval is the textbook one
 * (e.g. Draper & Smith, Applied Regression Analysis, ch. 1):
 *   s = Sxy / Sxx,  se(s) = sqrt(RSS / (k - 2) / Sxx),  s +- t_{1-alpha/2, k-2} se(s).
 * Unweighted is right here: ln S^2 of M replicates has variance close to
 * 2 / (M - 1) + kurtosis / M at every n, so the points carry equal weight when
 * M is the same along the series, and the residuals measure the rest.
 *
 * The theoretical slope of a series is read from its rows (theory_slope): the
 * estimator declares it for its plan on the integrand at each n (-1 for a
 * mean of independent samples, the integrand's declared order for stratified
 * sampling while the grid stays near-cubic), and the driver records it. So
 * nothing here builds an integrand or knows the estimators. */
#include "reports/analysis.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/pareto.h"
#include "core/spec.h"
#include "core/stats.h"

bool mc_fit_line(const double *x, const double *y, size_t count, double alpha, mc_fit *fit)
{
    if (count < 2)
        return false;
    double xm = 0.0, ym = 0.0;
    for (size_t i = 0; i < count; i++) {
        xm += x[i];
        ym += y[i];
    }
    xm /= (double)count;
    ym /= (double)count;
    double sxx = 0.0, sxy = 0.0;
    for (size_t i = 0; i < count; i++) {
        sxx += (x[i] - xm) * (x[i] - xm);
        sxy += (x[i] - xm) * (y[i] - ym);
    }
    if (!(sxx > 0.0))
        return false;
    mc_fit f = {.points = count, .slope = sxy / sxx};
    f.intercept = ym - f.slope * xm;
    if (count > 2) {
        double rss = 0.0;
        for (size_t i = 0; i < count; i++) {
            double r = y[i] - (f.intercept + f.slope * x[i]);
            rss += r * r;
        }
        f.residual_sd = sqrt(rss / (double)(count - 2));
        f.slope_stderr = f.residual_sd / sqrt(sxx);
    } else {
        f.residual_sd = NAN;
        f.slope_stderr = NAN;
    }
    mc_fit_interval(&f, alpha, &f.slope_lo, &f.slope_hi);
    *fit = f;
    return true;
}

void mc_fit_interval(const mc_fit *fit, double alpha, double *lo, double *hi)
{
    if (fit->points < 3 || !isfinite(fit->slope_stderr)) {
        *lo = *hi = NAN;
        return;
    }
    double t = mc_student_t_quantile(1.0 - alpha / 2.0, (double)(fit->points - 2));
    *lo = fit->slope - t * fit->slope_stderr;
    *hi = fit->slope + t * fit->slope_stderr;
}

/* The scale of "relative": the reference, or the mean when none is known. */
static double row_scale(const mc_row *row)
{
    if (isfinite(row->reference) && row->reference != 0.0)
        return fabs(row->reference);
    return fabs(row->mean);
}

bool mc_row_zero_variance(const mc_row *row)
{
    double floor = 1e-13 * row_scale(row);
    return row->variance <= floor * floor;
}

/* Whether the cell's tail fit says its variance is infinite (README: "Diagnostics"). */
static bool infinite_variance(const mc_row *row)
{
    return mc_tail_class_of(row->pareto_k) == MC_TAIL_INFINITE;
}

static double row_efficiency(const mc_row *row)
{
    if (infinite_variance(row))
        return NAN;
    if (mc_row_zero_variance(row))
        return INFINITY;
    if (isfinite(row->efficiency))
        return row->efficiency;
    double t = (double)row->n * row->ns_per_sample * 1e-9;
    return 1.0 / (row->variance * t);
}

double mc_time_to_rel_rmse(const mc_row *row, double r, bool bias_significant)
{
    double target = r * row_scale(row);
    target *= target;
    if (bias_significant)
        target -= row->bias * row->bias;
    if (!(target > 0.0))
        return INFINITY;
    /* No estimate costs less than one sample, however small its variance. */
    double one_sample = row->ns_per_sample * 1e-9;
    double eff = row_efficiency(row);
    if (isnan(eff))
        return NAN;
    if (isinf(eff))
        return one_sample;
    return fmax(1.0 / (eff * target), one_sample);
}

/* The theory of a series: the variance order its rows record (the driver
 * writes the estimator's declared order, estimators/estimator.h), when every
 * row states the same one; NaN otherwise. */
static double theory_slope(const mc_series *s, const mc_row *rows)
{
    double slope = s->count ? rows[s->rows[0]].theory_slope : NAN;
    for (size_t i = 1; i < s->count; i++)
        if (!(rows[s->rows[i]].theory_slope == slope))
            return NAN;
    return slope;
}

static bool usable_variance(const mc_row *row)
{
    return isfinite(row->variance) && row->variance > 0.0 && !mc_row_zero_variance(row) &&
           row->n > 0 && !infinite_variance(row);
}

/* Sorting keys: a value and the index it belongs to (qsort has no context). */
typedef struct keyed {
    double key;
    size_t index;
} keyed;

/* Ascending by key, NaN last; ties keep index order, so the sort is stable. */
static int by_key(const void *pa, const void *pb)
{
    const keyed *a = pa, *b = pb;
    bool na = isnan(a->key), nb = isnan(b->key);
    if (na || nb)
        return na != nb ? na - nb : (a->index > b->index) - (a->index < b->index);
    if (a->key != b->key)
        return (a->key > b->key) - (a->key < b->key);
    return (a->index > b->index) - (a->index < b->index);
}

/* Sort idx[count] by key(idx[i]) ascending. */
static bool sort_indices(size_t *idx, size_t count, const double *keys)
{
    keyed *k = malloc((count ? count : 1) * sizeof *k);
    if (!k)
        return false;
    for (size_t i = 0; i < count; i++)
        k[i] = (keyed){keys[i], idx[i]};
    qsort(k, count, sizeof *k, by_key);
    for (size_t i = 0; i < count; i++)
        idx[i] = k[i].index;
    free(k);
    return true;
}

static mc_status no_memory(mc_error *err) { return mc_error_set(err, MC_EIO, "out of memory"); }

/* Bias flags, one per row, at a Sidak level over the rows with a reference.
 * A row with zero variance (to rounding) has no t statistic to speak of: its
 * bias is flagged when it exceeds MC_ZERO_BIAS of |I|, rounding's reach. */
/* The t-test keeps its level on light-tailed rows only (reports/check.c,
 * bias_tested, has the measurement). */
static bool t_testable(const mc_row *row)
{
    return isfinite(row->bias_t) && row->replicates >= 2 && !mc_row_zero_variance(row) &&
           mc_tail_class_of(row->pareto_k) == MC_TAIL_LIGHT;
}

static void flag_bias(mc_analysis *a)
{
    size_t tested = 0;
    for (size_t i = 0; i < a->row_count; i++)
        tested += t_testable(&a->rows[i]);
    a->bias_level = mc_sidak(MC_ANALYSIS_ALPHA, tested > 0 ? (double)tested : 1.0);
    for (size_t i = 0; i < a->row_count; i++) {
        const mc_row *row = &a->rows[i];
        if (t_testable(row))
            a->row_bias[i] =
                mc_student_t_two_sided(row->bias_t, (double)(row->replicates - 1)) < a->bias_level;
        else
            a->row_bias[i] = mc_row_zero_variance(row) && isfinite(row->reference) &&
                             fabs(row->bias) > MC_ZERO_BIAS * row_scale(row);
    }
}

static mc_status group_rows(mc_analysis *a, mc_error *err)
{
    for (size_t i = 0; i < a->row_count; i++) {
        const mc_row *row = &a->rows[i];
        size_t s = 0;
        while (s < a->count &&
               (strcmp(a->series[s].integrand, row->integrand) ||
                strcmp(a->series[s].estimator, row->estimator)))
            s++;
        if (s == a->count) {
            mc_series *grown = realloc(a->series, (a->count + 1) * sizeof *grown);
            if (!grown)
                return no_memory(err);
            a->series = grown;
            a->series[s] = (mc_series){.integrand = row->integrand, .estimator = row->estimator};
            a->count++;
        }
        mc_series *se = &a->series[s];
        size_t *rows = realloc(se->rows, (se->count + 1) * sizeof *rows);
        if (!rows)
            return no_memory(err);
        se->rows = rows;
        se->rows[se->count++] = i;
    }
    for (size_t s = 0; s < a->count; s++) {
        mc_series *se = &a->series[s];
        size_t g = 0;
        while (g < a->group_count && strcmp(a->groups[g].integrand, se->integrand))
            g++;
        if (g == a->group_count) {
            mc_group *grown = realloc(a->groups, (a->group_count + 1) * sizeof *grown);
            if (!grown)
                return no_memory(err);
            a->groups = grown;
            a->groups[g] = (mc_group){.integrand = se->integrand, .uniform = SIZE_MAX};
            a->group_count++;
        }
        mc_group *gr = &a->groups[g];
        size_t *members = realloc(gr->series, (gr->count + 1) * sizeof *members);
        if (!members)
            return no_memory(err);
        gr->series = members;
        gr->series[gr->count++] = s;
        if (gr->uniform == SIZE_MAX && mc_spec_named(se->estimator, "uniform"))
            gr->uniform = s;
    }
    return MC_OK;
}

/* A measured point of a series: CPU seconds of one estimate, relative RMSE. */
static bool cost_point(const mc_row *row, double *t, double *e)
{
    *t = (double)row->n * row->ns_per_sample * 1e-9;
    *e = row->rmse / row_scale(row);
    return isfinite(*t) && *t > 0.0 && isfinite(*e) && *e > 0.0;
}

/* Seconds to relative RMSE r along a series (rows by increasing n): between
 * the two measured cells that bracket r, log-log interpolation of RMSE against
 * cost; beyond either end, the 1/n law from the nearest end's cell. */
static double series_time(const mc_analysis *a, const mc_series *se, double r)
{
    bool have_prev = false;
    double t0 = 0.0, e0 = 0.0;
    for (size_t i = 0; i < se->count; i++) {
        const mc_row *row = &a->rows[se->rows[i]];
        double t, e;
        if (!cost_point(row, &t, &e))
            continue;
        if (!have_prev && e <= r)
            return mc_time_to_rel_rmse(row, r, a->row_bias[se->rows[i]]);
        if (have_prev && e <= r && r <= e0) {
            if (e == e0)
                return t0;
            double w = (log(r) - log(e0)) / (log(e) - log(e0));
            return exp(log(t0) + w * (log(t) - log(t0)));
        }
        have_prev = true;
        t0 = t;
        e0 = e;
    }
    return mc_time_to_rel_rmse(&a->rows[se->at], r, a->row_bias[se->at]);
}

static mc_status analyse_series(mc_analysis *a, mc_series *se, mc_error *err)
{
    double *x = malloc(se->count * sizeof *x), *y = malloc(se->count * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        return no_memory(err);
    }
    for (size_t i = 0; i < se->count; i++)
        x[i] = (double)a->rows[se->rows[i]].n;
    if (!sort_indices(se->rows, se->count, x)) {
        free(x);
        free(y);
        return no_memory(err);
    }
    size_t k = 0;
    for (size_t i = 0; i < se->count; i++) {
        const mc_row *row = &a->rows[se->rows[i]];
        se->bias_rows += a->row_bias[se->rows[i]];
        se->nonfinite += row->nonfinite;
        se->unreliable_rows += row->variance_unreliable && !mc_row_zero_variance(row);
        se->zero_rows += mc_row_zero_variance(row);
        if (usable_variance(row)) {
            x[k] = log((double)row->n);
            y[k] = log(row->variance);
            k++;
        }
    }
    se->has_fit = mc_fit_line(x, y, k, 0.05, &se->fit);
    free(x);
    free(y);
    se->theory_slope = theory_slope(se, a->rows);
    if (se->has_fit && isfinite(se->theory_slope)) {
        double lo, hi;
        mc_fit_interval(&se->fit, a->slope_level, &lo, &hi);
        se->slope_too_few = se->fit.points < MC_SLOPE_MIN_POINTS;
        se->slope_off = !se->slope_too_few && isfinite(lo) &&
                        (se->theory_slope < lo || se->theory_slope > hi);
    }
    se->at = se->rows[se->count - 1];
    const mc_row *at = &a->rows[se->at];
    se->efficiency = row_efficiency(at);
    se->time_1pct = series_time(a, se, 0.01);
    se->time_01pct = series_time(a, se, 0.001);
    se->rel_efficiency = NAN;
    return MC_OK;
}

mc_status mc_analysis_build(const mc_row *rows, size_t count, mc_analysis *out, mc_error *err)
{
    *out = (mc_analysis){.rows = rows, .row_count = count};
    out->row_bias = calloc(count ? count : 1, sizeof *out->row_bias);
    if (!out->row_bias)
        return no_memory(err);
    flag_bias(out);
    mc_status status = group_rows(out, err);
    if (status)
        return status;

    /* The slope check's family: the series with enough points to test. */
    size_t fits = 0;
    for (size_t s = 0; s < out->count; s++) {
        size_t usable = 0;
        for (size_t i = 0; i < out->series[s].count; i++)
            usable += usable_variance(&rows[out->series[s].rows[i]]);
        fits += usable >= MC_SLOPE_MIN_POINTS;
    }
    out->slope_level = mc_sidak(MC_ANALYSIS_ALPHA, fits > 0 ? (double)fits : 1.0);
    for (size_t s = 0; s < out->count; s++)
        if ((status = analyse_series(out, &out->series[s], err)))
            return status;

    for (size_t g = 0; g < out->group_count; g++) {
        mc_group *gr = &out->groups[g];
        if (gr->uniform != SIZE_MAX) {
            double base = out->series[gr->uniform].efficiency;
            for (size_t i = 0; i < gr->count; i++) {
                mc_series *se = &out->series[gr->series[i]];
                se->rel_efficiency = se->efficiency / base;
            }
        }
        /* Rank: highest efficiency first (negated keys), unknown last. */
        double *keys = malloc((gr->count ? gr->count : 1) * sizeof *keys);
        if (!keys)
            return no_memory(err);
        for (size_t i = 0; i < gr->count; i++)
            keys[i] = -out->series[gr->series[i]].efficiency;
        bool sorted = sort_indices(gr->series, gr->count, keys);
        free(keys);
        if (!sorted)
            return no_memory(err);
        for (size_t i = 0; i < gr->count; i++)
            out->series[gr->series[i]].rank = (int)i + 1;
    }
    return MC_OK;
}

void mc_analysis_free(mc_analysis *a)
{
    if (!a)
        return;
    for (size_t s = 0; s < a->count; s++)
        free(a->series[s].rows);
    for (size_t g = 0; g < a->group_count; g++)
        free(a->groups[g].series);
    free(a->series);
    free(a->groups);
    free(a->row_bias);
    *a = (mc_analysis){0};
}
