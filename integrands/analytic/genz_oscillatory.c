/* genz_oscillatory.c: Genz's oscillatory family on [0,1]^d (Genz 1984),
 *
 *   f(x) = cos(2 pi u_1 + sum_i a_i x_i).
 *
 * Integral, as the real part of a product of complex 1-D integrals:
 *   int_0^1 e^{i a x} dx = (e^{i a} - 1)/(i a) = e^{i a/2} sinc(a/2),
 *   I = Re[e^{i 2 pi u_1} prod_i e^{i a_i/2} sinc(a_i/2)]
 *     = cos(2 pi u_1 + sum_i a_i/2) prod_i sinc(a_i/2),
 * which has no cancellation at any d (sinc(0) = 1 covers a_i = 0).
 * Second moment, from cos^2 t = (1 + cos 2t)/2 and the same product with 2a:
 *   E[f^2] = (1 + cos(4 pi u_1 + sum_i a_i) prod_i sinc(a_i)) / 2.
 * Only u_1 enters f; u_2..u_d are accepted (and echoed) so that every Genz
 * family takes the same keys. Default a = 2: I is far from 0 for d <= 10. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>

static const mc_param oscillatory_params[] =
    MC_GENZ_PARAMS("2", "frequency per coordinate, each in [-1000, 1000]");

static void oscillatory_eval(const mc_integrand *ig, const void *ctx, const double *x,
                             size_t count, double *f, mc_counters *counters)
{
    const mc_genz *g = ig->data;
    double phase = 2.0 * M_PI * g->u[0];
    for (size_t i = 0; i < count; i++) {
        const double *xi = x + i * (size_t)g->d;
        double t = phase;
        for (int j = 0; j < g->d; j++)
            t += g->a[j] * xi[j];
        f[i] = cos(t);
    }
}

static double sinc(double t) { return t == 0.0 ? 1.0 : sin(t) / t; }

/* cos(phase + sum_i s a_i/2) prod_i sinc(s a_i/2): int cos(phase + s a.x). */
static double cos_integral(const mc_genz *g, double phase, double s)
{
    double sum = 0.0, prod = 1.0;
    for (int j = 0; j < g->d; j++) {
        sum += 0.5 * s * g->a[j];
        prod *= sinc(0.5 * s * g->a[j]);
    }
    return cos(phase + sum) * prod;
}

static mc_status oscillatory_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    static const mc_genz_family family = {2.0, -1000.0, 1000.0, oscillatory_eval};
    mc_status s = mc_genz_create(spec, ig, &family, err);
    if (s)
        return s;
    const mc_genz *g = ig->data;
    double phase = 2.0 * M_PI * g->u[0];
    mc_analytic_set_reference(ig, cos_integral(g, phase, 1.0));
    ig->techniques[0].second_moment = 0.5 * (1.0 + cos_integral(g, 2.0 * phase, 2.0));
    return MC_OK;
}

const mc_integrand_type mc_integrand_genz_oscillatory = {
    .name = "genz-oscillatory",
    .summary = "Genz oscillatory cos(2 pi u_1 + sum a_i x_i) on [0,1]^d",
    .params = oscillatory_params,
    .create = oscillatory_create,
    .destroy = mc_genz_destroy,
};
