/* estimators.h: the estimator types (one file each in estimators/). */
#ifndef MC_ESTIMATORS_H
#define MC_ESTIMATORS_H

#include <stddef.h>

#include "estimators/estimator.h"

extern const mc_estimator_type mc_estimator_uniform;    /* uniform.c */
extern const mc_estimator_type mc_estimator_importance; /* importance.c */
extern const mc_estimator_type mc_estimator_stratified; /* stratified.c */
extern const mc_estimator_type mc_estimator_splitting;  /* splitting.c */
extern const mc_estimator_type mc_estimator_roulette;   /* roulette.c */
extern const mc_estimator_type mc_estimator_mis;        /* mis.c */
extern const mc_estimator_type mc_estimator_vegas;      /* vegas.c */
extern const mc_estimator_type mc_estimator_miser;      /* miser.c */

/* The estimators of a sweep with no -e, each with its default parameters. */
extern const char *const mc_estimators_default[];
/* The sampler series a full sweep with no -e adds after them (not --quick,
 * whose cells the CI bounds name): uniform and importance under Owen-scrambled
 * Sobol' (they add a third to the sweep's sampling time; all five estimators
 * that take a sampler would add two thirds). */
extern const char *const mc_estimators_sampled_default[];

/* Cells per axis of the stratified grid for n samples in d dimensions
 * (stratified.c): their product is n. */
void mc_stratified_grid(size_t n, int d, size_t *cells);

#endif
