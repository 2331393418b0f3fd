/* error.h: the status codes and the error message that cross module boundaries.
 *
 * Every function that can fail on user input returns an mc_status and, when it
 * fails, writes one line into an mc_error that names what is wrong. The status
 * values are the process exit codes of the `mcvar` command (docs/DESIGN.md, "Command
 * line"), so the driver can return them unchanged. */
#ifndef MC_ERROR_H
#define MC_ERROR_H

typedef enum mc_status {
    MC_OK = 0,
    MC_CHECK_FAILED = 1, /* a statistical check failed (mcvar check) */
    MC_EUSAGE = 2,       /* bad command line, spec or input file */
    MC_EIO = 3,          /* an output could not be written, or a runtime failure */
} mc_status;

typedef struct mc_error {
    char msg[1024];
} mc_error;

/* Format a message into err (which may be NULL) and return status. */
mc_status mc_error_set(mc_error *err, mc_status status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
