/* test_pixel.c: rendered pixels of the plane-quad scene against Lambert's
 * formula.
 *
 * Theory checked:
 * 1. Lambert's formula for a polygonal luminaire (lights.h,
 *    mc_polygon_irradiance: E / L = (1/2) sum_i beta_i (n . gamma_i)) agrees
 *    with an independent 2-D Gauss-Legendre quadrature of the area form
 *    int cos theta cos theta_l / r^2 dA over the quad (relative 1e-9), and its
 *    clipped form with the quadrature of max(0, cos theta) (relative 2e-3: the
 *    kink at the horizon limits the quadrature, not the formula).
 * 2. plane-quad has no occluders and, with one sample position per pixel
 *    (the pixel filter's radius set to 0 here), no outer dimensions: the pixel
 *    integrand's reference is Lambert's formula at the hit point, exact.
 * 3. Every estimator (each registered type with its defaults, importance with
 *    every technique, stratified over the light technique, MIS with every
 *    heuristic and with all four techniques) agrees with that reference at
 *    the tested pixels: a two-sided t-test of the M replicate estimates,
 *    alpha = 1e-3 with a Sidak correction over all (pixel, estimator) tests.
 *    An estimator that does not apply (splitting: no outer stage) must say so.
 * 4. No shadow ray is traced (nothing can occlude), and no camera ray per
 *    estimate (the hit is fixed at creation).
 * 5. The test can fail: the light technique against a reference 5% off is
 *    rejected at the same level.
 * 6. Point lights (delta lights, added deterministically in the outer term
 *    with their shadow ray, pixel.h): at the film point straight below the
 *    camera the term is kd/pi I cos theta / r^2 exactly (relative 1e-12), 0
 *    when a quad blocks the light, with one shadow ray counted; a scene of
 *    point lights alone has an inner integral of 0 (inner_zero), and every
 *    estimator's mean agrees (t-test, same Sidak level) with a 24 x 24
 *    Gauss-Legendre quadrature of the term over the pixel's box filter.
 *
 * Pixels where the camera sees the light itself are left out: their value is
 * the outer term Le alone, which test_pixel_effects_render checks. */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "core/stats.h"
#include "estimators/estimator.h"
#include "integrands/pixel/pixel.h"
#include "tests/check.h"
#include "tests/integrand_probe.h"
#include "tests/gauss_legendre.h"

/* int over the parallelogram p0 + s e1 + t e2 of max(0, cos) cos_l / r^2 dA. */
static double quad_irradiance(mc_vec3 x, mc_vec3 n, mc_vec3 p0, mc_vec3 e1, mc_vec3 e2, int order,
                              int pieces)
{
    double gx[64], gw[64];
    gauss_legendre(order, gx, gw);
    mc_vec3 nl = mc_vec3_normalize(mc_vec3_cross(e1, e2));
    double area = mc_vec3_length(mc_vec3_cross(e1, e2)), sum = 0;
    for (int a = 0; a < pieces; a++)
        for (int b = 0; b < pieces; b++)
            for (int i = 0; i < order; i++)
                for (int j = 0; j < order; j++) {
                    double s = (a + 0.5 * (gx[i] + 1)) / pieces, t = (b + 0.5 * (gx[j] + 1)) / pieces;
                    mc_vec3 y = mc_vec3_add(p0, mc_vec3_add(mc_vec3_scale(e1, s), mc_vec3_scale(e2, t)));
                    mc_vec3 d = mc_vec3_sub(y, x);
                    double r2 = mc_vec3_dot(d, d), r = sqrt(r2);
                    double c = fmax(0, mc_vec3_dot(n, d) / r), cl = fabs(mc_vec3_dot(nl, d)) / r;
                    sum += gw[i] * gw[j] / (4.0 * pieces * pieces) * c * cl / r2;
                }
    return sum * area;
}

static void test_lambert_formula(void)
{
    mc_vec3 p0 = mc_vec3_make(-1, -1, 2), e1 = mc_vec3_make(0, 2, 0), e2 = mc_vec3_make(2, 0, 0);
    mc_vec3 quad[4] = {p0, mc_vec3_add(p0, e1), mc_vec3_add(p0, mc_vec3_add(e1, e2)),
                       mc_vec3_add(p0, e2)};
    const mc_vec3 points[][2] = {
        {{0, 0, 0}, {0, 0, 1}},
        {{1.5, -0.7, 0}, {0, 0, 1}},
        {{-3, 2, 0.5}, {0.3, 0, 0.954}},
    };
    for (int k = 0; k < 3; k++) {
        mc_vec3 n = mc_vec3_normalize(points[k][1]);
        double g = mc_polygon_irradiance(points[k][0], n, quad, 4);
        double q = quad_irradiance(points[k][0], n, p0, e1, e2, 40, 4);
        check(fabs(g - q) <= 1e-9 * q, "Lambert's formula %.12f vs quadrature %.12f at point %d", g,
              q, k);
    }
    /* Partly below the horizon: a receiver tilted so that the quad crosses it. */
    mc_vec3 x = mc_vec3_make(0, 0, 1.5), n = mc_vec3_normalize(mc_vec3_make(1, 0, 0.3));
    double g = mc_polygon_irradiance(x, n, quad, 4);
    double q = quad_irradiance(x, n, p0, e1, e2, 40, 32);
    check(fabs(g - q) <= 2e-3 * q && g > 0, "clipped Lambert's formula %.8f vs quadrature %.8f", g, q);
}

/* A 9 x 9 image straight down on a plane lit by one point light; the centre
 * pixel's centre ray meets the plane at the origin. occluder: a small quad
 * near the light, out of the camera's view of that pixel, whose shadow
 * [-0.3, 0.3]^2 covers the pixel's footprint (about [-0.13, 0.13]^2). */
static const char point_scene[] =
    "LookAt 0 0 2  0 0 0  0 1 0\n"
    "Camera \"perspective\" \"float fov\" [ 60 ]\n"
    "Film \"rgb\" \"integer xresolution\" [ 9 ] \"integer yresolution\" [ 9 ]\n"
    "PixelFilter \"box\"\n"
    "WorldBegin\n"
    "LightSource \"point\" \"rgb I\" [ 2 1 0.5 ] \"point3 from\" [ 0.3 0.2 1 ]\n"
    "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.6 0.7 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ -3 -3 0  3 -3 0  3 3 0  -3 3 0 ]\n"
    "    \"integer indices\" [ 0 1 2  0 2 3 ]\n";
static const char point_occluder[] =
    "Shape \"trianglemesh\" \"point3 P\" [ 0.24 0.15 0.9  0.30 0.15 0.9  0.30 0.21 0.9  0.24 0.21 0.9 ]\n"
    "    \"integer indices\" [ 0 1 2  0 2 3 ]\n";

/* The pixel value (channel y) as a composite Gauss-Legendre quadrature of the
 * outer term over the film offsets u in [0, 1)^2: 16 x 16 panels of 8 x 8
 * nodes, so that a shadow's edge across the pixel costs little accuracy. */
static double term_quadrature(const mc_integrand *ig)
{
    enum { ORDER = 8, PANELS = 16 };
    double gx[ORDER], gw[ORDER], sum = 0.0;
    gauss_legendre(ORDER, gx, gw);
    _Alignas(64) unsigned char ctx[MC_MAX_CTX];
    mc_counters c = {0};
    for (int a = 0; a < PANELS; a++)
        for (int b = 0; b < PANELS; b++)
            for (int i = 0; i < ORDER; i++)
                for (int j = 0; j < ORDER; j++) {
                    double u[2] = {(a + 0.5 * (gx[i] + 1)) / PANELS, (b + 0.5 * (gx[j] + 1)) / PANELS};
                    sum += 0.25 * gw[i] * gw[j] * probe_term(ig, probe_outer(ig, u, ctx, &c));
                }
    return sum / (PANELS * PANELS);
}

static void test_point_lights(double level)
{
    mc_error err;
    for (int occluded = 0; occluded < 2; occluded++) {
        char text[2048];
        snprintf(text, sizeof text, "%s%s", point_scene, occluded ? point_occluder : "");
        mc_scene scene;
        const char *name = occluded ? "point-occluded" : "point";
        if (mc_scene_load_string(name, text, NULL, &scene, NULL, NULL, &err) ||
            mc_pixel_scene_add(name, &scene, &err)) {
            check(false, "point-light scene: %s", err.msg);
            return;
        }
        char spec[128];
        snprintf(spec, sizeof spec, "pixel:scene=%s,x=4,y=4", name);
        mc_integrand *ig;
        if (mc_integrand_create(spec, &ig, &err)) {
            check(false, "%s: %s", spec, err.msg);
            return;
        }
        _Alignas(64) unsigned char ctx[MC_MAX_CTX];
        mc_counters c = {0};
        double centre[2] = {0.5, 0.5};
        mc_outer_result r = probe_outer(ig, centre, ctx, &c);
        double term = probe_term(ig, r);
        /* at the origin: r^2 = 1.13, cos theta = 1 / sqrt(1.13), Y of kd I */
        const double w[3] = {0.2126, 0.7152, 0.0722}, kd[3] = {0.5, 0.6, 0.7}, in[3] = {2, 1, 0.5};
        double expect = 0.0;
        for (int k = 0; k < 3; k++)
            expect += w[k] * kd[k] / 3.14159265358979323846 * in[k] / (1.13 * sqrt(1.13));
        if (occluded)
            check(term == 0.0 && c.rays_shadow == 1 && r.inner_zero,
                  "blocked point light: term %.3g (0), %llu shadow ray (1)", term,
                  (unsigned long long)c.rays_shadow);
        else
            check(fabs(term - expect) <= 1e-12 * expect && r.inner_zero,
                  "point light at the pixel centre: term %.15f == kd/pi I cos/r^2 %.15f, inner 0",
                  term, expect);
        double ref = term_quadrature(ig);
        const char *specs[] = {"uniform", "importance", "stratified", "splitting", "roulette", "mis",
                               NULL};
        for (int e = 0; specs[e]; e++) {
            mc_estimator *est;
            mc_plan *plan = NULL;
            char why[256] = "";
            double y[128];
            mc_cell_options opt = {.n = 32, .replicates = 128, .seed = 8, .threads = 1};
            mc_estimator_create(specs[e], &est, &err);
            if (mc_estimator_bind(est, ig, &plan, why, sizeof why) || !plan) {
                check(!strcmp(specs[e], "mis"), "%s: %s does not apply: %s", name, specs[e], why);
                mc_estimator_free(est);
                continue;
            }
            mc_run_replicates(ig, est, plan, &opt, y, NULL, NULL, &err);
            mc_accum acc = {0};
            for (int j = 0; j < 128; j++)
                mc_accum_add(&acc, y[j]);
            double se = sqrt(mc_accum_variance(&acc) / 128);
            double t = (acc.mean - ref) / se;
            double p = se > 0 ? mc_student_t_two_sided(t, 127) : fabs(acc.mean - ref) < 1e-12;
            check(p > level, "%s %-24s mean %.6f vs quadrature of the term %.6f: t %+.2f p %.3g",
                  name, plan->canonical, acc.mean, ref, t, p);
            mc_estimator_free_plan(plan);
            mc_estimator_free(est);
        }
        mc_integrand_free(ig);
    }
}

static const char *const estimators[] = {
    "uniform",
    "importance",
    "importance:technique=uniform",
    "importance:technique=cosine",
    "importance:technique=brdf",
    "importance:technique=light",
    "stratified",
    "stratified:technique=light",
    "splitting",
    "roulette",
    "mis",
    "mis:heuristic=power",
    "mis:heuristic=maximum",
    "mis:heuristic=cutoff",
    "mis:techniques=[light,brdf,uniform,cosine]",
    NULL,
};

int main(int argc, char **argv)
{
    const char *scene_name = argc > 1 ? argv[1] : "plane-quad";
    test_lambert_formula();

    mc_error err;
    mc_scene scene;
    memset(&scene, 0, sizeof scene);
    if (mc_scene_load(scene_name, &scene, NULL, NULL, &err)) {
        printf("skip: %s\n", err.msg);
        mc_scene_free(&scene);
        printf("%d passed, %d failed\n", check_passed, check_failed);
        return check_failed ? 1 : 77;
    }
    /* One sample position per pixel: the pixel centre. */
    scene.filter.radius[0] = scene.filter.radius[1] = 0.0;
    if (mc_pixel_scene_add("plane-quad-centre", &scene, &err)) {
        check(false, "prepare the scene: %s", err.msg);
        return 1;
    }
    const mc_pixel_scene *ps;
    mc_pixel_scene_get("plane-quad-centre", &ps, &err);
    check(!(ps->effects & MC_EFFECT_OCCLUDERS) && ps->d_outer == 0 &&
              (ps->effects & MC_EFFECT_AREA_LIGHTS),
          "effects 0x%x: area lights, no occluders; d_outer %d", ps->effects, ps->d_outer);

    /* The tested pixels: a grid over the image, keeping those that see the
     * lit receiver (an exact reference, no emitter seen directly). */
    enum { GRID = 5, M = 96, N = 64, MAX_PIXELS = GRID * GRID };
    int px[MAX_PIXELS], py[MAX_PIXELS], n_pixels = 0;
    for (int i = 0; i < GRID; i++)
        for (int j = 0; j < GRID; j++) {
            int x = (int)((i + 0.5) * ps->scene.xres / GRID), y = (int)((j + 0.5) * ps->scene.yres / GRID);
            char spec[256];
            snprintf(spec, sizeof spec, "pixel:scene=plane-quad-centre,x=%d,y=%d", x, y);
            mc_integrand *ig;
            if (mc_integrand_create(spec, &ig, &err)) {
                check(false, "%s: %s", spec, err.msg);
                continue;
            }
            _Alignas(64) unsigned char ctx[MC_MAX_CTX];
            mc_counters unused = {0};
            mc_outer_result r = probe_outer(ig, NULL, ctx, &unused);
            if (ig->has_reference && ig->reference_stderr == 0 && probe_term(ig, r) == 0 && ig->reference > 0) {
                px[n_pixels] = x;
                py[n_pixels++] = y;
            }
            mc_integrand_free(ig);
        }
    check(n_pixels >= 8, "%d of %d grid pixels see the lit receiver (at least 8)", n_pixels,
          GRID * GRID);

    int n_est = 0;
    while (estimators[n_est])
        n_est++;
    const double alpha = 1e-3;
    double level = mc_sidak(alpha, (double)n_pixels * n_est + 1);
    printf("t-tests at the Sidak level %.3g (alpha %g over %d tests), M = %d, n = %d\n", level,
           alpha, n_pixels * n_est + 1, M, N);
    double y[1024];
    for (int k = 0; k < n_pixels; k++) {
        char spec[256];
        snprintf(spec, sizeof spec, "pixel:scene=plane-quad-centre,x=%d,y=%d", px[k], py[k]);
        mc_integrand *ig;
        mc_integrand_create(spec, &ig, &err);
        for (int e = 0; e < n_est; e++) {
            mc_estimator *est;
            if (mc_estimator_create(estimators[e], &est, &err)) {
                check(false, "%s: %s", estimators[e], err.msg);
                continue;
            }
            mc_plan *plan = NULL;
            char why[256] = "";
            mc_status s = mc_estimator_bind(est, ig, &plan, why, sizeof why);
            if (!s && !plan) {
                check(!strncmp(estimators[e], "splitting", 9), "pixel (%d,%d) %s: not applicable (%s)",
                      px[k], py[k], estimators[e], why);
                mc_estimator_free(est);
                continue;
            }
            mc_cell_options opt = {.n = N, .replicates = M, .seed = 4, .threads = 1};
            mc_counters counters;
            s = s ? s : mc_run_replicates(ig, est, plan, &opt, y, &counters, NULL, &err);
            if (s) {
                check(false, "pixel (%d,%d) %s: %s", px[k], py[k], estimators[e], why[0] ? why : err.msg);
            } else {
                mc_accum acc = {0};
                for (int j = 0; j < M; j++)
                    mc_accum_add(&acc, y[j]);
                double se = sqrt(mc_accum_variance(&acc) / M);
                double t = (acc.mean - ig->reference) / se;
                double p = se > 0 ? mc_student_t_two_sided(t, M - 1) : (acc.mean == ig->reference);
                check(p > level && counters.rays_shadow == 0 && counters.rays_camera == 0,
                      "pixel (%d,%d) %-42s mean %.6f ref %.6f t %+.2f p %.3g; rays camera %llu shadow %llu",
                      px[k], py[k], plan->canonical, acc.mean, ig->reference, t, p,
                      (unsigned long long)counters.rays_camera, (unsigned long long)counters.rays_shadow);
            }
            mc_estimator_free_plan(plan);
            mc_estimator_free(est);
        }
        if (k == 0) {
            /* 5. a reference 5% off must be rejected */
            mc_estimator *est;
            mc_plan *plan;
            char why[64];
            mc_estimator_create("importance:technique=light", &est, &err);
            mc_estimator_bind(est, ig, &plan, why, sizeof why);
            mc_cell_options opt = {.n = N, .replicates = 256, .seed = 5, .threads = 1};
            static double z[256];
            mc_run_replicates(ig, est, plan, &opt, z, NULL, NULL, &err);
            mc_accum acc = {0};
            for (int j = 0; j < 256; j++)
                mc_accum_add(&acc, z[j]);
            double wrong = 1.05 * ig->reference;
            double t = (acc.mean - wrong) / sqrt(mc_accum_variance(&acc) / 256);
            double p = mc_student_t_two_sided(t, 255);
            check(p < level, "a reference 5%% off (%.6f) is rejected: t %+.2f p %.3g", wrong, t, p);
            mc_estimator_free_plan(plan);
            mc_estimator_free(est);
        }
        mc_integrand_free(ig);
    }
    test_point_lights(level);
    return check_summary();
}
