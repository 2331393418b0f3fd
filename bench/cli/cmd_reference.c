/* cmd_reference.c: `mcvar reference SCENE [--spp N] [-m M] [-e SPEC] [-s SEED]
 * [-t THREADS] [-o FILE.exr]`: a converged reference image with its per-pixel
 * standard error, which render and sweep use for bias where no analytic value
 * exists (register it with `mcvar render --reference FILE`, or put it at
 * $MCVAR_REFERENCE_DIR/NAME.ref.exr, where sweep, render, check and info find
 * it for every pixel of scene NAME: bench/cli/cli.c).
 *
 * Each pixel and channel gets M replicates of N / M samples of the estimator
 * (default mis, the integrand's [light, brdf] with the balance heuristic); its
 * value is their mean and its standard error S / sqrt(M). Pixels where
 * Lambert's formula applies (pixel.h) are exact, with standard error 0. The
 * default seed differs from render's, so that a reference and the renders it
 * judges are independent.
 *
 * Output: FILE.exr (default NAME.ref.exr) with FLOAT channels R, G, B and
 * stderr.R, stderr.G, stderr.B, through a temporary file and a rename. */
#include "bench/cli/commands.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench/cli/cli.h"
#include "bench/harness/image.h"
#include "core/exr.h"
#include "integrands/pixel/pixel.h"

#define REFERENCE_ESTIMATOR "mis"
#define REFERENCE_SAMPLES 4096
#define REFERENCE_REPLICATES 16
#define REFERENCE_SEED 271828182

static const mc_cli_option reference_options[] = {
    {"--spp", "N", MC_CLI_STR(REFERENCE_SAMPLES),
     "samples per pixel and channel in all, split into M replicates of N / M (rounded "
     "down); at least M", 0},
    {"-m", "M", MC_CLI_STR(REFERENCE_REPLICATES),
     "replicates, whose spread gives each pixel's standard error; 2 to 1e6", 0},
    {"-e", "SPEC", REFERENCE_ESTIMATOR, "the estimator; mcvar list estimators shows them", 0},
    {"-s", "SEED", MC_CLI_STR(REFERENCE_SEED),
     "the base seed; the default differs from render's so that a reference and the renders "
     "it judges are independent", 0},
    {"-t", "THREADS", "the processor count", "worker threads, 1 to 1024", 0},
    {"-o", "FILE.exr", "NAME.ref.exr in the current folder",
     "the output image; its folder is made with its parents if missing", 0},
    {NULL, NULL, NULL, NULL, 0},
};

const mc_cli_command mc_cli_reference = {
    .name = "reference",
    .operands = "SCENE",
    .summary = "Render a converged reference of SCENE with its per-pixel standard error, for "
               "the bias of render and sweep where no analytic value exists.",
    .options = reference_options,
    .details = "Writes FILE.exr with FLOAT channels R, G, B (the mean of the M replicates) "
               "and stderr.R, stderr.G, stderr.B (S / sqrt(M)); pixels where Lambert's formula "
               "applies are exact, with standard error 0. Use it with mcvar render "
               "--reference FILE.exr, or put it at $MCVAR_REFERENCE_DIR/NAME.ref.exr, where "
               "every pixel integrand of scene NAME finds it.",
    .run = mc_cmd_reference,
};

int mc_cmd_reference(int argc, char **argv)
{
    mc_render_options opt = {.estimator = REFERENCE_ESTIMATOR, .replicates = REFERENCE_REPLICATES,
                             .seed = REFERENCE_SEED, .spp = REFERENCE_SAMPLES, .analytic = true};
    const char *out = NULL;
    int rc = mc_render_parse_common(&mc_cli_reference, argc, argv, &opt, &out);
    if (rc)
        return rc < 0 ? 0 : rc;
    if (opt.spp < opt.replicates) {
        return mc_cli_usage_error(&mc_cli_reference, "--spp %llu is fewer than the %llu replicates",
                                  (unsigned long long)opt.spp, (unsigned long long)opt.replicates);
    }
    uint64_t total = opt.spp;
    opt.spp = total / opt.replicates;
    char *name = mc_pixel_scene_short_name(opt.scene);
    char *path = NULL;
    if (!out) {
        size_t len = strlen(name) + 16;
        path = malloc(len);
        snprintf(path, len, "%s.ref.exr", name);
        out = path;
    }
    /* The scene first (a usage error), then the output's folder, before the
     * long render. */
    mc_error err;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_get(opt.scene, &ps, &err)) {
        fprintf(stderr, "mcvar reference: %s\n", err.msg);
        free(name);
        free(path);
        return MC_EUSAGE;
    }
    if (mc_cli_ensure_parent_dir(out, &err)) {
        fprintf(stderr, "mcvar reference: %s\n", err.msg);
        free(name);
        free(path);
        return MC_EIO;
    }
    mc_render_result r;
    opt.progress = isatty(2);
    mc_status s = mc_render_image(&opt, &r, &err);
    if (s) {
        fprintf(stderr, "mcvar reference: %s\n", err.msg);
        free(name);
        free(path);
        return s;
    }
    mc_exr_image img;
    s = mc_exr_image_init(&img, r.width, r.height, &err);
    if (!s && !mc_render_set_attributes(&img, &opt, r.estimator ? r.estimator : opt.estimator, argc, argv))
        s = mc_error_set(&err, MC_EIO, "out of memory");
    static const char *const names[3] = {"R", "G", "B"};
    static const char *const se_names[3] = {"stderr.R", "stderr.G", "stderr.B"};
    size_t n = (size_t)r.width * (size_t)r.height, exact = 0;
    double se_sum = 0.0;
    for (int c = 0; c < 3 && !s; c++) {
        float *mean = mc_exr_add_channel(&img, names[c]);
        float *se = mc_exr_add_channel(&img, se_names[c]);
        if (!mean || !se) {
            s = mc_error_set(&err, MC_EIO, "out of memory");
            break;
        }
        for (size_t i = 0; i < n; i++) {
            bool analytic = r.variance[c][i] == 0.0 && r.reference_stderr[c][i] == 0.0;
            mean[i] = (float)r.mean[c][i];
            se[i] = analytic ? 0.0f : (float)sqrt(r.variance[c][i] / (double)opt.replicates);
            exact += analytic;
            se_sum += se[i];
        }
    }
    if (!s)
        s = mc_exr_write(out, &img, &err);
    if (s)
        fprintf(stderr, "mcvar reference: %s\n", err.msg);
    else
        printf("%s: %d x %d, %s, %llu samples per pixel and channel (%llu x %llu); "
               "%zu of %zu pixel channels exact; mean stderr %.3g; %.2f s\nwrote %s\n",
               opt.scene, r.width, r.height, r.estimator, (unsigned long long)total,
               (unsigned long long)opt.replicates, (unsigned long long)opt.spp, exact, 3 * n,
               se_sum / (3.0 * (double)n), r.wall_seconds, out);
    mc_exr_image_free(&img);
    mc_render_result_free(&r);
    free(name);
    free(path);
    return s;
}
