/* halton.c: the Halton sequence (Halton 1960, "On the efficiency of certain
 * quasi-random sequences of points in evaluating multi-dimensional
 * integrals"), dimension j the radical inverse of the index in the j-th prime
 * base, with Owen's nested uniform scrambling (Owen 1995, "Randomly permuted
 * (t,m,s)-nets and (t,s)-sequences") done by hashing as pbrt-v4's
 * RandomizeStrategy::Owen (Pharr, Jakob, Humphreys, "Physically Based
 * Rendering", 4th ed., 2023, section 8.6): the permutation applied to digit k
 * is keyed by a hash of the seed and the digits before it, so points that
 * share their first k digits share the permutation of digit k+1. Each
 * permutation is a random affine map d -> (a d + c) mod b of the prime base b,
 * a uniform on 1..b-1 and c on 0..b-1: one digit's image is uniform and two
 * distinct digits go to a uniform pair of distinct digits, which is all that
 * the variance of a scrambled net depends on (Owen 2003, "Variance with
 * alternative scramblings of digital nets", ACM TOMACS 13(4)).
 *
 * Digits are scrambled while the cell they fix is wider than 2^-40; the rest
 * of the (infinitely many, independently permuted) digits is a uniform
 * position in that cell, drawn from the hash of the digits so far.
 *
 * Padding: groups use the bases 2, 3, 5, ... afresh in each group; global
 * uses the first d primes (2 .. 127). Theory (Owen 2017, "A randomized Halton
 * algorithm in R"): every point is uniform (unbiased at any n); the variance
 * is o(1/n) for square-integrable f and, for smooth f, at most the square of
 * the Koksma-Hlawka bound, O(n^-2 (log n)^(2s)), since the star discrepancy is
 * O((log n)^s / n) for any n. Checked here: slope at most -2 + 0.3 on a smooth
 * 2-D integrand, -1.5 + 0.25 across the disk's edge (sampler tests). */
#include "estimators/samplers/sampler.h"

#include <stdlib.h>

static const mc_param halton_params[] = {{NULL, NULL, NULL, NULL}};

static const unsigned primes[MC_SAMPLER_MAX_DIM] = {
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53,
    59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113, 127,
};

static const double finest_cell = 0x1.0p-40;

static mc_status halton_init(mc_sampler *s, mc_error *err)
{
    s->state = calloc((size_t)s->layout.d, sizeof(uint64_t));
    return s->state ? MC_OK : mc_error_set(err, MC_EIO, "out of memory");
}

static void halton_randomize(mc_sampler *s, mc_rng *rng)
{
    uint64_t *seeds = s->state;
    for (int j = 0; j < s->layout.d; j++)
        seeds[j] = mc_rng_next(rng);
}

/* The scrambled radical inverse of a in base b. */
static double owen_radical_inverse(uint64_t a, unsigned base, uint64_t seed)
{
    double inv_base = 1.0 / base, weight = inv_base, value = 0.0;
    uint64_t prefix = seed; /* a hash of the digits so far */
    for (; weight * base > finest_cell; weight *= inv_base) {
        unsigned digit = (unsigned)(a % base);
        a /= base;
        uint64_t h = mc_sampler_mix(prefix);
        unsigned mul = 1 + (unsigned)((uint32_t)h % (base - 1)), add = (unsigned)((h >> 32) % base);
        unsigned permuted = (mul * digit + add) % base;
        value += permuted * weight;
        prefix = mc_sampler_mix(prefix ^ (digit + 1));
    }
    double u = value + mc_sampler_hash_double(prefix) * weight * base;
    return u < 1.0 ? u : 0x1.fffffffffffffp-1;
}

static void halton_fill_stream(const mc_sampler *s, int k, const uint64_t *index, size_t count,
                               double *out, size_t stride)
{
    const mc_sampler_stream *st = &s->streams[k];
    const uint64_t *seeds = (const uint64_t *)s->state + st->offset;
    for (size_t i = 0; i < count; i++)
        for (int j = 0; j < st->dim; j++)
            out[i * stride + (size_t)j] = owen_radical_inverse(index[i], primes[j], seeds[j]);
}

static void halton_destroy(mc_sampler *s) { free(s->state); }

const mc_sampler_type mc_sampler_halton = {
    .name = "halton",
    .summary = "Halton (prime bases), Owen-scrambled by hashing each digit's prefix",
    .params = halton_params,
    .max_stream_dim = MC_SAMPLER_MAX_DIM,
    .init = halton_init,
    .randomize = halton_randomize,
    .fill_stream = halton_fill_stream,
    .destroy = halton_destroy,
};
