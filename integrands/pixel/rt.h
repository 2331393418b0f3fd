/* rt.h: ray queries for the pixel integrand, on Embree 3.
 *
 * One Embree device per process, with its error callback registered right
 * after rtcNewDevice; per scene two Embree scenes: `all` (every shape, for
 * camera rays and shadow rays) and `emitters` (the emissive shapes alone, for
 * directionally sampled rays: which light a direction reaches, ignoring what
 * may block it, so that f = c * V factors into the light's contribution c and
 * the shadow ray V for every technique, docs/DESIGN.md "The integrand model").
 *
 * Geometry: meshes are Embree triangles (float vertices; hit points are
 * recomputed in double from the barycentrics on the double vertices). Spheres
 * and disks are Embree user geometry intersected in double, so that the
 * surfaces rays hit are exactly the analytic surfaces the light sampler samples
 * (a tessellated emitter beside an analytic sampler would bias MIS).
 *
 * Motion blur (only when the scene has the effect, mc_rt_build): a moving
 * mesh is an Embree triangle geometry of two time steps
 * (its start and end poses, linearly interpolated by Embree at the ray's
 * time); a moving sphere or disk interpolates its centre (and normal) in the
 * callbacks, its bounds the union of both poses. Times here are shutter
 * fractions s in [0, 1] of the scene's TransformTimes. Emitters never move
 * (the parser rejects area lights on moving shapes), so the emitters scene is
 * static.
 *
 * Robustness: ray origins leave surfaces by Waechter and Binder's offset (Ray
 * Tracing Gems, chapter 6, "A fast and robust method for avoiding
 * self-intersection"): a few float ulps along the normal, scaled with the
 * magnitude of the coordinates, and a fixed epsilon near the origin. Shadow
 * rays are segments between two offset points, so they stop short of the light.
 *
 * Release order as in the Embree tutorials: attach then release each geometry,
 * commit, release the scenes before the device (mc_rt_device_release).
 *
 * Recording (for the replay benchmark): a process-wide recorder, none
 * normally (then the cost is one predictable branch per ray), sees every ray
 * exactly as it goes to Embree, before it is traced, on the thread that
 * traces it. */
#ifndef MC_PIXEL_RT_H
#define MC_PIXEL_RT_H

#include <stdbool.h>

#include <embree3/rtcore.h>

#include "core/error.h"
#include "core/vec.h"
#include "integrands/pixel/scene.h"

/* A sphere or a disk as the user-geometry callbacks see it (both poses). */
typedef struct mc_rt_analytic {
    mc_shape_kind kind;
    mc_vec3 center, normal;    /* at s = 0 */
    mc_vec3 center1, normal1;  /* at s = 1 (== the first when static) */
    bool moving;
    double radius;
} mc_rt_analytic;

typedef struct mc_rt {
    const mc_scene *scene;
    RTCScene all;           /* every shape */
    RTCScene emitters;      /* the shapes with an area light */
    int *all_shape;         /* geomID in `all` -> shape index */
    int *emitter_shape;     /* geomID in `emitters` -> shape index */
    mc_rt_analytic *analytic; /* per shape; used for spheres and disks */
} mc_rt;

typedef struct mc_rt_hit {
    double t;
    int shape;   /* index into scene->shapes */
    int prim;    /* triangle index in a mesh; 0 for a sphere or disk */
    mc_vec3 p;   /* the point on the exact (double) surface */
    mc_vec3 n;   /* the surface's oriented unit normal (mc_rt_shape_normal) */
    mc_vec3 ns;  /* shading normal: the interpolated vertex normal, or n */
    double b1, b2; /* a mesh's barycentrics: p = (1 - b1 - b2) p0 + b1 p1 + b2 p2 (0 otherwise) */
} mc_rt_hit;

/* The process's device, created on first use (thread-safe); NULL with a
 * message when Embree cannot start. */
RTCDevice mc_rt_device(mc_error *err);
/* Release the device; every scene must be freed before. */
void mc_rt_device_release(void);

/* Build both Embree scenes of scene (which must outlive rt). With motion,
 * moving meshes get two time steps (Embree's motion-blur BVH) and moving
 * spheres and disks interpolate by the ray's time; without, every moving
 * shape is built static in its pose at shutter fraction s_static, the time
 * every ray then carries. */
mc_status mc_rt_build(mc_rt *rt, const mc_scene *scene, bool motion, double s_static,
                      mc_error *err);
void mc_rt_free(mc_rt *rt);

/* The oriented unit normal of a shape at a point on it, at shutter fraction s
 * (pbrt-v4's conventions): a triangle's n = normalize((p0 - p2) x (p1 - p2)),
 * turned toward the interpolated vertex normal when the mesh has them; a
 * sphere's outward normal; a disk's normal; each flipped by
 * ReverseOrientation (the parser folds a handedness-swapping transform into
 * that flag). */
mc_vec3 mc_rt_shape_normal(const mc_scene *scene, int shape, int prim, mc_vec3 p, double s);

/* First hit along org + t dir, t in (0, tfar), in `all` or in `emitters`, at
 * shutter fraction s (mc_rt_intersect: at s = 0, the start of the shutter). */
bool mc_rt_intersect_at(const mc_rt *rt, bool emitters_only, const float org[3], mc_vec3 dir,
                        double tfar, double s, mc_rt_hit *hit);
bool mc_rt_intersect(const mc_rt *rt, bool emitters_only, const float org[3], mc_vec3 dir,
                     double tfar, mc_rt_hit *hit);

/* The first hits in `all` of n camera rays (org + t dir, t > 0, at shutter
 * fraction time), traced together (rtcIntersect1M, see rt.c for why):
 * found[i] and hits[i] as mc_rt_intersect_at gives them for ray i. */
typedef struct mc_rt_camera_ray {
    float org[3];
    mc_vec3 dir;
    double time;
} mc_rt_camera_ray;
void mc_rt_intersect_many(const mc_rt *rt, size_t n, const mc_rt_camera_ray *rays,
                          mc_rt_hit *hits, bool *found);

/* Is anything between org and target (both already offset off their
 * surfaces) at shutter fraction s (mc_rt_occluded: at s = 0)? */
bool mc_rt_occluded_at(const mc_rt *rt, const float org[3], const float target[3], double s);
bool mc_rt_occluded(const mc_rt *rt, const float org[3], const float target[3]);

/* Is anything on each segment org -> target of the n segments (both ends
 * already offset off their surfaces) at shutter fraction time? blocked[i]
 * gets the answer of mc_rt_occluded_at for segment i; traced together
 * (rtcOccluded1M, see rt.c for why that call). */
typedef struct mc_rt_segment {
    float org[3], target[3];
    double time;
} mc_rt_segment;
void mc_rt_occluded_many(const mc_rt *rt, size_t n, const mc_rt_segment *segments, bool *blocked);

/* A ray as Embree gets it: origin, direction, extent (0, tfar), time (the
 * shutter fraction), and its kind: intersections in `all` are camera rays,
 * in `emitters` directionally sampled (brdf) rays, occlusion queries shadow
 * rays (the pixel integrand's only uses of each). */
typedef enum mc_rt_ray_kind { MC_RT_RAY_CAMERA, MC_RT_RAY_SHADOW, MC_RT_RAY_BRDF } mc_rt_ray_kind;
typedef struct mc_rt_ray {
    float org[3], dir[3];
    float tfar, time;
    mc_rt_ray_kind kind;
} mc_rt_ray;
typedef void (*mc_rt_recorder)(void *user, const mc_rt_ray *ray);
/* Pass every ray traced from now on to record(user, ray) (NULL: none); called
 * concurrently from every thread that traces. Set it only while no ray is
 * being traced. */
void mc_rt_set_recorder(mc_rt_recorder record, void *user);

/* p moved off its surface along the unit normal n (to n's side), in float. */
void mc_rt_offset(mc_vec3 p, mc_vec3 n, float out[3]);
/* Both sides at once: out as mc_rt_offset(p, n, out) gives it and back as
 * mc_rt_offset(p, -n, back), bit for bit, the float conversions shared. */
void mc_rt_offset_both(mc_vec3 p, mc_vec3 n, float out[3], float back[3]);

#endif
