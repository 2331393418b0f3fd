/* stats.c: accumulator merge and GSL-backed quantiles (stats.h). */
#include "stats.h"

#include <math.h>

#include <gsl/gsl_cdf.h>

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
