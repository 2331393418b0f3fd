/* genz_product_peak.c: Genz's product-peak family on [0,1]^d (Genz 1984),
 *
 *   f(x) = prod_i (a_i^-2 + (x_i - u_i)^2)^-1 = prod_i a_i^2 / (1 + a_i^2 t_i^2),
 *   t_i = x_i - u_i.
 *
 * It is a product, so I and E[f^2] are products of 1-D integrals. With
 * s = a t (ds = a dt), from s_0 = -a u to s_1 = a (1 - u):
 *   int a^2/(1 + s^2) dt       = a [atan s]                         (integral)
 *   int a^4/(1 + s^2)^2 dt     = a^3/2 [atan s + s/(1 + s^2)]      (second moment)
 * For u in [0, 1] each bracket is a sum of non-negative terms: no cancellation.
 * Default a = 5 (peaks of half-width 1/5 at u = 0.5). */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>

static const mc_param product_peak_params[] =
    MC_GENZ_PARAMS("5", "peak sharpness per coordinate, each in [0.001, 1000]");

static void product_peak_eval(const mc_integrand *ig, const void *ctx, const double *x,
                              size_t count, double *f, mc_counters *counters)
{
    const mc_genz *g = ig->data;
    double inv_a2[MC_GENZ_MAX_D];
    for (int j = 0; j < g->d; j++)
        inv_a2[j] = 1.0 / (g->a[j] * g->a[j]);
    for (size_t i = 0; i < count; i++) {
        const double *xi = x + i * (size_t)g->d;
        double p = 1.0;
        for (int j = 0; j < g->d; j++) {
            double t = xi[j] - g->u[j];
            p *= inv_a2[j] + t * t;
        }
        f[i] = 1.0 / p;
    }
}

static mc_status product_peak_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    static const mc_genz_family family = {5.0, 1e-3, 1e3, product_peak_eval};
    mc_status s = mc_genz_create(spec, ig, &family, err);
    if (s)
        return s;
    const mc_genz *g = ig->data;
    double integral = 1.0, second = 1.0;
    for (int j = 0; j < g->d; j++) {
        double a = g->a[j];
        double s1 = a * (1.0 - g->u[j]), s0 = a * g->u[j]; /* the lower limit is -s0 */
        integral *= a * (atan(s1) + atan(s0));
        second *= 0.5 * a * a * a * (atan(s1) + atan(s0) + s1 / (1.0 + s1 * s1) + s0 / (1.0 + s0 * s0));
    }
    mc_analytic_set_reference(ig, integral);
    ig->techniques[0].second_moment = second;
    return MC_OK;
}

const mc_integrand_type mc_integrand_genz_product_peak = {
    .name = "genz-product-peak",
    .summary = "Genz product peak prod (a_i^-2 + (x_i - u_i)^2)^-1 on [0,1]^d",
    .params = product_peak_params,
    .create = product_peak_create,
    .destroy = mc_genz_destroy,
};
