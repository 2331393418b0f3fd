/* driver.c: running the M replicates of a cell and reducing them to a row
 * (docs/DESIGN.md, "Statistics of a cell").
 *
 * Replicate j of a cell draws from generators seeded by (base seed, the cell's
 * key, its item, j), never by thread, and its estimate lands in slot j; the
 * slots are reduced in index order. So every column but the timing ones is the
 * same for any thread count and any schedule. The key is the integrand's seed
 * key (its canonical spec, less the item and the reported component), the
 * estimator's canonical spec and n, hashed once per cell: the pixel (x, y) of
 * an image (bench/harness/image.c) and the cell pixel:...,x=X,y=Y,channel=C
 * draw the same numbers. */
#include "bench/harness/driver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/pareto.h"
#include "core/rng.h"
#include "core/stats.h"

double mc_thread_cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

uint64_t mc_cell_seed_hash(const mc_integrand *ig, const mc_plan *plan, uint64_t n,
                           uint64_t seed)
{
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "%s|%s|%llu", ig->seed_key ? ig->seed_key : ig->canonical,
                     plan->canonical, (unsigned long long)n);
    uint64_t h = mc_rng_cell_hash(seed, sb.data);
    mc_strbuf_free(&sb);
    return h;
}

void mc_run_item(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                 uint64_t n, uint64_t cell_hash, uint64_t item, uint64_t first, uint64_t count,
                 mc_run *run, double *values)
{
    run->item = item;
    for (uint64_t j = 0; j < count; j++) {
        mc_rng_for_cell(&run->rng, cell_hash, item, first + j, MC_STREAM_SAMPLES);
        mc_rng_for_cell(&run->rng_aux, cell_hash, item, first + j, MC_STREAM_ROULETTE);
        mc_run_estimate(est, plan, ig, (size_t)n, run, values + j * (uint64_t)ig->n_values);
    }
}

int mc_cell_threads(const mc_cell_options *opt)
{
    /* Starting a team costs tens of microseconds (far more on a loaded
     * machine); a cell with less work than that runs on one thread. */
    if ((double)opt->n * (double)opt->replicates < 16384.0)
        return 1;
    return opt->threads < (int)opt->replicates ? opt->threads : (int)opt->replicates;
}

/* The replicates, and the cell's largest |contributions| into tail (NULL: none):
 * each thread keeps its own and merges it in; the merged values are the
 * largest of the cell's whatever the schedule. */
static mc_status run_replicates(const mc_integrand *ig, const mc_estimator *est,
                                const mc_plan *plan, const mc_cell_options *opt, double *out,
                                mc_counters *counters, double *cpu_seconds, mc_tail *tail,
                                mc_error *err)
{
    uint64_t hash = mc_cell_seed_hash(ig, plan, opt->n, opt->seed);
    size_t k = (size_t)ig->n_values;
    double *values = malloc(opt->replicates * k * sizeof *values);
    if (!values)
        return mc_error_set(err, MC_EIO, "out of memory");
    mc_counters total = {0};
    double cpu = 0.0;
    bool out_of_memory = false;
    long long m = (long long)opt->replicates;
    /* A fresh block k > 0 shifts the replicate index by k * 2^40. */
    uint64_t first = opt->seed_block << 40;
    int threads = mc_cell_threads(opt);
#pragma omp parallel num_threads(threads) reduction(+ : cpu)
    {
        mc_run run = {0};
        mc_tail mine = {0};
        run.scratch = mc_scratch_alloc(ig);
        if (tail && run.scratch && mc_tail_init(&mine, tail->capacity))
            run.tail = &mine;
        if (!run.scratch || (tail && !run.tail)) {
#pragma omp atomic write
            out_of_memory = true;
        }
        /* CPU time is read once per thread, around the replicates it runs
         * (the loop ends without a barrier, so no waiting is counted). */
        double t0 = mc_thread_cpu_seconds();
#pragma omp for schedule(dynamic, 1) nowait
        for (long long j = 0; j < m; j++)
            if (run.scratch && (!tail || run.tail))
                mc_run_item(ig, est, plan, opt->n, hash, ig->item, first + (uint64_t)j, 1, &run,
                            values + (size_t)j * k);
        cpu += mc_thread_cpu_seconds() - t0;
#pragma omp critical
        {
            mc_counters_add(&total, &run.counters);
            if (run.tail)
                mc_tail_merge(tail, run.tail);
        }
        mc_tail_free(&mine);
        mc_scratch_free(run.scratch);
    }
    if (!out_of_memory)
        for (long long j = 0; j < m; j++)
            out[j] = mc_integrand_report(ig, values + (size_t)j * k);
    free(values);
    if (out_of_memory)
        return mc_error_set(err, MC_EIO, "out of memory");
    if (counters)
        *counters = total;
    if (cpu_seconds)
        *cpu_seconds = cpu;
    return MC_OK;
}

mc_status mc_run_replicates(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                            const mc_cell_options *opt, double *out, mc_counters *counters,
                            double *cpu_seconds, mc_error *err)
{
    return run_replicates(ig, est, plan, opt, out, counters, cpu_seconds, NULL, err);
}

/* Shape diagnostics of the replicate estimates y[m] about their mean: the
 * excess kurtosis and the largest share of the total absolute deviation. */
static void shape_diagnostics(const double *y, size_t m, double mean, double *kurtosis,
                              double *max_weight)
{
    double m2 = 0, m4 = 0, abs_sum = 0, abs_max = 0;
    for (size_t j = 0; j < m; j++) {
        double d = y[j] - mean;
        m2 += d * d;
        m4 += d * d * d * d;
        abs_sum += fabs(d);
        abs_max = fmax(abs_max, fabs(d));
    }
    m2 /= (double)m;
    m4 /= (double)m;
    *kurtosis = m2 > 0 ? m4 / (m2 * m2) - 3.0 : NAN;
    *max_weight = abs_sum > 0 ? abs_max / abs_sum : 0.0;
}

/* The variance is flagged unreliable when either of two things says that the
 * chi-square interval, which assumes roughly normal replicates, is not to be
 * trusted:
 *
 * - the tail of the cell's sample contributions: the fit cannot show a finite
 *   fourth moment, k-hat + z_0.9 se(k-hat) >= 1/4 (mc_pareto_fourth_moment_shown);
 *   this covers the heavy and infinite tail classes, where apply_tail_class
 *   also widens or removes the interval;
 * - or the variance's own relative standard error, estimated from the
 *   replicates' kurtosis as sqrt((kappa - (M-3)/(M-1)) / M) (the large-sample
 *   variance of S^2, kappa the non-excess kurtosis), exceeds 1/2.
 *
 * The tail rule sees what replicate statistics cannot: under infinite variance
 * or a proposal with lighter tails than f, the sample kurtosis of M = 64
 * replicates is itself dominated by a few of them and stays far below its
 * true (infinite) value, while the n M samples hold the tail. An outlier test
 * on the replicates (Grubbs 1969), which this rule replaces, flagged skewed
 * but light-tailed cells at large M (broad-narrow by the broad technique,
 * n = 128, on 2 of 10 seeds at M = 16384) and missed most finite-variance,
 * infinite-fourth-moment cells (inverse-power:p=0.4, 13% to 29% at M = 64). */
static bool variance_unreliable(size_t m, double excess_kurtosis, double pareto_k,
                                uint64_t samples)
{
    if (!mc_pareto_fourth_moment_shown(pareto_k, samples))
        return true;
    if (isnan(excess_kurtosis))
        return false;
    double dm = (double)m;
    double kappa = excess_kurtosis + 3.0;
    return (kappa - (dm - 3.0) / (dm - 1.0)) / dm > 0.25;
}

/* What the tail class (core/pareto.h) of the cell's contributions allows:
 * - light (k < 1/4, or no fit): a finite fourth moment, so the chi-square
 *   interval's normal theory holds for moderate n;
 * - heavy (1/4 <= k < 1/2): the variance exists but S^2 has no finite
 *   variance of its own, and its interval is widened to a 99% bootstrap one
 *   (mc_bootstrap_variance_interval) where that is wider. A nominal 95%
 *   bootstrap covered the true variance of inverse-power:p=0.4 on 60%, 74%,
 *   84% of rows at n = 64, 256, 1024 (M = 64, 400 seeds), the 99% one on 75%,
 *   86%, 92%, the chi-square interval alone on 47%, 62%, 77%: better, and
 *   still short of 95%, which is why the row is flagged;
 * - infinite (k >= 1/2): no variance, so no interval, no efficiency and no
 *   time to accuracy (all NaN).
 * Both are flagged (variance_unreliable). The bootstrap is seeded from the
 * cell (seed_key), never by thread. */
enum { BOOTSTRAP_RESAMPLES = 2000 };

static void apply_tail_class(mc_row *row, const double *y, size_t m, uint64_t seed_key)
{
    switch (mc_tail_class_of(row->pareto_k)) {
    case MC_TAIL_LIGHT:
        return;
    case MC_TAIL_HEAVY: {
        double lo, hi;
        mc_bootstrap_variance_interval(y, m, 0.01, BOOTSTRAP_RESAMPLES, seed_key, &lo, &hi);
        row->variance_lo = fmin(row->variance_lo, lo);
        row->variance_hi = fmax(row->variance_hi, hi);
        return;
    }
    case MC_TAIL_INFINITE:
        row->variance_lo = row->variance_hi = NAN;
        row->efficiency = row->time_to_1pct_s = NAN;
        return;
    }
}

mc_status mc_run_cell(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                      const mc_cell_options *opt, mc_row *row, mc_error *err)
{
    memset(row, 0, sizeof *row);
    size_t m = (size_t)opt->replicates;
    double *y = malloc(m * sizeof *y);
    if (!y)
        return mc_error_set(err, MC_EIO, "out of memory");
    mc_counters counters;
    double cpu;
    mc_tail tail;
    if (!mc_tail_init(&tail, mc_pareto_tail_length(opt->n * opt->replicates) + 1)) {
        free(y);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    mc_status s = run_replicates(ig, est, plan, opt, y, &counters, &cpu, &tail, err);
    double pareto_k = mc_tail_pareto_k(&tail);
    mc_tail_free(&tail);
    if (s) {
        free(y);
        return s;
    }
    mc_accum acc = {0};
    for (size_t j = 0; j < m; j++)
        mc_accum_add(&acc, y[j]);

    row->integrand = strdup(ig->canonical);
    row->estimator = strdup(plan->canonical);
    row->dim = mc_integrand_dim(ig);
    row->n = opt->n;
    row->replicates = opt->replicates;
    row->seed = opt->seed;
    row->reference = ig->has_reference ? ig->reference : NAN;
    row->mean = acc.mean;
    row->variance = mc_accum_variance(&acc);
    row->bias = row->mean - row->reference;
    double ref_se = ig->has_reference ? ig->reference_stderr : 0.0;
    row->bias_stderr = sqrt(row->variance / (double)m + ref_se * ref_se);
    row->bias_t = row->bias / row->bias_stderr;
    mc_variance_interval(row->variance, (double)m, 0.05, &row->variance_lo, &row->variance_hi);
    row->per_sample_variance = (double)opt->n * row->variance;
    double bias2 = ig->has_reference ? row->bias * row->bias : 0.0;
    row->rmse = sqrt(bias2 + row->variance);
    double scale = ig->has_reference ? fabs(row->reference) : fabs(row->mean);
    row->rel_rmse = row->rmse / scale;
    double samples = (double)opt->n * (double)m;
    row->ns_per_sample = 1e9 * cpu / samples;
    double seconds_per_estimate = cpu / (double)m;
    row->efficiency = 1.0 / (row->variance * seconds_per_estimate);
    /* At this cell's efficiency, a relative RMSE of r costs 1 / (eff (r I)^2). */
    row->time_to_1pct_s = 1.0 / (row->efficiency * (0.01 * scale) * (0.01 * scale));
    row->nonfinite = counters.nonfinite;
    row->threads = mc_cell_threads(opt);
    shape_diagnostics(y, m, acc.mean, &row->kurtosis, &row->max_weight);
    row->pareto_k = pareto_k;
    row->variance_unreliable =
        variance_unreliable(m, row->kurtosis, pareto_k, opt->n * opt->replicates);
    uint64_t cell = mc_hash_string(ig->canonical, opt->seed ^ (opt->seed_block << 40));
    apply_tail_class(row, y, m, mc_hash_string(plan->canonical, cell + opt->n));
    row->rays_camera = counters.rays_camera;
    row->rays_shadow = counters.rays_shadow;
    row->rays_brdf = counters.rays_brdf;
    row->theory_slope = mc_estimator_variance_order(est, plan, ig, (size_t)opt->n);
    free(y);
    return MC_OK;
}

mc_status mc_bind_or_explain(const mc_estimator *est, const mc_integrand *ig, const char *what,
                             mc_plan **plan, mc_error *err)
{
    char why[512] = "";
    mc_status s = mc_estimator_bind(est, ig, plan, why, sizeof why);
    if (s)
        return mc_error_set(err, s, "%s", why);
    if (!*plan)
        return mc_error_set(err, MC_EUSAGE, "estimator '%s' does not apply to '%s': %s",
                            est->canonical, what, why);
    return MC_OK;
}

mc_status mc_run_cell_specs(const char *integrand_spec, const char *estimator_spec,
                            const mc_cell_options *opt, mc_row *row, mc_error *err)
{
    mc_integrand *ig = NULL;
    mc_estimator *est = NULL;
    mc_plan *plan = NULL;
    mc_status s = mc_integrand_create(integrand_spec, &ig, err);
    if (!s)
        s = mc_estimator_create(estimator_spec, &est, err);
    if (!s)
        s = mc_bind_or_explain(est, ig, ig->canonical, &plan, err);
    if (!s)
        s = mc_run_cell(ig, est, plan, opt, row, err);
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
    return s;
}
