/* test_rqmc_estimators.c: the estimators under the samplers (sampler=), against
 * the theory of randomized quasi-Monte Carlo (Owen 1997, "Scrambled net
 * variance for integrals of smooth functions"; Christensen, Kensler and
 * Kilpatrick 2018, "Progressive Multi-Jittered Sample Sequences").
 *
 * 1. Unbiasedness: every estimator that takes a sampler (uniform, importance,
 *    splitting, roulette, mis) under every sampler but independent (which
 *    tests/test_estimators covers), on every applicable cell of the default
 *    suite but inverse-power (infinite variance: no t-test), at n = 256 = 2^8;
 *    the t statistic of M = 128 randomizations about the exact integral,
 *    two-sided at alpha = 1e-3 with a Sidak correction over all cells. Each
 *    randomization makes every point uniform, so each estimate is unbiased.
 * 2. Slopes: uniform under sobol and pmj02 has Var ~ n^-3 (log n)^(s-1) on
 *    smooth 2-D integrands and n^-1.5 across a discontinuity (the disk). A
 *    least-squares fit of log S^2 on log n over n = 2^6 .. 2^14 (M = 128) must
 *    be within 0.3 of -3 on the smooth 2-D Genz integrands and within 0.25 of
 *    -1.5 on `disk`; the rows' theory_slope says -3 and -1.5.
 * 3. Independent is today's stream: `sampler=independent` spelled out (also
 *    with padding=global) gives the same canonical spec and the same replicate
 *    values bit for bit as the estimator without the key.
 * 4. Keys: sampler keys are accepted only beside a sampler that has them;
 *    stratified takes no sampler; the canonical spec carries the sampler's
 *    keys.
 * 5. Pixels: importance:technique=light,sampler=sobol and mis:sampler=pmj02
 *    render the same image (mean and variance of every pixel and channel)
 *    with 1 and 2 threads. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "bench/harness/image.h"
#include "core/stats.h"
#include "estimators/estimators.h"
#include "tests/cells.h"
#include "tests/check.h"

static const char *const sampled_estimators[] = {"uniform", "importance", "splitting",
                                                 "roulette", "mis", NULL};
static const char *const rqmc_samplers[] = {"lhs", "halton", "sobol", "pmj02", "lattice",
                                            "sobol,scramble=lms-shift", "sobol,padding=global",
                                            NULL};

static void test_unbiased(void)
{
    const uint64_t n = 256, m = 128;
    size_t cells = 0;
    for (int pass = 0; pass < 2; pass++) {
        double level = pass ? mc_sidak(1e-3, (double)cells) : 0;
        size_t failed = 0;
        for (const char *const *is = mc_suite_default; *is; is++) {
            if (!strncmp(*is, "inverse-power", 13))
                continue;
            mc_integrand *ig = make_integrand(*is);
            for (const char *const *es = sampled_estimators; ig && *es; es++)
                for (const char *const *ss = rqmc_samplers; *ss; ss++) {
                    char spec[128];
                    snprintf(spec, sizeof spec, "%s:sampler=%s", *es, *ss);
                    mc_estimator *est = make_estimator(spec);
                    mc_plan *plan = est ? bind(est, ig) : NULL;
                    mc_row row;
                    if (plan && !pass)
                        cells++;
                    else if (plan && run(ig, est, plan, n, m, 2, &row)) {
                        /* An exact estimator has only rounding left. */
                        bool exact = row.variance <= 1e-24 * row.reference * row.reference;
                        double p = exact ? (fabs(row.bias) <= 1e-12 * fabs(row.reference))
                                         : mc_student_t_two_sided(row.bias_t, (double)(m - 1));
                        bool ok = p > level && row.nonfinite == 0;
                        failed += !ok;
                        if (!ok)
                            check(false, "unbiased: %s %s: mean %.10g ref %.10g t=%.3f p=%.3g",
                                  row.integrand, row.estimator, row.mean, row.reference,
                                  row.bias_t, p);
                        mc_row_free(&row);
                    }
                    mc_estimator_free_plan(plan);
                    mc_estimator_free(est);
                }
            mc_integrand_free(ig);
        }
        if (pass)
            check(failed == 0 && cells > 200,
                  "unbiased at n = %llu over %zu estimator x sampler x integrand cells "
                  "(t-test, Sidak level %.2g)",
                  (unsigned long long)n, cells, level);
    }
}

/* The least-squares slope of log S^2 on log n over n = 2^6 .. 2^14. */
static double fitted_slope(const char *integrand, const char *estimator, double *theory)
{
    mc_integrand *ig = make_integrand(integrand);
    mc_estimator *est = ig ? make_estimator(estimator) : NULL;
    mc_plan *plan = est ? bind(est, ig) : NULL;
    double sx = 0, sy = 0, sxx = 0, sxy = 0, k = 0;
    *theory = NAN;
    for (int e = 6; plan && e <= 14; e++) {
        mc_row row;
        if (!run(ig, est, plan, (uint64_t)1 << e, 128, 2, &row))
            break;
        double x = log((double)((uint64_t)1 << e)), y = log(row.variance);
        sx += x, sy += y, sxx += x * x, sxy += x * y, k++;
        *theory = row.theory_slope;
        mc_row_free(&row);
    }
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
    return k > 2 ? (k * sxy - sx * sy) / (k * sxx - sx * sx) : NAN;
}

static void test_slopes(void)
{
    const char *const smooth[] = {"genz-oscillatory:d=2", "genz-product-peak:d=2",
                                  "genz-corner-peak:d=2", "genz-gaussian:d=2", NULL};
    const char *const samplers[] = {"uniform:sampler=sobol", "uniform:sampler=pmj02", NULL};
    for (const char *const *s = samplers; *s; s++) {
        for (const char *const *i = smooth; *i; i++) {
            double theory, slope = fitted_slope(*i, *s, &theory);
            check(fabs(slope - -3.0) <= 0.3 && theory == -3.0,
                  "slope %s on %s: %.3f (theory %g, within 0.3 of -3)", *s, *i, slope, theory);
        }
        double theory, slope = fitted_slope("disk", *s, &theory);
        check(fabs(slope - -1.5) <= 0.25 && theory == -1.5,
              "slope %s on disk: %.3f (theory %g, within 0.25 of -1.5)", *s, slope, theory);
    }
    double theory;
    fitted_slope("genz-gaussian:d=2", "uniform:sampler=halton", &theory);
    check(isnan(theory), "halton's order is unknown (theory_slope nan)");
}

/* The M replicate values of a cell. */
static bool replicates(const char *integrand, const char *estimator, uint64_t n, double *out,
                       char *canonical, size_t size)
{
    mc_integrand *ig = make_integrand(integrand);
    mc_estimator *est = ig ? make_estimator(estimator) : NULL;
    mc_plan *plan = est ? bind(est, ig) : NULL;
    bool ok = false;
    if (plan) {
        mc_cell_options opt = {.n = n, .replicates = 16, .seed = 7, .threads = 2};
        mc_counters counters;
        double cpu;
        mc_error err;
        ok = !mc_run_replicates(ig, est, plan, &opt, out, &counters, &cpu, &err);
        snprintf(canonical, size, "%s", plan->canonical);
    }
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
    return ok;
}

static void test_independent_unchanged(void)
{
    const struct {
        const char *integrand, *estimator;
    } cells[] = {
        {"genz-gaussian:d=2", "uniform"},     {"cos-power:n=4", "importance"},
        {"separable", "splitting"},           {"occluders", "roulette"},
        {"broad-narrow", "mis"},
    };
    for (size_t c = 0; c < sizeof cells / sizeof cells[0]; c++) {
        const char *suffixes[] = {":sampler=independent", ":sampler=independent,padding=global"};
        double plain[16], spelled[16];
        char canon_plain[256], canon_spelled[256];
        bool ok = replicates(cells[c].integrand, cells[c].estimator, 300, plain, canon_plain,
                             sizeof canon_plain);
        for (int s = 0; s < 2 && ok; s++) {
            char spec[128];
            snprintf(spec, sizeof spec, "%s%s", cells[c].estimator, suffixes[s]);
            ok = replicates(cells[c].integrand, spec, 300, spelled, canon_spelled,
                            sizeof canon_spelled) &&
                 !strcmp(canon_plain, canon_spelled) && !memcmp(plain, spelled, sizeof plain);
        }
        check(ok, "%s on %s: sampler=independent spelled out gives '%s' and the same 16 "
                  "replicate values bit for bit",
              cells[c].estimator, cells[c].integrand, canon_plain);
    }
}

static void test_keys(void)
{
    const struct {
        const char *spec, *canonical; /* canonical NULL: rejected */
    } cases[] = {
        {"uniform:sampler=sobol", "uniform:sampler=sobol,scramble=owen,padding=groups"},
        {"importance:technique=cosine,sampler=pmj02,padding=global",
         "importance:technique=cosine,sampler=pmj02,padding=global"},
        {"uniform:sampler=independent", "uniform"},
        {"uniform:scramble=owen", NULL},        /* independent has no scramble */
        {"uniform:sampler=lhs,scramble=owen", NULL},
        {"uniform:sampler=nope", NULL},
        {"stratified:sampler=sobol", NULL},
        {"vegas:sampler=sobol", NULL},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        mc_estimator *est;
        mc_error err = {{0}};
        mc_status s = mc_estimator_create(cases[c].spec, &est, &err);
        if (cases[c].canonical)
            check(!s && !strcmp(est->canonical, cases[c].canonical), "'%s' -> '%s'",
                  cases[c].spec, s ? err.msg : est->canonical);
        else
            check(s == MC_EUSAGE, "'%s' rejected: %s", cases[c].spec, err.msg);
        if (!s)
            mc_estimator_free(est);
    }
}

static void test_render_deterministic(void)
{
    const char *const specs[] = {"importance:technique=light,sampler=sobol", "mis:sampler=pmj02",
                                 NULL};
    for (const char *const *spec = specs; *spec; spec++) {
        mc_render_result r[2];
        bool ok = true;
        for (int t = 0; t < 2; t++) {
            mc_render_options opt = {.scene = "dof-spheres", .estimator = *spec, .spp = 16,
                                     .replicates = 4, .seed = 3, .threads = t + 1};
            mc_error err;
            if (mc_render_image(&opt, &r[t], &err)) {
                check(false, "render dof-spheres -e %s: %s", *spec, err.msg);
                if (t)
                    mc_render_result_free(&r[0]);
                return;
            }
        }
        size_t pixels = (size_t)r[0].width * (size_t)r[0].height;
        for (int ch = 0; ch < 3 && ok; ch++)
            ok = !memcmp(r[0].mean[ch], r[1].mean[ch], pixels * sizeof(double)) &&
                 !memcmp(r[0].variance[ch], r[1].variance[ch], pixels * sizeof(double));
        check(ok && strstr(r[0].estimator, "sampler="),
              "dof-spheres -e %s: the same image with 1 and 2 threads", r[0].estimator);
        mc_render_result_free(&r[0]);
        mc_render_result_free(&r[1]);
    }
}

int main(void)
{
    test_keys();
    test_independent_unchanged();
    test_slopes();
    test_unbiased();
    test_render_deterministic();
    return check_summary();
}
