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
 * draw the same numbers.
 *
 * Cells run in one parallel region for all of them (mc_run_cells; a lone cell
 * is a list of one): chunks of replicates are the work items, scheduled
 * dynamically in cell order, so many small cells keep both threads busy
 * without a team started and joined per cell, and a cell's reduction, tail
 * fit and row run on the thread that ended it while the others go on. */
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

void mc_run_items(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                  uint64_t n, uint64_t cell_hash, const uint64_t *items, size_t n_items,
                  uint64_t first, uint64_t count, mc_run *run, double *values)
{
    bool aux = est->type->uses_aux_stream;
    if (est->type->estimate_replicates && !aux &&
        est->type->estimate_replicates(plan, ig, (size_t)n, run, cell_hash, items, n_items, first,
                                       count, values))
        return;
    for (size_t p = 0; p < n_items; p++) {
        run->item = items[p];
        for (uint64_t j = 0; j < count; j++) {
            mc_run_seed(run, cell_hash, first + j);
            if (aux)
                mc_rng_for_cell(&run->rng_aux, cell_hash, items[p], first + j,
                                MC_STREAM_ROULETTE);
            mc_run_estimate(est, plan, ig, (size_t)n, run,
                            values + (p * count + j) * (uint64_t)ig->n_values);
        }
    }
}

/* A chunk of replicates is the unit of scheduling: enough samples that
 * taking one (a lock, a scratch and a tail keeper) costs little beside its
 * work, few enough that a cell of a few such chunks still spreads over the
 * threads. A cell of fewer samples is one chunk, run on one thread beside
 * other cells. */
enum { CHUNK_SAMPLES = 16384 };

static uint64_t chunk_replicates(const mc_cell_options *opt)
{
    uint64_t threads = (uint64_t)opt->threads;
    uint64_t m = opt->replicates;
    if ((double)opt->n * (double)m < (double)CHUNK_SAMPLES)
        return m;
    uint64_t per = (CHUNK_SAMPLES + opt->n - 1) / opt->n;
    uint64_t spread = (m + threads - 1) / threads;
    return per < spread ? per : spread;
}

static uint64_t chunks_of(const mc_cell_options *opt)
{
    uint64_t per = chunk_replicates(opt);
    return (opt->replicates + per - 1) / per;
}

int mc_cell_threads(const mc_cell_options *opt)
{
    uint64_t chunks = chunks_of(opt);
    return chunks < (uint64_t)opt->threads ? (int)chunks : opt->threads;
}

/* What a finished cell hands on: its replicate estimates y[M] (the reported
 * scalar of each, in replicate order), its counters and CPU seconds, and its
 * tail keeper (NULL when none was kept). */
typedef void (*cell_finish)(void *ctx, size_t cell, const double *y, const mc_counters *counters,
                            double cpu, mc_tail *tail);

/* A cell under way: allocated when its first chunk starts, freed when its last
 * one ends. */
typedef struct cell_state {
    double *values; /* M * n_values */
    mc_tail tail;
    /* No value at or below it can be among the cell's largest: the highest
     * floor of the keepers merged so far (each held capacity values above its
     * own), where the cell's keeper may not have raised its own yet. */
    double floor;
    mc_counters counters;
    double cpu;
    uint64_t hash, chunks, chunks_done;
} cell_state;

typedef struct work_item {
    size_t cell;
    uint64_t first, count; /* replicates first .. first + count - 1 */
} work_item;

/* A thread's scratch, kept from one chunk to the next while the integrand
 * and plan stay. */
typedef struct thread_scratch {
    mc_scratch *scratch;
    const mc_integrand *ig;
    const mc_plan *plan;
} thread_scratch;

static mc_scratch *scratch_for(thread_scratch *ts, const mc_integrand *ig, const mc_plan *plan)
{
    if (ts->scratch && ts->ig == ig && ts->plan == plan)
        return ts->scratch;
    mc_scratch_free(ts->scratch);
    ts->scratch = mc_scratch_alloc(ig);
    ts->ig = ig;
    ts->plan = plan;
    return ts->scratch;
}

/* The replicates of one chunk into its cell; the thread that ends the cell's
 * last chunk reduces it (finish). false when out of memory. */
static bool run_chunk(const mc_cell_job *jobs, const work_item *w, cell_state *states,
                      bool keep_tail, thread_scratch *ts, cell_finish finish, void *ctx)
{
    const mc_cell_job *job = &jobs[w->cell];
    const mc_integrand *ig = job->ig;
    cell_state *st = &states[w->cell];
    size_t k = (size_t)ig->n_values;
    size_t capacity = mc_pareto_tail_length(job->opt.n * job->opt.replicates) + 1;
    bool ok = true;
    double floor = -INFINITY;
#pragma omp critical(mc_cell_state)
    {
        if (!st->values) {
            st->values = malloc((size_t)job->opt.replicates * k * sizeof *st->values);
            if (!st->values || (keep_tail && !mc_tail_init(&st->tail, capacity))) {
                free(st->values);
                st->values = NULL;
                ok = false;
            }
        }
        if (ok && keep_tail)
            floor = st->floor;
    }
    mc_run run = {0};
    mc_tail mine = {0};
    run.scratch = ok ? scratch_for(ts, ig, job->plan) : NULL;
    if (run.scratch && keep_tail && mc_tail_init(&mine, capacity)) {
        /* Nothing at or below the cell's floor can be among its largest: the
         * chunk's keeper starts there and rejects those with one comparison. */
        mine.floor = floor;
        run.tail = &mine;
    }
    if (!run.scratch || (keep_tail && !run.tail)) {
        mc_tail_free(&mine);
        return false;
    }
    /* CPU time is read once per chunk, around its replicates. */
    double t0 = mc_thread_cpu_seconds();
    mc_run_items(ig, job->est, job->plan, job->opt.n, st->hash, &ig->item, 1, w->first, w->count,
                 &run, st->values + (w->first - (job->opt.seed_block << 40)) * k);
    double cpu = mc_thread_cpu_seconds() - t0;
    bool last;
#pragma omp critical(mc_cell_state)
    {
        mc_counters_add(&st->counters, &run.counters);
        st->cpu += cpu;
        if (run.tail) {
            mc_tail_merge(&st->tail, run.tail);
            st->floor = fmax(st->floor, fmax(st->tail.floor, run.tail->floor));
        }
        last = ++st->chunks_done == st->chunks;
    }
    mc_tail_free(&mine);
    if (last) {
        /* The estimates reduced in place, in replicate order. */
        double *y = st->values;
        for (uint64_t j = 0; j < job->opt.replicates; j++)
            y[j] = mc_integrand_report(ig, st->values + j * k);
        finish(ctx, w->cell, y, &st->counters, st->cpu, keep_tail ? &st->tail : NULL);
        mc_tail_free(&st->tail);
        free(st->values);
        st->values = NULL;
    }
    return true;
}

/* The cells jobs[0..count) in one parallel region of `threads` threads, their
 * chunks taken in cell order as threads come free; finish runs on the thread
 * that ends a cell, outside any lock. Every replicate is seeded by its cell and
 * index and lands in its slot, so the cells' numbers do not depend on the
 * threads or the schedule. */
static mc_status run_jobs(const mc_cell_job *jobs, size_t count, int threads, bool keep_tail,
                          cell_finish finish, void *ctx, mc_error *err)
{
    cell_state *states = calloc(count ? count : 1, sizeof *states);
    size_t n_items = 0;
    for (size_t c = 0; c < count; c++)
        n_items += (size_t)chunks_of(&jobs[c].opt);
    work_item *items = malloc((n_items ? n_items : 1) * sizeof *items);
    if (!states || !items) {
        free(states);
        free(items);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    size_t i = 0;
    for (size_t c = 0; c < count; c++) {
        const mc_cell_options *opt = &jobs[c].opt;
        uint64_t per = chunk_replicates(opt);
        /* A fresh block k > 0 shifts the replicate index by k * 2^40. */
        uint64_t base = opt->seed_block << 40;
        states[c].hash = mc_cell_seed_hash(jobs[c].ig, jobs[c].plan, opt->n, opt->seed);
        states[c].chunks = chunks_of(opt);
        states[c].floor = -INFINITY;
        for (uint64_t first = 0; first < opt->replicates; first += per)
            items[i++] = (work_item){c, base + first,
                                     opt->replicates - first < per ? opt->replicates - first : per};
    }
    bool out_of_memory = false;
    int team = n_items < (size_t)threads ? (int)n_items : threads;
    long long total = (long long)n_items;
#pragma omp parallel num_threads(team > 0 ? team : 1)
    {
        thread_scratch ts = {0};
#pragma omp for schedule(dynamic, 1) nowait
        for (long long w = 0; w < total; w++) {
            bool stop;
#pragma omp atomic read
            stop = out_of_memory;
            if (!stop && !run_chunk(jobs, &items[w], states, keep_tail, &ts, finish, ctx)) {
#pragma omp atomic write
                out_of_memory = true;
            }
        }
        mc_scratch_free(ts.scratch);
    }
    for (size_t c = 0; c < count; c++) {
        mc_tail_free(&states[c].tail);
        free(states[c].values);
    }
    free(states);
    free(items);
    return out_of_memory ? mc_error_set(err, MC_EIO, "out of memory") : MC_OK;
}

/* mc_run_replicates' finish: the estimates, counters and time copied out. */
typedef struct replicates_out {
    double *out;
    size_t m;
    mc_counters *counters;
    double *cpu_seconds;
} replicates_out;

static void copy_replicates(void *ctx, size_t cell, const double *y, const mc_counters *counters,
                            double cpu, mc_tail *tail)
{
    (void)cell;
    (void)tail;
    replicates_out *r = ctx;
    memcpy(r->out, y, r->m * sizeof *y);
    if (r->counters)
        *r->counters = *counters;
    if (r->cpu_seconds)
        *r->cpu_seconds = cpu;
}

mc_status mc_run_replicates(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                            const mc_cell_options *opt, double *out, mc_counters *counters,
                            double *cpu_seconds, mc_error *err)
{
    mc_cell_job job = {ig, est, plan, *opt};
    replicates_out r = {out, (size_t)opt->replicates, counters, cpu_seconds};
    return run_jobs(&job, 1, opt->threads, false, copy_replicates, &r, err);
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

/* The row of a finished cell from its replicate estimates y[M]. */
static void fill_row(const mc_cell_job *job, const double *y, const mc_counters *counters,
                     double cpu, mc_tail *tail, mc_row *row)
{
    const mc_integrand *ig = job->ig;
    const mc_plan *plan = job->plan;
    const mc_cell_options *opt = &job->opt;
    memset(row, 0, sizeof *row);
    size_t m = (size_t)opt->replicates;
    double pareto_k = mc_tail_pareto_k(tail);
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
    row->nonfinite = counters->nonfinite;
    row->threads = mc_cell_threads(opt);
    shape_diagnostics(y, m, acc.mean, &row->kurtosis, &row->max_weight);
    row->pareto_k = pareto_k;
    row->variance_unreliable =
        variance_unreliable(m, row->kurtosis, pareto_k, opt->n * opt->replicates);
    uint64_t cell = mc_hash_string(ig->canonical, opt->seed ^ (opt->seed_block << 40));
    apply_tail_class(row, y, m, mc_hash_string(plan->canonical, cell + opt->n));
    row->rays_camera = counters->rays_camera;
    row->rays_shadow = counters->rays_shadow;
    row->rays_brdf = counters->rays_brdf;
    row->theory_slope = mc_estimator_variance_order(job->est, plan, ig, (size_t)opt->n);
}

/* mc_run_cells' finish: the row, handed to the caller one at a time. */
typedef struct cells_out {
    const mc_cell_job *jobs;
    mc_cell_done done;
    void *ctx;
} cells_out;

static void file_row(void *ctx, size_t cell, const double *y, const mc_counters *counters,
                     double cpu, mc_tail *tail)
{
    cells_out *c = ctx;
    mc_row row;
    fill_row(&c->jobs[cell], y, counters, cpu, tail, &row);
#pragma omp critical(mc_cell_done)
    c->done(c->ctx, cell, &row);
}

mc_status mc_run_cells(const mc_cell_job *jobs, size_t count, int threads, mc_cell_done done,
                       void *ctx, mc_error *err)
{
    cells_out c = {jobs, done, ctx};
    return run_jobs(jobs, count, threads, true, file_row, &c, err);
}

/* mc_run_cell's mc_cell_done: the one row kept. */
static void keep_row(void *ctx, size_t cell, mc_row *row)
{
    (void)cell;
    *(mc_row *)ctx = *row;
}

mc_status mc_run_cell(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                      const mc_cell_options *opt, mc_row *row, mc_error *err)
{
    memset(row, 0, sizeof *row);
    mc_cell_job job = {ig, est, plan, *opt};
    return mc_run_cells(&job, 1, opt->threads, keep_row, row, err);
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
