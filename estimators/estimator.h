/* estimator.h: the estimator table (docs/DESIGN.md, "The integrand model").
 *
 * An estimator turns n inner evaluations of an integrand into one estimate of
 * its integral. It reads only integrands/integrand.h. One file per estimator
 * defines one mc_estimator_type; registry.c lists them all.
 *
 * Lifecycle: create() reads the estimator's own spec (technique names stay words
 * until they meet an integrand); bind() resolves it against one integrand into a
 * plan, or says why it does not apply (roulette without a factorization, MIS with
 * one technique, splitting without an outer stage); estimate() runs one replicate
 * from the plan. A plan is immutable and shared by the threads. */
#ifndef MC_ESTIMATOR_H
#define MC_ESTIMATOR_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"
#include "core/pareto.h"
#include "core/rng.h"
#include "core/spec.h"
#include "estimators/samplers/sampler.h"
#include "integrands/integrand.h"

enum {
    MC_BATCH = 256,
    MC_SCRATCH_SAMPLERS = MC_MAX_TECHNIQUES, /* sampler slots of one thread */
};

/* Per-thread buffers, sized for one integrand (estimators/scratch.c). */
typedef struct mc_scratch {
    double *u;    /* MC_BATCH * MC_MAX_DIM_U */
    double *x;    /* MC_BATCH * dim_x */
    double *pdf;  /* MC_BATCH */
    double *pdf2; /* MC_BATCH */
    double *f;    /* MC_BATCH * n_values */
    void *ctx;    /* MC_MAX_OUTER_BATCH contexts of MC_MAX_CTX bytes, aligned for any
                   * type; the first is the context of mc_run_outer */
    /* The thread's sampler instances (mc_run_sampler), one per slot: made on
     * the first estimate of a cell and kept while config and layout stay.
     * They read their estimator's config: free the scratch first. */
    mc_sampler *samplers[MC_SCRATCH_SAMPLERS];
} mc_scratch;

mc_scratch *mc_scratch_alloc(const mc_integrand *ig);
void mc_scratch_free(mc_scratch *s);

/* One replicate's randomness and tallies. */
typedef struct mc_run {
    mc_rng rng;       /* the sample stream: every primary number comes from here */
    mc_rng rng_aux;   /* decisions that must not shift the sample stream (roulette); the
                       * driver seeds it only for a type with uses_aux_stream */
    mc_counters counters;
    mc_scratch *scratch;
    uint64_t item;    /* the item of the integrand this replicate estimates */
    /* With d_outer == 0 the outer stage is the same for every sample of an
     * estimate: it runs once (mc_run_outer) and its result is kept here, its
     * context in scratch->ctx. mc_run_estimate clears it. */
    bool outer_cached;
    mc_outer_result outer_result;
    mc_tail *tail;    /* the largest |sample contributions| (core/pareto.h); NULL keeps none */
} mc_run;

typedef struct mc_estimator mc_estimator;

/* A plan: the estimator's spec resolved against one integrand. Each type's plan
 * struct starts with this member, so the driver can read the canonical spec. */
typedef struct mc_plan {
    char *canonical; /* e.g. "importance:technique=cosine": every choice spelled out */
    const mc_sampler_config *sampler; /* the estimator's; NULL: independent (mc_run_rng) */
} mc_plan;

typedef struct mc_estimator_type {
    const char *name;
    const char *summary;
    const mc_param *params; /* ends with {NULL} */
    /* Read spec into est->params and write est->canonical; keys are checked. */
    mc_status (*create)(const mc_spec *spec, mc_estimator *est, mc_error *err);
    /* Resolve against ig: *plan (freed with mc_estimator_free_plan), or *plan NULL
     * and a short reason in why when the pair does not apply; MC_EUSAGE with a
     * message in why when the spec names something ig does not have. */
    mc_status (*bind)(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                      char *why, size_t why_size);
    /* One estimate from n inner evaluations (n >= 1): out[ig->n_values], every
     * component from the same samples. Called through mc_run_estimate. */
    void (*estimate)(const mc_plan *plan, const mc_integrand *ig, size_t n, mc_run *run,
                     double *out);
    /* Optional: replicates first..first+count-1 of each of the n_items items
     * items[p], each seeded as mc_run_items seeds it (mc_run_seed with its
     * item), into out[(p * count + j) * ig->n_values]: exactly the estimates
     * `estimate` gives them one by one, with their work shared (mis,
     * importance and uniform: the camera rays of several replicates, and of
     * several pixels, in one block, through mc_run_replicate_groups). False,
     * with nothing done, where there is nothing to share: mc_run_items then
     * runs them one by one. Only for a type without uses_aux_stream. */
    bool (*estimate_replicates)(const mc_plan *plan, const mc_integrand *ig, size_t n,
                                mc_run *run, uint64_t cell_hash, const uint64_t *items,
                                size_t n_items, uint64_t first, uint64_t count, double *out);
    void (*destroy)(mc_estimator *est); /* frees est->params; may be NULL */
    /* The theory of the convergence test: the order s of Var(n) ~ n^s of this
     * plan on ig around n, NaN when unknown. -1 for a mean of independent
     * samples (mc_variance_order_independent); stratified sampling reads the
     * integrand's stratified_slope. NULL: unknown. The driver writes it into
     * each row (theory_slope), which is all the reports know of it. */
    double (*variance_order)(const mc_plan *plan, const mc_integrand *ig, size_t n);
    /* Takes the `sampler` key (its params list it) and the keys of the sampler
     * it names; mc_estimator_create reads them into est->sampler and appends
     * them to the canonical spec when the sampler is not `independent`. */
    bool takes_sampler;
    /* Draws from run->rng_aux. The driver seeds that stream for each replicate
     * of such a type only, which saves every other estimate its seeding. */
    bool uses_aux_stream;
} mc_estimator_type;

struct mc_estimator {
    const mc_estimator_type *type;
    char *canonical;
    void *params;
    mc_sampler_config *sampler; /* NULL: independent, today's stream */
};

/* The `sampler` key, for the params of a type that takes it. */
#define MC_SAMPLER_PARAM                                                                       \
    {"sampler", "name", "independent",                                                         \
     "where the primary numbers come from (mcvar list samplers), its keys beside"}

extern const mc_estimator_type *const mc_estimator_types[]; /* NULL-terminated */
const mc_estimator_type *mc_estimator_type_find(const char *name);

mc_status mc_estimator_create(const char *spec_text, mc_estimator **out, mc_error *err);
void mc_estimator_free(mc_estimator *est);

/* Bind: MC_OK with *plan set when applicable; MC_OK with *plan NULL and why
 * filled when not applicable; MC_EUSAGE when the spec cannot fit ig at all. */
mc_status mc_estimator_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                            char *why, size_t why_size);
/* Plans are one allocation holding the type's struct (mc_plan first) and the
 * canonical string; free with this. NULL does nothing. */
void mc_estimator_free_plan(mc_plan *plan);
/* est's variance order for plan on ig at n (the type's variance_order, NaN
 * when it has none). */
double mc_estimator_variance_order(const mc_estimator *est, const mc_plan *plan,
                                   const mc_integrand *ig, size_t n);
/* -1: the order of every estimator that is a mean of n independent terms, or
 * of a fixed mix of independent groups (uniform, importance, splitting,
 * roulette, mis). */
double mc_variance_order_independent(const mc_plan *plan, const mc_integrand *ig, size_t n);
/* The order of an estimator that takes a sampler: -1 under independent; under
 * sobol or pmj02 on an integrand of 2 primary dimensions, -3 when it is
 * smooth and -1.5 across a discontinuity (Owen 1997, "Scrambled net variance
 * for integrals of smooth functions"; the integrand's stratified_slope,
 * -(1 + 2/d) or -(1 + 1/d), tells which) and has no outer stage (so that
 * the samples are one 2-D point set); NaN elsewhere (halton, lattice, lhs,
 * other dimensions, splitting's two sequences). */
double mc_variance_order_sampled(const mc_plan *plan, const mc_integrand *ig, size_t n);
/* Allocate a zeroed plan of size bytes whose canonical spec is canonical. */
mc_plan *mc_plan_alloc(size_t size, const char *canonical);
/* The same for an estimator that takes a sampler: the canonical spec gets
 * est's sampler keys (",sampler=sobol,scramble=owen,padding=groups", after a
 * ':' when canonical has none) unless the sampler is independent. */
mc_plan *mc_plan_alloc_sampled(size_t size, const char *canonical, const mc_estimator *est);

/* How an estimator's primary numbers map onto a sampler's dimensions. A row of
 * outer_dims outer numbers (0 or ig->d_outer) then inner_dims inner ones (0 or
 * a technique's dim_u) is one point. The outer numbers are grouped in
 * consecutive pairs, which for a pixel is its layout pixel[2] lens[2] time[1]
 * (mc_pixel_layout; time, the one single block, comes last); with an outer
 * stage the inner numbers are one group, the technique's block (light[3] or
 * brdf[2] for a pixel), without one they are in pairs too (an analytic
 * integrand's dimensions). A row of no numbers gives the empty layout (d 0),
 * which needs no sampler. */
void mc_plan_layout(const mc_integrand *ig, int outer_dims, int inner_dims,
                    mc_sampler_layout *layout);
/* For bind: MC_OK when plan's sampler fits layout, else MC_EUSAGE and the
 * reason in why (padding=global beyond the sampler's dimensions). */
mc_status mc_plan_check_layout(const mc_plan *plan, const mc_sampler_layout *layout, char *why,
                               size_t why_size);
/* The sampler of slot (< MC_SCRATCH_SAMPLERS) for layout, freshly randomized
 * from run->rng for n points; NULL under independent or for the empty layout,
 * where the estimator draws from run->rng itself (mc_run_fill). */
mc_sampler *mc_run_sampler(mc_run *run, const mc_plan *plan, int slot,
                           const mc_sampler_layout *layout, uint64_t n);

/* Points start..start+count-1 of s, of dims numbers each, into out: from
 * run->rng in order when s is NULL, the stream an estimator without a sampler
 * draws. */
static inline void mc_run_fill(mc_run *run, mc_sampler *s, uint64_t start, size_t count,
                               size_t dims, double *out)
{
    if (s)
        mc_sampler_fill(s, start, count, out);
    else
        mc_rng_fill(&run->rng, out, count * dims);
}

/* Seed run->rng for replicate `replicate` of item run->item of the cell whose
 * seed hash is cell_hash: the one rule for the sample stream, of mc_run_items
 * and of every estimate_replicates alike. */
static inline void mc_run_seed(mc_run *run, uint64_t cell_hash, uint64_t replicate)
{
    mc_rng_for_cell(&run->rng, cell_hash, run->item, replicate, MC_STREAM_SAMPLES);
}

/* For an estimate_replicates whose estimates draw n rows each and run an
 * outer stage per row: the jobs (item items[p], replicate first + j), p
 * major, in groups of MC_MAX_OUTER_BATCH / n consecutive jobs, so that a
 * group's outer stages fit one mc_run_outer_many call (a pixel's camera rays
 * in one block, with those of the next pixels when a pixel has few rows). Job
 * q (0-based) is in group (first + q) / size, so for one item a group runs
 * from one multiple of its size to the next, and the blocks do not depend on
 * where a chunk of replicates starts, nor so on the threads; for several
 * items (a tile's pixels, first 0) they depend on the list alone. Each job k
 * of a group (0-based) is seeded (run->item its item, mc_run_seed), then drawn
 * by draw(state, run, k), which must take its numbers exactly as its estimate
 * alone would and note run->item for its rows; after the group's last,
 * finish(state, run, g, out) runs the group's g jobs and writes their
 * estimates to out[k * n_values]. At n = 1 each item keeps its own groups,
 * as its cell's: a group of one job there is a lone row, which an integrand
 * may trace apart from a block (a pixel: rtcIntersect1, not rtcIntersect1M).
 * False, with nothing done, unless the outer stage takes numbers (d_outer >
 * 0) and a group holds 2 jobs or more. */
bool mc_run_replicate_groups(const mc_integrand *ig, size_t n, mc_run *run, uint64_t cell_hash,
                             const uint64_t *items, size_t n_items, uint64_t first,
                             uint64_t count, void (*draw)(void *state, mc_run *run, size_t k),
                             void (*finish)(void *state, mc_run *run, size_t g, double *out),
                             void *state, double *out);

/* One estimate of item run->item: out[ig->n_values]. */
static inline void mc_run_estimate(const mc_estimator *est, const mc_plan *plan,
                                   const mc_integrand *ig, size_t n, mc_run *run, double *out)
{
    run->outer_cached = false;
    est->type->estimate(plan, ig, n, run, out);
}

/* The outer stage at primary numbers u into run->scratch->ctx: once per
 * estimate when it takes no numbers (then deterministic), else every call. */
static inline mc_outer_result mc_run_outer(const mc_integrand *ig, mc_run *run, const double *u)
{
    if (ig->d_outer > 0)
        return ig->outer(ig, run->item, u, run->scratch->ctx, &run->counters);
    if (!run->outer_cached) {
        run->outer_result = ig->outer(ig, run->item, u, run->scratch->ctx, &run->counters);
        run->outer_cached = true;
    }
    return run->outer_result;
}

/* The context of row i of mc_run_outer_many. */
static inline void *mc_run_ctx(mc_run *run, size_t i)
{
    return (char *)run->scratch->ctx + i * MC_MAX_CTX;
}

/* The outer stage of count (<= MC_MAX_OUTER_BATCH) rows of u, stride numbers
 * apart, row i of item items[i], into the contexts mc_run_ctx(run, i) and
 * results[i]; only for d_outer > 0. The same results as mc_run_outer row by
 * row; an integrand with outer_many does them together. */
static inline void mc_run_outer_many(const mc_integrand *ig, mc_run *run, const uint64_t *items,
                                     const double *u, size_t stride, size_t count,
                                     mc_outer_result *results)
{
    if (ig->outer_many) {
        ig->outer_many(ig, items, u, stride, count, run->scratch->ctx, results, &run->counters);
        return;
    }
    for (size_t i = 0; i < count; i++)
        results[i] = ig->outer(ig, items[i], u + i * stride, mc_run_ctx(run, i), &run->counters);
}

#endif
