benchmark('uniform-overhead', executable('bench_uniform', 'bench_uniform.c', dependencies: mcvar_dep),
  timeout: 300)
benchmark('rng-choice', executable('bench_rng', 'bench_rng.c', dependencies: mcvar_dep))
benchmark('disk-sampling', executable('bench_disk', 'bench_disk.c', dependencies: mcvar_dep))
benchmark('trig', executable('bench_trig', 'bench_trig.c', dependencies: mcvar_dep))
benchmark('replay', executable('bench_replay', 'bench_replay.c', dependencies: mcvar_dep),
  args: [meson.project_source_root()], timeout: 1200)
benchmark('effect-cost', find_program('effect_cost.sh'), args: [mcvar_exe], timeout: 300)
benchmark('thread-scaling', find_program('thread_scaling.sh'),
  args: [mcvar_exe, meson.project_source_root()], timeout: 7200)
benchmark('geometry-load', executable('bench_geometry', 'bench_geometry.c', dependencies: mcvar_dep),
  args: [meson.project_source_root()], timeout: 300)
benchmark('samplers', executable('bench_samplers', 'bench_samplers.c', dependencies: mcvar_dep))
benchmark('peers', executable('bench_peers', 'bench_peers.c', dependencies: mcvar_dep),
  timeout: 1800)
benchmark('light-sampler', executable('bench_light_sampler', 'bench_light_sampler.c',
  dependencies: mcvar_dep), timeout: 600)
benchmark('tail-keeper', executable('bench_tail', 'bench_tail.c', dependencies: mcvar_dep))
benchmark('quantile', executable('bench_quantile', 'bench_quantile.c', dependencies: mcvar_dep))
if mpi_dep.found()
  benchmark('mpi-scaling', find_program('mpi_scaling.sh'),
    args: [mcvar_exe, find_program('mpirun').full_path()], timeout: 7200)
endif
