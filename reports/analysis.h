/* analysis.h: what accuracy costs in time, computed from a sweep's rows.
 *
 * The rows of a sweep are grouped into series, one per (integrand, estimator),
 * ordered by n. Each series gets
 *
 *  - a convergence fit: ordinary least squares of ln(variance) on ln(n),
 *      ln V(n) = c + s ln n,
 *    whose slope s is the convergence order of the variance (-1 for every
 *    unbiased estimator built from independent samples; steeper for stratified
 *    sampling of a smooth integrand, -(1 + 2/d)), with a Student-t confidence
 *    interval from the residuals (points - 2 degrees of freedom);
 *  - its efficiency at its largest n, eff = 1 / (V * t_n), where the cost of one
 *    estimate is t_n = n * ns_per_sample * 1e-9 seconds, and the same relative
 *    to uniform sampling on the same integrand (the speed-up uniform would need
 *    to match it at equal error);
 *  - the time to reach a relative RMSE r (1% and 0.1%): the CPU seconds of one
 *    estimate whose RMSE is r |I|, with I the reference (or the mean when no
 *    reference is known). Where two measured cells bracket r, it is read off
 *    the series by log-log interpolation of RMSE against cost. Beyond the
 *    measured n it follows the 1/n law from the nearest cell: an unbiased
 *    estimator reaches RMSE e after V(n) n / e^2 samples, so
 *      time(r) = 1 / (eff * (r |I|)^2).
 *    When that cell's bias test fires the bias cannot be averaged away: the
 *    variance must come down to (r |I|)^2 - bias^2 instead, and the time is
 *    infinite when the bias alone exceeds the target. It is never less than
 *    the cost of one sample (a zero-variance estimator). For an estimator whose
 *    variance falls faster than 1/n (stratified) the extrapolation beyond the
 *    largest n is conservative;
 *  - a rank on its integrand by efficiency (1 = the estimator that wins).
 *
 * A bias flag on a row is a two-sided t-test of bias / bias_stderr with M - 1
 * degrees of freedom at a Sidak-corrected level (family-wise MC_ANALYSIS_ALPHA
 * over the rows that have a reference); on a row with zero variance (to
 * rounding) it is |bias| > MC_ZERO_BIAS |I| instead. */
#ifndef MC_ANALYSIS_H
#define MC_ANALYSIS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "reports/row.h"

/* Family-wise level of the report's flags (bias, slope against theory). */
#define MC_ANALYSIS_ALPHA 0.01

/* A straight-line least-squares fit y = intercept + slope x. */
typedef struct mc_fit {
    size_t points;
    double slope, intercept;
    double slope_stderr;       /* NaN with 2 points (no residual dof) */
    double slope_lo, slope_hi; /* (1 - alpha) Student-t interval; NaN with 2 points */
    double residual_sd;        /* sqrt(RSS / (points - 2)); NaN with 2 points */
} mc_fit;

/* Fit y on x over count points with a (1 - alpha) interval for the slope.
 * Returns false (fit untouched) with fewer than 2 points or no spread in x. */
bool mc_fit_line(const double *x, const double *y, size_t count, double alpha, mc_fit *fit);

/* The (1 - alpha) interval of an existing fit's slope. */
void mc_fit_interval(const mc_fit *fit, double alpha, double *lo, double *hi);

/* Whether a row's variance is zero to rounding: its standard deviation is
 * below 1e-13 of |I| (the reference, else the mean), where double arithmetic
 * on O(1) terms leaves nothing but rounding. Its efficiency counts as infinite
 * and it stays off the fits and the log-scale charts. */
bool mc_row_zero_variance(const mc_row *row);

/* The relative bias a zero-variance row may show from rounding alone. */
#define MC_ZERO_BIAS 1e-12

/* Seconds to reach relative RMSE r at row's efficiency along the 1/n law
 * (formula above); bias_significant subtracts the squared bias from the target. */
double mc_time_to_rel_rmse(const mc_row *row, double r, bool bias_significant);

/* The slope is tested against theory from this many points: with 3, the
 * family-corrected t quantile on 1 degree of freedom (63.7 at 0.01) is so wide
 * that the test could practically never fire. */
#define MC_SLOPE_MIN_POINTS 4

typedef struct mc_series {
    const char *integrand, *estimator; /* borrowed from the rows */
    size_t *rows;          /* indices into the analysed rows, by increasing n */
    size_t count;
    bool has_fit;          /* at least two rows with finite, positive variance */
    mc_fit fit;            /* ln variance on ln n, 95% interval */
    double theory_slope;   /* NaN when the theory is unknown */
    bool slope_off;        /* theory outside the family-corrected interval */
    bool slope_too_few;    /* a theory, but fewer than MC_SLOPE_MIN_POINTS points */
    size_t at;             /* the row of the summary figures: the largest n */
    double efficiency;     /* that row's, 1 / (variance * seconds per estimate) */
    double rel_efficiency; /* over uniform's on this integrand; NaN without uniform */
    double time_1pct, time_01pct; /* seconds (time(r) above); +inf when bias forbids,
                                     NaN without timing */
    int rank;              /* 1 = most efficient on its integrand */
    size_t bias_rows;      /* rows whose bias test fired */
    uint64_t nonfinite;    /* summed over rows */
    size_t unreliable_rows; /* rows with the variance diagnostic set (zero variance aside) */
    size_t zero_rows;      /* rows with zero variance to rounding */
} mc_series;

/* The series of one integrand, in order of first appearance. */
typedef struct mc_group {
    const char *integrand;
    size_t *series;        /* indices into mc_analysis.series, by rank */
    size_t count;
    size_t uniform;        /* index of the uniform series, SIZE_MAX when none */
} mc_group;

typedef struct mc_analysis {
    const mc_row *rows;    /* borrowed: the caller keeps them alive */
    size_t row_count;
    bool *row_bias;        /* per row: its bias test fired */
    double bias_level;     /* the per-row two-sided level of that test */
    double slope_level;    /* the per-series level of the slope check */
    mc_series *series;
    size_t count;
    mc_group *groups;
    size_t group_count;
} mc_analysis;

/* Analyse count rows (borrowed until mc_analysis_free). Free with
 * mc_analysis_free, also after a failure. */
mc_status mc_analysis_build(const mc_row *rows, size_t count, mc_analysis *out, mc_error *err);
void mc_analysis_free(mc_analysis *a);

#endif
