/* trig.h: sine and cosine of an angle given in turns, 2 pi u, hand-written so
 * that a sampled direction is the same number on every x86-64 machine (libm
 * picks its kernel by CPU at run time) and cheaper than a libm call for the
 * warps' azimuths phi = 2 pi u1. Inline (forced), like vec.h: the warps call it
 * once a sample, a call would return the pair through memory, and the latency
 * of the chain is what a sample waits for.
 *
 * Accuracy: within 1 ulp of sin(2 pi u) and cos(2 pi u) of the exact real u
 * (tests/test_core.c measures it against long double over dense grids: at
 * most 0.76 ulp, from the sine kernel near an eighth of a turn; the cosine
 * kernel 0.54), and sin^2 + cos^2 within 2^-51 of 1. Plain double
 * arithmetic with no fused multiply-add, so the bits are the same on any
 * machine under a compiler that keeps ISO C's evaluation: FLT_EVAL_METHOD 0
 * (SSE2 on x86-64) and no contraction into FMA (GCC contracts only in GNU
 * modes or with -ffp-contract=fast; the project builds -std=c17 without
 * -mfma or -ffast-math).
 *
 * The method is the exact reduction of a sinPi-type function (IEEE 754-2008,
 * clause 9.2, recommends sinPi and cosPi): the argument is already a fraction
 * of the period, so no digits of pi are needed.
 *
 * Reduction (exact). k = the integer nearest 4u, r = u - k/4 in [-1/8, 1/8]:
 * 4u is exact (a power of 2), its nearest integer is found by adding and
 * subtracting 1.5 * 2^52 (round to nearest, |4u| < 2^51), and 4u - k is exact
 * (both are multiples of the ulp of 4u and their difference is at most 1/2),
 * so r carries every digit of u (Muller, "Elementary Functions: Algorithms and
 * Implementation", 3rd edition, 2016, ch. 11). Then
 * 2 pi u = k pi/2 + 2 pi r, and the quadrant k mod 4 swaps and negates.
 *
 * Kernels on |x| <= pi/4, x = 2 pi r, as polynomials in r (in z = r^2 by
 * Estrin's scheme, "Organization of Computer Systems", 1960, for a short chain):
 *   sin x = sum_{j=0..8} (-1)^j (2 pi)^(2j+1) r^(2j+1) / (2j+1)!, truncation
 *           below x^19/19! < 2^-62 sin x;
 *   cos x = 1 + sum_{j=1..9} (-1)^j (2 pi)^(2j) r^(2j) / (2j)!, truncation
 *           below x^20/20! < 2^-67 cos x
 * (the series alternate with decreasing terms, so the first omitted term
 * bounds the error). The coefficients are the series' terms rounded to double.
 * The leading terms are most of the result, so they are carried in
 * double-double: 2 pi r and 1 - 2 pi^2 r^2 exactly up to the rounding of the
 * constants' tails, by Dekker's product with Veltkamp's split ("A
 * Floating-Point Technique for Extending the Available Precision", 1971), which
 * needs no fused multiply-add; the final sum rounds once more. What is left is
 * the rounding of the small higher terms: sin within 1 ulp, cos within about
 * 0.6 ulp.
 */
#ifndef MC_TRIG_H
#define MC_TRIG_H

#include <stdint.h>
#include <string.h>

typedef struct mc_sincos {
    double s, c;
} mc_sincos;

/* Veltkamp's split: a = *hi + *lo, each half of at most 26 significant bits. */
static inline void mc_trig_split(double a, double *hi, double *lo)
{
    double t = 134217729.0 * a; /* 2^27 + 1 */
    *hi = t - (t - a);
    *lo = a - *hi;
}

/* {sin(2 pi r), cos(2 pi r)} for |r| <= 1/8 (an angle within pi/4), with no
 * reduction: the concentric disk's pi/4 (y/x) is the turn (y/x)/8, exact. */
__attribute__((always_inline)) static inline mc_sincos mc_sincos_turns_reduced(double r)
{
    /* 2 pi = two_pi + two_pi_tail, and two_pi = two_pi_hi + two_pi_lo with 26
     * and 27 significant bits (Veltkamp's split), so products with a split
     * factor are exact. Likewise c2 = -2 pi^2, the r^2 coefficient of cos. */
    const double two_pi = 0x1.921fb54442d18p+2, two_pi_tail = 0x1.1a62633145c07p-52;
    const double two_pi_hi = 0x1.921fb58000000p+2, two_pi_lo = -0x1.dde9740000000p-25;
    const double c2 = -0x1.3bd3cc9be45dep+4, c2_tail = -0x1.692b71366cc04p-50;
    const double c2_hi = -0x1.3bd3cc8000000p+4, c2_lo = -0x1.be45de0000000p-24;
    /* (-1)^j (2 pi)^(2j+1) / (2j+1)!, j = 1..8, and (-1)^j (2 pi)^(2j) / (2j)!,
     * j = 2..9 */
    const double s3 = -0x1.4abbce625be53p+5, s5 = 0x1.466bc6775aae2p+6,
                 s7 = -0x1.32d2cce62bd86p+6, s9 = 0x1.50783487ee782p+5,
                 s11 = -0x1.e3074fde8871fp+3, s13 = 0x1.e8f434d018d63p+1,
                 s15 = -0x1.6fadb9f155744p-1, s17 = 0x1.aaec32af93359p-4;
    const double c4 = 0x1.03c1f081b5ac4p+6, c6 = -0x1.55d3c7e3cbffap+6,
                 c8 = 0x1.e1f506891babbp+5, c10 = -0x1.a6d1f2a204a8cp+4,
                 c12 = 0x1.f9d38a3763cc3p+2, c14 = -0x1.b6e24f44b128fp+0,
                 c16 = 0x1.20c62c2f2d7f5p-2, c18 = -0x1.2a0c591af8314p-5;

    double rh, rl;
    mc_trig_split(r, &rh, &rl);
    double z = r * r, z2 = z * z, z4 = z2 * z2;

    /* 2 pi r = p + e exactly (Dekker), plus the tail of 2 pi */
    double p = two_pi * r;
    double e = ((two_pi_hi * rh - p) + two_pi_hi * rl + two_pi_lo * rh) + two_pi_lo * rl;
    double sin_poly =
        s3 + z * ((s5 + s7 * z) + z2 * (s9 + s11 * z) + z4 * ((s13 + s15 * z) + z2 * s17));
    double sin_r = p + (e + (two_pi_tail * r + r * z * sin_poly));

    /* r^2 = z + zl exactly, then c2 r^2 = q + qe + ql, and 1 + q = w + wl */
    double zl = ((rh * rh - z) + 2.0 * rh * rl) + rl * rl;
    double zh, zlo;
    mc_trig_split(z, &zh, &zlo);
    double q = c2 * z;
    double qe = ((c2_hi * zh - q) + c2_hi * zlo + c2_lo * zh) + c2_lo * zlo;
    double ql = c2 * zl + c2_tail * z;
    double w = 1.0 + q;
    double wl = (1.0 - w) + q; /* exact: |q| <= pi^2/8 < 1 */
    double cos_poly =
        c4 + z * ((c6 + c8 * z) + z2 * (c10 + c12 * z) + z4 * ((c14 + c16 * z) + z2 * c18));
    double cos_r = w + (wl + (qe + (ql + z2 * cos_poly)));
    return (mc_sincos){sin_r, cos_r};
}

/* {sin(2 pi u), cos(2 pi u)}, for finite u with |u| < 2^49 (the warps pass u
 * in [0, 1]). Exact at multiples of 1/4: sin(2 pi k/4) and cos are 0 or +-1,
 * and a 0 there is +0. */
__attribute__((always_inline)) static inline mc_sincos mc_sincos_turns(double u)
{
    const double round_shift = 0x1.8p52;
    double t = 4.0 * u;
    double k = (t + round_shift) - round_shift;
    mc_sincos k0 = mc_sincos_turns_reduced((t - k) * 0.25);
    /* quadrant q: sin, cos = (s, c), (c, -s), (-s, -c), (-c, s) of the kernel's
     * pair, chosen by bit masks, not by branch, since a random u would
     * mispredict one. Adding +0 makes a zero at a multiple of a quarter turn +0
     * whatever its sign. */
    unsigned q = (unsigned)(int64_t)k & 3u;
    uint64_t sb, cb;
    memcpy(&sb, &k0.s, sizeof sb);
    memcpy(&cb, &k0.c, sizeof cb);
    uint64_t swap = 0u - (uint64_t)(q & 1u);
    uint64_t ab = ((sb & ~swap) | (cb & swap)) ^ ((uint64_t)(q >> 1) << 63);
    uint64_t bb = ((cb & ~swap) | (sb & swap)) ^ ((uint64_t)((q ^ (q >> 1)) & 1u) << 63);
    mc_sincos out;
    memcpy(&out.s, &ab, sizeof ab);
    memcpy(&out.c, &bb, sizeof bb);
    out.s += 0.0;
    out.c += 0.0;
    return out;
}

#endif
