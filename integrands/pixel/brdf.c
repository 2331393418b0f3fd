/* brdf.c: Lambert and the normalized modified Phong BRDF (brdf.h). */
#include "integrands/pixel/brdf.h"

#include <math.h>

static const double inv_pi = 0.31830988618379067154;
static const double inv_two_pi = 0.15915494309189533577;

static bool is_phong(const mc_material *m)
{
    return m->kind == MC_MATERIAL_PHONG && (m->ks[0] > 0 || m->ks[1] > 0 || m->ks[2] > 0);
}

/* cos^n alpha of the Phong lobe about the mirror direction, 0 past 90 degrees. */
static double phong_cos_power(const mc_material *m, mc_vec3 n, mc_vec3 wo, mc_vec3 wi)
{
    double cos_alpha = mc_vec3_dot(mc_reflect(wo, n), wi);
    return cos_alpha > 0 ? pow(fmin(cos_alpha, 1.0), m->exponent) : 0.0;
}

void mc_brdf_eval(const mc_material *m, mc_vec3 n, mc_vec3 wo, mc_vec3 wi, double f[3])
{
    if (mc_vec3_dot(n, wi) <= 0 || mc_vec3_dot(n, wo) <= 0) {
        f[0] = f[1] = f[2] = 0.0;
        return;
    }
    double spec = 0.0;
    if (is_phong(m))
        spec = (m->exponent + 2.0) * inv_two_pi * phong_cos_power(m, n, wo, wi);
    for (int c = 0; c < 3; c++)
        f[c] = m->kd[c] * inv_pi + (spec > 0 ? m->ks[c] * spec : 0.0);
}

double mc_brdf_eval_weighted(const mc_material *m, const double w[3], mc_vec3 n, mc_vec3 wo,
                             mc_vec3 wi)
{
    double f[3];
    mc_brdf_eval(m, n, wo, wi, f);
    return w[0] * f[0] + w[1] * f[1] + w[2] * f[2];
}

/* mc_brdf_diffuse_probability, inline in sample_with and mc_brdf_pdf. */
static inline double diffuse_probability(const mc_material *m, const double w[3])
{
    if (!is_phong(m))
        return 1.0;
    double wd = w[0] * m->kd[0] + w[1] * m->kd[1] + w[2] * m->kd[2];
    double ws = w[0] * m->ks[0] + w[1] * m->ks[1] + w[2] * m->ks[2];
    /* Both lobes black in this channel: f is 0 there, any proper density will do. */
    if (!(wd + ws > 0))
        return 1.0;
    return wd / (wd + ws);
}

double mc_brdf_diffuse_probability(const mc_material *m, const double w[3])
{
    return diffuse_probability(m, w);
}

/* The density of the mixture at wi, its diffuse probability given; inline, so
 * that sample_with passes no vectors through memory. */
static inline double pdf_with(const mc_material *m, double p_diffuse, mc_vec3 n, mc_vec3 wo,
                              mc_vec3 wi)
{
    double cos_theta = mc_vec3_dot(n, wi);
    double pdf = cos_theta > 0 ? p_diffuse * cos_theta * inv_pi : 0.0;
    if (p_diffuse < 1.0) {
        double cos_alpha = mc_vec3_dot(mc_reflect(wo, n), wi);
        if (cos_alpha > 0)
            pdf += (1.0 - p_diffuse) * (m->exponent + 1.0) * inv_two_pi *
                   pow(fmin(cos_alpha, 1.0), m->exponent);
    }
    return pdf;
}

/* mc_brdf_sample with frame NULL, or frame[0], frame[1] the tangents that
 * mc_onb_from_normal builds about n (the same direction, the frame not built
 * again); the lobe's probability found once for the choice and the density. */
static mc_vec3 sample_with(const mc_material *m, const double w[3], const mc_vec3 *frame,
                           mc_vec3 n, mc_vec3 wo, mc_vec2 u, double *pdf)
{
    double p_diffuse = diffuse_probability(m, w);
    mc_vec3 wi;
    /* Choose the lobe with u.x, then reuse u.x rescaled to [0, 1) for the
     * direction, so that a sample stays a function of two numbers. */
    if (u.x < p_diffuse) {
        u.x = mc_below_one(u.x / p_diffuse);
        mc_vec3 local = mc_sample_hemisphere_cosine(u);
        wi = frame ? mc_vec3_combine(frame[0], local.x, frame[1], local.y, n, local.z)
                   : mc_to_axis(local, n);
    } else {
        u.x = mc_below_one((u.x - p_diffuse) / (1.0 - p_diffuse));
        wi = mc_to_axis(mc_sample_phong_lobe(u, m->exponent), mc_reflect(wo, n));
    }
    *pdf = pdf_with(m, p_diffuse, n, wo, wi);
    return wi;
}

mc_vec3 mc_brdf_sample(const mc_material *m, const double w[3], mc_vec3 n, mc_vec3 wo,
                       mc_vec2 u, double *pdf)
{
    return sample_with(m, w, NULL, n, wo, u, pdf);
}

mc_vec3 mc_brdf_sample_in_frame(const mc_material *m, const double w[3], mc_vec3 t, mc_vec3 b,
                                mc_vec3 n, mc_vec3 wo, mc_vec2 u, double *pdf)
{
    const mc_vec3 frame[2] = {t, b};
    return sample_with(m, w, frame, n, wo, u, pdf);
}

double mc_brdf_pdf(const mc_material *m, const double w[3], mc_vec3 n, mc_vec3 wo, mc_vec3 wi)
{
    return pdf_with(m, diffuse_probability(m, w), n, wo, wi);
}
