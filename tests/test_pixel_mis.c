/* test_pixel_mis.c: on veach-mis, multiple importance sampling has a lower
 * image MSE than light-only and BRDF-only sampling at equal spp (Veach 1997,
 * fig. 9.2; Hanrahan, "Monte Carlo Integration", 2003: "Multiple Importance
 * Sampling: better than either of the two strategies alone").
 *
 * Theory checked: every estimator here is unbiased (test_pixel_scenes), so an
 * image's MSE is the sum over pixels of the variance of one estimate,
 * V = sum_p sigma_p^2. Each pixel's S_p^2 comes from M replicates of n = 16
 * samples; (M-1) S_p^2 / sigma_p^2 ~ chi^2(M-1) for normal replicates, so
 * sum_p S_p^2 is approximately a scaled chi-square with Satterthwaite's
 * dof nu = (sum S^2)^2 / sum (S^4 / (M-1)). The one-sided F-test
 * F = V_other / V_mis > F_{1-a}(nu_other, nu_mis) rejects "MIS is no
 * better", at alpha = 1e-3 with a Sidak correction over the two comparisons.
 * The control: light-only against itself under another seed must not be
 * "better", so the test can tell equal from lower.
 *
 * The image is veach-mis with one sample position per pixel (the filter's
 * radius set to 0): with a pixel-wide filter the camera sees the 0.005-radius
 * light (radiance 4000) in about a thousandth of a pixel, a variance that
 * dwarfs the rest and is the same whatever samples the lighting; the question
 * here is the lighting. */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

#include "bench/harness/driver.h"
#include "core/stats.h"
#include "estimators/estimator.h"
#include "integrands/pixel/pixel.h"
#include "tests/check.h"

enum { N = 16, M = 16 };

typedef struct pooled {
    double sum, sum_sq; /* sum S^2 and sum S^4 over pixels */
} pooled;

/* Pool the per-pixel S^2 of estimator spec over the image. */
static bool pool(const mc_pixel_scene *ps, const char *scene, const char *spec, uint64_t seed,
                 pooled *out)
{
    mc_error err;
    mc_estimator *est;
    if (mc_estimator_create(spec, &est, &err)) {
        check(false, "%s: %s", spec, err.msg);
        return false;
    }
    out->sum = out->sum_sq = 0.0;
    bool ok = true;
    for (int y = 0; y < ps->scene.yres && ok; y++)
        for (int x = 0; x < ps->scene.xres && ok; x++) {
            char text[256];
            snprintf(text, sizeof text, "pixel:scene=%s,x=%d,y=%d", scene, x, y);
            mc_integrand *ig;
            mc_plan *plan = NULL;
            char why[256] = "";
            double v[M];
            mc_cell_options opt = {.n = N, .replicates = M, .seed = seed, .threads = 1};
            ok = !mc_integrand_create(text, &ig, &err);
            ok = ok && !mc_estimator_bind(est, ig, &plan, why, sizeof why) && plan;
            ok = ok && !mc_run_replicates(ig, est, plan, &opt, v, NULL, NULL, &err);
            if (ok) {
                mc_accum acc = {0};
                for (int j = 0; j < M; j++)
                    mc_accum_add(&acc, v[j]);
                double s2 = mc_accum_variance(&acc);
                out->sum += s2;
                out->sum_sq += s2 * s2;
            } else {
                check(false, "%s at (%d,%d): %s", spec, x, y, why[0] ? why : err.msg);
            }
            mc_estimator_free_plan(plan);
            mc_integrand_free(ig);
        }
    mc_estimator_free(est);
    return ok;
}

static double dof(const pooled *p) { return p->sum * p->sum / (p->sum_sq / (M - 1)); }

int main(void)
{
    mc_error err;
    mc_scene scene;
    if (mc_scene_load("veach-mis", &scene, NULL, NULL, &err)) {
        printf("skip: %s\n", err.msg);
        mc_scene_free(&scene);
        return 77;
    }
    scene.filter.radius[0] = scene.filter.radius[1] = 0.0;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_add("veach-mis-centre", &scene, &err) ||
        mc_pixel_scene_get("veach-mis-centre", &ps, &err)) {
        check(false, "prepare veach-mis: %s", err.msg);
        return 1;
    }
    const double alpha = 1e-3, level = mc_sidak(alpha, 2);
    pooled mis, light, brdf, light2;
    if (!pool(ps, "veach-mis-centre", "mis", 11, &mis) ||
        !pool(ps, "veach-mis-centre", "importance:technique=light", 12, &light) ||
        !pool(ps, "veach-mis-centre", "importance:technique=brdf", 13, &brdf) ||
        !pool(ps, "veach-mis-centre", "importance:technique=light", 14, &light2)) {
        printf("%d passed, %d failed\n", check_passed, check_failed);
        return 1;
    }
    double pixels = (double)ps->scene.xres * ps->scene.yres;
    printf("veach-mis (pixel centres), %d spp, %d replicates per pixel: image MSE (mean pixel variance)\n", N, M);
    printf("  mis %.6g (dof %.1f), light %.6g (dof %.1f), brdf %.6g (dof %.1f)\n",
           mis.sum / pixels, dof(&mis), light.sum / pixels, dof(&light), brdf.sum / pixels,
           dof(&brdf));
    const pooled *others[2] = {&light, &brdf};
    const char *names[2] = {"light-only", "brdf-only"};
    for (int k = 0; k < 2; k++) {
        double f = others[k]->sum / mis.sum;
        double p = mc_fdist_upper(f, dof(others[k]), dof(&mis));
        check(p < level, "MIS beats %s: MSE ratio %.3g, F-test p %.3g below the Sidak level %.3g",
              names[k], f, p, level);
    }
    double f = light.sum / light2.sum;
    double p = mc_fdist_upper(f, dof(&light), dof(&light2));
    check(p >= level, "control: light-only is not 'better' than itself under another seed: ratio "
          "%.3g, p %.3g", f, p);
    return check_summary();
}
