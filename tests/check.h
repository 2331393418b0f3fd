/* check.h: the few lines every test executable shares: count checks, print one
 * line per check, and finish with `N passed, M failed` (exit 0 only if none
 * failed). */
#ifndef MC_TEST_CHECK_H
#define MC_TEST_CHECK_H

#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>

static int check_passed, check_failed;

/* Record one check; the message says what was checked and with which figures. */
__attribute__((format(printf, 2, 3))) static inline bool check(bool ok, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    printf("%s ", ok ? "ok  " : "FAIL");
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
    if (ok)
        check_passed++;
    else
        check_failed++;
    return ok;
}

static inline int check_summary(void)
{
    printf("%d passed, %d failed\n", check_passed, check_failed);
    fflush(stdout);
    return check_failed ? 1 : 0;
}

#endif
