/* analytic_common.h: pieces the analytic families share (private to
 * integrands/analytic/): the Genz parameter block, the hemisphere techniques,
 * and small bookkeeping for create().
 *
 * Genz families (Genz 1984, "Testing multidimensional integration routines"):
 * parameters d (1..10), a (difficulty) and u (shift), scalars broadcast to
 * vectors; the canonical spec is `name:d=D,a=A,u=U` with A and U written as one
 * number when all items are equal. The inner domain is [0,1)^d with technique 0
 * uniform (mc_technique_unit_cube).
 *
 * Hemisphere techniques: directions about +z, x = (x, y, z) a unit vector, pdfs
 * per steradian (the warps of core/warp.h). The Phong-lobe technique reads its
 * exponent from the first member of the family's data, an mc_hemisphere_lobe. */
#ifndef MC_ANALYTIC_COMMON_H
#define MC_ANALYTIC_COMMON_H

#include "integrands/integrand.h"

enum { MC_GENZ_MAX_D = 10 };

typedef struct mc_genz {
    int d;
    double a[MC_GENZ_MAX_D];
    double u[MC_GENZ_MAX_D];
} mc_genz;

/* How one family reads a: default and range (u is always in [0, 1], default 0.5). */
typedef struct mc_genz_family {
    double a_default, a_lo, a_hi;
    void (*eval)(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                 double *f, mc_counters *counters);
} mc_genz_family;

/* Read d, a, u from spec into a new mc_genz (ig->data), write ig->canonical and
 * set the unit-cube domain, eval, technique 0 and the smooth stratified slope
 * -(1 + 2/d). The family then sets the reference and the second moment. On
 * failure nothing is left allocated. */
mc_status mc_genz_create(const mc_spec *spec, mc_integrand *ig, const mc_genz_family *family,
                         mc_error *err);
void mc_genz_destroy(mc_integrand *ig);

/* The spec key table of a Genz family, with the default of a as text. */
#define MC_GENZ_PARAMS(a_default_text, a_help)                                         \
    {                                                                                  \
        {"d", "int", "2", "dimension, 1 to 10"},                                       \
        {"a", "real[d]", a_default_text, a_help},                                      \
        {"u", "real[d]", "0.5", "shift, each in [0, 1]"},                              \
        {NULL, NULL, NULL, NULL},                                                      \
    }

/* The exponent of the Phong-lobe technique: the first member of ig->data. */
typedef struct mc_hemisphere_lobe {
    double exponent;
} mc_hemisphere_lobe;

/* Hemisphere about +z: uniform (pdf 1/(2 pi)), cosine (cos/pi), and the Phong
 * lobe (exponent+1)/(2 pi) cos^exponent. All dim_u 2; second_moment NaN, for the
 * family to fill in. */
mc_technique mc_hemisphere_technique_uniform(void);
mc_technique mc_hemisphere_technique_cosine(void);
mc_technique mc_hemisphere_technique_phong_lobe(void);

/* Set an exact reference (stderr 0). */
void mc_analytic_set_reference(mc_integrand *ig, double value);

/* preferred_technique <- the technique (other than 0 when there is one) with the
 * smallest finite second moment; 0 when no other technique has one. */
void mc_analytic_prefer_lowest_moment(mc_integrand *ig);

/* Free ig->data and ig->canonical (setting them NULL) and return status: the
 * cleanup of a create() that fails after it has allocated. */
mc_status mc_analytic_fail(mc_integrand *ig, mc_status status);

#endif
