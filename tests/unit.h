/* unit.h - the smallest possible check harness for the unit tests (one test = one file).
 *
 *   CHECK(cond, fmt, ...)   counts a pass, or counts a failure and prints file:line and the
 *                           printf-style message to stderr; execution always goes on.
 *   return unit_report();   prints "N passed, M failed" on its own line to stdout and
 *                           returns nonzero when M > 0 (the value main returns).
 *
 * The counters are file-static: each test executable is one translation unit. */
#ifndef MPS_UNIT_H
#define MPS_UNIT_H

#include <stdio.h>

static int unit_passed, unit_failed;

/* The format is the first variadic argument so that CHECK(c, "text") is valid ISO C. */
#define CHECK(cond, ...)                                                      \
	do {                                                                  \
		if (cond) {                                                   \
			unit_passed++;                                        \
		} else {                                                      \
			unit_failed++;                                        \
			fprintf(stderr, "%s:%d: FAIL: ", __FILE__, __LINE__); \
			fprintf(stderr, __VA_ARGS__);                         \
			fputc('\n', stderr);                                  \
		}                                                             \
	} while (0)

static inline int unit_report(void)
{
	fflush(stderr);
	printf("%d passed, %d failed\n", unit_passed, unit_failed);
	return unit_failed > 0;
}

#endif
