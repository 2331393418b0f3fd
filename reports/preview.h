/* preview.h: PNG pictures of linear images (reports/preview.c): a
 * tone-mapped preview of radiance and false-colour maps of one value per
 * pixel with a colour bar. Both are upscaled by a whole factor, nearest
 * neighbour, to at least MC_PREVIEW_MIN_WIDTH pixels wide, and written
 * through mc_png_write_rgb8 (reports/png.h). */
#ifndef MC_PREVIEW_H
#define MC_PREVIEW_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"

enum { MC_PREVIEW_MIN_WIDTH = 512 };

/* The whole factor that brings width to at least MC_PREVIEW_MIN_WIDTH (1 when it is already). */
int mc_preview_scale(int width);

/* The Rec. 709 luminance 0.2126 R + 0.7152 G + 0.0722 B (the sRGB primaries). */
double mc_luminance(double r, double g, double b);

/* A preview of the linear image rgb[c][y * width + x] (c = R, G, B): every
 * pixel times one exposure (1 / the 99th percentile of the positive finite
 * luminances; 1 when there are none), negative and NaN channels set to 0; a
 * pixel whose largest channel then exceeds 1 is divided by that channel, so
 * its hue and saturation stay and white stays white; sRGB-encoded. The
 * exposure used goes to *exposure. */
mc_status mc_preview_write(const char *path, const double *const rgb[3], int width, int height,
                           double *exposure, mc_error *err);

/* The range a false-colour map of v[0..n) spans. Unsigned (signed_map
 * false): log10 from the 1st percentile of the positive finite values (but
 * at most six decades below the top) to their 99th percentile; signed: linear over [-h, h], h the 99th percentile of the
 * finite |v|. Degenerate ranges are widened (0 to 1 when nothing fits). */
void mc_false_colour_range(const double *v, size_t n, bool signed_map, double *lo, double *hi);

/* A false-colour map of v[y * width + x] over [lo, hi]: unsigned maps go
 * through viridis (van der Walt and Smith, matplotlib's default colour map,
 * 2015) on a log10 scale, values at or below lo dark blue-violet; signed maps
 * run blue (-h) through white (0) to red (+h), linear. Values past the range
 * take its end colour; non-finite values are drawn pure magenta (255, 0, 255),
 * which neither map uses. Below the picture, after a black gap, a colour bar
 * from lo (left) to hi (right). */
mc_status mc_false_colour_write(const char *path, const double *v, int width, int height,
                                bool signed_map, double lo, double hi, mc_error *err);

#endif
