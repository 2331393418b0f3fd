/* bench_samplers.c: what a point costs from each sampler
 * (estimators/samplers/sampler.h): ns per point per dimension, randomization
 * included, for one estimate of n = 65536 points filled in batches of 256 as
 * an estimator draws them, on the pixel layout 2,2,1,3,2 (padding=groups) and
 * on one 10-D sequence (padding=global), beside the baseline measured in the
 * same run: xoshiro256+'s mc_rng_fill of the same number of doubles. Target:
 * an Owen-scrambled Sobol' point costs at most 4x an independent one per
 * dimension. One thread, the best of several repetitions. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "core/rng.h"
#include "estimators/samplers/sampler.h"

enum { N = 1 << 16, BATCH = 256, D = 10, REPEAT = 5 };
static const double target = 4.0;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static volatile double sink;
static double buffer[BATCH * D];

static double sum_buffer(size_t count)
{
    double s = 0;
    for (size_t i = 0; i < count; i++)
        s += buffer[i];
    return s;
}

/* Best ns per double of mc_rng_fill in batches of BATCH * D. */
static double baseline(void)
{
    double best = INFINITY;
    for (int rep = 0; rep < REPEAT; rep++) {
        mc_rng rng;
        mc_rng_seed(&rng, (uint64_t)rep);
        double s = 0, t0 = now();
        for (size_t start = 0; start < N; start += BATCH) {
            mc_rng_fill(&rng, buffer, BATCH * D);
            s += sum_buffer(BATCH * D);
        }
        best = fmin(best, (now() - t0) / ((double)N * D));
        sink = s;
    }
    return best;
}

/* Best ns per point per dimension of one sampler, or NAN when it cannot fill
 * the layout. */
static double measure(const char *spec, const mc_sampler_layout *layout)
{
    mc_sampler_config *cfg;
    mc_sampler *s = NULL;
    mc_error err;
    if (mc_sampler_config_from_text(spec, &cfg, &err))
        return NAN;
    if (mc_sampler_create(cfg, layout, &s, &err)) {
        mc_sampler_config_free(cfg);
        return NAN;
    }
    double best = INFINITY;
    for (int rep = 0; rep < REPEAT; rep++) {
        mc_rng rng;
        mc_rng_seed(&rng, (uint64_t)rep);
        double sum = 0, t0 = now();
        mc_sampler_randomize(s, &rng, N);
        for (size_t start = 0; start < N; start += BATCH) {
            mc_sampler_fill(s, start, BATCH, buffer);
            sum += sum_buffer(BATCH * D);
        }
        best = fmin(best, (now() - t0) / ((double)N * D));
        sink = sum;
    }
    mc_sampler_free(s);
    mc_sampler_config_free(cfg);
    return best;
}

int main(void)
{
    static const char *const specs[] = {"independent", "lhs", "halton", "sobol",
                                        "sobol:scramble=lms-shift", "sobol:scramble=none",
                                        "pmj02", "lattice", NULL};
    static const int pixel[] = {2, 2, 1, 3, 2};
    mc_sampler_layout groups, global;
    mc_sampler_layout_groups(pixel, 5, &groups, NULL);
    mc_sampler_layout_pairs(D, &global);
    double base = baseline();
    printf("n = %d points of %d dimensions in batches of %d; ns per point per dimension "
           "(randomization included)\n",
           N, D, BATCH);
    printf("  %-38s %8.3f ns   1.00x  (xoshiro256+ mc_rng_fill, the baseline)\n", "rng fill",
           base * 1e9);
    double owen = NAN;
    for (const char *const *spec = specs; *spec; spec++)
        for (int padding = 0; padding < 2; padding++) {
            char text[96];
            snprintf(text, sizeof text, "%s%spadding=%s", *spec, strchr(*spec, ':') ? "," : ":",
                     padding ? "global" : "groups");
            double t = measure(text, padding ? &global : &groups);
            if (isnan(t))
                continue; /* pmj02 is 2-D: no 10-D global sequence */
            if (!strcmp(text, "sobol:padding=groups"))
                owen = t;
            printf("  %-38s %8.3f ns %6.2fx\n", text, t * 1e9, t / base);
        }
    printf("sobol (owen, groups) / rng fill = %.2f (target <= %.0f): %s\n", owen / base, target,
           owen / base <= target ? "met" : "NOT met");
    return 0;
}
