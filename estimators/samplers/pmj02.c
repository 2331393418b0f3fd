/* pmj02.c: a progressive (0,2) sequence drawn as a stochastic process.
 *
 * Progressive multi-jittered (0,2) sequences (Christensen, Kensler and
 * Kilpatrick 2018, "Progressive Multi-Jittered Sample Sequences", EGSR) are
 * 2-D sequences whose every prefix of 2^m points has one point in each
 * elementary interval of area 2^-m (a (0,m,2)-net: every 2^a x 2^(m-a) grid,
 * the jittered grid and both Latin-hypercube strips among them). Helmer,
 * Christensen and Kensler (2021, "Stochastic Generation of (t, s) Sample
 * Sequences", EGSR) observe that Owen scrambling of a (0,2) sequence is such a
 * process: the first k digits of a new point repeat those of the earlier
 * point it shares them with, the next digit is forced into the empty half,
 * and the digits below every occupied cell are free random choices. This file
 * draws that process exactly, without a hash: for n points, m = ceil(log2 n),
 * one random flip per node of the binary tree of digit prefixes of depth < m
 * (2^m - 1 coin flips per dimension, drawn from the replicate's generator at
 * each randomization) applied to the Sobol' (0,2) pair (van der Corput and
 * Sobol's second dimension, sobol.c), and a uniform position below depth m
 * (each point has a cell of its own there). That is a fully random nested
 * uniform scramble (Owen 1995), where `sobol` uses a hash for the flips; the
 * candidate search of Christensen et al. is not implemented.
 *
 * Padding: groups, or global for d <= 2 (it is a 2-D sequence; under global
 * the index is not permuted, so every prefix of 2^k points is a net, the
 * progressive property). Under groups a group of three is a 2-D
 * stream and a 1-D stream (the first coordinate, a scrambled (0,1) sequence),
 * each randomized and index-permuted on its own. Theory: as Owen-scrambled
 * nets, variance O(n^-3 log n) for smooth 2-D f and O(n^-3/2) across a
 * discontinuity at n = 2^m; other n use the first n points (unbiased, rate not
 * guaranteed). Space: 2^m bits per dimension. */
#include "estimators/samplers/sampler.h"

#include <stdlib.h>
#include <string.h>

static const mc_param pmj02_params[] = {{NULL, NULL, NULL, NULL}};

typedef struct pmj02_coord {
    uint64_t *flips; /* bit `node` for node = 2^depth + prefix, depth < m */
    uint64_t tail_seed;
} pmj02_coord;

typedef struct pmj02_state {
    uint32_t table[2][4][256]; /* the generator's columns per byte of the index */
    int depth;         /* m */
    size_t words;      /* allocated words of each flips array */
    pmj02_coord coords[];
} pmj02_state;

static mc_status pmj02_init(mc_sampler *s, mc_error *err)
{
    pmj02_state *st = calloc(1, sizeof *st + (size_t)s->layout.d * sizeof(pmj02_coord));
    if (!st)
        return mc_error_set(err, MC_EIO, "out of memory");
    for (int j = 0; j < 2; j++) {
        uint32_t v[32];
        mc_sobol_directions(j, v);
        mc_sobol_tables(v, st->table[j]);
    }
    s->state = st;
    return MC_OK;
}

static void pmj02_randomize(mc_sampler *s, mc_rng *rng)
{
    pmj02_state *st = s->state;
    st->depth = s->n <= 1 ? 0 : 64 - __builtin_clzll(s->n - 1);
    size_t words = ((size_t)1 << st->depth) / 64 + 1;
    for (int c = 0; c < s->layout.d; c++) {
        pmj02_coord *co = &st->coords[c];
        if (words > st->words) {
            uint64_t *grown = realloc(co->flips, words * sizeof *grown);
            if (!grown)
                abort(); /* a few bits per point: only an absurd n gets here */
            co->flips = grown;
        }
        for (size_t w = 0; w < words; w++)
            co->flips[w] = mc_rng_next(rng);
        co->tail_seed = mc_rng_next(rng);
    }
    if (words > st->words)
        st->words = words;
}

static double scrambled(const pmj02_state *st, const pmj02_coord *co, int j, uint64_t index)
{
    uint32_t a = (uint32_t)index;
    uint32_t y = st->table[j][0][a & 255] ^ st->table[j][1][(a >> 8) & 255] ^
                 st->table[j][2][(a >> 16) & 255] ^ st->table[j][3][a >> 24];
    uint32_t digits = 0;
    for (int r = 0; r < st->depth; r++) {
        uint32_t node = (UINT32_C(1) << r) | (r ? y >> (32 - r) : 0);
        uint32_t flip = (uint32_t)(co->flips[node >> 6] >> (node & 63)) & 1;
        digits |= (((y >> (31 - r)) & 1) ^ flip) << (31 - r);
    }
    double cell = 0x1.0p-32 * (double)(UINT64_C(1) << (32 - st->depth));
    double tail = mc_sampler_hash_double(mc_sampler_mix(co->tail_seed ^ index));
    double u = (double)digits * 0x1.0p-32 + tail * cell;
    return u < 1.0 ? u : 0x1.fffffffffffffp-1;
}

static void pmj02_fill_stream(const mc_sampler *s, int k, const uint64_t *index, size_t count,
                              double *out, size_t stride)
{
    const pmj02_state *st = s->state;
    const mc_sampler_stream *sm = &s->streams[k];
    for (size_t i = 0; i < count; i++)
        for (int j = 0; j < sm->dim; j++)
            out[i * stride + (size_t)j] =
                scrambled(st, &st->coords[sm->offset + j], j, index[i]);
}

static void pmj02_destroy(mc_sampler *s)
{
    pmj02_state *st = s->state;
    if (!st)
        return;
    for (int c = 0; c < s->layout.d; c++)
        free(st->coords[c].flips);
    free(st);
}

const mc_sampler_type mc_sampler_pmj02 = {
    .name = "pmj02",
    .summary = "progressive (0,2) sequence: a fully random Owen tree over the Sobol' pair",
    .params = pmj02_params,
    .max_stream_dim = 2,
    .init = pmj02_init,
    .randomize = pmj02_randomize,
    .fill_stream = pmj02_fill_stream,
    .destroy = pmj02_destroy,
};
