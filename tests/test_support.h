/* test_support.h - build a resolved configuration from "section.key=value" strings, for the
 * tests that drive the solver library directly. */
#ifndef MPS_TEST_SUPPORT_H
#define MPS_TEST_SUPPORT_H

#include <stdio.h>
#include <stdlib.h>
#include "config.h"

/* Defaults, then each assignment of the NULL-terminated list; aborts on a bad assignment
 * (a defect of the test itself). */
static inline void test_config(struct config *c, const char *const *sets)
{
	config_defaults(c);
	int k = 0;
	for (; sets[k]; k++)
		if (config_set(c, sets[k], k + 1, stderr) != MPS_OK)
			abort();
	if (config_finish(c, stderr) != MPS_OK)
		abort();
}

#endif
