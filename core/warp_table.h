/* warp_table.h: the named warps of `mcvar warp` and of the warp tests.
 *
 * Each warp type (a table ending in NULL, as GSL's rng types) has a spec with
 * its parameters (`phong-lobe:n=50,axis=[0,0.6,0.8]`), a sampler that also
 * returns the pdf its own derivation gives at u, the pdf as a function of the
 * sample, and the inverse where one exists: the core/warp.h functions turned
 * to the warp's axis.
 *
 * Each warp also has a chart: a map of its domain onto [0,1]^2 on which the
 * chi-square test and the pictures take their histograms. Expected counts are
 * the integral of pdf(chart(s, t)) |J(s, t)| over each cell. The chart is chosen
 * so that the density on [0,1]^2 is smooth and the support boundary falls on
 * cell edges, so that a fixed Gauss-Legendre rule per cell is accurate, and so
 * that narrow lobes spread over many cells (the test has power there too):
 *
 *   cap        directions at x = 1 - cos theta from the axis, x in [0, x_max]:
 *              s = x / x_max, t = phi / (2 pi); dOmega = 2 pi x_max ds dt.
 *              Cones, the sphere (x_max = 2) and sphere lights (x_max =
 *              1 - cos theta_max, so a cone of 1 - 1e-7 or a sphere seen from
 *              1e4 radii fills the whole chart).
 *   cap-power  hemispheres: s = 1 - cos^m theta, t = phi / (2 pi);
 *              dOmega = 2 pi cos theta / (m (1 - s)) ds dt. m = n + 1 for the
 *              Phong lobe cos^n, 2 for the cosine hemisphere, 1 for the uniform
 *              one: the chart is the lobe's analytic cdf, so its density is 1
 *              everywhere when the pdf is right, and a lobe of n = 1e6 (width
 *              1e-6 in 1 - cos theta) spreads over all 51 rows.
 *   cap-theta  s = theta / theta_max: the naive hemisphere (uniform in theta),
 *              whose 1/sin(theta) density would be singular in the cap chart.
 *   disk       s = r^2, t = phi / (2 pi); dA = pi ds dt.
 *   triangle   barycentrics (b1, b2) = (s, t (1 - s)); dA = 2 area (1 - s) ds dt.
 *   parallelogram  p0 + s e1 + t e2; dA = area ds dt. */
#ifndef MC_WARP_TABLE_H
#define MC_WARP_TABLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/rng.h"
#include "core/spec.h"
#include "core/warp.h"

/* The histogram resolution of the tests and pictures: odd, so that no cell
 * edge sits on a symmetry line of a warp (s rows by t columns). */
enum { MC_WARP_CHART_NS = 51, MC_WARP_CHART_NT = 101 };

typedef enum mc_chart_kind {
    MC_CHART_CAP,
    MC_CHART_CAP_POWER,
    MC_CHART_CAP_THETA,
    MC_CHART_DISK,
    MC_CHART_TRIANGLE,
    MC_CHART_PARALLELOGRAM,
} mc_chart_kind;

typedef struct mc_warp mc_warp;

typedef struct mc_warp_type {
    const char *name;
    const char *help;
    const mc_param *params; /* ends in {NULL} */
    int dim;                /* coordinates of a sample: 2 (x, y) or 3 (x, y, z) */
    bool is_direction;      /* samples are unit vectors */
    bool periodic_u1;       /* u1 is an azimuth: it wraps at 1 (and at u0 = 0, where most
                               of these maps put the pole, it is undefined) */
    mc_status (*setup)(mc_warp *w, const mc_spec *spec, mc_error *err);
    /* The sample at u and, in *pdf, the density the sampler's derivation gives
     * there (computed from u, not from the sample). NULL for disk-rejection,
     * which is not a function of two numbers. */
    mc_vec3 (*sample)(const mc_warp *w, mc_vec2 u, double *pdf);
    double (*pdf)(const mc_warp *w, mc_vec3 x);
    mc_vec2 (*invert)(const mc_warp *w, mc_vec3 x); /* NULL where there is no inverse */
} mc_warp_type;

/* A warp built from a spec. Plain data: copy it freely, nothing to free. */
struct mc_warp {
    const mc_warp_type *type;
    char spec[512];     /* canonical: every parameter spelled out */
    mc_vec3 axis;       /* unit; the pole of hemispheres, cones and lobes */
    double cos_max;     /* cone */
    double n;           /* phong-lobe exponent */
    mc_vec3 p[3];       /* triangle a, b, c; quad p0, e1, e2 */
    double area;        /* triangle, quad */
    mc_vec3 center, from;
    double radius;      /* sphere-cone */
    /* the chart (above) */
    mc_chart_kind chart;
    mc_vec3 chart_axis;
    double chart_x_max; /* cap: 1 - cos theta_max; cap-theta: theta_max = acos(1 - x_max) */
    double chart_m;     /* cap-power: the power m of cos theta */
};

/* Every warp type, in the order `mcvar list warps` shows them; ends in NULL. */
extern const mc_warp_type *const mc_warp_types[];

/* Parse and check a warp spec (unknown name or key, value out of range,
 * zero axis, degenerate shape): MC_EUSAGE with a message naming the problem. */
mc_status mc_warp_parse(const char *text, mc_warp *w, mc_error *err);

/* One sample from the generator (two numbers, or as many as rejection takes);
 * *tries (may be NULL) gets the pairs drawn. For a 2-D warp z is 0. */
mc_vec3 mc_warp_sample(const mc_warp *w, mc_rng *rng, double *pdf, unsigned *tries);
double mc_warp_pdf(const mc_warp *w, mc_vec3 x);

/* The chart of x, or false if x lies outside the warp's domain (beyond a slack
 * of about 1e-9 for rounding: off the unit sphere, outside the cap, off the
 * plane, outside the shape). */
bool mc_warp_chart(const mc_warp *w, mc_vec3 x, mc_vec2 *st);
/* The point at chart coordinates st in (0,1)^2 and, in *jacobian, the measure
 * (steradians or area) per unit of ds dt there. */
mc_vec3 mc_warp_chart_point(const mc_warp *w, mc_vec2 st, double *jacobian);
/* "cap", "cap-power", ...: the chart's name, for output. */
const char *mc_warp_chart_name(const mc_warp *w);
/* The cell (row-major: s row * nt + t column) of x, or -1 outside the domain. */
long mc_warp_cell(const mc_warp *w, mc_vec3 x, int ns, int nt);
/* prob[ns * nt]: the integral of the pdf over each cell, by an order x order
 * Gauss-Legendre rule in chart coordinates. Their sum is the pdf's integral. */
mc_status mc_warp_cell_probabilities(const mc_warp *w, int ns, int nt, int order, double *prob,
                                     mc_error *err);
/* measure[ns * nt]: the solid angle or area of each cell, by the same rule. */
mc_status mc_warp_cell_measures(const mc_warp *w, int ns, int nt, int order, double *measure,
                                mc_error *err);

#endif
