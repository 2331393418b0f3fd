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
 *    reference is known; none when I = 0: "zero integral"), with how it was
 *    found (mc_time_kind). A cell whose RMSE is r is measured; between two
 *    measured cells that bracket r it is read off the series by log-log
 *    interpolation of RMSE against cost. Outside the measured range it is
 *    projected from the nearest end's cell A along the series' own fitted
 *    slope s, V(n) = V_A (n / n_A)^s, to the n where V(n) reaches the target
 *    (r |I|)^2, less bias_A^2 when A's bias test fires (and never, +inf, when
 *    the bias alone exceeds the target: the bias floor). Its interval (lo, hi:
 *    the optimistic and pessimistic times) takes the extremes over the slope's
 *    95% interval and A's 95% variance interval. No time is below one
 *    sample's cost. A series without a fit projects along its theory slope
 *    (no interval), and has no time without one;
 *  - a rank on its integrand by variance at equal n (the largest n every
 *    rankable series measured): the answer to "which estimator has the lowest
 *    variance at equal n". An F-test (two-sided: the leader is the lower one
 *    by choice) of each series' variance against its group leader's, at a Sidak level over the integrands (family-wise
 *    MC_ANALYSIS_ALPHA), forms tie groups: 1 holds the lowest variance and
 *    every series not significantly above it. A winner is declared only when
 *    group 1 has one member. Degrees of freedom are matched to the rows'
 *    kurtosis (mc_matched_dof), so heavy tails widen the test. Series with an
 *    infinite or undefined variance are not ranked (rank 0). time_rank
 *    answers the other question, the least CPU time to 1%, on the point
 *    estimates (no test).
 *
 * A series has an infinite variance when the integrand declares the second
 * moment of the techniques it samples infinite (mc_row.second_moment_infinite)
 * or the tail fit of its largest-n row falls in the infinite class
 * (core/pareto.h); it then
 * has no theory slope, no efficiency, no time and no rank.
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

/* The slope is tested against theory from this many points: with 3, the
 * family-corrected t quantile on 1 degree of freedom (63.7 at 0.01) is so wide
 * that the test could practically never fire. */
#define MC_SLOPE_MIN_POINTS 4

/* Degrees of freedom of S^2 matched to the excess kurtosis of the replicates:
 * Var(S^2) / sigma^4 = 2 / (m - 1) + kurtosis / m (negative kurtosis as 0). */
double mc_matched_dof(uint64_t m, double kurtosis);

/* How a series' time to an accuracy was found. */
typedef enum mc_time_kind {
    MC_TIME_NONE,         /* no answer: infinite or undefined variance, no timing, I = 0 */
    MC_TIME_MEASURED,     /* a measured cell has exactly that RMSE */
    MC_TIME_INTERPOLATED, /* between two measured cells */
    MC_TIME_PROJECTED     /* outside the measured range, along the fitted slope */
} mc_time_kind;

const char *mc_time_kind_name(mc_time_kind kind);

typedef struct mc_time_estimate {
    double seconds;       /* +inf: never (bias floor); NaN with MC_TIME_NONE */
    double lo, hi;        /* optimistic and pessimistic (projected; else = seconds) */
    mc_time_kind kind;
    bool bias_floor;      /* never: the significant bias alone exceeds the target */
} mc_time_estimate;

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
    mc_time_estimate time[2]; /* to relative RMSE 1% and 0.1% */
    int rank;              /* by variance at the group's compare_n; 0 = not ranked */
    int tie_group;         /* 1 = tied with the lowest variance; 0 = not ranked */
    int time_rank;         /* by time to 1% (point); 0 = no time */
    bool infinite_variance;  /* declared, or a row's tail class is infinite */
    bool undefined_variance; /* the largest-n row's variance is NaN (M < 2, nonfinite) */
    bool zero_integral;    /* |I| = 0: no relative error to reach */
    double pareto_k;       /* the largest-n row's k-hat */
    size_t bias_rows;      /* rows whose bias test fired */
    uint64_t nonfinite;    /* summed over rows */
    size_t unreliable_rows; /* rows with the variance diagnostic set (zero variance aside) */
    size_t zero_rows;      /* rows with zero variance to rounding */
} mc_series;

/* The series of one integrand, in order of first appearance. */
typedef struct mc_group {
    const char *integrand;
    size_t *series;        /* indices into mc_analysis.series, by rank (unranked last) */
    size_t count;
    size_t uniform;        /* index of the uniform series, SIZE_MAX when none */
    uint64_t compare_n;    /* the n of the ranking; 0 when the series share none */
    size_t ranked;         /* series with a rank */
    size_t tied;           /* members of tie group 1 */
    size_t winner;         /* the series that beats the runner-up, SIZE_MAX for a tie */
    double runner_up_p;    /* the F-test's p of the runner-up against the leader; NaN */
    size_t fastest;        /* the series with time_rank 1, SIZE_MAX when none */
} mc_group;

typedef struct mc_analysis {
    const mc_row *rows;    /* borrowed: the caller keeps them alive */
    size_t row_count;
    bool *row_bias;        /* per row: its bias test fired */
    double bias_level;     /* the per-row two-sided level of that test */
    double slope_level;    /* the per-series level of the slope check */
    double rank_level;     /* the per-integrand level of the ranking's F-tests */
    mc_series *series;
    size_t count;
    mc_group *groups;
    size_t group_count;
} mc_analysis;

/* The row of series s at n, or NULL. */
const mc_row *mc_series_row_at(const mc_analysis *a, const mc_series *s, uint64_t n);

/* Analyse count rows (borrowed until mc_analysis_free). Free with
 * mc_analysis_free, also after a failure. */
mc_status mc_analysis_build(const mc_row *rows, size_t count, mc_analysis *out, mc_error *err);
void mc_analysis_free(mc_analysis *a);

#endif
