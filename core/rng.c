/* rng.c: seeding and bulk generation for xoshiro256+ (rng.h). */
#include "rng.h"

#include <string.h>

/* MC_RNG_LANES interleaved xoshiro256+ generators, one vector per state
 * word, so that one step of all lanes is one vector operation per word
 * (GCC and Clang vector extensions; built for AVX-512, AVX2 and the
 * baseline, chosen at run time). The 53-bit integer becomes a double
 * exactly (AVX-512DQ converts it directly; AVX2 and the baseline, which
 * cannot, as two 32-bit halves through the 2^52 exponent trick: hi 2^32 + lo
 * < 2^53 is representable), so every machine gets the same doubles as the
 * scalar (double)(x >> 11) * 2^-53. */
enum { LANES = MC_RNG_LANES };

#if defined(__GNUC__)
typedef uint64_t vec4_u64 __attribute__((vector_size(32)));
typedef double vec4_f64 __attribute__((vector_size(32)));
typedef uint64_t vec8_u64 __attribute__((vector_size(64)));
typedef double vec8_f64 __attribute__((vector_size(64)));
_Static_assert(LANES == 8, "two vectors of four lanes, or one of eight");

/* Word w of the state mc_rng_seed makes from key, lane by lane: SplitMix64
 * of key + (w + 1) 0x9e3779b97f4a7c15. */
#define SEED_WORD(key, w, out)                                                                     \
    do {                                                                                           \
        __typeof__(key) z = (key) + (uint64_t)((w) + 1) * 0x9e3779b97f4a7c15ull;                   \
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;                                               \
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;                                               \
        out = z ^ (z >> 31);                                                                       \
    } while (0)

#define SEED(v, key)                                                                               \
    do {                                                                                           \
        SEED_WORD(key, 0, v.s0);                                                                   \
        SEED_WORD(key, 1, v.s1);                                                                   \
        SEED_WORD(key, 2, v.s2);                                                                   \
        SEED_WORD(key, 3, v.s3);                                                                   \
    } while (0)

#define XOSHIRO_STEP(v, result)                                                                    \
    do {                                                                                           \
        result = v.s0 + v.s3;                                                                      \
        __typeof__(result) t = v.s1 << 17;                                                         \
        v.s2 ^= v.s0;                                                                              \
        v.s3 ^= v.s1;                                                                              \
        v.s1 ^= v.s2;                                                                              \
        v.s0 ^= v.s3;                                                                              \
        v.s2 ^= t;                                                                                 \
        v.s3 = (v.s3 << 45) | (v.s3 >> 19);                                                        \
    } while (0)

/* (x >> 11) 2^-53 exactly, from two 32-bit halves; two52_bits, low32 and
 * two52 are vectors of the constants. */
#define TO_UNIT(x, out)                                                                            \
    do {                                                                                           \
        __typeof__(x) hi_bits = ((x) >> 43) | two52_bits;                                          \
        __typeof__(x) lo_bits = (((x) >> 11) & low32) | two52_bits;                                \
        __typeof__(out) hi, lo;                                                                    \
        memcpy(&hi, &hi_bits, sizeof hi);                                                          \
        memcpy(&lo, &lo_bits, sizeof lo);                                                          \
        out = ((hi - two52) * 0x1.0p32 + (lo - two52)) * 0x1.0p-53;                                \
    } while (0)

typedef struct lanes4 {
    vec4_u64 s0, s1, s2, s3;
} lanes4;

/* Lane l seeded as mc_rng_seed(keys[l]) seeds a generator, then blocks steps
 * of every lane, lane l's j-th double into u[j * LANES + l]. Two vectors of
 * four lanes: two independent chains keep the vector units busy while each
 * waits on its own step. */
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void fill_lanes_pairs(const uint64_t *keys, double *u, size_t blocks)
{
    const vec4_u64 two52_bits = (vec4_u64){0} + 0x4330000000000000ull;
    const vec4_u64 low32 = (vec4_u64){0} + 0xffffffffull;
    const vec4_f64 two52 = (vec4_f64){0} + 0x1.0p52;
    vec4_u64 key_a, key_b;
    memcpy(&key_a, keys, sizeof key_a);
    memcpy(&key_b, keys + 4, sizeof key_b);
    lanes4 a, b;
    SEED(a, key_a);
    SEED(b, key_b);
    for (size_t k = 0; k < blocks; k++, u += LANES) {
        vec4_u64 ra, rb;
        XOSHIRO_STEP(a, ra);
        XOSHIRO_STEP(b, rb);
        vec4_f64 va, vb;
        TO_UNIT(ra, va);
        TO_UNIT(rb, vb);
        memcpy(u, &va, sizeof va);
        memcpy(u + 4, &vb, sizeof vb);
    }
}

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
typedef struct lanes8 {
    vec8_u64 s0, s1, s2, s3;
} lanes8;

/* The same with AVX-512: the eight lanes in one register, a rotate
 * instruction, and a 64-bit multiply for the seeding. */
__attribute__((target("avx512f,avx512dq"))) static void fill_lanes_avx512(const uint64_t *keys,
                                                                          double *u, size_t blocks)
{
    vec8_u64 key;
    memcpy(&key, keys, sizeof key);
    lanes8 a;
    SEED(a, key);
    for (size_t k = 0; k < blocks; k++, u += LANES) {
        vec8_u64 r;
        XOSHIRO_STEP(a, r);
        /* AVX-512DQ converts 64-bit integers itself (vcvtuqq2pd), exactly
         * below 2^53: the scalar (double)(x >> 11) 2^-53 in one instruction */
        vec8_f64 v = __builtin_convertvector(r >> 11, vec8_f64) * 0x1.0p-53;
        memcpy(u, &v, sizeof v);
    }
}
#endif

static void fill_lanes(const uint64_t *keys, double *u, size_t blocks)
{
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__clang__)
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) {
        fill_lanes_avx512(keys, u, blocks);
        return;
    }
#endif
    fill_lanes_pairs(keys, u, blocks);
}
#else
static void fill_lanes(const uint64_t *keys, double *u, size_t blocks)
{
    mc_rng lanes[LANES];
    for (int l = 0; l < LANES; l++)
        mc_rng_seed(&lanes[l], keys[l]);
    for (size_t b = 0; b < blocks; b++, u += LANES)
        for (int l = 0; l < LANES; l++)
            u[l] = mc_rng_double(&lanes[l]);
}
#endif

/* From MC_RNG_LANES_FROM numbers on: the lanes, then the tail. Kept out of
 * line so that the short fill below needs no stack frame. */
__attribute__((noinline)) static void fill_long(mc_rng *r, double *u, size_t count)
{
    /* Lane l starts from SplitMix64 of the l-th next output of r. */
    uint64_t keys[LANES];
    for (int l = 0; l < LANES; l++)
        keys[l] = mc_rng_next(r);
    size_t blocks = count / LANES, done = blocks * LANES;
    fill_lanes(keys, u, blocks);
    /* The tail: numbers done .. count - 1 continue the plain stream of r. */
    for (size_t i = done; i < count; i++)
        u[i] = mc_rng_double(r);
}

void mc_rng_fill(mc_rng *r, double *u, size_t count)
{
    if (count >= MC_RNG_LANES_FROM) {
        fill_long(r, u, count);
        return;
    }
    mc_rng local = *r; /* a local copy lets the compiler keep the state in registers */
#pragma GCC unroll 4
    for (size_t i = 0; i < count; i++)
        u[i] = mc_rng_double(&local);
    *r = local;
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
