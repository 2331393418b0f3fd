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

/* Whether the cell's variance is infinite: declared so by the integrand, or
 * its tail fit says so (README: "Diagnostics"). */
static bool infinite_variance(const mc_row *row)
{
    return row->second_moment_infinite || mc_tail_class_of(row->pareto_k) == MC_TAIL_INFINITE;
}

double mc_matched_dof(uint64_t m, double kurtosis)
{
    double k = kurtosis > 0.0 ? kurtosis : 0.0;
    return 2.0 / (2.0 / ((double)m - 1.0) + k / (double)m);
}

const char *mc_time_kind_name(mc_time_kind kind)
{
    static const char *const names[] = {"none", "measured", "interpolated", "projected"};
    return names[kind];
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

/* The samples at which a projection from anchor (n_a, variance v) along
 * slope reaches the target variance; at least 1. */
static double projected_n(double n_a, double v, double slope, double target)
{
    if (target >= v && !(slope < 0.0))
        return 1.0;
    if (!(slope < 0.0))
        return INFINITY;
    return fmax(n_a * pow(target / v, 1.0 / slope), 1.0);
}

/* Project from row A (index at) along the series' fitted slope (or its
 * theory without a fit): analysis.h gives the formula and the interval. */
static mc_time_estimate project(const mc_analysis *a, const mc_series *se, size_t at, double r)
{
    const mc_row *row = &a->rows[at];
    mc_time_estimate t = {.seconds = NAN, .lo = NAN, .hi = NAN, .kind = MC_TIME_NONE};
    double one_sample = row->ns_per_sample * 1e-9;
    if (!(one_sample > 0.0) || !isfinite(one_sample))
        return t;
    double target = r * row_scale(row);
    target *= target;
    if (a->row_bias[at])
        target -= row->bias * row->bias;
    t.kind = MC_TIME_PROJECTED;
    if (!(target > 0.0)) {
        t.seconds = t.lo = t.hi = INFINITY;
        t.bias_floor = true;
        return t;
    }
    if (mc_row_zero_variance(row)) {
        t.seconds = t.lo = t.hi = one_sample;
        return t;
    }
    double slope = se->has_fit ? se->fit.slope : se->theory_slope;
    if (!isfinite(slope) || !(row->variance > 0.0)) {
        t.kind = MC_TIME_NONE;
        return t;
    }
    double n_a = (double)row->n;
    t.seconds = projected_n(n_a, row->variance, slope, target) * one_sample;
    t.lo = t.hi = t.seconds;
    double slopes[2] = {se->fit.slope_lo, se->fit.slope_hi};
    double vars[2] = {row->variance_lo, row->variance_hi};
    if (!se->has_fit || !isfinite(slopes[0]) || !isfinite(slopes[1]))
        slopes[0] = slopes[1] = slope;
    if (!(vars[0] > 0.0) || !(vars[1] > 0.0) || !isfinite(vars[1]))
        vars[0] = vars[1] = row->variance;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double x = projected_n(n_a, vars[j], slopes[i], target) * one_sample;
            t.lo = fmin(t.lo, x);
            t.hi = fmax(t.hi, x);
        }
    return t;
}

/* Seconds to relative RMSE r along a series (rows by increasing n): a cell
 * at r, log-log interpolation between the two measured cells that bracket r,
 * else a projection from the nearer end. */
static mc_time_estimate series_time(const mc_analysis *a, const mc_series *se, double r)
{
    mc_time_estimate none = {.seconds = NAN, .lo = NAN, .hi = NAN, .kind = MC_TIME_NONE};
    if (se->infinite_variance || se->undefined_variance || se->zero_integral)
        return none;
    bool have_prev = false;
    double t0 = 0.0, e0 = 0.0;
    size_t first = SIZE_MAX, last = SIZE_MAX;
    for (size_t i = 0; i < se->count; i++) {
        const mc_row *row = &a->rows[se->rows[i]];
        double t, e;
        if (!cost_point(row, &t, &e))
            continue;
        if (first == SIZE_MAX)
            first = se->rows[i];
        last = se->rows[i];
        if (e == r)
            return (mc_time_estimate){t, t, t, MC_TIME_MEASURED, false};
        if (e < r && !have_prev)
            return project(a, se, first, r);
        if (e < r) {
            double w = (log(r) - log(e0)) / (log(e) - log(e0));
            double x = exp(log(t0) + w * (log(t) - log(t0)));
            return (mc_time_estimate){x, x, x, MC_TIME_INTERPOLATED, false};
        }
        have_prev = true;
        t0 = t;
        e0 = e;
    }
    return last == SIZE_MAX ? project(a, se, se->at, r) : project(a, se, last, r);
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
    se->at = se->rows[se->count - 1];
    const mc_row *at = &a->rows[se->at];
    /* The tail class of the largest n, the cell with the most samples: k-hat
     * of a few hundred samples at small n can reach the infinite class on a
     * bounded integrand. */
    se->infinite_variance = infinite_variance(at);
    for (size_t i = 0; i < se->count; i++)
        se->infinite_variance |= a->rows[se->rows[i]].second_moment_infinite;
    se->undefined_variance = isnan(at->variance);
    se->zero_integral = !(row_scale(at) > 0.0) || at->reference == 0.0;
    se->pareto_k = at->pareto_k;
    /* An infinite variance has no order to converge at. */
    se->theory_slope = se->infinite_variance ? (double)NAN : theory_slope(se, a->rows);
    if (se->has_fit && isfinite(se->theory_slope)) {
        double lo, hi;
        mc_fit_interval(&se->fit, a->slope_level, &lo, &hi);
        se->slope_too_few = se->fit.points < MC_SLOPE_MIN_POINTS;
        se->slope_off = !se->slope_too_few && isfinite(lo) &&
                        (se->theory_slope < lo || se->theory_slope > hi);
    }
    se->efficiency = se->infinite_variance ? (double)NAN : row_efficiency(at);
    se->time[0] = series_time(a, se, 0.01);
    se->time[1] = series_time(a, se, 0.001);
    se->rel_efficiency = NAN;
    return MC_OK;
}

const mc_row *mc_series_row_at(const mc_analysis *a, const mc_series *s, uint64_t n)
{
    for (size_t i = 0; i < s->count; i++)
        if (a->rows[s->rows[i]].n == n)
            return &a->rows[s->rows[i]];
    return NULL;
}

/* A series that can be ranked at n: finite variance there, not infinite. */
static const mc_row *rankable_at(const mc_analysis *a, const mc_series *s, uint64_t n)
{
    if (s->infinite_variance || s->undefined_variance)
        return NULL;
    const mc_row *row = mc_series_row_at(a, s, n);
    return row && isfinite(row->variance) && row->replicates >= 2 ? row : NULL;
}

/* The largest n at which every series of the group that is not infinite or
 * undefined has a finite variance; 0 when there is none. */
static uint64_t compare_n(const mc_analysis *a, const mc_group *gr)
{
    uint64_t best = 0;
    const mc_series *lead = NULL;
    for (size_t i = 0; i < gr->count && !lead; i++) {
        const mc_series *s = &a->series[gr->series[i]];
        if (!s->infinite_variance && !s->undefined_variance)
            lead = s;
    }
    for (size_t k = 0; lead && k < lead->count; k++) {
        uint64_t n = a->rows[lead->rows[k]].n;
        bool all = true;
        for (size_t i = 0; i < gr->count && all; i++) {
            const mc_series *s = &a->series[gr->series[i]];
            all = s->infinite_variance || s->undefined_variance || rankable_at(a, s, n);
        }
        if (all && n > best)
            best = n;
    }
    return best;
}

/* p of "row's variance equals lead's" against "is above it": the F-test with
 * kurtosis-matched degrees of freedom, two-sided (twice the upper tail),
 * since lead was chosen as the lower of the two after seeing them; zero
 * variances (to rounding) tie with each other and lose to nothing else. */
static double variance_above_p(const mc_row *row, const mc_row *lead)
{
    bool zr = mc_row_zero_variance(row), zl = mc_row_zero_variance(lead);
    if (zr)
        return 1.0;
    if (zl)
        return 0.0;
    double upper = mc_fdist_upper(row->variance / lead->variance,
                                  mc_matched_dof(row->replicates, row->kurtosis),
                                  mc_matched_dof(lead->replicates, lead->kurtosis));
    return fmin(2.0 * upper, 1.0);
}

/* Rank a group by variance at its compare_n with F-test tie groups, and by
 * time to 1% (analysis.h). */
static mc_status rank_group(mc_analysis *a, mc_group *gr, mc_error *err)
{
    gr->compare_n = compare_n(a, gr);
    gr->winner = gr->fastest = SIZE_MAX;
    gr->runner_up_p = NAN;
    double *keys = malloc((gr->count ? gr->count : 1) * sizeof *keys);
    if (!keys)
        return no_memory(err);
    for (size_t i = 0; i < gr->count; i++) {
        const mc_row *row = gr->compare_n ? rankable_at(a, &a->series[gr->series[i]],
                                                        gr->compare_n)
                                          : NULL;
        keys[i] = row ? (mc_row_zero_variance(row) ? 0.0 : row->variance) : (double)NAN;
    }
    bool sorted = sort_indices(gr->series, gr->count, keys);
    if (!sorted) {
        free(keys);
        return no_memory(err);
    }
    int group = 0;
    size_t lead = SIZE_MAX;
    for (size_t i = 0; i < gr->count; i++) {
        mc_series *se = &a->series[gr->series[i]];
        const mc_row *row = gr->compare_n ? rankable_at(a, se, gr->compare_n) : NULL;
        if (!row)
            continue;
        se->rank = (int)++gr->ranked;
        const mc_row *lead_row =
            lead == SIZE_MAX ? NULL : rankable_at(a, &a->series[lead], gr->compare_n);
        double p = lead_row ? variance_above_p(row, lead_row) : 0.0;
        if (lead_row && se->rank == 2)
            gr->runner_up_p = p;
        if (!lead_row || p < a->rank_level) {
            group++;
            lead = gr->series[i];
        }
        se->tie_group = group;
        gr->tied += group == 1;
    }
    if (gr->ranked >= 1 && gr->tied == 1)
        gr->winner = gr->series[0];
    /* The other question: least time to 1%, point estimates. */
    size_t *by_time = malloc((gr->count ? gr->count : 1) * sizeof *by_time);
    if (!by_time) {
        free(keys);
        return no_memory(err);
    }
    for (size_t i = 0; i < gr->count; i++) {
        by_time[i] = gr->series[i];
        keys[i] = a->series[gr->series[i]].time[0].seconds;
    }
    sorted = sort_indices(by_time, gr->count, keys);
    for (size_t i = 0, k = 0; sorted && i < gr->count; i++)
        if (!isnan(a->series[by_time[i]].time[0].seconds) &&
            !isinf(a->series[by_time[i]].time[0].seconds)) {
            a->series[by_time[i]].time_rank = (int)++k;
            if (k == 1)
                gr->fastest = by_time[i];
        }
    free(by_time);
    free(keys);
    return sorted ? MC_OK : no_memory(err);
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

    /* The ranking's family: the integrands with two series or more. */
    size_t contests = 0;
    for (size_t g = 0; g < out->group_count; g++)
        contests += out->groups[g].count >= 2;
    out->rank_level = mc_sidak(MC_ANALYSIS_ALPHA, contests > 0 ? (double)contests : 1.0);
    for (size_t g = 0; g < out->group_count; g++) {
        mc_group *gr = &out->groups[g];
        if (gr->uniform != SIZE_MAX) {
            double base = out->series[gr->uniform].efficiency;
            for (size_t i = 0; i < gr->count; i++) {
                mc_series *se = &out->series[gr->series[i]];
                se->rel_efficiency = se->efficiency / base;
            }
        }
        if ((status = rank_group(out, gr, err)))
            return status;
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
