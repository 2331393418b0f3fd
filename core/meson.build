lib_sources += files(
  'error.c',
  'exr.c',
  'file.c',
  'rng.c',
  'spec.c',
  'stats.c',
  'warp.c',
  'distribution.c',
  'warp_table.c',
  'pareto.c',
)
