lib_sources += files(
  'estimator.c',
  'registry.c',
  'scratch.c',
  'one_sample.c',
  'uniform.c',
  'importance.c',
  'stratified.c',
  'splitting.c',
  'roulette.c',
  'mis.c',
  'vegas_map.c',
  'vegas.c',
  'miser.c',
)
subdir('samplers')
