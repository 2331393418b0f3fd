/* distribution.c: discrete distributions for choosing among weighted items
 * (a light by its power): pbrt's piecewise-constant 1-D distribution
 * (PiecewiseConstant1D, Pharr, Jakob, Humphreys, pbrt-v4 section A.4) and
 * Walker's alias table (Walker 1977) built by Vose's method (Vose 1991,
 * "A linear algorithm for generating random numbers with a given distribution").
 *
 * Both guarantee that a bin of weight 0 is never chosen, for every u in [0, 1),
 * and both hand back the unused randomness of u as u_remapped in [0, 1) so that
 * one uniform number can choose the item and then sample within it. */
#include "core/warp.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The sum of n weights, or -1 if one is negative or not finite or the sum
 * overflows. */
static double checked_sum(const double *w, size_t n)
{
    double sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!(w[i] >= 0) || !isfinite(w[i]))
            return -1.0;
        sum += w[i];
    }
    return isfinite(sum) ? sum : -1.0;
}

int mc_distribution1d_init(mc_distribution1d *d, const double *weights, size_t n)
{
    memset(d, 0, sizeof *d);
    double total = n ? checked_sum(weights, n) : -1.0;
    if (total < 0)
        return -1;
    d->func = malloc(n * sizeof *d->func);
    d->cdf = malloc((n + 1) * sizeof *d->cdf);
    if (!d->func || !d->cdf) {
        mc_distribution1d_free(d);
        return -1;
    }
    d->n = n;
    /* all-zero weights: every bin equally likely (pbrt does the same) */
    for (size_t i = 0; i < n; i++)
        d->func[i] = total > 0 ? weights[i] : 1.0;
    if (!(total > 0))
        total = (double)n;
    /* cdf[i] = (w_0 + ... + w_{i-1}) / total. The running sum repeats the
     * additions of the total in the same order, so it reaches total exactly
     * at the last positive bin and cdf = 1 from there on: trailing zero bins
     * have cdf[i] = 1 > u and can never be chosen. */
    double running = 0.0;
    d->cdf[0] = 0.0;
    for (size_t i = 0; i < n; i++) {
        running += d->func[i];
        d->cdf[i + 1] = running / total;
    }
    d->cdf[n] = 1.0;
    d->integral = total / (double)n;
    return 0;
}

void mc_distribution1d_free(mc_distribution1d *d)
{
    if (!d)
        return;
    free(d->func);
    free(d->cdf);
    memset(d, 0, sizeof *d);
}

/* The bin o with cdf[o] <= u < cdf[o + 1]: the largest o in [0, n) with
 * cdf[o] <= u. A zero-weight bin has cdf[o] == cdf[o + 1], so it is never the
 * largest such o. */
static size_t find_bin(const mc_distribution1d *d, double u)
{
    size_t lo = 0, hi = d->n - 1;
    while (lo < hi) {
        size_t mid = lo + (hi - lo + 1) / 2;
        if (d->cdf[mid] <= u)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

size_t mc_distribution1d_sample_discrete(const mc_distribution1d *d, double u, double *pmf,
                                         double *u_remapped)
{
    size_t o = find_bin(d, u);
    if (pmf)
        *pmf = mc_distribution1d_pmf(d, o);
    if (u_remapped)
        *u_remapped = mc_below_one((u - d->cdf[o]) / (d->cdf[o + 1] - d->cdf[o]));
    return o;
}

double mc_distribution1d_sample(const mc_distribution1d *d, double u, double *pdf, size_t *bin)
{
    double du;
    size_t o = mc_distribution1d_sample_discrete(d, u, NULL, &du);
    if (bin)
        *bin = o;
    if (pdf)
        *pdf = d->func[o] / d->integral;
    /* Rounding can put (o + du) / n just outside [o/n, (o+1)/n), where the pdf
     * is another bin's. fma(x, n, -k) rounds x n - k once, so its sign is exact:
     * step x back inside by ulps. */
    double n = (double)d->n, x = ((double)o + du) / n;
    while (fma(x, n, -(double)o) < 0)
        x = nextafter(x, 1.0);
    while (fma(x, n, -(double)(o + 1)) >= 0)
        x = nextafter(x, 0.0);
    return x;
}

double mc_distribution1d_pmf(const mc_distribution1d *d, size_t bin)
{
    return bin < d->n ? d->func[bin] / (d->integral * (double)d->n) : 0.0;
}

int mc_alias_table_init(mc_alias_table *t, const double *weights, size_t n)
{
    memset(t, 0, sizeof *t);
    double total = n ? checked_sum(weights, n) : -1.0;
    if (total < 0)
        return -1;
    t->prob = malloc(n * sizeof *t->prob);
    t->alias = malloc(n * sizeof *t->alias);
    t->pmf = malloc(n * sizeof *t->pmf);
    size_t *work = malloc(n * sizeof *work); /* small from the front, large from the back */
    if (!t->prob || !t->alias || !t->pmf || !work) {
        free(work);
        mc_alias_table_free(t);
        return -1;
    }
    t->n = n;
    size_t n_small = 0, n_large = 0;
    for (size_t i = 0; i < n; i++) {
        t->pmf[i] = total > 0 ? weights[i] / total : 1.0 / (double)n;
        t->prob[i] = t->pmf[i] * (double)n; /* scaled: mean 1 */
        t->alias[i] = i;
        if (t->prob[i] < 1.0)
            work[n_small++] = i;
        else
            work[n - 1 - n_large++] = i;
    }
    /* Vose: pair a small bin s with a large bin l; s keeps prob[s] of its
     * column and gives the rest to l, whose excess shrinks by 1 - prob[s]. */
    while (n_small > 0 && n_large > 0) {
        size_t s = work[--n_small];
        size_t l = work[n - n_large];
        t->alias[s] = l;
        /* (p_l - 1) + p_s rather than (p_l + p_s) - 1: the excess is small */
        t->prob[l] = (t->prob[l] - 1.0) + t->prob[s];
        if (t->prob[l] < 1.0) {
            n_large--; /* l moves from the large end to the small end */
            work[n_small++] = l;
        }
    }
    /* What is left differs from 1 by rounding only: the remaining columns hold
     * as much mass as there are of them, and no weight-0 bin can be among them. */
    for (size_t k = 0; k < n_small; k++)
        t->prob[work[k]] = 1.0;
    for (size_t k = 0; k < n_large; k++)
        t->prob[work[n - 1 - k]] = 1.0;
    free(work);
    return 0;
}

void mc_alias_table_free(mc_alias_table *t)
{
    if (!t)
        return;
    free(t->prob);
    free(t->alias);
    free(t->pmf);
    memset(t, 0, sizeof *t);
}
