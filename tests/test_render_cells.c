/* test_render_cells.c: an image's pixel is a sweep cell, exactly, and one set
 * of samples serves every channel (bench/harness/image.c, the vector-valued
 * integrand model of integrands/integrand.h).
 *
 * Theory checked (all deterministic: the same seeds give the same numbers, so
 * equality is exact, not statistical):
 * 1. Render = cells: for cornell-direct (antialiasing), dof-spheres (lens) and
 *    motion-quad (time), under mis, roulette, splitting and stratified, the
 *    mean and variance that mc_render_image gives pixel (x, y) in channel C
 *    equal, bit for bit in double, those of the cell
 *    pixel:scene=S,x=X,y=Y,channel=C at n = spp, M and the seed, on 1 and on
 *    2 threads; and the two thread counts give bit-identical images. The
 *    same under importance:technique=light and uniform, and under mis with
 *    a sobol sampler: at spp 4 and M = 3 a block of 64 camera rays holds
 *    the rows of 16 (pixel, replicate) jobs, so a render's pixels share
 *    blocks (mc_run_replicate_groups) that their cells do not. The
 *    same for many-lights rendered with --light-sampler bvh against the cells
 *    with light-sampler=bvh, under mis.
 * 2. One set of samples: the luminance cell's replicate estimates are exactly
 *    0.2126 R + 0.7152 G + 0.0722 B of the R, G, B cells' replicates (the
 *    same arithmetic as mc_integrand_report), and the R cell, the G cell and
 *    the Y cell of one pixel trace the same rays (equal counters).
 * 3. The image's rays are the cells' rays: the render's counters equal the
 *    sum over all pixels of the G cells' counters (one camera ray per sample,
 *    not three), and rays_camera = pixels x M x spp.
 * 4. Rays per sample under mis on a plane under one quad light with an
 *    occluder beside it (so every light sample traces a shadow ray): per
 *    pixel sample 1 camera ray; per light sample 1 shadow ray; per BRDF
 *    sample 1 BRDF ray, and 1 shadow ray exactly when it reaches the light.
 * 5. Replicates in groups are replicates alone: for mis, importance and
 *    uniform (under independent and sobol) on pixels of cornell-direct and
 *    dof-spheres, RGB and one channel, the estimate_replicates hook gives
 *    replicates 5..31 at n = 1, 3, 4, 7, 16 and 33 exactly the estimates,
 *    counters and kept tail that seeding each (mc_run_seed) and
 *    mc_run_estimate give them one by one, and so for replicates 0..4 of
 *    three pixels at once (rows of several items in a group, as a render's
 *    tile); it takes them (true) exactly when a group holds 2 replicates or
 *    more (n <= 32).
 * 6. A block's inner stage is its rows': under mis, importance and uniform on
 *    pixels of five scenes (a lens, motion blur, an environment, a pixel
 *    without antialiasing), the integrand with eval_rows (the block's shadow
 *    rays together) and the brdf technique's sample_rows (the block's
 *    directions, then their rays) gives replicates 3..11 at n = 1 to 100,
 *    grouped and one by one, exactly the estimates, counters and kept tail of
 *    the same integrand without them (sample and eval row by row).
 * Deliberately wrong: another seed gives a different mean (so the equality
 * of 1 is not vacuous). */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "bench/harness/image.h"
#include "estimators/estimator.h"
#include "integrands/pixel/pixel.h"
#include "tests/check.h"

static const char *const channel_names[3] = {"r", "g", "b"};

enum { SPP = 4, REPLICATES = 3, SEED = 5 };

static mc_status cell_with(const char *scene, const char *light_sampler, int x, int y,
                           const char *channel, const char *est, uint64_t seed, mc_row *row,
                           mc_error *err)
{
    char spec[512];
    snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d,channel=%s%s%s", scene, x, y, channel,
             light_sampler ? ",light-sampler=" : "", light_sampler ? light_sampler : "");
    mc_cell_options opt = {.n = SPP, .replicates = REPLICATES, .seed = seed, .threads = 1};
    return mc_run_cell_specs(spec, est, &opt, row, err);
}

static mc_status cell(const char *scene, int x, int y, const char *channel, const char *est,
                      uint64_t seed, mc_row *row, mc_error *err)
{
    return cell_with(scene, NULL, x, y, channel, est, seed, row, err);
}

static bool same_result(const mc_render_result *a, const mc_render_result *b)
{
    size_t n = (size_t)a->width * (size_t)a->height;
    for (int c = 0; c < 3; c++)
        if (memcmp(a->mean[c], b->mean[c], n * sizeof(double)) ||
            memcmp(a->variance[c], b->variance[c], n * sizeof(double)))
            return false;
    return true;
}

/* light_sampler: render --light-sampler and the cells' key, or NULL. */
static void test_render_equals_cells(const char *scene, const char *light_sampler, const char *est)
{
    mc_error err;
    mc_render_result r[2];
    for (int t = 0; t < 2; t++) {
        mc_render_options opt = {.scene = scene, .estimator = est, .light_sampler = light_sampler,
                                 .spp = SPP, .replicates = REPLICATES, .seed = SEED,
                                 .threads = t + 1};
        if (mc_render_image(&opt, &r[t], &err)) {
            check(false, "%s under %s renders: %s", scene, est, err.msg);
            if (t)
                mc_render_result_free(&r[0]);
            return;
        }
    }
    check(same_result(&r[0], &r[1]), "%s under %s: 1 and 2 threads give the same image", scene,
          est);
    /* pixels spread over the image, corners included */
    int w = r[0].width, h = r[0].height;
    const int pixels[][2] = {{0, 0}, {w - 1, h - 1}, {w / 2, h / 2}, {w / 3, 2 * h / 3},
                             {3 * w / 4, h / 5}};
    int compared = 0, equal = 0;
    for (size_t k = 0; k < sizeof pixels / sizeof *pixels; k++)
        for (int c = 0; c < 3; c++) {
            int x = pixels[k][0], y = pixels[k][1];
            size_t i = (size_t)y * (size_t)w + (size_t)x;
            mc_row row;
            if (cell_with(scene, light_sampler, x, y, channel_names[c], est, SEED, &row, &err)) {
                check(false, "cell of %s (%d, %d): %s", scene, x, y, err.msg);
                continue;
            }
            compared++;
            bool same = row.mean == r[1].mean[c][i] && row.variance == r[1].variance[c][i];
            equal += same;
            if (!same)
                printf("     %s %s (%d, %d) %s: cell mean %.17g var %.17g, image %.17g %.17g\n",
                       scene, est, x, y, channel_names[c], row.mean, row.variance,
                       r[1].mean[c][i], r[1].variance[c][i]);
            mc_row_free(&row);
        }
    check(compared == 15 && equal == compared,
          "%s under %s: %d of %d (pixel, channel) cells equal the image bit for bit", scene, est,
          equal, compared);
    mc_render_result_free(&r[0]);
    mc_render_result_free(&r[1]);
}

static void test_seed_matters(void)
{
    mc_error err;
    mc_row a, b;
    if (cell("cornell-direct", 32, 40, "g", "mis", SEED, &a, &err) ||
        cell("cornell-direct", 32, 40, "g", "mis", SEED + 1, &b, &err)) {
        check(false, "cornell-direct cells: %s", err.msg);
        return;
    }
    check(a.mean != b.mean, "another seed gives another mean (%.17g vs %.17g)", a.mean, b.mean);
    mc_row_free(&a);
    mc_row_free(&b);
}

/* The replicates and counters of one cell. */
static bool replicates(const char *spec, const char *est_spec, double *y, mc_counters *counters)
{
    mc_error err;
    mc_integrand *ig = NULL;
    mc_estimator *est = NULL;
    mc_plan *plan = NULL;
    char why[256];
    bool ok = !mc_integrand_create(spec, &ig, &err) && !mc_estimator_create(est_spec, &est, &err) &&
              !mc_estimator_bind(est, ig, &plan, why, sizeof why) && plan;
    mc_cell_options opt = {.n = 64, .replicates = 8, .seed = 3, .threads = 1};
    ok = ok && !mc_run_replicates(ig, est, plan, &opt, y, counters, NULL, &err);
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
    return ok;
}

static void test_luminance_is_rgb(void)
{
    static const char *const ests[] = {"mis", "roulette", "splitting:k=4", "stratified"};
    const double w[3] = {0.2126, 0.7152, 0.0722};
    for (size_t e = 0; e < sizeof ests / sizeof *ests; e++) {
        double rgb[3][8], lum[8];
        mc_counters k[4];
        bool ok = true;
        char spec[128];
        for (int c = 0; c < 4; c++) {
            snprintf(spec, sizeof spec, "pixel:scene=veach-mis,x=37,y=26,channel=%s",
                     c < 3 ? channel_names[c] : "y");
            ok = ok && replicates(spec, ests[e], c < 3 ? rgb[c] : lum, &k[c]);
        }
        if (!check(ok, "veach-mis (37, 26) cells under %s run", ests[e]))
            continue;
        int exact = 0;
        for (int j = 0; j < 8; j++) {
            double y = 0.0;
            for (int c = 0; c < 3; c++)
                y += w[c] * rgb[c][j];
            exact += y == lum[j];
        }
        bool rays = true;
        for (int c = 1; c < 4; c++)
            rays = rays && !memcmp(&k[0], &k[c], sizeof k[0]);
        check(exact == 8 && rays && k[0].rays_camera > 0,
              "%s: Y replicates = w . (R, G, B) exactly (%d of 8), and R, G, B, Y trace the same "
              "rays (%llu camera, %llu shadow, %llu brdf)", ests[e], exact,
              (unsigned long long)k[0].rays_camera, (unsigned long long)k[0].rays_shadow,
              (unsigned long long)k[0].rays_brdf);
    }
}

static void test_image_rays(void)
{
    mc_error err;
    mc_render_result r;
    mc_render_options opt = {.scene = "cornell-direct", .estimator = "mis", .spp = SPP,
                             .replicates = REPLICATES, .seed = SEED, .threads = 2};
    if (mc_render_image(&opt, &r, &err)) {
        check(false, "cornell-direct renders: %s", err.msg);
        return;
    }
    mc_counters sum = {0};
    bool ok = true;
    for (int y = 0; y < r.height && ok; y++)
        for (int x = 0; x < r.width && ok; x++) {
            char spec[128];
            snprintf(spec, sizeof spec, "pixel:scene=cornell-direct,x=%d,y=%d,channel=g", x, y);
            mc_integrand *ig = NULL;
            mc_estimator *est = NULL;
            mc_plan *plan = NULL;
            char why[256];
            ok = !mc_integrand_create(spec, &ig, &err) && !mc_estimator_create("mis", &est, &err) &&
                 !mc_estimator_bind(est, ig, &plan, why, sizeof why) && plan;
            double values[REPLICATES];
            mc_counters k;
            mc_cell_options cell_opt = {.n = SPP, .replicates = REPLICATES, .seed = SEED,
                                        .threads = 1};
            ok = ok && !mc_run_replicates(ig, est, plan, &cell_opt, values, &k, NULL, &err);
            if (ok)
                mc_counters_add(&sum, &k);
            mc_estimator_free_plan(plan);
            mc_estimator_free(est);
            mc_integrand_free(ig);
        }
    uint64_t samples = (uint64_t)r.width * (uint64_t)r.height * REPLICATES * SPP;
    check(ok && !memcmp(&sum, &r.counters, sizeof sum) && r.counters.rays_camera == samples,
          "cornell-direct image: its counters are the sum of its G cells' (camera %llu = %llu "
          "samples, shadow %llu vs %llu, brdf %llu vs %llu)",
          (unsigned long long)r.counters.rays_camera, (unsigned long long)samples,
          (unsigned long long)r.counters.rays_shadow, (unsigned long long)sum.rays_shadow,
          (unsigned long long)r.counters.rays_brdf, (unsigned long long)sum.rays_brdf);
    mc_render_result_free(&r);
}

/* A plane z = 0 under a 1 x 1 quad light at z = 1 facing down, beside the
 * camera's view; a small square far off on the other side (an occluder, so
 * that shadow rays are traced, which blocks nothing the centre pixel sees);
 * a camera looking down. */
static const char one_light_scene[] =
    "LookAt 0 0 3  0 0 0  0 1 0\n"
    "Camera \"perspective\" \"float fov\" [ 20 ]\n"
    "Film \"rgb\" \"integer xresolution\" [ 9 ] \"integer yresolution\" [ 9 ]\n"
    "Sampler \"independent\" \"integer pixelsamples\" [ 4 ]\n"
    "WorldBegin\n"
    "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ -5 -5 0  5 -5 0  5 5 0  -5 5 0 ]\n"
    "  \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ -4 -4 0.1  -3.8 -4 0.1  -3.8 -3.8 0.1  -4 -3.8 0.1 ]\n"
    "  \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "AttributeBegin\n"
    "AreaLightSource \"diffuse\" \"rgb L\" [ 4 4 4 ]\n"
    "Shape \"trianglemesh\" \"point3 P\" [ 1.5 -0.5 1  1.5 0.5 1  2.5 0.5 1  2.5 -0.5 1 ]\n"
    "  \"integer indices\" [ 0 1 2  0 2 3 ]\n"
    "AttributeEnd\n";

static void test_rays_per_sample(void)
{
    mc_error err;
    mc_scene scene;
    if (mc_scene_load_string("one-light", one_light_scene, NULL, &scene, NULL, NULL, &err) ||
        mc_pixel_scene_add("one-light", &scene, &err)) {
        check(false, "one-light scene: %s", err.msg);
        return;
    }
    const uint64_t n = 64, m = 8;
    double y[8];
    mc_counters light, brdf, both;
    bool ok = replicates("pixel:scene=one-light,x=4,y=4", "importance:technique=light", y, &light) &&
              replicates("pixel:scene=one-light,x=4,y=4", "importance:technique=brdf", y, &brdf) &&
              replicates("pixel:scene=one-light,x=4,y=4", "mis", y, &both);
    if (!check(ok, "one-light cells run"))
        return;
    uint64_t samples = n * m;
    check(light.rays_camera == samples && light.rays_shadow == samples && light.rays_brdf == 0,
          "light sampling: 1 camera ray and 1 shadow ray per sample, no BRDF ray (%llu, %llu, "
          "%llu for %llu samples)", (unsigned long long)light.rays_camera,
          (unsigned long long)light.rays_shadow, (unsigned long long)light.rays_brdf,
          (unsigned long long)samples);
    check(brdf.rays_camera == samples && brdf.rays_brdf == samples &&
              brdf.rays_shadow > 0 && brdf.rays_shadow < samples,
          "BRDF sampling: 1 camera ray and 1 BRDF ray per sample, a shadow ray for the %llu of "
          "%llu that reach the light", (unsigned long long)brdf.rays_shadow,
          (unsigned long long)samples);
    check(both.rays_camera == samples && both.rays_brdf == samples / 2 &&
              both.rays_shadow >= samples / 2 && both.rays_shadow < samples,
          "mis [light, brdf] over 2 x %llu: per pair 2 camera rays, 1 BRDF ray and 1 shadow ray "
          "for the light sample plus the BRDF samples that reach the light (%llu camera, %llu "
          "brdf, %llu shadow)", (unsigned long long)(samples / 2),
          (unsigned long long)both.rays_camera, (unsigned long long)both.rays_brdf,
          (unsigned long long)both.rays_shadow);
}

/* The kept tail of t, sorted, and how many values it saw, against u's. */
static bool same_tail(mc_tail *t, mc_tail *u)
{
    const double *a = mc_tail_sort(t), *b = mc_tail_sort(u);
    return t->seen == u->seen && t->count == u->count &&
           !memcmp(a, b, t->count * sizeof *a);
}

/* The integrand of cell_spec, the estimator of est_spec and their plan; false
 * (a failed check, nothing left to free) when they do not bind. */
static bool bind_cell(const char *cell_spec, const char *est_spec, mc_integrand **ig,
                      mc_estimator **est, mc_plan **plan)
{
    mc_error err;
    char why[256];
    *ig = NULL, *est = NULL, *plan = NULL;
    if (mc_integrand_create(cell_spec, ig, &err) || mc_estimator_create(est_spec, est, &err) ||
        mc_estimator_bind(*est, *ig, plan, why, sizeof why) || !*plan) {
        check(false, "%s under %s binds", cell_spec, est_spec);
        mc_estimator_free(*est);
        mc_integrand_free(*ig);
        return false;
    }
    return true;
}

static void free_cell(mc_integrand *ig, mc_estimator *est, mc_plan *plan)
{
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
}

static void test_grouped_replicates(const char *cell_spec, const char *est_spec)
{
    enum { FIRST = 5, COUNT = 27, TAIL = 16 };
    mc_integrand *ig;
    mc_estimator *est;
    mc_plan *plan;
    if (!bind_cell(cell_spec, est_spec, &ig, &est, &plan))
        return;
    static const size_t ns[] = {1, 3, 4, 7, 16, 33};
    size_t nv = (size_t)ig->n_values;
    const uint64_t hash = 0x9e3779b97f4a7c15u;
    for (size_t i = 0; i < sizeof ns / sizeof *ns; i++) {
        size_t n = ns[i];
        double grouped[COUNT * MC_MAX_VALUES], alone[COUNT * MC_MAX_VALUES];
        mc_tail tails[2] = {{0}};
        mc_run runs[2];
        for (int r = 0; r < 2; r++) {
            mc_tail_init(&tails[r], TAIL);
            runs[r] = (mc_run){.scratch = mc_scratch_alloc(ig), .item = ig->item,
                               .tail = &tails[r]};
        }
        bool took = est->type->estimate_replicates(plan, ig, n, &runs[0], hash, &ig->item, 1,
                                                   FIRST, COUNT, grouped);
        for (uint64_t j = 0; j < COUNT; j++) {
            mc_run_seed(&runs[1], hash, FIRST + j);
            mc_run_estimate(est, plan, ig, n, &runs[1], alone + j * nv);
        }
        /* Several items, their jobs' rows sharing groups: replicates 0..4 of
         * three pixels (the cell's and its neighbours in its row), each as
         * alone. */
        const uint64_t items[3] = {ig->item, ig->item + 1, ig->item - 1};
        double grouped_items[3 * 5 * MC_MAX_VALUES], alone_items[3 * 5 * MC_MAX_VALUES];
        bool took_items = est->type->estimate_replicates(plan, ig, n, &runs[0], hash, items, 3, 0,
                                                         5, grouped_items);
        for (uint64_t q = 0; q < 15; q++) {
            runs[1].item = items[q / 5];
            mc_run_seed(&runs[1], hash, q % 5);
            mc_run_estimate(est, plan, ig, n, &runs[1], alone_items + q * nv);
        }
        runs[1].item = ig->item;
        bool same = took_items == took &&
                    (!took || !memcmp(grouped_items, alone_items, 15 * nv * sizeof *grouped)) &&
                    !memcmp(grouped, alone, COUNT * nv * sizeof *grouped) &&
                    !memcmp(&runs[0].counters, &runs[1].counters, sizeof runs[0].counters) &&
                    same_tail(&tails[0], &tails[1]);
        bool expected = n <= MC_MAX_OUTER_BATCH / 2;
        check(took == expected && (!took || same),
              "%s under %s at n = %zu: estimate_replicates %s%s", cell_spec, est_spec, n,
              took ? "takes replicates 5..31 (and 0..4 of three pixels)" : "declines",
              took ? (same ? ", their estimates, counters and tail those of one by one"
                           : ", and they differ from one by one")
                   : "");
        for (int r = 0; r < 2; r++) {
            mc_scratch_free(runs[r].scratch);
            mc_tail_free(&tails[r]);
        }
    }
    free_cell(ig, est, plan);
}

/* Replicates FIRST.. of ig under plan at n, grouped (estimate_replicates,
 * where it takes them) or one by one, into out, with their counters and tail. */
enum { ROWS_FIRST = 3, ROWS_COUNT = 9, ROWS_TAIL = 16 };
static void replicates_of(const mc_estimator *est, const mc_plan *plan, const mc_integrand *ig,
                          size_t n, bool grouped, double *out, mc_counters *counters,
                          mc_tail *tail)
{
    const uint64_t hash = 0x2545f4914f6cdd1du;
    mc_tail_init(tail, ROWS_TAIL);
    mc_run run = {.scratch = mc_scratch_alloc(ig), .item = ig->item, .tail = tail};
    if (!grouped || !est->type->estimate_replicates ||
        !est->type->estimate_replicates(plan, ig, n, &run, hash, &ig->item, 1, ROWS_FIRST,
                                        ROWS_COUNT, out))
        for (uint64_t j = 0; j < ROWS_COUNT; j++) {
            mc_run_seed(&run, hash, ROWS_FIRST + j);
            mc_run_estimate(est, plan, ig, n, &run, out + j * (size_t)ig->n_values);
        }
    *counters = run.counters;
    mc_scratch_free(run.scratch);
}

/* The inner stage of a block of rows (mc_run_inner_rows through the pixel's
 * eval_rows, their shadow rays together, and its techniques' sample_rows)
 * against the same rows one by one (the same integrand without them: sample
 * and eval row by row): the same estimates, counters and tail, bit for bit,
 * grouped and alone. Returns the shadow rays traced. */
static uint64_t test_rows_block(const char *cell_spec, const char *est_spec)
{
    mc_integrand *ig;
    mc_estimator *est;
    mc_plan *plan;
    uint64_t shadow_rays = 0;
    if (!bind_cell(cell_spec, est_spec, &ig, &est, &plan))
        return 0;
    int with_rows = 0;
    mc_integrand row_by_row = *ig; /* shares ig's data; not freed */
    row_by_row.eval_rows = NULL;
    for (int t = 0; t < ig->n_techniques; t++) {
        with_rows += ig->techniques[t].sample_rows != NULL;
        row_by_row.techniques[t].sample_rows = NULL;
    }
    check(ig->eval_rows != NULL && with_rows == 1, "%s has eval_rows and %d technique with "
          "sample_rows (brdf)", cell_spec, with_rows);
    static const size_t ns[] = {1, 4, 16, 33, 100};
    size_t nv = (size_t)ig->n_values;
    for (size_t i = 0; i < sizeof ns / sizeof *ns; i++)
        for (int grouped = 0; grouped < 2; grouped++) {
            double block[ROWS_COUNT * MC_MAX_VALUES], rows[ROWS_COUNT * MC_MAX_VALUES];
            mc_counters block_counters, rows_counters;
            mc_tail block_tail, rows_tail;
            replicates_of(est, plan, ig, ns[i], grouped, block, &block_counters, &block_tail);
            replicates_of(est, plan, &row_by_row, ns[i], grouped, rows, &rows_counters,
                          &rows_tail);
            bool same = !memcmp(block, rows, ROWS_COUNT * nv * sizeof *block) &&
                        !memcmp(&block_counters, &rows_counters, sizeof block_counters) &&
                        same_tail(&block_tail, &rows_tail);
            check(same,
                  "%s under %s at n = %zu%s: the block's eval_rows and sample_rows give the "
                  "estimates, counters and tail of sample and eval row by row (%llu shadow, "
                  "%llu brdf rays)",
                  cell_spec, est_spec, ns[i], grouped ? ", grouped" : "",
                  (unsigned long long)block_counters.rays_shadow,
                  (unsigned long long)block_counters.rays_brdf);
            shadow_rays += block_counters.rays_shadow;
            mc_tail_free(&block_tail);
            mc_tail_free(&rows_tail);
        }
    free_cell(ig, est, plan);
    return shadow_rays;
}

int main(void)
{
    static const char *const scenes[] = {"cornell-direct", "dof-spheres", "motion-quad"};
    static const char *const ests[] = {"mis", "roulette", "splitting:k=2", "stratified",
                                       "importance:technique=light", "uniform",
                                       "mis:sampler=sobol"};
    for (size_t s = 0; s < sizeof scenes / sizeof *scenes; s++)
        for (size_t e = 0; e < sizeof ests / sizeof *ests; e++)
            test_render_equals_cells(scenes[s], NULL, ests[e]);
    test_render_equals_cells("many-lights", "bvh", "mis");
    test_seed_matters();
    test_luminance_is_rgb();
    test_image_rays();
    test_rays_per_sample();
    static const char *const cells[] = {"pixel:scene=cornell-direct,x=20,y=31",
                                        "pixel:scene=dof-spheres,x=40,y=30,channel=g"};
    static const char *const grouped[] = {"mis", "mis:sampler=sobol", "importance:technique=light",
                                          "importance:technique=brdf,sampler=sobol", "uniform",
                                          "uniform:sampler=pmj02"};
    for (size_t c = 0; c < sizeof cells / sizeof *cells; c++)
        for (size_t e = 0; e < sizeof grouped / sizeof *grouped; e++)
            test_grouped_replicates(cells[c], grouped[e]);
    static const char *const block_cells[] = {
        "pixel:scene=cornell-direct,x=20,y=31", "pixel:scene=dof-spheres,x=40,y=30,channel=g",
        "pixel:scene=motion-quad,x=24,y=34", "pixel:scene=veach-mis,x=30,y=20",
        "pixel:scene=sun-sky,x=26,y=22", "pixel:scene=cornell-direct,x=20,y=31,spp=1"};
    static const char *const block_ests[] = {"mis", "mis:sampler=sobol", "importance",
                                             "importance:technique=brdf", "uniform"};
    for (size_t c = 0; c < sizeof block_cells / sizeof *block_cells; c++) {
        uint64_t shadow_rays = 0;
        for (size_t e = 0; e < sizeof block_ests / sizeof *block_ests; e++)
            shadow_rays += test_rows_block(block_cells[c], block_ests[e]);
        check(shadow_rays > 0, "%s: the blocks traced shadow rays (%llu)", block_cells[c],
              (unsigned long long)shadow_rays);
    }
    return check_summary();
}
