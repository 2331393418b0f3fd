/* vec.h: small 3-D vector math in double, inline. */
#ifndef MC_VEC_H
#define MC_VEC_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

typedef struct mc_vec3 {
    double x, y, z;
} mc_vec3;

static inline mc_vec3 mc_vec3_make(double x, double y, double z) { return (mc_vec3){x, y, z}; }
static inline mc_vec3 mc_vec3_add(mc_vec3 a, mc_vec3 b) { return (mc_vec3){a.x + b.x, a.y + b.y, a.z + b.z}; }
static inline mc_vec3 mc_vec3_sub(mc_vec3 a, mc_vec3 b) { return (mc_vec3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static inline mc_vec3 mc_vec3_scale(mc_vec3 a, double s) { return (mc_vec3){a.x * s, a.y * s, a.z * s}; }
static inline mc_vec3 mc_vec3_neg(mc_vec3 a) { return (mc_vec3){-a.x, -a.y, -a.z}; }
static inline double mc_vec3_dot(mc_vec3 a, mc_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline mc_vec3 mc_vec3_cross(mc_vec3 a, mc_vec3 b)
{
    return (mc_vec3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
static inline double mc_vec3_length(mc_vec3 a) { return sqrt(mc_vec3_dot(a, a)); }
/* a / |a|; the zero vector stays zero. */
static inline mc_vec3 mc_vec3_normalize(mc_vec3 a)
{
    double len = mc_vec3_length(a);
    return len > 0 ? mc_vec3_scale(a, 1.0 / len) : a;
}
/* a*x + b*y + c*z: a direction given in the frame (a, b, c). */
static inline mc_vec3 mc_vec3_combine(mc_vec3 a, double x, mc_vec3 b, double y, mc_vec3 c, double z)
{
    return (mc_vec3){a.x * x + b.x * y + c.x * z, a.y * x + b.y * y + c.y * z,
                     a.z * x + b.z * y + c.z * z};
}

/* sqrt and acos that clamp their argument to the domain, as pbrt's SafeSqrt and
 * SafeACos: rounding can push 1 - x*x below 0 or a cosine past 1. */
static inline double mc_safe_sqrt(double x) { return sqrt(x > 0 ? x : 0); }
static inline double mc_safe_acos(double x) { return acos(x < -1 ? -1 : (x > 1 ? 1 : x)); }
/* c ? a : b by bit masks, not by branch, for a condition that is a coin flip
 * (a random sample's), which a branch would mispredict: GCC makes a ternary
 * of doubles a branch where its arms are computed apart. A loop of them
 * vectorizes under AVX2 (GCC 12; not with SSE2's blends). */
static inline double mc_select(bool c, double a, double b)
{
    uint64_t ab, bb, mask = 0u - (uint64_t)c;
    memcpy(&ab, &a, sizeof ab);
    memcpy(&bb, &b, sizeof bb);
    uint64_t rb = (ab & mask) | (bb & ~mask);
    double r;
    memcpy(&r, &rb, sizeof r);
    return r;
}
static inline double mc_clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }
/* The largest double below 1 (pbrt's OneMinusEpsilon), and fmin(x, it)
 * without the libm call (GCC does not inline fmin on x86-64 for its NaN rule;
 * a NaN x gives MC_ONE_MINUS_EPSILON here too, as fmin does). */
#define MC_ONE_MINUS_EPSILON 0x1.fffffffffffffp-1
static inline double mc_below_one(double x)
{
    return x < MC_ONE_MINUS_EPSILON ? x : MC_ONE_MINUS_EPSILON;
}

#endif
