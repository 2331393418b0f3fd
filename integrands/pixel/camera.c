/* camera.c: camera rays, the pixel filter, the first hit and the outer term
 * (render.h; pbrt-v4's PerspectiveCamera and FilterSampler). */
#include "integrands/pixel/render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "integrands/pixel/brdf.h"
#include "integrands/pixel/texture.h"
#include "integrands/pixel/transform.h"

/* ---- the pixel filter ----------------------------------------------------- */

/* pbrt-v4's Gaussian, g(x) - g(radius) and 0 beyond, without g's constant
 * factor (the weight f / (p int f) does not see it); cut = exp(-r^2/(2 s^2)). */
static double gaussian_1d(double x, double sigma, double radius, double cut)
{
    return fabs(x) < radius ? fmax(0.0, exp(-x * x / (2 * sigma * sigma)) - cut) : 0.0;
}

/* pbrt-v4's Mitchell1D at x in [-2, 2] (Mitchell and Netravali 1988). */
static double mitchell_1d(double x, double b, double c)
{
    x = fabs(x);
    if (x <= 1)
        return ((12 - 9 * b - 6 * c) * x * x * x + (-18 + 12 * b + 6 * c) * x * x + (6 - 2 * b)) /
               6;
    if (x <= 2)
        return ((-b - 6 * c) * x * x * x + (6 * b + 30 * c) * x * x + (-12 * b - 48 * c) * x +
                (8 * b + 24 * c)) /
               6;
    return 0.0;
}

/* The filter along axis k at offset o. */
static double filter_1d(const mc_pixel_scene *ps, int k, double o)
{
    const mc_filter *f = &ps->scene.filter;
    double r = f->radius[k];
    switch (f->kind) {
    case MC_FILTER_GAUSSIAN:
        return gaussian_1d(o, f->sigma, r, ps->filter_cut[k]);
    case MC_FILTER_MITCHELL:
        return fabs(o) <= r ? mitchell_1d(2.0 * o / r, f->b, f->c) : 0.0;
    case MC_FILTER_BOX:
    default:
        return fabs(o) <= r ? 1.0 : 0.0;
    }
}

enum { FILTER_BINS_PER_UNIT = 64, FILTER_SUBSAMPLES = 8, FILTER_SIMPSON = 4096 };

mc_status mc_pixel_filter_init(mc_pixel_scene *ps, mc_error *err)
{
    const mc_filter *f = &ps->scene.filter;
    for (int k = 0; k < 2; k++) {
        double r = f->radius[k];
        ps->filter_integral[k] = 2.0 * r;
        if (f->kind == MC_FILTER_GAUSSIAN)
            ps->filter_cut[k] = exp(-r * r / (2 * f->sigma * f->sigma));
        if (f->kind == MC_FILTER_BOX || !(r > 0))
            continue;
        /* Simpson's rule over [-r, r] with an even count divisible by 4, so the
         * knots of Mitchell's cubic pieces (0, +-r/2) are nodes: exact for it. */
        double h = 2.0 * r / FILTER_SIMPSON, sum = 0.0;
        for (int i = 0; i <= FILTER_SIMPSON; i++) {
            double w = (i == 0 || i == FILTER_SIMPSON) ? 1 : (i % 2 ? 4 : 2);
            sum += w * filter_1d(ps, k, -r + h * i);
        }
        ps->filter_integral[k] = sum * h / 3.0;
        if (!(ps->filter_integral[k] > 0))
            return mc_error_set(err, MC_EUSAGE, "%s: the pixel filter integrates to %g",
                                ps->scene.name, ps->filter_integral[k]);
        /* The table of |f|: each bin the mean of a few samples, floored at a
         * small fraction of the peak so that the density is positive wherever
         * f may be non-zero. */
        size_t bins = (size_t)fmax(32.0, ceil(FILTER_BINS_PER_UNIT * 2.0 * r));
        double *w = malloc(bins * sizeof *w), peak = 0.0;
        if (!w)
            return mc_error_set(err, MC_EIO, "out of memory");
        for (size_t b = 0; b < bins; b++) {
            double acc = 0.0;
            for (int s = 0; s < FILTER_SUBSAMPLES; s++)
                acc += fabs(filter_1d(ps, k, -r + 2 * r * (b + (s + 0.5) / FILTER_SUBSAMPLES) / bins));
            w[b] = acc / FILTER_SUBSAMPLES;
            peak = fmax(peak, w[b]);
        }
        for (size_t b = 0; b < bins; b++)
            w[b] = fmax(w[b], 1e-3 * peak);
        int rc = mc_alias_table_init(&ps->filter_table[k], w, bins);
        free(w);
        if (rc != 0)
            return mc_error_set(err, MC_EIO, "out of memory");
    }
    return MC_OK;
}

void mc_pixel_filter_free(mc_pixel_scene *ps)
{
    for (int k = 0; k < 2; k++)
        mc_alias_table_free(&ps->filter_table[k]);
}

/* The film offset along axis k from u under a tabulated filter (gaussian,
 * mitchell), and its weight f / (p int f). */
static double filter_sample_table(const mc_pixel_scene *ps, int k, double u, double *weight)
{
    double r = ps->scene.filter.radius[k];
    /* A bin by the alias table, then uniformly within it. */
    const mc_alias_table *t = &ps->filter_table[k];
    double pmf, v;
    size_t bin = mc_alias_table_sample(t, u, &pmf, &v);
    double width = 2.0 * r / (double)t->n;
    double o = -r + width * ((double)bin + v);
    *weight = filter_1d(ps, k, o) * width / (pmf * ps->filter_integral[k]);
    return o;
}

/* The film offset along axis k from u, and its weight f / (p int f): a box
 * (weight 1) and a zero radius here, inline, the tables apart. */
static inline double filter_sample(const mc_pixel_scene *ps, int k, double u, double *weight)
{
    const mc_filter *f = &ps->scene.filter;
    double r = f->radius[k];
    if (!(r > 0)) {
        *weight = 1.0;
        return 0.0;
    }
    if (f->kind == MC_FILTER_BOX) {
        *weight = 1.0;
        return -r + 2.0 * r * u;
    }
    return filter_sample_table(ps, k, u, weight);
}

/* ---- camera rays ----------------------------------------------------------- */

/* The shutter fraction of a time: where it lies in TransformTimes, clamped. */
static double shutter_fraction(const mc_scene *s, double t)
{
    double span = s->time_end - s->time_start;
    return span > 0 ? mc_clamp((t - s->time_start) / span, 0.0, 1.0) : 0.0;
}

void mc_pixel_camera_ray(const mc_pixel_scene *ps, unsigned effects, int x, int y, const double *u,
                         mc_vec3 *org, mc_vec3 *dir, double *weight, double *time)
{
    const mc_camera *cam = &ps->scene.camera;
    double ox = 0.0, oy = 0.0, wx = 1.0, wy = 1.0;
    int k = 0;
    if (effects & MC_EFFECT_ANTIALIASING) {
        ox = filter_sample(ps, 0, u[k], &wx);
        oy = filter_sample(ps, 1, u[k + 1], &wy);
        k += 2;
    }
    double px = x + 0.5 + ox, py = y + 0.5 + oy;
    double sx = ps->screen[0] + px / ps->scene.xres * ps->screen_span[0];
    double sy = ps->screen[3] - py / ps->scene.yres * ps->screen_span[1];
    mc_vec3 d = mc_vec3_make(sx * ps->tan_half_fov, sy * ps->tan_half_fov, 1.0);
    /* A pinhole ray leaves the camera-space origin, whose world image is the
     * scene's constant (the same numbers as transforming (0, 0, 0) here). */
    mc_vec3 o = mc_vec3_make(0, 0, 0), wo = ps->pinhole[0];
    bool lens = effects & MC_EFFECT_DEPTH_OF_FIELD;
    if (lens) {
        mc_vec2 disk = mc_sample_disk_concentric((mc_vec2){u[k], u[k + 1]});
        /* The pinhole ray (d.z = 1) reaches the focal plane at d * focal_distance. */
        mc_vec3 focus = mc_vec3_scale(d, cam->focal_distance);
        o = mc_vec3_make(cam->lens_radius * disk.x, cam->lens_radius * disk.y, 0.0);
        d = mc_vec3_sub(focus, o);
        wo = mc_transform_point(&cam->camera_to_world, o);
        k += 2;
    }
    double s = ps->shutter_static;
    if (effects & MC_EFFECT_MOTION_BLUR)
        s = shutter_fraction(&ps->scene,
                             cam->shutter_open + u[k] * (cam->shutter_close - cam->shutter_open));
    mc_vec3 wd = mc_transform_vector(&cam->camera_to_world, d);
    if (cam->moving && s > 0) {
        mc_vec3 wo1 = lens ? mc_transform_point(&cam->camera_to_world1, o) : ps->pinhole[1];
        mc_vec3 wd1 = mc_transform_vector(&cam->camera_to_world1, mc_vec3_normalize(d));
        wo = mc_vec3_add(mc_vec3_scale(wo, 1.0 - s), mc_vec3_scale(wo1, s));
        wd = mc_vec3_add(mc_vec3_scale(mc_vec3_normalize(wd), 1.0 - s), mc_vec3_scale(wd1, s));
    }
    *org = wo;
    *dir = mc_vec3_normalize(wd);
    *weight = wx * wy;
    *time = s;
}

/* The context of a camera ray along dir that hit `hit`. */
static void context_of_hit(const mc_pixel_scene *ps, const mc_rt_hit *hit, mc_vec3 dir,
                           double time, mc_pixel_ctx *ctx)
{
    ctx->p = hit->p;
    ctx->wo = mc_vec3_neg(dir);
    /* Materials are two-sided: shade the side the camera sees, about ns
     * (render.h: pbrt-v4's BxDFs mirror wo into the shading hemisphere). */
    ctx->ng = mc_vec3_dot(hit->n, ctx->wo) < 0 ? mc_vec3_neg(hit->n) : hit->n;
    ctx->ns = mc_vec3_dot(hit->ns, ctx->wo) < 0 ? mc_vec3_neg(hit->ns) : hit->ns;
    mc_onb_from_normal(ctx->ns, &ctx->st, &ctx->sb);
    mc_rt_offset_both(ctx->p, ctx->ng, ctx->origin, ctx->origin_back);
    ctx->shape = hit->shape;
    ctx->prim = hit->prim;
    const mc_shape *sh = &ps->scene.shapes[hit->shape];
    ctx->material = sh->material;
    const mc_material *m = &ps->scene.materials[ctx->material];
    if (m->textured)
        mc_material_at(&ps->scene, m, mc_shape_uv(sh, hit->prim, hit->b1, hit->b2, hit->p, time),
                       &ctx->mat);
    else
        ctx->mat = *m;
    ctx->emitter = mc_lights_emitter_of(&ps->lights, hit->shape, hit->prim);
}

bool mc_pixel_first_hit(const mc_pixel_scene *ps, mc_vec3 org, mc_vec3 dir, double weight,
                        double time, mc_pixel_ctx *ctx, mc_counters *counters)
{
    float o[3] = {(float)org.x, (float)org.y, (float)org.z};
    mc_rt_hit hit;
    counters->rays_camera++;
    ctx->wo = mc_vec3_neg(dir); /* also when it escapes: the environment seen */
    if (!mc_rt_intersect_at(&ps->rt, false, o, dir, INFINITY, time, &hit))
        return false;
    context_of_hit(ps, &hit, dir, time, ctx);
    ctx->weight = weight;
    ctx->time = time;
    return true;
}

void mc_pixel_first_hits(const mc_pixel_scene *ps, unsigned effects, int x, int y,
                         const double *u, size_t stride, size_t count, void *ctxs, bool *hit,
                         mc_counters *counters)
{
    mc_rt_camera_ray rays[MC_MAX_OUTER_BATCH];
    mc_rt_hit hits[MC_MAX_OUTER_BATCH];
    for (size_t start = 0; start < count; start += MC_MAX_OUTER_BATCH) {
        size_t m = count - start < MC_MAX_OUTER_BATCH ? count - start : MC_MAX_OUTER_BATCH;
        for (size_t i = 0; i < m; i++) {
            mc_pixel_ctx *c = (mc_pixel_ctx *)((char *)ctxs + (start + i) * MC_MAX_CTX);
            mc_vec3 org;
            mc_pixel_camera_ray(ps, effects, x, y, u + (start + i) * stride, &org, &rays[i].dir,
                                &c->weight, &c->time);
            rays[i].org[0] = (float)org.x, rays[i].org[1] = (float)org.y;
            rays[i].org[2] = (float)org.z;
            rays[i].time = c->time;
            c->wo = mc_vec3_neg(rays[i].dir); /* also when it escapes */
        }
        counters->rays_camera += m;
        mc_rt_intersect_many(&ps->rt, m, rays, hits, hit + start);
        for (size_t i = 0; i < m; i++)
            if (hit[start + i]) {
                mc_pixel_ctx *c = (mc_pixel_ctx *)((char *)ctxs + (start + i) * MC_MAX_CTX);
                context_of_hit(ps, &hits[i], rays[i].dir, c->time, c);
            }
    }
}

void mc_pixel_term_rgb(const mc_pixel_scene *ps, const mc_pixel_ctx *ctx, double rgb[3],
                       mc_counters *counters)
{
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    if (ctx->emitter >= 0) {
        const mc_emitter *e = &ps->lights.emitters[ctx->emitter];
        if (e->twosided || mc_vec3_dot(mc_emitter_normal(e, ctx->p), ctx->wo) > 0)
            for (int c = 0; c < 3; c++)
                rgb[c] += e->L[c];
    }
    const mc_material *m = &ctx->mat;
    for (size_t i = 0; i < ps->scene.n_point_lights; i++) {
        const mc_point_light *pl = &ps->scene.point_lights[i];
        mc_vec3 wi;
        double dist, e[3];
        if (!mc_delta_light_incident(pl, ctx->p, &wi, &dist, e))
            continue;
        double cos_s = mc_vec3_dot(ctx->ns, wi);
        if (cos_s <= 0)
            continue;
        double f[3];
        mc_brdf_eval(m, ctx->ns, ctx->wo, wi, f);
        if (f[0] == 0 && f[1] == 0 && f[2] == 0)
            continue;
        if ((ps->effects & MC_EFFECT_OCCLUDERS) &&
            mc_pixel_shadow_needed(ps, ctx->shape, ps->scene.n_shapes + i)) {
            /* A distant light's shadow ray ends beyond everything. */
            mc_vec3 y = pl->kind == MC_DELTA_DISTANT
                            ? mc_vec3_add(ctx->p, mc_vec3_scale(wi, ps->far))
                            : pl->position;
            float target[3] = {(float)y.x, (float)y.y, (float)y.z};
            counters->rays_shadow++;
            if (mc_rt_occluded_at(&ps->rt, mc_pixel_origin(ctx, wi), target, ctx->time))
                continue;
        }
        for (int c = 0; c < 3; c++)
            rgb[c] += f[c] * e[c] * cos_s;
    }
}
