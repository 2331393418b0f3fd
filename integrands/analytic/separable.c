/* separable.c: a product f(x) g(y) split into the two stages of the model,
 *
 *   I = int_0^1 F(x) [ int_0^1 G(y) dy ] dx,   F(x) = 1 + x^2 (outer stage),
 *                                              G(y) = e^{b y}  (inner stage),
 *
 * the analytic stand-in for a pixel: the outer stage (d_outer = 1) fixes
 * F(x), stored in the context as a camera sample fixes its hit point, and the
 * inner stage integrates over y as shadow rays do. F varies little (relative
 * variance E[F^2]/E[F]^2 - 1 = 1/20) and G much (M(2b)/M(b)^2 - 1 = 0.66 at
 * b = 3), so most of the variance is in the inner stage and splitting (k inner
 * samples per outer one) pays for each outer sample k times.
 *
 * With M(beta) = int_0^1 e^{beta y} dy = expm1(beta)/beta (1 at beta = 0):
 *   I = (4/3) M(b),   E[F] = 4/3, E[F^2] = 1 + 2/3 + 1/5 = 28/15.
 * Techniques (the inner stage; second moments of the one-sample estimator
 * F(x) G(y)/p(y) over both stages, integrand.h):
 *   uniform       p = 1:                       E = (28/15) M(2b)
 *   exponential   p = e^{b y}/M(b), G/p = M(b): E = (28/15) M(b)^2
 * (the second samples G exactly, leaving only the outer variance).
 * Sampling the exponential: the CDF is expm1(b y)/expm1(b), so
 * y = log1p(u expm1(b))/b. Smooth in both primary dimensions: the stratified
 * order is -(1 + 2/2) = -2. Default b = 3. */
#include "integrands/analytic/analytic.h"
#include "integrands/analytic/analytic_common.h"

#include <math.h>
#include <stdlib.h>

typedef struct separable {
    double b;
    double norm; /* M(b) */
} separable;

static const mc_param separable_params[] = {
    {"b", "real", "3", "rate of the inner factor e^{b y}, in [-20, 20]"},
    {NULL, NULL, NULL, NULL},
};

/* M(beta) = int_0^1 e^{beta y} dy. */
static double exp_mean(double beta) { return beta == 0.0 ? 1.0 : expm1(beta) / beta; }

static mc_outer_result separable_outer(const mc_integrand *ig, uint64_t item, const double *u,
                                       void *ctx, mc_counters *counters)
{
    double x = u[0];
    *(double *)ctx = 1.0 + x * x;
    return (mc_outer_result){.term = {0.0}, .inner_zero = false};
}

static void separable_eval(const mc_integrand *ig, const void *ctx, const double *y, size_t count,
                           double *f, mc_counters *counters)
{
    const separable *p = ig->data;
    double outer = *(const double *)ctx;
    for (size_t i = 0; i < count; i++)
        f[i] = outer * exp(p->b * y[i]);
}

static void exponential_sample(const mc_integrand *ig, const void *ctx, const double *u,
                               size_t count, double *y, double *pdf, mc_counters *counters)
{
    const separable *p = ig->data;
    double scale = expm1(p->b);
    for (size_t i = 0; i < count; i++) {
        double v = p->b == 0.0 ? u[i] : log1p(u[i] * scale) / p->b;
        /* Rounding may land on 1; keep the sample in [0, 1). */
        y[i] = v < 1.0 ? v : nextafter(1.0, 0.0);
        pdf[i] = exp(p->b * y[i]) / p->norm;
    }
}

static void exponential_pdf(const mc_integrand *ig, const void *ctx, const double *y,
                            size_t count, double *pdf, mc_counters *counters)
{
    const separable *p = ig->data;
    for (size_t i = 0; i < count; i++)
        pdf[i] = y[i] >= 0.0 && y[i] < 1.0 ? exp(p->b * y[i]) / p->norm : 0.0;
}

static mc_status separable_create(const mc_spec *spec, mc_integrand *ig, mc_error *err)
{
    double b;
    mc_status s = mc_spec_real(spec, "b", 3.0, -20.0, 20.0, &b, err);
    if (s)
        return s;
    separable *p = malloc(sizeof *p);
    if (!p)
        return mc_error_set(err, MC_EIO, "out of memory");
    p->b = b;
    p->norm = exp_mean(b);
    ig->data = p;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "separable:b=");
    mc_strbuf_real(&sb, b);
    ig->canonical = mc_strbuf_take(&sb);

    ig->d_outer = 1;
    ig->ctx_size = sizeof(double);
    ig->outer = separable_outer;
    ig->domain = "unit-cube";
    ig->measure = 1.0;
    ig->dim_x = 1;
    ig->eval = separable_eval;
    ig->n_techniques = 2;
    ig->techniques[0] = mc_technique_unit_cube(1);
    ig->techniques[0].second_moment = 28.0 / 15.0 * exp_mean(2.0 * b);
    ig->techniques[1] = (mc_technique){
        .name = "exponential",
        .dim_u = 1,
        .sample = exponential_sample,
        .pdf = exponential_pdf,
        .second_moment = 28.0 / 15.0 * p->norm * p->norm,
    };
    mc_analytic_prefer_lowest_moment(ig);
    mc_analytic_set_reference(ig, 4.0 / 3.0 * p->norm);
    ig->stratified_slope = -2.0;
    return MC_OK;
}

static void separable_destroy(mc_integrand *ig) { free(ig->data); }

const mc_integrand_type mc_integrand_separable = {
    .name = "separable",
    .summary = "(1 + x^2) e^{b y}: x in the outer stage, y inner (for splitting)",
    .params = separable_params,
    .create = separable_create,
    .destroy = separable_destroy,
};
