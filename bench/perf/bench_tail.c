/* bench_tail.c: what the tail diagnostic costs (core/pareto.h; the generalized
 * Pareto fit of Zhang and Stephens, Technometrics 2009, as Pareto-smoothed
 * importance sampling uses it: Vehtari, Simpson, Gelman, Yao and Gabry, JMLR
 * 2024). Two ratios, each against a baseline measured in the same run, one
 * thread, thread CPU time (the machine may be shared), the best of several
 * repetitions:
 * (a) feeding 2^24 values to a keeper of the PSIS tail length (3 sqrt(S) + 1)
 *     beside summing them, both in batches of MC_BATCH as the estimators do,
 *     and the fit itself: (30 + sqrt(L)) L logarithms for a tail of L, which
 *     grows as S^(3/4), so its share falls as cells grow;
 * (b) a whole cell of `uniform` on poly:k=2 and inverse-power:p=0.4
 *     (n = 2^20, M = 8) through mc_run_cell, which keeps the tail and fits
 *     k-hat, beside mc_run_replicates, which keeps none. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bench/harness/driver.h"
#include "core/pareto.h"
#include "core/rng.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

enum { S = 1 << 24, REPEAT = 5, N = 1 << 20, M = 8 };

static volatile double sink;

static void feed(void)
{
    double *v = malloc(S * sizeof *v);
    mc_rng r;
    mc_rng_seed(&r, 1);
    for (size_t i = 0; i < S; i++)
        v[i] = pow(1.0 - mc_rng_double(&r), -0.4);
    double best_sum = INFINITY, best_keep = INFINITY, best_fit = INFINITY;
    for (int k = 0; k < REPEAT; k++) {
        double t0 = now(), sum = 0.0;
        for (size_t i = 0; i < S; i += MC_BATCH)
            for (size_t j = i; j < i + MC_BATCH; j++)
                sum += v[j];
        double t1 = now();
        mc_tail tail;
        mc_tail_init(&tail, mc_pareto_tail_length(S) + 1);
        for (size_t i = 0; i < S; i += MC_BATCH)
            mc_tail_add_values(&tail, v + i, MC_BATCH);
        double t2 = now();
        sink = sum + mc_tail_pareto_k(&tail);
        double t3 = now();
        mc_tail_free(&tail);
        best_sum = fmin(best_sum, t1 - t0);
        best_keep = fmin(best_keep, t2 - t1);
        best_fit = fmin(best_fit, t3 - t2);
    }
    printf("%-30s %10.3fns %10.3fns %10.2f\n", "keeper vs sum, per value", 1e9 * best_keep / S,
           1e9 * best_sum / S, best_keep / best_sum);
    printf("%-30s %10.3fns %10.3fns %10.2f\n", "k-hat fit vs sum, per value", 1e9 * best_fit / S,
           1e9 * best_sum / S, best_fit / best_sum);
    free(v);
}

static void cell(const char *spec)
{
    mc_integrand *ig = NULL;
    mc_estimator *est = NULL;
    mc_plan *plan = NULL;
    mc_error err;
    char why[256];
    if (mc_integrand_create(spec, &ig, &err) || mc_estimator_create("uniform", &est, &err) ||
        mc_estimator_bind(est, ig, &plan, why, sizeof why) || !plan) {
        fprintf(stderr, "%s: cannot build the cell\n", spec);
        exit(1);
    }
    mc_cell_options opt = {.n = N, .replicates = M, .seed = 1, .threads = 1};
    double out[M], best_plain = INFINITY, best_cell = INFINITY;
    for (int k = 0; k < REPEAT; k++) {
        double t0 = now();
        mc_run_replicates(ig, est, plan, &opt, out, NULL, NULL, &err);
        double t1 = now();
        mc_row row;
        mc_run_cell(ig, est, plan, &opt, &row, &err);
        double t2 = now();
        sink = out[0] + row.pareto_k;
        mc_row_free(&row);
        best_plain = fmin(best_plain, t1 - t0);
        best_cell = fmin(best_cell, t2 - t1);
    }
    double samples = (double)N * M;
    printf("%-30s %10.3fns %10.3fns %10.2f\n", spec, 1e9 * best_cell / samples,
           1e9 * best_plain / samples, best_cell / best_plain);
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
}

int main(void)
{
    printf("%-30s %12s %12s %10s\n", "case", "with tail", "without", "ratio");
    feed();
    cell("poly:k=2");
    cell("inverse-power:p=0.4");
    return 0;
}
