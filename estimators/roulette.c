/* roulette.c: Russian roulette on the expensive factor (Hanrahan, "Monte
 * Carlo Integration", 2003, "Improving Efficiency: Russian Roulette"; Arvo and
 * Kirk 1990). For f = c v with v in
 * [0, 1] costly (a shadow ray): evaluate the cheap weight w = c/p, continue with
 * probability q = min(1, |w| / threshold), and if continued, evaluate v and
 * weight by 1/q:  E[F] = q (c v / p) / q + (1 - q) 0 = E[f/p]. For a
 * vector-valued c, w is its decision scalar (luminance for pixels), and one
 * decision serves every component.
 *
 * threshold = tau * mean |c/p| over a 32-sample pilot drawn, like every roulette
 * decision, from the replicate's auxiliary stream (run->rng_aux), so tau is
 * relative to the integrand's scale and the sample stream is the one the plain
 * estimator sees: with tau = 0 nothing is ever terminated and the estimate is
 * bit for bit the importance (or uniform) estimate with the same technique. The
 * pilot costs 32 cheap evaluations per replicate, counted in the time columns.
 *
 * Under a sampler (sampler=) the n samples are its n points, one point a
 * sample (outer numbers first); the pilot and the decisions stay on rng_aux,
 * so tau = 0 is still the plain estimator with the same sampler. */
#include "estimators/estimator.h"
#include "estimators/one_sample.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { PILOT_SAMPLES = 32 };

typedef struct roulette_params {
    double tau;
    char *technique; /* NULL: the preferred technique */
} roulette_params;

typedef struct roulette_plan {
    mc_plan base;
    double tau;
    int technique;
} roulette_plan;

static const mc_param roulette_params_doc[] = {
    {"tau", "real", "0.5", "threshold relative to the pilot's mean |c/p|; 0 never terminates"},
    {"technique", "name", "preferred", "the technique of the samples"},
    MC_SAMPLER_PARAM,
    {NULL, NULL, NULL, NULL},
};

static mc_status roulette_create(const mc_spec *spec, mc_estimator *est, mc_error *err)
{
    double tau;
    const char *technique;
    mc_status s = mc_spec_real(spec, "tau", 0.5, 0.0, 1e300, &tau, err);
    if (!s)
        s = mc_spec_word(spec, "technique", NULL, NULL, &technique, err);
    if (s)
        return s;
    roulette_params *p = calloc(1, sizeof *p);
    p->tau = tau;
    p->technique = technique ? strdup(technique) : NULL;
    est->params = p;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "roulette:tau=");
    mc_strbuf_real(&sb, tau);
    if (technique)
        mc_strbuf_printf(&sb, ",technique=%s", technique);
    est->canonical = mc_strbuf_take(&sb);
    return MC_OK;
}

static void roulette_destroy(mc_estimator *est)
{
    roulette_params *p = est->params;
    if (p)
        free(p->technique);
    free(p);
}

static mc_status roulette_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                               char *why, size_t why_size)
{
    const roulette_params *p = est->params;
    int t = mc_resolve_technique(ig, p->technique, why, why_size);
    if (t < 0)
        return MC_EUSAGE;
    if (!mc_techniques_cover(ig, &t, NULL, 1, why, why_size))
        return MC_OK;
    if (!ig->eval_cheap || !ig->eval_visibility) {
        snprintf(why, why_size, "no c*v factorization");
        return MC_OK;
    }
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "roulette:tau=");
    mc_strbuf_real(&sb, p->tau);
    mc_strbuf_printf(&sb, ",technique=%s", ig->techniques[t].name);
    roulette_plan *pl = (roulette_plan *)mc_plan_alloc_sampled(sizeof *pl, sb.data, est);
    mc_strbuf_free(&sb);
    pl->tau = p->tau;
    pl->technique = t;
    mc_status s = mc_one_sample_check(&pl->base, ig, t, why, why_size);
    if (s)
        mc_estimator_free_plan(&pl->base);
    else
        *plan = &pl->base;
    return s;
}

/* One sample at primary numbers u: fixes the context, samples x and returns the
 * cheap weight, the decision scalar of c/p (0 when p is 0 or the inner
 * integral is 0); term[] gets the outer term, x_out and c_out[] the point and
 * c for the visibility stage. */
static double cheap_weight(const mc_integrand *ig, int t, const double *u, mc_run *run,
                           double *term, double *x_out, double *c_out, double *pdf_out)
{
    const mc_technique *tech = &ig->techniques[t];
    mc_scratch *s = run->scratch;
    mc_counters *c = &run->counters;
    const double *u_inner = u;
    for (int v = 0; v < ig->n_values; v++)
        term[v] = 0.0;
    void *ctx = NULL;
    if (ig->outer) {
        c->outer++;
        ctx = s->ctx;
        mc_outer_result r = mc_run_outer(ig, run, u);
        for (int v = 0; v < ig->n_values; v++)
            term[v] = r.term[v];
        if (r.inner_zero) {
            *pdf_out = 0.0;
            return 0.0;
        }
        u_inner = u + ig->d_outer;
    }
    if (tech->identity) {
        memcpy(x_out, u_inner, (size_t)ig->dim_x * sizeof *x_out);
        *pdf_out = 1.0 / ig->measure;
    } else {
        tech->sample(ig, ctx, u_inner, 1, x_out, pdf_out, c);
    }
    if (!(*pdf_out > 0))
        return 0.0;
    ig->eval_cheap(ig, ctx, x_out, 1, c_out, c);
    double decision = 0.0;
    for (int v = 0; v < ig->n_values; v++)
        decision += ig->decision_weights[v] * c_out[v];
    return decision / *pdf_out;
}

static void roulette_estimate(const mc_plan *plan, const mc_integrand *ig, size_t n,
                              mc_run *run, double *out)
{
    const roulette_plan *pl = (const roulette_plan *)plan;
    const mc_technique *tech = &ig->techniques[pl->technique];
    mc_scratch *s = run->scratch;
    mc_counters *c = &run->counters;
    size_t dims = (size_t)mc_one_sample_dims(ig, pl->technique);
    size_t nv = (size_t)ig->n_values;
    double *x = s->x;
    double u[MC_MAX_DIM_U + MC_MAX_DIM_OUTER];
    double term[MC_MAX_VALUES], cv[MC_MAX_VALUES], pdf;

    double threshold = 0.0; /* 0: never terminate */
    if (pl->tau > 0) {
        double pilot = 0.0;
        for (int i = 0; i < PILOT_SAMPLES; i++) {
            mc_rng_fill(&run->rng_aux, u, dims);
            pilot += fabs(cheap_weight(ig, pl->technique, u, run, term, x, cv, &pdf));
        }
        threshold = pl->tau * pilot / PILOT_SAMPLES;
    }

    mc_sampler *sampler = mc_one_sample_sampler(plan, ig, pl->technique, 0, n, run);
    /* Values go through mc_sum_values in batches of MC_BATCH, the order of the
     * plain estimator (one_sample.c). */
    double sums[MC_MAX_VALUES] = {0};
    for (size_t start = 0; start < n; start += MC_BATCH) {
        size_t count = n - start < MC_BATCH ? n - start : MC_BATCH;
        /* The batch's numbers in one fill, as the plain estimator draws them. */
        mc_run_fill(run, sampler, start, count, dims, s->u);
        for (size_t i = 0; i < count; i++) {
            c->evals++;
            c->dims += dims;
            double w = cheap_weight(ig, pl->technique, s->u + i * dims, run, term, x, cv, &pdf);
            double *value = s->f + i * nv;
            for (size_t v = 0; v < nv; v++)
                value[v] = term[v];
            if (w == 0.0)
                continue;
            double q = threshold > 0 ? fmin(1.0, fabs(w) / threshold) : 1.0;
            if (q >= 1.0 || mc_rng_double(&run->rng_aux) < q) {
                c->visibility++;
                double vis = ig->eval_visibility(ig, ig->outer ? s->ctx : NULL, x, c);
                for (size_t v = 0; v < nv; v++) {
                    double f = cv[v] * vis;
                    /* The same arithmetic as the plain estimator (one_sample.c), so
                     * that q = 1 reproduces it exactly. */
                    double fp = tech->identity && !ig->outer ? f * ig->measure : f / pdf;
                    value[v] += q < 1.0 ? fp / q : fp;
                }
            }
        }
        mc_sum_values(ig, s->f, count, sums, run);
    }
    for (size_t v = 0; v < nv; v++)
        out[v] = sums[v] / (double)n;
}

/* With tau > 0 each terminated sample adds noise of its own, independent of
 * the other samples', so the order is -1 whatever the sampler; with tau = 0
 * it is the plain estimator's. */
static double roulette_variance_order(const mc_plan *plan, const mc_integrand *ig, size_t n)
{
    const roulette_plan *pl = (const roulette_plan *)plan;
    return pl->tau > 0 ? -1.0 : mc_variance_order_sampled(plan, ig, n);
}

const mc_estimator_type mc_estimator_roulette = {
    .name = "roulette",
    .summary = "evaluate c, continue to the costly v with probability min(1, |c/p|/threshold)",
    .params = roulette_params_doc,
    .create = roulette_create,
    .bind = roulette_bind,
    .estimate = roulette_estimate,
    .destroy = roulette_destroy,
    .variance_order = roulette_variance_order,
    .takes_sampler = true,
    .uses_aux_stream = true,
};
