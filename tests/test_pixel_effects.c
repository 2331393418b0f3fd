/* test_pixel_effects.c: the effect set of each built-in scene, its layout as
 * `mcvar info` prints it, and that the pixel integrand spends dimensions and
 * rays only on the effects present (docs/DESIGN.md, "Pixels and scenes"); the
 * geometry of the thin lens and of motion blur.
 *
 * Theory checked (all deterministic: counts and geometry):
 * 1. Each built-in scene has the effects its file describes (scenes/README.md)
 *    and `mcvar info` prints exactly the expected `effects:`, `layout:` and
 *    `dims:` lines (pixel[2] lens[2] time[1], then light[3] brdf[2]), and says
 *    a motion-blur BVH is built for motion-quad alone.
 * 2. Work follows the effects: over the uniform estimator's samples each
 *    consumes exactly d_outer + 2 numbers (counters.dims); shadow rays only in
 *    scenes with occluders; camera rays per sample only with outer dimensions.
 * 3. A static pinhole scene at 1 spp (plane-quad with spp=1) has no outer
 *    dimension: MIS over [light, brdf] consumes exactly 3 numbers per light
 *    sample and 2 per brdf sample, nothing else, and traces no camera ray.
 * 4. Removing an effect from a scene file strictly lowers dims and the rays
 *    traced for a block of pixels (same estimator, n, M and seed): each of
 *    antialiasing (pixelsamples 16 -> 1), depth of field (lensradius -> 0),
 *    motion blur (the ActiveTransform removed) and the area light, each from
 *    a scene where it is the only outer effect; removing the point light (a
 *    delta light, which takes no dimension) keeps dims and strictly lowers
 *    the rays. Without motion no motion-blur BVH is built. (With d_outer 0 the
 *    one camera ray and the point lights' shadow rays are traced once, when
 *    the pixel is created, outside every estimate's count.)
 * 5. The occluder rule (pixel_scene.c): on a plane under a quad light and a
 *    point light, light samples of the quad trace no shadow ray and the point
 *    light one per camera sample; with a third shape, anywhere, both do.
 * 6. Thin lens (pbrt-v4): every ray through one film point passes through one
 *    point of the plane of focus, whatever the lens sample (1e-9 relative).
 * 7. Motion blur: for a camera ray that crosses the moving occluder's plane of
 *    motion-quad at x_h, the fraction of the shutter during which it meets the
 *    occluder (Translate from -0.6 to 0.6 over the shutter, the square
 *    [-0.3, 0.3]^2) is |[(x_h + 0.3)/1.2, (x_h + 0.9)/1.2] n [0, 1]|, checked
 *    on 2000 evenly spaced times (within 2/2000).
 * 8. A closed shutter (shutteropen = shutterclose = 0.5) on motion-quad: no
 *    motion blur, no time dimension, no motion-blur BVH, and the occluder is
 *    built in its pose at that time (centred at x = 0, not -0.6: a ray toward
 *    (0, 0, 1.5) meets it, one toward (-0.6, 0, 1.5) does not).
 * 9. Block camera rays: mc_pixel_first_hits (the rows' camera rays made in
 *    stages over the block, camera.c, partly vectorized) gives every row the
 *    same bits as mc_pixel_camera_ray and mc_pixel_first_hit of that row alone:
 *    weight, time, wo, whether it hit, and the hit's point, normals, shape,
 *    primitive, material and emitter; and mc_pixel_terms_rgb (the delta lights'
 *    shadow rays of the block traced together) each hit row's term exactly as
 *    mc_pixel_term_rgb of it alone, with as many shadow rays; in every built-in scene under each
 *    subset of its outer effects, and in two scenes with a moving camera, a
 *    lens and a mitchell or a gaussian filter of two radii; for blocks of
 *    1, 3, 37 and 64 rows (vector remainders) and 150 (more than one trace),
 *    at random numbers and at 0, 1/2 (the lens centre) and the largest double
 *    below 1.
 10. Blocks of several pixels: in the same scenes, each row of a block of 64
 *    rows of an 8 x 8 patch of pixels gets the bits (camera ray, whether it
 *    hit, point, normal, shape, primitive) that it gets in a block of two of
 *    itself: a ray's hit in an rtcIntersect1M call does not depend on the
 *    call's other rays, which a render's pixel relies on to be its cell.
 * Deliberately wrong cases: a layout line with a block missing does not match
 * (1), the shadow-ray count with a third shape differs (5), and a block whose
 * last row's numbers differ from the single ray's is told apart (9). */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/harness/driver.h"
#include "estimators/estimator.h"
#include "integrands/pixel/render.h"
#include "tests/check.h"

typedef struct expected {
    const char *scene;
    unsigned effects;
    int d_outer;
    const char *lines; /* the first three lines of mcvar info */
    bool motion_bvh;
} expected;

enum {
    AA = MC_EFFECT_ANTIALIASING,
    DOF = MC_EFFECT_DEPTH_OF_FIELD,
    MB = MC_EFFECT_MOTION_BLUR,
    AL = MC_EFFECT_AREA_LIGHTS,
    DL = MC_EFFECT_DELTA_LIGHTS,
    GL = MC_EFFECT_GLOSSY,
    OC = MC_EFFECT_OCCLUDERS,
};

static const expected scenes[] = {
    {"plane-quad", AA | AL, 2,
     "effects: antialiasing area-lights\nlayout: pixel[2] light[3] brdf[2]\ndims: 7\n", false},
    {"cornell-direct", AA | AL | OC, 2,
     "effects: antialiasing area-lights occluders\nlayout: pixel[2] light[3] brdf[2]\ndims: 7\n",
     false},
    {"veach-mis", AA | AL | GL | OC, 2,
     "effects: antialiasing area-lights glossy occluders\nlayout: pixel[2] light[3] brdf[2]\n"
     "dims: 7\n", false},
    {"dof-spheres", AA | DOF | AL | DL | OC, 4,
     "effects: antialiasing depth-of-field area-lights delta-lights occluders\n"
     "layout: pixel[2] lens[2] light[3] brdf[2]\ndims: 9\n", false},
    {"motion-quad", AA | MB | AL | OC, 3,
     "effects: antialiasing motion-blur area-lights occluders\n"
     "layout: pixel[2] time[1] light[3] brdf[2]\ndims: 8\n", true},
    {NULL, 0, 0, NULL, false},
};

static void effect_names(unsigned e, char *buf, size_t size)
{
    buf[0] = '\0';
    for (int i = 0; i < MC_N_EFFECTS; i++)
        if (e & (1u << i)) {
            strncat(buf, mc_effect_name(i), size - strlen(buf) - 2);
            strncat(buf, " ", size - strlen(buf) - 1);
        }
}

/* mcvar info's output for ps at spp (0: the scene's) into buf. */
static const char *info_text(const mc_pixel_scene *ps, long spp, char *buf, size_t size)
{
    memset(buf, 0, size);
    FILE *f = fmemopen(buf, size - 1, "w");
    mc_pixel_print_info(ps, spp, f);
    fclose(f);
    return buf;
}

static void test_info(const expected *e, const mc_pixel_scene *ps)
{
    static char buf[4096];
    const char *text = info_text(ps, 0, buf, sizeof buf);
    size_t n = strlen(e->lines);
    bool same = !strncmp(text, e->lines, n);
    check(same, "%s: mcvar info starts with the expected effects, layout and dims:\n%.*s", e->scene,
          (int)n, text);
    const char *at = strstr(text, "motion-blur BVH: ");
    char bvh[128] = "(missing)";
    if (at)
        sscanf(at + 17, "%127[^\n]", bvh);
    check(!strncmp(bvh, e->motion_bvh ? "yes" : "no", e->motion_bvh ? 3 : 2),
          "%s: motion-blur BVH: %s (expected %s)", e->scene, bvh, e->motion_bvh ? "yes" : "no");
}

/* Run estimator est_spec on spec for M replicates of n; counters summed. */
static bool run_counts(const char *spec, const char *est_spec, uint64_t n, uint64_t m,
                       mc_counters *c, int *dims)
{
    mc_error err;
    mc_integrand *ig;
    mc_estimator *est;
    mc_plan *plan = NULL;
    char why[128] = "";
    if (mc_integrand_create(spec, &ig, &err)) {
        check(false, "%s: %s", spec, err.msg);
        return false;
    }
    if (mc_estimator_create(est_spec, &est, &err)) {
        check(false, "%s: %s", est_spec, err.msg);
        mc_integrand_free(ig);
        return false;
    }
    mc_estimator_bind(est, ig, &plan, why, sizeof why);
    bool ok = plan != NULL;
    if (plan) {
        double y[256];
        mc_cell_options opt = {.n = n, .replicates = m, .seed = 3, .threads = 1};
        mc_counters k;
        ok = !mc_run_replicates(ig, est, plan, &opt, y, &k, NULL, &err);
        mc_counters_add(c, &k);
    } else {
        check(false, "%s does not apply to %s: %s", est_spec, spec, why);
    }
    if (dims)
        *dims = ig->d_outer;
    mc_estimator_free_plan(plan);
    mc_estimator_free(est);
    mc_integrand_free(ig);
    return ok;
}

static void test_work(const char *scene, const mc_pixel_scene *ps)
{
    char spec[256];
    snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d", scene, ps->scene.xres / 2,
             ps->scene.yres / 2);
    enum { N = 16, M = 32 };
    mc_counters c = {0};
    int d_outer = 0;
    if (!run_counts(spec, "uniform", N, M, &c, &d_outer))
        return;
    uint64_t samples = (uint64_t)N * M;
    check(c.dims == samples * (uint64_t)(d_outer + 2),
          "%s: %llu primary numbers for %llu uniform samples (d_outer %d + 2)", scene,
          (unsigned long long)c.dims, (unsigned long long)samples, d_outer);
    bool shadows = (ps->effects & MC_EFFECT_OCCLUDERS) != 0;
    check(shadows || c.rays_shadow == 0,
          "%s: %llu shadow rays (none without occluders)", scene, (unsigned long long)c.rays_shadow);
    check(d_outer > 0 ? c.rays_camera == samples : c.rays_camera == 0,
          "%s: %llu camera rays for %llu samples with d_outer %d", scene,
          (unsigned long long)c.rays_camera, (unsigned long long)samples, d_outer);
}

/* 3: plane-quad at 1 spp. */
static void test_pinhole_dims(void)
{
    mc_error err;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_get("plane-quad", &ps, &err)) {
        check(false, "plane-quad: %s", err.msg);
        return;
    }
    static char buf[4096];
    const char *text = info_text(ps, 1, buf, sizeof buf);
    const char *want = "effects: area-lights\nlayout: light[3] brdf[2]\ndims: 5\n";
    check(!strncmp(text, want, strlen(want)), "plane-quad --spp 1: mcvar info starts with\n%.*s",
          (int)strlen(want), text);
    check(strncmp(text, "effects: area-lights\nlayout: light[3]\n", 38) != 0,
          "a layout with the brdf block missing does not match plane-quad --spp 1's");
    const char *spec = "pixel:scene=plane-quad,x=9,y=20,spp=1";
    enum { M = 40 };
    const uint64_t ns[] = {2, 64, 33};
    for (int k = 0; k < 3; k++) {
        mc_counters c = {0};
        int d_outer = -1;
        if (!run_counts(spec, "mis", ns[k], M, &c, &d_outer))
            continue;
        /* mis splits n as evenly as it can, light first (estimators/mis.c) */
        uint64_t n_light = (ns[k] + 1) / 2, n_brdf = ns[k] - n_light;
        uint64_t want_dims = M * (3 * n_light + 2 * n_brdf);
        check(d_outer == 0 && c.dims == want_dims && c.rays_camera == 0 && c.rays_shadow == 0,
              "plane-quad spp=1, mis n=%llu: %llu numbers (light 3 x %llu + brdf 2 x %llu per "
              "replicate: %llu), %llu camera and %llu shadow rays, d_outer %d",
              (unsigned long long)ns[k], (unsigned long long)c.dims, (unsigned long long)n_light,
              (unsigned long long)n_brdf, (unsigned long long)want_dims,
              (unsigned long long)c.rays_camera, (unsigned long long)c.rays_shadow, d_outer);
    }
    mc_counters c = {0};
    int d_outer = -1;
    if (run_counts(spec, "importance:technique=light", 50, M, &c, &d_outer))
        check(c.dims == (uint64_t)M * 50 * 3, "plane-quad spp=1, light samples: %llu numbers "
              "(3 per sample: %llu)", (unsigned long long)c.dims, (unsigned long long)M * 150);
}

/* 4: one effect at a time, and its removal. */
enum { WITH_AA = 1, WITH_DOF = 2, WITH_MB = 4, WITH_POINT = 8, WITH_AREA = 16, WITH_OCCLUDER = 32 };

static char *effect_scene(unsigned with)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    fprintf(f, "TransformTimes 0 1\n"
               "LookAt 0 -3 3  0 0 0  0 0 1\n"
               "Camera \"perspective\" \"float fov\" [ 30 ]%s\n"
               "Film \"rgb\" \"integer xresolution\" [ 8 ] \"integer yresolution\" [ 8 ]\n"
               "Sampler \"independent\" \"integer pixelsamples\" [ %d ]\n"
               "PixelFilter \"box\"\n"
               "WorldBegin\n"
               "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
               "Shape \"trianglemesh\" \"point3 P\" [ -3 -3 0  3 -3 0  3 3 0  -3 3 0 ]\n"
               "    \"integer indices\" [ 0 1 2  0 2 3 ]\n",
            with & WITH_DOF ? " \"float lensradius\" [ 0.1 ] \"float focaldistance\" [ 4 ]" : "",
            with & WITH_AA ? 16 : 1);
    if (with & WITH_AREA)
        fprintf(f, "AttributeBegin\n"
                   "  AreaLightSource \"diffuse\" \"rgb L\" [ 5 5 5 ]\n"
                   "  Shape \"trianglemesh\" \"point3 P\" [ -0.5 -0.5 2  -0.5 0.5 2  0.5 0.5 2  "
                   "0.5 -0.5 2 ]\n"
                   "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
                   "AttributeEnd\n");
    if (with & WITH_POINT)
        fprintf(f, "LightSource \"point\" \"rgb I\" [ 3 3 3 ] \"point3 from\" [ 1 0.5 1.5 ]\n");
    if (with & (WITH_MB | WITH_OCCLUDER)) {
        fprintf(f, "AttributeBegin\n");
        if (with & WITH_MB)
            fprintf(f, "  ActiveTransform EndTime\n  Translate 0.4 0 0\n  ActiveTransform All\n");
        fprintf(f, "  Shape \"trianglemesh\" \"point3 P\" [ -0.2 -0.2 1  0.2 -0.2 1  0.2 0.2 1  "
                   "-0.2 0.2 1 ]\n"
                   "    \"integer indices\" [ 0 1 2  0 2 3 ]\n"
                   "AttributeEnd\n");
    }
    fclose(f);
    return text;
}

static const mc_pixel_scene *add_scene(const char *name, const char *text)
{
    mc_error err;
    mc_scene scene;
    const mc_pixel_scene *ps = NULL;
    if (mc_scene_load_string(name, text, NULL, &scene, NULL, NULL, &err) ||
        mc_pixel_scene_add(name, &scene, &err) || mc_pixel_scene_get(name, &ps, &err)) {
        check(false, "scene %s: %s", name, err.msg);
        return NULL;
    }
    return ps;
}

/* dims (mcvar info's) and the rays the mis estimator traces over the
 * centre 4 x 4 pixels, n = 16, M = 4. */
static bool scene_work(const char *name, unsigned with, int *dims, uint64_t *rays, bool *bvh)
{
    char *text = effect_scene(with);
    const mc_pixel_scene *ps = add_scene(name, text);
    free(text);
    if (!ps)
        return false;
    char layout[256];
    *dims = mc_pixel_layout(ps, ps->effects, layout, sizeof layout);
    *bvh = ps->motion_bvh;
    mc_counters c = {0};
    for (int y = 2; y < 6; y++)
        for (int x = 2; x < 6; x++) {
            char spec[256];
            snprintf(spec, sizeof spec, "pixel:scene=%s,x=%d,y=%d", name, x, y);
            if (!run_counts(spec, "mis", 16, 4, &c, NULL))
                return false;
        }
    *rays = c.rays_camera + c.rays_shadow + c.rays_brdf;
    return true;
}

static void test_removal(void)
{
    const struct {
        const char *effect;
        unsigned with, without;
        bool dims_drop;
    } cases[] = {
        {"antialiasing", WITH_AA | WITH_AREA, WITH_AREA, true},
        {"depth-of-field", WITH_DOF | WITH_AREA, WITH_AREA, true},
        {"motion-blur", WITH_MB | WITH_AREA, WITH_OCCLUDER | WITH_AREA, true},
        {"area-lights", WITH_AREA | WITH_POINT, WITH_POINT, true},
        {"delta-lights", WITH_AA | WITH_AREA | WITH_POINT, WITH_AA | WITH_AREA, false},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        char a[64], b[64];
        snprintf(a, sizeof a, "with-%s", cases[k].effect);
        snprintf(b, sizeof b, "without-%s", cases[k].effect);
        int da, db;
        uint64_t ra, rb;
        bool bvh_a, bvh_b;
        if (!scene_work(a, cases[k].with, &da, &ra, &bvh_a) ||
            !scene_work(b, cases[k].without, &db, &rb, &bvh_b))
            continue;
        bool dims_ok = cases[k].dims_drop ? db < da : db == da;
        check(dims_ok && rb < ra,
              "removing %s: dims %d -> %d (%s), rays for 16 pixels %llu -> %llu (strictly fewer)",
              cases[k].effect, da, db, cases[k].dims_drop ? "strictly fewer" : "a delta light has none",
              (unsigned long long)ra, (unsigned long long)rb);
        if (cases[k].with & WITH_MB)
            check(bvh_a && !bvh_b, "motion-blur BVH with motion %s, without %s",
                  bvh_a ? "yes" : "no", bvh_b ? "yes" : "no");
    }
}

/* 5: the occluder rule, per (receiver, light). */
static void test_shadow_rule(void)
{
    for (int third = 0; third < 2; third++) {
        char *text = effect_scene(WITH_AA | WITH_AREA | WITH_POINT);
        char *full = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&full, &len);
        /* a small square far behind the camera: it blocks nothing, but the
         * rule does not look for separations */
        fprintf(f, "%s%s", text,
                third ? "Shape \"trianglemesh\" \"point3 P\" [ 9 -20 9  9.1 -20 9  9.1 -20 9.1 ]\n"
                        "    \"integer indices\" [ 0 1 2 ]\n"
                      : "");
        fclose(f);
        free(text);
        const char *name = third ? "rule-third-shape" : "rule-plane-quad-point";
        const mc_pixel_scene *ps = add_scene(name, full);
        free(full);
        if (!ps)
            continue;
        char spec[128];
        snprintf(spec, sizeof spec, "pixel:scene=%s,x=4,y=6", name);
        mc_counters c = {0};
        enum { N = 32, M = 8 };
        if (!run_counts(spec, "importance:technique=light", N, M, &c, NULL))
            continue;
        uint64_t samples = (uint64_t)N * M;
        if (!third)
            check(c.rays_camera == samples && c.rays_shadow == samples,
                  "plane, quad light and point light: %llu shadow rays for %llu camera samples: "
                  "one per camera sample (the point light), none toward the quad",
                  (unsigned long long)c.rays_shadow, (unsigned long long)samples);
        else
            check(c.rays_camera == samples && c.rays_shadow > samples + samples / 2,
                  "with a third shape: %llu shadow rays for %llu camera samples (the quad's "
                  "light samples trace theirs too)",
                  (unsigned long long)c.rays_shadow, (unsigned long long)samples);
    }
}

static void test_thin_lens(const mc_pixel_scene *ps)
{
    const mc_camera *cam = &ps->scene.camera;
    /* The camera's view direction and origin in the world. */
    mc_vec3 c0 = mc_transform_point(&cam->camera_to_world, mc_vec3_make(0, 0, 0));
    mc_vec3 axis = mc_vec3_normalize(mc_transform_vector(&cam->camera_to_world, mc_vec3_make(0, 0, 1)));
    mc_vec3 first = {0, 0, 0};
    double worst = 0.0;
    for (int k = 0; k < 16; k++) {
        double u[4] = {0.3, 0.7, (k % 4 + 0.5) / 4, (k / 4 + 0.5) / 4};
        mc_vec3 o, d;
        double w, t;
        mc_pixel_camera_ray(ps, ps->effects, 10, 7, u, &o, &d, &w, &t);
        /* where the ray meets the plane of focus, focal_distance along the axis */
        double s = (cam->focal_distance - mc_vec3_dot(mc_vec3_sub(o, c0), axis)) / mc_vec3_dot(d, axis);
        mc_vec3 p = mc_vec3_add(o, mc_vec3_scale(d, s));
        if (k == 0)
            first = p;
        worst = fmax(worst, mc_vec3_length(mc_vec3_sub(p, first)));
    }
    check(worst <= 1e-9 * cam->focal_distance,
          "dof-spheres: 16 lens samples of one film point meet the plane of focus within %.3g "
          "(focal distance %g)", worst, cam->focal_distance);
}

static void test_motion(const mc_pixel_scene *ps)
{
    int occluder = -1;
    for (size_t i = 0; i < ps->scene.n_shapes; i++)
        if (ps->scene.shapes[i].moving)
            occluder = (int)i;
    check(occluder >= 0, "motion-quad: a moving shape (%d)", occluder);
    if (occluder < 0)
        return;
    int checked = 0;
    double worst = 0.0;
    for (int x = 8; x < ps->scene.xres - 8; x += 4)
        for (int y = 0; y < ps->scene.yres; y++) {
            double u[3] = {0.5, 0.5, 0.0};
            mc_vec3 o, d;
            double w, t;
            mc_pixel_camera_ray(ps, ps->effects, x, y, u, &o, &d, &w, &t);
            double s = (1.5 - o.z) / d.z;
            mc_vec3 h = mc_vec3_add(o, mc_vec3_scale(d, s));
            if (!(s > 0) || fabs(h.y) > 0.25)
                continue;
            double lo = fmax(0.0, (h.x + 0.3) / 1.2), hi = fmin(1.0, (h.x + 0.9) / 1.2);
            double expect = fmax(0.0, hi - lo);
            int hits = 0;
            const int n = 2000;
            for (int k = 0; k < n; k++) {
                u[2] = (k + 0.5) / n;
                mc_pixel_camera_ray(ps, ps->effects, x, y, u, &o, &d, &w, &t);
                mc_pixel_ctx c;
                mc_counters counters = {0};
                hits += mc_pixel_first_hit(ps, o, d, w, t, &c, &counters) && c.shape == occluder;
            }
            worst = fmax(worst, fabs((double)hits / n - expect));
            checked++;
        }
    check(checked >= 5 && worst <= 2.0 / 2000,
          "motion-quad: at %d pixels the ray meets the occluder for the expected fraction of the "
          "shutter (worst difference %.4f)", checked, worst);
}

static void test_closed_shutter(void)
{
    mc_error err;
    mc_scene scene;
    if (mc_scene_load("motion-quad", &scene, NULL, NULL, &err)) {
        check(false, "motion-quad: %s", err.msg);
        mc_scene_free(&scene);
        return;
    }
    scene.camera.shutter_open = scene.camera.shutter_close = 0.5;
    const mc_pixel_scene *ps;
    if (mc_pixel_scene_add("motion-quad-closed", &scene, &err) ||
        mc_pixel_scene_get("motion-quad-closed", &ps, &err)) {
        check(false, "motion-quad-closed: %s", err.msg);
        return;
    }
    check(!(ps->effects & MC_EFFECT_MOTION_BLUR) && ps->d_outer == 2 && !ps->motion_bvh &&
              ps->n_moving == 1,
          "closed shutter: effects 0x%x without motion blur, d_outer %d, motion-blur BVH %d, %zu "
          "moving shape", ps->effects, ps->d_outer, ps->motion_bvh, ps->n_moving);
    mc_vec3 eye = mc_transform_point(&ps->scene.camera.camera_to_world, mc_vec3_make(0, 0, 0));
    float org[3] = {(float)eye.x, (float)eye.y, (float)eye.z};
    const double xs[2] = {0.0, -0.6};
    int hits[2];
    for (int k = 0; k < 2; k++) {
        mc_vec3 dir = mc_vec3_normalize(mc_vec3_sub(mc_vec3_make(xs[k], 0, 1.5), eye));
        mc_rt_hit hit;
        hits[k] = mc_rt_intersect_at(&ps->rt, false, org, dir, INFINITY, 0.5, &hit) &&
                  ps->scene.shapes[hit.shape].moving;
    }
    check(hits[0] && !hits[1], "closed shutter: the occluder is where it is at s = 0.5 (a ray "
          "toward x = 0 meets it: %d, toward x = -0.6: %d)", hits[0], hits[1]);
}

/* The outer numbers of row i: random, with 0, 1/2 and the largest double
 * below 1 in some rows. */
static double block_number(uint64_t *state, size_t i)
{
    *state = *state * 6364136223846793005ull + 1442695040888963407ull;
    static const double edges[] = {0.0, 0.5, 0x1.fffffffffffffp-1};
    if (i % 5 == 4)
        return edges[(*state >> 33) % 3];
    return (double)(*state >> 11) * 0x1.0p-53;
}

static bool same_bits(const void *a, const void *b, size_t n) { return memcmp(a, b, n) == 0; }

/* Do the block's contexts equal the single rays' of the same numbers? */
static bool block_matches(const mc_pixel_scene *ps, unsigned effects, int x, int y,
                          const double *u, size_t stride, size_t count, const char *ctxs,
                          const bool *hit, double (*rgb)[3])
{
    for (size_t i = 0; i < count; i++) {
        const mc_pixel_ctx *b = (const mc_pixel_ctx *)(ctxs + i * MC_MAX_CTX);
        mc_vec3 org, dir;
        double weight, time;
        mc_pixel_camera_ray(ps, effects, x, y, u + i * stride, &org, &dir, &weight, &time);
        mc_pixel_ctx c;
        mc_counters counters = {0};
        bool single_hit = mc_pixel_first_hit(ps, org, dir, weight, time, &c, &counters);
        if (single_hit != hit[i] || !same_bits(&b->weight, &weight, sizeof weight) ||
            !same_bits(&b->time, &time, sizeof time) || !same_bits(&b->wo, &c.wo, sizeof c.wo))
            return false;
        if (single_hit &&
            (!same_bits(&b->p, &c.p, sizeof c.p) || !same_bits(&b->ng, &c.ng, sizeof c.ng) ||
             !same_bits(&b->ns, &c.ns, sizeof c.ns) || b->shape != c.shape ||
             b->prim != c.prim || b->material != c.material || b->emitter != c.emitter))
            return false;
        double term[3];
        if (single_hit)
            mc_pixel_term_rgb(ps, &c, term, &counters);
        if (single_hit && !same_bits(rgb[i], term, sizeof term))
            return false;
    }
    return true;
}

static void test_block_rays(const char *scene, const mc_pixel_scene *ps)
{
    static const size_t counts[] = {1, 3, 37, 64, 150};
    enum { MAX_ROWS = 150, STRIDE = 7 };
    static double u[MAX_ROWS * STRIDE];
    static _Alignas(16) char ctxs[MAX_ROWS * MC_MAX_CTX];
    bool hit[MAX_ROWS];
    double rgb[MAX_ROWS][3];
    int xs[MAX_ROWS], ys[MAX_ROWS];
    const unsigned outer =
        MC_EFFECT_ANTIALIASING | MC_EFFECT_DEPTH_OF_FIELD | MC_EFFECT_MOTION_BLUR;
    uint64_t state = 1;
    int sets = 0, bad = 0, rows = 0;
    for (unsigned effects = 0; effects <= outer; effects++) {
        if ((effects & ~outer) || (effects & ~ps->effects))
            continue;
        sets++;
        for (size_t c = 0; c < sizeof counts / sizeof counts[0]; c++) {
            int x = (int)((uint64_t)(c * 7919) % (uint64_t)ps->scene.xres);
            int y = (int)((uint64_t)(c * 104729) % (uint64_t)ps->scene.yres);
            for (size_t i = 0; i < counts[c]; i++)
                xs[i] = x, ys[i] = y;
            for (size_t i = 0; i < counts[c] * STRIDE; i++)
                u[i] = block_number(&state, i / STRIDE);
            mc_counters counters = {0};
            mc_pixel_first_hits(ps, effects, xs, ys, u, STRIDE, counts[c], ctxs, hit, &counters);
            mc_counters single = {0};
            for (size_t i = 0; i < counts[c]; i += MC_MAX_OUTER_BATCH)
                mc_pixel_terms_rgb(ps, ctxs + i * MC_MAX_CTX, hit + i,
                                   counts[c] - i < MC_MAX_OUTER_BATCH ? counts[c] - i
                                                                      : MC_MAX_OUTER_BATCH,
                                   rgb + i, &counters);
            for (size_t i = 0; i < counts[c]; i++)
                if (hit[i])
                    mc_pixel_term_rgb(ps, (const mc_pixel_ctx *)(ctxs + i * MC_MAX_CTX),
                                      (double[3]){0}, &single);
            bad += !block_matches(ps, effects, x, y, u, STRIDE, counts[c], ctxs, hit, rgb) ||
                   counters.rays_camera != counts[c] ||
                   counters.rays_shadow != single.rays_shadow;
            rows += (int)counts[c];
        }
    }
    check(bad == 0,
          "%s: %d blocks of camera rays (%d rows, %d outer effect sets) match the single rays "
          "bit for bit, contexts and terms (%d differ)",
          scene, sets * 5, rows, sets, bad);
    if (!strcmp(scene, "dof-spheres")) {
        /* the last row made from other numbers than the single ray's */
        mc_counters counters = {0};
        for (size_t i = 0; i < 37 * STRIDE; i++)
            u[i] = block_number(&state, i / STRIDE);
        for (size_t i = 0; i < 37; i++)
            xs[i] = ys[i] = 5;
        mc_pixel_first_hits(ps, ps->effects & outer, xs, ys, u, STRIDE, 37, ctxs, hit, &counters);
        mc_pixel_terms_rgb(ps, ctxs, hit, 37, rgb, &counters);
        u[36 * STRIDE] = u[36 * STRIDE] < 0.5 ? u[36 * STRIDE] + 0.25 : u[36 * STRIDE] - 0.25;
        check(!block_matches(ps, ps->effects & outer, 5, 5, u, STRIDE, 37, ctxs, hit, rgb),
              "deliberately wrong: a block whose last row has other numbers is told apart");
    }
}

/* A block of 64 rows of 64 pixels against each row in a block of two (itself
 * twice): the same camera ray and hit, bit for bit, whatever else is in the
 * rtcIntersect1M call, which a render's pixel relies on to be its cell (its
 * rows share blocks with other pixels'; bench/harness/image.c). Against a
 * lone row (rtcIntersect1) it need not hold: plane-quad's pixel (14, 14)
 * centre ray meets the quad's diagonal, triangle 0 alone and triangle 1 in
 * any call of 2 or more. */
static void test_mixed_blocks(const char *scene, const mc_pixel_scene *ps)
{
    enum { ROWS = MC_MAX_OUTER_BATCH, STRIDE = 7 };
    static double u[ROWS * STRIDE];
    static _Alignas(16) char ctxs[ROWS * MC_MAX_CTX], pair[2 * MC_MAX_CTX];
    bool hit[ROWS], pair_hit[2];
    int xs[ROWS], ys[ROWS];
    const unsigned outer =
        MC_EFFECT_ANTIALIASING | MC_EFFECT_DEPTH_OF_FIELD | MC_EFFECT_MOTION_BLUR;
    uint64_t state = 7;
    int bad = 0, rows = 0;
    for (unsigned effects = 0; effects <= outer; effects++) {
        if ((effects & ~outer) || (effects & ~ps->effects))
            continue;
        /* an 8 x 8 patch from (xres / 2 - 2, yres / 2 - 2): plane-quad's (14, 14) */
        for (size_t i = 0; i < ROWS; i++) {
            xs[i] = ps->scene.xres / 2 - 2 + (int)(i % 8);
            ys[i] = ps->scene.yres / 2 - 2 + (int)(i / 8);
        }
        for (size_t i = 0; i < ROWS * STRIDE; i++)
            u[i] = block_number(&state, i / STRIDE);
        mc_counters counters = {0};
        mc_pixel_first_hits(ps, effects, xs, ys, u, STRIDE, ROWS, ctxs, hit, &counters);
        for (size_t i = 0; i < ROWS; i++) {
            mc_pixel_first_hits(ps, effects, (int[2]){xs[i], xs[i]}, (int[2]){ys[i], ys[i]},
                                u + i * STRIDE, 0, 2, pair, pair_hit, &counters);
            const mc_pixel_ctx *a = (const mc_pixel_ctx *)(ctxs + i * MC_MAX_CTX);
            const mc_pixel_ctx *b = (const mc_pixel_ctx *)pair;
            bool same = hit[i] == pair_hit[0] &&
                        same_bits(&a->weight, &b->weight, sizeof b->weight) &&
                        same_bits(&a->time, &b->time, sizeof b->time) &&
                        same_bits(&a->wo, &b->wo, sizeof b->wo);
            if (hit[i])
                same = same && same_bits(&a->p, &b->p, sizeof b->p) &&
                       same_bits(&a->ns, &b->ns, sizeof b->ns) && a->shape == b->shape &&
                       a->prim == b->prim;
            bad += !same;
            rows++;
        }
    }
    check(bad == 0,
          "%s: %d rows of 64 pixels in blocks of 64 get the camera ray and hit each gets in a "
          "block of two (%d differ)",
          scene, rows, bad);
}

int main(void)
{
    mc_error err;
    for (const expected *e = scenes; e->scene; e++) {
        const mc_pixel_scene *ps;
        if (mc_pixel_scene_get(e->scene, &ps, &err)) {
            check(false, "%s: %s", e->scene, err.msg);
            continue;
        }
        char got[256], want[256];
        effect_names(ps->effects, got, sizeof got);
        effect_names(e->effects, want, sizeof want);
        check(ps->effects == e->effects && ps->d_outer == e->d_outer,
              "%s: effects [%s] (expected [%s]), d_outer %d (expected %d)", e->scene, got, want,
              ps->d_outer, e->d_outer);
        test_info(e, ps);
        test_work(e->scene, ps);
        if (!strcmp(e->scene, "dof-spheres"))
            test_thin_lens(ps);
        if (!strcmp(e->scene, "motion-quad"))
            test_motion(ps);
    }
    test_pinhole_dims();
    test_removal();
    test_shadow_rule();
    test_closed_shutter();
    static const char *const block_scenes[] = {"plane-quad", "cornell-direct", "veach-mis",
                                               "dof-spheres", "motion-quad", "env-plane",
                                               "many-lights", "sun-sky"};
    for (size_t i = 0; i < sizeof block_scenes / sizeof block_scenes[0]; i++) {
        const mc_pixel_scene *ps;
        if (mc_pixel_scene_get(block_scenes[i], &ps, &err))
            check(false, "%s: %s", block_scenes[i], err.msg);
        else {
            test_block_rays(block_scenes[i], ps);
            test_mixed_blocks(block_scenes[i], ps);
        }
    }
    /* What the built-in scenes lack: a moving camera (with a lens and a
     * moving shape), a mitchell filter, a gaussian of two radii. */
    static const struct {
        const char *name, *filter;
    } block_filters[] = {
        {"block-mitchell",
         "PixelFilter \"mitchell\" \"float xradius\" [ 2 ] \"float yradius\" [ 1.5 ]"},
        {"block-gaussian", "PixelFilter \"gaussian\" \"float xradius\" [ 1 ] "
                           "\"float yradius\" [ 2.5 ] \"float sigma\" [ 0.6 ]"},
    };
    for (size_t i = 0; i < sizeof block_filters / sizeof block_filters[0]; i++) {
        char *base = effect_scene(WITH_AA | WITH_DOF | WITH_MB | WITH_AREA | WITH_OCCLUDER);
        char *text = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&text, &len);
        const char *look = strstr(base, "Camera "), *filter = strstr(base, "PixelFilter \"box\"");
        fprintf(f, "%.*sActiveTransform EndTime\nTranslate 0.3 0 0\nActiveTransform All\n"
                   "%.*s%s%s", (int)(look - base), base, (int)(filter - look), look,
                block_filters[i].filter, filter + strlen("PixelFilter \"box\""));
        fclose(f);
        const mc_pixel_scene *ps = add_scene(block_filters[i].name, text);
        if (ps) {
            check(ps->scene.camera.moving && ps->scene.filter.kind != MC_FILTER_BOX,
                  "%s: a moving camera and its filter", block_filters[i].name);
            test_block_rays(block_filters[i].name, ps);
        }
        free(text);
        free(base);
    }
    return check_summary();
}
