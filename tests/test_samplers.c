/* test_samplers.c: the samplers of estimators/samplers/ against their theory.
 *
 *  - independent is the replicate's generator read in order: byte-identical to
 *    mc_rng_fill in batches, so default cells do not change.
 *  - Any order of fills gives the same points (batches of 256, backwards).
 *  - Nets: sobol (owen, lms-shift, none) and pmj02 at n = 2^k, k = 0..16, on
 *    the pixel layout 2,2,1,3,2: the first two dimensions of every group of
 *    two or more hold exactly one point in every elementary interval of area
 *    2^-k (the (0,k,2)-net property of the Sobol' pair, kept by nested and
 *    linear scrambles; Owen 1995, "Randomly permuted (t,m,s)-nets and
 *    (t,s)-sequences"); three seeds. With padding=global every prefix of 2^k
 *    points of one randomization for n = 2^16 is a net (the progressive
 *    property of (0,2) sequences).
 *  - lhs: one point in each of the n strata of every dimension, for n a
 *    power of two and not.
 *  - Uniformity: each coordinate of a fixed point, across R = 4096
 *    randomizations, is uniform on [0,1): Pearson's chi-square on 32 bins,
 *    31 degrees of freedom. Power: it rejects the unscrambled point 0 and a
 *    coordinate squeezed into [0, 0.9).
 *  - Replicates uncorrelated: the correlation r of consecutive replicates'
 *    estimates over M = 2048 replicates; under independence sqrt(M) r is
 *    approximately standard normal (two-sided test).
 *  - Unbiased: every (sampler, integrand, n) mean of M estimates against the
 *    exact integral, Student t with M - 1 degrees of freedom.
 *  - Rates: the variance of the estimate over M = 256 randomizations at
 *    n = 2^4 .. 2^14, slope of log variance against log n by least squares
 *    (its standard error is about 0.02 here), on a smooth 2-D Genz gaussian
 *    exp(-a^2 |u - c|^2), a = 2, c = (0.3, 0.6) (off centre, so that its
 *    periodic extension is not continuous and a lattice sees a non-periodic
 *    function), and on the
 *    indicator of the disk of radius 0.4 about (1/2, 1/2), integral 0.16 pi.
 *    Theory (the files' headers): sobol and pmj02 -3 (Owen 1997, "Scrambled
 *    net variance for integrals of smooth functions", the log factor allowed
 *    for by a tolerance of 0.3) and -3/2 across the disk's edge (tolerance
 *    0.25); independent and lhs -1 (tolerance 0.15; Stein 1987); halton and
 *    lattice at most -2 + 0.3 on the smooth one (the squared Koksma-Hlawka
 *    rate); their slopes on the disk are printed, no theory stated.
 *    The slopes are tolerances on a measured quantity, not tests at a level.
 *
 * Level. The statistical tests (uniformity, correlation, bias) share a
 * family-wise alpha = 0.01 by a Sidak correction over their count. Fixed
 * seeds, so a pass or a fail is repeatable. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "core/stats.h"
#include "estimators/samplers/sampler.h"
#include "tests/check.h"

static const double alpha = 0.01;
static const uint64_t seed = 20261218;
enum { BATCH = 256, UNIFORM_R = 4096, UNIFORM_BINS = 32, CORR_M = 2048, RATE_M = 256 };
enum { RATE_K_MIN = 4, RATE_K_MAX = 14 };

/* The randomized samplers (scramble=none is deterministic). */
static const char *const randomized[] = {
    "independent", "lhs", "halton", "sobol", "sobol:scramble=lms-shift", "pmj02", "lattice",
    NULL,
};

/* Statistical tests: counted in a first pass, run in the second. */
static int n_stat_tests;
static double level;
static bool counting;

__attribute__((format(printf, 2, 3))) static bool stat_check(double p, const char *fmt, ...)
{
    if (counting) {
        n_stat_tests++;
        return true;
    }
    char what[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return check(p >= level, "%s: p = %.3g (level %.3g)", what, p, level);
}

static mc_sampler *make(const char *spec, const mc_sampler_layout *layout,
                        mc_sampler_config **cfg)
{
    mc_error err;
    mc_sampler *s = NULL;
    if (mc_sampler_config_from_text(spec, cfg, &err) ||
        mc_sampler_create(*cfg, layout, &s, &err)) {
        fprintf(stderr, "%s: %s\n", spec, err.msg);
        exit(1);
    }
    return s;
}

static void test_independent_stream(void)
{
    mc_sampler_layout layout;
    mc_sampler_layout_pairs(3, &layout);
    mc_sampler_config *cfg;
    mc_sampler *s = make("independent", &layout, &cfg);
    enum { N = 1000 };
    static double a[N * 3], b[N * 3];
    mc_rng r1, r2;
    mc_rng_seed(&r1, 7);
    r2 = r1;
    mc_sampler_randomize(s, &r1, N);
    for (size_t start = 0; start < N; start += BATCH) {
        size_t count = N - start < BATCH ? N - start : BATCH;
        mc_sampler_fill(s, start, count, a + start * 3);
        mc_rng_fill(&r2, b + start * 3, count * 3);
    }
    check(!memcmp(a, b, sizeof a) && !memcmp(&r1, &r2, sizeof r1),
          "independent: the generator's doubles in order, batches of 256, same end state");
    mc_sampler_free(s);
    mc_sampler_config_free(cfg);
}

static void test_fill_order(void)
{
    static const int pixel[] = {2, 2, 1, 3, 2};
    mc_sampler_layout layout;
    mc_sampler_layout_groups(pixel, 5, &layout, NULL);
    enum { N = 1000, D = 10 };
    static double whole[N * D], pieces[N * D];
    for (const char *const *name = randomized + 1; *name; name++) {
        mc_sampler_config *cfg;
        mc_sampler *s = make(*name, &layout, &cfg);
        mc_rng rng;
        mc_rng_seed(&rng, 3);
        mc_sampler_randomize(s, &rng, N);
        mc_sampler_fill(s, 0, N, whole);
        for (long start = (N - 1) / 100 * 100; start >= 0; start -= 100) {
            size_t count = N - start < 100 ? (size_t)(N - start) : 100;
            mc_sampler_fill(s, (uint64_t)start, count, pieces + (size_t)start * D);
        }
        check(!memcmp(whole, pieces, sizeof whole),
              "%s: points are the same filled at once or in pieces backwards", *name);
        mc_sampler_free(s);
        mc_sampler_config_free(cfg);
    }
}

static void test_nets(void)
{
    static const char *const nets[] = {"sobol", "sobol:scramble=lms-shift",
                                       "sobol:scramble=none", "pmj02", NULL};
    static const int pixel[] = {2, 2, 1, 3, 2};
    mc_sampler_layout layout;
    mc_sampler_layout_groups(pixel, 5, &layout, NULL);
    const int d = layout.d;
    double *u = malloc(((size_t)1 << 16) * (size_t)d * sizeof *u);
    for (const char *const *name = nets; *name; name++) {
        mc_sampler_config *cfg;
        mc_sampler *s = make(*name, &layout, &cfg);
        int bad_k = -1, bad_group = -1;
        uint64_t bad_seed = 0;
        for (uint64_t sd = 1; sd <= 3; sd++)
            for (int k = 0; k <= 16; k++) {
                uint64_t n = UINT64_C(1) << k;
                mc_rng rng;
                mc_rng_for_replicate(&rng, seed, cfg->canonical, sd, MC_STREAM_SAMPLES);
                mc_sampler_randomize(s, &rng, n);
                mc_sampler_fill(s, 0, (size_t)n, u);
                for (int g = 0, offset = 0; g < layout.n_groups; offset += layout.groups[g++])
                    if (layout.groups[g] >= 2 && bad_k < 0 &&
                        !mc_sampler_is_02_net(u + offset, n, (size_t)d, NULL)) {
                        bad_k = k;
                        bad_group = g;
                        bad_seed = sd;
                    }
            }
        check(bad_k < 0,
              "%s: every group of 2+ dims of 2,2,1,3,2 is a (0,k,2)-net, k = 0..16, 3 seeds "
              "(first failure: k %d, group %d, seed %llu)",
              *name, bad_k, bad_group, (unsigned long long)bad_seed);
        mc_sampler_free(s);
        mc_sampler_config_free(cfg);
    }
    /* Progressive: prefixes of one randomization (no index permutation). */
    mc_sampler_layout two;
    mc_sampler_layout_pairs(2, &two);
    static const char *const progressive[] = {"sobol:padding=global", "pmj02:padding=global",
                                              NULL};
    for (const char *const *name = progressive; *name; name++) {
        mc_sampler_config *cfg;
        mc_sampler *s = make(*name, &two, &cfg);
        mc_rng rng;
        mc_rng_seed(&rng, 11);
        mc_sampler_randomize(s, &rng, UINT64_C(1) << 16);
        mc_sampler_fill(s, 0, (size_t)1 << 16, u);
        int bad_k = -1;
        for (int k = 0; k <= 16 && bad_k < 0; k++)
            if (!mc_sampler_is_02_net(u, UINT64_C(1) << k, 2, NULL))
                bad_k = k;
        check(bad_k < 0, "%s: every prefix of 2^k points, k = 0..16, is a (0,k,2)-net (first "
                         "failure %d)",
              *name, bad_k);
        mc_sampler_free(s);
        mc_sampler_config_free(cfg);
    }
    /* The check itself: independent points are no net. */
    mc_rng rng;
    mc_rng_seed(&rng, 5);
    mc_rng_fill(&rng, u, 2 * 1024);
    check(!mc_sampler_is_02_net(u, 1024, 2, NULL), "1024 independent points are not a net");
    free(u);
}

static void test_lhs(void)
{
    static const uint64_t ns[] = {1, 7, 100, 1000, 1024};
    enum { D = 5 };
    mc_sampler_layout layout;
    mc_sampler_layout_pairs(D, &layout);
    for (int padding = 0; padding < 2; padding++) {
        mc_sampler_config *cfg;
        mc_sampler *s = make(padding ? "lhs:padding=global" : "lhs", &layout, &cfg);
        bool ok = true;
        for (size_t t = 0; t < sizeof ns / sizeof ns[0]; t++)
            for (uint64_t sd = 0; sd < 3; sd++) {
                uint64_t n = ns[t];
                double *u = malloc((size_t)n * D * sizeof *u);
                unsigned char *hit = calloc((size_t)n, 1);
                mc_rng rng;
                mc_rng_seed(&rng, sd);
                mc_sampler_randomize(s, &rng, n);
                mc_sampler_fill(s, 0, (size_t)n, u);
                for (int j = 0; j < D; j++) {
                    memset(hit, 0, (size_t)n);
                    for (uint64_t i = 0; i < n; i++) {
                        uint64_t stratum = (uint64_t)(u[i * D + (uint64_t)j] * (double)n);
                        ok &= stratum < n && !hit[stratum];
                        if (stratum < n)
                            hit[stratum] = 1;
                    }
                }
                free(u);
                free(hit);
            }
        check(ok, "%s: one point in each of the n strata of every dimension (n = 1, 7, 100, "
                  "1000, 1024; 3 seeds)",
              cfg->canonical);
        mc_sampler_free(s);
        mc_sampler_config_free(cfg);
    }
}

static void test_uniformity(void)
{
    enum { N = 64, D = 4 };
    static const uint64_t points[] = {0, 1, 37, 63};
    mc_sampler_layout layout;
    mc_sampler_layout_pairs(D, &layout);
    static double u[N * D];
    for (const char *const *name = randomized; *name; name++)
        for (int padding = 0; padding < 2; padding++) {
            char spec[128];
            snprintf(spec, sizeof spec, "%s%spadding=%s", *name, strchr(*name, ':') ? "," : ":",
                     padding ? "global" : "groups");
            mc_sampler_layout lay = layout;
            if (padding && !strcmp(*name, "pmj02"))
                mc_sampler_layout_pairs(2, &lay); /* a 2-D sequence */
            if (counting) {
                n_stat_tests += (int)(sizeof points / sizeof points[0]) * lay.d;
                continue;
            }
            mc_sampler_config *cfg;
            mc_sampler *s = make(spec, &lay, &cfg);
            static double counts[4][D][UNIFORM_BINS];
            memset(counts, 0, sizeof counts);
            for (uint64_t r = 0; r < UNIFORM_R; r++) {
                mc_rng rng;
                mc_rng_for_replicate(&rng, seed, cfg->canonical, r, MC_STREAM_SAMPLES);
                mc_sampler_randomize(s, &rng, N);
                mc_sampler_fill(s, 0, N, u);
                for (int p = 0; p < 4; p++)
                    for (int j = 0; j < lay.d; j++)
                        counts[p][j][(int)(u[points[p] * (uint64_t)lay.d + (uint64_t)j] *
                                           UNIFORM_BINS)] += 1.0;
            }
            for (int p = 0; p < 4; p++)
                for (int j = 0; j < lay.d; j++) {
                    double e = (double)UNIFORM_R / UNIFORM_BINS, x2 = 0;
                    for (int b = 0; b < UNIFORM_BINS; b++)
                        x2 += (counts[p][j][b] - e) * (counts[p][j][b] - e) / e;
                    char what[64];
                    snprintf(what, sizeof what, "point %d coordinate %d", (int)points[p], j);
                    stat_check(mc_chi2_upper(x2, UNIFORM_BINS - 1),
                               "%s: %s uniform across 4096 randomizations (chi-square)",
                               cfg->canonical, what);
                }
            mc_sampler_free(s);
            mc_sampler_config_free(cfg);
        }
}

/* Power: the same chi-square rejects the unscrambled Sobol' point 0 (always 0
 * under padding=global; groups would permute the index)
 * and a coordinate squeezed into [0, 0.9). */
static void test_uniformity_power(void)
{
    mc_sampler_layout layout;
    mc_sampler_layout_pairs(2, &layout);
    mc_sampler_config *cfg;
    mc_sampler *s = make("sobol:scramble=none,padding=global", &layout, &cfg);
    double counts[2][UNIFORM_BINS] = {{0}}, u[2];
    for (uint64_t r = 0; r < UNIFORM_R; r++) {
        mc_rng rng;
        mc_rng_for_replicate(&rng, seed, "power", r, MC_STREAM_SAMPLES);
        mc_sampler_randomize(s, &rng, 64);
        mc_sampler_fill(s, 0, 1, u);
        counts[0][(int)(u[0] * UNIFORM_BINS)] += 1.0;
        counts[1][(int)(0.9 * mc_rng_double(&rng) * UNIFORM_BINS)] += 1.0;
    }
    for (int t = 0; t < 2; t++) {
        double e = (double)UNIFORM_R / UNIFORM_BINS, x2 = 0;
        for (int b = 0; b < UNIFORM_BINS; b++)
            x2 += (counts[t][b] - e) * (counts[t][b] - e) / e;
        double p = mc_chi2_upper(x2, UNIFORM_BINS - 1);
        check(p < level, "the uniformity test rejects %s: p = %.3g", t ? "U[0, 0.9)" :
              "sobol:scramble=none point 0", p);
    }
    mc_sampler_free(s);
    mc_sampler_config_free(cfg);
}

/* The test integrands on [0,1)^2. */
static double genz_gaussian(const double *u)
{
    double x = u[0] - 0.3, y = u[1] - 0.6;
    return exp(-4.0 * (x * x + y * y));
}

static double disk(const double *u)
{
    double x = u[0] - 0.5, y = u[1] - 0.5;
    return x * x + y * y < 0.16 ? 1.0 : 0.0;
}

typedef struct integrand {
    const char *name;
    double (*f)(const double *u);
    double exact;
} integrand;

static integrand integrands[2];

/* One estimate from the n points of a fresh randomization. */
static double estimate(mc_sampler *s, mc_rng *rng, uint64_t n, double (*f)(const double *))
{
    double u[BATCH * 2], sum = 0;
    mc_sampler_randomize(s, rng, n);
    for (uint64_t start = 0; start < n; start += BATCH) {
        size_t count = n - start < BATCH ? (size_t)(n - start) : BATCH;
        mc_sampler_fill(s, start, count, u);
        for (size_t i = 0; i < count; i++)
            sum += f(u + 2 * i);
    }
    return sum / (double)n;
}

static void test_correlation(void)
{
    mc_sampler_layout layout;
    mc_sampler_layout_pairs(2, &layout);
    for (const char *const *name = randomized; *name; name++) {
        if (counting) {
            n_stat_tests++;
            continue;
        }
        mc_sampler_config *cfg;
        mc_sampler *s = make(*name, &layout, &cfg);
        static double y[CORR_M];
        mc_accum a = {0};
        for (uint64_t r = 0; r < CORR_M; r++) {
            mc_rng rng;
            mc_rng_for_replicate(&rng, seed, cfg->canonical, r, MC_STREAM_SAMPLES);
            y[r] = estimate(s, &rng, 64, genz_gaussian);
            mc_accum_add(&a, y[r]);
        }
        double c = 0;
        for (int r = 0; r + 1 < CORR_M; r++)
            c += (y[r] - a.mean) * (y[r + 1] - a.mean);
        double corr = c / a.m2, z = corr * sqrt((double)CORR_M);
        char what[64];
        snprintf(what, sizeof what, "r = %.4f", corr);
        stat_check(erfc(fabs(z) / sqrt(2.0)),
                   "%s: consecutive replicates uncorrelated (%s, n = 64, M = 2048)",
                   cfg->canonical, what);
        mc_sampler_free(s);
        mc_sampler_config_free(cfg);
    }
}

typedef struct expected_slope {
    const char *sampler;
    double smooth, smooth_tol, disk, disk_tol; /* tol 0: not checked; smooth_tol < 0: at most */
} expected_slope;

static const expected_slope slopes[] = {
    {"independent", -1.0, 0.15, -1.0, 0.15},
    {"lhs", -1.0, 0.15, -1.0, 0.15},
    {"halton", -2.0, -0.3, 0, 0},
    {"sobol", -3.0, 0.3, -1.5, 0.25},
    {"pmj02", -3.0, 0.3, -1.5, 0.25},
    {"lattice", -2.0, 0.3, 0, 0},
    {NULL, 0, 0, 0, 0},
};

static void test_rates(void)
{
    mc_sampler_layout layout;
    mc_sampler_layout_pairs(2, &layout);
    for (const expected_slope *e = slopes; e->sampler; e++)
        for (int g = 0; g < 2; g++) {
            const integrand *ig = &integrands[g];
            if (counting) {
                n_stat_tests += RATE_K_MAX - RATE_K_MIN + 1;
                continue;
            }
            mc_sampler_config *cfg;
            mc_sampler *s = make(e->sampler, &layout, &cfg);
            double sx = 0, sy = 0, sxx = 0, sxy = 0;
            int points = 0;
            mc_strbuf table = {0};
            for (int k = RATE_K_MIN; k <= RATE_K_MAX; k++) {
                uint64_t n = UINT64_C(1) << k;
                char cell[160];
                snprintf(cell, sizeof cell, "%s|%s|%llu", cfg->canonical, ig->name,
                         (unsigned long long)n);
                mc_accum a = {0};
                for (uint64_t r = 0; r < RATE_M; r++) {
                    mc_rng rng;
                    mc_rng_for_replicate(&rng, seed, cell, r, MC_STREAM_SAMPLES);
                    mc_accum_add(&a, estimate(s, &rng, n, ig->f));
                }
                double var = mc_accum_variance(&a);
                double t = (a.mean - ig->exact) / sqrt(var / RATE_M);
                char what[96];
                snprintf(what, sizeof what, "%s, n = %llu", ig->name, (unsigned long long)n);
                if (var > 0)
                    stat_check(mc_student_t_two_sided(t, RATE_M - 1),
                               "%s: unbiased on %s (t-test)", cfg->canonical, what);
                else
                    stat_check(a.mean == ig->exact ? 1.0 : 0.0, "%s: exact on %s",
                               cfg->canonical, what);
                mc_strbuf_printf(&table, " %d:%.3g", k, var);
                double x = log((double)n), yv = log(var);
                sx += x;
                sy += yv;
                sxx += x * x;
                sxy += x * yv;
                points++;
            }
            printf("     %s on %s: log2 n:variance%s\n", cfg->canonical, ig->name, table.data);
            mc_strbuf_free(&table);
            double slope = (points * sxy - sx * sy) / (points * sxx - sx * sx);
            double want = g == 0 ? e->smooth : e->disk, tol = g == 0 ? e->smooth_tol : e->disk_tol;
            if (tol > 0)
                check(fabs(slope - want) <= tol,
                      "%s on %s: variance slope %.3f, theory %.2f +- %.2f", cfg->canonical,
                      ig->name, slope, want, tol);
            else if (tol < 0)
                check(slope <= want - tol, "%s on %s: variance slope %.3f, theory at most %.2f",
                      cfg->canonical, ig->name, slope, want - tol);
            else
                printf("     %s on %s: variance slope %.3f (no theory checked)\n",
                       cfg->canonical, ig->name, slope);
            mc_sampler_free(s);
            mc_sampler_config_free(cfg);
        }
}

static void test_bad_specs(void)
{
    static const char *const bad[] = {"nosuch", "sobol:scramble=random", "sobol:seed=3",
                                      "lhs:padding=diagonal", "halton:scramble=owen", NULL};
    for (const char *const *b = bad; *b; b++) {
        mc_sampler_config *cfg;
        mc_error err;
        mc_status st = mc_sampler_config_from_text(*b, &cfg, &err);
        check(st == MC_EUSAGE && !cfg, "'%s' is a usage error: %s", *b, st ? err.msg : "");
    }
    mc_sampler_layout layout;
    mc_sampler_layout_pairs(4, &layout);
    mc_sampler_config *cfg;
    mc_error err;
    mc_sampler *s = NULL;
    mc_sampler_config_from_text("sobol:padding=global", &cfg, &err);
    check(!strcmp(cfg->canonical, "sobol:scramble=owen,padding=global") &&
              !strcmp(cfg->keys, "sampler=sobol,scramble=owen,padding=global"),
          "canonical spec %s, as estimator keys %s", cfg->canonical, cfg->keys);
    mc_sampler_config_free(cfg);
    /* Sampler keys beside an estimator's own, the estimator checking its keys. */
    mc_spec spec;
    mc_spec_parse("uniform:sampler=lattice,padding=global,technique=cosine", &spec, &err);
    mc_sampler_config_parse(&spec, "lattice", true, &cfg, &err);
    check(cfg && !strcmp(cfg->keys, "sampler=lattice,padding=global") &&
              mc_sampler_is_key(cfg->type, "padding") && !mc_sampler_is_key(cfg->type, "technique"),
          "sampler keys read from an estimator spec: %s", cfg ? cfg->keys : "(none)");
    mc_sampler_config_free(cfg);
    mc_spec_free(&spec);
    mc_sampler_config_from_text("pmj02:padding=global", &cfg, &err);
    check(mc_sampler_create(cfg, &layout, &s, &err) == MC_EUSAGE && !s,
          "pmj02:padding=global in 4 dimensions is a usage error: %s", err.msg);
    mc_sampler_config_free(cfg);
}

int main(void)
{
    /* The integral of exp(-a^2 (u - c)^2) over [0,1]: sqrt(pi) / (2a) (erf(a(1-c)) + erf(a c)). */
    double gx = sqrt(M_PI) / 4.0 * (erf(1.4) + erf(0.6)), gy = sqrt(M_PI) / 4.0 * (erf(0.8) + erf(1.2));
    integrands[0] = (integrand){"genz-gaussian a=2 c=(0.3,0.6)", genz_gaussian, gx * gy};
    integrands[1] = (integrand){"disk r=0.4", disk, 0.16 * M_PI};

    test_independent_stream();
    test_fill_order();
    test_nets();
    test_lhs();
    test_bad_specs();

    counting = true;
    test_uniformity();
    test_correlation();
    test_rates();
    counting = false;
    level = mc_sidak(alpha, n_stat_tests);
    printf("     %d statistical tests, per-test level %.3g (Sidak, alpha %.2g)\n", n_stat_tests,
           level, alpha);
    test_uniformity_power();
    test_uniformity();
    test_correlation();
    test_rates();
    return check_summary();
}
