/* csv.h: sweep.csv, the columns of the README's "sweep.csv" table in order,
 * RFC 4180, `.` decimals, %.17g for measurements.
 * The writer goes through a temporary file and a rename (core/file.h), so a
 * reader never sees a partial file; the reader reports FILE:LINE:COL for
 * anything malformed. */
#ifndef MC_CSV_H
#define MC_CSV_H

#include <stddef.h>
#include <stdio.h>

#include "core/error.h"
#include "reports/row.h"

/* The header line, without the newline. */
extern const char mc_csv_header[];

/* Write one text field, quoted (quotes doubled) when it holds a comma, a
 * quote or a line break (RFC 4180). */
void mc_csv_write_field(FILE *f, const char *s);
/* Write one row (no newline handling beyond the row's own). */
void mc_csv_write_row(FILE *f, const mc_row *row);
/* Write header + rows to path via path.tmp-XXXXXX and rename. */
mc_status mc_csv_write(const char *path, const mc_row *rows, size_t count, mc_error *err);
/* Read a file written by mc_csv_write (the header must match); caller frees
 * each row with mc_row_free and the array with free. */
mc_status mc_csv_read(const char *path, mc_row **rows, size_t *count, mc_error *err);

/* The same from text[len] in memory (a NUL-terminated copy); path names it in
 * messages. */
mc_status mc_csv_parse(const char *path, const char *text, size_t len, mc_row **rows,
                       size_t *count, mc_error *err);

#endif
