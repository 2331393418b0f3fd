/* one_sample.c: the batched one-sample estimator F = term + f(x)/p(x)
 * (lecture: "Review: Basic MC Estimator" and "Importance Sampling"). */
#include "one_sample.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const double *mc_one_sample_batch(const mc_integrand *ig, int t, const double *u, size_t count,
                                  mc_run *run)
{
    const mc_technique *tech = &ig->techniques[t];
    mc_scratch *s = run->scratch;
    mc_counters *c = &run->counters;
    double *values = s->f;
    c->evals += count;
    c->dims += count * (uint64_t)mc_one_sample_dims(ig, t);

    if (!ig->outer) {
        if (tech->identity) {
            /* x = u, p = 1 / measure: skip the copy. */
            ig->eval(ig, NULL, u, count, values, c);
            if (ig->measure != 1.0)
                for (size_t i = 0; i < count; i++)
                    values[i] *= ig->measure;
            return values;
        }
        tech->sample(ig, NULL, u, count, s->x, s->pdf, c);
        ig->eval(ig, NULL, s->x, count, values, c);
        for (size_t i = 0; i < count; i++)
            values[i] = s->pdf[i] > 0 ? values[i] / s->pdf[i] : 0.0;
        return values;
    }

    size_t stride = (size_t)mc_one_sample_dims(ig, t);
    c->outer += count;
    for (size_t i = 0; i < count; i++) {
        const double *row = u + i * stride;
        mc_outer_result r = ig->outer(ig, row, s->ctx, c);
        double value = r.term;
        if (!r.inner_zero) {
            double f, pdf;
            tech->sample(ig, s->ctx, row + ig->d_outer, 1, s->x, &pdf, c);
            ig->eval(ig, s->ctx, s->x, 1, &f, c);
            if (pdf > 0)
                value += f / pdf;
        }
        values[i] = value;
    }
    return values;
}

double mc_sum_values(const double *values, size_t count, mc_run *run)
{
    mc_tail_add_values(run->tail, values, count);
    /* Four partial sums: the additions overlap instead of waiting on each
     * other (a single chain costs one add latency per sample), and the error
     * grows more slowly than with one running sum. */
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    uint64_t nonfinite = 0;
    size_t i = 0;
    for (; i + 4 <= count; i += 4) {
        s0 += values[i];
        s1 += values[i + 1];
        s2 += values[i + 2];
        s3 += values[i + 3];
    }
    for (; i < count; i++)
        s0 += values[i];
    double sum = (s0 + s1) + (s2 + s3);
    /* A NaN or an infinity among the values makes the sum non-finite, so the
     * values need a second look only then (a finite sum can also overflow). */
    if (!isfinite(sum))
        for (i = 0; i < count; i++)
            nonfinite += !isfinite(values[i]);
    run->counters.nonfinite += nonfinite;
    return sum;
}

int mc_resolve_technique(const mc_integrand *ig, const char *name, char *why, size_t why_size)
{
    if (!name)
        return ig->preferred_technique;
    int t = mc_integrand_technique(ig, name);
    if (t < 0) {
        int len = snprintf(why, why_size, "integrand '%s' has no technique '%s' (it has:",
                           ig->canonical, name);
        for (int i = 0; i < ig->n_techniques && len >= 0 && (size_t)len < why_size; i++)
            len += snprintf(why + len, why_size - (size_t)len, " %s", ig->techniques[i].name);
        if (len >= 0 && (size_t)len < why_size)
            snprintf(why + len, why_size - (size_t)len, ")");
    }
    return t;
}

double mc_estimate_independent(const mc_integrand *ig, int t, size_t n, mc_run *run)
{
    size_t dims = (size_t)mc_one_sample_dims(ig, t);
    double sum = 0.0;
    for (size_t start = 0; start < n; start += MC_BATCH) {
        size_t count = n - start < MC_BATCH ? n - start : MC_BATCH;
        mc_rng_fill(&run->rng, run->scratch->u, count * dims);
        const double *values = mc_one_sample_batch(ig, t, run->scratch->u, count, run);
        sum += mc_sum_values(values, count, run);
    }
    return sum / (double)n;
}

mc_status mc_technique_key_create(const mc_spec *spec, mc_estimator *est, const char *name,
                                  mc_error *err)
{
    const char *technique;
    mc_status s = mc_spec_word(spec, "technique", NULL, NULL, &technique, err);
    if (s)
        return s;
    est->params = technique ? strdup(technique) : NULL;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "%s", name);
    if (technique)
        mc_strbuf_printf(&sb, ":technique=%s", technique);
    est->canonical = mc_strbuf_take(&sb);
    return MC_OK;
}
