/* pixel.c: the pixel integrand (pixel.h): outer stage = camera sample and
 * first hit; inner stage = direct lighting over the hemisphere in solid angle,
 * with the techniques uniform, cosine, brdf, light and light-solid-angle, and
 * the factorization f = c * V (Hanrahan, "Monte Carlo Integration", 2003:
 * "Applications: Direct Lighting", "Sampling Strategies", "Multiple Importance
 * Sampling").
 *
 * Why the light techniques' densities are consistent with the directional
 * ones: x carries the emitter point y. A light sample at y on emitter A that
 * hides behind emitter B has V = 0 (B blocks its shadow ray), so only samples
 * whose y is the first surface along the direction contribute; a directional
 * sample finds exactly that y (the first emitter along the ray, then V tells
 * whether anything else is nearer). Both techniques report their density at
 * the same (direction, y), so MIS weights sum to 1 wherever f != 0. */
#include "integrands/pixel/pixel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "integrands/pixel/brdf.h"
#include "integrands/pixel/environment.h"
#include "integrands/pixel/light_sampler.h"
#include "integrands/pixel/render.h"

static const double pi = 3.14159265358979323846;
static const double inv_pi = 0.31830988618379067154;
static const double inv_two_pi = 0.15915494309189533577;

/* x: the direction, the emitter point y, its emitter (-1: none), the cosine
 * at y (-n . dir), and the emitter's normal n at y (mc_emitter_normal, made
 * once with the point: the contribution and the shadow ray's offset read it). */
enum { X_DIR = 0, X_POINT = 3, X_EMITTER = 6, X_COS_LIGHT = 7, X_NORMAL = 8 };
/* The parts of f's support that a technique may miss (mc_technique.misses). */
enum { SUPPORT_EMITTERS = 1u, SUPPORT_SKY = 2u, SUPPORT_DARK_SKY = 4u };
static const char *const support_part_names[] = {
    "the directions that reach an area light",
    "the directions that escape to the environment",
    "the directions toward sky darker than the map's mean",
};

/* The emitter index of a direction that escapes to the environment (its
 * point: far along the direction). */
enum { ENVIRONMENT = -2 };

_Static_assert(sizeof(mc_pixel_ctx) <= MC_MAX_CTX, "the outer context must fit MC_MAX_CTX");
_Static_assert((int)MC_PIXEL_DIM_X <= (int)MC_MAX_DIM_X, "x must fit MC_MAX_DIM_X");

/* Every choice that shapes the samples (an emitter by power over R, G and B,
 * a BRDF lobe by luminance) is the same whichever channel a row reports, so
 * that one set of samples serves R, G and B: a pixel of an image and the cell
 * of one of its channels draw the same numbers and trace the same rays. */
typedef struct pixel_data {
    const mc_pixel_scene *ps;
    int x, y;                    /* the cell's pixel (its item) */
    mc_channel channel;          /* the reported one */
    const double *w;             /* luminance weights: lobe choices */
    mc_light_sampler_kind light_sampler; /* how an emitter is chosen (light_sampler.h) */
    unsigned effects;            /* the scene's at this pixel's spp */
    bool fixed_hit;              /* d_outer == 0: the cell pixel's one context */
    mc_pixel_ctx fixed;
    mc_outer_result fixed_result;
} pixel_data;

static const mc_param pixel_params[] = {
    {"scene", "name|path", "", "a built-in scene (mcvar list scenes) or a .pbrt file"},
    {"x", "int", "", "pixel column, 0 at the left"},
    {"y", "int", "", "pixel row, 0 at the top"},
    {"channel", "name", "y", "y (Rec. 709 luminance), r, g or b"},
    {"spp", "int", "scene", "samples per pixel (the scene's Sampler pixelsamples): 1 samples the "
                            "pixel centre, without antialiasing dimensions"},
    {"light-sampler", "name", "power",
     "how the light techniques choose an emitter: uniform, power (by its power) or bvh (down a "
     "hierarchy of the emitters by an importance bound at the shading point, pbrt-v4's)"},
    {NULL, NULL, NULL, NULL},
};

static const pixel_data *data_of(const mc_integrand *ig) { return ig->data; }

/* The context: the outer stage's, or with ctx NULL the one fixed at creation
 * for the cell's pixel (d_outer == 0). NULL when the camera ray escaped (then
 * every f is 0). */
static const mc_pixel_ctx *context(const mc_integrand *ig, const void *ctx)
{
    const pixel_data *d = data_of(ig);
    if (!ctx)
        return d->fixed_hit ? &d->fixed : NULL;
    const mc_pixel_ctx *c = ctx;
    return c->material >= 0 ? c : NULL;
}

static void mark_none(double *x, mc_vec3 dir)
{
    x[X_DIR] = dir.x, x[X_DIR + 1] = dir.y, x[X_DIR + 2] = dir.z;
    x[X_POINT] = x[X_POINT + 1] = x[X_POINT + 2] = 0.0;
    x[X_EMITTER] = -1.0;
    x[X_COS_LIGHT] = 0.0;
    x[X_NORMAL] = x[X_NORMAL + 1] = x[X_NORMAL + 2] = 0.0;
}

/* x of a point y on an emitter (or far along dir for the environment, whose
 * normal is not used: 0) with the emitter's normal nl at y. */
static void set_point(double *x, mc_vec3 dir, mc_vec3 y, int emitter, double cos_light,
                      mc_vec3 nl)
{
    x[X_DIR] = dir.x, x[X_DIR + 1] = dir.y, x[X_DIR + 2] = dir.z;
    x[X_POINT] = y.x, x[X_POINT + 1] = y.y, x[X_POINT + 2] = y.z;
    x[X_EMITTER] = emitter;
    x[X_COS_LIGHT] = cos_light;
    x[X_NORMAL] = nl.x, x[X_NORMAL + 1] = nl.y, x[X_NORMAL + 2] = nl.z;
}

static mc_vec3 x_dir(const double *x) { return mc_vec3_make(x[X_DIR], x[X_DIR + 1], x[X_DIR + 2]); }
static mc_vec3 x_point(const double *x)
{
    return mc_vec3_make(x[X_POINT], x[X_POINT + 1], x[X_POINT + 2]);
}
static mc_vec3 x_normal(const double *x)
{
    return mc_vec3_make(x[X_NORMAL], x[X_NORMAL + 1], x[X_NORMAL + 2]);
}

/* The radiance of the environment toward -dir: the map's (environment.h) or
 * the constant L. */
static void environment_le(const mc_pixel_scene *ps, mc_vec3 dir, double rgb[3])
{
    if (ps->scene.environment_map)
        mc_environment_radiance(ps->scene.environment_map, dir, rgb);
    else
        for (int k = 0; k < 3; k++)
            rgb[k] = ps->scene.environment_L[k];
}

/* A directional sample: which emitter does dir reach first, ignoring whatever
 * else may block it (the emitters-only scene)? The environment when none and
 * the scene has one. */
static void trace_direction(const pixel_data *d, const mc_pixel_ctx *c, mc_vec3 dir, double *x,
                            mc_counters *counters)
{
    const mc_pixel_scene *ps = d->ps;
    mc_rt_hit hit;
    if (!(mc_vec3_dot(dir, c->ns) > 0)) {
        mark_none(x, dir);
        return;
    }
    if (ps->lights.n == 0 ||
        (counters->rays_brdf++, !mc_rt_intersect_at(&ps->rt, true, mc_pixel_origin(c, dir), dir,
                                                    INFINITY, c->time, &hit))) {
        if (ps->scene.has_environment)
            set_point(x, dir, mc_vec3_add(c->p, mc_vec3_scale(dir, ps->far)), ENVIRONMENT, 1.0,
                      mc_vec3_make(0, 0, 0));
        else
            mark_none(x, dir);
        return;
    }
    int e = mc_lights_emitter_of(&ps->lights, hit.shape, hit.prim);
    set_point(x, dir, hit.p, e, -mc_vec3_dot(hit.n, dir),
              e >= 0 ? mc_emitter_normal(&ps->lights.emitters[e], hit.p) : mc_vec3_make(0, 0, 0));
}

/* ---- the outer stage ------------------------------------------------------- */

/* The outer result *r of a camera sample of filter weight `weight` whose ray
 * hit (context c filled, rgb its term, mc_pixel_terms_rgb) or escaped;
 * written in place, which spares the caller a copy of the returned struct. */
static void shade_camera_sample(const pixel_data *d, bool hit, double weight, mc_pixel_ctx *c,
                                const double rgb[3], mc_outer_result *r)
{
    const mc_pixel_scene *ps = d->ps;
    r->term[3] = 0.0; /* past R, G, B: zero, as an initializer leaves it */
    r->inner_zero = true;
    if (!hit) {
        c->material = -1; /* the environment seen directly, if any */
        double le[3];
        environment_le(ps, mc_vec3_neg(c->wo), le);
        for (int k = 0; k < 3; k++)
            r->term[k] = weight * le[k];
        return;
    }
    for (int k = 0; k < 3; k++)
        r->term[k] = weight * rgb[k];
    const mc_material *m = &c->mat;
    double reflect = 0.0;
    for (int k = 0; k < 3; k++)
        reflect += m->kd[k] + (m->kind == MC_MATERIAL_PHONG ? m->ks[k] : 0.0);
    /* Nothing to reflect in any channel, or nothing to light the point. */
    r->inner_zero = (ps->lights.n == 0 && !ps->scene.has_environment) || !(reflect > 0) ||
                    weight == 0;
}

static mc_outer_result camera_stage(const mc_integrand *ig, int px, int py, const double *u,
                                    mc_pixel_ctx *c, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    mc_vec3 org, dir;
    double weight, time;
    mc_pixel_camera_ray(d->ps, d->effects, px, py, u, &org, &dir, &weight, &time);
    bool hit = mc_pixel_first_hit(d->ps, org, dir, weight, time, c, counters);
    double rgb[3];
    if (hit)
        mc_pixel_term_rgb(d->ps, c, rgb, counters);
    mc_outer_result r;
    shade_camera_sample(d, hit, weight, c, rgb, &r);
    return r;
}

static mc_outer_result pixel_outer(const mc_integrand *ig, uint64_t item, const double *u,
                                   void *ctx, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    if (ig->d_outer == 0 && item == ig->item) {
        /* Deterministic: the context fixed at creation. */
        *(mc_pixel_ctx *)ctx = d->fixed;
        if (!d->fixed_hit)
            ((mc_pixel_ctx *)ctx)->material = -1;
        return d->fixed_result;
    }
    int width = d->ps->scene.xres;
    return camera_stage(ig, (int)(item % (uint64_t)width), (int)(item / (uint64_t)width), u, ctx,
                        counters);
}

/* The outer stage of count rows (d_outer > 0), row i of pixel items[i], their
 * camera rays together, and their delta lights' shadow rays. */
static void pixel_outer_many(const mc_integrand *ig, const uint64_t *items, const double *u,
                             size_t stride, size_t count, void *ctxs, mc_outer_result *results,
                             mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    uint64_t width = (uint64_t)d->ps->scene.xres;
    /* A row's pixel is its predecessor's but where the item changes: a
     * division a pixel, not a row (count >= 1). */
    int x[MC_MAX_OUTER_BATCH], y[MC_MAX_OUTER_BATCH];
    x[0] = (int)(items[0] % width), y[0] = (int)(items[0] / width);
    for (size_t i = 1; i < count; i++)
        if (items[i] == items[i - 1])
            x[i] = x[i - 1], y[i] = y[i - 1];
        else
            x[i] = (int)(items[i] % width), y[i] = (int)(items[i] / width);
    bool hit[MC_MAX_OUTER_BATCH];
    mc_pixel_first_hits(d->ps, d->effects, x, y, u, stride, count, ctxs, hit, counters);
    double rgb[MC_MAX_OUTER_BATCH][3];
    mc_pixel_terms_rgb(d->ps, ctxs, hit, count, rgb, counters);
    for (size_t i = 0; i < count; i++) {
        mc_pixel_ctx *c = (mc_pixel_ctx *)((char *)ctxs + i * MC_MAX_CTX);
        shade_camera_sample(d, hit[i], c->weight, c, rgb[i], &results[i]);
    }
}

/* ---- f = c * V ------------------------------------------------------------- */

/* c: the unoccluded contribution w f_r Le cos of point x in R, G, B; false
 * when it is 0 in all three. */
static bool contribution(const pixel_data *d, const mc_pixel_ctx *c, const double *x,
                         double rgb[3])
{
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    int ei = (int)x[X_EMITTER];
    if (ei == -1)
        return false;
    mc_vec3 wi = x_dir(x);
    double cos_s = mc_vec3_dot(c->ns, wi);
    if (!(cos_s > 0))
        return false;
    double f[3];
    if (ei == ENVIRONMENT) {
        double le[3];
        mc_brdf_eval(&c->mat, c->ns, c->wo, wi, f);
        environment_le(d->ps, wi, le);
        for (int k = 0; k < 3; k++)
            rgb[k] = c->weight * (f[k] * le[k]) * cos_s;
        return rgb[0] != 0.0 || rgb[1] != 0.0 || rgb[2] != 0.0;
    }
    const mc_emitter *e = &d->ps->lights.emitters[ei];
    mc_vec3 y = x_point(x);
    if (e->kind == MC_SHAPE_SPHERE) {
        /* The hidden half of a sphere, seen from outside: V = 0 known without a ray. */
        mc_vec3 out = mc_vec3_sub(y, e->center);
        if (mc_vec3_dot(out, mc_vec3_sub(c->p, y)) <= 0 &&
            mc_vec3_dot(mc_vec3_sub(c->p, e->center), mc_vec3_sub(c->p, e->center)) >
                e->radius * e->radius)
            return false;
    }
    if (!e->twosided && mc_vec3_dot(x_normal(x), mc_vec3_neg(wi)) <= 0)
        return false;
    mc_brdf_eval(&c->mat, c->ns, c->wo, wi, f);
    bool nonzero = false;
    for (int k = 0; k < 3; k++) {
        rgb[k] = c->weight * (f[k] * e->L[k]) * cos_s;
        nonzero = nonzero || rgb[k] != 0.0;
    }
    return nonzero;
}

/* The shadow ray from the shading point to the emitter point of x. */
static void shadow_segment(const mc_pixel_ctx *c, const double *x, float org[3], float target[3])
{
    mc_vec3 y = x_point(x);
    memcpy(org, mc_pixel_origin(c, x_dir(x)), 3 * sizeof(float));
    if ((int)x[X_EMITTER] == ENVIRONMENT) {
        target[0] = (float)y.x, target[1] = (float)y.y, target[2] = (float)y.z;
        return;
    }
    mc_vec3 nl = x_normal(x);
    if (mc_vec3_dot(nl, mc_vec3_sub(c->p, y)) < 0)
        nl = mc_vec3_neg(nl);
    mc_rt_offset(y, nl, target);
}

/* Can the shadow ray of x be blocked (the occluder rule, pixel_scene.c)? */
static bool shadow_needed(const pixel_data *d, const mc_pixel_ctx *c, const double *x)
{
    const mc_pixel_scene *ps = d->ps;
    int ei = (int)x[X_EMITTER];
    size_t source = ei == ENVIRONMENT ? ps->scene.n_shapes + ps->scene.n_point_lights
                                      : (size_t)ps->lights.emitters[ei].shape;
    return (ps->effects & MC_EFFECT_OCCLUDERS) && mc_pixel_shadow_needed(ps, c->shape, source);
}

static double visibility(const pixel_data *d, const mc_pixel_ctx *c, const double *x,
                         mc_counters *counters)
{
    if (!shadow_needed(d, c, x))
        return 1.0;
    float org[3], target[3];
    shadow_segment(c, x, org, target);
    counters->rays_shadow++;
    return mc_rt_occluded_at(&d->ps->rt, org, target, c->time) ? 0.0 : 1.0;
}

/* f of count (<= EVAL_BLOCK) points, point i in context cs[i] (NULL: the
 * camera ray escaped, f = 0), their shadow rays traced together
 * (mc_rt_occluded_many; a block of one ray goes through rtcOccluded1, as
 * visibility() traces it). The points of one context (splitting's k inner
 * samples of a camera sample, a fixed context's batch) leave one point,
 * coherent; the rows of a block of camera samples (eval_rows) leave nearby
 * points of one pixel. */
enum { EVAL_BLOCK = 64 };
_Static_assert((int)EVAL_BLOCK >= (int)MC_MAX_OUTER_BATCH, "eval_rows takes one block");

static void eval_block(const pixel_data *d, const mc_pixel_ctx *const *cs, const double *x,
                       size_t count, double *f, mc_counters *counters)
{
    mc_rt_segment segments[EVAL_BLOCK];
    size_t which[EVAL_BLOCK];
    bool blocked[EVAL_BLOCK];
    size_t rays = 0;
    for (size_t i = 0; i < count; i++) {
        const double *xi = x + i * MC_PIXEL_DIM_X;
        const mc_pixel_ctx *c = cs[i];
        if (!c) {
            f[3 * i] = f[3 * i + 1] = f[3 * i + 2] = 0.0;
            continue;
        }
        if (contribution(d, c, xi, f + 3 * i) && shadow_needed(d, c, xi)) {
            shadow_segment(c, xi, segments[rays].org, segments[rays].target);
            segments[rays].time = c->time;
            which[rays++] = i;
        }
    }
    if (rays == 0)
        return;
    counters->rays_shadow += rays;
    mc_rt_occluded_many(&d->ps->rt, rays, segments, blocked);
    for (size_t j = 0; j < rays; j++)
        if (blocked[j])
            for (int k = 0; k < 3; k++)
                f[3 * which[j] + k] *= 0.0; /* V = 0, as visibility() multiplies */
}

/* The points of one context, a block at a time. */
static void pixel_eval(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                       double *f, mc_counters *counters)
{
    const mc_pixel_ctx *cs[EVAL_BLOCK];
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < EVAL_BLOCK && i < count; i++)
        cs[i] = c;
    for (size_t start = 0; start < count; start += EVAL_BLOCK) {
        size_t m = count - start < EVAL_BLOCK ? count - start : EVAL_BLOCK;
        eval_block(data_of(ig), cs, x + start * MC_PIXEL_DIM_X, m, f + 3 * start, counters);
    }
}

/* One point a row, each in its row's context, in one block. */
static void pixel_eval_rows(const mc_integrand *ig, const void *const *ctxs, const double *x,
                            size_t count, double *f, mc_counters *counters)
{
    const mc_pixel_ctx *cs[EVAL_BLOCK];
    for (size_t i = 0; i < count; i++)
        cs[i] = context(ig, ctxs[i]);
    eval_block(data_of(ig), cs, x, count, f, counters);
}

static void pixel_eval_cheap(const mc_integrand *ig, const void *ctx, const double *x,
                             size_t count, double *cv, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++) {
        double *ci = cv + 3 * i;
        if (c)
            contribution(d, c, x + i * MC_PIXEL_DIM_X, ci);
        else
            ci[0] = ci[1] = ci[2] = 0.0;
    }
}

static double pixel_eval_visibility(const mc_integrand *ig, const void *ctx, const double *x,
                                    mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    if (!c || (int)x[X_EMITTER] == -1)
        return 0.0;
    return visibility(d, c, x, counters);
}

/* ---- techniques ------------------------------------------------------------ */

static void uniform_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                           double *x, double *pdf, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++) {
        double *xi = x + i * MC_PIXEL_DIM_X;
        mc_vec3 l = mc_sample_hemisphere_uniform((mc_vec2){u[2 * i], u[2 * i + 1]});
        /* cos theta = 0 (u = 0 exactly) is the domain's boundary: not made. */
        pdf[i] = l.z > 0 ? inv_two_pi : 0.0;
        if (!c) {
            mark_none(xi, l);
            continue;
        }
        trace_direction(d, c, mc_vec3_combine(c->st, l.x, c->sb, l.y, c->ns, l.z), xi, counters);
    }
}

static void uniform_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                        double *pdf, mc_counters *counters)
{
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++)
        pdf[i] = c && mc_vec3_dot(x_dir(x + i * MC_PIXEL_DIM_X), c->ns) > 0 ? inv_two_pi : 0.0;
}

static void cosine_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                          double *x, double *pdf, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++) {
        double *xi = x + i * MC_PIXEL_DIM_X;
        mc_vec3 l = mc_sample_hemisphere_cosine((mc_vec2){u[2 * i], u[2 * i + 1]});
        if (!c) {
            mark_none(xi, l);
            pdf[i] = l.z * inv_pi;
            continue;
        }
        mc_vec3 wi = mc_vec3_combine(c->st, l.x, c->sb, l.y, c->ns, l.z);
        /* On the hemisphere's boundary (cos theta = 0): outside the domain, not made. */
        pdf[i] = fmax(0.0, mc_vec3_dot(wi, c->ns)) * inv_pi;
        trace_direction(d, c, wi, xi, counters);
    }
}

static void cosine_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                       double *pdf, mc_counters *counters)
{
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++) {
        mc_vec3 wi = x_dir(x + i * MC_PIXEL_DIM_X);
        pdf[i] = c ? fmax(0.0, mc_vec3_dot(wi, c->ns)) * inv_pi : 0.0;
    }
}

/* BRDF samples of count (<= EVAL_BLOCK) points, point i in context cs[i]
 * (NULL: no surface) from the numbers u[i]: every direction first, then
 * their rays, so that the rows' sampling (a chain of divisions, the
 * concentric map's sine and cosine, a square root) overlaps, where each row's
 * waited behind the ray of the row before. killeroo-simple at spp 16 -m 4 under
 * mis, render CPU in one thread: 171 to 164 ns a sample. */
static void brdf_block(const pixel_data *d, const mc_pixel_ctx *const *cs, const double *const *u,
                       size_t count, double *x, double *pdf, mc_counters *counters)
{
    mc_vec3 wi[EVAL_BLOCK];
    for (size_t i = 0; i < count; i++) {
        const mc_pixel_ctx *c = cs[i];
        if (!c) {
            pdf[i] = 0.0;
            continue;
        }
        double p;
        wi[i] = mc_brdf_sample_in_frame(&c->mat, d->w, c->st, c->sb, c->ns, c->wo,
                                        (mc_vec2){u[i][0], u[i][1]}, &p);
        pdf[i] = mc_vec3_dot(wi[i], c->ns) > 0 ? p : 0.0;
    }
    for (size_t i = 0; i < count; i++) {
        double *xi = x + i * MC_PIXEL_DIM_X;
        if (cs[i])
            trace_direction(d, cs[i], wi[i], xi, counters);
        else
            mark_none(xi, mc_vec3_make(0, 0, 1));
    }
}

/* The points of one context, a block at a time. */
static void brdf_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                        double *x, double *pdf, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *cs[EVAL_BLOCK];
    const double *us[EVAL_BLOCK];
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < EVAL_BLOCK && i < count; i++)
        cs[i] = c;
    for (size_t start = 0; start < count; start += EVAL_BLOCK) {
        size_t m = count - start < EVAL_BLOCK ? count - start : EVAL_BLOCK;
        for (size_t i = 0; i < m; i++)
            us[i] = u + 2 * (start + i);
        brdf_block(d, cs, us, m, x + start * MC_PIXEL_DIM_X, pdf + start, counters);
    }
}

/* One point a row, each in its row's context, in one block. */
static void brdf_sample_rows(const mc_integrand *ig, const void *const *ctxs,
                             const double *const *u, size_t count, double *x, double *pdf,
                             mc_counters *counters)
{
    const mc_pixel_ctx *cs[EVAL_BLOCK];
    for (size_t i = 0; i < count; i++)
        cs[i] = context(ig, ctxs[i]);
    brdf_block(data_of(ig), cs, u, count, x, pdf, counters);
}

static void brdf_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                     double *pdf, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++) {
        mc_vec3 wi = x_dir(x + i * MC_PIXEL_DIM_X);
        pdf[i] = c && mc_vec3_dot(wi, c->ns) > 0 ? mc_brdf_pdf(&c->mat, d->w, c->ns, c->wo, wi) : 0.0;
    }
}

/* The density of the light techniques at x (solid_angle: spheres by cone),
 * given the probability pmf that the light sampler chose x's emitter. */
/* The density in solid angle at c of a point chosen with probability pmf
 * over an emitter of area `area`, at squared distance dist2 and cosine
 * cos_light along wi: 0 outside ns's hemisphere. */
static double area_density(const mc_pixel_ctx *c, mc_vec3 wi, double pmf, double area,
                           double dist2, double cos_light)
{
    return mc_vec3_dot(wi, c->ns) > 0 ? mc_area_to_solid_angle_pdf(pmf / area, dist2, cos_light)
                                      : 0.0;
}

static double emitter_density(const pixel_data *d, const mc_pixel_ctx *c, const double *x,
                              double pmf, bool solid_angle)
{
    int ei = (int)x[X_EMITTER];
    mc_vec3 wi = x_dir(x);
    if (!c || ei < 0 || !(mc_vec3_dot(wi, c->ns) > 0))
        return 0.0;
    const mc_emitter *e = &d->ps->lights.emitters[ei];
    if (solid_angle && e->kind == MC_SHAPE_SPHERE)
        return pmf * mc_emitter_cone_density(e, c->p); /* x's direction meets the sphere */
    mc_vec3 r = mc_vec3_sub(x_point(x), c->p);
    return area_density(c, wi, pmf, e->area, mc_vec3_dot(r, r), x[X_COS_LIGHT]);
}

/* The light sampler chooses at the shading point and its shading normal. */
static double light_density(const pixel_data *d, const mc_pixel_ctx *c, const double *x,
                            bool solid_angle)
{
    int ei = (int)x[X_EMITTER];
    if (!c || ei < 0)
        return 0.0;
    double pmf = mc_light_sampler_pmf(&d->ps->lights, d->light_sampler, c->p, c->ns, (size_t)ei);
    return emitter_density(d, c, x, pmf, solid_angle);
}

static void light_sample_any(const mc_integrand *ig, const void *ctx, const double *u,
                             size_t count, double *x, double *pdf, bool solid_angle)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++) {
        const double *ui = u + 3 * i;
        double *xi = x + i * MC_PIXEL_DIM_X;
        double pmf;
        long ei = c ? mc_light_sampler_sample(&d->ps->lights, d->light_sampler, c->p, c->ns,
                                              ui[0], &pmf)
                    : -1;
        if (ei < 0) {
            mark_none(xi, mc_vec3_make(0, 0, 1));
            pdf[i] = 0.0;
            continue;
        }
        const mc_emitter *e = &d->ps->lights.emitters[ei];
        mc_vec2 uv = {ui[1], ui[2]};
        if (solid_angle && e->kind == MC_SHAPE_SPHERE) {
            mc_vec3 y;
            double p;
            mc_vec3 wi = mc_emitter_sample_cone(e, c->p, uv, &y, &p);
            mc_vec3 nl = mc_emitter_normal(e, y);
            set_point(xi, wi, y, (int)ei, -mc_vec3_dot(nl, wi), nl);
            pdf[i] = emitter_density(d, c, xi, pmf, solid_angle);
        } else {
            /* emitter_density's area branch, with the distance that
             * normalizes the direction (area_density) */
            mc_vec3 y = mc_emitter_sample_area(e, uv);
            mc_vec3 r = mc_vec3_sub(y, c->p);
            double dist2 = mc_vec3_dot(r, r), dist = sqrt(dist2);
            mc_vec3 wi = dist > 0 ? mc_vec3_scale(r, 1.0 / dist) : r; /* mc_vec3_normalize */
            mc_vec3 nl = mc_emitter_normal(e, y);
            double cos_light = -mc_vec3_dot(nl, wi);
            set_point(xi, wi, y, (int)ei, cos_light, nl);
            pdf[i] = area_density(c, wi, pmf, e->area, dist2, cos_light);
        }
        if (!(pdf[i] > 0))
            xi[X_EMITTER] = -1.0; /* not made: outside the domain, or no density */
    }
}

static void light_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                         double *x, double *pdf, mc_counters *counters)
{
    light_sample_any(ig, ctx, u, count, x, pdf, false);
}

static void light_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                      double *pdf, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++)
        pdf[i] = light_density(d, c, x + i * MC_PIXEL_DIM_X, false);
}

static void light_sa_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                            double *x, double *pdf, mc_counters *counters)
{
    light_sample_any(ig, ctx, u, count, x, pdf, true);
}

static void light_sa_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                         double *pdf, mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++)
        pdf[i] = light_density(d, c, x + i * MC_PIXEL_DIM_X, true);
}

/* The environment techniques. For a constant infinite light: uniform over
 * the sphere, density 1 / (4 pi), as pbrt-v4's UniformInfiniteLight samples
 * it (for a constant radiance the sphere is its own importance). For a map:
 * its piecewise-constant distribution, plain or MIS-compensated
 * (environment.h). Directions below the shading hemisphere are outside the
 * domain (not made). */
static double environment_density(const pixel_data *d, bool compensated, mc_vec3 wi)
{
    const mc_environment_map *m = d->ps->scene.environment_map;
    return m ? mc_environment_pdf(m, compensated, wi) : inv_two_pi / 2;
}

static void environment_sample_any(const mc_integrand *ig, const void *ctx, const double *u,
                                   size_t count, double *x, double *pdf, bool compensated,
                                   mc_counters *counters)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    const mc_environment_map *m = d->ps->scene.environment_map;
    for (size_t i = 0; i < count; i++) {
        double *xi = x + i * MC_PIXEL_DIM_X;
        mc_vec2 ui = {u[2 * i], u[2 * i + 1]};
        double p = inv_two_pi / 2;
        mc_vec3 wi = m ? mc_environment_sample(m, compensated, ui, &p) : mc_sample_sphere(ui);
        if (!c || !(mc_vec3_dot(wi, c->ns) > 0)) {
            mark_none(xi, wi);
            pdf[i] = c ? 0.0 : p;
            continue;
        }
        pdf[i] = p;
        trace_direction(d, c, wi, xi, counters);
    }
}

static void environment_pdf_any(const mc_integrand *ig, const void *ctx, const double *x,
                                size_t count, double *pdf, bool compensated)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_ctx *c = context(ig, ctx);
    for (size_t i = 0; i < count; i++) {
        mc_vec3 wi = x_dir(x + i * MC_PIXEL_DIM_X);
        pdf[i] = c && mc_vec3_dot(wi, c->ns) > 0 ? environment_density(d, compensated, wi) : 0.0;
    }
}

static void environment_sample(const mc_integrand *ig, const void *ctx, const double *u,
                               size_t count, double *x, double *pdf, mc_counters *counters)
{
    environment_sample_any(ig, ctx, u, count, x, pdf, false, counters);
}

static void environment_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                            double *pdf, mc_counters *counters)
{
    environment_pdf_any(ig, ctx, x, count, pdf, false);
}

static void environment_compensated_sample(const mc_integrand *ig, const void *ctx,
                                           const double *u, size_t count, double *x, double *pdf,
                                           mc_counters *counters)
{
    environment_sample_any(ig, ctx, u, count, x, pdf, true, counters);
}

static void environment_compensated_pdf(const mc_integrand *ig, const void *ctx, const double *x,
                                        size_t count, double *pdf, mc_counters *counters)
{
    environment_pdf_any(ig, ctx, x, count, pdf, true);
}

/* Without area lights the inner integral is 0: each technique consumes no
 * numbers and makes a point with no emitter (f = 0) at the uniform density. */
static void null_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                        double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        mark_none(x + i * MC_PIXEL_DIM_X, mc_vec3_make(0, 0, 1));
        pdf[i] = inv_two_pi;
    }
}

static void null_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                     double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = inv_two_pi;
}

/* ---- creation -------------------------------------------------------------- */

const char *const mc_pixel_technique_names[] = {
    "uniform", "cosine", "brdf", "light", "light-solid-angle", "environment",
    "environment-compensated", NULL,
};

static mc_technique technique(const char *name, int dim_u,
                              void (*sample)(const mc_integrand *, const void *, const double *,
                                             size_t, double *, double *, mc_counters *),
                              void (*pdf)(const mc_integrand *, const void *, const double *,
                                          size_t, double *, mc_counters *))
{
    return (mc_technique){.name = name, .dim_u = dim_u, .identity = false, .sample = sample,
                          .pdf = pdf, .second_moment = NAN};
}

/* The reference of pixel `item` in R, G, B: exact where Lambert's formula
 * applies, else from a registered reference image; false when neither. */
static bool pixel_reference_of(const mc_integrand *ig, uint64_t item, double *value,
                               double *stderr_)
{
    const pixel_data *d = data_of(ig);
    const mc_pixel_scene *ps = d->ps;
    int width = ps->scene.xres;
    int px = (int)(item % (uint64_t)width), py = (int)(item / (uint64_t)width);
    if (mc_pixel_analytic(ps, d->effects, px, py, value)) {
        stderr_[0] = stderr_[1] = stderr_[2] = 0.0;
        return true;
    }
    if (!ps->reference[0])
        return false;
    for (int k = 0; k < 3; k++) {
        value[k] = ps->reference[k][item];
        stderr_[k] = ps->reference_stderr[k][item];
    }
    return true;
}

static void set_reference(mc_integrand *ig)
{
    double rgb[3], se[3];
    if (!pixel_reference_of(ig, ig->item, rgb, se))
        return;
    ig->has_reference = true;
    ig->reference = mc_integrand_report(ig, rgb);
    /* The reference estimates its channels independently. */
    double var = 0.0;
    for (int k = 0; k < 3; k++) {
        double w = ig->report_value >= 0 ? (k == ig->report_value) : ig->report_weights[k];
        var += w * w * se[k] * se[k];
    }
    ig->reference_stderr = sqrt(var);
}

static mc_status require_int(const mc_spec *spec, const char *key, long hi, long *out,
                             mc_error *err)
{
    if (!mc_spec_find(spec, key))
        return mc_error_set(err, MC_EUSAGE, "integrand 'pixel' needs %s=N (0 to %ld)", key, hi);
    return mc_spec_int(spec, key, 0, 0, hi, out, err);
}

static mc_status pixel_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    const char *scene_name, *channel;
    mc_status s = mc_spec_word(spec, "scene", NULL, NULL, &scene_name, err);
    if (s)
        return s;
    if (!scene_name)
        return mc_error_set(err, MC_EUSAGE, "integrand 'pixel' needs scene=NAME|PATH");
    s = mc_spec_word(spec, "channel", "y", mc_channel_names, &channel, err);
    if (s)
        return s;
    const char *sampler_name;
    s = mc_spec_word(spec, "light-sampler", "power", mc_light_sampler_names, &sampler_name, err);
    if (s)
        return s;
    long spp = 0;
    if (mc_spec_find(spec, "spp") && (s = mc_spec_int(spec, "spp", 0, 1, 1L << 24, &spp, err)))
        return s;
    const mc_pixel_scene *ps;
    s = mc_pixel_scene_get(scene_name, &ps, err);
    if (s)
        return s;
    long x, y;
    s = require_int(spec, "x", ps->scene.xres - 1, &x, err);
    if (!s)
        s = require_int(spec, "y", ps->scene.yres - 1, &y, err);
    if (s)
        return s;

    pixel_data *d = calloc(1, sizeof *d);
    if (!d)
        return mc_error_set(err, MC_EIO, "out of memory");
    d->ps = ps;
    d->x = (int)x;
    d->y = (int)y;
    for (int k = 0; k < MC_N_CHANNELS; k++)
        if (!strcmp(channel, mc_channel_names[k]))
            d->channel = (mc_channel)k;
    d->w = mc_channel_weights[MC_CHANNEL_Y];
    d->effects = mc_pixel_effects_at(ps, spp);
    for (int k = 0; k < MC_N_LIGHT_SAMPLERS; k++)
        if (!strcmp(sampler_name, mc_light_sampler_names[k]))
            d->light_sampler = (mc_light_sampler_kind)k;
    ig->data = d;

    ig->n_values = 3;
    ig->report_value = d->channel == MC_CHANNEL_Y ? -1 : (int)d->channel - 1;
    for (int k = 0; k < 3; k++)
        ig->report_weights[k] = ig->decision_weights[k] = mc_channel_weights[MC_CHANNEL_Y][k];
    ig->n_items = (uint64_t)ps->scene.xres * (uint64_t)ps->scene.yres;
    ig->item = (uint64_t)d->y * (uint64_t)ps->scene.xres + (uint64_t)d->x;

    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "pixel:scene=%s,x=%d,y=%d,channel=%s", scene_name, d->x, d->y,
                     mc_channel_names[d->channel]);
    /* spp only when given: without it the scene's own count rules. */
    if (spp > 0)
        mc_strbuf_printf(&sb, ",spp=%ld", spp);
    mc_strbuf_printf(&sb, ",light-sampler=%s", sampler_name);
    ig->canonical = mc_strbuf_take(&sb);
    /* Seeds hash the image, not the pixel or channel (the item is mixed in).
     * The default light sampler (power) is left out, so that the seeds of
     * specs written before the key existed stay theirs; another sampler is
     * in, so that its cells are independent of power's. */
    mc_strbuf_printf(&sb, "pixel:scene=%s", scene_name);
    if (spp > 0)
        mc_strbuf_printf(&sb, ",spp=%ld", spp);
    if (d->light_sampler != MC_LIGHT_SAMPLER_POWER)
        mc_strbuf_printf(&sb, ",light-sampler=%s", sampler_name);
    ig->seed_key = mc_strbuf_take(&sb);

    ig->d_outer = mc_pixel_outer_dims(d->effects);
    ig->ctx_size = sizeof(mc_pixel_ctx);
    ig->outer = pixel_outer;
    if (ig->d_outer > 0)
        ig->outer_many = pixel_outer_many;
    ig->domain = "hemisphere";
    ig->measure = 2.0 * pi;
    ig->dim_x = MC_PIXEL_DIM_X;
    ig->eval = pixel_eval;
    ig->eval_rows = pixel_eval_rows;
    int n = 0;
    bool env = ps->scene.has_environment;
    if (ps->lights.n > 0 || env) {
        /* Which parts of f each technique never samples: the light
         * techniques miss the sky, the environment ones the area lights, and
         * the compensated one also the sky darker than the map's mean. */
        unsigned sky = env ? SUPPORT_SKY | SUPPORT_DARK_SKY : 0u;
        unsigned emitters = ps->lights.n > 0 ? SUPPORT_EMITTERS : 0u;
        ig->techniques[n++] = technique("uniform", 2, uniform_sample, uniform_pdf);
        ig->techniques[n++] = technique("cosine", 2, cosine_sample, cosine_pdf);
        ig->techniques[n] = technique("brdf", 2, brdf_sample, brdf_pdf);
        ig->techniques[n++].sample_rows = brdf_sample_rows;
        /* MIS default: light, brdf, then environment (mc_pixel_layout). */
        ig->n_mis_default = 0;
        if (ps->lights.n > 0) {
            ig->techniques[n] = technique("light", 3, light_sample, light_pdf);
            ig->techniques[n++].misses = sky;
            if (ps->lights.has_sphere) {
                ig->techniques[n] =
                    technique("light-solid-angle", 3, light_sa_sample, light_sa_pdf);
                ig->techniques[n++].misses = sky;
            }
            ig->mis_default[ig->n_mis_default++] = 3;
        }
        ig->mis_default[ig->n_mis_default++] = 2;
        if (env) {
            ig->techniques[n] = technique("environment", 2, environment_sample, environment_pdf);
            ig->techniques[n++].misses = emitters;
            ig->mis_default[ig->n_mis_default++] = n - 1;
            /* A map's compensated distribution: for MIS only (it skips the
             * darker than average sky), never the default. */
            const mc_environment_map *map = ps->scene.environment_map;
            if (map) {
                ig->techniques[n] = technique("environment-compensated", 2,
                                              environment_compensated_sample,
                                              environment_compensated_pdf);
                ig->techniques[n++].misses =
                    emitters | (map->compensated_partial ? SUPPORT_DARK_SKY : 0u);
            }
        }
        ig->support_parts = support_part_names;
        /* importance's default: light sampling, or the environment's, unless
         * the scene has both (then neither alone covers f: brdf). */
        ig->preferred_technique = ps->lights.n > 0 && env ? 2
                                  : ig->mis_default[0] == 2 ? ig->mis_default[1]
                                                            : 3;
    } else {
        /* No area light: the inner integral is 0 (point lights are in the
         * term); the techniques keep their names but sample nothing. */
        ig->techniques[n++] = technique("uniform", 0, null_sample, null_pdf);
        ig->techniques[n++] = technique("cosine", 0, null_sample, null_pdf);
        ig->techniques[n++] = technique("brdf", 0, null_sample, null_pdf);
        ig->preferred_technique = 2;
        ig->n_mis_default = 2;
        ig->mis_default[0] = 2;
        ig->mis_default[1] = 1;
    }
    ig->n_techniques = n;
    ig->eval_cheap = pixel_eval_cheap;
    ig->eval_visibility = pixel_eval_visibility;
    ig->stratified_slope = 0.0;

    if (ig->d_outer == 0) {
        mc_counters unused = {0};
        d->fixed_result = camera_stage(ig, d->x, d->y, NULL, &d->fixed, &unused);
        d->fixed_hit = d->fixed.material >= 0;
    }
    ig->reference_of = pixel_reference_of;
    set_reference(ig);
    return MC_OK;
}

static void pixel_destroy(mc_integrand *ig)
{
    free(ig->data);
    ig->data = NULL;
}

const mc_integrand_type mc_integrand_pixel = {
    .name = "pixel",
    .summary = "a rendered direct-lighting pixel: camera sample outside, the hemisphere inside",
    .params = pixel_params,
    .create = pixel_create,
    .destroy = pixel_destroy,
};
