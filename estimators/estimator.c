/* estimator.c: building estimators from specs, binding them to integrands. */
#include "estimator.h"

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
    if (!status) {
        char what[128];
        snprintf(what, sizeof what, "estimator '%s'", type->name);
        status = mc_spec_check_keys(&spec, type->params, what, err);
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
        if (status) {
            mc_estimator_free(est);
            est = NULL;
        }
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

void mc_estimator_free_plan(mc_plan *plan) { free(plan); }

double mc_estimator_variance_order(const mc_estimator *est, const mc_plan *plan,
                                   const mc_integrand *ig, size_t n)
{
    return est->type->variance_order ? est->type->variance_order(plan, ig, n) : NAN;
}

double mc_variance_order_independent(const mc_plan *plan, const mc_integrand *ig, size_t n)
{
    return -1.0;
}
