/* cmd_render.c: `mcvar render SCENE [-e SPEC] [--spp N] [-m M] [-s SEED]
 * [-t THREADS] [-o DIR] [--reference FILE.exr]`, and the image loop that
 * `mcvar reference` and the ray benchmark share (mc_render_image).
 *
 * Each pixel and channel (R, G, B) is one cell, pixel:scene=S,x=X,y=Y,channel=C
 * with the estimator at n = spp (and ,spp=N when N decides the effect set
 * differently from the scene's Sampler pixelsamples: antialiasing only when
 * N > 1, so --spp 1 samples pixel centres, pixel.h), run for M replicates by the driver
 * (mc_run_replicates, one thread per cell; the cells are spread over the
 * threads). A replicate's seed hashes the cell's canonical key, so the image is
 * the same for any thread count.
 *
 * Outputs, each through a temporary file and a rename:
 *   DIR/NAME.exr  FLOAT channels R, G, B (the mean of the M replicates),
 *                 variance.R/G/B (the variance of one estimate of spp samples),
 *                 and where a reference exists bias.R/G/B (mean - reference) and
 *                 relerr.R/G/B (|bias| / |reference|; 0 where both are 0).
 *   DIR/NAME.png  a preview: the mean clamped to [0, 1], sRGB-encoded.
 *   DIR/render.csv one row per image (a row of the same integrand, estimator,
 *                 n, M and seed is replaced): sweep.csv's columns averaged over
 *                 pixels and channels, then width, height, mse, rel_mse,
 *                 rays_per_second, and the work per sample (one inner
 *                 evaluation of one pixel and channel): dims_per_sample, the
 *                 primary numbers consumed, and rays_per_sample, the camera,
 *                 shadow and brdf rays traced. Per pixel and channel,
 *                   mse_p = var_p (1 - 1/M) + (mean_p - ref_p)^2 - se_ref_p^2,
 *                 an unbiased estimate of bias^2 + variance of one estimate;
 *                 rel_mse_p = mse_p / (ref_p^2 + 0.01) (the relative MSE of
 *                 Rousselle et al. 2011, whose 0.01 keeps black pixels from
 *                 dominating). Without a reference, mse is the variance alone. */
#include "bench/commands.h"
#include "bench/render.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench/cli.h"
#include "bench/driver.h"
#include "core/stats.h"
#include "integrands/pixel/pixel.h"
#include "reports/csv.h"
#include "reports/exr.h"
#include "reports/png.h"

static const char *const channel_spec[3] = {"r", "g", "b"};

static double wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void mc_render_result_free(mc_render_result *r)
{
    if (!r)
        return;
    for (int c = 0; c < 3; c++) {
        free(r->mean[c]);
        free(r->variance[c]);
        free(r->reference[c]);
        free(r->reference_stderr[c]);
    }
    free(r->estimator);
    memset(r, 0, sizeof *r);
}

/* One cell: pixel i, channel c. Returns its status; fills the result's slots. */
static mc_status render_cell(const mc_render_options *opt, const char *suffix,
                             const mc_estimator *est, int x, int y, int c, mc_render_result *r,
                             double *estimates, mc_counters *counters, double *cpu, mc_error *err)
{
    size_t i = (size_t)y * (size_t)r->width + (size_t)x;
    char spec[4096];
    snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d,channel=%s%s", opt->scene, x, y,
             channel_spec[c], suffix);
    mc_integrand *ig;
    mc_status s = mc_integrand_create(spec, &ig, err);
    if (s)
        return s;
    r->reference[c][i] = ig->has_reference ? ig->reference : NAN;
    r->reference_stderr[c][i] = ig->has_reference ? ig->reference_stderr : NAN;
    if (opt->analytic && ig->has_reference && ig->reference_stderr == 0.0) {
        r->mean[c][i] = ig->reference;
        r->variance[c][i] = 0.0;
        mc_integrand_free(ig);
        return MC_OK;
    }
    mc_plan *plan = NULL;
    char why[512] = "";
    s = mc_estimator_bind(est, ig, &plan, why, sizeof why);
    if (!s && !plan)
        s = mc_error_set(err, MC_EUSAGE, "estimator '%s' does not apply to %s: %s", est->canonical,
                         ig->canonical, why);
    else if (s)
        mc_error_set(err, s, "%s", why);
    if (!s) {
        mc_cell_options cell = {.n = opt->spp, .replicates = opt->replicates, .seed = opt->seed,
                                .threads = 1};
        mc_counters k;
        double t;
        s = mc_run_replicates(ig, est, plan, &cell, estimates, &k, &t, err);
        if (!s) {
            mc_accum acc = {0};
            for (uint64_t j = 0; j < opt->replicates; j++)
                mc_accum_add(&acc, estimates[j]);
            r->mean[c][i] = acc.mean;
            r->variance[c][i] = mc_accum_variance(&acc);
            mc_counters_add(counters, &k);
            *cpu += t;
            if (!r->dim)
                r->dim = mc_integrand_dim(ig);
            if (!r->estimator)
                r->estimator = strdup(plan->canonical);
        }
    }
    mc_estimator_free_plan(plan);
    mc_integrand_free(ig);
    return s;
}

mc_status mc_render_image(const mc_render_options *opt, mc_render_result *r, mc_error *err)
{
    memset(r, 0, sizeof *r);
    const mc_pixel_scene *ps;
    mc_status s = mc_pixel_scene_get(opt->scene, &ps, err);
    if (s)
        return s;
    if (opt->reference_exr && (s = mc_pixel_set_reference(opt->scene, opt->reference_exr, err)))
        return s;
    mc_estimator *est;
    if ((s = mc_estimator_create(opt->estimator, &est, err)))
        return s;
    /* The spp that decides antialiasing, when it is not the scene's own. */
    char suffix[48] = "";
    if ((opt->spp > 1) != (ps->scene.pixel_samples > 1))
        snprintf(suffix, sizeof suffix, ",spp=%llu", (unsigned long long)opt->spp);
    r->width = ps->scene.xres;
    r->height = ps->scene.yres;
    size_t n = (size_t)r->width * (size_t)r->height;
    bool ok = true;
    for (int c = 0; c < 3; c++) {
        r->mean[c] = malloc(n * sizeof(double));
        r->variance[c] = malloc(n * sizeof(double));
        r->reference[c] = malloc(n * sizeof(double));
        r->reference_stderr[c] = malloc(n * sizeof(double));
        ok = ok && r->mean[c] && r->variance[c] && r->reference[c] && r->reference_stderr[c];
    }
    if (!ok) {
        mc_estimator_free(est);
        mc_render_result_free(r);
        return mc_error_set(err, MC_EIO, "out of memory for a %d x %d image", r->width, r->height);
    }
    mc_status first = MC_OK;
    mc_error first_err = {{0}};
    double cpu = 0.0, t0 = wall_seconds();
    mc_counters total = {0};
    long long count = (long long)n;
#pragma omp parallel num_threads(opt->threads) reduction(+ : cpu)
    {
        double *estimates = malloc(opt->replicates * sizeof *estimates);
        mc_counters mine = {0};
        mc_error e;
#pragma omp for schedule(dynamic, 1)
        for (long long i = 0; i < count; i++) {
            mc_status cs = estimates ? MC_OK : mc_error_set(&e, MC_EIO, "out of memory");
            for (int c = 0; c < 3 && !cs; c++)
                cs = render_cell(opt, suffix, est, (int)(i % r->width), (int)(i / r->width), c, r,
                                 estimates, &mine, &cpu, &e);
            if (cs) {
#pragma omp critical(mc_render_error)
                if (!first) {
                    first = cs;
                    first_err = e;
                }
            }
        }
#pragma omp critical(mc_render_counters)
        mc_counters_add(&total, &mine);
        free(estimates);
    }
    mc_estimator_free(est);
    if (first) {
        if (err)
            *err = first_err;
        mc_render_result_free(r);
        return first;
    }
    if (!r->estimator) /* every pixel analytic: name the estimator as given */
        r->estimator = strdup(opt->estimator);
    r->counters = total;
    r->cpu_seconds = cpu;
    r->wall_seconds = wall_seconds() - t0;
    r->has_reference = true;
    for (size_t i = 0; i < n && r->has_reference; i++)
        r->has_reference = !isnan(r->reference[0][i]);
    return MC_OK;
}

/* ---- outputs --------------------------------------------------------------- */

static mc_status write_exr(const char *path, const mc_render_result *r, mc_error *err)
{
    static const char *const names[3] = {"R", "G", "B"};
    mc_exr_image img;
    mc_status s = mc_exr_image_init(&img, r->width, r->height, err);
    if (s)
        return s;
    size_t n = (size_t)r->width * (size_t)r->height;
    char name[32];
    for (int c = 0; c < 3 && !s; c++) {
        float *mean = mc_exr_add_channel(&img, names[c]);
        snprintf(name, sizeof name, "variance.%s", names[c]);
        float *var = mc_exr_add_channel(&img, name);
        float *bias = NULL, *rel = NULL;
        if (r->has_reference) {
            snprintf(name, sizeof name, "bias.%s", names[c]);
            bias = mc_exr_add_channel(&img, name);
            snprintf(name, sizeof name, "relerr.%s", names[c]);
            rel = mc_exr_add_channel(&img, name);
        }
        if (!mean || !var || (r->has_reference && (!bias || !rel))) {
            s = mc_error_set(err, MC_EIO, "out of memory");
            break;
        }
        for (size_t i = 0; i < n; i++) {
            mean[i] = (float)r->mean[c][i];
            var[i] = (float)r->variance[c][i];
            if (bias) {
                double b = r->mean[c][i] - r->reference[c][i];
                double ref = fabs(r->reference[c][i]);
                bias[i] = (float)b;
                rel[i] = (float)(b == 0 ? 0.0 : fabs(b) / ref);
            }
        }
    }
    if (!s)
        s = mc_exr_write(path, &img, err);
    mc_exr_image_free(&img);
    return s;
}

/* sRGB's transfer function (IEC 61966-2-1). */
static unsigned char srgb8(double v)
{
    v = mc_clamp(isnan(v) ? 0.0 : v, 0.0, 1.0);
    double e = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    return (unsigned char)lrint(255.0 * e);
}

static mc_status write_png(const char *path, const mc_render_result *r, mc_error *err)
{
    size_t n = (size_t)r->width * (size_t)r->height;
    unsigned char *rgb = malloc(3 * n);
    if (!rgb)
        return mc_error_set(err, MC_EIO, "out of memory");
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++)
            rgb[3 * i + (size_t)c] = srgb8(r->mean[c][i]);
    mc_status s = mc_png_write_rgb8(path, rgb, r->width, r->height, err);
    free(rgb);
    return s;
}

void mc_render_summary(const mc_render_options *opt, const mc_render_result *r, mc_row *row,
                       mc_render_extra *extra)
{
    memset(row, 0, sizeof *row);
    size_t n = (size_t)r->width * (size_t)r->height;
    double count = 3.0 * (double)n, m = (double)opt->replicates;
    double sum_ref = 0, sum_mean = 0, sum_bias = 0, sum_var = 0, sum_bias_var = 0, sum_mse = 0,
           sum_rel = 0;
    for (int c = 0; c < 3; c++)
        for (size_t i = 0; i < n; i++) {
            double mean = r->mean[c][i], var = r->variance[c][i];
            double ref = r->reference[c][i], se = r->reference_stderr[c][i];
            sum_mean += mean;
            sum_var += var;
            double mse = var;
            double scale = mean * mean;
            if (r->has_reference) {
                double b = mean - ref;
                sum_ref += ref;
                sum_bias += b;
                sum_bias_var += var / m + se * se;
                mse = var * (1.0 - 1.0 / m) + b * b - se * se;
                scale = ref * ref;
            }
            sum_mse += mse;
            sum_rel += mse / (scale + 0.01);
        }
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "pixel:scene=%s", opt->scene);
    row->integrand = mc_strbuf_take(&sb);
    row->estimator = strdup(r->estimator ? r->estimator : opt->estimator);
    row->dim = r->dim;
    row->n = opt->spp;
    row->replicates = opt->replicates;
    row->seed = opt->seed;
    row->reference = r->has_reference ? sum_ref / count : NAN;
    row->mean = sum_mean / count;
    row->bias = r->has_reference ? sum_bias / count : NAN;
    row->bias_stderr = r->has_reference ? sqrt(sum_bias_var) / count : NAN;
    row->bias_t = row->bias / row->bias_stderr;
    row->variance = sum_var / count;
    /* Approximate: as if every pixel had the image's mean variance, with
     * count (M - 1) degrees of freedom; GSL's chi-square inverse does not
     * converge for so many, where Wilson and Hilferty's cube-root normal
     * approximation is accurate to about 1e-4. */
    double dof = count * (m - 1.0);
    if (dof <= 1000) {
        mc_variance_interval(row->variance, dof + 1.0, 0.05, &row->variance_lo, &row->variance_hi);
    } else {
        double z = mc_normal_quantile(0.975), a = 2.0 / (9.0 * dof);
        double hi = dof * pow(1.0 - a + z * sqrt(a), 3.0), lo = dof * pow(1.0 - a - z * sqrt(a), 3.0);
        row->variance_lo = dof * row->variance / hi;
        row->variance_hi = dof * row->variance / lo;
    }
    row->per_sample_variance = (double)opt->spp * row->variance;
    double mse = sum_mse / count, rel_mse = sum_rel / count;
    row->rmse = sqrt(fmax(mse, 0.0));
    row->rel_rmse = sqrt(fmax(rel_mse, 0.0));
    double estimates = m * count;
    row->ns_per_sample = 1e9 * r->cpu_seconds / (estimates * (double)opt->spp);
    double seconds_per_estimate = r->cpu_seconds / estimates;
    row->efficiency = 1.0 / (row->variance * seconds_per_estimate);
    double scale = r->has_reference ? row->reference : row->mean;
    row->time_to_1pct_s = seconds_per_estimate * row->variance / (1e-4 * scale * scale);
    row->nonfinite = r->counters.nonfinite;
    row->threads = opt->threads;
    row->kurtosis = NAN;
    row->max_weight = NAN;
    row->rays_camera = r->counters.rays_camera;
    row->rays_shadow = r->counters.rays_shadow;
    row->rays_brdf = r->counters.rays_brdf;
    extra->mse = mse;
    extra->rel_mse = rel_mse;
    double rays = (double)(r->counters.rays_camera + r->counters.rays_shadow + r->counters.rays_brdf);
    extra->rays_per_second = r->cpu_seconds > 0 ? rays / r->cpu_seconds : NAN;
}

/* The first five fields of a CSV line (integrand ... replicates) and the
 * seed, as text: the key a later render of the same image replaces. */
static char *row_key(const char *line)
{
    mc_strbuf sb = {0};
    int field = 0;
    bool quoted = false;
    for (const char *p = line; *p && *p != '\n' && field < 6; p++) {
        if (*p == '"')
            quoted = !quoted;
        if (*p == ',' && !quoted)
            field++;
        if (field < 6)
            mc_strbuf_printf(&sb, "%c", *p);
    }
    return mc_strbuf_take(&sb);
}

static mc_status write_csv(const char *path, const mc_row *row, const mc_render_extra *extra,
                           const mc_render_result *r, mc_error *err)
{
    int width = r->width, height = r->height;
    double samples = 3.0 * (double)width * (double)height * (double)row->replicates * (double)row->n;
    double rays = (double)(r->counters.rays_camera + r->counters.rays_shadow + r->counters.rays_brdf);
    char *line = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&line, &len);
    if (!mem)
        return mc_error_set(err, MC_EIO, "out of memory");
    mc_csv_write_row(mem, row);
    fclose(mem);
    while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r'))
        line[--len] = '\0';
    mc_strbuf out = {0};
    mc_strbuf_printf(&out, "%s,width,height,mse,rel_mse,rays_per_second,dims_per_sample,"
                           "rays_per_sample\n", mc_csv_header);
    char *key = row_key(line);
    /* Keep the other images' rows of an earlier file with the same header. */
    FILE *old = fopen(path, "r");
    if (old) {
        char *text = NULL;
        size_t cap = 0;
        ssize_t got = getline(&text, &cap, old);
        bool same_header = got > 0 && !strncmp(text, out.data, (size_t)got);
        while (same_header && (got = getline(&text, &cap, old)) > 0) {
            char *k = row_key(text);
            if (strcmp(k, key))
                mc_strbuf_printf(&out, "%s%s", text, text[got - 1] == '\n' ? "" : "\n");
            free(k);
        }
        free(text);
        fclose(old);
    }
    free(key);
    mc_strbuf_printf(&out, "%s,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", line, width, height,
                     extra->mse, extra->rel_mse, extra->rays_per_second,
                     (double)r->counters.dims / samples, rays / samples);
    free(line);
    mc_status s = mc_write_file_atomic(path, out.data, out.len, err);
    mc_strbuf_free(&out);
    return s;
}

static const char render_usage[] = "usage: mcvar render SCENE [-e SPEC] [--spp N] [-m M] "
                                   "[-s SEED] [-t THREADS] [-o DIR] [--reference FILE.exr]";

int mc_render_parse_common(const char *cmd, int argc, char **argv, mc_render_options *opt,
                           const char **out, const char *const *extra_flags, const char **extra_values)
{
    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_num_procs();
#endif
    opt->threads = threads;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (arg[0] != '-') {
            if (opt->scene) {
                fprintf(stderr, "mcvar %s: one scene only ('%s' and '%s')\n", cmd, opt->scene, arg);
                return MC_EUSAGE;
            }
            opt->scene = arg;
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "mcvar %s: option '%s' needs a value\n", cmd, arg);
            return MC_EUSAGE;
        }
        const char *value = argv[++i];
        uint64_t v;
        if (!strcmp(arg, "-e")) {
            opt->estimator = value;
        } else if (!strcmp(arg, "--spp")) {
            if (!mc_cli_parse_u64(value, &v) || v < 1 || v > ((uint64_t)1 << 40)) {
                fprintf(stderr, "mcvar %s: --spp needs a whole number of samples >= 1, not '%s'\n",
                        cmd, value);
                return MC_EUSAGE;
            }
            opt->spp = v;
        } else if (!strcmp(arg, "-m")) {
            if (!mc_cli_parse_u64(value, &v) || v < 2 || v > 1000000) {
                fprintf(stderr, "mcvar %s: -m needs a whole number of replicates from 2 to 1e6, "
                                "not '%s'\n", cmd, value);
                return MC_EUSAGE;
            }
            opt->replicates = v;
        } else if (!strcmp(arg, "-s")) {
            if (!mc_cli_parse_u64(value, &v)) {
                fprintf(stderr, "mcvar %s: -s needs a whole number seed, not '%s'\n", cmd, value);
                return MC_EUSAGE;
            }
            opt->seed = v;
        } else if (!strcmp(arg, "-t")) {
            if (!mc_cli_parse_u64(value, &v) || v < 1 || v > 1024) {
                fprintf(stderr, "mcvar %s: -t needs a thread count from 1 to 1024, not '%s'\n",
                        cmd, value);
                return MC_EUSAGE;
            }
            opt->threads = (int)v;
        } else if (!strcmp(arg, "-o")) {
            *out = value;
        } else {
            bool known = false;
            for (int k = 0; extra_flags && extra_flags[k]; k++)
                if (!strcmp(arg, extra_flags[k])) {
                    extra_values[k] = value;
                    known = true;
                }
            if (!known) {
                fprintf(stderr, "mcvar %s: unknown option '%s'\n", cmd, arg);
                return MC_EUSAGE;
            }
        }
    }
    if (!opt->scene) {
        fprintf(stderr, "mcvar %s: which scene? (mcvar list scenes)\n", cmd);
        return MC_EUSAGE;
    }
    return MC_OK;
}

int mc_cmd_render(int argc, char **argv)
{
    mc_render_options opt = {.estimator = "mis", .replicates = 4, .seed = 1};
    const char *dir = "mcvar-out";
    static const char *const flags[] = {"--reference", NULL};
    const char *values[1] = {NULL};
    int rc = mc_render_parse_common("render", argc, argv, &opt, &dir, flags, values);
    if (rc) {
        fprintf(stderr, "%s\n", render_usage);
        return rc;
    }
    opt.reference_exr = values[0];
    mc_error err;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_get(opt.scene, &ps, &err)) {
        fprintf(stderr, "mcvar render: %s\n", err.msg);
        return MC_EUSAGE;
    }
    if (!opt.spp)
        opt.spp = (uint64_t)ps->scene.pixel_samples;
    mc_estimator *check_est; /* a bad -e is found before the folder is made */
    if (mc_estimator_create(opt.estimator, &check_est, &err)) {
        fprintf(stderr, "mcvar render: %s\n", err.msg);
        return MC_EUSAGE;
    }
    mc_estimator_free(check_est);
    if (mc_cli_ensure_dir(dir, &err)) {
        fprintf(stderr, "mcvar render: %s\n", err.msg);
        return MC_EIO;
    }
    mc_render_result r;
    mc_status s = mc_render_image(&opt, &r, &err);
    if (s) {
        fprintf(stderr, "mcvar render: %s\n", err.msg);
        return s;
    }
    char *name = mc_pixel_scene_short_name(opt.scene);
    size_t len = strlen(dir) + strlen(name) + 16;
    char *exr = malloc(len), *png = malloc(len), *csv = malloc(len);
    snprintf(exr, len, "%s/%s.exr", dir, name);
    snprintf(png, len, "%s/%s.png", dir, name);
    snprintf(csv, len, "%s/render.csv", dir);
    mc_row row;
    mc_render_extra extra;
    mc_render_summary(&opt, &r, &row, &extra);
    s = write_exr(exr, &r, &err);
    if (!s)
        s = write_png(png, &r, &err);
    if (!s)
        s = write_csv(csv, &row, &extra, &r, &err);
    if (s)
        fprintf(stderr, "mcvar render: %s\n", err.msg);
    else
        printf("%s: %d x %d, %s, %llu spp x %llu replicates: mse %.6g, rel_mse %.6g, "
               "%.3g rays/s, %.2f s\nwrote %s, %s, %s\n",
               opt.scene, r.width, r.height, row.estimator, (unsigned long long)opt.spp,
               (unsigned long long)opt.replicates, extra.mse, extra.rel_mse,
               extra.rays_per_second, r.wall_seconds, exr, png, csv);
    mc_row_free(&row);
    mc_render_result_free(&r);
    free(exr);
    free(png);
    free(csv);
    free(name);
    return s;
}
