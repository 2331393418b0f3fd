/* warp_table.c: the named warps, their charts and the cell probabilities
 * (warp_table.h), as Mitsuba 3's ChiSquareTest (mitsuba/python/chi2.py) builds
 * them: a histogram over a 2-D parametrization, expected counts by integrating
 * the pdf over each cell. The pooled test itself is mc_chi2_pooled (stats.h). */
#include "core/warp_table.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_integration.h>


static const double pi = 3.14159265358979323846;
static const double two_pi = 6.28318530717958647693;
static const double inv_pi = 0.31830988618379067154;
static const double inv_two_pi = 0.15915494309189533577;

/* Coordinates are limited so that areas and squared distances stay far from
 * overflow. */
static const double coordinate_limit = 1e6;

/* Rounding slack of the domain checks in mc_warp_chart. */
static const double domain_slack = 1e-9;

/* ---- Spec helpers ----------------------------------------------------------- */

static void canon_append(mc_warp *w, const char *key, const double *v, size_t n)
{
    mc_strbuf sb = {0};
    size_t len = strlen(w->spec);
    mc_strbuf_printf(&sb, "%s%s=", strchr(w->spec, ':') ? "," : ":", key);
    if (n == 1)
        mc_strbuf_real(&sb, v[0]);
    else
        mc_strbuf_reals(&sb, v, n, false);
    snprintf(w->spec + len, sizeof w->spec - len, "%s", sb.data);
    mc_strbuf_free(&sb);
}

/* A 3-vector parameter (a scalar broadcasts), def when absent. */
static mc_status get_vec3(mc_warp *w, const mc_spec *spec, const char *key, mc_vec3 def,
                          mc_vec3 *out, mc_error *err)
{
    double v[3] = {def.x, def.y, def.z};
    if (mc_spec_find(spec, key)) {
        mc_status s = mc_spec_reals(spec, key, 3, 0.0, -coordinate_limit, coordinate_limit, v, err);
        if (s)
            return s;
    }
    *out = mc_vec3_make(v[0], v[1], v[2]);
    canon_append(w, key, v, 3);
    return MC_OK;
}

static mc_status get_real(mc_warp *w, const mc_spec *spec, const char *key, double def, double lo,
                          double hi, double *out, mc_error *err)
{
    mc_status s = mc_spec_real(spec, key, def, lo, hi, out, err);
    if (!s)
        canon_append(w, key, out, 1);
    return s;
}

/* A chart of directions about axis: cap (x in [0, x_max]), cap-theta (the
 * hemisphere in theta) or cap-power (the hemisphere, power m). */
static void set_cap_chart(mc_warp *w, mc_chart_kind kind, mc_vec3 axis, double x_max, double m)
{
    w->chart = kind;
    w->chart_axis = axis;
    w->chart_x_max = x_max;
    w->chart_m = m;
}

static mc_status get_axis(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_vec3 a;
    mc_status s = get_vec3(w, spec, "axis", mc_vec3_make(0, 0, 1), &a, err);
    if (s)
        return s;
    if (!(mc_vec3_length(a) > 0))
        return mc_error_set(err, MC_EUSAGE, "spec '%s': key 'axis' must not be the zero vector",
                            spec->text);
    w->axis = mc_vec3_normalize(a);
    return MC_OK;
}

#define AXIS_PARAM {"axis", "real[3]", "[0,0,1]", "the pole: any nonzero vector, normalized"}
#define END_PARAMS {NULL, NULL, NULL, NULL}

static const mc_param no_params[] = {END_PARAMS};
static const mc_param axis_params[] = {AXIS_PARAM, END_PARAMS};

/* ---- Hemispheres ------------------------------------------------------------ */

static mc_status naive_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s = get_axis(w, spec, err);
    set_cap_chart(w, MC_CHART_CAP_THETA, w->axis, 1.0, 0.0);
    return s;
}

static mc_vec3 naive_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    /* (theta, phi) uniform on [0, pi/2] x [0, 2 pi]: 1/pi^2 per dtheta dphi */
    *pdf = 1.0 / (pi * pi * sin(0.5 * pi * u.x));
    return mc_to_axis(mc_sample_hemisphere_naive(u), w->axis);
}

static double naive_pdf(const mc_warp *w, mc_vec3 x)
{
    return mc_hemisphere_naive_pdf(mc_from_axis(x, w->axis));
}

static mc_vec2 naive_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_hemisphere_naive(mc_from_axis(x, w->axis));
}

static mc_status uniform_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s = get_axis(w, spec, err);
    set_cap_chart(w, MC_CHART_CAP_POWER, w->axis, 1.0, 1.0);
    return s;
}

static mc_status cosine_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s = get_axis(w, spec, err);
    set_cap_chart(w, MC_CHART_CAP_POWER, w->axis, 1.0, 2.0);
    return s;
}

static mc_vec3 uniform_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    *pdf = inv_two_pi;
    return mc_to_axis(mc_sample_hemisphere_uniform(u), w->axis);
}

static double uniform_pdf(const mc_warp *w, mc_vec3 x)
{
    return mc_hemisphere_uniform_pdf(mc_from_axis(x, w->axis));
}

static mc_vec2 uniform_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_hemisphere_uniform(mc_from_axis(x, w->axis));
}

static mc_vec3 cosine_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    mc_vec3 local = mc_sample_hemisphere_cosine(u);
    *pdf = local.z * inv_pi; /* Malley: cos theta / pi, z = sqrt(1 - r^2) of the disk point */
    return mc_to_axis(local, w->axis);
}

static double cosine_pdf(const mc_warp *w, mc_vec3 x)
{
    return mc_hemisphere_cosine_pdf(mc_from_axis(x, w->axis));
}

static mc_vec2 cosine_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_hemisphere_cosine(mc_from_axis(x, w->axis));
}

/* ---- Cone and Phong lobe ---------------------------------------------------- */

static const mc_param cone_params[] = {
    {"cos_max", "real", "0.5", "cos theta_max of the half-angle, in [-1, 1)"},
    AXIS_PARAM,
    END_PARAMS,
};

static mc_status cone_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s = get_real(w, spec, "cos_max", 0.5, -1.0, 1.0, &w->cos_max, err);
    if (s)
        return s;
    if (w->cos_max == 1.0)
        return mc_error_set(err, MC_EUSAGE,
                            "spec '%s': key 'cos_max' must be below 1 (a cone of zero width is "
                            "one direction and has no density)",
                            spec->text);
    s = get_axis(w, spec, err);
    set_cap_chart(w, MC_CHART_CAP, w->axis, 1.0 - w->cos_max, 0.0);
    return s;
}

static mc_vec3 cone_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    *pdf = inv_two_pi / (1.0 - w->cos_max);
    return mc_to_axis(mc_sample_cone(u, w->cos_max), w->axis);
}

static double cone_pdf(const mc_warp *w, mc_vec3 x)
{
    return mc_cone_pdf(mc_from_axis(x, w->axis), w->cos_max);
}

static mc_vec2 cone_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_cone(mc_from_axis(x, w->axis), w->cos_max);
}

static const mc_param phong_params[] = {
    {"n", "real", "10", "the exponent of cos^n theta, in [0, 1e9]"},
    AXIS_PARAM,
    END_PARAMS,
};

static mc_status phong_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s = get_real(w, spec, "n", 10.0, 0.0, 1e9, &w->n, err);
    if (s)
        return s;
    s = get_axis(w, spec, err);
    set_cap_chart(w, MC_CHART_CAP_POWER, w->axis, 1.0, w->n + 1.0);
    return s;
}

static mc_vec3 phong_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    /* cos theta = (1 - u0)^(1/(n+1)), so cos^n = (1 - u0)^(n/(n+1)) */
    double log_cos = log1p(-u.x) / (w->n + 1.0);
    *pdf = (w->n + 1.0) * inv_two_pi * exp(w->n * log_cos);
    return mc_to_axis(mc_sample_phong_lobe(u, w->n), w->axis);
}

static double phong_pdf(const mc_warp *w, mc_vec3 x)
{
    return mc_phong_lobe_pdf(mc_from_axis(x, w->axis), w->n);
}

static mc_vec2 phong_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_phong_lobe(mc_from_axis(x, w->axis), w->n);
}

/* ---- Disks -------------------------------------------------------------------- */

static mc_status disk_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    (void)spec;
    (void)err;
    w->chart = MC_CHART_DISK;
    return MC_OK;
}

static mc_vec3 disk_point(mc_vec2 p) { return mc_vec3_make(p.x, p.y, 0.0); }

static mc_vec3 polar_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    (void)w;
    *pdf = inv_pi;
    return disk_point(mc_sample_disk_polar(u));
}

static mc_vec2 polar_invert(const mc_warp *w, mc_vec3 x)
{
    (void)w;
    return mc_invert_disk_polar((mc_vec2){x.x, x.y});
}

static mc_vec3 concentric_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    (void)w;
    *pdf = inv_pi;
    return disk_point(mc_sample_disk_concentric(u));
}

static mc_vec2 concentric_invert(const mc_warp *w, mc_vec3 x)
{
    (void)w;
    return mc_invert_disk_concentric((mc_vec2){x.x, x.y});
}

static double disk_pdf(const mc_warp *w, mc_vec3 x)
{
    (void)w;
    return x.z == 0 ? mc_disk_pdf((mc_vec2){x.x, x.y}) : 0.0;
}

/* ---- Triangle and parallelogram ---------------------------------------------- */

static const mc_param triangle_params[] = {
    {"a", "real[3]", "[0,0,0]", "first vertex"},
    {"b", "real[3]", "[1,0,0]", "second vertex"},
    {"c", "real[3]", "[0,1,0]", "third vertex"},
    END_PARAMS,
};

static mc_status triangle_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s;
    if ((s = get_vec3(w, spec, "a", mc_vec3_make(0, 0, 0), &w->p[0], err)) ||
        (s = get_vec3(w, spec, "b", mc_vec3_make(1, 0, 0), &w->p[1], err)) ||
        (s = get_vec3(w, spec, "c", mc_vec3_make(0, 1, 0), &w->p[2], err)))
        return s;
    w->area = mc_triangle_area(w->p[0], w->p[1], w->p[2]);
    if (!(w->area > 0))
        return mc_error_set(err, MC_EUSAGE, "spec '%s': the triangle is degenerate (area 0)",
                            spec->text);
    w->chart = MC_CHART_TRIANGLE;
    return MC_OK;
}

static mc_vec3 triangle_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    *pdf = 1.0 / w->area;
    return mc_sample_triangle(u, w->p[0], w->p[1], w->p[2]);
}

static mc_vec2 triangle_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_triangle(x, w->p[0], w->p[1], w->p[2]);
}

static const mc_param quad_params[] = {
    {"p0", "real[3]", "[0,0,0]", "a corner"},
    {"e1", "real[3]", "[1,0,0]", "the first edge from p0"},
    {"e2", "real[3]", "[0,1,0]", "the second edge from p0"},
    END_PARAMS,
};

static mc_status quad_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s;
    if ((s = get_vec3(w, spec, "p0", mc_vec3_make(0, 0, 0), &w->p[0], err)) ||
        (s = get_vec3(w, spec, "e1", mc_vec3_make(1, 0, 0), &w->p[1], err)) ||
        (s = get_vec3(w, spec, "e2", mc_vec3_make(0, 1, 0), &w->p[2], err)))
        return s;
    w->area = mc_vec3_length(mc_vec3_cross(w->p[1], w->p[2]));
    if (!(w->area > 0))
        return mc_error_set(err, MC_EUSAGE, "spec '%s': the parallelogram is degenerate (area 0)",
                            spec->text);
    w->chart = MC_CHART_PARALLELOGRAM;
    return MC_OK;
}

static mc_vec3 quad_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    *pdf = 1.0 / w->area;
    return mc_sample_quad(u, w->p[0], w->p[1], w->p[2]);
}

static mc_vec2 quad_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_quad(x, w->p[0], w->p[1], w->p[2]);
}

/* The coordinates (s, t) of x in o + s e1 + t e2 and its distance from that
 * plane, by Cramer's rule on the cross products (independent of the Gram solve
 * the inverses use, so that the chart does not share their mistakes). */
static mc_vec2 plane_chart(mc_vec3 x, mc_vec3 o, mc_vec3 e1, mc_vec3 e2, double *off_plane)
{
    mc_vec3 nrm = mc_vec3_cross(e1, e2);
    double n2 = mc_vec3_dot(nrm, nrm);
    mc_vec3 v = mc_vec3_sub(x, o);
    *off_plane = fabs(mc_vec3_dot(v, nrm)) / sqrt(n2);
    return (mc_vec2){mc_vec3_dot(mc_vec3_cross(v, e2), nrm) / n2,
                     mc_vec3_dot(mc_vec3_cross(e1, v), nrm) / n2};
}

/* Point-in-shape pdfs, uniform by area with the same slack as the chart. */
static bool in_shape(const mc_warp *w, mc_vec3 x, mc_vec2 *bary)
{
    bool tri = w->chart == MC_CHART_TRIANGLE;
    mc_vec3 e1 = tri ? mc_vec3_sub(w->p[1], w->p[0]) : w->p[1];
    mc_vec3 e2 = tri ? mc_vec3_sub(w->p[2], w->p[0]) : w->p[2];
    double off;
    mc_vec2 st = plane_chart(x, w->p[0], e1, e2, &off);
    *bary = st;
    double scale = mc_vec3_length(e1) + mc_vec3_length(e2);
    if (!(off <= domain_slack * scale) || st.x < -domain_slack || st.y < -domain_slack)
        return false;
    return tri ? st.x + st.y <= 1.0 + domain_slack
               : st.x <= 1.0 + domain_slack && st.y <= 1.0 + domain_slack;
}

static double shape_pdf(const mc_warp *w, mc_vec3 x)
{
    mc_vec2 st;
    return in_shape(w, x, &st) ? 1.0 / w->area : 0.0;
}

/* ---- Spheres -------------------------------------------------------------------- */

static mc_status sphere_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    (void)spec;
    (void)err;
    set_cap_chart(w, MC_CHART_CAP, mc_vec3_make(0, 0, 1), 2.0, 0.0);
    return MC_OK;
}

static mc_vec3 sphere_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    (void)w;
    *pdf = mc_sphere_pdf();
    return mc_sample_sphere(u);
}

static double sphere_pdf(const mc_warp *w, mc_vec3 x)
{
    (void)w;
    (void)x;
    return mc_sphere_pdf();
}

static mc_vec2 sphere_invert(const mc_warp *w, mc_vec3 x)
{
    (void)w;
    return mc_invert_sphere(x);
}

static const mc_param sphere_cone_params[] = {
    {"center", "real[3]", "[0,0,0]", "the sphere's center"},
    {"radius", "real", "1", "the sphere's radius, in (0, 1e6]"},
    {"from", "real[3]", "[0,0,2]", "the point it is seen from (inside: every direction)"},
    END_PARAMS,
};

static mc_status sphere_cone_setup(mc_warp *w, const mc_spec *spec, mc_error *err)
{
    mc_status s;
    if ((s = get_vec3(w, spec, "center", mc_vec3_make(0, 0, 0), &w->center, err)) ||
        (s = get_real(w, spec, "radius", 1.0, 0.0, coordinate_limit, &w->radius, err)) ||
        (s = get_vec3(w, spec, "from", mc_vec3_make(0, 0, 2), &w->from, err)))
        return s;
    if (!(w->radius > 0))
        return mc_error_set(err, MC_EUSAGE, "spec '%s': key 'radius' must be above 0", spec->text);
    mc_vec3 d = mc_vec3_sub(w->center, w->from);
    double dist = mc_vec3_length(d);
    if (dist > w->radius) {
        /* the chart is the cap the sphere subtends: 1 - cos = sin^2 / (1 + cos) */
        double sin2 = (w->radius / dist) * (w->radius / dist);
        w->axis = mc_vec3_scale(d, 1.0 / dist);
        set_cap_chart(w, MC_CHART_CAP, w->axis, sin2 / (1.0 + sqrt(1.0 - sin2)), 0.0);
    } else {
        w->axis = mc_vec3_make(0, 0, 1);
        set_cap_chart(w, MC_CHART_CAP, w->axis, 2.0, 0.0);
    }
    if (!(w->chart_x_max > 0))
        return mc_error_set(err, MC_EUSAGE,
                            "spec '%s': the sphere is too small to resolve from 'from' "
                            "(1 - cos theta_max underflows)",
                            spec->text);
    return MC_OK;
}

static mc_vec3 sphere_cone_sample(const mc_warp *w, mc_vec2 u, double *pdf)
{
    return mc_sample_sphere_cone(u, w->center, w->radius, w->from, pdf);
}

static double sphere_cone_pdf(const mc_warp *w, mc_vec3 x)
{
    return mc_sphere_cone_pdf(x, w->center, w->radius, w->from);
}

static mc_vec2 sphere_cone_invert(const mc_warp *w, mc_vec3 x)
{
    return mc_invert_sphere_cone(x, w->center, w->radius, w->from);
}

/* ---- The table -------------------------------------------------------------------- */

static const mc_warp_type hemisphere_naive_type = {
    "hemisphere-naive",
    "the naive (theta, phi) uniform in [0, pi/2] x [0, 2 pi]; pdf 1/(pi^2 sin theta)",
    axis_params, 3, true, true, naive_setup, naive_sample, naive_pdf, naive_invert,
};
static const mc_warp_type hemisphere_uniform_type = {
    "hemisphere-uniform", "uniform by solid angle, cos theta = u0; pdf 1/(2 pi)",
    axis_params, 3, true, true, uniform_setup, uniform_sample, uniform_pdf, uniform_invert,
};
static const mc_warp_type hemisphere_cosine_type = {
    "hemisphere-cosine", "cosine-weighted, Malley's method on the concentric disk; pdf cos theta/pi",
    axis_params, 3, true, false, cosine_setup, cosine_sample, cosine_pdf, cosine_invert,
};
static const mc_warp_type cone_type = {
    "cone", "uniform in the cone theta <= theta_max; pdf 1/(2 pi (1 - cos_max))",
    cone_params, 3, true, true, cone_setup, cone_sample, cone_pdf, cone_invert,
};
static const mc_warp_type phong_type = {
    "phong-lobe", "cos^n theta about the axis; pdf (n+1)/(2 pi) cos^n theta",
    phong_params, 3, true, true, phong_setup, phong_sample, phong_pdf, phong_invert,
};
static const mc_warp_type disk_polar_type = {
    "disk-polar", "unit disk, r = sqrt(u0), phi = 2 pi u1; pdf 1/pi",
    no_params, 2, false, true, disk_setup, polar_sample, disk_pdf, polar_invert,
};
static const mc_warp_type disk_concentric_type = {
    "disk-concentric", "unit disk, Shirley and Chiu's concentric map; pdf 1/pi",
    no_params, 2, false, false, disk_setup, concentric_sample, disk_pdf, concentric_invert,
};
static const mc_warp_type disk_rejection_type = {
    "disk-rejection", "unit disk by rejection from the square (4/pi pairs a sample); pdf 1/pi",
    no_params, 2, false, false, disk_setup, NULL, disk_pdf, NULL,
};
static const mc_warp_type triangle_type = {
    "triangle", "uniform on the triangle (a, b, c), pbrt-v4's map; pdf 1/area",
    triangle_params, 3, false, false, triangle_setup, triangle_sample, shape_pdf, triangle_invert,
};
static const mc_warp_type quad_type = {
    "quad", "uniform on the parallelogram p0 + s e1 + t e2; pdf 1/area",
    quad_params, 3, false, false, quad_setup, quad_sample, shape_pdf, quad_invert,
};
static const mc_warp_type sphere_type = {
    "sphere", "uniform on the unit sphere, z = 1 - 2 u0; pdf 1/(4 pi)",
    no_params, 3, true, true, sphere_setup, sphere_sample, sphere_pdf, sphere_invert,
};
static const mc_warp_type sphere_cone_type = {
    "sphere-cone",
    "directions toward a sphere light, uniform in the cone it subtends from 'from'; "
    "pdf 1/(2 pi (1 - cos theta_max)), 1/(4 pi) from inside",
    sphere_cone_params, 3, true, true, sphere_cone_setup, sphere_cone_sample, sphere_cone_pdf,
    sphere_cone_invert,
};

const mc_warp_type *const mc_warp_types[] = {
    &hemisphere_naive_type, &hemisphere_uniform_type, &hemisphere_cosine_type,
    &cone_type,             &phong_type,              &disk_polar_type,
    &disk_concentric_type,  &disk_rejection_type,     &triangle_type,
    &quad_type,             &sphere_type,             &sphere_cone_type,
    NULL,
};

mc_status mc_warp_parse(const char *text, mc_warp *w, mc_error *err)
{
    memset(w, 0, sizeof *w);
    mc_spec spec;
    mc_status s = mc_spec_parse(text, &spec, err);
    if (s) {
        mc_spec_free(&spec);
        return s;
    }
    for (const mc_warp_type *const *t = mc_warp_types; *t; t++)
        if (!strcmp((*t)->name, spec.name))
            w->type = *t;
    if (!w->type) {
        s = mc_error_set(err, MC_EUSAGE, "spec '%s': unknown warp '%s' (`mcvar list warps` lists them)",
                         text, spec.name);
        mc_spec_free(&spec);
        return s;
    }
    char what[96];
    snprintf(what, sizeof what, "warp '%s'", w->type->name);
    snprintf(w->spec, sizeof w->spec, "%s", w->type->name);
    s = mc_spec_check_keys(&spec, w->type->params, what, err);
    if (!s)
        s = w->type->setup(w, &spec, err);
    mc_spec_free(&spec);
    return s;
}

static double next_double(void *state) { return mc_rng_double(state); }

mc_vec3 mc_warp_sample(const mc_warp *w, mc_rng *rng, double *pdf, unsigned *tries)
{
    if (!w->type->sample) {
        mc_vec2 p = mc_sample_disk_rejection(next_double, rng, tries);
        *pdf = inv_pi;
        return disk_point(p);
    }
    mc_vec2 u;
    u.x = mc_rng_double(rng);
    u.y = mc_rng_double(rng);
    if (tries)
        *tries = 1;
    return w->type->sample(w, u, pdf);
}

double mc_warp_pdf(const mc_warp *w, mc_vec3 x) { return w->type->pdf(w, x); }

/* ---- Charts ---------------------------------------------------------------------- */

const char *mc_warp_chart_name(const mc_warp *w)
{
    static const char *const names[] = {"cap", "cap-power", "cap-theta", "disk", "triangle",
                                        "parallelogram"};
    return names[w->chart];
}

bool mc_warp_chart(const mc_warp *w, mc_vec3 x, mc_vec2 *st)
{
    switch (w->chart) {
    case MC_CHART_CAP:
    case MC_CHART_CAP_POWER:
    case MC_CHART_CAP_THETA: {
        if (!(fabs(mc_vec3_dot(x, x) - 1.0) <= domain_slack))
            return false;
        mc_vec3 l = mc_from_axis(x, w->chart_axis);
        double xc = mc_one_minus_cos_theta(l);
        if (!(xc <= w->chart_x_max * (1.0 + domain_slack) + 1e-14))
            return false;
        double s;
        if (w->chart == MC_CHART_CAP)
            s = xc / w->chart_x_max;
        else if (w->chart == MC_CHART_CAP_POWER) /* 1 - cos^m = 1 - (1 - x)^m */
            s = -expm1(w->chart_m * log1p(-fmin(xc, 1.0)));
        else
            s = atan2(hypot(l.x, l.y), l.z) / acos(1.0 - w->chart_x_max);
        *st = (mc_vec2){mc_clamp(s, 0.0, 1.0), mc_azimuth_turns(l)};
        return true;
    }
    case MC_CHART_DISK: {
        double r2 = x.x * x.x + x.y * x.y;
        if (x.z != 0 || !(r2 <= 1.0 + domain_slack))
            return false;
        *st = (mc_vec2){fmin(r2, 1.0), mc_azimuth_turns(x)};
        return true;
    }
    case MC_CHART_TRIANGLE: {
        mc_vec2 b;
        if (!in_shape(w, x, &b))
            return false;
        double s = mc_clamp(b.x, 0.0, 1.0);
        *st = (mc_vec2){s, s < 1.0 ? mc_clamp(b.y / (1.0 - s), 0.0, 1.0) : 0.0};
        return true;
    }
    case MC_CHART_PARALLELOGRAM: {
        mc_vec2 b;
        if (!in_shape(w, x, &b))
            return false;
        *st = (mc_vec2){mc_clamp(b.x, 0.0, 1.0), mc_clamp(b.y, 0.0, 1.0)};
        return true;
    }
    }
    return false;
}

mc_vec3 mc_warp_chart_point(const mc_warp *w, mc_vec2 st, double *jacobian)
{
    double s = st.x, phi = two_pi * st.y;
    switch (w->chart) {
    case MC_CHART_CAP:
    case MC_CHART_CAP_POWER: {
        /* dOmega = dx dphi = 2 pi (dx/ds) ds dt */
        double x, dx_ds;
        if (w->chart == MC_CHART_CAP) {
            x = s * w->chart_x_max;
            dx_ds = w->chart_x_max;
        } else {
            /* cos = 1 - x = (1 - s)^(1/m); ds/dx = m cos^(m-1), so
             * dx/ds = cos / (m (1 - s)) */
            double log_cos = log1p(-s) / w->chart_m;
            x = -expm1(log_cos);
            dx_ds = exp(log_cos) / (w->chart_m * (1.0 - s));
        }
        double sin_theta = mc_safe_sqrt(x * (2.0 - x));
        *jacobian = two_pi * dx_ds;
        return mc_to_axis(mc_vec3_make(sin_theta * cos(phi), sin_theta * sin(phi), 1.0 - x),
                          w->chart_axis);
    }
    case MC_CHART_CAP_THETA: {
        /* dOmega = sin theta dtheta dphi = 2 pi theta_max sin theta ds dt */
        double theta_max = acos(1.0 - w->chart_x_max);
        double theta = s * theta_max;
        *jacobian = two_pi * theta_max * sin(theta);
        return mc_to_axis(
            mc_vec3_make(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta)), w->chart_axis);
    }
    case MC_CHART_DISK: {
        /* dA = r dr dphi = (1/2) d(r^2) dphi = pi ds dt */
        double r = sqrt(s);
        *jacobian = pi;
        return mc_vec3_make(r * cos(phi), r * sin(phi), 0.0);
    }
    case MC_CHART_TRIANGLE: {
        /* (b1, b2) = (s, t (1 - s)): db1 db2 = (1 - s) ds dt, dA = 2 area db1 db2 */
        double b1 = s, b2 = st.y * (1.0 - s);
        *jacobian = 2.0 * w->area * (1.0 - s);
        mc_vec3 e1 = mc_vec3_sub(w->p[1], w->p[0]), e2 = mc_vec3_sub(w->p[2], w->p[0]);
        return mc_vec3_add(w->p[0], mc_vec3_add(mc_vec3_scale(e1, b1), mc_vec3_scale(e2, b2)));
    }
    case MC_CHART_PARALLELOGRAM:
        *jacobian = w->area;
        return mc_vec3_add(w->p[0],
                           mc_vec3_add(mc_vec3_scale(w->p[1], s), mc_vec3_scale(w->p[2], st.y)));
    }
    *jacobian = 0.0;
    return mc_vec3_make(0, 0, 0);
}

long mc_warp_cell(const mc_warp *w, mc_vec3 x, int ns, int nt)
{
    mc_vec2 st;
    if (!mc_warp_chart(w, x, &st))
        return -1;
    long i = (long)(st.x * ns), j = (long)(st.y * nt);
    i = i < ns ? i : ns - 1; /* s = 1 (the rim) belongs to the last row */
    j = j < nt ? j : nt - 1;
    return i * nt + j;
}

/* The integral over each cell of pdf(x) |J| (with_pdf) or of |J| alone. */
static mc_status integrate_cells(const mc_warp *w, int ns, int nt, int order, bool with_pdf,
                                 double *prob, mc_error *err)
{
    gsl_integration_glfixed_table *table = gsl_integration_glfixed_table_alloc((size_t)order);
    double *ts = malloc((size_t)(nt * order) * sizeof *ts);
    double *tw = malloc((size_t)(nt * order) * sizeof *tw);
    if (!table || !ts || !tw) {
        gsl_integration_glfixed_table_free(table);
        free(ts);
        free(tw);
        return mc_error_set(err, MC_EIO, "out of memory for the cell integrals");
    }
    for (int j = 0; j < nt; j++)
        for (int b = 0; b < order; b++)
            gsl_integration_glfixed_point((double)j / nt, (double)(j + 1) / nt, (size_t)b,
                                          &ts[j * order + b], &tw[j * order + b], table);
    for (int i = 0; i < ns; i++) {
        for (int j = 0; j < nt; j++)
            prob[i * nt + j] = 0.0;
        for (int a = 0; a < order; a++) {
            double s, ws;
            gsl_integration_glfixed_point((double)i / ns, (double)(i + 1) / ns, (size_t)a, &s, &ws,
                                          table);
            for (int j = 0; j < nt; j++) {
                double sum = 0.0;
                for (int b = 0; b < order; b++) {
                    double jac;
                    mc_vec3 x = mc_warp_chart_point(w, (mc_vec2){s, ts[j * order + b]}, &jac);
                    sum += tw[j * order + b] * jac * (with_pdf ? w->type->pdf(w, x) : 1.0);
                }
                prob[i * nt + j] += ws * sum;
            }
        }
    }
    gsl_integration_glfixed_table_free(table);
    free(ts);
    free(tw);
    return MC_OK;
}

mc_status mc_warp_cell_probabilities(const mc_warp *w, int ns, int nt, int order, double *prob,
                                     mc_error *err)
{
    return integrate_cells(w, ns, nt, order, true, prob, err);
}

mc_status mc_warp_cell_measures(const mc_warp *w, int ns, int nt, int order, double *measure,
                                mc_error *err)
{
    return integrate_cells(w, ns, nt, order, false, measure, err);
}
