benchmark('uniform-overhead', executable('bench_uniform', 'bench_uniform.c', dependencies: mcvar_dep),
  timeout: 300)
benchmark('rng-choice', executable('bench_rng', 'bench_rng.c', dependencies: mcvar_dep))
benchmark('disk-sampling', executable('bench_disk', 'bench_disk.c', dependencies: mcvar_dep))
benchmark('shadow-rays', executable('bench_shadow_rays', 'bench_shadow_rays.c',
  dependencies: mcvar_dep), timeout: 600)
benchmark('effect-cost', find_program('effect_cost.sh'), args: [mcvar_exe], timeout: 300)
benchmark('tail-keeper', executable('bench_tail', 'bench_tail.c', dependencies: mcvar_dep))
