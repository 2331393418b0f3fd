/* pixel.h: rendered direct-lighting pixels as integrands (docs/DESIGN.md,
 * "Pixels and scenes"; Hanrahan, "Monte Carlo Integration", 2003:
 * "Applications: Direct Lighting").
 *
 *   pixel:scene=NAME|PATH,x=X,y=Y[,channel=y|r|g|b][,spp=N]
 *
 * The value of pixel (X, Y) (Y = 0 the top row) of the scene's image in one
 * channel (luminance Y with Rec. 709 weights unless `channel` says otherwise):
 *
 *   I = E_camera[ w (Le(x, wo) + sum_point f Ip cos / r^2 V)
 *                 + w int_H f(wo, wi) Li(x, wi) cos theta dwi ]
 *
 * where the outer stage draws the camera sample (film position under the
 * pixel filter, lens position) and finds the first hit x, w is the filter
 * weight, and the inner integral is direct lighting from the area lights over
 * the hemisphere of the shading normal on the camera's side (the geometric
 * one without vertex normals; render.h), in solid angle (measure 2 pi). Point, spot and distant lights are delta lights: no technique
 * can sample them in solid angle, so the outer term adds each one exactly,
 * with its shadow ray (sum_point above: f I(-wi) cos / r^2 V, or f L cos V for
 * a distant light).
 *
 * Inner techniques (all densities in solid angle, so MIS combines any of them):
 *   0 uniform            uniform over the hemisphere, 2 numbers
 *   1 cosine             cosine-weighted about the shading normal, 2 numbers
 *   2 brdf               the material's sampling routine (brdf.h), 2 numbers
 *   3 light              an emitter by the light sampler (light_sampler.h; the
 *                        key light-sampler, default power), a point on it by
 *                        area, 3 numbers
 *   4 light-solid-angle  the same, but spheres by the cone they subtend
 *     environment        a constant infinite light: uniform over the sphere (its
 *                        own sampling); a map: its piecewise-constant
 *                        distribution (environment.h); below the hemisphere:
 *                        not made; 2 numbers
 *     environment-compensated  a map's MIS-compensated distribution
 *                        (max(0, v - mean), Karlik et al. 2019), for MIS: it
 *                        has no density where the sky is darker than average
 * (the light techniques exist when the scene has area lights;
 * light-solid-angle when one of them is a sphere; environment, after them,
 * with an infinite light; environment-compensated, last, with a map).
 * preferred: light, else environment; MIS default: [light, brdf], then
 * environment. A directional sample that meets no emitter reaches
 * the environment when there is one (emitter index -2).
 *
 * A point x of the inner domain is 8 numbers: the direction (3), the point y
 * on the emitter the direction reaches (3), the emitter index (-1 for none) and
 * cos theta_l at y. Directional techniques find y with a ray against the
 * emitters alone (counted in rays_brdf); light techniques know it. Then
 *   f = c * V,  c = w f_r(wo, wi) Le(y, -wi) cos theta  (0 for a sphere's
 *   hidden side), V = the shadow ray from x to y (rays_shadow),
 * which is the factorization roulette uses. When the scene has no occluders
 * (the effect set, below) V is 1 and no shadow ray is traced.
 *
 * Effects (docs/DESIGN.md, "Pixels and scenes"): derived from the scene
 * (mc_pixel_effects_at). The outer stage has, in this order, 2 numbers for
 * antialiasing (more than one sample per pixel over a filter of non-zero
 * radius), 2 for depth of field (a lens of non-zero radius), 1 for motion blur
 * (a moving camera or shape over an open shutter): with none, d_outer is 0, the
 * camera ray is traced once at creation and the outer stage is deterministic
 * (the pixel centre). The samples per pixel are the scene's Sampler
 * pixelsamples unless the spec's `spp` says otherwise (`mcvar render --spp`
 * passes it when it changes the rule). With no area or infinite light the inner
 * integral is 0 and every technique consumes 0 numbers.
 *
 * Shadow rays (the occluder rule, pixel_scene.c): a shadow ray from a
 * receiver shape toward a light (an emitting shape or a point light) is
 * traced only when something other than the two could block it.
 *
 * Reference: exact where the scene allows (d_outer 0, no occluders, a Lambert
 * surface, polygonal or fully visible spherical emitters: Lambert's formula,
 * lights.h); otherwise from a reference image registered for the scene
 * (mc_pixel_set_reference: the mcvar command registers `render --reference
 * FILE` and $MCVAR_REFERENCE_DIR/NAME.ref.exr as written by `mcvar reference`,
 * bench/cli/cli.h), with its standard error.
 *
 * Scenes are loaded once per process and shared (a cache by name); all
 * callbacks are reentrant. */
#ifndef MC_PIXEL_H
#define MC_PIXEL_H

#include <stdbool.h>
#include <stdio.h>

#include "core/error.h"
#include "core/warp.h"
#include "integrands/integrand.h"
#include "integrands/pixel/lights.h"
#include "integrands/pixel/rt.h"
#include "integrands/pixel/scene.h"

extern const mc_integrand_type mc_integrand_pixel;
/* The names of every inner technique above, in their order (NULL-terminated);
 * a scene has those its lights allow (mcvar info SCENE). */
extern const char *const mc_pixel_technique_names[];

/* The effect set of a scene. */
enum {
    MC_EFFECT_ANTIALIASING = 1 << 0,  /* a pixel filter of non-zero radius */
    MC_EFFECT_DEPTH_OF_FIELD = 1 << 1, /* a thin lens of non-zero radius */
    MC_EFFECT_MOTION_BLUR = 1 << 2,   /* a moving camera or shape over an open shutter */
    MC_EFFECT_AREA_LIGHTS = 1 << 3,
    MC_EFFECT_DELTA_LIGHTS = 1 << 4,  /* point, spot and distant lights */
    MC_EFFECT_GLOSSY = 1 << 5,        /* a Phong material with a specular lobe */
    MC_EFFECT_OCCLUDERS = 1 << 6,     /* something may block a shadow ray */
    MC_EFFECT_ENVIRONMENT = 1 << 7,   /* an infinite light */
    MC_N_EFFECTS = 8,
};
/* The name of effect bit i ("antialiasing", ...). */
const char *mc_effect_name(int i);

/* Dimensions of x in the inner domain. */
enum { MC_PIXEL_DIM_X = 11 };

/* A scene prepared for rendering: parsed, its Embree scenes built, its
 * emitters collected. Shared by every pixel of the scene; never freed before
 * the process ends (mc_pixel_cache_clear, run at exit). */
typedef struct mc_pixel_scene {
    char *key;               /* the name or path it was asked for */
    mc_scene scene;
    mc_rt rt;
    mc_lights lights;
    unsigned effects;        /* at the scene's own pixelsamples */
    int d_outer;
    bool motion_bvh;         /* Embree geometry with two time steps was built */
    size_t n_moving;         /* moving shapes */
    /* The occluder rule per (receiver shape, light): free[shape * n_sources +
     * source] is true when no shadow ray between them can be blocked; sources
     * are the shapes' indices for area lights, then n_shapes + i for point
     * light i, then n_shapes + n_point_lights for the environment. NULL when
     * no pair is free. */
    bool *free_pair;
    size_t n_sources;
    double far;              /* a shadow ray toward a distant light ends this far away */
    /* camera: raster (px, py) -> camera direction (sx tan, sy tan, 1) */
    double screen[4];        /* x min, x max, y min, y max of the screen window */
    double tan_half_fov;
    double screen_span[2];   /* screen[1] - screen[0], screen[3] - screen[2] */
    mc_vec3 pinhole[2];      /* the camera-space origin in world space at s = 0 and s = 1 */
    double shutter_static;   /* the shutter fraction of every ray without a time dimension */
    /* filter sampling along each axis (gaussian and mitchell: tabulated |f|,
     * sampled in O(1) by an alias table) */
    mc_alias_table filter_table[2];
    double filter_integral[2];
    double filter_cut[2];    /* gaussian: exp(-r^2 / (2 sigma^2)), subtracted at every x */
    /* an optional reference image: per channel R, G, B, mean and stderr */
    float *reference[3], *reference_stderr[3];
    struct mc_pixel_scene *next;
} mc_pixel_scene;

/* The prepared scene for a built-in name or a .pbrt path (loaded on first use). */
mc_status mc_pixel_scene_get(const char *name_or_path, const mc_pixel_scene **out, mc_error *err);
/* Register a scene under name (for tests and generated scenes): it takes
 * *scene over (and frees it on failure). MC_EUSAGE when name is taken. */
mc_status mc_pixel_scene_add(const char *name, mc_scene *scene, mc_error *err);
/* Register a reference image (channels R, G, B and stderr.R, stderr.G,
 * stderr.B, as `mcvar reference` writes) for the pixels created after; call it
 * before other threads create pixel integrands of that scene. */
mc_status mc_pixel_set_reference(const char *name_or_path, const char *exr_path, mc_error *err);
/* Free every prepared scene and the Embree device (registered with atexit). */
void mc_pixel_cache_clear(void);

/* The short name of a scene for file names: a built-in name, or a path's
 * base name without its extension. Caller frees. */
char *mc_pixel_scene_short_name(const char *name_or_path);

/* The exact value of pixel (x, y) in RGB under the effect set `effects`
 * where Lambert's formula applies (see above); false when it does not. */
bool mc_pixel_analytic(const mc_pixel_scene *ps, unsigned effects, int x, int y, double rgb[3]);

/* The effect set of the scene rendered at spp samples per pixel (spp 0: the
 * scene's pixelsamples): antialiasing only when spp > 1. */
unsigned mc_pixel_effects_at(const mc_pixel_scene *ps, long spp);
/* Outer dimensions of an effect set: pixel 2, lens 2, time 1. */
int mc_pixel_outer_dims(unsigned effects);
/* May a shadow ray from a point of shape `receiver` toward source (an
 * emitting shape's index, or n_shapes + i for point light i) be blocked? */
static inline bool mc_pixel_shadow_needed(const struct mc_pixel_scene *ps, int receiver,
                                          size_t source)
{
    return !ps->free_pair || !ps->free_pair[(size_t)receiver * ps->n_sources + source];
}

/* The sample-dimension layout under `effects` into buf: the outer blocks in
 * their fixed order, pixel[2] lens[2] time[1] (those present), then the inner
 * blocks of one sample of each MIS-default technique, light[3] brdf[2] (with
 * area lights), then environment[2] (with an infinite light, after brdf[2]
 * when there is no area light); none without either, the inner integral
 * being 0; or "none". Returns
 * dims, the sum of the blocks. */
int mc_pixel_layout(const mc_pixel_scene *ps, unsigned effects, char *buf, size_t size);

/* `mcvar info` at spp samples per pixel (0: the scene's): effects, layout,
 * dims, then geometry counts and whether a motion-blur BVH is built. */
void mc_pixel_print_info(const mc_pixel_scene *ps, long spp, FILE *out);

#endif
