/* csv.h: sweep.csv, the columns of DESIGN.md in order, RFC 4180, `.` decimals,
 * %.17g for measurements, then the diagnostic columns (README, "sweep.csv").
 * The writer goes through a temporary file and a rename, so a reader never sees
 * a partial file; the reader reports FILE:LINE:COL for anything malformed. */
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

/* Write text to path through a temporary file in the same folder and a rename
 * (for any small output). */
mc_status mc_write_file_atomic(const char *path, const char *data, size_t size, mc_error *err);
/* Open path.tmp-XXXXXX for writing: *tmp_path gets the name (caller frees);
 * finish with mc_atomic_commit (fclose + rename) or mc_atomic_abort (remove). */
FILE *mc_atomic_open(const char *path, char **tmp_path, mc_error *err);
mc_status mc_atomic_commit(FILE *f, char *tmp_path, const char *path, mc_error *err);
void mc_atomic_abort(FILE *f, char *tmp_path);

#endif
