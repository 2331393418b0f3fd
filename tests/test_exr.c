/* test_exr.c: the EXR writer and reader (core/exr.h), and the image that
 * `mcvar render` writes.
 *
 * Theory checked (deterministic: ZIP compression is lossless and FLOAT
 * channels are stored as they are given, so nothing is statistical here):
 * 1. An image of FLOAT channels, with a height that is not a whole number of
 *    ZIP chunks and values that stress a float path (-0, denormals, infinities,
 *    NaN with a payload, random bit patterns), reads back through OpenEXRCore
 *    bit for bit: same size, same channel names, memcmp-equal pixels. The same
 *    comparison against a copy with one bit flipped must see the difference.
 * 2. No temporary file is left beside the image.
 * 3. The EXR that `mcvar render` writes ($MCVAR, a small scene written here,
 *    two threads) holds, bit for bit, the floats of the same render done in
 *    this process on one thread (mc_render_image: the seeds hash canonical
 *    specs, so another process and another thread count compute the same
 *    image), and render.csv has its header and one row of as many fields.
 *    Skipped (not failed) when $MCVAR is not set. */
#include <dirent.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bench/harness/image.h"
#include "core/rng.h"
#include "core/exr.h"
#include "tests/check.h"

static float from_bits(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* Are two images equal, bit for bit? */
static bool same_image(const mc_exr_image *a, const mc_exr_image *b, char *why, size_t size)
{
    if (a->width != b->width || a->height != b->height || a->n_channels != b->n_channels) {
        snprintf(why, size, "%d x %d with %zu channels vs %d x %d with %zu", a->width, a->height,
                 a->n_channels, b->width, b->height, b->n_channels);
        return false;
    }
    size_t n = (size_t)a->width * (size_t)a->height;
    for (size_t c = 0; c < a->n_channels; c++) {
        const float *other = mc_exr_find(b, a->channels[c].name);
        if (!other) {
            snprintf(why, size, "channel %s missing", a->channels[c].name);
            return false;
        }
        if (memcmp(a->channels[c].data, other, n * sizeof(float))) {
            snprintf(why, size, "channel %s differs", a->channels[c].name);
            return false;
        }
    }
    snprintf(why, size, "identical");
    return true;
}

static int count_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    int count = 0;
    if (!d)
        return -1;
    for (struct dirent *e; (e = readdir(d));)
        count += strstr(e->d_name, ".tmp-") != NULL;
    closedir(d);
    return count;
}

static const char scene_text[] =
    "LookAt 0 -4 3  0 0 0  0 0 1\n"
    "Camera \"perspective\" \"float fov\" 45\n"
    "Film \"rgb\" \"integer xresolution\" 12 \"integer yresolution\" 9\n"
    "WorldBegin\n"
    "AttributeBegin\n"
    "  Material \"diffuse\" \"rgb reflectance\" [0.5 0.4 0.3]\n"
    "  Shape \"trianglemesh\" \"point3 P\" [-5 -5 0  5 -5 0  5 5 0  -5 5 0]\n"
    "    \"integer indices\" [0 1 2 0 2 3]\n"
    "  Shape \"sphere\" \"float radius\" 0.5\n"
    "AttributeEnd\n"
    "AttributeBegin\n"
    "  AreaLightSource \"diffuse\" \"rgb L\" [4 3 2]\n"
    "  Shape \"trianglemesh\" \"point3 P\" [-1 -1 2  -1 1 2  1 1 2  1 -1 2]\n"
    "    \"integer indices\" [0 1 2 0 2 3]\n"
    "AttributeEnd\n";

static void test_render_file(const char *dir)
{
    const char *mcvar = getenv("MCVAR");
    if (!mcvar || !*mcvar) {
        printf("skip: $MCVAR is not set, so the written render is not checked\n");
        return;
    }
    char scene[1024], out[1024], cmd[4096], exr[1100];
    snprintf(cmd, sizeof cmd, "'%s' render 2>&1 | grep -q 'unknown command'", mcvar);
    if (system(cmd) == 0) {
        printf("skip: %s has no render command yet (bench/cli/main.c dispatch)\n", mcvar);
        return;
    }
    snprintf(scene, sizeof scene, "%s/exrscene.pbrt", dir);
    snprintf(out, sizeof out, "%s/render", dir);
    snprintf(exr, sizeof exr, "%s/exrscene.exr", out);
    FILE *f = fopen(scene, "w");
    fputs(scene_text, f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "'%s' render '%s' -e mis --spp 8 -m 3 -s 5 -t 2 -o '%s' > /dev/null",
             mcvar, scene, out);
    int rc = system(cmd);
    check(rc == 0, "mcvar render exits 0 (status %d)", rc);
    if (rc != 0)
        return;
    mc_render_options opt = {.scene = scene, .estimator = "mis", .spp = 8, .replicates = 3,
                             .seed = 5, .threads = 1};
    mc_render_result r;
    mc_error err;
    mc_status s = mc_render_image(&opt, &r, &err);
    check(s == MC_OK, "the same render in this process: %s", s ? err.msg : "done");
    if (s)
        return;
    mc_exr_image img;
    s = mc_exr_read(exr, &img, &err);
    check(s == MC_OK, "read %s: %s", exr, s ? err.msg : "done");
    if (!s) {
        static const char *const mean[3] = {"R", "G", "B"};
        static const char *const var[3] = {"variance.R", "variance.G", "variance.B"};
        size_t n = (size_t)r.width * (size_t)r.height, differ = 0, missing = 0;
        for (int c = 0; c < 3; c++) {
            const float *m = mc_exr_find(&img, mean[c]), *v = mc_exr_find(&img, var[c]);
            if (!m || !v) {
                missing++;
                continue;
            }
            for (size_t i = 0; i < n; i++) {
                float fm = (float)r.mean[c][i], fv = (float)r.variance[c][i];
                differ += memcmp(&fm, &m[i], sizeof fm) != 0 || memcmp(&fv, &v[i], sizeof fv) != 0;
            }
        }
        check(img.width == r.width && img.height == r.height && missing == 0 && differ == 0,
              "the written EXR (%d x %d) holds the render's floats bit for bit: %zu channels "
              "missing, %zu of %zu values differ",
              img.width, img.height, missing, differ, 6 * n);
    }
    mc_exr_image_free(&img);
    mc_render_result_free(&r);

    char csv[1100];
    snprintf(csv, sizeof csv, "%s/render.csv", out);
    FILE *cf = fopen(csv, "r");
    char line[2][8192] = {{0}};
    int lines = 0;
    while (cf && lines < 3 && fgets(lines < 2 ? line[lines] : cmd, sizeof line[0], cf))
        lines++;
    if (cf)
        fclose(cf);
    int fields[2] = {1, 1};
    for (int k = 0; k < 2; k++) {
        bool quoted = false;
        for (const char *p = line[k]; *p; p++) {
            quoted ^= *p == '"';
            fields[k] += *p == ',' && !quoted;
        }
    }
    check(lines == 2 && fields[0] == fields[1] && strstr(line[0], "rel_mse") &&
              strstr(line[0], "rays_per_second"),
          "render.csv: %d lines, %d header fields, %d row fields", lines, fields[0], fields[1]);
}

int main(void)
{
    char dir[] = "/tmp/mcvar-test-exr-XXXXXX";
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    /* 1. round trip */
    mc_exr_image img;
    mc_error err;
    const int w = 37, h = 23; /* ZIP chunks are 16 lines: 23 is one and a part */
    mc_exr_image_init(&img, w, h, &err);
    static const char *const names[] = {"R", "G", "B", "variance.R", "bias.R", "zz"};
    mc_rng rng;
    mc_rng_seed(&rng, 99);
    const uint32_t special[] = {0x80000000u, 0x00000001u, 0x007fffffu, 0x7f800000u, 0xff800000u,
                                0x7fc12345u, 0xffa00001u, 0x3f800000u, 0x7f7fffffu};
    for (size_t c = 0; c < sizeof names / sizeof names[0]; c++) {
        float *data = mc_exr_add_channel(&img, names[c]);
        for (int i = 0; i < w * h; i++)
            data[i] = i < 9 && c == 0 ? from_bits(special[i])
                      : c % 2     ? from_bits((uint32_t)mc_rng_next(&rng))
                                  : (float)(mc_rng_double(&rng) * 100.0 - 50.0);
    }
    char path[256];
    snprintf(path, sizeof path, "%s/round.exr", dir);
    mc_status s = mc_exr_write(path, &img, &err);
    check(s == MC_OK, "write %s: %s", path, s ? err.msg : "done");
    mc_exr_image back;
    s = mc_exr_read(path, &back, &err);
    check(s == MC_OK, "read it back: %s", s ? err.msg : "done");
    char why[256];
    bool same = !s && same_image(&img, &back, why, sizeof why);
    check(same, "read back bit for bit: %s", s ? "not read" : why);
    if (!s) {
        uint32_t bits;
        float *g = mc_exr_find(&back, "G");
        memcpy(&bits, &g[17], sizeof bits);
        bits ^= 1u << 7;
        memcpy(&g[17], &bits, sizeof bits);
        check(!same_image(&img, &back, why, sizeof why),
              "one flipped bit is seen by the same comparison: %s", why);
    }
    check(count_temporaries(dir) == 0, "no temporary file left in %s (%d found)", dir,
          count_temporaries(dir));
    mc_exr_image_free(&back);
    mc_exr_image_free(&img);

    /* a missing file is an error, not a crash */
    snprintf(path, sizeof path, "%s/missing.exr", dir);
    s = mc_exr_read(path, &back, &err);
    check(s != MC_OK, "reading a missing file fails: %s", err.msg);
    mc_exr_image_free(&back);

    /* 3. the render's file */
    test_render_file(dir);

    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        printf("note: could not remove %s\n", dir);
    return check_summary();
}
