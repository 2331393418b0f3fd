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
 *    Skipped (not failed) when $MCVAR is not set. Its header carries the
 *    render's string attributes (mcvar:spp, mcvar:replicates, mcvar:seed,
 *    mcvar:estimator the canonical spec, mcvar:scene, mcvar:command,
 *    mcvar:version), and string attributes of any text (spaces, quotes,
 *    UTF-8, empty) round-trip through mc_exr_write and mc_exr_read.
 * 4. The preview (reports/preview.h) of a 64 x 48 image is 512 x 384
 *    (nearest neighbour, factor 8), a white light far above the exposure
 *    comes out 255, 255, 255, and a coloured one keeps its channel ratios
 *    (30 : 20 : 10, decoded from sRGB, within 2% of 8-bit rounding) where a
 *    per-channel clamp would make it white.
 * 5. mcvar compare (statistical, fixed seeds): plane-quad rendered with seeds
 *    1 and 2 (--spp 16 -m 8) does not differ at alpha = 0.01 (family-wise over
 *    the three channels by Sidak, so a pair of seeds fails with probability
 *    about 0.01 when the test is exact; these seeds pass or fail repeatably);
 *    a copy of the second with R, G, B times 1.02 (variance times 1.02^2)
 *    differs (exit 1), which the z of about 2% of the image mean over its
 *    standard error makes near certain; a size mismatch exits 2. */
#include <dirent.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <png.h>

#include "bench/harness/image.h"
#include "core/rng.h"
#include "core/exr.h"
#include "reports/preview.h"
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
        const char *want[][2] = {{"mcvar:spp", "8"},
                                 {"mcvar:replicates", "3"},
                                 {"mcvar:seed", "5"},
                                 {"mcvar:scene", scene},
                                 {"mcvar:estimator", r.estimator}};
        for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
            const char *got = mc_exr_attribute_value(&img, want[k][0]);
            check(got && !strcmp(got, want[k][1]), "the EXR's %s is '%s' (want '%s')",
                  want[k][0], got ? got : "(none)", want[k][1]);
        }
        const char *command = mc_exr_attribute_value(&img, "mcvar:command");
        const char *version = mc_exr_attribute_value(&img, "mcvar:version");
        check(command && strstr(command, "mcvar render ") && strstr(command, "--spp 8") &&
                  version && *version,
              "the EXR records the command '%s' and version '%s'", command ? command : "(none)",
              version ? version : "(none)");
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

/* Read a PNG as 8-bit RGB (caller frees); NULL when it cannot. */
static unsigned char *read_png(const char *path, int *width, int *height)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path))
        return NULL;
    im.format = PNG_FORMAT_RGB;
    unsigned char *px = malloc(PNG_IMAGE_SIZE(im));
    if (!px || !png_image_finish_read(&im, NULL, px, 0, NULL)) {
        free(px);
        png_image_free(&im);
        return NULL;
    }
    *width = (int)im.width;
    *height = (int)im.height;
    return px;
}

static double srgb_decode(unsigned char v)
{
    double e = v / 255.0;
    return e <= 0.04045 ? e / 12.92 : pow((e + 0.055) / 1.055, 2.4);
}

static void test_preview(const char *dir)
{
    enum { W = 64, H = 48 };
    static double plane[3][W * H];
    for (int c = 0; c < 3; c++)
        for (int i = 0; i < W * H; i++)
            plane[c][i] = 0.1 + 0.001 * (i % 97); /* grey, below the exposure's top */
    /* a white light at (10, 10) and a coloured one at (40, 30), both far above it */
    for (int c = 0; c < 3; c++) {
        plane[c][10 * W + 10] = 50.0;
        plane[c][30 * W + 40] = 30.0 - 10.0 * c;
    }
    const double *const rgb[3] = {plane[0], plane[1], plane[2]};
    char path[512];
    snprintf(path, sizeof path, "%s/preview.png", dir);
    mc_error err;
    double exposure = 0;
    mc_status s = mc_preview_write(path, rgb, W, H, &exposure, &err);
    check(s == MC_OK, "preview written: %s", s ? err.msg : "done");
    int w = 0, h = 0;
    unsigned char *px = s ? NULL : read_png(path, &w, &h);
    check(px && w == 512 && h == 384, "a 64 x 48 image previews as %d x %d (want 512 x 384)", w,
          h);
    if (!px || w != 512 || h != 384) {
        free(px);
        return;
    }
    int f = 8;
    const unsigned char *white = px + 3 * ((size_t)(10 * f + 3) * 512 + (size_t)(10 * f + 5));
    check(white[0] == 255 && white[1] == 255 && white[2] == 255,
          "a white light stays white: %d, %d, %d", white[0], white[1], white[2]);
    const unsigned char *col = px + 3 * ((size_t)(30 * f + 7) * 512 + (size_t)(40 * f));
    double g = srgb_decode(col[1]) / srgb_decode(col[0]), b = srgb_decode(col[2]) / srgb_decode(col[0]);
    check(col[0] == 255 && fabs(g - 2.0 / 3.0) < 0.02 && fabs(b - 1.0 / 3.0) < 0.02,
          "a (30, 20, 10) light keeps its hue: %d, %d, %d, G/R %.4f (2/3), B/R %.4f (1/3), "
          "exposure %.4g", col[0], col[1], col[2], g, b, exposure);
    /* nearest neighbour: all 8 x 8 copies of the white pixel are equal */
    size_t unequal = 0;
    for (int y = 10 * f; y < 11 * f; y++)
        for (int x = 10 * f; x < 11 * f; x++)
            unequal += memcmp(px + 3 * ((size_t)y * 512 + (size_t)x), white, 3) != 0;
    check(unequal == 0, "the upscaling is nearest neighbour: %zu of 64 copies differ", unequal);
    free(px);
}

/* Exit status of a shell command. */
static int run(const char *cmd)
{
    int rc = system(cmd);
    return rc == -1 || !WIFEXITED(rc) ? -1 : WEXITSTATUS(rc);
}

static void test_compare(const char *dir)
{
    const char *mcvar = getenv("MCVAR");
    if (!mcvar || !*mcvar) {
        printf("skip: $MCVAR is not set, so mcvar compare is not checked\n");
        return;
    }
    char cmd[4096], a[1100], b[1100], scaled[1100];
    for (int seed = 1; seed <= 2; seed++) {
        snprintf(cmd, sizeof cmd,
                 "'%s' render plane-quad --spp 16 -m 8 -s %d -t 2 -o '%s/seed%d' > /dev/null",
                 mcvar, seed, dir, seed);
        int rc = run(cmd);
        check(rc == 0, "mcvar render plane-quad -s %d exits 0 (%d)", seed, rc);
        if (rc)
            return;
    }
    snprintf(a, sizeof a, "%s/seed1/plane-quad.exr", dir);
    snprintf(b, sizeof b, "%s/seed2/plane-quad.exr", dir);
    snprintf(scaled, sizeof scaled, "%s/brighter.exr", dir);
    snprintf(cmd, sizeof cmd, "'%s' compare '%s' '%s' --alpha 0.01 -o '%s/diff.png'", mcvar, a, b,
             dir);
    int rc = run(cmd);
    check(rc == 0, "two seeds of one render do not differ at alpha 0.01 (exit %d)", rc);

    mc_exr_image img;
    mc_error err;
    mc_status s = mc_exr_read(b, &img, &err);
    check(s == MC_OK, "read %s: %s", b, s ? err.msg : "done");
    if (!s) {
        static const char *const names[] = {"R", "G", "B", "variance.R", "variance.G",
                                            "variance.B"};
        size_t n = (size_t)img.width * (size_t)img.height;
        for (int c = 0; c < 6; c++) {
            float *p = mc_exr_find(&img, names[c]);
            for (size_t i = 0; p && i < n; i++)
                p[i] *= c < 3 ? 1.02f : 1.02f * 1.02f;
        }
        s = mc_exr_write(scaled, &img, &err);
        check(s == MC_OK, "write the 2%% brighter copy: %s", s ? err.msg : "done");
    }
    mc_exr_image_free(&img);
    if (s)
        return;
    snprintf(cmd, sizeof cmd, "'%s' compare '%s' '%s'", mcvar, a, scaled);
    rc = run(cmd);
    check(rc == 1, "a 2%% brighter copy differs at alpha 0.01 (exit %d, want 1)", rc);
    snprintf(cmd, sizeof cmd, "'%s' compare '%s' '%s/render/exrscene.exr' 2> /dev/null", mcvar, a,
             dir);
    check(run(cmd) == 2, "images of different sizes are bad input (exit 2)");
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

    /* string attributes of any text */
    mc_exr_image_init(&img, 3, 2, &err);
    mc_exr_add_channel(&img, "R")[4] = 1.5f;
    const char *attrs[][2] = {{"mcvar:command", "mcvar render 'a b.pbrt' -e \"mis\""},
                              {"mcvar:empty", ""},
                              {"mcvar:utf8", "\xce\xb1 = 0.01"}};
    for (size_t k = 0; k < 3; k++)
        mc_exr_set_attribute(&img, attrs[k][0], attrs[k][1]);
    mc_exr_set_attribute(&img, "mcvar:empty", ""); /* replacing keeps one */
    snprintf(path, sizeof path, "%s/attributes.exr", dir);
    s = mc_exr_write(path, &img, &err);
    if (!s)
        s = mc_exr_read(path, &back, &err);
    check(s == MC_OK, "write and read %s: %s", path, s ? err.msg : "done");
    for (size_t k = 0; k < 3 && !s; k++) {
        const char *got = mc_exr_attribute_value(&back, attrs[k][0]);
        check(got && !strcmp(got, attrs[k][1]), "attribute %s round-trips: '%s'", attrs[k][0],
              got ? got : "(none)");
    }
    check(!s && back.n_attributes == 3, "3 string attributes read back (%zu)", back.n_attributes);
    mc_exr_image_free(&img);
    mc_exr_image_free(&back);

    /* 3. the render's file */
    test_render_file(dir);
    /* 4. the preview */
    test_preview(dir);
    /* 5. mcvar compare */
    test_compare(dir);

    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        printf("note: could not remove %s\n", dir);
    return check_summary();
}
