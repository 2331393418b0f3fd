/* image.c: the image loop shared by `mcvar render`, `mcvar reference` and the
 * ray benchmarks (bench/harness/image.h).
 *
 * One integrand serves the whole image: the pixel integrand, whose items are
 * the pixels and whose values are R, G and B, bound once to the estimator.
 * Pixel (x, y) is item y * width + x, run for M replicates by the driver's
 * mc_run_items with the cell's seed hash, so that its mean and variance in
 * channel C are bit for bit those of the cell
 * pixel:scene=S,x=X,y=Y,channel=C (with ,spp=N when N decides the effect set
 * differently from the scene's Sampler pixelsamples: antialiasing only when
 * N > 1, so --spp 1 samples pixel centres, and with ,light-sampler=L when
 * one is named) at n = spp, M and the seed: one
 * set of samples gives all three channels. Tiles of 16 x 16 pixels are spread
 * over the threads dynamically; every pixel's numbers depend on its item
 * alone, so the image is the same for any thread count.
 *
 * A tile's pixels run together (mc_run_items, a span of them a call), so a
 * pixel of few rows shares its blocks of camera rays with the next ones
 * (mc_run_replicate_groups), where its cell's blocks hold its rows alone.
 * Each replicate is still seeded, drawn, summed and estimated as alone; that
 * its rays' hits are the cell's relies on Embree giving a ray the same hit
 * whatever else is in its rtcIntersect1M call (tests/test_pixel_effects.c;
 * docs/DESIGN.md, "Randomness and determinism"). */
#include "bench/harness/image.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench/harness/driver.h"
#include "bench/harness/mpi.h"
#include "core/stats.h"
#include "integrands/pixel/pixel.h"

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

enum { TILE = 16 };

/* A plane of n doubles, on transparent huge pages where it spans one or more
 * (2 MiB, Linux's madvise mode): the render's planes are first written inside
 * the timed loop, and a 700 x 700 image's twelve planes (47 MB) took about
 * 11,500 page faults there, 6% of killeroo-simple's render CPU at spp 4 -m 2
 * (1.04 s against 0.98 s). madvise is advice: where huge pages are off, the
 * plane is ordinary memory. Freed with free. */
static double *image_plane(size_t n)
{
    size_t huge = (size_t)2 << 20, bytes = n * sizeof(double);
    if (bytes < huge)
        return malloc(bytes);
    bytes = (bytes + huge - 1) / huge * huge;
    double *p = aligned_alloc(huge, bytes);
    if (p)
        madvise(p, bytes, MADV_HUGEPAGE);
    return p;
}

/* A tile's pixels are run in spans of SPAN_JOBS / M pixels (one at least),
 * in the tile's order: one mc_run_items call a span, so that a pixel of few
 * rows shares its blocks of camera rays with the next pixels
 * (mc_run_replicate_groups). The spans, and so the blocks, depend on the tile
 * and M alone, never on the threads. At killeroo-simple's spp 4 -m 2 under
 * mis a pixel's 8 rows made calls of 8 camera rays (42 ns a ray in Embree
 * against 25 in calls of 32 or more), and blocks of 8 shadow rays: render
 * CPU at -t 1, medians of 7 alternating runs, 1.01 s to 0.76 s under mis and
 * 0.93 s to 0.72 s under importance:technique=light. */
enum { SPAN_JOBS = TILE * TILE };

/* Per-thread state of the image loop, allocated once per thread. */
typedef struct image_worker {
    mc_run run;
    size_t span, pending; /* pixels a span holds, and those of this one so far */
    uint64_t *items;      /* the span's pixels */
    double *values;       /* their M * 3 replicate estimates each */
} image_worker;

/* The reference of pixel `item` into r; true when it is analytic and exact
 * (opt->analytic), then also its mean and variance 0, without samples. */
static bool analytic_pixel(const mc_render_options *opt, const mc_integrand *ig, uint64_t item,
                           mc_render_result *r)
{
    double ref[3], se[3];
    bool has_ref = ig->reference_of && ig->reference_of(ig, item, ref, se);
    for (int c = 0; c < 3; c++) {
        r->reference[c][item] = has_ref ? ref[c] : NAN;
        r->reference_stderr[c][item] = has_ref ? se[c] : NAN;
    }
    if (!(opt->analytic && has_ref && se[0] == 0.0 && se[1] == 0.0 && se[2] == 0.0))
        return false;
    for (int c = 0; c < 3; c++) {
        r->mean[c][item] = ref[c];
        r->variance[c][item] = 0.0;
    }
    return true;
}

/* The M replicates of each pending pixel (one mc_run_items call) and each
 * pixel's per-channel mean and variance, reduced in replicate order as the
 * driver reduces a cell (mc_run_cell). */
static void render_span(const mc_render_options *opt, const mc_integrand *ig,
                        const mc_estimator *est, const mc_plan *plan, uint64_t hash,
                        mc_render_result *r, image_worker *w)
{
    uint64_t m = opt->replicates;
    mc_run_items(ig, est, plan, opt->spp, hash, w->items, w->pending, 0, m, &w->run, w->values);
    for (size_t p = 0; p < w->pending; p++)
        for (int c = 0; c < 3; c++) {
            mc_accum acc = {0};
            for (uint64_t j = 0; j < m; j++)
                mc_accum_add(&acc, w->values[(p * m + j) * 3 + (uint64_t)c]);
            r->mean[c][w->items[p]] = acc.mean;
            r->variance[c][w->items[p]] = mc_accum_variance(&acc);
        }
    w->pending = 0;
}

/* The integrand of the whole image: the pixel integrand of pixel (0, 0) in
 * luminance, whose items are the pixels; the estimator bound to it. */
static mc_status image_integrand(const mc_render_options *opt, const mc_pixel_scene *ps,
                                 const mc_estimator *est, mc_integrand **ig, mc_plan **plan,
                                 mc_error *err)
{
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "pixel:scene=%s,x=0,y=0", opt->scene);
    /* The spp that decides antialiasing, when it is not the scene's own. */
    if ((opt->spp > 1) != (ps->scene.pixel_samples > 1))
        mc_strbuf_printf(&sb, ",spp=%llu", (unsigned long long)opt->spp);
    if (opt->light_sampler)
        mc_strbuf_printf(&sb, ",light-sampler=%s", opt->light_sampler);
    mc_status s = mc_integrand_create(sb.data, ig, err);
    mc_strbuf_free(&sb);
    if (s)
        return s;
    s = mc_bind_or_explain(est, *ig, opt->scene, plan, err);
    if (!s && (*plan)->sampler && opt->spp > MC_SAMPLER_MAX_N) {
        s = mc_error_set(err, MC_EUSAGE, "estimator '%s': a sampler takes at most 2^32 samples",
                         est->canonical);
        mc_estimator_free_plan(*plan);
        *plan = NULL;
    }
    if (s) {
        mc_integrand_free(*ig);
        *ig = NULL;
    }
    return s;
}

static void print_progress(size_t done, size_t tiles, double t0, const mc_counters *counters,
                           double cpu)
{
    double elapsed = wall_seconds() - t0;
    double eta = done ? elapsed * (double)(tiles - done) / (double)done : NAN;
    double rays = (double)(counters->rays_camera + counters->rays_shadow + counters->rays_brdf);
    fprintf(stderr, "\rmcvar render: %zu/%zu tiles, %.3g rays/s, ETA %.0f s   ", done, tiles,
            cpu > 0 ? rays / cpu : 0.0, eta);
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
    mc_integrand *ig = NULL;
    mc_plan *plan = NULL;
    if ((s = image_integrand(opt, ps, est, &ig, &plan, err))) {
        mc_estimator_free(est);
        return s;
    }
    mc_mpi_render_begin(opt);
    r->width = ps->scene.xres;
    r->height = ps->scene.yres;
    r->dim = mc_integrand_dim(ig);
    r->estimator = strdup(plan->canonical);
    size_t n = (size_t)r->width * (size_t)r->height;
    bool ok = r->estimator != NULL;
    for (int c = 0; c < 3; c++) {
        r->mean[c] = image_plane(n);
        r->variance[c] = image_plane(n);
        r->reference[c] = image_plane(n);
        r->reference_stderr[c] = image_plane(n);
        ok = ok && r->mean[c] && r->variance[c] && r->reference[c] && r->reference_stderr[c];
    }
    uint64_t hash = mc_cell_seed_hash(ig, plan, opt->spp, opt->seed);
    int tiles_x = (r->width + TILE - 1) / TILE, tiles_y = (r->height + TILE - 1) / TILE;
    long long tiles = (long long)tiles_x * tiles_y;
    bool out_of_memory = !ok;
    size_t done = 0;
    double cpu = 0.0, t0 = wall_seconds();
    mc_counters total = {0};
    if (ok) {
#pragma omp parallel num_threads(opt->threads)
        {
            image_worker w = {0};
            w.run.scratch = mc_scratch_alloc(ig);
            w.span = opt->replicates < SPAN_JOBS ? SPAN_JOBS / opt->replicates : 1;
            w.items = malloc(w.span * sizeof *w.items);
            w.values = malloc(w.span * opt->replicates * 3 * sizeof *w.values);
            bool mine_ok = w.run.scratch && w.items && w.values;
            if (!mine_ok) {
#pragma omp atomic write
                out_of_memory = true;
            }
            /* CPU time is read once per thread, around the tiles it renders. */
            double c0 = mc_thread_cpu_seconds();
#pragma omp for schedule(dynamic, 1) nowait
            for (long long t = 0; t < tiles; t++) {
                if (!mine_ok || mc_mpi_tile_owner(t) != mc_mpi_rank())
                    continue;
                int x0 = (int)(t % tiles_x) * TILE, y0 = (int)(t / tiles_x) * TILE;
                for (int y = y0; y < y0 + TILE && y < r->height; y++)
                    for (int x = x0; x < x0 + TILE && x < r->width; x++) {
                        uint64_t item = (uint64_t)y * (uint64_t)r->width + (uint64_t)x;
                        if (analytic_pixel(opt, ig, item, r))
                            continue;
                        w.items[w.pending++] = item;
                        if (w.pending == w.span)
                            render_span(opt, ig, est, plan, hash, r, &w);
                    }
                if (w.pending)
                    render_span(opt, ig, est, plan, hash, r, &w);
                size_t now;
#pragma omp atomic capture
                now = ++done;
#ifdef _OPENMP
                if (opt->progress && omp_get_thread_num() == 0)
#else
                if (opt->progress)
#endif
                    print_progress(now, (size_t)tiles, t0, &w.run.counters,
                                   mc_thread_cpu_seconds() - c0);
            }
            double mine = mc_thread_cpu_seconds() - c0;
#pragma omp critical(mc_render_reduce)
            {
                mc_counters_add(&total, &w.run.counters);
                cpu += mine;
            }
            mc_scratch_free(w.run.scratch);
            free(w.items);
            free(w.values);
        }
        if (opt->progress)
            fputs("\r\033[K", stderr);
    }
    mc_estimator_free_plan(plan);
    mc_integrand_free(ig);
    mc_estimator_free(est);
    if (out_of_memory) {
        mc_error_set(err, MC_EIO, "out of memory for a %d x %d image", r->width, r->height);
        mc_render_result_free(r);
        return MC_EIO;
    }
    if ((s = mc_mpi_gather_image(r, TILE, &total, &cpu, err))) {
        mc_render_result_free(r);
        return s;
    }
    r->counters = total;
    r->cpu_seconds = cpu;
    r->wall_seconds = wall_seconds() - t0;
    r->has_reference = true;
    for (size_t i = 0; i < n && r->has_reference; i++)
        r->has_reference = !isnan(r->reference[0][i]);
    return MC_OK;
}

/* mc_render_extra's errors against the reference (image.h). */
static void reference_errors(const mc_render_result *r, mc_render_extra *extra)
{
    extra->mrse_pbrt = extra->relerr_median = extra->relerr_p99 = NAN;
    extra->relerr_nonfinite = 0;
    size_t n = (size_t)r->width * (size_t)r->height;
    double *rel = r->has_reference ? malloc(3 * n * sizeof *rel) : NULL;
    if (!rel)
        return;
    size_t finite = 0;
    double sum_rse = 0.0;
    for (int c = 0; c < 3; c++)
        for (size_t i = 0; i < n; i++) {
            double b = r->mean[c][i] - r->reference[c][i];
            double rse = b * b / ((r->reference[c][i] + 0.01) * (r->reference[c][i] + 0.01));
            if (isfinite(rse))
                sum_rse += rse;
            double e = b == 0 ? 0.0 : fabs(b) / fabs(r->reference[c][i]);
            if (isfinite(e))
                rel[finite++] = e;
            else
                extra->relerr_nonfinite++;
        }
    extra->mrse_pbrt = sum_rse / (3.0 * (double)n);
    extra->relerr_median = mc_select_quantile(rel, finite, 0.5);
    extra->relerr_p99 = mc_select_quantile(rel, finite, 0.99);
    free(rel);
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
    if (opt->light_sampler)
        mc_strbuf_printf(&sb, ",light-sampler=%s", opt->light_sampler);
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
    /* One estimate gives all three channels of a pixel. */
    double estimates = m * (double)n;
    row->ns_per_sample = 1e9 * r->cpu_seconds / (estimates * (double)opt->spp);
    double seconds_per_estimate = r->cpu_seconds / estimates;
    row->efficiency = 1.0 / (row->variance * seconds_per_estimate);
    double scale = r->has_reference ? row->reference : row->mean;
    row->time_to_1pct_s = seconds_per_estimate * row->variance / (1e-4 * scale * scale);
    row->nonfinite = r->counters.nonfinite;
    row->threads = opt->threads;
    row->kurtosis = NAN;
    row->max_weight = NAN;
    row->theory_slope = NAN; /* an image's row is no point of a convergence series */
    row->pareto_k = NAN;
    row->rays_camera = r->counters.rays_camera;
    row->rays_shadow = r->counters.rays_shadow;
    row->rays_brdf = r->counters.rays_brdf;
    extra->mse = mse;
    extra->rel_mse = rel_mse;
    double rays = (double)(r->counters.rays_camera + r->counters.rays_shadow + r->counters.rays_brdf);
    extra->rays_per_second = r->cpu_seconds > 0 ? rays / r->cpu_seconds : NAN;
    reference_errors(r, extra);
}
