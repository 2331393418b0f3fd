/* png.h: a small 8-bit RGB PNG writer (libpng), for pictures of warps and
 * previews of renders. The file is written to a temporary file in the same
 * folder and renamed into place (core/file.h, mc_atomic_open), so a reader never
 * sees a partial image. */
#ifndef MC_PNG_H
#define MC_PNG_H

#include "core/error.h"

/* Write width x height pixels, rgb[3 * (y * width + x) + c], top row first.
 * MC_EUSAGE for a non-positive size; MC_EIO (with the path in the message)
 * when the file cannot be written. */
mc_status mc_png_write_rgb8(const char *path, const unsigned char *rgb, int width, int height,
                            mc_error *err);

#endif
