/* integrand.h: the integrand model (docs/DESIGN.md, "The integrand model").
 *
 * Every integrand is a nested integral
 *
 *   I = E_outer[ term(c) + \int_D f(c, x) dx ],   c = outer(u_outer), u_outer ~ U[0,1)^d_outer
 *
 * so that one interface serves an analytic function (no outer stage, no context)
 * and a rendered pixel (the outer stage is the camera sample and its first hit;
 * term is the emitted radiance seen directly; D is the hemisphere of directions).
 *
 * The inner domain D has a measure (1 for the unit cube, 2 pi for the
 * hemisphere) and a list of techniques, ways to sample x. Technique 0 is uniform
 * over D. All pdfs of one integrand are densities in the same measure on D. A
 * technique returns pdf 0 for a sample it could not make (for example a light
 * sample behind the surface); that sample contributes 0, and pdf() returns 0 at x
 * where the technique cannot sample it.
 *
 * Values: f may be vector-valued, k = n_values numbers per point (1 for the
 * analytic families; R, G, B for a pixel), so that one set of samples serves
 * every component. pdfs and MIS weights are per point, shared by the
 * components. A row of the CSV reports one scalar of the k (report_value, or
 * the linear combination report_weights); roulette decides on another,
 * decision_weights (luminance for pixels), so that the samples and decisions
 * never depend on which component a row reports.
 *
 * Items: an integrand may be a family of cells that share everything but one
 * index, the item (the pixels of an image: item = y * width + x). The outer
 * stage receives the item; the cell the spec names is `item`, and an image
 * runs all n_items of them through one integrand, bit for bit as the cells.
 *
 * All callbacks take batches (count points at a time) so that the cost of an
 * indirect call is spread over many samples; they must be reentrant: the
 * integrand is const and everything per-thread comes through ctx and counters.
 *
 * Estimators read only this interface (estimators/estimator.h). */
#ifndef MC_INTEGRAND_H
#define MC_INTEGRAND_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/spec.h"

enum {
    MC_MAX_TECHNIQUES = 8,
    MC_MAX_DIM_U = 16,  /* primary numbers one technique consumes per sample */
    MC_MAX_DIM_X = 16,  /* numbers that represent one point x */
    MC_MAX_DIM_OUTER = 8,
    MC_MAX_CTX = 512,   /* bytes of one outer context */
    MC_MAX_OUTER_BATCH = 64, /* rows of one outer_many call */
    MC_MAX_VALUES = 4,  /* components of one value of f */
};

/* Work counted per replicate and summed per cell; every estimator and integrand
 * adds what it does, so that tests can see that work is done only where it is
 * called for (no shadow rays toward an unblockable light, no lens samples without
 * depth of field). */
typedef struct mc_counters {
    uint64_t evals;          /* inner evaluations of f (or of c, under roulette) */
    uint64_t visibility;     /* evaluations of the expensive factor v */
    uint64_t nonfinite;      /* sample values that were NaN or +-Inf */
    uint64_t outer;          /* outer samples drawn */
    uint64_t dims;           /* primary numbers consumed */
    uint64_t rays_camera, rays_shadow, rays_brdf;
} mc_counters;

void mc_counters_add(mc_counters *to, const mc_counters *from);

typedef struct mc_integrand mc_integrand;

typedef struct mc_technique {
    const char *name;
    int dim_u;         /* primary numbers consumed per sample */
    bool identity;     /* x = u and pdf = 1 / measure: estimators may skip sample() */
    /* x[count * dim_x] and pdf[count] from u[count * dim_u]; pdfs are per point. */
    void (*sample)(const mc_integrand *ig, const void *ctx, const double *u, size_t count,
                   double *x, double *pdf, mc_counters *counters);
    /* Optional, with an outer stage: sample() of count (<= MC_MAX_OUTER_BATCH)
     * rows, each in a context of its own, row i's numbers at u[i] in context
     * ctxs[i], its point at x[i * dim_x ..] and its density at pdf[i]; each
     * row's point, density and counts exactly what sample(ig, ctxs[i], u[i],
     * 1, ...) gives it (a pixel makes the rows' directions, then traces their
     * rays). NULL: estimators call sample row by row. */
    void (*sample_rows)(const mc_integrand *ig, const void *const *ctxs, const double *const *u,
                        size_t count, double *x, double *pdf, mc_counters *counters);
    /* pdf[count] of this technique at the points x[count * dim_x]. */
    void (*pdf)(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                double *pdf, mc_counters *counters);
    /* E_p[(f/p)^2] of the one-sample estimator with this technique (for d_outer
     * > 0: of term + f/p, over the outer stage too); NaN where unknown;
     * +infinity declares the variance infinite (the reports then give it no
     * theory slope, no efficiency and no rank). */
    double second_moment;
    /* The parts of f's support (bits the integrand names in support_parts)
     * where this technique's density is 0; 0 for a technique whose density is
     * positive wherever f may be nonzero. Techniques whose misses share a bit
     * leave that part unsampled, so an estimate from them alone is biased:
     * estimators refuse them (mc_techniques_cover, estimators/one_sample.h). */
    unsigned misses;
} mc_technique;

/* What the outer stage fixed beyond the context. */
typedef struct mc_outer_result {
    double term[MC_MAX_VALUES]; /* added once per outer sample (emitted light seen
                                   directly), n_values components */
    bool inner_zero;  /* the inner integral is 0 here (a camera ray that escaped) */
} mc_outer_result;

struct mc_integrand {
    const struct mc_integrand_type *type;
    char *canonical;      /* the canonical spec, every parameter spelled out */

    /* Outer stage: outer is NULL when there is none (ctx is then NULL). It may
     * take d_outer == 0 primary numbers and still fix a context (a pixel
     * sampled at its centre: the camera ray is deterministic, its hit is not
     * known in advance); estimators call it whenever it is non-NULL. */
    int d_outer;
    size_t ctx_size;      /* <= MC_MAX_CTX */
    mc_outer_result (*outer)(const mc_integrand *ig, uint64_t item, const double *u, void *ctx,
                             mc_counters *counters);
    /* Optional, with d_outer > 0: the outer stage of count (<= MC_MAX_OUTER_BATCH)
     * rows of u, stride numbers apart, row i of item items[i] (the rows of
     * several items may share a call), into the contexts ctxs + i * MC_MAX_CTX,
     * each result exactly what outer gives for its row (a pixel traces the
     * camera rays together, those of several pixels too). */
    void (*outer_many)(const mc_integrand *ig, const uint64_t *items, const double *u,
                       size_t stride, size_t count, void *ctxs, mc_outer_result *results,
                       mc_counters *counters);

    /* Values and items (see above). mc_integrand_create fills the defaults of
     * a family that leaves them 0: one value, reported as is; one item. */
    int n_values;                          /* k, 1 to MC_MAX_VALUES */
    int report_value;                      /* the component a row reports, or -1: */
    double report_weights[MC_MAX_VALUES];  /* ... this combination of them */
    double decision_weights[MC_MAX_VALUES]; /* roulette's scalar */
    uint64_t n_items;
    uint64_t item;                         /* the cell's item */
    /* What seeds hash instead of the canonical spec: the spec without the item
     * and the reported component (NULL: the canonical spec). */
    char *seed_key;

    /* Inner stage. */
    const char *domain;   /* "unit-cube", "hemisphere", ... for listings */
    double measure;       /* measure of the inner domain */
    int dim_x;
    /* f[count * n_values], the components of point i at f[i * n_values]. */
    void (*eval)(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                 double *f, mc_counters *counters);
    /* Optional, with an outer stage: f of count (<= MC_MAX_OUTER_BATCH) rows,
     * each in a context of its own, row i's point x[i * dim_x ..] in context
     * ctxs[i] and its values at f[i * n_values]; each row's values and counts
     * exactly what eval(ig, ctxs[i], x + i * dim_x, 1, ...) gives it (a pixel
     * traces the rows' shadow rays together). NULL: estimators call eval row
     * by row. */
    void (*eval_rows)(const mc_integrand *ig, const void *const *ctxs, const double *x,
                      size_t count, double *f, mc_counters *counters);
    int n_techniques;
    mc_technique techniques[MC_MAX_TECHNIQUES];
    /* What each bit of mc_technique.misses stands for ("directions that
     * escape to the environment", ...), for messages; NULL when no technique
     * misses anything. */
    const char *const *support_parts;
    int preferred_technique;        /* importance's default (misses nothing) */
    int n_mis_default;              /* mis's default technique list */
    int mis_default[MC_MAX_TECHNIQUES];

    /* Optional factorization f = c * v with v in [0, 1] the expensive factor
     * (c has n_values components, v is one number); both NULL when there is
     * none. */
    void (*eval_cheap)(const mc_integrand *ig, const void *ctx, const double *x, size_t count,
                       double *c, mc_counters *counters);
    double (*eval_visibility)(const mc_integrand *ig, const void *ctx, const double *x,
                              mc_counters *counters);

    /* The reference of the reported scalar of the cell's item: exact (stderr
     * 0) or a converged estimate with its standard error; has_reference false
     * when none is known. */
    bool has_reference;
    double reference;
    double reference_stderr;
    /* The reference of every component of any item (value[n_values],
     * standard error[n_values]); false when none. NULL for one-item integrands. */
    bool (*reference_of)(const mc_integrand *ig, uint64_t item, double *value, double *stderr_);

    /* Theory for the slope tests: the variance order of stratified sampling,
     * e.g. -(1 + 2/d) for smooth f, -(1 + 1/d) with a discontinuity; 0 unknown. */
    double stratified_slope;

    void *data;           /* the family's own parameters; freed by type->destroy */
};

typedef struct mc_integrand_type {
    const char *name;
    const char *summary;
    const mc_param *params;   /* ends with {NULL} */
    /* Fill ig (zeroed, type set) from spec; keys are already checked. On failure
     * it frees what it built. */
    mc_status (*create)(const mc_spec *spec, mc_integrand *ig, mc_error *err);
    void (*destroy)(mc_integrand *ig); /* frees ig->data; NULL if nothing to free */
} mc_integrand_type;

/* The registry (integrands/registry.c). */
extern const mc_integrand_type *const mc_integrand_types[]; /* NULL-terminated */
const mc_integrand_type *mc_integrand_type_find(const char *name);

/* Build an integrand from a spec string; caller frees with mc_integrand_free. */
mc_status mc_integrand_create(const char *spec_text, mc_integrand **out, mc_error *err);
void mc_integrand_free(mc_integrand *ig);

/* Primary dimensions of the one-sample uniform estimator: d_outer + dim_u of
 * technique 0 (the `dim` column). */
int mc_integrand_dim(const mc_integrand *ig);
/* The scalar a row reports of the components values[n_values]. */
static inline double mc_integrand_report(const mc_integrand *ig, const double *values)
{
    if (ig->report_value >= 0)
        return values[ig->report_value];
    double sum = 0.0;
    for (int k = 0; k < ig->n_values; k++)
        sum += ig->report_weights[k] * values[k];
    return sum;
}
/* Index of the technique called name, or -1. */
int mc_integrand_technique(const mc_integrand *ig, const char *name);

/* The built-in suites (NULL-terminated spec lists): the default sweep's, and the
 * quick one that runs in seconds for CI. */
extern const char *const mc_suite_default[];
extern const char *const mc_suite_quick[];

/* Helpers for families whose inner domain is the unit cube [0,1)^dim_x:
 * technique 0 uniform (identity, pdf 1). */
mc_technique mc_technique_unit_cube(int dim);

#endif
