/* file.h: files as wholes. Outputs are written to a temporary name in the same
 * folder and renamed into place, so a reader never sees a partial file (a
 * rename within one file system is atomic, POSIX rename(2)); inputs are read
 * whole, with the offset of any NUL byte so that a text reader can refuse a
 * binary file at its LINE:COL; `mkdir -p`; and the one rule for a whole number
 * in a file or on the command line. */
#ifndef MC_FILE_H
#define MC_FILE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "core/error.h"

/* Write data[size] to path through a temporary file and a rename. */
mc_status mc_write_file_atomic(const char *path, const char *data, size_t size, mc_error *err);
/* Open path.tmp-XXXXXX for writing (mode 0666 less the umask): *tmp_path gets
 * the name (caller frees); finish with mc_atomic_commit (flush, fsync, close,
 * rename) or mc_atomic_abort (close, remove). */
FILE *mc_atomic_open(const char *path, char **tmp_path, mc_error *err);
mc_status mc_atomic_commit(FILE *f, char *tmp_path, const char *path, mc_error *err);
void mc_atomic_abort(FILE *f, char *tmp_path);

/* The largest file mc_read_file reads. */
#define MC_FILE_MAX_BYTES ((size_t)1 << 30)

/* A whole file in memory. */
typedef struct mc_file_text {
    char *data;  /* size bytes and a terminating NUL; caller frees */
    size_t size;
    size_t nul;  /* offset of the first NUL byte of the file; size when it has none */
} mc_file_text;

/* Read the regular file path whole. A path that does not exist, is not a
 * regular file (a folder named as an input) or is larger than
 * MC_FILE_MAX_BYTES is MC_EUSAGE; a file that is there but cannot be read is
 * MC_EIO. The message names the path ("cannot open 'PATH': why") and carries
 * no position, so a caller may put its own FILE:LINE:COL in front. */
mc_status mc_read_file(const char *path, mc_file_text *out, mc_error *err);

/* The line and column (both from 1; columns count bytes) of byte offset in
 * text, which has at least offset bytes. */
void mc_text_position(const char *text, size_t offset, size_t *line, size_t *col);

/* Create dir and its parents (mkdir -p); MC_EIO with a message when it cannot
 * be made or is not writable. */
mc_status mc_mkdir_p(const char *dir, mc_error *err);

/* A whole number: one or more decimal digits and nothing else (no sign, no
 * spaces, no "0x"), at most 2^64 - 1. False, *out untouched, otherwise. */
bool mc_parse_u64(const char *s, uint64_t *out);

#endif
