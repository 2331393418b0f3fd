/* uniform.c: the basic Monte Carlo estimator, (measure / n) sum f(x_i) with x_i
 * uniform over the domain (technique 0); Hanrahan, "Monte Carlo Integration",
 * 2003, "Review: Basic MC Estimator". For a nested integrand each evaluation
 * gets its own outer sample; the n samples are the n points of the sampler
 * (sampler=, independent by default), one point a sample. */
#include "estimators/estimator.h"
#include "estimators/one_sample.h"

#include <string.h>

static const mc_param uniform_params[] = {MC_SAMPLER_PARAM, {NULL, NULL, NULL, NULL}};

static mc_status uniform_create(const mc_spec *spec, mc_estimator *est, mc_error *err)
{
    est->canonical = strdup("uniform");
    return MC_OK;
}

static mc_status uniform_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                              char *why, size_t why_size)
{
    mc_plan *pl = mc_plan_alloc_sampled(sizeof(mc_plan), "uniform", est);
    mc_status s = mc_one_sample_check(pl, ig, 0, why, why_size);
    if (s)
        mc_estimator_free_plan(pl);
    else
        *plan = pl;
    return s;
}

static void uniform_estimate(const mc_plan *plan, const mc_integrand *ig, size_t n, mc_run *run,
                             double *out)
{
    mc_estimate_mean(plan, ig, 0, n, run, out);
}

static bool uniform_estimate_replicates(const mc_plan *plan, const mc_integrand *ig, size_t n,
                                        mc_run *run, uint64_t cell_hash, const uint64_t *items,
                                        size_t n_items, uint64_t first, uint64_t count, double *out)
{
    return mc_estimate_mean_replicates(plan, ig, 0, n, run, cell_hash, items, n_items, first,
                                       count, out);
}

const mc_estimator_type mc_estimator_uniform = {
    .name = "uniform",
    .summary = "x uniform over the domain (technique 0): the basic estimator",
    .params = uniform_params,
    .create = uniform_create,
    .bind = uniform_bind,
    .estimate = uniform_estimate,
    .estimate_replicates = uniform_estimate_replicates,
    .variance_order = mc_variance_order_sampled,
    .takes_sampler = true,
};
