/* bench_rng.c: the measurement behind core/rng.h's choice of generator: ns per
 * 53-bit double from xoshiro256+ (one 64-bit step) and from PCG32 (O'Neill
 * 2014, two 32-bit outputs per double), and their ratio. PCG32 lives here only
 * as the baseline. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>

#include "core/rng.h"

typedef struct pcg32 {
    uint64_t state, inc;
} pcg32;

static inline uint32_t pcg32_next(pcg32 *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ull + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
}

static inline double pcg32_double(pcg32 *r)
{
    uint64_t hi = pcg32_next(r), lo = pcg32_next(r);
    return (double)(((hi << 32) | lo) >> 11) * 0x1.0p-53;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

enum { N = 1 << 24, REPEAT = 5 };
static volatile double sink;

int main(void)
{
    double best_x = INFINITY, best_p = INFINITY;
    for (int rep = 0; rep < REPEAT; rep++) {
        mc_rng x;
        mc_rng_seed(&x, (uint64_t)rep);
        pcg32 p = {0x853c49e6748fea9bull + (uint64_t)rep, 0xda3e39cb94b95bdbull};
        double sum = 0, t0 = now();
        for (int i = 0; i < N; i++)
            sum += mc_rng_double(&x);
        best_x = fmin(best_x, (now() - t0) / N);
        t0 = now();
        for (int i = 0; i < N; i++)
            sum += pcg32_double(&p);
        best_p = fmin(best_p, (now() - t0) / N);
        sink = sum;
    }
    printf("xoshiro256+ %.3f ns/double, pcg32 %.3f ns/double, pcg32/xoshiro256+ = %.2f\n",
           best_x * 1e9, best_p * 1e9, best_p / best_x);
    return 0;
}
