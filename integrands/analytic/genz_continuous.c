/* genz_continuous.c: Genz's continuous family on [0,1]^d (Genz 1984),
 *
 *   f(x) = exp(-sum_i a_i |x_i - u_i|),
 *
 * continuous with a kink at x_i = u_i. A product of 1-D integrals,
 *   int_0^1 exp(-a |x - u|) dx = [(1 - e^{-a u}) + (1 - e^{-a (1-u)})] / a
 *                              = -[expm1(-a u) + expm1(-a (1 - u))] / a
 * (1 when a = 0; expm1 keeps precision for small a u), and E[f^2] is the same
 * with a -> 2a. The kinks leave f Lipschitz, so jittered strata still reach the
 * smooth order -(1 + 2/d). Default a = 5. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>

static const mc_param continuous_params[] =
    MC_GENZ_PARAMS("5", "decay rate per coordinate, each in [0, 1000]");

static void continuous_eval(const mc_integrand *ig, const void *ctx, const double *x,
                            size_t count, double *f, mc_counters *counters)
{
    const mc_genz *g = ig->data;
    for (size_t i = 0; i < count; i++) {
        const double *xi = x + i * (size_t)g->d;
        double e = 0.0;
        for (int j = 0; j < g->d; j++)
            e += g->a[j] * fabs(xi[j] - g->u[j]);
        f[i] = exp(-e);
    }
}

/* int_0^1 exp(-a |x - u|) dx. */
static double continuous_1d(double a, double u)
{
    if (a == 0.0)
        return 1.0;
    return -(expm1(-a * u) + expm1(-a * (1.0 - u))) / a;
}

static mc_status continuous_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    static const mc_genz_family family = {5.0, 0.0, 1e3, continuous_eval};
    mc_status s = mc_genz_create(spec, ig, &family, err);
    if (s)
        return s;
    const mc_genz *g = ig->data;
    double integral = 1.0, second = 1.0;
    for (int j = 0; j < g->d; j++) {
        integral *= continuous_1d(g->a[j], g->u[j]);
        second *= continuous_1d(2.0 * g->a[j], g->u[j]);
    }
    mc_analytic_set_reference(ig, integral);
    ig->techniques[0].second_moment = second;
    return MC_OK;
}

const mc_integrand_type mc_integrand_genz_continuous = {
    .name = "genz-continuous",
    .summary = "Genz continuous exp(-sum a_i |x_i - u_i|) on [0,1]^d",
    .params = continuous_params,
    .create = continuous_create,
    .destroy = mc_genz_destroy,
};
