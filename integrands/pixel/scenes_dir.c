/* scenes_dir.c: where the built-in scenes are found (scenes_dir.h). */
#include "integrands/pixel/scenes_dir.h"

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char **scene_dirs;
static size_t n_scene_dirs;

static void clear_dirs(void)
{
    for (size_t i = 0; i < n_scene_dirs; i++)
        free(scene_dirs[i]);
    free(scene_dirs);
    scene_dirs = NULL;
    n_scene_dirs = 0;
}

mc_status mc_pixel_set_scene_dirs(const char *const *dirs, size_t count, mc_error *err)
{
    static bool registered;
    if (!registered) {
        atexit(clear_dirs);
        registered = true;
    }
    clear_dirs();
    if (count == 0)
        return MC_OK;
    if (!(scene_dirs = calloc(count, sizeof *scene_dirs)))
        return mc_error_set(err, MC_EIO, "out of memory");
    for (size_t i = 0; i < count; i++) {
        if (!(scene_dirs[i] = strdup(dirs[i]))) {
            clear_dirs();
            return mc_error_set(err, MC_EIO, "out of memory");
        }
        n_scene_dirs++;
    }
    return MC_OK;
}

static bool holds(const char *dir, const char *name)
{
    char path[4096];
    int len = snprintf(path, sizeof path, "%s/%s.pbrt", dir, name);
    return len > 0 && (size_t)len < sizeof path && access(path, F_OK) == 0;
}

const char *mc_pixel_scene_dir(const char *name)
{
    const char *env = getenv("MCVAR_SCENES_DIR");
    if (env && !*env)
        env = NULL;
    if (env && holds(env, name))
        return env;
    for (size_t i = 0; i < n_scene_dirs; i++)
        if (holds(scene_dirs[i], name))
            return scene_dirs[i];
    if (env)
        return env;
    return n_scene_dirs ? scene_dirs[0] : "$MCVAR_SCENES_DIR";
}
