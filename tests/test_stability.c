/* test_stability.c: the hard-case suite, cases 1-16 and 20 (the
 * cases that need the renderer, 17-19, are in test_stability_pixel.c).
 *
 * Each case prints one line naming its input, the failure it guards against
 * and its check, then one line per check. The checks are of three kinds:
 * - finiteness: outputs finite, directions unit, pdfs finite and >= 0,
 *   nonfinite == 0 (or the documented value: pdf 0 for a rejected sample);
 * - exactness against a closed form (a Taylor series, a known sum);
 * - unbiasedness: a z or t statistic of a sample mean against its exact
 *   expectation, two-sided, family-wise alpha = 1e-3 with a Sidak correction
 *   over the STAT_TESTS statistical checks of the suite (fixed seeds, so a
 *   pass or a fail repeats).
 * Where a check could pass vacuously, the naive formula it guards against is
 * run beside it and shown to fail (acos(1 + 1e-15) is NaN, the textbook
 * variance formula loses every digit, a float sum stalls at 2^24, ...).
 *
 * Case 13 streams 1e9 values through mc_accum_add (about 7 s at -O2); under
 * AddressSanitizer or without optimization it streams 1e8, and says so. At
 * test scale K (MCVAR_TEST_SCALE, tests/check.h) it streams 1/K^2 of that (the
 * suite's largest loop), cases 15 and 16 use n = 4096/K samples a replicate
 * (the replicate count, which the flags are decided on, stays), and the
 * report-only seeds of case 16 are left out. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#define HAVE_MXCSR 1
#else
#define HAVE_MXCSR 0
#endif

#include "bench/harness/driver.h"
#include "core/pareto.h"
#include "core/rng.h"
#include "core/stats.h"
#include "core/vec.h"
#include "core/warp.h"
#include "core/warp_table.h"
#include "estimators/estimators.h"
#include "estimators/mis.h"
#include "integrands/pixel/brdf.h"
#include "tests/check.h"
#include "tests/integrand_probe.h"

#if defined(__SANITIZE_ADDRESS__)
#define SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SANITIZED 1
#endif
#endif
#ifndef SANITIZED
#define SANITIZED 0
#endif

static const double pi = 3.14159265358979323846;
static const double one_minus_ulp = 0x1.fffffffffffffp-1; /* 1 - 2^-53, the largest u */

/* ---- statistics of the suite ------------------------------------------------ */

enum { STAT_TESTS = 15 };
static int stat_used;

/* Two-sided critical value of the standard normal at the suite's per-test level. */
static double z_crit(void) { return mc_normal_quantile(1.0 - 0.5 * mc_sidak(1e-3, STAT_TESTS)); }

/* |z| of a sample mean against its expectation, one of the STAT_TESTS checks. */
static bool mean_ok(double mean, double expected, double sd, double count, double *z)
{
    stat_used++;
    *z = (mean - expected) / (sd / sqrt(count));
    return fabs(*z) <= z_crit();
}

/* The replicate mean of a row against an expected value: t with M - 1 dof. */
static bool row_mean_ok(const mc_row *r, double expected, double *t)
{
    stat_used++;
    *t = (r->mean - expected) / sqrt(r->variance / (double)r->replicates);
    double crit = mc_student_t_quantile(1.0 - 0.5 * mc_sidak(1e-3, STAT_TESTS),
                                        (double)r->replicates - 1.0);
    return isfinite(*t) && fabs(*t) <= crit;
}

static void case_header(int number, const char *input, const char *guards, const char *checks)
{
    printf("\ncase %d: %s\n  guards against: %s\n  check: %s\n", number, input, guards, checks);
}

static bool finite3(mc_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }
static bool unit3(mc_vec3 v) { return finite3(v) && fabs(mc_vec3_length(v) - 1.0) < 1e-12; }
static bool pdf_sane(double p) { return isfinite(p) && p >= 0; }

/* Run a cell from specs; false (with a failed check) when it cannot. */
static bool run_cell(const char *ig, const char *est, uint64_t n, uint64_t m, uint64_t seed,
                     mc_row *row)
{
    mc_cell_options o = {.n = n, .replicates = m, .seed = seed, .threads = 2};
    mc_error err;
    if (mc_run_cell_specs(ig, est, &o, row, &err)) {
        check(false, "cell %s / %s runs: %s", ig, est, err.msg);
        return false;
    }
    return true;
}

/* ---- a small integrand with techniques that return pdf 0 (cases 10, 14) ------ */

/* f(x) = c0 + c1 x on [0, 1), I = c0 + c1/2. Techniques:
 *   uniform    the unit interval (identity)
 *   half       uniform on [0, 1/2): pdf 2 there, 0 beyond (a technique that
 *              cannot reach part of the domain, as a light behind a surface)
 *   rejecting  x = u with pdf 1 for u < 1/2; for u >= 1/2 it "could not make"
 *              the sample: pdf 0 and x = NaN, which must never reach a sum
 *   copy       uniform again, through sample() (MIS of uniform and copy gives
 *              every sample weight 1/2: f = 1 then sums to exactly 1). */
typedef struct linear_data {
    double c0, c1;
} linear_data;

static void linear_eval(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                        double *f, mc_counters *counters)
{
    const linear_data *d = ig->data;
    for (size_t i = 0; i < count; i++)
        f[i] = d->c0 + d->c1 * x[i];
}

static void half_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                        double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        x[i] = 0.5 * u[i];
        pdf[i] = 2.0;
    }
}

static void half_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                     double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = x[i] >= 0 && x[i] < 0.5 ? 2.0 : 0.0;
}

static void rejecting_sample(const mc_integrand *ig, const void *ctx, const double *u,
                             size_t count, double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        bool made = u[i] < 0.5;
        x[i] = made ? u[i] : NAN;
        pdf[i] = made ? 1.0 : 0.0;
    }
}

static void rejecting_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                          double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = x[i] >= 0 && x[i] < 0.5 ? 1.0 : 0.0;
}

static void copy_sample(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                        double *x, double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++) {
        x[i] = u[i];
        pdf[i] = 1.0;
    }
}

static void copy_pdf(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                     double *pdf, mc_counters *counters)
{
    for (size_t i = 0; i < count; i++)
        pdf[i] = x[i] >= 0 && x[i] < 1 ? 1.0 : 0.0;
}

static void make_linear(mc_integrand *ig, linear_data *d, char *canonical)
{
    memset(ig, 0, sizeof *ig);
    ig->canonical = canonical;
    ig->domain = "unit-interval";
    ig->measure = 1.0;
    ig->dim_x = 1;
    ig->n_values = 1;
    ig->decision_weights[0] = 1.0;
    ig->n_items = 1;
    ig->eval = linear_eval;
    ig->n_techniques = 4;
    ig->techniques[0] = mc_technique_unit_cube(1);
    ig->techniques[1] = (mc_technique){.name = "half", .dim_u = 1, .sample = half_sample,
                                       .pdf = half_pdf, .second_moment = NAN};
    ig->techniques[2] = (mc_technique){.name = "rejecting", .dim_u = 1,
                                       .sample = rejecting_sample, .pdf = rejecting_pdf,
                                       .second_moment = NAN};
    ig->techniques[3] = (mc_technique){.name = "copy", .dim_u = 1, .sample = copy_sample,
                                       .pdf = copy_pdf, .second_moment = NAN};
    ig->preferred_technique = 1;
    ig->has_reference = true;
    ig->reference = d->c0 + 0.5 * d->c1;
    ig->data = d;
}

/* A cell of the hand-built integrand. */
static bool run_custom(const mc_integrand *ig, const char *est_spec, uint64_t n, uint64_t m,
                       mc_row *row)
{
    mc_estimator *est = NULL;
    mc_plan *plan = NULL;
    mc_error err;
    char why[256] = "";
    mc_cell_options o = {.n = n, .replicates = m, .seed = 10, .threads = 2};
    bool ok = !mc_estimator_create(est_spec, &est, &err) &&
              !mc_estimator_bind(est, ig, &plan, why, sizeof why) && plan &&
              !mc_run_cell(ig, est, plan, &o, row, &err);
    if (!ok)
        check(false, "%s on %s runs: %s %s", est_spec, ig->canonical, why, err.msg);
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    return ok;
}

/* ---- case 1 --------------------------------------------------------------------- */

static void case_concentric_center(void)
{
    case_header(1, "concentric disk at u = (0.5, 0.5) and its neighbours 0.5 +- 2^-53",
                "0/0 in the wedge angle oy/ox at the centre (NaN point, NaN cosine direction)",
                "the point is (0, 0), neighbours finite and within 4 |u - 0.5| of it, the "
                "cosine hemisphere gives the pole with pdf 1/pi, the inverse gives back (0.5, 0.5)");
    mc_vec2 c = mc_sample_disk_concentric((mc_vec2){0.5, 0.5});
    check(c.x == 0 && c.y == 0, "concentric(0.5, 0.5) = (%g, %g)", c.x, c.y);
    const double e = 0x1p-53;
    const mc_vec2 near[] = {{0.5 + e, 0.5}, {0.5 - e / 2, 0.5}, {0.5, 0.5 + e},
                            {0.5 + e, 0.5 - e / 2}, {0.5 - e / 2, 0.5 - e / 2}, {0.5 + e, 0.5 + e}};
    bool ok = true;
    for (size_t i = 0; i < sizeof near / sizeof *near; i++) {
        mc_vec2 p = mc_sample_disk_concentric(near[i]);
        double r = hypot(p.x, p.y);
        ok = ok && isfinite(p.x) && isfinite(p.y) && r <= 8.0 * e;
    }
    check(ok, "6 neighbours of the centre map to finite points within 8 * 2^-53 of it");
    mc_vec3 w = mc_sample_hemisphere_cosine((mc_vec2){0.5, 0.5});
    double p = mc_hemisphere_cosine_pdf(w);
    check(w.x == 0 && w.y == 0 && w.z == 1 && fabs(p - 1 / pi) < 1e-16,
          "cosine hemisphere at the centre: (%g, %g, %g), pdf %.17g", w.x, w.y, w.z, p);
    mc_vec2 back = mc_invert_disk_concentric((mc_vec2){0, 0});
    mc_vec2 tiny = mc_invert_disk_concentric((mc_vec2){1e-300, -1e-300});
    check(back.x == 0.5 && back.y == 0.5 && isfinite(tiny.x) && isfinite(tiny.y) &&
              fabs(tiny.x - 0.5) < 1e-15 && fabs(tiny.y - 0.5) < 1e-15,
          "inverse of (0, 0) = (%g, %g); of (1e-300, -1e-300) = (%.17g, %.17g)", back.x, back.y,
          tiny.x, tiny.y);
}

/* ---- case 2 --------------------------------------------------------------------- */

/* 1 - sqrt(1 - s2) as its Taylor series s2/2 + s2^2/8 + s2^3/16 + 5 s2^4/128: the
 * reference for small s2 (the next term is below 1e-16 relative for s2 < 1e-3). */
static double one_minus_sqrt_series(double s2)
{
    return s2 / 2 + s2 * s2 / 8 + s2 * s2 * s2 / 16 + 5 * s2 * s2 * s2 * s2 / 128;
}

static void case_narrow_cones(void)
{
    case_header(2, "a cone with cos(theta_max) = 1 - 1e-12; sphere lights (r = 1) seen from "
                   "1e6, 1e9, 1e155 and 1e200 radii; spheres of radius 1e-150 to 1e-170 seen "
                   "from distance 1",
                "1 - cos theta computed by cancellation: directions outside the cone, a pdf "
                "of 1/0, a cone width lost at 1e9 radii",
                "samples unit, inside the cap, pdf(sample) = 1/(2 pi x_max); x_max against "
                "the series s^2/2 + s^4/8 + ...; the mean of (1 - cos theta)/x_max is 1/2 "
                "(z-test, sd 1/sqrt(12)); a cap too small for a finite pdf (1e155 and 1e200 "
                "radii, radius <= 1e-155) gives pdf 0 (rejected), not Inf");
    const double cos_max = 1.0 - 1e-12, x_max = 1.0 - cos_max;
    mc_rng rng;
    mc_rng_seed(&rng, 2);
    const int count = 200000;
    double sum = 0;
    bool ok = true;
    double want = 1.0 / (2 * pi * x_max);
    for (int i = 0; i < count; i++) {
        mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
        if (i < 4)
            u = (mc_vec2){i & 1 ? one_minus_ulp : 0.0, i & 2 ? one_minus_ulp : 0.0};
        mc_vec3 w = mc_sample_cone(u, cos_max);
        double x = mc_one_minus_cos_theta(w);
        double p = mc_cone_pdf(w, cos_max);
        ok = ok && unit3(w) && x >= 0 && x <= x_max * (1 + 1e-9) && fabs(p - want) <= 1e-12 * want;
        sum += x / x_max;
    }
    check(ok, "cone 1 - 1e-12: %d samples (and the 4 corners of u) unit, inside, pdf %.6g", count,
          want);
    double z;
    bool good = mean_ok(sum / count, 0.5, sqrt(1.0 / 12), count, &z);
    check(good,
          "cone 1 - 1e-12: mean (1 - cos)/x_max = %.6f (z = %.2f)", sum / count, z);

    const mc_vec3 center = mc_vec3_make(0.3, -0.2, 0.1);
    const mc_vec3 dir = mc_vec3_normalize(mc_vec3_make(1, 2, 3));
    const double radii[] = {1e6, 1e9};
    for (int k = 0; k < 2; k++) {
        mc_vec3 from = mc_vec3_add(center, mc_vec3_scale(dir, radii[k]));
        double dist = mc_vec3_length(mc_vec3_sub(center, from));
        double s = 1.0 / dist, ref = one_minus_sqrt_series(s * s);
        double naive = 1.0 - sqrt(1.0 - s * s);
        mc_vec3 axis = mc_vec3_scale(mc_vec3_sub(center, from), 1.0 / dist);
        double sum_x = 0, pdf0 = 0;
        ok = true;
        mc_rng_seed(&rng, 20 + (uint64_t)k);
        for (int i = 0; i < count; i++) {
            mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
            double p;
            mc_vec3 w = mc_sample_sphere_cone(u, center, 1.0, from, &p);
            double q = mc_sphere_cone_pdf(w, center, 1.0, from);
            /* the ray from `from` along w passes within the radius of the centre */
            double miss = mc_vec3_length(mc_vec3_cross(mc_vec3_sub(center, from), w));
            double x = mc_one_minus_cos_theta(mc_from_axis(w, axis));
            ok = ok && unit3(w) && isfinite(p) && p > 0 && q == p && miss <= 1.0 + 1e-6;
            sum_x += x * (2 * pi * p); /* x / x_max */
            pdf0 = p;
        }
        double x_max_got = 1.0 / (2 * pi * pdf0);
        check(ok && fabs(x_max_got - ref) <= 1e-12 * ref,
              "sphere at %g radii: samples unit and hit the sphere, pdf finite and consistent; "
              "x_max %.17g vs series %.17g (naive 1 - sqrt: %.17g)",
              radii[k], x_max_got, ref, naive);
        good = mean_ok(sum_x / count, 0.5, sqrt(1.0 / 12), count, &z);
        check(good,
              "sphere at %g radii: mean (1 - cos)/x_max = %.6f (z = %.2f)", radii[k],
              sum_x / count, z);
        if (k == 1)
            check(naive == 0.0 && !isfinite(1.0 / (2 * pi * naive)),
                  "the naive 1 - sqrt(1 - s^2) at 1e9 radii is %g: a pdf of 1/0 (the failure "
                  "guarded against)", naive);
    }
    /* beyond resolution: the subtended cap underflows */
    const double far[] = {1e155, 1e200};
    for (int k = 0; k < 2; k++) {
        mc_vec3 from = mc_vec3_scale(dir, far[k]);
        double p;
        mc_vec3 w = mc_sample_sphere_cone((mc_vec2){0.3, 0.7}, mc_vec3_make(0, 0, 0), 1.0, from, &p);
        double q = mc_sphere_cone_pdf(w, mc_vec3_make(0, 0, 0), 1.0, from);
        check(p == 0 && q == 0 && finite3(w),
              "sphere at %g radii: pdf %g, pdf() %g (rejected), direction finite (%g, %g, %g)",
              far[k], p, q, w.x, w.y, w.z);
    }
    /* a tiny sphere nearby: the cap is a subnormal number, its inverse overflows */
    const double tiny[] = {1e-150, 1e-158, 1e-170};
    ok = true;
    for (int k = 0; k < 3; k++) {
        double p;
        mc_vec3 w = mc_sample_sphere_cone((mc_vec2){0.3, 0.7}, mc_vec3_make(0, 0, 0), tiny[k],
                                          mc_vec3_make(0, 0, 1), &p);
        double q = mc_sphere_cone_pdf(w, mc_vec3_make(0, 0, 0), tiny[k], mc_vec3_make(0, 0, 1));
        bool this_ok = pdf_sane(p) && pdf_sane(q) && finite3(w);
        if (!this_ok)
            printf("     radius %g at distance 1: pdf %g, pdf() %g\n", tiny[k], p, q);
        ok = ok && this_ok;
    }
    check(ok, "spheres of radius 1e-150, 1e-158, 1e-170 at distance 1: pdfs finite (a "
              "subnormal cap is rejected, not 1/x_max = Inf)");
}

/* ---- case 3 --------------------------------------------------------------------- */

static void case_inside_sphere(void)
{
    case_header(3, "a shading point at the centre of, inside, exactly on, and 1 ulp outside a "
                   "sphere light (centre (1, 2, 3), r = 2)",
                "sin^2 theta_max = r^2/d^2 >= 1: sqrt of a negative, a cone wider than the "
                "sphere of directions, pdf 1/0 at d = 0",
                "every sample unit with a finite pdf > 0 equal to pdf(sample); inverse in "
                "[0,1]^2; inside: pdf 1/(4 pi)");
    const mc_vec3 c = mc_vec3_make(1, 2, 3);
    const double r = 2.0;
    const mc_vec3 from[] = {
        c,
        mc_vec3_add(c, mc_vec3_make(0.3, -0.5, 0.2)),
        mc_vec3_add(c, mc_vec3_make(r, 0, 0)),
        mc_vec3_add(c, mc_vec3_scale(mc_vec3_normalize(mc_vec3_make(1, -1, 2)), r)),
        mc_vec3_make(c.x, c.y, nextafter(c.z + r, INFINITY)), /* distance r + 8.9e-16 */
    };
    const char *names[] = {"the centre", "a point inside", "a point on the sphere (|d| = r exactly)",
                           "a point on the sphere (|d| rounds above r)", "a point 1 ulp outside"};
    mc_rng rng;
    mc_rng_seed(&rng, 3);
    for (int k = 0; k < 5; k++) {
        bool ok = true;
        double p_first = 0;
        for (int i = 0; i < 2000; i++) {
            mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
            if (i < 4)
                u = (mc_vec2){i & 1 ? one_minus_ulp : 0.0, i & 2 ? one_minus_ulp : 0.0};
            double p;
            mc_vec3 w = mc_sample_sphere_cone(u, c, r, from[k], &p);
            double q = mc_sphere_cone_pdf(w, c, r, from[k]);
            mc_vec2 back = mc_invert_sphere_cone(w, c, r, from[k]);
            ok = ok && unit3(w) && isfinite(p) && p > 0 && q == p && back.x >= 0 && back.x <= 1 &&
                 back.y >= 0 && back.y <= 1;
            if (i == 0)
                p_first = p;
        }
        bool inside = k < 2;
        if (inside)
            ok = ok && fabs(p_first - 1 / (4 * pi)) < 1e-16;
        check(ok, "from %s: 2000 samples unit, pdf %.6g finite and consistent", names[k],
              p_first);
    }
}

/* ---- case 4 --------------------------------------------------------------------- */

static void case_phong_extremes(void)
{
    case_header(4, "Phong lobes cos^n with n = 1e6, 1e9 and n = 0 (warp and integrands)",
                "pow(u, 1/(n+1)) rounding to 1 (all samples on the axis), log(0) at u = 0, "
                "0 * Inf at the horizon",
                "samples unit in the upper hemisphere, pdf finite and equal at the sample; "
                "n = 1e6: mean (1 - cos) (n + 2) = 1 (z-test, Var[1 - cos] = (n+1)/((n+3)(n+2)^2)), "
                "n = 0: mean cos = 1/2 (Var 1/12); cells cos-power:n=10000 and phong:n=10000 "
                "finite and unbiased");
    const double ns[] = {1e6, 0.0, 1e9};
    mc_rng rng;
    mc_rng_seed(&rng, 4);
    for (int k = 0; k < 3; k++) {
        double n = ns[k];
        const int count = 200000;
        double sum = 0;
        bool ok = true;
        for (int i = 0; i < count; i++) {
            mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
            if (i < 4)
                u = (mc_vec2){i & 1 ? one_minus_ulp : 0.0, i & 2 ? one_minus_ulp : 0.0};
            mc_vec3 w = mc_sample_phong_lobe(u, n);
            double p = mc_phong_lobe_pdf(w, n);
            ok = ok && unit3(w) && w.z >= 0 && isfinite(p) && (p > 0 || u.x == one_minus_ulp);
            sum += n == 0 ? w.z : mc_one_minus_cos_theta(w) * (n + 2);
        }
        double horizon = mc_phong_lobe_pdf(mc_vec3_make(1, 0, 0), n);
        double pole = mc_phong_lobe_pdf(mc_vec3_make(0, 0, 1), n);
        ok = ok && isfinite(pole) && fabs(pole - (n + 1) / (2 * pi)) <= 1e-15 * pole &&
             horizon == (n == 0 ? 1 / (2 * pi) : 0.0);
        check(ok, "n = %g: %d samples unit and above the horizon, pdf finite; pdf at the pole "
                  "%.6g, at the horizon %g", n, count, pole, horizon);
        if (n == 1e9)
            continue; /* its spread is the same as 1e6's in units of 1/(n+2) */
        double z;
        /* x = 1 - cos theta: E[x] = 1/(n+2), Var[x] = (n+1) / ((n+3)(n+2)^2) */
        double sd = n == 0 ? sqrt(1.0 / 12) : (n + 2) * sqrt((n + 1) / ((n + 3) * (n + 2) * (n + 2)));
        double expect = n == 0 ? 0.5 : 1.0;
        bool good = mean_ok(sum / count, expect, sd, count, &z);
        check(good, "n = %g: mean %s = %.6f (z = %.2f)",
              n, n == 0 ? "cos theta" : "(1 - cos)(n+2)", sum / count, z);
    }
    mc_row row;
    double t;
    if (run_cell("cos-power:n=10000", "importance:technique=phong-lobe", 64, 64, 4, &row)) {
        check(row.nonfinite == 0 && fabs(row.mean - row.reference) <= 1e-12 * row.reference,
              "cos-power:n=10000 by its own lobe: exact (mean %.17g, reference %.17g)", row.mean,
              row.reference);
        mc_row_free(&row);
    }
    if (run_cell("phong:n=10000", "mis", 256, 256, 4, &row)) {
        bool good = row_mean_ok(&row, row.reference, &t);
        check(row.nonfinite == 0 && good,
              "phong:n=10000 under MIS: nonfinite %llu, mean %.6g vs %.6g (t = %.2f)",
              (unsigned long long)row.nonfinite, row.mean, row.reference, t);
        mc_row_free(&row);
    }
}

/* ---- case 5 --------------------------------------------------------------------- */

static void case_largest_u(void)
{
    case_header(5, "u = 1 - 2^-53 (the generator's largest value) and u = 0 in every warp of "
                   "core/warp_table.h, the 1-D tables, and every technique of the default suite",
                "log(0), a bin index of n (one past the end), x = 0 where f or 1/p is infinite",
                "outputs finite, directions unit, pdfs finite and >= 0 (the naive hemisphere "
                "alone may give +Inf at its pole, as documented), inverses in [0,1]; integrand "
                "values f/p finite where p > 0");
    const char *extra[] = {"phong-lobe:n=1e9", "phong-lobe:n=0,axis=[0,0,-1]",
                           "cone:cos_max=-1", "cone:cos_max=0.9999999999,axis=[1,1e-12,0]",
                           "sphere-cone:radius=1,from=[0,0,1e6]",
                           "sphere-cone:radius=1,from=[0,0,1]", NULL};
    const double edges[] = {0.0, 0x1p-53, 0.5, one_minus_ulp};
    int warps = 0;
    bool ok = true;
    for (int pass = 0; pass < 2; pass++) {
        const int n_specs = pass == 0 ? 100 : (int)(sizeof extra / sizeof *extra) - 1;
        for (int s = 0; s < n_specs; s++) {
            const char *spec = pass == 0 ? (mc_warp_types[s] ? mc_warp_types[s]->name : NULL)
                                         : extra[s];
            if (!spec)
                break;
            mc_warp w;
            mc_error err;
            if (mc_warp_parse(spec, &w, &err)) {
                check(false, "warp %s parses: %s", spec, err.msg);
                continue;
            }
            if (!w.type->sample)
                continue; /* rejection consumes a random count of numbers: no fixed u */
            warps++;
            for (int a = 0; a < 4; a++)
                for (int b = 0; b < 4; b++) {
                    mc_vec2 u = {edges[a], edges[b]};
                    double p;
                    mc_vec3 x = w.type->sample(&w, u, &p);
                    double q = w.type->pdf(&w, x);
                    bool pole_ok = !strcmp(w.type->name, "hemisphere-naive") && u.x == 0;
                    bool this_ok = finite3(x) && (!w.type->is_direction || unit3(x)) &&
                                   (pdf_sane(p) || pole_ok) && (pdf_sane(q) || pole_ok);
                    if (w.type->invert) {
                        mc_vec2 back = w.type->invert(&w, x);
                        this_ok = this_ok && back.x >= 0 && back.x <= 1 && back.y >= 0 &&
                                  back.y <= 1;
                    }
                    if (!this_ok)
                        printf("     %s at u = (%.17g, %.17g): x = (%g, %g, %g), pdf %g, pdf() %g\n",
                               w.spec, u.x, u.y, x.x, x.y, x.z, p, q);
                    ok = ok && this_ok;
                }
        }
    }
    check(ok && warps >= 12, "%d warps at u in {0, 2^-53, 0.5, 1 - 2^-53}^2: finite, unit, sane pdfs",
          warps);

    const double weights[] = {0.0, 3.0, 0.0, 1.0, 2.0};
    mc_distribution1d d;
    mc_alias_table t;
    ok = !mc_distribution1d_init(&d, weights, 5) && !mc_alias_table_init(&t, weights, 5);
    if (ok) {
        for (int a = 0; a < 4; a++) {
            double pdf, pmf, rest, pmf2, rest2;
            size_t bin;
            double x = mc_distribution1d_sample(&d, edges[a], &pdf, &bin);
            size_t k = mc_distribution1d_sample_discrete(&d, edges[a], &pmf, &rest);
            size_t j = mc_alias_table_sample(&t, edges[a], &pmf2, &rest2);
            ok = ok && x >= 0 && x < 1 && bin < 5 && weights[bin] > 0 && pdf_sane(pdf) && pdf > 0 &&
                 k < 5 && weights[k] > 0 && rest >= 0 && rest < 1 && j < 5 && weights[j] > 0 &&
                 rest2 >= 0 && rest2 < 1;
        }
        mc_distribution1d_free(&d);
        mc_alias_table_free(&t);
    }
    check(ok, "piecewise-constant and alias tables at the edges of u: bins in range, never a "
              "zero-weight bin, remapped u in [0, 1)");

    /* every technique of every analytic integrand of the default suite, plus the
     * extremes of inverse-power, at u all 0 and all 1 - 2^-53 */
    const char *more[] = {"inverse-power:p=0.99,s=0.9", "inverse-power:p=0.01,s=0",
                          "inverse-power:p=0.5,s=0.9", "cos-power:n=10000", "phong:n=10000,kd=0",
                          "genz-corner-peak:d=10,a=1000", NULL};
    int techniques = 0;
    ok = true;
    for (int pass = 0; pass < 2; pass++)
        for (const char *const *spec = pass ? more : mc_suite_default; *spec; spec++) {
            mc_integrand *ig;
            mc_error err;
            if (mc_integrand_create(*spec, &ig, &err)) {
                check(false, "integrand %s builds: %s", *spec, err.msg);
                continue;
            }
            double ctx_buf[MC_MAX_CTX / sizeof(double)];
            for (int tq = 0; tq < ig->n_techniques; tq++)
                for (int a = 0; a < 2; a++) {
                    const mc_technique *tech = &ig->techniques[tq];
                    double u[MC_MAX_DIM_U + MC_MAX_DIM_OUTER], x[MC_MAX_DIM_X], pdf = 0, f = 0;
                    for (int i = 0; i < MC_MAX_DIM_U + MC_MAX_DIM_OUTER; i++)
                        u[i] = a ? one_minus_ulp : 0.0;
                    mc_counters c = {0};
                    const void *ctx = NULL;
                    double term = 0;
                    if (ig->d_outer > 0) {
                        mc_outer_result r = probe_outer(ig, u, ctx_buf, &c);
                        term = probe_term(ig, r);
                        ctx = ctx_buf;
                        if (r.inner_zero)
                            continue;
                    }
                    tech->sample(ig, ctx, u + ig->d_outer, 1, x, &pdf, &c);
                    f = probe_eval(ig, ctx, x, &c);
                    double q;
                    tech->pdf(ig, ctx, x, 1, &q, &c);
                    double value = term + (pdf > 0 ? f / pdf : 0.0);
                    bool this_ok = pdf_sane(pdf) && pdf_sane(q) && isfinite(value);
                    if (!this_ok)
                        printf("     %s technique %s at u = %s: f %g pdf %g pdf() %g\n",
                               ig->canonical, tech->name, a ? "1 - 2^-53" : "0", f, pdf, q);
                    ok = ok && this_ok;
                    techniques++;
                }
            mc_integrand_free(ig);
        }
    check(ok, "%d (technique, u) pairs of the analytic integrands: f/p finite, pdfs sane",
          techniques);
}

/* ---- case 6 --------------------------------------------------------------------- */

static void case_safe_functions(void)
{
    case_header(6, "acos and sqrt of 1 + 1e-15, -1 - 1e-15 and -1e-18; warps' pdf and inverse "
                   "at directions a rounding error off the unit sphere or the horizon",
                "NaN from acos(1 + eps) or sqrt(-eps) when rounding pushes an argument past "
                "its domain",
                "mc_safe_acos/mc_safe_sqrt give 0, pi, 0 where acos/sqrt give NaN (shown); "
                "every warp's pdf and inverse finite at the perturbed directions");
    volatile double above = 1.0 + 1e-15, below = -1.0 - 1e-15, neg = -1e-18;
    check(mc_safe_acos(above) == 0 && mc_safe_acos(below) == pi && mc_safe_sqrt(neg) == 0 &&
              mc_safe_sqrt(above) > 1,
          "safe acos(1 + 1e-15) = %g, acos(-1 - 1e-15) = %.17g, sqrt(-1e-18) = %g",
          mc_safe_acos(above), mc_safe_acos(below), mc_safe_sqrt(neg));
    check(isnan(acos(above)) && isnan(sqrt(neg)),
          "the plain functions give acos(1 + 1e-15) = %g, sqrt(-1e-18) = %g (the failure guarded "
          "against)", acos(above), sqrt(neg));
    const mc_vec3 dirs[] = {
        mc_vec3_make(0, 0, 1 + 1e-15),     mc_vec3_make(0, 0, -1 - 1e-15),
        mc_vec3_make(1, 0, -1e-18),        mc_vec3_make(1 + 1e-15, 0, 0),
        mc_vec3_make(0.6, 0.8 + 1e-15, 0), mc_vec3_make(1e-9, 0, 1 + 1e-15),
    };
    int warps = 0;
    bool ok = true;
    for (const mc_warp_type *const *t = mc_warp_types; *t; t++) {
        if (!(*t)->is_direction)
            continue;
        mc_warp w;
        mc_error err;
        if (mc_warp_parse((*t)->name, &w, &err))
            continue;
        warps++;
        for (size_t i = 0; i < sizeof dirs / sizeof *dirs; i++) {
            double q = w.type->pdf(&w, dirs[i]);
            bool pole_ok = !strcmp(w.type->name, "hemisphere-naive") && dirs[i].x == 0;
            bool this_ok = pdf_sane(q) || (pole_ok && q == INFINITY);
            if (w.type->invert) {
                mc_vec2 back = w.type->invert(&w, dirs[i]);
                this_ok = this_ok && back.x >= 0 && back.x <= 1 && back.y >= 0 && back.y <= 1;
            }
            if (!this_ok)
                printf("     %s at (%.17g, %.17g, %.17g): pdf %g\n", w.spec, dirs[i].x, dirs[i].y,
                       dirs[i].z, q);
            ok = ok && this_ok;
        }
    }
    check(ok, "%d direction warps: pdf and inverse finite at 6 directions off the sphere by 1e-15",
          warps);
    double p_slack = mc_hemisphere_uniform_pdf(mc_vec3_make(1, 0, -1e-18));
    double p_cos = mc_hemisphere_cosine_pdf(mc_vec3_make(1, 0, -1e-18));
    check(p_slack == 1 / (2 * pi) && p_cos == 0,
          "a horizon direction 1e-18 below: uniform pdf %g (inside the documented slack), cosine "
          "pdf %g", p_slack, p_cos);
}

/* ---- case 7 --------------------------------------------------------------------- */

static double orthonormal_error(mc_vec3 n)
{
    mc_vec3 t, b;
    mc_onb_from_normal(n, &t, &b);
    double e = fabs(mc_vec3_dot(t, b)) + fabs(mc_vec3_dot(t, n)) + fabs(mc_vec3_dot(b, n));
    e += fabs(mc_vec3_length(t) - 1) + fabs(mc_vec3_length(b) - 1);
    e += fabs(mc_vec3_dot(mc_vec3_cross(t, b), n) - 1); /* right-handed */
    return finite3(t) && finite3(b) ? e : INFINITY;
}

static void case_nearly_parallel(void)
{
    case_header(7, "nearly parallel vectors: normals at and within 1e-17 of -z and +z; two "
                   "unit vectors 1e-9 and 1e-8 rad apart; a sliver triangle",
                "the 1/(1 + n.z) singularity of a frame at -z; 1 - cos(angle) lost to "
                "cancellation; a zero cross product divided by",
                "frames orthonormal and right-handed to 1e-12; 1 - cos keeps 1e-6 relative "
                "accuracy where 1 - dot gives 0 (shown); sliver area and pdf finite");
    const mc_vec3 normals[] = {
        mc_vec3_make(0, 0, -1),
        mc_vec3_make(0, 0, 1),
        mc_vec3_normalize(mc_vec3_make(1e-17, 1e-17, -1)),
        mc_vec3_normalize(mc_vec3_make(-1e-9, 2e-9, -1)),
        mc_vec3_normalize(mc_vec3_make(1e-300, 0, -1)),
        mc_vec3_make(-0.0, 0.0, -1),
        mc_vec3_normalize(mc_vec3_make(1, 1e-300, 0)),
    };
    double worst = 0;
    for (size_t i = 0; i < sizeof normals / sizeof *normals; i++)
        worst = fmax(worst, orthonormal_error(normals[i]));
    check(worst < 1e-12, "7 frames near the poles: worst orthonormality error %.3g", worst);

    double angles[] = {1e-9, 1e-8};
    for (int k = 0; k < 2; k++) {
        mc_vec3 a = mc_vec3_normalize(mc_vec3_make(1, 2, 3));
        mc_vec3 local = mc_vec3_make(sin(angles[k]), 0, cos(angles[k]));
        mc_vec3 b = mc_to_axis(local, a);
        double exact = 2 * sin(angles[k] / 2) * sin(angles[k] / 2);
        double got = mc_one_minus_cos_theta(mc_from_axis(b, a));
        double naive = 1.0 - mc_vec3_dot(a, b);
        check(fabs(got - exact) <= 1e-6 * exact && fabs(naive - exact) > 0.1 * exact,
              "angle %g: 1 - cos = %.6g (exact %.6g); 1 - dot = %.6g (the failure guarded against)",
              angles[k], got, exact, naive);
    }
    /* a sliver: the third vertex 1e-300 off the line of the first two */
    mc_vec3 p0 = mc_vec3_make(0, 0, 0), p1 = mc_vec3_make(1, 0, 0), p2 = mc_vec3_make(2, 1e-300, 0);
    double area = mc_triangle_area(p0, p1, p2);
    mc_vec3 s = mc_sample_triangle((mc_vec2){0.3, one_minus_ulp}, p0, p1, p2);
    mc_vec2 back = mc_invert_triangle(s, p0, p1, p2);
    mc_vec3 line = mc_sample_triangle((mc_vec2){0.7, 0.2}, p0, p1, mc_vec3_make(2, 0, 0));
    check(isfinite(area) && area >= 0 && finite3(s) && finite3(line) && isfinite(back.x) &&
              isfinite(back.y),
          "sliver triangle: area %g, sample finite, inverse (%g, %g) finite; collinear: sample "
          "finite", area, back.x, back.y);
    mc_vec3 wo = mc_vec3_normalize(mc_vec3_make(1e-17, 0, 1));
    mc_vec3 r = mc_reflect(wo, mc_vec3_make(0, 0, 1));
    check(unit3(r) && r.z > 0, "mirror of a direction 1e-17 from the normal: unit (%g, %g, %.17g)",
          r.x, r.y, r.z);
}

/* ---- case 8 --------------------------------------------------------------------- */

static void case_area_to_solid_angle(void)
{
    case_header(8, "mc_area_to_solid_angle_pdf at r^2 -> 0, cos theta_l -> 0, overflow, NaN "
                   "and negative inputs",
                "0/0 = NaN and x/0 = Inf densities that poison a sum or an MIS weight",
                "pdf 0 (the sample is rejected), never NaN or Inf; ordinary inputs exact");
    struct {
        double pdf_area, dist2, cos_l, want;
    } cases[] = {
        {1, 0, 1, 0},           {1, 1, 0, 0},         {1, 0, 0, 0},          {0, 0, 0, 0},
        {1, 1, -0.0, 0},        {1, 1, 1e-310, 0},    {1e300, 1e300, 1, 0},  {1, NAN, 1, 0},
        {1, 1, NAN, 0},         {NAN, 1, 1, 0},       {-1, 1, 1, 0},         {1, INFINITY, 1, 0},
        {INFINITY, 1, 1, 0},    {1, 1, -0.5, 2},      {0.25, 4, 0.5, 2},     {2, 1e-300, 1, 2e-300},
        {1, 5e-324, 1, 5e-324}, {1, 1, 1e-300, 1e300},
    };
    bool ok = true;
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        double p = mc_area_to_solid_angle_pdf(cases[i].pdf_area, cases[i].dist2, cases[i].cos_l);
        bool this_ok = isfinite(p) && p >= 0 && fabs(p - cases[i].want) <= 1e-15 * cases[i].want;
        if (!this_ok)
            printf("     (%g, %g, %g) -> %g, want %g\n", cases[i].pdf_area, cases[i].dist2,
                   cases[i].cos_l, p, cases[i].want);
        ok = ok && this_ok;
    }
    check(ok, "%zu inputs: each density finite, 0 where the conversion has no value",
          sizeof cases / sizeof *cases);
}

/* ---- case 9 --------------------------------------------------------------------- */

static void case_grazing_brdf(void)
{
    case_header(9, "cos theta -> 0 (0, 5e-324, 1e-300, 1e-17, -1e-18) in the Lambert and "
                   "Phong BRDFs (exponents 20, 1e5, 1e6), for wi and for wo, and in the "
                   "analytic phong and cos-power integrands",
                "f cos / pdf as 0/0 at the horizon, pow(negative, n), a sample below the "
                "surface with a non-zero density",
                "f finite and 0 below the surface; pdf finite >= 0 and equal to the density "
                "of the sample; f cos / pdf finite where pdf > 0 (exactly kd for Lambert)");
    const double cosines[] = {0.0, 5e-324, 1e-300, 1e-17, -1e-18, 0.5};
    const double exponents[] = {20, 1e5, 1e6};
    const double w[3] = {0.2126, 0.7152, 0.0722};
    mc_vec3 n = mc_vec3_make(0, 0, 1);
    bool ok = true;
    int evaluated = 0;
    for (int m = 0; m < 4; m++) {
        mc_material mat = {.kind = m == 0 ? MC_MATERIAL_DIFFUSE : MC_MATERIAL_PHONG,
                           .kd = {0.5, 0.4, 0.3},
                           .ks = {0.3, 0.3, 0.3},
                           .exponent = m == 0 ? 0 : exponents[m - 1],
                           .source = "test"};
        for (size_t i = 0; i < sizeof cosines / sizeof *cosines; i++)
            for (size_t j = 0; j < sizeof cosines / sizeof *cosines; j++) {
                double ci = cosines[i], co = cosines[j];
                mc_vec3 wi = mc_vec3_make(sqrt(fmax(0, 1 - ci * ci)), 0, ci);
                mc_vec3 wo = mc_vec3_make(-sqrt(fmax(0, 1 - co * co)), 0, co);
                double f[3];
                mc_brdf_eval(&mat, n, wo, wi, f);
                double p = mc_brdf_pdf(&mat, w, n, wo, wi);
                bool this_ok = isfinite(f[0]) && isfinite(f[1]) && isfinite(f[2]) && pdf_sane(p);
                if (ci <= 0 || co <= 0)
                    this_ok = this_ok && f[0] == 0 && f[1] == 0 && f[2] == 0;
                double value = p > 0 ? (w[0] * f[0] + w[1] * f[1] + w[2] * f[2]) * fmax(ci, 0) / p : 0;
                this_ok = this_ok && isfinite(value);
                if (m == 0 && p > 0 && co > 0 && ci > 0) {
                    double kd = w[0] * 0.5 + w[1] * 0.4 + w[2] * 0.3;
                    this_ok = this_ok && fabs(value - kd) <= 1e-15;
                }
                if (!this_ok)
                    printf("     material %d cos_i %g cos_o %g: f %g pdf %g f cos/p %g\n", m, ci,
                           co, f[1], p, value);
                ok = ok && this_ok;
                evaluated++;
            }
        /* samples from a grazing view: pdf of the sample equals the one returned */
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                const double e[] = {0.0, 0x1p-53, 0.5, one_minus_ulp};
                mc_vec3 wo = mc_vec3_make(-1, 0, 1e-17);
                wo = mc_vec3_normalize(wo);
                double p;
                mc_vec3 wi = mc_brdf_sample(&mat, w, n, wo, (mc_vec2){e[a], e[b]}, &p);
                double q = mc_brdf_pdf(&mat, w, n, wo, wi);
                bool this_ok = unit3(wi) && pdf_sane(p) && fabs(p - q) <= 1e-12 * q;
                if (!this_ok)
                    printf("     material %d sample at u = (%g, %g): wi (%g, %g, %g) pdf %g vs %g\n",
                           m, e[a], e[b], wi.x, wi.y, wi.z, p, q);
                ok = ok && this_ok;
            }
    }
    check(ok, "%d BRDF evaluations at grazing wi and wo, 64 grazing samples: all finite and "
              "consistent", evaluated);

    const char *specs[] = {"phong:n=10000", "phong:n=0", "cos-power:n=0", "cos-power:n=10000", NULL};
    ok = true;
    for (const char *const *spec = specs; *spec; spec++) {
        mc_integrand *ig;
        mc_error err;
        if (mc_integrand_create(*spec, &ig, &err)) {
            check(false, "%s builds: %s", *spec, err.msg);
            continue;
        }
        for (size_t i = 0; i < sizeof cosines / sizeof *cosines; i++) {
            double z = cosines[i];
            double x[3] = {sqrt(fmax(0, 1 - z * z)), 0, z}, f;
            mc_counters c = {0};
            ig->eval(ig, NULL, x, 1, &f, &c);
            bool this_ok = isfinite(f) && f >= 0 && (z > 0 || f == 0);
            for (int t = 0; t < ig->n_techniques; t++) {
                double p;
                ig->techniques[t].pdf(ig, NULL, x, 1, &p, &c);
                this_ok = this_ok && pdf_sane(p) && (!(p > 0) || isfinite(f / p));
            }
            if (!this_ok)
                printf("     %s at cos %g: f %g\n", *spec, z, f);
            ok = ok && this_ok;
        }
        mc_integrand_free(ig);
    }
    check(ok, "phong and cos-power integrands at cos theta in {0, 5e-324, 1e-300, 1e-17, -1e-18}: "
              "f finite, 0 at and below the horizon, f/p finite for every technique");
}

/* ---- case 10 -------------------------------------------------------------------- */

static void case_zero_pdf(void)
{
    case_header(10, "f = 1 + x on [0,1) with a technique that reaches only [0, 1/2) and one "
                    "that rejects half its samples (pdf 0, x = NaN), under importance and MIS",
                "0/0 or NaN from a sample whose pdf is 0, or from another technique's pdf 0 "
                "in the MIS weights",
                "nonfinite == 0; importance estimates the covered part int_0^1/2 f = 0.625, "
                "MIS the whole 1.5 (t-tests); mc_mis_weight of zero and NaN pdfs");
    linear_data d = {1.0, 1.0};
    mc_integrand ig;
    make_linear(&ig, &d, "test-linear:c0=1,c1=1");
    struct {
        const char *est;
        double expect;
    } cells[] = {
        {"importance:technique=half", 0.625},
        {"importance:technique=rejecting", 0.625},
        {"mis:techniques=[half,uniform]", 1.5},
        {"mis:techniques=[rejecting,uniform]", 1.5},
        {"mis:heuristic=power,techniques=[rejecting,uniform]", 1.5},
        {"mis:heuristic=maximum,techniques=[rejecting,half,uniform]", 1.5},
        {"mis:heuristic=cutoff,techniques=[rejecting,uniform]", 1.5},
    };
    for (size_t i = 0; i < sizeof cells / sizeof *cells; i++) {
        mc_row row;
        if (!run_custom(&ig, cells[i].est, 1000, 256, &row))
            continue;
        double t;
        bool good = row_mean_ok(&row, cells[i].expect, &t);
        check(row.nonfinite == 0 && isfinite(row.mean) && good,
              "%s: nonfinite %llu, mean %.6f vs %.4g (t = %.2f)", row.estimator,
              (unsigned long long)row.nonfinite, row.mean, cells[i].expect, t);
        mc_row_free(&row);
    }
    double q00[] = {0, 0}, qn[] = {NAN, 2}, q0[] = {0, 3};
    bool ok = true;
    for (int h = 0; h < 4; h++) {
        mc_mis_heuristic hh = (mc_mis_heuristic)h;
        ok = ok && mc_mis_weight(hh, q00, 2, 0, 2, 0.1) == 0 && mc_mis_weight(hh, q00, 2, 1, 2, 0.1) == 0;
        ok = ok && mc_mis_weight(hh, qn, 2, 0, 2, 0.1) == 0 && mc_mis_weight(hh, qn, 2, 1, 2, 0.1) == 1;
        ok = ok && mc_mis_weight(hh, q0, 2, 0, 2, 0.1) == 0 && mc_mis_weight(hh, q0, 2, 1, 2, 0.1) == 1;
    }
    check(ok, "every heuristic: weights of q = (0, 0) are 0 (no 0/0); q = (NaN, 2) and (0, 3) "
              "give (0, 1)");
}

/* ---- case 11 -------------------------------------------------------------------- */

static void case_heuristic_extremes(void)
{
    case_header(11, "the power heuristic with an infinite pdf (a delta light), huge and tiny "
                    "pdfs; the balance heuristic with one pdf 0; random q over 1e-300..1e300",
                "Inf/Inf = NaN and 0/0 in w = q^b / sum q^b; overflow of q^2 at 1e300",
                "delta takes weight 1 (shared 1/2 by two deltas), finite q's get 0; equal "
                "q's get 1/2 at any scale; weights in [0,1] summing to 1 within 1e-12");
    double qd[] = {INFINITY, 5}, qdd[] = {INFINITY, INFINITY}, qbig[] = {1e300, 1e300},
           qsmall[] = {1e-200, 1e-200}, qden[] = {1e-320, 1e-320}, qb0[] = {0, 7};
    double w0 = mc_mis_weight(MC_MIS_POWER, qd, 2, 0, 2, 0), w1 = mc_mis_weight(MC_MIS_POWER, qd, 2, 1, 2, 0);
    check(w0 == 1 && w1 == 0, "power, q = (Inf, 5): weights (%g, %g)", w0, w1);
    w0 = mc_mis_weight(MC_MIS_POWER, qdd, 2, 0, 2, 0);
    check(w0 == 0.5, "power, q = (Inf, Inf): weight %g each", w0);
    bool ok = true;
    for (int h = 0; h < 4; h++) {
        mc_mis_heuristic hh = (mc_mis_heuristic)h;
        ok = ok && mc_mis_weight(hh, qbig, 2, 0, 2, 0.1) == 0.5 &&
             mc_mis_weight(hh, qsmall, 2, 0, 2, 0.1) == 0.5 &&
             mc_mis_weight(hh, qden, 2, 0, 2, 0.1) == 0.5 &&
             mc_mis_weight(hh, qb0, 2, 0, 2, 0.1) == 0 && mc_mis_weight(hh, qb0, 2, 1, 2, 0.1) == 1;
    }
    volatile double big = 1e300, small = 1e-200;
    double naive_big = big * big / (big * big + big * big);
    double naive_small = small * small / (small * small + small * small);
    check(ok && isnan(naive_big) && isnan(naive_small),
          "every heuristic: q = (1e300, 1e300), (1e-200, 1e-200), (1e-320, 1e-320) weigh 1/2 "
          "each, (0, 7) gives (0, 1); the naive q^2/sum q^2 gives %g and %g", naive_big,
          naive_small);
    mc_rng rng;
    mc_rng_seed(&rng, 11);
    double worst = 0;
    ok = true;
    for (int trial = 0; trial < 20000; trial++) {
        int count = 2 + (int)(mc_rng_double(&rng) * 4);
        double q[MC_MAX_TECHNIQUES];
        for (int k = 0; k < count; k++) {
            double r = mc_rng_double(&rng);
            q[k] = r < 0.1 ? 0.0 : (r < 0.15 ? INFINITY : pow(10.0, 600 * mc_rng_double(&rng) - 300));
        }
        bool any = false;
        for (int k = 0; k < count; k++)
            any = any || q[k] > 0;
        mc_mis_heuristic hh = (mc_mis_heuristic)(trial % 4);
        double beta = trial % 8 < 4 ? 2.0 : 100.0;
        double sum = 0;
        for (int k = 0; k < count; k++) {
            double w = mc_mis_weight(hh, q, count, k, beta, 0.1);
            ok = ok && w >= 0 && w <= 1;
            sum += w;
        }
        if (any)
            worst = fmax(worst, fabs(sum - 1));
        else
            ok = ok && sum == 0;
    }
    check(ok && worst <= 1e-12, "20000 random q vectors (zeros, deltas, 1e-300..1e300), beta 2 and "
                                "100: weights in [0, 1], sums within %.3g of 1", worst);
}

/* ---- case 12 -------------------------------------------------------------------- */

static void case_roulette_extremes(void)
{
    case_header(12, "roulette on occluders with tau = 1e-300, 1e-3, 1e3, 1e300",
                "a threshold that overflows or underflows: q = 0 (silently biased), 1/q = Inf, "
                "0 * Inf",
                "tau = 1e-300 never terminates: replicate estimates bit for bit those of "
                "importance with the same technique and generator; all tau: nonfinite == 0, "
                "estimates finite; tau = 1e-3 and 1e3 unbiased (t-test); tau = 1e300 leaves "
                "almost every estimate 0 (q ~ 1e-300), finite");
    mc_integrand *ig;
    mc_estimator *plain_est, *rr_est;
    mc_plan *plain, *rr;
    mc_error err;
    char why[256];
    if (mc_integrand_create("occluders", &ig, &err) ||
        mc_estimator_create("importance:technique=ramp", &plain_est, &err) ||
        mc_estimator_create("roulette:tau=1e-300,technique=ramp", &rr_est, &err)) {
        check(false, "occluders and its estimators build: %s", err.msg);
        return;
    }
    mc_estimator_bind(plain_est, ig, &plain, why, sizeof why);
    mc_estimator_bind(rr_est, ig, &rr, why, sizeof why);
    mc_run run_a = {0}, run_b = {0};
    run_a.scratch = mc_scratch_alloc(ig);
    run_b.scratch = mc_scratch_alloc(ig);
    bool same = plain && rr && run_a.scratch && run_b.scratch;
    for (uint64_t j = 0; j < 64 && same; j++) {
        mc_rng_for_replicate(&run_a.rng, 12, "roulette-equivalence", j, MC_STREAM_SAMPLES);
        mc_rng_for_replicate(&run_b.rng, 12, "roulette-equivalence", j, MC_STREAM_SAMPLES);
        mc_rng_for_replicate(&run_b.rng_aux, 12, "roulette-equivalence", j, MC_STREAM_ROULETTE);
        double a, b;
        mc_run_estimate(plain_est, plain, ig, 1000, &run_a, &a);
        mc_run_estimate(rr_est, rr, ig, 1000, &run_b, &b);
        same = a == b && isfinite(a);
    }
    check(same && run_b.counters.nonfinite == 0,
          "tau = 1e-300: 64 replicates of n = 1000 identical to importance:technique=ramp");
    mc_scratch_free(run_a.scratch);
    mc_scratch_free(run_b.scratch);
    mc_estimator_free_plan(plain);
    mc_estimator_free_plan(rr);
    mc_estimator_free(plain_est);
    mc_estimator_free(rr_est);

    const char *taus[] = {"roulette:tau=1e-3", "roulette:tau=1e3", "roulette:tau=1e300"};
    for (int k = 0; k < 3; k++) {
        mc_row row;
        if (!run_cell("occluders", taus[k], 4096, 256, 12, &row))
            continue;
        if (k < 2) {
            double t;
            bool good = row_mean_ok(&row, ig->reference, &t);
            check(row.nonfinite == 0 && good,
                  "%s: nonfinite %llu, mean %.6f vs %.6f (t = %.2f)", taus[k],
                  (unsigned long long)row.nonfinite, row.mean, ig->reference, t);
        } else {
            check(row.nonfinite == 0 && isfinite(row.mean) && isfinite(row.variance) &&
                      row.mean >= 0,
                  "%s: nonfinite %llu, mean %g, variance %g: finite (no Inf threshold, no 1/0)",
                  taus[k], (unsigned long long)row.nonfinite, row.mean, row.variance);
        }
        mc_row_free(&row);
    }
    mc_integrand_free(ig);
}

/* ---- case 13 -------------------------------------------------------------------- */

static void case_welford_1e9(void)
{
    uint64_t count = 1000000000ull;
    const char *why_fewer = NULL;
    if (SANITIZED)
        why_fewer = "built with AddressSanitizer";
#if !defined(__OPTIMIZE__)
    why_fewer = "built without optimization";
#endif
    if (why_fewer)
        count = 100000000ull;
    uint64_t k_scale = (uint64_t)check_scale();
    if (k_scale > 1) {
        why_fewer = "at test scale K (MCVAR_TEST_SCALE), 1/K^2 of the values";
        count /= k_scale * k_scale;
    }
    case_header(13, "1e9 values of mean 1e8 and spread 1 (1e8 + sqrt(12) (u - 1/2)), streamed "
                    "through mc_accum_add",
                "the textbook E[x^2] - E[x]^2, whose terms of 1e16 cancel to leave 1 and lose "
                "all 16 digits; a count that stops at 2^24 (float) or 2^32",
                "Welford's variance matches the variance of the exactly shifted data x - 1e8 "
                "(accumulated alongside) to 1e-7 relative; the naive formula is off by > 1e-2 "
                "(documented, not a bound); the count is exact");
    if (why_fewer)
        printf("  note: %s, so %llu values instead of 1e9 (the cancellation is the same at any "
               "count; only the rounding walk of the mean is shorter)\n",
               why_fewer, (unsigned long long)count);
    /* x - 1e8 is exact: x and 1e8 are within a factor of 2 (Sterbenz), so the
     * shifted stream is the same data without the offset, where Welford has
     * nothing to cancel. The mean's own rounding walks by ulp(1e8)/2 per add,
     * about 1.4e-4 after 1e9 adds; M2 feels it only at second order. */
    mc_rng rng;
    mc_rng_seed(&rng, 13);
    const double scale = 3.46410161513775458705; /* sqrt(12): unit standard deviation */
    mc_accum direct = {0}, shifted = {0};
    double sum = 0, sum2 = 0;
    for (uint64_t i = 0; i < count; i++) {
        double x = 1e8 + scale * (mc_rng_double(&rng) - 0.5);
        mc_accum_add(&direct, x);
        mc_accum_add(&shifted, x - 1e8);
        sum += x;
        sum2 += x * x;
    }
    double n = (double)count;
    double v = mc_accum_variance(&direct), ref = mc_accum_variance(&shifted);
    double naive = (sum2 - sum * sum / n) / (n - 1);
    printf("  Welford %.17g, shifted reference %.17g, naive %.17g\n", v, ref, naive);
    check(fabs(v - ref) <= 1e-7 * ref && fabs(ref - 1) < 1e-3,
          "Welford over %llu values: relative error %.3g against the shifted data",
          (unsigned long long)count, fabs(v - ref) / ref);
    check(!(fabs(naive - ref) <= 1e-2 * ref),
          "the naive E[x^2] - E[x]^2 gives %.6g (relative error %.3g): the failure guarded against",
          naive, fabs(naive - ref) / ref);
    check(direct.n == n && fabs(direct.mean - 1e8) < 1e-2,
          "the count is exact (%.0f) and the mean 1e8 + %.3g", direct.n, direct.mean - 1e8);
}

/* ---- case 14 -------------------------------------------------------------------- */

static void case_double_sums(void)
{
    case_header(14, "n = 2^25 samples of f = 1 under uniform, stratified, importance and MIS; "
                    "merges of counts of 2^40",
                "a running sum in float, which stops growing at 2^24 (the estimate halves); "
                "counters that wrap at 2^32",
                "every estimate within 1e-9 of 1 (a float sum gives 0.5, shown); accumulator "
                "fields double and counters 64-bit; Chan's merge of two 2^40-counts exact");
    linear_data d = {1.0, 0.0};
    mc_integrand ig;
    make_linear(&ig, &d, "test-linear:c0=1,c1=0");
    const uint64_t n = 1ull << 25;
    const char *ests[] = {"uniform", "stratified", "importance:technique=half",
                          "mis:techniques=[uniform,copy]"};
    bool ok = true;
    for (int k = 0; k < 4; k++) {
        mc_row row;
        if (!run_custom(&ig, ests[k], n, 2, &row)) {
            ok = false;
            continue;
        }
        /* importance:half covers [0, 1/2): the constant integrates to 1/2 there */
        double want = k == 2 ? 0.5 : 1.0;
        bool this_ok = fabs(row.mean - want) <= 1e-9 && row.nonfinite == 0;
        printf("     %s: mean %.17g\n", row.estimator, row.mean);
        ok = ok && this_ok;
        mc_row_free(&row);
    }
    volatile float one = 1.0f;
    float fsum = 0;
    for (uint64_t i = 0; i < n; i++)
        fsum += one;
    check(ok && fsum / (float)n == 0.5f,
          "4 estimators over 2^25 samples: means within 1e-9 of theirs; a float sum gives %g "
          "(the failure guarded against)", (double)(fsum / (float)n));
    mc_accum a = {0x1p40, 1.0, 0x1p40}, b = {0x1p40, 1.0 + 0x1p-20, 0x1p40};
    mc_accum_merge(&a, &b);
    mc_counters c;
    mc_row r;
    check(sizeof a.n == sizeof(double) && sizeof a.mean == sizeof(double) &&
              sizeof a.m2 == sizeof(double) && sizeof c.evals == 8 && sizeof c.nonfinite == 8 &&
              sizeof r.n == 8 && a.n == 0x1p41 && a.mean == 1.0 + 0x1p-21,
          "mc_accum is double throughout, counters and n are 64-bit; merged n = 2^%g, mean "
          "1 + %.17g", log2(a.n), a.mean - 1);
}

/* ---- cases 15 and 16 ------------------------------------------------------------ */

static void case_unreliable_variance(void)
{
    case_header(15, "x^-p on (0,1] with p = 0.5, 0.6, 0.75, 0.9 under uniform sampling (infinite "
                    "variance), n = 4096, M = 1024, seeds 1 and 2",
                "a confident variance (and chi-square interval) printed for an estimator whose "
                "variance does not exist",
                "variance_unreliable == 1 in every cell; and == 0 for poly:k=2 and "
                "genz-gaussian:d=2; inverse-power:p=0.2 (a finite fourth moment, tail shape "
                "0.2, within 3.3 standard errors of 1/4 here) in the light tail class");
    const uint64_t n = (uint64_t)check_scaled(4096, 256);
    if (n < 4096)
        printf("  note: at test scale %ld, n = %llu in cases 15 and 16\n", check_scale(),
               (unsigned long long)n);
    const double ps[] = {0.5, 0.6, 0.75, 0.9};
    int kurtosis_only = 0, cells = 0;
    for (int k = 0; k < 4; k++)
        for (uint64_t seed = 1; seed <= 2; seed++) {
            char spec[64];
            snprintf(spec, sizeof spec, "inverse-power:p=%g", ps[k]);
            mc_row row;
            if (!run_cell(spec, "uniform", n, 1024, seed, &row))
                continue;
            double kappa = row.kurtosis + 3, m = (double)row.replicates;
            kurtosis_only += (kappa - (m - 3) / (m - 1)) / m > 0.25;
            cells++;
            check(row.variance_unreliable && row.nonfinite == 0,
                  "%s uniform, seed %llu: flagged %d (variance %.4g, excess kurtosis %.3g)", spec,
                  (unsigned long long)seed, row.variance_unreliable, row.variance, row.kurtosis);
            mc_row_free(&row);
        }
    printf("  (the kurtosis rule alone would flag %d of these %d cells)\n", kurtosis_only, cells);
    const char *calm[][2] = {{"poly:k=2", "uniform"},
                             {"inverse-power:p=0.2", "uniform"},
                             {"genz-gaussian:d=2", "uniform"}};
    for (int k = 0; k < 3; k++)
        for (uint64_t seed = 1; seed <= 2; seed++) {
            mc_row row;
            if (!run_cell(calm[k][0], calm[k][1], n, 1024, seed, &row))
                continue;
            if (k == 1)
                check(mc_tail_class_of(row.pareto_k) == MC_TAIL_LIGHT,
                      "%s %s, seed %llu: tail class light (k-hat %.4f)", calm[k][0], calm[k][1],
                      (unsigned long long)seed, row.pareto_k);
            else
                check(!row.variance_unreliable,
                      "%s %s, seed %llu: not flagged (excess kurtosis %.3g, k-hat %.3g)",
                      calm[k][0], calm[k][1], (unsigned long long)seed, row.kurtosis,
                      row.pareto_k);
            mc_row_free(&row);
        }

    case_header(16, "x^-p sampled by the `power` proposal (1-s) x^-s with s < p: lighter tails "
                    "than f (p = 0.75 and 0.9, s = 0.3: infinite variance), n = 4096, M = 1024",
                "the same confident variance, from an importance sampler that misses the "
                "integrand's tail",
                "variance_unreliable == 1; == 0 where s > p (weights bounded: p = 0.6, s = 0.8) "
                "and s = p (exact); p = 0.6, s = 0.3 (finite variance, infinite fourth moment) "
                "is reported, not checked");
    const double heavy[][2] = {{0.75, 0.3}, {0.9, 0.3}};
    for (int k = 0; k < 2; k++)
        for (uint64_t seed = 1; seed <= 2; seed++) {
            char spec[64];
            snprintf(spec, sizeof spec, "inverse-power:p=%g,s=%g", heavy[k][0], heavy[k][1]);
            mc_row row;
            if (!run_cell(spec, "importance:technique=power", n, 1024, seed, &row))
                continue;
            check(row.variance_unreliable && row.nonfinite == 0,
                  "%s power, seed %llu: flagged %d (excess kurtosis %.3g)", spec,
                  (unsigned long long)seed, row.variance_unreliable, row.kurtosis);
            mc_row_free(&row);
        }
    const char *bounded[] = {"inverse-power:p=0.6,s=0.8", "inverse-power:p=0.6,s=0.6"};
    for (int k = 0; k < 2; k++)
        for (uint64_t seed = 1; seed <= 2; seed++) {
            mc_row row;
            if (!run_cell(bounded[k], "importance:technique=power", n, 1024, seed, &row))
                continue;
            check(!row.variance_unreliable && row.nonfinite == 0,
                  "%s power, seed %llu: not flagged (variance %.3g)", bounded[k],
                  (unsigned long long)seed, row.variance);
            mc_row_free(&row);
        }
    if (check_scale() > 1) {
        printf("  (at test scale %ld the 10 seeds of inverse-power:p=0.6,s=0.3, reported only, "
               "are left out)\n", check_scale());
        return;
    }
    int flagged = 0;
    for (uint64_t seed = 1; seed <= 10; seed++) {
        mc_row row;
        if (!run_cell("inverse-power:p=0.6,s=0.3", "importance:technique=power", 4096, 1024, seed,
                      &row))
            continue;
        flagged += row.variance_unreliable;
        mc_row_free(&row);
    }
    printf("  inverse-power:p=0.6,s=0.3 under power (finite variance, infinite fourth moment): "
           "flagged on %d of 10 seeds\n", flagged);
}

/* ---- case 20 -------------------------------------------------------------------- */

#if HAVE_MXCSR
enum { MXCSR_DAZ = 1 << 6, MXCSR_FTZ = 1 << 15 };

/* Sum of Phong-lobe densities with n = 1e6 over uniform directions: most terms
 * are subnormal or 0, the sum is carried by the few near the axis. */
static double phong_density_sum(void)
{
    mc_rng rng;
    mc_rng_seed(&rng, 20);
    double sum = 0;
    for (int i = 0; i < 1000000; i++) {
        mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
        mc_vec3 w = mc_sample_hemisphere_uniform((mc_vec2){1.0 - 1e-5 * u.x, u.y});
        sum += mc_phong_lobe_pdf(w, 1e6);
    }
    return sum;
}

static const char *mode_name(unsigned csr)
{
    return (csr & MXCSR_FTZ) ? ((csr & MXCSR_DAZ) ? "FTZ on, DAZ on" : "FTZ on, DAZ off")
                             : ((csr & MXCSR_DAZ) ? "FTZ off, DAZ on" : "FTZ off, DAZ off");
}
#endif

static void case_denormals(void)
{
    case_header(20, "cells with many subnormal values (cos-power:n=10000 and "
                    "genz-gaussian:d=1,a=30,u=0 under uniform; a sum of Phong densities of "
                    "n = 1e6) with flush-to-zero and denormals-are-zero on and off",
                "results that depend on the floating-point mode of the machine (or a library "
                "that sets it)",
                "the MXCSR mode is set and recorded (and shown to take effect); means agree "
                "within 1e-12 relative, nonfinite == 0 both ways");
#if HAVE_MXCSR
    unsigned saved = _mm_getcsr();
    const char *cells[][2] = {{"cos-power:n=10000", "uniform"},
                              {"genz-gaussian:d=1,a=30,u=0", "uniform"},
                              {"phong:n=10000,kd=0", "importance:technique=cosine"}};
    double means[2][4];
    bool finite = true;
    for (int mode = 0; mode < 2; mode++) {
        unsigned csr = mode ? (saved | MXCSR_FTZ | MXCSR_DAZ) : (saved & ~(unsigned)(MXCSR_FTZ | MXCSR_DAZ));
        _mm_setcsr(csr);
        if ((_mm_getcsr() & (MXCSR_FTZ | MXCSR_DAZ)) != (csr & (MXCSR_FTZ | MXCSR_DAZ))) {
            /* valgrind, for one, keeps MXCSR at its default and computes subnormals */
            printf("  skipped: the mode %s cannot be set here (MXCSR reads back 0x%04x)\n",
                   mode_name(csr), _mm_getcsr());
            _mm_setcsr(saved);
            return;
        }
        /* DAZ: a subnormal operand counts as 0; FTZ: a subnormal result becomes 0.
         * Read the bits, since under DAZ even `x == 0` is true of a subnormal x. */
        volatile double sub = 1e-310, tiny = 1e-300, one = 1.0, scale = 1e-10;
        double daz = sub * one, ftz = tiny * scale;
        uint64_t daz_bits, ftz_bits;
        memcpy(&daz_bits, &daz, sizeof daz);
        memcpy(&ftz_bits, &ftz, sizeof ftz);
        bool flushed = daz_bits == 0 && ftz_bits == 0;
        bool kept = daz_bits != 0 && ftz_bits != 0;
        check(mode ? flushed : kept,
              "mode %s (MXCSR 0x%04x): 1e-310 * 1 has bits 0x%llx, 1e-300 * 1e-10 has bits 0x%llx",
              mode_name(_mm_getcsr()), _mm_getcsr(), (unsigned long long)daz_bits,
              (unsigned long long)ftz_bits);
        for (int k = 0; k < 3; k++) {
            /* one thread: MXCSR is per thread, and the calling thread runs a team of one */
            mc_cell_options o = {.n = 4096, .replicates = 64, .seed = 20, .threads = 1};
            mc_row row;
            mc_error err;
            if (mc_run_cell_specs(cells[k][0], cells[k][1], &o, &row, &err)) {
                check(false, "%s runs: %s", cells[k][0], err.msg);
                means[mode][k] = NAN;
                continue;
            }
            means[mode][k] = row.mean;
            finite = finite && row.nonfinite == 0 && isfinite(row.mean);
            printf("     %s: %s %s mean %.17g\n", mode_name(_mm_getcsr()), cells[k][0],
                   cells[k][1], row.mean);
            mc_row_free(&row);
        }
        means[mode][3] = phong_density_sum();
        printf("     %s: Phong n = 1e6 density sum %.17g\n", mode_name(_mm_getcsr()), means[mode][3]);
    }
    _mm_setcsr(saved);
    double worst = 0;
    for (int k = 0; k < 4; k++)
        worst = fmax(worst, fabs(means[0][k] - means[1][k]) / fabs(means[0][k]));
    check(finite && worst <= 1e-12,
          "FTZ/DAZ on and off: nonfinite 0, worst relative difference of 4 results %.3g", worst);
#else
    printf("  skipped: no MXCSR on this architecture (mode not recorded)\n");
#endif
}

int main(void)
{
    printf("test_stability: hard cases 1-16 and 20; statistical checks: %d at "
           "family-wise alpha 1e-3 (Sidak), |z| <= %.3f%s\n",
           STAT_TESTS, z_crit(), SANITIZED ? "; AddressSanitizer build" : "");
    case_concentric_center();
    case_narrow_cones();
    case_inside_sphere();
    case_phong_extremes();
    case_largest_u();
    case_safe_functions();
    case_nearly_parallel();
    case_area_to_solid_angle();
    case_grazing_brdf();
    case_zero_pdf();
    case_heuristic_extremes();
    case_roulette_extremes();
    case_welford_1e9();
    case_double_sums();
    case_unreliable_variance();
    case_denormals();
    printf("\n");
    check(stat_used == STAT_TESTS, "the suite ran %d statistical checks, as its Sidak correction "
                                   "assumes (%d)", stat_used, STAT_TESTS);
    return check_summary();
}
