/* bench_disk.c: what a uniform point on the unit disk costs, by rejection from
 * the square against Shirley and Chiu's concentric map and the polar map (Hanrahan,
 * "Monte Carlo Integration", 2003, asks "why not just use rejection
 * sampling?").
 *
 * Each method draws its uniforms from xoshiro256+ (core/rng.h) and goes
 * through the core/warp.h function as callers use it: the concentric and
 * polar maps take two numbers; rejection pulls 4/pi pairs on average through
 * its next() callback. The generator alone is timed too, as the floor. Each
 * method runs REPEATS times over N samples and keeps its fastest run (thread
 * CPU time), so that a busy machine disturbs the ratio as little as possible.
 * Speed is not all: rejection consumes a random count of uniforms, so it
 * cannot be stratified, inverted or driven by a low-discrepancy sequence,
 * which the concentric map preserves. */
#include <stdio.h>
#include <time.h>

#include "core/rng.h"
#include "core/warp.h"

enum { N = 10000000, REPEATS = 5 };

typedef enum method { GENERATOR, POLAR, CONCENTRIC, REJECTION, N_METHODS } method;
static const char *const names[N_METHODS] = {"generator only (2 doubles)", "polar",
                                             "concentric", "rejection"};

static double next_double(void *state) { return mc_rng_double(state); }

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One run: seconds for N samples; *checksum keeps the work observable. */
static double run(method m, mc_rng *rng, double *checksum, double *pairs)
{
    double sum = 0.0, tries_total = 0.0;
    double t0 = cpu_seconds();
    for (int k = 0; k < N; k++) {
        mc_vec2 p;
        if (m == REJECTION) {
            unsigned tries;
            p = mc_sample_disk_rejection(next_double, rng, &tries);
            tries_total += tries;
        } else {
            mc_vec2 u = {mc_rng_double(rng), mc_rng_double(rng)};
            p = m == GENERATOR ? u : m == POLAR ? mc_sample_disk_polar(u) : mc_sample_disk_concentric(u);
        }
        sum += p.x + p.y;
    }
    double t = cpu_seconds() - t0;
    *checksum += sum;
    *pairs = m == REJECTION ? tries_total / N : 1.0;
    return t;
}

int main(void)
{
    mc_rng rng;
    mc_rng_seed(&rng, 1);
    double best[N_METHODS], pairs[N_METHODS], checksum = 0.0;
    for (int m = 0; m < N_METHODS; m++)
        best[m] = 1e300;
    /* interleave the methods so that a slow moment hits them all alike */
    for (int r = 0; r < REPEATS; r++)
        for (int m = 0; m < N_METHODS; m++) {
            double t = run((method)m, &rng, &checksum, &pairs[m]);
            best[m] = t < best[m] ? t : best[m];
        }
    printf("unit disk sampling, %d samples, fastest of %d runs (thread CPU time)\n", N, REPEATS);
    for (int m = 0; m < N_METHODS; m++)
        printf("  %-28s %7.2f ns/sample  (%.4f pairs of uniforms a sample)\n", names[m],
               1e9 * best[m] / N, pairs[m]);
    printf("ratio rejection / concentric: %.3f\n", best[REJECTION] / best[CONCENTRIC]);
    printf("ratio polar / concentric:     %.3f\n", best[POLAR] / best[CONCENTRIC]);
    printf("(checksum %.6g)\n", checksum);
    return 0;
}
