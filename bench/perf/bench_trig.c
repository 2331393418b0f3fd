/* bench_trig.c: what the hand-written elementary functions cost beside libm's.
 *
 * First, sin and cos of a sampled azimuth phi = 2 pi u, by
 * core/trig.h's mc_sincos_turns (exact reduction in turns, Taylor kernels with
 * double-double leading terms: Dekker, "A Floating-Point Technique for
 * Extending the Available Precision", 1971) against libm's sin and cos of
 * 2 pi u (which GCC merges into one sincos call), the baseline of the ratio.
 *
 * u are xoshiro256+ doubles (core/rng.h), drawn once into a table so that the
 * generator is not timed; a random u is what the warps see, and it defeats the
 * branch predictor as a sampled quadrant does. Each method runs REPEATS times
 * over the table and keeps its fastest run (thread CPU time), interleaved, so
 * that a busy machine disturbs the ratio as little as possible.
 *
 * Then e^x by core/exp.h's mc_exp (fdlibm's method, branch-free) against
 * libm's exp, as the camera's gaussian filter takes them: a loop over a block
 * of 64 exponents x = -o^2 / (2 sigma^2) in [-4.5, 0], written to an array,
 * with an AVX2 clone as the camera has (the libm loop stays a call a row). */
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "core/exp.h"
#include "core/rng.h"
#include "core/trig.h"

enum { N = 1 << 16, PASSES = 100, REPEATS = 5 };

static const double two_pi = 6.28318530717958647693;
static double table[N];

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One run of PASSES x N pairs: seconds; *checksum keeps the work observable. */
static double run(int ours, double *checksum)
{
    double sum = 0.0;
    double t0 = cpu_seconds();
    for (int p = 0; p < PASSES; p++)
        for (int i = 0; i < N; i++) {
            if (ours) {
                mc_sincos t = mc_sincos_turns(table[i]);
                sum += t.s * t.c;
            } else {
                double phi = two_pi * table[i];
                sum += sin(phi) * cos(phi);
            }
        }
    double t = cpu_seconds() - t0;
    *checksum += sum;
    return t;
}

enum { BLOCK = 64 };

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void exp_block(int ours, const double *x, double *y)
{
    if (ours)
        for (int i = 0; i < BLOCK; i++)
            y[i] = mc_exp(x[i]);
    else
        for (int i = 0; i < BLOCK; i++)
            y[i] = exp(x[i]);
}

/* One run of PASSES x N exponentials in blocks: seconds. */
static double run_exp(int ours, double *checksum)
{
    static double y[N];
    double sum = 0.0;
    double t0 = cpu_seconds();
    for (int p = 0; p < PASSES; p++) {
        for (int i = 0; i < N; i += BLOCK)
            exp_block(ours, table + i, y + i);
        sum += y[p % N];
    }
    double t = cpu_seconds() - t0;
    *checksum += sum;
    return t;
}

int main(void)
{
    mc_rng rng;
    mc_rng_seed(&rng, 1);
    for (int i = 0; i < N; i++)
        table[i] = mc_rng_double(&rng);
    double best[2] = {1e300, 1e300}, checksum = 0.0;
    for (int r = 0; r < REPEATS; r++)
        for (int m = 0; m < 2; m++) {
            double t = run(m, &checksum);
            best[m] = t < best[m] ? t : best[m];
        }
    double calls = (double)N * PASSES;
    printf("sin and cos of 2 pi u, u uniform in [0, 1), %.0f pairs, fastest of %d runs\n", calls,
           REPEATS);
    printf("  libm sin, cos (baseline) %7.2f ns/pair\n", 1e9 * best[0] / calls);
    printf("  mc_sincos_turns          %7.2f ns/pair\n", 1e9 * best[1] / calls);
    printf("ratio mc_sincos_turns / libm: %.3f\n", best[1] / best[0]);
    for (int i = 0; i < N; i++)
        table[i] = -4.5 * table[i];
    double best_exp[2] = {1e300, 1e300};
    for (int r = 0; r < REPEATS; r++)
        for (int m = 0; m < 2; m++) {
            double t = run_exp(m, &checksum);
            best_exp[m] = t < best_exp[m] ? t : best_exp[m];
        }
    printf("exp of x uniform in [-4.5, 0], blocks of %d, %.0f calls, fastest of %d runs\n", BLOCK,
           calls, REPEATS);
    printf("  libm exp (baseline)      %7.2f ns/call\n", 1e9 * best_exp[0] / calls);
    printf("  mc_exp                   %7.2f ns/call\n", 1e9 * best_exp[1] / calls);
    printf("ratio mc_exp / libm: %.3f\n", best_exp[1] / best_exp[0]);
    printf("(checksum %.6g)\n", checksum);
    return 0;
}
