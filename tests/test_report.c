/* test_report.c: what `mcvar sweep` leaves for a reader: DIR/report.md and the
 * charts of DIR/plots (reports/report_md.c, reports/plots.c).
 *
 * Runs the mcvar binary (env MCVAR) on the default suite with every applicable
 * estimator (fewer n and replicates than the default, to stay fast) and checks:
 *  - report.md exists and holds the winners table (one line per integrand),
 *    the efficiency matrix, the exact command line and the version;
 *  - every chart report.md embeds or links exists; each .svg has an XML
 *    declaration and an <svg> element, each .png the PNG signature and a
 *    non-empty IHDR;
 *  - one series per estimator: in every per-integrand SVG the key lists as
 *    many series (guide lines aside) as sweep.csv has estimators on that
 *    integrand with a variance above rounding, each named after one of them;
 *    the suite chart lists uniform and each estimator that has a bar;
 *  - without gnuplot on PATH the sweep still succeeds with one warning, writes
 *    sweep.csv and report.md (which says why there are no charts) and no image.
 * No statistics: every check is deterministic. Exit 77 when gnuplot is absent
 * (the chart checks cannot run), after the no-gnuplot checks. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/spec.h"
#include "reports/analysis.h"
#include "reports/csv.h"
#include "reports/plots.h"
#include "tests/check.h"

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while ((got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (n + 1 == cap)
            buf = realloc(buf, cap *= 2);
    }
    fclose(f);
    buf[n] = '\0';
    if (len)
        *len = n;
    return buf;
}

static bool gnuplot_on_path(void)
{
    const char *path = getenv("PATH");
    char buf[4096];
    while (path && *path) {
        size_t len = strcspn(path, ":");
        snprintf(buf, sizeof buf, "%.*s/gnuplot", (int)len, path);
        if (access(buf, X_OK) == 0)
            return true;
        path += len + (path[len] == ':');
    }
    return false;
}

/* The key titles of a gnuplot SVG: a plot's group opens with its key text,
 * before it draws anything (a plot without a title starts with its path). */
static size_t key_titles(const char *svg, char titles[][256], size_t max)
{
    size_t k = 0;
    const char *p = svg;
    while ((p = strstr(p, "<g id=\"gnuplot_plot_")) && k < max) {
        const char *text = strstr(p, "<text>");
        const char *path = strstr(p, "<path");
        p++;
        if (!text || (path && path < text))
            continue;
        text += strlen("<text>");
        const char *end = strstr(text, "</text>");
        if (!end)
            break;
        snprintf(titles[k], 256, "%.*s", (int)(end - text), text);
        k++;
    }
    return k;
}

static bool is_svg(const char *path)
{
    char *s = slurp(path, NULL);
    bool ok = s && !strncmp(s, "<?xml", 5) && strstr(s, "<svg") && strstr(s, "</svg>");
    free(s);
    return ok;
}

static bool is_png(const char *path)
{
    size_t n = 0;
    char *s = slurp(path, &n);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    /* Signature, then the IHDR chunk: length 13, type, width and height > 0. */
    bool ok = s && n > 24 && !memcmp(s, sig, 8) && !memcmp(s + 12, "IHDR", 4) &&
              (s[16] | s[17] | s[18] | s[19]) && (s[20] | s[21] | s[22] | s[23]);
    free(s);
    return ok;
}

/* Distinct estimators of sweep.csv on one integrand with a variance above rounding. */
static size_t drawable_estimators(const mc_row *rows, size_t count, const char *integrand,
                                  const char **names)
{
    size_t k = 0;
    for (size_t i = 0; i < count; i++) {
        if (strcmp(rows[i].integrand, integrand) || !(rows[i].variance > 0.0) ||
            mc_row_zero_variance(&rows[i]))
            continue;
        size_t j = 0;
        while (j < k && strcmp(names[j], rows[i].estimator))
            j++;
        if (j == k)
            names[k++] = rows[i].estimator;
    }
    return k;
}

/* Whether a key title names one of the estimators (by the spec's name part;
 * keys round long reals, so the whole spec need not match). */
static bool names_one_of(const char *title, const char **names, size_t k)
{
    char a[64], b[64];
    mc_spec_name_of(title, a, sizeof a);
    for (size_t i = 0; i < k; i++) {
        mc_spec_name_of(names[i], b, sizeof b);
        if (!strcmp(a, b))
            return true;
    }
    return false;
}

static void check_chart_series(const char *dir, const char *stem, const mc_row *rows,
                               size_t count, const char *integrand)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/plots/%s.svg", dir, stem);
    char *svg = slurp(path, NULL);
    static char titles[64][256];
    size_t t = svg ? key_titles(svg, titles, 64) : 0;
    free(svg);
    const char **names = malloc((count + 1) * sizeof *names);
    size_t want = drawable_estimators(rows, count, integrand, names);
    size_t series = 0;
    bool named = true;
    for (size_t i = 0; i < t; i++) {
        if (strstr(titles[i], "guide"))
            continue;
        series++;
        named &= names_one_of(titles[i], names, want);
    }
    check(series == want && named, "%s.svg: %zu series in the key, %zu estimators on %s", stem,
          series, want, integrand);
    free(names);
}

/* Every `plots/...` file report.md names exists and parses. */
static void check_linked_files(const char *dir, const char *md)
{
    size_t svgs = 0, pngs = 0, bad = 0;
    for (const char *p = md; (p = strstr(p, "(plots/")); p++) {
        const char *name = p + 1, *end = strchr(name, ')');
        if (!end)
            break;
        char path[1024];
        int len_name = (int)(end - name) < 512 ? (int)(end - name) : 512;
        snprintf(path, sizeof path, "%.500s/%.*s", dir, len_name, name);
        size_t len = strlen(path);
        if (len > 4 && !strcmp(path + len - 4, ".svg")) {
            svgs++;
            if (!is_svg(path)) {
                bad++;
                printf("# not an SVG: %s\n", path);
            }
        } else if (len > 4 && !strcmp(path + len - 4, ".png")) {
            pngs++;
            if (!is_png(path)) {
                bad++;
                printf("# not a PNG: %s\n", path);
            }
        }
    }
    check(svgs > 0 && svgs == pngs && bad == 0,
          "report.md links %zu SVG and %zu PNG charts; all exist and parse (%zu bad)", svgs, pngs,
          bad);
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static void without_gnuplot(const char *mcvar, const char *tmp)
{
    char cmd[2048], dir[1024], path[1100];
    snprintf(dir, sizeof dir, "%s/nognuplot", tmp);
    snprintf(cmd, sizeof cmd,
             "env PATH=/nonexistent '%s' sweep -i poly:k=2 -n 16,64 -m 8 -o '%s' 2>'%s/err' "
             ">/dev/null",
             mcvar, dir, tmp);
    int rc = run(cmd);
    snprintf(path, sizeof path, "%s/err", tmp);
    char *err = slurp(path, NULL);
    snprintf(path, sizeof path, "%s/report.md", dir);
    char *md = slurp(path, NULL);
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    bool csv = access(path, R_OK) == 0;
    snprintf(path, sizeof path, "%s/plots/plots.gp", dir);
    bool script = access(path, R_OK) == 0;
    snprintf(path, sizeof path, "%s/plots/efficiency.svg", dir);
    bool image = access(path, F_OK) == 0;
    size_t warnings = 0;
    for (const char *p = err; p && (p = strstr(p, "gnuplot not found")); p++)
        warnings++;
    check(rc == 0 && warnings == 1 && csv && md && strstr(md, "No charts") && script && !image,
          "without gnuplot: exit %d, %zu warning, sweep.csv %s, report.md %s, plots.gp %s, "
          "no image %s",
          rc, warnings, csv ? "written" : "missing", md ? "written" : "missing",
          script ? "written" : "missing", image ? "NO" : "yes");
    free(err);
    free(md);
}

int main(void)
{
    const char *mcvar = getenv("MCVAR");
    if (!mcvar) {
        printf("MCVAR (the mcvar binary) is not set\n");
        return 1;
    }
    char tmp[] = "/tmp/mcvar-test-report-XXXXXX";
    if (!mkdtemp(tmp)) {
        perror("mkdtemp");
        return 1;
    }
    without_gnuplot(mcvar, tmp);
    if (!gnuplot_on_path()) {
        printf("gnuplot is not installed: the chart checks are skipped\n");
        check_summary();
        return check_failed ? 1 : 77;
    }

    char dir[1024], cmd[2048], path[1100];
    snprintf(dir, sizeof dir, "%s/default", tmp);
    snprintf(cmd, sizeof cmd,
             "'%s' sweep -n 16,128,1024 -m 16 -o '%s' >/dev/null 2>'%s/default.err'", mcvar, dir,
             tmp);
    int rc = run(cmd);
    check(rc == 0, "mcvar sweep -n 16,128,1024 -m 16 -o DIR (the default suite) exits %d", rc);
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    mc_row *rows = NULL;
    size_t count = 0;
    mc_error err = {{0}};
    mc_status s = mc_csv_read(path, &rows, &count, &err);
    check(s == MC_OK && count > 0, "sweep.csv: %zu rows%s%s", count, s ? ": " : "",
          s ? err.msg : "");
    snprintf(path, sizeof path, "%s/report.md", dir);
    char *md = slurp(path, NULL);
    if (!check(md != NULL, "report.md exists")) {
        free(rows);
        return check_summary();
    }
    char want[1200];
    snprintf(want, sizeof want, "mcvar sweep -n 16,128,1024 -m 16 -o %s", dir);
    check(strstr(md, want) && strstr(md, "Produced by mcvar " MC_VERSION),
          "report.md records the command line and version %s", MC_VERSION);

    mc_analysis a;
    s = mc_analysis_build(rows, count, &a, &err);
    size_t winner_lines = 0;
    for (size_t g = 0; s == MC_OK && g < a.group_count; g++) {
        char line[512];
        snprintf(line, sizeof line, "| %02zu | `%s` | `", g + 1, a.groups[g].integrand);
        winner_lines += strstr(md, line) != NULL;
    }
    check(s == MC_OK && winner_lines == a.group_count && strstr(md, "## Which estimator wins") &&
              strstr(md, "## Efficiency relative to uniform") && strstr(md, "time to 1%"),
          "report.md: the winners table has a line for each of %zu integrands (%zu found), the "
          "efficiency matrix and the time to 1%%",
          a.group_count, winner_lines);
    check_linked_files(dir, md);

    for (size_t g = 0; s == MC_OK && g < a.group_count; g++) {
        char stem[128];
        mc_plot_stem(stem, sizeof stem, "variance", &a, g);
        check_chart_series(dir, stem, rows, count, a.groups[g].integrand);
        mc_plot_stem(stem, sizeof stem, "rmse-time", &a, g);
        check_chart_series(dir, stem, rows, count, a.groups[g].integrand);
    }

    /* The suite chart: uniform's line and one bar series per other estimator
     * that beats or trails uniform somewhere by a finite factor. */
    size_t bars = 0;
    const char **seen = malloc((a.count + 1) * sizeof *seen);
    for (size_t i = 0; s == MC_OK && i < a.count; i++) {
        const mc_series *se = &a.series[i];
        if (mc_spec_named(se->estimator, "uniform") || !(se->rel_efficiency > 0.0) ||
            se->rel_efficiency > 1e300)
            continue;
        size_t j = 0;
        while (j < bars && strcmp(seen[j], se->estimator))
            j++;
        if (j == bars)
            seen[bars++] = se->estimator;
    }
    snprintf(path, sizeof path, "%s/plots/efficiency.svg", dir);
    char *svg = slurp(path, NULL);
    static char titles[64][256];
    size_t t = svg ? key_titles(svg, titles, 64) : 0;
    check(svg && t == bars + 1 && !strcmp(titles[0], "uniform"),
          "efficiency.svg: %zu series in the key (uniform and %zu estimators with a bar)", t,
          bars);
    free(svg);
    free(seen);
    mc_analysis_free(&a);
    free(md);
    for (size_t i = 0; i < count; i++)
        mc_row_free(&rows[i]);
    free(rows);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmp);
    if (run(cmd) != 0)
        printf("# could not remove %s\n", tmp);
    return check_summary();
}
