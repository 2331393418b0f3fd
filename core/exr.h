/* exr.h: OpenEXR images of FLOAT channels, through OpenEXR's C API
 * (OpenEXRCore, <openexr.h>): scanline files, ZIP compression at zlib level 1
 * (lossless, so a file reads back bit for bit), one planar float array per
 * channel.
 *
 * Writing goes through a temporary file in the same folder and a rename
 * (core/file.h, mc_atomic_open), so a reader never sees a partial image.
 * Reading accepts any scanline or tiled-free single-part file whose channels are
 * FLOAT, HALF or UINT (converted to float) and not subsampled.
 *
 * Besides its channels an image carries string attributes ("mcvar:seed" ->
 * "1"), written as OpenEXR header attributes of type string; reading returns
 * every string attribute of the header but the part's name and type, which
 * the writer sets itself. */
#ifndef MC_EXR_H
#define MC_EXR_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"

typedef struct mc_exr_channel {
    char *name;    /* "R", "variance.R", ... */
    float *data;   /* width * height, row-major, top row first */
} mc_exr_channel;

typedef struct mc_exr_attribute {
    char *name, *value;
} mc_exr_attribute;

typedef struct mc_exr_image {
    int width, height;
    mc_exr_channel *channels;
    size_t n_channels;
    mc_exr_attribute *attributes;
    size_t n_attributes;
} mc_exr_image;

/* An image of width x height with no channels; caller frees with mc_exr_image_free. */
mc_status mc_exr_image_init(mc_exr_image *img, int width, int height, mc_error *err);
/* Add a zero-filled channel and return its pixels (NULL when out of memory or
 * the name is taken). The image owns them. */
float *mc_exr_add_channel(mc_exr_image *img, const char *name);
/* The pixels of the channel called name, or NULL. */
float *mc_exr_find(const mc_exr_image *img, const char *name);
void mc_exr_image_free(mc_exr_image *img);
/* Set (or replace) the string attribute name; false when out of memory. */
bool mc_exr_set_attribute(mc_exr_image *img, const char *name, const char *value);
/* The value of the string attribute name, or NULL. */
const char *mc_exr_attribute_value(const mc_exr_image *img, const char *name);

/* Write img to path (temporary file + rename). */
mc_status mc_exr_write(const char *path, const mc_exr_image *img, mc_error *err);
/* Read path into img (caller frees with mc_exr_image_free, also after a failure). */
mc_status mc_exr_read(const char *path, mc_exr_image *img, mc_error *err);

#endif
