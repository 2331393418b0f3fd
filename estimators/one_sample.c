/* one_sample.c: the batched one-sample estimator F = term + f(x)/p(x)
 * (Hanrahan, "Monte Carlo Integration", 2003: "Review: Basic MC Estimator"
 * and "Importance Sampling"), every component of a vector-valued f from the
 * same samples. */
#include "one_sample.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void mc_run_inner_rows(const mc_integrand *ig, mc_run *run, const mc_outer_result *results,
                       size_t m, const int *technique, const double *const *u,
                       mc_inner_rows *rows)
{
    mc_scratch *s = run->scratch;
    size_t dim_x = (size_t)ig->dim_x, nv = (size_t)ig->n_values, n = 0;
    const double *us[MC_MAX_OUTER_BATCH];
    int techs[MC_MAX_OUTER_BATCH];
    for (size_t j = 0; j < m; j++) {
        if (results[j].inner_zero)
            continue;
        rows->ctx[n] = ig->d_outer > 0 ? mc_run_ctx(run, j) : s->ctx;
        us[n] = u[j];
        techs[n++] = technique[j];
    }
    rows->count = n;
    /* Each run of consecutive rows of one technique in one sample_rows call
     * where it has one, else row by row; in row order either way. (Gathering
     * a technique's rows from the whole block, through a copy, was no
     * faster.) */
    for (size_t a = 0, b; a < n; a = b) {
        const mc_technique *t = &ig->techniques[techs[a]];
        for (b = a + 1; t->sample_rows && b < n && techs[b] == techs[a]; b++)
            ;
        if (t->sample_rows)
            t->sample_rows(ig, rows->ctx + a, us + a, b - a, s->x + a * dim_x, rows->pdf + a,
                           &run->counters);
        else
            t->sample(ig, rows->ctx[a], us[a], 1, s->x + a * dim_x, rows->pdf + a,
                      &run->counters);
    }
    if (ig->eval_rows) {
        ig->eval_rows(ig, rows->ctx, s->x, n, rows->f, &run->counters);
        return;
    }
    for (size_t i = 0; i < n; i++)
        ig->eval(ig, rows->ctx[i], s->x + i * dim_x, 1, rows->f + i * nv, &run->counters);
}

/* mc_one_sample_batch with row i of item items[i] (NULL: every row of
 * run->item). */
static const double *one_sample_rows(const mc_integrand *ig, int t, const double *u,
                                     size_t count, const uint64_t *items, mc_run *run)
{
    const mc_technique *tech = &ig->techniques[t];
    mc_scratch *s = run->scratch;
    mc_counters *c = &run->counters;
    double *values = s->f;
    size_t k = (size_t)ig->n_values;
    c->evals += count;
    c->dims += count * (uint64_t)mc_one_sample_dims(ig, t);

    if (!ig->outer) {
        if (tech->identity) {
            /* x = u, p = 1 / measure: skip the copy. */
            ig->eval(ig, NULL, u, count, values, c);
            if (ig->measure != 1.0)
                for (size_t i = 0; i < count * k; i++)
                    values[i] *= ig->measure;
            return values;
        }
        tech->sample(ig, NULL, u, count, s->x, s->pdf, c);
        ig->eval(ig, NULL, s->x, count, values, c);
        for (size_t i = 0; i < count; i++)
            for (size_t j = 0; j < k; j++)
                values[i * k + j] = s->pdf[i] > 0 ? values[i * k + j] / s->pdf[i] : 0.0;
        return values;
    }

    size_t stride = (size_t)mc_one_sample_dims(ig, t);
    c->outer += count;
    /* Outer stages by blocks (mc_run_outer_many: a pixel's camera rays
     * together), then the block's inner samples, each row in its own context
     * (mc_run_inner_rows: its shadow rays together). */
    mc_outer_result results[MC_MAX_OUTER_BATCH];
    size_t block = ig->d_outer > 0 ? MC_MAX_OUTER_BATCH : 1;
    for (size_t start = 0; start < count; start += block) {
        size_t m = count - start < block ? count - start : block;
        if (ig->d_outer > 0) {
            uint64_t item[MC_MAX_OUTER_BATCH];
            for (size_t i = 0; i < m; i++)
                item[i] = items ? items[start + i] : run->item;
            mc_run_outer_many(ig, run, item, u + start * stride, stride, m, results);
        } else
            results[0] = mc_run_outer(ig, run, u + start * stride);
        int technique[MC_MAX_OUTER_BATCH];
        const double *inner[MC_MAX_OUTER_BATCH];
        for (size_t i = 0; i < m; i++) {
            technique[i] = t;
            inner[i] = u + (start + i) * stride + ig->d_outer;
        }
        mc_inner_rows made;
        mc_run_inner_rows(ig, run, results, m, technique, inner, &made);
        size_t n = 0;
        for (size_t i = start; i < start + m; i++) {
            const mc_outer_result *r = &results[i - start];
            double *value = values + i * k;
            for (size_t j = 0; j < k; j++)
                value[j] = r->term[j];
            if (r->inner_zero)
                continue;
            double pdf = made.pdf[n];
            const double *f = made.f + n++ * k;
            if (pdf > 0)
                for (size_t j = 0; j < k; j++)
                    value[j] += f[j] / pdf;
        }
    }
    return values;
}

const double *mc_one_sample_batch(const mc_integrand *ig, int t, const double *u, size_t count,
                                  mc_run *run)
{
    return one_sample_rows(ig, t, u, count, NULL, run);
}

void mc_sum_values(const mc_integrand *ig, const double *values, size_t count, double *sums,
                   mc_run *run)
{
    int k = ig->n_values;
    bool finite = true;
    if (k == 1) {
        double sum = mc_tail_sum_values(run->tail, values, count);
        sums[0] += sum;
        finite = isfinite(sum);
    } else {
        if (run->tail)
            for (size_t i = 0; i < count; i++) {
                double reported = mc_integrand_report(ig, values + i * (size_t)k);
                mc_tail_add_values(run->tail, &reported, 1);
            }
        double batch[MC_MAX_VALUES] = {0};
        for (size_t i = 0; i < count; i++)
            for (int j = 0; j < k; j++)
                batch[j] += values[i * (size_t)k + (size_t)j];
        for (int j = 0; j < k; j++) {
            sums[j] += batch[j];
            finite = finite && isfinite(batch[j]);
        }
    }
    /* A NaN or an infinity among the values makes a sum non-finite, so the
     * values need a second look only then (a finite sum can also overflow). */
    if (finite)
        return;
    for (size_t i = 0; i < count; i++) {
        bool bad = false;
        for (int j = 0; j < k; j++)
            bad = bad || !isfinite(values[i * (size_t)k + (size_t)j]);
        run->counters.nonfinite += bad;
    }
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

bool mc_techniques_cover(const mc_integrand *ig, const int *t, const double *fraction, int count,
                         char *why, size_t why_size)
{
    unsigned missed = ~0u;
    for (int i = 0; i < count; i++)
        if (!fraction || fraction[i] > 0)
            missed &= ig->techniques[t[i]].misses;
    if (!missed)
        return true;
    int part = 0;
    while (!(missed & (1u << part)))
        part++;
    const char *what = ig->support_parts ? ig->support_parts[part] : "part of f's support";
    int used = 0, len = 0;
    for (int i = 0; i < count && len >= 0 && (size_t)len < why_size; i++)
        if (!fraction || fraction[i] > 0)
            len += snprintf(why + len, why_size - (size_t)len, "%s%s", used++ ? ", " : "",
                            ig->techniques[t[i]].name);
    if (len >= 0 && (size_t)len < why_size)
        snprintf(why + len, why_size - (size_t)len,
                 " never %s %s, where f is not 0 (a biased estimate): add a technique that "
                 "does, e.g. brdf under mis",
                 used == 1 ? "samples" : "sample", what);
    return false;
}

bool mc_unit_cube_only(const mc_integrand *ig, char *why, size_t why_size)
{
    if (ig->outer)
        snprintf(why, why_size, "has an outer stage (it adapts over points x of the unit cube alone)");
    else if (strcmp(ig->domain, "unit-cube"))
        snprintf(why, why_size, "inner domain is %s, not the unit cube", ig->domain);
    else if (!ig->techniques[0].identity || ig->dim_x > MC_MAX_DIM_U)
        snprintf(why, why_size, "its points are not the primary numbers");
    else if (ig->n_values != 1)
        snprintf(why, why_size, "f is vector-valued");
    else
        return true;
    return false;
}

void mc_estimate_mean(const mc_plan *plan, const mc_integrand *ig, int t, size_t n, mc_run *run,
                      double *out)
{
    size_t dims = (size_t)mc_one_sample_dims(ig, t);
    mc_sampler *sampler = mc_one_sample_sampler(plan, ig, t, 0, n, run);
    double sums[MC_MAX_VALUES] = {0};
    for (size_t start = 0; start < n; start += MC_BATCH) {
        size_t count = n - start < MC_BATCH ? n - start : MC_BATCH;
        mc_run_fill(run, sampler, start, count, dims, run->scratch->u);
        const double *values = mc_one_sample_batch(ig, t, run->scratch->u, count, run);
        mc_sum_values(ig, values, count, sums, run);
    }
    for (int j = 0; j < ig->n_values; j++)
        out[j] = sums[j] / (double)n;
}

/* A group of replicates under way (mc_run_replicate_groups): job k's n rows
 * are rows k n .. (k + 1) n - 1 of run->scratch->u, each row's item in item. */
typedef struct mean_group {
    const mc_plan *plan;
    const mc_integrand *ig;
    int technique;
    size_t n;
    uint64_t item[MC_MAX_OUTER_BATCH];
} mean_group;

/* Replicate k's rows, taken as mc_estimate_mean takes them: its sampler, then
 * its n rows (n <= MC_MAX_OUTER_BATCH / 2 < MC_BATCH: one fill). */
static void mean_group_draw(void *state, mc_run *run, size_t k)
{
    mean_group *gr = state;
    size_t dims = (size_t)mc_one_sample_dims(gr->ig, gr->technique);
    mc_sampler *sampler = mc_one_sample_sampler(gr->plan, gr->ig, gr->technique, 0, gr->n, run);
    mc_run_fill(run, sampler, 0, gr->n, dims, run->scratch->u + k * gr->n * dims);
    for (size_t i = 0; i < gr->n; i++)
        gr->item[k * gr->n + i] = run->item;
}

/* The group's g n rows in one batch (their outer stages in one block, then
 * each row's inner sample in row order), then each replicate's values summed
 * on their own and in replicate order, as mc_estimate_mean sums them (the
 * tail is offered the same values in the same order). */
static void mean_group_finish(void *state, mc_run *run, size_t g, double *out)
{
    const mean_group *gr = state;
    const mc_integrand *ig = gr->ig;
    size_t nv = (size_t)ig->n_values;
    const double *values =
        one_sample_rows(ig, gr->technique, run->scratch->u, g * gr->n, gr->item, run);
    for (size_t k = 0; k < g; k++) {
        double sums[MC_MAX_VALUES] = {0};
        mc_sum_values(ig, values + k * gr->n * nv, gr->n, sums, run);
        for (size_t j = 0; j < nv; j++)
            out[k * nv + j] = sums[j] / (double)gr->n;
    }
}

/* A pixel at spp 4 traced its camera rays 4 a call; grouped, 8 a call under
 * -m 2, 64 from -m 16: killeroo-simple under importance:technique=light,
 * render CPU 1.27 s to 1.02 s at spp 4 -m 2 and 6.67 s to 6.23 s at spp 16
 * -m 4 (one thread, medians of 9 and 7 alternating runs). */
bool mc_estimate_mean_replicates(const mc_plan *plan, const mc_integrand *ig, int t, size_t n,
                                 mc_run *run, uint64_t cell_hash, const uint64_t *items,
                                 size_t n_items, uint64_t first, uint64_t count, double *out)
{
    mean_group gr = {.plan = plan, .ig = ig, .technique = t, .n = n};
    return mc_run_replicate_groups(ig, n, run, cell_hash, items, n_items, first, count,
                                   mean_group_draw, mean_group_finish, &gr, out);
}

mc_status mc_one_sample_check(const mc_plan *plan, const mc_integrand *ig, int t, char *why,
                              size_t why_size)
{
    mc_sampler_layout layout;
    mc_one_sample_layout(ig, t, &layout);
    return mc_plan_check_layout(plan, &layout, why, why_size);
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
