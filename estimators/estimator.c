/* estimator.c: building estimators from specs, binding them to integrands. */
#include "estimator.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const mc_estimator_type *mc_estimator_type_find(const char *name)
{
    for (const mc_estimator_type *const *t = mc_estimator_types; *t; t++)
        if (!strcmp((*t)->name, name))
            return *t;
    return NULL;
}

/* The sampler the `sampler` key names (independent by default), its keys
 * left for check_keys. */
static mc_status read_sampler(const mc_spec *spec, mc_sampler_config **out, mc_error *err)
{
    const char *name;
    mc_status s = mc_spec_word(spec, "sampler", "independent", NULL, &name, err);
    return s ? s : mc_sampler_config_parse(spec, name, true, out, err);
}

/* Reject keys that are neither the type's nor the named sampler's. */
static mc_status check_keys(const mc_spec *spec, const mc_param *params,
                            const mc_sampler_config *sampler, const char *what, mc_error *err)
{
    mc_spec own = *spec;
    own.params = malloc((spec->count ? spec->count : 1) * sizeof *own.params);
    if (!own.params)
        return mc_error_set(err, MC_EIO, "out of memory");
    own.count = 0;
    for (size_t i = 0; i < spec->count; i++)
        if (!sampler || !mc_sampler_is_key(sampler->type, spec->params[i].key))
            own.params[own.count++] = spec->params[i];
    mc_status s = mc_spec_check_keys(&own, params, what, err);
    free(own.params);
    return s;
}

mc_status mc_estimator_create(const char *spec_text, mc_estimator **out, mc_error *err)
{
    *out = NULL;
    mc_spec spec;
    mc_status status = mc_spec_parse(spec_text, &spec, err);
    const mc_estimator_type *type = status ? NULL : mc_estimator_type_find(spec.name);
    if (!status && !type) {
        mc_strbuf names = {0};
        for (const mc_estimator_type *const *t = mc_estimator_types; *t; t++)
            mc_strbuf_printf(&names, " %s", (*t)->name);
        status = mc_error_set(err, MC_EUSAGE, "unknown estimator '%s' (known:%s)", spec.name,
                              names.data);
        mc_strbuf_free(&names);
    }
    mc_sampler_config *sampler = NULL;
    if (!status && type->takes_sampler)
        status = read_sampler(&spec, &sampler, err);
    if (!status) {
        char what[128];
        snprintf(what, sizeof what, "estimator '%s'", type->name);
        status = check_keys(&spec, type->params, sampler, what, err);
    }
    mc_estimator *est = NULL;
    if (!status) {
        est = calloc(1, sizeof *est);
        if (!est)
            status = mc_error_set(err, MC_EIO, "out of memory");
    }
    if (!status) {
        est->type = type;
        status = type->create(&spec, est, err);
    }
    if (!status && sampler && strcmp(sampler->type->name, "independent")) {
        mc_strbuf sb = {0};
        mc_strbuf_printf(&sb, "%s%s%s", est->canonical, strchr(est->canonical, ':') ? "," : ":",
                         sampler->keys);
        free(est->canonical);
        est->canonical = mc_strbuf_take(&sb);
        est->sampler = sampler;
        sampler = NULL;
    }
    mc_sampler_config_free(sampler);
    if (status && est) {
        mc_estimator_free(est);
        est = NULL;
    }
    mc_spec_free(&spec);
    *out = est;
    return status;
}

void mc_estimator_free(mc_estimator *est)
{
    if (!est)
        return;
    if (est->type->destroy)
        est->type->destroy(est);
    else
        free(est->params);
    mc_sampler_config_free(est->sampler);
    free(est->canonical);
    free(est);
}

mc_status mc_estimator_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                            char *why, size_t why_size)
{
    *plan = NULL;
    if (why_size)
        why[0] = '\0';
    return est->type->bind(est, ig, plan, why, why_size);
}

mc_plan *mc_plan_alloc(size_t size, const char *canonical)
{
    size_t len = strlen(canonical) + 1;
    char *block = calloc(1, size + len);
    if (!block) {
        fputs("mcvar: out of memory\n", stderr);
        abort();
    }
    mc_plan *plan = (mc_plan *)block;
    plan->canonical = block + size;
    memcpy(plan->canonical, canonical, len);
    return plan;
}

mc_plan *mc_plan_alloc_sampled(size_t size, const char *canonical, const mc_estimator *est)
{
    if (!est->sampler)
        return mc_plan_alloc(size, canonical);
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "%s%s%s", canonical, strchr(canonical, ':') ? "," : ":",
                     est->sampler->keys);
    mc_plan *plan = mc_plan_alloc(size, sb.data);
    mc_strbuf_free(&sb);
    plan->sampler = est->sampler;
    return plan;
}

void mc_estimator_free_plan(mc_plan *plan) { free(plan); }

/* Groups of two over d dimensions (the last one 1-D for odd d) after sizes[*count]. */
static void add_pairs(int d, int *sizes, int *count)
{
    for (int j = 0; j < d; j += 2)
        sizes[(*count)++] = d - j >= 2 ? 2 : 1;
}

void mc_plan_layout(const mc_integrand *ig, int outer_dims, int inner_dims,
                    mc_sampler_layout *layout)
{
    int sizes[MC_SAMPLER_MAX_DIM], count = 0;
    add_pairs(outer_dims, sizes, &count);
    if (ig->outer && inner_dims > 0)
        sizes[count++] = inner_dims;
    else
        add_pairs(inner_dims, sizes, &count);
    if (!count) { /* no numbers at all (a pixel centre lit by a point light) */
        memset(layout, 0, sizeof *layout);
        return;
    }
    mc_error err;
    mc_status s = mc_sampler_layout_groups(sizes, count, layout, &err);
    assert(!s); /* d_outer + dim_u <= MC_MAX_DIM_OUTER + MC_MAX_DIM_U < MC_SAMPLER_MAX_DIM */
    (void)s;
}

mc_status mc_plan_check_layout(const mc_plan *plan, const mc_sampler_layout *layout, char *why,
                               size_t why_size)
{
    if (!plan->sampler || layout->d == 0)
        return MC_OK;
    mc_sampler *s;
    mc_error err = {0};
    mc_status status = mc_sampler_create(plan->sampler, layout, &s, &err);
    mc_sampler_free(s);
    if (status)
        snprintf(why, why_size, "%s", err.msg);
    return status;
}

mc_sampler *mc_run_sampler(mc_run *run, const mc_plan *plan, int slot,
                           const mc_sampler_layout *layout, uint64_t n)
{
    if (!plan->sampler || layout->d == 0)
        return NULL;
    assert(slot >= 0 && slot < MC_SCRATCH_SAMPLERS);
    mc_sampler **s = &run->scratch->samplers[slot];
    if (!*s || (*s)->cfg != plan->sampler || memcmp(&(*s)->layout, layout, sizeof *layout)) {
        mc_sampler_free(*s);
        mc_error err = {0};
        if (mc_sampler_create(plan->sampler, layout, s, &err)) {
            /* bind checked the layout (mc_plan_check_layout): only memory is left */
            fprintf(stderr, "mcvar: %s\n", err.msg);
            abort();
        }
    }
    mc_sampler_randomize(*s, &run->rng, n);
    return *s;
}

bool mc_run_replicate_groups(const mc_integrand *ig, size_t n, mc_run *run, uint64_t cell_hash,
                             const uint64_t *items, size_t n_items, uint64_t first,
                             uint64_t count, void (*draw)(void *state, mc_run *run, size_t k),
                             void (*finish)(void *state, mc_run *run, size_t g, double *out),
                             void *state, double *out)
{
    uint64_t group = ig->outer && ig->d_outer > 0 ? MC_MAX_OUTER_BATCH / n : 0;
    if (group < 2)
        return false;
    /* At n = 1 a group of one job is a lone row, which an integrand may trace
     * apart from a block (a pixel: rtcIntersect1, which on a triangle's edge
     * can pick the other triangle than rtcIntersect1M does): there each item
     * keeps its own groups, as its cell's, so that a lone row of the one is a
     * lone row of the other. From n = 2 every block holds 2 rows or more. */
    size_t runs = n >= 2 ? 1 : n_items;
    uint64_t jobs = (uint64_t)(n_items / runs) * count;
    size_t nv = (size_t)ig->n_values;
    for (size_t r = 0; r < runs; r++)
        for (uint64_t q = 0; q < jobs;) {
            uint64_t end = ((first + q) / group + 1) * group - first;
            if (end > jobs)
                end = jobs;
            size_t g = (size_t)(end - q);
            for (size_t k = 0; k < g; k++) {
                run->item = items[r + (q + k) / count];
                mc_run_seed(run, cell_hash, first + (q + k) % count);
                draw(state, run, k);
            }
            finish(state, run, g, out + (r * jobs + q) * nv);
            q = end;
        }
    return true;
}

double mc_estimator_variance_order(const mc_estimator *est, const mc_plan *plan,
                                   const mc_integrand *ig, size_t n)
{
    return est->type->variance_order ? est->type->variance_order(plan, ig, n) : NAN;
}

double mc_variance_order_independent(const mc_plan *plan, const mc_integrand *ig, size_t n)
{
    return -1.0;
}

double mc_variance_order_sampled(const mc_plan *plan, const mc_integrand *ig, size_t n)
{
    if (!plan->sampler)
        return -1.0;
    const char *name = plan->sampler->type->name;
    if ((strcmp(name, "sobol") && strcmp(name, "pmj02")) || ig->outer || mc_integrand_dim(ig) != 2)
        return NAN;
    if (fabs(ig->stratified_slope - -2.0) < 1e-9) /* -(1 + 2/d), d = 2: smooth */
        return -3.0;
    if (fabs(ig->stratified_slope - -1.5) < 1e-9) /* -(1 + 1/d): a discontinuity */
        return -1.5;
    return NAN;
}
