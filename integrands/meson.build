lib_sources += files(
  'integrand.c',
  'registry.c',
)
subdir('analytic')
subdir('pixel')
