/* miser.c: recursive stratified sampling (W. H. Press and G. R. Farrar,
 * "Recursive stratified sampling for multidimensional Monte Carlo
 * integration", Computers in Physics 1990).
 *
 * A box R with N evaluations: if N is below `split` d, the plain estimate
 * vol(R) (1/N) sum f(x_i), x_i uniform in R. Otherwise max(explore N, 16 d)
 * evaluations explore R: each axis a is cut at its midpoint moved by a random
 * dither (up to `dither` of the width either way), and the spread sigma of f on
 * each side is measured. The axis whose halves minimise
 * (w_l sigma_l)^b + (w_r sigma_r)^b, b = 2 / (1 + alpha), w the halves' volume
 * shares, is cut; the N' remaining evaluations go at least 16 d to each half and
 * the rest in proportion to (w sigma)^b, and each half recurses. The estimate is
 * the sum of the halves' estimates.
 *
 * Unbiased: the exploring samples only choose the cut and the allocation; the
 * halves' estimates come from fresh samples, so given the choice each half's
 * estimate is unbiased for its part of the integral (by induction from the
 * plain leaves), and their sum is unbiased for the whole. The exploring
 * evaluations count in n (and in the timing) and are not in the estimate.
 * Every number, the dither too, comes from run->rng. */
#include "estimators/estimator.h"
#include "estimators/estimators.h"
#include "estimators/one_sample.h"

#include "core/stats.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct miser_params {
    double explore, alpha, dither;
    long split;
} miser_params;

typedef struct miser_plan {
    mc_plan base;
    miser_params p;
} miser_plan;

static const mc_param miser_params_doc[] = {
    {"explore", "real", "0.1", "share of a box's evaluations that choose its cut, 0.01 to 0.5"},
    {"alpha", "real", "2", "allocation exponent: n ~ (w sigma)^(2/(1+alpha)), 0 to 4"},
    {"dither", "real", "0.05", "random shift of each cut, as a share of the width, 0 to 0.25"},
    {"split", "int", "512", "a box is cut when it has at least split * d evaluations, 64 to 2^20"},
    {NULL, NULL, NULL, NULL},
};

static mc_status miser_create(const mc_spec *spec, mc_estimator *est, mc_error *err)
{
    miser_params p;
    mc_status s = mc_spec_real(spec, "explore", 0.1, 0.01, 0.5, &p.explore, err);
    if (!s)
        s = mc_spec_real(spec, "alpha", 2.0, 0.0, 4.0, &p.alpha, err);
    if (!s)
        s = mc_spec_real(spec, "dither", 0.05, 0.0, 0.25, &p.dither, err);
    if (!s)
        s = mc_spec_int(spec, "split", 512, 64, 1L << 20, &p.split, err);
    if (s)
        return s;
    miser_params *copy = malloc(sizeof *copy);
    *copy = p;
    est->params = copy;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "miser:explore=");
    mc_strbuf_real(&sb, p.explore);
    mc_strbuf_printf(&sb, ",alpha=");
    mc_strbuf_real(&sb, p.alpha);
    mc_strbuf_printf(&sb, ",dither=");
    mc_strbuf_real(&sb, p.dither);
    mc_strbuf_printf(&sb, ",split=%ld", p.split);
    est->canonical = mc_strbuf_take(&sb);
    return MC_OK;
}

static mc_status miser_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                            char *why, size_t why_size)
{
    if (!mc_unit_cube_only(ig, why, why_size))
        return MC_OK;
    miser_plan *pl = (miser_plan *)mc_plan_alloc(sizeof *pl, est->canonical);
    pl->p = *(const miser_params *)est->params;
    *plan = &pl->base;
    return MC_OK;
}

typedef struct miser_box {
    double lo[MC_MAX_DIM_U], hi[MC_MAX_DIM_U];
} miser_box;

/* The one place miser evaluates the integrand: count points uniform in box
 * (their coordinates left in run->scratch->u) and f at them. */
static const double *sample_box(const mc_integrand *ig, const miser_box *box, size_t count,
                                mc_run *run)
{
    const int d = ig->dim_x;
    double *x = run->scratch->u;
    mc_rng_fill(&run->rng, x, count * (size_t)d);
    for (size_t i = 0; i < count; i++)
        for (int a = 0; a < d; a++) {
            double v = box->lo[a] + x[i * (size_t)d + (size_t)a] * (box->hi[a] - box->lo[a]);
            x[i * (size_t)d + (size_t)a] = v < box->hi[a] ? v : nextafter(box->hi[a], box->lo[a]);
        }
    return mc_one_sample_batch(ig, 0, x, count, run);
}

static double box_volume(const miser_box *box, int d)
{
    double v = 1.0;
    for (int a = 0; a < d; a++)
        v *= box->hi[a] - box->lo[a];
    return v;
}

/* The plain estimate over box from n evaluations. */
static double plain(const mc_integrand *ig, const miser_box *box, size_t n, mc_run *run)
{
    double sum = 0.0;
    for (size_t start = 0; start < n; start += MC_BATCH) {
        size_t count = n - start < MC_BATCH ? n - start : MC_BATCH;
        mc_sum_values(ig, sample_box(ig, box, count, run), count, &sum, run);
    }
    return box_volume(box, ig->dim_x) * sum / (double)n;
}

/* (w sigma)^b of one side of a cut; NaN when the side had fewer than 2 samples. */
static double side_score(const mc_accum *acc, double w, double b)
{
    double var = mc_accum_variance(acc);
    return acc->n < 2 ? NAN : pow(w * sqrt(var > 0 ? var : 0.0), b);
}

static double miser_region(const mc_integrand *ig, const miser_params *p, const miser_box *box,
                           size_t n, mc_run *run)
{
    const int d = ig->dim_x;
    const size_t min_calls = 16 * (size_t)d;
    if (n < (size_t)p->split * (size_t)d)
        return plain(ig, box, n, run);

    /* The dithered cut of every axis. */
    double cut[MC_MAX_DIM_U], u[MC_MAX_DIM_U];
    mc_rng_fill(&run->rng, u, (size_t)d);
    for (int a = 0; a < d; a++)
        cut[a] = box->lo[a] + (0.5 + p->dither * (2.0 * u[a] - 1.0)) * (box->hi[a] - box->lo[a]);

    /* Explore: the spread of f on each side of each cut. */
    size_t n_explore = (size_t)floor(p->explore * (double)n);
    if (n_explore < min_calls)
        n_explore = min_calls;
    mc_accum sides[MC_MAX_DIM_U][2];
    memset(sides, 0, sizeof sides);
    for (size_t start = 0; start < n_explore; start += MC_BATCH) {
        size_t count = n_explore - start < MC_BATCH ? n_explore - start : MC_BATCH;
        const double *f = sample_box(ig, box, count, run);
        const double *x = run->scratch->u;
        for (size_t i = 0; i < count; i++)
            for (int a = 0; a < d; a++)
                mc_accum_add(&sides[a][x[i * (size_t)d + (size_t)a] >= cut[a]], f[i]);
    }

    /* The axis to cut, and the two halves' scores. */
    const double b = 2.0 / (1.0 + p->alpha);
    int best = -1;
    double best_sum = INFINITY, score_l = 0.0, score_r = 0.0;
    for (int a = 0; a < d; a++) {
        double w_l = (cut[a] - box->lo[a]) / (box->hi[a] - box->lo[a]);
        double l = side_score(&sides[a][0], w_l, b), r = side_score(&sides[a][1], 1.0 - w_l, b);
        if (isfinite(l) && isfinite(r) && l + r < best_sum) {
            best = a;
            best_sum = l + r;
            score_l = l;
            score_r = r;
        }
    }
    double share_l;
    if (best < 0) { /* no axis measured on both sides: cut the first, by volume */
        best = 0;
        share_l = (cut[0] - box->lo[0]) / (box->hi[0] - box->lo[0]);
    } else if (score_l + score_r > 0) {
        share_l = score_l / (score_l + score_r);
    } else { /* f constant on every side seen: by volume */
        share_l = (cut[best] - box->lo[best]) / (box->hi[best] - box->lo[best]);
    }

    size_t rest = n - n_explore, spare = rest - 2 * min_calls;
    size_t n_l = min_calls + (size_t)round(share_l * (double)spare);
    miser_box left = *box, right = *box;
    left.hi[best] = cut[best];
    right.lo[best] = cut[best];
    double est_l = miser_region(ig, p, &left, n_l, run);
    return est_l + miser_region(ig, p, &right, rest - n_l, run);
}

static double miser_scalar(const mc_plan *plan, const mc_integrand *ig, size_t n, mc_run *run)
{
    miser_box box;
    for (int a = 0; a < ig->dim_x; a++) {
        box.lo[a] = 0.0;
        box.hi[a] = 1.0;
    }
    return miser_region(ig, &((const miser_plan *)plan)->p, &box, n, run);
}

/* f is scalar here (mc_unit_cube_only): one component. */
static void miser_estimate(const mc_plan *plan, const mc_integrand *ig, size_t n, mc_run *run,
                        double *out)
{
    out[0] = miser_scalar(plan, ig, n, run);
}

const mc_estimator_type mc_estimator_miser = {
    .name = "miser",
    .summary = "MISER: recursive bisection, each cut chosen and allotted by explored spreads",
    .params = miser_params_doc,
    .create = miser_create,
    .bind = miser_bind,
    .estimate = miser_estimate,
};
