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
 *  - every table row names its integrand by its full canonical spec;
 *  - time to accuracy: a stratified series measured only at large n projects
 *    its time to 1% along its own slope, never (by its pessimistic bound)
 *    below what a direct sweep at small n needs (projected_time);
 *  - inverse-power:p=0.75 (infinite variance by declaration): summary.csv
 *    gives no theory slope and no rank, flags each series, and report.md
 *    crowns none;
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

/* Field `column` of the line of summary.csv text whose first two fields are
 * integrand and estimator, into buf ("" when absent). Fields may be quoted
 * (specs hold commas) but hold no quote themselves. */
static void summary_field(const char *text, const char *integrand, const char *estimator,
                          const char *column, char *buf, size_t size)
{
    buf[0] = 0;
    int want = -1, c = 0;
    for (const char *h = text; *h && *h != '\n'; c++) {
        size_t len = strcspn(h, ",\n");
        if (strlen(column) == len && !strncmp(h, column, len))
            want = c;
        h += len + (h[len] == ',');
    }
    for (const char *line = strchr(text, '\n'); want >= 0 && line && line[1]; line = strchr(line + 1, '\n')) {
        char fields[3][1024] = {{0}};
        const char *p = line + 1;
        for (int f = 0; f <= want && *p && *p != '\n'; f++) {
            bool quoted = *p == '"';
            p += quoted;
            size_t len = quoted ? strcspn(p, "\"") : strcspn(p, ",\n");
            char *dst = f < 2 ? fields[f] : fields[2];
            size_t cap = sizeof fields[0] - 1;
            snprintf(dst, cap, "%.*s", (int)(len < cap ? len : cap), p);
            p += len + quoted;
            p += *p == ',';
        }
        if (!strcmp(fields[0], integrand) && !strcmp(fields[1], estimator)) {
            size_t len = strlen(fields[2]);
            len = len < size - 1 ? len : size - 1;
            memcpy(buf, fields[2], len);
            buf[len] = 0;
            return;
        }
    }
}

/* Time to 1% of stratified sampling on genz-oscillatory:d=2 (variance
 * ~ n^-2), measured only at n = 2^16 to 2^19, where the RMSE is far below 1%:
 * the time is projected down along the fitted slope. A second sweep at small n
 * finds the n that reaches 1% directly (the first power of 2 whose relative
 * RMSE is at most 1%, so the crossing lies between n/2 and n). The pessimistic
 * bound of the projection, in samples (its seconds over the anchor cell's
 * cost of one sample, since timing is never compared across runs), must be
 * at least n/2 (the 1/n law from n = 2^16 gives one sample). No statistics:
 * the slope's interval carries the uncertainty. */
static void projected_time(const char *mcvar, const char *tmp)
{
    const char *ig = "genz-oscillatory:d=2,a=2,u=0.5", *est = "stratified:technique=uniform";
    char cmd[2048], path[1100];
    snprintf(cmd, sizeof cmd,
             "env PATH=/nonexistent '%s' sweep -i genz-oscillatory:d=2 -e stratified "
             "-n 65536,131072,262144,524288 -m 16 -o '%s/large' >/dev/null 2>&1 && "
             "env PATH=/nonexistent '%s' sweep -i genz-oscillatory:d=2 -e stratified "
             "-n 16,32,64,128,256,512,1024,2048,4096 -m 64 -o '%s/small' >/dev/null 2>&1",
             mcvar, tmp, mcvar, tmp);
    int rc = run(cmd);
    snprintf(path, sizeof path, "%s/large/summary.csv", tmp);
    char *summary = slurp(path, NULL);
    mc_row *large = NULL, *small = NULL;
    size_t nl = 0, ns = 0;
    mc_error err = {{0}};
    snprintf(path, sizeof path, "%s/large/sweep.csv", tmp);
    mc_status s = mc_csv_read(path, &large, &nl, &err);
    snprintf(path, sizeof path, "%s/small/sweep.csv", tmp);
    if (!s)
        s = mc_csv_read(path, &small, &ns, &err);
    if (!check(rc == 0 && summary && !s && nl == 4 && ns == 9,
               "two stratified sweeps (large n, small n) run: exit %d, %zu and %zu rows", rc, nl,
               ns))
        goto done;
    char kind[64], hi[64], point[64];
    summary_field(summary, ig, est, "time_to_1pct_kind", kind, sizeof kind);
    summary_field(summary, ig, est, "time_to_1pct_hi_s", hi, sizeof hi);
    summary_field(summary, ig, est, "time_to_1pct_s", point, sizeof point);
    double one_sample = large[0].ns_per_sample * 1e-9;
    for (size_t i = 0; i < nl; i++)
        if (large[i].n == 65536)
            one_sample = large[i].ns_per_sample * 1e-9;
    double n_hi = atof(hi) / one_sample, n_point = atof(point) / one_sample;
    uint64_t n_direct = 0;
    for (size_t i = 0; i < ns && !n_direct; i++)
        if (small[i].rel_rmse <= 0.01)
            n_direct = small[i].n;
    check(!strcmp(kind, "projected") && n_direct > 0 && n_hi >= 0.5 * (double)n_direct &&
              n_point >= 1.0,
          "stratified measured at n >= 2^16 only: time to 1%% %s, %.0f samples (pessimistic "
          "%.0f) against %llu measured directly (the crossing above %llu)",
          kind, n_point, n_hi, (unsigned long long)n_direct, (unsigned long long)n_direct / 2);
done:
    free(summary);
    for (size_t i = 0; i < nl; i++)
        mc_row_free(&large[i]);
    for (size_t i = 0; i < ns; i++)
        mc_row_free(&small[i]);
    free(large);
    free(small);
}

/* inverse-power:p=0.75: every technique's second moment is infinite
 * (uniform for p >= 1/2, power for 2p - s >= 1, s = 0.3), so summary.csv has
 * no theory slope and no rank for any series, each flagged, and report.md
 * crowns none. */
static void infinite_series(const char *mcvar, const char *tmp)
{
    char cmd[2048], path[1100];
    snprintf(cmd, sizeof cmd,
             "env PATH=/nonexistent '%s' sweep -i inverse-power:p=0.75 -n 64,256,1024 -m 16 "
             "-o '%s/inf' >/dev/null 2>&1",
             mcvar, tmp);
    int rc = run(cmd);
    snprintf(path, sizeof path, "%s/inf/summary.csv", tmp);
    char *summary = slurp(path, NULL);
    snprintf(path, sizeof path, "%s/inf/report.md", tmp);
    char *md = slurp(path, NULL);
    const char *ig = "inverse-power:p=0.75,s=0.3";
    const char *ests[] = {"uniform", "importance:technique=power", "stratified:technique=uniform",
                          "mis:heuristic=balance,techniques=[uniform,power],fractions=[0.5,0.5]"};
    size_t good = 0;
    for (size_t i = 0; summary && i < 4; i++) {
        char theory[64], rank[64], flag[64];
        summary_field(summary, ig, ests[i], "theory_slope", theory, sizeof theory);
        summary_field(summary, ig, ests[i], "rank", rank, sizeof rank);
        summary_field(summary, ig, ests[i], "infinite_variance", flag, sizeof flag);
        good += !theory[0] && !rank[0] && !strcmp(flag, "1");
        if (theory[0] || rank[0] || strcmp(flag, "1"))
            printf("# %s: theory '%s', rank '%s', infinite_variance '%s'\n", ests[i], theory,
                   rank, flag);
    }
    check(rc == 0 && good == 4 && md && strstr(md, "| `inverse-power:p=0.75,s=0.3` | none ranked") &&
              strstr(md, "**infinite variance**"),
          "inverse-power:p=0.75: %zu of 4 series with an empty theory slope, no rank and the "
          "infinite_variance flag; report.md crowns none",
          good);
    free(summary);
    free(md);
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
    projected_time(mcvar, tmp);
    infinite_series(mcvar, tmp);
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
        snprintf(line, sizeof line, "| `%s` | ", a.groups[g].integrand);
        winner_lines += strstr(md, line) != NULL;
    }
    check(s == MC_OK && winner_lines == a.group_count && strstr(md, "## Which estimator wins") &&
              strstr(md, "## Efficiency relative to uniform") && strstr(md, "time to 1%"),
          "report.md: the winners table has a line for each of %zu integrands (%zu found), the "
          "efficiency matrix and the time to 1%%",
          a.group_count, winner_lines);
    size_t labelled = 0;
    for (size_t g = 0; s == MC_OK && g < a.group_count; g++) {
        char line[512];
        snprintf(line, sizeof line, "\n| `%s` |", a.groups[g].integrand);
        labelled += strstr(md, line) != NULL;
    }
    check(s == MC_OK && labelled == a.group_count && !strstr(md, "\n| 01 "),
          "report.md: the efficiency matrix labels each of %zu integrands by its full canonical "
          "spec (%zu found), never by a number",
          a.group_count, labelled);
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
