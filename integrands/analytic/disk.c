/* disk.c: the indicator of a disk in the unit square,
 *
 *   f(x) = 1 if |x - c| < r, else 0,   x in [0,1)^2,
 *
 * a 2-D integrand with a discontinuity along a curve. The disk must lie inside
 * the square, so I = pi r^2 exactly, and E[f^2] = I because f^2 = f. Jittered
 * strata cut by the circle keep a variance of order one each and there are
 * O(sqrt n) of them: Var = O(n^-1.5) = O(n^-(1 + 1/d)) with d = 2 (Hanrahan,
 * "Monte Carlo Integration", 2003, "Stratified Sampling"). Default: r = 0.3 at
 * c = (0.5, 0.5). */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>
#include <stdlib.h>

typedef struct disk {
    double r, c[2];
} disk;

static const mc_param disk_params[] = {
    {"r", "real", "0.3", "radius, in (0, 0.5]; the disk must lie inside [0,1]^2"},
    {"c", "real[2]", "0.5", "centre, each in [0, 1]"},
    {NULL, NULL, NULL, NULL},
};

static void disk_eval(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                      double *f, mc_counters *counters)
{
    const disk *k = ig->data;
    double r2 = k->r * k->r;
    for (size_t i = 0; i < count; i++) {
        double dx = x[2 * i] - k->c[0], dy = x[2 * i + 1] - k->c[1];
        f[i] = dx * dx + dy * dy < r2 ? 1.0 : 0.0;
    }
}

static mc_status disk_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    disk *k = calloc(1, sizeof *k);
    if (!k)
        return mc_error_set(err, MC_EIO, "out of memory");
    mc_status s = mc_spec_real(spec, "r", 0.3, 0.0, 0.5, &k->r, err);
    if (!s)
        s = mc_spec_reals(spec, "c", 2, 0.5, 0.0, 1.0, k->c, err);
    if (!s && !(k->r > 0.0))
        s = mc_error_set(err, MC_EUSAGE, "spec '%s': key 'r' must be > 0", spec->text);
    double room = fmin(fmin(k->c[0], 1.0 - k->c[0]), fmin(k->c[1], 1.0 - k->c[1]));
    if (!s && k->r > room)
        s = mc_error_set(err, MC_EUSAGE,
                         "spec '%s': the disk must lie inside [0,1]^2, so r = %g must be at most "
                         "the distance %g from c to the nearest side",
                         spec->text, k->r, room);
    if (s) {
        free(k);
        return s;
    }
    ig->data = k;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "disk:r=");
    mc_strbuf_real(&sb, k->r);
    mc_strbuf_printf(&sb, ",c=");
    mc_strbuf_reals(&sb, k->c, 2, true);
    ig->canonical = mc_strbuf_take(&sb);
    ig->domain = "unit-cube";
    ig->measure = 1.0;
    ig->dim_x = 2;
    ig->eval = disk_eval;
    ig->n_techniques = 1;
    ig->techniques[0] = mc_technique_unit_cube(2);
    double area = M_PI * k->r * k->r;
    ig->techniques[0].second_moment = area;
    ig->preferred_technique = 0;
    mc_analytic_set_reference(ig, area);
    ig->stratified_slope = -1.5;
    return MC_OK;
}

static void disk_destroy(mc_integrand *ig) { free(ig->data); }

const mc_integrand_type mc_integrand_disk = {
    .name = "disk",
    .summary = "indicator of a disk of radius r at c inside [0,1]^2; I = pi r^2",
    .params = disk_params,
    .create = disk_create,
    .destroy = disk_destroy,
};
