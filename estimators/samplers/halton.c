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
 * For n points, the first K digits in base b are scrambled, b^K >= n: those
 * are the K lowest digits of the index, distinct for every point, so below
 * depth K each point has a cell of its own and the rest of its (infinitely
 * many, independently permuted) digits is exactly a uniform position in that
 * cell, drawn from the hash of the digits so far.
 *
 * Padding: groups use the bases 2, 3, 5, ... afresh in each group; global
 * uses the first d primes (2 .. 127). Theory (Owen 2017, "A randomized Halton
 * algorithm in R"): every point is uniform (unbiased at any n); the variance
 * is o(1/n) for square-integrable f and, for smooth f, at most the square of
 * the Koksma-Hlawka bound, O(n^-2 (log n)^(2s)), since the star discrepancy is
 * O((log n)^s / n) for any n. Checked here: slope at most -2 + 0.3 on a smooth
 * 2-D integrand. Across a discontinuity no rate is stated (the points are no
 * net); the sampler tests print the measured one. */
#include "estimators/samplers/sampler.h"

#include <stdlib.h>

static const mc_param halton_params[] = {{NULL, NULL, NULL, NULL}};

static const unsigned primes[MC_SAMPLER_MAX_DIM] = {
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53,
    59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113, 127,
};

typedef struct halton_state {
    int depth[MC_SAMPLER_MAX_DIM]; /* K for the j-th prime */
    uint64_t seeds[];              /* one per dimension of the point */
} halton_state;

static mc_status halton_init(mc_sampler *s, mc_error *err)
{
    s->state = calloc(1, sizeof(halton_state) + (size_t)s->layout.d * sizeof(uint64_t));
    return s->state ? MC_OK : mc_error_set(err, MC_EIO, "out of memory");
}

static void halton_randomize(mc_sampler *s, mc_rng *rng)
{
    halton_state *st = s->state;
    for (int j = 0; j < MC_SAMPLER_MAX_DIM; j++) {
        st->depth[j] = 0;
        for (uint64_t cells = 1; cells < s->n; cells *= primes[j])
            st->depth[j]++;
    }
    for (int j = 0; j < s->layout.d; j++)
        st->seeds[j] = mc_rng_next(rng);
}

/* The scrambled radical inverse of a in base b, depth digits scrambled. The
 * affine map's a and c come from the hash by multiply-high (Lemire 2019,
 * "Fast random integer generation in an interval"), uniform to within
 * b / 2^32; base 2 is a flip of each bit. */
static double owen_radical_inverse(uint32_t a, unsigned base, int depth, uint64_t seed)
{
    double inv_base = 1.0 / base, weight = inv_base, value = 0.0;
    uint64_t prefix = seed; /* a hash of the digits so far */
    for (int k = 0; k < depth; k++, weight *= inv_base) {
        uint64_t h = mc_sampler_mix(prefix);
        unsigned digit, permuted;
        if (base == 2) {
            digit = a & 1;
            a >>= 1;
            permuted = digit ^ (unsigned)(h & 1);
        } else {
            digit = a % base;
            a /= base;
            unsigned mul = 1 + (unsigned)(((h & 0xffffffffu) * (base - 1)) >> 32);
            unsigned add = (unsigned)(((h >> 32) * base) >> 32);
            permuted = (mul * digit + add) % base;
        }
        value += permuted * weight;
        prefix = h ^ (digit + 1);
    }
    double u = value + mc_sampler_hash_double(mc_sampler_mix(prefix)) * weight * base;
    return u < 1.0 ? u : 0x1.fffffffffffffp-1;
}

static void halton_fill_stream(const mc_sampler *s, int k, const uint64_t *index, size_t count,
                               double *out, size_t stride)
{
    const mc_sampler_stream *st = &s->streams[k];
    const halton_state *hs = s->state;
    const uint64_t *seeds = hs->seeds + st->offset;
    for (size_t i = 0; i < count; i++)
        for (int j = 0; j < st->dim; j++)
            out[i * stride + (size_t)j] =
                owen_radical_inverse((uint32_t)index[i], primes[j], hs->depth[j], seeds[j]);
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
