/* error.c: formatting of mc_error messages. */
#include "error.h"

#include <stdarg.h>
#include <stdio.h>

mc_status mc_error_set(mc_error *err, mc_status status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return status;
}
