/* stats.h: the one accumulator, the quantiles the tests and checks use, and
 * Pearson's chi-square test with pooled cells.
 *
 * mc_accum is Welford's online mean and sum of squared deviations (Welford 1962)
 * with the pairwise merge of Chan, Golub and LeVeque (1979):
 *   n = na + nb, delta = mean_b - mean_a,
 *   mean = mean_a + delta * nb / n,  M2 = M2a + M2b + delta^2 na nb / n.
 * It never forms sum(x^2) - n mean^2, which cancels catastrophically when the
 * spread is small beside the mean (tests/test_core.c shows both). The
 * distributions' quantiles come from GSL's cumulative distribution functions,
 * not from hand-written code; a sample's quantile is a selection (stats.c). */
#ifndef MC_STATS_H
#define MC_STATS_H

#include <stddef.h>
#include <stdint.h>

typedef struct mc_accum {
    double n;    /* a count, in double so merges of huge counts stay exact to 2^53 */
    double mean;
    double m2;   /* sum of squared deviations from the mean */
} mc_accum;

static inline void mc_accum_add(mc_accum *a, double x)
{
    a->n += 1.0;
    double delta = x - a->mean;
    a->mean += delta / a->n;
    a->m2 += delta * (x - a->mean);
}

/* a <- a merged with b (Chan et al.). */
void mc_accum_merge(mc_accum *a, const mc_accum *b);
/* The unbiased sample variance S^2 = M2 / (n - 1); NaN when n < 2. */
double mc_accum_variance(const mc_accum *a);

/* Quantiles: the p-quantile of each distribution (GSL). */
double mc_chi2_quantile(double p, double dof);
double mc_student_t_quantile(double p, double dof);
double mc_normal_quantile(double p);
double mc_fdist_quantile(double p, double dof1, double dof2);
/* Upper tail probabilities (p-values). */
double mc_chi2_upper(double x, double dof);
double mc_student_t_two_sided(double t, double dof);
double mc_fdist_upper(double x, double dof1, double dof2);
double mc_binomial_upper(unsigned k, double p, unsigned n); /* P(X >= k) */

/* The p-quantile of v[0..n) as the order statistic at floor(p (n - 1)) (no
 * interpolation): the value a sort of v would put at that index, NaNs ranked
 * above every number; NaN when n = 0. It selects in O(n) expected time and
 * reorders v in place without sorting it (ties equal under ==, so -0 and +0
 * may trade places). */
double mc_select_quantile(double *v, size_t n, double p);

/* The per-test level that keeps the family-wise false-alarm rate at alpha over
 * m independent tests (Sidak 1967): 1 - (1 - alpha)^(1/m). */
double mc_sidak(double alpha, double m);

/* The (1 - alpha) confidence interval for a variance from S^2 of m samples:
 *   [(m-1) S^2 / chi2_{1-alpha/2}, (m-1) S^2 / chi2_{alpha/2}]. */
void mc_variance_interval(double s2, double m, double alpha, double *lo, double *hi);

/* The same interval with the bootstrap in place of the chi-square law (Efron
 * and Tibshirani, "An Introduction to the Bootstrap", 1993): the quantiles
 * q_a of S*^2 / S^2 over b resamples of y[m] with replacement, drawn from a
 * generator seeded with seed, give [S^2 / q_{1-alpha/2}, S^2 / q_{alpha/2}],
 * as the chi-square interval is [S^2 / c_{1-alpha/2}, S^2 / c_{alpha/2}] with c
 * the quantiles of S^2 / sigma^2 under normal y. NaN bounds when out of memory
 * or S^2 = 0. */
void mc_bootstrap_variance_interval(const double *y, size_t m, double alpha, size_t b,
                                    uint64_t seed, double *lo, double *hi);

/* Pearson's chi-square test of observed counts against expected ones, after
 * Mitsuba 3's ChiSquareTest: cells are taken in increasing expected count, and
 * those below min_expected are pooled (with the next ones, until the pool
 * reaches min_expected). Where Mitsuba makes one pool of them all, here each
 * pool is closed once it reaches min_expected and a new one begun (a remainder
 * joins the last), so that a small sample still leaves degrees of freedom;
 * the groups depend on the expected counts only, so the law is unchanged.
 * dof = groups and cells used - 1; p from GSL's chi-square upper tail. Any count in a cell of expected count 0 makes the test fail outright
 * (p = 0, zero_expected_hits > 0), as do fewer than two usable cells (p = 0). */
typedef struct mc_chi2_result {
    double statistic;
    double dof;
    double p_value;
    size_t pooled_cells;        /* cells merged into the pool */
    double zero_expected_hits;  /* samples in cells whose expected count is 0 */
} mc_chi2_result;
void mc_chi2_pooled(const double *observed, const double *expected, size_t cells,
                    double min_expected, mc_chi2_result *result);

#endif
