/* test_check.c: `mcvar check` and the bounds file (reports/check.c).
 *
 * Theory checked:
 *  - Input: every malformed bounds file is a usage error that names
 *    FILE:LINE:COL; a written file reads back unchanged.
 *  - The committed bounds (reports/bounds/quick.csv, argv[1]) hold on this
 *    build, both run by the check itself and judged from a sweep file; a sweep
 *    file whose variances are inflated 2x fails (a single run at the Sidak level
 *    detects 2x in about half the rows: check.c), and one whose means are
 *    shifted by 6 standard errors fails its bias tests.
 *  - The false-alarm rate. With bounds equal to the exact variance of uniform
 *    sampling, (E_U[f^2] - I^2) / n, every test sits on its null boundary, so
 *    on an unchanged build each check is a false alarm with probability alpha
 *    (the stated rate: Sidak over m tests, each run at sqrt(s) and a test
 *    failing only when its re-run fails too). Over 200 checks on fresh seed
 *    blocks the number of false alarms is Binomial(200, alpha); a two-sided
 *    binomial test accepts it. With the bounds set 20% below the true variance
 *    the same count is far above the stated rate and the binomial test rejects
 *    it, so the false-alarm check can fail.
 *  - Coverage: a sweep row that no bound names is listed as unbounded and
 *    fails nothing, except under `mcvar check --strict` (exit 1); the cells a
 *    short sweep lacks are counted as missing.
 *  - Tail classes: a bounds file with the tail columns reads back with its
 *    classes, one without them reads as light, a heavy row without its k-hat
 *    is an error; sweep.csv without its last column (pareto_k) reads as NaN.
 *    A heavy row is judged on its tail: a k-hat 5 standard errors above the
 *    baseline's fails, the baseline's own passes, S^2 and the bias are not
 *    tested. A bias test with a reference error takes Welch-Satterthwaite's
 *    degrees of freedom, (M - 1) (S^2/M + se_ref^2)^2 / (S^2/M)^2.
 * Statistical checks: 2 binomial tests, family-wise 0.01 (Sidak). The rest are
 * deterministic (fixed seeds). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench/harness/driver.h"
#include "core/pareto.h"
#include "core/stats.h"
#include "integrands/integrand.h"
#include "reports/check.h"
#include "reports/csv.h"
#include "tests/check.h"

static char tmpdir[] = "/tmp/mcvar-test-check-XXXXXX";

static char *tmp_path(const char *name)
{
    static char buf[8][512];
    static int next;
    char *p = buf[next++ % 8];
    snprintf(p, 512, "%s/%s", tmpdir, name);
    return p;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
}

/* The driver as the check's runner (as bench/cli/cmd_check.c passes it). */
static mc_status run_cell(const mc_bound *b, const char *estimator, uint64_t block, void *user,
                          mc_row *row, mc_error *err)
{
    (void)user;
    mc_cell_options opt = {.n = b->n, .replicates = b->replicates, .seed = b->seed,
                           .seed_block = block, .threads = 1};
    return mc_run_cell_specs(b->integrand, estimator, &opt, row, err);
}

static const char header[] = "kind,integrand,estimator,other,n,replicates,seed,variance_bound,"
                             "baseline_variance,baseline_replicates,kurtosis,other_kurtosis\n";

/* A malformed file must fail with MC_EUSAGE and a message starting
 * "PATH:LINE:COL:". */
static void expect_error(const char *name, const char *body, int line, int col)
{
    char *path = tmp_path(name);
    write_text(path, body);
    mc_bounds b;
    mc_error err = {{0}};
    mc_status s = mc_bounds_read(path, &b, &err);
    char want[600];
    snprintf(want, sizeof want, "%s:%d:%d:", path, line, col);
    check(s == MC_EUSAGE && !strncmp(err.msg, want, strlen(want)), "%s: %s", name,
          s ? err.msg : "accepted");
    mc_bounds_free(&b);
}

static void input_errors(void)
{
    char body[2048];
    expect_error("no-header.csv", "", 1, 1);
    expect_error("bad-header.csv", "kind,integrand,estimator,oops\n", 1, 26);
    snprintf(body, sizeof body, "# a comment\n%svarience,poly:k=2,uniform,,64,64,1,1e-3,,,,\n",
             header);
    expect_error("bad-kind.csv", body, 3, 1);
    snprintf(body, sizeof body, "%svariance,poly:k=2,uniform,,0,64,1,1e-3,,,,\n", header);
    expect_error("zero-n.csv", body, 2, 28);
    snprintf(body, sizeof body, "%svariance,poly:k=2,uniform,,64,1,1,1e-3,,,,\n", header);
    expect_error("one-replicate.csv", body, 2, 31);
    snprintf(body, sizeof body, "%svariance,poly:k=2,uniform,,64,64,1,-1,,,,\n", header);
    expect_error("negative-bound.csv", body, 2, 36);
    snprintf(body, sizeof body, "%svariance,\"genz-gaussian:d=2,a=5,uniform,,64,64,1,1,,,,\n",
             header);
    expect_error("unterminated.csv", body, 2, 10);
    snprintf(body, sizeof body, "%svariance,poly:k=2,uniform,,64,64,1,1e-3,,,\n", header);
    expect_error("short-row.csv", body, 2, 43);
    snprintf(body, sizeof body, "%sordering,poly:k=2,uniform,,64,64,1,,,,,\n", header);
    expect_error("ordering-without-other.csv", body, 2, 27);
    snprintf(body, sizeof body, "%svariance,poly:k=[2,uniform,,64,64,1,1e-3,,,,\n", header);
    expect_error("bad-spec.csv", body, 2, 10);
    snprintf(body, sizeof body,
             "%svariance,poly:k=2,uniform,,64,64,1,1e-3,,,,\n"
             "variance,poly:k=2,uniform,,64,64,1,2e-3,,,,\n",
             header);
    expect_error("duplicate.csv", body, 3, 1);

    /* A valid file with every column, written back and read again. */
    snprintf(body, sizeof body,
             "# bounds\n%svariance,\"genz-gaussian:d=2,a=5,u=0.5\",uniform,,64,64,1,0.00125,"
             "0.0012,16384,0.25,\n"
             "ordering,poly:k=2,stratified:technique=uniform,uniform,256,32,9,,,,0.5,-0.125\n",
             header);
    char *path = tmp_path("good.csv"), *again = tmp_path("again.csv");
    write_text(path, body);
    mc_bounds b = {0}, c = {0};
    mc_error err = {{0}};
    mc_status s = mc_bounds_read(path, &b, &err);
    if (!s)
        s = mc_bounds_write(again, &b, "round trip", &err);
    if (!s)
        s = mc_bounds_read(again, &c, &err);
    bool same = !s && b.count == 2 && c.count == 2;
    for (size_t i = 0; same && i < 2; i++) {
        const mc_bound *x = &b.items[i], *y = &c.items[i];
        same = x->kind == y->kind && !strcmp(x->integrand, y->integrand) &&
               !strcmp(x->estimator, y->estimator) &&
               (x->other ? y->other && !strcmp(x->other, y->other) : !y->other) &&
               x->n == y->n && x->replicates == y->replicates && x->seed == y->seed &&
               (x->variance_bound == y->variance_bound ||
                (isnan(x->variance_bound) && isnan(y->variance_bound))) &&
               x->baseline_replicates == y->baseline_replicates && x->kurtosis == y->kurtosis &&
               x->other_kurtosis == y->other_kurtosis;
    }
    check(same && b.items[0].variance_bound == 0.00125 && b.items[1].other_kurtosis == -0.125,
          "a valid bounds file reads (%zu bounds) and reads back unchanged after writing%s%s",
          b.count, s ? ": " : "", s ? err.msg : "");
    mc_bounds_free(&b);
    mc_bounds_free(&c);
}

static void tail_classes(void)
{
    char body[2048];
    snprintf(body, sizeof body,
             "%.*s,tail_class,pareto_k\n"
             "variance,poly:k=2,uniform,,64,64,1,1e-3,,,,,light,-0.9\n"
             "variance,inverse-power:p=0.4,uniform,,64,64,1,0.05,0.048,16384,30,,heavy,0.4\n"
             "ordering,poly:k=2,stratified:technique=uniform,uniform,64,64,1,,,,,,,\n",
             (int)strlen(header) - 1, header);
    char *path = tmp_path("tails.csv"), *again = tmp_path("tails-again.csv");
    write_text(path, body);
    mc_bounds b = {0}, c = {0};
    mc_error err = {{0}};
    mc_status s = mc_bounds_read(path, &b, &err);
    if (!s)
        s = mc_bounds_write(again, &b, NULL, &err);
    if (!s)
        s = mc_bounds_read(again, &c, &err);
    check(!s && c.count == 3 && c.items[0].tail_class == MC_TAIL_LIGHT &&
              c.items[1].tail_class == MC_TAIL_HEAVY && c.items[1].pareto_k == 0.4 &&
              c.items[2].kind == MC_BOUND_ORDERING,
          "a bounds file with tail classes reads back with them%s%s", s ? ": " : "",
          s ? err.msg : "");
    mc_bounds_free(&c);
    snprintf(body, sizeof body, "%svariance,poly:k=2,uniform,,64,64,1,1e-3,,,,\n", header);
    write_text(path, body);
    s = mc_bounds_read(path, &c, &err);
    check(!s && c.count == 1 && c.items[0].tail_class == MC_TAIL_LIGHT &&
              isnan(c.items[0].pareto_k),
          "a bounds file without the tail columns reads as light");
    mc_bounds_free(&c);
    snprintf(body, sizeof body,
             "%.*s,tail_class,pareto_k\nvariance,poly:k=2,uniform,,64,64,1,1e-3,,,,,heavy,\n",
             (int)strlen(header) - 1, header);
    expect_error("heavy-without-k.csv", body, 2, 51);

    /* sweep.csv from before the pareto_k column. */
    const char *old =
        "integrand,estimator,dim,n,replicates,seed,reference,mean,bias,bias_stderr,bias_t,"
        "variance,variance_lo,variance_hi,per_sample_variance,rmse,rel_rmse,ns_per_sample,"
        "efficiency,time_to_1pct_s,nonfinite,threads,kurtosis,max_weight,variance_unreliable,"
        "rays_camera,rays_shadow,rays_brdf\n"
        "poly:k=2,uniform,1,64,64,1,0.3333,0.3334,1e-4,1e-3,0.1,1e-3,8e-4,1.4e-3,0.064,0.03,"
        "0.09,5,1e6,0.2,0,1,0.1,0.05,0,0,0,0\n";
    mc_row *rows = NULL;
    size_t count = 0;
    s = mc_csv_parse("old.csv", old, strlen(old), &rows, &count, &err);
    check(!s && count == 1 && isnan(rows[0].pareto_k) && rows[0].variance == 1e-3,
          "sweep.csv without pareto_k reads, pareto_k NaN%s%s", s ? ": " : "", s ? err.msg : "");

    /* Judging a heavy row on its tail. */
    if (!s && count == 1) {
        mc_row row = rows[0];
        row.integrand = b.items[1].integrand;
        row.estimator = b.items[1].estimator;
        row.variance = 1.0; /* far above the bound: not what a heavy row is judged on */
        double se = hypot(mc_pareto_k_stderr(0.4, 64 * 64), mc_pareto_k_stderr(0.4, 64 * 16384));
        mc_bounds one = {.items = &b.items[1], .count = 1};
        mc_check_options opt = {.alpha = 0.01};
        mc_check_result r;
        row.pareto_k = 0.4;
        mc_check_rows(&one, &row, 1, &opt, &r, &err);
        bool calm = r.failures == 0 && r.tests == 1 && !r.verdicts[0].run[0].bias_test.done;
        mc_check_result_free(&r);
        row.pareto_k = 0.4 + 5.0 * se;
        mc_check_rows(&one, &row, 1, &opt, &r, &err);
        bool heavier = r.failures == 1 && r.verdicts[0].fail_variance;
        mc_check_result_free(&r);
        check(calm && heavier, "a heavy row: S^2 100x its bound and k-hat at the baseline's "
                               "passes; k-hat 5 standard errors above it (%.3f) fails",
              row.pareto_k);

        /* Welch-Satterthwaite: S^2 / M = 1e-3 / 64, a reference error of the same size. */
        mc_row light = rows[0];
        double a = 1e-3 / 64.0;
        light.bias_stderr = sqrt(2.0 * a);
        light.bias_t = light.bias / light.bias_stderr;
        mc_bounds first = {.items = &b.items[0], .count = 1};
        mc_check_rows(&first, &light, 1, &opt, &r, &err);
        double dof = r.verdicts[0].run[0].bias_test.dof1;
        mc_check_result_free(&r);
        check(fabs(dof - 63.0 * 4.0) < 1e-9,
              "bias test with a reference error as large as S^2/M: dof %.6g = 63 x 4", dof);
    }
    for (size_t i = 0; i < count; i++)
        mc_row_free(&rows[i]);
    free(rows);
    mc_bounds_free(&b);
}

/* The rows of every cell the bounds name, from block 0 (what the sweep has). */
static mc_status rows_of(const mc_bounds *b, mc_row **rows, size_t *count, mc_error *err)
{
    *rows = calloc(2 * b->count + 1, sizeof **rows);
    *count = 0;
    for (size_t i = 0; i < b->count; i++) {
        const mc_bound *x = &b->items[i];
        const char *names[2] = {x->estimator, x->other};
        for (int k = 0; k < 2 && names[k]; k++) {
            bool have = false;
            for (size_t j = 0; j < *count && !have; j++)
                have = (*rows)[j].n == x->n && !strcmp((*rows)[j].integrand, x->integrand) &&
                       !strcmp((*rows)[j].estimator, names[k]);
            if (have)
                continue;
            mc_status s = run_cell(x, names[k], 0, NULL, &(*rows)[*count], err);
            if (s)
                return s;
            (*count)++;
        }
    }
    return MC_OK;
}

static void free_rows(mc_row *rows, size_t count)
{
    for (size_t i = 0; i < count; i++)
        mc_row_free(&rows[i]);
    free(rows);
}

/* Write rows, read them back, judge them. */
static mc_status judge_csv(const mc_bounds *b, const mc_row *rows, size_t count, const char *name,
                           mc_check_result *result, mc_error *err)
{
    char *path = tmp_path(name);
    mc_status s = mc_csv_write(path, rows, count, err);
    mc_row *back = NULL;
    size_t n = 0;
    if (!s)
        s = mc_csv_read(path, &back, &n, err);
    if (!s)
        s = mc_check_rows(b, back, n, NULL, result, err);
    free_rows(back, n);
    return s;
}

/* A sweep with one more row than the bounds name (the last cell at another
 * n): the row is listed as unbounded, the check passes without --strict and
 * fails (exit 1) with it. */
static void unbounded_rows(const char *bounds_path, const mc_bounds *b, const mc_row *rows,
                           size_t count)
{
    if (!count)
        return;
    mc_row *more = calloc(count + 1, sizeof *more);
    memcpy(more, rows, count * sizeof *more);
    more[count] = rows[count - 1];
    more[count].n = rows[count - 1].n * 2 + 1;
    mc_check_result r = {0};
    mc_error err = {{0}};
    mc_status s = judge_csv(b, more, count + 1, "extra.csv", &r, &err);
    char want[512];
    snprintf(want, sizeof want, "%s on %s at n = %llu", more[count].estimator,
             more[count].integrand, (unsigned long long)more[count].n);
    check(s == MC_OK && r.failures == 0 && r.unbounded_count == 1 && !strcmp(r.unbounded[0], want),
          "a row no bound covers is listed as unbounded (%zu: %s) and fails no bound (%zu)",
          r.unbounded_count, r.unbounded_count ? r.unbounded[0] : "none", r.failures);
    mc_check_result_free(&r);
    free(more);

    const char *mcvar = getenv("MCVAR");
    if (!check(mcvar != NULL, "MCVAR (the mcvar binary) is set"))
        return;
    char cmd[3000];
    int rc[2];
    for (int strict = 0; strict < 2; strict++) {
        snprintf(cmd, sizeof cmd, "'%s' check --bounds '%s' %s '%s' >'%s' 2>&1", mcvar,
                 bounds_path, strict ? "--strict" : "", tmp_path("extra.csv"),
                 tmp_path("extra.out"));
        int status = system(cmd);
        rc[strict] = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    FILE *f = fopen(tmp_path("extra.out"), "r");
    char text[8192] = "";
    size_t len = f ? fread(text, 1, sizeof text - 1, f) : 0;
    text[len] = 0;
    if (f)
        fclose(f);
    check(rc[0] == 0 && rc[1] == 1 && strstr(text, "unbounded: 1 row") && strstr(text, want),
          "mcvar check on it: exit %d, with --strict exit %d (want 0, 1); prints "
          "\"unbounded: 1 row\" and the row: %s",
          rc[0], rc[1], strstr(text, want) ? "yes" : "no");
}

static void committed_bounds(const char *path)
{
    mc_bounds b;
    mc_error err = {{0}};
    mc_status read = mc_bounds_read(path, &b, &err);
    if (!check(read == MC_OK && b.count > 0, "%s reads: %zu bounds%s%s", path, b.count,
               err.msg[0] ? ": " : "", err.msg)) {
        mc_bounds_free(&b);
        return;
    }
    size_t variance_rows = 0;
    for (size_t i = 0; i < b.count; i++)
        variance_rows += b.items[i].kind == MC_BOUND_VARIANCE;

    mc_check_result r = {0};
    mc_status s = mc_check_run(&b, NULL, run_cell, NULL, &r, &err);
    check(s == MC_OK && r.failures == 0,
          "mcvar check (run mode) passes on the committed bounds: %zu of %zu fail, %zu tests, "
          "level %.3g per run%s%s",
          r.failures, r.count, r.tests, r.level, s ? ": " : "", s ? err.msg : "");
    mc_check_result_free(&r);

    mc_row *rows = NULL;
    size_t count = 0;
    s = rows_of(&b, &rows, &count, &err);
    if (!s)
        s = judge_csv(&b, rows, count, "sweep.csv", &r, &err);
    check(s == MC_OK && r.failures == 0,
          "the committed bounds hold on a sweep file of the same cells: %zu of %zu fail%s%s",
          r.failures, r.count, s ? ": " : "", s ? err.msg : "");
    mc_check_result_free(&r);

    /* 2x variance: a regression that doubles every variance. */
    mc_row *inflated = calloc(count ? count : 1, sizeof *inflated);
    for (size_t i = 0; i < count; i++) {
        inflated[i] = rows[i];
        inflated[i].variance *= 2.0;
        inflated[i].variance_lo *= 2.0;
        inflated[i].variance_hi *= 2.0;
        inflated[i].per_sample_variance *= 2.0;
    }
    s = judge_csv(&b, inflated, count, "inflated.csv", &r, &err);
    size_t variance_fails = 0;
    for (size_t i = 0; !s && i < r.count; i++)
        variance_fails += r.verdicts[i].fail_variance;
    check(s == MC_OK && r.failures > 0 && variance_fails > 0,
          "a sweep with every variance inflated 2x fails: %zu of %zu bounds (%zu of %zu variance "
          "bounds)",
          r.failures, r.count, variance_fails, variance_rows);
    mc_check_result_free(&r);
    free(inflated);

    /* Shifted mean: a bias of 6 standard errors on every row with a reference. */
    mc_row *shifted = calloc(count ? count : 1, sizeof *shifted);
    size_t with_reference = 0;
    for (size_t i = 0; i < count; i++) {
        shifted[i] = rows[i];
        if (!isfinite(rows[i].reference) || !(rows[i].bias_stderr > 0.0))
            continue;
        with_reference++;
        double shift = 6.0 * rows[i].bias_stderr;
        shifted[i].mean += shift;
        shifted[i].bias += shift;
        shifted[i].bias_t = shifted[i].bias / shifted[i].bias_stderr;
    }
    s = judge_csv(&b, shifted, count, "shifted.csv", &r, &err);
    size_t bias_fails = 0;
    for (size_t i = 0; !s && i < r.count; i++)
        bias_fails += r.verdicts[i].fail_bias;
    check(s == MC_OK && bias_fails > 0,
          "a sweep with every mean shifted by 6 standard errors fails the bias test on %zu of "
          "%zu cells with a reference",
          bias_fails, with_reference);
    mc_check_result_free(&r);
    free(shifted);

    /* A cell the sweep lacks fails as missing. */
    s = judge_csv(&b, rows, count > 0 ? count - 1 : 0, "short.csv", &r, &err);
    size_t missing = 0;
    for (size_t i = 0; !s && i < r.count; i++)
        missing += r.verdicts[i].missing;
    check(s == MC_OK && missing > 0 && r.missing == missing,
          "a sweep without one of the cells fails it as missing (%zu, counted %zu)", missing,
          r.missing);
    mc_check_result_free(&r);

    unbounded_rows(path, &b, rows, count);
    free_rows(rows, count);
    mc_bounds_free(&b);
}

/* Exact-variance bounds for uniform sampling; factor scales them. */
static bool exact_bounds(double factor, mc_bounds *b)
{
    static const char *const integrands[] = {"poly:k=2", "genz-oscillatory:d=2",
                                             "genz-continuous:d=2"};
    static const uint64_t ns[] = {16, 64};
    *b = (mc_bounds){0};
    b->items = calloc(6, sizeof *b->items);
    for (size_t i = 0; i < 3; i++) {
        mc_integrand *ig = NULL;
        mc_error err;
        if (mc_integrand_create(integrands[i], &ig, &err))
            return false;
        double var1 = ig->techniques[0].second_moment - ig->reference * ig->reference;
        bool ok = isfinite(var1) && var1 > 0.0 && ig->has_reference;
        for (size_t k = 0; ok && k < 2; k++) {
            mc_bound *x = &b->items[b->count++];
            *x = (mc_bound){.kind = MC_BOUND_VARIANCE, .n = ns[k], .replicates = 64, .seed = 3,
                            .variance_bound = factor * var1 / (double)ns[k],
                            .baseline_variance = NAN};
            x->integrand = strdup(ig->canonical);
            x->estimator = strdup("uniform");
        }
        mc_integrand_free(ig);
        if (!ok)
            return false;
    }
    return true;
}

/* False alarms of `checks` double-run checks at family-wise alpha. */
static unsigned false_alarms(const mc_bounds *b, double alpha, unsigned checks, size_t *tests,
                             double *level)
{
    unsigned alarms = 0;
    for (unsigned j = 0; j < checks; j++) {
        mc_check_options opt = {.alpha = alpha, .first_block = 2 + 2 * (uint64_t)j};
        mc_check_result r = {0};
        mc_error err;
        if (mc_check_run(b, &opt, run_cell, NULL, &r, &err)) {
            printf("# check run failed: %s\n", err.msg);
            return checks + 1;
        }
        alarms += r.failures > 0;
        *tests = r.tests;
        *level = r.level;
        mc_check_result_free(&r);
    }
    return alarms;
}

static double binomial_two_sided(unsigned k, unsigned n, double p)
{
    double upper = mc_binomial_upper(k, p, n);
    double lower = 1.0 - mc_binomial_upper(k + 1, p, n);
    return fmin(1.0, 2.0 * fmin(upper, lower));
}

static void false_alarm_rate(void)
{
    const double level = mc_sidak(0.01, 2), alpha = 0.05;
    const unsigned checks = 200;
    mc_bounds exact, tight;
    if (!check(exact_bounds(1.0, &exact) && exact_bounds(0.8, &tight),
               "exact uniform variances known for the false-alarm study")) {
        mc_bounds_free(&exact);
        mc_bounds_free(&tight);
        return;
    }
    size_t tests = 0;
    double per_run = 0.0;
    unsigned k = false_alarms(&exact, alpha, checks, &tests, &per_run);
    double p = binomial_two_sided(k, checks, alpha);
    check(p > level,
          "exact bounds, %u checks on fresh seed blocks: %u false alarms, expected %.1f at the "
          "stated rate %g (%zu tests, each run at %.3g, a test fails only if its re-run fails "
          "too: %.3g per test); binomial p = %.3g > %.3g",
          checks, k, alpha * checks, alpha, tests, per_run, per_run * per_run, p, level);
    unsigned w = false_alarms(&tight, alpha, checks, &tests, &per_run);
    double pw = binomial_two_sided(w, checks, alpha);
    check(pw < level,
          "deliberately wrong: bounds 20%% below the true variance raise %u alarms in %u "
          "checks; the binomial test rejects the stated rate (p = %.3g < %.3g)",
          w, checks, pw, level);
    mc_bounds_free(&exact);
    mc_bounds_free(&tight);
}

int main(int argc, char **argv)
{
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    input_errors();
    tail_classes();
    if (argc > 1)
        committed_bounds(argv[1]);
    else
        check(false, "usage: test_check BOUNDS.csv (reports/bounds/quick.csv)");
    false_alarm_rate();
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0)
        printf("# could not remove %s\n", tmpdir);
    return check_summary();
}
