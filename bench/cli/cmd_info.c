/* cmd_info.c: `mcvar info SCENE [--spp N]`: the scene's effect set, the pixel
 * integrand's sample-dimension layout and dims (at the scene's Sampler
 * pixelsamples, or N samples per pixel: antialiasing only when it is above
 * 1), then geometry counts and whether a motion-blur BVH is built
 * (integrands/pixel/pixel.h, mc_pixel_print_info). */
#include "bench/cli/commands.h"

#include <stdio.h>
#include <string.h>

#include "bench/cli/cli.h"
#include "integrands/pixel/pixel.h"

static const mc_cli_option info_options[] = {
    {"--spp", "N", "the scene's Sampler pixelsamples",
     "samples per pixel the layout is shown for (antialiasing dimensions only above 1); 1 to "
     "2^24", 0},
    {NULL, NULL, NULL, NULL, 0},
};

const mc_cli_command mc_cli_info = {
    .name = "info",
    .operands = "SCENE",
    .summary = "Print what SCENE (a built-in name or a pbrt-v4 file) holds: its effect set, the "
               "pixel integrand's sample-dimension layout and dims, geometry counts, and whether "
               "a motion-blur BVH is built.",
    .options = info_options,
    .run = mc_cmd_info,
};

int mc_cmd_info(int argc, char **argv)
{
    const char *scene = NULL;
    long spp = 0;
    for (int i = 1; i < argc; i++) {
        const mc_cli_option *o;
        const char *value;
        mc_cli_arg kind = mc_cli_next(&mc_cli_info, argc, argv, &i, &o, &value);
        if (kind == MC_CLI_HELP)
            return 0;
        if (kind == MC_CLI_ERROR)
            return MC_EUSAGE;
        if (kind == MC_CLI_OPERAND) {
            if (scene)
                return mc_cli_usage_error(&mc_cli_info, "one scene only ('%s' and '%s')", scene,
                                          value);
            scene = value;
        } else {
            uint64_t v;
            if (!mc_cli_parse_u64(value, &v) || v < 1 || v > ((uint64_t)1 << 24))
                return mc_cli_usage_error(
                    &mc_cli_info, "--spp needs a whole number from 1 to 2^24, not '%s'", value);
            spp = (long)v;
        }
    }
    if (!scene)
        return mc_cli_usage_error(&mc_cli_info,
                                  "which scene? (mcvar list scenes, or a .pbrt file)");
    mc_error err;
    const mc_pixel_scene *ps;
    mc_status s = mc_pixel_scene_get(scene, &ps, &err);
    if (!s)
        s = mc_cli_register_reference_dir(scene, &err);
    if (s) {
        fprintf(stderr, "mcvar info: %s\n", err.msg);
        return s;
    }
    mc_pixel_print_info(ps, spp, stdout);
    return 0;
}
