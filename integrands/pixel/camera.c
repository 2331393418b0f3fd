/* camera.c: camera rays, the pixel filter, the first hit and the outer term
 * (render.h; pbrt-v4's PerspectiveCamera and FilterSampler). */
#include "integrands/pixel/render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/exp.h"
#include "integrands/pixel/brdf.h"
#include "integrands/pixel/texture.h"
#include "integrands/pixel/transform.h"

/* ---- the pixel filter ----------------------------------------------------- */

/* pbrt-v4's Gaussian, g(x) - g(radius) and 0 beyond, without g's constant
 * factor (the weight f / (p int f) does not see it); cut = exp(-r^2/(2 s^2)).
 * In three steps, the exponent, its exp and the rest, so that film_offsets
 * runs each over a block of rows. */
static double gaussian_exponent(double x, double sigma) { return -x * x / (2 * sigma * sigma); }
static double gaussian_of_exp(double x, double e, double radius, double cut)
{
    /* max(0, e - cut) by a comparison, not fmax, which is a libm call on
     * x86-64: the same number, e - cut being never -0 (e >= +0, x - x = +0);
     * the choices by bit masks, so that film_offsets' loop vectorizes */
    double g = e - cut;
    return mc_select((fabs(x) < radius) & (g > 0), g, 0.0);
}
static double gaussian_1d(double x, double sigma, double radius, double cut)
{
    return gaussian_of_exp(x, mc_exp(gaussian_exponent(x, sigma)), radius, cut);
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
            ps->filter_cut[k] = mc_exp(gaussian_exponent(r, f->sigma));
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

/* ---- camera rays ----------------------------------------------------------- */

/* The camera rays of a block of rows are made in stages over the rows, each
 * stage a loop of its own over arrays (structure of arrays): the rows' chains
 * of long latency (divisions, square roots, exp calls) are independent, so a
 * loop of one stage overlaps them across rows, and the element-wise stages
 * vectorize: SSE2 two rows at a time, and camera_rays has an AVX2 clone
 * (runtime dispatch, as core/rng.c), in which the lens's concentric map
 * vectorizes too (its bit-mask selects need 64-bit lane blends, which SSE2
 * lacks). Vector and scalar IEEE operations round alike and nothing is
 * contracted into FMA (ISO C mode; AVX2 brings no FMA), so every row gets the
 * same bits as a block of one, which is what mc_pixel_camera_ray is
 * (tests/test_pixel_effects.c checks it). dof-spheres (gaussian filter, thin
 * lens) at spp 256 -m 2 -t 1, medians of 11 runs: 212 ns a sample before,
 * 195 with the stages and the branchless selects of the filter table and the
 * concentric map (mc_select), 175 with the AVX2 clone; then (medians of 9,
 * 157 ns at the start) 146 with the alias table inline, the last normalize
 * vectorized and the gaussian's exp by core/exp.h, vectorized too. */
enum { CAMERA_BLOCK = MC_MAX_OUTER_BATCH };

typedef struct camera_block {
    double u[5][CAMERA_BLOCK];      /* the outer numbers, a column per dimension */
    double film[2][CAMERA_BLOCK];   /* the film offset per axis */
    double weight[2][CAMERA_BLOCK]; /* its filter weight per axis */
    double pmf[CAMERA_BLOCK];       /* the filter table's pmf of the offset's bin */
    double time[CAMERA_BLOCK];      /* the shutter fraction */
    double o[3][CAMERA_BLOCK];      /* the camera-space origin */
    double d[3][CAMERA_BLOCK];      /* the camera-space direction */
    double wo[3][CAMERA_BLOCK];     /* the world origin */
    double wd[3][CAMERA_BLOCK];     /* the world direction, unit at the end */
} camera_block;

/* The film offsets along axis k from the column u of count rows, and their
 * weights f / (p int f): a box samples uniformly (weight 1), gaussian and
 * mitchell by their table, a bin by the alias table, then uniformly within it. */
__attribute__((always_inline)) static inline void film_offsets(const mc_pixel_scene *ps, int k,
                                                               const double *u, size_t count,
                                                               double *offset, double *weight,
                                                               double *pmf)
{
    const mc_filter *f = &ps->scene.filter;
    double r = f->radius[k];
    if (!(r > 0)) {
        for (size_t i = 0; i < count; i++)
            offset[i] = 0.0, weight[i] = 1.0;
        return;
    }
    if (f->kind == MC_FILTER_BOX) {
        for (size_t i = 0; i < count; i++)
            offset[i] = -r + 2.0 * r * u[i], weight[i] = 1.0;
        return;
    }
    const mc_alias_table *t = &ps->filter_table[k];
    double width = 2.0 * r / (double)t->n;
    for (size_t i = 0; i < count; i++) {
        double v;
        size_t bin = mc_alias_table_sample(t, u[i], &pmf[i], &v);
        offset[i] = -r + width * ((double)bin + v);
    }
    if (f->kind == MC_FILTER_GAUSSIAN) {
        for (size_t i = 0; i < count; i++)
            weight[i] = gaussian_exponent(offset[i], f->sigma);
        for (size_t i = 0; i < count; i++)
            weight[i] = mc_exp(weight[i]);
        for (size_t i = 0; i < count; i++)
            weight[i] = gaussian_of_exp(offset[i], weight[i], r, ps->filter_cut[k]);
    } else
        for (size_t i = 0; i < count; i++)
            weight[i] = filter_1d(ps, k, offset[i]);
    double integral = ps->filter_integral[k];
    for (size_t i = 0; i < count; i++)
        weight[i] = weight[i] * width / (pmf[i] * integral);
}

/* The shutter fraction of a time: where it lies in TransformTimes, clamped. */
static double shutter_fraction(const mc_scene *s, double t)
{
    double span = s->time_end - s->time_start;
    return span > 0 ? mc_clamp((t - s->time_start) / span, 0.0, 1.0) : 0.0;
}

/* The camera rays of count (<= CAMERA_BLOCK) rows of u, stride apart, row i
 * in pixel (x[i], y[i]), into b->wo, b->wd, b->weight[0] (the filter weight)
 * and b->time. */
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void camera_rays(const mc_pixel_scene *ps, unsigned effects, const int *x, const int *y,
                        const double *u, size_t stride, size_t count, camera_block *b)
{
    const mc_camera *cam = &ps->scene.camera;
    bool film = effects & MC_EFFECT_ANTIALIASING, lens = effects & MC_EFFECT_DEPTH_OF_FIELD,
         motion = effects & MC_EFFECT_MOTION_BLUR;
    int dims = 2 * film + 2 * lens + motion;
    for (int j = 0; j < dims; j++)
        for (size_t i = 0; i < count; i++)
            b->u[j][i] = u[i * stride + (size_t)j];
    int k = 0;
    if (film) {
        for (int a = 0; a < 2; a++)
            film_offsets(ps, a, b->u[a], count, b->film[a], b->weight[a], b->pmf);
        for (size_t i = 0; i < count; i++)
            b->weight[0][i] *= b->weight[1][i];
        k += 2;
    } else
        for (size_t i = 0; i < count; i++)
            b->film[0][i] = b->film[1][i] = 0.0, b->weight[0][i] = 1.0;

    for (size_t i = 0; i < count; i++) {
        double px = x[i] + 0.5 + b->film[0][i], py = y[i] + 0.5 + b->film[1][i];
        double sx = ps->screen[0] + px / ps->scene.xres * ps->screen_span[0];
        double sy = ps->screen[3] - py / ps->scene.yres * ps->screen_span[1];
        b->d[0][i] = sx * ps->tan_half_fov, b->d[1][i] = sy * ps->tan_half_fov, b->d[2][i] = 1.0;
    }
    if (lens) {
        const double *restrict u0 = b->u[k], *restrict u1 = b->u[k + 1];
        double *restrict ox = b->o[0], *restrict oy = b->o[1], lens_radius = cam->lens_radius;
        for (size_t i = 0; i < count; i++) {
            mc_vec2 disk = mc_disk_concentric((mc_vec2){u0[i], u1[i]});
            ox[i] = lens_radius * disk.x, oy[i] = lens_radius * disk.y;
        }
        for (size_t i = 0; i < count; i++)
            b->o[2][i] = 0.0;
        /* The pinhole ray (d.z = 1) reaches the focal plane at d * focal_distance. */
        for (size_t i = 0; i < count; i++) {
            mc_vec3 o = {b->o[0][i], b->o[1][i], b->o[2][i]};
            mc_vec3 focus = mc_vec3_scale(mc_vec3_make(b->d[0][i], b->d[1][i], b->d[2][i]),
                                          cam->focal_distance);
            mc_vec3 d = mc_vec3_sub(focus, o), wo = mc_transform_point(&cam->camera_to_world, o);
            b->d[0][i] = d.x, b->d[1][i] = d.y, b->d[2][i] = d.z;
            b->wo[0][i] = wo.x, b->wo[1][i] = wo.y, b->wo[2][i] = wo.z;
        }
        k += 2;
    } else
        /* A pinhole ray leaves the camera-space origin, whose world image is
         * the scene's constant (the same numbers as transforming (0, 0, 0)). */
        for (size_t i = 0; i < count; i++)
            b->wo[0][i] = ps->pinhole[0].x, b->wo[1][i] = ps->pinhole[0].y,
            b->wo[2][i] = ps->pinhole[0].z;

    for (size_t i = 0; i < count; i++)
        b->time[i] = motion ? shutter_fraction(&ps->scene, cam->shutter_open +
                                                               b->u[k][i] * (cam->shutter_close -
                                                                             cam->shutter_open))
                            : ps->shutter_static;
    for (size_t i = 0; i < count; i++) {
        mc_vec3 wd = mc_transform_vector(&cam->camera_to_world,
                                         mc_vec3_make(b->d[0][i], b->d[1][i], b->d[2][i]));
        b->wd[0][i] = wd.x, b->wd[1][i] = wd.y, b->wd[2][i] = wd.z;
    }
    if (cam->moving)
        for (size_t i = 0; i < count; i++) {
            double s = b->time[i];
            if (!(s > 0))
                continue;
            mc_vec3 o = lens ? mc_vec3_make(b->o[0][i], b->o[1][i], b->o[2][i])
                             : mc_vec3_make(0, 0, 0);
            mc_vec3 d = mc_vec3_make(b->d[0][i], b->d[1][i], b->d[2][i]);
            mc_vec3 wo = mc_vec3_make(b->wo[0][i], b->wo[1][i], b->wo[2][i]);
            mc_vec3 wd = mc_vec3_make(b->wd[0][i], b->wd[1][i], b->wd[2][i]);
            mc_vec3 wo1 = lens ? mc_transform_point(&cam->camera_to_world1, o) : ps->pinhole[1];
            mc_vec3 wd1 = mc_transform_vector(&cam->camera_to_world1, mc_vec3_normalize(d));
            wo = mc_vec3_add(mc_vec3_scale(wo, 1.0 - s), mc_vec3_scale(wo1, s));
            wd = mc_vec3_add(mc_vec3_scale(mc_vec3_normalize(wd), 1.0 - s), mc_vec3_scale(wd1, s));
            b->wo[0][i] = wo.x, b->wo[1][i] = wo.y, b->wo[2][i] = wo.z;
            b->wd[0][i] = wd.x, b->wd[1][i] = wd.y, b->wd[2][i] = wd.z;
        }
    /* mc_vec3_normalize, its branch as a select (the zero vector is scaled
     * by 1), so that the loop vectorizes: the same numbers. */
    double *restrict dx = b->wd[0], *restrict dy = b->wd[1], *restrict dz = b->wd[2];
    for (size_t i = 0; i < count; i++) {
        double len = sqrt(dx[i] * dx[i] + dy[i] * dy[i] + dz[i] * dz[i]);
        double inv = mc_select(len > 0, 1.0 / len, 1.0);
        dx[i] *= inv, dy[i] *= inv, dz[i] *= inv;
    }
}

void mc_pixel_camera_ray(const mc_pixel_scene *ps, unsigned effects, int x, int y, const double *u,
                         mc_vec3 *org, mc_vec3 *dir, double *weight, double *time)
{
    camera_block b;
    camera_rays(ps, effects, &x, &y, u, 0, 1, &b);
    *org = mc_vec3_make(b.wo[0][0], b.wo[1][0], b.wo[2][0]);
    *dir = mc_vec3_make(b.wd[0][0], b.wd[1][0], b.wd[2][0]);
    *weight = b.weight[0][0];
    *time = b.time[0];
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

void mc_pixel_first_hits(const mc_pixel_scene *ps, unsigned effects, const int *x, const int *y,
                         const double *u, size_t stride, size_t count, void *ctxs, bool *hit,
                         mc_counters *counters)
{
    mc_rt_camera_ray rays[MC_MAX_OUTER_BATCH];
    mc_rt_hit hits[MC_MAX_OUTER_BATCH];
    camera_block b;
    for (size_t start = 0; start < count; start += MC_MAX_OUTER_BATCH) {
        size_t m = count - start < MC_MAX_OUTER_BATCH ? count - start : MC_MAX_OUTER_BATCH;
        camera_rays(ps, effects, x + start, y + start, u + start * stride, stride, m, &b);
        for (size_t i = 0; i < m; i++) {
            mc_pixel_ctx *c = (mc_pixel_ctx *)((char *)ctxs + (start + i) * MC_MAX_CTX);
            rays[i].dir = mc_vec3_make(b.wd[0][i], b.wd[1][i], b.wd[2][i]);
            rays[i].org[0] = (float)b.wo[0][i], rays[i].org[1] = (float)b.wo[1][i];
            rays[i].org[2] = (float)b.wo[2][i];
            rays[i].time = c->time = b.time[i];
            c->weight = b.weight[0][i];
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

void mc_pixel_terms_rgb(const mc_pixel_scene *ps, const void *ctxs, const bool *hit,
                        size_t count, double (*rgb)[3], mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        const mc_pixel_ctx *ctx = (const mc_pixel_ctx *)((const char *)ctxs + i * MC_MAX_CTX);
        rgb[i][0] = rgb[i][1] = rgb[i][2] = 0.0;
        if (!hit[i] || ctx->emitter < 0)
            continue;
        const mc_emitter *e = &ps->lights.emitters[ctx->emitter];
        if (e->twosided || mc_vec3_dot(mc_emitter_normal(e, ctx->p), ctx->wo) > 0)
            for (int c = 0; c < 3; c++)
                rgb[i][c] += e->L[c];
    }
    /* Light by light, so each row still sums its lights in their order. */
    for (size_t l = 0; l < ps->scene.n_point_lights; l++) {
        const mc_point_light *pl = &ps->scene.point_lights[l];
        mc_rt_segment segments[MC_MAX_OUTER_BATCH];
        double shadowed[MC_MAX_OUTER_BATCH][3]; /* the term of each, unless blocked */
        size_t which[MC_MAX_OUTER_BATCH], rays = 0;
        for (size_t i = 0; i < count; i++) {
            if (!hit[i])
                continue;
            const mc_pixel_ctx *ctx = (const mc_pixel_ctx *)((const char *)ctxs + i * MC_MAX_CTX);
            mc_vec3 wi;
            double dist, e[3];
            if (!mc_delta_light_incident(pl, ctx->p, &wi, &dist, e))
                continue;
            double cos_s = mc_vec3_dot(ctx->ns, wi);
            if (cos_s <= 0)
                continue;
            double f[3];
            mc_brdf_eval(&ctx->mat, ctx->ns, ctx->wo, wi, f);
            if (f[0] == 0 && f[1] == 0 && f[2] == 0)
                continue;
            double term[3];
            for (int c = 0; c < 3; c++)
                term[c] = f[c] * e[c] * cos_s;
            if (!(ps->effects & MC_EFFECT_OCCLUDERS) ||
                !mc_pixel_shadow_needed(ps, ctx->shape, ps->scene.n_shapes + l)) {
                for (int c = 0; c < 3; c++)
                    rgb[i][c] += term[c];
                continue;
            }
            /* A distant light's shadow ray ends beyond everything. */
            mc_vec3 y = pl->kind == MC_DELTA_DISTANT
                            ? mc_vec3_add(ctx->p, mc_vec3_scale(wi, ps->far))
                            : pl->position;
            mc_rt_segment *g = &segments[rays];
            memcpy(g->org, mc_pixel_origin(ctx, wi), sizeof g->org);
            g->target[0] = (float)y.x, g->target[1] = (float)y.y, g->target[2] = (float)y.z;
            g->time = ctx->time;
            memcpy(shadowed[rays], term, sizeof term);
            which[rays++] = i;
        }
        bool blocked[MC_MAX_OUTER_BATCH];
        counters->rays_shadow += rays;
        mc_rt_occluded_many(&ps->rt, rays, segments, blocked);
        for (size_t j = 0; j < rays; j++)
            if (!blocked[j])
                for (int c = 0; c < 3; c++)
                    rgb[which[j]][c] += shadowed[j][c];
    }
}
