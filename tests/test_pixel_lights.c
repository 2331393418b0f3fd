/* test_pixel_lights.c: spot and distant lights (pbrt-v4's delta lights; Pharr,
 * Jakob and Humphreys, "Physically Based Rendering", 4th ed., 2023, sec. 12.1)
 * on a Lambertian plane, against their closed forms.
 *
 * Theory checked:
 * 1. The parser reads pbrt-v4's parameters and normalisations: a spot's axis
 *    from "from" to "to" (default 0 0 0 and 0 0 1), cos_start = cos(coneangle - conedeltaangle), cos_end
 *    = cos(coneangle), and "power" P giving I = P / (2 pi ((1 - cos_start) +
 *    (cos_start - cos_end) / 2)); a distant light's direction from "to" to
 *    "from", and "illuminance" E giving L = E (relative 1e-12).
 * 2. A plane of albedo rho seen straight down at the pixel centre (the filter's
 *    radius set to 0: no outer dimension), lit by
 *      - a distant light of radiance L at angle theta: rho L cos theta / pi;
 *      - a spot light on its axis at distance d: rho I / (pi d^2);
 *      - a spot light off its axis, at distance r and angle phi to the axis:
 *        rho I smoothstep(cos_end, cos_start, cos phi) cos theta / (pi r^2);
 *    relative 1e-12, with no shadow ray (the occluder rule frees the pair).
 * 3. A quad between the plane and the distant light blocks it at the film
 *    point of the pixel centre (the box filter kept): term 0, one shadow ray
 *    (which must reach past the quad: the far end of the segment).
 * 4. A constant infinite light L (pbrt-v4's UniformInfiniteLight) over the
 *    plane gives rho L, and with the distant light above rho (L + L_d cos
 *    theta / pi); the integrand's analytic reference says so. Under a quad
 *    that hides part of the sky (shadow rays toward the environment), rho L
 *    (pi - G) / pi, G the quad's irradiance factor by Lambert's formula.
 * 5. In the unblocked cases every estimator agrees with the value: a
 *    two-sided t-test of 64 replicate estimates, alpha = 1e-3 with a Sidak
 *    correction over all (scene, estimator) tests. With delta lights alone the
 *    inner integral is 0, the estimates are exact and the test falls back to
 *    |mean - value| < 1e-12 (so does a zero-variance estimator: cosine and
 *    brdf under the infinite light). Under the infinite light n = 256, and
 *    importance by the environment technique (uniform over the sphere) and
 *    MIS over it and the BRDF apply. It can fail: a value 5% off is rejected
 *    for every scene. */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "core/stats.h"
#include "estimators/estimator.h"
#include "integrands/pixel/pixel.h"
#include "tests/check.h"
#include "tests/integrand_probe.h"

static const double pi = 3.14159265358979323846;
static const double lum[3] = {0.2126, 0.7152, 0.0722}, kd[3] = {0.5, 0.6, 0.7};

#define HEAD                                                                                    \
    "LookAt 0 0 2  0 0 0  0 1 0\n"                                                              \
    "Camera \"perspective\" \"float fov\" [ 60 ]\n"                                             \
    "Film \"rgb\" \"integer xresolution\" [ 9 ] \"integer yresolution\" [ 9 ]\n"                \
    "PixelFilter \"box\"\n"                                                                     \
    "WorldBegin\n"
#define PLANE                                                                                   \
    "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.6 0.7 ]\n"                                \
    "Shape \"trianglemesh\" \"point3 P\" [ -3 -3 0  3 -3 0  3 3 0  -3 3 0 ]\n"                  \
    "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"

typedef struct lit_case {
    const char *name, *text;
    double e[3]; /* the irradiance factor at the origin: the pixel is Y of kd/pi e */
    bool blocked;
    bool inner; /* an infinite light: the inner integral is not 0 */
} lit_case;

static double value_of(const lit_case *lc)
{
    double v = 0.0;
    for (int k = 0; k < 3; k++)
        v += lum[k] * kd[k] / pi * lc->e[k];
    return v;
}

static void test_parameters(void)
{
    mc_error err;
    mc_scene sc;
    const char *text = HEAD
        "LightSource \"spot\" \"rgb I\" [ 1 2 3 ] \"float power\" [ 10 ] \"point3 from\" [ 1 0 0 ]\n"
        "    \"point3 to\" [ 1 0 -4 ] \"float coneangle\" [ 40 ] \"float conedeltaangle\" [ 15 ]\n"
        "LightSource \"distant\" \"rgb L\" [ 1 1 2 ] \"float illuminance\" [ 3 ] \"float scale\" [ 2 ]\n"
        "    \"point3 from\" [ 0 3 5 ]\n" PLANE;
    mc_status s = mc_scene_load_string("params", text, NULL, &sc, NULL, NULL, &err);
    if (!check(s == MC_OK && sc.n_point_lights == 2, "spot and distant parse: %s",
               s ? err.msg : "ok")) {
        mc_scene_free(&sc);
        return;
    }
    const mc_point_light *spot = &sc.point_lights[0], *dist = &sc.point_lights[1];
    double cs = cos(25 * pi / 180), ce = cos(40 * pi / 180);
    double ke = 2 * pi * ((1 - cs) + (cs - ce) / 2);
    bool ok = spot->kind == MC_DELTA_SPOT && fabs(spot->cos_start - cs) < 1e-12 &&
              fabs(spot->cos_end - ce) < 1e-12 && fabs(spot->dir.z + 1) < 1e-12 &&
              fabs(spot->position.x - 1) < 1e-12;
    for (int k = 0; k < 3; k++)
        ok = ok && fabs(spot->I[k] - (k + 1) * 10 / ke) < 1e-12 * spot->I[k];
    check(ok, "spot: axis -z, cos_start %.6f cos_end %.6f, I = (1 2 3) P / k_e = %.6f ...", cs,
          ce, 10 / ke);
    ok = dist->kind == MC_DELTA_DISTANT && fabs(dist->dir.y - 0.6) < 1e-12 &&
         fabs(dist->dir.z - 0.8) < 1e-12;
    for (int k = 0; k < 3; k++)
        ok = ok && fabs(dist->I[k] - (k == 2 ? 12 : 6)) < 1e-12;
    check(ok, "distant: direction (0 0.6 0.8), L = (1 1 2) scale illuminance = (6 6 12)");
    mc_scene_free(&sc);
}

int main(void)
{
    test_parameters();
    const double s2 = sqrt(2.0);
    /* off axis: spot at (0.5, 0, 1) aimed straight down; the origin is at
     * phi = atan(0.5) from its axis, r^2 = 1.25, cos theta = 1 / sqrt(1.25) */
    double cphi = 1 / sqrt(1.25), cs = cos(20 * pi / 180), ce = cos(30 * pi / 180);
    double t = (cphi - ce) / (cs - ce), fall = t * t * (3 - 2 * t);
    double off = 4 * fall * cphi / 1.25;
    lit_case cases[] = {
        {"distant", HEAD "LightSource \"distant\" \"rgb L\" [ 2 1 0.5 ] \"point3 from\" [ 1 0 1 ]\n"
              "    \"point3 to\" [ 0 0 0 ]\n" PLANE,
         {2 / s2, 1 / s2, 0.5 / s2}, false, false},
        {"distant-blocked",
         HEAD "LightSource \"distant\" \"rgb L\" [ 2 1 0.5 ] \"point3 from\" [ 1 0 1 ]\n"
              "    \"point3 to\" [ 0 0 0 ]\n" PLANE
              "Shape \"trianglemesh\" \"point3 P\" [ 0.4 -0.1 0.5  0.6 -0.1 0.5  0.6 0.1 0.5  0.4 0.1 0.5 ]\n"
              "    \"integer indices\" [ 0 1 2  0 2 3 ]\n",
         {0, 0, 0}, true, false},
        {"spot-axis", HEAD "LightSource \"spot\" \"rgb I\" [ 2 1 0.5 ] \"point3 from\" [ 0 0 1.5 ]\n"
                      "    \"point3 to\" [ 0 0 0 ]\n" PLANE,
         {2 / 2.25, 1 / 2.25, 0.5 / 2.25}, false, false},
        {"spot-falloff", HEAD "LightSource \"spot\" \"rgb I\" [ 4 4 4 ] \"point3 from\" [ 0.5 0 1 ]\n"
                         "    \"point3 to\" [ 0.5 0 0 ] \"float coneangle\" [ 30 ]\n"
                         "    \"float conedeltaangle\" [ 10 ]\n" PLANE,
         {off, off, off}, false, false},
        {"infinite", HEAD "LightSource \"infinite\" \"rgb L\" [ 1 2 0.5 ]\n" PLANE,
         {pi, 2 * pi, pi / 2}, false, true},
        {"sun-sky", HEAD "LightSource \"infinite\" \"rgb L\" [ 1 2 0.5 ]\n"
                    "LightSource \"distant\" \"rgb L\" [ 2 1 0.5 ] \"point3 from\" [ 1 0 1 ]\n"
                    "    \"point3 to\" [ 0 0 0 ]\n" PLANE,
         {pi + 2 / s2, 2 * pi + 1 / s2, pi / 2 + 0.5 / s2}, false, true},
        /* a camera under a quad that hides the sky over [-1, 1]^2 at height
         * 0.5: the irradiance is L (pi - G), G the quad's Lambert factor */
        {"infinite-occluded",
         "LookAt 0 0 0.4  0 0 0  0 1 0\n"
         "Camera \"perspective\" \"float fov\" [ 60 ]\n"
         "Film \"rgb\" \"integer xresolution\" [ 9 ] \"integer yresolution\" [ 9 ]\n"
         "PixelFilter \"box\"\nWorldBegin\n"
         "LightSource \"infinite\" \"rgb L\" [ 1 2 0.5 ]\n" PLANE
         "Shape \"trianglemesh\" \"point3 P\" [ -1 -1 0.5  1 -1 0.5  1 1 0.5  -1 1 0.5 ]\n"
         "    \"integer indices\" [ 0 1 2  0 2 3 ]\n",
         {0, 0, 0}, false, true},
    };
    {
        const mc_vec3 quad[4] = {{-1, -1, 0.5}, {1, -1, 0.5}, {1, 1, 0.5}, {-1, 1, 0.5}};
        double g = mc_polygon_irradiance(mc_vec3_make(0, 0, 0), mc_vec3_make(0, 0, 1), quad, 4);
        lit_case *lc = &cases[6];
        lc->e[0] = pi - g, lc->e[1] = 2 * (pi - g), lc->e[2] = 0.5 * (pi - g);
    }
    const char *delta_specs[] = {"uniform", "importance", "stratified", "roulette", "mis", NULL};
    const char *inner_specs[] = {"uniform", "importance", "importance:technique=uniform",
                                 "importance:technique=cosine", "importance:technique=brdf",
                                 "importance:technique=environment", "stratified",
                                 "stratified:technique=environment", "roulette", "mis",
                                 "mis:heuristic=power", NULL};
    enum { N_CASES = sizeof cases / sizeof *cases, N_TESTS = 4 * 5 + 3 * 11, M = 64 };
    double level = mc_sidak(1e-3, N_TESTS);
    check(fall > 0 && fall < 1, "the off-axis point is inside the falloff (%.3f)", fall);
    mc_error err;
    for (int i = 0; i < N_CASES; i++) {
        const lit_case *lc = &cases[i];
        mc_scene scene;
        if (mc_scene_load_string(lc->name, lc->text, NULL, &scene, NULL, NULL, &err)) {
            check(false, "%s: %s", lc->name, err.msg);
            mc_scene_free(&scene);
            continue;
        }
        /* The blocked case keeps its filter, so that the shadow ray is traced
         * per camera sample rather than once at creation. */
        if (!lc->blocked)
            scene.filter.radius[0] = scene.filter.radius[1] = 0.0;
        mc_integrand *ig;
        char spec[128];
        snprintf(spec, sizeof spec, "pixel:scene=%s,x=4,y=4", lc->name);
        if (mc_pixel_scene_add(lc->name, &scene, &err) || mc_integrand_create(spec, &ig, &err)) {
            check(false, "%s: %s", lc->name, err.msg);
            continue;
        }
        _Alignas(64) unsigned char ctx[MC_MAX_CTX];
        mc_counters c = {0};
        double centre[2] = {0.5, 0.5};
        mc_outer_result r = probe_outer(ig, centre, ctx, &c);
        double term = probe_term(ig, r), expect = value_of(lc);
        bool hidden = !strcmp(lc->name, "infinite-occluded");
        double direct = hidden      ? 0.0
                        : lc->inner ? value_of(&(lit_case){.e = {lc->e[0] - pi, lc->e[1] - 2 * pi,
                                                                  lc->e[2] - pi / 2}})
                                    : expect;
        check(ig->d_outer == (lc->blocked ? 2 : 0) && r.inner_zero == !lc->inner &&
                  fabs(term - direct) <= 1e-12 * fmax(expect, 1e-300) &&
                  c.rays_shadow == (lc->blocked ? 1u : 0u),
              "%s: the pixel centre %.15f == %.15f, %llu shadow rays", lc->name, term, expect,
              (unsigned long long)c.rays_shadow);
        if (lc->inner && !hidden)
            check(ig->has_reference && fabs(ig->reference - expect) <= 1e-12 * expect,
                  "%s: the analytic reference %.15f == %.15f", lc->name, ig->reference, expect);
        const char **specs = lc->inner ? inner_specs : delta_specs;
        for (int e = 0; specs[e] && !lc->blocked; e++) {
            mc_estimator *est;
            mc_plan *plan = NULL;
            char why[256] = "";
            double y[M];
            mc_cell_options opt = {.n = lc->inner ? 256 : 16, .replicates = M, .seed = 11, .threads = 1};
            if (mc_estimator_create(specs[e], &est, &err)) {
                check(false, "%s: %s", specs[e], err.msg);
                continue;
            }
            if (mc_estimator_bind(est, ig, &plan, why, sizeof why) || !plan) {
                check(false, "%s: %s does not apply: %s", lc->name, specs[e], why);
                mc_estimator_free(est);
                continue;
            }
            mc_run_replicates(ig, est, plan, &opt, y, NULL, NULL, &err);
            mc_accum acc = {0};
            for (int j = 0; j < M; j++)
                mc_accum_add(&acc, y[j]);
            /* A zero-variance estimator (cosine or brdf on the Lambert plane)
             * differs by rounding only: compared within 1e-12. */
            double se = sqrt(mc_accum_variance(&acc) / M);
            if (se <= 1e-12 * expect)
                se = 0.0;
            double p = se > 0 ? mc_student_t_two_sided((acc.mean - expect) / se, M - 1)
                              : fabs(acc.mean - expect) <= 1e-12;
            check(p > level, "%s %-12s mean %.12f vs %.12f: p %.3g", lc->name, specs[e], acc.mean,
                  expect, p);
            if (e == 0 && !lc->blocked) {
                double wrong = 1.05 * expect;
                double pw = se > 0 ? mc_student_t_two_sided((acc.mean - wrong) / se, M - 1)
                                   : fabs(acc.mean - wrong) <= 1e-12;
                check(pw < level, "%s: a value 5%% off (%.6f) is rejected: p %.3g", lc->name,
                      wrong, pw);
            }
            mc_estimator_free_plan(plan);
            mc_estimator_free(est);
        }
        mc_integrand_free(ig);
    }
    return check_summary();
}
