/* genz_discontinuous.c: Genz's discontinuous family on [0,1]^d (Genz 1984),
 *
 *   f(x) = 0 if x_1 > u_1 or (d > 1 and x_2 > u_2), else exp(sum_i a_i x_i).
 *
 * A product over coordinates with the first one or two cut at u:
 *   int_0^b e^{a x} dx = expm1(a b)/a  (b when a = 0),
 * b = u_i for the cut coordinates and 1 for the rest; E[f^2] is the same with
 * a -> 2a. The cut is a discontinuity across a hyperplane, so jittered strata
 * give variance O(n^-(1 + 1/d)); with every cut at u = 1 there is none (the
 * smooth order), and a cut at u = 0 makes f = 0 almost everywhere (no slope).
 * a is limited to [-30, 30] so that f^2 <= e^600 stays finite at d = 10.
 * Default a = 2. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>

static const mc_param discontinuous_params[] =
    MC_GENZ_PARAMS("2", "exponential rate per coordinate, each in [-30, 30]");

static int cut_count(const mc_genz *g) { return g->d > 1 ? 2 : 1; }

static void discontinuous_eval(const mc_integrand *ig, const void *ctx, const double *x,
                               size_t count, double *f, mc_counters *counters)
{
    const mc_genz *g = ig->data;
    int cuts = cut_count(g);
    for (size_t i = 0; i < count; i++) {
        const double *xi = x + i * (size_t)g->d;
        bool outside = false;
        for (int j = 0; j < cuts; j++)
            outside = outside || xi[j] > g->u[j];
        if (outside) {
            f[i] = 0.0;
            continue;
        }
        double e = 0.0;
        for (int j = 0; j < g->d; j++)
            e += g->a[j] * xi[j];
        f[i] = exp(e);
    }
}

/* int_0^b e^{a x} dx. */
static double exp_1d(double a, double b) { return a == 0.0 ? b : expm1(a * b) / a; }

static mc_status discontinuous_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    static const mc_genz_family family = {2.0, -30.0, 30.0, discontinuous_eval};
    mc_status s = mc_genz_create(spec, ig, &family, err);
    if (s)
        return s;
    const mc_genz *g = ig->data;
    int cuts = cut_count(g);
    double integral = 1.0, second = 1.0;
    bool any_cut = false, any_empty = false;
    for (int j = 0; j < g->d; j++) {
        double b = j < cuts ? g->u[j] : 1.0;
        integral *= exp_1d(g->a[j], b);
        second *= exp_1d(2.0 * g->a[j], b);
        any_cut = any_cut || b < 1.0;
        any_empty = any_empty || b == 0.0;
    }
    mc_analytic_set_reference(ig, integral);
    ig->techniques[0].second_moment = second;
    double d = (double)g->d;
    ig->stratified_slope = any_empty ? 0.0 : any_cut ? -(1.0 + 1.0 / d) : -(1.0 + 2.0 / d);
    return MC_OK;
}

const mc_integrand_type mc_integrand_genz_discontinuous = {
    .name = "genz-discontinuous",
    .summary = "Genz discontinuous exp(sum a_i x_i) cut at x_1 > u_1, x_2 > u_2 on [0,1]^d",
    .params = discontinuous_params,
    .create = discontinuous_create,
    .destroy = mc_genz_destroy,
};
