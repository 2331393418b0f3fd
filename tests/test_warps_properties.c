/* test_warps_properties.c: the deterministic properties of every warp
 * (core/warp.h through core/warp_table.h), and of the basis, the pdf
 * conversion and the discrete distributions.
 *
 * Theory and tolerances, per warp and parameter setting:
 * - Normalization: the pdf integrated over the warp's chart (8 x 8
 *   Gauss-Legendre points in each of 51 x 101 cells) is 1 within 1e-4. The
 *   chart's Jacobian, which that integral relies on, is checked against
 *   central differences of the chart map (|dx/ds x dx/dt|) within 1e-5 relative
 *   at 16 interior points.
 * - Consistency: at 1e5 random u (1e5/K at test scale K, tests/check.h) and at
 *   the 9 edge points u_i in {0, 0.5, 1 - 2^-53}, pdf(sample(u)) equals the
 *   pdf the sampler returned within 1e-6 relative (or 1e-15 absolute, for
 *   samples on a support boundary where the pdf is 0 and the direction is only
 *   known to 1e-16).
 * - Inversion: invert(sample(u)) = u within 1e-5 (the azimuth modulo 1, and
 *   not compared at u0 = 0 where polar maps put the pole and the azimuth is
 *   undefined).
 * - Edges: every sample and pdf finite (except the naive hemisphere's pole,
 *   u0 = 0, where the pdf 1/(pi^2 sin theta) is +Inf by nature and documented
 *   so), directions of unit length within 1e-9, every sample inside its own
 *   domain, for huge n (1e6, 1e9), cos theta_max -> 1 (1 - 1e-7, 1 - 2^-52),
 *   axis -z, and sphere lights from 1.001 r to 1e6 r, inside and at the center.
 * - Basis (Duff et al. 2017): orthonormal and right-handed within 1e-12 for
 *   axes including +-z, near -z and random ones.
 * - Area to solid angle: the exact values, and 0 (never Inf or NaN) at zero
 *   distance, grazing, non-finite inputs and overflow.
 * - Distributions: a bin of weight 0 is never chosen (random u, the cdf's own
 *   breakpoints and their neighbours); a continuous sample lies in the bin
 *   whose pdf it is returned with (exactly); pmfs are the normalized weights; the
 *   alias table's columns add up to the pmf exactly (to 1e-12); u_remapped in
 *   [0, 1); the alias table asked for the bin alone chooses the same bin;
 *   invalid weights are refused.
 * The one statistical check, the mean number of pairs rejection draws (4/pi,
 * geometric with p = pi/4), is a two-sided z-test at alpha = 0.01 on 1e7 samples
 * (1e7/K). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "core/stats.h"
#include "core/warp.h"
#include "core/warp_table.h"
#include "tests/check.h"

enum { ORDER = 8, N_JACOBIAN = 16 };
static const double pi = 3.14159265358979323846;
static const double one_minus_epsilon = 0x1.fffffffffffffp-1;
static const uint64_t seed = 977;

static const char *const specs[] = {
    "hemisphere-naive",
    "hemisphere-naive:axis=[0,0,-1]",
    "hemisphere-naive:axis=[0,0.6,0.8]",
    "hemisphere-uniform",
    "hemisphere-uniform:axis=[0,0,-1]",
    "hemisphere-uniform:axis=[1,-2,0.5]",
    "hemisphere-cosine",
    "hemisphere-cosine:axis=[0,0,-1]",
    "hemisphere-cosine:axis=[0,0.6,0.8]",
    "cone:cos_max=-1",
    "cone:cos_max=-0.5,axis=[1,1,1]",
    "cone:cos_max=0",
    "cone:cos_max=0.5,axis=[0,0,-1]",
    "cone:cos_max=0.99,axis=[0,0.6,0.8]",
    "cone:cos_max=0.9999999",
    "cone:cos_max=0.9999999,axis=[0,0,-1]",
    "cone:cos_max=0.9999999,axis=[1,-2,0.5]",
    "cone:cos_max=0.9999999999999998",
    "cone:cos_max=0.9999999999999998,axis=[0,0.6,0.8]",
    "phong-lobe:n=0",
    "phong-lobe:n=1,axis=[0,0,-1]",
    "phong-lobe:n=10,axis=[0,0.6,0.8]",
    "phong-lobe:n=1e3",
    "phong-lobe:n=1e6",
    "phong-lobe:n=1e6,axis=[0,0,-1]",
    "phong-lobe:n=1e6,axis=[1,-2,0.5]",
    "phong-lobe:n=1e9,axis=[0,0.6,0.8]",
    "disk-polar",
    "disk-concentric",
    "disk-rejection",
    "triangle",
    "triangle:a=[0,0,1],b=[2,0.5,0],c=[-1,3,1]",
    "quad",
    "quad:p0=[1,2,3],e1=[1,1,0],e2=[0,-1,2]",
    "sphere",
    "sphere-cone:center=[0,0,0],radius=1,from=[0,0,1.001]",
    "sphere-cone:center=[0,0,0],radius=1,from=[0,0,2]",
    "sphere-cone:center=[0,0,0],radius=1,from=[0,0,1e4]",
    "sphere-cone:center=[1,2,3],radius=1e-6,from=[0.4,2.5,3.6]",
    "sphere-cone:center=[1,2,3],radius=0.5,from=[0.2,3.4,2]",
    "sphere-cone:center=[0,0,0],radius=1,from=[0,-2,0]",
    "sphere-cone:center=[0,0,0],radius=1,from=[0.3,0.2,-0.5]",
    "sphere-cone:center=[0,0,0],radius=1,from=[0,0,0]",
    "sphere-cone:center=[0,0,0],radius=1,from=[0,0,1]",
};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

static bool finite3(mc_vec3 x) { return isfinite(x.x) && isfinite(x.y) && isfinite(x.z); }

/* |a - b| for u coordinates, modulo 1 when periodic. */
static double u_distance(double a, double b, bool periodic)
{
    double d = fabs(a - b);
    return periodic ? fmin(d, 1.0 - d) : d;
}

typedef struct sample_stats {
    unsigned long count, nonfinite, not_unit, outside, zero_pdf, pdf_mismatch, invert_bad;
    double max_pdf_rel, max_invert, max_unit;
} sample_stats;

/* One sample at u (or from the stream when the warp has no u form): every
 * per-sample property. edge marks the 9 edge points (where a zero pdf on the
 * support boundary is allowed). */
static void check_sample(const mc_warp *w, mc_vec2 u, bool from_stream, mc_rng *rng, bool edge,
                         sample_stats *st)
{
    double pdf_s;
    mc_vec3 x = from_stream ? mc_warp_sample(w, rng, &pdf_s, NULL) : w->type->sample(w, u, &pdf_s);
    st->count++;
    double p = mc_warp_pdf(w, x);
    bool naive_pole = !strcmp(w->type->name, "hemisphere-naive") && u.x == 0 && !from_stream;
    if (!finite3(x) || (!naive_pole && (!isfinite(pdf_s) || !isfinite(p))) || !(pdf_s >= 0)) {
        st->nonfinite++;
        return;
    }
    if (naive_pole) { /* documented: +Inf exactly at the pole, from both sides */
        if (!(isinf(pdf_s) && isinf(p)))
            st->pdf_mismatch++;
    } else {
        double diff = fabs(p - pdf_s);
        if (!(diff <= 1e-6 * fmax(p, pdf_s) + 1e-15))
            st->pdf_mismatch++;
        if (pdf_s > 0)
            st->max_pdf_rel = fmax(st->max_pdf_rel, diff / pdf_s);
        if (pdf_s == 0 && !edge)
            st->zero_pdf++;
    }
    if (w->type->is_direction) {
        double e = fabs(mc_vec3_length(x) - 1.0);
        st->max_unit = fmax(st->max_unit, e);
        if (!(e <= 1e-9))
            st->not_unit++;
    }
    mc_vec2 chart;
    if (!mc_warp_chart(w, x, &chart))
        st->outside++;
    if (w->type->invert && !from_stream) {
        mc_vec2 v = w->type->invert(w, x);
        double d0 = fabs(v.x - u.x);
        double d1 = w->type->periodic_u1 && u.x == 0 ? 0.0 : u_distance(v.y, u.y, w->type->periodic_u1);
        double d = fmax(d0, d1);
        if (!isfinite(v.x) || !isfinite(v.y))
            d = INFINITY;
        st->max_invert = fmax(st->max_invert, d);
        if (!(d <= 1e-5))
            st->invert_bad++;
    }
}

/* |dx/ds x dx/dt| by central differences against the chart's Jacobian. */
static double jacobian_error(const mc_warp *w, mc_rng *rng)
{
    const double h = 1e-5;
    double worst = 0.0;
    for (int k = 0; k < N_JACOBIAN; k++) {
        mc_vec2 st = {0.1 + 0.8 * mc_rng_double(rng), 0.1 + 0.8 * mc_rng_double(rng)};
        double jac, dummy;
        mc_warp_chart_point(w, st, &jac);
        mc_vec3 sp = mc_warp_chart_point(w, (mc_vec2){st.x + h, st.y}, &dummy);
        mc_vec3 sm = mc_warp_chart_point(w, (mc_vec2){st.x - h, st.y}, &dummy);
        mc_vec3 tp = mc_warp_chart_point(w, (mc_vec2){st.x, st.y + h}, &dummy);
        mc_vec3 tm = mc_warp_chart_point(w, (mc_vec2){st.x, st.y - h}, &dummy);
        mc_vec3 ds = mc_vec3_scale(mc_vec3_sub(sp, sm), 0.5 / h);
        mc_vec3 dt = mc_vec3_scale(mc_vec3_sub(tp, tm), 0.5 / h);
        double fd = mc_vec3_length(mc_vec3_cross(ds, dt));
        worst = fmax(worst, fabs(fd - jac) / jac);
    }
    return worst;
}

static void test_warp(const char *spec)
{
    mc_warp w;
    mc_error err;
    if (!check(mc_warp_parse(spec, &w, &err) == MC_OK, "parse %s", spec)) {
        printf("     %s\n", err.msg);
        return;
    }
    const int ns = MC_WARP_CHART_NS, nt = MC_WARP_CHART_NT;
    double *prob = malloc((size_t)(ns * nt) * sizeof *prob);
    double integral = 0.0;
    if (mc_warp_cell_probabilities(&w, ns, nt, ORDER, prob, &err) == MC_OK)
        for (int k = 0; k < ns * nt; k++)
            integral += prob[k];
    free(prob);
    check(fabs(integral - 1.0) <= 1e-4, "%s: pdf integrates to %.10f over the %s chart", w.spec,
          integral, mc_warp_chart_name(&w));

    mc_rng rng;
    mc_rng_for_replicate(&rng, seed, w.spec, 0, MC_STREAM_SAMPLES);
    /* Finite differences need the chart map to move by much more than its
     * rounding (1e-16) over a step of 1e-5: not so for caps narrower than
     * 1e-12 in 1 - cos theta, whose Jacobian is the same code checked here
     * at every wider setting. */
    if (!(w.chart <= MC_CHART_CAP_THETA && w.chart_x_max < 1e-12) &&
        !(w.chart == MC_CHART_CAP_POWER && w.chart_m > 1e8)) {
        double e = jacobian_error(&w, &rng);
        check(e <= 1e-5, "%s: chart Jacobian matches finite differences (worst %.2g relative)",
              w.spec, e);
    }

    sample_stats st = {0};
    bool stream = w.type->sample == NULL;
    for (long k = 0, n_random = check_scaled(100000, 1000); k < n_random; k++) {
        mc_vec2 u = {mc_rng_double(&rng), mc_rng_double(&rng)};
        check_sample(&w, u, stream, &rng, false, &st);
    }
    const double edges[3] = {0.0, 0.5, one_minus_epsilon};
    if (!stream)
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                check_sample(&w, (mc_vec2){edges[a], edges[b]}, false, NULL, true, &st);
    check(st.nonfinite == 0 && st.zero_pdf == 0 && st.outside == 0,
          "%s: %lu samples%s finite, inside the domain, pdf > 0 (%lu non-finite, %lu outside, "
          "%lu zero pdf)",
          w.spec, st.count, stream ? "" : " (with the 9 edge u)", st.nonfinite, st.outside,
          st.zero_pdf);
    check(st.pdf_mismatch == 0, "%s: pdf(x) = pdf returned (worst %.2g relative, %lu mismatches)",
          w.spec, st.max_pdf_rel, st.pdf_mismatch);
    if (w.type->is_direction)
        check(st.not_unit == 0, "%s: unit directions (worst | |x| - 1 | = %.2g)", w.spec,
              st.max_unit);
    if (w.type->invert)
        check(st.invert_bad == 0, "%s: invert(sample(u)) = u (worst %.2g, %lu beyond 1e-5)",
              w.spec, st.max_invert, st.invert_bad);
}

static void test_onb(void)
{
    mc_vec3 normals[12] = {
        {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
        {1e-9, 0, -1}, {0, -1e-12, -1}, {1e-9, 1e-9, 1}, {0, 0.6, 0.8}, {1, -2, 0.5}, {-1, -1, -1},
    };
    mc_rng rng;
    mc_rng_seed(&rng, seed);
    double worst = 0.0, worst_round = 0.0;
    for (int k = 0; k < 10012; k++) {
        mc_vec3 n = k < 12 ? mc_vec3_normalize(normals[k])
                           : mc_sample_sphere((mc_vec2){mc_rng_double(&rng), mc_rng_double(&rng)});
        mc_vec3 t, b;
        mc_onb_from_normal(n, &t, &b);
        mc_vec3 c = mc_vec3_cross(t, b);
        double e = fmax(fmax(fabs(mc_vec3_length(t) - 1), fabs(mc_vec3_length(b) - 1)),
                        fmax(fabs(mc_vec3_dot(t, b)),
                             fmax(fabs(mc_vec3_dot(t, n)), fabs(mc_vec3_dot(b, n)))));
        e = fmax(e, mc_vec3_length(mc_vec3_sub(c, n)));
        if (!finite3(t) || !finite3(b))
            e = INFINITY;
        worst = fmax(worst, e);
        mc_vec3 l = {0.3, -0.4, sqrt(0.75)};
        worst_round = fmax(worst_round,
                           mc_vec3_length(mc_vec3_sub(mc_from_axis(mc_to_axis(l, n), n), l)));
    }
    check(worst <= 1e-12, "orthonormal basis: unit, orthogonal, t x b = n for 10012 normals incl. "
                          "+-z and near -z (worst %.2g)",
          worst);
    check(worst_round <= 1e-14, "mc_from_axis(mc_to_axis(l)) = l (worst %.2g)", worst_round);
}

static void test_area_to_solid_angle(void)
{
    struct {
        double pdf, d2, c, want;
    } cases[] = {
        {1.0, 4.0, 0.5, 8.0},           {0.25, 9.0, -0.75, 3.0},  {1.0, 0.0, 0.5, 0.0},
        {1.0, 4.0, 0.0, 0.0},           {1.0, 4.0, -0.0, 0.0},    {1.0, NAN, 0.5, 0.0},
        {1.0, INFINITY, 0.5, 0.0},      {1.0, 4.0, NAN, 0.0},     {NAN, 4.0, 0.5, 0.0},
        {INFINITY, 4.0, 0.5, 0.0},      {-1.0, 4.0, 0.5, 0.0},    {1.0, -4.0, 0.5, 0.0},
        {1.0, 1e300, 1e-300, 0.0},      {1e300, 1e300, 1.0, 0.0}, {1.0, 1e-320, 1.0, 1e-320},
        {0.0, 4.0, 0.5, 0.0},
    };
    int bad = 0;
    for (size_t i = 0; i < COUNT(cases); i++) {
        double p = mc_area_to_solid_angle_pdf(cases[i].pdf, cases[i].d2, cases[i].c);
        if (!(p == cases[i].want) || !isfinite(p)) {
            bad++;
            printf("     pdf %g, r^2 %g, cos %g: got %g, want %g\n", cases[i].pdf, cases[i].d2,
                   cases[i].c, p, cases[i].want);
        }
    }
    check(bad == 0, "area to solid angle: %zu cases (exact values; 0 for r = 0, grazing, NaN, Inf, "
                    "overflow)",
          COUNT(cases));

    /* A sphere too small to resolve: pdf 0 (rejected), a finite unit direction. */
    double pdf;
    mc_vec3 c = {0, 0, 1e6}, from = {0, 0, 0};
    mc_vec3 x = mc_sample_sphere_cone((mc_vec2){0.3, 0.7}, c, 1e-300, from, &pdf);
    check(pdf == 0 && finite3(x) && fabs(mc_vec3_length(x) - 1) < 1e-12 &&
              mc_sphere_cone_pdf(x, c, 1e-300, from) == 0,
          "sphere light subtending less than doubles resolve: pdf 0, direction finite");
}

/* The probability the alias table gives bin i: its own column's prob, plus
 * what other columns hand over to it, over n. */
static double alias_probability(const mc_alias_table *t, size_t i)
{
    double p = t->prob[i];
    for (size_t j = 0; j < t->n; j++)
        if (j != i && t->alias[j] == i)
            p += 1.0 - t->prob[j];
    return p / (double)t->n;
}

static void test_distributions(void)
{
    const double w[] = {0.0, 1.0, 2.0, 0.0, 5.0, 0.5, 3.0, 1e-300, 0.0, 7.0, 0.0, 0.0};
    const size_t n = COUNT(w);
    double total = 0.0;
    for (size_t i = 0; i < n; i++)
        total += w[i];
    mc_distribution1d d;
    mc_alias_table t;
    bool built = mc_distribution1d_init(&d, w, n) == 0 && mc_alias_table_init(&t, w, n) == 0;
    if (!check(built, "distributions built from %zu weights with zeros at both ends", n))
        return;

    /* u: random, the cdf breakpoints, their neighbours, and the extremes */
    mc_rng rng;
    mc_rng_seed(&rng, seed + 1);
    size_t n_u = 100000 + 3 * (n + 1) + 2;
    double *us = malloc(n_u * sizeof *us);
    size_t k = 0;
    for (; k < 100000; k++)
        us[k] = mc_rng_double(&rng);
    for (size_t i = 0; i <= n; i++) {
        us[k++] = fmin(d.cdf[i], one_minus_epsilon);
        us[k++] = fmin(nextafter(d.cdf[i], 0.0), one_minus_epsilon);
        us[k++] = fmin(nextafter(d.cdf[i], 1.0), one_minus_epsilon);
    }
    us[k++] = 0.0;
    us[k++] = one_minus_epsilon;
    unsigned long zero_cdf = 0, zero_alias = 0, bad_pmf = 0, bad_remap = 0, bad_cont = 0;
    unsigned long bad_alone = 0;
    for (size_t j = 0; j < n_u; j++) {
        double u = us[j], pmf, ur, pdf;
        size_t bin = mc_distribution1d_sample_discrete(&d, u, &pmf, &ur);
        zero_cdf += w[bin] == 0;
        bad_pmf += !(fabs(pmf - w[bin] / total) <= 1e-15 * w[bin] / total);
        bad_remap += !(ur >= 0 && ur < 1);
        size_t abin = mc_alias_table_sample(&t, u, &pmf, &ur);
        zero_alias += w[abin] == 0;
        bad_alone += mc_alias_table_sample(&t, u, NULL, NULL) != abin;
        bad_pmf += !(fabs(pmf - w[abin] / total) <= 1e-15 * w[abin] / total);
        bad_remap += !(ur >= 0 && ur < 1);
        size_t cbin;
        double x = mc_distribution1d_sample(&d, u, &pdf, &cbin);
        /* x in [cbin/n, (cbin+1)/n) exactly: the sign of an fma is exact */
        bool in_bin = fma(x, (double)n, -(double)cbin) >= 0 &&
                      fma(x, (double)n, -(double)(cbin + 1)) < 0;
        bad_cont += !(x >= 0 && x < 1) || !in_bin || w[cbin] == 0 ||
                    !(fabs(pdf - w[cbin] / (total / n)) <= 1e-12 * pdf);
    }
    free(us);
    check(zero_cdf == 0 && zero_alias == 0,
          "no weight-0 bin chosen in %zu u (random, cdf breakpoints and neighbours): "
          "distribution1d %lu, alias %lu",
          n_u, zero_cdf, zero_alias);
    check(bad_pmf == 0 && bad_remap == 0 && bad_cont == 0,
          "pmf = w / sum, u_remapped in [0,1), continuous x in its bin with pdf w / mean "
          "(%lu, %lu, %lu bad)",
          bad_pmf, bad_remap, bad_cont);
    check(bad_alone == 0, "the alias table asked for the bin alone chooses the same bin (%lu differ)",
          bad_alone);
    double worst = 0.0, sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        worst = fmax(worst, fabs(alias_probability(&t, i) - w[i] / total));
        sum += mc_distribution1d_pmf(&d, i);
    }
    check(worst <= 1e-12 && fabs(sum - 1) <= 1e-15,
          "alias columns add up to the pmf (worst %.2g); distribution1d pmfs sum to 1 (%.17g)",
          worst, sum);
    mc_distribution1d_free(&d);
    mc_alias_table_free(&t);

    /* a large table with many zeros */
    enum { BIG = 100003 };
    double *bw = malloc(BIG * sizeof *bw);
    double btotal = 0.0;
    for (size_t i = 0; i < BIG; i++) {
        double r = mc_rng_double(&rng);
        bw[i] = r < 0.3 ? 0.0 : pow(r, 8.0);
        btotal += bw[i];
    }
    if (mc_alias_table_init(&t, bw, BIG) == 0) {
        double bworst = 0.0;
        unsigned long bzero = 0;
        /* the column structure in O(n): accumulate the hand-overs */
        double *got = calloc(BIG, sizeof *got);
        for (size_t j = 0; j < BIG; j++) {
            got[j] += t.prob[j];
            if (t.alias[j] != j)
                got[t.alias[j]] += 1.0 - t.prob[j];
        }
        for (size_t i = 0; i < BIG; i++) {
            bworst = fmax(bworst, fabs(got[i] / BIG - bw[i] / btotal) / (bw[i] / btotal + 1e-300));
            bzero += bw[i] == 0 && got[i] != 0;
        }
        free(got);
        check(bworst <= 1e-9 && bzero == 0,
              "alias table of %d weights (30%% zero): columns give each pmf within %.2g "
              "relative, %lu zero bins reachable",
              BIG, bworst, bzero);
        mc_alias_table_free(&t);
    } else {
        check(false, "alias table of %d weights built", BIG);
    }
    free(bw);

    /* all zero: uniform */
    const double zeros[4] = {0, 0, 0, 0};
    bool ok = mc_distribution1d_init(&d, zeros, 4) == 0 && mc_alias_table_init(&t, zeros, 4) == 0;
    double pmf;
    ok = ok && mc_distribution1d_sample_discrete(&d, 0.6, &pmf, NULL) == 2 && pmf == 0.25 &&
         mc_alias_table_sample(&t, 0.6, &pmf, NULL) == 2 && pmf == 0.25;
    check(ok, "all-zero weights give the uniform distribution");
    mc_distribution1d_free(&d);
    mc_alias_table_free(&t);

    /* refused: n = 0, negative, NaN, Inf, overflowing sum */
    const double neg[2] = {1, -1}, nan2[2] = {1, NAN}, inf2[2] = {1, INFINITY},
                 big2[2] = {DBL_MAX, DBL_MAX};
    int refused = 0;
    refused += mc_distribution1d_init(&d, neg, 0) != 0;
    refused += mc_distribution1d_init(&d, neg, 2) != 0;
    refused += mc_distribution1d_init(&d, nan2, 2) != 0;
    refused += mc_distribution1d_init(&d, inf2, 2) != 0;
    refused += mc_distribution1d_init(&d, big2, 2) != 0;
    refused += mc_alias_table_init(&t, neg, 0) != 0;
    refused += mc_alias_table_init(&t, neg, 2) != 0;
    refused += mc_alias_table_init(&t, nan2, 2) != 0;
    refused += mc_alias_table_init(&t, inf2, 2) != 0;
    refused += mc_alias_table_init(&t, big2, 2) != 0;
    mc_distribution1d_free(&d); /* emptied by the failed init: free is a no-op */
    mc_alias_table_free(&t);
    mc_distribution1d_free(NULL);
    mc_alias_table_free(NULL);
    check(refused == 10, "invalid weights refused (%d of 10)", refused);
}

/* A stream that replays fixed numbers, for the rejection sampler's edges. */
typedef struct replay {
    const double *v;
    size_t i;
} replay;

static double replay_next(void *state)
{
    replay *r = state;
    return r->v[r->i++];
}

static void test_rejection(void)
{
    /* (0,0) -> (-1,-1), outside; (0.5, 1 - 2^-53) -> (0, ~1), inside */
    const double v[] = {0.0, 0.0, 0.5, one_minus_epsilon};
    replay r = {v, 0};
    unsigned tries;
    mc_vec2 p = mc_sample_disk_rejection(replay_next, &r, &tries);
    check(tries == 2 && p.x == 0 && p.y == 1.0 - 0x1.0p-52 && mc_disk_pdf(p) == 1.0 / pi,
          "rejection: edge pairs (0,0) rejected, (0.5, 1 - 2^-53) kept after %u tries", tries);

    mc_rng rng;
    mc_rng_seed(&rng, seed + 2);
    const int n = (int)check_scaled(10000000, 100000);
    double sum = 0.0;
    int outside = 0;
    mc_warp w;
    mc_error err;
    if (!check(mc_warp_parse("disk-rejection", &w, &err) == MC_OK, "parse disk-rejection"))
        return;
    for (int k = 0; k < n; k++) {
        double pdf;
        mc_vec3 x = mc_warp_sample(&w, &rng, &pdf, &tries);
        sum += tries;
        outside += !(x.x * x.x + x.y * x.y <= 1.0);
    }
    /* tries ~ geometric(p = pi/4): mean 1/p, variance (1 - p)/p^2 */
    double pp = pi / 4.0, mean = sum / n;
    double z = (mean - 1.0 / pp) / sqrt((1.0 - pp) / (pp * pp) / n);
    double zcrit = mc_normal_quantile(1.0 - 0.01 / 2.0);
    check(fabs(z) <= zcrit && outside == 0,
          "rejection: %.6f pairs a sample against 4/pi = %.6f (z = %.2f, |z| <= %.2f at alpha "
          "0.01); %d outside",
          mean, 1.0 / pp, z, zcrit, outside);
}

int main(void)
{
    for (size_t i = 0; i < COUNT(specs); i++)
        test_warp(specs[i]);
    test_onb();
    test_area_to_solid_angle();
    test_distributions();
    test_rejection();
    return check_summary();
}
