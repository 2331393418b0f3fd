/* bench_peers.c: mcvar's estimators against the integrators a user would pick
 * instead, GSL's PLAIN, MISER (Press and Farrar, "Recursive stratified
 * sampling for multidimensional Monte Carlo integration", Computers in Physics
 * 1990) and VEGAS (Lepage, "A new algorithm for adaptive multidimensional
 * integration", J. Comput. Phys. 1978), on the six Genz families (Genz,
 * "Testing multidimensional integration routines", 1984) in d = 2 and 6.
 *
 * Every method gets n evaluations per estimate (GSL's VEGAS its warm-up
 * included: a stage-0 call of 5 iterations on n/8, then a stage-1 call of 5
 * iterations on the rest; its evaluations are counted, not assumed: its boxes
 * round its calls down, so it makes fewer than n), S
 * independent seeds, one thread. MSE = mean (Y - I)^2 about the closed form,
 * efficiency 1 / (MSE x CPU seconds per estimate), and for each GSL method its
 * calibration: mean reported error over the actual RMSE (1 is honest, below 1
 * overconfident). The summary table: the best mcvar efficiency without the
 * adaptive estimators (uniform, stratified, importance) and with them (vegas,
 * miser), each over the best GSL efficiency; mcvar's lowest RMSE beside GSL
 * VEGAS's, scaled to n evaluations as RMSE sqrt(evaluations / n).
 *
 * mcvar's vegas runs twice, with its defaults and with a finer map
 * (increments=1024,uniform=0.03); the summary names the spec that won.
 *
 * Usage: bench_peers [N [SEEDS]], or MCVAR_PEERS_N and MCVAR_PEERS_SEEDS;
 * defaults 2^20 and 16 (the meson benchmark). A quick look: bench_peers 65536 4. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_monte_miser.h>
#include <gsl/gsl_monte_plain.h>
#include <gsl/gsl_monte_vegas.h>
#include <gsl/gsl_rng.h>

#include "bench/harness/driver.h"

static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One method's result on one row. */
typedef struct method_result {
    const char *name;
    double rmse, cpu, efficiency, calibration; /* calibration NaN for mcvar */
    double evals;                              /* mean evaluations per estimate */
} method_result;

static void finish(method_result *r, const double *y, const double *err, size_t seeds,
                   double reference, double cpu_total, double evals_total)
{
    double mse = 0.0, reported = 0.0;
    for (size_t j = 0; j < seeds; j++) {
        mse += (y[j] - reference) * (y[j] - reference) / (double)seeds;
        if (err)
            reported += err[j] / (double)seeds;
    }
    r->rmse = sqrt(mse);
    r->cpu = cpu_total / (double)seeds;
    r->efficiency = 1.0 / (mse * r->cpu);
    r->calibration = err ? reported / r->rmse : NAN;
    r->evals = evals_total / (double)seeds;
}

/* The integrand as GSL calls it, with its evaluations counted. */
typedef struct peer_fn {
    const mc_integrand *ig;
    mc_counters counters;
    unsigned long long calls;
} peer_fn;

static double peer_eval(double *x, size_t dim, void *data)
{
    peer_fn *p = data;
    double f;
    p->calls++;
    p->ig->eval(p->ig, NULL, x, 1, &f, &p->counters);
    return f;
}

enum { GSL_PLAIN, GSL_MISER, GSL_VEGAS, GSL_METHODS };
static const char *const gsl_names[GSL_METHODS] = {"gsl-plain", "gsl-miser", "gsl-vegas"};

static void run_gsl(int method, const mc_integrand *ig, size_t n, size_t seeds,
                    method_result *r)
{
    size_t d = (size_t)ig->dim_x;
    double lo[MC_MAX_DIM_X], hi[MC_MAX_DIM_X];
    for (size_t a = 0; a < d; a++) {
        lo[a] = 0.0;
        hi[a] = 1.0;
    }
    peer_fn p = {.ig = ig};
    gsl_monte_function fn = {peer_eval, d, &p};
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    double *y = malloc(seeds * sizeof *y), *err = malloc(seeds * sizeof *err);
    double cpu = 0.0;
    for (size_t j = 0; j < seeds; j++) {
        gsl_rng_set(rng, 1000 + j);
        double t0 = thread_cpu();
        if (method == GSL_PLAIN) {
            gsl_monte_plain_state *s = gsl_monte_plain_alloc(d);
            gsl_monte_plain_integrate(&fn, lo, hi, d, n, rng, s, &y[j], &err[j]);
            gsl_monte_plain_free(s);
        } else if (method == GSL_MISER) {
            gsl_monte_miser_state *s = gsl_monte_miser_alloc(d);
            gsl_monte_miser_integrate(&fn, lo, hi, d, n, rng, s, &y[j], &err[j]);
            gsl_monte_miser_free(s);
        } else {
            /* The documented use: a warm-up that only adapts the grid (stage 0),
             * then an integration that keeps it (stage 1). */
            gsl_monte_vegas_state *s = gsl_monte_vegas_alloc(d);
            gsl_monte_vegas_params par;
            gsl_monte_vegas_params_get(s, &par);
            par.iterations = 5;
            par.stage = 0;
            gsl_monte_vegas_params_set(s, &par);
            unsigned long long before = p.calls;
            gsl_monte_vegas_integrate(&fn, lo, hi, d, n / 8 / 5, rng, s, &y[j], &err[j]);
            size_t used = (size_t)(p.calls - before);
            par.stage = 1;
            gsl_monte_vegas_params_set(s, &par);
            gsl_monte_vegas_integrate(&fn, lo, hi, d, (n - used) / 5, rng, s, &y[j], &err[j]);
            gsl_monte_vegas_free(s);
        }
        cpu += thread_cpu() - t0;
    }
    r->name = gsl_names[method];
    finish(r, y, err, seeds, ig->reference, cpu, (double)p.calls);
    free(y);
    free(err);
    gsl_rng_free(rng);
}

/* An mcvar estimator through the harness (one thread); false when it does not
 * apply to ig. */
static bool run_mcvar(const char *spec, const mc_integrand *ig, size_t n, size_t seeds,
                      method_result *r)
{
    mc_estimator *est;
    mc_plan *plan;
    mc_error err;
    char why[256];
    if (mc_estimator_create(spec, &est, &err)) {
        fprintf(stderr, "bench_peers: %s\n", err.msg);
        exit(3);
    }
    if (mc_estimator_bind(est, ig, &plan, why, sizeof why) || !plan) {
        mc_estimator_free(est);
        return false;
    }
    double *y = malloc(seeds * sizeof *y), cpu;
    mc_counters counters;
    mc_cell_options opt = {.n = n, .replicates = seeds, .seed = 1, .threads = 1};
    if (mc_run_replicates(ig, est, plan, &opt, y, &counters, &cpu, &err)) {
        fprintf(stderr, "bench_peers: %s\n", err.msg);
        exit(3);
    }
    r->name = spec;
    finish(r, y, NULL, seeds, ig->reference, cpu, (double)counters.evals);
    free(y);
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    return true;
}

static size_t size_arg(int argc, char **argv, int i, const char *env, size_t def)
{
    const char *text = argc > i ? argv[i] : getenv(env);
    if (!text || !*text)
        return def;
    char *end;
    unsigned long long v = strtoull(text, &end, 10);
    if (*end || v < 2) {
        fprintf(stderr, "bench_peers: '%s' is not a whole number >= 2\n", text);
        exit(2);
    }
    return (size_t)v;
}

int main(int argc, char **argv)
{
    size_t n = size_arg(argc, argv, 1, "MCVAR_PEERS_N", (size_t)1 << 20);
    size_t seeds = size_arg(argc, argv, 2, "MCVAR_PEERS_SEEDS", 16);
    static const char *const families[] = {"genz-oscillatory", "genz-product-peak",
                                           "genz-corner-peak", "genz-gaussian",
                                           "genz-continuous",  "genz-discontinuous"};
    static const int dims[] = {2, 6};
    /* The first three are the estimators mcvar had before the adaptive ones. */
    /* vegas twice: its defaults, and a finer map with more uniform density,
     * which a discontinuity across the map's increments calls for (the
     * increment that straddles it, and those beyond it, cost less). */
    static const char *const ours[] = {"uniform", "stratified", "importance", "vegas",
                                       "vegas:increments=1024,uniform=0.03", "miser"};
    enum { OURS = 6, BEFORE = 3 };
    typedef struct row_summary {
        char spec[64];
        method_result best_before, best_after, best_gsl, gsl_vegas;
        double best_rmse; /* the lowest RMSE of mcvar's estimators */
    } row_summary;
    row_summary rows[12];
    size_t count = 0;

    printf("n = %zu evaluations per estimate, %zu seeds, one thread; efficiency 1/(MSE x CPU s)\n\n",
           n, seeds);
    printf("%-24s %-36s %12s %10s %12s %12s %6s\n", "integrand", "method", "rmse", "cpu_s",
           "efficiency", "evals", "calib");
    for (size_t f = 0; f < sizeof families / sizeof families[0]; f++)
        for (size_t k = 0; k < 2; k++) {
            row_summary *row = &rows[count++];
            snprintf(row->spec, sizeof row->spec, "%s:d=%d", families[f], dims[k]);
            mc_integrand *ig;
            mc_error err;
            if (mc_integrand_create(row->spec, &ig, &err)) {
                fprintf(stderr, "bench_peers: %s\n", err.msg);
                return 3;
            }
            method_result results[OURS + GSL_METHODS];
            bool have[OURS + GSL_METHODS] = {false};
            for (size_t e = 0; e < OURS; e++)
                have[e] = run_mcvar(ours[e], ig, n, seeds, &results[e]);
            for (int g = 0; g < GSL_METHODS; g++) {
                run_gsl(g, ig, n, seeds, &results[OURS + (size_t)g]);
                have[OURS + (size_t)g] = true;
            }
            row->best_before.efficiency = row->best_after.efficiency = 0.0;
            row->best_gsl.efficiency = 0.0;
            for (size_t e = 0; e < OURS + GSL_METHODS; e++) {
                if (!have[e])
                    continue;
                const method_result *r = &results[e];
                printf("%-24s %-36s %12.4g %10.4g %12.4g %12.0f %6.3g\n", row->spec, r->name,
                       r->rmse, r->cpu, r->efficiency, r->evals, r->calibration);
                method_result *best = e < BEFORE  ? &row->best_before
                                      : e < OURS ? &row->best_after
                                                 : &row->best_gsl;
                if (r->efficiency > best->efficiency)
                    *best = *r;
            }
            if (row->best_before.efficiency > row->best_after.efficiency)
                row->best_after = row->best_before;
            row->best_rmse = INFINITY;
            for (size_t e = 0; e < OURS; e++)
                if (have[e])
                    row->best_rmse = fmin(row->best_rmse, results[e].rmse);
            row->gsl_vegas = results[OURS + GSL_VEGAS];
            mc_integrand_free(ig);
            fflush(stdout);
        }

    printf("\n%-24s %-11s %-36s %-10s %10s %10s %11s %11s\n", "integrand", "best before",
           "best after", "best GSL", "before/GSL", "after/GSL", "best rmse", "GSL-V rmse");
    int wins = 0;
    for (size_t i = 0; i < count; i++) {
        const row_summary *r = &rows[i];
        double before = r->best_before.efficiency / r->best_gsl.efficiency;
        double after = r->best_after.efficiency / r->best_gsl.efficiency;
        wins += after >= 1.0;
        printf("%-24s %-11s %-36s %-10s %10.3g %10.3g %11.4g %11.4g\n", r->spec,
               r->best_before.name, r->best_after.name, r->best_gsl.name, before, after,
               r->best_rmse, r->gsl_vegas.rmse * sqrt(r->gsl_vegas.evals / (double)n));
    }
    printf("\nmcvar's best >= GSL's best in %d of %zu rows (target: all)\n", wins, count);
    return 0;
}
