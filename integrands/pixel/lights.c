/* lights.c: emitters, their sampling, and Lambert's formula (lights.h). */
#include "integrands/pixel/lights.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "integrands/pixel/light_sampler.h"
#include "integrands/pixel/rt.h"

static const double pi = 3.14159265358979323846;

const double mc_channel_weights[MC_N_CHANNELS][3] = {
    {0.2126, 0.7152, 0.0722}, /* Rec. 709 luminance */
    {1, 0, 0},
    {0, 1, 0},
    {0, 0, 1},
};
const char *const mc_channel_names[MC_N_CHANNELS + 1] = {"y", "r", "g", "b", NULL};

static double weighted(const double w[3], const double v[3])
{
    return w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
}

static void fill_emitter(mc_emitter *e, const mc_scene *scene, int shape, int prim)
{
    const mc_shape *s = &scene->shapes[shape];
    const mc_area_light *al = &scene->area_lights[s->area_light];
    memset(e, 0, sizeof *e);
    e->kind = s->kind;
    e->shape = shape;
    e->prim = prim;
    memcpy(e->L, al->L, sizeof e->L);
    e->twosided = al->twosided;
    switch (s->kind) {
    case MC_SHAPE_MESH: {
        const uint32_t *idx = s->indices + 3 * (size_t)prim;
        for (int k = 0; k < 3; k++)
            e->v[k] = mc_vec3_make(s->p0[3 * idx[k]], s->p0[3 * idx[k] + 1], s->p0[3 * idx[k] + 2]);
        e->area = mc_triangle_area(e->v[0], e->v[1], e->v[2]);
        e->n = mc_rt_shape_normal(scene, shape, prim, e->v[0], 0.0);
        break;
    }
    case MC_SHAPE_SPHERE:
        e->center = s->center0;
        e->radius = s->radius;
        e->area = 4.0 * pi * s->radius * s->radius;
        e->reverse = s->reverse_orientation;
        break;
    case MC_SHAPE_DISK:
        e->center = s->center0;
        e->radius = s->radius;
        e->area = pi * s->radius * s->radius;
        e->n = mc_rt_shape_normal(scene, shape, 0, s->center0, 0.0);
        break;
    }
}

/* The power of emitter e in channel c: L_c area pi, twice for two sides;
 * 0 where it is not a finite positive number. */
static double emitter_power(const mc_emitter *e, int c)
{
    double phi = weighted(mc_channel_weights[c], e->L) * e->area * pi * (e->twosided ? 2 : 1);
    return phi > 0 && isfinite(phi) ? phi : 0.0;
}

mc_status mc_lights_init(mc_lights *lights, const mc_scene *scene, mc_error *err)
{
    memset(lights, 0, sizeof *lights);
    size_t count = 0;
    lights->shape_first = malloc((scene->n_shapes + 1) * sizeof *lights->shape_first);
    if (!lights->shape_first)
        return mc_error_set(err, MC_EIO, "out of memory");
    for (size_t i = 0; i < scene->n_shapes; i++) {
        const mc_shape *s = &scene->shapes[i];
        lights->shape_first[i] = -1;
        if (s->area_light < 0)
            continue;
        if ((size_t)s->area_light >= scene->n_area_lights) {
            mc_lights_free(lights);
            return mc_error_set(err, MC_EUSAGE, "shape %zu names area light %d of %zu", i,
                                s->area_light, scene->n_area_lights);
        }
        lights->shape_first[i] = (int)count;
        count += s->kind == MC_SHAPE_MESH ? s->n_triangles : 1;
    }
    if (count > (size_t)1 << 30) {
        mc_lights_free(lights);
        return mc_error_set(err, MC_EUSAGE, "too many emitting primitives (%zu)", count);
    }
    lights->n = count;
    if (count == 0)
        return MC_OK;
    lights->emitters = calloc(count, sizeof *lights->emitters);
    double *power = malloc(count * sizeof *power);
    if (!lights->emitters || !power) {
        free(power);
        mc_lights_free(lights);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    for (size_t i = 0; i < scene->n_shapes; i++) {
        int first = lights->shape_first[i];
        if (first < 0)
            continue;
        size_t prims = scene->shapes[i].kind == MC_SHAPE_MESH ? scene->shapes[i].n_triangles : 1;
        for (size_t k = 0; k < prims; k++)
            fill_emitter(&lights->emitters[(size_t)first + k], scene, (int)i, (int)k);
        lights->has_sphere |= scene->shapes[i].kind == MC_SHAPE_SPHERE;
    }
    /* One choice for every channel: the mean of the R, G and B power
     * distributions, each normalized, so that a channel's emitters get at
     * least a third of what that channel's power alone would give them (a
     * defensive mixture: Hesterberg, "Weighted Average Importance Sampling
     * and Defensive Mixture Distributions", Technometrics 1995), and no
     * channel starves. */
    for (size_t i = 0; i < count; i++)
        power[i] = 0.0;
    bool any = false;
    for (int c = MC_CHANNEL_R; c <= MC_CHANNEL_B; c++) {
        double total = 0.0;
        for (size_t i = 0; i < count; i++)
            total += emitter_power(&lights->emitters[i], c);
        if (!(total > 0) || !isfinite(total))
            continue; /* no power in this channel: its direct light is 0 */
        any = true;
        for (size_t i = 0; i < count; i++)
            power[i] += emitter_power(&lights->emitters[i], c) / total;
    }
    /* No power at all: choose by area, so that the light technique stays a
     * density. */
    if (!any)
        for (size_t i = 0; i < count; i++)
            power[i] = lights->emitters[i].area;
    if (mc_alias_table_init(&lights->choose, power, count) != 0) {
        free(power);
        mc_lights_free(lights);
        return mc_error_set(err, MC_EUSAGE, "the area lights have no area to sample");
    }
    free(power);
    mc_status s = mc_light_bvh_build(lights->emitters, lights->choose.pmf, count, &lights->bvh, err);
    if (s)
        mc_lights_free(lights);
    return s;
}

void mc_lights_free(mc_lights *lights)
{
    if (lights->n > 0)
        mc_alias_table_free(&lights->choose);
    mc_light_bvh_free(lights->bvh);
    free(lights->emitters);
    free(lights->shape_first);
    memset(lights, 0, sizeof *lights);
}

double mc_emitter_radiance(const mc_emitter *e, mc_vec3 y, mc_vec3 w, const double weights[3])
{
    if (!e->twosided && mc_vec3_dot(mc_emitter_normal(e, y), w) <= 0)
        return 0.0;
    return weighted(weights, e->L);
}

mc_vec3 mc_emitter_sample_area(const mc_emitter *e, mc_vec2 u)
{
    switch (e->kind) {
    case MC_SHAPE_MESH:
        return mc_sample_triangle(u, e->v[0], e->v[1], e->v[2]);
    case MC_SHAPE_SPHERE:
        return mc_vec3_add(e->center, mc_vec3_scale(mc_sample_sphere(u), e->radius));
    case MC_SHAPE_DISK:
    default: {
        mc_vec2 d = mc_sample_disk_concentric(u);
        mc_vec3 t, b;
        mc_onb_from_normal(e->n, &t, &b);
        return mc_vec3_add(e->center, mc_vec3_combine(t, d.x * e->radius, b, d.y * e->radius,
                                                      e->n, 0.0));
    }
    }
}

mc_vec3 mc_emitter_sample_cone(const mc_emitter *e, mc_vec3 x, mc_vec2 u, mc_vec3 *y, double *pdf)
{
    mc_vec3 w = mc_sample_sphere_cone(u, e->center, e->radius, x, pdf);
    /* Where the direction meets the sphere: the nearest root ahead of x (the
     * exit point from inside). A direction on the cone's rim may miss by
     * rounding; then the sphere's point nearest the ray stands in. */
    mc_vec3 f = mc_vec3_sub(x, e->center);
    double b = -mc_vec3_dot(f, w);
    mc_vec3 l = mc_vec3_add(f, mc_vec3_scale(w, b));
    double r2 = e->radius * e->radius;
    double disc = r2 - mc_vec3_dot(l, l);
    if (disc > 0) {
        double q = b + copysign(sqrt(disc), b);
        double c = mc_vec3_dot(f, f) - r2;
        double t0 = q != 0 ? c / q : 0.0, t1 = q;
        double t = fmin(t0, t1) > 0 ? fmin(t0, t1) : fmax(t0, t1);
        *y = mc_vec3_add(x, mc_vec3_scale(w, t));
    } else {
        *y = mc_vec3_add(e->center, mc_vec3_scale(mc_vec3_normalize(l), e->radius));
    }
    return w;
}

double mc_emitter_cone_density(const mc_emitter *e, mc_vec3 x)
{
    mc_vec3 axis = mc_vec3_normalize(mc_vec3_sub(e->center, x));
    return mc_sphere_cone_pdf(axis, e->center, e->radius, x);
}

double mc_smoothstep(double x, double a, double b)
{
    if (a == b)
        return x < a ? 0.0 : 1.0;
    double t = fmin(fmax((x - a) / (b - a), 0.0), 1.0);
    return t * t * (3.0 - 2.0 * t);
}

bool mc_delta_light_incident(const mc_point_light *l, mc_vec3 p, mc_vec3 *wi, double *dist,
                             double e[3])
{
    double k = 1.0;
    if (l->kind == MC_DELTA_DISTANT) {
        *wi = l->dir;
        *dist = INFINITY;
    } else {
        mc_vec3 d = mc_vec3_sub(l->position, p);
        double dist2 = mc_vec3_dot(d, d);
        if (!(dist2 > 0))
            return false;
        *dist = sqrt(dist2);
        *wi = mc_vec3_scale(d, 1.0 / *dist);
        k = 1.0 / dist2;
        if (l->kind == MC_DELTA_SPOT)
            k *= mc_smoothstep(-mc_vec3_dot(l->dir, *wi), l->cos_end, l->cos_start);
    }
    bool nonzero = false;
    for (int c = 0; c < 3; c++) {
        e[c] = l->I[c] * k;
        nonzero |= e[c] != 0.0;
    }
    return nonzero;
}

/* Lambert's formula on the part of the polygon above the tangent plane
 * (Sutherland-Hodgman clipping against n . (v - x) >= 0). */
double mc_polygon_irradiance(mc_vec3 x, mc_vec3 n, const mc_vec3 *v, int count)
{
    mc_vec3 clipped[16];
    int m = 0;
    for (int i = 0; i < count && i < 8; i++) {
        mc_vec3 a = mc_vec3_sub(v[i], x), b = mc_vec3_sub(v[(i + 1) % count], x);
        double ha = mc_vec3_dot(n, a), hb = mc_vec3_dot(n, b);
        if (ha >= 0)
            clipped[m++] = a;
        if ((ha >= 0) != (hb >= 0)) {
            double t = ha / (ha - hb);
            mc_vec3 p = mc_vec3_add(a, mc_vec3_scale(mc_vec3_sub(b, a), t));
            /* Put the crossing exactly on the plane. */
            clipped[m++] = mc_vec3_sub(p, mc_vec3_scale(n, mc_vec3_dot(n, p)));
        }
    }
    double sum = 0.0;
    for (int i = 0; i < m; i++) {
        mc_vec3 a = clipped[i], b = clipped[(i + 1) % m];
        mc_vec3 axb = mc_vec3_cross(a, b);
        double sin_len = mc_vec3_length(axb);
        if (!(sin_len > 0))
            continue; /* a degenerate edge (or one through x) subtends nothing */
        double beta = atan2(sin_len, mc_vec3_dot(a, b));
        sum += beta * mc_vec3_dot(n, axb) / sin_len;
    }
    return 0.5 * fabs(sum);
}

double mc_sphere_irradiance(mc_vec3 x, mc_vec3 n, mc_vec3 center, double radius)
{
    mc_vec3 d = mc_vec3_sub(center, x);
    double dist = mc_vec3_length(d);
    double h = mc_vec3_dot(n, d); /* height of the center above the plane */
    if (!(h >= radius))
        return NAN;
    double cos_theta = h / dist;
    return pi * (radius / dist) * (radius / dist) * cos_theta;
}
