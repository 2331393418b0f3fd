/* report_md.h: DIR/report.md, the page a user opens after a sweep.
 *
 * It says which estimator wins on each integrand and what 1% and 0.1% relative
 * error cost in CPU time, with the tables of reports/analysis.h (efficiency
 * relative to uniform, fitted convergence slopes beside their theoretical
 * values, bias, nonfinite and variance-diagnostic flags), the charts of
 * reports/plots.h embedded, and the exact command line and mcvar version that
 * produced it. */
#ifndef MC_REPORT_MD_H
#define MC_REPORT_MD_H

#include <stddef.h>

#include "core/error.h"
#include "reports/row.h"

/* Draw the charts (mc_plots_write) and write DIR/report.md through a temporary
 * file and a rename. command_line is printed verbatim (the caller quotes it).
 * report.md is written even when the charts fail; the charts' error is then
 * returned. */
mc_status mc_report_write(const char *dir, const mc_row *rows, size_t count,
                          const char *command_line, mc_error *err);

#endif
