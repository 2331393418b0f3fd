/* sobol.c: the Sobol' sequence (Sobol' 1967, "On the distribution of points in
 * a cube and the approximate evaluation of integrals") in base 2 with the
 * direction numbers of Joe and Kuo (2008, "Constructing Sobol sequences with
 * better two-dimensional projections", SIAM J. Sci. Comput. 30, 2635-2654):
 * their table new-joe-kuo-6.21201, whose lines d = 2..31 (degree s, the
 * polynomial's coefficient bits a, the initial m_1..m_s) are typed in below;
 * dimension 1 is the van der Corput sequence. Direction numbers
 * v_k = m_k / 2^k follow the recurrence
 *   m_k = 2 a_1 m_{k-1} xor 2^2 a_2 m_{k-2} xor ... xor 2^s m_{k-s} xor m_{k-s},
 * and point i is the xor of the v_k for the set bits k of i (natural order).
 *
 * Randomizations (key scramble):
 *  - owen (default): nested uniform scrambling (Owen 1995, "Randomly permuted
 *    (t,m,s)-nets and (t,s)-sequences") by hashing: in bit-reversed form, where
 *    the first digit is bit 0, x += seed; x ^= x * c for four even constants
 *    flips each digit by a function of the digits before it only, the
 *    Laine-Karras permutation with Burley's constants (Laine and Karras 2011,
 *    "Stratified sampling for stochastic transparency"; Burley 2020, "Practical
 *    Hash-based Owen Scrambling", JCGT 9(4)). Variance O(n^-3 (log n)^(s-1))
 *    for smooth f at n = 2^m (Owen 1997, "Scrambled net variance for integrals
 *    of smooth functions"), O(n^-3/2) across a 2-D discontinuity.
 *  - lms-shift: a random lower-triangular binary matrix times the generator
 *    matrices, then a random digital shift (Matousek 1998, "On the L2-
 *    discrepancy for anchored boxes"; scipy.stats.qmc.Sobol's scramble). Keeps
 *    the nets, each point uniform; the n^-3 rate is not guaranteed.
 *  - none: the deterministic points (biased; for looking at them).
 *
 * Digits are kept to 32 bits (points are multiples of 2^-32). The (0,2)
 * property of dimensions 1 and 2 makes every group of two a (0,m,2)-net at
 * n = 2^m. At other n the first n points are used: still unbiased under owen
 * and lms-shift (each point is uniform), the rate is not guaranteed. */
#include "estimators/samplers/sampler.h"

#include <stdlib.h>
#include <string.h>

enum { BITS = 32 };
typedef enum scramble { SCRAMBLE_OWEN, SCRAMBLE_LMS_SHIFT, SCRAMBLE_NONE } scramble;
static const char *const scramble_names[] = {"owen", "lms-shift", "none", NULL};

static const mc_param sobol_params[] = {
    {"scramble", "name", "owen",
     "owen (nested uniform by hashing), lms-shift (linear matrix + digital shift), none"},
    {NULL, NULL, NULL, NULL},
};

/* new-joe-kuo-6.21201, lines d = 2..31: s, a, m_1..m_s. */
static const struct {
    unsigned char s, a;
    unsigned char m[7];
} joe_kuo[MC_SAMPLER_MAX_DIM - 1] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
    {6, 19, {1, 1, 1, 15, 7, 5}},
    {6, 22, {1, 3, 1, 15, 13, 25}},
    {6, 25, {1, 1, 5, 5, 19, 61}},
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},
    {7, 7, {1, 1, 3, 13, 7, 35, 63}},
    {7, 8, {1, 3, 5, 9, 1, 25, 53}},
    {7, 14, {1, 3, 1, 13, 9, 35, 107}},
    {7, 19, {1, 3, 1, 5, 27, 61, 31}},
    {7, 21, {1, 1, 5, 11, 19, 41, 61}},
    {7, 28, {1, 3, 5, 3, 3, 13, 69}},
    {7, 31, {1, 1, 7, 13, 1, 19, 1}},
    {7, 32, {1, 3, 7, 5, 13, 19, 59}},
    {7, 37, {1, 1, 3, 9, 25, 29, 41}},
    {7, 41, {1, 3, 5, 13, 23, 1, 55}},
};

void mc_sobol_directions(int dim, uint32_t v[32])
{
    if (dim == 0) {
        for (int k = 0; k < BITS; k++)
            v[k] = UINT32_C(1) << (BITS - 1 - k);
        return;
    }
    unsigned s = joe_kuo[dim - 1].s, a = joe_kuo[dim - 1].a;
    for (unsigned k = 0; k < BITS; k++) {
        if (k < s) {
            v[k] = (uint32_t)joe_kuo[dim - 1].m[k] << (BITS - 1 - k);
            continue;
        }
        v[k] = v[k - s] ^ (v[k - s] >> s);
        for (unsigned l = 1; l < s; l++)
            if ((a >> (s - 1 - l)) & 1)
                v[k] ^= v[k - l];
    }
}

void mc_sobol_tables(const uint32_t columns[32], uint32_t table[4][256])
{
    for (int b = 0; b < 4; b++) {
        table[b][0] = 0;
        for (unsigned x = 1; x < 256; x++)
            table[b][x] = table[b][x & (x - 1)] ^ columns[8 * b + __builtin_ctz(x)];
    }
}

/* One coordinate (a dimension of one stream): the generator's columns in
 * tables of 256 per byte of the index, and the scramble's seed. */
typedef struct sobol_coord {
    uint32_t table[4][256];
    uint32_t seed;
} sobol_coord;

typedef struct sobol_state {
    int index_bytes; /* bytes of the largest index, at least 2 */
    sobol_coord coords[];
} sobol_state;

static mc_status sobol_parse(const mc_spec *spec, void **params, mc_strbuf *canonical,
                             mc_error *err)
{
    const char *name;
    mc_status s = mc_spec_word(spec, "scramble", "owen", scramble_names, &name, err);
    if (s)
        return s;
    scramble *p = malloc(sizeof *p);
    if (!p)
        return mc_error_set(err, MC_EIO, "out of memory");
    for (*p = SCRAMBLE_OWEN; strcmp(scramble_names[*p], name); (*p)++)
        ;
    *params = p;
    mc_strbuf_printf(canonical, "scramble=%s,", name);
    return MC_OK;
}

static mc_status sobol_init(mc_sampler *s, mc_error *err)
{
    s->state = calloc(1, sizeof(sobol_state) + (size_t)s->layout.d * sizeof(sobol_coord));
    return s->state ? MC_OK : mc_error_set(err, MC_EIO, "out of memory");
}

static uint32_t parity32(uint32_t x) { return (uint32_t)__builtin_parity(x); }

static void sobol_randomize(mc_sampler *s, mc_rng *rng)
{
    sobol_state *st = s->state;
    scramble kind = *(const scramble *)s->cfg->params;
    int bits = s->n <= 1 ? 1 : 64 - __builtin_clzll(s->n - 1);
    st->index_bytes = bits <= 16 ? 2 : 4;
    for (int k = 0; k < s->n_streams; k++)
        for (int j = 0; j < s->streams[k].dim; j++) {
            sobol_coord *c = &st->coords[s->streams[k].offset + j];
            uint32_t v[BITS], w[BITS];
            mc_sobol_directions(j, v);
            uint32_t shift = 0;
            if (kind == SCRAMBLE_LMS_SHIFT) {
                /* Row r of L: the diagonal bit and random bits above it (the
                 * digits before digit r); w = L v column by column. */
                uint32_t rows[BITS];
                for (int r = 0; r < BITS; r++) {
                    uint32_t above = r == 0 ? 0 : ~((UINT32_C(1) << (BITS - r)) - 1);
                    rows[r] = (UINT32_C(1) << (BITS - 1 - r)) | ((uint32_t)mc_rng_next(rng) & above);
                }
                for (int col = 0; col < BITS; col++) {
                    w[col] = 0;
                    for (int r = 0; r < BITS; r++)
                        w[col] |= parity32(v[col] & rows[r]) << (BITS - 1 - r);
                }
                shift = (uint32_t)(mc_rng_next(rng) >> 32);
            } else {
                memcpy(w, v, sizeof w);
            }
            if (kind == SCRAMBLE_OWEN) {
                for (int col = 0; col < BITS; col++)
                    w[col] = mc_reverse_bits32(w[col]);
                c->seed = (uint32_t)(mc_rng_next(rng) >> 32);
            }
            mc_sobol_tables(w, c->table);
            for (unsigned x = 0; x < 256; x++)
                c->table[0][x] ^= shift;
        }
}

/* The Laine-Karras permutation with Burley's constants (bit-reversed form). */
static inline uint32_t owen_hash(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

/* One coordinate of count points, column by column; inlined with constant
 * owen and bytes, so each combination is its own loop. */
static inline void sobol_column(const sobol_coord *c, const uint64_t *index, size_t count,
                                double *out, size_t stride, bool owen, int bytes)
{
    for (size_t i = 0; i < count; i++) {
        uint32_t a = (uint32_t)index[i];
        uint32_t v = c->table[0][a & 255] ^ c->table[1][(a >> 8) & 255];
        if (bytes > 2)
            v ^= c->table[2][(a >> 16) & 255] ^ c->table[3][a >> 24];
        if (owen)
            v = mc_reverse_bits32(owen_hash(v, c->seed));
        out[i * stride] = (double)v * 0x1.0p-32;
    }
}

static void sobol_fill_stream(const mc_sampler *s, int k, const uint64_t *index, size_t count,
                              double *out, size_t stride)
{
    const sobol_state *st = s->state;
    const sobol_coord *coords = &st->coords[s->streams[k].offset];
    bool owen = *(const scramble *)s->cfg->params == SCRAMBLE_OWEN;
    bool wide = st->index_bytes > 2;
    for (int j = 0; j < s->streams[k].dim; j++) {
        if (owen && !wide)
            sobol_column(&coords[j], index, count, out + j, stride, true, 2);
        else if (owen)
            sobol_column(&coords[j], index, count, out + j, stride, true, 4);
        else if (!wide)
            sobol_column(&coords[j], index, count, out + j, stride, false, 2);
        else
            sobol_column(&coords[j], index, count, out + j, stride, false, 4);
    }
}

static void sobol_destroy(mc_sampler *s) { free(s->state); }

const mc_sampler_type mc_sampler_sobol = {
    .name = "sobol",
    .summary = "Sobol' (Joe-Kuo 2008 directions), Owen-scrambled by hashing (Burley 2020)",
    .params = sobol_params,
    .max_stream_dim = MC_SAMPLER_MAX_DIM,
    .parse = sobol_parse,
    .init = sobol_init,
    .randomize = sobol_randomize,
    .fill_stream = sobol_fill_stream,
    .destroy = sobol_destroy,
};
