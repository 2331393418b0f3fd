/* stats.c: accumulator merge and GSL-backed quantiles (stats.h). */
#include "stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>

#include "core/rng.h"

void mc_accum_merge(mc_accum *a, const mc_accum *b)
{
    if (b->n == 0)
        return;
    if (a->n == 0) {
        *a = *b;
        return;
    }
    double n = a->n + b->n;
    double delta = b->mean - a->mean;
    a->mean += delta * (b->n / n);
    a->m2 += b->m2 + delta * delta * (a->n * b->n / n);
    a->n = n;
}

double mc_accum_variance(const mc_accum *a) { return a->n < 2 ? NAN : a->m2 / (a->n - 1.0); }

double mc_chi2_quantile(double p, double dof) { return gsl_cdf_chisq_Pinv(p, dof); }
double mc_student_t_quantile(double p, double dof) { return gsl_cdf_tdist_Pinv(p, dof); }
double mc_normal_quantile(double p) { return gsl_cdf_ugaussian_Pinv(p); }
double mc_fdist_quantile(double p, double dof1, double dof2) { return gsl_cdf_fdist_Pinv(p, dof1, dof2); }
double mc_chi2_upper(double x, double dof) { return gsl_cdf_chisq_Q(x, dof); }
double mc_student_t_two_sided(double t, double dof) { return 2.0 * gsl_cdf_tdist_Q(fabs(t), dof); }
double mc_fdist_upper(double x, double dof1, double dof2) { return gsl_cdf_fdist_Q(x, dof1, dof2); }

double mc_binomial_upper(unsigned k, double p, unsigned n)
{
    return k == 0 ? 1.0 : gsl_cdf_binomial_Q(k - 1, p, n);
}

double mc_sidak(double alpha, double m) { return -expm1(log1p(-alpha) / m); }

void mc_variance_interval(double s2, double m, double alpha, double *lo, double *hi)
{
    double dof = m - 1.0;
    *lo = dof * s2 / mc_chi2_quantile(1.0 - alpha / 2.0, dof);
    *hi = dof * s2 / mc_chi2_quantile(alpha / 2.0, dof);
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void swap_doubles(double *a, double *b)
{
    double t = *a;
    *a = *b;
    *b = t;
}

/* Reorder v[0..n) (n >= 1, no NaN) so that v[k] holds the value a sort would
 * put there, and return it. Hoare's FIND (Hoare, "Algorithm 65: Find", 1961):
 * partition around the median of the first, middle and last values and keep
 * the side that holds k. Inputs that defeat the median of three (an organ
 * pipe, say) would make that quadratic, so once a round budget of
 * 2 log2(n) + 4 is spent the rest of the range is sorted instead, as in
 * Musser's introselect ("Introspective sorting and selection algorithms",
 * 1997). */
static double select_kth(double *v, size_t n, size_t k)
{
    ptrdiff_t lo = 0, hi = (ptrdiff_t)n - 1, want = (ptrdiff_t)k;
    int budget = 4;
    for (size_t m = n; m > 1; m >>= 1)
        budget += 2;
    while (hi > lo) {
        if (budget-- == 0) {
            qsort(v + lo, (size_t)(hi - lo + 1), sizeof *v, by_double);
            break;
        }
        ptrdiff_t mid = lo + (hi - lo) / 2;
        if (v[mid] < v[lo])
            swap_doubles(&v[mid], &v[lo]);
        if (v[hi] < v[lo])
            swap_doubles(&v[hi], &v[lo]);
        if (v[hi] < v[mid])
            swap_doubles(&v[hi], &v[mid]);
        double pivot = v[mid];
        /* afterwards v[lo..j] <= pivot <= v[i..hi], and what lies between equals pivot */
        ptrdiff_t i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (pivot < v[j])
                j--;
            if (i <= j)
                swap_doubles(&v[i++], &v[j--]);
        }
        if (want <= j)
            hi = j;
        else if (want >= i)
            lo = i;
        else
            break;
    }
    return v[want];
}

double mc_select_quantile(double *v, size_t n, double p)
{
    /* the NaNs go last, as a sort that orders them above every number would put them */
    size_t numbers = 0;
    for (size_t i = 0; i < n; i++)
        if (!isnan(v[i]))
            swap_doubles(&v[numbers++], &v[i]);
    if (n == 0)
        return NAN;
    size_t k = (size_t)floor(p * (double)(n - 1));
    return k < numbers ? select_kth(v, numbers, k) : NAN;
}

void mc_bootstrap_variance_interval(const double *y, size_t m, double alpha, size_t b,
                                    uint64_t seed, double *lo, double *hi)
{
    *lo = *hi = NAN;
    mc_accum all = {0};
    for (size_t j = 0; j < m; j++)
        mc_accum_add(&all, y[j]);
    double s2 = mc_accum_variance(&all);
    double *ratio = malloc((b ? b : 1) * sizeof *ratio);
    if (!ratio || !(s2 > 0.0) || b < 2) {
        free(ratio);
        return;
    }
    mc_rng r;
    mc_rng_seed(&r, seed);
    for (size_t i = 0; i < b; i++) {
        mc_accum a = {0};
        for (size_t j = 0; j < m; j++)
            mc_accum_add(&a, y[(size_t)(mc_rng_double(&r) * (double)m)]);
        ratio[i] = mc_accum_variance(&a) / s2;
    }
    qsort(ratio, b, sizeof *ratio, by_double);
    double q_lo = ratio[(size_t)floor(alpha / 2.0 * (double)(b - 1))];
    double q_hi = ratio[(size_t)ceil((1.0 - alpha / 2.0) * (double)(b - 1))];
    free(ratio);
    *lo = s2 / q_hi;
    *hi = q_lo > 0.0 ? s2 / q_lo : INFINITY;
}

/* Pearson's chi-square with pooling (stats.h). */

typedef struct cell_count {
    double expected, observed;
} cell_count;

static int by_expected(const void *a, const void *b)
{
    double x = ((const cell_count *)a)->expected, y = ((const cell_count *)b)->expected;
    return (x > y) - (x < y);
}

void mc_chi2_pooled(const double *observed, const double *expected, size_t cells,
                    double min_expected, mc_chi2_result *r)
{
    memset(r, 0, sizeof *r);
    cell_count *c = malloc(cells * sizeof *c);
    if (!c) {
        r->p_value = NAN;
        return;
    }
    for (size_t i = 0; i < cells; i++)
        c[i] = (cell_count){expected[i], observed[i]};
    qsort(c, cells, sizeof *c, by_expected);
    /* The groups depend on the expected counts alone, so X^2 keeps its
     * chi-square law. last_e, last_o: the last group flushed, to absorb a
     * remainder below min_expected. */
    double pool_e = 0.0, pool_o = 0.0, last_e = 0.0, last_o = 0.0, stat = 0.0, used = 0.0;
    for (size_t i = 0; i < cells; i++) {
        if (c[i].expected == 0) {
            r->zero_expected_hits += c[i].observed;
            continue;
        }
        if (c[i].expected < min_expected || pool_e > 0) {
            pool_e += c[i].expected;
            pool_o += c[i].observed;
            r->pooled_cells++;
            if (pool_e >= min_expected) {
                stat += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
                used += 1.0;
                last_e = pool_e;
                last_o = pool_o;
                pool_e = pool_o = 0.0;
            }
            continue;
        }
        double d = c[i].observed - c[i].expected;
        stat += d * d / c[i].expected;
        used += 1.0;
    }
    if (pool_e > 0) {
        if (last_e > 0) { /* merge the remainder into the last group */
            stat -= (last_o - last_e) * (last_o - last_e) / last_e;
            pool_e += last_e;
            pool_o += last_o;
        } else {
            used += 1.0;
        }
        stat += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
    }
    free(c);
    r->statistic = stat;
    r->dof = used - 1.0;
    if (r->zero_expected_hits > 0 || !(r->dof >= 1))
        r->p_value = 0.0;
    else
        r->p_value = mc_chi2_upper(stat, r->dof);
}
