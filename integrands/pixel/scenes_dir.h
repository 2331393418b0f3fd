/* scenes_dir.h: the folders in which the built-in scenes (scene.h,
 * mc_builtin_scenes) are looked up as NAME.pbrt.
 *
 * The pixel layer knows no path of its own: $MCVAR_SCENES_DIR comes first
 * (meson's devenv sets it to the source tree's scenes/ for a build tree, and
 * the test suite for its programs), then the folders a program passes here
 * (the mcvar command passes those beside its own executable: an install's
 * share/mcvar/scenes, the build tree's copy). */
#ifndef MC_SCENES_DIR_H
#define MC_SCENES_DIR_H

#include <stddef.h>

#include "core/error.h"

/* Search dirs[0..count) after $MCVAR_SCENES_DIR; they are copied, replacing
 * the folders set before (count 0 clears them). */
mc_status mc_pixel_set_scene_dirs(const char *const *dirs, size_t count, mc_error *err);

/* The first folder that holds NAME.pbrt; when none does, the first folder
 * searched (so that the error of opening the scene names a path tried), or
 * "$MCVAR_SCENES_DIR" when there is no folder to search. Valid until the next
 * mc_pixel_set_scene_dirs. */
const char *mc_pixel_scene_dir(const char *name);

#endif
