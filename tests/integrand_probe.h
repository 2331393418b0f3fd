/* integrand_probe.h: the tests' one-point calls into an integrand's callbacks,
 * with room for every component of a vector-valued f (integrands/integrand.h),
 * reduced to the scalar a row reports. */
#ifndef MC_TEST_INTEGRAND_PROBE_H
#define MC_TEST_INTEGRAND_PROBE_H

#include "integrands/integrand.h"

/* The outer stage of the cell's own item. */
static inline mc_outer_result probe_outer(const mc_integrand *ig, const double *u, void *ctx,
                                          mc_counters *counters)
{
    return ig->outer(ig, ig->item, u, ctx, counters);
}

/* The reported scalar of an outer term. */
static inline double probe_term(const mc_integrand *ig, mc_outer_result r)
{
    return mc_integrand_report(ig, r.term);
}

/* The reported scalar of f (or of the cheap factor c) at one point x. */
static inline double probe_eval(const mc_integrand *ig, const void *ctx, const double *x,
                                mc_counters *counters)
{
    double f[MC_MAX_VALUES];
    ig->eval(ig, ctx, x, 1, f, counters);
    return mc_integrand_report(ig, f);
}

static inline double probe_cheap(const mc_integrand *ig, const void *ctx, const double *x,
                                 mc_counters *counters)
{
    double c[MC_MAX_VALUES];
    ig->eval_cheap(ig, ctx, x, 1, c, counters);
    return mc_integrand_report(ig, c);
}

#endif
