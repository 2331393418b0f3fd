/* rng.c: seeding and bulk generation for xoshiro256+ (rng.h). */
#include "rng.h"

#include <string.h>

/* MC_RNG_LANES interleaved xoshiro256+ generators, one vector per state
 * word, so that one step of all lanes is one vector operation per word
 * (GCC and Clang vector extensions; built for AVX2 and for the baseline,
 * chosen at load time). The 53-bit integer becomes a double exactly, as
 * two 32-bit halves through the 2^52 exponent trick: hi 2^32 + lo < 2^53 is
 * representable, so every machine gets the same doubles as the scalar
 * (double)(x >> 11) * 2^-53. */
enum { LANES = MC_RNG_LANES };

#if defined(__GNUC__)
/* Two vectors of four lanes: two independent chains keep the vector units
 * busy while each waits on its own step. */
typedef uint64_t vec_u64 __attribute__((vector_size(32)));
typedef double vec_f64 __attribute__((vector_size(32)));
_Static_assert(LANES == 8, "two vectors of four lanes");

typedef struct vec_state {
    vec_u64 s0, s1, s2, s3;
} vec_state;

#define XOSHIRO_STEP(v, result)                                                                    \
    do {                                                                                           \
        result = v.s0 + v.s3;                                                                      \
        vec_u64 t = v.s1 << 17;                                                                    \
        v.s2 ^= v.s0;                                                                              \
        v.s3 ^= v.s1;                                                                              \
        v.s1 ^= v.s2;                                                                              \
        v.s0 ^= v.s3;                                                                              \
        v.s2 ^= t;                                                                                 \
        v.s3 = (v.s3 << 45) | (v.s3 >> 19);                                                        \
    } while (0)

#define TO_UNIT(x, out)                                                                            \
    do {                                                                                           \
        vec_u64 hi_bits = ((x) >> 43) | two52_bits, lo_bits = (((x) >> 11) & low32) | two52_bits; \
        vec_f64 hi, lo;                                                                            \
        memcpy(&hi, &hi_bits, sizeof hi);                                                          \
        memcpy(&lo, &lo_bits, sizeof lo);                                                          \
        out = ((hi - two52) * 0x1.0p32 + (lo - two52)) * 0x1.0p-53;                                \
    } while (0)

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void fill_lanes(uint64_t (*s)[LANES], double *u, size_t blocks)
{
    const vec_u64 two52_bits = (vec_u64){0} + 0x4330000000000000ull;
    const vec_u64 low32 = (vec_u64){0} + 0xffffffffull;
    const vec_f64 two52 = (vec_f64){0} + 0x1.0p52;
    vec_state a, b;
    memcpy(&a.s0, s[0], 32);
    memcpy(&b.s0, s[0] + 4, 32);
    memcpy(&a.s1, s[1], 32);
    memcpy(&b.s1, s[1] + 4, 32);
    memcpy(&a.s2, s[2], 32);
    memcpy(&b.s2, s[2] + 4, 32);
    memcpy(&a.s3, s[3], 32);
    memcpy(&b.s3, s[3] + 4, 32);
    for (size_t k = 0; k < blocks; k++, u += LANES) {
        vec_u64 ra, rb;
        XOSHIRO_STEP(a, ra);
        XOSHIRO_STEP(b, rb);
        vec_f64 va, vb;
        TO_UNIT(ra, va);
        TO_UNIT(rb, vb);
        memcpy(u, &va, sizeof va);
        memcpy(u + 4, &vb, sizeof vb);
    }
}
#else
static void fill_lanes(uint64_t (*s)[LANES], double *u, size_t blocks)
{
    for (size_t b = 0; b < blocks; b++, u += LANES)
        for (int l = 0; l < LANES; l++) {
            uint64_t result = s[0][l] + s[3][l];
            uint64_t t = s[1][l] << 17;
            s[2][l] ^= s[0][l];
            s[3][l] ^= s[1][l];
            s[1][l] ^= s[2][l];
            s[0][l] ^= s[3][l];
            s[2][l] ^= t;
            s[3][l] = mc_rotl64(s[3][l], 45);
            u[l] = (double)(result >> 11) * 0x1.0p-53;
        }
}
#endif

void mc_rng_fill(mc_rng *r, double *u, size_t count)
{
    if (count < MC_RNG_LANES_FROM) {
        mc_rng local = *r; /* a local copy lets the compiler keep the state in registers */
        for (size_t i = 0; i < count; i++)
            u[i] = mc_rng_double(&local);
        *r = local;
        return;
    }
    /* Lane l starts from SplitMix64 of the l-th next output of r. */
    uint64_t s[4][LANES];
    for (int l = 0; l < LANES; l++) {
        mc_rng lane;
        mc_rng_seed(&lane, mc_rng_next(r));
        for (int w = 0; w < 4; w++)
            s[w][l] = lane.s[w];
    }
    size_t blocks = count / LANES, done = blocks * LANES;
    fill_lanes(s, u, blocks);
    /* The tail: numbers done .. count - 1 continue the plain stream of r. */
    for (size_t i = done; i < count; i++)
        u[i] = mc_rng_double(r);
}

void mc_rng_seed(mc_rng *r, uint64_t key)
{
    uint64_t sm = key;
    for (int i = 0; i < 4; i++)
        r->s[i] = mc_splitmix64(&sm);
    /* SplitMix64 outputs are a bijection of distinct counters, so four of them
     * are never all zero; the all-zero state is the one xoshiro must avoid. */
}

uint64_t mc_hash_string(const char *s, uint64_t h)
{
    h ^= 0xcbf29ce484222325ull;
    for (; *s; s++) {
        h ^= (unsigned char)*s;
        h *= 0x100000001b3ull;
    }
    return mc_splitmix64(&h);
}

uint64_t mc_rng_cell_hash(uint64_t base_seed, const char *cell)
{
    uint64_t key = base_seed;
    uint64_t h = mc_splitmix64(&key);
    return mc_hash_string(cell, h);
}

void mc_rng_for_cell(mc_rng *r, uint64_t cell_hash, uint64_t item, uint64_t replicate,
                     uint64_t stream)
{
    uint64_t h = cell_hash;
    if (item) {
        h ^= item * 0x9fb21c651e98df25ull;
        h = mc_splitmix64(&h);
    }
    h ^= replicate * 0xd1b54a32d192ed03ull;
    h = mc_splitmix64(&h);
    h ^= stream * 0x8cb92ba72f3d8dd7ull;
    mc_rng_seed(r, mc_splitmix64(&h));
}

void mc_rng_for_replicate(mc_rng *r, uint64_t base_seed, const char *cell, uint64_t replicate,
                          uint64_t stream)
{
    mc_rng_for_cell(r, mc_rng_cell_hash(base_seed, cell), 0, replicate, stream);
}
