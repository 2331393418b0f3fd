/* test_pixel_scenes.c: every estimator is unbiased per pixel on cornell-direct
 * (occluders, soft shadows) and veach-mis (glossy plates, four sphere lights),
 * and on the scenes of the other effects: dof-spheres (thin lens, a point light,
 * a Gaussian filter) and motion-quad (a moving occluder).
 *
 * Theory checked:
 * 1. z-test per (pixel, estimator): z = (mean - ref) / sqrt(S^2/M + se_ref^2),
 *    the reference a converged MIS estimate with an independent seed and its
 *    standard error; alpha = 1e-3 with a Sidak correction over the tested pixels
 *    of each estimator; at most 0.5% of a scene's tests may fail (as Mitsuba 3's
 *    render tests allow). Values that agree to 1e-9 of the brightest tested
 *    reference pass (exact pixels, where S = 0).
 * 2. Which pixels test which estimator: a z-test needs the mean of the N = n M
 *    samples to be near normal, which fails where a technique meets a large
 *    contribution only rarely (a pure BRDF or hemisphere sampler toward the
 *    0.005-radius light of veach-mis: no affordable N resolves it, although the
 *    estimator is unbiased). So before testing, the second moment of each
 *    technique t is estimated with samples of the defensive mixture
 *    q = (p_light + p_brdf) / 2, independent of the test's samples:
 *      E_t[(f/p_t)^2] = E_q[f^2 / (p_t q)],
 *    and t is tested at the pixel with the smallest n (a power of 2 from 64 to
 *    512, M = 32) whose effective sample count N I^2 / E_t[(f/p_t)^2] reaches
 *    100, and not at all when n = 512 does not (MIS estimators: judged by the
 *    mixture's own N I^2 / E_q[(f/q)^2]). A pilot that meets fewer than 30
 *    contributions cannot judge, and tests nothing there but black pixels. A
 *    q-sample with f != 0 where p_t = 0 is an outright bias (t cannot reach a
 *    contribution): that is a failure, not an exclusion. The count of tested
 *    pixels per estimator is printed, and MIS must be tested at most of them.
 * 3. The test can fail: the light technique against a reference 10% high is
 *    rejected at most tested pixels of cornell-direct. */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "core/rng.h"
#include "core/stats.h"
#include "estimators/estimator.h"
#include "integrands/pixel/pixel.h"
#include "tests/check.h"
#include "tests/integrand_probe.h"

/* Each estimator with the techniques its samples come from (NULL: MIS, judged
 * by the mixture q). */
typedef struct tested {
    const char *spec;
    const char *techniques[3];
} tested;

static const tested estimators[] = {
    {"uniform", {"uniform"}},
    {"importance:technique=cosine", {"cosine"}},
    {"importance:technique=brdf", {"brdf"}},
    {"importance:technique=light", {"light"}},
    {"importance:technique=light-solid-angle", {"light-solid-angle"}},
    {"stratified", {"uniform"}},
    {"stratified:technique=light", {"light"}},
    {"splitting", {"light"}},
    {"splitting:k=8,technique=brdf", {"brdf"}},
    {"roulette", {"light"}},
    {"mis", {NULL}},
    {"mis:heuristic=power", {NULL}},
    {"mis:heuristic=maximum", {NULL}},
    {"mis:heuristic=cutoff", {NULL}},
    {NULL, {NULL}},
};

enum { N_MIN = 64, N_MAX = 512, M = 32, REF_N = 1024, REF_M = 32, PILOT = 16384, PILOT_HITS = 30,
       MIN_ESS = 100 };

/* The pilot: per technique (and, last, for the mixture q itself), the
 * effective sample count per sample, I^2 / E_t[(f/p_t)^2]; INFINITY when the
 * pilot saw no contribution and the pixel is black, 0 when it saw fewer than
 * PILOT_HITS (too few to judge). unreachable[t]: a q-sample showed f != 0
 * where the technique's pdf is 0. */
static void pilot(const mc_integrand *ig, bool black, double *ess, bool *unreachable, uint64_t seed)
{
    int tl = mc_integrand_technique(ig, "light"), tb = mc_integrand_technique(ig, "brdf");
    int nt = ig->n_techniques, hits = 0;
    double m2[MC_MAX_TECHNIQUES + 1] = {0}, sum = 0.0;
    for (int t = 0; t < nt; t++)
        unreachable[t] = false;
    mc_rng rng;
    mc_rng_seed(&rng, seed);
    _Alignas(64) unsigned char ctx[MC_MAX_CTX];
    mc_counters c = {0};
    double u[MC_MAX_DIM_OUTER + MC_MAX_DIM_U], x[MC_MAX_DIM_X], p[MC_MAX_TECHNIQUES], pdf, f;
    for (int k = 0; k < PILOT; k++) {
        mc_rng_fill(&rng, u, (size_t)ig->d_outer + 4);
        void *cx = NULL;
        if (ig->d_outer > 0) {
            cx = ctx;
            if (probe_outer(ig, u, cx, &c).inner_zero)
                continue;
        }
        int from = u[ig->d_outer] < 0.5 ? tl : tb;
        ig->techniques[from].sample(ig, cx, u + ig->d_outer + 1, 1, x, &pdf, &c);
        if (!(pdf > 0))
            continue;
        f = probe_eval(ig, cx, x, &c);
        if (f == 0)
            continue;
        for (int t = 0; t < nt; t++)
            ig->techniques[t].pdf(ig, cx, x, 1, &p[t], &c);
        double q = 0.5 * (p[tl] + p[tb]);
        sum += f / q;
        m2[nt] += (f / q) * (f / q);
        hits++;
        for (int t = 0; t < nt; t++) {
            if (p[t] > 0)
                m2[t] += f * f / (p[t] * q);
            else
                unreachable[t] = true;
        }
    }
    double mean = sum / PILOT;
    for (int t = 0; t <= nt; t++)
        ess[t] = hits == 0 && black ? INFINITY
                 : hits < PILOT_HITS ? 0.0
                                     : mean * mean / (m2[t] / PILOT);
}

static void run(const mc_integrand *ig, const char *spec, int n, int m, uint64_t seed, double *mean,
                double *var)
{
    mc_error err;
    mc_estimator *est;
    mc_plan *plan = NULL;
    char why[256] = "";
    *mean = *var = NAN;
    if (mc_estimator_create(spec, &est, &err))
        return;
    if (!mc_estimator_bind(est, ig, &plan, why, sizeof why) && plan) {
        double y[256];
        mc_cell_options opt = {.n = (uint64_t)n, .replicates = (uint64_t)m, .seed = seed, .threads = 1};
        if (!mc_run_replicates(ig, est, plan, &opt, y, NULL, NULL, &err)) {
            mc_accum acc = {0};
            for (int j = 0; j < m; j++)
                mc_accum_add(&acc, y[j]);
            *mean = acc.mean;
            *var = mc_accum_variance(&acc);
        }
    } else {
        printf("note: %s does not apply: %s\n", spec, why);
    }
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
}

enum { MAX_PIXELS = 128 };

/* A gx x gy grid of pixels over the image. */
static int grid_pixels(const mc_pixel_scene *ps, int gx, int gy, int *px, int *py)
{
    int n = 0;
    for (int j = 0; j < gy; j++)
        for (int i = 0; i < gx; i++) {
            px[n] = (int)((i + 0.5) * ps->scene.xres / gx);
            py[n++] = (int)((j + 0.5) * ps->scene.yres / gy);
        }
    return n;
}

/* Up to max pixels, evenly spread over those that a quick MIS pre-pass
 * (its own seed, every second pixel) finds lit: where veach-mis is not black
 * background. The choice depends on no sample of the estimators under test. */
static int lit_pixels(const char *scene, const mc_pixel_scene *ps, int max, int *px, int *py)
{
    int cand_x[4096], cand_y[4096], n = 0;
    for (int y = 1; y < ps->scene.yres; y += 2)
        for (int x = 1; x < ps->scene.xres && n < 4096; x += 2) {
            char spec[256];
            mc_integrand *ig;
            mc_error err;
            snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d", scene, x, y);
            if (mc_integrand_create(spec, &ig, &err))
                continue;
            double mean, var;
            run(ig, "mis", 32, 2, 424242, &mean, &var);
            if (mean > 1e-3) {
                cand_x[n] = x;
                cand_y[n++] = y;
            }
            mc_integrand_free(ig);
        }
    int count = n < max ? n : max;
    for (int i = 0; i < count; i++) {
        int k = (int)((long)i * n / count);
        px[i] = cand_x[k];
        py[i] = cand_y[k];
    }
    return count;
}

/* At test scale K (tests/check.h) 1/K of the pixels, at least 8: of the grid
 * (8 wide) those whose column - row is a multiple of K, of the lit ones every
 * Kth. Each keeps its index in the full list, index[k], which seeds its pilot:
 * a scaled run tests its pixels as the full run does. */
static int thin_pixels(int n, bool grid, int *px, int *py, int *index)
{
    long k_scale = check_scale();
    int stride = (int)(k_scale < n / 8 ? k_scale : n / 8 > 1 ? n / 8 : 1), kept = 0;
    for (int k = 0; k < n; k++)
        if (grid ? (k % 8 - k / 8 + 8 * stride) % stride == 0 : k % stride == 0) {
            px[kept] = px[k];
            py[kept] = py[k];
            index[kept++] = k;
        }
    return kept;
}

static void test_scene(const char *scene, bool lit_only)
{
    mc_error err;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_get(scene, &ps, &err)) {
        check(false, "%s: %s", scene, err.msg);
        return;
    }
    int n_est = 0;
    while (estimators[n_est].spec)
        n_est++;
    int px[MAX_PIXELS], py[MAX_PIXELS];
    int n_pix = lit_only ? lit_pixels(scene, ps, 96, px, py) : grid_pixels(ps, 8, 8, px, py);
    int full = n_pix, index[MAX_PIXELS];
    n_pix = thin_pixels(n_pix, !lit_only, px, py, index);
    printf("%s: %d pixels (%s", scene, n_pix, lit_only ? "spread over the lit ones" : "an 8 x 8 grid");
    printf(n_pix < full ? "; %d of its %d at test scale %ld)\n" : ")\n", n_pix, full, check_scale());
    double *ref = calloc((size_t)n_pix, sizeof *ref), *ref_var = calloc((size_t)n_pix, sizeof *ref_var);
    double *mean = calloc((size_t)n_pix * n_est, sizeof *mean);
    double *var = calloc((size_t)n_pix * n_est, sizeof *var);
    bool *tested_here = calloc((size_t)n_pix * n_est, sizeof *tested_here);
    int unreachable_count = 0;
    double brightest = 0.0;
    for (int k = 0; k < n_pix; k++) {
            int x = px[k], y = py[k];
            char spec[256];
            snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d", scene, x, y);
            mc_integrand *ig;
            if (mc_integrand_create(spec, &ig, &err)) {
                check(false, "%s: %s", spec, err.msg);
                continue;
            }
            run(ig, "mis", REF_N, REF_M, 1000003, &ref[k], &ref_var[k]);
            brightest = fmax(brightest, fabs(ref[k]));
            double ess[MC_MAX_TECHNIQUES + 1];
            bool unreachable[MC_MAX_TECHNIQUES];
            bool black = fabs(ref[k]) == 0.0 && ref_var[k] == 0.0;
            pilot(ig, black, ess, unreachable, 77 + (uint64_t)index[k]);
            for (int e = 0; e < n_est; e++) {
                /* MIS samples the mixture q (exactly so for the balance heuristic). */
                bool ok = true;
                double per_sample = estimators[e].techniques[0] ? INFINITY : ess[ig->n_techniques];
                for (int t = 0; t < 3 && estimators[e].techniques[t]; t++) {
                    int ti = mc_integrand_technique(ig, estimators[e].techniques[t]);
                    if (ti < 0) {
                        ok = false;
                    } else {
                        per_sample = fmin(per_sample, ess[ti]);
                        if (unreachable[ti]) {
                            check(false, "%s (%d,%d): technique %s has pdf 0 where f != 0", scene,
                                  x, y, estimators[e].techniques[t]);
                            unreachable_count++;
                        }
                    }
                }
                /* The smallest power of 2 in [N_MIN, N_MAX] that reaches MIN_ESS. */
                int n = N_MIN;
                while (n < N_MAX && (double)n * M * per_sample < MIN_ESS)
                    n *= 2;
                ok = ok && (double)n * M * per_sample >= MIN_ESS;
                tested_here[k * n_est + e] = ok;
                if (ok)
                    run(ig, estimators[e].spec, n, M, 5, &mean[k * n_est + e], &var[k * n_est + e]);
            }
            mc_integrand_free(ig);
        }
    if (unreachable_count == 0)
        check(true, "%s: no technique has pdf 0 where f != 0 (pilot samples of all %d pixels)",
              scene, n_pix);

    const double alpha = 1e-3;
    int tests = 0, fails = 0;
    double tol = 1e-9 * brightest;
    for (int e = 0; e < n_est; e++) {
        int count = 0, bad = 0, lit = 0;
        for (int k = 0; k < n_pix; k++) {
            count += tested_here[k * n_est + e];
            lit += tested_here[k * n_est + e] && fabs(ref[k]) > tol;
        }
        double level = mc_sidak(alpha, count > 0 ? count : 1);
        double worst = 0.0;
        for (int k = 0; k < n_pix; k++) {
            if (!tested_here[k * n_est + e])
                continue;
            double d = mean[k * n_est + e] - ref[k];
            double se = sqrt(var[k * n_est + e] / M + ref_var[k] / REF_M);
            double p = fabs(d) <= tol ? 1.0 : (se > 0 ? erfc(fabs(d) / se / sqrt(2.0)) : 0.0);
            if (p < level) {
                bad++;
                printf("  %s %s pixel %d: mean %.6g ref %.6g z %.2f\n", scene, estimators[e].spec, k,
                       mean[k * n_est + e], ref[k], se > 0 ? d / se : INFINITY);
            }
            worst = fmax(worst, se > 0 ? fabs(d) / se : 0.0);
        }
        printf("%s %-40s tested at %3d of %d pixels (%3d not black), %d below the Sidak level "
               "%.2g, worst |z| %.2f\n",
               scene, estimators[e].spec, count, n_pix, lit, bad, level, worst);
        tests += count;
        fails += bad;
    }
    int allowed = (int)floor(0.005 * tests);
    check(fails <= allowed, "%s: %d of %d (pixel, estimator) z-tests fail; at most %d (0.5%%) may",
          scene, fails, tests, allowed);
    /* The test must have power: MIS resolves most pixels at this budget. */
    int mis_index = 0, mis_count = 0;
    while (strcmp(estimators[mis_index].spec, "mis"))
        mis_index++;
    for (int k = 0; k < n_pix; k++)
        mis_count += tested_here[k * n_est + mis_index];
    check(mis_count >= 3 * n_pix / 4, "%s: mis is tested at %d of %d pixels (at least 3/4)", scene,
          mis_count, n_pix);

    if (!strcmp(scene, "cornell-direct")) {
        /* 3. a reference 10% high is rejected */
        int light = 0, count = 0, rejected = 0;
        while (strcmp(estimators[light].spec, "importance:technique=light"))
            light++;
        for (int k = 0; k < n_pix; k++) {
            if (!tested_here[k * n_est + light] || ref[k] < 1e-3 * brightest)
                continue;
            count++;
            double d = mean[k * n_est + light] - 1.1 * ref[k];
            double se = sqrt(var[k * n_est + light] / M + 1.21 * ref_var[k] / REF_M);
            if (!(se > 0))
                continue;
            double p = erfc(fabs(d) / se / sqrt(2.0));
            rejected += p < mc_sidak(alpha, count);
        }
        check(rejected > count / 2, "cornell-direct: a reference 10%% high is rejected at %d of %d "
              "lit pixels by the light technique", rejected, count);
    }
    free(ref);
    free(ref_var);
    free(mean);
    free(var);
    free(tested_here);
}

int main(void)
{
    mc_error err;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_get("cornell-direct", &ps, &err) ||
        mc_pixel_scene_get("veach-mis", &ps, &err)) {
        printf("skip: %s\n", err.msg);
        return 77;
    }
    test_scene("cornell-direct", false);
    test_scene("veach-mis", true);
    test_scene("dof-spheres", false);
    test_scene("motion-quad", false);
    return check_summary();
}
