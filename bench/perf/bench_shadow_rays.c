/* bench_shadow_rays.c: shadow rays per second of the renderer (`mcvar render`'s
 * image loop, mc_render_image) on cornell-direct, beside raw Embree
 * rtcOccluded1 on rays of the same kind in the same run, and their ratio
 * (target >= 0.8).
 *
 * The raw baseline traces, in a tight loop, shadow rays built exactly as the
 * renderer builds them (mc_pixel_shadow_ray: camera sample, first hit, light
 * sample by area, the segment between the offset end points) for every pixel,
 * collected beforehand. The renderer's rate is its shadow rays over the thread
 * CPU time, two ways:
 *   whole loop: shadow rays over the time of the entire sampling loop, which
 *     also pays for camera rays, light and BRDF sampling, estimator
 *     bookkeeping and the driver (so the ratio says how much of the work the
 *     shadow rays are);
 *   marginal: shadow rays over the time they add, the same render (same
 *     seeds, same samples) minus one of a private copy of the scene whose
 *     occluder effect is switched off, where V = 1 without a ray: the cost of
 *     a shadow ray inside the renderer (building the segment, the offsets, the
 *     Embree call from wherever the samples leave the caches), beside raw.
 * Estimators: splitting (16 shadow rays per camera ray, the case shadow-ray
 * throughput is about), light sampling (a camera ray per shadow ray) and the
 * default MIS. One thread throughout, so the rates compare per core; each
 * time is the best of five runs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench/harness/image.h"
#include "core/rng.h"
#include "integrands/pixel/pixel.h"

static double thread_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct segment {
    float org[3], target[3];
    double time;
} segment;

/* Shadow rays of light samples, k per pixel, as the renderer makes them. */
static size_t collect(const char *scene, const mc_pixel_scene *ps, int k, segment *out, size_t cap)
{
    mc_rng rng;
    mc_rng_seed(&rng, 2024);
    size_t n = 0;
    mc_error err;
    _Alignas(64) unsigned char ctx[MC_MAX_CTX];
    for (int y = 0; y < ps->scene.yres; y++)
        for (int x = 0; x < ps->scene.xres; x++) {
            char spec[256];
            snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d", scene, x, y);
            mc_integrand *ig;
            if (mc_integrand_create(spec, &ig, &err))
                continue;
            int t = mc_integrand_technique(ig, "light");
            mc_counters c = {0};
            for (int s = 0; s < k && n < cap; s++) {
                double u[MC_MAX_DIM_OUTER + MC_MAX_DIM_U], xs[MC_MAX_DIM_X], pdf;
                mc_rng_fill(&rng, u, (size_t)ig->d_outer + 3);
                void *cx = ig->d_outer ? ctx : NULL;
                if (cx && ig->outer(ig, ig->item, u, cx, &c).inner_zero)
                    continue;
                ig->techniques[t].sample(ig, cx, u + ig->d_outer, 1, xs, &pdf, &c);
                if (pdf > 0 && mc_pixel_shadow_ray(ig, cx, xs, out[n].org, out[n].target, &out[n].time))
                    n++;
            }
            mc_integrand_free(ig);
        }
    return n;
}

int main(int argc, char **argv)
{
    const char *scene = argc > 1 ? argv[1] : "cornell-direct";
    mc_error err;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_get(scene, &ps, &err)) {
        fprintf(stderr, "bench_shadow_rays: %s\n", err.msg);
        return 77;
    }
    size_t cap = (size_t)ps->scene.xres * ps->scene.yres * 64;
    segment *rays = malloc(cap * sizeof *rays);
    size_t n = collect(scene, ps, 64, rays, cap);
    /* Raw Embree: the best of three passes. */
    double raw = 0.0;
    size_t blocked = 0;
    for (int pass = 0; pass < 3; pass++) {
        double t0 = thread_seconds();
        size_t b = 0;
        for (size_t i = 0; i < n; i++)
            b += mc_rt_occluded_at(&ps->rt, rays[i].org, rays[i].target, rays[i].time);
        double t = thread_seconds() - t0;
        raw = fmax(raw, (double)n / t);
        blocked = b;
    }
    printf("%s: raw rtcOccluded1 on %zu shadow rays (%.1f%% blocked): %.3g rays/s\n", scene, n,
           100.0 * (double)blocked / (double)n, raw);
    free(rays);

    /* The private copy without occluders (this benchmark's own scene). */
    mc_scene copy;
    char unshadowed[] = "bench-shadow-rays:unshadowed";
    if (mc_scene_load(scene, &copy, NULL, NULL, &err) ||
        mc_pixel_scene_add(unshadowed, &copy, &err)) {
        fprintf(stderr, "bench_shadow_rays: %s\n", err.msg);
        return 1;
    }
    const mc_pixel_scene *quiet;
    mc_pixel_scene_get(unshadowed, &quiet, &err);
    ((mc_pixel_scene *)quiet)->effects &= ~(unsigned)MC_EFFECT_OCCLUDERS;

    const char *estimators[] = {"splitting:k=16,technique=light", "importance:technique=light",
                                "mis", NULL};
    for (int e = 0; estimators[e]; e++) {
        double t_full = INFINITY, t_quiet = INFINITY;
        mc_counters counters = {0};
        char *canonical = NULL;
        for (int pass = 0; pass < 10; pass++) {
            mc_render_options opt = {.scene = pass % 2 ? unshadowed : scene,
                                     .estimator = estimators[e], .spp = 128, .replicates = 2,
                                     .seed = 1, .threads = 1};
            mc_render_result r;
            if (mc_render_image(&opt, &r, &err)) {
                fprintf(stderr, "bench_shadow_rays: %s\n", err.msg);
                return 1;
            }
            if (pass % 2) {
                t_quiet = fmin(t_quiet, r.cpu_seconds);
            } else {
                t_full = fmin(t_full, r.cpu_seconds);
                counters = r.counters;
                free(canonical);
                canonical = strdup(r.estimator);
            }
            mc_render_result_free(&r);
        }
        double shadow = (double)counters.rays_shadow;
        double whole = shadow / t_full, marginal = shadow / (t_full - t_quiet);
        printf("%s: mcvar render -e %s: %.0f shadow rays (+ %llu camera, %llu brdf) in %.3f s, "
               "%.3f s of them the shadow rays'\n"
               "  whole loop %.3g shadow rays/s, ratio to raw %.2f; marginal %.3g shadow rays/s, "
               "ratio to raw %.2f (target >= 0.8)\n",
               scene, canonical, shadow, (unsigned long long)counters.rays_camera,
               (unsigned long long)counters.rays_brdf, t_full, t_full - t_quiet, whole,
               whole / raw, marginal, marginal / raw);
        free(canonical);
    }
    return 0;
}
