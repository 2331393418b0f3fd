/* test_stability_pixel.c: the hard cases that need the renderer,
 * 17-19, on hand-written scenes (mc_scene_load_string) and on cornell-direct,
 * and the renderer's side of case 3 (its sphere emitter from inside).
 *
 * Every scene here is sampled at its pixel centres (filter radius 0, pinhole),
 * so the pixel integrand has no outer dimensions and each pixel is one fixed
 * shading point. Two tools follow from that:
 * - Paired scenes. A scene with one planar light over one plane has no
 *   occluders, and the pixel integrand's reference is Lambert's formula at the
 *   shading point, exact (integrands/pixel/pixel.h). Adding shapes that cannot
 *   change the image (a degenerate or black light, a sphere behind the camera)
 *   turns the occluders effect on; the pixel keeps its shading point, so the
 *   exact value of the simple scene is the reference of the other one, and
 *   sums of such values the reference of a scene with two lights.
 * - Sample-level visibility. With the same primary numbers u, a technique's
 *   sample and its f = c V can be evaluated in both scenes of a pair: where
 *   the simple scene gives f > 0 and nothing can occlude, the other must give
 *   the same f. A zero there is a false shadow: acne. In a box with the light
 *   outside, every f must be 0: a non-zero f is light leaking in.
 *
 * Statistical checks are t-tests of M replicate estimates against the exact
 * reference, two-sided, family-wise alpha = 1e-3 with a Sidak correction over
 * the STAT_TESTS of the file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "core/rng.h"
#include "core/stats.h"
#include "estimators/estimator.h"
#include "integrands/pixel/pixel.h"
#include "tests/check.h"
#include "tests/integrand_probe.h"

enum { STAT_TESTS = 80 };
static int stat_used;

static double t_crit(double dof) { return mc_student_t_quantile(1.0 - 0.5 * mc_sidak(1e-3, STAT_TESTS), dof); }

static void case_header(int number, const char *input, const char *guards, const char *checks)
{
    printf("\ncase %d: %s\n  guards against: %s\n  check: %s\n", number, input, guards, checks);
}

/* Load text as scene `name`, sampled at pixel centres; false with a failed
 * check when it does not load. */
static bool add_scene(const char *name, const char *text)
{
    mc_scene scene;
    memset(&scene, 0, sizeof scene);
    mc_error err;
    if (mc_scene_load_string(name, text, NULL, &scene, NULL, NULL, &err)) {
        check(false, "scene %s loads: %s", name, err.msg);
        mc_scene_free(&scene);
        return false;
    }
    scene.filter.radius[0] = scene.filter.radius[1] = 0.0;
    if (mc_pixel_scene_add(name, &scene, &err)) {
        check(false, "scene %s prepares: %s", name, err.msg);
        return false;
    }
    return true;
}

static unsigned scene_effects(const char *name)
{
    const mc_pixel_scene *ps;
    mc_error err;
    return mc_pixel_scene_get(name, &ps, &err) ? 0 : ps->effects;
}

static mc_integrand *pixel_channel(const char *scene, int x, int y, const char *channel)
{
    char spec[256];
    snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d,channel=%s", scene, x, y, channel);
    mc_integrand *ig;
    mc_error err;
    if (mc_integrand_create(spec, &ig, &err)) {
        check(false, "%s: %s", spec, err.msg);
        return NULL;
    }
    return ig;
}

static mc_integrand *pixel(const char *scene, int x, int y)
{
    return pixel_channel(scene, x, y, "y");
}

/* The exact value of a pixel of an occluder-free scene in a channel, or NaN. */
static double exact_channel(const char *scene, int x, int y, const char *channel)
{
    mc_integrand *ig = pixel_channel(scene, x, y, channel);
    double v = ig && ig->has_reference && ig->reference_stderr == 0 ? ig->reference : NAN;
    mc_integrand_free(ig);
    return v;
}

static double exact_value(const char *scene, int x, int y) { return exact_channel(scene, x, y, "y"); }

/* One cell: the row, false with a failed check when it cannot run. */
static bool run(mc_integrand *ig, const char *est_spec, uint64_t n, uint64_t m, mc_row *row)
{
    mc_estimator *est = NULL;
    mc_plan *plan = NULL;
    mc_error err;
    char why[256] = "";
    mc_cell_options o = {.n = n, .replicates = m, .seed = 17, .threads = 2};
    bool ok = !mc_estimator_create(est_spec, &est, &err) &&
              !mc_estimator_bind(est, ig, &plan, why, sizeof why) && plan &&
              !mc_run_cell(ig, est, plan, &o, row, &err);
    if (!ok)
        check(false, "%s on %s runs: %s %s", est_spec, ig->canonical, why, err.msg);
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    return ok;
}

/* f at technique t's sample from u (d_outer is 0 here, so no context); *pdf
 * gets the technique's density. */
static double sample_value(const mc_integrand *ig, int t, const double *u, double *pdf)
{
    double x[MC_MAX_DIM_X], f = 0;
    mc_counters c = {0};
    ig->techniques[t].sample(ig, NULL, u, 1, x, pdf, &c);
    if (!(*pdf > 0))
        return 0.0;
    f = probe_eval(ig, NULL, x, &c);
    return f;
}

/* The plane-and-quad base of cases 17 and 19: the plane z = 0 (reflectance
 * 0.5) seen from (0, 0, 1.4) straight down (fov 90, 16 x 16), and LIGHTS, each
 * a light at z >= 1.5 that no camera ray can meet (the camera is below them). */
static char *plane_scene(const char *lights)
{
    static const char head[] =
        "LookAt 0 0 1.4  0 0 0  0 1 0\n"
        "Camera \"perspective\" \"float fov\" [ 90 ]\n"
        "Film \"rgb\" \"integer xresolution\" [ 16 ] \"integer yresolution\" [ 16 ]\n"
        "WorldBegin\n"
        "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
        "Shape \"trianglemesh\" \"point3 P\" [ -3 -3 0  3 -3 0  3 3 0  -3 3 0 ]\n"
        "    \"integer indices\" [ 0 1 2  0 2 3 ]\n";
    size_t len = strlen(head) + strlen(lights) + 1;
    char *text = malloc(len);
    snprintf(text, len, "%s%s", head, lights);
    return text;
}

/* A quad light facing down (-z) over [x0, x1] x [y0, y1] at height z. */
static void quad_light(char *out, size_t size, double x0, double x1, double y0, double y1,
                       double z, const char *radiance)
{
    snprintf(out, size,
             "AttributeBegin\n"
             "  AreaLightSource \"diffuse\" \"rgb L\" [ %s ]\n"
             "  Shape \"trianglemesh\" \"point3 P\" [ %.17g %.17g %.17g  %.17g %.17g %.17g  "
             "%.17g %.17g %.17g  %.17g %.17g %.17g ] \"integer indices\" [ 0 1 2  0 2 3 ]\n"
             "AttributeEnd\n",
             radiance, x0, y0, z, x0, y1, z, x1, y1, z, x1, y0, z);
}

static const int pixels[][2] = {{3, 3}, {8, 8}, {12, 5}, {5, 12}, {15, 0}};
enum { N_PIXELS = sizeof pixels / sizeof *pixels };

/* The estimators of the unbiasedness checks of cases 17 and 19. */
static const char *const light_estimators[] = {"importance:technique=light", "mis"};

/* Cells of `scene` at the tested pixels: nonfinite 0 for every estimator in
 * all[], and t-tests against ref[] for those in tested[]. */
static void scene_cells(const char *scene, const char *channel, const double *ref,
                        const char *const *all, int n_all, const char *const *tested,
                        int n_tested, uint64_t n, uint64_t m)
{
    bool finite = true;
    int cells = 0;
    n = (uint64_t)check_scaled((long)n, 64); /* n/K at test scale K (tests/check.h) */
    for (int k = 0; k < N_PIXELS; k++) {
        mc_integrand *ig = pixel_channel(scene, pixels[k][0], pixels[k][1], channel);
        if (!ig)
            continue;
        for (int e = 0; e < n_all + n_tested; e++) {
            const char *spec = e < n_all ? all[e] : tested[e - n_all];
            mc_row row;
            if (!run(ig, spec, n, m, &row))
                continue;
            cells++;
            bool this_finite = row.nonfinite == 0 && isfinite(row.mean) && isfinite(row.variance);
            if (!this_finite)
                printf("     %s pixel (%d, %d) %s: nonfinite %llu, mean %g\n", scene, pixels[k][0],
                       pixels[k][1], spec, (unsigned long long)row.nonfinite, row.mean);
            finite = finite && this_finite;
            if (e >= n_all) {
                stat_used++;
                double se = sqrt(row.variance / (double)m);
                double t = se > 0 ? (row.mean - ref[k]) / se : (row.mean == ref[k] ? 0 : INFINITY);
                bool exact_ok = se == 0 && fabs(row.mean - ref[k]) <= 1e-12 * fabs(ref[k]);
                check(exact_ok || fabs(t) <= t_crit((double)m - 1),
                      "%s pixel (%d, %d) channel %s %s: mean %.6g vs exact %.6g (t = %.2f)",
                      scene, pixels[k][0], pixels[k][1], channel, row.estimator, row.mean, ref[k], t);
            }
            mc_row_free(&row);
        }
        mc_integrand_free(ig);
    }
    check(finite && cells > 0, "%s channel %s: %d cells, all finite with nonfinite == 0", scene,
          channel, cells);
}

/* ---- case 17 ----------------------------------------------------------------- */

static void case_degenerate(void)
{
    case_header(17, "degenerate triangles (a repeated vertex, three collinear vertices) in an "
                    "emitting mesh and in the receiver; lights of zero area (a quad with one "
                    "point, a disk of radius 1e-200) and zero power (L = 0, a black point light)",
                "1/area = Inf and 0/0 in the light pdf; an alias table of all-zero powers; a "
                "NaN normal of a zero-area triangle",
                "scenes load; every cell finite with nonfinite == 0; pixels unbiased against "
                "the exact value of the same scene without the degenerate parts (t-tests); a "
                "scene whose only lights are degenerate or black renders exactly 0");
    char good[512], extra[2048], text_lights[4096];
    quad_light(good, sizeof good, -0.5, 0.5, -0.5, 0.5, 1.5, "5 5 5");
    char *base = plane_scene(good);
    if (!add_scene("stab-base", base)) {
        free(base);
        return;
    }
    free(base);
    double ref[N_PIXELS];
    bool have_ref = true;
    for (int k = 0; k < N_PIXELS; k++) {
        ref[k] = exact_value("stab-base", pixels[k][0], pixels[k][1]);
        have_ref = have_ref && isfinite(ref[k]) && ref[k] > 0;
    }
    check(have_ref && !(scene_effects("stab-base") & MC_EFFECT_OCCLUDERS),
          "the base scene has no occluders and an exact reference at the %d tested pixels",
          N_PIXELS);

    const struct {
        const char *name, *what, *lights;
    } variants[] = {
        {"stab-degenerate-emitter", "an emitting mesh of degenerate triangles",
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [ 50 50 50 ]\n"
         "  Shape \"trianglemesh\" \"point3 P\" [ 1 1 1.6  1 1 1.6  1.2 1 1.6  0 1 1.7  0.5 1 1.7  "
         "1 1 1.7 ]\n"
         "    \"integer indices\" [ 0 1 2  3 4 5 ]\n"
         "AttributeEnd\n"},
        {"stab-degenerate-receiver", "degenerate triangles beside a small receiver patch",
         "Shape \"trianglemesh\" \"point3 P\" [ 5 5 0.5  5 5 0.5  6 5 0.5  7 7 0.5  8 8 0.5  9 9 0.5 ]\n"
         "  \"integer indices\" [ 0 1 2  3 4 5 ]\n"},
        {"stab-black-light", "a second quad light with L = 0",
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [ 0 0 0 ]\n"
         "  Shape \"trianglemesh\" \"point3 P\" [ 1 1 1.6  1 2 1.6  2 2 1.6  2 1 1.6 ]\n"
         "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
         "AttributeEnd\n"},
        {"stab-zero-area-quad", "a quad light whose four vertices coincide",
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [ 50 50 50 ]\n"
         "  Shape \"trianglemesh\" \"point3 P\" [ 1 1 1.6  1 1 1.6  1 1 1.6  1 1 1.6 ]\n"
         "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
         "AttributeEnd\n"},
        {"stab-tiny-disk", "a disk light of radius 1e-200 (its area underflows to 0)",
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [ 50 50 50 ]\n"
         "  Translate 1 1 1.6\n"
         "  Shape \"disk\" \"float radius\" [ 1e-200 ]\n"
         "AttributeEnd\n"},
        {"stab-black-point", "a point light of intensity 0",
         "LightSource \"point\" \"point3 from\" [ 1 1 1.6 ] \"rgb I\" [ 0 0 0 ]\n"},
    };
    static const char *const all[] = {"uniform", "importance:technique=cosine",
                                      "importance:technique=brdf"};
    for (size_t v = 0; v < sizeof variants / sizeof *variants; v++) {
        snprintf(text_lights, sizeof text_lights, "%s%s", good, variants[v].lights);
        char *text = plane_scene(text_lights);
        bool ok = add_scene(variants[v].name, text);
        free(text);
        if (!ok)
            continue;
        printf("  %s: %s (effects 0x%x)\n", variants[v].name, variants[v].what,
               scene_effects(variants[v].name));
        if (have_ref)
            scene_cells(variants[v].name, "y", ref, all, 3, light_estimators, 2, 256, 64);
    }

    /* scenes whose only lights are degenerate or black: every estimate 0 */
    const struct {
        const char *name, *lights;
    } dark[] = {
        {"stab-only-zero-area",
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [ 5 5 5 ]\n"
         "  Shape \"trianglemesh\" \"point3 P\" [ 0 0 1.5  0 0 1.5  0 0 1.5 ] \"integer indices\" [ 0 1 2 ]\n"
         "AttributeEnd\n"},
        {"stab-only-black", ""},
        {"stab-only-black-point",
         "LightSource \"point\" \"point3 from\" [ 0 0 1.6 ] \"rgb I\" [ 0 0 0 ]\n"},
    };
    for (size_t v = 0; v < sizeof dark / sizeof *dark; v++) {
        if (v == 1) {
            quad_light(extra, sizeof extra, -0.5, 0.5, -0.5, 0.5, 1.5, "0 0 0");
            snprintf(text_lights, sizeof text_lights, "%s", extra);
        } else {
            snprintf(text_lights, sizeof text_lights, "%s", dark[v].lights);
        }
        char *text = plane_scene(text_lights);
        bool ok = add_scene(dark[v].name, text);
        free(text);
        if (!ok)
            continue;
        bool zero = true;
        int cells = 0;
        for (int k = 0; k < N_PIXELS; k++) {
            mc_integrand *ig = pixel(dark[v].name, pixels[k][0], pixels[k][1]);
            if (!ig)
                continue;
            const char *const ests[] = {"uniform", "importance", "mis"};
            for (int e = 0; e < 3; e++) {
                mc_estimator *est = NULL;
                mc_plan *plan = NULL;
                mc_error err;
                char why[256] = "";
                if (mc_estimator_create(ests[e], &est, &err) ||
                    mc_estimator_bind(est, ig, &plan, why, sizeof why) || !plan) {
                    mc_estimator_free(est);
                    continue; /* importance or mis may not apply without a light technique */
                }
                mc_cell_options o = {.n = 64, .replicates = 8, .seed = 17, .threads = 2};
                mc_row row;
                if (!mc_run_cell(ig, est, plan, &o, &row, &err)) {
                    cells++;
                    bool this_zero = row.mean == 0 && row.variance == 0 && row.nonfinite == 0;
                    if (!this_zero)
                        printf("     %s pixel (%d, %d) %s: mean %g nonfinite %llu\n", dark[v].name,
                               pixels[k][0], pixels[k][1], row.estimator, row.mean,
                               (unsigned long long)row.nonfinite);
                    zero = zero && this_zero;
                    mc_row_free(&row);
                }
                mc_estimator_free_plan(plan);
                mc_estimator_free(est);
            }
            mc_integrand_free(ig);
        }
        check(zero && cells >= N_PIXELS, "%s: %d cells, every estimate exactly 0, nonfinite 0",
              dark[v].name, cells);
    }
}

/* ---- case 18 ----------------------------------------------------------------- */

/* The closed box [0,1]^3 of six separate quads (inward), the camera inside
 * looking into the corner (0, 0, 0), two-sided lights just outside the
 * ceiling and one wall. The two %s are the ceiling's far x edge: "1" closes
 * the box; "0.98" leaves a slot at x = 1 for the deliberately leaking box. */
static const char closed_box_format[] =
    "LookAt 0.8 0.8 0.8  0 0 0  0 1 0\n"
    "Camera \"perspective\" \"float fov\" [ 100 ]\n"
    "Film \"rgb\" \"integer xresolution\" [ 16 ] \"integer yresolution\" [ 16 ]\n"
    "WorldBegin\n"
    "Material \"diffuse\" \"rgb reflectance\" [ 0.8 0.8 0.8 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0  1 0 0  1 0 1  0 0 1 ] \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ 0 1 0  0 1 1  %s 1 1  %s 1 0 ] \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0  0 0 1  0 1 1  0 1 0 ] \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ 1 0 0  1 1 0  1 1 1  1 0 1 ] \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0  0 1 0  1 1 0  1 0 0 ] \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ 0 0 1  1 0 1  1 1 1  0 1 1 ] \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "AttributeBegin\n"
    "  AreaLightSource \"diffuse\" \"rgb L\" [ 10 10 10 ] \"bool twosided\" true\n"
    "  Shape \"trianglemesh\" \"point3 P\" [ -1 1.001 -1  2 1.001 -1  2 1.001 2  -1 1.001 2 ]\n"
    "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "AttributeEnd\n"
    "AttributeBegin\n"
    "  AreaLightSource \"diffuse\" \"rgb L\" [ 10 10 10 ] \"bool twosided\" true\n"
    "  Shape \"trianglemesh\" \"point3 P\" [ -0.0005 -1 -1  -0.0005 2 -1  -0.0005 2 2  -0.0005 -1 2 ]\n"
    "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "AttributeEnd\n";

/* A plane under a light at grazing elevation (about 1.7 to 7.4 degrees from
 * x = 10), seen by a camera 0.2 above it looking along it; `extra` adds
 * shapes. The plane is moved and tilted (0.37 degrees) off the coordinate
 * planes, so that its float vertices and hit points are rounded: at z = 0 a
 * naive ray would start exactly on the surface and show no acne. */
static char *grazing_scene(const char *extra)
{
    static const char head[] =
        "LookAt 0 0 0.2  10 0 0  0 0 1\n"
        "Camera \"perspective\" \"float fov\" [ 30 ]\n"
        "Film \"rgb\" \"integer xresolution\" [ 24 ] \"integer yresolution\" [ 24 ]\n"
        "WorldBegin\n"
        "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
        "AttributeBegin\n"
        "  Translate 0.1 0.2 0.0123\n"
        "  Rotate 0.37 0.3 1 0\n"
        "  Shape \"trianglemesh\" \"point3 P\" [ -50 -50 0  50 -50 0  50 50 0  -50 50 0 ]\n"
        "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
        "AttributeEnd\n"
        "AttributeBegin\n"
        "  AreaLightSource \"diffuse\" \"rgb L\" [ 20 20 20 ] \"bool twosided\" true\n"
        "  Shape \"trianglemesh\" \"point3 P\" [ 20 -4 0.3  20 4 0.3  20 4 1.3  20 -4 1.3 ]\n"
        "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
        "AttributeEnd\n";
    size_t len = strlen(head) + strlen(extra) + 1;
    char *text = malloc(len);
    snprintf(text, len, "%s%s", head, extra);
    return text;
}

/* The first hit of the pinhole ray through pixel (x, y)'s centre (the ray as
 * camera.c makes it); false when it escapes. */
static bool camera_hit(const mc_pixel_scene *ps, int x, int y, mc_rt_hit *hit)
{
    double sx = ps->screen[0] + (x + 0.5) / ps->scene.xres * (ps->screen[1] - ps->screen[0]);
    double sy = ps->screen[3] - (y + 0.5) / ps->scene.yres * (ps->screen[3] - ps->screen[2]);
    const mc_transform *cw = &ps->scene.camera.camera_to_world;
    mc_vec3 o = mc_transform_point(cw, mc_vec3_make(0, 0, 0));
    mc_vec3 d = mc_vec3_normalize(
        mc_transform_vector(cw, mc_vec3_make(sx * ps->tan_half_fov, sy * ps->tan_half_fov, 1.0)));
    float org[3] = {(float)o.x, (float)o.y, (float)o.z};
    return mc_rt_intersect(&ps->rt, false, org, d, INFINITY, hit);
}

/* The deliberately wrong shadow ray: from the hit point rounded to float, not
 * moved off its surface, toward 99.9% of the way to the light point of the
 * light technique's sample at u. True when it hits the surface it starts on. */
static bool naive_ray_hits_itself(const mc_pixel_scene *ps, const mc_integrand *ig, int t,
                                  const double *u, mc_vec3 p)
{
    double xs[MC_MAX_DIM_X], pdf;
    mc_counters c = {0};
    ig->techniques[t].sample(ig, NULL, u, 1, xs, &pdf, &c);
    float org[3] = {(float)p.x, (float)p.y, (float)p.z};
    mc_vec3 d = mc_vec3_sub(mc_vec3_make(xs[3], xs[4], xs[5]),
                            mc_vec3_make(org[0], org[1], org[2]));
    double len = mc_vec3_length(d);
    mc_rt_hit hit;
    return len > 0 && mc_rt_intersect(&ps->rt, false, org, mc_vec3_scale(d, 1.0 / len),
                                      0.999 * len, &hit) &&
           ps->scene.shapes[hit.shape].area_light < 0 && hit.t < 1e-3 * len;
}

/* Technique indices of the directional and light techniques present. */
static int techniques_of(const mc_integrand *ig, int *t)
{
    const char *names[] = {"uniform", "cosine", "brdf", "light", "light-solid-angle"};
    int count = 0;
    for (int i = 0; i < 5; i++) {
        int k = mc_integrand_technique(ig, names[i]);
        if (k >= 0)
            t[count++] = k;
    }
    return count;
}

static void case_grazing(void)
{
    case_header(18, "grazing rays: (a) a closed box of six separate quads with its lights just "
                    "outside (1e-3 above the ceiling, 5e-4 beside a wall), the camera inside "
                    "facing a corner; (b) cornell-direct's ceiling and corners; (c) a plane "
                    "lit at 1.7-7.4 degrees elevation and seen at grazing angles",
                "light leaking through the seams where walls meet, shadow rays that start "
                "inside the surface they leave (acne: speckles of false shadow)",
                "(a) every sample of every technique at 64 u per pixel, all 256 pixels, is 0, "
                "and MIS estimates are exactly 0; (b) ceiling pixels of cornell-direct are "
                "exactly 0 (its one-sided light faces down, 2 mm below), corner cells "
                "finite; (c) with an unrelated occluder added, every sample equals the "
                "occluder-free scene's (no false shadow), for each technique");
    mc_rng rng;
    /* (a) the closed box, and the same box with a slot (which must leak) */
    char closed_box[4096], slotted_box[4096];
    snprintf(closed_box, sizeof closed_box, closed_box_format, "1", "1");
    snprintf(slotted_box, sizeof slotted_box, closed_box_format, "0.98", "0.98");
    for (int slotted = 0; slotted < 2; slotted++) {
        const char *name = slotted ? "stab-slotted-box" : "stab-closed-box";
        if (!add_scene(name, slotted ? slotted_box : closed_box))
            continue;
        long nonzero = 0, samples = 0, lit_c = 0;
        bool zero_cells = true;
        for (int y = 0; y < 16; y++)
            for (int x = 0; x < 16; x++) {
                mc_integrand *ig = pixel(name, x, y);
                if (!ig)
                    continue;
                int t[5];
                int n_t = techniques_of(ig, t);
                mc_rng_seed(&rng, (uint64_t)(100 * y + x));
                for (int i = 0; i < 64; i++) {
                    double u[MC_MAX_DIM_U];
                    mc_rng_fill(&rng, u, MC_MAX_DIM_U);
                    for (int k = 0; k < n_t; k++) {
                        double pdf, f = sample_value(ig, t[k], u, &pdf);
                        nonzero += f != 0;
                        samples++;
                        if (ig->eval_cheap && pdf > 0) {
                            double xs[MC_MAX_DIM_X], c = 0;
                            mc_counters cn = {0};
                            ig->techniques[t[k]].sample(ig, NULL, u, 1, xs, &pdf, &cn);
                            c = probe_cheap(ig, NULL, xs, &cn);
                            lit_c += c > 0;
                        }
                    }
                }
                if ((x + y) % 5 == 0 && !slotted) {
                    mc_row row;
                    if (run(ig, "mis", 64, 4, &row)) {
                        zero_cells = zero_cells && row.mean == 0 && row.nonfinite == 0;
                        mc_row_free(&row);
                    }
                }
                mc_integrand_free(ig);
            }
        if (slotted)
            check(nonzero > 0, "the case can fail: the box with a 0.02 slot in its ceiling lets "
                               "light in: %ld of %ld samples non-zero", nonzero, samples);
        else
            check(nonzero == 0 && samples > 0 && lit_c > samples / 10 && zero_cells,
                  "closed box: %ld of %ld samples non-zero (%ld had unshadowed contribution "
                  "c > 0: the shadow rays were tested); MIS cells exactly 0",
                  nonzero, samples, lit_c);
    }

    /* (b) cornell-direct at pixel centres */
    mc_scene scene;
    memset(&scene, 0, sizeof scene);
    mc_error err;
    if (mc_scene_load("cornell-direct", &scene, NULL, NULL, &err)) {
        check(false, "cornell-direct loads: %s", err.msg);
        mc_scene_free(&scene);
    } else {
        scene.filter.radius[0] = scene.filter.radius[1] = 0.0;
        if (!mc_pixel_scene_add("stab-cornell-centre", &scene, &err)) {
            const mc_pixel_scene *ps;
            mc_pixel_scene_get("stab-cornell-centre", &ps, &err);
            int ceiling = 0, wrong = 0, ceiling_cells_bad = 0, corners = 0, corner_bad = 0;
            for (int y = 0; y < ps->scene.yres; y++)
                for (int x = 0; x < ps->scene.xres; x++) {
                    mc_rt_hit hit;
                    if (!camera_hit(ps, x, y, &hit))
                        continue;
                    mc_vec3 p = hit.p;
                    bool on_ceiling = p.y > 0.999 && ps->scene.shapes[hit.shape].area_light < 0;
                    /* near two of the room's five planes: an edge or corner of the box */
                    int near = (p.x < 0.03) + (p.x > 0.97) + (p.y < 0.03) + (p.y > 0.97) + (p.z > 0.97);
                    if (!on_ceiling && near < 2)
                        continue;
                    mc_integrand *ig = pixel("stab-cornell-centre", x, y);
                    if (!ig)
                        continue;
                    if (on_ceiling) {
                        ceiling++;
                        int t[5];
                        int n_t = techniques_of(ig, t);
                        mc_rng_seed(&rng, (uint64_t)(1000 + 100 * y + x));
                        for (int i = 0; i < 32; i++) {
                            double u[MC_MAX_DIM_U], pdf;
                            mc_rng_fill(&rng, u, MC_MAX_DIM_U);
                            for (int k = 0; k < n_t; k++)
                                wrong += sample_value(ig, t[k], u, &pdf) != 0;
                        }
                        mc_row row;
                        if (run(ig, "mis", 64, 4, &row)) {
                            ceiling_cells_bad += !(row.mean == 0 && row.nonfinite == 0);
                            mc_row_free(&row);
                        }
                    } else {
                        mc_row row;
                        if (run(ig, "mis", 32, 8, &row)) {
                            corners++;
                            corner_bad += !(row.nonfinite == 0 && isfinite(row.mean) && row.mean >= 0);
                            mc_row_free(&row);
                        }
                    }
                    mc_integrand_free(ig);
                }
            check(ceiling > 10 && wrong == 0 && ceiling_cells_bad == 0,
                  "cornell-direct: %d pixels see the ceiling (y > 0.999, above the light): %d "
                  "non-zero samples, %d non-zero MIS cells", ceiling, wrong, ceiling_cells_bad);
            check(corners > 10 && corner_bad == 0,
                  "cornell-direct: %d pixels see an edge or corner of the room (within 0.03 of "
                  "two walls): %d MIS cells non-finite or negative", corners, corner_bad);
        } else {
            check(false, "cornell-direct prepares: %s", err.msg);
        }
    }

    /* (c) acne: the grazing plane with and without an unrelated occluder */
    char *plain = grazing_scene("");
    /* a sphere behind the camera and above it: it blocks no path to the light */
    char *blocked = grazing_scene("AttributeBegin\n  Translate -30 0 10\n  Shape \"sphere\" \"float radius\" [ 0.5 ]\n"
                            "AttributeEnd\n");
    bool ok = add_scene("stab-grazing", plain) && add_scene("stab-grazing-occluded", blocked);
    free(plain);
    free(blocked);
    if (ok) {
        unsigned e0 = scene_effects("stab-grazing"), e1 = scene_effects("stab-grazing-occluded");
        check(!(e0 & MC_EFFECT_OCCLUDERS) && (e1 & MC_EFFECT_OCCLUDERS),
              "the grazing plane alone has no occluders (0x%x), with the sphere it has (0x%x)", e0,
              e1);
        long lit = 0, false_shadow = 0, mismatch = 0, pixels_hit = 0, naive_self = 0;
        const mc_pixel_scene *ps_b;
        mc_error err_b;
        mc_pixel_scene_get("stab-grazing-occluded", &ps_b, &err_b);
        double worst = 0;
        for (int y = 0; y < 24; y++)
            for (int x = 0; x < 24; x++) {
                mc_integrand *a = pixel("stab-grazing", x, y);
                mc_integrand *b = pixel("stab-grazing-occluded", x, y);
                _Alignas(64) unsigned char ctx[MC_MAX_CTX];
                mc_counters cn = {0};
                /* pixels that see the light itself are left out: a point of a
                 * planar light gets light from that plane only through the
                 * rounding of cos theta (~1e-16), which a shadow ray crossing the
                 * plane rightly blocks */
                if (!a || !b || !a->has_reference || probe_term(a, probe_outer(a, NULL, ctx, &cn)) != 0) {
                    mc_integrand_free(a);
                    mc_integrand_free(b);
                    continue;
                }
                if (a->reference > 0)
                    pixels_hit++;
                int t[5];
                int n_t = techniques_of(a, t);
                int t_light = mc_integrand_technique(b, "light");
                mc_rt_hit hit;
                bool seen = camera_hit(ps_b, x, y, &hit);
                mc_rng_seed(&rng, (uint64_t)(5000 + 100 * y + x));
                for (int i = 0; i < 64; i++) {
                    double u[MC_MAX_DIM_U];
                    mc_rng_fill(&rng, u, MC_MAX_DIM_U);
                    for (int k = 0; k < n_t; k++) {
                        double pa, pb;
                        double fa = sample_value(a, t[k], u, &pa);
                        double fb = sample_value(b, t[k], u, &pb);
                        if (fa > 0) {
                            lit++;
                            false_shadow += fb == 0;
                            if (t[k] == t_light && seen)
                                naive_self += naive_ray_hits_itself(ps_b, b, t_light, u, hit.p);
                            double rel = fabs(fb - fa) / fa;
                            worst = fb > 0 ? fmax(worst, rel) : worst;
                            mismatch += fb > 0 && rel > 1e-12;
                        }
                    }
                }
                mc_integrand_free(a);
                mc_integrand_free(b);
            }
        check(pixels_hit > 100 && lit > 1000 && false_shadow == 0 && mismatch == 0,
              "grazing plane: %ld pixels lit, %ld lit samples; false shadows %ld, other "
              "differences %ld (worst relative %.3g)", pixels_hit, lit, false_shadow, mismatch,
              worst);
        check(naive_self > 0,
              "the case can fail: a shadow ray from the un-offset hit point (float) hits its own "
              "plane for %ld of the light samples (the acne the offset prevents)", naive_self);
    }
}

/* ---- case 19 ----------------------------------------------------------------- */

static void case_dynamic_range(void)
{
    case_header(19, "Le = 1e6 on a 0.01 x 0.01 light beside Le = 1e-3 on a 1 x 1 light over "
                    "the plane (a range of 1e9 in radiance, 1e5 in power); white, and again "
                    "with the bright light red and the dim one blue",
                "overflow or lost precision in the light-selection table and in f/p; the dim "
                "light never sampled (a bias), or sampled with a pdf that underflows",
                "every cell finite, nonfinite == 0; light sampling and MIS unbiased against "
                "the exact sum of the two single-light scenes (t-tests) in luminance; in the "
                "coloured scene the blue channel, which only the dim light lights, is unbiased "
                "too (in luminance its share, 1e-5, is below the test's resolution)");
    static const char *const all[] = {"uniform", "importance:technique=brdf"};
    const char *colours[2][2] = {{"1e6 1e6 1e6", "1e-3 1e-3 1e-3"}, {"1e6 0 0", "0 0 1e-3"}};
    const char *names[2][3] = {{"stab-bright", "stab-dim", "stab-range"},
                               {"stab-bright-red", "stab-dim-blue", "stab-range-colour"}};
    for (int v = 0; v < 2; v++) {
        char bright[512], dim[512], both[1024];
        quad_light(bright, sizeof bright, 0.3, 0.31, 0.2, 0.21, 1.5, colours[v][0]);
        quad_light(dim, sizeof dim, -1.5, -0.5, -0.5, 0.5, 1.5, colours[v][1]);
        snprintf(both, sizeof both, "%s%s", bright, dim);
        char *a = plane_scene(bright), *b = plane_scene(dim), *c = plane_scene(both);
        bool ok = add_scene(names[v][0], a) && add_scene(names[v][1], b) &&
                  add_scene(names[v][2], c);
        free(a);
        free(b);
        free(c);
        if (!ok)
            continue;
        const char *channel = v ? "b" : "y";
        double ref[N_PIXELS];
        bool have = true;
        for (int k = 0; k < N_PIXELS; k++) {
            double rb = exact_channel(names[v][0], pixels[k][0], pixels[k][1], channel);
            double rd = exact_channel(names[v][1], pixels[k][0], pixels[k][1], channel);
            ref[k] = rb + rd;
            have = have && isfinite(ref[k]) && rd > 0;
            printf("     %s pixel (%d, %d) channel %s: exact %.6g from the bright light + %.6g "
                   "from the dim one\n", names[v][2], pixels[k][0], pixels[k][1], channel, rb, rd);
        }
        check(have, "%s: exact values of both single-light scenes at the %d pixels (the dim "
                    "light reaches each)", names[v][2], N_PIXELS);
        if (have)
            scene_cells(names[v][2], channel, ref, all, 2, light_estimators, 2, 4096, 64);
    }
}

/* ---- case 3, the renderer's part --------------------------------------------- */

static void case_inside_sphere_emitter(void)
{
    case_header(3, "the renderer's sphere emitter sampled by its cone from the centre, inside, "
                   "on and 1 ulp outside the sphere (centre (1, 2, 3), r = 2)",
                "the point where the direction meets the sphere found from a negative "
                "discriminant, or behind the shading point, from inside",
                "the point y is finite and on the sphere (| |y - c| - r | <= 1e-12 r), ahead "
                "of the shading point; pdf finite, > 0, equal to mc_emitter_cone_density");
    mc_emitter e = {.kind = MC_SHAPE_SPHERE, .center = mc_vec3_make(1, 2, 3), .radius = 2.0,
                    .L = {1, 1, 1}};
    const mc_vec3 from[] = {e.center, mc_vec3_make(1.3, 1.5, 3.2), mc_vec3_make(3, 2, 3),
                            mc_vec3_make(1, 2, nextafter(5.0, 6.0))};
    mc_rng rng;
    mc_rng_seed(&rng, 3);
    bool ok = true;
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < 2000; i++) {
            mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
            mc_vec3 y;
            double pdf;
            mc_vec3 w = mc_emitter_sample_cone(&e, from[k], u, &y, &pdf);
            double q = mc_emitter_cone_density(&e, from[k]);
            double off = fabs(mc_vec3_length(mc_vec3_sub(y, e.center)) - e.radius);
            double ahead = mc_vec3_dot(mc_vec3_sub(y, from[k]), w);
            bool this_ok = isfinite(y.x) && isfinite(y.y) && isfinite(y.z) && off <= 1e-12 * e.radius &&
                           ahead >= -1e-12 && isfinite(pdf) && pdf > 0 && q == pdf;
            if (!this_ok && ok)
                printf("     from (%g, %g, %.17g), u (%g, %g): y off the sphere by %g, ahead %g, "
                       "pdf %g vs %g\n", from[k].x, from[k].y, from[k].z, u.x, u.y, off, ahead,
                       pdf, q);
            ok = ok && this_ok;
        }
    check(ok, "8000 emitter cone samples from the centre, inside, on and just outside: points on "
              "the sphere, ahead, pdfs consistent");
}

int main(void)
{
    printf("test_stability_pixel: hard cases 3 (emitter), 17-19; t-tests: %d at family-wise alpha "
           "1e-3 (Sidak)\n", STAT_TESTS);
    case_inside_sphere_emitter();
    case_degenerate();
    case_grazing();
    case_dynamic_range();
    printf("\n");
    check(stat_used == STAT_TESTS, "the file ran %d t-tests, as its Sidak correction assumes (%d)",
          stat_used, STAT_TESTS);
    return check_summary();
}
