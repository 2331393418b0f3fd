/* vegas.c: adaptive importance sampling and adaptive stratification after
 * VEGAS+ (G. P. Lepage, "Adaptive multidimensional integration: VEGAS
 * enhanced", J. Comput. Phys. 2021; the map of Lepage, "A new algorithm for
 * adaptive multidimensional integration", J. Comput. Phys. 1978).
 *
 * A separable map x(y) of the unit cube (estimators/vegas_map.h) turns the
 * integral into integral J(y) f(x(y)) dy; the y cube is cut into H = k^d equal
 * hypercubes, hypercube h getting n_h samples, and
 *
 *   I_hat = sum_h (V_h / n_h) sum_{s=1..n_h} J(y_hs) f(x(y_hs)),   V_h = 1/H,
 *
 * y_hs uniform in hypercube h. Of the n evaluations, floor(train n) adapt. They
 * run in `iterations` equal rounds; each but the last refines the map from its
 * samples' (J f)^2 (damped by alpha, mixed with a share `uniform` of the
 * uniform density), and each sets the next round's n_h proportional to
 * sigma_h^beta, sigma_h the standard deviation of J f in hypercube h (at least
 * 2 samples each). The last round thus measures the strata of the final map.
 * The remaining evaluations estimate with that frozen map on finer hypercubes,
 * each getting at least 1 sample and the rest in proportion to the share of
 * the training hypercube holding its centre (spread evenly over the final
 * hypercubes it holds). The training samples enter only the map and the
 * allocation, never the estimate: given them, the final estimate is an
 * unbiased stratified estimate, so it is unbiased outright. Lepage's
 * variance-weighted combination of the iterations is not offered (its weights
 * depend on the samples they weigh, which biases it).
 *
 * Sizes: k is the largest integer with 2 k^d no more than the evaluations of
 * the smallest round (for training) or of the final phase (for the estimate),
 * so half the final evaluations follow the allocation; the map has at most a
 * quarter of a round's evaluations as increments. With fewer than 2 training
 * evaluations nothing is trained. All the state is allocated once per
 * estimate; every number comes from run->rng. */
#include "estimators/estimator.h"
#include "estimators/estimators.h"
#include "estimators/one_sample.h"
#include "estimators/vegas_map.h"

#include "core/stats.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct vegas_params {
    double train, alpha, beta, uniform;
    long increments, iterations;
} vegas_params;

typedef struct vegas_plan {
    mc_plan base;
    vegas_params p;
} vegas_plan;

static const mc_param vegas_params_doc[] = {
    {"train", "real", "0.25", "share of the n evaluations spent adapting, in [0, 0.9]"},
    {"alpha", "real", "1.5", "damping of the map's refinement, 0 (map stays uniform) to 4"},
    {"beta", "real", "0.75", "allocation n_h ~ sigma_h^beta, 0 (even) to 1"},
    {"uniform", "real", "0.01", "share of the uniform density mixed into the map, 1e-6 to 1"},
    {"increments", "int", "256", "increments per axis of the map, 1 to 65536"},
    {"iterations", "int", "8", "training rounds, 1 to 1000"},
    {NULL, NULL, NULL, NULL},
};

static char *vegas_canonical(const vegas_params *p)
{
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "vegas:train=");
    mc_strbuf_real(&sb, p->train);
    mc_strbuf_printf(&sb, ",alpha=");
    mc_strbuf_real(&sb, p->alpha);
    mc_strbuf_printf(&sb, ",beta=");
    mc_strbuf_real(&sb, p->beta);
    mc_strbuf_printf(&sb, ",uniform=");
    mc_strbuf_real(&sb, p->uniform);
    mc_strbuf_printf(&sb, ",increments=%ld,iterations=%ld", p->increments, p->iterations);
    return mc_strbuf_take(&sb);
}

static mc_status vegas_create(const mc_spec *spec, mc_estimator *est, mc_error *err)
{
    vegas_params p;
    mc_status s = mc_spec_real(spec, "train", 0.25, 0.0, 0.9, &p.train, err);
    if (!s)
        s = mc_spec_real(spec, "alpha", 1.5, 0.0, 4.0, &p.alpha, err);
    if (!s)
        s = mc_spec_real(spec, "beta", 0.75, 0.0, 1.0, &p.beta, err);
    if (!s)
        s = mc_spec_real(spec, "uniform", 0.01, 1e-6, 1.0, &p.uniform, err);
    if (!s)
        s = mc_spec_int(spec, "increments", 256, 1, 65536, &p.increments, err);
    if (!s)
        s = mc_spec_int(spec, "iterations", 8, 1, 1000, &p.iterations, err);
    if (s)
        return s;
    vegas_params *copy = malloc(sizeof *copy);
    *copy = p;
    est->params = copy;
    est->canonical = vegas_canonical(&p);
    return MC_OK;
}

static mc_status vegas_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                            char *why, size_t why_size)
{
    if (!mc_unit_cube_only(ig, why, why_size))
        return MC_OK;
    vegas_plan *pl = (vegas_plan *)mc_plan_alloc(sizeof *pl, est->canonical);
    pl->p = *(const vegas_params *)est->params;
    *plan = &pl->base;
    return MC_OK;
}

/* A stratification of the y cube: k^dim hypercubes. */
typedef struct vegas_strata {
    int per_axis; /* k */
    size_t cubes; /* k^dim */
} vegas_strata;

/* One estimate's state: the map, the hypercubes and one batch of points. */
typedef struct vegas_state {
    int dim;
    vegas_strata train, final; /* the training rounds' strata and the finer final ones */
    mc_vegas_map map;
    size_t *count;     /* n_h of the current phase (final.cubes entries) */
    mc_accum *stats;   /* J f per training hypercube, this round */
    double *share;     /* sigma_h^beta per training hypercube: the next allocation */
    double *share_final; /* the same per final hypercube: its training hypercube's */
    /* The batch: points in run->scratch->u, their increments, Jacobians,
     * weights J V_h / n_h, hypercubes and values. */
    int *inc;
    double *jac, *weight, *value;
    size_t *cube;
} vegas_state;

static void state_free(vegas_state *st)
{
    mc_vegas_map_free(&st->map);
    free(st->count);
    free(st->stats);
    free(st->share);
    free(st->share_final);
    free(st->inc);
    free(st->jac);
    free(st->weight);
    free(st->value);
    free(st->cube);
}

static vegas_strata strata(int per_axis, int dim)
{
    vegas_strata s = {per_axis, 1};
    for (int a = 0; a < dim; a++)
        s.cubes *= (size_t)per_axis;
    return s;
}

static bool state_alloc(vegas_state *st, int dim, vegas_strata train, vegas_strata final,
                        int increments)
{
    memset(st, 0, sizeof *st);
    st->dim = dim;
    st->train = train;
    st->final = final;
    bool ok = mc_vegas_map_init(&st->map, dim, increments);
    st->count = malloc(final.cubes * sizeof *st->count);
    st->stats = malloc(train.cubes * sizeof *st->stats);
    st->share = malloc(train.cubes * sizeof *st->share);
    st->share_final = malloc(final.cubes * sizeof *st->share_final);
    st->inc = malloc(MC_BATCH * (size_t)dim * sizeof *st->inc);
    st->jac = malloc(MC_BATCH * sizeof *st->jac);
    st->weight = malloc(MC_BATCH * sizeof *st->weight);
    st->value = malloc(MC_BATCH * sizeof *st->value);
    st->cube = malloc(MC_BATCH * sizeof *st->cube);
    if (ok && st->count && st->stats && st->share && st->share_final && st->inc && st->jac &&
        st->weight && st->value && st->cube)
        return true;
    state_free(st);
    return false;
}

/* count[h] for a phase of total evaluations: min_each each, the rest in
 * proportion to share[h] (evenly when share is NULL or its sum is not a
 * positive number), rounded through the cumulative sum so that the counts add
 * up to total exactly. */
static void allocate(size_t *count, const double *share, size_t cubes, size_t total,
                     size_t min_each)
{
    double sum = 0.0;
    for (size_t h = 0; share && h < cubes; h++)
        sum += share[h];
    bool even = !share || !(sum > 0.0) || !isfinite(sum);
    size_t extra = total - min_each * cubes, given = 0;
    double acc = 0.0;
    for (size_t h = 0; h < cubes; h++) {
        acc += even ? 1.0 / (double)cubes : share[h] / sum;
        size_t upto = h + 1 == cubes ? extra : (size_t)fmin((double)extra, round(acc * (double)extra));
        if (upto < given)
            upto = given;
        count[h] = min_each + (upto - given);
        given = upto;
    }
}

/* The one place vegas evaluates the integrand: f at the count points of the
 * batch, value J f V_h / n_h. A training round feeds J f to its hypercube's
 * statistics and (J f)^2 V_h / n_h to the map; the final phase returns the sum
 * of the values (a training round returns 0). */
static double evaluate_batch(const mc_integrand *ig, vegas_state *st, size_t count, bool training,
                             mc_run *run)
{
    const double *f = mc_one_sample_batch(ig, 0, run->scratch->u, count, run);
    for (size_t i = 0; i < count; i++)
        st->value[i] = f[i] * st->weight[i];
    if (!training) {
        double sum = 0.0;
        mc_sum_values(ig, st->value, count, &sum, run);
        return sum;
    }
    for (size_t i = 0; i < count; i++) {
        double jf = f[i] * st->jac[i];
        mc_accum_add(&st->stats[st->cube[i]], jf);
        mc_vegas_map_add(&st->map, st->inc + i * (size_t)st->dim, jf * st->value[i]);
    }
    return 0.0;
}

/* The digits of hypercube h + 1 from those of h (axis 0 fastest): an
 * odometer, so that no hypercube costs a division per axis. Returns how many
 * axes changed (the lowest ones). */
static int next_digits(int *digit, int dim, int per_axis)
{
    int a = 0;
    while (a < dim && ++digit[a] == per_axis)
        digit[a++] = 0;
    return a + 1;
}

/* One phase: count[h] samples in each hypercube h of g, in hypercube order,
 * through the current map. Returns the final phase's estimate (0 for a
 * training round). */
static double run_phase(const mc_integrand *ig, vegas_state *st, vegas_strata g, size_t total,
                        bool training, mc_run *run)
{
    const int d = st->dim;
    const double inv_k = 1.0 / g.per_axis, volume = 1.0 / (double)g.cubes;
    double *x = run->scratch->u;
    double u[MC_BATCH * MC_MAX_DIM_U];
    size_t fill = 0, done = 0;
    double sum = 0.0;
    int digit[MC_MAX_DIM_U] = {0};
    for (size_t h = 0; h < g.cubes; h++, next_digits(digit, d, g.per_axis)) {
        size_t nh = st->count[h];
        if (training)
            st->stats[h] = (mc_accum){0};
        double scale = volume / (double)nh;
        for (size_t s = 0; s < nh; s++) {
            if (!fill) { /* the numbers of a whole batch at once */
                size_t batch = total - done < MC_BATCH ? total - done : MC_BATCH;
                mc_rng_fill(&run->rng, u, batch * (size_t)d);
            }
            double y[MC_MAX_DIM_U];
            for (int a = 0; a < d; a++) {
                double v = (digit[a] + u[fill * (size_t)d + (size_t)a]) * inv_k;
                y[a] = v < 1.0 ? v : 0x1.fffffffffffffp-1;
            }
            double jac = mc_vegas_map_sample(&st->map, y, x + fill * (size_t)d,
                                             st->inc + fill * (size_t)d);
            st->jac[fill] = jac;
            st->weight[fill] = jac * scale;
            st->cube[fill] = h;
            done++;
            if (++fill == MC_BATCH) {
                sum += evaluate_batch(ig, st, fill, training, run);
                fill = 0;
            }
        }
    }
    if (fill)
        sum += evaluate_batch(ig, st, fill, training, run);
    return sum;
}

/* sigma_h^beta from the round just run: the next round's shares. */
static void update_shares(vegas_state *st, double beta)
{
    for (size_t h = 0; h < st->train.cubes; h++) {
        double var = mc_accum_variance(&st->stats[h]);
        st->share[h] = pow(sqrt(var > 0 ? var : 0.0), beta);
    }
}

/* The final hypercubes' shares: each that of the training hypercube holding
 * its centre, over the final hypercubes that centre puts there (so a
 * training hypercube's share is spread over its part of the final ones). */
static void final_shares(vegas_state *st)
{
    const int d = st->dim;
    const size_t kf = (size_t)st->final.per_axis, kt = (size_t)st->train.per_axis;
    size_t *cover = st->count; /* final hypercubes per training one: count[] is free now */
    memset(cover, 0, st->train.cubes * sizeof *cover);
    for (int pass = 0; pass < 2; pass++) {
        int digit[MC_MAX_DIM_U] = {0};
        size_t coarse_digit[MC_MAX_DIM_U] = {0}; /* (2 digit + 1) kt / (2 kf) */
        int changed = d;
        for (size_t h = 0; h < st->final.cubes; h++) {
            for (int a = 0; a < changed && a < d; a++)
                coarse_digit[a] = (2 * (size_t)digit[a] + 1) * kt / (2 * kf);
            size_t coarse = 0;
            for (int a = d - 1; a >= 0; a--)
                coarse = coarse * kt + coarse_digit[a];
            if (pass)
                st->share_final[h] = st->share[coarse] / (double)cover[coarse];
            else
                cover[coarse]++;
            changed = next_digits(digit, d, (int)kf);
        }
    }
}

/* The largest k >= 1 with 2 k^d <= evaluations. */
static int hypercubes_per_axis(size_t evaluations, int d)
{
    int k = (int)floor(pow((double)evaluations / 2.0, 1.0 / d)) + 1;
    for (;; k--) {
        double cubes = pow((double)k, (double)d);
        if (k <= 1 || 2.0 * cubes <= (double)evaluations)
            return k < 1 ? 1 : k;
    }
}

static double vegas_scalar(const mc_plan *plan, const mc_integrand *ig, size_t n, mc_run *run)
{
    const vegas_params *p = &((const vegas_plan *)plan)->p;
    const int d = ig->dim_x;
    size_t n_train = (size_t)floor(p->train * (double)n);
    size_t rounds = n_train / 2 < (size_t)p->iterations ? n_train / 2 : (size_t)p->iterations;
    if (!rounds)
        n_train = 0;
    size_t n_final = n - n_train;
    size_t smallest = rounds ? n_train / rounds : n_final;
    if (n_final < smallest)
        smallest = n_final;
    int increments = (int)(smallest / 4 < (size_t)p->increments ? smallest / 4 : (size_t)p->increments);
    vegas_state st;
    if (!state_alloc(&st, d, strata(hypercubes_per_axis(smallest, d), d),
                     strata(hypercubes_per_axis(n_final, d), d), increments < 1 ? 1 : increments)) {
        fputs("mcvar: out of memory\n", stderr);
        abort();
    }
    for (size_t r = 0; r < rounds; r++) {
        size_t total = n_train / rounds + (r < n_train % rounds);
        allocate(st.count, r ? st.share : NULL, st.train.cubes, total, 2);
        run_phase(ig, &st, st.train, total, true, run);
        update_shares(&st, p->beta);
        if (r + 1 < rounds) /* the last round measures the strata of the final map */
            mc_vegas_map_refine(&st.map, p->alpha, p->uniform);
    }
    if (rounds)
        final_shares(&st);
    allocate(st.count, rounds ? st.share_final : NULL, st.final.cubes, n_final, 1);
    double estimate = run_phase(ig, &st, st.final, n_final, false, run);
    state_free(&st);
    return estimate;
}

/* f is scalar here (mc_unit_cube_only): one component. */
static void vegas_estimate(const mc_plan *plan, const mc_integrand *ig, size_t n, mc_run *run,
                        double *out)
{
    out[0] = vegas_scalar(plan, ig, n, run);
}

const mc_estimator_type mc_estimator_vegas = {
    .name = "vegas",
    .summary = "VEGAS+: adaptive separable map and adaptive strata, trained on a share of n",
    .params = vegas_params_doc,
    .create = vegas_create,
    .bind = vegas_bind,
    .estimate = vegas_estimate,
};
