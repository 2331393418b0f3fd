# The renderer: Embree ray queries, emitters, BRDFs, camera, the pixel integrand.
lib_sources += files('brdf.c', 'rt.c', 'lights.c', 'camera.c', 'pixel_scene.c', 'pixel.c')
# Scene input: the pbrt-v4 subset (pbrt_syntax.c, pbrt_params.c,
# pbrt_builders.c; pbrt_internal.h), its transforms, PLY meshes and Loop
# subdivision. The built-in scenes are found in the source tree, else where
# they are installed.
lib_sources += files('pbrt_syntax.c', 'pbrt_params.c', 'pbrt_builders.c', 'scene_path.c',
  'transform.c', 'ply.c', 'loop_subdiv.c')
scenes_dir_conf = configuration_data()
scenes_dir_conf.set_quoted('MC_SCENES_DIR', meson.project_source_root() / 'scenes')
scenes_dir_conf.set_quoted('MC_SCENES_INSTALL_DIR',
  get_option('prefix') / get_option('datadir') / 'mcvar' / 'scenes')
configure_file(output: 'scenes_dir.h', configuration: scenes_dir_conf)
install_subdir('../../scenes', install_dir: get_option('datadir') / 'mcvar')
