/* test_core.c: the generator, the accumulator and the spec parser.
 *
 * - xoshiro256+ from state {1,2,3,4} gives the outputs of the authors'
 *   reference implementation (as published in rand_xoshiro's test suite), and
 *   SplitMix64 from 1477776061723855037 those of splitmix64.c.
 * - Doubles are 53-bit multiples of 2^-53 in [0, 1): the largest is 1 - 2^-53.
 * - Cancellation (Chan, Golub, LeVeque 1983): 1e7 values of mean 1e8 and spread
 *   1. Welford with Chan's merge, over several splits, matches a compensated
 *   two-pass variance to 1e-8 relative; the naive E[x^2] - E[x]^2 is off by
 *   orders of magnitude (printed, and asserted to be off by > 1e-3).
 * - Specs: the grammar, canonical reals, and errors that name key and column.
 * - Files: the one whole-number rule (digits only, 2^64 - 1 at most) and the
 *   whole-file reader's NUL offset and its LINE:COL.
 * - sin and cos in turns (core/trig.h) within 1 ulp of sinl and cosl (x87
 *   long double, 11 more bits, so the reference's own error is below 0.002
 *   ulp): over 2^20 + 1 points of u in [0, 1] (the warps' azimuths) and of
 *   r in [-1/8, 1/8] (the concentric disk's turns), and 2^16 r of every
 *   magnitude down to 2^-60; sin^2 + cos^2 within 2^-51 of 1; exact at
 *   multiples of a quarter turn, with +0 for the zeros. The reference reduces
 *   u = k/4 + r exactly in long double and uses sin(2 pi u) = +-sin or
 *   +-cos(2 pi r). Where long double is no wider than double (valgrind
 *   emulates x87 in double) only the exact cases are checked.
 * - exp (core/exp.h) within 1 ulp of expl: over 2^20 + 1 points of [-746,
 *   710] (every result from 0 through the subnormals to inf), 2^20 + 1 of the
 *   gaussian filter's exponents [-4.5, 0], and 2^16 random x of magnitude
 *   2^-60 to 512; exact at 0, -inf, +inf and NaN, +0 below -745.2 and +inf
 *   above 709.8. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/exp.h"
#include "core/file.h"
#include "core/rng.h"
#include "core/spec.h"
#include "core/stats.h"
#include "core/trig.h"
#include "tests/check.h"

static void test_reference_outputs(void)
{
    mc_rng r = {{1, 2, 3, 4}};
    const uint64_t expected[] = {5ull,
                                 211106232532999ull,
                                 211106635186183ull,
                                 9223759065350669058ull,
                                 9250833439874351877ull,
                                 13862484359527728515ull,
                                 2346507365006083650ull,
                                 1168864526675804870ull,
                                 34095955243042024ull,
                                 3466914240207415127ull};
    bool same = true;
    for (int i = 0; i < 10; i++)
        same = same && mc_rng_next(&r) == expected[i];
    check(same, "xoshiro256+ from {1,2,3,4} matches the reference outputs");

    uint64_t sm = 1477776061723855037ull;
    const uint64_t sm_expected[] = {1985237415132408290ull, 2979275885539914483ull,
                                    13511426838097143398ull, 8488337342461049707ull,
                                    15141737807933549159ull};
    same = true;
    for (int i = 0; i < 5; i++)
        same = same && mc_splitmix64(&sm) == sm_expected[i];
    check(same, "SplitMix64 from 1477776061723855037 matches the reference outputs");

    mc_rng top = {{UINT64_MAX, 0, 0, 0}}; /* first output s0 + s3 = 2^64 - 1 */
    double u = mc_rng_double(&top);
    check(u == 1.0 - 0x1.0p-53, "the largest double is 1 - 2^-53 (got %.17g)", u);

    mc_rng a, b;
    mc_rng_for_replicate(&a, 7, "poly:k=2|uniform|16", 3, MC_STREAM_SAMPLES);
    mc_rng_for_replicate(&b, 7, "poly:k=2|uniform|16", 3, MC_STREAM_SAMPLES);
    bool equal = mc_rng_next(&a) == mc_rng_next(&b);
    mc_rng_for_replicate(&b, 7, "poly:k=2|uniform|16", 4, MC_STREAM_SAMPLES);
    bool differs = mc_rng_next(&a) != mc_rng_next(&b);
    mc_rng_for_replicate(&b, 7, "poly:k=2|uniform|16", 3, MC_STREAM_ROULETTE);
    differs = differs && mc_rng_next(&a) != mc_rng_next(&b);
    check(equal && differs, "replicate seeding is a function of (seed, cell, index, stream)");

    /* The bulk fill is its definition (rng.h) on whichever code path this
     * processor takes: below MC_RNG_LANES_FROM the plain stream; from there
     * lane l seeded by the l-th next output, then the plain stream's tail. */
    enum { MOST = 300 };
    bool fill_same = true;
    for (size_t count = 0; count <= MOST && fill_same; count++) {
        double numbers[MOST];
        mc_rng bulk, plain;
        mc_rng_seed(&bulk, 99 + count);
        plain = bulk;
        mc_rng_fill(&bulk, numbers, count);
        size_t lanes_until = 0;
        if (count >= MC_RNG_LANES_FROM) {
            mc_rng lane[MC_RNG_LANES];
            for (int l = 0; l < MC_RNG_LANES; l++)
                mc_rng_seed(&lane[l], mc_rng_next(&plain));
            lanes_until = count - count % MC_RNG_LANES;
            for (size_t i = 0; i < lanes_until; i++)
                fill_same = fill_same && numbers[i] == mc_rng_double(&lane[i % MC_RNG_LANES]);
        }
        for (size_t i = lanes_until; i < count; i++)
            fill_same = fill_same && numbers[i] == mc_rng_double(&plain);
        fill_same = fill_same && !memcmp(&bulk, &plain, sizeof bulk);
    }
    check(fill_same, "mc_rng_fill of 0..%d numbers is its definition, lane by lane", MOST);
}

/* Kahan-compensated two-pass variance: the reference for the cancellation case. */
static double two_pass_variance(const double *x, size_t n)
{
    double sum = 0, c = 0;
    for (size_t i = 0; i < n; i++) {
        double y = x[i] - c, t = sum + y;
        c = (t - sum) - y;
        sum = t;
    }
    double mean = sum / (double)n;
    double s2 = 0;
    c = 0;
    for (size_t i = 0; i < n; i++) {
        double d = x[i] - mean;
        double y = d * d - c, t = s2 + y;
        c = (t - s2) - y;
        s2 = t;
    }
    return s2 / (double)(n - 1);
}

static void test_cancellation(void)
{
    const size_t n = 10000000;
    double *x = malloc(n * sizeof *x);
    mc_rng r;
    mc_rng_seed(&r, 12345);
    for (size_t i = 0; i < n; i++)
        x[i] = 1e8 + (mc_rng_double(&r) - 0.5) * sqrt(12.0); /* spread 1 */
    double reference = two_pass_variance(x, n);

    double naive_sum = 0, naive_sq = 0;
    for (size_t i = 0; i < n; i++) {
        naive_sum += x[i];
        naive_sq += x[i] * x[i];
    }
    double naive = (naive_sq - naive_sum * naive_sum / (double)n) / (double)(n - 1);

    const size_t splits[] = {1, 2, 7, 64, 1000};
    for (size_t s = 0; s < sizeof splits / sizeof splits[0]; s++) {
        mc_accum total = {0};
        size_t chunk = (n + splits[s] - 1) / splits[s];
        for (size_t start = 0; start < n; start += chunk) {
            mc_accum part = {0};
            for (size_t i = start; i < n && i < start + chunk; i++)
                mc_accum_add(&part, x[i]);
            mc_accum_merge(&total, &part);
        }
        double v = mc_accum_variance(&total);
        check(fabs(v - reference) <= 1e-8 * reference,
              "Welford + Chan merge over %zu parts: %.12g vs two-pass %.12g (rel %.2g)",
              splits[s], v, reference, fabs(v - reference) / reference);
    }
    check(fabs(naive - reference) > 1e-3 * reference,
          "the naive E[x^2]-E[x]^2 is off: %.6g vs %.6g (rel %.2g), as documented", naive,
          reference, fabs(naive - reference) / reference);
    free(x);
}

static void test_spec(void)
{
    mc_spec spec;
    mc_error err = {{0}};
    mc_status s = mc_spec_parse("genz-gaussian:d=4,a=[5,5,2,2],u=0.5", &spec, &err);
    double a[4], u[4];
    long d = 0;
    if (!s)
        s = mc_spec_int(&spec, "d", 2, 1, 10, &d, &err);
    if (!s)
        s = mc_spec_reals(&spec, "a", 4, 1, 0, 100, a, &err);
    if (!s)
        s = mc_spec_reals(&spec, "u", 4, 0, 0, 1, u, &err);
    check(!s && d == 4 && a[0] == 5 && a[3] == 2 && u[2] == 0.5,
          "vector and broadcast scalar parameters parse (%s)", s ? err.msg : "");
    mc_spec_free(&spec);

    struct {
        const char *text, *expect;
    } bad[] = {
        {"poly:k", "expected '='"},
        {"poly:k=", "has no value"},
        {"poly:k=2,k=3", "given twice"},
        {"poly:a=[1,2", "expected ',' or ']'"},
        {":k=2", "empty name"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        s = mc_spec_parse(bad[i].text, &spec, &err);
        check(s == MC_EUSAGE && strstr(err.msg, bad[i].expect),
              "bad spec '%s' is refused: %s", bad[i].text, s ? err.msg : "(accepted)");
        mc_spec_free(&spec);
    }
    const mc_param params[] = {{"k", "int", "2", ""}, {NULL, NULL, NULL, NULL}};
    mc_spec_parse("poly:k=2,q=1", &spec, &err);
    s = mc_spec_check_keys(&spec, params, "integrand 'poly'", &err);
    check(s == MC_EUSAGE && strstr(err.msg, "unknown key 'q'") && strstr(err.msg, ":10:"),
          "an unknown key is named with its column: %s", err.msg);
    mc_spec_free(&spec);
    mc_spec_parse("poly:k=nan", &spec, &err);
    long k;
    s = mc_spec_int(&spec, "k", 2, 0, 64, &k, &err);
    check(s == MC_EUSAGE, "a non-number is refused: %s", err.msg);
    mc_spec_free(&spec);
    mc_spec_parse("x:t=inf", &spec, &err);
    double t;
    s = mc_spec_real(&spec, "t", 0, -1e300, 1e300, &t, &err);
    check(s == MC_EUSAGE, "inf is refused: %s", err.msg);
    mc_spec_free(&spec);

    char buf[40];
    mc_format_real(buf, sizeof buf, 0.1);
    check(!strcmp(buf, "0.1"), "canonical reals are shortest round-trip (0.1 -> %s)", buf);
    mc_format_real(buf, sizeof buf, 1.0 / 3.0);
    check(strtod(buf, NULL) == 1.0 / 3.0, "1/3 round-trips (%s)", buf);
}

static void test_quantiles(void)
{
    double q = mc_chi2_quantile(0.95, 10);
    check(fabs(q - 18.307038053275146) < 1e-9, "chi2 0.95 quantile, 10 dof = %.12g", q);
    double t = mc_student_t_quantile(0.975, 20);
    check(fabs(t - 2.0859634472658648) < 1e-9, "t 0.975 quantile, 20 dof = %.12g", t);
    double sidak = mc_sidak(0.05, 10);
    check(fabs(1 - pow(1 - sidak, 10) - 0.05) < 1e-12, "Sidak level over 10 tests: %.6g", sidak);
    /* order statistics at floor(p (n - 1)): 0.5 -> index 2, 0.99 -> index 3 of 5 */
    double v[5] = {3, 1, 5, 2, 4}, w[5] = {3, 1, 5, 2, 4};
    double med = mc_select_quantile(v, 5, 0.5), p99 = mc_select_quantile(w, 5, 0.99);
    check(med == 3 && p99 == 4 && isnan(mc_select_quantile(v, 0, 0.5)),
          "sample quantiles: median %g (3), 0.99 %g (4), none of no values", med, p99);
}

/* The order a sort would give: numbers ascending, NaNs after them all. */
static int by_value_nan_last(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    if (isnan(x) || isnan(y))
        return isnan(x) - isnan(y);
    return (x > y) - (x < y);
}

/* Fill v[0..n) with pattern number kind: uniform, few distinct values (ties),
 * all equal, ascending, descending, an organ pipe (the input that defeats a
 * median-of-three pivot), uniform with a NaN in four. */
static void quantile_input(double *v, size_t n, int kind, mc_rng *r)
{
    for (size_t i = 0; i < n; i++) {
        double u = mc_rng_double(r);
        double x[] = {u, floor(4.0 * u), 1.0, (double)i, (double)(n - i),
                      (double)(i < n / 2 ? i : n - i), u < 0.25 ? NAN : u};
        v[i] = x[kind];
    }
}

/* mc_select_quantile against qsort: for each n (1 and 2 among them), each
 * input kind and each p (every index of the small arrays), the selected value
 * is the one the sort puts at floor(p (n - 1)) (NaN where the sort has a NaN),
 * and the array afterwards holds the same values as before. Deterministic. */
static void test_select_quantile(void)
{
    const size_t sizes[] = {1, 2, 3, 5, 8, 33, 100, 1000, (size_t)check_scaled(20000, 2000)};
    const double ps[] = {0.0, 0.01, 0.25, 0.5, 0.75, 0.99, 1.0};
    enum { kinds = 7 };
    size_t cases = 0, wrong = 0, not_permutation = 0;
    mc_rng r;
    mc_rng_seed(&r, 20261218);
    for (size_t s = 0; s < sizeof sizes / sizeof *sizes; s++) {
        size_t n = sizes[s], probes = n <= 8 ? n : sizeof ps / sizeof *ps;
        double *in = malloc(n * sizeof *in), *sorted = malloc(n * sizeof *sorted),
               *work = malloc(n * sizeof *work);
        if (!in || !sorted || !work)
            abort();
        for (int kind = 0; kind < kinds; kind++) {
            quantile_input(in, n, kind, &r);
            memcpy(sorted, in, n * sizeof *in);
            qsort(sorted, n, sizeof *sorted, by_value_nan_last);
            for (size_t t = 0; t < probes; t++) {
                double p = n <= 8 ? (n > 1 ? (double)t / (double)(n - 1) : 0.0) : ps[t];
                double want = sorted[(size_t)floor(p * (double)(n - 1))];
                memcpy(work, in, n * sizeof *in);
                double got = mc_select_quantile(work, n, p);
                cases++;
                if (!(got == want || (isnan(got) && isnan(want))) && wrong++ < 5)
                    printf("     n %zu kind %d p %g: selected %.17g, sorted %.17g\n", n, kind, p,
                           got, want);
                qsort(work, n, sizeof *work, by_value_nan_last);
                size_t i = 0;
                while (i < n && (work[i] == sorted[i] || (isnan(work[i]) && isnan(sorted[i]))))
                    i++;
                not_permutation += i < n;
            }
        }
        free(in);
        free(sorted);
        free(work);
    }
    check(wrong == 0 && not_permutation == 0,
          "selection = sort's order statistic in %zu cases (%zu wrong, %zu arrays not a "
          "permutation of the input)",
          cases - wrong, wrong, not_permutation);
}

static void test_files(void)
{
    uint64_t v = 7;
    check(mc_parse_u64("18446744073709551615", &v) && v == UINT64_MAX, "2^64 - 1 is a u64");
    const char *const bad[] = {"", "+5", " 5", "5 ", "-0", "0x10", "1e3", "18446744073709551616",
                               "99999999999999999999999", NULL};
    for (const char *const *b = bad; *b; b++) {
        v = 7;
        check(!mc_parse_u64(*b, &v) && v == 7, "'%s' is not a u64", *b);
    }
    check(mc_parse_u64("007", &v) && v == 7, "leading zeros are digits");

    char path[] = "/tmp/mcvar-test-core-XXXXXX";
    int fd = mkstemp(path);
    const char data[] = "ab\ncd\0ef";
    check(fd >= 0 && write(fd, data, sizeof data - 1) == (ssize_t)(sizeof data - 1),
          "a scratch file");
    close(fd);
    mc_file_text text;
    mc_error err;
    check(mc_read_file(path, &text, &err) == MC_OK && text.size == 8 && text.nul == 5 &&
              text.data[8] == '\0', "read whole: 8 bytes, the NUL at offset 5");
    size_t line, col;
    mc_text_position(text.data, text.nul, &line, &col);
    check(line == 2 && col == 3, "the NUL is at 2:3 (%zu:%zu)", line, col);
    free(text.data);
    remove(path);
    check(mc_read_file(path, &text, &err) == MC_EUSAGE && strstr(err.msg, path),
          "a missing file is a usage error naming it: %s", err.msg);
    check(mc_read_file("/tmp", &text, &err) == MC_EUSAGE, "a folder is a usage error: %s",
          err.msg);
}

/* The largest errors seen, in ulps of the reference, and of sin^2 + cos^2 - 1. */
typedef struct trig_errors {
    double sin_ulps, cos_ulps, norm;
    double sin_at, cos_at;
} trig_errors;

/* |got - ref| in units of the spacing of doubles at ref (2^-1074 below the
 * normal range). */
static double ulps(double got, long double ref)
{
    double a = fabs((double)ref);
    int e = 0;
    frexp(a, &e);
    long double ulp = a < DBL_MIN ? 0x1p-1074L : ldexpl(1.0L, e - 53);
    return (double)(fabsl((long double)got - ref) / ulp);
}

static const long double two_pi_l = 6.283185307179586476925286766559005768L;

/* sin(2 pi u) and cos(2 pi u) in long double: u = k/4 + r exactly, then the
 * quadrant k mod 4 of (sinl, cosl)(2 pi r). */
static void reference_turns(double u, long double *s, long double *c)
{
    long double t = 4.0L * u, k = nearbyintl(t), r = (t - k) / 4.0L;
    long double sr = sinl(two_pi_l * r), cr = cosl(two_pi_l * r);
    switch ((unsigned)(long long)k & 3u) {
    case 0: *s = sr, *c = cr; break;
    case 1: *s = cr, *c = -sr; break;
    case 2: *s = -sr, *c = -cr; break;
    default: *s = -cr, *c = sr; break;
    }
}

static void record(trig_errors *e, double u, mc_sincos got)
{
    long double s, c;
    reference_turns(u, &s, &c);
    double es = ulps(got.s, s), ec = ulps(got.c, c);
    double norm = (double)fabsl((long double)got.s * got.s + (long double)got.c * got.c - 1.0L);
    if (es > e->sin_ulps)
        e->sin_ulps = es, e->sin_at = u;
    if (ec > e->cos_ulps)
        e->cos_ulps = ec, e->cos_at = u;
    if (norm > e->norm)
        e->norm = norm;
}

static void check_errors(const trig_errors *e, const char *what)
{
    check(e->sin_ulps <= 1.0 && e->cos_ulps <= 1.0 && e->norm <= 0x1p-51,
          "%s: sin within %.3f ulp (at %a), cos within %.3f ulp (at %a), "
          "|sin^2 + cos^2 - 1| <= %.2f 2^-53 (bounds 1 ulp, 4 2^-53)",
          what, e->sin_ulps, e->sin_at, e->cos_ulps, e->cos_at, e->norm * 0x1p53);
}

static void test_trig(void)
{
    /* multiples of a quarter turn: exact, zeros +0 */
    const double quarter[][3] = {{0.0, 0, 1}, {0.25, 1, 0}, {0.5, 0, -1}, {0.75, -1, 0}, {1.0, 0, 1}};
    for (int i = 0; i < 5; i++) {
        mc_sincos t = mc_sincos_turns(quarter[i][0]);
        check(t.s == quarter[i][1] && t.c == quarter[i][2] &&
                  (t.s != 0 || !signbit(t.s)) && (t.c != 0 || !signbit(t.c)),
              "turn %g: sin %a, cos %a, exact", quarter[i][0], t.s, t.c);
    }
    mc_sincos eighth = mc_sincos_turns(0.125), minus = mc_sincos_turns_reduced(-0.125);
    check(fabs(eighth.s - M_SQRT1_2) <= 0x1p-53 && fabs(eighth.c - M_SQRT1_2) <= 0x1p-53 &&
              minus.s == -eighth.s && minus.c == eighth.c,
          "1/8 turn: sin %a, cos %a within 1 ulp of sqrt(1/2) %a; -1/8 its mirror", eighth.s,
          eighth.c, M_SQRT1_2);

    volatile long double one = 1.0L;
    if (one + 0x1p-60L == one) {
        printf("note: long double is no wider than double here: no ulp reference\n");
        return;
    }
    trig_errors grid = {0}, reduced = {0}, small = {0};
    long n = check_scaled(1L << 20, 1L << 14);
    for (long i = 0; i <= n; i++) {
        double u = (double)i / (double)n;
        record(&grid, u, mc_sincos_turns(u));
        double r = 0.25 * u - 0.125;
        record(&reduced, r, mc_sincos_turns_reduced(r));
    }
    const double edges[] = {0x1p-1074, 0x1p-60, 0.125, 0.375, 0.625, 0.875, 0x1.fffffffffffffp-1};
    for (int i = 0; i < 7; i++)
        record(&grid, edges[i], mc_sincos_turns(edges[i]));
    check_errors(&grid, "2^20 + 1 turns u in [0, 1] and edges (2^-1074, 1 - 2^-53, odd 1/8s)");
    check_errors(&reduced, "2^20 + 1 reduced turns r in [-1/8, 1/8]");
    mc_rng rng;
    mc_rng_seed(&rng, 20260613);
    long m = check_scaled(1L << 16, 1L << 10);
    for (long i = 0; i < m; i++) {
        double r = ldexp(mc_rng_double(&rng), -(int)(mc_rng_next(&rng) % 58) - 3);
        r = mc_rng_next(&rng) & 1 ? -r : r;
        record(&small, r, mc_sincos_turns(r));
        record(&small, r, mc_sincos_turns_reduced(r));
    }
    check_errors(&small, "2^16 random r of magnitude 2^-60 to 1/8, both entries");
}

/* The largest error of mc_exp seen, in ulps of expl. */
typedef struct exp_errors {
    double ulps, at;
} exp_errors;

static void record_exp(exp_errors *e, double x)
{
    long double ref = expl((long double)x);
    double got = mc_exp(x);
    /* beyond DBL_MAX the right answer is inf */
    double u = isinf((double)ref) ? (got == (double)ref ? 0.0 : INFINITY) : ulps(got, ref);
    if (!(u <= e->ulps))
        e->ulps = u, e->at = x;
}

static void test_exp(void)
{
    const double exact[][2] = {{0.0, 1.0}, {-0.0, 1.0}, {-INFINITY, 0.0}, {INFINITY, INFINITY},
                               {-746.0, 0.0}, {-1e300, 0.0}, {710.0, INFINITY},
                               {1e300, INFINITY}, {709.79, INFINITY}};
    for (int i = 0; i < 9; i++) {
        double y = mc_exp(exact[i][0]);
        check(y == exact[i][1] && !signbit(y), "exp(%g) = %a, exactly %a", exact[i][0], y,
              exact[i][1]);
    }
    check(isnan(mc_exp(NAN)), "exp(NaN) is a NaN");
    check(mc_exp(709.78) == exp(709.78) && isfinite(mc_exp(709.78)) &&
              mc_exp(-745.1) == 0x1p-1074,
          "exp(709.78) = %a finite, exp(-745.1) = %a the least subnormal", mc_exp(709.78),
          mc_exp(-745.1));
    volatile long double one = 1.0L;
    if (one + 0x1p-60L == one) {
        printf("note: long double is no wider than double here: no ulp reference for exp\n");
        return;
    }
    exp_errors range = {0}, filter = {0}, small = {0};
    long n = check_scaled(1L << 20, 1L << 14);
    for (long i = 0; i <= n; i++) {
        double s = (double)i / (double)n;
        record_exp(&range, -746.0 + 1456.0 * s);
        record_exp(&filter, -4.5 * s);
    }
    mc_rng rng;
    mc_rng_seed(&rng, 20261225);
    long m = check_scaled(1L << 16, 1L << 10);
    for (long i = 0; i < m; i++) {
        double x = ldexp(mc_rng_double(&rng), -(int)(mc_rng_next(&rng) % 70) + 9);
        record_exp(&small, mc_rng_next(&rng) & 1 ? -x : x);
    }
    check(range.ulps <= 1.0, "exp on 2^20 + 1 points of [-746, 710]: within %.3f ulp (at %a)",
          range.ulps, range.at);
    check(filter.ulps <= 1.0, "exp on 2^20 + 1 points of [-4.5, 0]: within %.3f ulp (at %a)",
          filter.ulps, filter.at);
    check(small.ulps <= 1.0, "exp on 2^16 random x of magnitude 2^-60 to 512: within %.3f ulp "
          "(at %a)", small.ulps, small.at);
}

int main(void)
{
    test_reference_outputs();
    test_cancellation();
    test_spec();
    test_quantiles();
    test_select_quantile();
    test_files();
    test_trig();
    test_exp();
    return check_summary();
}
