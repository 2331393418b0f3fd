/* independent.c: the `independent` sampler, the replicate's own generator
 * (xoshiro256+, core/rng.h) read in order: point i is the doubles
 * i*d .. i*d + d-1 of the stream, exactly what mc_rng_fill gives an estimator
 * that draws its batches itself, so a cell run with it is byte-identical to one
 * run without a sampler. Padding changes nothing: every dimension is already
 * independent of every other. Variance: sigma^2 / n for any n. */
#include "estimators/samplers/sampler.h"

#include <assert.h>

static const mc_param independent_params[] = {{NULL, NULL, NULL, NULL}};

static void independent_fill(mc_sampler *s, uint64_t start, size_t count, double *out)
{
    assert(start == s->next); /* the stream is sequential */
    mc_rng_fill(s->rng, out, count * (size_t)s->layout.d);
    s->next = start + count;
}

const mc_sampler_type mc_sampler_independent = {
    .name = "independent",
    .summary = "the replicate's generator in order (the default; variance 1/n)",
    .params = independent_params,
    .max_stream_dim = MC_SAMPLER_MAX_DIM,
    .fill = independent_fill,
};
