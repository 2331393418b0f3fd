/* rng.c: seeding and bulk generation for xoshiro256+ (rng.h). */
#include "rng.h"

void mc_rng_fill(mc_rng *r, double *u, size_t count)
{
    mc_rng local = *r; /* a local copy lets the compiler keep the state in registers */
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
