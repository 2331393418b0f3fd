/* image.c: the image loop shared by `mcvar render`, `mcvar reference` and the
 * ray benchmarks (bench/harness/image.h).
 *
 * Each pixel and channel (R, G, B) is one cell, pixel:scene=S,x=X,y=Y,channel=C
 * with the estimator at n = spp (and ,spp=N when N decides the effect set
 * differently from the scene's Sampler pixelsamples: antialiasing only when
 * N > 1, so --spp 1 samples pixel centres, integrands/pixel/pixel.h), run for M
 * replicates by the driver (mc_run_replicates, one thread per cell; the cells
 * are spread over the threads). A replicate's seed hashes the cell's canonical
 * key, so the image is the same for any thread count. */
#include "bench/harness/image.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench/harness/driver.h"
#include "core/stats.h"
#include "integrands/pixel/pixel.h"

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
    row->pareto_k = NAN;
    row->rays_camera = r->counters.rays_camera;
    row->rays_shadow = r->counters.rays_shadow;
    row->rays_brdf = r->counters.rays_brdf;
    extra->mse = mse;
    extra->rel_mse = rel_mse;
    double rays = (double)(r->counters.rays_camera + r->counters.rays_shadow + r->counters.rays_brdf);
    extra->rays_per_second = r->cpu_seconds > 0 ? rays / r->cpu_seconds : NAN;
}
