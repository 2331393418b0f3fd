/* rt.c: Embree 3 scenes, analytic user geometry, and the robust ray offset (rt.h). */
#include "integrands/pixel/rt.h"

#include <assert.h>
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the device ---------------------------------------------------------- */

static pthread_once_t device_once = PTHREAD_ONCE_INIT;
static RTCDevice device;
static char device_message[256];

static void device_error(void *user, enum RTCError code, const char *message)
{
    fprintf(stderr, "mcvar: embree error %d: %s\n", (int)code, message ? message : "(no message)");
}

static void device_create(void)
{
    device = rtcNewDevice("verbose=0");
    if (!device) {
        snprintf(device_message, sizeof device_message, "embree: rtcNewDevice failed (error %d)",
                 (int)rtcGetDeviceError(NULL));
        return;
    }
    rtcSetDeviceErrorFunction(device, device_error, NULL);
}

RTCDevice mc_rt_device(mc_error *err)
{
    pthread_once(&device_once, device_create);
    if (!device)
        mc_error_set(err, MC_EIO, "%s", device_message);
    return device;
}

void mc_rt_device_release(void)
{
    if (device)
        rtcReleaseDevice(device);
    device = NULL;
}

/* ---- geometry helpers ---------------------------------------------------- */

static inline mc_vec3 lerp3(mc_vec3 a, mc_vec3 b, double t)
{
    return mc_vec3_add(mc_vec3_scale(a, 1.0 - t), mc_vec3_scale(b, t));
}

/* Vertex i of a mesh at shutter fraction t. */
static inline mc_vec3 vertex(const mc_shape *s, uint32_t i, double t)
{
    mc_vec3 a = mc_vec3_make(s->p0[3 * i], s->p0[3 * i + 1], s->p0[3 * i + 2]);
    if (!s->moving || !s->p1 || t == 0.0)
        return a;
    return lerp3(a, mc_vec3_make(s->p1[3 * i], s->p1[3 * i + 1], s->p1[3 * i + 2]), t);
}

/* Vertex normal i of a mesh at shutter fraction t (not normalized). */
static inline mc_vec3 vertex_normal(const mc_shape *s, uint32_t i, double t)
{
    mc_vec3 a = mc_vec3_make(s->n0[3 * i], s->n0[3 * i + 1], s->n0[3 * i + 2]);
    if (!s->moving || !s->n1 || t == 0.0)
        return a;
    return lerp3(a, mc_vec3_make(s->n1[3 * i], s->n1[3 * i + 1], s->n1[3 * i + 2]), t);
}

mc_vec3 mc_rt_shape_normal(const mc_scene *scene, int shape, int prim, mc_vec3 p, double t)
{
    const mc_shape *s = &scene->shapes[shape];
    mc_vec3 n;
    bool moving = s->moving && t != 0.0;
    switch (s->kind) {
    case MC_SHAPE_MESH: {
        const uint32_t *v = s->indices + 3 * (size_t)prim;
        mc_vec3 p0 = vertex(s, v[0], t), p1 = vertex(s, v[1], t), p2 = vertex(s, v[2], t);
        n = mc_vec3_normalize(mc_vec3_cross(mc_vec3_sub(p0, p2), mc_vec3_sub(p1, p2)));
        if (s->n0) {
            /* pbrt-v4: the geometric normal follows the shading normal's side. */
            mc_vec3 ns = mc_vec3_make(0, 0, 0);
            for (int k = 0; k < 3; k++)
                ns = mc_vec3_add(ns, vertex_normal(s, v[k], t));
            if (mc_vec3_dot(n, ns) < 0)
                n = mc_vec3_neg(n);
            return n;
        }
        break;
    }
    case MC_SHAPE_SPHERE:
        n = mc_vec3_normalize(mc_vec3_sub(p, moving ? lerp3(s->center0, s->center1, t) : s->center0));
        break;
    case MC_SHAPE_DISK:
    default:
        n = mc_vec3_normalize(moving ? lerp3(s->normal0, s->normal1, t) : s->normal0);
        break;
    }
    return s->reverse_orientation ? mc_vec3_neg(n) : n;
}

/* The point, oriented normal and shading normal of a hit on triangle prim at
 * Embree's barycentrics (u, v) and shutter fraction t, each vertex and vertex
 * normal fetched once: the point on the double triangle; n as
 * mc_rt_shape_normal gives it; ns the interpolated vertex normal turned to n's
 * side (n without vertex normals). */
static void mesh_hit(const mc_shape *s, int prim, double u, double v, double t, mc_rt_hit *hit)
{
    const uint32_t *idx = s->indices + 3 * (size_t)prim;
    mc_vec3 p0 = vertex(s, idx[0], t), p1 = vertex(s, idx[1], t), p2 = vertex(s, idx[2], t);
    double w[3] = {1.0 - u - v, u, v};
    hit->p = mc_vec3_add(mc_vec3_add(mc_vec3_scale(p0, w[0]), mc_vec3_scale(p1, u)),
                         mc_vec3_scale(p2, v));
    mc_vec3 n = mc_vec3_normalize(mc_vec3_cross(mc_vec3_sub(p0, p2), mc_vec3_sub(p1, p2)));
    hit->b1 = u;
    hit->b2 = v;
    if (!s->n0) {
        hit->n = hit->ns = s->reverse_orientation ? mc_vec3_neg(n) : n;
        return;
    }
    mc_vec3 vn[3], sum = mc_vec3_make(0, 0, 0), ns = mc_vec3_make(0, 0, 0);
    for (int k = 0; k < 3; k++) {
        vn[k] = vertex_normal(s, idx[k], t);
        sum = mc_vec3_add(sum, vn[k]);
    }
    if (mc_vec3_dot(n, sum) < 0) /* pbrt-v4: n follows the shading normal's side */
        n = mc_vec3_neg(n);
    hit->n = n;
    for (int k = 0; k < 3; k++)
        ns = mc_vec3_add(ns, mc_vec3_scale(vn[k], w[k]));
    /* mc_vec3_normalize with its length kept: the normalized ns has length 0
     * exactly when ns's is 0. */
    double len = mc_vec3_length(ns);
    if (len == 0) {
        hit->ns = n;
        return;
    }
    if (len > 0)
        ns = mc_vec3_scale(ns, 1.0 / len);
    hit->ns = mc_vec3_dot(ns, n) < 0 ? mc_vec3_neg(ns) : ns;
}

/* ---- analytic user geometry, intersected in double ----------------------- */

/* The centre and unit normal of a sphere or disk at shutter fraction s. */
static inline void analytic_pose(const mc_rt_analytic *a, double s, mc_vec3 *center,
                                 mc_vec3 *normal)
{
    if (!a->moving || s == 0.0) {
        *center = a->center;
        *normal = a->normal;
        return;
    }
    *center = lerp3(a->center, a->center1, s);
    *normal = mc_vec3_normalize(lerp3(a->normal, a->normal1, s));
}

/* Nearest t in (tnear, tfar) where o + t d meets the sphere or disk at
 * shutter fraction s. The sphere uses the discriminant of Ray Tracing Gems
 * ch. 7 (Haines et al., "Precision improvements for ray/sphere
 * intersection"): r^2 - |f - (f.d/d.d) d|^2 keeps its precision when the
 * sphere is small beside its distance. Inlined into both callbacks: every
 * ray of a scene with one sphere reaches them (a lone primitive is its BVH's
 * root leaf, which Embree enters without a box test), most to be turned away
 * by the clear-miss test, where a call's copies of o and d cost as much. */
__attribute__((always_inline)) static inline bool analytic_hit(const mc_rt_analytic *a, mc_vec3 o,
                                                              mc_vec3 d, double tnear, double tfar,
                                                              double s, double *t_out)
{
    mc_vec3 center, normal;
    analytic_pose(a, s, &center, &normal);
    if (a->kind == MC_SHAPE_SPHERE) {
        mc_vec3 f = mc_vec3_sub(o, center);
        double dd = mc_vec3_dot(d, d);
        double b = -mc_vec3_dot(f, d);
        double ff = mc_vec3_dot(f, f), rr = a->radius * a->radius;
        /* A clear miss without the division: dd |f|^2 - b^2 = dd |l|^2 to a
         * few ulps of dd |f|^2, and |l|^2 below to a few ulps of |f|^2, so a
         * squared distance past r^2 by 1e-9 |f|^2 has disc < 0 below too. */
        if (ff * dd - b * b > (rr + 1e-9 * ff) * dd)
            return false;
        mc_vec3 l = mc_vec3_add(f, mc_vec3_scale(d, b / dd));
        double disc = dd * (rr - mc_vec3_dot(l, l));
        if (disc < 0)
            return false;
        double q = b + copysign(sqrt(disc), b);
        double c = ff - rr;
        double t0 = q != 0 ? c / q : 0.0, t1 = q / dd;
        if (t0 > t1) {
            double tmp = t0;
            t0 = t1;
            t1 = tmp;
        }
        if (t0 > tnear && t0 < tfar) {
            *t_out = t0;
            return true;
        }
        if (t1 > tnear && t1 < tfar) {
            *t_out = t1;
            return true;
        }
        return false;
    }
    double denom = mc_vec3_dot(d, normal);
    if (denom == 0)
        return false;
    double t = mc_vec3_dot(mc_vec3_sub(center, o), normal) / denom;
    if (!(t > tnear && t < tfar))
        return false;
    mc_vec3 q = mc_vec3_sub(mc_vec3_add(o, mc_vec3_scale(d, t)), center);
    if (mc_vec3_dot(q, q) > a->radius * a->radius)
        return false;
    *t_out = t;
    return true;
}

static void analytic_bounds(const struct RTCBoundsFunctionArguments *args)
{
    const mc_rt_analytic *a = args->geometryUserPtr;
    /* A moving shape has two time steps: the box at each pose, which Embree
     * interpolates; the shape's box (centre +- radius) moves linearly with its
     * centre, so the interpolated box holds it at every time. */
    mc_vec3 c = a->moving && args->timeStep == 1 ? a->center1 : a->center;
    double cc[3] = {c.x, c.y, c.z};
    float lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        /* Round outward so the float box contains the double surface. */
        lo[k] = nextafterf((float)(cc[k] - a->radius), -INFINITY);
        hi[k] = nextafterf((float)(cc[k] + a->radius), INFINITY);
    }
    struct RTCBounds *b = args->bounds_o;
    b->lower_x = lo[0], b->lower_y = lo[1], b->lower_z = lo[2];
    b->upper_x = hi[0], b->upper_y = hi[1], b->upper_z = hi[2];
}

/* Field f of lane i of a ray packet of width N (Embree's RTCRayN layout:
 * org_x org_y org_z tnear dir_x dir_y dir_z time tfar, N floats each). */
enum { RAYN_ORG = 0, RAYN_TNEAR = 3, RAYN_DIR = 4, RAYN_TIME = 7, RAYN_TFAR = 8 };
static float *rayn(struct RTCRayN *ray, unsigned n, int field, unsigned i)
{
    return (float *)ray + (size_t)field * n + i;
}

/* Per ray id (0 for a single ray, the index in its block for a stream), the
 * double t of the latest hit a callback accepted on this thread, and its
 * geometry: a ray's final hit is the last one accepted, so when Embree
 * reports that geometry, the query takes the double t from here rather than
 * intersecting the shape a second time. Rays of other ids (the replay
 * benchmark's) are not kept. */
enum { MAX_BATCH = 64 };
static _Thread_local double accepted_t[MAX_BATCH];
static _Thread_local unsigned accepted_geometry[MAX_BATCH];
enum { RAYN_ID = 10 };

/* Lane i of the packet accepts its hit at the double t: Embree's tfar and
 * hit, and this thread's record of the double t. Apart from the loop, which
 * most rays leave at the clear-miss test. */
__attribute__((noinline)) static void accept_hit(const struct RTCIntersectFunctionNArguments *args,
                                                 unsigned i, mc_vec3 o, mc_vec3 d, double time,
                                                 double t)
{
    const mc_rt_analytic *a = args->geometryUserPtr;
    unsigned n = args->N;
    struct RTCRayN *ray = (struct RTCRayN *)args->rayhit;
    float *hit = (float *)args->rayhit + 12 * (size_t)n; /* RTCHitN after the 12 ray fields */
    *rayn(ray, n, RAYN_TFAR, i) = (float)t;
    unsigned id;
    memcpy(&id, rayn(ray, n, RAYN_ID, i), sizeof id);
    if (id < MAX_BATCH) {
        accepted_t[id] = t;
        accepted_geometry[id] = args->geomID;
    }
    mc_vec3 center, normal;
    analytic_pose(a, time, &center, &normal);
    mc_vec3 p = mc_vec3_add(o, mc_vec3_scale(d, t));
    mc_vec3 ng = a->kind == MC_SHAPE_SPHERE ? mc_vec3_sub(p, center) : normal;
    /* RTCHitN: Ng_x Ng_y Ng_z u v primID geomID instID[0], n each. */
    hit[0 * n + i] = (float)ng.x;
    hit[1 * n + i] = (float)ng.y;
    hit[2 * n + i] = (float)ng.z;
    hit[3 * n + i] = 0.0f;
    hit[4 * n + i] = 0.0f;
    unsigned ids[3] = {args->primID, args->geomID, args->context->instID[0]};
    memcpy(&hit[5 * n + i], &ids[0], sizeof ids[0]);
    memcpy(&hit[6 * n + i], &ids[1], sizeof ids[1]);
    memcpy(&hit[7 * n + i], &ids[2], sizeof ids[2]);
}

static void analytic_intersect(const struct RTCIntersectFunctionNArguments *args)
{
    /* N is 1 under rtcIntersect1 and the packet width under rtcIntersect1M
     * (the camera rays of mc_rt_intersect_many); each valid lane is one ray,
     * intersected in double exactly as a single ray is. */
    const mc_rt_analytic *a = args->geometryUserPtr;
    unsigned n = args->N;
    struct RTCRayN *ray = (struct RTCRayN *)args->rayhit;
    for (unsigned i = 0; i < n; i++) {
        if (!args->valid[i])
            continue;
        mc_vec3 o = mc_vec3_make(*rayn(ray, n, RAYN_ORG, i), *rayn(ray, n, RAYN_ORG + 1, i),
                                 *rayn(ray, n, RAYN_ORG + 2, i));
        mc_vec3 d = mc_vec3_make(*rayn(ray, n, RAYN_DIR, i), *rayn(ray, n, RAYN_DIR + 1, i),
                                 *rayn(ray, n, RAYN_DIR + 2, i));
        double time = *rayn(ray, n, RAYN_TIME, i), t;
        if (analytic_hit(a, o, d, *rayn(ray, n, RAYN_TNEAR, i), *rayn(ray, n, RAYN_TFAR, i), time,
                         &t))
            accept_hit(args, i, o, d, time, t);
    }
}

static void analytic_occluded(const struct RTCOccludedFunctionNArguments *args)
{
    /* N is 1 under rtcOccluded1 and the packet width under rtcOccluded1M,
     * which traces its rays in packets; each valid lane is one ray, tested in
     * double exactly as a single ray is. */
    const mc_rt_analytic *a = args->geometryUserPtr;
    unsigned n = args->N;
    struct RTCRayN *ray = args->ray;
    for (unsigned i = 0; i < n; i++) {
        if (!args->valid[i])
            continue;
        mc_vec3 o = mc_vec3_make(*rayn(ray, n, RAYN_ORG, i), *rayn(ray, n, RAYN_ORG + 1, i),
                                 *rayn(ray, n, RAYN_ORG + 2, i));
        mc_vec3 d = mc_vec3_make(*rayn(ray, n, RAYN_DIR, i), *rayn(ray, n, RAYN_DIR + 1, i),
                                 *rayn(ray, n, RAYN_DIR + 2, i));
        double t;
        float *tfar = rayn(ray, n, RAYN_TFAR, i);
        if (analytic_hit(a, o, d, *rayn(ray, n, RAYN_TNEAR, i), *tfar, *rayn(ray, n, RAYN_TIME, i),
                         &t))
            *tfar = -INFINITY;
    }
}

/* ---- building ------------------------------------------------------------ */

static RTCGeometry new_geometry(RTCDevice dev, const mc_shape *s, mc_rt_analytic *a, bool motion,
                                double s_static)
{
    RTCGeometry g;
    if (s->kind == MC_SHAPE_MESH) {
        g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (!g)
            return NULL;
        bool moving = s->moving && s->p1;
        if (moving && motion)
            rtcSetGeometryTimeStepCount(g, 2); /* the poses at s = 0 and s = 1 */
        for (unsigned step = 0; step < (moving && motion ? 2u : 1u); step++) {
            float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, step, RTC_FORMAT_FLOAT3,
                                               3 * sizeof(float), s->n_vertices);
            if (!v) {
                rtcReleaseGeometry(g);
                return NULL;
            }
            if (moving && !motion) { /* the one pose the rays see */
                for (uint32_t i = 0; i < s->n_vertices; i++) {
                    mc_vec3 p = vertex(s, i, s_static);
                    v[3 * i] = (float)p.x, v[3 * i + 1] = (float)p.y, v[3 * i + 2] = (float)p.z;
                }
                continue;
            }
            const double *p = step ? s->p1 : s->p0;
            for (size_t i = 0; i < 3 * s->n_vertices; i++)
                v[i] = (float)p[i];
        }
        unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                3 * sizeof(unsigned), s->n_triangles);
        if (!idx) {
            rtcReleaseGeometry(g);
            return NULL;
        }
        for (size_t i = 0; i < 3 * s->n_triangles; i++)
            idx[i] = s->indices[i];
    } else {
        g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_USER);
        if (!g)
            return NULL;
        a->kind = s->kind;
        a->center = s->center0;
        a->normal = mc_vec3_normalize(s->normal0);
        a->moving = s->moving;
        a->center1 = s->moving ? s->center1 : s->center0;
        a->normal1 = s->moving ? mc_vec3_normalize(s->normal1) : a->normal;
        a->radius = s->radius;
        if (s->moving && !motion) { /* static in the pose at s_static */
            analytic_pose(a, s_static, &a->center, &a->normal);
            a->center1 = a->center;
            a->normal1 = a->normal;
            a->moving = false;
        }
        if (a->moving)
            rtcSetGeometryTimeStepCount(g, 2);
        rtcSetGeometryUserPrimitiveCount(g, 1);
        rtcSetGeometryUserData(g, a);
        rtcSetGeometryBoundsFunction(g, analytic_bounds, NULL);
        rtcSetGeometryIntersectFunction(g, analytic_intersect);
        rtcSetGeometryOccludedFunction(g, analytic_occluded);
    }
    rtcCommitGeometry(g);
    return g;
}

static mc_status check_device(RTCDevice dev, const char *what, mc_error *err)
{
    enum RTCError code = rtcGetDeviceError(dev);
    if (code != RTC_ERROR_NONE)
        return mc_error_set(err, MC_EIO, "embree: %s failed (error %d)", what, (int)code);
    return MC_OK;
}

mc_status mc_rt_build(mc_rt *rt, const mc_scene *scene, bool motion, double s_static,
                      mc_error *err)
{
    memset(rt, 0, sizeof *rt);
    rt->scene = scene;
    RTCDevice dev = mc_rt_device(err);
    if (!dev)
        return MC_EIO;
    size_t n = scene->n_shapes;
    rt->all_shape = calloc(n + 1, sizeof *rt->all_shape);
    rt->emitter_shape = calloc(n + 1, sizeof *rt->emitter_shape);
    rt->analytic = calloc(n + 1, sizeof *rt->analytic);
    rt->all = rtcNewScene(dev);
    rt->emitters = rtcNewScene(dev);
    if (!rt->all_shape || !rt->emitter_shape || !rt->analytic || !rt->all || !rt->emitters) {
        mc_rt_free(rt);
        return mc_error_set(err, MC_EIO, "out of memory building the Embree scene");
    }
    rtcSetSceneFlags(rt->all, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneFlags(rt->emitters, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(rt->all, RTC_BUILD_QUALITY_HIGH);
    for (size_t i = 0; i < n; i++) {
        const mc_shape *s = &scene->shapes[i];
        if (s->kind == MC_SHAPE_MESH && (s->n_triangles == 0 || s->n_vertices == 0))
            continue;
        for (int pass = 0; pass < 2; pass++) {
            if (pass == 1 && s->area_light < 0)
                break;
            RTCGeometry g = new_geometry(dev, s, &rt->analytic[i], motion, s_static);
            if (!g) {
                mc_rt_free(rt);
                return mc_error_set(err, MC_EIO, "embree: could not create the geometry of shape %zu",
                                    i);
            }
            /* Attach, then release: the scene holds the reference now. */
            unsigned id = rtcAttachGeometry(pass == 0 ? rt->all : rt->emitters, g);
            rtcReleaseGeometry(g);
            if (id >= n) {
                mc_rt_free(rt);
                return mc_error_set(err, MC_EIO, "embree: unexpected geometry id %u", id);
            }
            (pass == 0 ? rt->all_shape : rt->emitter_shape)[id] = (int)i;
        }
    }
    rtcCommitScene(rt->all);
    rtcCommitScene(rt->emitters);
    mc_status s = check_device(dev, "building the scene", err);
    if (s)
        mc_rt_free(rt);
    return s;
}

void mc_rt_free(mc_rt *rt)
{
    if (rt->all)
        rtcReleaseScene(rt->all);
    if (rt->emitters)
        rtcReleaseScene(rt->emitters);
    free(rt->all_shape);
    free(rt->emitter_shape);
    free(rt->analytic);
    memset(rt, 0, sizeof *rt);
}

/* ---- queries ------------------------------------------------------------- */

static mc_rt_recorder recorder;
static void *recorder_user;

void mc_rt_set_recorder(mc_rt_recorder record, void *user)
{
    recorder = record;
    recorder_user = user;
}

static void record_ray(const struct RTCRay *ray, mc_rt_ray_kind kind)
{
    mc_rt_ray r = {.org = {ray->org_x, ray->org_y, ray->org_z},
                   .dir = {ray->dir_x, ray->dir_y, ray->dir_z},
                   .tfar = ray->tfar, .time = ray->time, .kind = kind};
    recorder(recorder_user, &r);
}

static void init_ray(struct RTCRay *ray, const float org[3], mc_vec3 dir, float tfar, double s)
{
    ray->org_x = org[0];
    ray->org_y = org[1];
    ray->org_z = org[2];
    ray->tnear = 0.0f;
    ray->dir_x = (float)dir.x;
    ray->dir_y = (float)dir.y;
    ray->dir_z = (float)dir.z;
    ray->time = (float)s;
    ray->tfar = tfar;
    ray->mask = 0xffffffffu;
    ray->id = 0;
    ray->flags = 0;
}

bool mc_rt_intersect(const mc_rt *rt, bool emitters_only, const float org[3], mc_vec3 dir,
                     double tfar, mc_rt_hit *hit)
{
    return mc_rt_intersect_at(rt, emitters_only, org, dir, tfar, 0.0, hit);
}

/* The hit of ray rh (id < MAX_BATCH, traced at the float time rh.ray.time) as
 * mc_rt_hit: false when it escaped. */
static bool take_hit(const mc_rt *rt, bool emitters_only, const struct RTCRayHit *rh,
                     mc_rt_hit *hit)
{
    if (rh->hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return false;
    /* The float time Embree and the callbacks saw, so the double hit agrees. */
    double time = rh->ray.time;
    int shape = (emitters_only ? rt->emitter_shape : rt->all_shape)[rh->hit.geomID];
    const mc_shape *s = &rt->scene->shapes[shape];
    hit->t = rh->ray.tfar;
    hit->shape = shape;
    hit->prim = (int)rh->hit.primID;
    if (s->kind == MC_SHAPE_MESH) {
        mesh_hit(s, hit->prim, rh->hit.u, rh->hit.v, time, hit);
        return true;
    }
    /* The ray exactly as the callback saw it, and the double t it accepted
     * (not its float copy in tfar). */
    mc_vec3 o = mc_vec3_make(rh->ray.org_x, rh->ray.org_y, rh->ray.org_z);
    mc_vec3 d = mc_vec3_make(rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z);
    const mc_rt_analytic *a = &rt->analytic[shape];
    assert(accepted_geometry[rh->ray.id] == rh->hit.geomID);
    double t = accepted_t[rh->ray.id];
    hit->t = t;
    mc_vec3 center, normal;
    analytic_pose(a, time, &center, &normal);
    mc_vec3 p = mc_vec3_add(o, mc_vec3_scale(d, t));
    if (s->kind == MC_SHAPE_SPHERE) /* project onto the sphere */
        p = mc_vec3_add(center, mc_vec3_scale(mc_vec3_normalize(mc_vec3_sub(p, center)), s->radius));
    else /* onto the disk's plane */
        p = mc_vec3_sub(p, mc_vec3_scale(normal, mc_vec3_dot(mc_vec3_sub(p, center), normal)));
    hit->p = p;
    hit->n = mc_rt_shape_normal(rt->scene, shape, 0, p, time);
    hit->ns = hit->n;
    hit->b1 = hit->b2 = 0.0;
    return true;
}

/* A ray of id `id` from org along dir up to tfar at shutter fraction s, no hit yet. */
static void init_rayhit(struct RTCRayHit *rh, const float org[3], mc_vec3 dir, double tfar,
                        double s, unsigned id)
{
    init_ray(&rh->ray, org, dir, tfar > FLT_MAX ? INFINITY : (float)tfar, s);
    rh->ray.id = id;
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    accepted_geometry[id] = RTC_INVALID_GEOMETRY_ID;
}

bool mc_rt_intersect_at(const mc_rt *rt, bool emitters_only, const float org[3], mc_vec3 dir,
                        double tfar, double time, mc_rt_hit *hit)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    struct RTCRayHit rh;
    init_rayhit(&rh, org, dir, tfar, time, 0);
    if (recorder)
        record_ray(&rh.ray, emitters_only ? MC_RT_RAY_BRDF : MC_RT_RAY_CAMERA);
    rtcIntersect1(emitters_only ? rt->emitters : rt->all, &context, &rh);
    return take_hit(rt, emitters_only, &rh, hit);
}

/* Why rtcIntersect1M for camera rays: the camera rays of one pixel's samples
 * are coherent, and Embree traces a coherent 1M stream in packets of its SIMD
 * width. Measured by the replay benchmark (bench/perf/bench_replay.c, its
 * camera-ray table; Embree 3.13, 2 shared cores): killeroo-simple's camera
 * rays 8.25e6 rays/s one by one through rtcIntersect1, 2.83e7 by 64 through
 * rtcIntersect1M with the coherent flag (3.43x). */
void mc_rt_intersect_many(const mc_rt *rt, size_t n, const mc_rt_camera_ray *rays,
                          mc_rt_hit *hits, bool *found)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    struct RTCRayHit rh[MAX_BATCH];
    for (size_t start = 0; start < n; start += MAX_BATCH) {
        size_t m = n - start < MAX_BATCH ? n - start : MAX_BATCH;
        for (size_t i = 0; i < m; i++) {
            const mc_rt_camera_ray *r = &rays[start + i];
            init_rayhit(&rh[i], r->org, r->dir, INFINITY, r->time, (unsigned)i);
            if (recorder)
                record_ray(&rh[i].ray, MC_RT_RAY_CAMERA);
        }
        if (m == 1)
            rtcIntersect1(rt->all, &context, &rh[0]);
        else
            rtcIntersect1M(rt->all, &context, rh, (unsigned)m, sizeof rh[0]);
        for (size_t i = 0; i < m; i++)
            found[start + i] = take_hit(rt, false, &rh[i], &hits[start + i]);
    }
}

bool mc_rt_occluded(const mc_rt *rt, const float org[3], const float target[3])
{
    return mc_rt_occluded_at(rt, org, target, 0.0);
}

/* The shadow ray of a segment: direction target - org, extent (0, 1). */
static void segment_ray(struct RTCRay *ray, const float org[3], const float target[3], double s)
{
    mc_vec3 d = mc_vec3_make((double)target[0] - org[0], (double)target[1] - org[1],
                             (double)target[2] - org[2]);
    init_ray(ray, org, d, 1.0f, s);
}

bool mc_rt_occluded_at(const mc_rt *rt, const float org[3], const float target[3], double s)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    struct RTCRay ray;
    segment_ray(&ray, org, target, s);
    if (recorder)
        record_ray(&ray, MC_RT_RAY_SHADOW);
    rtcOccluded1(rt->all, &context, &ray);
    return ray.tfar < 0.0f;
}

/* Why rtcOccluded1M: the shadow rays of one shading point under splitting
 * toward one light are coherent, and Embree traces a 1M stream in packets of
 * its SIMD width. Measured by the replay benchmark (bench/perf/bench_replay.c:
 * the rays splitting:k=16,technique=light traced, runs of consecutive shadow
 * rays of at most 64, one thread's CPU time; Embree 3.13, 2 shared cores):
 * cornell-direct 1.33e7 rays/s one by one through rtcOccluded1, 2.44e7 through
 * rtcOccluded1M (1.84x); killeroo-simple 6.74e6 and 8.67e6 (1.29x). The
 * shadow rays of a block of camera samples (a pixel's eval_rows, under mis
 * and importance) leave nearby points of one pixel and gain too: the replay
 * benchmark's render / replay ratio, one thread, two runs each, rose from
 * 0.72-0.73 to 0.77-0.80 on cornell-direct under mis, 0.68-0.79 to 0.91-0.92
 * under importance:technique=light, 0.54-0.55 to 0.55-0.59 and 0.63-0.64 to
 * 0.68 on killeroo-simple, 0.61-0.65 to 0.67 and 0.68-0.69 to 0.79-0.80 on
 * motion-quad. A single ray goes through rtcOccluded1. Blocks of at most
 * MAX_BATCH rays keep the stream on the stack. */
void mc_rt_occluded_many(const mc_rt *rt, size_t n, const mc_rt_segment *segments, bool *blocked)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    struct RTCRay rays[MAX_BATCH];
    for (size_t start = 0; start < n; start += MAX_BATCH) {
        size_t m = n - start < MAX_BATCH ? n - start : MAX_BATCH;
        for (size_t i = 0; i < m; i++) {
            const mc_rt_segment *g = &segments[start + i];
            segment_ray(&rays[i], g->org, g->target, g->time);
            if (recorder)
                record_ray(&rays[i], MC_RT_RAY_SHADOW);
        }
        if (m == 1)
            rtcOccluded1(rt->all, &context, &rays[0]);
        else
            rtcOccluded1M(rt->all, &context, rays, (unsigned)m, sizeof rays[0]);
        for (size_t i = 0; i < m; i++)
            blocked[start + i] = rays[i].tfar < 0.0f;
    }
}

/* Waechter and Binder (Ray Tracing Gems, ch. 6): offset the float bit pattern
 * of each coordinate by int_scale ulps times the normal component; within
 * `origin` of 0, where ulps vanish, add float_scale times the normal. The
 * coordinate moved along +n goes to *out and along -n to *back: negating n
 * negates nf, int_scale * nf (a power of two times it) and its truncation
 * exactly, and pf + (-x) is pf - x, so *back is the offset of -n bit for bit. */
static inline void offset_coord(double p, double n, float *out, float *back)
{
    const float origin = 1.0f / 32.0f, float_scale = 1.0f / 65536.0f, int_scale = 256.0f;
    float pf = (float)p, nf = (float)n;
    if (fabsf(pf) < origin) {
        float step = float_scale * nf;
        *out = pf + step;
        *back = pf - step;
        return;
    }
    int32_t of = (int32_t)(int_scale * nf), bits;
    if (pf < 0)
        of = -of;
    memcpy(&bits, &pf, sizeof bits);
    int32_t up = bits + of, down = bits - of;
    memcpy(out, &up, sizeof *out);
    memcpy(back, &down, sizeof *back);
}

void mc_rt_offset(mc_vec3 p, mc_vec3 n, float out[3])
{
    float back[3];
    mc_rt_offset_both(p, n, out, back);
}

void mc_rt_offset_both(mc_vec3 p, mc_vec3 n, float out[3], float back[3])
{
    offset_coord(p.x, n.x, &out[0], &back[0]);
    offset_coord(p.y, n.y, &out[1], &back[1]);
    offset_coord(p.z, n.z, &out[2], &back[2]);
}
