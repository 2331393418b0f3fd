/* lhs.c: Latin hypercube sampling (McKay, Beckman and Conover 1979, "A
 * comparison of three methods for selecting values of input variables in the
 * analysis of output from a computer code"): dimension j of point i is
 * (pi_j(i) + U_ij) / n with pi_j a random permutation of the n strata and U_ij
 * uniform, so each dimension has exactly one point in each of its n strata.
 * The permutations are keyed bijections (mc_permutation) and the jitters
 * hashes of (seed, i), so points can be written in any order. Padding changes
 * nothing: the dimensions are permuted independently either way. Variance
 * (Stein 1987, "Large sample properties of simulations using Latin hypercube
 * sampling"): (sigma^2 - sum of the variances of the additive main effects) / n
 * + o(1/n): the rate stays 1/n, the additive part of f is removed. Any n >= 1. */
#include "estimators/samplers/sampler.h"

#include <stdlib.h>

static const mc_param lhs_params[] = {{NULL, NULL, NULL, NULL}};

typedef struct lhs_dim {
    mc_permutation strata;
    uint64_t jitter_seed;
} lhs_dim;

static mc_status lhs_init(mc_sampler *s, mc_error *err)
{
    s->state = calloc((size_t)s->layout.d, sizeof(lhs_dim));
    return s->state ? MC_OK : mc_error_set(err, MC_EIO, "out of memory");
}

static void lhs_randomize(mc_sampler *s, mc_rng *rng)
{
    lhs_dim *dims = s->state;
    for (int j = 0; j < s->layout.d; j++) {
        mc_permutation_init(&dims[j].strata, s->n, mc_rng_next(rng));
        dims[j].jitter_seed = mc_rng_next(rng);
    }
}

static void lhs_fill_stream(const mc_sampler *s, int k, const uint64_t *index, size_t count,
                            double *out, size_t stride)
{
    const mc_sampler_stream *st = &s->streams[k];
    const lhs_dim *dims = (const lhs_dim *)s->state + st->offset;
    double inv_n = 1.0 / (double)s->n;
    for (size_t i = 0; i < count; i++)
        for (int j = 0; j < st->dim; j++) {
            uint64_t stratum = mc_permutation_apply(&dims[j].strata, index[i]);
            double jitter = mc_sampler_hash_double(mc_sampler_mix(dims[j].jitter_seed ^ index[i]));
            double u = ((double)stratum + jitter) * inv_n;
            out[i * stride + (size_t)j] = u < 1.0 ? u : 0x1.fffffffffffffp-1;
        }
}

static void lhs_destroy(mc_sampler *s) { free(s->state); }

const mc_sampler_type mc_sampler_lhs = {
    .name = "lhs",
    .summary = "Latin hypercube: each dimension's n strata, one point each, randomly permuted",
    .params = lhs_params,
    .max_stream_dim = MC_SAMPLER_MAX_DIM,
    .init = lhs_init,
    .randomize = lhs_randomize,
    .fill_stream = lhs_fill_stream,
    .destroy = lhs_destroy,
};
