/* cmd_points.c: `mcvar points SAMPLER -n N -d D [-s SEED] [--padding groups|global]
 * [--groups LIST] [--csv FILE] [--image FILE.png]` and `mcvar list samplers`.
 *
 * Writes the N points of one randomization of a sampler
 * (estimators/samplers/sampler.h), seeded as replicate 0 of the cell named by
 * the sampler's canonical spec: a CSV with columns u0..u{D-1} and a PNG of the
 * 2-D projections (0,1), (2,3), ... (an odd last dimension against i/N). For
 * the base-2 nets (sobol, pmj02) it prints, for each group of two or more
 * dimensions, whether its first two dimensions put exactly one point in every
 * elementary interval of area 1/N (the (0,m,2)-net property; Niederreiter
 * 1992, "Random Number Generation and Quasi-Monte Carlo Methods"). Outputs go
 * through a temporary file and a rename. */
#include "bench/cli/commands.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bench/cli/cli.h"
#include "estimators/samplers/sampler.h"
#include "core/file.h"
#include "reports/png.h"

#define POINTS_SEED 1

static const mc_cli_option points_options[] = {
    {"-n", "N", NULL, "points of the randomization, 1 to 2^24", MC_CLI_REQUIRED},
    {"-d", "D", NULL, "dimensions of a point, 1 to 31", MC_CLI_REQUIRED},
    {"-s", "SEED", MC_CLI_STR(POINTS_SEED),
     "the base seed: the points are replicate 0 of the cell named by the sampler's canonical spec",
     0},
    {"--padding", "groups|global", "groups",
     "groups: each group of the layout its own randomized sequence with a permuted index; "
     "global: one D-dimensional sequence", 0},
    {"--groups", "LIST", "pairs",
     "the layout's group sizes, e.g. 2,2,1,3,2 (a pixel's pixel lens time light brdf); they "
     "add up to D", 0},
    {"--csv", "FILE", NULL, "write the points: columns u0..u{D-1}, one row per point", 0},
    {"--image", "FILE.png", NULL,
     "write the 2-D projections (0,1), (2,3), ... (an odd last dimension against i/N)", 0},
    {NULL, NULL, NULL, NULL, 0},
};

const mc_cli_command mc_cli_points = {
    .name = "points",
    .operands = "SAMPLER",
    .summary = "Write the N points of one randomization of a sampler (mcvar list samplers; "
               "SAMPLER is a spec such as sobol:scramble=lms-shift) and print, for sobol and "
               "pmj02 at N a power of two, whether the first two dimensions of each group of "
               "two or more hold exactly one point in every elementary interval of area 1/N.",
    .options = points_options,
    .run = mc_cmd_points,
};

enum { PANEL = 256, GAP = 8 };
static const uint64_t max_points = UINT64_C(1) << 24;

void mc_list_samplers(FILE *out)
{
    fprintf(out, "samplers (estimator key sampler=NAME; mcvar points NAME shows one):\n");
    for (const mc_sampler_type *const *t = mc_sampler_types; *t; t++) {
        fprintf(out, "  %-12s %s\n", (*t)->name, (*t)->summary);
        for (const mc_param *p = (*t)->params; p->key; p++)
            fprintf(out, "    %-11s %-8s default %-12s %s\n", p->key, p->type, p->def, p->help);
        if ((*t)->max_stream_dim < MC_SAMPLER_MAX_DIM)
            fprintf(out, "    %-11s %-8s default %-12s groups, or global for d <= %d (a %d-D "
                    "sequence: wider groups are split)\n", "padding", "name", "groups",
                    (*t)->max_stream_dim, (*t)->max_stream_dim);
        else
            fprintf(out, "    %-11s %-8s default %-12s groups or global\n", "padding", "name",
                    "groups");
    }
}

#define usage_error(...) mc_cli_usage_error(&mc_cli_points, __VA_ARGS__)

/* "2,2,1,3,2" into sizes; false on anything else. */
static bool parse_groups(const char *s, int *sizes, int *count)
{
    *count = 0;
    for (const char *p = s;;) {
        char *end;
        long v = strtol(p, &end, 10);
        if (end == p || v < 1 || v > MC_SAMPLER_MAX_DIM || *count == MC_SAMPLER_MAX_DIM)
            return false;
        sizes[(*count)++] = (int)v;
        if (!*end)
            return true;
        if (*end != ',')
            return false;
        p = end + 1;
    }
}

static mc_status write_csv(const char *path, const double *u, uint64_t n, int d, mc_error *err)
{
    char *tmp;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    for (int j = 0; j < d; j++)
        fprintf(f, "%su%d", j ? "," : "", j);
    fputc('\n', f);
    for (uint64_t i = 0; i < n; i++)
        for (int j = 0; j < d; j++)
            fprintf(f, "%.17g%c", u[i * (uint64_t)d + (uint64_t)j], j + 1 < d ? ',' : '\n');
    return mc_atomic_commit(f, tmp, path, err);
}

/* One panel per projection (0,1), (2,3), ..., x across, y up; black dots. */
static mc_status write_image(const char *path, const double *u, uint64_t n, int d,
                             mc_error *err)
{
    int panels = (d + 1) / 2;
    int width = panels * PANEL + (panels - 1) * GAP, height = PANEL;
    unsigned char *rgb = malloc((size_t)width * height * 3);
    if (!rgb)
        return mc_error_set(err, MC_EIO, "%s: out of memory for the image", path);
    memset(rgb, 255, (size_t)width * height * 3);
    for (int p = 0; p < panels; p++) { /* a grey frame */
        int x0 = p * (PANEL + GAP);
        for (int t = 0; t < PANEL; t++) {
            int edge[4][2] = {{x0 + t, 0}, {x0 + t, PANEL - 1}, {x0, t}, {x0 + PANEL - 1, t}};
            for (int e = 0; e < 4; e++)
                memset(&rgb[3 * ((size_t)edge[e][1] * width + edge[e][0])], 180, 3);
        }
    }
    int dot = n <= 1024 ? 1 : 0; /* a 3x3 dot for few points, one pixel for many */
    for (uint64_t i = 0; i < n; i++)
        for (int p = 0; p < panels; p++) {
            const double *row = u + i * (uint64_t)d;
            double x = row[2 * p], y = 2 * p + 1 < d ? row[2 * p + 1] : ((double)i + 0.5) / n;
            int px = (int)(x * PANEL), py = PANEL - 1 - (int)(y * PANEL);
            for (int dy = -dot; dy <= dot; dy++)
                for (int dx = -dot; dx <= dot; dx++) {
                    int cx = px + dx, cy = py + dy;
                    if (cx >= 0 && cx < PANEL && cy >= 0 && cy < PANEL)
                        memset(&rgb[3 * ((size_t)cy * width + (size_t)(p * (PANEL + GAP) + cx))],
                               0, 3);
                }
        }
    mc_status s = mc_png_write_rgb8(path, rgb, width, height, err);
    free(rgb);
    return s;
}

/* The net check of every group of two or more dimensions. */
static void print_net_check(const mc_sampler *s, const double *u, uint64_t n)
{
    if (n & (n - 1)) {
        printf("nets       n = %llu is not a power of two: no elementary-interval check\n",
               (unsigned long long)n);
        return;
    }
    int offset = 0;
    for (int g = 0; g < s->layout.n_groups; g++) {
        int size = s->layout.groups[g];
        if (size >= 2) {
            int bad;
            bool ok = mc_sampler_is_02_net(u + offset, n, (size_t)s->layout.d, &bad);
            if (ok)
                printf("nets       dims (%d,%d): every elementary interval of area 1/%llu holds "
                       "exactly one point\n",
                       offset, offset + 1, (unsigned long long)n);
            else
                printf("nets       dims (%d,%d): NOT a (0,m,2)-net: an interval of %llu x %llu "
                       "cells holds two points\n",
                       offset, offset + 1, 1ull << bad, (unsigned long long)(n >> bad));
        }
        offset += size;
    }
}

int mc_cmd_points(int argc, char **argv)
{
    const char *spec_text = NULL, *csv_path = NULL, *image_path = NULL, *padding = NULL;
    const char *groups_text = NULL;
    uint64_t n = 0, d = 0, seed = POINTS_SEED;
    for (int i = 1; i < argc; i++) {
        const mc_cli_option *o;
        const char *v;
        mc_cli_arg kind = mc_cli_next(&mc_cli_points, argc, argv, &i, &o, &v);
        if (kind == MC_CLI_HELP)
            return 0;
        if (kind == MC_CLI_ERROR)
            return MC_EUSAGE;
        if (kind == MC_CLI_OPERAND) {
            if (spec_text)
                return usage_error("one SAMPLER only, not '%s' and '%s'", spec_text, v);
            spec_text = v;
        } else if (!strcmp(o->name, "-n")) {
            if (!mc_cli_parse_u64(v, &n) || n < 1 || n > max_points)
                return usage_error("-n '%s' must be a whole number of points, 1 to 2^24", v);
        } else if (!strcmp(o->name, "-d")) {
            if (!mc_cli_parse_u64(v, &d) || d < 1 || d > MC_SAMPLER_MAX_DIM)
                return usage_error("-d '%s' must be a whole number, 1 to %d", v,
                                   MC_SAMPLER_MAX_DIM);
        } else if (!strcmp(o->name, "-s")) {
            if (!mc_cli_parse_u64(v, &seed))
                return usage_error("-s '%s' must be a whole number (the seed)", v);
        } else if (!strcmp(o->name, "--padding")) {
            if (strcmp(v, "groups") && strcmp(v, "global"))
                return usage_error("--padding '%s' must be groups or global", v);
            padding = v;
        } else if (!strcmp(o->name, "--groups")) {
            groups_text = v;
        } else if (!strcmp(o->name, "--csv")) {
            csv_path = v;
        } else {
            image_path = v;
        }
    }
    if (!spec_text)
        return usage_error("missing SAMPLER (`mcvar list samplers` lists them)");
    if (!n || !d)
        return usage_error("-n and -d are required");

    mc_sampler_layout layout;
    mc_error err;
    if (groups_text) {
        int sizes[MC_SAMPLER_MAX_DIM], count;
        if (!parse_groups(groups_text, sizes, &count))
            return usage_error("--groups '%s' must be sizes like 2,2,1,3,2", groups_text);
        if (mc_sampler_layout_groups(sizes, count, &layout, &err))
            return usage_error("--groups '%s': %s", groups_text, err.msg);
        if ((uint64_t)layout.d != d)
            return usage_error("--groups '%s' adds up to %d dimensions, -d says %llu",
                               groups_text, layout.d, (unsigned long long)d);
    } else {
        mc_sampler_layout_pairs((int)d, &layout);
    }

    /* --padding is the padding key: appended to the spec (a second key is an error). */
    char *full = NULL;
    if (padding) {
        size_t len = strlen(spec_text) + strlen(padding) + 16;
        full = malloc(len);
        if (!full)
            return 3;
        snprintf(full, len, "%s%spadding=%s", spec_text, strchr(spec_text, ':') ? "," : ":",
                 padding);
    }
    mc_sampler_config *cfg = NULL;
    mc_sampler *s = NULL;
    mc_status st = mc_sampler_config_from_text(full ? full : spec_text, &cfg, &err);
    if (!st)
        st = mc_sampler_create(cfg, &layout, &s, &err);
    free(full);
    if (st) {
        fprintf(stderr, "mcvar points: %s\n", err.msg);
        mc_sampler_config_free(cfg);
        return st;
    }
    double *u = malloc((size_t)n * (size_t)d * sizeof *u);
    int status = 0;
    if (!u) {
        fprintf(stderr, "mcvar points: out of memory for %llu points\n", (unsigned long long)n);
        status = 3;
        goto done;
    }
    mc_rng rng;
    mc_rng_for_replicate(&rng, seed, cfg->canonical, 0, MC_STREAM_SAMPLES);
    mc_sampler_randomize(s, &rng, n);
    mc_sampler_fill(s, 0, (size_t)n, u);

    printf("sampler    %s\n", cfg->canonical);
    printf("points     %llu in %llu dimensions (seed %llu), groups", (unsigned long long)n,
           (unsigned long long)d, (unsigned long long)seed);
    for (int g = 0; g < layout.n_groups; g++)
        printf("%s%d", g ? "," : " ", layout.groups[g]);
    printf("\n");
    if (!strcmp(cfg->type->name, "sobol") || !strcmp(cfg->type->name, "pmj02"))
        print_net_check(s, u, n);
    if (csv_path) {
        if (write_csv(csv_path, u, n, (int)d, &err)) {
            fprintf(stderr, "mcvar points: %s\n", err.msg);
            status = 3;
            goto done;
        }
        printf("wrote      %s\n", csv_path);
    }
    if (image_path) {
        if (write_image(image_path, u, n, (int)d, &err)) {
            fprintf(stderr, "mcvar points: %s\n", err.msg);
            status = 3;
            goto done;
        }
        printf("wrote      %s (projections (0,1), (2,3), ...; x across, y up%s)\n", image_path,
               d % 2 ? "; the last dimension against i/N" : "");
    }
done:
    free(u);
    mc_sampler_free(s);
    mc_sampler_config_free(cfg);
    return status;
}
