/* test_pixel_effects.c: the effect set of each built-in scene, and that the
 * pixel integrand spends dimensions and rays only on the effects present
 * (DESIGN.md, "Pixels and scenes"); the geometry of the thin lens and of
 * motion blur.
 *
 * Theory checked (deterministic except where stated):
 * 1. Each built-in scene has the effects its file describes (scenes/README.md)
 *    and the outer dimensions they call for: 2 for antialiasing, 2 for depth of
 *    field, 1 for motion blur; dims = d_outer + 2 (uniform directions).
 * 2. Work follows the effects: over a few hundred estimates of the uniform
 *    estimator, each sample consumes exactly dims numbers (counters.dims);
 *    shadow rays are traced only in scenes with occluders or point lights;
 *    camera rays only when the outer stage has dimensions.
 * 3. Thin lens (pbrt-v4): every ray through one film point passes through one
 *    point of the plane of focus, whatever the lens sample (1e-9 relative).
 * 4. Motion blur: for a camera ray that crosses the moving occluder's plane of
 *    motion-quad at x_h, the fraction of the shutter during which it meets the
 *    occluder (Translate from -0.6 to 0.6 over the shutter, the square
 *    [-0.3, 0.3]^2) is |[(x_h + 0.3)/1.2, (x_h + 0.9)/1.2] n [0, 1]|, checked
 *    on 2000 evenly spaced times (within 2/2000). */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/driver.h"
#include "estimators/estimator.h"
#include "integrands/pixel/render.h"

static int passed, failed;

static void check(bool ok, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void check(bool ok, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    printf("%s: ", ok ? "ok  " : "FAIL");
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
    if (ok)
        passed++;
    else
        failed++;
}

typedef struct expected {
    const char *scene;
    unsigned effects;
    int d_outer;
} expected;

enum {
    AA = MC_EFFECT_ANTIALIASING,
    DOF = MC_EFFECT_DEPTH_OF_FIELD,
    MB = MC_EFFECT_MOTION_BLUR,
    AL = MC_EFFECT_AREA_LIGHTS,
    DL = MC_EFFECT_DELTA_LIGHTS,
    GL = MC_EFFECT_GLOSSY,
    OC = MC_EFFECT_OCCLUDERS,
};

static const expected scenes[] = {
    {"plane-quad", AA | AL, 2},
    {"cornell-direct", AA | AL | OC, 2},
    {"veach-mis", AA | AL | GL | OC, 2},
    {"dof-spheres", AA | DOF | AL | DL | OC, 4},
    {"motion-quad", AA | MB | AL | OC, 3},
    {NULL, 0, 0},
};

static void effect_names(unsigned e, char *buf, size_t size)
{
    buf[0] = '\0';
    for (int i = 0; i < MC_N_EFFECTS; i++)
        if (e & (1u << i)) {
            strncat(buf, mc_effect_name(i), size - strlen(buf) - 2);
            strncat(buf, " ", size - strlen(buf) - 1);
        }
}

static void test_work(const char *scene, const mc_pixel_scene *ps)
{
    mc_error err;
    char spec[256];
    snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d", scene, ps->scene.xres / 2,
             ps->scene.yres / 2);
    mc_integrand *ig;
    mc_estimator *est;
    mc_plan *plan;
    char why[128];
    if (mc_integrand_create(spec, &ig, &err) || mc_estimator_create("uniform", &est, &err)) {
        check(false, "%s: %s", spec, err.msg);
        return;
    }
    mc_estimator_bind(est, ig, &plan, why, sizeof why);
    enum { N = 16, M = 32 };
    double y[M];
    mc_counters c;
    mc_cell_options opt = {.n = N, .replicates = M, .seed = 3, .threads = 1};
    mc_run_replicates(ig, est, plan, &opt, y, &c, NULL, &err);
    uint64_t samples = (uint64_t)N * M;
    int dims = mc_integrand_dim(ig);
    check(c.dims == samples * (uint64_t)dims, "%s: %llu primary numbers for %llu samples (dims %d)",
          scene, (unsigned long long)c.dims, (unsigned long long)samples, dims);
    bool shadows = (ps->effects & MC_EFFECT_OCCLUDERS) != 0;
    check(shadows || c.rays_shadow == 0,
          "%s: %llu shadow rays (none without occluders)", scene, (unsigned long long)c.rays_shadow);
    check(ig->d_outer > 0 ? c.rays_camera == samples : c.rays_camera == 0,
          "%s: %llu camera rays for %llu samples with d_outer %d", scene,
          (unsigned long long)c.rays_camera, (unsigned long long)samples, ig->d_outer);
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
}

static void test_thin_lens(const mc_pixel_scene *ps)
{
    const mc_camera *cam = &ps->scene.camera;
    /* The camera's view direction and origin in the world. */
    mc_vec3 c0 = mc_transform_point(&cam->camera_to_world, mc_vec3_make(0, 0, 0));
    mc_vec3 axis = mc_vec3_normalize(mc_transform_vector(&cam->camera_to_world, mc_vec3_make(0, 0, 1)));
    mc_vec3 first = {0, 0, 0};
    double worst = 0.0;
    for (int k = 0; k < 16; k++) {
        double u[4] = {0.3, 0.7, (k % 4 + 0.5) / 4, (k / 4 + 0.5) / 4};
        mc_vec3 o, d;
        double w, t;
        mc_pixel_camera_ray(ps, 10, 7, u, &o, &d, &w, &t);
        /* where the ray meets the plane of focus, focal_distance along the axis */
        double s = (cam->focal_distance - mc_vec3_dot(mc_vec3_sub(o, c0), axis)) / mc_vec3_dot(d, axis);
        mc_vec3 p = mc_vec3_add(o, mc_vec3_scale(d, s));
        if (k == 0)
            first = p;
        worst = fmax(worst, mc_vec3_length(mc_vec3_sub(p, first)));
    }
    check(worst <= 1e-9 * cam->focal_distance,
          "dof-spheres: 16 lens samples of one film point meet the plane of focus within %.3g "
          "(focal distance %g)", worst, cam->focal_distance);
}

static void test_motion(const mc_pixel_scene *ps)
{
    int occluder = -1;
    for (size_t i = 0; i < ps->scene.n_shapes; i++)
        if (ps->scene.shapes[i].moving)
            occluder = (int)i;
    check(occluder >= 0, "motion-quad: a moving shape (%d)", occluder);
    if (occluder < 0)
        return;
    int checked = 0;
    double worst = 0.0;
    for (int x = 8; x < ps->scene.xres - 8; x += 4)
        for (int y = 0; y < ps->scene.yres; y++) {
            double u[3] = {0.5, 0.5, 0.0};
            mc_vec3 o, d;
            double w, t;
            mc_pixel_camera_ray(ps, x, y, u, &o, &d, &w, &t);
            double s = (1.5 - o.z) / d.z;
            mc_vec3 h = mc_vec3_add(o, mc_vec3_scale(d, s));
            if (!(s > 0) || fabs(h.y) > 0.25)
                continue;
            double lo = fmax(0.0, (h.x + 0.3) / 1.2), hi = fmin(1.0, (h.x + 0.9) / 1.2);
            double expect = fmax(0.0, hi - lo);
            int hits = 0;
            const int n = 2000;
            for (int k = 0; k < n; k++) {
                u[2] = (k + 0.5) / n;
                mc_pixel_camera_ray(ps, x, y, u, &o, &d, &w, &t);
                mc_pixel_ctx c;
                mc_counters counters = {0};
                hits += mc_pixel_first_hit(ps, o, d, w, t, &c, &counters) && c.shape == occluder;
            }
            worst = fmax(worst, fabs((double)hits / n - expect));
            checked++;
        }
    check(checked >= 5 && worst <= 2.0 / 2000,
          "motion-quad: at %d pixels the ray meets the occluder for the expected fraction of the "
          "shutter (worst difference %.4f)", checked, worst);
}

int main(void)
{
    mc_error err;
    for (const expected *e = scenes; e->scene; e++) {
        const mc_pixel_scene *ps;
        if (mc_pixel_scene_get(e->scene, &ps, &err)) {
            check(false, "%s: %s", e->scene, err.msg);
            continue;
        }
        char got[256], want[256];
        effect_names(ps->effects, got, sizeof got);
        effect_names(e->effects, want, sizeof want);
        check(ps->effects == e->effects && ps->d_outer == e->d_outer,
              "%s: effects [%s] (expected [%s]), d_outer %d (expected %d)", e->scene, got, want,
              ps->d_outer, e->d_outer);
        test_work(e->scene, ps);
        if (!strcmp(e->scene, "dof-spheres"))
            test_thin_lens(ps);
        if (!strcmp(e->scene, "motion-quad"))
            test_motion(ps);
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
