# cli/: the mcvar command, one file per subcommand; harness/ (in the library,
# see the top-level meson.build): the cell driver and the image loop;
# perf/: the benchmarks.
subdir('cli')
subdir('perf')
