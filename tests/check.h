/* check.h: the few lines every test executable shares: count checks, print one
 * line per check, and finish with `N passed, M failed` (exit 0 only if none
 * failed); and UNDER_VALGRIND(). */
#ifndef MC_TEST_CHECK_H
#define MC_TEST_CHECK_H

#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>

/* Whether the test runs under valgrind (CI's memcheck stage), where the slow
 * tests scale down; the header comes with Debian's valgrind package. */
#if defined(__has_include)
#if __has_include(<valgrind/valgrind.h>)
#include <valgrind/valgrind.h>
#define UNDER_VALGRIND() RUNNING_ON_VALGRIND
#endif
#endif
#ifndef UNDER_VALGRIND
#define UNDER_VALGRIND() 0
#endif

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
