/* vegas_map.h: the separable adaptive map of VEGAS (G. P. Lepage, "A new
 * algorithm for adaptive multidimensional integration", J. Comput. Phys. 1978;
 * "Adaptive multidimensional integration: VEGAS enhanced", J. Comput. Phys.
 * 2021). It knows nothing of integrands or estimators: a map, its sample, pdf
 * and inverse, and its refinement from accumulated weights.
 *
 * Each axis a of [0,1)^d is cut into N increments with edges
 * 0 = e_0 < e_1 < ... < e_N = 1. A point y of the unit cube maps to
 *
 *   x_a = e_i + (N y_a - i)(e_{i+1} - e_i),   i = floor(N y_a),
 *
 * with Jacobian J(y) = prod_a N (e_{i+1} - e_i). So x has the piecewise-constant
 * density p(x) = 1 / J: every increment holds probability 1/N along its axis,
 * and integral f(x) dx = integral f(x(y)) J(y) dy over the unit cube.
 *
 * Refinement: the weights accumulated per increment estimate
 * d_i = integral over increment i of (J f)^2 dy (the other axes integrated out);
 * they are smoothed, d_i <- (d_{i-1} + 6 d_i + d_{i+1}) / 8, normalised to r_i,
 * damped, d_i <- ((1 - r_i) / ln(1 / r_i))^alpha (Lepage 1978, eq. 18), and the
 * new edges cut the old piecewise-linear axis into N pieces of equal d. Last,
 * the new density is mixed with the uniform one, p <- (1 - s) p + s: the edges
 * become the inverse of the mixed distribution function (1 - s) F + s x. So p
 * >= s on every axis: the map covers the whole cube (estimates through it stay
 * unbiased) and no point weighs more than J <= s^-d, which keeps a region
 * that training saw as empty (the far side of a discontinuity cutting an
 * increment) from costing a heavy-tailed estimate. */
#ifndef MC_VEGAS_MAP_H
#define MC_VEGAS_MAP_H

#include <stdbool.h>

typedef struct mc_vegas_map {
    int dim, increments;
    double *edges;   /* dim * (increments + 1) */
    double *weights; /* dim * increments: accumulated since the last refinement */
    double *work;    /* 2 * (increments + 1): refinement scratch, so refine() never allocates */
} mc_vegas_map;

/* The identity map (uniform edges) on [0,1)^dim; false when out of memory (then
 * nothing is left allocated). Free with mc_vegas_map_free. */
bool mc_vegas_map_init(mc_vegas_map *map, int dim, int increments);
void mc_vegas_map_free(mc_vegas_map *map);

/* x[dim] from y[dim] in [0,1)^dim; returns the Jacobian J = 1 / p(x). With inc
 * non-NULL, inc[a] gets the increment of axis a (for mc_vegas_map_add). */
double mc_vegas_map_sample(const mc_vegas_map *map, const double *y, double *x, int *inc);

/* p(x) = 1 / J at x in [0,1)^dim. */
double mc_vegas_map_pdf(const mc_vegas_map *map, const double *x);

/* The inverse map (per axis, the distribution function of x_a): y[dim] from x. */
void mc_vegas_map_invert(const mc_vegas_map *map, const double *x, double *y);

/* Add weight w, an estimate of (J f)^2 dy at one sample, to the sample's
 * increments inc[dim] (as mc_vegas_map_sample wrote them). */
void mc_vegas_map_add(mc_vegas_map *map, const int *inc, double w);

/* New edges from the accumulated weights, damped by alpha (0 keeps the map),
 * mixed with a share uniform_share in (0, 1] of the uniform density; then the
 * weights are cleared. An axis with no weight keeps its edges. */
void mc_vegas_map_refine(mc_vegas_map *map, double alpha, double uniform_share);

#endif
