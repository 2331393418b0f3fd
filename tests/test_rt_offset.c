/* test_rt_offset.c: the robust ray offset of rt.h against its definition.
 *
 * Theory checked (deterministic, bit for bit): Waechter and Binder, "A Fast
 * and Robust Method for Avoiding Self-Intersection" (Ray Tracing Gems, ch. 6,
 * 2019), re-implemented here from the chapter's listing: each float
 * coordinate moves by int(256 n) ulps along the normal component n (its bit
 * pattern, signed by the coordinate's sign), or by n / 65536 within 1/32 of
 * 0. mc_rt_offset(p, n) is that point; mc_rt_offset_both(p, n) gives it and
 * the point for -n in one pass, which must equal mc_rt_offset(p, -n) bit for
 * bit. The points: a dense grid of coordinates across 15 binades (both signs,
 * the origin band's edge at 1/32, and 0, -0), each with unit normals of a
 * Fibonacci sphere and the axis normals with signed zeros. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "integrands/pixel/rt.h"

/* The chapter's offset_ray, one coordinate. */
static float reference_offset(double p, double n)
{
    float pf = (float)p, nf = (float)n;
    if (fabsf(pf) < 1.0f / 32.0f)
        return pf + (1.0f / 65536.0f) * nf;
    int32_t of = (int32_t)(256.0f * nf), bits;
    memcpy(&bits, &pf, sizeof bits);
    bits += pf < 0 ? -of : of;
    float out;
    memcpy(&out, &bits, sizeof out);
    return out;
}

static bool same_bits(const float a[3], const float b[3])
{
    return memcmp(a, b, 3 * sizeof(float)) == 0;
}

int main(void)
{
    /* Coordinates: +- 2^e (1 + i / 8) for e in [-10, 4], the band edge, 0, -0. */
    double coords[2 * 15 * 8 + 6];
    size_t nc = 0;
    for (int e = -10; e <= 4; e++)
        for (int i = 0; i < 8; i++) {
            double x = ldexp(1.0 + i / 8.0, e) + 1e-7 * i;
            coords[nc++] = x;
            coords[nc++] = -x;
        }
    double edge[6] = {1.0 / 32, -1.0 / 32, nextafter(1.0 / 32, 0), -nextafter(1.0 / 32, 0),
                      0.0, -0.0};
    for (int i = 0; i < 6; i++)
        coords[nc++] = edge[i];
    /* Normals: a Fibonacci sphere of 64 and the six axes with signed zeros. */
    mc_vec3 normals[64 + 6];
    size_t nn = 0;
    for (int i = 0; i < 64; i++) {
        double z = 1.0 - (2.0 * i + 1.0) / 64.0, r = sqrt(1.0 - z * z), phi = 2.399963229728653 * i;
        normals[nn++] = mc_vec3_make(r * cos(phi), r * sin(phi), z);
    }
    for (int k = 0; k < 3; k++)
        for (int s = 0; s < 2; s++) {
            double c[3] = {s ? 0.0 : -0.0, s ? -0.0 : 0.0, 0.0};
            c[k] = s ? -1.0 : 1.0;
            normals[nn++] = mc_vec3_make(c[0], c[1], c[2]);
        }
    long cases = 0, wrong_ref = 0, wrong_back = 0, wrong_single = 0;
    for (size_t a = 0; a < nc; a++)
        for (size_t n = 0; n < nn; n++) {
            /* Each point spreads one coordinate over all three axes, rotated. */
            mc_vec3 p = mc_vec3_make(coords[a], coords[(a + 7) % nc], coords[(a + 31) % nc]);
            mc_vec3 m = normals[n];
            float out[3], back[3], single[3], single_back[3];
            mc_rt_offset_both(p, m, out, back);
            mc_rt_offset(p, m, single);
            mc_rt_offset(p, mc_vec3_neg(m), single_back);
            float ref[3] = {reference_offset(p.x, m.x), reference_offset(p.y, m.y),
                            reference_offset(p.z, m.z)};
            float ref_back[3] = {reference_offset(p.x, -m.x), reference_offset(p.y, -m.y),
                                 reference_offset(p.z, -m.z)};
            wrong_ref += !same_bits(out, ref) || !same_bits(single, ref);
            wrong_back += !same_bits(back, ref_back);
            wrong_single += !same_bits(back, single_back);
            cases++;
        }
    check(wrong_ref == 0, "offset along n equals the chapter's, bit for bit: %ld of %ld differ",
          wrong_ref, cases);
    check(wrong_back == 0, "offset_both's back side equals the chapter's for -n: %ld of %ld differ",
          wrong_back, cases);
    check(wrong_single == 0,
          "offset_both's back side equals mc_rt_offset(p, -n): %ld of %ld differ", wrong_single,
          cases);
    return check_summary();
}
