/* genz_corner_peak.c: Genz's corner-peak family on [0,1]^d (Genz 1984),
 *
 *   f(x) = (1 + sum_i a_i x_i)^-(d+1),  a_i >= 0,
 *
 * and the moments E[(1 + a.x)^-m] behind its integral (m = d + 1) and second
 * moment (m = 2d + 2).
 *
 * The vertex sum. Integrating (c + a x)^-n over x in [0,1] gives
 * [c^-(n-1) - (c + a)^-(n-1)] / ((n-1) a); doing it for L coordinates b_j,
 *   G_n = E[(1 + b.x)^-n] = Gamma(n-L)/(Gamma(n) prod b_j)
 *                           * sum_{v in {0,1}^L} (-1)^|v| (1 + b.v)^-(n-L).
 * The sum is an L-th order difference: when the b_j are small its terms are
 * O(1) while the result is O(prod b_j), so it cancels catastrophically (at
 * d = 10, a_i = 0.01, double loses every digit). Two remedies combined:
 *
 * 1. The sum runs in __float128 (113-bit mantissa; long double where the
 *    compiler has no __float128), with a bound on its rounding error.
 * 2. Coordinates with small a_i are not differenced at all. Sort a ascending
 *    and move the smallest into a "small" set while their sum sigma stays
 *    <= 1/4; with S_s = sum over the small set and c = 1 + S_L >= 1,
 *      (c + S_s)^-m = sum_k (-1)^k C(m+k-1, k) S_s^k c^-(m+k)   (S_s < 1 <= c),
 *    so by independence
 *      E[(1 + a.x)^-m] = sum_k (-1)^k (m)_k nu_k G_{m+k},
 *    with (m)_k the rising factorial and nu_k = E[S_s^k]/k!, built by
 *    convolving the scaled moments a^j/(j+1)! of each small coordinate (all
 *    terms positive). The terms are bounded by C(m+k-1,k) sigma^k G_m, and the
 *    result is >= (1 + sigma)^-m G_m, which bounds the truncation; G_{m+k} is
 *    the vertex sum over the large coordinates only, whose a_i are not small.
 * All-small a is the pure series; all-large a the pure vertex sum.
 *
 * tests/test_integrands.c checks both moments against an independent
 * computation, the Laplace form (1 + t)^-m = Gamma(m)^-1 int_0^inf s^(m-1)
 * e^-(1+t)s ds, i.e. E = Gamma(m)^-1 int s^(m-1) e^-s prod (1 - e^-a_i s)/(a_i s) ds
 * by GSL quadrature, and shows the naive double vertex sum failing.
 * Default a = 1. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <assert.h>
#include <float.h>
#include <math.h>

#if defined(__SIZEOF_FLOAT128__)
typedef __float128 wide;
#define WIDE_EPS 0x1p-112
#else
typedef long double wide;
#define WIDE_EPS ((double)LDBL_EPSILON)
#endif

enum { MAX_TERMS = 512 };
#define SMALL_BUDGET 0.25
/* The largest relative error bound accepted for an exact reference. */
#define MAX_REL_ERR 1e-14

static const mc_param corner_peak_params[] =
    MC_GENZ_PARAMS("1", "slope per coordinate, each in [0, 1000] (0 leaves x_i out)");

static void corner_peak_eval(const mc_integrand *ig, const void *ctx, const double *x,
                             size_t count, double *f, mc_counters *counters)
{
    const mc_genz *g = ig->data;
    for (size_t i = 0; i < count; i++) {
        const double *xi = x + i * (size_t)g->d;
        double t = 1.0;
        for (int j = 0; j < g->d; j++)
            t += g->a[j] * xi[j];
        double r = 1.0 / t, p = r;
        for (int j = 0; j < g->d; j++)
            p *= r;
        f[i] = p;
    }
}

static wide wide_abs(wide x) { return x < 0 ? -x : x; }

double mc_genz_corner_moment(const double *a, int d, int m, double *rel_err)
{
    assert(d >= 1 && d <= MC_GENZ_MAX_D && m >= d + 1);

    /* Split the coordinates: the smallest (sum <= SMALL_BUDGET) go to the series. */
    double sorted[MC_GENZ_MAX_D];
    for (int i = 0; i < d; i++) {
        int j = i;
        for (; j > 0 && sorted[j - 1] > a[i]; j--)
            sorted[j] = sorted[j - 1];
        sorted[j] = a[i];
    }
    double small[MC_GENZ_MAX_D], large[MC_GENZ_MAX_D];
    int ns = 0, nl = 0;
    double sigma = 0.0;
    for (int i = 0; i < d; i++) {
        assert(sorted[i] >= 0.0);
        if (sigma + sorted[i] <= SMALL_BUDGET) {
            small[ns++] = sorted[i];
            sigma += sorted[i];
        } else {
            large[nl++] = sorted[i];
        }
    }

    /* Terms of the series: enough that the tail bound, times (1 + sigma)^m for
     * the relative form, is below WIDE_EPS. B_k = C(m+k-1, k) sigma^k. */
    int terms = 1;
    double trunc = 0.0;
    if (sigma > 0.0) {
        double growth = pow(1.0 + sigma, m);
        double b = 1.0;
        for (int k = 0;; k++) {
            double ratio = sigma * (double)(m + k) / (double)(k + 1); /* B_{k+1}/B_k */
            double next = b * ratio;
            /* The ratio falls with k, so past a ratio < 1 the B's fall at least
             * geometrically by it. */
            double tail = ratio < 1.0 ? next / (1.0 - ratio) * growth : HUGE_VAL;
            if (tail < WIDE_EPS || k + 1 >= MAX_TERMS) {
                terms = k + 1;
                trunc = tail;
                break;
            }
            b = next;
        }
    }

    /* nu_k = E[S_s^k]/k!: convolve (a^j/(j+1)!)_j of each small coordinate. */
    wide nu[MAX_TERMS], next_nu[MAX_TERMS], unit[MAX_TERMS];
    for (int k = 0; k < terms; k++)
        nu[k] = k == 0 ? 1 : 0;
    for (int s = 0; s < ns; s++) {
        unit[0] = 1;
        for (int j = 1; j < terms; j++)
            unit[j] = unit[j - 1] * (wide)small[s] / (wide)(j + 1);
        for (int k = 0; k < terms; k++) {
            wide acc = 0;
            for (int j = 0; j <= k; j++)
                acc += nu[k - j] * unit[j];
            next_nu[k] = acc;
        }
        for (int k = 0; k < terms; k++)
            nu[k] = next_nu[k];
    }

    /* Vertices of the large coordinates: 1/(1 + b.v), the sign (-1)^|v|, and
     * the running power (1 + b.v)^-(n - L), starting at n = m. */
    enum { MAX_VERTICES = 1 << MC_GENZ_MAX_D };
    wide recip[MAX_VERTICES], power[MAX_VERTICES];
    bool odd[MAX_VERTICES];
    int nv = 1 << nl;
    for (int v = 0; v < nv; v++) {
        wide t = 1;
        bool parity = false;
        for (int j = 0; j < nl; j++)
            if (v & (1 << j)) {
                t += (wide)large[j];
                parity = !parity;
            }
        recip[v] = 1 / t;
        odd[v] = parity;
        power[v] = 1;
        for (int e = 0; e < m - nl; e++)
            power[v] *= recip[v];
    }
    /* coef_n = Gamma(n - L)/(Gamma(n) prod b) = 1/((n-1)(n-2)...(n-L) prod b). */
    wide coef = 1;
    for (int j = 0; j < nl; j++)
        coef /= (wide)(m - 1 - j) * (wide)large[j];

    wide sum = 0, weighted_abs = 0, abs_terms = 0, rising = 1;
    for (int k = 0; k < terms; k++) {
        int n = m + k;
        wide signed_sum = 0, abs_sum = 0;
        for (int v = 0; v < nv; v++) {
            signed_sum += odd[v] ? -power[v] : power[v];
            abs_sum += power[v];
        }
        wide weight = rising * nu[k];
        wide term = weight * coef * signed_sum;
        sum += k % 2 ? -term : term;
        abs_terms += wide_abs(term);
        /* A vertex power carries <= n roundings, the sum nv more. */
        weighted_abs += weight * coef * abs_sum * (wide)(n + nv + 4);

        rising *= (wide)(m + k);
        coef *= (wide)(n - nl) / (wide)n;
        for (int v = 0; v < nv; v++)
            power[v] *= recip[v];
    }
    double result = (double)sum;
    double bound = WIDE_EPS * (double)(weighted_abs + (wide)(terms * (ns + 4)) * abs_terms);
    *rel_err = (bound + trunc * fabs(result)) / fabs(result);
    return result;
}

static mc_status corner_peak_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    static const mc_genz_family family = {1.0, 0.0, 1e3, corner_peak_eval};
    mc_status s = mc_genz_create(spec, ig, &family, err);
    if (s)
        return s;
    const mc_genz *g = ig->data;
    double err1, err2;
    double integral = mc_genz_corner_moment(g->a, g->d, g->d + 1, &err1);
    double second = mc_genz_corner_moment(g->a, g->d, 2 * g->d + 2, &err2);
    if (!(err1 <= MAX_REL_ERR && err2 <= MAX_REL_ERR)) {
        mc_error_set(err, MC_EUSAGE,
                     "integrand '%s': no exact reference for this a (relative error bound "
                     "%.1e > %.0e)",
                     ig->canonical, fmax(err1, err2), MAX_REL_ERR);
        return mc_analytic_fail(ig, MC_EUSAGE);
    }
    mc_analytic_set_reference(ig, integral);
    ig->techniques[0].second_moment = second;
    return MC_OK;
}

const mc_integrand_type mc_integrand_genz_corner_peak = {
    .name = "genz-corner-peak",
    .summary = "Genz corner peak (1 + sum a_i x_i)^-(d+1) on [0,1]^d",
    .params = corner_peak_params,
    .create = corner_peak_create,
    .destroy = mc_genz_destroy,
};
