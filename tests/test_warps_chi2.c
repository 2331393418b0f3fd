/* test_warps_chi2.c: chi-square goodness of fit of every warp, modelled on
 * Mitsuba 3's ChiSquareTest (mitsuba/python/chi2.py).
 *
 * Theory. Draw N = 1e6 samples (1e6 / MCVAR_TEST_SCALE, tests/check.h), bin them on the warp's chart (core/warp_table.h:
 * a map of its domain onto [0,1]^2 chosen so that narrow lobes and cones fill
 * it) into 51 x 101 cells, and integrate the pdf over each cell (4 x 4
 * Gauss-Legendre points per cell in chart coordinates, where the density is
 * smooth) for the probabilities p_i. If the samples have density pdf, Pearson's
 * X^2 = sum (O_i - N p_i)^2 / (N p_i) is asymptotically chi-square with
 * (cells used - 1) degrees of freedom; cells with N p_i < 5 are pooled. A sample
 * outside the domain, or in a cell of expected count 0, fails outright.
 *
 * Level. alpha = 0.01 for the whole suite: each of the m cases that should pass
 * is rejected when p < 1 - (1 - alpha)^(1/m) (Sidak). Fixed seeds, so a pass or
 * a fail is repeatable.
 *
 * Power. The same harness, at the same per-case level, must reject wrong
 * pairings: cosine samples with the uniform pdf; the naive hemisphere with the
 * uniform pdf (the sin(theta) Jacobian forgotten); Phong samples of n with the
 * pdf of n + 1 and the reverse (n = 1 and 10: at n = 1e3 and beyond cos^n and
 * cos^(n+1) differ by less than 1e6 samples can see); and a cone sampled
 * wider than its pdf (samples outside the domain).
 *
 * The discrete distributions are tested the same way on 2-D cells (bin, the
 * remapped u in tenths): the chosen bin and the left-over randomness must be
 * jointly distributed as pmf(bin) x uniform. */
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

enum { QUADRATURE_ORDER = 4 };
static long n_samples; /* 1e6, divided by the test scale */
static const double alpha = 0.01;
static const double min_expected = 5.0;
static const uint64_t seed = 20240603;

typedef struct chi2_case {
    const char *sampler;
    const char *pdf; /* NULL: the sampler's own */
    const char *why; /* for the cases that must fail */
} chi2_case;

static const chi2_case good_cases[] = {
    {"hemisphere-naive", NULL, NULL},
    {"hemisphere-naive:axis=[0,0,-1]", NULL, NULL},
    {"hemisphere-naive:axis=[0,0.6,0.8]", NULL, NULL},
    {"hemisphere-uniform", NULL, NULL},
    {"hemisphere-uniform:axis=[0,0,-1]", NULL, NULL},
    {"hemisphere-uniform:axis=[1,-2,0.5]", NULL, NULL},
    {"hemisphere-cosine", NULL, NULL},
    {"hemisphere-cosine:axis=[0,0,-1]", NULL, NULL},
    {"hemisphere-cosine:axis=[0,0.6,0.8]", NULL, NULL},
    {"cone:cos_max=0", NULL, NULL},
    {"cone:cos_max=0.5", NULL, NULL},
    {"cone:cos_max=0.99", NULL, NULL},
    {"cone:cos_max=0.9999999", NULL, NULL},
    {"cone:cos_max=0,axis=[0,0,-1]", NULL, NULL},
    {"cone:cos_max=0.5,axis=[0,0,-1]", NULL, NULL},
    {"cone:cos_max=0.99,axis=[0,0,-1]", NULL, NULL},
    {"cone:cos_max=0.9999999,axis=[0,0,-1]", NULL, NULL},
    {"cone:cos_max=0,axis=[0,0.6,0.8]", NULL, NULL},
    {"cone:cos_max=0.5,axis=[1,-2,0.5]", NULL, NULL},
    {"cone:cos_max=0.99,axis=[0,0.6,0.8]", NULL, NULL},
    {"cone:cos_max=0.9999999,axis=[1,-2,0.5]", NULL, NULL},
    {"cone:cos_max=-0.5,axis=[1,1,1]", NULL, NULL},
    {"phong-lobe:n=0", NULL, NULL},
    {"phong-lobe:n=1", NULL, NULL},
    {"phong-lobe:n=10", NULL, NULL},
    {"phong-lobe:n=1e3", NULL, NULL},
    {"phong-lobe:n=1e6", NULL, NULL},
    {"phong-lobe:n=0,axis=[0,0,-1]", NULL, NULL},
    {"phong-lobe:n=1,axis=[0,0,-1]", NULL, NULL},
    {"phong-lobe:n=10,axis=[0,0,-1]", NULL, NULL},
    {"phong-lobe:n=1e3,axis=[0,0,-1]", NULL, NULL},
    {"phong-lobe:n=1e6,axis=[0,0,-1]", NULL, NULL},
    {"phong-lobe:n=0,axis=[0,0.6,0.8]", NULL, NULL},
    {"phong-lobe:n=1,axis=[1,-2,0.5]", NULL, NULL},
    {"phong-lobe:n=10,axis=[0,0.6,0.8]", NULL, NULL},
    {"phong-lobe:n=1e3,axis=[1,-2,0.5]", NULL, NULL},
    {"phong-lobe:n=1e6,axis=[0,0.6,0.8]", NULL, NULL},
    {"disk-polar", NULL, NULL},
    {"disk-concentric", NULL, NULL},
    {"disk-rejection", NULL, NULL},
    {"triangle", NULL, NULL},
    {"triangle:a=[0,0,1],b=[2,0.5,0],c=[-1,3,1]", NULL, NULL},
    {"quad", NULL, NULL},
    {"quad:p0=[1,2,3],e1=[1,1,0],e2=[0,-1,2]", NULL, NULL},
    {"sphere", NULL, NULL},
    {"sphere-cone:center=[0,0,0],radius=1,from=[0,0,1.001]", NULL, NULL},
    {"sphere-cone:center=[0,0,0],radius=1,from=[0,0,2]", NULL, NULL},
    {"sphere-cone:center=[0,0,0],radius=1,from=[0,0,1e4]", NULL, NULL},
    {"sphere-cone:center=[1,2,3],radius=0.5,from=[1.3,2.4,2.5001]", NULL, NULL},
    {"sphere-cone:center=[1,2,3],radius=0.5,from=[0.2,3.4,2]", NULL, NULL},
    {"sphere-cone:center=[1,2,3],radius=2,from=[-3000,6000,-9000]", NULL, NULL},
    {"sphere-cone:center=[0,0,0],radius=1,from=[0,-2,0]", NULL, NULL},
    {"sphere-cone:center=[0,0,0],radius=1,from=[0.3,0.2,-0.5]", NULL, NULL},
};

static const chi2_case bad_cases[] = {
    {"hemisphere-cosine", "hemisphere-uniform", "cosine samples paired with the uniform pdf"},
    {"hemisphere-naive", "hemisphere-uniform",
     "naive (theta, phi) samples with the uniform pdf: the sin theta Jacobian forgotten"},
    {"phong-lobe:n=1", "phong-lobe:n=2", "Phong samples of n = 1 with the pdf of n + 1"},
    {"phong-lobe:n=2", "phong-lobe:n=1", "Phong samples of n + 1 = 2 with the pdf of n = 1"},
    {"phong-lobe:n=10,axis=[0,0.6,0.8]", "phong-lobe:n=11,axis=[0,0.6,0.8]",
     "Phong samples of n = 10 with the pdf of n + 1"},
    {"phong-lobe:n=11,axis=[0,0.6,0.8]", "phong-lobe:n=10,axis=[0,0.6,0.8]",
     "Phong samples of n + 1 = 11 with the pdf of n = 10"},
    {"cone:cos_max=0.99", "cone:cos_max=0.999", "a cone sampled wider than its pdf"},
};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* The test of one (sampler, pdf) pairing: returns the p-value (0 when a
 * sample falls outside the pdf warp's domain) and fills r. */
static double run_warp(const chi2_case *c, mc_chi2_result *r, uint64_t *outside)
{
    mc_warp ws, wp;
    mc_error err;
    if (mc_warp_parse(c->sampler, &ws, &err) || mc_warp_parse(c->pdf ? c->pdf : c->sampler, &wp, &err)) {
        check(false, "parse %s: %s", c->sampler, err.msg);
        return 0.0;
    }
    const int ns = MC_WARP_CHART_NS, nt = MC_WARP_CHART_NT, cells = ns * nt;
    double *observed = calloc((size_t)cells, sizeof *observed);
    double *expected = malloc((size_t)cells * sizeof *expected);
    mc_rng rng;
    mc_rng_for_replicate(&rng, seed, ws.spec, 0, MC_STREAM_SAMPLES);
    *outside = 0;
    for (long k = 0; k < n_samples; k++) {
        double pdf;
        mc_vec3 x = mc_warp_sample(&ws, &rng, &pdf, NULL);
        long cell = mc_warp_cell(&wp, x, ns, nt);
        if (cell < 0)
            (*outside)++;
        else
            observed[cell] += 1.0;
    }
    if (mc_warp_cell_probabilities(&wp, ns, nt, QUADRATURE_ORDER, expected, &err)) {
        check(false, "cell probabilities of %s: %s", wp.spec, err.msg);
        free(observed);
        free(expected);
        return 0.0;
    }
    for (int k = 0; k < cells; k++)
        expected[k] *= (double)n_samples;
    mc_chi2_pooled(observed, expected, (size_t)cells, min_expected, r);
    free(observed);
    free(expected);
    return *outside > 0 ? 0.0 : r->p_value;
}

/* Discrete distributions: cells (bin, floor(10 u_remapped)), expected
 * N pmf(bin) / 10; for the continuous sample, cells of [0,1) at 13 per bin. */
enum { SUB = 10, CONT_SUB = 13 };
static const double weights[] = {0.0, 1.0, 2.0, 0.0, 5.0, 0.5, 3.0, 1e-3, 0.0, 7.0, 0.0};
enum { N_WEIGHTS = sizeof weights / sizeof weights[0] };

typedef enum { DISCRETE_ALIAS, DISCRETE_CDF, CONTINUOUS_CDF } discrete_kind;

static double run_discrete(discrete_kind kind, mc_chi2_result *r)
{
    mc_alias_table table;
    mc_distribution1d dist;
    if (mc_alias_table_init(&table, weights, N_WEIGHTS) ||
        mc_distribution1d_init(&dist, weights, N_WEIGHTS)) {
        check(false, "building the distributions");
        return 0.0;
    }
    int sub = kind == CONTINUOUS_CDF ? CONT_SUB : SUB;
    int cells = N_WEIGHTS * sub;
    double *observed = calloc((size_t)cells, sizeof *observed);
    double *expected = malloc((size_t)cells * sizeof *expected);
    double total = 0.0;
    for (int i = 0; i < N_WEIGHTS; i++)
        total += weights[i];
    for (int c = 0; c < cells; c++)
        expected[c] = (double)n_samples * weights[c / sub] / total / sub;
    mc_rng rng;
    mc_rng_for_replicate(&rng, seed, "discrete", (uint64_t)kind, MC_STREAM_SAMPLES);
    for (long k = 0; k < n_samples; k++) {
        double u = mc_rng_double(&rng), pmf, ur;
        long cell;
        if (kind == CONTINUOUS_CDF) {
            double pdf;
            double x = mc_distribution1d_sample(&dist, u, &pdf, NULL);
            cell = (long)(x * cells);
        } else {
            size_t bin = kind == DISCRETE_ALIAS ? mc_alias_table_sample(&table, u, &pmf, &ur)
                                                : mc_distribution1d_sample_discrete(&dist, u, &pmf, &ur);
            cell = (long)bin * sub + (long)(ur * sub);
        }
        observed[cell < cells ? cell : cells - 1] += 1.0;
    }
    mc_chi2_pooled(observed, expected, (size_t)cells, min_expected, r);
    free(observed);
    free(expected);
    mc_alias_table_free(&table);
    mc_distribution1d_free(&dist);
    return r->p_value;
}

int main(void)
{
    const char *discrete_names[] = {"alias table: (bin, u_remapped)",
                                    "distribution1d discrete: (bin, u_remapped)",
                                    "distribution1d continuous: x"};
    n_samples = check_scaled(1000000, 1000);
    double m = (double)COUNT(good_cases) + 3.0;
    double level = mc_sidak(alpha, m);
    printf("chi-square goodness of fit, %ld samples a case, %d x %d cells, pooled below %g;\n"
           "family-wise alpha %g over %.0f cases (Sidak): reject when p < %.3g\n",
           n_samples, MC_WARP_CHART_NS, MC_WARP_CHART_NT, min_expected, alpha, m, level);

    for (size_t i = 0; i < COUNT(good_cases); i++) {
        mc_chi2_result r;
        uint64_t outside;
        double p = run_warp(&good_cases[i], &r, &outside);
        check(p >= level,
              "%-58s X2 = %8.1f on %4.0f dof, p = %.4f (%zu pooled, %.0f in zero cells, %llu "
              "outside)",
              good_cases[i].sampler, r.statistic, r.dof, p, r.pooled_cells, r.zero_expected_hits,
              (unsigned long long)outside);
    }
    for (int k = 0; k < 3; k++) {
        mc_chi2_result r;
        double p = run_discrete((discrete_kind)k, &r);
        check(p >= level, "%-58s X2 = %8.1f on %4.0f dof, p = %.4f (%zu pooled, %.0f in zero cells)",
              discrete_names[k], r.statistic, r.dof, p, r.pooled_cells, r.zero_expected_hits);
    }

    printf("power: each wrong pairing must be rejected at the same level\n");
    for (size_t i = 0; i < COUNT(bad_cases); i++) {
        mc_chi2_result r;
        uint64_t outside;
        double p = run_warp(&bad_cases[i], &r, &outside);
        check(p < level, "rejects %s (samples %s, pdf %s): X2 = %.1f on %.0f dof, p = %.3g, %llu outside",
              bad_cases[i].why, bad_cases[i].sampler, bad_cases[i].pdf, r.statistic, r.dof, p,
              (unsigned long long)outside);
    }
    return check_summary();
}
