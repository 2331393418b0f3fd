# Samplers (sampler.h): one file per sampler, registry.c lists them.
lib_sources += files(
  'sampler.c',
  'registry.c',
  'independent.c',
  'lhs.c',
  'halton.c',
  'sobol.c',
  'pmj02.c',
  'lattice.c',
)
