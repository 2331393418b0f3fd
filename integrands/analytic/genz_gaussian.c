/* genz_gaussian.c: Genz's Gaussian family on [0,1]^d (Genz 1984),
 *
 *   f(x) = exp(-sum_i a_i^2 (x_i - u_i)^2).
 *
 * A product of 1-D Gaussians, so
 *   int_0^1 exp(-a^2 (x - u)^2) dx = sqrt(pi)/(2a) [erf(a (1 - u)) + erf(a u)],
 * a sum of two non-negative erf values for u in [0, 1] (1 when a = 0), and
 * E[f^2] is the same product with a -> sqrt(2) a. erf(z)/a keeps full relative
 * precision as a -> 0 because erf does (erf z ~ 2z/sqrt(pi)).
 * Default a = 5 (width 1/5 at u = 0.5). */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>

static const mc_param gaussian_params[] =
    MC_GENZ_PARAMS("5", "inverse width per coordinate, each in [0, 1000]");

static void gaussian_eval(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                          double *f, mc_counters *counters)
{
    const mc_genz *g = ig->data;
    double a2[MC_GENZ_MAX_D];
    for (int j = 0; j < g->d; j++)
        a2[j] = g->a[j] * g->a[j];
    for (size_t i = 0; i < count; i++) {
        const double *xi = x + i * (size_t)g->d;
        double e = 0.0;
        for (int j = 0; j < g->d; j++) {
            double t = xi[j] - g->u[j];
            e += a2[j] * t * t;
        }
        f[i] = exp(-e);
    }
}

/* int_0^1 exp(-a^2 (x - u)^2) dx. */
static double gauss_1d(double a, double u)
{
    if (a == 0.0)
        return 1.0;
    return 0.5 * sqrt(M_PI) / a * (erf(a * (1.0 - u)) + erf(a * u));
}

static mc_status gaussian_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    static const mc_genz_family family = {5.0, 0.0, 1e3, gaussian_eval};
    mc_status s = mc_genz_create(spec, ig, &family, err);
    if (s)
        return s;
    const mc_genz *g = ig->data;
    double integral = 1.0, second = 1.0;
    for (int j = 0; j < g->d; j++) {
        integral *= gauss_1d(g->a[j], g->u[j]);
        second *= gauss_1d(M_SQRT2 * g->a[j], g->u[j]);
    }
    mc_analytic_set_reference(ig, integral);
    ig->techniques[0].second_moment = second;
    return MC_OK;
}

const mc_integrand_type mc_integrand_genz_gaussian = {
    .name = "genz-gaussian",
    .summary = "Genz Gaussian exp(-sum a_i^2 (x_i - u_i)^2) on [0,1]^d",
    .params = gaussian_params,
    .create = gaussian_create,
    .destroy = mc_genz_destroy,
};
