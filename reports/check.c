/* check.c: the tests of `mcvar check` and `mcvar bounds` (check.h).
 *
 * Statistical design.
 *
 * Tests per bound, by the baseline cell's tail class (core/pareto.h: k-hat of
 * the generalized Pareto fit to the cell's largest |f/p|). For the light class
 * (k-hat < 1/4, a finite fourth moment) S^2 is tested as follows.
 * Each replicate estimate Y_j is a mean of n samples, so for
 * moderate n it is close to normal and S^2 of M replicates is close to
 * sigma^2 chi2_{M-1} / (M-1). Heavy-tailed estimates spread S^2 further:
 * Var(S^2) = sigma^4 (2 / (M-1) + kappa / M), kappa the excess kurtosis of Y.
 * The tests match that variance with nu = 2 / (2 / (M-1) + max(kappa, 0) / M)
 * degrees of freedom (a Satterthwaite-type moment match, Box 1953), with kappa
 * taken from the large-M baseline (the bounds file's kurtosis column; 0 when
 * not given, which gives nu = M - 1, the exact normal theory).
 *  - variance: H0 sigma^2 <= bound. T = nu S^2 / bound fails when
 *    T > chi2_{1-a}(nu) (one-sided: only a variance above the bound fails).
 *  - bias (light variance rows with a reference): t = bias / bias_stderr fails
 *    when |t| > t_{1-a/2}(nu), nu = M - 1, or Welch and Satterthwaite's
 *    (bias_dof) when the reference has its own standard error.
 *  - heavy and infinite classes: S^2 has no finite variance (heavy) or
 *    estimates nothing (infinite), and no chi-square or moment-matched law
 *    holds for it at M = 64: over 692 seeds of inverse-power:p=0.4 the S^2
 *    test alarmed at 2.3% for a stated 1%. These rows are gated on their tail
 *    instead (tail_test): k-hat must not grow beyond the baseline's by more
 *    than its standard error allows. The tail test does not see a change of
 *    scale, so its power against a 2x variance with an unchanged shape is its
 *    false-alarm rate; it sees a tail that got heavier. Their bias is not
 *    tested (bias_tested).
 *  - ordering "A <= B": F = S_A^2 / S_B^2 fails when F > F_{1-a}(nu_A, nu_B).
 *    At equality the false-alarm rate is a; when A is truly better, less.
 *  - nonfinite == 0 for every cell named. This one is not statistical: a NaN
 *    is a bug, so it fails at once and is not rescued by a re-run.
 *
 * The family. The m statistical tests of one check (one per variance row, one
 * per light variance row whose row has a reference, one per ordering) share a
 * family-wise false-alarm rate alpha (MC_CHECK_ALPHA = 0.01 unless --alpha) by
 * Sidak's correction: each test is at level s = 1 - (1 - alpha)^(1/m), so that
 * on an unchanged build with exact bounds P(any test fails) = alpha when the
 * tests are independent (Sidak 1967). Tests of different cells are; the
 * variance and bias tests of one cell are too for normal replicates (S^2 and
 * the mean are independent); an ordering shares its cells with their variance
 * tests, so there the rate is approximate.
 *
 * The double run (`mcvar check` without a sweep). The cells of a bound that
 * fails are run again on a fresh block of seeds (independent of the first),
 * and a test fails only if it fails on both runs. With each run at level a,
 * P(false alarm of a test) = a^2, so the per-run level is a = sqrt(s): at
 * alpha = 0.01 and m = 100, s = 1.0e-4 and a = 0.01, a hundred times the power
 * of a single run at level s, at the same family-wise rate alpha. Judging a
 * sweep file as it stands there is one run, at level s.
 *
 * Headroom and power. `mcvar bounds` writes bound = h S^2_baseline. The
 * headroom h >= 1 covers the baseline's own error (relative standard error
 * sqrt(2 / (M_b - 1) + kappa / M_b), 1.1% at M_b = 16384): with h at least
 * 1 + 3 of those, an unchanged build's false-alarm rate stays at or below
 * alpha. A variance that grows by a factor r fails a row with probability
 * P(chi2_nu > h chi2_{1-a}(nu) / r): the row fails half the time at
 * r50 = h chi2_{1-a}(nu) / chi2_{0.5}(nu). For reports/bounds/quick.csv
 * (h = 1.05, M = 64 so nu = 63, m = 179 tests) judging a sweep, s = 5.6e-5 and
 * r50 = 1.95: a 2x inflation fails each row with probability 0.55, so the
 * check of all 71 variance rows fails with certainty; the double run has
 * a = 7.5e-3, r50 = 1.58, and a 2x inflation fails each run of a row with
 * probability 0.90 (both runs: 0.81). A larger M shrinks r50 toward h.
 *
 * Zero variance. A baseline cell whose variance is zero to rounding
 * (reports/analysis.h, mc_row_zero_variance) gets rounding's floor
 * (1e-13 |I|)^2 as its bound, so it must stay zero-variance; its bias is then
 * held to |bias| <= MC_ZERO_BIAS |I| exactly (no t statistic exists), a
 * deterministic test outside the family.
 */
#include "reports/check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/pareto.h"
#include "core/spec.h"
#include "core/stats.h"
#include "reports/analysis.h"

/* An ordering needs two variances the F-test can trust. */
static bool baseline_usable(const mc_row *row)
{
    return isfinite(row->variance) && row->variance > 0.0 && !mc_row_zero_variance(row) &&
           !row->variance_unreliable && mc_tail_class_of(row->pareto_k) == MC_TAIL_LIGHT;
}

static double finite_or_zero(double x) { return isfinite(x) ? x : 0.0; }

mc_status mc_bounds_from_rows(const mc_row *rows, size_t count, const mc_bounds_options *opt,
                              mc_bounds *out, size_t classes[3], mc_error *err)
{
    *out = (mc_bounds){0};
    if (classes)
        classes[0] = classes[1] = classes[2] = 0;
    if (!(opt->headroom > 0.0) || !isfinite(opt->headroom))
        return mc_error_set(err, MC_EUSAGE, "the headroom must be a finite number > 0");
    if (opt->replicates < 2)
        return mc_error_set(err, MC_EUSAGE, "the bounds' replicates must be at least 2");
    mc_status s = MC_OK;
    for (size_t i = 0; i < count && !s; i++) {
        const mc_row *row = &rows[i];
        bool zero = mc_row_zero_variance(row);
        if (!zero && !(isfinite(row->variance) && row->variance > 0.0)) {
            s = mc_error_set(err, MC_EUSAGE,
                             "%s on %s at n = %llu: the baseline's variance is %g (nonfinite "
                             "samples: %llu); every row needs a bound, so fix the cell first",
                             row->estimator, row->integrand, (unsigned long long)row->n,
                             row->variance, (unsigned long long)row->nonfinite);
            break;
        }
        mc_tail_class tail = zero ? MC_TAIL_LIGHT : mc_tail_class_of(row->pareto_k);
        if (classes)
            classes[tail]++;
        /* A zero-variance cell must stay one: its bound is rounding's floor. */
        double scale = isfinite(row->reference) && row->reference != 0.0 ? fabs(row->reference)
                                                                         : fabs(row->mean);
        double floor = 1e-13 * (scale > 0.0 ? scale : 1.0);
        mc_bound b = {.kind = MC_BOUND_VARIANCE, .integrand = row->integrand,
                      .estimator = row->estimator, .n = row->n, .replicates = opt->replicates,
                      .seed = opt->seed,
                      .variance_bound = zero ? floor * floor : opt->headroom * row->variance,
                      .baseline_variance = row->variance, .baseline_replicates = row->replicates,
                      .kurtosis = zero ? 0.0 : finite_or_zero(row->kurtosis),
                      .other_kurtosis = NAN, .tail_class = tail,
                      .pareto_k = zero ? NAN : row->pareto_k};
        s = mc_bounds_add(out, &b, err);
    }
    for (size_t i = 0; i < count && opt->orderings && !s; i++) {
        const mc_row *a = &rows[i];
        if (mc_spec_named(a->estimator, "uniform") || !baseline_usable(a))
            continue;
        for (size_t j = 0; j < count && !s; j++) {
            const mc_row *u = &rows[j];
            if (u->n != a->n || strcmp(u->integrand, a->integrand) ||
                !mc_spec_named(u->estimator, "uniform") || !baseline_usable(u))
                continue;
            if (a->variance <= opt->ordering_ratio * u->variance) {
                mc_bound b = {.kind = MC_BOUND_ORDERING, .integrand = a->integrand,
                              .estimator = a->estimator, .other = u->estimator, .n = a->n,
                              .replicates = opt->replicates, .seed = opt->seed,
                              .variance_bound = NAN, .baseline_variance = NAN,
                              .kurtosis = finite_or_zero(a->kurtosis),
                              .other_kurtosis = finite_or_zero(u->kurtosis),
                              .tail_class = MC_TAIL_LIGHT, .pareto_k = NAN};
                s = mc_bounds_add(out, &b, err);
            }
            break;
        }
    }
    return s;
}

/* Judging ----------------------------------------------------------------- */


static const mc_row *find_row(const mc_row *rows, size_t count, const char *integrand,
                              const char *estimator, uint64_t n)
{
    for (size_t i = 0; i < count; i++)
        if (rows[i].n == n && !strcmp(rows[i].integrand, integrand) &&
            !strcmp(rows[i].estimator, estimator))
            return &rows[i];
    return NULL;
}

/* A statistical bias test: a reference and a variance above rounding. */
static bool has_bias_test(const mc_row *row)
{
    return row && isfinite(row->bias_t) && row->replicates >= 2 && !mc_row_zero_variance(row);
}

/* A zero-variance cell with a reference: its bias must be rounding's. */
static bool has_exact_bias_test(const mc_row *row)
{
    return row && mc_row_zero_variance(row) && isfinite(row->reference);
}

/* The bias t-test applies to light-tailed cells only. With an infinite
 * variance it has no meaning; with a heavy tail (inverse-power:p=0.4, 400
 * seeds, tests/test_gate.c) it failed 6 of 1200 times at a per-test level of
 * 0.17%, three times its level, the right-skewed replicates making large
 * negative t too common. */
static bool bias_tested(const mc_bound *b, const mc_row *row)
{
    return b->tail_class == MC_TAIL_LIGHT && has_bias_test(row);
}

/* The statistical tests a bound contributes, given its row. */
static size_t tests_of(const mc_bound *b, const mc_row *row)
{
    if (b->kind == MC_BOUND_ORDERING)
        return 1;
    return 1 + bias_tested(b, row);
}

/* Degrees of freedom of t = bias / sqrt(S^2 / M + se_ref^2) by Welch and
 * Satterthwaite: nu = (S^2/M + se_ref^2)^2 / ((S^2/M)^2 / (M - 1) + se_ref^4 /
 * nu_ref), with nu_ref infinite (a reference comes from far more samples than
 * a cell, and its own error is close to normal). M - 1 without a reference
 * error. */
static double bias_dof(const mc_row *row)
{
    double m = (double)row->replicates, a = row->variance / m;
    double total = row->bias_stderr * row->bias_stderr;
    if (!(total > a) || !(a > 0.0))
        return m - 1.0;
    return (m - 1.0) * (total / a) * (total / a);
}

/* The tail test of a heavy or infinite row: H0 the tail is no heavier than the
 * baseline's, k <= k_b. z = (k-hat - k_b) / sqrt(se^2 + se_b^2), se from
 * mc_pareto_k_stderr at the run's and the baseline's sample counts, fails when
 * z > z_{1-a} (one-sided). No fit (NaN: no tail left) passes. */
static void tail_test(const mc_bound *b, const mc_row *row, double level, mc_test *t)
{
    double se = mc_pareto_k_stderr(b->pareto_k, row->n * row->replicates);
    double se_b = b->baseline_replicates
                      ? mc_pareto_k_stderr(b->pareto_k, row->n * b->baseline_replicates)
                      : 0.0;
    t->done = true;
    t->statistic = (row->pareto_k - b->pareto_k) / sqrt(se * se + se_b * se_b);
    t->critical = mc_normal_quantile(1.0 - level);
    t->p = isnan(t->statistic) ? 1.0 : 0.5 * erfc(t->statistic / sqrt(2.0));
    t->fail = t->statistic > t->critical;
}

/* Judge one bound on one run's rows (row: the estimator's; other: the
 * ordering's other estimator's), at per-test level `level`. */
static void judge(const mc_bound *b, const mc_row *row, const mc_row *other, double level,
                  mc_run_figures *fig)
{
    *fig = (mc_run_figures){0};
    fig->present = row && (b->kind == MC_BOUND_VARIANCE || other);
    if (!fig->present)
        return;
    fig->replicates = row->replicates;
    fig->variance = row->variance;
    fig->mean = row->mean;
    fig->reference = row->reference;
    fig->bias = row->bias;
    fig->bias_stderr = row->bias_stderr;
    fig->nonfinite = row->nonfinite;
    fig->pareto_k = row->pareto_k;
    if (b->kind == MC_BOUND_VARIANCE) {
        mc_test *t = &fig->variance_test;
        if (b->tail_class == MC_TAIL_LIGHT) {
            t->done = true;
            t->dof1 = mc_matched_dof(row->replicates, b->kurtosis);
            t->statistic = t->dof1 * row->variance / b->variance_bound;
            t->critical = mc_chi2_quantile(1.0 - level, t->dof1);
            t->p = mc_chi2_upper(t->statistic, t->dof1);
            /* A NaN variance is no evidence that the bound holds. */
            t->fail = !(t->statistic <= t->critical);
        } else {
            tail_test(b, row, level, t);
        }
        if (bias_tested(b, row)) {
            mc_test *u = &fig->bias_test;
            u->done = true;
            u->dof1 = bias_dof(row);
            u->statistic = row->bias_t;
            u->critical = mc_student_t_quantile(1.0 - level / 2.0, u->dof1);
            u->p = mc_student_t_two_sided(row->bias_t, u->dof1);
            u->fail = fabs(row->bias_t) > u->critical;
        } else if (has_exact_bias_test(row)) {
            /* Not statistical (dof 0 marks it): |bias| / |I| <= MC_ZERO_BIAS. */
            mc_test *u = &fig->bias_test;
            double scale = row->reference != 0.0 ? fabs(row->reference) : 1.0;
            u->done = true;
            u->statistic = fabs(row->bias) / scale;
            u->critical = MC_ZERO_BIAS;
            u->p = NAN;
            u->fail = !(u->statistic <= u->critical);
        }
        return;
    }
    fig->other_replicates = other->replicates;
    fig->other_variance = other->variance;
    fig->other_nonfinite = other->nonfinite;
    mc_test *t = &fig->order_test;
    t->done = true;
    t->dof1 = mc_matched_dof(row->replicates, b->kurtosis);
    t->dof2 = mc_matched_dof(other->replicates, b->other_kurtosis);
    if (row->variance == 0.0 && other->variance == 0.0)
        t->statistic = 1.0; /* 0 <= 0 */
    else
        t->statistic = row->variance / other->variance;
    t->critical = mc_fdist_quantile(1.0 - level, t->dof1, t->dof2);
    t->p = isinf(t->statistic) ? 0.0 : mc_fdist_upper(t->statistic, t->dof1, t->dof2);
    t->fail = !(t->statistic <= t->critical);
    if (row->variance == 0.0 && other->variance == 0.0) {
        t->p = 1.0;
        t->fail = false;
    }
}

static bool statistical_fail(const mc_run_figures *f)
{
    return f->variance_test.fail || f->bias_test.fail || f->order_test.fail;
}

/* The verdict from one run (runs == 1) or two. */
static void conclude(mc_verdict *v)
{
    const mc_run_figures *a = &v->run[0], *b = v->runs == 2 ? &v->run[1] : &v->run[0];
    v->missing = !a->present;
    v->fail_variance = a->variance_test.fail && b->variance_test.fail;
    v->fail_bias = a->bias_test.fail && b->bias_test.fail;
    v->fail_order = a->order_test.fail && b->order_test.fail;
    v->fail_nonfinite = a->nonfinite > 0 || a->other_nonfinite > 0 ||
                        (v->runs == 2 && (b->nonfinite > 0 || b->other_nonfinite > 0));
    v->fail = v->missing || v->fail_variance || v->fail_bias || v->fail_order ||
              v->fail_nonfinite;
}

static mc_status result_alloc(mc_check_result *out, size_t count, double alpha, mc_error *err)
{
    *out = (mc_check_result){.count = count, .alpha = alpha};
    out->verdicts = calloc(count ? count : 1, sizeof *out->verdicts);
    if (!out->verdicts)
        return mc_error_set(err, MC_EIO, "out of memory");
    return MC_OK;
}

static double option_alpha(const mc_check_options *opt)
{
    return opt && opt->alpha > 0.0 ? opt->alpha : MC_CHECK_ALPHA;
}

/* The rows no bound names, each as one line of text for the printout. */
static mc_status unbounded_rows(const mc_row *rows, size_t count, const bool *covered,
                                mc_check_result *out, mc_error *err)
{
    size_t k = 0;
    for (size_t i = 0; i < count; i++)
        k += !covered[i];
    out->unbounded = calloc(k ? k : 1, sizeof *out->unbounded);
    if (!out->unbounded)
        return mc_error_set(err, MC_EIO, "out of memory");
    for (size_t i = 0; i < count; i++) {
        if (covered[i])
            continue;
        mc_strbuf line = {0};
        mc_strbuf_printf(&line, "%s on %s at n = %llu", rows[i].estimator, rows[i].integrand,
                         (unsigned long long)rows[i].n);
        if (!line.data)
            return mc_error_set(err, MC_EIO, "out of memory");
        out->unbounded[out->unbounded_count++] = line.data;
    }
    return MC_OK;
}

mc_status mc_check_rows(const mc_bounds *b, const mc_row *rows, size_t count,
                        const mc_check_options *opt, mc_check_result *out, mc_error *err)
{
    mc_status s = result_alloc(out, b->count, option_alpha(opt), err);
    if (s)
        return s;
    const mc_row **mine = calloc(b->count ? b->count : 1, sizeof *mine);
    const mc_row **theirs = calloc(b->count ? b->count : 1, sizeof *theirs);
    bool *covered = calloc(count ? count : 1, sizeof *covered);
    if (!mine || !theirs || !covered) {
        free(mine);
        free(theirs);
        free(covered);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    for (size_t i = 0; i < b->count; i++) {
        const mc_bound *x = &b->items[i];
        mine[i] = find_row(rows, count, x->integrand, x->estimator, x->n);
        theirs[i] = x->other ? find_row(rows, count, x->integrand, x->other, x->n) : NULL;
        if (mine[i] && (x->kind == MC_BOUND_VARIANCE || theirs[i]))
            out->tests += tests_of(x, mine[i]);
        if (mine[i])
            covered[mine[i] - rows] = true;
        if (theirs[i])
            covered[theirs[i] - rows] = true;
    }
    s = unbounded_rows(rows, count, covered, out, err);
    free(covered);
    if (s) {
        free(mine);
        free(theirs);
        return s;
    }
    out->level = mc_sidak(out->alpha, out->tests ? (double)out->tests : 1.0);
    for (size_t i = 0; i < b->count; i++) {
        mc_verdict *v = &out->verdicts[i];
        v->runs = 1;
        judge(&b->items[i], mine[i], theirs[i], out->level, &v->run[0]);
        conclude(v);
        out->failures += v->fail;
        out->missing += v->missing;
    }
    free(mine);
    free(theirs);
    return MC_OK;
}

/* Run mode ---------------------------------------------------------------- */

/* A distinct cell of the bounds: several bounds (a variance bound and an
 * ordering) may share one. */
typedef struct check_cell {
    const mc_bound *bound;  /* the first bound that names it (integrand, n, M, seed) */
    const char *estimator;
    mc_row row[2];
    bool ran[2];
} check_cell;

typedef struct cell_set {
    check_cell *cells;
    size_t count;
    size_t *mine, *theirs; /* per bound: cell indices (theirs SIZE_MAX for variance rows) */
} cell_set;

static size_t cell_of(cell_set *set, const mc_bound *b, const char *estimator, bool *oom)
{
    for (size_t i = 0; i < set->count; i++) {
        const check_cell *c = &set->cells[i];
        if (c->bound->n == b->n && c->bound->replicates == b->replicates &&
            c->bound->seed == b->seed && !strcmp(c->bound->integrand, b->integrand) &&
            !strcmp(c->estimator, estimator))
            return i;
    }
    check_cell *grown = realloc(set->cells, (set->count + 1) * sizeof *grown);
    if (!grown) {
        *oom = true;
        return 0;
    }
    set->cells = grown;
    set->cells[set->count] = (check_cell){.bound = b, .estimator = estimator};
    return set->count++;
}

static void cell_set_free(cell_set *set)
{
    for (size_t i = 0; i < set->count; i++) {
        mc_row_free(&set->cells[i].row[0]);
        mc_row_free(&set->cells[i].row[1]);
    }
    free(set->cells);
    free(set->mine);
    free(set->theirs);
}

static mc_status run_cell(check_cell *c, int run, uint64_t block, mc_cell_runner runner,
                          void *user, mc_error *err)
{
    if (c->ran[run])
        return MC_OK;
    mc_status s = runner(c->bound, c->estimator, block, user, &c->row[run], err);
    c->ran[run] = s == MC_OK;
    return s;
}

mc_status mc_check_run(const mc_bounds *b, const mc_check_options *opt, mc_cell_runner runner,
                       void *user, mc_check_result *out, mc_error *err)
{
    mc_status s = result_alloc(out, b->count, option_alpha(opt), err);
    if (s)
        return s;
    out->double_run = true;
    uint64_t block = opt ? opt->first_block : 0;
    cell_set set = {0};
    set.mine = malloc((b->count ? b->count : 1) * sizeof *set.mine);
    set.theirs = malloc((b->count ? b->count : 1) * sizeof *set.theirs);
    bool oom = !set.mine || !set.theirs;
    for (size_t i = 0; i < b->count && !oom; i++) {
        const mc_bound *x = &b->items[i];
        set.mine[i] = cell_of(&set, x, x->estimator, &oom);
        set.theirs[i] = x->other ? cell_of(&set, x, x->other, &oom) : SIZE_MAX;
    }
    if (oom) {
        cell_set_free(&set);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    for (size_t c = 0; c < set.count && !s; c++)
        s = run_cell(&set.cells[c], 0, block, runner, user, err);
    if (s) {
        cell_set_free(&set);
        return s;
    }
    for (size_t i = 0; i < b->count; i++)
        out->tests += tests_of(&b->items[i], &set.cells[set.mine[i]].row[0]);
    /* Two independent runs at level a each: P(a test fails both) = a^2 = Sidak's s. */
    out->level = sqrt(mc_sidak(out->alpha, out->tests ? (double)out->tests : 1.0));
    for (size_t i = 0; i < b->count && !s; i++) {
        const mc_bound *x = &b->items[i];
        mc_verdict *v = &out->verdicts[i];
        check_cell *mine = &set.cells[set.mine[i]];
        check_cell *theirs = set.theirs[i] == SIZE_MAX ? NULL : &set.cells[set.theirs[i]];
        judge(x, &mine->row[0], theirs ? &theirs->row[0] : NULL, out->level, &v->run[0]);
        v->runs = 1;
        if (statistical_fail(&v->run[0])) {
            s = run_cell(mine, 1, block + 1, runner, user, err);
            if (!s && theirs)
                s = run_cell(theirs, 1, block + 1, runner, user, err);
            if (!s) {
                judge(x, &mine->row[1], theirs ? &theirs->row[1] : NULL, out->level,
                      &v->run[1]);
                v->runs = 2;
            }
        }
        conclude(v);
        out->failures += v->fail;
        out->missing += v->missing;
    }
    cell_set_free(&set);
    return s;
}

void mc_check_result_free(mc_check_result *r)
{
    if (!r)
        return;
    free(r->verdicts);
    for (size_t i = 0; i < r->unbounded_count; i++)
        free(r->unbounded[i]);
    free(r->unbounded);
    *r = (mc_check_result){0};
}

/* Printing ---------------------------------------------------------------- */

static void print_run(FILE *out, const mc_bound *b, const mc_run_figures *f, const char *label)
{
    fprintf(out, "  %s:", label);
    if (b->kind == MC_BOUND_VARIANCE && b->tail_class != MC_TAIL_LIGHT) {
        const mc_test *t = &f->variance_test;
        fprintf(out, " M = %llu, %s tail: k-hat = %.4g against the baseline's %.4g: z = %.4g "
                     "%s critical %.4g, p = %.3g (S^2 = %.6g, not tested)",
                (unsigned long long)f->replicates, mc_tail_class_name(b->tail_class),
                f->pareto_k, b->pareto_k, t->statistic, t->fail ? ">" : "<=", t->critical, t->p,
                f->variance);
    } else if (b->kind == MC_BOUND_VARIANCE) {
        const mc_test *t = &f->variance_test;
        fprintf(out, " M = %llu, S^2 = %.6g, bound %.6g (ratio %.3g): T = %.4g %s chi2 "
                     "critical %.4g (dof %.3g), p = %.3g",
                (unsigned long long)f->replicates, f->variance, b->variance_bound,
                f->variance / b->variance_bound, t->statistic, t->fail ? ">" : "<=", t->critical,
                t->dof1, t->p);
    }
    if (b->kind == MC_BOUND_VARIANCE) {
        if (f->bias_test.done && f->bias_test.dof1 == 0.0)
            fprintf(out, "; zero variance: bias = %.17g - %.17g, relative %.3g %s %.3g",
                    f->mean, f->reference, f->bias_test.statistic,
                    f->bias_test.fail ? ">" : "<=", f->bias_test.critical);
        else if (f->bias_test.done)
            fprintf(out, "; bias = %.6g - %.6g = %.4g (stderr %.4g): |t| = %.3g %s %.3g "
                         "(dof %.4g), p = %.3g",
                    f->mean, f->reference, f->bias, f->bias_stderr,
                    fabs(f->bias_test.statistic), f->bias_test.fail ? ">" : "<=",
                    f->bias_test.critical, f->bias_test.dof1, f->bias_test.p);
        else if (b->tail_class != MC_TAIL_LIGHT)
            fprintf(out, "; bias not tested (%s tail)", mc_tail_class_name(b->tail_class));
        else
            fprintf(out, "; bias not tested (no reference)");
    } else {
        const mc_test *t = &f->order_test;
        fprintf(out, " S^2 = %.6g (M = %llu) against %.6g (M = %llu): F = %.4g %s F critical "
                     "%.4g (dof %.3g, %.3g), p = %.3g",
                f->variance, (unsigned long long)f->replicates, f->other_variance,
                (unsigned long long)f->other_replicates, t->statistic, t->fail ? ">" : "<=",
                t->critical, t->dof1, t->dof2, t->p);
    }
    if (f->nonfinite || f->other_nonfinite)
        fprintf(out, "; nonfinite = %llu (must be 0)",
                (unsigned long long)(f->nonfinite + f->other_nonfinite));
    fputc('\n', out);
}

void mc_check_print(FILE *out, const char *bounds_path, const mc_bounds *b,
                    const mc_check_result *r)
{
    for (size_t i = 0; i < r->count; i++) {
        const mc_verdict *v = &r->verdicts[i];
        if (!v->fail || v->missing)
            continue;
        const mc_bound *x = &b->items[i];
        if (x->kind == MC_BOUND_VARIANCE)
            fprintf(out, "FAIL %s:%d: variance of %s on %s at n = %llu:", bounds_path, x->line,
                    x->estimator, x->integrand, (unsigned long long)x->n);
        else
            fprintf(out, "FAIL %s:%d: ordering: variance of %s <= %s on %s at n = %llu:",
                    bounds_path, x->line, x->estimator, x->other, x->integrand,
                    (unsigned long long)x->n);
        const char *variance_failure = x->tail_class == MC_TAIL_LIGHT
                                           ? " variance above its bound"
                                           : " tail heavier than the baseline's";
        fprintf(out, "%s%s%s%s\n", v->fail_variance ? variance_failure : "",
                v->fail_bias ? " bias" : "", v->fail_order ? " ordering violated" : "",
                v->fail_nonfinite ? " nonfinite samples" : "");
        print_run(out, x, &v->run[0], r->double_run ? "first run" : "the sweep's row");
        if (v->runs == 2)
            print_run(out, x, &v->run[1], "re-run on a fresh block of seeds");
    }
    if (r->missing) {
        fprintf(out, "missing: %zu bounded cell%s absent from the sweep (each fails):\n",
                r->missing, r->missing == 1 ? "" : "s");
        for (size_t i = 0; i < r->count; i++) {
            const mc_bound *x = &b->items[i];
            if (!r->verdicts[i].missing)
                continue;
            if (x->kind == MC_BOUND_VARIANCE)
                fprintf(out, "  %s:%d: %s on %s at n = %llu\n", bounds_path, x->line,
                        x->estimator, x->integrand, (unsigned long long)x->n);
            else
                fprintf(out, "  %s:%d: ordering %s <= %s on %s at n = %llu\n", bounds_path,
                        x->line, x->estimator, x->other, x->integrand,
                        (unsigned long long)x->n);
        }
    }
    if (r->unbounded_count) {
        fprintf(out, "unbounded: %zu row%s of the sweep that no bound covers (--strict fails on "
                     "them):\n",
                r->unbounded_count, r->unbounded_count == 1 ? "" : "s");
        for (size_t i = 0; i < r->unbounded_count; i++)
            fprintf(out, "  %s\n", r->unbounded[i]);
    }
    if (r->double_run)
        fprintf(out, "mcvar check: %zu of %zu bounds failed; %zu tests at family-wise "
                     "false-alarm rate %g (Sidak), each at level %.3g on each of two "
                     "independent runs (a test fails only when it fails on both)\n",
                r->failures, r->count, r->tests, r->alpha, r->level);
    else
        fprintf(out, "mcvar check: %zu of %zu bounds failed; %zu tests at family-wise "
                     "false-alarm rate %g (Sidak), each at level %.3g\n",
                r->failures, r->count, r->tests, r->alpha, r->level);
}
