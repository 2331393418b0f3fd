/* plots.c: gnuplot charts of a sweep (plots.h names them).
 *
 * The figures come from reports/analysis.c; this file only lays them out. Each
 * estimator keeps one colour and point type across every chart (its position
 * among the sweep's estimators), so a reader can follow it from chart to chart.
 * Values a log axis cannot show (zero or negative variance, no timing) are
 * written as NaN, which gnuplot skips; a series with no drawable point is left
 * out of the plot command, because gnuplot stops a whole script on a plot with
 * no valid point, and report.md says which were left out.
 *
 * gnuplot runs once, as a child process in DIR/plots with the script plots.gp
 * and suffix='.tmp-PID', so it writes every image to NAME.EXT.tmp-PID; the
 * images are renamed only when it exits 0, so a failed run leaves no half-drawn
 * chart behind. Run by hand, the script writes the final names. */
#include "reports/plots.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/file.h"
#include "core/spec.h"

enum { PALETTE = 16 };

/* Okabe-Ito's colour-blind-safe eight, then Tol's muted set: distinct in print. */
static const char *const palette[PALETTE] = {
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442",
    "#332288", "#882255", "#44AA99", "#999933", "#AA4499", "#117733", "#88CCEE", "#661100",
};

static void sanitize(char *out, size_t size, const char *in)
{
    size_t j = 0;
    for (size_t i = 0; in[i] && j + 1 < size; i++) {
        char c = in[i];
        bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
        out[j++] = keep ? c : '-';
    }
    out[j] = '\0';
}

void mc_plot_stem(char *buf, size_t size, const char *kind, const mc_analysis *a, size_t group)
{
    if (!strcmp(kind, "efficiency")) {
        snprintf(buf, size, "efficiency");
        return;
    }
    char name[64], clean[64];
    mc_spec_name_of(a->groups[group].integrand, name, sizeof name);
    sanitize(clean, sizeof clean, name);
    snprintf(buf, size, "%s-%02zu-%s", kind, group + 1, clean);
}

/* Seconds one estimate costs. */
static double seconds_per_estimate(const mc_row *row)
{
    return (double)row->n * row->ns_per_sample * 1e-9;
}

/* Relative RMSE, against the mean when there is no reference. */
static double relative_rmse(const mc_row *row)
{
    if (isfinite(row->rel_rmse))
        return row->rel_rmse;
    return row->rmse / fabs(row->mean);
}

static bool positive(double x) { return isfinite(x) && x > 0.0; }

static bool variance_point(const mc_row *row)
{
    return positive(row->variance) && !mc_row_zero_variance(row);
}

static bool rmse_point(const mc_row *row)
{
    return positive(seconds_per_estimate(row)) && positive(relative_rmse(row)) &&
           !mc_row_zero_variance(row);
}

bool mc_plot_series_drawn(const mc_analysis *a, size_t series, const char *kind)
{
    const mc_series *se = &a->series[series];
    bool variance = !strcmp(kind, "variance");
    for (size_t i = 0; i < se->count; i++) {
        const mc_row *row = &a->rows[se->rows[i]];
        if (variance ? variance_point(row) : rmse_point(row))
            return true;
    }
    return false;
}


/* Append s as a gnuplot single-quoted string ('' stands for '). */
static void gp_quote(mc_strbuf *sb, const char *s)
{
    mc_strbuf_printf(sb, "'");
    for (; *s; s++)
        mc_strbuf_printf(sb, *s == '\'' ? "''" : "%c", *s);
    mc_strbuf_printf(sb, "'");
}

/* A spec as a chart's key shows it: reals longer than 7 characters rounded to
 * 4 significant digits (fractions=[0.3333333333333333,...] would not fit). The
 * full spec is in report.md and the data files. */
static void gp_quote_spec(mc_strbuf *sb, const char *spec)
{
    mc_strbuf out = {0};
    mc_strbuf_printf(&out, "%s", "");
    for (const char *p = spec; *p;) {
        bool value_start = p > spec && strchr("=,[", p[-1]);
        size_t len = strcspn(p, ",[]");
        double x;
        char item[64];
        if (value_start && len > 7 && len < sizeof item) {
            memcpy(item, p, len);
            item[len] = '\0';
            if (mc_parse_real(item, &x)) {
                mc_strbuf_printf(&out, "%.4g", x);
                p += len;
                continue;
            }
        }
        mc_strbuf_printf(&out, "%c", *p);
        p++;
    }
    gp_quote(sb, out.data);
    mc_strbuf_free(&out);
}

static void put_value(FILE *f, double x) { fprintf(f, isfinite(x) ? " %.17g" : " NaN", x); }

static char *join(const char *dir, const char *name)
{
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "%s/%s", dir, name);
    return mc_strbuf_take(&sb);
}

/* The estimators of the sweep, in order of first appearance: colour indices. */
typedef struct estimator_list {
    const char **names;
    size_t count;
} estimator_list;

static size_t estimator_index(const estimator_list *list, const char *name)
{
    for (size_t i = 0; i < list->count; i++)
        if (!strcmp(list->names[i], name))
            return i;
    return SIZE_MAX;
}

static bool list_estimators(const mc_analysis *a, estimator_list *list)
{
    list->names = malloc((a->count ? a->count : 1) * sizeof *list->names);
    list->count = 0;
    if (!list->names)
        return false;
    for (size_t s = 0; s < a->count; s++)
        if (estimator_index(list, a->series[s].estimator) == SIZE_MAX)
            list->names[list->count++] = a->series[s].estimator;
    return true;
}

/* The series of group g in estimator order (so blocks and colours line up). */
static size_t group_series_in_order(const mc_analysis *a, const estimator_list *list, size_t g,
                                    size_t *out)
{
    size_t k = 0;
    for (size_t e = 0; e < list->count; e++)
        for (size_t i = 0; i < a->groups[g].count; i++) {
            size_t s = a->groups[g].series[i];
            if (!strcmp(a->series[s].estimator, list->names[e]))
                out[k++] = s;
        }
    return k;
}

/* Where each series' blocks sit in data-GG.dat. */
typedef struct block_index {
    int rows;       /* index of the measured rows */
    int projection; /* index of the projection, -1 when none */
} block_index;

/* The projection of a series: from its largest-n point to the analysis'
 * times for 1% and 0.1% (along its fitted slope), the targets not yet reached. */
static size_t projection_points(const mc_analysis *a, const mc_series *se, double *t, double *e)
{
    const mc_row *at = &a->rows[se->at];
    if (!rmse_point(at))
        return 0;
    size_t k = 0;
    t[k] = seconds_per_estimate(at);
    e[k] = relative_rmse(at);
    k++;
    const double targets[2] = {0.01, 0.001};
    const double times[2] = {se->time[0].seconds, se->time[1].seconds};
    for (int i = 0; i < 2; i++)
        if (targets[i] < e[0] && positive(times[i]) && times[i] > t[0]) {
            t[k] = times[i];
            e[k] = targets[i];
            k++;
        }
    return k > 1 ? k : 0;
}

static mc_status write_group_data(const char *path, const mc_analysis *a, const size_t *order,
                                  size_t count, block_index *blocks, mc_error *err)
{
    char *tmp = NULL;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    fprintf(f, "# mcvar plot data (reports/plots.c): one block (gnuplot index) per estimator\n");
    int index = 0;
    for (size_t j = 0; j < count; j++) {
        const mc_series *se = &a->series[order[j]];
        if (index > 0)
            fprintf(f, "\n\n");
        fprintf(f, "# %s\n# n variance variance_lo variance_hi seconds_per_estimate rel_rmse\n",
                se->estimator);
        for (size_t i = 0; i < se->count; i++) {
            const mc_row *row = &a->rows[se->rows[i]];
            double var = NAN, lo = NAN, hi = NAN, t = NAN, e = NAN;
            if (variance_point(row)) {
                var = row->variance;
                lo = positive(row->variance_lo) ? row->variance_lo : var;
                hi = positive(row->variance_hi) ? row->variance_hi : var;
            }
            if (rmse_point(row)) {
                t = seconds_per_estimate(row);
                e = relative_rmse(row);
            }
            fprintf(f, "%llu", (unsigned long long)row->n);
            put_value(f, var);
            put_value(f, lo);
            put_value(f, hi);
            put_value(f, t);
            put_value(f, e);
            fprintf(f, "\n");
        }
        blocks[j].rows = index++;
        double t[3], e[3];
        size_t k = projection_points(a, se, t, e);
        blocks[j].projection = -1;
        if (k) {
            fprintf(f, "\n\n# %s: projection along the fitted slope\n# seconds_per_estimate rel_rmse\n",
                    se->estimator);
            for (size_t i = 0; i < k; i++)
                fprintf(f, "%.17g %.17g\n", t[i], e[i]);
            blocks[j].projection = index++;
        }
    }
    return mc_atomic_commit(f, tmp, path, err);
}

/* The outputs gnuplot writes, renamed when it succeeds. */
typedef struct outputs {
    char **names; /* final file names, in DIR/plots */
    size_t count;
    long pid;
} outputs;

static bool add_output(outputs *o, const char *stem, const char *ext)
{
    char **grown = realloc(o->names, (o->count + 1) * sizeof *grown);
    if (!grown)
        return false;
    o->names = grown;
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "%s.%s", stem, ext);
    o->names[o->count++] = mc_strbuf_take(&sb);
    return true;
}

/* The image goes to NAME.EXT plus the script's `suffix` (mcvar passes
 * .tmp-PID; run by hand, the script writes the final names). */
static void set_output(mc_strbuf *gp, const char *stem, const char *ext)
{
    char name[256];
    snprintf(name, sizeof name, "%s.%s", stem, ext);
    mc_strbuf_printf(gp, "set output ");
    gp_quote(gp, name);
    mc_strbuf_printf(gp, ".suffix\n");
}

/* Every chart starts from gnuplot's defaults (reset keeps the terminal, the
 * output and the linetypes), so no setting leaks from one chart to the next. */
static void chart_start(mc_strbuf *gp)
{
    mc_strbuf_printf(gp, "reset\nset datafile missing 'NaN'\nset grid\n"
                         "set key below left Left reverse\n");
}

static void variance_chart(mc_strbuf *gp, const mc_analysis *a, size_t g, const size_t *order,
                           size_t count, const block_index *blocks, const estimator_list *list,
                           const char *data)
{
    chart_start(gp);
    mc_strbuf_printf(gp, "set title ");
    gp_quote_spec(gp, a->groups[g].integrand);
    mc_strbuf_printf(gp, "\nset xlabel 'n (inner evaluations per estimate)'\n"
                         "set ylabel 'variance of one estimate'\nset logscale xy\n"
                         "set format y '%%.0e'\nplot");
    /* The guide passes through the uniform series' largest-n point, or the first one drawn. */
    double anchor = NAN;
    bool first = true;
    for (size_t j = 0; j < count; j++) {
        const mc_series *se = &a->series[order[j]];
        if (!mc_plot_series_drawn(a, order[j], "variance"))
            continue;
        for (size_t i = se->count; i-- > 0;) {
            const mc_row *row = &a->rows[se->rows[i]];
            if (variance_point(row) && (isnan(anchor) || order[j] == a->groups[g].uniform)) {
                anchor = row->variance * (double)row->n;
                break;
            }
        }
        size_t lt = estimator_index(list, se->estimator) % PALETTE + 1;
        mc_strbuf_printf(gp, "%s \\\n  ", first ? "" : ",");
        gp_quote(gp, data);
        mc_strbuf_printf(gp, " index %d using 1:2:3:4 with yerrorlines lt %zu title ",
                         blocks[j].rows, lt);
        gp_quote_spec(gp, se->estimator);
        first = false;
    }
    mc_strbuf_printf(gp, ", \\\n  %.17g / x with lines dashtype 2 lc rgb '#808080' title "
                         "'slope -1 guide (variance ~ 1/n)'\n",
                     anchor);
}

static void rmse_chart(mc_strbuf *gp, const mc_analysis *a, size_t g, const size_t *order,
                       size_t count, const block_index *blocks, const estimator_list *list,
                       const char *data)
{
    double lo = 0.001, hi = 0.01;
    for (size_t j = 0; j < count; j++) {
        const mc_series *se = &a->series[order[j]];
        for (size_t i = 0; i < se->count; i++) {
            const mc_row *row = &a->rows[se->rows[i]];
            if (rmse_point(row)) {
                lo = fmin(lo, relative_rmse(row));
                hi = fmax(hi, relative_rmse(row));
            }
        }
    }
    chart_start(gp);
    mc_strbuf_printf(gp, "set title ");
    mc_strbuf sb = {0};
    mc_strbuf_printf(&sb, "%s: what accuracy costs in time", a->groups[g].integrand);
    gp_quote(gp, sb.data);
    mc_strbuf_free(&sb);
    mc_strbuf_printf(gp,
                     "\nset xlabel 'CPU seconds per estimate "
                     "(dashed: projection along the fitted slope)'\n"
                     "set ylabel 'relative RMSE'\nset logscale xy\nset yrange [%.17g:%.17g]\n"
                     "set format x '%%.0e'\n"
                     "set arrow 1 from graph 0, first 0.01 to graph 1, first 0.01 nohead "
                     "dashtype 3 lc rgb '#808080'\n"
                     "set arrow 2 from graph 0, first 0.001 to graph 1, first 0.001 nohead "
                     "dashtype 3 lc rgb '#808080'\n"
                     "set label 1 '1%%' at graph 0.01, first 0.01 offset 0, 0.6\n"
                     "set label 2 '0.1%%' at graph 0.01, first 0.001 offset 0, 0.6\nplot",
                     lo / 2.0, hi * 2.0);
    bool first = true;
    for (size_t j = 0; j < count; j++) {
        const mc_series *se = &a->series[order[j]];
        if (!mc_plot_series_drawn(a, order[j], "rmse-time"))
            continue;
        size_t lt = estimator_index(list, se->estimator) % PALETTE + 1;
        mc_strbuf_printf(gp, "%s \\\n  ", first ? "" : ",");
        gp_quote(gp, data);
        mc_strbuf_printf(gp, " index %d using 5:6 with linespoints lt %zu title ", blocks[j].rows,
                         lt);
        gp_quote_spec(gp, se->estimator);
        if (blocks[j].projection >= 0) {
            mc_strbuf_printf(gp, ", \\\n  ");
            gp_quote(gp, data);
            mc_strbuf_printf(gp, " index %d using 1:2 with lines lt %zu dashtype 2 notitle",
                             blocks[j].projection, lt);
        }
        first = false;
    }
    mc_strbuf_printf(gp, "\n");
}

/* Bars of efficiency relative to uniform, from 1, one cluster per integrand. */
/* Whether a series has a bar on the suite chart. */
static bool has_bar(const mc_series *se)
{
    return !mc_spec_named(se->estimator, "uniform") && positive(se->rel_efficiency) &&
           isfinite(se->rel_efficiency);
}

/* The bar of series se in group g: its slot among the group's bars, in
 * estimator order, so that each cluster fills its own width. */
static void bar_position(const mc_analysis *a, const estimator_list *list, size_t g,
                         const mc_series *se, double *x, double *half)
{
    size_t bars = 0, slot = 0;
    for (size_t e = 0; e < list->count; e++)
        for (size_t i = 0; i < a->groups[g].count; i++) {
            const mc_series *other = &a->series[a->groups[g].series[i]];
            if (strcmp(other->estimator, list->names[e]) || !has_bar(other))
                continue;
            if (other == se)
                slot = bars;
            bars++;
        }
    double width = 0.8 / (double)(bars ? bars : 1);
    *x = (double)g + ((double)slot - ((double)bars - 1.0) / 2.0) * width;
    *half = 0.45 * width;
}

/* Bars of efficiency relative to uniform, from 1, one cluster per integrand. */
bool mc_plot_efficiency_drawn(const mc_analysis *a)
{
    for (size_t s = 0; s < a->count; s++)
        if (has_bar(&a->series[s]))
            return true;
    return false;
}

static mc_status efficiency_data(const char *path, const mc_analysis *a,
                                 const estimator_list *list, int *block_of, double *ylo,
                                 double *yhi, mc_error *err)
{
    char *tmp = NULL;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    fprintf(f, "# mcvar efficiency relative to uniform (reports/plots.c): one block per "
               "estimator\n# x y xlo xhi ylo yhi group\n");
    int index = 0;
    *ylo = 1.0;
    *yhi = 1.0;
    for (size_t e = 0; e < list->count; e++) {
        block_of[e] = -1;
        bool any = false;
        for (size_t g = 0; g < a->group_count; g++)
            for (size_t i = 0; i < a->groups[g].count; i++) {
                const mc_series *se = &a->series[a->groups[g].series[i]];
                if (strcmp(se->estimator, list->names[e]) || !has_bar(se))
                    continue;
                if (!any) {
                    if (index > 0)
                        fprintf(f, "\n\n");
                    fprintf(f, "# %s\n", list->names[e]);
                }
                any = true;
                double x, half, y = se->rel_efficiency;
                bar_position(a, list, g, se, &x, &half);
                fprintf(f, "%.17g %.17g %.17g %.17g %.17g %.17g %zu\n", x, y, x - half, x + half,
                        fmin(1.0, y), fmax(1.0, y), g + 1);
                *ylo = fmin(*ylo, y);
                *yhi = fmax(*yhi, y);
            }
        if (any)
            block_of[e] = index++;
    }
    return mc_atomic_commit(f, tmp, path, err);
}

static void efficiency_chart(mc_strbuf *gp, const mc_analysis *a, const estimator_list *list,
                             const int *block_of, double ylo, double yhi)
{
    chart_start(gp);
    mc_strbuf_printf(gp, "set title 'efficiency relative to uniform (above 1: better than "
                         "uniform; 1 / (variance x seconds per estimate), largest n)'\n"
                         "set xlabel ''\nset ylabel 'efficiency / uniform''s'\n"
                         "set logscale y\nset yrange [%.17g:%.17g]\n"
                         "set xrange [-0.6:%.17g]\nset xtics (",
                     ylo / 2.0, yhi * 2.0, (double)a->group_count - 0.4);
    for (size_t g = 0; g < a->group_count; g++) {
        char name[64], label[96];
        mc_spec_name_of(a->groups[g].integrand, name, sizeof name);
        snprintf(label, sizeof label, "%02zu %s", g + 1, name);
        mc_strbuf_printf(gp, "%s", g ? ", " : "");
        gp_quote(gp, label);
        mc_strbuf_printf(gp, " %zu", g);
    }
    mc_strbuf_printf(gp, ") rotate by -30 left\nplot 1 with lines lc rgb '#000000' title "
                         "'uniform'");
    for (size_t e = 0; e < list->count; e++) {
        if (block_of[e] < 0)
            continue;
        mc_strbuf_printf(gp, ", \\\n  'efficiency.dat' index %d using 1:2:3:4:5:6 with boxxyerror "
                             "fill solid 0.7 lt %zu title ",
                         block_of[e], e % PALETTE + 1);
        gp_quote_spec(gp, list->names[e]);
    }
    mc_strbuf_printf(gp, "\n");
}

static const char *find_gnuplot(void)
{
    static char found[4096];
    const char *path = getenv("PATH");
    if (!path)
        return NULL;
    while (*path) {
        size_t len = strcspn(path, ":");
        if (len > 0 && len + sizeof "/gnuplot" < sizeof found) {
            memcpy(found, path, len);
            memcpy(found + len, "/gnuplot", sizeof "/gnuplot");
            if (access(found, X_OK) == 0)
                return found;
        }
        path += len;
        if (*path == ':')
            path++;
    }
    return NULL;
}

/* Run gnuplot SCRIPT in folder with `suffix` set and stdout and stderr into
 * log; its exit status, or -1 when it could not be started. */
static int run_gnuplot(const char *gnuplot, const char *folder, const char *script, long pid_tag,
                       const char *log)
{
    char suffix[64];
    snprintf(suffix, sizeof suffix, "suffix='.tmp-%ld'", pid_tag);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        /* Only async-signal-safe calls between fork and exec. */
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int null = open("/dev/null", O_RDONLY);
        if (fd < 0 || null < 0 || chdir(folder) != 0)
            _exit(126);
        dup2(null, 0);
        dup2(fd, 1);
        dup2(fd, 2);
        char *const argv[] = {(char *)"gnuplot", (char *)"-e", suffix, (char *)script, NULL};
        execv(gnuplot, argv);
        _exit(127);
    }
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void terminal(mc_strbuf *gp, const char *ext, bool wide)
{
    int w = wide ? 1200 : 800, h = wide ? 820 : 620;
    if (!strcmp(ext, "svg"))
        mc_strbuf_printf(gp, "set terminal svg size %d,%d noenhanced font 'sans,11' "
                             "background rgb 'white'\n", w, h);
    else
        mc_strbuf_printf(gp,
                         "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
                         "  set terminal pngcairo size %d,%d noenhanced font 'sans,10'\n"
                         "} else {\n  set terminal png size %d,%d noenhanced\n}\n",
                         w, h, w, h);
}

typedef struct chart_plan {
    const mc_analysis *a;
    estimator_list list;
    size_t *order;        /* per group: series in estimator order, concatenated */
    size_t *order_start;  /* group g's slice: order + order_start[g], order_count[g] */
    size_t *order_count;
    block_index *blocks;  /* parallel to order */
    int *eff_block;       /* per estimator */
    double eff_lo, eff_hi;
    bool eff_drawn;
} chart_plan;

static void plan_free(chart_plan *p)
{
    free(p->list.names);
    free(p->order);
    free(p->order_start);
    free(p->order_count);
    free(p->blocks);
    free(p->eff_block);
}

static mc_status write_script(const char *folder, chart_plan *p, outputs *o, mc_error *err)
{
    const mc_analysis *a = p->a;
    mc_strbuf gp = {0};
    mc_strbuf_printf(&gp, "# plots.gp: written by mcvar (reports/plots.c). Run `gnuplot plots.gp` "
                          "in this folder to redraw.\n# mcvar runs it with suffix='.tmp-PID' "
                          "and renames the images when gnuplot succeeds.\n"
                          "if (!exists(\"suffix\")) suffix = ''\n");
    for (size_t i = 0; i < PALETTE; i++)
        mc_strbuf_printf(&gp, "set linetype %zu lc rgb '%s' lw 1.5 pt %zu ps 0.8\n", i + 1,
                         palette[i], i % 13 + 1);
    const char *const exts[2] = {"svg", "png"};
    for (int x = 0; x < 2; x++) {
        terminal(&gp, exts[x], false);
        for (size_t g = 0; g < a->group_count; g++) {
            char stem[128], data[32];
            snprintf(data, sizeof data, "data-%02zu.dat", g + 1);
            const size_t *order = p->order + p->order_start[g];
            const block_index *blocks = p->blocks + p->order_start[g];
            size_t count = p->order_count[g];
            const char *kinds[2] = {"variance", "rmse-time"};
            for (int k = 0; k < 2; k++) {
                bool any = false;
                for (size_t j = 0; j < count; j++)
                    any |= mc_plot_series_drawn(a, order[j], kinds[k]);
                if (!any)
                    continue;
                mc_plot_stem(stem, sizeof stem, kinds[k], a, g);
                set_output(&gp, stem, exts[x]);
                if (!add_output(o, stem, exts[x])) {
                    mc_strbuf_free(&gp);
                    return mc_error_set(err, MC_EIO, "out of memory");
                }
                if (k == 0)
                    variance_chart(&gp, a, g, order, count, blocks, &p->list, data);
                else
                    rmse_chart(&gp, a, g, order, count, blocks, &p->list, data);
            }
        }
        if (p->eff_drawn) {
            terminal(&gp, exts[x], true);
            set_output(&gp, "efficiency", exts[x]);
            if (!add_output(o, "efficiency", exts[x])) {
                mc_strbuf_free(&gp);
                return mc_error_set(err, MC_EIO, "out of memory");
            }
            efficiency_chart(&gp, a, &p->list, p->eff_block, p->eff_lo, p->eff_hi);
        }
        mc_strbuf_printf(&gp, "unset output\n");
    }
    char *path = join(folder, "plots.gp");
    mc_status status = mc_write_file_atomic(path, gp.data, gp.len, err);
    free(path);
    mc_strbuf_free(&gp);
    return status;
}

static mc_status plan_charts(const char *folder, chart_plan *p, mc_error *err)
{
    const mc_analysis *a = p->a;
    size_t total = a->count ? a->count : 1;
    p->order = malloc(total * sizeof *p->order);
    p->blocks = malloc(total * sizeof *p->blocks);
    p->order_start = malloc((a->group_count + 1) * sizeof *p->order_start);
    p->order_count = malloc((a->group_count + 1) * sizeof *p->order_count);
    p->eff_block = malloc(total * sizeof *p->eff_block);
    if (!p->order || !p->blocks || !p->order_start || !p->order_count || !p->eff_block ||
        !list_estimators(a, &p->list))
        return mc_error_set(err, MC_EIO, "out of memory");
    size_t at = 0;
    for (size_t g = 0; g < a->group_count; g++) {
        p->order_start[g] = at;
        p->order_count[g] = group_series_in_order(a, &p->list, g, p->order + at);
        char name[32];
        snprintf(name, sizeof name, "data-%02zu.dat", g + 1);
        char *path = join(folder, name);
        mc_status status = write_group_data(path, a, p->order + at, p->order_count[g],
                                            p->blocks + at, err);
        free(path);
        if (status)
            return status;
        at += p->order_count[g];
    }
    char *path = join(folder, "efficiency.dat");
    mc_status status =
        efficiency_data(path, a, &p->list, p->eff_block, &p->eff_lo, &p->eff_hi, err);
    free(path);
    p->eff_drawn = mc_plot_efficiency_drawn(a);
    return status;
}

static void remove_outputs(const char *folder, const outputs *o)
{
    for (size_t i = 0; i < o->count; i++) {
        mc_strbuf sb = {0};
        mc_strbuf_printf(&sb, "%s/%s.tmp-%ld", folder, o->names[i], o->pid);
        remove(sb.data);
        mc_strbuf_free(&sb);
    }
}

mc_status mc_plots_write_analysis(const char *dir, const mc_analysis *a, bool *drawn,
                                  mc_error *err)
{
    if (drawn)
        *drawn = false;
    char *folder = join(dir, "plots");
    mc_status status = mc_mkdir_p(dir, err);
    if (!status)
        status = mc_mkdir_p(folder, err);
    chart_plan plan = {.a = a};
    outputs out = {.pid = (long)getpid()};
    if (!status)
        status = plan_charts(folder, &plan, err);
    if (!status)
        status = write_script(folder, &plan, &out, err);
    const char *gnuplot = status ? NULL : find_gnuplot();
    if (!status && !gnuplot)
        fprintf(stderr, "mcvar: warning: gnuplot not found on PATH, so no charts were drawn; "
                        "the data and script are in %s (install gnuplot, then run "
                        "`gnuplot plots.gp` there)\n",
                folder);
    if (!status && gnuplot) {
        mc_strbuf log = {0}, final_log = {0};
        mc_strbuf_printf(&log, "%s/gnuplot.log.tmp-%ld", folder, out.pid);
        mc_strbuf_printf(&final_log, "%s/gnuplot.log", folder);
        int code = run_gnuplot(gnuplot, folder, "plots.gp", out.pid, log.data);
        if (code != 0) {
            remove_outputs(folder, &out);
            rename(log.data, final_log.data);
            status = mc_error_set(err, MC_EIO, "gnuplot failed (exit %d); its messages are in %s",
                                  code, final_log.data);
        } else {
            remove(log.data);
            for (size_t i = 0; i < out.count && !status; i++) {
                mc_strbuf from = {0}, to = {0};
                mc_strbuf_printf(&from, "%s/%s.tmp-%ld", folder, out.names[i], out.pid);
                mc_strbuf_printf(&to, "%s/%s", folder, out.names[i]);
                if (rename(from.data, to.data) != 0)
                    status = mc_error_set(err, MC_EIO, "%s: cannot rename: %s", from.data,
                                          strerror(errno));
                mc_strbuf_free(&from);
                mc_strbuf_free(&to);
            }
            if (status)
                remove_outputs(folder, &out);
            else if (drawn)
                *drawn = true;
        }
        mc_strbuf_free(&log);
        mc_strbuf_free(&final_log);
    }
    for (size_t i = 0; i < out.count; i++)
        free(out.names[i]);
    free(out.names);
    plan_free(&plan);
    free(folder);
    return status;
}

mc_status mc_plots_write(const char *dir, const mc_row *rows, size_t count, mc_error *err)
{
    mc_analysis a;
    mc_status status = mc_analysis_build(rows, count, &a, err);
    if (!status)
        status = mc_plots_write_analysis(dir, &a, NULL, err);
    mc_analysis_free(&a);
    return status;
}
