/* importance.c: importance sampling, (1/n) sum f(x_i)/p(x_i) with x_i ~ p, one
 * technique of the integrand (Hanrahan, "Monte Carlo Integration", 2003,
 * "Importance Sampling"; unbiased wherever p > 0 on the support of f). Default:
 * the integrand's preferred technique. The n samples are the n points of the
 * sampler (sampler=), as in uniform.c. */
#include "estimators/estimator.h"
#include "estimators/one_sample.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct importance_plan {
    mc_plan base;
    int technique;
} importance_plan;

static const mc_param importance_params_doc[] = {
    {"technique", "name", "preferred", "the technique to sample (the integrand's preferred one by default)"},
    MC_SAMPLER_PARAM,
    {NULL, NULL, NULL, NULL},
};

static mc_status importance_create(const mc_spec *spec, mc_estimator *est, mc_error *err)
{
    return mc_technique_key_create(spec, est, "importance", err);
}

static mc_status importance_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                                 char *why, size_t why_size)
{
    const char *technique = est->params;
    int t = mc_resolve_technique(ig, technique, why, why_size);
    if (t < 0)
        return MC_EUSAGE;
    if (!mc_techniques_cover(ig, &t, NULL, 1, why, why_size))
        return MC_OK;
    if (!technique && t == 0) {
        snprintf(why, why_size, "no importance technique (only uniform)");
        return MC_OK;
    }
    char canonical[256];
    snprintf(canonical, sizeof canonical, "importance:technique=%s", ig->techniques[t].name);
    importance_plan *pl = (importance_plan *)mc_plan_alloc_sampled(sizeof *pl, canonical, est);
    pl->technique = t;
    mc_status s = mc_one_sample_check(&pl->base, ig, t, why, why_size);
    if (s)
        mc_estimator_free_plan(&pl->base);
    else
        *plan = &pl->base;
    return s;
}

static void importance_estimate(const mc_plan *plan, const mc_integrand *ig, size_t n,
                                mc_run *run, double *out)
{
    const importance_plan *pl = (const importance_plan *)plan;
    mc_estimate_mean(plan, ig, pl->technique, n, run, out);
}

static bool importance_estimate_replicates(const mc_plan *plan, const mc_integrand *ig, size_t n,
                                           mc_run *run, uint64_t cell_hash, const uint64_t *items,
                                           size_t n_items, uint64_t first, uint64_t count,
                                           double *out)
{
    const importance_plan *pl = (const importance_plan *)plan;
    return mc_estimate_mean_replicates(plan, ig, pl->technique, n, run, cell_hash, items, n_items,
                                       first, count, out);
}

const mc_estimator_type mc_estimator_importance = {
    .name = "importance",
    .summary = "x ~ p for one technique of the integrand; f/p",
    .params = importance_params_doc,
    .create = importance_create,
    .bind = importance_bind,
    .estimate = importance_estimate,
    .estimate_replicates = importance_estimate_replicates,
    .variance_order = mc_variance_order_sampled,
    .takes_sampler = true,
};
