/* brdf.h: the BRDFs of the scene model, each with eval, sample and pdf
 * (pbrt-v4 style: sample is a pure function of two uniform numbers).
 *
 * - Lambert: f = kd / pi, sampled by the cosine-weighted hemisphere.
 * - The normalized modified Phong BRDF (Lafortune and Willems 1994,
 *   "Using the modified Phong reflectance model for physically based
 *   rendering"):
 *     f(wo, wi) = kd / pi + ks (n + 2) / (2 pi) cos^n alpha,
 *   alpha the angle between wi and the mirror direction of wo; with this
 *   normalization the specular lobe reflects exactly ks at normal incidence
 *   (the integral of its cos-weighted value over the hemisphere). Sampled as a
 *   mixture: the cosine lobe with probability P_d, the Phong lobe cos^n alpha
 *   about the mirror direction (Hanrahan, "Monte Carlo Integration", 2003:
 *   "Sampling a Phong Lobe") with 1 - P_d;
 *   P_d = w.kd / (w.kd + w.ks) for the channel weights w of the quantity being
 *   integrated, so that a black lobe in that channel is never sampled.
 *
 * Every direction is a world-space unit vector; n is the unit shading normal on
 * the side of wo. f is 0 when wi is below n. pdfs are solid-angle densities over
 * the whole sphere of directions (a Phong sample may fall below the surface; the
 * caller rejects it), so that pdf(sample(u)) equals the returned pdf. */
#ifndef MC_PIXEL_BRDF_H
#define MC_PIXEL_BRDF_H

#include "core/vec.h"
#include "core/warp.h"
#include "integrands/pixel/scene.h"

/* f(wo, wi) per RGB channel. */
void mc_brdf_eval(const mc_material *m, mc_vec3 n, mc_vec3 wo, mc_vec3 wi, double f[3]);

/* f(wo, wi) projected on the channel weights w: sum_c w_c f_c. */
double mc_brdf_eval_weighted(const mc_material *m, const double w[3], mc_vec3 n, mc_vec3 wo,
                             mc_vec3 wi);

/* A direction wi from u with its solid-angle pdf (written to *pdf). */
mc_vec3 mc_brdf_sample(const mc_material *m, const double w[3], mc_vec3 n, mc_vec3 wo,
                       mc_vec2 u, double *pdf);

/* mc_brdf_sample given (t, b), the tangents mc_onb_from_normal builds about
 * n (an outer context's frame): the same direction and pdf, bit for bit. */
mc_vec3 mc_brdf_sample_in_frame(const mc_material *m, const double w[3], mc_vec3 t, mc_vec3 b,
                                mc_vec3 n, mc_vec3 wo, mc_vec2 u, double *pdf);

/* The density of mc_brdf_sample at wi. */
double mc_brdf_pdf(const mc_material *m, const double w[3], mc_vec3 n, mc_vec3 wo, mc_vec3 wi);

/* The probability of the diffuse lobe in the sampling mixture (1 for Lambert). */
double mc_brdf_diffuse_probability(const mc_material *m, const double w[3]);

/* The mirror direction of wo about n: 2 (n . wo) n - wo. */
static inline mc_vec3 mc_reflect(mc_vec3 wo, mc_vec3 n)
{
    return mc_vec3_sub(mc_vec3_scale(n, 2.0 * mc_vec3_dot(n, wo)), wo);
}

#endif
