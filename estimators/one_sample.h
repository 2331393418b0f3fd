/* one_sample.h: the one-sample estimator term + f(x)/p(x), in batches; the
 * building block that uniform, importance, stratified and splitting share. */
#ifndef MC_ONE_SAMPLE_H
#define MC_ONE_SAMPLE_H

#include "estimators/estimator.h"

/* Values term + f/p of count one-sample estimates with technique t at the
 * primary points u: rows of (d_outer + dim_u) numbers, outer numbers first. A
 * sample whose pdf is 0 contributes term alone (the technique could not make
 * it). Returns run->scratch->f, which holds the count * n_values values,
 * sample i's components at i * n_values. */
const double *mc_one_sample_batch(const mc_integrand *ig, int t, const double *u, size_t count,
                                  mc_run *run);

/* The inner samples of the m rows of a block whose outer stages have run,
 * results[m] (row j in context mc_run_ctx(run, j), or with an outer stage
 * that takes no numbers, m = 1, in run->scratch->ctx): row j's sample of
 * technique technique[j] at its inner numbers u[j], each run of consecutive
 * rows of one technique in one sample_rows call when it has one (a pixel's
 * BRDF directions, then their rays), else row by row, then f of all
 * of them in one eval_rows call when the integrand has one (a pixel's shadow
 * rays together), else row by row; rows whose inner_zero is set are left
 * out. The rows made, in row order, are rows->count; the n-th has its point
 * at run->scratch->x + n * dim_x, its context, density and values in
 * rows->ctx[n], rows->pdf[n] and rows->f + n * n_values. Each row's numbers
 * and counts are those of its sample and eval alone. */
typedef struct mc_inner_rows {
    size_t count;
    const void *ctx[MC_MAX_OUTER_BATCH];
    double pdf[MC_MAX_OUTER_BATCH];
    double f[MC_MAX_OUTER_BATCH * MC_MAX_VALUES];
} mc_inner_rows;
void mc_run_inner_rows(const mc_integrand *ig, mc_run *run, const mc_outer_result *results,
                       size_t m, const int *technique, const double *const *u,
                       mc_inner_rows *rows);

/* Add the sums of count samples' values (n_values components each,
 * interleaved) to sums[n_values]; samples with a NaN/Inf component are
 * counted in run->counters.nonfinite and kept in the sum, so that they show in
 * the estimate instead of vanishing. Each sample's reported scalar is offered
 * to run->tail. */
void mc_sum_values(const mc_integrand *ig, const double *values, size_t count, double *sums,
                   mc_run *run);

/* Primary numbers one sample of technique t consumes: d_outer + dim_u. */
static inline int mc_one_sample_dims(const mc_integrand *ig, int t)
{
    return ig->d_outer + ig->techniques[t].dim_u;
}

/* Resolve the `technique` key of an estimator: name NULL means the integrand's
 * preferred technique. Returns the index, or -1 with a message in why. */
int mc_resolve_technique(const mc_integrand *ig, const char *name, char *why, size_t why_size);

/* Whether the techniques t[count] together sample all of f's support: no
 * part (mc_technique.misses) is missed by every one of them whose fraction
 * is positive (fraction NULL: all are used). If not, false and why says
 * which part goes unsampled: the pair does not apply, since its estimate
 * would be biased there. */
bool mc_techniques_cover(const mc_integrand *ig, const int *t, const double *fraction, int count,
                         char *why, size_t why_size);

/* For the estimators that warp the primary numbers themselves (vegas, miser):
 * true when ig is a scalar f on the unit cube with no outer stage and
 * technique 0 the identity, so that a point of the cube is a point x;
 * otherwise false and the reason in why. */
bool mc_unit_cube_only(const mc_integrand *ig, char *why, size_t why_size);

/* out[k] = (1/n) sum of n one-sample estimates with technique t, their
 * primary numbers the n points of plan's sampler (one point a row, outer
 * numbers first: mc_plan_layout), or independent ones from run->rng. */
void mc_estimate_mean(const mc_plan *plan, const mc_integrand *ig, int t, size_t n, mc_run *run,
                      double *out);
/* The estimate_replicates of mc_estimate_mean: replicates in groups whose
 * rows' outer stages go in one block (mc_run_replicate_groups), each
 * replicate's estimate the one mc_estimate_mean gives it alone. */
bool mc_estimate_mean_replicates(const mc_plan *plan, const mc_integrand *ig, int t, size_t n,
                                 mc_run *run, uint64_t cell_hash, const uint64_t *items,
                                 size_t n_items, uint64_t first, uint64_t count, double *out);
/* The layout of technique t's rows (outer numbers, then the technique's). */
static inline void mc_one_sample_layout(const mc_integrand *ig, int t, mc_sampler_layout *layout)
{
    mc_plan_layout(ig, ig->d_outer, ig->techniques[t].dim_u, layout);
}
/* The sampler of technique t's n rows in slot `slot` (mc_run_sampler: freshly
 * randomized from run->rng); NULL under independent. */
static inline mc_sampler *mc_one_sample_sampler(const mc_plan *plan, const mc_integrand *ig, int t,
                                                int slot, size_t n, mc_run *run)
{
    if (!plan->sampler)
        return NULL;
    mc_sampler_layout layout;
    mc_one_sample_layout(ig, t, &layout);
    return mc_run_sampler(run, plan, slot, &layout, n);
}

/* For the estimators that take a sampler: MC_OK when plan's sampler fits
 * technique t's rows, else MC_EUSAGE and the reason in why. */
mc_status mc_one_sample_check(const mc_plan *plan, const mc_integrand *ig, int t, char *why,
                              size_t why_size);

/* For estimators whose one key is `technique`: est->params becomes the name
 * (a string, or NULL when absent) and est->canonical `name[:technique=T]`. */
mc_status mc_technique_key_create(const mc_spec *spec, mc_estimator *est, const char *name,
                                  mc_error *err);
#endif
