/* registry.c: every estimator. Adding one: a file in estimators/ defining an
 * mc_estimator_type, a line in estimators.h and a line below. */
#include "estimators/estimators.h"

const mc_estimator_type *const mc_estimator_types[] = {
    &mc_estimator_uniform,
    &mc_estimator_importance,
    &mc_estimator_stratified,
    &mc_estimator_splitting,
    &mc_estimator_roulette,
    &mc_estimator_mis,
    &mc_estimator_vegas,
    &mc_estimator_miser,
    NULL,
};

const char *const mc_estimators_default[] = {
    "uniform", "importance", "stratified", "splitting", "roulette", "mis", "vegas",
    "miser", NULL,
};

const char *const mc_estimators_sampled_default[] = {
    "uniform:sampler=sobol", "importance:sampler=sobol", NULL,
};
