/* vegas_map.c: the separable adaptive map of VEGAS (Lepage, J. Comput. Phys.
 * 1978 and 2021); the maths is in vegas_map.h. */
#include "estimators/vegas_map.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The largest double below 1: samples stay in [0, 1). */
static const double below_one = 0x1.fffffffffffffp-1;

bool mc_vegas_map_init(mc_vegas_map *map, int dim, int increments)
{
    size_t n = (size_t)increments;
    map->dim = dim;
    map->increments = increments;
    map->edges = malloc((size_t)dim * (n + 1) * sizeof *map->edges);
    map->weights = calloc((size_t)dim * n, sizeof *map->weights);
    map->work = malloc(2 * (n + 1) * sizeof *map->work);
    if (!map->edges || !map->weights || !map->work) {
        mc_vegas_map_free(map);
        return false;
    }
    for (int a = 0; a < dim; a++)
        for (size_t i = 0; i <= n; i++)
            map->edges[(size_t)a * (n + 1) + i] = (double)i / (double)n;
    return true;
}

void mc_vegas_map_free(mc_vegas_map *map)
{
    free(map->edges);
    free(map->weights);
    free(map->work);
    map->edges = map->weights = map->work = NULL;
}

double mc_vegas_map_sample(const mc_vegas_map *map, const double *y, double *x, int *inc)
{
    const int n = map->increments;
    double jacobian = 1.0;
    for (int a = 0; a < map->dim; a++) {
        const double *e = map->edges + (size_t)a * (size_t)(n + 1);
        double t = y[a] * n;
        int i = (int)t;
        if (i >= n) /* y rounds up to 1 only by accident of the caller's arithmetic */
            i = n - 1;
        double width = e[i + 1] - e[i];
        double v = e[i] + (t - i) * width;
        x[a] = v < 1.0 ? v : below_one;
        jacobian *= n * width;
        if (inc)
            inc[a] = i;
    }
    return jacobian;
}

/* The increment of axis edges e[0..n] holding v: e[i] <= v < e[i+1]. */
static int find_increment(const double *e, int n, double v)
{
    int lo = 0, hi = n; /* e[lo] <= v < e[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (e[mid] <= v)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

double mc_vegas_map_pdf(const mc_vegas_map *map, const double *x)
{
    const int n = map->increments;
    double pdf = 1.0;
    for (int a = 0; a < map->dim; a++) {
        const double *e = map->edges + (size_t)a * (size_t)(n + 1);
        int i = find_increment(e, n, x[a]);
        pdf /= n * (e[i + 1] - e[i]);
    }
    return pdf;
}

void mc_vegas_map_invert(const mc_vegas_map *map, const double *x, double *y)
{
    const int n = map->increments;
    for (int a = 0; a < map->dim; a++) {
        const double *e = map->edges + (size_t)a * (size_t)(n + 1);
        int i = find_increment(e, n, x[a]);
        y[a] = (i + (x[a] - e[i]) / (e[i + 1] - e[i])) / n;
    }
}

void mc_vegas_map_add(mc_vegas_map *map, const int *inc, double w)
{
    for (int a = 0; a < map->dim; a++)
        map->weights[(size_t)a * (size_t)map->increments + (size_t)inc[a]] += w;
}

/* One axis: d[0..n) the weights, e[0..n] the edges, rewritten in place. */
static void refine_axis(double *d, double *e, int n, double alpha, double uniform_share,
                        double *work, double *adapted)
{
    double sum = 0.0;
    for (int i = 0; i < n; i++)
        sum += d[i];
    if (!(sum > 0.0) || !isfinite(sum) || n < 2)
        return;
    /* Smoothing: neighbours weigh 1/8 each, the ends keep 7/8 of themselves
     * (the sum is unchanged). */
    double *smooth = work;
    smooth[0] = (7.0 * d[0] + d[1]) / 8.0;
    smooth[n - 1] = (d[n - 2] + 7.0 * d[n - 1]) / 8.0;
    for (int i = 1; i < n - 1; i++)
        smooth[i] = (d[i - 1] + 6.0 * d[i] + d[i + 1]) / 8.0;
    /* Damping: r -> ((1 - r) / ln(1/r))^alpha, 0 at r = 0, tending to 1 as r -> 1. */
    double total = 0.0;
    for (int i = 0; i < n; i++) {
        double r = smooth[i] / sum;
        double v = 0.0;
        if (r >= 1.0)
            v = 1.0;
        else if (r > 0.0)
            v = pow((1.0 - r) / -log(r), alpha);
        smooth[i] = v;
        total += v;
    }
    /* The adapted edges: equal shares of the damped weight, linear inside the
     * old increments (an increment of weight 0 gets no new edge). */
    double share = total / n, acc = 0.0;
    int i = 0;
    adapted[0] = 0.0;
    for (int k = 1; k < n; k++) {
        double target = k * share;
        while (i < n - 1 && acc + smooth[i] < target) {
            acc += smooth[i];
            i++;
        }
        double frac = smooth[i] > 0 ? fmin(1.0, fmax(0.0, (target - acc) / smooth[i])) : 1.0;
        adapted[k] = e[i] + frac * (e[i + 1] - e[i]);
    }
    adapted[n] = 1.0;
    /* The mixture with the uniform density: F(x) = (1 - s) F_a(x) + s x, with F_a
     * the adapted distribution function (k/n at adapted[k], linear between).
     * F is linear between the adapted edges too, with F(adapted[j]) = cdf[j];
     * the new edges are its inverse at k/n. */
    double *cdf = work;
    for (int j = 0; j <= n; j++)
        cdf[j] = (1.0 - uniform_share) * j / n + uniform_share * adapted[j];
    int j = 0;
    for (int k = 1; k < n; k++) {
        double target = (double)k / n;
        while (j < n - 1 && cdf[j + 1] <= target)
            j++;
        double frac = fmin(1.0, fmax(0.0, (target - cdf[j]) / (cdf[j + 1] - cdf[j])));
        e[k] = adapted[j] + frac * (adapted[j + 1] - adapted[j]);
    }
    e[0] = 0.0;
    e[n] = 1.0;
}

void mc_vegas_map_refine(mc_vegas_map *map, double alpha, double uniform_share)
{
    const int n = map->increments;
    for (int a = 0; a < map->dim; a++) {
        double *d = map->weights + (size_t)a * (size_t)n;
        if (alpha > 0)
            refine_axis(d, map->edges + (size_t)a * (size_t)(n + 1), n, alpha, uniform_share,
                        map->work, map->work + n + 1);
        memset(d, 0, (size_t)n * sizeof *d);
    }
}
