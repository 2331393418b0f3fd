/* test_brdf.c: the BRDFs of integrands/pixel/brdf.h.
 *
 * Theory checked:
 * 1. Consistency: pdf(wi) recomputed at a sampled wi equals the pdf sample()
 *    returned (relative 1e-12; deterministic, no statistics).
 * 2. The samples follow pdf: Pearson's chi-square over a (cos theta, phi) grid
 *    about the normal, expected counts by 2-D quadrature of pdf per bin (bins
 *    with fewer than 5 expected pooled), alpha = 1e-3 with a Sidak correction
 *    over the cases; 4e5 samples a case (4e5/K at test scale K, tests/check.h). A sampler checked against a deliberately wrong pdf (the
 *    Phong exponent 20% high) must be rejected, so the test can fail.
 * 3. Energy: the normalized Phong lobe at normal incidence reflects exactly ks,
 *    int f_s cos theta dw = ks (n + 2)/(2 pi) int cos^(n+1) dw = ks, and Lambert
 *    exactly kd (quadrature of mc_brdf_eval, relative 1e-6); at oblique
 *    incidence the albedo stays below kd + ks.
 * 4. The sampling density integrates to 1 over the sphere (quadrature, 1e-4).
 * 5. Reciprocity: f(wo, wi) = f(wi, wo) (relative 1e-12).
 * 6. mc_brdf_sample_in_frame with the frame mc_onb_from_normal builds is
 *    mc_brdf_sample bit for bit (direction and pdf), about +z and a tilted
 *    normal. */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/rng.h"
#include "core/stats.h"
#include "integrands/pixel/brdf.h"
#include "tests/check.h"

static const double pi = 3.14159265358979323846;
static const double w_lum[3] = {0.2126, 0.7152, 0.0722};

static mc_material lambert(void)
{
    return (mc_material){.kind = MC_MATERIAL_DIFFUSE, .kd = {0.5, 0.6, 0.7}};
}

static mc_material phong(double kd, double ks, double n)
{
    return (mc_material){.kind = MC_MATERIAL_PHONG, .kd = {kd, kd, kd}, .ks = {ks, ks, ks},
                         .exponent = n};
}

/* A direction at angle theta from +z in the x-z plane. */
static mc_vec3 tilted(double theta) { return mc_vec3_make(sin(theta), 0.0, cos(theta)); }

/* Direction of grid coordinates (mu = cos theta, phi) about +z. */
static mc_vec3 direction(double mu, double phi)
{
    double s = mc_safe_sqrt(1.0 - mu * mu);
    return mc_vec3_make(s * cos(phi), s * sin(phi), mu);
}

enum { N_MU = 40, N_PHI = 40, QUAD = 12 };

/* Chi-square of n samples of m (at wo) against density pdf_m: its p-value. */
static double chi2_pvalue(const mc_material *m, const mc_material *pdf_m, mc_vec3 wo, int n,
                          uint64_t seed)
{
    static double observed[N_MU][N_PHI], expected[N_MU][N_PHI];
    mc_vec3 nrm = mc_vec3_make(0, 0, 1);
    for (int i = 0; i < N_MU; i++)
        for (int j = 0; j < N_PHI; j++) {
            observed[i][j] = 0.0;
            double acc = 0.0;
            for (int a = 0; a < QUAD; a++)
                for (int b = 0; b < QUAD; b++) {
                    double mu = -1.0 + 2.0 * (i + (a + 0.5) / QUAD) / N_MU;
                    double phi = 2.0 * pi * (j + (b + 0.5) / QUAD) / N_PHI;
                    acc += mc_brdf_pdf(pdf_m, w_lum, nrm, wo, direction(mu, phi));
                }
            /* dw = dmu dphi; the bin spans 2/N_MU by 2 pi/N_PHI */
            expected[i][j] = n * acc / (QUAD * QUAD) * (2.0 / N_MU) * (2.0 * pi / N_PHI);
        }
    mc_rng rng;
    mc_rng_seed(&rng, seed);
    for (int k = 0; k < n; k++) {
        double pdf;
        mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
        mc_vec3 wi = mc_brdf_sample(m, w_lum, nrm, wo, u, &pdf);
        if (!(pdf > 0))
            continue;
        int i = (int)floor((mc_clamp(wi.z, -1, 1) + 1.0) / 2.0 * N_MU);
        double phi = atan2(wi.y, wi.x);
        if (phi < 0)
            phi += 2 * pi;
        int j = (int)floor(phi / (2 * pi) * N_PHI);
        i = i >= N_MU ? N_MU - 1 : i;
        j = j >= N_PHI ? N_PHI - 1 : j;
        observed[i][j] += 1.0;
    }
    /* Pool the bins with expected < 5 into one. */
    double chi2 = 0.0, pool_o = 0.0, pool_e = 0.0;
    int dof = 0;
    for (int i = 0; i < N_MU; i++)
        for (int j = 0; j < N_PHI; j++) {
            if (expected[i][j] < 5.0) {
                pool_o += observed[i][j];
                pool_e += expected[i][j];
                continue;
            }
            double d = observed[i][j] - expected[i][j];
            chi2 += d * d / expected[i][j];
            dof++;
        }
    if (pool_e >= 5.0) {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof++;
    } else if (pool_o > 5.0 * (pool_e + 1.0)) {
        return 0.0; /* mass where the pdf has none */
    }
    return mc_chi2_upper(chi2, dof - 1);
}

/* int f(wo, wi) cos theta_i dwi over the upper hemisphere, channel 0. */
static double albedo(const mc_material *m, mc_vec3 wo, int n_mu, int n_phi)
{
    mc_vec3 nrm = mc_vec3_make(0, 0, 1);
    double sum = 0.0;
    for (int i = 0; i < n_mu; i++) {
        double mu = (i + 0.5) / n_mu;
        for (int j = 0; j < n_phi; j++) {
            double f[3];
            mc_brdf_eval(m, nrm, wo, direction(mu, 2.0 * pi * (j + 0.5) / n_phi), f);
            sum += f[0] * mu;
        }
    }
    return sum * (1.0 / n_mu) * (2.0 * pi / n_phi);
}

static double pdf_integral(const mc_material *m, mc_vec3 wo)
{
    mc_vec3 nrm = mc_vec3_make(0, 0, 1);
    const int n_mu = 4000, n_phi = 400;
    double sum = 0.0;
    for (int i = 0; i < n_mu; i++)
        for (int j = 0; j < n_phi; j++)
            sum += mc_brdf_pdf(m, w_lum, nrm, wo,
                               direction(-1.0 + 2.0 * (i + 0.5) / n_mu, 2 * pi * (j + 0.5) / n_phi));
    return sum * (2.0 / n_mu) * (2.0 * pi / n_phi);
}

int main(void)
{
    const double alpha = 1e-3;
    mc_material mats[] = {lambert(), phong(0.3, 0.5, 1), phong(0.2, 0.7, 10), phong(0.1, 0.8, 60),
                          phong(0.0, 0.9, 25)};
    const int n_mats = (int)(sizeof mats / sizeof mats[0]);
    const double thetas[] = {0.0, 0.6, 1.3};
    const int n_thetas = 3;
    mc_vec3 nrm = mc_vec3_make(0, 0, 1);

    /* 1. pdf at the sample == the returned pdf; 5. reciprocity */
    mc_rng rng;
    mc_rng_seed(&rng, 12345);
    for (int k = 0; k < n_mats; k++) {
        double worst = 0.0, worst_recip = 0.0;
        for (int t = 0; t < n_thetas; t++) {
            mc_vec3 wo = tilted(thetas[t]);
            for (int i = 0; i < 20000; i++) {
                double pdf;
                mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
                mc_vec3 wi = mc_brdf_sample(&mats[k], w_lum, nrm, wo, u, &pdf);
                double again = mc_brdf_pdf(&mats[k], w_lum, nrm, wo, wi);
                worst = fmax(worst, fabs(again - pdf) / fmax(pdf, 1e-300));
                double f1[3], f2[3];
                mc_brdf_eval(&mats[k], nrm, wo, wi, f1);
                mc_brdf_eval(&mats[k], nrm, wi, wo, f2);
                if (f1[0] > 0)
                    worst_recip = fmax(worst_recip, fabs(f1[0] - f2[0]) / f1[0]);
            }
        }
        printf("material %d (kind %d, n %g):\n", k, mats[k].kind, mats[k].exponent);
        check(worst < 1e-12, "pdf(sample) vs returned pdf: worst relative difference %.3g (limit %g)",
              worst, 1e-12);
        check(worst_recip < 1e-12, "reciprocity f(wo,wi) = f(wi,wo): worst relative difference %.3g (limit %g)",
              worst_recip, 1e-12);
    }

    /* 6. the frame given equals the frame built, bit for bit */
    {
        const mc_vec3 normals[2] = {nrm, mc_vec3_normalize(mc_vec3_make(0.3, -0.5, -0.8))};
        long differ = 0, total = 0;
        for (int k = 0; k < n_mats; k++)
            for (int a = 0; a < 2; a++) {
                mc_vec3 n = normals[a], t, b;
                mc_onb_from_normal(n, &t, &b);
                for (int th = 0; th < n_thetas; th++) {
                    mc_vec3 wo = mc_to_axis(tilted(thetas[th]), n);
                    for (int i = 0; i < 2000; i++, total++) {
                        mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
                        double p1, p2;
                        mc_vec3 w1 = mc_brdf_sample(&mats[k], w_lum, n, wo, u, &p1);
                        mc_vec3 w2 = mc_brdf_sample_in_frame(&mats[k], w_lum, t, b, n, wo, u, &p2);
                        differ += w1.x != w2.x || w1.y != w2.y || w1.z != w2.z || p1 != p2;
                    }
                }
            }
        check(differ == 0, "mc_brdf_sample_in_frame == mc_brdf_sample: %ld of %ld samples differ",
              differ, total);
    }

    /* 2. chi-square goodness of fit */
    double level = mc_sidak(alpha, n_mats * n_thetas + 1);
    int samples = (int)check_scaled(400000, 10000);
    for (int k = 0; k < n_mats; k++)
        for (int t = 0; t < n_thetas; t++) {
            double p = chi2_pvalue(&mats[k], &mats[k], tilted(thetas[t]), samples,
                                   1000 + 10 * (uint64_t)k + (uint64_t)t);
            printf("material %d, theta_o %.1f: ", k, thetas[t]);
            check(p > level, "chi-square p-value %.3g above the Sidak level %.3g", p, level);
        }
    {
        mc_material wrong = mats[2];
        wrong.exponent *= 1.2;
        double p = chi2_pvalue(&mats[2], &wrong, tilted(0.6), samples, 77);
        printf("deliberately wrong pdf (exponent +20%%): ");
        check(p < level, "chi-square p-value %.3g below the Sidak level %.3g: rejected", p, level);
    }

    /* 3. energy */
    for (int k = 1; k < n_mats; k++) {
        mc_material spec = mats[k];
        spec.kd[0] = spec.kd[1] = spec.kd[2] = 0.0;
        double a = albedo(&spec, nrm, 200000, 1);
        printf("Phong n = %g at normal incidence: ", spec.exponent);
        check(fabs(a - spec.ks[0]) < 1e-6 * spec.ks[0], "albedo %.9f == ks %.9f", a, spec.ks[0]);
        double oblique = albedo(&mats[k], tilted(1.3), 4000, 400);
        check(oblique <= mats[k].kd[0] + mats[k].ks[0] + 1e-9,
              "albedo at theta_o 1.3: %.6f <= kd + ks = %.6f", oblique, mats[k].kd[0] + mats[k].ks[0]);
    }
    {
        double a = albedo(&mats[0], tilted(0.7), 20000, 1);
        printf("Lambert: ");
        check(fabs(a - mats[0].kd[0]) < 1e-6, "albedo %.9f == kd %.9f", a, mats[0].kd[0]);
    }

    /* 4. the density integrates to 1 */
    for (int k = 0; k < n_mats; k++) {
        double s = pdf_integral(&mats[k], tilted(0.6));
        printf("material %d: ", k);
        check(fabs(s - 1.0) < 1e-4, "integral of the sampling pdf %.6f == %.0f", s, 1.0);
    }

    return check_summary();
}
