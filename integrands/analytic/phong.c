/* phong.c: the reflected-radiance integrand of a diffuse + normalized Phong
 * BRDF under uniform white light, viewed along the normal (+z), so that the
 * specular lobe is about the normal too (Hanrahan, "Monte Carlo
 * Integration", 2003, "Sampling BRDFs"):
 *
 *   f(w) = cos theta * (kd/pi + ks (n+2)/(2 pi) cos^n theta),   w on the hemisphere.
 *
 * With z = cos theta, A = kd/pi, B = ks (n+2)/(2 pi), f = A z + B z^(n+1) and
 *   I = 2 pi (A/2 + B/(n+2)) = kd + ks (the albedo).
 * Techniques and second moments int f^2/p dw = 2 pi int_0^1 f^2/p dz:
 *   uniform     p = 1/(2 pi):   4 pi^2 [A^2/3 + 2AB/(n+3) + B^2/(2n+3)]
 *   cosine      p = z/pi:       2 pi^2 [A^2/2 + 2AB/(n+2) + B^2/(2n+2)]
 *   phong-lobe  exponent n + 1, p = (n+2)/(2 pi) z^(n+1), which matches the
 *               specular term cos * cos^n exactly (its weight is then ks):
 *               4 pi^2/(n+2) [A^2/(2-n) + AB + B^2/(n+2)];
 *               with kd > 0 and n >= 2 the diffuse term's f^2/p ~ z^(1-n) is not
 *               integrable at the horizon: infinite variance (the case for MIS).
 * preferred is the technique with the lowest finite second moment; mis_default
 * is cosine + phong-lobe. Smooth in both primary numbers of the uniform map:
 * stratified order -2. Defaults: kd = 0.3, ks = 0.6, n = 20 (with kd = ks and equal
 * fractions, the balance heuristic of cosine and phong-lobe is exactly f: zero
 * variance, a case worth knowing but a poor default). */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>
#include <stdlib.h>

typedef struct phong {
    mc_hemisphere_lobe lobe; /* exponent n + 1 */
    double kd, ks, n;
    double diffuse, specular; /* A = kd/pi, B = ks (n+2)/(2 pi) */
} phong;

static const mc_param phong_params[] = {
    {"kd", "real", "0.3", "diffuse albedo, in [0, 1]"},
    {"ks", "real", "0.6", "specular albedo, in [0, 1]"},
    {"n", "real", "20", "Phong exponent, in [0, 10000]"},
    {NULL, NULL, NULL, NULL},
};

static void phong_eval(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                       double *f, mc_counters *counters)
{
    const phong *p = ig->data;
    for (size_t i = 0; i < count; i++) {
        double z = x[3 * i + 2];
        f[i] = z > 0.0 ? z * (p->diffuse + p->specular * pow(z, p->n)) : 0.0;
    }
}

static mc_status phong_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    double kd, ks, n;
    mc_status s = mc_spec_real(spec, "kd", 0.3, 0.0, 1.0, &kd, err);
    if (!s)
        s = mc_spec_real(spec, "ks", 0.6, 0.0, 1.0, &ks, err);
    if (!s)
        s = mc_spec_real(spec, "n", 20.0, 0.0, 1e4, &n, err);
    if (s)
        return s;
    phong *p = malloc(sizeof *p);
    if (!p)
        return mc_error_set(err, MC_EIO, "out of memory");
    double A = kd / M_PI, B = ks * (n + 2.0) / (2.0 * M_PI);
    *p = (phong){.lobe = {n + 1.0}, .kd = kd, .ks = ks, .n = n, .diffuse = A, .specular = B};
    ig->data = p;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "phong:kd=");
    mc_strbuf_real(&sb, kd);
    mc_strbuf_printf(&sb, ",ks=");
    mc_strbuf_real(&sb, ks);
    mc_strbuf_printf(&sb, ",n=");
    mc_strbuf_real(&sb, n);
    ig->canonical = mc_strbuf_take(&sb);

    double pi2 = M_PI * M_PI;
    ig->domain = "hemisphere";
    ig->measure = 2.0 * M_PI;
    ig->dim_x = 3;
    ig->eval = phong_eval;
    ig->n_techniques = 3;
    ig->techniques[0] = mc_hemisphere_technique_uniform();
    ig->techniques[0].second_moment =
        4.0 * pi2 * (A * A / 3.0 + 2.0 * A * B / (n + 3.0) + B * B / (2.0 * n + 3.0));
    ig->techniques[1] = mc_hemisphere_technique_cosine();
    ig->techniques[1].second_moment =
        2.0 * pi2 * (A * A / 2.0 + 2.0 * A * B / (n + 2.0) + B * B / (2.0 * n + 2.0));
    ig->techniques[2] = mc_hemisphere_technique_phong_lobe();
    double diffuse_part = A == 0.0 ? 0.0 : n < 2.0 ? A * A / (2.0 - n) : HUGE_VAL;
    ig->techniques[2].second_moment = 4.0 * pi2 / (n + 2.0) * (diffuse_part + A * B + B * B / (n + 2.0));
    mc_analytic_prefer_lowest_moment(ig);
    ig->n_mis_default = 2;
    ig->mis_default[0] = 1;
    ig->mis_default[1] = 2;
    mc_analytic_set_reference(ig, kd + ks);
    /* kd = ks = 0 is f = 0: no variance, no slope. */
    ig->stratified_slope = kd + ks > 0.0 ? -2.0 : 0.0;
    return MC_OK;
}

static void phong_destroy(mc_integrand *ig) { free(ig->data); }

const mc_integrand_type mc_integrand_phong = {
    .name = "phong",
    .summary = "cos theta (kd/pi + ks (n+2)/(2 pi) cos^n theta) over the hemisphere; I = kd + ks",
    .params = phong_params,
    .create = phong_create,
    .destroy = phong_destroy,
};
