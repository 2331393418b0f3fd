/* driver.h: running cells. A cell is (integrand, estimator, n) measured over M
 * replicates (docs/DESIGN.md, "Statistics of a cell"). The driver is the only place
 * that runs estimators; reports read the rows it produces. */
#ifndef MC_DRIVER_H
#define MC_DRIVER_H

#include <stdint.h>

#include "core/error.h"
#include "estimators/estimator.h"
#include "integrands/integrand.h"
#include "reports/row.h"

typedef struct mc_cell_options {
    uint64_t n;           /* inner evaluations per estimate */
    uint64_t replicates;  /* M >= 2 */
    uint64_t seed;        /* base seed */
    uint64_t seed_block;  /* 0 normally; k > 0 draws the k-th fresh block of seeds
                             (mcvar check's re-run) without changing the canonical key */
    int threads;          /* >= 1 */
} mc_cell_options;

/* The threads a cell runs on: opt->threads, but never more than its chunks of
 * replicates (one for a cell of fewer than 16384 samples, which runs on one
 * thread beside other cells). */
int mc_cell_threads(const mc_cell_options *opt);

/* A cell of mc_run_cells: a bound (applicable) estimator on an integrand. */
typedef struct mc_cell_job {
    const mc_integrand *ig;
    const mc_estimator *est;
    const mc_plan *plan;
    mc_cell_options opt;
} mc_cell_job;

/* Called once per finished cell with its row (the callee owns it), one call
 * at a time, on whichever thread ended the cell, in the order cells end. */
typedef void (*mc_cell_done)(void *ctx, size_t job, mc_row *row);

/* Run jobs[0..count) in one parallel region of `threads` threads: each cell's
 * replicates are cut into chunks, taken in cell order as threads come free,
 * small cells whole on one thread beside each other, large ones spread over
 * the threads. Each row is what mc_run_cell gives for that job. On an error
 * (out of memory) the cells not yet ended are not reported. */
mc_status mc_run_cells(const mc_cell_job *jobs, size_t count, int threads, mc_cell_done done,
                       void *ctx, mc_error *err);

/* Run one cell of a bound (applicable) estimator and fill row (caller frees it
 * with mc_row_free). Every column but the timing ones (ns_per_sample,
 * efficiency, time_to_1pct_s, threads) is a function of the specs, n, M and
 * seed alone, whatever the thread count. */
mc_status mc_run_cell(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                      const mc_cell_options *opt, mc_row *row, mc_error *err);

/* Bind est to ig; a pair that does not apply is a usage error naming it as
 * `what` (the integrand's canonical spec, or the image it stands for). */
mc_status mc_bind_or_explain(const mc_estimator *est, const mc_integrand *ig, const char *what,
                             mc_plan **plan, mc_error *err);

/* The same from spec strings: builds, binds, runs and frees. A pair that does not
 * apply is a usage error whose message says why. */
mc_status mc_run_cell_specs(const char *integrand_spec, const char *estimator_spec,
                            const mc_cell_options *opt, mc_row *row, mc_error *err);

/* The seed hash of a cell: the integrand's seed key, the plan's canonical spec
 * and n, hashed with the base seed (once per cell, not per replicate). */
uint64_t mc_cell_seed_hash(const mc_integrand *ig, const mc_plan *plan, uint64_t n,
                           uint64_t seed);

/* Replicates first .. first + count - 1 of each of the n_items items items[p]
 * of a cell, in order on the calling thread: values[(p * count + j) *
 * n_values + c] for replicate first + j of items[p]. A sweep's chunk is one
 * item; an image's call the pixels of (part of) a tile, whose rows may then
 * share blocks (mc_run_replicate_groups), every estimate the same as alone.
 * run->scratch is allocated for ig; run->counters accumulate. */
void mc_run_items(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                  uint64_t n, uint64_t cell_hash, const uint64_t *items, size_t n_items,
                  uint64_t first, uint64_t count, mc_run *run, double *values);

/* CPU seconds of the calling thread. */
double mc_thread_cpu_seconds(void);

/* The replicate estimates themselves (for tests and F-tests): out[M], the
 * reported scalar of each, in replicate order; counters summed over
 * replicates. */
mc_status mc_run_replicates(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan,
                            const mc_cell_options *opt, double *out, mc_counters *counters,
                            double *cpu_seconds, mc_error *err);

#endif
