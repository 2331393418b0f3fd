/* fuzz_scene.c: libFuzzer target for the pbrt-v4 scene parser: any bytes,
 * including NULs, huge numbers and unbalanced blocks, give a scene or a
 * FILE:LINE:COL error; never a crash, a hang, a leak or a sanitizer report.
 * Include is resolved against a folder that does not exist. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "integrands/pixel/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void quiet(void *user, const char *message) { (void)user, (void)message; }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    memcpy(text, data, size);
    text[size] = '\0';
    mc_scene scene;
    mc_error err;
    mc_scene_load_string("fuzz.pbrt", text, "/nonexistent-mcvar-fuzz", &scene, quiet, NULL, &err);
    mc_scene_free(&scene);
    free(text);
    return 0;
}
