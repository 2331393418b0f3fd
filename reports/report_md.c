/* report_md.c: DIR/report.md (report_md.h).
 *
 * Layout: provenance (version, command line, replicates, seeds, threads); per
 * integrand the lowest variance at equal n (a winner or a tie, by F-test) and
 * the least time to 1% and 0.1%; the matrix of efficiency
 * relative to uniform; one section per integrand with its ranked table (fitted
 * slope and its 95% interval beside the theory, flags) and its two charts; the
 * suite chart; every flagged row; and how each figure is computed, so the page
 * reads on its own. All figures come from reports/analysis.c, and
 * reports/summary.c writes the same ones to summary.csv. */
#include "reports/report_md.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#endif
#include <stdbool.h>

#include "core/file.h"
#include "core/pareto.h"
#include "core/spec.h"
#include "reports/analysis.h"
#include "reports/plots.h"
#include "reports/summary.h"

#ifndef MC_VERSION
#error "MC_VERSION must be defined (the top-level meson.build passes the project version)"
#endif

/* A duration in the unit a reader thinks in. */
static void format_time(char *buf, size_t size, double s)
{
    if (isnan(s))
        snprintf(buf, size, "n/a");
    else if (isinf(s))
        snprintf(buf, size, "never (bias floor)");
    else if (s < 1e-6)
        snprintf(buf, size, "%.3g ns", s * 1e9);
    else if (s < 1e-3)
        snprintf(buf, size, "%.3g µs", s * 1e6);
    else if (s < 1.0)
        snprintf(buf, size, "%.3g ms", s * 1e3);
    else if (s < 120.0)
        snprintf(buf, size, "%.3g s", s);
    else if (s < 7200.0)
        snprintf(buf, size, "%.3g min", s / 60.0);
    else if (s < 3.0 * 86400.0)
        snprintf(buf, size, "%.3g h", s / 3600.0);
    else if (s < 3.0 * 365.25 * 86400.0)
        snprintf(buf, size, "%.3g days", s / 86400.0);
    else
        snprintf(buf, size, "%.3g years", s / (365.25 * 86400.0));
}

/* A series' time to an accuracy with how it was found, or why there is none. */
static void format_estimate(char *buf, size_t size, const mc_series *se, int k)
{
    const mc_time_estimate *t = &se->time[k];
    char x[32], lo[32], hi[32];
    if (se->infinite_variance)
        snprintf(buf, size, "none (infinite variance)");
    else if (se->undefined_variance)
        snprintf(buf, size, "none (undefined variance)");
    else if (se->zero_integral)
        snprintf(buf, size, "zero integral");
    else if (t->kind == MC_TIME_NONE)
        snprintf(buf, size, "n/a");
    else if (t->bias_floor)
        snprintf(buf, size, "never (bias floor)");
    else {
        format_time(x, sizeof x, t->seconds);
        format_time(lo, sizeof lo, t->lo);
        format_time(hi, sizeof hi, t->hi);
        if (t->kind == MC_TIME_PROJECTED && strcmp(lo, hi))
            snprintf(buf, size, "%s (projected, %s to %s)", x, lo, hi);
        else
            snprintf(buf, size, "%s (%s)", x, mc_time_kind_name(t->kind));
    }
}

static void format_ratio(char *buf, size_t size, double r)
{
    if (isnan(r))
        snprintf(buf, size, "n/a");
    else if (isinf(r))
        snprintf(buf, size, "inf (zero variance)");
    else
        snprintf(buf, size, "%.3g×", r);
}

static void format_real(char *buf, size_t size, double x)
{
    if (isnan(x))
        snprintf(buf, size, "n/a");
    else
        snprintf(buf, size, "%.4g", x);
}

static void put_range(mc_strbuf *md, const char *what, uint64_t lo, uint64_t hi)
{
    if (lo == hi)
        mc_strbuf_printf(md, "%s %llu", what, (unsigned long long)lo);
    else
        mc_strbuf_printf(md, "%s %llu to %llu", what, (unsigned long long)lo,
                         (unsigned long long)hi);
}

/* The floating-point mode the sweep ran in: subnormals flushed or kept
 * (tests/test_stability.c compares results with flush-to-zero on and off). */
static const char *float_mode(void)
{
#if defined(__x86_64__) || defined(__i386__)
    unsigned csr = _mm_getcsr();
    bool ftz = csr & 0x8000, daz = csr & 0x0040;
    if (ftz && daz)
        return "subnormals flushed (MXCSR flush-to-zero and denormals-are-zero on)";
    if (ftz || daz)
        return ftz ? "MXCSR flush-to-zero on, denormals-are-zero off"
                   : "MXCSR denormals-are-zero on, flush-to-zero off";
    return "IEEE 754 with subnormals (MXCSR flush-to-zero and denormals-are-zero off)";
#else
    return "the platform's default";
#endif
}

static void provenance(mc_strbuf *md, const mc_analysis *a, const char *command_line)
{
    mc_strbuf_printf(md, "# mcvar report\n\nProduced by mcvar %s with\n\n```\n%s\n```\n\n",
                     MC_VERSION, command_line ? command_line : "(command line not recorded)");
    mc_strbuf_printf(md, "Floating point: %s.\n\n", float_mode());
    if (a->row_count == 0) {
        mc_strbuf_printf(md, "The sweep produced no rows.\n\n");
        return;
    }
    uint64_t m_lo = UINT64_MAX, m_hi = 0, n_lo = UINT64_MAX, n_hi = 0, s_lo = UINT64_MAX, s_hi = 0;
    int tlo = a->rows[0].threads, thi = tlo;
    for (size_t i = 0; i < a->row_count; i++) {
        const mc_row *r = &a->rows[i];
        m_lo = r->replicates < m_lo ? r->replicates : m_lo;
        m_hi = r->replicates > m_hi ? r->replicates : m_hi;
        n_lo = r->n < n_lo ? r->n : n_lo;
        n_hi = r->n > n_hi ? r->n : n_hi;
        s_lo = r->seed < s_lo ? r->seed : s_lo;
        s_hi = r->seed > s_hi ? r->seed : s_hi;
        tlo = r->threads < tlo ? r->threads : tlo;
        thi = r->threads > thi ? r->threads : thi;
    }
    mc_strbuf_printf(md, "%zu cells: %zu integrands, %zu (integrand, estimator) series; ",
                     a->row_count, a->group_count, a->count);
    put_range(md, "M =", m_lo, m_hi);
    mc_strbuf_printf(md, " replicates per cell; ");
    put_range(md, "n =", n_lo, n_hi);
    mc_strbuf_printf(md, "; ");
    put_range(md, "seed", s_lo, s_hi);
    if (tlo == thi)
        mc_strbuf_printf(md, "; %d thread%s.", tlo, tlo == 1 ? "" : "s");
    else
        mc_strbuf_printf(md, "; %d to %d threads.", tlo, thi);
    mc_strbuf_printf(md, " Every column of sweep.csv but the timing ones is reproducible from "
                         "the command line above; times are thread CPU time on the machine "
                         "that ran it.\n\n");
}

/* The estimators of tie group 1 of group g, as `a`, `b`, ... */
static void tie_set(mc_strbuf *md, const mc_analysis *a, size_t g)
{
    const mc_group *gr = &a->groups[g];
    for (size_t i = 0, k = 0; i < gr->count; i++) {
        const mc_series *se = &a->series[gr->series[i]];
        if (se->tie_group == 1)
            mc_strbuf_printf(md, "%s`%s`", k++ ? ", " : "", se->estimator);
    }
}

static void winners(mc_strbuf *md, const mc_analysis *a)
{
    mc_strbuf_printf(md, "## Which estimator wins\n\n"
                         "Two questions, two answers. **Lowest variance at equal n**: the "
                         "series are compared at the largest n they all measured; a winner is "
                         "declared only when an F-test (two-sided) of the runner-up's variance "
                         "against it rejects equality at level %.3g per integrand (Sidak, "
                         "family-wise %g over the integrands), otherwise the row says *tie* and "
                         "names the tied set (every series not significantly above the lowest). "
                         "**Least time to 1%%**: the CPU time one estimate needs for a relative "
                         "RMSE of 1%%, on the point estimates (no test; see each time's "
                         "interval). Series with an infinite or undefined variance take part in "
                         "neither.\n\n"
                         "| integrand | lowest variance at equal n | n | runner-up's F-test p | "
                         "least time to 1%% | its time to 1%% | its time to 0.1%% | uniform's time "
                         "to 1%% |\n|---|---|---|---|---|---|---|---|\n",
                     a->rank_level, MC_ANALYSIS_ALPHA);
    for (size_t g = 0; g < a->group_count; g++) {
        const mc_group *gr = &a->groups[g];
        mc_strbuf_printf(md, "| `%s` | ", gr->integrand);
        bool all_infinite = true;
        for (size_t i = 0; i < gr->count; i++)
            all_infinite &= a->series[gr->series[i]].infinite_variance ||
                            a->series[gr->series[i]].undefined_variance;
        if (gr->ranked == 0)
            mc_strbuf_printf(md, "none ranked (%s) | | |",
                             all_infinite ? "infinite or undefined variance" : "no common n");
        else {
            if (gr->winner != SIZE_MAX)
                mc_strbuf_printf(md, "`%s`", a->series[gr->winner].estimator);
            else {
                mc_strbuf_printf(md, "tie: ");
                tie_set(md, a, g);
            }
            char p[32];
            format_real(p, sizeof p, gr->runner_up_p);
            mc_strbuf_printf(md, " | %llu | %s |", (unsigned long long)gr->compare_n,
                             gr->ranked < 2 ? "n/a (one series)" : p);
        }
        char t1[160], t01[160], tu[160];
        if (gr->fastest == SIZE_MAX) {
            mc_strbuf_printf(md, " none | | |");
        } else {
            const mc_series *f = &a->series[gr->fastest];
            format_estimate(t1, sizeof t1, f, 0);
            format_estimate(t01, sizeof t01, f, 1);
            mc_strbuf_printf(md, " `%s` | %s | %s |", f->estimator, t1, t01);
        }
        size_t u = gr->uniform;
        if (u == SIZE_MAX)
            snprintf(tu, sizeof tu, "n/a");
        else
            format_estimate(tu, sizeof tu, &a->series[u], 0);
        mc_strbuf_printf(md, " %s |\n", tu);
    }
    mc_strbuf_printf(md, "\n");
}

/* The sweep's estimators in order of first appearance. */
static size_t distinct_estimators(const mc_analysis *a, const char **names)
{
    size_t k = 0;
    for (size_t s = 0; s < a->count; s++) {
        size_t i = 0;
        while (i < k && strcmp(names[i], a->series[s].estimator))
            i++;
        if (i == k)
            names[k++] = a->series[s].estimator;
    }
    return k;
}

static void efficiency_matrix(mc_strbuf *md, const mc_analysis *a)
{
    const char **names = malloc((a->count ? a->count : 1) * sizeof *names);
    if (!names)
        return;
    size_t k = distinct_estimators(a, names);
    mc_strbuf_printf(md, "## Efficiency relative to uniform\n\n"
                         "Each entry is the estimator's efficiency over uniform sampling's on the "
                         "same integrand: how many times less CPU time it needs for the same "
                         "variance. Bold: tie group 1 of the variance ranking (one bold entry: a "
                         "declared winner; several: a tie); blank: not applicable or not "
                         "run.\n\n");
    for (size_t e = 0; e < k; e++)
        mc_strbuf_printf(md, "- E%zu: `%s`\n", e + 1, names[e]);
    mc_strbuf_printf(md, "\n| integrand |");
    for (size_t e = 0; e < k; e++)
        mc_strbuf_printf(md, " E%zu |", e + 1);
    mc_strbuf_printf(md, "\n|---|");
    for (size_t e = 0; e < k; e++)
        mc_strbuf_printf(md, "---|");
    mc_strbuf_printf(md, "\n");
    for (size_t g = 0; g < a->group_count; g++) {
        mc_strbuf_printf(md, "| `%s` |", a->groups[g].integrand);
        for (size_t e = 0; e < k; e++) {
            const mc_series *se = NULL;
            for (size_t i = 0; i < a->groups[g].count; i++)
                if (!strcmp(a->series[a->groups[g].series[i]].estimator, names[e]))
                    se = &a->series[a->groups[g].series[i]];
            if (!se) {
                mc_strbuf_printf(md, " |");
                continue;
            }
            char rel[64];
            if (se->infinite_variance)
                snprintf(rel, sizeof rel, "none (infinite variance)");
            else
                format_ratio(rel, sizeof rel, se->rel_efficiency);
            bool win = se->tie_group == 1;
            mc_strbuf_printf(md, " %s%s%s |", win ? "**" : "", rel, win ? "**" : "");
        }
        mc_strbuf_printf(md, "\n");
    }
    mc_strbuf_printf(md, "\n");
    free(names);
}

static void series_flags(mc_strbuf *md, const mc_analysis *a, size_t s, bool drawn)
{
    const mc_series *se = &a->series[s];
    bool any = false;
#define FLAG(...)                                                                                  \
    do {                                                                                           \
        mc_strbuf_printf(md, any ? "; " : "");                                                     \
        mc_strbuf_printf(md, __VA_ARGS__);                                                         \
        any = true;                                                                                \
    } while (0)
    if (se->infinite_variance)
        FLAG("**infinite variance** (%s): no theory slope, efficiency, time or rank",
             a->rows[se->at].second_moment_infinite ? "the integrand declares its second moment "
                                                      "infinite"
                                                    : "tail fit k-hat >= 1/2");
    if (se->undefined_variance)
        FLAG("**undefined variance** at the largest n: no rank");
    if (se->zero_integral)
        FLAG("zero integral: no relative error to reach");
    if (se->bias_rows)
        FLAG("**bias** in %zu of %zu rows", se->bias_rows, se->count);
    if (se->nonfinite)
        FLAG("**%llu nonfinite** samples", (unsigned long long)se->nonfinite);
    if (se->slope_off)
        FLAG("**slope off theory**");
    if (se->slope_too_few)
        FLAG("slope: too few points (%zu) to test against theory", se->fit.points);
    if (se->unreliable_rows && a->rows[se->at].replicates <= 9)
        FLAG("too few replicates to judge the tails (M = %llu)",
             (unsigned long long)a->rows[se->at].replicates);
    else if (se->unreliable_rows)
        FLAG("heavy tails: variance unreliable in %zu rows", se->unreliable_rows);
    if (se->zero_rows)
        FLAG("zero variance (to rounding) in %zu of %zu rows", se->zero_rows, se->count);
    if (drawn && !mc_plot_series_drawn(a, s, "variance"))
        FLAG("not on the charts (no variance above rounding)");
#undef FLAG
    if (!any)
        mc_strbuf_printf(md, "none");
}

static void plot_links(mc_strbuf *md, const mc_analysis *a, size_t g, bool drawn)
{
    if (!drawn)
        return;
    const char *kinds[2] = {"variance", "rmse-time"};
    const char *alts[2] = {"variance against n", "relative RMSE against CPU time"};
    for (int k = 0; k < 2; k++) {
        bool any = false;
        for (size_t i = 0; i < a->groups[g].count; i++)
            any |= mc_plot_series_drawn(a, a->groups[g].series[i], kinds[k]);
        if (!any)
            continue;
        char stem[128];
        mc_plot_stem(stem, sizeof stem, kinds[k], a, g);
        mc_strbuf_printf(md, "![%s](plots/%s.svg)\n([PNG](plots/%s.png))\n\n", alts[k], stem, stem);
    }
}

static void integrand_section(mc_strbuf *md, const mc_analysis *a, size_t g, bool drawn)
{
    const mc_group *gr = &a->groups[g];
    const mc_row *first = &a->rows[a->series[gr->series[0]].at];
    mc_strbuf_printf(md, "### `%s`\n\n", gr->integrand);
    char ref[64];
    format_real(ref, sizeof ref, first->reference);
    mc_strbuf_printf(md, "Reference %s; %d primary dimension%s.\n\n", ref, first->dim,
                     first->dim == 1 ? "" : "s");
    if (gr->ranked)
        mc_strbuf_printf(md, "Rank: by variance at n = %llu (1 = lowest); tie group 1 holds the "
                             "lowest and every series an F-test at level %.3g does not put "
                             "above it.\n\n",
                         (unsigned long long)gr->compare_n, a->rank_level);
    mc_strbuf_printf(md, "| rank | tie group | estimator | n | variance | efficiency (1/s) | "
                         "/ uniform | time to 1%% | time to 0.1%% | slope [95%% CI] | theory | "
                         "flags |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < gr->count; i++) {
        size_t s = gr->series[i];
        const mc_series *se = &a->series[s];
        const mc_row *at = &a->rows[se->at];
        char var[64], eff[64], rel[64], t1[160], t01[160], slope[96], theory[48];
        char rank[16], group[16];
        format_real(var, sizeof var, at->variance);
        format_real(eff, sizeof eff, se->efficiency);
        format_ratio(rel, sizeof rel, se->rel_efficiency);
        if (se->infinite_variance)
            snprintf(eff, sizeof eff, "none (infinite variance)");
        format_estimate(t1, sizeof t1, se, 0);
        format_estimate(t01, sizeof t01, se, 1);
        snprintf(rank, sizeof rank, "%d", se->rank);
        snprintf(group, sizeof group, "%d", se->tie_group);
        if (!se->rank)
            snprintf(rank, sizeof rank, "none");
        if (!se->tie_group)
            group[0] = 0;
        if (!se->has_fit)
            snprintf(slope, sizeof slope, "n/a");
        else if (isnan(se->fit.slope_lo))
            snprintf(slope, sizeof slope, "%.3f (%zu points, no interval)", se->fit.slope,
                     se->fit.points);
        else
            snprintf(slope, sizeof slope, "%.3f [%.3f, %.3f]", se->fit.slope, se->fit.slope_lo,
                     se->fit.slope_hi);
        if (se->infinite_variance)
            snprintf(theory, sizeof theory, "none (infinite variance)");
        else if (isnan(se->theory_slope))
            snprintf(theory, sizeof theory, "unknown");
        else
            snprintf(theory, sizeof theory, "%.3f", se->theory_slope);
        mc_strbuf_printf(md, "| %s | %s | `%s` | %llu | %s | %s | %s | %s | %s | %s | %s | ", rank,
                         group, se->estimator, (unsigned long long)at->n, var, eff, rel, t1, t01,
                         slope, theory);
        series_flags(md, a, s, drawn);
        mc_strbuf_printf(md, " |\n");
    }
    mc_strbuf_printf(md, "\n");
    plot_links(md, a, g, drawn);
}

static void flagged_rows(mc_strbuf *md, const mc_analysis *a)
{
    mc_strbuf_printf(md, "## Flags\n\n### Bias\n\nTwo-sided t-test of bias / bias_stderr, M - 1 "
                         "degrees of freedom, per-row level %.3g (Sidak, family-wise %g over the "
                         "rows with a reference).\n\n",
                     a->bias_level, MC_ANALYSIS_ALPHA);
    size_t k = 0;
    for (size_t i = 0; i < a->row_count; i++) {
        if (!a->row_bias[i])
            continue;
        const mc_row *r = &a->rows[i];
        if (k++ == 0)
            mc_strbuf_printf(md, "| integrand | estimator | n | mean | reference | bias | "
                                 "bias_stderr | t |\n|---|---|---|---|---|---|---|---|\n");
        mc_strbuf_printf(md, "| `%s` | `%s` | %llu | %.10g | %.10g | %.4g | %.4g | %.3g |\n",
                         r->integrand, r->estimator, (unsigned long long)r->n, r->mean,
                         r->reference, r->bias, r->bias_stderr, r->bias_t);
    }
    mc_strbuf_printf(md, k ? "\n" : "None.\n\n");

    mc_strbuf_printf(md, "### Nonfinite samples\n\nNaN or infinite sample values, counted and "
                         "never replaced by 0.\n\n");
    k = 0;
    for (size_t i = 0; i < a->row_count; i++) {
        const mc_row *r = &a->rows[i];
        if (!r->nonfinite)
            continue;
        if (k++ == 0)
            mc_strbuf_printf(md, "| integrand | estimator | n | nonfinite |\n|---|---|---|---|\n");
        mc_strbuf_printf(md, "| `%s` | `%s` | %llu | %llu |\n", r->integrand, r->estimator,
                         (unsigned long long)r->n, (unsigned long long)r->nonfinite);
    }
    mc_strbuf_printf(md, k ? "\n" : "None.\n\n");

    mc_strbuf_printf(md, "### Convergence slopes off theory\n\nThe theory lies outside the "
                         "slope's interval at level %.3g (Sidak, family-wise %g over the series "
                         "with three or more points).\n\n",
                     a->slope_level, MC_ANALYSIS_ALPHA);
    k = 0;
    for (size_t s = 0; s < a->count; s++) {
        const mc_series *se = &a->series[s];
        if (!se->slope_off)
            continue;
        if (k++ == 0)
            mc_strbuf_printf(md, "| integrand | estimator | slope | stderr | theory |\n"
                                 "|---|---|---|---|---|\n");
        mc_strbuf_printf(md, "| `%s` | `%s` | %.3f | %.3f | %.3f |\n", se->integrand,
                         se->estimator, se->fit.slope, se->fit.slope_stderr, se->theory_slope);
    }
    mc_strbuf_printf(md, k ? "\n" : "None.\n\n");

    mc_strbuf_printf(md, "### Unreliable variance\n\nRows whose variance diagnostic fired "
                         "(sweep.csv's variance_unreliable: a tail of the sample contributions "
                         "whose fit k-hat cannot show a finite fourth moment, or replicates "
                         "whose kurtosis makes the variance's own error above 1/2, so that the "
                         "chi-square interval is not to be trusted). The tail class is light "
                         "for k-hat < 1/4, heavy (finite variance, a widened interval) below "
                         "1/2, infinite (no variance, no efficiency) above. Zero-variance rows, "
                         "whose spread is rounding, are left out.\n\n");
    k = 0;
    for (size_t i = 0; i < a->row_count; i++) {
        const mc_row *r = &a->rows[i];
        if (!r->variance_unreliable || mc_row_zero_variance(r))
            continue;
        if (k++ == 0)
            mc_strbuf_printf(md, "| integrand | estimator | n | k-hat | tail class | "
                                 "excess kurtosis | max weight |\n"
                                 "|---|---|---|---|---|---|---|\n");
        mc_strbuf_printf(md, "| `%s` | `%s` | %llu | %.3g | %s | %.3g | %.3g |\n", r->integrand,
                         r->estimator, (unsigned long long)r->n, r->pareto_k,
                         mc_tail_class_name(mc_tail_class_of(r->pareto_k)), r->kurtosis,
                         r->max_weight);
    }
    mc_strbuf_printf(md, k ? "\n" : "None.\n\n");
}

static void how_to_read(mc_strbuf *md)
{
    mc_strbuf_printf(
        md,
        "## How to read this\n\n"
        "- **variance**: the unbiased S² of the M replicate estimates, each made of n inner "
        "evaluations; the charts' bars are its 95%% chi-square interval.\n"
        "- **efficiency** = 1 / (variance × t_n), with t_n = n × ns_per_sample × 1e-9 the CPU "
        "seconds of one estimate; **/ uniform** divides it by uniform sampling's on the same "
        "integrand.\n"
        "- **time to r**: the CPU time of one estimate whose RMSE is r |I|, I the reference "
        "(the mean where none is known; *zero integral* where I = 0), marked with how it was "
        "found. *measured*: a cell has that RMSE; *interpolated*: log-log between the two "
        "measured cells that bracket it; *projected*: outside the measured n, along the "
        "series' own fitted slope from the nearest measured cell, V(n) = V_A (n / n_A)^slope, "
        "to the n where V reaches (r |I|)² (less bias² when that cell's bias test fires); the "
        "range after it is the optimistic and pessimistic projection over the slope's 95%% "
        "interval and the cell's 95%% variance interval. *never (bias floor)*: the significant "
        "bias alone exceeds the target. No time is below one sample's cost. sweep.csv's "
        "time_to_1pct_s is the per-cell figure along the 1/n law; summary.csv has these "
        "series answers.\n"
        "- **slope**: least squares of ln variance on ln n with a Student-t 95%% interval "
        "(points - 2 degrees of freedom); -1 is the rate of every estimator made of "
        "independent samples, stratified sampling of a smooth integrand reaches -(1 + 2/d).\n"
        "- **rank**: by variance at equal n on the integrand (1 = lowest); **tie group**: "
        "series an F-test cannot separate from their group's lowest share its number, so a "
        "winner is declared only when group 1 has one member. It answers \"lowest variance at "
        "equal n\"; the time columns answer \"least time to a target error\". Infinite "
        "variance (declared by the integrand or a tail fit k-hat >= 1/2) gets no theory slope, "
        "efficiency, time or rank.\n"
        "- Every figure of these tables is also in summary.csv, one line per series.\n\n");
}

mc_status mc_report_write(const char *dir, const mc_row *rows, size_t count,
                          const char *command_line, mc_error *err)
{
    mc_analysis a;
    mc_status status = mc_analysis_build(rows, count, &a, err);
    if (status) {
        mc_analysis_free(&a);
        return status;
    }
    status = mc_summary_write(dir, &a, err);
    if (status) {
        mc_analysis_free(&a);
        return status;
    }
    bool drawn = false;
    mc_error plot_err = {{0}};
    mc_status plot_status = mc_plots_write_analysis(dir, &a, &drawn, &plot_err);

    mc_strbuf md = {0};
    provenance(&md, &a, command_line);
    if (plot_status)
        mc_strbuf_printf(&md, "**The charts could not be drawn**: %s\n\n", plot_err.msg);
    else if (!drawn)
        mc_strbuf_printf(&md, "*No charts: gnuplot was not found when this report was written. "
                              "The chart data and script are in plots/; install gnuplot and run "
                              "`gnuplot plots.gp` there.*\n\n");
    if (a.row_count) {
        winners(&md, &a);
        efficiency_matrix(&md, &a);
        if (drawn && mc_plot_efficiency_drawn(&a)) {
            char stem[64];
            mc_plot_stem(stem, sizeof stem, "efficiency", &a, 0);
            mc_strbuf_printf(&md, "![efficiency relative to uniform](plots/%s.svg)\n"
                                  "([PNG](plots/%s.png))\n\n", stem, stem);
        }
        mc_strbuf_printf(&md, "## Per integrand\n\n");
        for (size_t g = 0; g < a.group_count; g++)
            integrand_section(&md, &a, g, drawn);
        flagged_rows(&md, &a);
        how_to_read(&md);
    }
    mc_strbuf path = {0};
    mc_strbuf_printf(&path, "%s/report.md", dir);
    status = mc_write_file_atomic(path.data, md.data, md.len, err);
    mc_strbuf_free(&path);
    mc_strbuf_free(&md);
    mc_analysis_free(&a);
    if (!status && plot_status) {
        if (err)
            *err = plot_err;
        status = plot_status;
    }
    return status;
}
