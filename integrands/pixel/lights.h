/* lights.h: the emitters of a scene, sampled for direct lighting (Hanrahan,
 * "Monte Carlo Integration", 2003: "Applications: Direct Lighting", "Sampling
 * light sources").
 *
 *   L(x, wo) = int_H f Li cos theta dw
 *            = sum_l int_{A_l} f Le cos theta cos theta_l / |x - x_l|^2 V dA.
 *
 * Every primitive of a diffuse area light is one emitter, as pbrt-v4 makes one
 * light per triangle: a triangle of a mesh (so a quad is two triangles, sampled
 * uniformly by area over the quad), a disk, or a sphere. An emitter is chosen
 * by the light sampler (light_sampler.h): by default with probability
 * proportional to its power, Phi = L_w * area * pi (twice that when
 * two-sided), by Walker's alias table; then a point on it uniformly by area, or, for a sphere, a direction uniformly
 * in the cone it subtends. Area densities become solid-angle densities by
 * r^2 / |cos theta_l|.
 *
 * Delta lights (point, spot, distant) are not emitters here: a delta light
 * cannot be importance-sampled in solid angle, so the pixel integrand adds them
 * deterministically in its outer term, each with its shadow ray
 * (integrands/pixel/camera.c).
 *
 * The analytic irradiance from a uniform polygonal luminaire (Lambert 1760;
 * e.g. Arvo 1995, "Applications of irradiance tensors"):
 *   E(x, n) = (L / 2) sum_i beta_i (n . gamma_i),
 * beta_i the angle edge i subtends at x and gamma_i the unit normal of the plane
 * through x and edge i; valid for the part of the polygon above the tangent
 * plane, so the polygon is first clipped against it. A sphere wholly above the
 * tangent plane gives E = pi L (r / d)^2 cos theta. */
#ifndef MC_PIXEL_LIGHTS_H
#define MC_PIXEL_LIGHTS_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"
#include "core/vec.h"
#include "core/warp.h"
#include "integrands/pixel/scene.h"

/* Channels a pixel integrand can integrate. */
typedef enum mc_channel { MC_CHANNEL_Y, MC_CHANNEL_R, MC_CHANNEL_G, MC_CHANNEL_B, MC_N_CHANNELS } mc_channel;

/* The weights that project RGB on a channel (Y: Rec. 709 luminance). */
extern const double mc_channel_weights[MC_N_CHANNELS][3];
extern const char *const mc_channel_names[MC_N_CHANNELS + 1]; /* "y", "r", "g", "b", NULL */

typedef struct mc_emitter {
    mc_shape_kind kind;
    int shape, prim;     /* the shape and its triangle (0 for a sphere or disk) */
    double L[3];
    bool twosided;
    double area;
    mc_vec3 v[3];        /* a triangle's vertices */
    mc_vec3 n;           /* a triangle's or disk's oriented normal */
    mc_vec3 center;      /* sphere or disk */
    double radius;
    bool reverse;        /* a sphere whose normal points inward */
} mc_emitter;

typedef struct mc_lights {
    mc_emitter *emitters;
    size_t n;
    int *shape_first;    /* per shape: index of its first emitter, or -1 */
    /* Emitters by power: the mean of the normalized R, G and B power
     * distributions, one choice for every channel (lights.c). */
    mc_alias_table choose;
    /* The same powers in a hierarchy, for the bvh light sampler
     * (light_sampler.h); NULL when no emitter has power. */
    struct mc_light_bvh *bvh;
    bool has_sphere;
} mc_lights;

/* Collect the emitters of scene; caller frees with mc_lights_free. */
mc_status mc_lights_init(mc_lights *lights, const mc_scene *scene, mc_error *err);
void mc_lights_free(mc_lights *lights);

/* The emitter index of primitive prim of shape, or -1 when it does not emit. */
static inline int mc_lights_emitter_of(const mc_lights *lights, int shape, int prim)
{
    int first = lights->shape_first[shape];
    return first < 0 ? -1 : first + prim;
}

/* The emitter's oriented unit normal at y (outward for a sphere). Inline: a
 * light sample makes one. */
static inline mc_vec3 mc_emitter_normal(const mc_emitter *e, mc_vec3 y)
{
    if (e->kind != MC_SHAPE_SPHERE)
        return e->n;
    mc_vec3 n = mc_vec3_normalize(mc_vec3_sub(y, e->center));
    return e->reverse ? mc_vec3_neg(n) : n;
}
/* The radiance leaving y toward unit direction w (0 from a one-sided back). */
double mc_emitter_radiance(const mc_emitter *e, mc_vec3 y, mc_vec3 w, const double weights[3]);
/* A point uniformly by area from u; the area density is 1 / e->area. */
mc_vec3 mc_emitter_sample_area(const mc_emitter *e, mc_vec2 u);
/* A direction from x toward a sphere emitter, uniform in its cone, with the
 * point y where it meets the sphere and the solid-angle density. */
mc_vec3 mc_emitter_sample_cone(const mc_emitter *e, mc_vec3 x, mc_vec2 u, mc_vec3 *y, double *pdf);
/* The cone density from x of a direction known to meet the sphere: uniform
 * over the cone, so it is taken at the axis rather than by testing w against
 * the cone's rim, where rounding would put a direction that meets the sphere
 * just outside (a density of 0 where f is not). */
double mc_emitter_cone_density(const mc_emitter *e, mc_vec3 x);

/* The delta light l seen from p: the unit direction *wi toward it, its
 * distance *dist (INFINITY for a distant light) and the rgb irradiance it
 * brings to a surface facing it, e: I(-wi) / dist^2 for a point or spot light
 * (a spot's I(w) = I smoothstep(cos_end, cos_start, dir . w), pbrt-v4's
 * SpotLight::I), L for a distant one. False when e is 0. */
bool mc_delta_light_incident(const mc_point_light *l, mc_vec3 p, mc_vec3 *wi, double *dist,
                             double e[3]);
/* pbrt-v4's SmoothStep(x, a, b): 0 below a, 1 above b, 3t^2 - 2t^3 between
 * (a step at a when a == b). */
double mc_smoothstep(double x, double a, double b);

/* Irradiance factor G = E / L at x with unit normal n from a polygon v[count]
 * (count <= 8), clipped against the plane of n first: Lambert's formula. The
 * polygon's winding does not matter. */
double mc_polygon_irradiance(mc_vec3 x, mc_vec3 n, const mc_vec3 *v, int count);
/* Irradiance factor of a sphere wholly above the tangent plane of (x, n);
 * NaN when the sphere crosses the plane (no closed form used here). */
double mc_sphere_irradiance(mc_vec3 x, mc_vec3 n, mc_vec3 center, double radius);

#endif
