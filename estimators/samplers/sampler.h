/* sampler.h: the sampler table, where the primary numbers of an estimate come
 * from (randomized quasi-Monte Carlo).
 *
 * A sampler writes points u_0, u_1, ... in [0,1)^d. `independent` is the
 * replicate's generator itself; the others are low-discrepancy constructions
 * made unbiased by a randomization drawn from the replicate's generator, so
 * that the M replicates of a cell are M independent randomizations and their
 * spread is the RQMC variance estimate (Owen 1997, "Monte Carlo variance of
 * scrambled net quadrature"; L'Ecuyer and Lemieux 2002, "Recent advances in
 * randomized quasi-Monte Carlo methods").
 *
 * Dimensions come in groups (the layout): an analytic integrand's primary
 * numbers in consecutive pairs, a pixel's pixel[2] lens[2] time[1] light[3]
 * brdf[2]. Under padding=groups each group is its own independently
 * randomized low-dimensional sequence whose sample index is randomly permuted
 * (pbrt-v4's PaddedSobolSampler; Pharr, Jakob, Humphreys, "Physically Based
 * Rendering", 4th ed., 2023, section 8.7), so the groups are independent of
 * each other and each is as well stratified as the sequence's first
 * dimensions. Under padding=global one d-dimensional sequence covers them all.
 *
 * Lifecycle. mc_sampler_config_parse reads a spec (the sampler's name and its
 * keys) into an immutable config that threads share; mc_sampler_create makes
 * one instance per thread for one layout; per replicate, mc_sampler_randomize
 * draws a fresh randomization from the replicate's generator and fixes n, the
 * number of points of the estimate; mc_sampler_fill then writes any run of
 * those points, so an estimator drawing batches of MC_BATCH works unchanged.
 *
 * Each type lives in its own file (independent.c, lhs.c, halton.c, sobol.c,
 * pmj02.c, lattice.c) and registry.c lists them; the helpers at the end of this
 * header are shared by the types. */
#ifndef MC_SAMPLER_H
#define MC_SAMPLER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/rng.h"
#include "core/spec.h"

enum {
    MC_SAMPLER_MAX_DIM = 31, /* the dimensions of the Sobol' table (sobol.c) */
};
#define MC_SAMPLER_MAX_N (UINT64_C(1) << 32) /* points of one randomization */

typedef enum mc_padding {
    MC_PADDING_GROUPS = 0, /* each group its own randomized sequence, index permuted */
    MC_PADDING_GLOBAL = 1, /* one d-dimensional sequence */
} mc_padding;

/* The dimension layout: n_groups groups of sizes groups[] summing to d. */
typedef struct mc_sampler_layout {
    int d;
    int n_groups;
    int groups[MC_SAMPLER_MAX_DIM];
} mc_sampler_layout;

/* Consecutive pairs over d dimensions (the last group 1-D when d is odd):
 * the layout of an analytic integrand. */
void mc_sampler_layout_pairs(int d, mc_sampler_layout *layout);
/* Groups from a list of sizes; MC_EUSAGE when a size is < 1 or the total
 * exceeds MC_SAMPLER_MAX_DIM. */
mc_status mc_sampler_layout_groups(const int *sizes, int n_groups, mc_sampler_layout *layout,
                                   mc_error *err);

typedef struct mc_sampler mc_sampler;

/* A pseudo-random permutation of [0, n) keyed by a seed: a keyed bijection of
 * [0, 2^ceil(log2 n)) applied until the value falls below n (cycle walking;
 * Black and Rogaway 2002, "Ciphers with arbitrary finite domains"), fewer
 * than two rounds on average, then a rotation by a uniform offset, so that
 * the image of any one i is uniform on [0, n) (to within n / 2^64). */
typedef struct mc_permutation {
    uint64_t n, mask, k0, k1, k2, offset;
    int shift;
} mc_permutation;

void mc_permutation_init(mc_permutation *p, uint64_t n, uint64_t seed);

/* One round: additions, multiplications by odd numbers and right xor-shifts
 * are each invertible modulo 2^bits. */
static inline uint64_t mc_permutation_round(const mc_permutation *p, uint64_t x)
{
    x = (x + p->k0) & p->mask;
    x = (x * p->k1) & p->mask;
    x ^= x >> p->shift;
    x = (x * p->k2) & p->mask;
    x ^= x >> p->shift;
    return x;
}

/* The element at i < n. */
static inline uint64_t mc_permutation_apply(const mc_permutation *p, uint64_t i)
{
    do
        i = mc_permutation_round(p, i);
    while (i >= p->n);
    i += p->offset;
    return i >= p->n ? i - p->n : i;
}

/* One stream: a run of dimensions filled from one randomized sequence. Under
 * padding=global there is one stream of d dimensions; under groups one per
 * group (groups wider than the type's max_stream_dim are split). */
typedef struct mc_sampler_stream {
    int offset;            /* first dimension of the point it writes */
    int dim;
} mc_sampler_stream;

typedef struct mc_sampler_type {
    const char *name;
    const char *summary;
    const mc_param *params;  /* the type's own keys (padding is common), ends with {NULL} */
    int max_stream_dim;      /* dimensions one randomized sequence provides: wider
                              * groups are split, padding=global needs d <= it */
    /* Read the type's keys from spec into *params (freed with free) and append
     * them, canonical, to canonical ("key=value," each). May be NULL. */
    mc_status (*parse)(const mc_spec *spec, void **params, mc_strbuf *canonical, mc_error *err);
    /* Allocate s->state for s->streams (n is not known yet). */
    mc_status (*init)(mc_sampler *s, mc_error *err);
    /* Draw the randomization of every stream for s->n points. */
    void (*randomize)(mc_sampler *s, mc_rng *rng);
    /* Points index[0..count) of stream k into out[i * stride + j], j < dim. */
    void (*fill_stream)(const mc_sampler *s, int k, const uint64_t *index, size_t count,
                        double *out, size_t stride);
    /* Replaces the streams when set: points start..start+count-1 into out. */
    void (*fill)(mc_sampler *s, uint64_t start, size_t count, double *out);
    void (*destroy)(mc_sampler *s); /* frees s->state; may be NULL */
} mc_sampler_type;

extern const mc_sampler_type *const mc_sampler_types[]; /* NULL-terminated */
const mc_sampler_type *mc_sampler_type_find(const char *name);

/* A parsed sampler spec, shared read-only by the threads. */
typedef struct mc_sampler_config {
    const mc_sampler_type *type;
    mc_padding padding;
    void *params;    /* the type's, or NULL */
    char *canonical; /* e.g. "sobol:scramble=owen,padding=groups" */
    char *keys;      /* the same as estimator keys: "sampler=sobol,scramble=owen,padding=groups" */
} mc_sampler_config;

/* The keys every sampler reads (padding). */
extern const mc_param mc_sampler_common_params[];

/* Read the sampler `name` and its keys from spec. `keys_checked` false rejects
 * any key that is neither common nor the type's (a sampler's own spec, name
 * spec->name); true leaves the key check to the caller: an estimator spec such
 * as `uniform:sampler=sobol,scramble=owen` that carries the sampler's keys
 * beside its own (the `sampler` key is the estimator's; mc_sampler_is_key
 * tells the rest apart).
 * Caller frees *out with mc_sampler_config_free (also NULL). */
mc_status mc_sampler_config_parse(const mc_spec *spec, const char *name, bool keys_checked,
                                  mc_sampler_config **out, mc_error *err);
/* The same from spec text such as "sobol:scramble=lms-shift". */
mc_status mc_sampler_config_from_text(const char *text, mc_sampler_config **out, mc_error *err);
void mc_sampler_config_free(mc_sampler_config *cfg);
/* Whether key belongs to a sampler of type t (its own or a common one). */
bool mc_sampler_is_key(const mc_sampler_type *t, const char *key);

/* Instance state. Types read the fields; only sampler.c writes the top part. */
struct mc_sampler {
    const mc_sampler_config *cfg;
    mc_sampler_layout layout;
    int n_streams;
    mc_sampler_stream streams[MC_SAMPLER_MAX_DIM];
    mc_permutation index_perm[MC_SAMPLER_MAX_DIM]; /* per stream (padding=groups) */
    uint64_t n;     /* points of this estimate (set by randomize) */
    mc_rng *rng;    /* the replicate's generator (independent draws from it) */
    uint64_t next;  /* the point after the last one written (independent) */
    void *state;    /* the type's randomization */
};

/* One instance for one layout (caller frees with mc_sampler_free, also NULL).
 * MC_EUSAGE when the layout does not suit the sampler (padding=global beyond
 * its dimensions). */
mc_status mc_sampler_create(const mc_sampler_config *cfg, const mc_sampler_layout *layout,
                            mc_sampler **out, mc_error *err);
void mc_sampler_free(mc_sampler *s);

/* A new randomization for n >= 1 points (n <= 2^32), drawn from rng; rng must
 * outlive the fills (independent keeps drawing from it). */
void mc_sampler_randomize(mc_sampler *s, mc_rng *rng, uint64_t n);
/* Points start..start+count-1 (start + count <= n) into out[count * d], point
 * i at out[(i - start) * d]. `independent` needs consecutive calls (start is
 * where the previous call ended); every other sampler takes any order. */
void mc_sampler_fill(mc_sampler *s, uint64_t start, size_t count, double *out);

/* ---- shared by the sampler types ---- */

/* A 64-bit mix of x (the SplitMix64 finalizer). */
static inline uint64_t mc_sampler_mix(uint64_t x)
{
    return mc_splitmix64(&x);
}

/* A double in [0, 1) from a 64-bit hash. */
static inline double mc_sampler_hash_double(uint64_t h)
{
    return (double)(h >> 11) * 0x1.0p-53;
}

/* Reverse the bits of a 32-bit word. */
static inline uint32_t mc_reverse_bits32(uint32_t x)
{
    x = __builtin_bswap32(x);
    x = ((x & 0x0f0f0f0fu) << 4) | ((x >> 4) & 0x0f0f0f0fu);
    x = ((x & 0x33333333u) << 2) | ((x >> 2) & 0x33333333u);
    return ((x & 0x55555555u) << 1) | ((x >> 1) & 0x55555555u);
}

/* Whether points[i * stride + 0..1], i < n = 2^m, form a (0,m,2)-net: every
 * elementary interval 2^-a x 2^-(m-a), a = 0..m, holds exactly one point.
 * False for n not a power of two; *bad_a (may be NULL) gets the first a that
 * fails, or -1. */
bool mc_sampler_is_02_net(const double *points, uint64_t n, size_t stride, int *bad_a);

/* The 32 direction numbers of Sobol' dimension dim (0-based, below
 * MC_SAMPLER_MAX_DIM), scaled by 2^32: column k of the generator matrix,
 * the first digit in the top bit (sobol.c). */
void mc_sobol_directions(int dim, uint32_t v[32]);
/* The product of a generator matrix (its 32 columns) with an index, by bytes:
 * table[b][x] is the xor of the columns 8b + k for the set bits k of x, so
 * the product is the xor of table[b][byte b of the index] (sobol.c). */
void mc_sobol_tables(const uint32_t columns[32], uint32_t table[4][256]);

#endif
