/* png.c: the PNG writer of png.h, through libpng's write API. libpng reports
 * errors by longjmp to png_jmpbuf; everything the error path frees is set up
 * before the setjmp. */
#include "reports/png.h"

#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>

#include <png.h>

#include "core/file.h"

mc_status mc_png_write_rgb8(const char *path, const unsigned char *rgb, int width, int height,
                            mc_error *err)
{
    if (width <= 0 || height <= 0)
        return mc_error_set(err, MC_EUSAGE, "%s: an image of %d x %d pixels cannot be written",
                            path, width, height);
    char *tmp = NULL;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    png_bytepp rows = malloc((size_t)height * sizeof *rows);
    if (!png || !info || !rows) {
        png_destroy_write_struct(&png, &info);
        free(rows);
        mc_atomic_abort(f, tmp);
        return mc_error_set(err, MC_EIO, "%s: out of memory for the PNG writer", path);
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(rows);
        mc_atomic_abort(f, tmp);
        return mc_error_set(err, MC_EIO, "%s: cannot write the PNG image", path);
    }
    png_init_io(png, f);
    /* zlib level 1 and the Up filter on every row, in place of level 6 and
     * libpng's per-row filter search: on a 700 x 700 render at 4 spp the preview
     * took 0.096 s and 947 KB, now 0.017 s and 730 KB (the variance map 0.071 s,
     * 1018 KB -> 0.024 s, 922 KB); a 64 x 64 scene upscaled to 512 grew from
     * 6 KB to 11 KB. Noise leaves deflate little to find at any level, and Up
     * turns the repeated rows of an upscaled preview into zeros. */
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    for (int y = 0; y < height; y++)
        rows[y] = (png_bytep)(rgb + (size_t)3 * (size_t)width * (size_t)y);
    png_set_rows(png, info, rows);
    png_write_png(png, info, PNG_TRANSFORM_IDENTITY, NULL);
    png_destroy_write_struct(&png, &info);
    free(rows);
    return mc_atomic_commit(f, tmp, path, err);
}
