/* row.h: one cell's results, the unit every report reads.
 *
 * A row is what the driver measured for (integrand, estimator, n): the columns
 * of sweep.csv in their order (reports/csv.c writes and reads them; the README
 * documents each). Nothing in reports/ runs an estimator or builds an
 * integrand: rows flow one way, from bench/ to the writers, and carry what the
 * reports need to know of the estimator (theory_slope; docs/DESIGN.md,
 * "Layering"). */
#ifndef MC_ROW_H
#define MC_ROW_H

#include <stdbool.h>
#include <stdint.h>

typedef struct mc_row {
    char *integrand;       /* canonical spec */
    char *estimator;       /* canonical spec */
    int dim;
    uint64_t n;
    uint64_t replicates;   /* M */
    uint64_t seed;
    double reference;      /* NaN when none is known */
    double mean;
    double bias;           /* mean - reference */
    double bias_stderr;    /* sqrt(S^2 / M) (and the reference's stderr, in quadrature) */
    double bias_t;         /* bias / bias_stderr */
    double variance;       /* S^2 of the M replicate estimates */
    double variance_lo, variance_hi; /* 95% chi-square interval, M - 1 dof */
    double per_sample_variance;      /* n * variance */
    double rmse;           /* sqrt(bias^2 + variance) */
    double rel_rmse;       /* rmse / |reference| */
    double ns_per_sample;  /* timing: thread CPU ns per inner evaluation */
    double efficiency;     /* timing: 1 / (variance * seconds per estimate) */
    double time_to_1pct_s; /* timing: seconds to a relative RMSE of 1% */
    uint64_t nonfinite;    /* NaN/Inf sample values */
    int threads;           /* timing: threads used */
    /* Columns after the first 22: diagnostics, rays, theory. */
    double kurtosis;       /* sample excess kurtosis of the replicate estimates */
    double max_weight;     /* largest |Y_j - mean| / sum |Y_i - mean|, in [0, 1] */
    bool variance_unreliable; /* the variance diagnostic fired (README: "Diagnostics") */
    uint64_t rays_camera, rays_shadow, rays_brdf;
    double theory_slope;   /* the estimator's declared variance order at n
                              (estimators/estimator.h, variance_order); NaN unknown */
    double pareto_k;       /* generalized Pareto shape of the largest |f/p| of the cell
                              (core/pareto.h); NaN when not fitted */
    /* Not a column of sweep.csv: `mcvar sweep` sets it from the integrand's
     * declaration (a technique whose second_moment is +infinity) before the
     * reports are written, for summary.csv and report.md. */
    bool second_moment_infinite; /* the estimator's second moment is declared infinite */
} mc_row;

void mc_row_free(mc_row *row);

#endif
