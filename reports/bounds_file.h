/* bounds_file.h: the bounds file of the CI variance gate (README, "CI variance
 * bounds"): its rows in memory, reading and writing. reports/check.h holds the
 * tests that judge a sweep against it.
 *
 * The bounds file is CSV (RFC 4180: a spec with a comma is quoted), `.`
 * decimals; lines that start with `#` are comments. The header row is
 *
 *   kind,integrand,estimator,other,n,replicates,seed,variance_bound,
 *   baseline_variance,baseline_replicates,kurtosis,other_kurtosis,tail_class,
 *   pareto_k
 *
 * kind = variance: the variance of one estimate of `estimator` on `integrand`
 *   from n inner evaluations is at most variance_bound. Also tested on the same
 *   row: the bias (a t-test, when the row has a reference) and nonfinite == 0.
 * kind = ordering: `estimator`'s variance is at most `other`'s on `integrand`
 *   at n (an F-test); variance_bound and the baseline columns stay empty.
 * replicates and seed are what `mcvar check` runs when it is not given a sweep
 * (with a sweep, each row's own M is used). baseline_variance and
 * baseline_replicates record where a bound came from (empty when written by
 * hand); kurtosis (and other_kurtosis, for the ordering's `other`) is the
 * excess kurtosis of the estimates at this n, measured on the baseline (empty
 * means 0, normal estimates). tail_class (light, heavy, infinite; core/pareto.h)
 * and pareto_k are the baseline cell's tail class and k-hat on variance rows:
 * they choose the test (reports/check.c); empty means light, and a file with
 * the first 12 columns only reads as all light. Specs are canonical, as
 * sweep.csv writes them.
 * A cell with zero variance (to rounding) is bounded by rounding's floor,
 * (1e-13 |I|)^2, and its bias must stay below MC_ZERO_BIAS |I|. */
#ifndef MC_BOUNDS_FILE_H
#define MC_BOUNDS_FILE_H

#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/pareto.h"

extern const char mc_bounds_header[];

typedef enum mc_bound_kind { MC_BOUND_VARIANCE, MC_BOUND_ORDERING } mc_bound_kind;

typedef struct mc_bound {
    mc_bound_kind kind;
    char *integrand, *estimator;
    char *other;                  /* ordering: the estimator that must not do better; else NULL */
    uint64_t n, replicates, seed;
    double variance_bound;        /* variance rows; NaN for orderings */
    double baseline_variance;     /* NaN when not given */
    uint64_t baseline_replicates; /* 0 when not given */
    double kurtosis, other_kurtosis; /* excess, clamped at 0 when used */
    mc_tail_class tail_class;     /* the baseline's (variance rows); light when not given */
    double pareto_k;              /* the baseline's k-hat; NaN when not given */
    int line;                     /* in the bounds file; 0 when built in memory */
    int column[3];                /* of the integrand, estimator and other fields */
} mc_bound;

typedef struct mc_bounds {
    mc_bound *items;
    size_t count;
} mc_bounds;

/* Read a bounds file; errors say FILE:LINE:COL (MC_EUSAGE). Free with
 * mc_bounds_free, also after a failure. */
mc_status mc_bounds_read(const char *path, mc_bounds *out, mc_error *err);
/* Write through a temporary file and a rename; comment (may be NULL) becomes
 * `#` lines at the top. */
mc_status mc_bounds_write(const char *path, const mc_bounds *b, const char *comment,
                          mc_error *err);
void mc_bounds_free(mc_bounds *b);
/* Append a copy of b (its strings duplicated) to out. */
mc_status mc_bounds_add(mc_bounds *out, const mc_bound *b, mc_error *err);

#endif
