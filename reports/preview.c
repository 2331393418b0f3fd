/* preview.c: tone-mapped previews and false-colour maps (preview.h).
 *
 * The preview exposes on luminance and keeps hue: scaling a pixel's RGB
 * triple by one factor keeps its chromaticity, where clamping each channel
 * alone turns a bright white light red, green or magenta when its channels
 * differ slightly above 1. The encoding is sRGB's transfer function
 * (IEC 61966-2-1, 1999). The false-colour map is viridis (van der Walt and
 * Smith, matplotlib's default colour map, 2015) through five of its stops,
 * interpolated linearly; the signed map is a blue-white-red ramp. */
#include "reports/preview.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/stats.h"
#include "reports/png.h"

int mc_preview_scale(int width)
{
    return width >= MC_PREVIEW_MIN_WIDTH ? 1 : (MC_PREVIEW_MIN_WIDTH + width - 1) / width;
}

double mc_luminance(double r, double g, double b)
{
    return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

/* The p-quantile (order statistic floor(p (n - 1))) of the finite values of
 * v[0..n) (their absolute values when absolute; only those above 0 when
 * positive); NAN when there are none (or out of memory). */
static double quantile_of(const double *v, size_t n, double p, bool absolute, bool positive)
{
    double *keep = malloc((n ? n : 1) * sizeof *keep);
    if (!keep)
        return NAN;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        double x = absolute ? fabs(v[i]) : v[i];
        if (isfinite(x) && (!positive || x > 0))
            keep[k++] = x;
    }
    double q = mc_select_quantile(keep, k, p);
    free(keep);
    return q;
}

static unsigned char srgb8(double v)
{
    v = isnan(v) || v < 0 ? 0.0 : v > 1 ? 1.0 : v;
    double e = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    return (unsigned char)lrint(255.0 * e);
}

/* Write the w x h picture rgb upscaled by mc_preview_scale(w), nearest
 * neighbour, with extra rows of bar (w * scale wide, already scaled) below. */
static mc_status write_scaled(const char *path, const unsigned char *rgb, int w, int h,
                              const unsigned char *bar, int bar_rows, mc_error *err)
{
    int f = mc_preview_scale(w), W = w * f, H = h * f + bar_rows;
    unsigned char *out = malloc(3 * (size_t)W * (size_t)H);
    if (!out)
        return mc_error_set(err, MC_EIO, "out of memory");
    for (int y = 0; y < h * f; y++)
        for (int x = 0; x < W; x++)
            memcpy(out + 3 * ((size_t)y * (size_t)W + (size_t)x),
                   rgb + 3 * ((size_t)(y / f) * (size_t)w + (size_t)(x / f)), 3);
    if (bar_rows)
        memcpy(out + 3 * (size_t)(h * f) * (size_t)W, bar, 3 * (size_t)W * (size_t)bar_rows);
    mc_status s = mc_png_write_rgb8(path, out, W, H, err);
    free(out);
    return s;
}

mc_status mc_preview_write(const char *path, const double *const rgb[3], int width, int height,
                           double *exposure, mc_error *err)
{
    size_t n = (size_t)width * (size_t)height;
    double *lum = calloc(n ? n : 1, sizeof *lum);
    unsigned char *px = malloc(3 * n);
    if (!lum || !px) {
        free(lum);
        free(px);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    for (size_t i = 0; i < n; i++)
        lum[i] = mc_luminance(rgb[0][i], rgb[1][i], rgb[2][i]);
    double q = quantile_of(lum, n, 0.99, false, true);
    double k = isfinite(q) && q > 0 ? 1.0 / q : 1.0;
    free(lum);
    for (size_t i = 0; i < n; i++) {
        double v[3], top = 0.0;
        for (int c = 0; c < 3; c++) {
            v[c] = k * rgb[c][i];
            if (!(v[c] > 0) || isinf(v[c]))
                v[c] = isinf(v[c]) && v[c] > 0 ? 1.0 : 0.0;
            top = fmax(top, v[c]);
        }
        for (int c = 0; c < 3; c++)
            px[3 * i + (size_t)c] = srgb8(top > 1 ? v[c] / top : v[c]);
    }
    *exposure = k;
    mc_status s = write_scaled(path, px, width, height, NULL, 0, err);
    free(px);
    return s;
}

void mc_false_colour_range(const double *v, size_t n, bool signed_map, double *lo, double *hi)
{
    if (signed_map) {
        double h = quantile_of(v, n, 0.99, true, true);
        *hi = isfinite(h) && h > 0 ? h : 1.0;
        *lo = -*hi;
        return;
    }
    double a = quantile_of(v, n, 0.01, false, true), b = quantile_of(v, n, 0.99, false, true);
    if (!isfinite(a) || !isfinite(b)) {
        *lo = 0.0;
        *hi = 1.0;
        return;
    }
    *hi = b > a ? b : a * 10.0;
    *lo = fmax(a, *hi * 1e-6);
}

/* Viridis at 0, 1/4, 1/2, 3/4 and 1. */
static const unsigned char viridis[5][3] = {
    {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37},
};

/* The colour of t in [0, 1] (clamped) into px[0..3). */
static void map_colour(double t, bool signed_map, unsigned char *px)
{
    t = t < 0 ? 0.0 : t > 1 ? 1.0 : t;
    if (signed_map) {
        /* blue (0) -> white (1/2) -> red (1) */
        double u = fabs(2.0 * t - 1.0);
        unsigned char fade = (unsigned char)lrint(255.0 * (1.0 - u));
        px[0] = t >= 0.5 ? 255 : fade;
        px[1] = fade;
        px[2] = t <= 0.5 ? 255 : fade;
        return;
    }
    double x = 4.0 * t;
    int k = x >= 4.0 ? 3 : (int)x;
    double f = x - k;
    for (int c = 0; c < 3; c++)
        px[c] = (unsigned char)lrint((1.0 - f) * viridis[k][c] + f * viridis[k + 1][c]);
}

/* Where v falls in [lo, hi] on the map's scale, 0 to 1. */
static double position(double v, bool signed_map, double lo, double hi)
{
    if (signed_map)
        return (v - lo) / (hi - lo);
    return v <= lo ? 0.0 : (log10(v) - log10(lo)) / (log10(hi) - log10(lo));
}

mc_status mc_false_colour_write(const char *path, const double *v, int width, int height,
                                bool signed_map, double lo, double hi, mc_error *err)
{
    size_t n = (size_t)width * (size_t)height;
    int f = mc_preview_scale(width), W = width * f;
    int gap = 4, bar = 24 > height * f / 12 ? 24 : height * f / 12;
    unsigned char *px = malloc(3 * n), *strip = calloc(3 * (size_t)W, (size_t)(gap + bar));
    if (!px || !strip) {
        free(px);
        free(strip);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        if (isfinite(v[i]))
            map_colour(position(v[i], signed_map, lo, hi), signed_map, px + 3 * i);
        else
            memcpy(px + 3 * i, (const unsigned char[3]){255, 0, 255}, 3);
    }
    /* The bar: column x shows the value at position x / (W - 1). */
    for (int x = 0; x < W; x++) {
        unsigned char c[3];
        map_colour(W > 1 ? (double)x / (W - 1) : 0.0, signed_map, c);
        for (int y = gap; y < gap + bar; y++)
            memcpy(strip + 3 * ((size_t)y * (size_t)W + (size_t)x), c, 3);
    }
    mc_status s = write_scaled(path, px, width, height, strip, gap + bar, err);
    free(px);
    free(strip);
    return s;
}
