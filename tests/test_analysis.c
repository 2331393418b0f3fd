/* test_analysis.c: the convergence fit and the figures of reports/analysis.c.
 *
 * Theory checked:
 *  - Least squares recovers the slope of noiseless points exactly (to
 *    rounding), whatever the slope: -1 (independent samples), -2 and -1.5
 *    (stratified, d = 2 and 4), -0.5.
 *  - With Gaussian noise on ln V the t interval (k - 2 dof) is exact: over
 *    N = 2000 synthetic series of k = 6 points, the number that cover the true
 *    slope is Binomial(N, 0.95); a two-sided binomial test at the suite's
 *    Sidak level accepts it. The same test rejects the normal-quantile interval
 *    (1.96 se with k = 4: coverage 0.81), so the coverage check can fail.
 *  - With the noise a real sweep has (S^2 = V chi2_{M-1} / (M-1), M = 64), the
 *    offset E ln chi2/(M-1) is the same at every n, so the fitted slope is
 *    unbiased: the mean of 400 fits lies within the Sidak-level normal
 *    quantile of its standard error from the truth.
 *  - Efficiency, relative efficiency, ranks and time to 1% on rows built with
 *    known figures: eff = 1 / (V n c), time(r) = 1 / (eff (r I)^2) exactly; a
 *    bias t of 12 is flagged and makes 0.1% unreachable when the bias exceeds
 *    it; the theoretical slopes are the rows' (-1 for uniform, the integrand's
 *    declared order for stratified), unknown when one row does not know it;
 *    a sweep.csv written before the theory_slope column reads with it unknown,
 *    and a row written with it reads back to the same bits.
 *  - Rankings: equal variances tie and a 4x difference is a strict win (ties()
 *    gives the levels); infinite variance, declared or by tail class, gets no
 *    theory slope, efficiency, time or rank; times are projected along the
 *    fitted slope or interpolated, and a zero integral has none.
 * Statistical checks: 4, family-wise level 0.01 (Sidak), seeds fixed; the
 * two of ties() run at the levels stated there. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "core/rng.h"
#include "core/stats.h"
#include "integrands/integrand.h"
#include "reports/analysis.h"
#include "reports/csv.h"
#include "tests/check.h"

enum { STAT_CHECKS = 4 };
static double level;

static double gaussian(mc_rng *r)
{
    /* Box-Muller; 1 - u keeps the logarithm finite. */
    double u = 1.0 - mc_rng_double(r), v = mc_rng_double(r);
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

static void noiseless(void)
{
    const double slopes[] = {-1.0, -2.0, -1.5, -0.5};
    double x[11], y[11];
    for (size_t s = 0; s < 4; s++) {
        for (int i = 0; i < 11; i++) {
            x[i] = log(16.0 * pow(2.0, i));
            y[i] = log(3.5) + slopes[s] * x[i];
        }
        mc_fit fit;
        bool ok = mc_fit_line(x, y, 11, 0.05, &fit);
        check(ok && fabs(fit.slope - slopes[s]) < 1e-12 &&
                  fabs(fit.intercept - log(3.5)) < 1e-10 &&
                  fabs(fit.slope_hi - fit.slope_lo) < 1e-10,
              "noiseless slope %g recovered: %.15g [%.3g, %.3g]", slopes[s], fit.slope,
              fit.slope_lo, fit.slope_hi);
    }
    mc_fit fit;
    double x2[2] = {1, 2}, y2[2] = {3, 1};
    bool two = mc_fit_line(x2, y2, 2, 0.05, &fit);
    check(two && fit.slope == -2.0 && isnan(fit.slope_lo), "two points: slope %g, no interval",
          fit.slope);
    double xs[3] = {1, 1, 1}, ys[3] = {1, 2, 3};
    check(!mc_fit_line(xs, ys, 3, 0.05, &fit) && !mc_fit_line(x2, y2, 1, 0.05, &fit),
          "no spread in x or one point: no fit");
}

/* Coverage of the 95% slope interval over trials series of k points with
 * N(0, sd^2) noise; normal_quantile uses 1.96 se (the wrong interval). */
static unsigned coverage(mc_rng *rng, unsigned trials, size_t k, bool normal_quantile)
{
    double x[16], y[16];
    unsigned covered = 0;
    for (unsigned t = 0; t < trials; t++) {
        for (size_t i = 0; i < k; i++) {
            x[i] = log(16.0) + (double)i * log(4.0);
            y[i] = 2.0 - 1.5 * x[i] + 0.3 * gaussian(rng);
        }
        mc_fit fit;
        mc_fit_line(x, y, k, 0.05, &fit);
        double lo = fit.slope_lo, hi = fit.slope_hi;
        if (normal_quantile) {
            lo = fit.slope - 1.959964 * fit.slope_stderr;
            hi = fit.slope + 1.959964 * fit.slope_stderr;
        }
        covered += lo <= -1.5 && -1.5 <= hi;
    }
    return covered;
}

/* Two-sided binomial p-value of k successes in n at rate p. */
static double binomial_two_sided(unsigned k, unsigned n, double p)
{
    double upper = mc_binomial_upper(k, p, n);
    double lower = 1.0 - mc_binomial_upper(k + 1, p, n);
    return fmin(1.0, 2.0 * fmin(upper, lower));
}

static void interval_coverage(void)
{
    mc_rng rng;
    mc_rng_seed(&rng, 20240611);
    const unsigned trials = 2000;
    unsigned c = coverage(&rng, trials, 6, false);
    double p = binomial_two_sided(c, trials, 0.95);
    check(p > level, "t interval (6 points) covers the true slope in %u of %u (%.4f, want 0.95): "
                     "binomial p = %.3g > %.3g",
          c, trials, (double)c / trials, p, level);
    unsigned w = coverage(&rng, trials, 4, true);
    double pw = binomial_two_sided(w, trials, 0.95);
    check(pw < level, "deliberately wrong normal-quantile interval (4 points) covers %u of %u "
                      "(%.4f): rejected, p = %.3g < %.3g",
          w, trials, (double)w / trials, pw, level);
}

static void chi_square_noise(void)
{
    mc_rng rng;
    mc_rng_seed(&rng, 777);
    const int reps = 400, k = 11, m = 64;
    const double truth = -2.0;
    mc_accum acc = {0};
    double x[11], y[11];
    for (int r = 0; r < reps; r++) {
        for (int i = 0; i < k; i++) {
            double n = 16.0 * pow(2.0, i), chi2 = 0.0;
            for (int j = 0; j < m - 1; j++) {
                double g = gaussian(&rng);
                chi2 += g * g;
            }
            x[i] = log(n);
            y[i] = log(0.37 * pow(n, truth) * chi2 / (m - 1));
        }
        mc_fit fit;
        mc_fit_line(x, y, (size_t)k, 0.05, &fit);
        mc_accum_add(&acc, fit.slope);
    }
    double se = sqrt(mc_accum_variance(&acc) / reps);
    double z = (acc.mean - truth) / se, crit = mc_normal_quantile(1.0 - level / 2.0);
    check(fabs(z) < crit, "chi-square noise (M = 64, 11 points): mean slope of %d fits %.5f, "
                          "truth %.1f, z = %.2f within +-%.2f",
          reps, acc.mean, truth, z, crit);
}

/* A row with known figures: variance V, cost c ns per sample, the variance
 * order the driver would record for it. */
static mc_row make_row(const char *integrand, const char *estimator, uint64_t n, double v,
                       double ns, double reference, double bias_t, double theory)
{
    mc_row r = {.theory_slope = theory};
    r.integrand = (char *)integrand;
    r.estimator = (char *)estimator;
    r.dim = 2;
    r.n = n;
    r.replicates = 64;
    r.reference = reference;
    r.variance = v;
    r.bias_stderr = sqrt(v / 64.0);
    r.bias_t = bias_t;
    r.bias = bias_t * r.bias_stderr;
    r.mean = reference + r.bias;
    r.ns_per_sample = ns;
    r.efficiency = 1.0 / (v * (double)n * ns * 1e-9);
    r.rmse = sqrt(v + r.bias * r.bias);
    r.rel_rmse = r.rmse / fabs(reference);
    r.variance_lo = v * 0.7;
    r.variance_hi = v * 1.4;
    return r;
}

static bool close_to(double a, double b) { return fabs(a - b) <= 1e-12 * fabs(b); }

static void figures(void)
{
    mc_integrand *ig = NULL;
    mc_error err;
    if (mc_integrand_create("genz-gaussian:d=2", &ig, &err)) {
        check(false, "genz-gaussian:d=2 builds: %s", err.msg);
        return;
    }
    const char *gauss = ig->canonical, *other = "poly:k=2";
    mc_row rows[16];
    size_t k = 0;
    const uint64_t ns[3] = {64, 256, 1024};
    for (int i = 0; i < 3; i++) {
        double n = (double)ns[i];
        /* uniform: V = 2/n, 10 ns; importance: V = 0.5/n, 20 ns (2x as efficient);
         * stratified: V = 1/n^2, 12 ns. */
        rows[k++] = make_row(gauss, "uniform", ns[i], 2.0 / n, 10.0, 0.5, 0.3, -1.0);
        /* importance: one row does not know its order, so neither does the series */
        rows[k++] = make_row(gauss, "importance:technique=x", ns[i], 0.5 / n, 20.0, 0.5, -0.2,
                             i == 1 ? NAN : -1.0);
        rows[k++] = make_row(gauss, "stratified:technique=uniform", ns[i], 1.0 / (n * n), 12.0,
                             0.5, 0.1, ig->stratified_slope);
        rows[k++] = make_row(other, "uniform", ns[i], 1.0 / n, 10.0, 2.0, i == 2 ? 12.0 : 0.0,
                             -1.0);
    }
    mc_analysis a;
    mc_status s = mc_analysis_build(rows, k, &a, &err);
    if (!check(s == MC_OK && a.count == 4 && a.group_count == 2,
               "%zu rows grouped into %zu series on %zu integrands", k, a.count, a.group_count)) {
        mc_analysis_free(&a);
        mc_integrand_free(ig);
        return;
    }
    const mc_group *g = &a.groups[0];
    const mc_series *best = &a.series[g->series[0]], *last = &a.series[g->series[2]];
    check(!strcmp(best->estimator, "stratified:technique=uniform") && best->rank == 1 &&
              !strcmp(last->estimator, "uniform") && last->rank == 3,
          "ranking on %s: 1 = %s, 3 = %s", g->integrand, best->estimator, last->estimator);
    const mc_series *imp = &a.series[g->series[1]];
    check(close_to(imp->rel_efficiency, 2.0) && close_to(a.series[g->uniform].rel_efficiency, 1.0),
          "importance's efficiency / uniform's = %.15g (want 2)", imp->rel_efficiency);
    check(isnan(imp->theory_slope) && !imp->slope_off,
          "importance: a row without a theory leaves the series' theory unknown (%g)",
          imp->theory_slope);
    double eff_u = 1.0 / (2.0 / 1024.0 * 1024.0 * 10e-9);
    const mc_series *u = &a.series[g->uniform];
    check(close_to(u->efficiency, eff_u) &&
              close_to(u->time[0].seconds, 1.0 / (eff_u * 0.005 * 0.005)) &&
              close_to(u->time[1].seconds, 1.0 / (eff_u * 0.0005 * 0.0005)),
          "uniform: efficiency %.6g, time to 1%% %.6g s = 1 / (eff (0.01 I)^2)", u->efficiency,
          u->time[0].seconds);
    check(u->has_fit && close_to(u->fit.slope, -1.0) && u->theory_slope == -1.0 &&
              !u->slope_off,
          "uniform: fitted slope %.12g beside theory %g", u->fit.slope, u->theory_slope);
    check(close_to(best->fit.slope, -2.0) && best->theory_slope == ig->stratified_slope,
          "stratified: fitted slope %.12g, theory %g (the integrand declares %g)",
          best->fit.slope, best->theory_slope, ig->stratified_slope);
    /* Stratified on gauss: relative RMSE 0.031 at n = 64, 0.0078 at n = 256, so 1% lies
     * between them and is read off the series, not extrapolated from n = 1024. */
    double t64 = 64 * 12e-9, t256 = 256 * 12e-9;
    double law = 1.0 / (best->efficiency * 0.005 * 0.005); /* the 1/n law from n = 1024 */
    check(best->time[0].seconds > t64 && best->time[0].seconds < t256 && best->time[0].seconds > law,
          "stratified: time to 1%% %.4g s lies between the cells at n = 64 (%.3g s) and 256 "
          "(%.3g s), above the 1/n law from n = 1024 (%.3g s)",
          best->time[0].seconds, t64, t256, law);
    check(a.row_bias[k - 1] && !a.row_bias[0] && a.series[a.groups[1].series[0]].bias_rows == 1,
          "bias flag: t = 12 flagged (level %.3g), t = 0.3 not", a.bias_level);
    /* poly's largest-n row: bias = 12 sqrt(V/64) = 0.0469 > 0.1% of 2 = 0.002. */
    const mc_series *poly = &a.series[a.groups[1].series[0]];
    check(isinf(poly->time[1].seconds) && isinf(poly->time[0].seconds) == (fabs(rows[k - 1].bias) > 0.02),
          "a significant bias of %.3g makes 0.1%% of |I| = 2 unreachable (time %g)",
          rows[k - 1].bias, poly->time[1].seconds);
    check(isnan(poly->rel_efficiency) || close_to(poly->rel_efficiency, 1.0),
          "poly: uniform against itself: %g", poly->rel_efficiency);
    mc_analysis_free(&a);
    mc_integrand_free(ig);
}

/* Drop the last field of the header line (name, with its newline) and of the
 * one row of text. */
static void drop_last_column(char *text, const char *name)
{
    char *old = strstr(text, name);
    size_t cut = strlen(name) - 1; /* the newline stays */
    memmove(old, old + cut, strlen(old + cut) + 1);
    char *end = text + strlen(text) - 1; /* the row's newline */
    *end = '\0';
    char *last = strrchr(text, ',');
    last[0] = '\n';
    last[1] = '\0';
}

static void theory_column(void)
{
    mc_row row = make_row("poly:k=2", "uniform", 16, 0.01, 5.0, 1.0 / 3.0, 0.1, -1.0);
    row.pareto_k = 0.125;
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    fprintf(mem, "%s\n", mc_csv_header);
    mc_csv_write_row(mem, &row);
    fclose(mem);
    mc_row *back = NULL;
    size_t count = 0;
    mc_error err;
    mc_status s = mc_csv_parse("now.csv", text, len, &back, &count, &err);
    check(s == MC_OK && count == 1 && back[0].theory_slope == -1.0 && back[0].pareto_k == 0.125,
          "theory_slope and pareto_k, the last two columns, read back (%g, %g)",
          count ? back[0].theory_slope : 0, count ? back[0].pareto_k : 0);
    for (size_t i = 0; i < count; i++)
        mc_row_free(&back[i]);
    free(back);
    /* The same file without pareto_k, then without theory_slope too, as
     * written before they existed. */
    drop_last_column(text, ",pareto_k\n");
    s = mc_csv_parse("older.csv", text, strlen(text), &back, &count, &err);
    check(s == MC_OK && count == 1 && back[0].theory_slope == -1.0 && isnan(back[0].pareto_k),
          "a file without pareto_k reads, k-hat unknown: %s", s ? err.msg : "ok");
    for (size_t i = 0; i < count; i++)
        mc_row_free(&back[i]);
    free(back);
    drop_last_column(text, ",theory_slope\n");
    s = mc_csv_parse("old.csv", text, strlen(text), &back, &count, &err);
    check(s == MC_OK && count == 1 && isnan(back[0].theory_slope) && back[0].n == 16,
          "a file without theory_slope reads, the theory unknown: %s", s ? err.msg : "ok");
    for (size_t i = 0; i < count; i++)
        mc_row_free(&back[i]);
    free(back);
    free(text);
}

/* A driver row of cos-power at n and M for one estimator and seed. */
static bool cos_power_row(const char *estimator, uint64_t n, uint64_t m, uint64_t seed,
                          mc_row *row)
{
    mc_cell_options opt = {.n = n, .replicates = m, .seed = seed, .threads = 1};
    mc_error err = {{0}};
    if (mc_run_cell_specs("cos-power", estimator, &opt, row, &err) == MC_OK)
        return true;
    check(false, "cos-power %s runs: %s", estimator, err.msg);
    return false;
}

/* Ties and wins. uniform and importance:technique=uniform sample cos-power
 * the same way from independent streams, so their variances are equal in
 * distribution: over 100 seeds, each seed an integrand of one report (the
 * family-wise level 0.01 Sidak-corrected over the 100), a false winner
 * anywhere has probability 0.01 and two have 5e-5, so at least 99 ties is the
 * test (M = 16). Relabelled so that importance's row at 4n stands beside
 * uniform's at n, the same estimators differ 4x in variance by construction
 * (1/n): each seed a report of one integrand (level 0.01), M = 64, the
 * observed ratio is 4 F_{63,63} against a two-sided critical F of 1.93, a
 * power of 0.998, so at least 95 strict wins in 100 is the test (P(fewer)
 * below 1e-6), and the winner must be the lower variance every time. */
static void ties(void)
{
    enum { SEEDS = 100 };
    static mc_row rows[4 * SEEDS];
    static char names[SEEDS][32];
    size_t k = 0;
    bool ok = true;
    for (uint64_t seed = 1; seed <= SEEDS && ok; seed++) {
        snprintf(names[seed - 1], sizeof names[0], "cos-power#%llu", (unsigned long long)seed);
        ok = cos_power_row("uniform", 16, 16, seed, &rows[k]) &&
             cos_power_row("importance:technique=uniform", 16, 16, seed, &rows[k + 1]) &&
             cos_power_row("uniform", 16, 64, seed, &rows[2 * SEEDS + k]) &&
             cos_power_row("importance:technique=uniform", 64, 64, seed, &rows[2 * SEEDS + k + 1]);
        k += 2;
    }
    if (!ok)
        return;
    for (size_t i = 0; i < 2 * SEEDS; i++) {
        free(rows[i].integrand);
        free(rows[2 * SEEDS + i].integrand);
        rows[i].integrand = names[i / 2];
        rows[2 * SEEDS + i].integrand = names[i / 2];
    }
    for (size_t i = 1; i < 2 * SEEDS; i += 2)
        rows[2 * SEEDS + i].n = 16;
    mc_analysis a;
    mc_error err = {{0}};
    size_t tied = 0, wins = 0, right = 0;
    mc_status s = mc_analysis_build(rows, 2 * SEEDS, &a, &err);
    for (size_t g = 0; s == MC_OK && g < a.group_count; g++)
        tied += a.groups[g].winner == SIZE_MAX && a.groups[g].tied == 2;
    check(s == MC_OK && tied >= 99 && a.rank_level < 0.011 / SEEDS,
          "uniform and importance:technique=uniform on cos-power (equal variance): tied in %zu "
          "of %d seeds (level %.3g per integrand)",
          tied, SEEDS, a.rank_level);
    mc_analysis_free(&a);
    double win_level = 1.0;
    for (size_t i = 0; i < 2 * SEEDS && s == MC_OK; i += 2) {
        s = mc_analysis_build(rows + 2 * SEEDS + i, 2, &a, &err);
        const mc_group *gr = &a.groups[0];
        win_level = a.rank_level;
        if (s == MC_OK && gr->winner != SIZE_MAX) {
            wins++;
            right += !strcmp(a.series[gr->winner].estimator, "importance:technique=uniform");
        }
        mc_analysis_free(&a);
    }
    check(s == MC_OK && wins >= 95 && right == wins && win_level == 0.01,
          "a 4x variance difference: a strict win in %zu of %d seeds (level %g), the lower "
          "variance in %zu of them",
          wins, SEEDS, win_level, right);
    for (size_t i = 0; i < 4 * SEEDS; i++) {
        rows[i].integrand = NULL;
        mc_row_free(&rows[i]);
    }
}

/* Infinite variance: rows that declare it, or whose tail class is infinite,
 * give their series no theory, efficiency, time or rank; the other series
 * still rank. Time to accuracy: along the fitted slope, never below one
 * sample, never past a bias floor; a zero integral has no relative time. */
static void infinite_and_times(void)
{
    mc_row rows[12];
    size_t k = 0;
    const uint64_t ns[3] = {64, 256, 1024};
    const char *ig = "inverse-power:p=0.75,s=0.3";
    for (int i = 0; i < 3; i++) {
        double n = (double)ns[i];
        rows[k] = make_row(ig, "uniform", ns[i], 2.0 / n, 10.0, 4.0, 0.1, -1.0);
        rows[k++].second_moment_infinite = true;
        rows[k] = make_row(ig, "importance:technique=power", ns[i], 1.0 / n, 10.0, 4.0, 0.1, -1.0);
        rows[k++].pareto_k = i == 2 ? 0.7 : 0.2; /* the tail fit finds it at the largest n */
        /* stratified, V = 1/n^2: 1% of 4 is reached at n = 25 (projected down) */
        rows[k++] = make_row(ig, "stratified:technique=uniform", ns[i], 1.0 / (n * n), 10.0, 4.0,
                             0.1, -2.0);
        rows[k++] = make_row("zero", "uniform", ns[i], 1.0 / n, 10.0, 0.0, 0.0, -1.0);
    }
    for (size_t i = 0; i < k; i++)
        if (!strcmp(rows[i].integrand, "zero")) {
            rows[i].mean = rows[i].bias = 0.0;
        }
    mc_analysis a;
    mc_error err = {{0}};
    mc_status s = mc_analysis_build(rows, k, &a, &err);
    if (!check(s == MC_OK && a.group_count == 2, "infinite-variance rows analyse")) {
        mc_analysis_free(&a);
        return;
    }
    const mc_group *g = &a.groups[0];
    size_t flagged = 0, crowned = 0, theory = 0;
    for (size_t i = 0; i < g->count; i++) {
        const mc_series *se = &a.series[g->series[i]];
        if (strcmp(se->estimator, "stratified:technique=uniform")) {
            flagged += se->infinite_variance && se->rank == 0 && isnan(se->efficiency) &&
                       se->time[0].kind == MC_TIME_NONE;
            theory += !isnan(se->theory_slope);
        }
        crowned += g->winner == g->series[i] && se->infinite_variance;
    }
    check(flagged == 2 && theory == 0 && crowned == 0 && g->ranked == 1,
          "declared and tail-class infinite series: %zu of 2 flagged without rank, efficiency "
          "or time; %zu with a theory slope; %zu crowned; %zu ranked",
          flagged, theory, crowned, g->ranked);
    const mc_series *st = NULL;
    for (size_t i = 0; i < g->count; i++)
        if (!strcmp(a.series[g->series[i]].estimator, "stratified:technique=uniform"))
            st = &a.series[g->series[i]];
    /* Projected down from n = 64 along slope -2: V(n) = 1/n^2 = (0.04)^2 at n = 25. */
    double want = 25.0 * 10e-9;
    check(st && st->time[0].kind == MC_TIME_PROJECTED && fabs(st->time[0].seconds - want) < 1e-9 * want &&
              st->time[0].lo <= want && st->time[0].hi >= want,
          "stratified, 1%% below the measured n: projected along its slope -2 to n = 25 "
          "(%.4g s, [%.4g, %.4g])",
          st ? st->time[0].seconds : NAN, st ? st->time[0].lo : NAN, st ? st->time[0].hi : NAN);
    /* 0.1% of 4 is reached at n = 250: interpolated between n = 64 and 256. */
    check(st && st->time[1].kind == MC_TIME_INTERPOLATED,
          "stratified, 0.1%% between measured cells: %s", st ? mc_time_kind_name(st->time[1].kind) : "");
    const mc_series *z = &a.series[a.groups[1].series[0]];
    check(z->zero_integral && z->time[0].kind == MC_TIME_NONE && !z->time[0].bias_floor,
          "a zero integral has no time to a relative error (not a bias floor)");
    mc_analysis_free(&a);
}

int main(void)
{
    level = mc_sidak(0.01, STAT_CHECKS);
    noiseless();
    interval_coverage();
    chi_square_noise();
    figures();
    theory_column();
    ties();
    infinite_and_times();
    return check_summary();
}
