/* check.h: the tests `mcvar check` applies to a sweep against a bounds file
 * (reports/bounds_file.h), and `mcvar bounds`, which writes a bounds file from
 * a large-M baseline sweep. check.c's header gives the statistics. */
#ifndef MC_CHECK_H
#define MC_CHECK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "core/error.h"
#include "reports/bounds_file.h"
#include "reports/row.h"

/* The family-wise false-alarm rate of `mcvar check` by default. */
#define MC_CHECK_ALPHA 0.01

typedef struct mc_bounds_options {
    double headroom;      /* variance_bound = headroom * baseline variance */
    uint64_t replicates;  /* M that `mcvar check` will run per cell */
    uint64_t seed;        /* the seed it will run with */
    bool orderings;       /* also state "E's variance <= uniform's" where the
                             baseline shows E at most ordering_ratio of uniform's */
    double ordering_ratio;
} mc_bounds_options;

/* Bounds from a baseline sweep: one variance bound per row, with the row's
 * tail class and k-hat (zero-variance rows get rounding's floor); classes (may
 * be NULL) counts the rows of each mc_tail_class. A row whose variance is NaN
 * (nonfinite samples, or M < 2) is an error: no bound could be honest. Caller
 * frees out. */
mc_status mc_bounds_from_rows(const mc_row *rows, size_t count, const mc_bounds_options *opt,
                              mc_bounds *out, size_t classes[3], mc_error *err);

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
    double variance, other_variance, mean, reference, bias, bias_stderr, pareto_k;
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
    size_t failures;       /* bounds that fail (missing ones included) */
    size_t missing;        /* bounds whose rows the sweep lacks */
    char **unbounded;      /* sweep mode: "ESTIMATOR on INTEGRAND at n = N" of each row
                              that no bound names, in the sweep's order */
    size_t unbounded_count;
} mc_check_result;

typedef struct mc_check_options {
    double alpha;          /* family-wise false-alarm rate (MC_CHECK_ALPHA) */
    uint64_t first_block;  /* run mode: seed block of the first run (0: the bounds'
                              own seeds); the re-run uses first_block + 1 */
} mc_check_options;

/* Judge the rows of a sweep as they stand (one run, no re-run). A bound whose
 * row is absent fails as missing; a row that no bound names is listed as
 * unbounded (`mcvar check --strict` fails on it). Caller frees out with
 * mc_check_result_free. */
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

/* Print every failing bound with its figures, the missing cells (one count
 * line, then one line each), the unbounded rows (likewise), then a summary
 * line. */
void mc_check_print(FILE *out, const char *bounds_path, const mc_bounds *b,
                    const mc_check_result *r);

#endif
