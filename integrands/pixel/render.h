/* render.h: the camera and first-hit stage (camera.c) shared by the pixel
 * integrand (pixel.c) and the scene cache (pixel_scene.c: analytic references,
 * info).
 * Internal to integrands/pixel/.
 *
 * Camera: pbrt-v4's perspective camera. The screen window is [-a, a] x [-1, 1]
 * for an image a = xres / yres wide (or [-1, 1] x [-1/a, 1/a] when taller),
 * scaled by tan(fov / 2); raster x grows along camera +x and raster y along
 * camera -y. A thin lens (lens radius > 0) moves the origin to a point of the
 * lens disk (concentric map) and aims at the point of the focal plane the
 * pinhole ray reaches (pbrt-v4 PerspectiveCamera::GenerateRay). Under motion
 * blur the sample's time is lerp(u, shutteropen, shutterclose), its shutter
 * fraction s = (time - start) / (end - start) over TransformTimes (clamped to
 * [0, 1], as pbrt's AnimatedTransform clamps), and a moving camera's origin
 * and direction are the linear interpolation of its two poses' (exact for
 * translation; pbrt interpolates rotation by slerp, which this approximates,
 * as the parser's shapes do). Without a time dimension the time is
 * shutteropen.
 *
 * Pixel filter: the pixel's value is int f(o) L(c + o) do / int f(o) do over
 * the filter's support, for the film offset o from the pixel centre c. A box
 * filter samples o uniformly (weight 1); gaussian and mitchell (separable, as
 * pbrt-v4's) sample each axis from a table of |f| and weigh the sample by
 * f(o) / (p(o) int f), unbiased also where Mitchell's f is negative. */
#ifndef MC_PIXEL_RENDER_H
#define MC_PIXEL_RENDER_H

#include "integrands/pixel/pixel.h"

/* The outer context: the first hit seen through the camera sample.
 *
 * Shading normals as in pbrt-v4 (its BSDF, BxDFs and SpawnRayTo): the BRDF
 * lives in the frame of the shading normal ns, two-sided about it (ns is
 * turned to wo's side, pbrt-v4's BxDFs mirror wo.z < 0), so the inner domain
 * is the hemisphere of ns on wo's side and the cosine is wi . ns; the
 * geometric normal ng only moves ray origins off the surface, to the side of
 * ng the ray leaves by: `origin` for directions with wi . ng > 0, `origin_back`
 * for the others (light that reaches ns's hemisphere from behind the surface,
 * pbrt-v4's light leak). Without vertex normals ns = ng (scenes/README.md,
 * "Shading normals"). */
typedef struct mc_pixel_ctx {
    mc_vec3 p;        /* the shading point */
    mc_vec3 ng;       /* geometric normal on the camera's side */
    mc_vec3 ns;       /* shading normal on wo's side: the BRDF's hemisphere */
    mc_vec3 wo;       /* toward the camera (set also when the camera ray escapes) */
    mc_vec3 st, sb;   /* frame about ns (uniform and cosine hemispheres) */
    float origin[3];  /* p moved off the surface to ng's side */
    float origin_back[3]; /* p moved off the surface to -ng's side */
    int shape, prim;
    int material;     /* index into the scene's materials; -1: the ray escaped */
    int emitter;      /* the emitter the hit surface is, or -1 */
    double weight;    /* the filter weight of the camera sample */
    double time;      /* the shutter fraction s of the camera sample */
    mc_material mat;  /* the material with its textures evaluated at the hit (texture.h) */
} mc_pixel_ctx;

/* The origin of a ray from the hit toward wi (to the side of ng it leaves by). */
static inline const float *mc_pixel_origin(const mc_pixel_ctx *c, mc_vec3 wi)
{
    return mc_vec3_dot(wi, c->ng) >= 0 ? c->origin : c->origin_back;
}

/* The camera ray through film point (x + 0.5 + o) of pixel (x, y) under the
 * effect set `effects` (mc_pixel_effects_at): u holds the outer stage's
 * numbers in the layout's order (2 for the film offset under antialiasing,
 * then 2 for the lens under depth of field, then 1 for the time under motion
 * blur); NULL when there are none. *time gets the shutter fraction s. */
void mc_pixel_camera_ray(const mc_pixel_scene *ps, unsigned effects, int x, int y, const double *u,
                         mc_vec3 *org, mc_vec3 *dir, double *weight, double *time);

/* Trace the camera ray at shutter fraction time and fill ctx; false when it
 * escapes. */
bool mc_pixel_first_hit(const mc_pixel_scene *ps, mc_vec3 org, mc_vec3 dir, double weight,
                        double time, mc_pixel_ctx *ctx, mc_counters *counters);

/* The camera samples of count rows of outer numbers u (stride apart), row i
 * in pixel (x[i], y[i]) (the rows of several pixels may share a block), their
 * camera rays traced together (mc_rt_intersect_many):
 * context i at ctxs + i * MC_MAX_CTX gets the sample's weight, time and wo, and
 * where hit[i] the rest as mc_pixel_first_hit fills it. */
void mc_pixel_first_hits(const mc_pixel_scene *ps, unsigned effects, const int *x, const int *y,
                         const double *u, size_t stride, size_t count, void *ctxs, bool *hit,
                         mc_counters *counters);

/* The outer terms in RGB of count (<= MC_MAX_OUTER_BATCH) rows whose camera
 * rays hit (hit[i]; the others get 0), in the contexts ctxs + i * MC_MAX_CTX,
 * before the filter weight: Le of the hit surface toward the camera plus each
 * delta light's f Ip cos / r^2 V (f L cos V from a distant light), a shadow
 * ray only where the occluder rule asks for one (pixel_scene.c), the block's
 * shadow rays toward one light traced together (mc_rt_occluded_many). */
void mc_pixel_terms_rgb(const mc_pixel_scene *ps, const void *ctxs, const bool *hit,
                        size_t count, double (*rgb)[3], mc_counters *counters);
/* ... of one row that hit. */
static inline void mc_pixel_term_rgb(const mc_pixel_scene *ps, const mc_pixel_ctx *ctx,
                                     double rgb[3], mc_counters *counters)
{
    const bool hit = true;
    mc_pixel_terms_rgb(ps, ctx, &hit, 1, (double (*)[3])rgb, counters);
}

/* The filter integral and tables (camera.c). */
mc_status mc_pixel_filter_init(mc_pixel_scene *ps, mc_error *err);
void mc_pixel_filter_free(mc_pixel_scene *ps);

#endif
