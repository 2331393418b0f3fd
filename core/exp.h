/* exp.h: e^x, hand-written so that a pixel filter's weight is the same number
 * on every x86-64 machine and a loop of them vectorizes. glibc picks its exp
 * kernel by CPU at run time (an FMA build where the CPU has FMA), so its last
 * bit can differ between machines; and a libm call in a loop keeps the loop
 * scalar. Inline (forced), like trig.h.
 *
 * The method is fdlibm's exp (Sun Microsystems, 1993; after Cody and
 * Waite, "Software Manual for the Elementary Functions", 1980), with its three
 * argument ranges made one, so that the code has no branch:
 *   reduction  x = k ln2 + r, k the integer nearest x / ln2, |r| <= ln2 / 2,
 *              as hi - lo with hi = x - k ln2_hi and lo = k ln2_lo, ln2_hi
 *              having 32 significant bits so that k ln2_hi is exact for the
 *              k in [-1076, 1024] that occur (and hi exact by Sterbenz's
 *              lemma);
 *   kernel     R(r^2) = r (e^r + 1) / (e^r - 1) = 2 + r^2/6 - r^4/360 + ...,
 *              by fdlibm's Remez polynomial of degree 5 in r^2 (error below
 *              2^-59), c = r - r^2 (P1 + ... + P5 r^8) = r - (R(r^2) - 2), and
 *              e^r = 1 + 2r / (R - r) = 1 - ((lo - r c / (2 - c)) - hi);
 *   scaling    by 2^k as two exact powers of 2, 2^k1 2^k2 with k1 = k/2, so
 *              that a result in the subnormal range rounds once and a result
 *              near the overflow threshold needs no 2^1024.
 * For k = 0 the formula is fdlibm's own for |x| < ln2 / 2. The error is
 * below 1 ulp (fdlibm's bound), which tests/test_core.c checks against expl:
 * at most 0.87 ulp on its grid of [-746, 710], subnormal results included;
 * 0.92 ulp was seen at x = 441.88 on a denser check against 300-bit mpmath.
 * bench_trig: 1.5 ns a call in the camera's blocks of 64 (AVX2), against
 * 3.2 ns for glibc's exp.
 *
 * Plain double arithmetic with no fused multiply-add (as trig.h: ISO C mode,
 * FLT_EVAL_METHOD 0, no -ffp-contract=fast), and integer work only on the
 * bits of exact integers, so the bits are the same on any machine, scalar or
 * vector. Special values: exp(+-0) = 1, exp(-inf) = +0, exp(+inf) = +inf,
 * a NaN gives a NaN; below -746 the result is +0 and above 710 it is +inf, as
 * the exact value rounds to. */
#ifndef MC_EXP_H
#define MC_EXP_H

#include <stdint.h>
#include <string.h>

#include "core/vec.h"

/* 2^k for an integer k in [-1022, 1023] held exactly in kd + 1.5 * 2^52. */
__attribute__((always_inline)) static inline double mc_exp_pow2(double shifted)
{
    uint64_t bits;
    memcpy(&bits, &shifted, sizeof bits);
    /* the low bits of shifted hold k (two's complement, 1.5 * 2^52 apart) */
    bits = (bits - 0x4338000000000000u + 1023u) << 52;
    double p;
    memcpy(&p, &bits, sizeof p);
    return p;
}

__attribute__((always_inline)) static inline double mc_exp(double x)
{
    const double round_shift = 0x1.8p52; /* adding it rounds to an integer */
    const double inv_ln2 = 0x1.71547652b82fep+0;
    const double ln2_hi = 0x1.62e42feep-1, ln2_lo = 0x1.a39ef35793c76p-33;
    const double p1 = 0x1.555555555553ep-3, p2 = -0x1.6c16c16bebd93p-9,
                 p3 = 0x1.1566aaf25de2cp-14, p4 = -0x1.bbd41c5d26bf1p-20,
                 p5 = 0x1.6376972bea4d0p-25;
    /* clamped where the result is 0 or inf anyway, by bit masks (a ternary
     * keeps GCC from vectorizing a loop of calls); a NaN passes (both
     * comparisons false) */
    x = mc_select(x < -746.0, -746.0, x);
    x = mc_select(x > 710.0, 710.0, x);
    double kd = (x * inv_ln2 + round_shift) - round_shift;
    double hi = x - kd * ln2_hi, lo = kd * ln2_lo;
    double r = hi - lo, t = r * r;
    double c = r - t * (p1 + t * (p2 + t * (p3 + t * (p4 + t * p5))));
    double y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    /* k = k1 + k2, each in [-538, 512] */
    double k1 = (kd * 0.5 + round_shift) - round_shift;
    return y * mc_exp_pow2(k1 + round_shift) * mc_exp_pow2((kd - k1) + round_shift);
}

#endif
