# Where mcvar finds the built-in scenes, relative to its own executable's
# folder (bench/cli/main.c): installed, DATADIR/mcvar/scenes seen from BINDIR
# (both relative to the prefix, so that a moved or DESTDIR-staged install
# works); in the build tree, the copy scenes/meson.build makes two folders up.
scenes_from_bindir = get_option('datadir') / 'mcvar' / 'scenes'
if not get_option('bindir').startswith('/') and not scenes_from_bindir.startswith('/')
  foreach part : get_option('bindir').split('/')
    scenes_from_bindir = '..' / scenes_from_bindir
  endforeach
endif
mcvar_exe = executable('mcvar',
  'main.c',
  'cmd_sweep.c',
  'cmd_list.c',
  'cmd_warp.c',
  'cmd_check.c',
  'cmd_bounds.c',
  'cmd_render.c',
  'cmd_reference.c',
  'cmd_info.c',
  'cmd_points.c',
  'cmd_compare.c',
  c_args: ['-DMC_SCENES_FROM_BINDIR="' + scenes_from_bindir + '"',
    '-DMC_SCENES_FROM_BUILD_DIR="../../scenes"'],
  dependencies: mcvar_dep,
  install: true)
