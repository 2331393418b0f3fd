/* warp.c: the sampling warps of warp.h, pure functions of u in [0,1)^2.
 *
 * Derivations follow Hanrahan, "Monte Carlo Integration" (CS348B lecture
 * notes, Stanford University, 2003): the naive (theta, phi) hemisphere with
 * its sin(theta) Jacobian, theta = arccos(xi) for the uniform hemisphere, the
 * cone by inverting its cdf, the Phong lobe by inverting
 * (cos theta)^(n+1), and Shirley's concentric disk (Shirley and Chiu 1997).
 * Edge handling follows pbrt-v4 util/sampling.h: 1 - cos(theta) is carried as
 * its own number (x below) so that narrow cones and sharp lobes keep their
 * precision, and square roots and arccosines are clamped. Every sine and
 * cosine of a sampled angle is mc_sincos_turns (core/trig.h) of the angle in
 * turns (phi = 2 pi u1 is the turn u1): deterministic bits on every machine,
 * within 1 ulp, cheaper than libm.
 *
 * Cap coordinate. For a direction at angle theta from its axis we use
 * x = 1 - cos(theta), computed as sin^2 / (1 + cos) when cos > 0 (no
 * cancellation), so that dOmega = dx dphi and a cone of half-angle theta_max is
 * x in [0, 1 - cos(theta_max)]. */
#include "core/warp.h"

#include <math.h>
#include <stdbool.h>

#include "core/trig.h"

static const double pi = 3.14159265358979323846;
static const double two_pi = 6.28318530717958647693;
static const double pi_over_2 = 1.57079632679489661923;
static const double pi_over_4 = 0.78539816339744830962;
static const double inv_pi = 0.31830988618379067154;
static const double inv_two_pi = 0.15915494309189533577;
static const double inv_four_pi = 0.07957747154594766788;

/* Directions this far outside a support boundary (in units of cos theta) still
 * count as on it: a rotation to an axis and back rounds each component by a few
 * 1e-17, and a sample drawn exactly on a boundary must keep its pdf. */
static const double boundary_slack = 1e-14;

double mc_one_minus_cos_theta(mc_vec3 w)
{
    return w.z > 0 ? (w.x * w.x + w.y * w.y) / (1.0 + w.z) : 1.0 - w.z;
}

double mc_azimuth_turns(mc_vec3 w)
{
    double phi = atan2(w.y, w.x);
    double t = (phi < 0 ? phi + two_pi : phi) * inv_two_pi;
    return t < 1.0 ? t : 0.0; /* -tiny + 2 pi rounds to a full turn */
}

/* The unit direction with 1 - cos(theta) = x and azimuth 2 pi u1 about +z:
 * sin(theta) = sqrt(x (2 - x)). */
static mc_vec3 from_cap(double x, double u1)
{
    double sin_theta = mc_safe_sqrt(x * (2.0 - x));
    mc_sincos phi = mc_sincos_turns(u1);
    return mc_vec3_make(sin_theta * phi.c, sin_theta * phi.s, 1.0 - x);
}

mc_vec3 mc_to_axis(mc_vec3 local, mc_vec3 axis)
{
    mc_vec3 t, b;
    mc_onb_from_normal(axis, &t, &b);
    return mc_vec3_combine(t, local.x, b, local.y, axis, local.z);
}

mc_vec3 mc_from_axis(mc_vec3 world, mc_vec3 axis)
{
    mc_vec3 t, b;
    mc_onb_from_normal(axis, &t, &b);
    return mc_vec3_make(mc_vec3_dot(world, t), mc_vec3_dot(world, b), mc_vec3_dot(world, axis));
}

/* ---- Hemispheres ------------------------------------------------------- */

/* Hanrahan's naive map: (theta, phi) uniform on [0, pi/2] x [0, 2 pi] has
 * density 1/pi^2 there, and dOmega = sin(theta) dtheta dphi, so the density per
 * steradian is 1 / (pi^2 sin theta): correct, but it crowds the pole. */
mc_vec3 mc_sample_hemisphere_naive(mc_vec2 u)
{
    mc_sincos theta = mc_sincos_turns(0.25 * u.x), phi = mc_sincos_turns(u.y);
    return mc_vec3_make(theta.s * phi.c, theta.s * phi.s, theta.c);
}

double mc_hemisphere_naive_pdf(mc_vec3 w)
{
    if (w.z < -boundary_slack)
        return 0.0;
    double sin_theta = hypot(w.x, w.y); /* accurate near the pole, unlike sqrt(1 - z^2) */
    return sin_theta > 0 ? 1.0 / (pi * pi * sin_theta) : (double)INFINITY;
}

mc_vec2 mc_invert_hemisphere_naive(mc_vec3 w)
{
    double theta = atan2(hypot(w.x, w.y), w.z);
    return (mc_vec2){mc_clamp(theta / pi_over_2, 0.0, 1.0), mc_azimuth_turns(w)};
}

/* Uniform by solid angle: p = c on the hemisphere, 1 = 2 pi c, so p = 1/(2 pi);
 * the marginal of cos theta is uniform on [0, 1]: cos theta = xi (Hanrahan's
 * theta = arccos xi), phi = 2 pi xi'. */
mc_vec3 mc_sample_hemisphere_uniform(mc_vec2 u)
{
    double z = u.x;
    double r = mc_safe_sqrt((1.0 - z) * (1.0 + z));
    mc_sincos phi = mc_sincos_turns(u.y);
    return mc_vec3_make(r * phi.c, r * phi.s, z);
}

double mc_hemisphere_uniform_pdf(mc_vec3 w) { return w.z >= -boundary_slack ? inv_two_pi : 0.0; }

mc_vec2 mc_invert_hemisphere_uniform(mc_vec3 w)
{
    return (mc_vec2){mc_clamp(w.z, 0.0, 1.0), mc_azimuth_turns(w)};
}

/* Malley's method: a point uniform on the unit disk, lifted to the hemisphere
 * (z = sqrt(1 - r^2)), is distributed as cos(theta)/pi per steradian.
 * Aligned to a 64-byte line: the hottest warp of a render (the diffuse BRDF's
 * technique), about 1.5 KB with the kernel in both wedges, and its offset in
 * a line moved a whole render's user CPU by 3 to 5% on this AMD EPYC (its
 * op cache works in 64-byte windows) when unrelated code before it grew. */
__attribute__((aligned(64))) mc_vec3 mc_sample_hemisphere_cosine(mc_vec2 u)
{
    mc_vec2 d = mc_disk_concentric(u);
    double z = mc_safe_sqrt(1.0 - (d.x * d.x + d.y * d.y));
    return mc_vec3_make(d.x, d.y, z);
}

double mc_hemisphere_cosine_pdf(mc_vec3 w) { return w.z > 0 ? w.z * inv_pi : 0.0; }

mc_vec2 mc_invert_hemisphere_cosine(mc_vec3 w)
{
    return mc_invert_disk_concentric((mc_vec2){w.x, w.y});
}

/* ---- Cone and Phong lobe ------------------------------------------------ */

/* Uniform in a cap with x_max = 1 - cos(theta_max): 1 = c 2 pi x_max, and
 * x = 1 - cos theta is uniform on [0, x_max]. */
static mc_vec3 sample_cap(mc_vec2 u, double x_max) { return from_cap(u.x * x_max, u.y); }

static double cap_pdf(mc_vec3 w, double x_max)
{
    return mc_one_minus_cos_theta(w) <= x_max + boundary_slack ? inv_two_pi / x_max : 0.0;
}

static mc_vec2 invert_cap(mc_vec3 w, double x_max)
{
    return (mc_vec2){mc_clamp(mc_one_minus_cos_theta(w) / x_max, 0.0, 1.0), mc_azimuth_turns(w)};
}

/* 1 - cos_max is exact for cos_max in [0.5, 1] (Sterbenz), so a cone as narrow
 * as cos_max = 1 - 2^-52 keeps its width exactly. */
mc_vec3 mc_sample_cone(mc_vec2 u, double cos_max) { return sample_cap(u, 1.0 - cos_max); }
double mc_cone_pdf(mc_vec3 w, double cos_max) { return cap_pdf(w, 1.0 - cos_max); }
mc_vec2 mc_invert_cone(mc_vec3 w, double cos_max) { return invert_cap(w, 1.0 - cos_max); }

/* Phong lobe: p = c cos^n theta; 1 = c 2 pi / (n + 1). The cdf of cos theta is
 * 1 - cos^(n+1), so cos theta = (1 - u0)^(1/(n+1)). In logs,
 * L = log1p(-u0) / (n + 1), cos theta = exp(L) and x = 1 - cos theta = -expm1(L):
 * for n = 1e6, x ~ 1e-6 keeps all its digits where pow(u, 1/(n+1)) would round to 1,
 * and log1p(-u0) never sees log(0) since u0 < 1. */
mc_vec3 mc_sample_phong_lobe(mc_vec2 u, double n)
{
    double log_cos = log1p(-u.x) / (n + 1.0);
    return from_cap(-expm1(log_cos), u.y);
}

double mc_phong_lobe_pdf(mc_vec3 w, double n)
{
    double x = mc_one_minus_cos_theta(w);
    if (x > 1.0 + boundary_slack)
        return 0.0;
    if (n == 0)
        return inv_two_pi;
    /* cos^n = exp(n log1p(-x)); x >= 1 (on the horizon) gives 0 */
    return x >= 1.0 ? 0.0 : (n + 1.0) * inv_two_pi * exp(n * log1p(-x));
}

mc_vec2 mc_invert_phong_lobe(mc_vec3 w, double n)
{
    double x = fmin(mc_one_minus_cos_theta(w), 1.0);
    /* u0 = 1 - cos^(n+1) = -expm1((n + 1) log cos) */
    return (mc_vec2){-expm1((n + 1.0) * log1p(-x)), mc_azimuth_turns(w)};
}

/* ---- Disk ---------------------------------------------------------------- */

/* Polar: the area element is r dr dphi, so r^2 = u0 is uniform. */
mc_vec2 mc_sample_disk_polar(mc_vec2 u)
{
    double r = sqrt(u.x);
    mc_sincos phi = mc_sincos_turns(u.y);
    return (mc_vec2){r * phi.c, r * phi.s};
}

mc_vec2 mc_invert_disk_polar(mc_vec2 p)
{
    return (mc_vec2){mc_clamp(p.x * p.x + p.y * p.y, 0.0, 1.0),
                     mc_azimuth_turns(mc_vec3_make(p.x, p.y, 0.0))};
}

/* Shirley and Chiu 1997 (mc_disk_concentric, warp.h). */
mc_vec2 mc_sample_disk_concentric(mc_vec2 u) { return mc_disk_concentric(u); }

/* Inverse: the wedge is the quarter of the angle a = atan2(y, x); a negative r
 * (left and bottom wedges) adds pi to the angle of the forward map. */
mc_vec2 mc_invert_disk_concentric(mc_vec2 p)
{
    double r = hypot(p.x, p.y);
    if (r == 0)
        return (mc_vec2){0.5, 0.5};
    double a = atan2(p.y, p.x); /* (-pi, pi] */
    double ox, oy;
    if (a >= -pi_over_4 && a < pi_over_4) { /* right: ox = r, theta = a */
        ox = r;
        oy = ox * a / pi_over_4;
    } else if (a >= pi_over_4 && a < 3.0 * pi_over_4) { /* top: oy = r, theta = a */
        oy = r;
        ox = oy * (pi_over_2 - a) / pi_over_4;
    } else if (a >= 3.0 * pi_over_4 || a < -3.0 * pi_over_4) { /* left: ox = -r */
        ox = -r;
        double theta = a > 0 ? a - pi : a + pi;
        oy = ox * theta / pi_over_4;
    } else { /* bottom: oy = -r, theta = a + pi */
        oy = -r;
        ox = oy * (pi_over_2 - (a + pi)) / pi_over_4;
    }
    return (mc_vec2){mc_clamp(0.5 * (ox + 1.0), 0.0, 1.0), mc_clamp(0.5 * (oy + 1.0), 0.0, 1.0)};
}

/* Rejection: a pair uniform on [-1,1]^2 kept when it lands in the disk, which
 * happens with probability pi/4, so 4/pi pairs are drawn on average. The number
 * of uniforms per sample is unbounded, which is why it does not stratify. */
mc_vec2 mc_sample_disk_rejection(double (*next)(void *state), void *state, unsigned *tries)
{
    unsigned k = 0;
    for (;;) {
        k++;
        double x = 2.0 * next(state) - 1.0;
        double y = 2.0 * next(state) - 1.0;
        if (x * x + y * y <= 1.0) {
            if (tries)
                *tries = k;
            return (mc_vec2){x, y};
        }
    }
}

double mc_disk_pdf(mc_vec2 p) { return p.x * p.x + p.y * p.y <= 1.0 + boundary_slack ? inv_pi : 0.0; }

/* ---- Triangle and parallelogram ------------------------------------------ */

double mc_triangle_area(mc_vec3 a, mc_vec3 b, mc_vec3 c)
{
    return 0.5 * mc_vec3_length(mc_vec3_cross(mc_vec3_sub(b, a), mc_vec3_sub(c, a)));
}

/* The coordinates (s, t) of p = o + s e1 + t e2 in the plane of (e1, e2), by the
 * normal equations of the 2x2 Gram system (the least-squares answer for points
 * slightly off the plane). */
static mc_vec2 plane_coordinates(mc_vec3 p, mc_vec3 o, mc_vec3 e1, mc_vec3 e2)
{
    mc_vec3 v = mc_vec3_sub(p, o);
    double d11 = mc_vec3_dot(e1, e1), d12 = mc_vec3_dot(e1, e2), d22 = mc_vec3_dot(e2, e2);
    double v1 = mc_vec3_dot(v, e1), v2 = mc_vec3_dot(v, e2);
    double det = d11 * d22 - d12 * d12;
    if (!(det > 0))
        return (mc_vec2){0.0, 0.0};
    return (mc_vec2){(d22 * v1 - d12 * v2) / det, (d11 * v2 - d12 * v1) / det};
}

/* pbrt-v4's SampleUniformTriangle (the low-distortion map of Heitz 2019): the
 * square is cut on its diagonal and each half sheared onto the triangle, each
 * with constant Jacobian 1/2, so barycentrics (b0, b1) are uniform. */
mc_vec3 mc_sample_triangle(mc_vec2 u, mc_vec3 a, mc_vec3 b, mc_vec3 c)
{
    double b0, b1;
    if (u.x < u.y) {
        b0 = u.x / 2.0;
        b1 = u.y - b0;
    } else {
        b1 = u.y / 2.0;
        b0 = u.x - b1;
    }
    double b2 = 1.0 - b0 - b1;
    return mc_vec3_make(b0 * a.x + b1 * b.x + b2 * c.x, b0 * a.y + b1 * b.y + b2 * c.y,
                        b0 * a.z + b1 * b.z + b2 * c.z);
}

mc_vec2 mc_invert_triangle(mc_vec3 p, mc_vec3 a, mc_vec3 b, mc_vec3 c)
{
    /* barycentrics of b and c, then of a; then the inverse shear of each half */
    mc_vec2 st = plane_coordinates(p, a, mc_vec3_sub(b, a), mc_vec3_sub(c, a));
    double b1 = st.x, b0 = 1.0 - st.x - st.y;
    mc_vec2 u = b0 > b1 ? (mc_vec2){b0 + b1, 2.0 * b1} : (mc_vec2){2.0 * b0, b1 + b0};
    return (mc_vec2){mc_clamp(u.x, 0.0, 1.0), mc_clamp(u.y, 0.0, 1.0)};
}

mc_vec3 mc_sample_quad(mc_vec2 u, mc_vec3 p0, mc_vec3 e1, mc_vec3 e2)
{
    return mc_vec3_add(p0, mc_vec3_add(mc_vec3_scale(e1, u.x), mc_vec3_scale(e2, u.y)));
}

mc_vec2 mc_invert_quad(mc_vec3 p, mc_vec3 p0, mc_vec3 e1, mc_vec3 e2)
{
    mc_vec2 st = plane_coordinates(p, p0, e1, e2);
    return (mc_vec2){mc_clamp(st.x, 0.0, 1.0), mc_clamp(st.y, 0.0, 1.0)};
}

/* ---- Spheres --------------------------------------------------------------- */

/* Uniform on the sphere: z = 1 - 2 u0 is uniform (Archimedes), and
 * sin(theta) = sqrt(1 - z^2) = 2 sqrt(u0 (1 - u0)) without cancellation. */
mc_vec3 mc_sample_sphere(mc_vec2 u)
{
    double z = 1.0 - 2.0 * u.x;
    double r = 2.0 * mc_safe_sqrt(u.x * (1.0 - u.x));
    mc_sincos phi = mc_sincos_turns(u.y);
    return mc_vec3_make(r * phi.c, r * phi.s, z);
}

double mc_sphere_pdf(void) { return inv_four_pi; }

mc_vec2 mc_invert_sphere(mc_vec3 w)
{
    return (mc_vec2){mc_clamp(0.5 * mc_one_minus_cos_theta(w), 0.0, 1.0), mc_azimuth_turns(w)};
}

/* The cone a sphere subtends from `from`: sin^2(theta_max) = r^2 / d^2, and
 * 1 - cos(theta_max) = sin^2 / (1 + cos). That is the small-angle Taylor form
 * sin^2/2 + sin^4/8 + ... summed exactly: no cancellation at any distance, where
 * 1 - sqrt(1 - sin^2) would lose every digit beyond about 1e8 radii. Returns
 * false when from is inside or on the sphere (or at the center), and *x_max = 0
 * when the sphere is too small to resolve from there. */
static bool sphere_cone_frame(mc_vec3 center, double radius, mc_vec3 from, mc_vec3 *axis,
                              double *x_max)
{
    mc_vec3 d = mc_vec3_sub(center, from);
    double dist = mc_vec3_length(d);
    if (!(dist > radius)) {
        *axis = mc_vec3_make(0.0, 0.0, 1.0);
        *x_max = 2.0;
        return false;
    }
    double s = radius / dist;
    double sin2 = s * s;
    /* a subnormal cap (sin2 < 2^-1022) would make the pdf 1/x_max overflow: reject it */
    *x_max = sin2 >= 0x1p-1022 ? sin2 / (1.0 + mc_safe_sqrt(1.0 - sin2)) : 0.0;
    *axis = mc_vec3_scale(d, 1.0 / dist);
    return true;
}

mc_vec3 mc_sample_sphere_cone(mc_vec2 u, mc_vec3 center, double radius, mc_vec3 from,
                              double *pdf)
{
    mc_vec3 axis;
    double x_max;
    if (!sphere_cone_frame(center, radius, from, &axis, &x_max)) {
        *pdf = inv_four_pi;
        return mc_sample_sphere(u);
    }
    if (!(x_max > 0)) { /* subtends less than the doubles resolve: reject */
        *pdf = 0.0;
        return axis;
    }
    *pdf = inv_two_pi / x_max;
    return mc_to_axis(sample_cap(u, x_max), axis);
}

double mc_sphere_cone_pdf(mc_vec3 w, mc_vec3 center, double radius, mc_vec3 from)
{
    mc_vec3 axis;
    double x_max;
    if (!sphere_cone_frame(center, radius, from, &axis, &x_max))
        return inv_four_pi;
    if (!(x_max > 0))
        return 0.0;
    return cap_pdf(mc_from_axis(w, axis), x_max);
}

mc_vec2 mc_invert_sphere_cone(mc_vec3 w, mc_vec3 center, double radius, mc_vec3 from)
{
    mc_vec3 axis;
    double x_max;
    if (!sphere_cone_frame(center, radius, from, &axis, &x_max))
        return mc_invert_sphere(w);
    if (!(x_max > 0))
        return (mc_vec2){0.0, 0.0};
    return invert_cap(mc_from_axis(w, axis), x_max);
}
