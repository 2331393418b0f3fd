/* bench_replay.c: the renderer's rays per second beside a replay of the very
 * same rays through Embree with nothing else, measured in the same run.
 *
 * A render (`mcvar render`'s image loop, mc_render_image) is run once with a
 * recorder (mc_rt_set_recorder) that keeps every ray each thread traces, in
 * order: origin, direction, extent, time and kind (camera, shadow, brdf).
 * The replay then traces each thread's rays, in the same order on a thread of
 * its own, through rtcIntersect1 (camera rays in the full scene, brdf rays in
 * the emitters-only scene) and rtcOccluded1 (shadow rays in the full scene):
 * the same Embree scenes, so spheres and disks go through the same
 * double-precision user-geometry callbacks. The render is then timed without
 * the recorder. The figure is render rays/s over replay rays/s: 1 means the
 * renderer costs nothing beyond its rays (target: at least 0.6 everywhere;
 * at least 1.0 where the renderer batches rays and the replay does not:
 * camera rays under mis and importance, shadow rays under splitting). One
 * thread: thread CPU time of both; two threads: wall time and the threads'
 * summed CPU time of both (the machine may be shared: CPU time is the steadier
 * figure).
 *
 * Scenes: killeroo-simple (read from SOURCE_ROOT/../shared/scenes/killeroos
 * or ../../shared, skipped with a message when absent), cornell-direct,
 * dof-spheres and motion-quad; estimators mis and importance:technique=light.
 * Two further tables say where batching pays:
 *   - shadow rays under splitting:k=16,technique=light (k shadow rays leave
 *     one shading point): the recorded shadow rays replayed one by one through
 *     rtcOccluded1 and in runs of consecutive shadow rays (at most 64, the
 *     renderer's blocks) through rtcOccluded1M, and the render's ratio;
 *   - camera rays: the recorded camera rays (a tile's, pixel after pixel)
 *     through rtcIntersect1 and, in blocks of 64, through rtcIntersect1M with
 *     the coherent flag, as the renderer traces them (mc_rt_intersect_many).
 *
 * Usage: bench_replay [SOURCE_ROOT] [--quick | --full]; MCVAR_BENCH_QUICK=1
 * also selects the quick mode (fewer samples, one timing run, no killeroo in
 * the batching tables): a smoke run. killeroo-simple renders at --spp 4 -m 2
 * by default, to keep the run short; --full renders it as `mcvar render`'s
 * headline figure does, at --spp 16 -m 4 (54 M rays, 2.2 GB of recorded
 * rays, about two minutes more). */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench/harness/driver.h"
#include "bench/harness/image.h"
#include "integrands/pixel/pixel.h"

static double wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- recording ------------------------------------------------------------- */

enum { MAX_LOGS = 64 };

typedef struct ray_log {
    mc_rt_ray *rays;
    size_t n, cap;
} ray_log;

static ray_log logs[MAX_LOGS];
static int n_logs;
static int generation = 1;  /* a new recording: every thread takes a new log */
static bool lost;           /* a ray that could not be kept */
static pthread_mutex_t logs_lock = PTHREAD_MUTEX_INITIALIZER;
static _Thread_local ray_log *mine;
static _Thread_local int mine_generation;

static void record(void *user, const mc_rt_ray *ray)
{
    if (mine_generation != generation) {
        pthread_mutex_lock(&logs_lock);
        mine = n_logs < MAX_LOGS ? &logs[n_logs++] : NULL;
        pthread_mutex_unlock(&logs_lock);
        mine_generation = generation;
    }
    if (!mine) {
        lost = true;
        return;
    }
    if (mine->n == mine->cap) {
        size_t cap = mine->cap ? 2 * mine->cap : 1 << 16;
        mc_rt_ray *grown = realloc(mine->rays, cap * sizeof *grown);
        if (!grown) {
            lost = true;
            return;
        }
        mine->rays = grown;
        mine->cap = cap;
    }
    mine->rays[mine->n++] = *ray;
}

static void clear_logs(void)
{
    for (int i = 0; i < n_logs; i++)
        free(logs[i].rays);
    memset(logs, 0, sizeof logs);
    n_logs = 0;
    generation++;
    lost = false;
}

/* ---- replay ---------------------------------------------------------------- */

static void ray_of(const mc_rt_ray *r, struct RTCRay *ray)
{
    ray->org_x = r->org[0], ray->org_y = r->org[1], ray->org_z = r->org[2];
    ray->dir_x = r->dir[0], ray->dir_y = r->dir[1], ray->dir_z = r->dir[2];
    ray->tnear = 0.0f;
    ray->tfar = r->tfar;
    ray->time = r->time;
    ray->mask = 0xffffffffu;
    ray->id = 0;
    ray->flags = 0;
}

/* Trace rays[0..n) one by one as the renderer traced them; the hits and
 * blocked shadow rays are counted so that nothing is optimized away. */
static size_t replay_scalar(const mc_rt *rt, const mc_rt_ray *rays, size_t n)
{
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    size_t found = 0;
    for (size_t i = 0; i < n; i++) {
        const mc_rt_ray *r = &rays[i];
        if (r->kind == MC_RT_RAY_SHADOW) {
            struct RTCRay ray;
            ray_of(r, &ray);
            rtcOccluded1(rt->all, &context, &ray);
            found += ray.tfar < 0.0f;
        } else {
            struct RTCRayHit rh;
            ray_of(r, &rh.ray);
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(r->kind == MC_RT_RAY_BRDF ? rt->emitters : rt->all, &context, &rh);
            found += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
    }
    return found;
}

typedef struct replay_job {
    const mc_rt *rt;
    const ray_log *log;
    double cpu;
    size_t found;
} replay_job;

static void *replay_thread(void *arg)
{
    replay_job *job = arg;
    double t0 = mc_thread_cpu_seconds();
    job->found = replay_scalar(job->rt, job->log->rays, job->log->n);
    job->cpu = mc_thread_cpu_seconds() - t0;
    return NULL;
}

/* Every log on a thread of its own: wall and summed CPU seconds. */
static void replay_logs(const mc_rt *rt, double *wall, double *cpu)
{
    replay_job jobs[MAX_LOGS];
    pthread_t threads[MAX_LOGS];
    bool started[MAX_LOGS] = {false};
    double t0 = wall_seconds();
    for (int i = 0; i < n_logs; i++) {
        jobs[i] = (replay_job){.rt = rt, .log = &logs[i]};
        started[i] = n_logs > 1 && !pthread_create(&threads[i], NULL, replay_thread, &jobs[i]);
        if (!started[i])
            replay_thread(&jobs[i]);
    }
    *cpu = 0.0;
    for (int i = 0; i < n_logs; i++) {
        if (started[i])
            pthread_join(threads[i], NULL);
        *cpu += jobs[i].cpu;
    }
    *wall = wall_seconds() - t0;
}

/* ---- the table ------------------------------------------------------------- */

typedef struct run_config {
    uint64_t spp, replicates;
    int timing_runs;
} run_config;

typedef struct measured {
    double rays;
    double render_wall, render_cpu, replay_wall, replay_cpu;
} measured;

static mc_status render_once(const char *scene, const char *estimator, int threads,
                             const run_config *rc, mc_render_result *r, mc_error *err)
{
    mc_render_options opt = {.scene = scene, .estimator = estimator, .spp = rc->spp,
                             .replicates = rc->replicates, .seed = 1, .threads = threads};
    return mc_render_image(&opt, r, err);
}

/* Record one render, then time renders and replays (best of timing_runs each). */
static mc_status measure(const char *scene, const char *estimator, int threads,
                         const run_config *rc, measured *m, mc_error *err)
{
    mc_render_result r;
    clear_logs();
    mc_rt_set_recorder(record, NULL);
    mc_status s = render_once(scene, estimator, threads, rc, &r, err);
    mc_rt_set_recorder(NULL, NULL);
    if (s)
        return s;
    double rays = (double)(r.counters.rays_camera + r.counters.rays_shadow + r.counters.rays_brdf);
    mc_render_result_free(&r);
    size_t kept = 0;
    for (int i = 0; i < n_logs; i++)
        kept += logs[i].n;
    if (lost || (double)kept != rays)
        return mc_error_set(err, MC_EIO, "recorded %zu rays of the %.0f the render counted%s",
                            kept, rays, lost ? " (out of memory)" : "");
    const mc_pixel_scene *ps;
    if ((s = mc_pixel_scene_get(scene, &ps, err)))
        return s;
    *m = (measured){.rays = rays, .render_wall = INFINITY, .render_cpu = INFINITY,
                    .replay_wall = INFINITY, .replay_cpu = INFINITY};
    for (int run = 0; run < rc->timing_runs; run++) {
        double wall, cpu;
        replay_logs(&ps->rt, &wall, &cpu);
        m->replay_wall = fmin(m->replay_wall, wall);
        m->replay_cpu = fmin(m->replay_cpu, cpu);
        if ((s = render_once(scene, estimator, threads, rc, &r, err)))
            return s;
        m->render_wall = fmin(m->render_wall, r.wall_seconds);
        m->render_cpu = fmin(m->render_cpu, r.cpu_seconds);
        mc_render_result_free(&r);
    }
    return MC_OK;
}

static double worst = INFINITY;

static void print_ratio(const char *scene, const char *estimator, int threads, const char *clock,
                        double rays, double render_s, double replay_s)
{
    double ratio = replay_s / render_s;
    worst = fmin(worst, ratio);
    printf("%-16s %-28s %d %-4s %10.0f %12.3g %12.3g %7.2f\n", scene, estimator, threads, clock,
           rays, rays / render_s, rays / replay_s, ratio);
}

/* Shadow rays under splitting: one by one beside runs through rtcOccluded1M. */
static void shadow_batches(const char *scene, const char *name, const mc_pixel_scene *ps,
                           const run_config *rc)
{
    const char *estimator = "splitting:k=16,technique=light";
    measured m;
    mc_error err;
    if (measure(scene, estimator, 1, rc, &m, &err)) {
        fprintf(stderr, "bench_replay: %s\n", err.msg);
        return;
    }
    print_ratio(name, estimator, 1, "cpu", m.rays, m.render_cpu, m.replay_cpu);
    const ray_log *log = &logs[0];
    mc_rt_ray *shadow = malloc((log->n + 1) * sizeof *shadow);
    size_t *run_start = malloc((log->n + 1) * sizeof *run_start);
    struct RTCRay *rays = malloc((log->n + 1) * sizeof *rays);
    if (!shadow || !run_start || !rays) {
        free(shadow), free(run_start), free(rays);
        return;
    }
    /* The shadow rays, and where each run of consecutive ones starts. */
    size_t n = 0, runs = 0;
    bool in_run = false;
    for (size_t i = 0; i < log->n; i++) {
        bool is = log->rays[i].kind == MC_RT_RAY_SHADOW;
        if (is && (!in_run || n - run_start[runs - 1] == 64))
            run_start[runs++] = n;
        if (is)
            shadow[n++] = log->rays[i];
        in_run = is;
    }
    run_start[runs] = n;
    double one = INFINITY, many = INFINITY;
    for (int pass = 0; pass < 3; pass++) {
        double t0 = mc_thread_cpu_seconds();
        size_t a = replay_scalar(&ps->rt, shadow, n);
        one = fmin(one, mc_thread_cpu_seconds() - t0);
        for (size_t i = 0; i < n; i++)
            ray_of(&shadow[i], &rays[i]);
        struct RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        t0 = mc_thread_cpu_seconds();
        for (size_t r = 0; r < runs; r++)
            rtcOccluded1M(ps->rt.all, &context, rays + run_start[r],
                          (unsigned)(run_start[r + 1] - run_start[r]), sizeof *rays);
        many = fmin(many, mc_thread_cpu_seconds() - t0);
        size_t b = 0;
        for (size_t i = 0; i < n; i++)
            b += rays[i].tfar < 0.0f;
        if (a != b)
            printf("  note: rtcOccluded1M blocks %zu of the rays, rtcOccluded1 %zu\n", b, a);
    }
    printf("  %s shadow rays (%zu in %zu runs): rtcOccluded1 %.3g rays/s, rtcOccluded1M %.3g "
           "rays/s (%.2fx)\n",
           name, n, runs, (double)n / one, (double)n / many, one / many);
    free(shadow), free(run_start), free(rays);
}

/* Camera rays one by one beside blocks of 64 through coherent rtcIntersect1M. */
static void camera_batches(const char *name, const mc_pixel_scene *ps)
{
    const ray_log *log = &logs[0];
    struct RTCRayHit *hits = malloc((log->n + 1) * sizeof *hits);
    mc_rt_ray *camera = malloc((log->n + 1) * sizeof *camera);
    if (!hits || !camera) {
        free(hits), free(camera);
        return;
    }
    size_t n = 0;
    for (size_t i = 0; i < log->n; i++)
        if (log->rays[i].kind == MC_RT_RAY_CAMERA)
            camera[n++] = log->rays[i];
    double one = INFINITY, many = INFINITY;
    for (int pass = 0; pass < 3; pass++) {
        double t0 = mc_thread_cpu_seconds();
        replay_scalar(&ps->rt, camera, n);
        one = fmin(one, mc_thread_cpu_seconds() - t0);
        for (size_t i = 0; i < n; i++) {
            ray_of(&camera[i], &hits[i].ray);
            hits[i].hit.geomID = RTC_INVALID_GEOMETRY_ID;
            hits[i].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        }
        struct RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        t0 = mc_thread_cpu_seconds();
        for (size_t i = 0; i < n; i += 64)
            rtcIntersect1M(ps->rt.all, &context, hits + i, (unsigned)(n - i < 64 ? n - i : 64),
                           sizeof *hits);
        many = fmin(many, mc_thread_cpu_seconds() - t0);
    }
    printf("  %s camera rays (%zu): rtcIntersect1 %.3g rays/s, coherent rtcIntersect1M by 64 "
           "%.3g rays/s (%.2fx)\n",
           name, n, (double)n / one, (double)n / many, one / many);
    free(hits), free(camera);
}

/* SOURCE_ROOT/../shared/scenes/killeroos/killeroo-simple.pbrt or ../../shared; caller frees. */
static char *killeroo_path(const char *root)
{
    const char *const rel[] = {"../shared", "../../shared"};
    for (int i = 0; i < 2; i++) {
        size_t size = strlen(root) + 64;
        char *path = malloc(size);
        if (!path)
            return NULL;
        snprintf(path, size, "%s/%s/scenes/killeroos/killeroo-simple.pbrt", root, rel[i]);
        FILE *f = fopen(path, "r");
        if (f) {
            fclose(f);
            return path;
        }
        free(path);
    }
    return NULL;
}

int main(int argc, char **argv)
{
    const char *root = ".";
    bool quick = getenv("MCVAR_BENCH_QUICK") && strcmp(getenv("MCVAR_BENCH_QUICK"), "0");
    bool full = false;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick"))
            quick = true;
        else if (!strcmp(argv[i], "--full"))
            full = true;
        else
            root = argv[i];
    }
    char *killeroo = killeroo_path(root);
    if (!killeroo)
        printf("skip killeroo-simple: not found beside %s (../shared/scenes/killeroos)\n", root);
    const char *scenes[] = {killeroo ? killeroo : "", "cornell-direct", "dof-spheres",
                            "motion-quad"};
    const char *names[] = {"killeroo-simple", "cornell-direct", "dof-spheres", "motion-quad"};
    const char *estimators[] = {"mis", "importance:technique=light"};
    /* Small scenes (64 x 64 and less) get more samples than killeroo (700 x 700). */
    const run_config small = {quick ? 4 : 64, 2, quick ? 1 : 2};
    const run_config large = quick  ? (run_config){2, 2, 1}
                             : full ? (run_config){16, 4, 1}
                                    : (run_config){4, 2, 2};
    if (killeroo)
        printf("killeroo-simple at --spp %llu -m %llu, the others at --spp %llu -m %llu\n",
               (unsigned long long)large.spp, (unsigned long long)large.replicates,
               (unsigned long long)small.spp, (unsigned long long)small.replicates);
    printf("%-16s %-28s %s %-4s %10s %12s %12s %7s\n", "scene", "estimator", "t", "time", "rays",
           "render/s", "replay/s", "ratio");
    int status = 0;
    for (int sc = killeroo ? 0 : 1; sc < 4; sc++) {
        const run_config *rc = sc == 0 ? &large : &small;
        for (int e = 0; e < 2; e++)
            for (int threads = 1; threads <= 2; threads++) {
                measured m;
                mc_error err;
                if (measure(scenes[sc], estimators[e], threads, rc, &m, &err)) {
                    fprintf(stderr, "bench_replay: %s: %s\n", names[sc], err.msg);
                    status = 1;
                    continue;
                }
                if (threads > 1)
                    print_ratio(names[sc], estimators[e], threads, "wall", m.rays, m.render_wall,
                                m.replay_wall);
                print_ratio(names[sc], estimators[e], threads, "cpu", m.rays, m.render_cpu,
                            m.replay_cpu);
            }
    }
    printf("worst ratio %.2f (target >= 0.6)\n", worst);
    /* Splitting needs n >= k = 16 for its k inner samples per camera sample. */
    const run_config split_small = {quick ? 16 : 64, 2, quick ? 1 : 2};
    const run_config split_large = {16, 2, 1};
    printf("batching:\n");
    for (int sc = killeroo && !quick ? 0 : 1; sc < 2; sc++) {
        const mc_pixel_scene *ps;
        mc_error err;
        if (mc_pixel_scene_get(scenes[sc], &ps, &err))
            continue;
        shadow_batches(scenes[sc], names[sc], ps, sc == 0 ? &split_large : &split_small);
        camera_batches(names[sc], ps);
    }
    clear_logs();
    free(killeroo);
    return status;
}
