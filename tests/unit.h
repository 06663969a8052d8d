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

#include <stdint.h>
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

/* Deterministic generator (splitmix64), uniform in [-1, 1]: the
 * perturbed lattices of the tests are the same on every machine. */
static inline double uniform_pm1(uint64_t *state)
{
	uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	z ^= z >> 31;
	return 2.0 * ((double)(z >> 11) * 0x1.0p-53) - 1.0;
}

#endif
