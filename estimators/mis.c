/* mis.c: multiple importance sampling (Veach and Guibas 1995; Veach's thesis
 * ch. 9; Hanrahan, "Monte Carlo Integration", 2003, "Multiple Importance
 * Sampling"). Techniques i = 1..T take n_i
 * samples each (sum n_i = n) and
 *
 *   F = sum_i (1/n_i) sum_j w_i(x_ij) f(x_ij) / p_i(x_ij),
 *
 * unbiased whenever the weights sum to 1 wherever f != 0. With q_k = n_k p_k(x):
 *   balance  w_i = q_i / sum_k q_k                   (Hanrahan's)
 *   power    w_i = q_i^b / sum_k q_k^b               (b = beta, default 2)
 *   maximum  w_i = 1 if q_i is the largest, else 0   (ties share equally)
 *   cutoff   w_i = q_i / sum_{q_k >= a max q} q_k if q_i >= a max q, else 0
 * Veach's bound for the balance heuristic:
 *   V[F_balance] <= V[F_any] + (1/min_i n_i - 1/n) I^2.
 * n_i = floor(fraction_i n), the remainder going one each to the largest
 * fractional parts. The weights are computed on q / max q, so neither a huge
 * pdf nor beta overflows; an infinite pdf (a delta) takes all the weight.
 *
 * Under a sampler (sampler=) each technique's n_i samples are the n_i points
 * of a sequence of its own (outer numbers first, then the technique's dim_u),
 * randomized apart from the other techniques' in the order of the list. */
#include "estimators/estimator.h"
#include "estimators/mis.h"
#include "estimators/one_sample.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const heuristic_names[] = {"balance", "power", "maximum", "cutoff", NULL};

typedef struct mis_params {
    mc_mis_heuristic heuristic;
    double beta, alpha;
    char **techniques; /* NULL: the integrand's default list */
    size_t n_techniques;
    double *fractions; /* NULL: equal */
    size_t n_fractions;
} mis_params;

typedef struct mis_plan {
    mc_plan base;
    mc_mis_heuristic heuristic;
    double beta, alpha;
    int count;
    int technique[MC_MAX_TECHNIQUES];
    double fraction[MC_MAX_TECHNIQUES];
} mis_plan;

static const mc_param mis_params_doc[] = {
    {"heuristic", "name", "balance", "balance, power, maximum or cutoff"},
    {"techniques", "name[]", "integrand's", "the techniques to combine (the integrand's MIS default)"},
    {"fractions", "real[]", "equal", "share of the n samples per technique, summing to 1"},
    {"beta", "real", "2", "exponent of the power heuristic"},
    {"alpha", "real", "0.1", "cutoff of the cutoff heuristic, relative to the largest q"},
    MC_SAMPLER_PARAM,
    {NULL, NULL, NULL, NULL},
};

/* mc_mis_weight, inlined into the estimator's per-sample step. qmax by
 * comparison: the same value as fmax (a NaN q_k is passed over), without its
 * library call. */
static inline double mis_weight(mc_mis_heuristic heuristic, const double *q, int count, int i,
                                double beta, double alpha)
{
    double qmax = 0.0;
    int n_inf = 0;
    for (int k = 0; k < count; k++) {
        qmax = q[k] > qmax ? q[k] : qmax;
        n_inf += isinf(q[k]) && q[k] > 0;
    }
    if (!(q[i] > 0) || !(qmax > 0))
        return 0.0; /* covers q_i = 0 and NaN: this technique cannot make x */
    if (n_inf > 0)
        return isinf(q[i]) ? 1.0 / n_inf : 0.0;
    double sum = 0.0;
    switch (heuristic) {
    case MC_MIS_BALANCE:
        for (int k = 0; k < count; k++)
            sum += q[k] > 0 ? q[k] / qmax : 0.0;
        return (q[i] / qmax) / sum;
    case MC_MIS_POWER:
        for (int k = 0; k < count; k++)
            sum += q[k] > 0 ? pow(q[k] / qmax, beta) : 0.0;
        return pow(q[i] / qmax, beta) / sum;
    case MC_MIS_MAXIMUM: {
        int ties = 0;
        for (int k = 0; k < count; k++)
            ties += q[k] == qmax;
        return q[i] == qmax ? 1.0 / ties : 0.0;
    }
    case MC_MIS_CUTOFF: {
        double cut = alpha * qmax;
        if (q[i] < cut)
            return 0.0;
        for (int k = 0; k < count; k++)
            sum += q[k] >= cut ? q[k] / qmax : 0.0;
        return (q[i] / qmax) / sum;
    }
    }
    return 0.0;
}

double mc_mis_weight(mc_mis_heuristic heuristic, const double *q, int count, int i, double beta,
                     double alpha)
{
    return mis_weight(heuristic, q, count, i, beta, alpha);
}

void mc_mis_allocate(size_t n, const double *fraction, int count, size_t *n_i)
{
    size_t given = 0;
    double rest[MC_MAX_TECHNIQUES];
    for (int i = 0; i < count; i++) {
        double share = fraction[i] * (double)n;
        n_i[i] = (size_t)floor(share);
        rest[i] = share - (double)n_i[i];
        given += n_i[i];
    }
    while (given < n) { /* at most count rounds: each takes the largest remainder */
        int best = 0;
        for (int i = 1; i < count; i++)
            if (rest[i] > rest[best])
                best = i;
        n_i[best]++;
        rest[best] = -1.0;
        given++;
    }
}

static mc_status mis_create(const mc_spec *spec, mc_estimator *est, mc_error *err)
{
    const char *heuristic;
    mis_params *p = calloc(1, sizeof *p);
    est->params = p;
    char *const *names;
    size_t n_names = 0;
    mc_status s = mc_spec_word(spec, "heuristic", "balance", heuristic_names, &heuristic, err);
    if (!s)
        s = mc_spec_real(spec, "beta", 2.0, 0.0, 100.0, &p->beta, err);
    if (!s)
        s = mc_spec_real(spec, "alpha", 0.1, 0.0, 1.0, &p->alpha, err);
    if (!s)
        s = mc_spec_words(spec, "techniques", &names, &n_names, err);
    if (!s)
        s = mc_spec_real_list(spec, "fractions", 0.0, 1.0, &p->fractions, &p->n_fractions, err);
    if (s)
        return s;
    for (int h = 0; heuristic_names[h]; h++)
        if (!strcmp(heuristic, heuristic_names[h]))
            p->heuristic = (mc_mis_heuristic)h;
    if (n_names > MC_MAX_TECHNIQUES)
        return mc_error_set(err, MC_EUSAGE, "spec '%s': at most %d techniques", spec->text,
                            MC_MAX_TECHNIQUES);
    if (n_names) { /* n_techniques counts only names already copied: destroy frees them */
        p->techniques = calloc(n_names, sizeof *p->techniques);
        for (; p->n_techniques < n_names; p->n_techniques++)
            p->techniques[p->n_techniques] = strdup(names[p->n_techniques]);
    }
    if (p->n_fractions) {
        double total = 0.0;
        for (size_t i = 0; i < p->n_fractions; i++)
            total += p->fractions[i];
        if (fabs(total - 1.0) > 1e-9)
            return mc_error_set(err, MC_EUSAGE, "spec '%s': fractions sum to %g, not 1",
                                spec->text, total);
        if (p->n_techniques && p->n_fractions != p->n_techniques)
            return mc_error_set(err, MC_EUSAGE,
                                "spec '%s': %zu fractions for %zu techniques", spec->text,
                                p->n_fractions, p->n_techniques);
    }
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "mis:heuristic=%s", heuristic);
    if (p->heuristic == MC_MIS_POWER) {
        mc_strbuf_printf(&sb, ",beta=");
        mc_strbuf_real(&sb, p->beta);
    }
    if (p->heuristic == MC_MIS_CUTOFF) {
        mc_strbuf_printf(&sb, ",alpha=");
        mc_strbuf_real(&sb, p->alpha);
    }
    if (p->n_techniques) {
        mc_strbuf_printf(&sb, ",techniques=[");
        for (size_t i = 0; i < p->n_techniques; i++)
            mc_strbuf_printf(&sb, "%s%s", i ? "," : "", p->techniques[i]);
        mc_strbuf_printf(&sb, "]");
    }
    if (p->n_fractions) {
        mc_strbuf_printf(&sb, ",fractions=");
        mc_strbuf_reals(&sb, p->fractions, p->n_fractions, false);
    }
    est->canonical = mc_strbuf_take(&sb);
    return MC_OK;
}

static void mis_destroy(mc_estimator *est)
{
    mis_params *p = est->params;
    if (!p)
        return;
    for (size_t i = 0; i < p->n_techniques; i++)
        free(p->techniques[i]);
    free(p->techniques);
    free(p->fractions);
    free(p);
}

static mc_status mis_bind(const mc_estimator *est, const mc_integrand *ig, mc_plan **plan,
                          char *why, size_t why_size)
{
    const mis_params *p = est->params;
    mis_plan tmp = {.heuristic = p->heuristic, .beta = p->beta, .alpha = p->alpha};
    if (p->n_techniques) {
        for (size_t i = 0; i < p->n_techniques; i++) {
            int t = mc_resolve_technique(ig, p->techniques[i], why, why_size);
            if (t < 0)
                return MC_EUSAGE;
            tmp.technique[tmp.count++] = t;
        }
    } else if (ig->n_mis_default >= 2) {
        for (int i = 0; i < ig->n_mis_default; i++)
            tmp.technique[tmp.count++] = ig->mis_default[i];
    } else if (ig->n_techniques >= 2) {
        for (int i = 0; i < ig->n_techniques; i++)
            tmp.technique[tmp.count++] = i;
    }
    if (tmp.count < 2) {
        snprintf(why, why_size, "MIS needs two techniques");
        return MC_OK;
    }
    if (p->n_fractions && (int)p->n_fractions != tmp.count) {
        snprintf(why, why_size, "%zu fractions for %d techniques", p->n_fractions, tmp.count);
        return MC_EUSAGE;
    }
    for (int i = 0; i < tmp.count; i++)
        tmp.fraction[i] = p->n_fractions ? p->fractions[i] : 1.0 / tmp.count;
    if (!mc_techniques_cover(ig, tmp.technique, tmp.fraction, tmp.count, why, why_size))
        return MC_OK;

    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "mis:heuristic=%s", heuristic_names[p->heuristic]);
    if (p->heuristic == MC_MIS_POWER) {
        mc_strbuf_printf(&sb, ",beta=");
        mc_strbuf_real(&sb, p->beta);
    }
    if (p->heuristic == MC_MIS_CUTOFF) {
        mc_strbuf_printf(&sb, ",alpha=");
        mc_strbuf_real(&sb, p->alpha);
    }
    mc_strbuf_printf(&sb, ",techniques=[");
    for (int i = 0; i < tmp.count; i++)
        mc_strbuf_printf(&sb, "%s%s", i ? "," : "", ig->techniques[tmp.technique[i]].name);
    mc_strbuf_printf(&sb, "],fractions=");
    mc_strbuf_reals(&sb, tmp.fraction, (size_t)tmp.count, false);
    mis_plan *pl = (mis_plan *)mc_plan_alloc_sampled(sizeof *pl, sb.data, est);
    mc_strbuf_free(&sb);
    tmp.base = pl->base;
    *pl = tmp;
    mc_status s = MC_OK;
    for (int i = 0; i < pl->count && !s; i++)
        s = mc_one_sample_check(&pl->base, ig, pl->technique[i], why, why_size);
    if (s)
        mc_estimator_free_plan(&pl->base);
    else
        *plan = &pl->base;
    return s;
}

/* Add w f / p_i of one sample, its nv values f, to sums; tally a non-finite
 * one and offer its reported scalar to the tail (when there is one). */
static inline void add_weighted(const mc_integrand *ig, double w, double p_i, const double *f,
                                size_t nv, mc_run *run, double *sums)
{
    double value[MC_MAX_VALUES];
    bool bad = false;
    for (size_t v = 0; v < nv; v++) {
        value[v] = w * f[v] / p_i;
        bad = bad || !isfinite(value[v]);
        sums[v] += value[v];
    }
    run->counters.nonfinite += bad;
    if (run->tail) {
        double reported = mc_integrand_report(ig, value);
        mc_tail_add_values(run->tail, &reported, 1);
    }
}

/* Whether a sample of density p_i and values f[nv] adds anything: not when
 * the technique could not make it (p_i = 0: no 0/0) or f = 0 in every value,
 * whatever its weight. */
static inline bool adds_anything(double p_i, const double *f, size_t nv)
{
    bool zero = true;
    for (size_t v = 0; v < nv; v++)
        zero = zero && f[v] == 0.0;
    return p_i > 0 && !zero;
}

/* Add to sums[k] the sum over count samples of technique slot i of
 * w_i f / p_i, the samples' x, pdf and f already in the scratch buffers,
 * without an outer stage (ctx NULL). The other techniques' densities are
 * asked for only when some sample of the batch adds anything (adds_anything;
 * a pdf only reads x, none counts anything). */
static void weighted_sum(const mis_plan *pl, const mc_integrand *ig, int i, const size_t *n_i,
                         size_t count, double (*pdfs)[MC_BATCH], mc_run *run, double *sums)
{
    mc_scratch *s = run->scratch;
    size_t nv = (size_t)ig->n_values;
    bool adds[MC_BATCH], any = false;
    for (size_t j = 0; j < count; j++) {
        adds[j] = adds_anything(s->pdf[j], s->f + j * nv, nv);
        any = any || adds[j];
    }
    if (!any)
        return;
    for (int k = 0; k < pl->count; k++)
        if (k != i)
            ig->techniques[pl->technique[k]].pdf(ig, NULL, s->x, count, pdfs[k], &run->counters);
    for (size_t j = 0; j < count; j++) {
        if (!adds[j])
            continue;
        double p_i = s->pdf[j];
        double q[MC_MAX_TECHNIQUES];
        for (int k = 0; k < pl->count; k++)
            q[k] = (double)n_i[k] * (k == i ? p_i : pdfs[k][j]);
        double w = mis_weight(pl->heuristic, q, pl->count, i, pl->beta, pl->alpha);
        add_weighted(ig, w, p_i, s->f + j * nv, nv, run, sums);
    }
}

/* weighted_sum for the one sample of a row in its context ctx (point x,
 * density p_i, values f): the same sums, without the batch's arrays. */
static inline void weighted_one(const mis_plan *pl, const mc_integrand *ig, const void *ctx,
                                int i, const size_t *n_i, const double *x, double p_i,
                                const double *f, mc_run *run, double *sums)
{
    size_t nv = (size_t)ig->n_values;
    if (!adds_anything(p_i, f, nv))
        return;
    double q[MC_MAX_TECHNIQUES];
    for (int k = 0; k < pl->count; k++) {
        double p = p_i;
        if (k != i)
            ig->techniques[pl->technique[k]].pdf(ig, ctx, x, 1, &p, &run->counters);
        q[k] = (double)n_i[k] * p;
    }
    double w = mis_weight(pl->heuristic, q, pl->count, i, pl->beta, pl->alpha);
    add_weighted(ig, w, p_i, f, nv, run, sums);
}

/* The sums of one replicate: each technique's weighted sum, and the outer
 * stage's terms. */
typedef struct mis_sums {
    double sum[MC_MAX_TECHNIQUES][MC_MAX_VALUES], term[MC_MAX_VALUES];
} mis_sums;

/* Rows of the staged outer path (mis_draw), not yet run: each row's item,
 * replicate (its job in the group), technique and numbers, in s->u at their
 * technique's stride. */
typedef struct mis_rows {
    size_t count, used; /* rows (<= MC_MAX_OUTER_BATCH) and the numbers of s->u they take */
    uint64_t item[MC_MAX_OUTER_BATCH];
    size_t replicate[MC_MAX_OUTER_BATCH];
    int technique[MC_MAX_OUTER_BATCH];
    const double *u[MC_MAX_OUTER_BATCH];
} mis_rows;

/* The pending rows' outer stages in one call (a pixel's camera rays of every
 * technique, and of every replicate and pixel of the group, together), then
 * their inner samples (mc_run_inner_rows: a pixel's shadow rays together),
 * each row in its own context, weighed in row order into its replicate's
 * sums. */
static void mis_flush(const mis_plan *pl, const mc_integrand *ig, const size_t *n_i,
                      mis_rows *rows, mc_run *run, mis_sums *sums)
{
    size_t m = rows->count, d = (size_t)ig->d_outer, nv = (size_t)ig->n_values;
    if (m == 0)
        return;
    double outer[MC_MAX_OUTER_BATCH * MC_MAX_DIM_OUTER];
    int technique[MC_MAX_OUTER_BATCH];
    const double *inner[MC_MAX_OUTER_BATCH];
    for (size_t j = 0; j < m; j++) {
        memcpy(outer + j * d, rows->u[j], d * sizeof *outer);
        technique[j] = pl->technique[rows->technique[j]];
        inner[j] = rows->u[j] + d;
    }
    mc_outer_result results[MC_MAX_OUTER_BATCH];
    mc_run_outer_many(ig, run, rows->item, outer, d, m, results);
    mc_inner_rows made;
    mc_run_inner_rows(ig, run, results, m, technique, inner, &made);
    size_t n = 0;
    for (size_t j = 0; j < m; j++) {
        const mc_outer_result *r = &results[j];
        mis_sums *mine = &sums[rows->replicate[j]];
        for (size_t v = 0; v < nv; v++)
            mine->term[v] += r->term[v];
        if (r->inner_zero)
            continue;
        int i = rows->technique[j];
        weighted_one(pl, ig, made.ctx[n], i, n_i, run->scratch->x + n * (size_t)ig->dim_x,
                     made.pdf[n], made.f + n * nv, run, mine->sum[i]);
        n++;
    }
    rows->count = rows->used = 0;
}

/* With an outer stage that takes numbers (a pixel): the rows of replicate
 * `replicate` of item run->item (its run->rng seeded) are drawn exactly as
 * row by row (each technique's sampler made before its first row, its
 * numbers filled in blocks of MC_MAX_OUTER_BATCH rows from row 0), but their
 * outer stages wait in rows, to run across techniques, replicates and items
 * up to MC_MAX_OUTER_BATCH rows a call: at n = 16 under two techniques and four replicates one call of
 * 64 camera rays rather than eight of 8. Embree's cost per camera ray falls
 * steeply with the call's size (killeroo-simple, perf: about 115 ns a ray in
 * calls of 2, 42 in calls of 8, 25 in calls of 32). */
static void mis_draw(const mis_plan *pl, const mc_plan *plan, const mc_integrand *ig,
                     const size_t *n_i, mc_run *run, mis_rows *rows, mis_sums *sums,
                     size_t replicate)
{
    mc_scratch *s = run->scratch;
    mc_counters *c = &run->counters;
    for (int i = 0; i < pl->count; i++) {
        const mc_technique *tech = &ig->techniques[pl->technique[i]];
        mc_sampler *sampler =
            n_i[i] > 0 ? mc_one_sample_sampler(plan, ig, pl->technique[i], i, n_i[i], run) : NULL;
        size_t dims = (size_t)(ig->d_outer + tech->dim_u);
        for (size_t start = 0; start < n_i[i]; start += MC_MAX_OUTER_BATCH) {
            size_t m = n_i[i] - start < MC_MAX_OUTER_BATCH ? n_i[i] - start : MC_MAX_OUTER_BATCH;
            if (rows->count + m > MC_MAX_OUTER_BATCH)
                mis_flush(pl, ig, n_i, rows, run, sums);
            double *u = s->u + rows->used;
            mc_run_fill(run, sampler, start, m, dims, u);
            c->evals += m;
            c->outer += m;
            c->dims += m * dims;
            for (size_t j = 0; j < m; j++) {
                rows->item[rows->count] = run->item;
                rows->replicate[rows->count] = replicate;
                rows->technique[rows->count] = i;
                rows->u[rows->count++] = u + j * dims;
            }
            rows->used += m * dims;
        }
    }
}

/* F from one replicate's sums. */
static void mis_finish(const mis_plan *pl, const mc_integrand *ig, size_t n, const size_t *n_i,
                       const mis_sums *sums, double *out)
{
    size_t nv = (size_t)ig->n_values;
    double estimate[MC_MAX_VALUES] = {0};
    for (int i = 0; i < pl->count; i++)
        if (n_i[i] > 0)
            for (size_t v = 0; v < nv; v++)
                estimate[v] += sums->sum[i][v] / (double)n_i[i];
    for (size_t v = 0; v < nv; v++)
        out[v] = estimate[v] + sums->term[v] / (double)n;
}

static void mis_estimate(const mc_plan *plan, const mc_integrand *ig, size_t n, mc_run *run,
                         double *out)
{
    const mis_plan *pl = (const mis_plan *)plan;
    mc_scratch *s = run->scratch;
    mc_counters *c = &run->counters;
    size_t nv = (size_t)ig->n_values;
    size_t n_i[MC_MAX_TECHNIQUES];
    mc_mis_allocate(n, pl->fraction, pl->count, n_i);
    mis_sums sums = {0};
    if (ig->outer && ig->d_outer > 0) {
        mis_rows rows;
        rows.count = rows.used = 0; /* the rest is written before it is read */
        mis_draw(pl, plan, ig, n_i, run, &rows, &sums, 0);
        mis_flush(pl, ig, n_i, &rows, run, &sums);
        mis_finish(pl, ig, n, n_i, &sums, out);
        return;
    }
    double pdfs[MC_MAX_TECHNIQUES][MC_BATCH];
    for (int i = 0; i < pl->count; i++) {
        const mc_technique *tech = &ig->techniques[pl->technique[i]];
        double *sum = sums.sum[i];
        mc_sampler *sampler =
            n_i[i] > 0 ? mc_one_sample_sampler(plan, ig, pl->technique[i], i, n_i[i], run) : NULL;
        if (!ig->outer) {
            for (size_t start = 0; start < n_i[i]; start += MC_BATCH) {
                size_t count = n_i[i] - start < MC_BATCH ? n_i[i] - start : MC_BATCH;
                mc_run_fill(run, sampler, start, count, (size_t)tech->dim_u, s->u);
                c->evals += count;
                c->dims += count * (uint64_t)tech->dim_u;
                tech->sample(ig, NULL, s->u, count, s->x, s->pdf, c);
                ig->eval(ig, NULL, s->x, count, s->f, c);
                weighted_sum(pl, ig, i, n_i, count, pdfs, run, sum);
            }
            continue;
        }
        /* An outer stage that takes no numbers: made once per estimate
         * (mc_run_outer), then the rows one by one in its context. */
        size_t dims = (size_t)tech->dim_u;
        for (size_t j = 0; j < n_i[i]; j++) {
            mc_run_fill(run, sampler, j, 1, dims, s->u);
            c->evals += 1;
            c->outer += 1;
            c->dims += dims;
            mc_outer_result r = mc_run_outer(ig, run, s->u);
            for (size_t v = 0; v < nv; v++)
                sums.term[v] += r.term[v];
            const double *inner = s->u;
            mc_inner_rows made;
            mc_run_inner_rows(ig, run, &r, 1, &pl->technique[i], &inner, &made);
            if (made.count)
                weighted_one(pl, ig, made.ctx[0], i, n_i, s->x, made.pdf[0], made.f, run, sum);
        }
    }
    mis_finish(pl, ig, n, n_i, &sums, out);
}

/* A group of replicates under way (mc_run_replicate_groups): their rows,
 * pending, and their sums. */
typedef struct mis_group {
    const mis_plan *pl;
    const mc_integrand *ig;
    size_t n;
    size_t n_i[MC_MAX_TECHNIQUES];
    mis_rows rows;
    mis_sums sums[MC_MAX_OUTER_BATCH];
} mis_group;

static void mis_group_draw(void *state, mc_run *run, size_t k)
{
    mis_group *gr = state;
    memset(&gr->sums[k], 0, sizeof gr->sums[k]);
    mis_draw(gr->pl, &gr->pl->base, gr->ig, gr->n_i, run, &gr->rows, gr->sums, k);
}

static void mis_group_finish(void *state, mc_run *run, size_t g, double *out)
{
    mis_group *gr = state;
    size_t nv = (size_t)gr->ig->n_values;
    mis_flush(gr->pl, gr->ig, gr->n_i, &gr->rows, run, gr->sums);
    for (size_t k = 0; k < g; k++)
        mis_finish(gr->pl, gr->ig, gr->n, gr->n_i, &gr->sums[k], out + k * nv);
}

/* Replicates in groups, their rows' outer stages together (all techniques',
 * replicates' and items' camera rays in one block); each replicate is seeded,
 * and its rows drawn and weighed, as on its own, so its estimate is the one
 * mis_estimate gives it. */
static bool mis_estimate_replicates(const mc_plan *plan, const mc_integrand *ig, size_t n,
                                    mc_run *run, uint64_t cell_hash, const uint64_t *items,
                                    size_t n_items, uint64_t first, uint64_t count, double *out)
{
    /* Only what is read before it is written: the rows' counts (each
     * replicate's sums are cleared as it is drawn). Zeroing the whole group,
     * 19 KB, for every pixel took 4% of killeroo-simple's render (perf, spp 4
     * -m 2, memset called from here). */
    mis_group gr;
    gr.pl = (const mis_plan *)plan, gr.ig = ig, gr.n = n;
    gr.rows.count = gr.rows.used = 0;
    mc_mis_allocate(n, gr.pl->fraction, gr.pl->count, gr.n_i);
    return mc_run_replicate_groups(ig, n, run, cell_hash, items, n_items, first, count,
                                   mis_group_draw, mis_group_finish, &gr, out);
}

const mc_estimator_type mc_estimator_mis = {
    .name = "mis",
    .summary = "multiple importance sampling: balance, power, maximum or cutoff weights",
    .params = mis_params_doc,
    .create = mis_create,
    .bind = mis_bind,
    .estimate = mis_estimate,
    .estimate_replicates = mis_estimate_replicates,
    .destroy = mis_destroy,
    .variance_order = mc_variance_order_sampled,
    .takes_sampler = true,
};
