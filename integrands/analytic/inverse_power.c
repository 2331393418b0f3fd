/* inverse_power.c: f(x) = x^-p on (0,1], 0 < p < 1: a finite integral whose
 * estimators can have infinite variance, for the harness's variance-unreliable
 * diagnostic.
 *
 *   I = 1/(1 - p).
 *
 * Techniques and second moments int f^2/q:
 *   uniform  q = 1, x = 1 - u (in (0, 1], so x = 0 is never drawn):
 *              1/(1 - 2p) for p < 1/2, +infinity for p >= 1/2;
 *   power    q = (1 - s) x^-s, x = (1 - u)^(1/(1-s)) by inverting the CDF x^(1-s):
 *              int x^(s-2p) dx/(1 - s) = 1/((1 - s)(1 + s - 2p)) for 2p - s < 1,
 *              +infinity otherwise.
 * s <= 0.9 keeps x = (1 - u)^(1/(1-s)) >= (2^-53)^10 from underflowing to 0.
 * With s < p the proposal has lighter tails than f, so the weights f/q =
 * x^(s-p)/(1-s) are unbounded even where the variance is finite; with s = p it
 * is exact. The defaults p = 0.6, s = 0.3 give infinite variance under uniform
 * sampling and a finite variance with an infinite fourth moment under power:
 * both make the sample variance unreliable.
 * Stratified sampling of the uniform map: the last stratum, where f ~ h^-p,
 * dominates, Var = O(n^-(2 - 2p)) for p < 1/2; none exists for p >= 1/2. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>
#include <stdlib.h>

typedef struct inverse_power {
    double p, s;
} inverse_power;

static const mc_param inverse_power_params[] = {
    {"p", "real", "0.6", "the power, in (0, 1)"},
    {"s", "real", "0.3", "the power of the `power` technique's density (1-s) x^-s, in [0, 0.9]"},
    {NULL, NULL, NULL, NULL},
};

static void inverse_power_eval(const mc_integrand *ig, const void *ctx, const double *x,
                               size_t count, double *f, mc_counters *counters)
{
    double p = ((const inverse_power *)ig->data)->p;
    for (size_t i = 0; i < count; i++)
        f[i] = pow(x[i], -p);
}

static void uniform_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                           double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        x[i] = 1.0 - u[i];
        pdf[i] = 1.0;
    }
}

static void uniform_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                        double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = x[i] > 0.0 && x[i] <= 1.0 ? 1.0 : 0.0;
}

static void power_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                         double *x, double *pdf, mc_counters *counters)
{
    double s = ((const inverse_power *)ig->data)->s;
    for (size_t i = 0; i < count; i++) {
        x[i] = pow(1.0 - u[i], 1.0 / (1.0 - s));
        pdf[i] = (1.0 - s) * pow(x[i], -s);
    }
}

static void power_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                      double *pdf, mc_counters *counters)
{
    double s = ((const inverse_power *)ig->data)->s;
    for (size_t i = 0; i < count; i++)
        pdf[i] = x[i] > 0.0 && x[i] <= 1.0 ? (1.0 - s) * pow(x[i], -s) : 0.0;
}

static mc_status inverse_power_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    double p, s;
    mc_status st = mc_spec_real(spec, "p", 0.6, 0.0, 1.0, &p, err);
    if (!st)
        st = mc_spec_real(spec, "s", 0.3, 0.0, 0.9, &s, err);
    if (!st && !(p > 0.0 && p < 1.0))
        st = mc_error_set(err, MC_EUSAGE, "spec '%s': key 'p' must lie strictly between 0 and 1",
                          spec->text);
    if (st)
        return st;
    inverse_power *d = malloc(sizeof *d);
    if (!d)
        return mc_error_set(err, MC_EIO, "out of memory");
    d->p = p;
    d->s = s;
    ig->data = d;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "inverse-power:p=");
    mc_strbuf_real(&sb, p);
    mc_strbuf_printf(&sb, ",s=");
    mc_strbuf_real(&sb, s);
    ig->canonical = mc_strbuf_take(&sb);

    ig->domain = "(0,1]";
    ig->measure = 1.0;
    ig->dim_x = 1;
    ig->eval = inverse_power_eval;
    ig->n_techniques = 2;
    ig->techniques[0] = (mc_technique){
        .name = "uniform",
        .dim_u = 1,
        .sample = uniform_sample,
        .pdf = uniform_pdf,
        .second_moment = p < 0.5 ? 1.0 / (1.0 - 2.0 * p) : HUGE_VAL,
    };
    ig->techniques[1] = (mc_technique){
        .name = "power",
        .dim_u = 1,
        .sample = power_sample,
        .pdf = power_pdf,
        .second_moment = 2.0 * p - s < 1.0 ? 1.0 / ((1.0 - s) * (1.0 + s - 2.0 * p)) : HUGE_VAL,
    };
    /* power whatever the moments: it is the importance technique of this family. */
    ig->preferred_technique = 1;
    ig->n_mis_default = 2;
    ig->mis_default[0] = 0;
    ig->mis_default[1] = 1;
    mc_analytic_set_reference(ig, 1.0 / (1.0 - p));
    ig->stratified_slope = p < 0.5 ? -(2.0 - 2.0 * p) : 0.0;
    return MC_OK;
}

static void inverse_power_destroy(mc_integrand *ig) { free(ig->data); }

const mc_integrand_type mc_integrand_inverse_power = {
    .name = "inverse-power",
    .summary = "x^-p on (0,1]; infinite variance under uniform sampling for p >= 1/2",
    .params = inverse_power_params,
    .create = inverse_power_create,
    .destroy = inverse_power_destroy,
};
