/* bench_quantile.c: what a sample quantile costs by selection
 * (core/stats.h, mc_select_quantile: Hoare, "Algorithm 65: Find", 1961, with
 * Musser's introselect budget, "Introspective sorting and selection
 * algorithms", 1997) against the full sort it replaced (qsort, then the order
 * statistic at floor(p (n - 1))).
 *
 * The array is a render summary's: N = 3 x 700 x 700 relative errors, here
 * |z| / (1 + u) for a standard normal z (Box and Muller, "A note on the
 * generation of random normal deviates", 1958) and a uniform u, so that ties
 * are rare as they are in a render, and an organ pipe 0, 1, ..., N/2, ..., 1
 * (the input that defeats a median-of-three pivot, so the budget is spent).
 * Each quantile of the summary (0.5 and 0.99) is taken of a fresh copy;
 * each way runs REPEATS times and keeps its fastest run (thread CPU time),
 * so that a busy machine disturbs the ratio as little as possible. The two
 * ways must agree on every value, or the benchmark fails. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/rng.h"
#include "core/stats.h"

enum { N = 3 * 700 * 700, REPEATS = 5 };

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The fastest of REPEATS runs of the median and the 0.99 quantile of in,
 * by selection (select) or by sort, each of a fresh copy in work; the two
 * values go to q[0..2). */
static double run(const double *in, double *work, int select, double q[2])
{
    const double ps[2] = {0.5, 0.99};
    double best = INFINITY;
    for (int r = 0; r < REPEATS; r++) {
        double t = 0.0;
        for (int k = 0; k < 2; k++) {
            memcpy(work, in, N * sizeof *in);
            double t0 = cpu_seconds();
            if (select) {
                q[k] = mc_select_quantile(work, N, ps[k]);
            } else {
                qsort(work, N, sizeof *work, by_double);
                q[k] = work[(size_t)floor(ps[k] * (N - 1))];
            }
            t += cpu_seconds() - t0;
        }
        best = fmin(best, t);
    }
    return best;
}

int main(void)
{
    double *in = malloc(N * sizeof *in), *work = malloc(N * sizeof *work);
    if (!in || !work)
        return 1;
    mc_rng rng;
    mc_rng_seed(&rng, 1);
    int failed = 0;
    for (int input = 0; input < 2; input++) {
        for (size_t i = 0; i < N; i++) {
            double u1 = 1.0 - mc_rng_double(&rng), u2 = mc_rng_double(&rng);
            double z = sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
            in[i] = input == 0 ? fabs(z) / (1.0 + mc_rng_double(&rng))
                               : (double)(i < N / 2 ? i : N - i);
        }
        double qs[2], qq[2];
        double t_sort = run(in, work, 0, qq), t_select = run(in, work, 1, qs);
        int agree = qs[0] == qq[0] && qs[1] == qq[1];
        failed |= !agree;
        printf("%-18s N %d, median and 0.99: sort %.4f s, select %.4f s, sort/select %.1f "
               "(values %s)\n",
               input == 0 ? "relative errors" : "organ pipe", N, t_sort, t_select,
               t_sort / t_select, agree ? "agree" : "DIFFER");
    }
    free(in);
    free(work);
    return failed;
}
