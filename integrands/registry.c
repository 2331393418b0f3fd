/* registry.c: every integrand family, and the built-in suites.
 * Adding a family: one file in integrands/analytic/ (or pixel/) that defines an
 * mc_integrand_type, and one line in mc_integrand_types below. */
#include "integrands/integrand.h"

#include "integrands/analytic/analytic.h"
#include "integrands/pixel/pixel.h"

const mc_integrand_type *const mc_integrand_types[] = {
    &mc_integrand_poly,
    &mc_integrand_genz_oscillatory,
    &mc_integrand_genz_product_peak,
    &mc_integrand_genz_corner_peak,
    &mc_integrand_genz_gaussian,
    &mc_integrand_genz_continuous,
    &mc_integrand_genz_discontinuous,
    &mc_integrand_disk,
    &mc_integrand_separable,
    &mc_integrand_cos_power,
    &mc_integrand_phong,
    &mc_integrand_broad_narrow,
    &mc_integrand_occluders,
    &mc_integrand_inverse_power,
    &mc_integrand_pixel,
    NULL,
};

/* The default sweep: every analytic family, smooth and discontinuous, 2-D and
 * higher, and the hard inverse-power case whose variance the report must flag. */
const char *const mc_suite_default[] = {
    "poly:k=2",
    "genz-oscillatory:d=2",
    "genz-oscillatory:d=4",
    "genz-product-peak:d=2",
    "genz-product-peak:d=4",
    "genz-corner-peak:d=2",
    "genz-corner-peak:d=4",
    "genz-gaussian:d=2",
    "genz-gaussian:d=4",
    "genz-continuous:d=2",
    "genz-continuous:d=4",
    "genz-discontinuous:d=2,u=0.3", /* u = 0.5 would put the cut on cell edges */
    "genz-discontinuous:d=4,u=0.3",
    "disk",
    "separable",
    "cos-power:n=4",
    "phong",
    "broad-narrow",
    "occluders",
    "inverse-power:p=0.75",
    NULL,
};

/* The quick suite (mcvar sweep --quick, the CI bounds): one of each kind, cheap. */
const char *const mc_suite_quick[] = {
    "poly:k=2",
    "genz-gaussian:d=2",
    "disk",
    "separable",
    "phong",
    "broad-narrow",
    "occluders",
    NULL,
};
