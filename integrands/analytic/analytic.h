/* analytic.h: the built-in analytic integrand families, one file each
 * in integrands/analytic/, listed by integrands/registry.c.
 *
 * Every family knows its integral exactly (stderr 0) and, per technique, the
 * exact second moment E_p[(f/p)^2] of the one-sample estimator (integrand.h).
 * A second moment of +INFINITY means the variance is known to be infinite
 * (inverse-power under uniform sampling with p >= 1/2, a Phong lobe that misses
 * the diffuse term near the horizon); NaN means it is not known.
 *
 * Counters: estimators count evals, outer samples, dims and the visibility
 * tests they ask for through eval_visibility. An integrand whose full eval
 * (c * v) runs the expensive factor itself, occluders, adds those visibility
 * tests in eval, because no estimator can see them.
 *
 *   poly                 x^k on [0,1]
 *   genz-*               the six Genz (1984) families on [0,1]^d, d <= 10
 *   disk                 the indicator of a disk in [0,1]^2 (a discontinuity)
 *   separable            f(x) g(y) with x in the outer stage (for splitting)
 *   cos-power            cos^n theta over the hemisphere
 *   phong                cos theta times a diffuse + normalized Phong BRDF
 *   broad-narrow         a broad plus a narrow peak, a technique for each (MIS)
 *   occluders            c * v with v a test against K disk occluders (roulette)
 *   inverse-power        x^-p on (0,1], infinite variance for p >= 1/2 */
#ifndef MC_ANALYTIC_H
#define MC_ANALYTIC_H

#include "integrands/integrand.h"

extern const mc_integrand_type mc_integrand_poly;
extern const mc_integrand_type mc_integrand_genz_oscillatory;
extern const mc_integrand_type mc_integrand_genz_product_peak;
extern const mc_integrand_type mc_integrand_genz_corner_peak;
extern const mc_integrand_type mc_integrand_genz_gaussian;
extern const mc_integrand_type mc_integrand_genz_continuous;
extern const mc_integrand_type mc_integrand_genz_discontinuous;
extern const mc_integrand_type mc_integrand_disk;
extern const mc_integrand_type mc_integrand_separable;
extern const mc_integrand_type mc_integrand_cos_power;
extern const mc_integrand_type mc_integrand_phong;
extern const mc_integrand_type mc_integrand_broad_narrow;
extern const mc_integrand_type mc_integrand_occluders;
extern const mc_integrand_type mc_integrand_inverse_power;

/* E[(1 + a.x)^-m] for x uniform on [0,1]^d, a_i >= 0, integer m >= d + 1: the
 * corner-peak integral (m = d + 1) and second moment (m = 2d + 2); see
 * genz_corner_peak.c for the method. *rel_err gets a bound on its relative
 * rounding and truncation error. Exposed for tests/test_integrands.c. */
double mc_genz_corner_moment(const double *a, int d, int m, double *rel_err);

#endif
