/* analytic_common.c: the Genz parameter block, the hemisphere techniques and
 * create() bookkeeping shared by the analytic families (analytic_common.h). */
#include "integrands/analytic/analytic_common.h"

#include <math.h>
#include <stdlib.h>

#include "core/warp.h"

mc_status mc_genz_create(const mc_spec *spec, mc_integrand *ig, const mc_genz_family *family,
                         mc_error *err)
{
    long d;
    mc_status s = mc_spec_int(spec, "d", 2, 1, MC_GENZ_MAX_D, &d, err);
    if (s)
        return s;
    mc_genz *g = calloc(1, sizeof *g);
    if (!g)
        return mc_error_set(err, MC_EIO, "out of memory");
    g->d = (int)d;
    s = mc_spec_reals(spec, "a", (size_t)d, family->a_default, family->a_lo, family->a_hi, g->a,
                      err);
    if (!s)
        s = mc_spec_reals(spec, "u", (size_t)d, 0.5, 0.0, 1.0, g->u, err);
    if (s) {
        free(g);
        return s;
    }
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "%s:d=%ld,a=", ig->type->name, d);
    mc_strbuf_reals(&sb, g->a, (size_t)d, true);
    mc_strbuf_printf(&sb, ",u=");
    mc_strbuf_reals(&sb, g->u, (size_t)d, true);
    ig->canonical = mc_strbuf_take(&sb);
    ig->data = g;
    ig->domain = "unit-cube";
    ig->measure = 1.0;
    ig->dim_x = g->d;
    ig->eval = family->eval;
    ig->n_techniques = 1;
    ig->techniques[0] = mc_technique_unit_cube(g->d);
    ig->preferred_technique = 0;
    ig->stratified_slope = -(1.0 + 2.0 / (double)d);
    return MC_OK;
}

void mc_genz_destroy(mc_integrand *ig) { free(ig->data); }

/* Hemisphere techniques: batches over the warps of core/warp.h. */

static mc_vec2 u2(const double *u, size_t i) { return (mc_vec2){u[2 * i], u[2 * i + 1]}; }

static void store(double *x, size_t i, mc_vec3 w)
{
    x[3 * i] = w.x;
    x[3 * i + 1] = w.y;
    x[3 * i + 2] = w.z;
}

static mc_vec3 load(const double *x, size_t i) { return (mc_vec3){x[3 * i], x[3 * i + 1], x[3 * i + 2]}; }

static void uniform_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                           double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        mc_vec3 w = mc_sample_hemisphere_uniform(u2(u, i));
        store(x, i, w);
        pdf[i] = mc_hemisphere_uniform_pdf(w);
    }
}

static void uniform_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                        double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = mc_hemisphere_uniform_pdf(load(x, i));
}

static void cosine_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                          double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        mc_vec3 w = mc_sample_hemisphere_cosine(u2(u, i));
        store(x, i, w);
        pdf[i] = mc_hemisphere_cosine_pdf(w);
    }
}

static void cosine_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                       double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = mc_hemisphere_cosine_pdf(load(x, i));
}

static void lobe_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                        double *x, double *pdf, mc_counters *counters)
{
    double e = ((const mc_hemisphere_lobe *)ig->data)->exponent;
    for (size_t i = 0; i < count; i++) {
        mc_vec3 w = mc_sample_phong_lobe(u2(u, i), e);
        store(x, i, w);
        pdf[i] = mc_phong_lobe_pdf(w, e);
    }
}

static void lobe_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                     double *pdf, mc_counters *counters)
{
    double e = ((const mc_hemisphere_lobe *)ig->data)->exponent;
    for (size_t i = 0; i < count; i++)
        pdf[i] = mc_phong_lobe_pdf(load(x, i), e);
}

mc_technique mc_hemisphere_technique_uniform(void)
{
    return (mc_technique){.name = "uniform", .dim_u = 2, .sample = uniform_sample,
                          .pdf = uniform_pdf, .second_moment = NAN};
}

mc_technique mc_hemisphere_technique_cosine(void)
{
    return (mc_technique){.name = "cosine", .dim_u = 2, .sample = cosine_sample,
                          .pdf = cosine_pdf, .second_moment = NAN};
}

mc_technique mc_hemisphere_technique_phong_lobe(void)
{
    return (mc_technique){.name = "phong-lobe", .dim_u = 2, .sample = lobe_sample,
                          .pdf = lobe_pdf, .second_moment = NAN};
}

void mc_analytic_set_reference(mc_integrand *ig, double value)
{
    ig->has_reference = true;
    ig->reference = value;
    ig->reference_stderr = 0.0;
}

void mc_analytic_prefer_lowest_moment(mc_integrand *ig)
{
    int best = 0;
    for (int t = 1; t < ig->n_techniques; t++) {
        double m = ig->techniques[t].second_moment;
        if (isfinite(m) && (best == 0 || m < ig->techniques[best].second_moment))
            best = t;
    }
    ig->preferred_technique = best;
}

mc_status mc_analytic_fail(mc_integrand *ig, mc_status status)
{
    free(ig->data);
    ig->data = NULL;
    free(ig->canonical);
    ig->canonical = NULL;
    return status;
}
