lib_sources += files(
  'error.c',
  'rng.c',
  'spec.c',
  'stats.c',
  'warp.c',
  'distribution.c',
  'warp_table.c',
  'pareto.c',
)
