lib_sources += files('csv.c', 'png.c', 'preview.c')
lib_sources += files('analysis.c', 'plots.c', 'report_md.c', 'summary.c', 'check.c',
  'bounds_file.c')
