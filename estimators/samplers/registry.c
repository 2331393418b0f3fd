/* registry.c: every sampler. Adding one: a file in estimators/samplers/
 * defining an mc_sampler_type, a line below and one in meson.build. */
#include "estimators/samplers/sampler.h"

extern const mc_sampler_type mc_sampler_independent; /* independent.c */
extern const mc_sampler_type mc_sampler_lhs;         /* lhs.c */
extern const mc_sampler_type mc_sampler_halton;      /* halton.c */
extern const mc_sampler_type mc_sampler_sobol;       /* sobol.c */
extern const mc_sampler_type mc_sampler_pmj02;       /* pmj02.c */
extern const mc_sampler_type mc_sampler_lattice;     /* lattice.c */

const mc_sampler_type *const mc_sampler_types[] = {
    &mc_sampler_independent, &mc_sampler_lhs,   &mc_sampler_halton,
    &mc_sampler_sobol,       &mc_sampler_pmj02, &mc_sampler_lattice,
    NULL,
};
