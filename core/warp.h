/* warp.h: sampling warps, pure functions of uniform numbers u in [0,1)^2
 * (pbrt-v4 util/sampling.h style: sample, pdf, and invert where an inverse
 * exists). No generator inside: stratification, inversion and tests come free.
 *
 * Conventions
 * - Directions are unit vectors; solid-angle pdfs are per steradian.
 * - Warps are about +z; mc_to_axis and mc_from_axis turn them to any unit axis
 *   through mc_onb_from_normal (Duff et al. 2017), so any axis (including -z)
 *   works.
 * - Every pdf is 0 outside the warp's support, never NaN or Inf, except the
 *   naive hemisphere (Hanrahan 2003, below) whose solid-angle pdf
 *   1/(pi^2 sin theta) diverges at the pole by nature (it returns +Inf only at
 *   sin theta == 0 exactly).
 * - u may be 0 and up to 1 - 2^-53; outputs stay finite and directions unit.
 * - Supports are closed, with a slack of 1e-14 in cos theta (or in r^2 for the
 *   disk): a rotation to an axis and back rounds a boundary sample by ~1e-17,
 *   and it must keep its pdf. pdfs take directions in the warp's own frame
 *   (mc_from_axis first for another axis).
 *
 * Maths: Hanrahan, "Monte Carlo Integration" (CS348B lecture notes, Stanford
 * University, 2003), pbrt-v4 chapter A.5 and util/sampling.h, Shirley and Chiu
 * 1997 (concentric disk), Heitz 2019 (the triangle map), Duff et al. 2017
 * (orthonormal basis), Walker 1977 / Vose 1991 (alias table). core/warp_table.h
 * names these warps for `mcvar warp` and the chi-square tests. */
#ifndef MC_WARP_H
#define MC_WARP_H

#include <stddef.h>

#include "core/trig.h"
#include "core/vec.h"

typedef struct mc_vec2 {
    double x, y;
} mc_vec2;

/* Orthonormal basis (t, b, n) from a unit normal n, no singularity (Duff et al.).
 * Inline, like vec.h: a call passes n through memory and returns through it. */
static inline void mc_onb_from_normal(mc_vec3 n, mc_vec3 *t, mc_vec3 *b)
{
    /* Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin 2017,
     * "Building an Orthonormal Basis, Revisited", listing 3: the branchless form
     * of Frisvad's basis with the singularity at n.z = -1 removed by the sign. */
    double sign = copysign(1.0, n.z);
    double a = -1.0 / (sign + n.z);
    double c = n.x * n.y * a;
    *t = mc_vec3_make(1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x);
    *b = mc_vec3_make(c, sign + n.y * n.y * a, -n.y);
}

/* Hemispheres about +z (mc_to_axis / mc_from_axis below turn them to any axis). */
/* Hanrahan's naive map: theta = pi/2 u0, phi = 2 pi u1. pdf in solid angle
 * 1 / (pi^2 sin theta). */
mc_vec3 mc_sample_hemisphere_naive(mc_vec2 u);
double mc_hemisphere_naive_pdf(mc_vec3 w);
mc_vec2 mc_invert_hemisphere_naive(mc_vec3 w);
/* Uniform by solid angle: cos theta = u0, phi = 2 pi u1; pdf 1/(2 pi). */
mc_vec3 mc_sample_hemisphere_uniform(mc_vec2 u);
double mc_hemisphere_uniform_pdf(mc_vec3 w);
mc_vec2 mc_invert_hemisphere_uniform(mc_vec3 w);
/* Cosine-weighted (Malley's method through the concentric disk); pdf cos/pi.
 * u0 = 0 or u1 = 0 lands on the rim of the disk, the horizon, where pdf is 0. */
mc_vec3 mc_sample_hemisphere_cosine(mc_vec2 u);
double mc_hemisphere_cosine_pdf(mc_vec3 w);
mc_vec2 mc_invert_hemisphere_cosine(mc_vec3 w);

/* Uniform cone about +z with cos_max in [-1, 1) (cos_max = 1 is a single
 * direction, which has no density); pdf 1 / (2 pi (1 - cos_max)). 1 - cos theta
 * is sampled directly (uniform on [0, 1 - cos_max]), so cos_max -> 1 keeps its
 * precision: 1 - cos_max is exact for cos_max >= 0.5. u0 = 0 is the axis. */
mc_vec3 mc_sample_cone(mc_vec2 u, double cos_max);
double mc_cone_pdf(mc_vec3 w, double cos_max);
mc_vec2 mc_invert_cone(mc_vec3 w, double cos_max);

/* Phong lobe cos^n about +z, n >= 0 (tested to 1e9): pdf (n+1)/(2 pi) cos^n theta
 * on the hemisphere; cos theta = (1 - u0)^(1/(n+1)) computed as exp(L) and
 * 1 - cos theta as -expm1(L), L = log1p(-u0)/(n+1), so large n does not collapse
 * to the axis and u0 = 0 (the axis) never takes log(0). */
mc_vec3 mc_sample_phong_lobe(mc_vec2 u, double n);
double mc_phong_lobe_pdf(mc_vec3 w, double n);
mc_vec2 mc_invert_phong_lobe(mc_vec3 w, double n);

/* 1 - cos theta of a unit direction about +z, as sin^2 / (1 + cos) when cos > 0:
 * no cancellation near the pole, so narrow cones keep their digits. */
double mc_one_minus_cos_theta(mc_vec3 w);
/* The azimuth of w about +z as a fraction of a turn, in [0, 1). */
double mc_azimuth_turns(mc_vec3 w);

/* The same warps about an arbitrary unit axis. */
mc_vec3 mc_to_axis(mc_vec3 local, mc_vec3 axis);   /* local +z -> axis */
mc_vec3 mc_from_axis(mc_vec3 world, mc_vec3 axis); /* inverse of mc_to_axis */

/* Unit disk: pdf 1/pi in area. */
mc_vec2 mc_sample_disk_polar(mc_vec2 u);          /* r = sqrt(u0), phi = 2 pi u1 */
mc_vec2 mc_invert_disk_polar(mc_vec2 p);
mc_vec2 mc_sample_disk_concentric(mc_vec2 u);     /* Shirley and Chiu 1997 */
mc_vec2 mc_invert_disk_concentric(mc_vec2 p);
/* Shirley and Chiu 1997: concentric squares of [-1,1]^2 go to concentric
 * circles, each of the four wedges |x| > |y|, |y| >= |x| linearly in angle. The
 * map preserves area fractions and adjacency, so stratified u stay stratified.
 * mc_sample_disk_concentric, inline (forced): the cosine hemisphere lifts it,
 * a call would return the point through memory, and a loop of them over rows
 * (the camera's lens, integrands/pixel/camera.c) vectorizes under AVX2. */
__attribute__((always_inline)) static inline mc_vec2 mc_disk_concentric(mc_vec2 u)
{
    double ox = 2.0 * u.x - 1.0, oy = 2.0 * u.y - 1.0;
    /* theta = pi/4 (oy/ox) is the turn (oy/ox)/8; in the top and bottom wedges
     * theta = pi/2 - pi/4 (ox/oy), whose cos and sin are the sin and cos of
     * the turn (ox/oy)/8 (both exact, so no rounding of pi/2 - t), and a
     * turn in [-1/8, 1/8] needs no reduction. The wedge picks operands by
     * bit masks, not by a branch, so that the camera's loop over rows
     * vectorizes (AVX2); alone, a call costs 20.5 ns rather than the branch's
     * 19.1 (bench_disk), and dof-spheres, whose BRDF samples call it one at
     * a time (the cosine hemisphere), renders in the same time either way. */
    bool wide = fabs(ox) > fabs(oy);
    double radius = mc_select(wide, ox, oy);
    mc_sincos t = mc_sincos_turns_reduced(0.125 * (mc_select(wide, oy, ox) / radius));
    mc_vec2 p = {radius * mc_select(wide, t.c, t.s), radius * mc_select(wide, t.s, t.c)};
    /* the centre (a 0 / 0 above) */
    bool centre = ox == 0 && oy == 0;
    return (mc_vec2){mc_select(centre, 0.0, p.x), mc_select(centre, 0.0, p.y)};
}

/* Rejection from the square, drawing pairs from next(state) until one lands in
 * the disk; *tries (if tries is not NULL) counts the pairs drawn (4/pi on
 * average). No inverse: it consumes a random count of uniforms. */
mc_vec2 mc_sample_disk_rejection(double (*next)(void *state), void *state, unsigned *tries);
double mc_disk_pdf(mc_vec2 p);

/* Uniform by area on triangle (a, b, c) (pbrt-v4's area-preserving map) and on
 * the parallelogram p0 + s e1 + t e2; pdf = 1 / area (a degenerate shape, of
 * area 0, has no density: callers reject it). The inverses take the point's
 * coordinates in the shape's plane. */
mc_vec3 mc_sample_triangle(mc_vec2 u, mc_vec3 a, mc_vec3 b, mc_vec3 c);
mc_vec2 mc_invert_triangle(mc_vec3 p, mc_vec3 a, mc_vec3 b, mc_vec3 c);
double mc_triangle_area(mc_vec3 a, mc_vec3 b, mc_vec3 c);
mc_vec3 mc_sample_quad(mc_vec2 u, mc_vec3 p0, mc_vec3 e1, mc_vec3 e2);
mc_vec2 mc_invert_quad(mc_vec3 p, mc_vec3 p0, mc_vec3 e1, mc_vec3 e2);

/* Uniform on the unit sphere: pdf 1/(4 pi). */
mc_vec3 mc_sample_sphere(mc_vec2 u);
double mc_sphere_pdf(void);
mc_vec2 mc_invert_sphere(mc_vec3 w);

/* A sphere light (center, radius) seen from point `from`: directions uniform in
 * the cone it subtends, sin^2 theta_max = r^2 / d^2 and
 * 1 - cos theta_max = sin^2 / (1 + cos), the small-angle Taylor series
 * sin^2/2 + sin^4/8 + ... in closed form (no cancellation at any distance). From
 * a point inside (or on) the sphere the cone is the whole sphere of directions
 * (pdf 1/(4 pi)). Returns the direction and writes the solid-angle pdf; a sphere
 * too small to resolve from `from` (1 - cos theta_max underflows) gives pdf 0,
 * the sample to be rejected. */
mc_vec3 mc_sample_sphere_cone(mc_vec2 u, mc_vec3 center, double radius, mc_vec3 from,
                              double *pdf);
double mc_sphere_cone_pdf(mc_vec3 w, mc_vec3 center, double radius, mc_vec3 from);
mc_vec2 mc_invert_sphere_cone(mc_vec3 w, mc_vec3 center, double radius, mc_vec3 from);

/* Area density to solid-angle density: pdf_area * r^2 / |cos theta_l|, and 0
 * (the sample is to be rejected) when r^2 or cos theta_l is 0 or not finite,
 * pdf_area is negative or not finite, or the quotient overflows. Inline: one
 * division and its guards, called once a light sample.
 * dA = r^2 / |cos theta_l| dOmega, so p_omega = p_A r^2 / |cos theta_l|. At
 * r = 0 or a grazing light the ratio is 0/0 or x/0: the sample carries no
 * usable density and is rejected (pdf 0) rather than poisoning a sum with NaN. */
static inline double mc_area_to_solid_angle_pdf(double pdf_area, double dist2, double cos_light)
{
    double c = fabs(cos_light);
    if (!(pdf_area >= 0) || !(dist2 > 0) || !(c > 0) || !isfinite(dist2) || !isfinite(pdf_area))
        return 0.0;
    double p = pdf_area * dist2 / c;
    return isfinite(p) ? p : 0.0;
}

/* Piecewise-constant 1-D distribution over n bins of [0,1) (pbrt's
 * PiecewiseConstant1D), in core/distribution.c. init returns 0, or -1 (and
 * leaves d empty) when n == 0, a weight is negative or not finite, their sum
 * overflows, or memory runs out. All-zero weights give the uniform distribution.
 * A bin of weight 0 is never chosen. Caller frees with mc_distribution1d_free
 * (which accepts NULL and an emptied d). Output pointers may be NULL. */
typedef struct mc_distribution1d {
    size_t n;
    double *func; /* n, the weights (all 1 when every weight was 0) */
    double *cdf;  /* n + 1 */
    double integral;
} mc_distribution1d;
int mc_distribution1d_init(mc_distribution1d *d, const double *weights, size_t n);
void mc_distribution1d_free(mc_distribution1d *d);
/* Continuous sample in [0,1) with its pdf; *bin gets the bin, and the sample
 * lies in [bin/n, (bin+1)/n) exactly, so its pdf is that bin's. The discrete
 * form returns the bin with its pmf and the rest of u, rescaled to [0, 1). */
double mc_distribution1d_sample(const mc_distribution1d *d, double u, double *pdf, size_t *bin);
size_t mc_distribution1d_sample_discrete(const mc_distribution1d *d, double u, double *pmf,
                                         double *u_remapped);
double mc_distribution1d_pmf(const mc_distribution1d *d, size_t bin);

/* Walker's alias table over n weights (Vose's construction): O(1) sampling.
 * init, free and the weight rules as for mc_distribution1d; pmf and
 * u_remapped may be NULL. u_remapped has about 53 - log2(n) random bits. */
typedef struct mc_alias_table {
    size_t n;
    double *prob;   /* n: acceptance probability of bin i */
    size_t *alias;  /* n */
    double *pmf;    /* n: the normalized weights */
} mc_alias_table;
int mc_alias_table_init(mc_alias_table *t, const double *weights, size_t n);
void mc_alias_table_free(mc_alias_table *t);
/* Inline, so that a loop of samples (the camera's filter table) overlaps
 * their loads and divisions across rows. */
static inline size_t mc_alias_table_sample(const mc_alias_table *t, double u, double *pmf,
                                           double *u_remapped)
{
    /* column i = floor(u n), then the position up in that column */
    double un = u * (double)t->n;
    size_t i = (size_t)un;
    if (i >= t->n)
        i = t->n - 1;
    double up = mc_below_one(un - (double)i);
    bool keep = up < t->prob[i];
    /* loaded either way, and chosen by a bit mask: inlined in a loop, GCC
     * made the ternary a branch on this coin flip */
    size_t alias = t->alias[i];
    size_t bin = alias ^ ((i ^ alias) & (0u - (size_t)keep));
    if (pmf)
        *pmf = t->pmf[bin];
    /* the position within the part of the column that was chosen, only when
     * asked for: a light sampler asks for the bin alone */
    if (u_remapped) {
        /* one division, its operands chosen by keep: a coin flip that a
         * branch between two divisions mispredicted (the camera's filter
         * table: dof-spheres render 192 to 175 ns a sample) */
        double p = t->prob[i];
        *u_remapped = mc_below_one(mc_select(keep, up, up - p) / mc_select(keep, p, 1.0 - p));
    }
    return bin;
}

#endif
