/* pixel_scene.c: prepared scenes, cached by name for the whole process; the
 * effect set; reference images; the analytic reference; `mcvar info`.
 *
 * The occluder rule (which shadow rays are traced). A shadow ray runs from a
 * point x of a receiver shape R to a light: a point y of an emitting shape E,
 * or a point light. It is skipped, V = 1, for the pair (R, light) when this
 * file proves that nothing can block it:
 *   - R is static and planar (a mesh whose vertices lie on one plane, or a
 *     disk): a ray from a point of a plane to a point off it meets the plane
 *     only at its start;
 *   - the light is a point or spot strictly off R's plane, a distant light
 *     not parallel to it, or a static emitting shape
 *     that is planar or a sphere and lies strictly on one side of R's plane: a
 *     planar emitter meets its own shadow rays only at their ends, and a
 *     sphere's hidden half is excluded analytically (pixel.c, V = 0 without a
 *     ray), so the emitter cannot block its own light;
 *   - and the scene has no other shape (point lights are not geometry).
 * A planar emitter never lights itself (cos theta = 0 along its plane), and a
 * lone sphere lights its inside along chords nothing can cross, so those
 * pairs are free too. Every other pair traces its shadow rays: the rule is
 * conservative, it never skips a ray that could be blocked, but it does not
 * look for separating planes or disjoint bounds. The effect `occluders` is set
 * when some pair is not free. */
#include "integrands/pixel/render.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "integrands/pixel/brdf.h"
#include "integrands/pixel/environment.h"
#include "core/exr.h"

static const char *const effect_names[MC_N_EFFECTS] = {
    "antialiasing", "depth-of-field", "motion-blur", "area-lights",
    "delta-lights", "glossy", "occluders", "environment",
};

const char *mc_effect_name(int i) { return i >= 0 && i < MC_N_EFFECTS ? effect_names[i] : "?"; }

/* ---- the effect set ------------------------------------------------------- */

/* Is shape s planar? Writes a point and unit normal of its plane. */
static bool shape_plane(const mc_shape *s, mc_vec3 *q, mc_vec3 *m)
{
    if (s->kind == MC_SHAPE_DISK) {
        *q = s->center0;
        *m = mc_vec3_normalize(s->normal0);
        return true;
    }
    if (s->kind != MC_SHAPE_MESH || s->n_triangles == 0)
        return false;
    /* The plane of the largest triangle, then every vertex checked against it. */
    double best = 0.0, scale = 0.0;
    for (size_t t = 0; t < s->n_triangles; t++) {
        const uint32_t *v = s->indices + 3 * t;
        mc_vec3 p[3];
        for (int k = 0; k < 3; k++)
            p[k] = mc_vec3_make(s->p0[3 * v[k]], s->p0[3 * v[k] + 1], s->p0[3 * v[k] + 2]);
        mc_vec3 c = mc_vec3_cross(mc_vec3_sub(p[1], p[0]), mc_vec3_sub(p[2], p[0]));
        double len = mc_vec3_length(c);
        if (len > best) {
            best = len;
            *q = p[0];
            *m = mc_vec3_scale(c, 1.0 / len);
        }
    }
    if (!(best > 0))
        return false;
    for (size_t i = 0; i < s->n_vertices; i++) {
        mc_vec3 p = mc_vec3_make(s->p0[3 * i], s->p0[3 * i + 1], s->p0[3 * i + 2]);
        scale = fmax(scale, mc_vec3_length(mc_vec3_sub(p, *q)));
    }
    for (size_t i = 0; i < s->n_vertices; i++) {
        mc_vec3 p = mc_vec3_make(s->p0[3 * i], s->p0[3 * i + 1], s->p0[3 * i + 2]);
        if (fabs(mc_vec3_dot(*m, mc_vec3_sub(p, *q))) > 1e-9 * scale)
            return false;
    }
    return true;
}

/* The sign (+1, -1) of the side of plane (q, m) that shape s lies on
 * strictly, or 0 when it touches or crosses the plane. */
static int side_of_plane(const mc_shape *s, mc_vec3 q, mc_vec3 m)
{
    double lo = INFINITY, hi = -INFINITY;
    if (s->kind == MC_SHAPE_MESH) {
        for (size_t i = 0; i < s->n_vertices; i++) {
            double h = mc_vec3_dot(m, mc_vec3_sub(mc_vec3_make(s->p0[3 * i], s->p0[3 * i + 1],
                                                               s->p0[3 * i + 2]),
                                                  q));
            lo = fmin(lo, h);
            hi = fmax(hi, h);
        }
    } else {
        double h = mc_vec3_dot(m, mc_vec3_sub(s->center0, q));
        double reach = s->radius;
        if (s->kind == MC_SHAPE_DISK) {
            double c = mc_vec3_dot(m, mc_vec3_normalize(s->normal0));
            reach = s->radius * mc_safe_sqrt(1.0 - c * c);
        }
        lo = h - reach;
        hi = h + reach;
    }
    return lo > 0 ? 1 : (hi < 0 ? -1 : 0);
}

/* The free pairs of the occluder rule (above): a table over receiver shapes
 * and sources, or NULL when none is free (only scenes of at most two shapes
 * can have one). Sets *any_blocked when some pair is not free. */
static bool *free_pairs(const mc_scene *s, size_t n_sources, bool *any_blocked)
{
    size_t n = s->n_shapes;
    bool lights = s->n_point_lights > 0 || s->has_environment;
    for (size_t i = 0; i < n; i++)
        lights |= s->shapes[i].area_light >= 0;
    *any_blocked = lights && n > 0; /* no light or no shape: no shadow ray at all */
    if (!*any_blocked || n > 2)
        return NULL;
    bool *table = calloc(n * n_sources, sizeof *table);
    if (!table)
        return NULL;
    bool any_free = false, blocked = false;
    for (size_t r = 0; r < n; r++) {
        const mc_shape *rs = &s->shapes[r];
        mc_vec3 q, m;
        bool planar = !rs->moving && shape_plane(rs, &q, &m);
        for (size_t src = 0; src < n_sources; src++) {
            bool ok = false;
            if (src < n) {
                const mc_shape *es = &s->shapes[src];
                if (es->area_light < 0)
                    continue; /* not a light: no pair */
                mc_vec3 q2, m2;
                bool e_planar = shape_plane(es, &q2, &m2);
                if (src == r)
                    ok = e_planar || (es->kind == MC_SHAPE_SPHERE && n == 1);
                else
                    ok = planar && !es->moving && (e_planar || es->kind == MC_SHAPE_SPHERE) &&
                         side_of_plane(es, q, m) != 0;
            } else if (src - n == s->n_point_lights) {
                ok = planar && n == 1; /* the environment: a lone plane cannot block it */
            } else {
                const mc_point_light *pl = &s->point_lights[src - n];
                double h = !planar                         ? 0.0
                           : pl->kind == MC_DELTA_DISTANT ? mc_vec3_dot(m, pl->dir)
                                                          : mc_vec3_dot(m, mc_vec3_sub(pl->position, q));
                ok = planar && n == 1 && h != 0.0;
            }
            table[r * n_sources + src] = ok;
            any_free |= ok;
            blocked |= !ok;
        }
    }
    *any_blocked = blocked;
    if (!any_free) {
        free(table);
        return NULL;
    }
    return table;
}

static unsigned scene_effects(const mc_scene *s, const mc_lights *lights)
{
    unsigned e = 0;
    if (s->pixel_samples > 1 && (s->filter.radius[0] > 0 || s->filter.radius[1] > 0))
        e |= MC_EFFECT_ANTIALIASING;
    if (s->camera.lens_radius > 0)
        e |= MC_EFFECT_DEPTH_OF_FIELD;
    bool moving = s->camera.moving;
    for (size_t i = 0; i < s->n_shapes; i++)
        moving |= s->shapes[i].moving;
    if (moving && s->camera.shutter_close > s->camera.shutter_open)
        e |= MC_EFFECT_MOTION_BLUR;
    if (lights->n > 0)
        e |= MC_EFFECT_AREA_LIGHTS;
    if (s->n_point_lights > 0)
        e |= MC_EFFECT_DELTA_LIGHTS;
    if (s->has_environment)
        e |= MC_EFFECT_ENVIRONMENT;
    for (size_t i = 0; i < s->n_shapes; i++) {
        const mc_material *m = &s->materials[s->shapes[i].material];
        if (m->kind == MC_MATERIAL_PHONG &&
            (m->ks[0] > 0 || m->ks[1] > 0 || m->ks[2] > 0 || (m->textured && m->tex.ks >= 0)))
            e |= MC_EFFECT_GLOSSY;
    }
    return e;
}

static double shutter_fraction(const mc_scene *s, double t)
{
    double span = s->time_end - s->time_start;
    return span > 0 ? mc_clamp((t - s->time_start) / span, 0.0, 1.0) : 0.0;
}

unsigned mc_pixel_effects_at(const mc_pixel_scene *ps, long spp)
{
    unsigned e = ps->effects & ~(unsigned)MC_EFFECT_ANTIALIASING;
    const mc_filter *f = &ps->scene.filter;
    long n = spp > 0 ? spp : ps->scene.pixel_samples;
    if (n > 1 && (f->radius[0] > 0 || f->radius[1] > 0))
        e |= MC_EFFECT_ANTIALIASING;
    return e;
}

int mc_pixel_outer_dims(unsigned effects)
{
    return (effects & MC_EFFECT_ANTIALIASING ? 2 : 0) + (effects & MC_EFFECT_DEPTH_OF_FIELD ? 2 : 0) +
           (effects & MC_EFFECT_MOTION_BLUR ? 1 : 0);
}

/* ---- the cache ------------------------------------------------------------ */

static pthread_mutex_t cache_lock = PTHREAD_MUTEX_INITIALIZER;
static mc_pixel_scene *cache;
static bool cache_registered;

static void reference_free(mc_pixel_scene *ps)
{
    for (int c = 0; c < 3; c++) {
        free(ps->reference[c]);
        free(ps->reference_stderr[c]);
        ps->reference[c] = ps->reference_stderr[c] = NULL;
    }
}

static void prepared_free(mc_pixel_scene *ps)
{
    if (!ps)
        return;
    mc_rt_free(&ps->rt);
    mc_lights_free(&ps->lights);
    free(ps->free_pair);
    mc_pixel_filter_free(ps);
    reference_free(ps);
    mc_scene_free(&ps->scene);
    free(ps->key);
    free(ps);
}

void mc_pixel_cache_clear(void)
{
    pthread_mutex_lock(&cache_lock);
    while (cache) {
        mc_pixel_scene *next = cache->next;
        prepared_free(cache);
        cache = next;
    }
    mc_rt_device_release(); /* scenes before the device */
    pthread_mutex_unlock(&cache_lock);
}

static mc_pixel_scene *cache_find(const char *key)
{
    for (mc_pixel_scene *ps = cache; ps; ps = ps->next)
        if (!strcmp(ps->key, key))
            return ps;
    return NULL;
}

static mc_status check_scene(const mc_scene *s, mc_error *err)
{
    if (s->xres <= 0 || s->yres <= 0)
        return mc_error_set(err, MC_EUSAGE, "%s: the image is %d x %d pixels", s->name, s->xres,
                            s->yres);
    if (!(s->camera.fov_deg > 0 && s->camera.fov_deg < 180))
        return mc_error_set(err, MC_EUSAGE, "%s: the camera's fov %g is not in (0, 180)", s->name,
                            s->camera.fov_deg);
    for (size_t i = 0; i < s->n_shapes; i++) {
        const mc_shape *sh = &s->shapes[i];
        if (sh->material < 0 || (size_t)sh->material >= s->n_materials)
            return mc_error_set(err, MC_EUSAGE, "%s: shape %zu has no material", s->name, i);
        if (sh->kind == MC_SHAPE_MESH)
            for (size_t t = 0; t < 3 * sh->n_triangles; t++)
                if (sh->indices[t] >= sh->n_vertices)
                    return mc_error_set(err, MC_EUSAGE, "%s:%d: vertex index %u out of range",
                                        sh->file ? sh->file : s->name, sh->line, sh->indices[t]);
    }
    return MC_OK;
}

/* A length that takes a ray from any point of any shape past every shape:
 * twice the radius about the origin that holds them all, plus 1. */
static double far_length(const mc_scene *s)
{
    double r = 0.0;
    for (size_t i = 0; i < s->n_shapes; i++) {
        const mc_shape *sh = &s->shapes[i];
        if (sh->kind != MC_SHAPE_MESH) {
            r = fmax(r, mc_vec3_length(sh->center0) + sh->radius);
            if (sh->moving)
                r = fmax(r, mc_vec3_length(sh->center1) + sh->radius);
            continue;
        }
        for (int pose = 0; pose < 2; pose++) {
            const double *v = pose ? sh->p1 : sh->p0;
            for (size_t k = 0; v && k < sh->n_vertices; k++)
                r = fmax(r, mc_vec3_length(mc_vec3_make(v[3 * k], v[3 * k + 1], v[3 * k + 2])));
        }
    }
    return 2.0 * r + 1.0;
}

static mc_status prepare(mc_pixel_scene *ps, mc_error *err)
{
    mc_status s = check_scene(&ps->scene, err);
    if (!s)
        s = mc_lights_init(&ps->lights, &ps->scene, err);
    if (s)
        return s;
    for (size_t i = 0; i < ps->scene.n_shapes; i++)
        if (ps->scene.shapes[i].moving && ps->scene.shapes[i].area_light >= 0)
            return mc_error_set(err, MC_EUSAGE, "%s: shape %zu is an area light that moves; "
                                "emitters must be static", ps->scene.name, i);
    ps->effects = scene_effects(&ps->scene, &ps->lights);
    ps->n_sources = ps->scene.n_shapes + ps->scene.n_point_lights + ps->scene.has_environment;
    ps->far = far_length(&ps->scene);
    bool blocked;
    ps->free_pair = free_pairs(&ps->scene, ps->n_sources, &blocked);
    if (blocked)
        ps->effects |= MC_EFFECT_OCCLUDERS;
    ps->d_outer = mc_pixel_outer_dims(ps->effects);
    for (size_t i = 0; i < ps->scene.n_shapes; i++)
        ps->n_moving += ps->scene.shapes[i].moving;
    /* Embree's motion blur only under the effect; otherwise moving shapes are
     * built static at the one time every ray has (the shutter's opening). */
    ps->motion_bvh = (ps->effects & MC_EFFECT_MOTION_BLUR) && ps->n_moving > 0;
    ps->shutter_static = shutter_fraction(&ps->scene, ps->scene.camera.shutter_open);
    s = mc_rt_build(&ps->rt, &ps->scene, ps->motion_bvh, ps->shutter_static, err);
    if (s)
        return s;
    double aspect = (double)ps->scene.xres / ps->scene.yres;
    if (aspect > 1) {
        ps->screen[0] = -aspect, ps->screen[1] = aspect, ps->screen[2] = -1, ps->screen[3] = 1;
    } else {
        ps->screen[0] = -1, ps->screen[1] = 1, ps->screen[2] = -1 / aspect, ps->screen[3] = 1 / aspect;
    }
    ps->tan_half_fov = tan(ps->scene.camera.fov_deg * 3.14159265358979323846 / 360.0);
    ps->screen_span[0] = ps->screen[1] - ps->screen[0];
    ps->screen_span[1] = ps->screen[3] - ps->screen[2];
    ps->pinhole[0] = mc_transform_point(&ps->scene.camera.camera_to_world, mc_vec3_make(0, 0, 0));
    ps->pinhole[1] = mc_transform_point(&ps->scene.camera.camera_to_world1, mc_vec3_make(0, 0, 0));
    return mc_pixel_filter_init(ps, err);
}

static void register_exit(void)
{
    if (!cache_registered) {
        atexit(mc_pixel_cache_clear);
        cache_registered = true;
    }
}

/* Prepare *scene under key and put it in the cache (the lock is held). */
static mc_status insert(const char *key, mc_scene *scene, const mc_pixel_scene **out, mc_error *err)
{
    mc_pixel_scene *ps = calloc(1, sizeof *ps);
    if (!ps) {
        mc_scene_free(scene);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    ps->scene = *scene;
    memset(scene, 0, sizeof *scene);
    ps->key = strdup(key);
    mc_status s = ps->key ? prepare(ps, err) : mc_error_set(err, MC_EIO, "out of memory");
    if (s) {
        prepared_free(ps);
        return s;
    }
    register_exit();
    ps->next = cache;
    cache = ps;
    if (out)
        *out = ps;
    return MC_OK;
}

mc_status mc_pixel_scene_get(const char *name_or_path, const mc_pixel_scene **out, mc_error *err)
{
    pthread_mutex_lock(&cache_lock);
    mc_pixel_scene *found = cache_find(name_or_path);
    mc_status s = MC_OK;
    if (found) {
        *out = found;
    } else {
        mc_scene scene;
        memset(&scene, 0, sizeof scene);
        s = mc_scene_load(name_or_path, &scene, NULL, NULL, err);
        if (s)
            mc_scene_free(&scene);
        else
            s = insert(name_or_path, &scene, out, err);
    }
    pthread_mutex_unlock(&cache_lock);
    return s;
}

mc_status mc_pixel_scene_add(const char *name, mc_scene *scene, mc_error *err)
{
    pthread_mutex_lock(&cache_lock);
    mc_status s;
    if (cache_find(name)) {
        mc_scene_free(scene);
        s = mc_error_set(err, MC_EUSAGE, "a scene called '%s' is already loaded", name);
    } else {
        s = insert(name, scene, NULL, err);
    }
    pthread_mutex_unlock(&cache_lock);
    return s;
}

/* Read a reference image (channels R, G, B and stderr.R, .G, .B) into ps. */
static mc_status load_reference(mc_pixel_scene *ps, const char *path, mc_error *err)
{
    mc_exr_image img;
    mc_status s = mc_exr_read(path, &img, err);
    if (s) {
        mc_exr_image_free(&img);
        return s;
    }
    if (img.width != ps->scene.xres || img.height != ps->scene.yres) {
        s = mc_error_set(err, MC_EUSAGE, "%s: the reference is %d x %d, the scene %d x %d", path,
                         img.width, img.height, ps->scene.xres, ps->scene.yres);
        mc_exr_image_free(&img);
        return s;
    }
    static const char *const mean_names[3] = {"R", "G", "B"};
    static const char *const se_names[3] = {"stderr.R", "stderr.G", "stderr.B"};
    size_t n = (size_t)img.width * (size_t)img.height;
    float *mean[3], *se[3];
    for (int c = 0; c < 3; c++) {
        mean[c] = mc_exr_find(&img, mean_names[c]);
        se[c] = mc_exr_find(&img, se_names[c]);
        if (!mean[c]) {
            mc_exr_image_free(&img);
            return mc_error_set(err, MC_EUSAGE, "%s: the reference has no channel %s", path,
                                mean_names[c]);
        }
    }
    reference_free(ps);
    for (int c = 0; c < 3; c++) {
        ps->reference[c] = malloc(n * sizeof(float));
        ps->reference_stderr[c] = calloc(n, sizeof(float));
        if (!ps->reference[c] || !ps->reference_stderr[c]) {
            reference_free(ps);
            mc_exr_image_free(&img);
            return mc_error_set(err, MC_EIO, "out of memory");
        }
        memcpy(ps->reference[c], mean[c], n * sizeof(float));
        if (se[c])
            memcpy(ps->reference_stderr[c], se[c], n * sizeof(float));
    }
    mc_exr_image_free(&img);
    return MC_OK;
}

mc_status mc_pixel_set_reference(const char *name_or_path, const char *exr_path, mc_error *err)
{
    const mc_pixel_scene *cps;
    mc_status s = mc_pixel_scene_get(name_or_path, &cps, err);
    if (s)
        return s;
    pthread_mutex_lock(&cache_lock);
    s = load_reference((mc_pixel_scene *)cps, exr_path, err);
    pthread_mutex_unlock(&cache_lock);
    return s;
}

char *mc_pixel_scene_short_name(const char *name_or_path)
{
    const char *base = strrchr(name_or_path, '/');
    base = base ? base + 1 : name_or_path;
    char *name = strdup(base);
    if (!name)
        return NULL;
    char *dot = strrchr(name, '.');
    if (dot && dot != name && !strcmp(dot, ".pbrt"))
        *dot = '\0';
    return name;
}

/* ---- the analytic reference ----------------------------------------------- */

bool mc_pixel_analytic(const mc_pixel_scene *ps, unsigned effects, int x, int y, double rgb[3])
{
    /* (an environment map has no closed form here) */
    if (mc_pixel_outer_dims(effects) != 0 || (ps->effects & MC_EFFECT_OCCLUDERS) ||
        ps->scene.environment_map)
        return false;
    mc_vec3 org, dir;
    double weight, time;
    mc_pixel_camera_ray(ps, effects, x, y, NULL, &org, &dir, &weight, &time);
    mc_pixel_ctx ctx;
    mc_counters counters = {0};
    if (!mc_pixel_first_hit(ps, org, dir, weight, time, &ctx, &counters)) {
        for (int c = 0; c < 3; c++)
            rgb[c] = weight * ps->scene.environment_L[c];
        return true;
    }
    const mc_shape *hit_shape = &ps->scene.shapes[ctx.shape];
    const mc_material *m = &ctx.mat; /* its textures at the hit */
    if ((m->kind == MC_MATERIAL_PHONG && (m->ks[0] > 0 || m->ks[1] > 0 || m->ks[2] > 0)) ||
        (hit_shape->kind == MC_SHAPE_MESH && hit_shape->n0))
        return false;
    mc_pixel_term_rgb(ps, &ctx, rgb, &counters);
    for (size_t i = 0; i < ps->lights.n; i++) {
        const mc_emitter *e = &ps->lights.emitters[i];
        double g;
        if (e->kind == MC_SHAPE_MESH) {
            double h = mc_vec3_dot(e->n, mc_vec3_sub(ctx.p, e->v[0]));
            double size = sqrt(e->area);
            /* x on the emitter's own plane sees none of it; from behind a
             * one-sided emitter, none of its light. */
            if (fabs(h) <= 1e-12 * size || (!e->twosided && h <= 0))
                continue;
            g = mc_polygon_irradiance(ctx.p, ctx.ng, e->v, 3);
        } else if (e->kind == MC_SHAPE_SPHERE) {
            g = mc_sphere_irradiance(ctx.p, ctx.ng, e->center, e->radius);
            if (isnan(g))
                return false;
            if (!e->twosided && e->reverse)
                continue; /* emits inward only */
        } else {
            return false; /* no closed form for a disk here */
        }
        for (int c = 0; c < 3; c++)
            rgb[c] += m->kd[c] / 3.14159265358979323846 * e->L[c] * g;
    }
    /* No occluder: the whole hemisphere sees the environment, whose
     * irradiance is pi L. */
    for (int c = 0; c < 3; c++)
        rgb[c] = ctx.weight * (rgb[c] + m->kd[c] * ps->scene.environment_L[c]);
    return true;
}

/* ---- mcvar info ------------------------------------------------------------ */

int mc_pixel_layout(const mc_pixel_scene *ps, unsigned effects, char *buf, size_t size)
{
    static const struct {
        unsigned effect;
        const char *name;
        int dims;
    } outer[] = {
        {MC_EFFECT_ANTIALIASING, "pixel", 2},
        {MC_EFFECT_DEPTH_OF_FIELD, "lens", 2},
        {MC_EFFECT_MOTION_BLUR, "time", 1},
    };
    size_t len = 0;
    int dims = 0;
    buf[0] = '\0';
    for (int i = 0; i < 3; i++)
        if (effects & outer[i].effect) {
            len += (size_t)snprintf(buf + len, len < size ? size - len : 0, "%s%s[%d]",
                                    len ? " " : "", outer[i].name, outer[i].dims);
            dims += outer[i].dims;
        }
    /* The inner blocks: one sample of each technique of the MIS default (pixel.c),
     * light, brdf, then environment; none without area or infinite lights (the
     * inner integral is 0). */
    if (ps->lights.n > 0) {
        len += (size_t)snprintf(buf + len, len < size ? size - len : 0, "%slight[3] brdf[2]",
                                len ? " " : "");
        dims += 5;
    }
    if (ps->scene.has_environment) {
        len += (size_t)snprintf(buf + len, len < size ? size - len : 0, "%s%senvironment[2]",
                                len ? " " : "", ps->lights.n ? "" : "brdf[2] ");
        dims += ps->lights.n ? 2 : 4;
    }
    if (!len)
        snprintf(buf, size, "none");
    return dims;
}

/* Meshes by the pbrt shape they came from (triangle counts after subdivision),
 * and the meshes that carry vertex normals and uv, by where they were defined. */
static void print_mesh_info(const mc_scene *s, FILE *out)
{
    static const char *const sources[] = {"trianglemesh", "bilinearmesh", "loopsubdiv", "plymesh",
                                          NULL};
    fprintf(out, "mesh triangles:");
    int listed = 0;
    for (int k = 0; sources[k]; k++) {
        size_t n = 0, tri = 0;
        for (size_t i = 0; i < s->n_shapes; i++)
            if (s->shapes[i].kind == MC_SHAPE_MESH && s->shapes[i].source &&
                !strcmp(s->shapes[i].source, sources[k])) {
                n++;
                tri += s->shapes[i].n_triangles;
            }
        if (n)
            fprintf(out, "%s %s %zu (%zu triangles%s)", listed++ ? "," : "", sources[k], n, tri,
                    k == 2 ? " after subdivision" : "");
    }
    fprintf(out, "%s\n", listed ? "" : " none");
    for (int attr = 0; attr < 2; attr++) {
        size_t meshes = 0, with = 0;
        for (size_t i = 0; i < s->n_shapes; i++)
            if (s->shapes[i].kind == MC_SHAPE_MESH) {
                meshes++;
                with += (attr ? s->shapes[i].uv : s->shapes[i].n0) != NULL;
            }
        fprintf(out, "vertex %s: %zu of %zu meshes", attr ? "uv" : "normals", with, meshes);
        size_t shown = 0;
        for (size_t i = 0; i < s->n_shapes && shown <= 4; i++) {
            const mc_shape *sh = &s->shapes[i];
            if (sh->kind != MC_SHAPE_MESH || !(attr ? sh->uv : sh->n0))
                continue;
            if (shown++ == 4)
                fprintf(out, ", ...");
            else
                fprintf(out, "%s%s %s:%d:%d", shown == 1 ? " (" : ", ", sh->source, sh->file,
                        sh->line, sh->column);
        }
        fprintf(out, "%s\n", shown ? ")" : "");
    }
    size_t with_uv = 0, quadrics = 0;
    for (size_t i = 0; i < s->n_shapes; i++) {
        with_uv += s->shapes[i].kind != MC_SHAPE_MESH || s->shapes[i].uv;
        quadrics += s->shapes[i].kind != MC_SHAPE_MESH;
    }
    fprintf(out, "uv: %zu of %zu shapes (%zu meshes with vertex uv, %zu spheres and disks by "
                 "their parametric uv; other meshes pbrt-v4's per-triangle default)\n",
            with_uv, s->n_shapes, with_uv - quadrics, quadrics);
}

/* The materials whose parameters textures drive, and the textures. */
static void print_texture_info(const mc_scene *s, FILE *out)
{
    static const char *const kinds[] = {"constant", "imagemap", "checkerboard", "scale"};
    size_t count[4] = {0};
    for (size_t i = 0; i < s->n_textures; i++)
        count[s->textures[i].kind]++;
    fprintf(out, "textures: %zu (", s->n_textures);
    for (int k = 0; k < 4; k++)
        fprintf(out, "%s%s %zu", k ? ", " : "", kinds[k], count[k]);
    fprintf(out, ")\n");
    size_t textured = 0;
    for (size_t i = 0; i < s->n_materials; i++)
        textured += s->materials[i].textured;
    fprintf(out, "textured materials: %zu of %zu", textured, s->n_materials);
    size_t shown = 0;
    for (size_t i = 0; i < s->n_materials; i++) {
        const mc_material *m = &s->materials[i];
        if (!m->textured)
            continue;
        fprintf(out, "%s%s%s%s (%s%s%s)", shown++ ? ", " : " (", m->source, m->name ? " " : "",
                m->name ? m->name : "", m->tex.kd >= 0 || m->tex.ks >= 0 ? "reflectance" : "",
                (m->tex.kd >= 0 || m->tex.ks >= 0) &&
                        (m->tex.roughness[0] >= 0 || m->tex.roughness[1] >= 0)
                    ? ", "
                    : "",
                m->tex.roughness[0] >= 0 || m->tex.roughness[1] >= 0 ? "roughness" : "");
    }
    fprintf(out, "%s\n", shown ? ")" : "");
}

void mc_pixel_print_info(const mc_pixel_scene *ps, long spp, FILE *out)
{
    const mc_scene *s = &ps->scene;
    unsigned effects = mc_pixel_effects_at(ps, spp);
    fprintf(out, "effects:");
    int shown = 0;
    for (int i = 0; i < MC_N_EFFECTS; i++)
        if (effects & (1u << i)) {
            fprintf(out, " %s", effect_names[i]);
            shown++;
        }
    fprintf(out, "%s\n", shown ? "" : " none");
    char layout[256];
    int dims = mc_pixel_layout(ps, effects, layout, sizeof layout);
    fprintf(out, "layout: %s\n", layout);
    fprintf(out, "dims: %d\n", dims);
    fprintf(out, "scene: %s\n", ps->key);
    fprintf(out, "image: %d x %d\n", s->xres, s->yres);
    static const char *const filters[] = {"box", "gaussian", "mitchell"};
    fprintf(out, "filter: %s radius %g %g\n", filters[s->filter.kind], s->filter.radius[0],
            s->filter.radius[1]);
    fprintf(out, "camera: fov %g lens radius %g focal distance %g\n", s->camera.fov_deg,
            s->camera.lens_radius, s->camera.focal_distance);
    size_t meshes = 0, triangles = 0, spheres = 0, disks = 0;
    for (size_t i = 0; i < s->n_shapes; i++) {
        meshes += s->shapes[i].kind == MC_SHAPE_MESH;
        triangles += s->shapes[i].kind == MC_SHAPE_MESH ? s->shapes[i].n_triangles : 0;
        spheres += s->shapes[i].kind == MC_SHAPE_SPHERE;
        disks += s->shapes[i].kind == MC_SHAPE_DISK;
    }
    fprintf(out, "shapes: %zu (meshes %zu with %zu triangles, spheres %zu, disks %zu)\n",
            s->n_shapes, meshes, triangles, spheres, disks);
    print_mesh_info(s, out);
    print_texture_info(s, out);
    size_t diffuse = 0, phong = 0;
    for (size_t i = 0; i < s->n_materials; i++) {
        if (s->materials[i].kind == MC_MATERIAL_PHONG)
            phong++;
        else
            diffuse++;
    }
    fprintf(out, "materials: %zu (diffuse %zu, phong %zu)\n", s->n_materials, diffuse, phong);
    fprintf(out, "area lights: %zu (%zu emitting primitives)\n", s->n_area_lights, ps->lights.n);
    fprintf(out, "point lights: %zu\n", s->n_point_lights);
    fprintf(out, "motion-blur BVH: ");
    if (ps->motion_bvh)
        fprintf(out, "yes (2 time steps; moving shapes: %zu)\n", ps->n_moving);
    else if (ps->n_moving)
        fprintf(out, "no (the shutter does not open; moving shapes built in their pose at it: "
                     "%zu)\n", ps->n_moving);
    else
        fprintf(out, "no\n");
    bool env = s->has_environment;
    int d = ps->lights.n || env ? 2 : 0;
    fprintf(out, "techniques: uniform[%d] cosine[%d] brdf[%d]%s%s%s%s\n", d, d, d,
            ps->lights.n ? " light[3]" : "", ps->lights.has_sphere ? " light-solid-angle[3]" : "",
            env ? " environment[2]" : "",
            s->environment_map ? " environment-compensated[2]" : "");
    if (s->environment_map)
        fprintf(out, "environment map: %d x %d (equal-area octahedral)\n",
                s->environment_map->n, s->environment_map->n);
    fprintf(out, "samples per pixel: %ld%s\n", spp > 0 ? spp : (long)s->pixel_samples,
            spp > 0 ? "" : " (the scene's)");
    size_t free_pairs = 0, pairs = 0;
    for (size_t r = 0; r < s->n_shapes; r++)
        for (size_t src = 0; src < ps->n_sources; src++)
            if (src >= s->n_shapes || s->shapes[src].area_light >= 0) {
                pairs++;
                free_pairs += !mc_pixel_shadow_needed(ps, (int)r, src) ||
                              !(ps->effects & MC_EFFECT_OCCLUDERS);
            }
    fprintf(out, "shadow rays: %zu of %zu (receiver, light) pairs need none\n", free_pairs, pairs);
    fprintf(out, "reference: %s\n",
            ps->reference[0] ? "image"
            : (mc_pixel_outer_dims(effects) == 0 && !(ps->effects & MC_EFFECT_OCCLUDERS))
                ? "analytic where Lambert's formula applies"
                : "none");
}
