/* cmd_warp.c: `mcvar warp SPEC [-n N] [-s SEED] [--samples FILE.csv] [--image FILE.png]`
 * and `mcvar list warps`.
 *
 * Draws N samples of one warp (core/warp_table.h), bins them on the warp's
 * chart (51 x 101 cells), and prints the pooled chi-square test of the
 * histogram against the pdf integrated over each cell (the test of
 * tests/test_warps_chi2.c, at one setting), the pdf's integral and how far
 * pdf(x) strays from the pdf the sampler returned. --samples writes every
 * sample (x,y,z,pdf or x,y,pdf); --image writes the histogram, the integrated
 * pdf and their standardized difference side by side. Outputs go through a
 * temporary file and a rename. */
#include "bench/cli/commands.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bench/cli/cli.h"
#include "core/file.h"
#include "core/rng.h"
#include "core/stats.h"
#include "core/warp_table.h"
#include "reports/png.h"

#define WARP_SAMPLES 1000000
#define WARP_SEED 1

static const mc_cli_option warp_options[] = {
    {"-n", "N", MC_CLI_STR(WARP_SAMPLES), "samples to draw, 1 to 2^36", 0},
    {"-s", "SEED", MC_CLI_STR(WARP_SEED), "the seed of the sample stream", 0},
    {"--samples", "FILE.csv", NULL,
     "also write every sample: x,y,z,pdf (directions and 3-D points) or x,y,pdf (2-D), the "
     "pdf being the one the sampler returned", 0},
    {"--image", "FILE.png", NULL,
     "also write the sample histogram, the integrated pdf and their standardized difference "
     "side by side on the warp's 2-D chart", 0},
    {NULL, NULL, NULL, NULL, 0},
};

const mc_cli_command mc_cli_warp = {
    .name = "warp",
    .operands = "SPEC",
    .summary = "Draw N samples from one sampling warp (mcvar list warps), bin them on the "
               "warp's chart (51 x 101 cells) and print the pooled chi-square test of the "
               "histogram against the pdf integrated over each cell, with the pdf's integral "
               "and its largest disagreement with the pdf the sampler returned.",
    .options = warp_options,
    .run = mc_cmd_warp,
};

enum { CELL_PIXELS = 4, PANEL_GAP = 6, QUADRATURE_ORDER = 4 };
static const uint64_t max_samples = UINT64_C(1) << 36;
static const double residual_range = 4.0; /* colours saturate at +-4 standard deviations */
static const double headroom = 1.25;      /* density scale above the pdf's 98th percentile */

void mc_list_warps(FILE *out)
{
    fprintf(out, "warps (mcvar warp SPEC; directions are unit vectors, pdfs per steradian "
                 "or per unit area):\n");
    for (const mc_warp_type *const *t = mc_warp_types; *t; t++) {
        fprintf(out, "  %-20s %s\n", (*t)->name, (*t)->help);
        for (const mc_param *p = (*t)->params; p->key; p++)
            fprintf(out, "    %-11s %-8s default %-12s %s\n", p->key, p->type, p->def, p->help);
    }
}

/* Viridis (van der Walt and Smith, matplotlib), 9 stops, linearly interpolated. */
static void viridis(double v, unsigned char *rgb)
{
    static const unsigned char stops[9][3] = {
        {68, 1, 84},    {71, 44, 122},  {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
        {39, 173, 129}, {92, 200, 99},  {170, 220, 50}, {253, 231, 37},
    };
    double x = mc_clamp(v, 0.0, 1.0) * 8.0;
    int i = x >= 8.0 ? 7 : (int)x;
    double f = x - i;
    for (int c = 0; c < 3; c++)
        rgb[c] = (unsigned char)lround((1.0 - f) * stops[i][c] + f * stops[i + 1][c]);
}

/* Blue (below expectation) through white to red (above). */
static void diverging(double r, unsigned char *rgb)
{
    double a = mc_clamp(fabs(r) / residual_range, 0.0, 1.0);
    unsigned char fade = (unsigned char)lround(255.0 * (1.0 - a));
    if (r < 0) {
        rgb[0] = fade;
        rgb[1] = fade;
        rgb[2] = 255;
    } else {
        rgb[0] = 255;
        rgb[1] = fade;
        rgb[2] = fade;
    }
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Three panels of ns x nt cells laid out on the chart (rows s from the top,
 * columns t): the sample density and the pdf's cell average, both per unit of
 * the warp's own measure (steradians or area) so that a lobe looks like a
 * lobe, on one linear scale from 0 to 1.25 times the 98th percentile of the
 * pdf's cell averages (a pole where the pdf diverges would otherwise darken
 * the rest; the headroom keeps the noise of a flat pdf visible both ways);
 * then (o - e) / sqrt(e). */
static mc_status write_image(const char *path, const double *observed, const double *expected,
                             const double *measure, int ns, int nt, double n, double *vmax_out,
                             mc_error *err)
{
    int cells = ns * nt;
    int pw = nt * CELL_PIXELS, ph = ns * CELL_PIXELS;
    int width = 3 * pw + 2 * PANEL_GAP, height = ph;
    unsigned char *rgb = malloc((size_t)width * (size_t)height * 3);
    double *sorted = malloc((size_t)cells * sizeof *sorted);
    if (!rgb || !sorted) {
        free(rgb);
        free(sorted);
        return mc_error_set(err, MC_EIO, "%s: out of memory for the image", path);
    }
    memset(rgb, 255, (size_t)width * (size_t)height * 3);
    for (int k = 0; k < cells; k++)
        sorted[k] = measure[k] > 0 ? expected[k] / (n * measure[k]) : 0.0;
    qsort(sorted, (size_t)cells, sizeof *sorted, by_value);
    double vmax = headroom * sorted[(int)(0.98 * (cells - 1))];
    free(sorted);
    *vmax_out = vmax;
    for (int i = 0; i < ns; i++) {
        for (int j = 0; j < nt; j++) {
            int k = i * nt + j;
            double o = observed[k], e = expected[k];
            double scale = measure[k] > 0 && vmax > 0 ? 1.0 / (n * measure[k] * vmax) : 0.0;
            unsigned char c[3][3];
            viridis(o * scale, c[0]);
            viridis(e * scale, c[1]);
            if (e > 0)
                diverging((o - e) / sqrt(e), c[2]);
            else if (o > 0) /* samples where the pdf says none can be: black */
                memset(c[2], 0, 3);
            else
                memset(c[2], 160, 3);
            for (int p = 0; p < 3; p++)
                for (int y = i * CELL_PIXELS; y < (i + 1) * CELL_PIXELS; y++)
                    for (int x = j * CELL_PIXELS; x < (j + 1) * CELL_PIXELS; x++)
                        memcpy(&rgb[3 * ((size_t)y * (size_t)width +
                                         (size_t)(p * (pw + PANEL_GAP) + x))],
                               c[p], 3);
        }
    }
    mc_status s = mc_png_write_rgb8(path, rgb, width, height, err);
    free(rgb);
    return s;
}

int mc_cmd_warp(int argc, char **argv)
{
    const char *spec_text = NULL, *samples_path = NULL, *image_path = NULL;
    uint64_t n = WARP_SAMPLES, seed = WARP_SEED;
    for (int i = 1; i < argc; i++) {
        const mc_cli_option *o;
        const char *v;
        mc_cli_arg kind = mc_cli_next(&mc_cli_warp, argc, argv, &i, &o, &v);
        if (kind == MC_CLI_HELP)
            return 0;
        if (kind == MC_CLI_ERROR)
            return MC_EUSAGE;
        if (kind == MC_CLI_OPERAND) {
            if (spec_text)
                return mc_cli_usage_error(&mc_cli_warp, "one SPEC only, not '%s' and '%s'",
                                          spec_text, v);
            spec_text = v;
        } else if (!strcmp(o->name, "-n")) {
            if (!mc_cli_parse_u64(v, &n) || n < 1 || n > max_samples)
                return mc_cli_usage_error(
                    &mc_cli_warp, "-n '%s' must be a whole number of samples, 1 to 2^36", v);
        } else if (!strcmp(o->name, "-s")) {
            if (!mc_cli_parse_u64(v, &seed))
                return mc_cli_usage_error(&mc_cli_warp, "-s '%s' must be a whole number (the seed)",
                                          v);
        } else if (!strcmp(o->name, "--samples")) {
            samples_path = v;
        } else {
            image_path = v;
        }
    }
    if (!spec_text)
        return mc_cli_usage_error(&mc_cli_warp, "missing SPEC (`mcvar list warps` lists them)");

    mc_warp w;
    mc_error err;
    if (mc_warp_parse(spec_text, &w, &err)) {
        fprintf(stderr, "mcvar warp: %s\n", err.msg);
        return 2;
    }

    const int ns = MC_WARP_CHART_NS, nt = MC_WARP_CHART_NT, cells = ns * nt;
    double *observed = calloc((size_t)cells, sizeof *observed);
    double *prob = malloc((size_t)cells * sizeof *prob);
    double *expected = malloc((size_t)cells * sizeof *expected);
    if (!observed || !prob || !expected) {
        free(observed);
        free(prob);
        free(expected);
        fprintf(stderr, "mcvar warp: out of memory\n");
        return 3;
    }
    int status = 0;
    FILE *csv = NULL;
    char *csv_tmp = NULL;
    if (samples_path) {
        csv = mc_atomic_open(samples_path, &csv_tmp, &err);
        if (!csv) {
            fprintf(stderr, "mcvar warp: %s\n", err.msg);
            status = 3;
            goto done;
        }
        fputs(w.type->dim == 3 ? "x,y,z,pdf\n" : "x,y,pdf\n", csv);
    }

    mc_rng rng;
    mc_rng_for_replicate(&rng, seed, w.spec, 0, MC_STREAM_SAMPLES);
    uint64_t outside = 0, nonfinite = 0;
    double tries_total = 0.0, max_pdf_err = 0.0;
    for (uint64_t k = 0; k < n; k++) {
        double pdf;
        unsigned tries;
        mc_vec3 x = mc_warp_sample(&w, &rng, &pdf, &tries);
        tries_total += tries;
        if (csv) {
            if (w.type->dim == 3)
                fprintf(csv, "%.17g,%.17g,%.17g,%.17g\n", x.x, x.y, x.z, pdf);
            else
                fprintf(csv, "%.17g,%.17g,%.17g\n", x.x, x.y, pdf);
        }
        if (!isfinite(x.x) || !isfinite(x.y) || !isfinite(x.z) || !isfinite(pdf))
            nonfinite++;
        double p = mc_warp_pdf(&w, x);
        if (pdf > 0)
            max_pdf_err = fmax(max_pdf_err, fabs(p - pdf) / pdf);
        long cell = mc_warp_cell(&w, x, ns, nt);
        if (cell < 0)
            outside++;
        else
            observed[cell] += 1.0;
    }
    if (csv) {
        mc_status s = mc_atomic_commit(csv, csv_tmp, samples_path, &err);
        csv = NULL;
        if (s) {
            fprintf(stderr, "mcvar warp: %s\n", err.msg);
            status = 3;
            goto done;
        }
    }

    if (mc_warp_cell_probabilities(&w, ns, nt, QUADRATURE_ORDER, prob, &err)) {
        fprintf(stderr, "mcvar warp: %s\n", err.msg);
        status = 3;
        goto done;
    }
    double integral = 0.0;
    for (int k = 0; k < cells; k++) {
        integral += prob[k];
        expected[k] = prob[k] * (double)n;
    }
    mc_chi2_result chi2;
    mc_chi2_pooled(observed, expected, (size_t)cells, 5.0, &chi2);
    if (outside > 0) /* a sample outside the domain fails the test outright */
        chi2.p_value = 0.0;

    printf("warp       %s\n", w.spec);
    printf("samples    %llu (seed %llu)\n", (unsigned long long)n, (unsigned long long)seed);
    printf("chart      %s, %d x %d cells (rows s, columns t)\n", mc_warp_chart_name(&w), ns, nt);
    printf("pdf        integral over the chart %.10f; max |pdf(x) - pdf returned| / pdf returned "
           "%.3g; %llu non-finite samples\n",
           integral, max_pdf_err, (unsigned long long)nonfinite);
    printf("chi-square %.6g on %.0f dof, p = %.4g (%zu cells pooled, %.0f samples in cells of "
           "expected count 0, %llu outside the domain)\n",
           chi2.statistic, chi2.dof, chi2.p_value, chi2.pooled_cells, chi2.zero_expected_hits,
           (unsigned long long)outside);
    if (!w.type->sample)
        printf("tries      %.6f pairs of uniforms per sample (4/pi = %.6f)\n",
               tries_total / (double)n, 4.0 / 3.14159265358979323846);
    if (samples_path)
        printf("wrote      %s\n", samples_path);
    if (image_path) {
        double vmax = 0.0;
        if (mc_warp_cell_measures(&w, ns, nt, QUADRATURE_ORDER, prob, &err) ||
            write_image(image_path, observed, expected, prob, ns, nt, (double)n, &vmax, &err)) {
            fprintf(stderr, "mcvar warp: %s\n", err.msg);
            status = 3;
            goto done;
        }
        printf("wrote      %s (on the chart, s down, t across; left: sample density, middle: "
               "the pdf, both per %s from 0 to %.4g; right: (observed - expected)/sqrt(expected) "
               "per cell, blue -%g to red +%g, black where the pdf is 0)\n",
               image_path, w.type->is_direction ? "steradian" : "unit area", vmax,
               residual_range, residual_range);
    }

done:
    if (csv)
        mc_atomic_abort(csv, csv_tmp);
    free(observed);
    free(prob);
    free(expected);
    return status;
}
