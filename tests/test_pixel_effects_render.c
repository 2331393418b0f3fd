/* test_pixel_effects_render.c: rendered pixels under each effect against
 * their theory: the thin lens, motion blur, stratified antialiasing, and a
 * scene in the style of real pbrt-v4 files.
 *
 * Theory checked (fixed seeds; t-tests at alpha = 1e-3 with a Sidak
 * correction over every statistical test of the suite):
 * 1. Depth of field, in focus. A camera at the origin looking down +z sees an
 *    emitting half-plane x > x0 (L = 1, nothing else) on the plane z = d.
 *    With d equal to the focal distance every lens ray through a film point
 *    meets the same point of the plane, so the pixel straddling the edge has
 *    the pinhole value: a Welch t-test of the thin-lens render against the
 *    pinhole render, and both against the exact box-filter coverage.
 * 2. Depth of field, out of focus (the thin-lens formula). A camera ray from
 *    lens point o = R (ux, uy) aimed at the focal-plane point f (sx t, sy t, 1)
 *    meets z = d at x = d sx t + R (1 - d/f) ux, so a point at depth d is
 *    spread over a circle of confusion of radius R |1 - d/f| on its own plane
 *    (2 R |1/d - 1/f| / (2 t / yres) pixels in diameter on the film). A pixel
 *    sees the edge with probability E_sx[1 - F((x0 - d sx t) / (R |1 - d/f|))],
 *    F the CDF of ux for a uniform point of the unit disk,
 *    F(u) = 1/2 + (u sqrt(1 - u^2) + asin u) / pi, sx uniform over the pixel
 *    (box filter); the expectation by Gauss-Legendre quadrature. Nine pixels
 *    across the edge are t-tested against it (those whose rays all land on
 *    one side must match exactly); the profiles of a circle 30% larger, 30%
 *    smaller and of no blur (pinhole) are rejected (a chi-square of the z
 *    scores). At 1 spp a pixel centre that sees the emitter has the value Le
 *    in every estimate (the outer stage is called for its term, d_outer 0).
 * 3. Motion blur: motion-quad at 1 spp (pixel centres; only the time
 *    dimension is outer). The occluder (square of half-size 0.3 at z = 1.5,
 *    centre x = -0.6 + 1.2 s over the shutter s in [0, 1]) seen from a plane
 *    point p projects on the light's plane z = 3 to the square of half-size
 *    0.6 centred at 2 c(s) - p; the visible part of the light is the light
 *    minus that square, so E(p, s) = L (G(light) - G(light n shadow square))
 *    with Lambert's formula for both rectangles, and the pixel's value is
 *    rho / pi times the time average of E, integrated between the times where
 *    the squares' edges cross (Gauss-Legendre on each piece). Chosen pixels
 *    across the swept shadow are t-tested against it; the static occluder
 *    (at its mid-shutter pose) is rejected at the pixel under the light's
 *    centre.
 * 4. Stratified antialiasing: a pixel straddling the sharp shadow edge of a
 *    point light is a function of the two film dimensions alone (no area
 *    light: the inner techniques take no numbers), discontinuous along a
 *    line; jittered stratification gives Var ~ n^-(1 + 1/2) = n^-1.5,
 *    fitted over n = 16 ... 4096 (M = 128), within 0.2, beside uniform's -1.
 *    An emitter's edge seen directly (test 1's pinhole pixel) has an area
 *    light, so its pixel also spends the uniform technique's 2 inner numbers:
 *    the grid is 4-D and the slope -(1 + 1/4) = -1.25.
 * 5. A scene written as pbrt-v4 writes them (tests/pbrt_real/): Include,
 *    ActiveTransform, a loopsubdiv shape (subdivided, 12 x 4^3 triangles
 *    with limit normals, no warning), coateddiffuse (the Phong mapping, with
 *    a warning) and a sphere area light renders with every value finite and
 *    no non-finite sample. Its effects are the ones it calls for. */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "bench/harness/image.h"
#include "core/stats.h"
#include "estimators/estimator.h"
#include "integrands/pixel/render.h"
#include "tests/check.h"
#include "tests/integrand_probe.h"
#include "tests/gauss_legendre.h"

static const double pi = 3.14159265358979323846;
static double level; /* the Sidak-corrected level of one test */

static bool add_scene(const char *name, const char *text)
{
    mc_error err;
    mc_scene scene;
    if (mc_scene_load_string(name, text, NULL, &scene, NULL, NULL, &err) ||
        mc_pixel_scene_add(name, &scene, &err)) {
        check(false, "scene %s: %s", name, err.msg);
        return false;
    }
    return true;
}

/* Mean and standard error of M estimates of spec with est_spec at n. */
static bool estimate(const char *spec, const char *est_spec, uint64_t n, uint64_t m,
                     double *mean, double *se, double *variance)
{
    mc_error err;
    mc_integrand *ig;
    mc_estimator *est;
    mc_plan *plan = NULL;
    char why[128] = "";
    if (mc_integrand_create(spec, &ig, &err) || mc_estimator_create(est_spec, &est, &err)) {
        check(false, "%s / %s: %s", spec, est_spec, err.msg);
        return false;
    }
    mc_estimator_bind(est, ig, &plan, why, sizeof why);
    bool ok = plan != NULL;
    if (ok) {
        double *y = malloc(m * sizeof *y);
        mc_cell_options opt = {.n = n, .replicates = m, .seed = 11, .threads = 1};
        ok = y && !mc_run_replicates(ig, est, plan, &opt, y, NULL, NULL, &err);
        mc_accum acc = {0};
        for (uint64_t j = 0; ok && j < m; j++)
            mc_accum_add(&acc, y[j]);
        *mean = acc.mean;
        *variance = mc_accum_variance(&acc);
        *se = sqrt(*variance / (double)m);
        free(y);
    } else {
        check(false, "%s does not apply to %s: %s", est_spec, spec, why);
    }
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
    return ok;
}

/* ---- 1, 2: the thin lens --------------------------------------------------- */

enum { RES = 32 };
static const double fov = 40.0;

/* An emitting half-plane x > x0 on the plane z = d, seen from the origin
 * looking down +z, through a lens of radius r focused at f. */
static char *edge_scene(double r, double f, double d, double x0)
{
    char *text = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&text, &len);
    fprintf(out,
            "LookAt 0 0 0  0 0 1  0 1 0\n"
            "Camera \"perspective\" \"float fov\" [ %g ] \"float lensradius\" [ %.17g ]\n"
            "    \"float focaldistance\" [ %.17g ]\n"
            "Film \"rgb\" \"integer xresolution\" [ %d ] \"integer yresolution\" [ %d ]\n"
            "Sampler \"independent\" \"integer pixelsamples\" [ 16 ]\n"
            "PixelFilter \"box\"\n"
            "WorldBegin\n"
            "Material \"diffuse\" \"rgb reflectance\" [ 0 0 0 ]\n"
            "AreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ]\n"
            "Shape \"trianglemesh\" \"point3 P\" [ %.17g -20 %.17g  %.17g 20 %.17g  40 20 %.17g  "
            "40 -20 %.17g ]\n"
            "    \"integer indices\" [ 0 1 2  0 2 3 ]\n",
            fov, r, f, RES, RES, x0, d, x0, d, d, d);
    fclose(out);
    return text;
}

/* F: the CDF of the x coordinate of a uniform point of the unit disk. */
static double disk_cdf(double u)
{
    if (u <= -1)
        return 0.0;
    if (u >= 1)
        return 1.0;
    return 0.5 + (u * sqrt(1 - u * u) + asin(u)) / pi;
}

/* The predicted value of pixel column px: P(ray meets x > x0) with a circle
 * of confusion of radius k on the plane z = d (k = 0: pinhole). */
static double edge_profile(int px, double d, double x0, double k)
{
    double t = tan(fov * pi / 360.0);
    if (!(k > 0)) /* the part of the pixel right of the edge, exactly */
        return mc_clamp(px + 1.0 - (x0 / (d * t) + 1.0) * RES / 2.0, 0.0, 1.0);
    enum { ORDER = 16, PIECES = 64 };
    double gx[ORDER], gw[ORDER], sum = 0.0;
    gauss_legendre(ORDER, gx, gw);
    for (int a = 0; a < PIECES; a++)
        for (int i = 0; i < ORDER; i++) {
            double frac = (a + 0.5 * (gx[i] + 1)) / PIECES; /* within the pixel */
            double sx = -1.0 + 2.0 * (px + frac) / RES;
            double v = 1.0 - disk_cdf((x0 - d * sx * t) / k);
            sum += 0.5 * gw[i] * v / PIECES;
        }
    return sum;
}

static void test_depth_of_field(void)
{
    const double f = 4.0, r = 0.5;
    double t = tan(fov * pi / 360.0);
    /* the edge 30% into pixel column 16 (at depth d) */
    double x_of = (-1.0 + 2.0 * 16.3 / RES) * t;
    char *focus = edge_scene(r, f, f, x_of * f);
    char *pinhole = edge_scene(0.0, f, f, x_of * f);
    bool ok = add_scene("edge-focus", focus) && add_scene("edge-pinhole", pinhole);
    free(focus);
    free(pinhole);
    if (!ok)
        return;
    double m1, s1, v1, m2, s2, v2;
    enum { N = 256, M = 64 };
    if (estimate("pixel:scene=edge-focus,x=16,y=16", "uniform", N, M, &m1, &s1, &v1) &&
        estimate("pixel:scene=edge-pinhole,x=16,y=16", "uniform", N, M, &m2, &s2, &v2)) {
        double exact = edge_profile(16, f, x_of * f, 0.0);
        double tw = (m1 - m2) / sqrt(s1 * s1 + s2 * s2);
        double p = mc_student_t_two_sided(tw, 2 * M - 2);
        check(p > level, "in focus: thin lens %.5f +- %.5f vs pinhole %.5f +- %.5f at the edge "
              "pixel: t %+.2f p %.3g", m1, s1, m2, s2, tw, p);
        double t1 = (m1 - exact) / s1, t2 = (m2 - exact) / s2;
        double p1 = mc_student_t_two_sided(t1, M - 1), p2 = mc_student_t_two_sided(t2, M - 1);
        check(p1 > level && p2 > level && fabs(exact - 0.7) < 1e-9,
              "in focus: both match the box-filter coverage %.6f (t %+.2f, %+.2f)", exact, t1, t2);
    }

    /* at 1 spp the pixel centre has no outer dimension, yet the estimators
     * still call the outer stage for its term: Le = 1 seen directly */
    if (estimate("pixel:scene=edge-pinhole,x=24,y=16,spp=1", "mis", 16, 8, &m1, &s1, &v1))
        check(m1 == 1.0 && v1 == 0.0, "1 spp, a pixel centre that sees the emitter: every "
              "estimate is its Le (mean %.17g, variance %.3g)", m1, v1);

    /* out of focus: the same edge on the plane d = 6 */
    const double d = 6.0;
    double x0 = x_of * d, k = r * fabs(1.0 - d / f);
    char *blur = edge_scene(r, f, d, x0);
    ok = add_scene("edge-blur", blur);
    free(blur);
    if (!ok)
        return;
    double coc_pixels = 2.0 * r * fabs(1.0 / d - 1.0 / f) / (2.0 * t / RES);
    printf("out of focus: d = %g, f = %g, R = %g: circle of confusion radius %g on the plane, "
           "%.2f pixels across on the film\n", d, f, r, k, coc_pixels);
    const double scales[] = {1.0, 1.3, 0.7, 0.0};
    double chi2[4] = {0, 0, 0, 0};
    int pixels = 0;
    bool all = true;
    for (int px = 12; px <= 20; px++) {
        char spec[128];
        snprintf(spec, sizeof spec, "pixel:scene=edge-blur,x=%d,y=16", px);
        double m, s, v;
        if (!estimate(spec, "uniform", N, M, &m, &s, &v))
            return;
        for (int c = 0; c < 4; c++) {
            double want = edge_profile(px, d, x0, k * scales[c]);
            if (s == 0) { /* every ray on one side: the prediction must say so */
                if (c == 0) {
                    all = all && fabs(m - want) < 1e-9;
                    printf("  pixel %2d: %.5f exactly, thin-lens prediction %.5f\n", px, m, want);
                }
                continue;
            }
            double z = (m - want) / s;
            chi2[c] += z * z;
            if (c == 0) {
                double p = mc_student_t_two_sided(z, M - 1);
                all = all && p > level;
                printf("  pixel %2d: %.5f +- %.5f, thin-lens prediction %.5f (t %+.2f p %.3g)\n", px,
                       m, s, want, z, p);
            }
        }
        pixels += s > 0;
    }
    check(all && pixels >= 4, "out of focus: %d pixels across the edge match the circle of confusion the "
          "thin-lens formula predicts (each t-test p > %.3g)", pixels, level);
    const char *names[] = {"", "a circle 30% larger", "a circle 30% smaller", "no blur (pinhole)"};
    for (int c = 1; c < 4; c++) {
        double p = mc_chi2_upper(chi2[c], pixels);
        check(p < level, "out of focus: the profile of %s is rejected: chi2 %.1f on %d, p %.3g",
              names[c], chi2[c], pixels, p);
    }
}

/* ---- 3: motion blur ------------------------------------------------------ */

/* G of the axis-aligned rectangle [x0, x1] x [y0, y1] at z = 3 from p (z = 0,
 * normal +z). */
static double rect_g(mc_vec3 p, double x0, double x1, double y0, double y1)
{
    if (!(x1 > x0) || !(y1 > y0))
        return 0.0;
    mc_vec3 v[4] = {{x0, y0, 3}, {x1, y0, 3}, {x1, y1, 3}, {x0, y1, 3}};
    return mc_polygon_irradiance(p, mc_vec3_make(0, 0, 1), v, 4);
}

/* E / L at plane point p at shutter fraction s (the occluder's centre
 * cx(s) = -0.6 + 1.2 s unless static_s >= 0 fixes it). */
static double motion_g(mc_vec3 p, double s)
{
    double ox = -0.6 + 1.2 * s;
    double cx = 2 * ox - p.x, cy = -p.y; /* the shadow square's centre on z = 3 */
    double light = rect_g(p, -0.5, 0.5, -0.5, 0.5);
    double hidden = rect_g(p, fmax(-0.5, cx - 0.6), fmin(0.5, cx + 0.6), fmax(-0.5, cy - 0.6),
                           fmin(0.5, cy + 0.6));
    return light - hidden;
}

/* The time average of E / L over s in [0, 1], piecewise Gauss-Legendre
 * between the times where the shadow square's edges cross the light's. */
static double motion_average(mc_vec3 p)
{
    double cuts[8];
    int n = 0;
    cuts[n++] = 0.0;
    const double at[4] = {1.1, -0.1, 0.1, -1.1}; /* cx where an edge crosses */
    for (int i = 0; i < 4; i++) {
        double s = (at[i] + 1.2 + p.x) / 2.4;
        if (s > 0 && s < 1)
            cuts[n++] = s;
    }
    cuts[n++] = 1.0;
    for (int i = 1; i < n; i++) /* insertion sort */
        for (int j = i; j > 0 && cuts[j] < cuts[j - 1]; j--) {
            double tmp = cuts[j];
            cuts[j] = cuts[j - 1];
            cuts[j - 1] = tmp;
        }
    enum { ORDER = 20 };
    double gx[ORDER], gw[ORDER], sum = 0.0;
    gauss_legendre(ORDER, gx, gw);
    for (int i = 0; i + 1 < n; i++) {
        double a = cuts[i], b = cuts[i + 1];
        for (int k = 0; k < ORDER; k++)
            sum += 0.5 * (b - a) * gw[k] * motion_g(p, a + 0.5 * (b - a) * (gx[k] + 1));
    }
    return sum;
}

static void test_motion(void)
{
    mc_error err;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_get("motion-quad", &ps, &err)) {
        check(false, "motion-quad: %s", err.msg);
        return;
    }
    unsigned effects = mc_pixel_effects_at(ps, 1);
    check(mc_pixel_outer_dims(effects) == 1, "motion-quad at 1 spp: outer dimensions %d (time)",
          mc_pixel_outer_dims(effects));
    const double L = 8.0, rho = 0.5;
    int tested = 0;
    bool all = true;
    double worst_static = 1.0;
    for (int px = 8; px <= 40; px += 4) {
        int py = 24;
        mc_vec3 o, dir;
        double w, time;
        double u = 0.5;
        mc_pixel_camera_ray(ps, effects, px, py, &u, &o, &dir, &w, &time);
        mc_pixel_ctx c;
        mc_counters counters = {0};
        if (!mc_pixel_first_hit(ps, o, dir, w, time, &c, &counters) || fabs(c.p.z) > 1e-9)
            continue;
        double want = rho / pi * L * motion_average(c.p);
        char spec[128];
        snprintf(spec, sizeof spec, "pixel:scene=motion-quad,x=%d,y=%d,spp=1", px, py);
        double m, s, v;
        if (!estimate(spec, "mis", 64, 64, &m, &s, &v))
            return;
        double z = (m - want) / s, p = mc_student_t_two_sided(z, 63);
        all = all && p > level;
        double still = rho / pi * L * motion_g(c.p, 0.5);
        double zs = (m - still) / s, ps_ = mc_student_t_two_sided(zs, 63);
        worst_static = fmin(worst_static, ps_);
        printf("  pixel (%d, %d) sees (%.3f, %.3f): %.5f +- %.5f, time-averaged %.5f (t %+.2f p "
               "%.3g); static occluder %.5f (p %.3g)\n", px, py, c.p.x, c.p.y, m, s, want, z, p,
               still, ps_);
        tested++;
    }
    check(tested >= 6 && all, "motion: %d points of the plane match the swept occluder's "
          "time-averaged irradiance (each p > %.3g)", tested, level);
    check(worst_static < level, "motion: the static occluder's irradiance is rejected (smallest p "
          "%.3g)", worst_static);
}

/* ---- 4: stratified antialiasing ------------------------------------------ */

static double fit_slope(const double *x, const double *y, int k)
{
    double mx = 0, my = 0, sxy = 0, sxx = 0;
    for (int i = 0; i < k; i++) {
        mx += x[i] / k;
        my += y[i] / k;
    }
    for (int i = 0; i < k; i++) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    return sxy / sxx;
}

static void test_stratified_edge(void)
{
    /* A point light at (0, 0, 2); a half-plane occluder at z = 1 whose edge
     * runs slanted near x = 0, so its shadow edge crosses the centre of the
     * image; the camera at z = 0.8 looks down, under the occluder. */
    static const char text[] =
        "LookAt 0 0 0.8  0 0 0  0 1 0\n"
        "Camera \"perspective\" \"float fov\" [ 40 ]\n"
        "Film \"rgb\" \"integer xresolution\" [ 16 ] \"integer yresolution\" [ 16 ]\n"
        "Sampler \"independent\" \"integer pixelsamples\" [ 16 ]\n"
        "PixelFilter \"box\"\n"
        "WorldBegin\n"
        "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
        "LightSource \"point\" \"rgb I\" [ 4 4 4 ] \"point3 from\" [ 0 0 2 ]\n"
        "Shape \"trianglemesh\" \"point3 P\" [ -3 -3 0  3 -3 0  3 3 0  -3 3 0 ]\n"
        "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
        "Shape \"trianglemesh\" \"point3 P\" [ -0.0373 -3 1  3 -3 1  3 3 1  0.0227 3 1 ]\n"
        "    \"integer indices\" [ 0 1 2  0 2 3 ]\n";
    if (!add_scene("shadow-edge", text))
        return;
    const char *spec = "pixel:scene=shadow-edge,x=8,y=8";
    mc_error err;
    mc_integrand *ig;
    if (mc_integrand_create(spec, &ig, &err)) {
        check(false, "%s: %s", spec, err.msg);
        return;
    }
    /* the pixel straddles the edge: both lit and shadowed film points */
    int lit = 0, dark = 0;
    _Alignas(64) unsigned char ctx[MC_MAX_CTX];
    for (int i = 0; i < 16; i++)
        for (int j = 0; j < 16; j++) {
            double u[2] = {(i + 0.5) / 16, (j + 0.5) / 16};
            mc_counters c = {0};
            double term = probe_term(ig, probe_outer(ig, u, ctx, &c));
            lit += term > 0;
            dark += term == 0;
        }
    int dims = mc_integrand_dim(ig);
    mc_integrand_free(ig);
    check(lit > 20 && dark > 20 && dims == 2,
          "the pixel straddles the shadow edge (%d lit, %d shadowed of 256 film points) and has "
          "%d dimensions (the film's)", lit, dark, dims);
    const char *ests[] = {"stratified", "uniform", "stratified"};
    const char *specs[] = {spec, spec, "pixel:scene=edge-pinhole,x=16,y=16"};
    const double theory[] = {-1.5, -1.0, -1.25};
    for (int e = 0; e < 3; e++) {
        double lx[5], ly[5];
        int k = 0;
        for (uint64_t n = 16; n <= 4096; n *= 4) {
            double m, s, v;
            if (!estimate(specs[e], ests[e], n, 128, &m, &s, &v))
                return;
            lx[k] = log((double)n);
            ly[k++] = log(v);
        }
        double slope = fit_slope(lx, ly, k);
        check(fabs(slope - theory[e]) <= 0.2,
              "%s over the antialiased edge of %s: variance slope %.3f over n = 16..4096 "
              "(theory %.2f, tolerance 0.2)", ests[e], specs[e], slope, theory[e]);
    }
}

/* ---- 5: a scene as pbrt-v4 writes them ------------------------------------- */

typedef struct warnings {
    bool loopsubdiv, coateddiffuse;
    int count;
} warnings;

static void collect(void *user, const char *message)
{
    warnings *w = user;
    fprintf(stderr, "%s\n", message);
    w->count++;
    w->loopsubdiv |= strstr(message, "loopsubdiv") != NULL;
    w->coateddiffuse |= strstr(message, "coateddiffuse") != NULL;
}

static void test_real_scene(const char *dir)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/main.pbrt", dir);
    mc_error err;
    mc_scene scene;
    warnings w = {false, false, 0};
    if (mc_scene_load_file(path, &scene, collect, &w, &err)) {
        check(false, "%s: %s", path, err.msg);
        mc_scene_free(&scene);
        return;
    }
    size_t subdivided = 0;
    for (size_t i = 0; i < scene.n_shapes; i++)
        subdivided += !strcmp(scene.shapes[i].source, "loopsubdiv") &&
                      scene.shapes[i].n_triangles == 12 * 64 && scene.shapes[i].n0;
    check(!w.loopsubdiv && w.coateddiffuse && scene.n_files >= 2 && subdivided == 1,
          "%s: read %zu files with %d warnings (loopsubdiv %s, coateddiffuse %s), the box "
          "subdivided to 768 triangles with normals: %s", path, scene.n_files, w.count,
          w.loopsubdiv ? "yes" : "no", w.coateddiffuse ? "yes" : "no", subdivided ? "yes" : "no");
    if (mc_pixel_scene_add("pbrt-real", &scene, &err)) {
        check(false, "pbrt-real: %s", err.msg);
        return;
    }
    const mc_pixel_scene *ps;
    mc_pixel_scene_get("pbrt-real", &ps, &err);
    unsigned want = MC_EFFECT_ANTIALIASING | MC_EFFECT_MOTION_BLUR | MC_EFFECT_AREA_LIGHTS |
                    MC_EFFECT_GLOSSY | MC_EFFECT_OCCLUDERS;
    check(ps->effects == want && ps->motion_bvh && ps->lights.has_sphere,
          "pbrt-real: effects 0x%x (expected 0x%x), motion-blur BVH %d, a sphere light %d",
          ps->effects, want, ps->motion_bvh, ps->lights.has_sphere);
    mc_render_options opt = {.scene = "pbrt-real", .estimator = "mis", .spp = 4, .replicates = 2,
                             .seed = 1, .threads = 1};
    mc_render_result r;
    if (mc_render_image(&opt, &r, &err)) {
        check(false, "pbrt-real: render: %s", err.msg);
        return;
    }
    size_t n = (size_t)r.width * (size_t)r.height, bad = 0, lit = 0;
    for (int c = 0; c < 3; c++)
        for (size_t i = 0; i < n; i++) {
            bad += !isfinite(r.mean[c][i]) || !isfinite(r.variance[c][i]);
            lit += r.mean[c][i] > 0;
        }
    check(bad == 0 && r.counters.nonfinite == 0 && lit > n,
          "pbrt-real: %d x %d rendered, %zu non-finite values, %llu non-finite samples, %zu of "
          "%zu channel values lit", r.width, r.height, bad,
          (unsigned long long)r.counters.nonfinite, lit, 3 * n);
    mc_render_result_free(&r);
}

int main(int argc, char **argv)
{
    /* at most 3 in focus, 9 + 3 out of focus, 9 + 1 motion: 25 */
    level = mc_sidak(1e-3, 25);
    printf("t-tests at the Sidak level %.3g (alpha 1e-3 over at most 25 tests)\n", level);
    test_depth_of_field();
    test_motion();
    test_stratified_edge();
    if (argc > 1)
        test_real_scene(argv[1]);
    else
        check(false, "usage: test_pixel_effects_render PBRT_REAL_DIR");
    return check_summary();
}
