/* cmd_info.c: `mcvar info SCENE`: the scene's effect set, the pixel
 * integrand's sample-dimension layout and dims, then geometry counts
 * (integrands/pixel/pixel.h, mc_pixel_print_info). */
#include "bench/commands.h"

#include <stdio.h>
#include <string.h>

#include "integrands/pixel/pixel.h"

int mc_cmd_info(int argc, char **argv)
{
    if (argc != 2 || argv[1][0] == '-') {
        fprintf(stderr, "usage: mcvar info SCENE\n");
        return (argc == 2 && (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help"))) ? 0 : 2;
    }
    mc_error err;
    const mc_pixel_scene *ps;
    mc_status s = mc_pixel_scene_get(argv[1], &ps, &err);
    if (s) {
        fprintf(stderr, "mcvar info: %s\n", err.msg);
        return s;
    }
    mc_pixel_print_info(ps, stdout);
    return 0;
}
