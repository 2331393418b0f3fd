/* test_integrands.c: the analytic integrand suite (integrands/analytic/)
 * against computations that share none of its closed forms.
 *
 * Theory checked, and how:
 * 1. Closed forms. Every exact integral and every technique's second moment
 *    E_p[(f/p)^2] = int f^2/p is compared with GSL adaptive quadrature (QAGS,
 *    and QAGP at known kinks and cuts) of the
 *    integrand's own eval() and pdf() callbacks (for indicators of disks, the
 *    jumps are located by bisection first): 1-D, nested 2-D over the unit
 *    square, the hemisphere as int dphi int dz (dw = dz dphi), and the outer
 *    stage of `separable` as one more nested level. Tolerance: relative, per
 *    case (1e-9 for smooth integrands). Where theory says a second moment is
 *    infinite the closed form must be +Inf, and finite everywhere else.
 * 2. Genz families at d = 1, 2, 5, 10: the closed forms against the definitions
 *    in docs/DESIGN.md, re-implemented here: products of 1-D quadratures for the
 *    product families, the complex product prod (int cos(a x) + i int sin(a x))
 *    for oscillatory, and for corner-peak the Laplace form
 *      E[(1 + a.x)^-m] = Gamma(m)^-1 int_0^inf s^(m-1) e^-s prod_i (1 - e^(-a_i s))/(a_i s) ds
 *    by QAGIU (tolerance 1e-10). eval() must match the definition at random
 *    points to 1e-12.
 * 3. Techniques: at 1000 samples each, pdf() at the sampled point equals the
 *    pdf that sample() returned (1e-9 relative) and the point lies in the domain.
 * 4. Unbiasedness: for every technique of finite variance, the mean of
 *    N one-sample estimates term + f/p is within z of the reference:
 *    |mean - I| / (S/sqrt N) < z, and where f/p is bounded (finite fourth
 *    moment) the mean of (f/p)^2 is within z of the closed-form second moment.
 *    Family-wise level alpha = 0.01 over all these z-tests with a Sidak
 *    correction (core/stats.h mc_sidak); fixed seeds.
 * 5. broad-narrow: the balance-heuristic MIS variance with n/2 samples per
 *    technique, V_mis = (2/n) [int f^2/(p_b + p_n) - sum_i (int f p_i/(p_b + p_n))^2],
 *    by quadrature, is below min(V_broad, V_narrow) = (E_t - I^2)/n.
 * 6. Specs: canonical specs re-create the same integrand; out-of-range values
 *    are rejected with MC_EUSAGE.
 * Deliberately wrong cases that must fail: a 1% wrong reference under the
 * z-test, the naive double vertex sum of corner-peak at d = 10 against the
 * Laplace form, a closed form perturbed by 1e-7 against quadrature, and a pdf
 * from the wrong technique. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "core/stats.h"
#include "integrands/analytic/analytic.h"
#include "integrands/integrand.h"
#include "tests/check.h"
#include "tests/integrand_probe.h"

static mc_integrand *make(const char *spec)
{
    mc_integrand *ig;
    mc_error err;
    if (mc_integrand_create(spec, &ig, &err)) {
        check(false, "create %s: %s", spec, err.msg);
        return NULL;
    }
    return ig;
}

/* GSL_EROUND says roundoff kept the requested tolerance out of reach: the
 * result is as good as double allows, and the comparison that follows judges
 * it. Any other failure makes a quadrature unusable. */
static bool quad_ok(int status) { return status == GSL_SUCCESS || status == GSL_EROUND; }

static double rel_diff(double a, double b)
{
    if (a == b)
        return 0.0;
    return fabs(a - b) / fmax(fabs(a), fabs(b));
}

/* ---- Quadrature of an integrand's callbacks ---------------------------- */

enum { AXIS_OUTER, AXIS_CUBE, AXIS_PHI, AXIS_Z };
enum { QUAD_LIMIT = 10000, MAX_LEVELS = 4 };

typedef struct axis {
    int kind, index; /* index: the coordinate, for AXIS_CUBE */
    double lo, hi, brk;
} axis;

typedef struct quad {
    const mc_integrand *ig;
    int technique; /* -1: int f; else E[(term + f/p)^2] under that technique */
    bool smooth;   /* false: the innermost level is piecewise (integrate_piecewise) */
    double epsrel;
    int levels;
    axis axes[MAX_LEVELS];
    double x[MC_MAX_DIM_X];
    double phi;
    _Alignas(max_align_t) unsigned char ctx[MC_MAX_CTX];
    double term;
    bool inner_zero;
    int status;
    gsl_integration_workspace *ws[MAX_LEVELS];
    mc_counters counters;
} quad;

typedef struct level_param {
    quad *q;
    int level;
} level_param;

static double integrate_level(quad *q, int level);

static double point_value(quad *q)
{
    const mc_integrand *ig = q->ig;
    const void *ctx = ig->d_outer ? q->ctx : NULL;
    double f, p;
    ig->eval(ig, ctx, q->x, 1, &f, &q->counters);
    if (q->technique < 0)
        return f;
    ig->techniques[q->technique].pdf(ig, ctx, q->x, 1, &p, &q->counters);
    if (!(p > 0.0))
        return 0.0;
    double w = q->term + f / p;
    return w * w * p;
}

static double level_fn(double t, void *params)
{
    level_param *lp = params;
    quad *q = lp->q;
    const axis *ax = &q->axes[lp->level];
    switch (ax->kind) {
    case AXIS_OUTER: {
        mc_outer_result r = probe_outer(q->ig, &t, q->ctx, &q->counters);
        q->term = probe_term(q->ig, r);
        if (r.inner_zero)
            return q->technique < 0 ? q->term : q->term * q->term;
        double inner = integrate_level(q, lp->level + 1);
        return q->technique < 0 ? q->term + inner : inner;
    }
    case AXIS_CUBE:
        q->x[ax->index] = t;
        break;
    case AXIS_PHI:
        q->phi = t;
        break;
    case AXIS_Z: {
        double s = sqrt(fmax(0.0, 1.0 - t * t));
        q->x[0] = s * cos(q->phi);
        q->x[1] = s * sin(q->phi);
        q->x[2] = t;
        break;
    }
    }
    return lp->level + 1 < q->levels ? integrate_level(q, lp->level + 1) : point_value(q);
}

/* The innermost level of a discontinuous integrand (indicators of disks): f
 * jumps between 0 and non-zero. Scan SCAN cell midpoints, bisect each change
 * of state to 1e-15, and integrate the smooth non-zero pieces by QAGS. A piece
 * shorter than a cell (a chord near a tangent) can be missed; it weighs
 * O(cell^3) in the outer integral. */
enum { SCAN = 1024 };

static double integrate_piecewise(quad *q, int level)
{
    const axis *ax = &q->axes[level];
    level_param lp = {q, level};
    gsl_function fn = {level_fn, &lp};
    double h = (ax->hi - ax->lo) / SCAN;
    double cut[SCAN + 1];
    int n = 0;
    cut[n++] = ax->lo;
    bool prev = level_fn(ax->lo + 0.5 * h, &lp) != 0.0;
    for (int k = 1; k < SCAN; k++) {
        double t = ax->lo + (k + 0.5) * h;
        bool cur = level_fn(t, &lp) != 0.0;
        if (cur == prev)
            continue;
        double lo = t - h, hi = t; /* lo in the previous state, hi in the new one */
        while (hi - lo > 1e-15) {
            double mid = 0.5 * (lo + hi);
            if ((level_fn(mid, &lp) != 0.0) == prev)
                lo = mid;
            else
                hi = mid;
        }
        cut[n++] = 0.5 * (lo + hi);
        prev = cur;
    }
    cut[n++] = ax->hi;
    double sum = 0.0;
    for (int i = 0; i + 1 < n; i++) {
        if (level_fn(0.5 * (cut[i] + cut[i + 1]), &lp) == 0.0)
            continue;
        double result, abserr;
        int status = gsl_integration_qags(&fn, cut[i], cut[i + 1], 0.0, q->epsrel, QUAD_LIMIT,
                                          q->ws[level], &result, &abserr);
        if (status && !q->status)
            q->status = status;
        sum += result;
    }
    return sum;
}

static double integrate_level(quad *q, int level)
{
    if (!q->smooth && level == q->levels - 1)
        return integrate_piecewise(q, level);
    const axis *ax = &q->axes[level];
    level_param lp = {q, level};
    gsl_function fn = {level_fn, &lp};
    double result = 0.0, abserr = 0.0;
    int status;
    if (isfinite(ax->brk) && ax->brk > ax->lo && ax->brk < ax->hi) {
        double pts[3] = {ax->lo, ax->brk, ax->hi};
        status = gsl_integration_qagp(&fn, pts, 3, 0.0, q->epsrel, QUAD_LIMIT, q->ws[level],
                                      &result, &abserr);
    } else {
        status = gsl_integration_qags(&fn, ax->lo, ax->hi, 0.0, q->epsrel, QUAD_LIMIT,
                                      q->ws[level], &result, &abserr);
    }
    if (status && !q->status)
        q->status = status;
    return result;
}

/* int f (technique -1) or E_t[(term + f/p)^2] by nested quadrature; brk gives
 * a breakpoint per unit-cube axis (NaN: none). *status gets the first GSL error. */
static double quadrature(const mc_integrand *ig, int technique, bool smooth, double epsrel,
                         const double brk[2], int *status)
{
    quad *q = calloc(1, sizeof *q);
    q->ig = ig;
    q->technique = technique;
    q->smooth = smooth;
    q->epsrel = epsrel;
    if (ig->d_outer == 1)
        q->axes[q->levels++] = (axis){AXIS_OUTER, 0, 0.0, 1.0, NAN};
    if (!strcmp(ig->domain, "hemisphere")) {
        q->axes[q->levels++] = (axis){AXIS_PHI, 0, 0.0, 2.0 * M_PI, NAN};
        q->axes[q->levels++] = (axis){AXIS_Z, 0, 0.0, 1.0, NAN};
    } else {
        for (int k = 0; k < ig->dim_x; k++)
            q->axes[q->levels++] = (axis){AXIS_CUBE, k, 0.0, 1.0, brk ? brk[k] : (double)NAN};
    }
    for (int l = 0; l < q->levels; l++)
        q->ws[l] = gsl_integration_workspace_alloc(QUAD_LIMIT);
    double result = integrate_level(q, 0);
    *status = q->status;
    for (int l = 0; l < q->levels; l++)
        gsl_integration_workspace_free(q->ws[l]);
    free(q);
    return result;
}

/* ---- 1: closed forms against quadrature of the callbacks --------------- */

typedef struct quad_case {
    const char *spec;
    double tol;           /* relative */
    bool smooth;
    double brk[2];        /* breakpoints per axis, NaN: none */
    const char *infinite; /* techniques whose second moment theory says is infinite */
} quad_case;

#define NB {NAN, NAN}
static const quad_case quad_cases[] = {
    {"poly:k=0", 1e-10, true, NB, ""},
    {"poly:k=1", 1e-10, true, NB, ""},
    {"poly:k=3", 1e-10, true, NB, ""},
    {"poly:k=10", 1e-10, true, NB, ""},
    {"genz-oscillatory:d=1,a=2,u=0.5", 1e-10, true, NB, ""},
    {"genz-oscillatory:d=2,a=[3,1],u=[0.2,0.9]", 1e-9, true, NB, ""},
    {"genz-product-peak:d=1,a=5,u=0.3", 1e-10, true, {0.3, NAN}, ""},
    {"genz-product-peak:d=2,a=[5,20],u=[0.1,0.9]", 1e-9, true, {0.1, 0.9}, ""},
    {"genz-corner-peak:d=1,a=1", 1e-10, true, NB, ""},
    {"genz-corner-peak:d=2,a=[1,0.001]", 1e-9, true, NB, ""},
    {"genz-corner-peak:d=2,a=[30,2]", 1e-9, true, NB, ""},
    {"genz-gaussian:d=1,a=5,u=0.5", 1e-10, true, {0.5, NAN}, ""},
    {"genz-gaussian:d=2,a=[5,0],u=[0.3,0.5]", 1e-9, true, {0.3, 0.5}, ""},
    {"genz-continuous:d=1,a=5,u=0.4", 1e-10, true, {0.4, NAN}, ""},
    {"genz-continuous:d=2,a=[5,2],u=[0.3,0.8]", 1e-9, true, {0.3, 0.8}, ""},
    {"genz-discontinuous:d=1,a=2,u=0.5", 1e-10, true, {0.5, NAN}, ""},
    {"genz-discontinuous:d=2,a=[2,-1],u=[0.3,0.8]", 1e-9, true, {0.3, 0.8}, ""},
    {"disk", 1e-7, false, NB, ""},
    {"disk:r=0.1,c=[0.2,0.7]", 1e-7, false, NB, ""},
    {"separable", 1e-10, true, NB, ""},
    {"separable:b=-2", 1e-10, true, NB, ""},
    {"separable:b=0", 1e-10, true, NB, ""},
    {"cos-power:n=0", 1e-10, true, NB, "cosine"},
    {"cos-power:n=0.25", 1e-9, true, NB, ""},
    {"cos-power:n=1", 1e-10, true, NB, ""},
    {"cos-power:n=4", 1e-10, true, NB, ""},
    {"cos-power:n=50", 1e-10, true, NB, ""},
    {"phong", 1e-10, true, NB, "phong-lobe"},
    {"phong:kd=0.3,ks=0.6,n=1.5", 1e-9, true, NB, ""},
    {"phong:kd=0,ks=1,n=10", 1e-10, true, NB, ""},
    {"broad-narrow", 1e-10, true, {0.7, NAN}, ""},
    {"broad-narrow:mass=0.5", 1e-10, true, {0.7, NAN}, ""},
    {"broad-narrow:mass=0.1,peak=0.2,width=0.002,broad=1", 1e-10, true, {0.2, NAN}, ""},
    {"broad-narrow:mass=0.6,peak=0.95,width=0.05,broad=0.2", 1e-10, true, {0.95, NAN}, ""},
    {"occluders:k=1,coverage=0.3", 1e-7, false, NB, ""},
    {"occluders:k=16,coverage=0.5", 1e-6, false, NB, ""},
    {"inverse-power:p=0.3,s=0.1", 1e-9, true, NB, ""},
    {"inverse-power:p=0.4,s=0.4", 1e-9, true, NB, ""},
    {"inverse-power:p=0.6,s=0.3", 1e-9, true, NB, "uniform"},
    {"inverse-power:p=0.75,s=0.3", 1e-9, true, NB, "uniform,power"},
};

static bool listed(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = list; (p = strstr(p, name)); p += n)
        if ((p == list || p[-1] == ',') && (p[n] == ',' || p[n] == '\0'))
            return true;
    return false;
}

static void check_closed_forms(void)
{
    for (size_t c = 0; c < sizeof quad_cases / sizeof quad_cases[0]; c++) {
        const quad_case *qc = &quad_cases[c];
        mc_integrand *ig = make(qc->spec);
        if (!ig)
            continue;
        int status;
        double q = quadrature(ig, -1, qc->smooth, qc->tol / 10, qc->brk, &status);
        double r = rel_diff(q, ig->reference);
        check(quad_ok(status) && r <= qc->tol && ig->has_reference && ig->reference_stderr == 0.0,
              "%s: integral %.15g, quadrature %.15g (rel %.1e, tol %.0e, gsl %d)", ig->canonical,
              ig->reference, q, r, qc->tol, status);
        for (int t = 0; t < ig->n_techniques; t++) {
            const mc_technique *tech = &ig->techniques[t];
            if (listed(qc->infinite, tech->name)) {
                check(isinf(tech->second_moment) && tech->second_moment > 0,
                      "%s: %s second moment is +Inf as theory says (%g)", ig->canonical,
                      tech->name, tech->second_moment);
                continue;
            }
            q = quadrature(ig, t, qc->smooth, qc->tol / 10, qc->brk, &status);
            r = rel_diff(q, tech->second_moment);
            check(quad_ok(status) && r <= qc->tol, "%s: %s second moment %.15g, quadrature %.15g (rel %.1e, gsl %d)",
                  ig->canonical, tech->name, tech->second_moment, q, r, status);
        }
        mc_integrand_free(ig);
    }

    /* The comparison is sensitive: a closed form off by 1e-7 fails it. */
    mc_integrand *ig = make("genz-product-peak:d=1,a=5,u=0.3");
    if (ig) {
        const double brk[2] = {0.3, NAN};
        int status;
        double q = quadrature(ig, 0, true, 1e-11, brk, &status);
        double wrong = ig->techniques[0].second_moment * (1.0 + 1e-7);
        check(rel_diff(q, wrong) > 1e-9,
              "deliberately wrong: a second moment off by 1e-7 is caught (rel %.1e > 1e-9)",
              rel_diff(q, wrong));
        mc_integrand_free(ig);
    }
}

/* ---- 2: Genz families against their definitions ------------------------ */

enum { OSCILLATORY, PRODUCT_PEAK, CORNER_PEAK, GAUSSIAN, CONTINUOUS, DISCONTINUOUS, FAMILIES };
static const char *const family_names[FAMILIES] = {
    "genz-oscillatory", "genz-product-peak", "genz-corner-peak",
    "genz-gaussian",    "genz-continuous",   "genz-discontinuous",
};

typedef struct genz_case {
    int family, d;
    double a[10], u[10];
} genz_case;

/* f(x) exactly as docs/DESIGN.md's table defines it. */
static double genz_definition(const genz_case *g, const double *x)
{
    double s = 0.0, p = 1.0;
    switch (g->family) {
    case OSCILLATORY:
        for (int i = 0; i < g->d; i++)
            s += g->a[i] * x[i];
        return cos(2.0 * M_PI * g->u[0] + s);
    case PRODUCT_PEAK:
        for (int i = 0; i < g->d; i++)
            p /= pow(g->a[i], -2.0) + (x[i] - g->u[i]) * (x[i] - g->u[i]);
        return p;
    case CORNER_PEAK:
        for (int i = 0; i < g->d; i++)
            s += g->a[i] * x[i];
        return pow(1.0 + s, -(g->d + 1.0));
    case GAUSSIAN:
        for (int i = 0; i < g->d; i++)
            s += g->a[i] * g->a[i] * (x[i] - g->u[i]) * (x[i] - g->u[i]);
        return exp(-s);
    case CONTINUOUS:
        for (int i = 0; i < g->d; i++)
            s += g->a[i] * fabs(x[i] - g->u[i]);
        return exp(-s);
    default:
        if (x[0] > g->u[0] || (g->d > 1 && x[1] > g->u[1]))
            return 0.0;
        for (int i = 0; i < g->d; i++)
            s += g->a[i] * x[i];
        return exp(s);
    }
}

typedef struct factor_param {
    int family, power;
    double a, u;
    bool cut;
    double scale; /* oscillatory: the frequency multiplier; sine: use sin */
    bool sine;
} factor_param;

/* One coordinate's factor of a product family, raised to power; or cos/sin(a x). */
static double factor_fn(double x, void *params)
{
    const factor_param *f = params;
    double t = x - f->u, v;
    switch (f->family) {
    case OSCILLATORY:
        return f->sine ? sin(f->scale * f->a * x) : cos(f->scale * f->a * x);
    case PRODUCT_PEAK:
        v = 1.0 / (pow(f->a, -2.0) + t * t);
        break;
    case GAUSSIAN:
        v = exp(-f->a * f->a * t * t);
        break;
    case CONTINUOUS:
        v = exp(-f->a * fabs(t));
        break;
    default:
        v = f->cut && x > f->u ? 0.0 : exp(f->a * x);
        break;
    }
    return f->power == 2 ? v * v : v;
}

static double quad_1d(factor_param *fp, double brk, gsl_integration_workspace *ws, int *status)
{
    gsl_function fn = {factor_fn, fp};
    double result, abserr;
    int s;
    if (brk > 0.0 && brk < 1.0) {
        double pts[3] = {0.0, brk, 1.0};
        s = gsl_integration_qagp(&fn, pts, 3, 1e-15, 1e-12, QUAD_LIMIT, ws, &result, &abserr);
    } else {
        s = gsl_integration_qags(&fn, 0.0, 1.0, 1e-15, 1e-12, QUAD_LIMIT, ws, &result, &abserr);
    }
    if (s && !*status)
        *status = s;
    return result;
}

typedef struct laplace_param {
    const double *a;
    int d, m;
} laplace_param;

/* s^(m-1) e^-s prod (1 - e^(-a s))/(a s) / Gamma(m), in logs. */
static double laplace_fn(double s, void *params)
{
    const laplace_param *p = params;
    if (s <= 0.0)
        return 0.0;
    double l = (p->m - 1) * log(s) - s - lgamma(p->m);
    for (int i = 0; i < p->d; i++) {
        double z = p->a[i] * s;
        if (z > 0.0)
            l += log(-expm1(-z) / z);
    }
    return exp(l);
}

static double corner_laplace(const double *a, int d, int m, gsl_integration_workspace *ws,
                             int *status)
{
    laplace_param p = {a, d, m};
    gsl_function fn = {laplace_fn, &p};
    double result, abserr;
    int s = gsl_integration_qagiu(&fn, 0.0, 0.0, 1e-12, QUAD_LIMIT, ws, &result, &abserr);
    if (s && !*status)
        *status = s;
    return result;
}

/* Integral and second moment of a Genz case from its definition. */
static void genz_independent(const genz_case *g, double *integral, double *second, int *status)
{
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(QUAD_LIMIT);
    *status = 0;
    if (g->family == CORNER_PEAK) {
        *integral = corner_laplace(g->a, g->d, g->d + 1, ws, status);
        *second = corner_laplace(g->a, g->d, 2 * g->d + 2, ws, status);
    } else if (g->family == OSCILLATORY) {
        /* prod_j int e^{i s a_j x} dx, for s = 1 and 2 */
        double re[2] = {1.0, 1.0}, im[2] = {0.0, 0.0};
        for (int s = 0; s < 2; s++)
            for (int j = 0; j < g->d; j++) {
                factor_param fc = {OSCILLATORY, 1, g->a[j], 0.0, false, s + 1.0, false};
                factor_param fs = fc;
                fs.sine = true;
                double c = quad_1d(&fc, NAN, ws, status), sn = quad_1d(&fs, NAN, ws, status);
                double r = re[s] * c - im[s] * sn, i = re[s] * sn + im[s] * c;
                re[s] = r;
                im[s] = i;
            }
        double th = 2.0 * M_PI * g->u[0];
        *integral = cos(th) * re[0] - sin(th) * im[0];
        *second = 0.5 * (1.0 + cos(2.0 * th) * re[1] - sin(2.0 * th) * im[1]);
    } else {
        *integral = *second = 1.0;
        for (int j = 0; j < g->d; j++) {
            bool cut = g->family == DISCONTINUOUS && j < (g->d > 1 ? 2 : 1);
            factor_param f1 = {g->family, 1, g->a[j], g->u[j], cut, 1.0, false};
            factor_param f2 = f1;
            f2.power = 2;
            *integral *= quad_1d(&f1, g->u[j], ws, status);
            *second *= quad_1d(&f2, g->u[j], ws, status);
        }
    }
    gsl_integration_workspace_free(ws);
}

static void genz_spec(const genz_case *g, char *buf, size_t size)
{
    int n = snprintf(buf, size, "%s:d=%d,a=[", family_names[g->family], g->d);
    for (int i = 0; i < g->d; i++)
        n += snprintf(buf + n, size - (size_t)n, "%s%.17g", i ? "," : "", g->a[i]);
    n += snprintf(buf + n, size - (size_t)n, "],u=[");
    for (int i = 0; i < g->d; i++)
        n += snprintf(buf + n, size - (size_t)n, "%s%.17g", i ? "," : "", g->u[i]);
    snprintf(buf + n, size - (size_t)n, "]");
}

/* Parameter sets shared by the families at d = 1, 2, 5, 10; a is scaled per
 * family into its range. */
typedef struct genz_params {
    int d;
    double a[10], u[10];
} genz_params;

static const genz_params genz_sets[] = {
    {1, {3}, {0.3}},
    {2, {5, 1.5}, {0.2, 0.7}},
    {5, {1, 2, 3, 4, 5}, {0.1, 0.3, 0.5, 0.7, 0.9}},
    {10, {2, 1, 3, 0.5, 2, 1, 4, 0.5, 1, 2}, {0.5, 0.2, 0.8, 0.5, 0.4, 0.6, 0.5, 0.1, 0.9, 0.5}},
    {10, {1, 1, 1, 1, 1, 1, 1, 1, 1, 1}, {0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7}},
};

/* Extra corner-peak sets: the cancelling regimes of the vertex sum. */
static const genz_params corner_sets[] = {
    {10, {0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01}, {0}},
    {10, {5, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3}, {0}},
    {10, {0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2}, {0}},
    {10, {1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000}, {0}},
    {10, {0.03, 7, 0.0004, 0.3, 2, 0.06, 1e-5, 0.1, 30, 0.5}, {0}},
    {5, {1e-6, 1e-6, 1e-6, 1e-6, 1e-6}, {0}},
    {2, {0.24, 0.26}, {0}},
};

static void check_genz_case(const genz_case *g, mc_rng *rng)
{
    char spec[1024];
    genz_spec(g, spec, sizeof spec);
    mc_integrand *ig = make(spec);
    if (!ig)
        return;
    double integral, second;
    int status;
    genz_independent(g, &integral, &second, &status);
    double tol = 1e-10;
    double r1 = rel_diff(integral, ig->reference), r2 = rel_diff(second, ig->techniques[0].second_moment);
    check(quad_ok(status) && r1 <= tol, "%s: integral %.15g, independent %.15g (rel %.1e, gsl %d)",
          ig->canonical, ig->reference, integral, r1, status);
    check(quad_ok(status) && r2 <= tol, "%s: second moment %.15g, independent %.15g (rel %.1e, gsl %d)",
          ig->canonical, ig->techniques[0].second_moment, second, r2, status);
    double worst = 0.0;
    mc_counters counters = {0};
    for (int k = 0; k < 200; k++) {
        double x[10], f;
        mc_rng_fill(rng, x, (size_t)g->d);
        ig->eval(ig, NULL, x, 1, &f, &counters);
        double want = genz_definition(g, x);
        /* oscillatory: cos of a sum rounded in another order, so absolute */
        double scale = g->family == OSCILLATORY ? 1.0 : fmax(fabs(want), 1e-300);
        worst = fmax(worst, fabs(f - want) / scale);
    }
    check(worst <= 1e-12, "%s: eval matches the definition at 200 points (worst rel %.1e)",
          ig->canonical, worst);
    mc_integrand_free(ig);
}

static void check_genz(void)
{
    mc_rng rng;
    mc_rng_seed(&rng, 20240601);
    /* a per family: scaled into the family's range and difficulty. */
    static const double a_scale[FAMILIES] = {1.0, 2.0, 1.0, 1.5, 2.0, 0.5};
    for (int f = 0; f < FAMILIES; f++)
        for (size_t s = 0; s < sizeof genz_sets / sizeof genz_sets[0]; s++) {
            genz_case g = {f, genz_sets[s].d, {0}, {0}};
            for (int i = 0; i < g.d; i++) {
                g.a[i] = a_scale[f] * genz_sets[s].a[i];
                g.u[i] = genz_sets[s].u[i];
            }
            check_genz_case(&g, &rng);
        }
    for (size_t s = 0; s < sizeof corner_sets / sizeof corner_sets[0]; s++) {
        genz_case g = {CORNER_PEAK, corner_sets[s].d, {0}, {0}};
        for (int i = 0; i < g.d; i++) {
            g.a[i] = corner_sets[s].a[i];
            g.u[i] = 0.5;
        }
        check_genz_case(&g, &rng);
    }

    /* Why the vertex sum needs care: in double it loses every digit at d = 10,
     * a = 0.01, where the moment function keeps them. */
    double a[10];
    for (int i = 0; i < 10; i++)
        a[i] = 0.01;
    double naive = 0.0;
    for (int v = 0; v < 1024; v++) {
        double t = 1.0;
        int bits = 0;
        for (int j = 0; j < 10; j++)
            if (v & (1 << j)) {
                t += a[j];
                bits++;
            }
        naive += (bits % 2 ? -1.0 : 1.0) / t;
    }
    naive /= 3628800.0 * pow(0.01, 10); /* 10! prod a */
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(QUAD_LIMIT);
    int status = 0;
    double laplace = corner_laplace(a, 10, 11, ws, &status);
    gsl_integration_workspace_free(ws);
    double bound;
    double stable = mc_genz_corner_moment(a, 10, 11, &bound);
    check(rel_diff(naive, laplace) > 1e-3,
          "deliberately wrong: the naive double vertex sum (d=10, a=0.01) is %.6g against %.15g "
          "(rel %.1e > 1e-3: caught)",
          naive, laplace, rel_diff(naive, laplace));
    check(quad_ok(status) && rel_diff(stable, laplace) < 1e-12 && bound < 1e-14,
          "corner moment (d=10, a=0.01) %.15g against %.15g (rel %.1e), error bound %.1e", stable,
          laplace, rel_diff(stable, laplace), bound);
}

/* ---- 3, 4: techniques, sampled ----------------------------------------- */

typedef struct mc_case {
    const char *spec;
    const char *unbounded; /* techniques whose f/p is unbounded: no second-moment z-test */
    size_t n; /* samples a technique, divided by the test scale (tests/check.h) */
} mc_case;

static const mc_case mc_cases[] = {
    {"poly:k=3", "", 200000},
    {"genz-oscillatory:d=2", "", 200000},
    {"genz-oscillatory:d=10,a=1", "", 200000},
    {"genz-product-peak:d=2", "", 200000},
    {"genz-product-peak:d=5,a=2,u=0.3", "", 200000},
    {"genz-corner-peak:d=4", "", 200000},
    {"genz-corner-peak:d=10,a=0.2", "", 200000},
    {"genz-gaussian:d=2", "", 200000},
    {"genz-gaussian:d=10,a=1,u=0.3", "", 200000},
    {"genz-continuous:d=4", "", 200000},
    {"genz-continuous:d=10,a=1", "", 200000},
    {"genz-discontinuous:d=2", "", 200000},
    {"genz-discontinuous:d=10,a=0.5,u=0.7", "", 200000},
    {"disk", "", 200000},
    {"separable", "", 200000},
    {"separable:b=-2", "", 200000},
    {"cos-power:n=0.25", "cosine", 200000},
    {"cos-power:n=4", "", 200000},
    {"cos-power:n=50", "", 200000},
    {"phong", "phong-lobe", 200000},
    {"phong:kd=0.3,ks=0.6,n=1.5", "phong-lobe", 200000},
    {"phong:kd=0,ks=1,n=10", "", 200000},
    {"broad-narrow", "", 200000},
    {"broad-narrow:mass=0.1,peak=0.2,width=0.002,broad=1", "", 200000},
    {"occluders", "", 400000},
    {"occluders:k=400,coverage=0.6", "", 100000},
    {"inverse-power:p=0.3,s=0.1", "uniform,power", 400000},
    {"inverse-power:p=0.6,s=0.3", "uniform,power", 400000},
    {"inverse-power:p=0.4,s=0.4", "uniform", 200000},
};

/* The z-tests are decided at the end, at one Sidak-corrected level. */
typedef struct ztest {
    char what[512];
    double z;
    bool must_fail; /* a deliberately wrong case */
} ztest;

enum { MAX_ZTESTS = 256 };
static ztest ztests[MAX_ZTESTS];
static int n_ztests;

static void add_ztest(double z, bool must_fail, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void add_ztest(double z, bool must_fail, const char *fmt, ...)
{
    if (n_ztests == MAX_ZTESTS) {
        check(false, "too many z-tests");
        return;
    }
    ztest *t = &ztests[n_ztests++];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->what, sizeof t->what, fmt, ap);
    va_end(ap);
    t->z = z;
    t->must_fail = must_fail;
}

static bool in_domain(const mc_integrand *ig, const double *x)
{
    if (!strcmp(ig->domain, "hemisphere"))
        return x[2] >= 0.0 && fabs(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] - 1.0) < 1e-12;
    if (!strcmp(ig->domain, "(0,1]"))
        return x[0] > 0.0 && x[0] <= 1.0;
    for (int k = 0; k < ig->dim_x; k++)
        if (!(x[k] >= 0.0 && x[k] < 1.0))
            return false;
    return true;
}

/* One one-sample estimate with technique t: term + f/p; *x_out, *pdf_out get
 * the point and the pdf sample() returned. */
static double one_sample(const mc_integrand *ig, int t, mc_rng *rng, void *ctx, double *x,
                         double *pdf, mc_counters *counters)
{
    const mc_technique *tech = &ig->techniques[t];
    double u[MC_MAX_DIM_OUTER + MC_MAX_DIM_U];
    mc_rng_fill(rng, u, (size_t)(ig->d_outer + tech->dim_u));
    double term = 0.0;
    const void *c = NULL;
    if (ig->d_outer) {
        mc_outer_result r = probe_outer(ig, u, ctx, counters);
        term = probe_term(ig, r);
        if (r.inner_zero) {
            *pdf = NAN;
            return term;
        }
        c = ctx;
    }
    double f;
    tech->sample(ig, c, u + ig->d_outer, 1, x, pdf, counters);
    ig->eval(ig, c, x, 1, &f, counters);
    return term + (*pdf > 0.0 ? f / *pdf : 0.0);
}

static void check_sampling(void)
{
    _Alignas(max_align_t) unsigned char ctx[MC_MAX_CTX];
    for (size_t c = 0; c < sizeof mc_cases / sizeof mc_cases[0]; c++) {
        const mc_case *mcc = &mc_cases[c];
        mc_integrand *ig = make(mcc->spec);
        if (!ig)
            continue;
        size_t samples = (size_t)check_scaled((long)mcc->n, 10000);
        check(ig->n_techniques >= 1 && !strcmp(ig->techniques[0].name, "uniform") &&
                  ig->ctx_size <= MC_MAX_CTX && ig->dim_x <= MC_MAX_DIM_X &&
                  ig->d_outer <= MC_MAX_DIM_OUTER && ig->preferred_technique < ig->n_techniques,
              "%s: well formed (technique 0 uniform, sizes within limits)", ig->canonical);
        for (int t = 0; t < ig->n_techniques; t++) {
            const mc_technique *tech = &ig->techniques[t];
            mc_rng rng;
            mc_rng_seed(&rng, mc_hash_string(ig->canonical, (uint64_t)t));
            mc_counters counters = {0};
            mc_accum y1 = {0}, y2 = {0};
            double worst_pdf = 0.0;
            bool inside = true;
            for (size_t i = 0; i < samples; i++) {
                double x[MC_MAX_DIM_X], pdf;
                double y = one_sample(ig, t, &rng, ctx, x, &pdf, &counters);
                mc_accum_add(&y1, y);
                mc_accum_add(&y2, y * y);
                if (i < 1000 && !isnan(pdf)) {
                    double p2;
                    tech->pdf(ig, ig->d_outer ? ctx : NULL, x, 1, &p2, &counters);
                    worst_pdf = fmax(worst_pdf, rel_diff(pdf, p2));
                    inside = inside && in_domain(ig, x);
                }
            }
            check(worst_pdf <= 1e-9 && inside,
                  "%s: %s: pdf() equals sample()'s pdf (worst rel %.1e) and points lie in the domain",
                  ig->canonical, tech->name, worst_pdf);
            double n = (double)samples;
            if (isfinite(tech->second_moment)) {
                /* A floor of 1e-13 relative under the standard errors: an exact
                 * technique (f/p constant) has only rounding for a spread. */
                double se = hypot(sqrt(mc_accum_variance(&y1) / n), 1e-13 * fabs(ig->reference));
                add_ztest((y1.mean - ig->reference) / se, false,
                          "%s: %s: mean of f/p %.8g against I = %.8g (n %.0f)", ig->canonical,
                          tech->name, y1.mean, ig->reference, n);
                if (!listed(mcc->unbounded, tech->name)) {
                    double se2 = hypot(sqrt(mc_accum_variance(&y2) / n),
                                       1e-13 * tech->second_moment);
                    add_ztest((y2.mean - tech->second_moment) / se2, false,
                              "%s: %s: mean of (f/p)^2 %.8g against E = %.8g", ig->canonical,
                              tech->name, y2.mean, tech->second_moment);
                }
            }
        }
        mc_integrand_free(ig);
    }

    /* The z-test has power: a reference 1% off is rejected (poly:k=1 has a
     * relative spread of 1/sqrt 3, so at n = 10^6 that is z of about -17). */
    mc_integrand *ig = make("poly:k=1");
    if (ig) {
        mc_rng rng;
        mc_rng_seed(&rng, 7);
        mc_counters counters = {0};
        mc_accum y1 = {0};
        for (int i = 0; i < 1000000; i++) {
            double x[1], pdf;
            mc_accum_add(&y1, one_sample(ig, 0, &rng, NULL, x, &pdf, &counters));
        }
        double wrong = 1.01 * ig->reference;
        add_ztest((y1.mean - wrong) / sqrt(mc_accum_variance(&y1) / 1e6), true,
                  "deliberately wrong: %s against a reference 1%% too high", ig->canonical);
        mc_integrand_free(ig);
    }

    /* A pdf from the wrong technique is caught. */
    ig = make("cos-power:n=4");
    if (ig) {
        mc_rng rng;
        mc_rng_seed(&rng, 8);
        double worst = 0.0;
        mc_counters counters = {0};
        for (int i = 0; i < 100; i++) {
            double u[2], x[3], pdf, p2;
            mc_rng_fill(&rng, u, 2);
            ig->techniques[1].sample(ig, NULL, u, 1, x, &pdf, &counters);
            ig->techniques[2].pdf(ig, NULL, x, 1, &p2, &counters);
            worst = fmax(worst, rel_diff(pdf, p2));
        }
        check(worst > 1e-9, "deliberately wrong: cosine samples against the phong-lobe pdf differ "
                            "(worst rel %.1e): caught", worst);
        mc_integrand_free(ig);
    }
}

static void decide_ztests(void)
{
    int honest = 0;
    for (int i = 0; i < n_ztests; i++)
        honest += !ztests[i].must_fail;
    double level = mc_sidak(0.01, honest);
    double zmax = mc_normal_quantile(1.0 - level / 2.0);
    printf("z-tests: %d at family-wise alpha 0.01 (Sidak: per test %.2e, |z| < %.3f), and %d "
           "that must be rejected\n",
           honest, level, zmax, n_ztests - honest);
    for (int i = 0; i < n_ztests; i++) {
        const ztest *t = &ztests[i];
        bool rejected = !(fabs(t->z) < zmax);
        check(t->must_fail ? rejected : !rejected, "%s: z = %.3f%s", t->what, t->z,
              t->must_fail ? (rejected ? " (rejected, as it must be)" : " (NOT rejected)") : "");
    }
}

/* ---- the factorization of occluders ------------------------------------ */

static void check_factorization(void)
{
    mc_integrand *ig = make("occluders");
    if (!ig)
        return;
    mc_rng rng;
    mc_rng_seed(&rng, 11);
    mc_counters counters = {0};
    bool ok = ig->eval_cheap && ig->eval_visibility;
    int occluded = 0;
    for (int i = 0; ok && i < 10000; i++) {
        double x[2], f, c;
        mc_rng_fill(&rng, x, 2);
        ig->eval(ig, NULL, x, 1, &f, &counters);
        ig->eval_cheap(ig, NULL, x, 1, &c, &counters);
        double v = ig->eval_visibility(ig, NULL, x, &counters);
        ok = (v == 0.0 || v == 1.0) && f == c * v && c == 4.0 * x[0] * x[1];
        occluded += v == 0.0;
    }
    check(ok && counters.visibility == 10000,
          "%s: eval = eval_cheap * eval_visibility, v in {0,1}, eval counts its visibility tests "
          "(%llu); occluded fraction %.4f against coverage 0.4",
          ig->canonical, (unsigned long long)counters.visibility, occluded / 10000.0);
    /* Coverage 0.4: the occluded fraction of 10^4 uniform points is binomial;
     * 5 standard deviations. */
    check(fabs(occluded / 10000.0 - 0.4) < 5.0 * sqrt(0.4 * 0.6 / 10000.0),
          "%s: occluded fraction %.4f within 5 sigma of 0.4", ig->canonical, occluded / 10000.0);
    mc_integrand_free(ig);
}

/* ---- 5: MIS on broad-narrow -------------------------------------------- */

typedef struct mis_param {
    const mc_integrand *ig;
    int which; /* 0: f^2/(pb+pn), 1: f pb/(pb+pn), 2: f pn/(pb+pn) */
} mis_param;

static double mis_fn(double x, void *params)
{
    const mis_param *m = params;
    mc_counters counters = {0};
    double f, pb, pn;
    m->ig->eval(m->ig, NULL, &x, 1, &f, &counters);
    m->ig->techniques[1].pdf(m->ig, NULL, &x, 1, &pb, &counters);
    m->ig->techniques[2].pdf(m->ig, NULL, &x, 1, &pn, &counters);
    double s = pb + pn;
    return m->which == 0 ? f * f / s : m->which == 1 ? f * pb / s : f * pn / s;
}

static void check_mis(const char *spec)
{
    mc_integrand *ig = make(spec);
    if (!ig)
        return;
    int b = mc_integrand_technique(ig, "broad"), n = mc_integrand_technique(ig, "narrow");
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(QUAD_LIMIT);
    double v[3], abserr;
    int status = 0;
    for (int k = 0; k < 3 && quad_ok(status); k++) {
        mis_param p = {ig, k};
        gsl_function fn = {mis_fn, &p};
        double pts[3] = {0.0, 0.7, 1.0};
        status = gsl_integration_qagp(&fn, pts, 3, 0.0, 1e-12, QUAD_LIMIT, ws, &v[k], &abserr);
    }
    gsl_integration_workspace_free(ws);
    double I = ig->reference;
    double v_mis = 2.0 * (v[0] - v[1] * v[1] - v[2] * v[2]);
    double v_broad = ig->techniques[b].second_moment - I * I;
    double v_narrow = ig->techniques[n].second_moment - I * I;
    check(quad_ok(status) && b == 1 && n == 2 && ig->n_mis_default == 2 && v_mis < fmin(v_broad, v_narrow),
          "%s: n * V_mis (balance, n/2 each) %.6g < min(n V_broad %.6g, n V_narrow %.6g)",
          ig->canonical, v_mis, v_broad, v_narrow);
    mc_integrand_free(ig);
}

/* ---- 6: specs ----------------------------------------------------------- */

static void check_specs(void)
{
    const char *all[] = {
        "poly", "genz-oscillatory", "genz-product-peak", "genz-corner-peak", "genz-gaussian",
        "genz-continuous", "genz-discontinuous", "disk", "separable", "cos-power", "phong",
        "broad-narrow", "occluders", "inverse-power",
        "genz-gaussian:d=4,a=[5,5,2,2],u=0.5", "disk:r=0.1,c=[0.2,0.7]",
        "phong:kd=0.25,ks=0.125,n=33", "occluders:k=10,coverage=0.2",
    };
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) {
        mc_integrand *a = make(all[i]);
        if (!a)
            continue;
        mc_integrand *b = make(a->canonical);
        bool same = b && !strcmp(a->canonical, b->canonical) && a->reference == b->reference &&
                    a->n_techniques == b->n_techniques;
        for (int t = 0; same && t < a->n_techniques; t++) {
            double x = a->techniques[t].second_moment, y = b->techniques[t].second_moment;
            same = x == y || (isnan(x) && isnan(y));
        }
        check(same, "%s: the canonical spec '%s' re-creates it", all[i], a->canonical);
        mc_integrand_free(a);
        mc_integrand_free(b);
    }
    const char *bad[] = {
        "poly:k=-1", "poly:k=1.5", "genz-gaussian:d=11", "genz-gaussian:d=0",
        "genz-gaussian:d=3,a=[1,2]", "genz-gaussian:u=1.5", "genz-corner-peak:d=2,a=-1",
        "genz-product-peak:a=0", "genz-discontinuous:a=31", "disk:r=0.4,c=0.2", "disk:r=0",
        "disk:c=[0.5]", "separable:b=21", "cos-power:n=-1", "phong:kd=1.5", "phong:n=-2",
        "broad-narrow:width=0.3", "broad-narrow:width=0.2,broad=0.5", "broad-narrow:mass=2",
        "occluders:k=0", "occluders:k=4,coverage=0.9", "occluders:coverage=0",
        "inverse-power:p=1", "inverse-power:p=0", "inverse-power:s=0.95", "poly:q=1",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        mc_integrand *ig = NULL;
        mc_error err = {{0}};
        mc_status s = mc_integrand_create(bad[i], &ig, &err);
        check(s == MC_EUSAGE && !ig, "%s is rejected: %s", bad[i], err.msg);
        mc_integrand_free(ig);
    }
}

int main(void)
{
    gsl_set_error_handler_off();
    check_closed_forms();
    check_genz();
    check_sampling();
    check_factorization();
    check_mis("broad-narrow");
    check_mis("broad-narrow:mass=0.5");
    check_specs();
    decide_ztests();
    return check_summary();
}
