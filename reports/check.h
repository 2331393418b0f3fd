/* check.h: CI variance bounds (docs/DESIGN.md, "CI bounds"): the bounds file, the
 * tests `mcvar check` applies, and `mcvar bounds`, which writes a bounds file
 * from a large-M baseline sweep. check.c's header gives the statistics.
 *
 * The bounds file is CSV (RFC 4180: a spec with a comma is quoted), `.`
 * decimals; lines that start with `#` are comments. The header row is
 *
 *   kind,integrand,estimator,other,n,replicates,seed,variance_bound,
 *   baseline_variance,baseline_replicates,kurtosis,other_kurtosis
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
 * means 0, normal estimates). Specs are canonical, as sweep.csv writes them.
 * A cell with zero variance (to rounding) is bounded by rounding's floor,
 * (1e-13 |I|)^2, and its bias must stay below MC_ZERO_BIAS |I|. */
#ifndef MC_CHECK_H
#define MC_CHECK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "core/error.h"
#include "reports/row.h"

/* The family-wise false-alarm rate of `mcvar check` by default. */
#define MC_CHECK_ALPHA 0.01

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

typedef struct mc_bounds_options {
    double headroom;      /* variance_bound = headroom * baseline variance */
    uint64_t replicates;  /* M that `mcvar check` will run per cell */
    uint64_t seed;        /* the seed it will run with */
    bool orderings;       /* also state "E's variance <= uniform's" where the
                             baseline shows E at most ordering_ratio of uniform's */
    double ordering_ratio;
} mc_bounds_options;

/* Bounds from a baseline sweep: one variance bound per row with a finite
 * variance (zero-variance rows get rounding's floor; rows whose variance
 * diagnostic fired, or whose variance is NaN, are skipped and counted in
 * *skipped, which may be NULL). Caller frees out. */
mc_status mc_bounds_from_rows(const mc_row *rows, size_t count, const mc_bounds_options *opt,
                              mc_bounds *out, size_t *skipped, mc_error *err);

/* One test's outcome on one run. */
typedef struct mc_test {
    bool done;          /* the test applied (e.g. a bias test needs a reference) */
    double statistic;   /* T (chi-square), t, or F */
    double critical;    /* the value it must not exceed (|t| for the bias test) */
    double dof1, dof2;  /* degrees of freedom (dof2: F's denominator) */
    double p;           /* p-value */
    bool fail;
} mc_test;

/* The figures of one run of one bound. */
typedef struct mc_run_figures {
    bool present;       /* the rows exist (sweep mode) */
    uint64_t replicates, other_replicates;
    double variance, other_variance, mean, reference, bias, bias_stderr;
    uint64_t nonfinite, other_nonfinite;
    mc_test variance_test, bias_test, order_test;
} mc_run_figures;

typedef struct mc_verdict {
    mc_run_figures run[2]; /* run[1]: the re-run on a fresh block of seeds */
    int runs;              /* 1, or 2 when re-run */
    bool fail_variance, fail_bias, fail_order, fail_nonfinite, missing;
    bool fail;
} mc_verdict;

typedef struct mc_check_result {
    mc_verdict *verdicts;  /* parallel to the bounds */
    size_t count;
    size_t tests;          /* m: the statistical tests in the Sidak family */
    double alpha;          /* family-wise false-alarm rate */
    double level;          /* per test and run */
    bool double_run;       /* a failing cell was to be re-run */
    size_t failures;       /* bounds that fail */
} mc_check_result;

typedef struct mc_check_options {
    double alpha;          /* family-wise false-alarm rate (MC_CHECK_ALPHA) */
    uint64_t first_block;  /* run mode: seed block of the first run (0: the bounds'
                              own seeds); the re-run uses first_block + 1 */
} mc_check_options;

/* Judge the rows of a sweep as they stand (one run, no re-run). A bound whose
 * row is absent fails as missing. Caller frees out with mc_check_result_free. */
mc_status mc_check_rows(const mc_bounds *b, const mc_row *rows, size_t count,
                        const mc_check_options *opt, mc_check_result *out, mc_error *err);

/* Runs one cell for the check: estimator (b's estimator or other) on b's
 * integrand at b's n, replicates and seed, from seed block `block`. check.c
 * never runs an estimator itself; `mcvar check` passes the driver. */
typedef mc_status (*mc_cell_runner)(const mc_bound *b, const char *estimator, uint64_t block,
                                    void *user, mc_row *row, mc_error *err);

/* Run the cells the bounds name, judge them, and re-run (on a fresh block) the
 * cells of every failing bound: a test fails only if it fails on both runs. */
mc_status mc_check_run(const mc_bounds *b, const mc_check_options *opt, mc_cell_runner run,
                       void *user, mc_check_result *out, mc_error *err);

void mc_check_result_free(mc_check_result *r);

/* Print every failing bound with its figures, then a summary line. */
void mc_check_print(FILE *out, const char *bounds_path, const mc_bounds *b,
                    const mc_check_result *r);

#endif
