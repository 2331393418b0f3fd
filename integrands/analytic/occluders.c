/* occluders.c: a factorized integrand f = c v on [0,1)^2 whose v is costly,
 * the analytic stand-in for direct lighting with shadow rays (Hanrahan,
 * "Monte Carlo Integration", 2003, "Russian Roulette"):
 *
 *   c(x, y) = 4 x y                   (the cheap factor: an unoccluded falloff)
 *   v(x, y) = 0 inside any of K disks, 1 elsewhere (the "shadow ray")
 *
 * v tests the point against all K disks in turn, stopping at the first hit as
 * an any-hit ray query does: O(K) real work per visible point.
 *
 * Layout: the square is cut into g x g cells, g = ceil(sqrt(K)); disk i sits in
 * cell (i mod g, i div g) with radius r = sqrt(coverage / (K pi)), its centre
 * jittered inside the cell by a fixed hash of i (SplitMix64) but never closer
 * than r to the cell's edges. The disks are thus disjoint and inside the square,
 * and covered area = coverage exactly.
 *
 * Closed forms: over a disk of centre (a, b), radius r, with s, t the offsets,
 * int s^2 = int t^2 = pi r^4/4 and int s^2 t^2 = pi r^6/24 (odd moments vanish):
 *   int_disk 4xy        = 4 a b pi r^2
 *   int_disk 16 x^2 y^2 = 16 [a^2 b^2 pi r^2 + (a^2 + b^2) pi r^4/4 + pi r^6/24]
 *   int_disk 8 x y^2    = 8 a [b^2 pi r^2 + pi r^4/4]
 * and over the square int c = 1, int c^2 = 16/9, int 8 x y^2 = 4/3. So
 *   I = 1 - sum_i int_disk_i c, and, since v^2 = v, the second moments are
 *   uniform   p = 1:     int c^2 v   = 16/9 - sum_i int_disk_i c^2
 *   ramp      p = 2x:    int c^2 v/p = 4/3 - sum_i int_disk_i 8 x y^2
 *   bilinear  p = 4xy:   int c^2 v/p = int c v = I (c/p = 1: only v's variance is left)
 * Sampling: ramp x = sqrt u_0, y = u_1; bilinear x = sqrt u_0, y = sqrt u_1.
 * ramp is the preferred technique although bilinear has the lower variance:
 * ramp follows c in x only, so c/p = 2y still varies, and that is what roulette
 * (whose default is the preferred technique) decides on; under bilinear c/p is
 * constant and roulette has nothing to do. The circles are discontinuities:
 * stratified order -1.5.
 * Defaults: k = 64, coverage = 0.4. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>
#include <stdlib.h>

#include "core/rng.h"

typedef struct occluders {
    long k;
    double coverage, r2;
    double *cx, *cy; /* k centres */
} occluders;

static const mc_param occluders_params[] = {
    {"k", "int", "64", "number of disk occluders, 1 to 4096"},
    {"coverage", "real", "0.4",
     "occluded fraction of the square, in (0, 0.81 (pi/4) k/g^2], g = ceil(sqrt k)"},
    {NULL, NULL, NULL, NULL},
};

static double visibility(const occluders *o, double x, double y)
{
    for (long i = 0; i < o->k; i++) {
        double dx = x - o->cx[i], dy = y - o->cy[i];
        if (dx * dx + dy * dy < o->r2)
            return 0.0;
    }
    return 1.0;
}

static void occluders_eval(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                           double *f, mc_counters *counters)
{
    const occluders *o = ig->data;
    for (size_t i = 0; i < count; i++) {
        double px = x[2 * i], py = x[2 * i + 1];
        f[i] = 4.0 * px * py * visibility(o, px, py);
    }
    counters->visibility += count;
}

static void occluders_cheap(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                            double *c, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        c[i] = 4.0 * x[2 * i] * x[2 * i + 1];
}

static double occluders_visibility(const mc_integrand *ig, const void *ctx, const double *x,
                                   mc_counters *counters)
{
    return visibility(ig->data, x[0], x[1]);
}

static bool in_unit_square(const double *x) { return x[0] >= 0.0 && x[0] < 1.0 && x[1] >= 0.0 && x[1] < 1.0; }

static void ramp_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                        double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        x[2 * i] = sqrt(u[2 * i]);
        x[2 * i + 1] = u[2 * i + 1];
        pdf[i] = 2.0 * x[2 * i];
    }
}

static void ramp_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                     double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = in_unit_square(x + 2 * i) ? 2.0 * x[2 * i] : 0.0;
}

static void bilinear_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                            double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        x[2 * i] = sqrt(u[2 * i]);
        x[2 * i + 1] = sqrt(u[2 * i + 1]);
        pdf[i] = 4.0 * x[2 * i] * x[2 * i + 1];
    }
}

static void bilinear_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                         double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = in_unit_square(x + 2 * i) ? 4.0 * x[2 * i] * x[2 * i + 1] : 0.0;
}

static void occluders_destroy(mc_integrand *ig)
{
    occluders *o = ig->data;
    if (o) {
        free(o->cx);
        free(o->cy);
    }
    free(o);
}

static mc_status occluders_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    long k;
    double coverage;
    mc_status s = mc_spec_int(spec, "k", 64, 1, 4096, &k, err);
    if (!s)
        s = mc_spec_real(spec, "coverage", 0.4, 0.0, 1.0, &coverage, err);
    if (s)
        return s;
    long g = 1;
    while (g * g < k)
        g++;
    double cell = 1.0 / (double)g;
    double r = sqrt(coverage / ((double)k * M_PI));
    /* Leave 10% of a cell for the jitter. */
    double max_coverage = 0.9 * 0.9 * M_PI / 4.0 * (double)k / (double)(g * g);
    if (!(coverage > 0.0) || coverage > max_coverage)
        return mc_error_set(err, MC_EUSAGE,
                            "spec '%s': coverage = %g must be in (0, %.4g] for k = %ld "
                            "(disjoint disks in a %ld x %ld grid of cells)",
                            spec->text, coverage, max_coverage, k, g, g);
    occluders *o = calloc(1, sizeof *o);
    if (!o)
        return mc_error_set(err, MC_EIO, "out of memory");
    o->k = k;
    o->coverage = coverage;
    o->r2 = r * r;
    o->cx = malloc((size_t)k * sizeof *o->cx);
    o->cy = malloc((size_t)k * sizeof *o->cy);
    ig->data = o;
    if (!o->cx || !o->cy) {
        occluders_destroy(ig);
        ig->data = NULL;
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    uint64_t state = 0x6f63636c75646572ull; /* fixed: the layout is part of the spec */
    double room = cell - 2.0 * r;
    double pi = M_PI, r2 = r * r, r4 = r2 * r2, r6 = r4 * r2;
    double sum_c = 0.0, sum_c2 = 0.0, sum_ramp = 0.0;
    for (long i = 0; i < k; i++) {
        double jx = (double)(mc_splitmix64(&state) >> 11) * 0x1.0p-53;
        double jy = (double)(mc_splitmix64(&state) >> 11) * 0x1.0p-53;
        double a = (double)(i % g) * cell + r + room * jx;
        double b = (double)(i / g) * cell + r + room * jy;
        o->cx[i] = a;
        o->cy[i] = b;
        sum_c += 4.0 * a * b * pi * r2;
        sum_c2 += 16.0 * (a * a * b * b * pi * r2 + (a * a + b * b) * pi * r4 / 4.0 + pi * r6 / 24.0);
        sum_ramp += 8.0 * a * (b * b * pi * r2 + pi * r4 / 4.0);
    }

    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "occluders:k=%ld,coverage=", k);
    mc_strbuf_real(&sb, coverage);
    ig->canonical = mc_strbuf_take(&sb);
    double integral = 1.0 - sum_c;
    ig->domain = "unit-cube";
    ig->measure = 1.0;
    ig->dim_x = 2;
    ig->eval = occluders_eval;
    ig->eval_cheap = occluders_cheap;
    ig->eval_visibility = occluders_visibility;
    ig->n_techniques = 3;
    ig->techniques[0] = mc_technique_unit_cube(2);
    ig->techniques[0].second_moment = 16.0 / 9.0 - sum_c2;
    ig->techniques[1] = (mc_technique){
        .name = "ramp",
        .dim_u = 2,
        .sample = ramp_sample,
        .pdf = ramp_pdf,
        .second_moment = 4.0 / 3.0 - sum_ramp,
    };
    ig->techniques[2] = (mc_technique){
        .name = "bilinear",
        .dim_u = 2,
        .sample = bilinear_sample,
        .pdf = bilinear_pdf,
        .second_moment = integral,
    };
    ig->preferred_technique = 1;
    mc_analytic_set_reference(ig, integral);
    ig->stratified_slope = -1.5;
    return MC_OK;
}

const mc_integrand_type mc_integrand_occluders = {
    .name = "occluders",
    .summary = "4xy times the visibility of K disk occluders in [0,1]^2 (c*v, for roulette)",
    .params = occluders_params,
    .create = occluders_create,
    .destroy = occluders_destroy,
};
