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

static const char info_usage[] = "usage: mcvar info SCENE [--spp N]";

int mc_cmd_info(int argc, char **argv)
{
    const char *scene = NULL;
    long spp = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            printf("%s\n", info_usage);
            return 0;
        }
        if (!strcmp(argv[i], "--spp") && i + 1 < argc) {
            uint64_t v;
            if (!mc_cli_parse_u64(argv[++i], &v) || v < 1 || v > ((uint64_t)1 << 24)) {
                fprintf(stderr, "mcvar info: --spp needs a whole number from 1 to 2^24, not '%s'\n",
                        argv[i]);
                return 2;
            }
            spp = (long)v;
        } else if (argv[i][0] != '-' && !scene) {
            scene = argv[i];
        } else {
            fprintf(stderr, "%s\n", info_usage);
            return 2;
        }
    }
    if (!scene) {
        fprintf(stderr, "%s\n", info_usage);
        return 2;
    }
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
