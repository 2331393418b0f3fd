/* lattice.c: a rank-1 lattice with a Cranley-Patterson random shift (Cranley
 * and Patterson 1976, "Randomization of number theoretic methods for multiple
 * integration"): point i is frac(phi_2(i) z + Delta), with phi_2 the base-2
 * radical inverse, so the first 2^m points are exactly the lattice
 * {frac(k z / 2^m + Delta) : k < 2^m} and every n in between is a prefix of
 * the extensible lattice sequence (Hickernell, Hong, L'Ecuyer and Lemieux
 * 2000, "Extensible lattice sequences for quasi-Monte Carlo quadrature").
 *
 * The generating vector z is Kuo's lattice-32001-1024-1048575.3600 (Cools,
 * Kuo and Nuyens 2006, "Constructing embedded lattice rules for multivariate
 * integration", SIAM J. Sci. Comput. 28, 2162-2188): an embedded rule in base 2
 * for up to 2^20 points built for order-2 weights, its first 31 components
 * below. The arithmetic is exact: with r = reverse32(i), phi_2(i) z mod 1 is
 * (r z mod 2^32) / 2^32.
 *
 * Padding: groups use z_1 .. z_k afresh in each group, each with its own shift;
 * global the first d components. Theory: every point is uniform (unbiased at
 * any n). For a periodic f of smoothness alpha the shifted lattice's variance
 * is O(n^(-2 alpha + eps)) (Sloan and Joe 1994, "Lattice methods for multiple
 * integration"); the integrands here are not periodic, and a smooth
 * non-periodic f behaves like a function of bounded variation: variance
 * O(n^-2 (log n)^(2s)), the squared Koksma-Hlawka bound with the lattice's
 * discrepancy. Checked: slope within 0.3 of -2 on a smooth 2-D integrand, at
 * n = 2^m. At other n the prefix is no lattice and the rate is not
 * guaranteed. */
#include "estimators/samplers/sampler.h"

#include <stdlib.h>

static const mc_param lattice_params[] = {{NULL, NULL, NULL, NULL}};

static const uint32_t generator[MC_SAMPLER_MAX_DIM] = {
    1,      182667, 469891, 498753, 110745, 446247, 250185, 118627, 245333, 283199, 408519,
    391023, 246327, 126539, 399185, 461527, 300343, 69681,  516695, 436179, 106383, 238523,
    413283, 70841,  47719,  300129, 113029, 123925, 410745, 211325, 17489,
};

/* The shift Delta = (whole + frac) / 2^32 with frac a multiple of 2^-21, so
 * that frac(c / 2^32 + Delta) = ((c + whole) mod 2^32 + frac) / 2^32 exactly,
 * below 1, and without a branch. */
typedef struct lattice_shift {
    uint32_t whole;
    double frac;
} lattice_shift;

static mc_status lattice_init(mc_sampler *s, mc_error *err)
{
    s->state = calloc((size_t)s->layout.d, sizeof(lattice_shift));
    return s->state ? MC_OK : mc_error_set(err, MC_EIO, "out of memory");
}

static void lattice_randomize(mc_sampler *s, mc_rng *rng)
{
    lattice_shift *shift = s->state;
    for (int j = 0; j < s->layout.d; j++) {
        uint64_t bits = mc_rng_next(rng);
        shift[j].whole = (uint32_t)(bits >> 32);
        shift[j].frac = (double)((bits >> 11) & ((UINT64_C(1) << 21) - 1)) * 0x1.0p-21;
    }
}

static void lattice_fill_stream(const mc_sampler *s, int k, const uint64_t *index, size_t count,
                                double *out, size_t stride)
{
    const mc_sampler_stream *st = &s->streams[k];
    const lattice_shift *shift = (const lattice_shift *)s->state + st->offset;
    for (size_t i = 0; i < count; i++) {
        uint32_t r = mc_reverse_bits32((uint32_t)index[i]);
        for (int j = 0; j < st->dim; j++) {
            uint32_t c = r * generator[j] + shift[j].whole; /* mod 2^32 */
            out[i * stride + (size_t)j] = ((double)c + shift[j].frac) * 0x1.0p-32;
        }
    }
}

static void lattice_destroy(mc_sampler *s) { free(s->state); }

const mc_sampler_type mc_sampler_lattice = {
    .name = "lattice",
    .summary = "rank-1 lattice (Cools-Kuo-Nuyens 2006 vector), Cranley-Patterson shift",
    .params = lattice_params,
    .max_stream_dim = MC_SAMPLER_MAX_DIM,
    .init = lattice_init,
    .randomize = lattice_randomize,
    .fill_stream = lattice_fill_stream,
    .destroy = lattice_destroy,
};
