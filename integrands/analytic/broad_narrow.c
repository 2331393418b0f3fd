/* broad_narrow.c: a broad and a narrow component on [0,1], one technique
 * matched to each, for multiple importance sampling (Hanrahan, "Monte Carlo
 * Integration", 2003, "Multiple Importance Sampling"; Veach and Guibas 1995):
 *
 *   f(x) = (1 - m) p_b(x) + m p_n(x),   I = 1,
 *
 * where p(x) = h(x)/Z, h(x) = 1/(w^2 + (x - c)^2), is a Cauchy bump truncated to
 * [0,1]: the broad one at c = 0.5 with width `broad`, the narrow one at `peak`
 * with width `width`; m (`mass`) is the narrow part's share of I.
 *
 * Each p is sampled by inverting its CDF: x = c + w tan(t0 + u (t1 - t0)),
 * t0 = -atan(c/w), t1 = atan((1 - c)/w), and Z = (t1 - t0)/w. The technique
 * "broad" alone misses the peak; "narrow" alone reaches the broad part only
 * through its tails. Under the balance heuristic with n/2 samples each, every
 * sample weighs f/(n/2 (p_b + p_n)), and f/(p_b + p_n) lies between
 * min(m, 1-m) and max(m, 1-m): the MIS variance is far below either technique's
 * (at the defaults 0.036/n against 1.26/n and 14.6/n; tests/test_integrands.c
 * checks V_mis < min(V_broad, V_narrow)). At m = 1/2 it is exactly 0.
 *
 * Second moments, from three 1-D integrals of the bumps (t = x - c):
 *   J2(c,w)   = int h^2 = 1/(2 w^3) [atan s + s/(1+s^2)] from s = -c/w to (1-c)/w
 *   Q(i; j)   = int h_j^2/h_i, with delta = c_j - c_i, since
 *               (w_i^2 + (t + delta)^2) = (w_j^2 + t^2) + (w_i^2 + delta^2 - w_j^2) + 2 delta t:
 *             = Z_j + (w_i^2 + delta^2 - w_j^2) J2_j + delta [1/(w_j^2 + t^2)] from t = 1-c_j to -c_j
 *   X         = int h_b h_n, by partial fractions over the poles c +- i w:
 *               1/prod (x - p_k) = sum_k R_k/(x - p_k), R_k = 1/prod_{q != k} (p_k - p_q),
 *               int_0^1 dx/(x - p) = log(1 - p) - log(-p) (principal logs: x - p
 *               never meets the cut, its imaginary part is -Im p != 0);
 *               the conjugate poles give the conjugate terms.
 * Then E_uniform = (1-m)^2 J2_b/Z_b^2 + 2m(1-m) X/(Z_b Z_n) + m^2 J2_n/Z_n^2,
 *      E_broad   = (1-m)^2 + 2m(1-m) + m^2 (Z_b/Z_n^2) Q(b; n),
 *      E_narrow  = (1-m)^2 (Z_n/Z_b^2) Q(n; b) + 2m(1-m) + m^2.
 * width <= broad/4 keeps the poles apart, so the partial fractions do not
 * cancel. Smooth in one dimension: stratified order -3.
 * Defaults: mass 0.3, peak 0.7, width 0.01, broad 0.5. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>

enum { BROAD = 0, NARROW = 1 };

typedef struct bump {
    double c, w, z; /* centre, width, Z = int_0^1 h */
    double t0, t1;  /* the angles of the inverse CDF */
} bump;

typedef struct broad_narrow {
    double mass;
    bump b[2];
} broad_narrow;

static const mc_param broad_narrow_params[] = {
    {"mass", "real", "0.3", "the narrow component's share of the integral, in [0, 1]"},
    {"peak", "real", "0.7", "centre of the narrow component, in [0, 1]"},
    {"width", "real", "0.01", "width of the narrow component, in [1e-4, 0.25], <= broad/4"},
    {"broad", "real", "0.5", "width of the broad component (centred at 0.5), in [0.05, 10]"},
    {NULL, NULL, NULL, NULL},
};

static bump make_bump(double c, double w)
{
    bump b = {.c = c, .w = w, .t0 = -atan(c / w), .t1 = atan((1.0 - c) / w)};
    b.z = (b.t1 - b.t0) / w;
    return b;
}

static double bump_pdf(const bump *b, double x)
{
    double t = x - b->c;
    return x >= 0.0 && x < 1.0 ? 1.0 / ((b->w * b->w + t * t) * b->z) : 0.0;
}

static void broad_narrow_eval(const mc_integrand *ig, const void *ctx, const double *x,
                              size_t count, double *f, mc_counters *counters)
{
    const broad_narrow *p = ig->data;
    for (size_t i = 0; i < count; i++)
        f[i] = (1.0 - p->mass) * bump_pdf(&p->b[BROAD], x[i]) + p->mass * bump_pdf(&p->b[NARROW], x[i]);
}

static void bump_sample(const bump *b, const double *u, size_t count, double *x, double *pdf)
{
    for (size_t i = 0; i < count; i++) {
        double v = b->c + b->w * tan(b->t0 + u[i] * (b->t1 - b->t0));
        /* Rounding may step just outside [0, 1). */
        x[i] = v < 0.0 ? 0.0 : v < 1.0 ? v : nextafter(1.0, 0.0);
        pdf[i] = bump_pdf(b, x[i]);
    }
}

static void broad_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                         double *x, double *pdf, mc_counters *counters)
{
    bump_sample(&((const broad_narrow *)ig->data)->b[BROAD], u, count, x, pdf);
}

static void narrow_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                          double *x, double *pdf, mc_counters *counters)
{
    bump_sample(&((const broad_narrow *)ig->data)->b[NARROW], u, count, x, pdf);
}

static void broad_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                      double *pdf, mc_counters *counters)
{
    const bump *b = &((const broad_narrow *)ig->data)->b[BROAD];
    for (size_t i = 0; i < count; i++)
        pdf[i] = bump_pdf(b, x[i]);
}

static void narrow_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                       double *pdf, mc_counters *counters)
{
    const bump *b = &((const broad_narrow *)ig->data)->b[NARROW];
    for (size_t i = 0; i < count; i++)
        pdf[i] = bump_pdf(b, x[i]);
}

/* J2 = int_0^1 h^2. */
static double bump_square(const bump *b)
{
    double s1 = (1.0 - b->c) / b->w, s0 = b->c / b->w;
    return (atan(s1) + s1 / (1.0 + s1 * s1) + atan(s0) + s0 / (1.0 + s0 * s0)) /
           (2.0 * b->w * b->w * b->w);
}

/* Q(i; j) = int_0^1 h_j^2 / h_i. */
static double bump_ratio(const bump *i, const bump *j)
{
    double delta = j->c - i->c, wj2 = j->w * j->w;
    double t0 = -j->c, t1 = 1.0 - j->c;
    return j->z + (i->w * i->w + delta * delta - wj2) * bump_square(j) +
           delta * (1.0 / (wj2 + t0 * t0) - 1.0 / (wj2 + t1 * t1));
}

/* re + i im for finite parts (CMPLX is not in every compiler's complex.h). */
static double complex complex_of(double re, double im) { return re + im * I; }

/* X = int_0^1 h_a h_b. */
static double bump_cross(const bump *a, const bump *b)
{
    double complex p[4] = {complex_of(a->c, a->w), complex_of(a->c, -a->w), complex_of(b->c, b->w),
                           complex_of(b->c, -b->w)};
    double complex sum = 0.0;
    for (int k = 0; k < 4; k += 2) {
        double complex q = 1.0;
        for (int j = 0; j < 4; j++)
            if (j != k)
                q *= p[k] - p[j];
        sum += (clog(1.0 - p[k]) - clog(-p[k])) / q;
    }
    return 2.0 * creal(sum);
}

static mc_status broad_narrow_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    double mass, peak, width, broad;
    mc_status s = mc_spec_real(spec, "mass", 0.3, 0.0, 1.0, &mass, err);
    if (!s)
        s = mc_spec_real(spec, "peak", 0.7, 0.0, 1.0, &peak, err);
    if (!s)
        s = mc_spec_real(spec, "width", 0.01, 1e-4, 0.25, &width, err);
    if (!s)
        s = mc_spec_real(spec, "broad", 0.5, 0.05, 10.0, &broad, err);
    if (!s && width > 0.25 * broad)
        s = mc_error_set(err, MC_EUSAGE,
                         "spec '%s': width = %g must be at most broad/4 = %g (the narrow "
                         "component must be narrower than the broad one)",
                         spec->text, width, 0.25 * broad);
    if (s)
        return s;
    broad_narrow *p = malloc(sizeof *p);
    if (!p)
        return mc_error_set(err, MC_EIO, "out of memory");
    p->mass = mass;
    p->b[BROAD] = make_bump(0.5, broad);
    p->b[NARROW] = make_bump(peak, width);
    ig->data = p;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "broad-narrow:mass=");
    mc_strbuf_real(&sb, mass);
    mc_strbuf_printf(&sb, ",peak=");
    mc_strbuf_real(&sb, peak);
    mc_strbuf_printf(&sb, ",width=");
    mc_strbuf_real(&sb, width);
    mc_strbuf_printf(&sb, ",broad=");
    mc_strbuf_real(&sb, broad);
    ig->canonical = mc_strbuf_take(&sb);

    const bump *b = &p->b[BROAD], *n = &p->b[NARROW];
    double m = mass, m1 = 1.0 - mass;
    ig->domain = "unit-cube";
    ig->measure = 1.0;
    ig->dim_x = 1;
    ig->eval = broad_narrow_eval;
    ig->n_techniques = 3;
    ig->techniques[0] = mc_technique_unit_cube(1);
    ig->techniques[0].second_moment = m1 * m1 * bump_square(b) / (b->z * b->z) +
                                      2.0 * m * m1 * bump_cross(b, n) / (b->z * n->z) +
                                      m * m * bump_square(n) / (n->z * n->z);
    ig->techniques[1] = (mc_technique){
        .name = "broad",
        .dim_u = 1,
        .sample = broad_sample,
        .pdf = broad_pdf,
        .second_moment = m1 * m1 + 2.0 * m * m1 + m * m * b->z / (n->z * n->z) * bump_ratio(b, n),
    };
    ig->techniques[2] = (mc_technique){
        .name = "narrow",
        .dim_u = 1,
        .sample = narrow_sample,
        .pdf = narrow_pdf,
        .second_moment = m1 * m1 * n->z / (b->z * b->z) * bump_ratio(n, b) + 2.0 * m * m1 + m * m,
    };
    mc_analytic_prefer_lowest_moment(ig);
    ig->n_mis_default = 2;
    ig->mis_default[0] = 1;
    ig->mis_default[1] = 2;
    mc_analytic_set_reference(ig, 1.0);
    ig->stratified_slope = -3.0;
    return MC_OK;
}

static void broad_narrow_destroy(mc_integrand *ig) { free(ig->data); }

const mc_integrand_type mc_integrand_broad_narrow = {
    .name = "broad-narrow",
    .summary = "a broad and a narrow Cauchy bump on [0,1], a technique for each (MIS); I = 1",
    .params = broad_narrow_params,
    .create = broad_narrow_create,
    .destroy = broad_narrow_destroy,
};
