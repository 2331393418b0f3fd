/* cos_power.c: f(w) = cos^n theta over the hemisphere about +z (solid angle,
 * measure 2 pi; x = w, a unit vector). With z = cos theta and dw = dz dphi,
 *
 *   I = 2 pi int_0^1 z^n dz = 2 pi/(n+1).
 *
 * Techniques and the second moments int f^2/p dw of the one-sample estimator
 * (Hanrahan, "Monte Carlo Integration", 2003, "Sampling BRDFs"; core/warp.h):
 *   uniform      p = 1/(2 pi):            4 pi^2/(2n+1)
 *   cosine       p = z/pi:                pi^2/n, infinite at n = 0 (int dz/z)
 *   phong-lobe   p = (n+1)/(2 pi) z^n:    I^2, exact importance sampling (f/p = I)
 * Stratified sampling of the uniform map (cos theta = u_0) sees f = u_0^n:
 * smooth for n >= 1/2, order -(1 + 2/2) = -2; for 0 < n < 1/2 the row of strata
 * at the horizon, where f' is unbounded, dominates with -(3/2 + n); n = 0 is a
 * constant (no slope). Default n = 4. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>
#include <stdlib.h>

typedef struct cos_power {
    mc_hemisphere_lobe lobe; /* exponent n: the Phong-lobe technique matches f */
    double n;
} cos_power;

static const mc_param cos_power_params[] = {
    {"n", "real", "4", "the power of cos theta, in [0, 10000]"},
    {NULL, NULL, NULL, NULL},
};

static void cos_power_eval(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                           double *f, mc_counters *counters)
{
    const cos_power *c = ig->data;
    for (size_t i = 0; i < count; i++) {
        double z = x[3 * i + 2];
        f[i] = z > 0.0 ? pow(z, c->n) : 0.0;
    }
}

static mc_status cos_power_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    double n;
    mc_status s = mc_spec_real(spec, "n", 4.0, 0.0, 1e4, &n, err);
    if (s)
        return s;
    cos_power *c = malloc(sizeof *c);
    if (!c)
        return mc_error_set(err, MC_EIO, "out of memory");
    c->lobe.exponent = n;
    c->n = n;
    ig->data = c;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "cos-power:n=");
    mc_strbuf_real(&sb, n);
    ig->canonical = mc_strbuf_take(&sb);

    double pi2 = M_PI * M_PI;
    double integral = 2.0 * M_PI / (n + 1.0);
    ig->domain = "hemisphere";
    ig->measure = 2.0 * M_PI;
    ig->dim_x = 3;
    ig->eval = cos_power_eval;
    ig->n_techniques = 3;
    ig->techniques[0] = mc_hemisphere_technique_uniform();
    ig->techniques[0].second_moment = 4.0 * pi2 / (2.0 * n + 1.0);
    ig->techniques[1] = mc_hemisphere_technique_cosine();
    ig->techniques[1].second_moment = n > 0.0 ? pi2 / n : HUGE_VAL;
    ig->techniques[2] = mc_hemisphere_technique_phong_lobe();
    ig->techniques[2].second_moment = integral * integral;
    mc_analytic_prefer_lowest_moment(ig);
    ig->n_mis_default = 2;
    ig->mis_default[0] = 1;
    ig->mis_default[1] = 2;
    mc_analytic_set_reference(ig, integral);
    ig->stratified_slope = n == 0.0 ? 0.0 : n >= 0.5 ? -2.0 : -(1.5 + n);
    return MC_OK;
}

static void cos_power_destroy(mc_integrand *ig) { free(ig->data); }

const mc_integrand_type mc_integrand_cos_power = {
    .name = "cos-power",
    .summary = "cos^n theta over the hemisphere; I = 2 pi/(n+1)",
    .params = cos_power_params,
    .create = cos_power_create,
    .destroy = cos_power_destroy,
};
