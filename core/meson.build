lib_sources += files(
  'error.c',
  'file.c',
  'rng.c',
  'spec.c',
  'stats.c',
  'warp.c',
  'distribution.c',
  'warp_table.c',
)
