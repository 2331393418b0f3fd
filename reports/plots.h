/* plots.h: the sweep's charts, drawn by gnuplot into DIR/plots/.
 *
 *   variance-GG-NAME.{svg,png}   per integrand: variance against n, log-log, one
 *                                series per estimator with its 95% chi-square
 *                                interval, and a slope -1 guide line;
 *   rmse-time-GG-NAME.{svg,png}  per integrand: relative RMSE against the seconds
 *                                one estimate costs ("what accuracy costs in
 *                                time"), with each estimator's 1/sqrt(t)
 *                                projection to 1% and 0.1%;
 *   efficiency.{svg,png}         the suite: each estimator's efficiency relative
 *                                to uniform on every integrand (bars from 1).
 *
 * GG is the integrand's position in the sweep (01, 02, ...) and NAME its spec's
 * name. The data (data-GG.dat, efficiency.dat) and the script (plots.gp) stay in
 * DIR/plots, so `gnuplot plots.gp` there redraws the charts. Every file is written
 * to a temporary name and renamed. gnuplot is an optional dependency: without it
 * on PATH, mc_plots_write writes the data and the script, prints one warning on
 * stderr and returns MC_OK. */
#ifndef MC_PLOTS_H
#define MC_PLOTS_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"
#include "reports/analysis.h"
#include "reports/row.h"

/* The file stem (no folder, no extension) of a chart: kind is "variance" or
 * "rmse-time" with the group's index, or "efficiency" (group ignored). */
void mc_plot_stem(char *buf, size_t size, const char *kind, const mc_analysis *a, size_t group);

/* Whether a series is drawn on the per-integrand charts: kind as above. */
bool mc_plot_series_drawn(const mc_analysis *a, size_t series, const char *kind);

/* Whether the suite chart has anything to show (an estimator beside uniform). */
bool mc_plot_efficiency_drawn(const mc_analysis *a);

/* Draw the charts of an analysis; *drawn (may be NULL) says whether gnuplot ran. */
mc_status mc_plots_write_analysis(const char *dir, const mc_analysis *a, bool *drawn,
                                  mc_error *err);
/* The same from rows (analysed here). */
mc_status mc_plots_write(const char *dir, const mc_row *rows, size_t count, mc_error *err);

#endif
