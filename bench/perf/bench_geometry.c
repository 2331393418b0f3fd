/* bench_geometry.c: what loading a subdivided pbrt-v4 scene costs:
 * killeroo-simple (two killeroos, Shape "loopsubdiv" at level 1: Loop 1987,
 * "Smooth Subdivision Surfaces Based on Triangles", with pbrt-v4's limit
 * positions and normals), against the same scene with its control meshes
 * given as "trianglemesh", which is parsing alone, in the same run; and the
 * mesh memory per triangle, with and without the normals and uv.
 *
 * Each load runs REPEATS times and keeps its fastest (thread CPU time; the
 * files are in the page cache after the first), so that a busy machine
 * disturbs the ratio as little as possible. The scenes are beside the project
 * (SOURCE_ROOT/../shared/scenes/killeroos or ../../shared): without them,
 * exit 77. The targets of the subdivision work: at most 0.5 s for the load
 * and 64 bytes per triangle plus normals and uv. */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "integrands/pixel/scene.h"

enum { REPEATS = 5 };

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static char *read_text(const char *path, size_t extra)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *t = n >= 0 ? malloc((size_t)n + extra + 1) : NULL;
    if (t && fread(t, 1, (size_t)n, f) != (size_t)n) {
        free(t);
        t = NULL;
    }
    if (t)
        t[n] = 0;
    fclose(f);
    return t;
}

/* killeroo-simple with each Include of the loopsubdiv geometry replaced by
 * that geometry as a trianglemesh (the control mesh, without "levels"). */
static char *control_scene(const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/geometry/killeroo.pbrt", dir);
    char *geo = read_text(path, 2);
    snprintf(path, sizeof path, "%s/killeroo-simple.pbrt", dir);
    char *main_text = read_text(path, 0);
    const char *inc = "Include \"geometry/killeroo.pbrt\"", *lv = "\"integer levels\" [1 ]";
    char *at = geo ? strstr(geo, "\"loopsubdiv\"") : NULL, *l = geo ? strstr(geo, lv) : NULL;
    if (!main_text || !at || !l) {
        free(geo);
        free(main_text);
        return NULL;
    }
    memset(l, ' ', strlen(lv));
    memmove(at + 14, at + 12, strlen(at + 12) + 1);
    memcpy(at, "\"trianglemesh\"", 14);
    size_t n_inc = 0;
    for (const char *c = main_text; (c = strstr(c, inc)); c++)
        n_inc++;
    size_t size = strlen(main_text) + n_inc * strlen(geo) + 1;
    char *out = malloc(size), *w = out;
    const char *r = main_text, *c;
    while ((c = strstr(r, inc))) {
        memcpy(w, r, (size_t)(c - r));
        w += c - r;
        strcpy(w, geo);
        w += strlen(geo);
        r = c + strlen(inc);
    }
    strcpy(w, r);
    free(geo);
    free(main_text);
    return out;
}

static void quiet(void *user, const char *message) { (void)user, (void)message; }

/* The fastest of REPEATS loads: of the file path, or of text when not NULL. */
static double time_load(const char *path, const char *text, const char *dir, mc_scene *keep)
{
    double best = 1e300;
    for (int r = 0; r < REPEATS; r++) {
        mc_scene sc;
        mc_error err;
        double t0 = seconds();
        mc_status s = text ? mc_scene_load_string("control.pbrt", text, dir, &sc, quiet, NULL, &err)
                           : mc_scene_load_file(path, &sc, quiet, NULL, &err);
        double t = seconds() - t0;
        if (s) {
            fprintf(stderr, "bench_geometry: %s\n", err.msg);
            mc_scene_free(&sc);
            return -1;
        }
        best = t < best ? t : best;
        if (r == REPEATS - 1 && keep)
            *keep = sc;
        else
            mc_scene_free(&sc);
    }
    return best;
}

int main(int argc, char **argv)
{
    const char *root = argc > 1 ? argv[1] : ".";
    const char *const rel[] = {"../shared/scenes/killeroos", "../../shared/scenes/killeroos"};
    char dir[4096] = "", path[4200];
    for (int i = 0; i < 2 && !dir[0]; i++) {
        snprintf(path, sizeof path, "%s/%s/killeroo-simple.pbrt", root, rel[i]);
        if (access(path, R_OK) == 0)
            snprintf(dir, sizeof dir, "%s/%s", root, rel[i]);
    }
    if (!dir[0]) {
        printf("skip: no killeroo scenes beside %s (../shared/scenes/killeroos)\n", root);
        return 77;
    }
    snprintf(path, sizeof path, "%s/killeroo-simple.pbrt", dir);
    char *control = control_scene(dir);
    if (!control) {
        fprintf(stderr,
                "bench_geometry: %s/geometry/killeroo.pbrt is not the expected control mesh\n",
                dir);
        return 1;
    }
    mc_scene sc;
    double t_sub = time_load(path, NULL, dir, &sc), t_parse = time_load(NULL, control, dir, NULL);
    free(control);
    if (t_sub < 0 || t_parse < 0)
        return 1;
    size_t triangles = 0, sub_triangles = 0, bytes = 0, extra = 0;
    for (size_t i = 0; i < sc.n_shapes; i++) {
        const mc_shape *sh = &sc.shapes[i];
        if (sh->kind != MC_SHAPE_MESH)
            continue;
        size_t poses = sh->p1 ? 2 : 1, v = sh->n_vertices;
        triangles += sh->n_triangles;
        sub_triangles += !strcmp(sh->source, "loopsubdiv") ? sh->n_triangles : 0;
        bytes += poses * 3 * v * sizeof(double) + 3 * sh->n_triangles * sizeof(uint32_t);
        extra +=
            (sh->n0 ? poses * 3 * v * sizeof(double) : 0) + (sh->uv ? 2 * v * sizeof(double) : 0);
    }
    mc_scene_free(&sc);
    printf("killeroo-simple, fastest of %d loads (CPU time):\n", REPEATS);
    printf("  with subdivision (level 1, %zu of %zu triangles subdivided): %.3f s\n", sub_triangles,
           triangles, t_sub);
    printf("  parsing alone (the control meshes as trianglemesh):      %.3f s\n", t_parse);
    printf("  ratio: %.2f (subdivision and limit normals add %.3f s)\n", t_sub / t_parse,
           t_sub - t_parse);
    printf("  mesh memory: %.1f bytes per triangle, %.1f with the normals and uv "
           "(targets: 0.5 s, 64 bytes plus normals and uv)\n",
           (double)bytes / (double)triangles, (double)(bytes + extra) / (double)triangles);
    return 0;
}
