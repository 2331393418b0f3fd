/* integrand.c: building integrands from specs, and helpers shared by families. */
#include "integrands/integrand.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void mc_counters_add(mc_counters *to, const mc_counters *from)
{
    to->evals += from->evals;
    to->visibility += from->visibility;
    to->nonfinite += from->nonfinite;
    to->outer += from->outer;
    to->dims += from->dims;
    to->rays_camera += from->rays_camera;
    to->rays_shadow += from->rays_shadow;
    to->rays_brdf += from->rays_brdf;
}

const mc_integrand_type *mc_integrand_type_find(const char *name)
{
    for (const mc_integrand_type *const *t = mc_integrand_types; *t; t++)
        if (!strcmp((*t)->name, name))
            return *t;
    return NULL;
}

mc_status mc_integrand_create(const char *spec_text, mc_integrand **out, mc_error *err)
{
    *out = NULL;
    mc_spec spec;
    mc_status status = mc_spec_parse(spec_text, &spec, err);
    if (status) {
        mc_spec_free(&spec);
        return status;
    }
    const mc_integrand_type *type = mc_integrand_type_find(spec.name);
    if (!type) {
        mc_strbuf names = {0};
        for (const mc_integrand_type *const *t = mc_integrand_types; *t; t++)
            mc_strbuf_printf(&names, " %s", (*t)->name);
        status = mc_error_set(err, MC_EUSAGE, "unknown integrand '%s' (known:%s)", spec.name,
                              names.data);
        mc_strbuf_free(&names);
        mc_spec_free(&spec);
        return status;
    }
    char what[128];
    snprintf(what, sizeof what, "integrand '%s'", type->name);
    status = mc_spec_check_keys(&spec, type->params, what, err);
    mc_integrand *ig = NULL;
    if (!status) {
        ig = calloc(1, sizeof *ig);
        if (!ig)
            status = mc_error_set(err, MC_EIO, "out of memory");
    }
    if (!status) {
        ig->type = type;
        status = type->create(&spec, ig, err);
        if (status) {
            free(ig->canonical);
            free(ig->seed_key);
            free(ig);
            ig = NULL;
        }
    }
    if (!status && ig->n_values == 0) {
        ig->n_values = 1;
        ig->report_value = 0;
        ig->decision_weights[0] = 1.0;
    }
    if (!status && ig->n_items == 0)
        ig->n_items = 1;
    if (!status && !ig->seed_key) {
        ig->seed_key = strdup(ig->canonical);
        if (!ig->seed_key) {
            mc_integrand_free(ig);
            ig = NULL;
            status = mc_error_set(err, MC_EIO, "out of memory");
        }
    }
    mc_spec_free(&spec);
    *out = ig;
    return status;
}

void mc_integrand_free(mc_integrand *ig)
{
    if (!ig)
        return;
    if (ig->type && ig->type->destroy)
        ig->type->destroy(ig);
    free(ig->canonical);
    free(ig->seed_key);
    free(ig);
}

int mc_integrand_dim(const mc_integrand *ig) { return ig->d_outer + ig->techniques[0].dim_u; }

int mc_integrand_technique(const mc_integrand *ig, const char *name)
{
    for (int i = 0; i < ig->n_techniques; i++)
        if (!strcmp(ig->techniques[i].name, name))
            return i;
    return -1;
}

/* Technique 0 of the unit cube: x = u, pdf 1. */
static void unit_cube_sample(const mc_integrand *ig, const void *ctx, const double *u,
                             size_t count, double *x, double *pdf, mc_counters *counters)
{
    memcpy(x, u, count * (size_t)ig->dim_x * sizeof *x);
    for (size_t i = 0; i < count; i++)
        pdf[i] = 1.0;
}

static void unit_cube_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                          double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        bool inside = true;
        for (int k = 0; k < ig->dim_x; k++) {
            double v = x[i * (size_t)ig->dim_x + (size_t)k];
            inside = inside && v >= 0.0 && v < 1.0;
        }
        pdf[i] = inside ? 1.0 : 0.0;
    }
}

mc_technique mc_technique_unit_cube(int dim)
{
    return (mc_technique){
        .name = "uniform",
        .dim_u = dim,
        .identity = true,
        .sample = unit_cube_sample,
        .pdf = unit_cube_pdf,
        .second_moment = NAN,
    };
}
