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
#include "integrands/integrand.h"

enum { MC_BATCH = 256 };

/* Per-thread buffers, sized for one integrand (estimators/scratch.c). */
typedef struct mc_scratch {
    double *u;    /* MC_BATCH * MC_MAX_DIM_U */
    double *x;    /* MC_BATCH * dim_x */
    double *pdf;  /* MC_BATCH */
    double *pdf2; /* MC_BATCH */
    double *f;    /* MC_BATCH * n_values */
    void *ctx;    /* MC_MAX_CTX bytes, aligned for any type */
} mc_scratch;

mc_scratch *mc_scratch_alloc(const mc_integrand *ig);
void mc_scratch_free(mc_scratch *s);

/* One replicate's randomness and tallies. */
typedef struct mc_run {
    mc_rng rng;       /* the sample stream: every primary number comes from here */
    mc_rng rng_aux;   /* decisions that must not shift the sample stream (roulette) */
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
    void (*destroy)(mc_estimator *est); /* frees est->params; may be NULL */
    /* The theory of the convergence test: the order s of Var(n) ~ n^s of this
     * plan on ig around n, NaN when unknown. -1 for a mean of independent
     * samples (mc_variance_order_independent); stratified sampling reads the
     * integrand's stratified_slope. NULL: unknown. The driver writes it into
     * each row (theory_slope), which is all the reports know of it. */
    double (*variance_order)(const mc_plan *plan, const mc_integrand *ig, size_t n);
} mc_estimator_type;

struct mc_estimator {
    const mc_estimator_type *type;
    char *canonical;
    void *params;
};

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
/* Allocate a zeroed plan of size bytes whose canonical spec is canonical. */
mc_plan *mc_plan_alloc(size_t size, const char *canonical);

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

#endif
