/* summary.h: DIR/summary.csv, one row per (integrand, estimator) series of a
 * sweep, beside report.md and from the same figures (reports/analysis.h): the
 * fitted slope and its interval, the theory, the variance at the largest n,
 * efficiency, the times to 1% and 0.1% with how each was found, the rank and
 * tie group of the variance ranking, and the flags. README ("summary.csv")
 * documents every column. */
#ifndef MC_SUMMARY_H
#define MC_SUMMARY_H

#include "core/error.h"
#include "reports/analysis.h"

extern const char mc_summary_header[];

/* Write DIR/summary.csv from an analysis, through a temporary file and a
 * rename. */
mc_status mc_summary_write(const char *dir, const mc_analysis *a, mc_error *err);

#endif
