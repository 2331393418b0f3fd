project('mcvar', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>= 0.63',
  default_options: ['c_std=c17', 'warning_level=3', 'buildtype=debugoptimized', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')

warnings = cc.get_supported_arguments([
  '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes', '-Wpointer-arith',
  '-Wformat=2', '-Wvla', '-Wundef', '-Wno-unused-parameter',
])
add_project_arguments(warnings, '-D_POSIX_C_SOURCE=200809L', '-D_DEFAULT_SOURCE', language: 'c')
# GCC vectorizes at -O2 only loops whose trip count needs no epilogue; the
# batch loops (count <= 256, unknown) need the cheap cost model. Element-wise
# arithmetic is unchanged by it, and sums are never reordered (no -ffast-math).
add_project_arguments(cc.get_supported_arguments(['-fvect-cost-model=cheap']), language: 'c')
# sqrt sets errno for a negative argument unless told not to: the check it
# then needs keeps every loop with a normalize scalar. No code reads errno
# after a math function (strtod's ERANGE is not one), IEEE sqrt rounds the
# same in vector and scalar form, and the other call it inlines, lrint
# (reports/preview.c), rounds as glibc's does, so no result changes.
add_project_arguments(cc.get_supported_arguments(['-fno-math-errno']), language: 'c')
# The version report.md and `mcvar check` print (reports/report_md.c).
add_project_arguments('-DMC_VERSION="' + meson.project_version() + '"', language: 'c')

m_dep = cc.find_library('m')
gsl_dep = dependency('gsl', required: true,
  not_found_message: 'GSL is required (Debian: apt-get install libgsl-dev)')
omp_dep = dependency('openmp', required: get_option('openmp'))

embree_dep = dependency('embree', version: '>=3.0', method: 'cmake', required: false)
if not embree_dep.found()
  embree_dep = cc.find_library('embree3', has_headers: ['embree3/rtcore.h'], required: true)
endif
png_dep = dependency('libpng', required: true,
  not_found_message: 'libpng is required for PNG previews (Debian: apt-get install libpng-dev)')
exr_dep = dependency('OpenEXR', version: '>=3.1', required: true,
  not_found_message: 'OpenEXR 3 (its C API, OpenEXRCore) is required (Debian: apt-get install libopenexr-dev)')
zlib_dep = dependency('zlib', required: true,
  not_found_message: 'zlib is required for .ply.gz meshes (Debian: apt-get install zlib1g-dev)')

# MPI (Open MPI on Debian): bench/harness/mpi.c, compiled only when found;
# without it mcvar runs in one process and mpi.h's stubs say so.
mpi_dep = dependency('mpi', language: 'c', required: get_option('mpi'),
  not_found_message: 'MPI not found (Debian: apt-get install openmpi-bin libopenmpi-dev), or -Dmpi=disabled')
mpi_deps = []
if mpi_dep.found()
  add_project_arguments('-DMC_HAVE_MPI', language: 'c')
  mpi_deps = [mpi_dep, dependency('threads')]
endif

lib_sources = []
inc = include_directories('.')

subdir('core')
subdir('integrands')
subdir('estimators')
subdir('reports')
lib_sources += files('bench/harness/driver.c', 'bench/harness/image.c', 'bench/cli/cli.c')
if mpi_dep.found()
  lib_sources += files('bench/harness/mpi.c')
endif

mcvar_lib = static_library('mcvar', lib_sources,
  include_directories: inc,
  dependencies: [m_dep, gsl_dep, omp_dep, embree_dep, exr_dep, png_dep, zlib_dep] + mpi_deps)
mcvar_dep = declare_dependency(link_with: mcvar_lib, include_directories: inc,
  dependencies: [m_dep, gsl_dep, omp_dep, embree_dep, exr_dep, png_dep, zlib_dep] + mpi_deps)

# after the library: scenes/ builds the generator of env-plane's map with it
subdir('scenes')
subdir('bench')
subdir('tests')
install_man('docs/mcvar.1')

summary({
  'OpenMP': omp_dep.found(),
  'MPI': mpi_dep.found(),
  'gnuplot (plots)': find_program('gnuplot', required: false).found(),
}, section: 'mcvar')
