# One executable per topic; each states the theory it checks. Exit 77 = skipped.
# Statistical tests use fixed seeds, so a pass or a fail is repeatable.
# Suite 'slow': the tests that take more than about 3 s on 2 cores
# (`meson test -C build --no-suite slow` runs the others).
test_env = ['MCVAR=' + mcvar_exe.full_path()]
test('core', executable('test_core', 'test_core.c', dependencies: mcvar_dep))
test('pareto', executable('test_pareto', 'test_pareto.c', dependencies: mcvar_dep))
test('gate', executable('test_gate', 'test_gate.c', dependencies: mcvar_dep), timeout: 300)
test('estimators', executable('test_estimators', 'test_estimators.c', dependencies: mcvar_dep),
  timeout: 600)
csv_untimed = executable('csv_untimed', 'csv_untimed.c', dependencies: mcvar_dep)
test('cli', find_program('test_cli.sh'), args: [mcvar_exe, csv_untimed,
  meson.project_source_root() / 'README.md', meson.project_source_root() / 'docs/mcvar.1'], timeout: 300)
test('resume', find_program('test_resume.sh'), args: [mcvar_exe, csv_untimed], timeout: 600,
  suite: 'slow')
# Under mpirun: the bytes of one process at P = 1, 2, 3 (needs -Dmpi, found).
if mpi_dep.found()
  test('mpi', find_program('test_mpi.sh'), args: [mcvar_exe, csv_untimed,
    find_program('mpirun').full_path()], timeout: 600)
endif
subdir('fuzz')
test('samplers', executable('test_samplers', 'test_samplers.c', dependencies: mcvar_dep),
  timeout: 300)
test('rqmc-estimators', executable('test_rqmc_estimators', 'test_rqmc_estimators.c',
  dependencies: mcvar_dep), timeout: 300)
test('analysis', executable('test_analysis', 'test_analysis.c', dependencies: mcvar_dep))
test('warps-chi2', executable('test_warps_chi2', 'test_warps_chi2.c', dependencies: mcvar_dep),
  timeout: 600, suite: 'slow')
test('warps-properties', executable('test_warps_properties', 'test_warps_properties.c',
  dependencies: mcvar_dep), timeout: 300, suite: 'slow')
test('check', executable('test_check', 'test_check.c', dependencies: mcvar_dep),
  args: [meson.project_source_root() / 'reports/bounds/quick.csv'], env: test_env, timeout: 300)
test('integrands', executable('test_integrands', 'test_integrands.c', dependencies: mcvar_dep),
  timeout: 300, suite: 'slow')
test('report', executable('test_report', 'test_report.c', dependencies: mcvar_dep),
  env: test_env, timeout: 300)
test('variance-bounds', find_program('variance_bounds.sh'),
  args: [meson.project_source_root() / 'reports/bounds/quick.csv'], env: test_env, timeout: 300)
test('brdf', executable('test_brdf', 'test_brdf.c', dependencies: mcvar_dep), timeout: 300)
test('exr', executable('test_exr', 'test_exr.c', dependencies: mcvar_dep),
  env: test_env, timeout: 300)
test('pixel', executable('test_pixel', 'test_pixel.c', dependencies: mcvar_dep), timeout: 300)
test('texture', executable('test_texture', 'test_texture.c', dependencies: mcvar_dep),
  timeout: 300)
test('pixel-lights', executable('test_pixel_lights', 'test_pixel_lights.c', dependencies: mcvar_dep))
test('pixel-env', executable('test_pixel_env', 'test_pixel_env.c', dependencies: mcvar_dep),
  timeout: 300)
test('light-sampler', executable('test_light_sampler', 'test_light_sampler.c',
  dependencies: mcvar_dep), timeout: 300)
test('pbrt_parser', executable('test_pbrt_parser', 'test_pbrt_parser.c', dependencies: mcvar_dep),
  args: [meson.current_source_dir() / 'bad_scenes', meson.project_source_root() / 'scenes'])
test('pixel-scenes', executable('test_pixel_scenes', 'test_pixel_scenes.c', dependencies: mcvar_dep),
  timeout: 600, suite: 'slow')
test('stability', executable('test_stability', 'test_stability.c', dependencies: mcvar_dep),
  timeout: 600, suite: 'slow')
test('pixel-mis', executable('test_pixel_mis', 'test_pixel_mis.c', dependencies: mcvar_dep),
  timeout: 300)
test('bad-input', find_program('test_bad_input.sh'),
  args: [mcvar_exe, meson.current_source_dir() / 'bad_input', meson.current_source_dir() / 'bad_scenes',
    meson.project_source_root() / 'reports/bounds/quick.csv'], timeout: 600, suite: 'slow')
test('stability-pixel', executable('test_stability_pixel', 'test_stability_pixel.c',
  dependencies: mcvar_dep), timeout: 600)
test('pixel-effects', executable('test_pixel_effects', 'test_pixel_effects.c', dependencies: mcvar_dep),
  timeout: 300)
test('pixel-effects-render', executable('test_pixel_effects_render', 'test_pixel_effects_render.c',
  dependencies: mcvar_dep), args: [meson.current_source_dir() / 'pbrt_real'],
  timeout: 300)
test('rt-offset', executable('test_rt_offset', 'test_rt_offset.c', dependencies: mcvar_dep))
test('render-cells', executable('test_render_cells', 'test_render_cells.c', dependencies: mcvar_dep),
  timeout: 300)
# The install, staged with meson install --destdir and moved away (test_install.sh).
meson_prog = find_program('meson', required: false)
if meson_prog.found()
  test('install', find_program('test_install.sh'), args: [meson_prog.full_path(), meson.project_build_root(),
    get_option('prefix'), get_option('bindir'), get_option('datadir'), get_option('mandir')],
    depends: mcvar_exe, timeout: 120)
endif
test('check-layers', find_program('check_layers.sh'), args: [meson.project_source_root()])
test('check-refs', find_program('check_refs.sh'), args: [meson.project_source_root()])
test_geometry = executable('test_geometry', 'test_geometry.c', dependencies: mcvar_dep)
test('geometry', test_geometry)
# the killeroo scenes beside the project (../shared/scenes/killeroos); skipped when absent
test('geometry-killeroo', test_geometry, args: ['--killeroo', meson.project_source_root()])
