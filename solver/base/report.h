/* report.h - the one error path: a failure is described once, where it is detected, into a
 * reporting context that the caller passes down.
 *
 * Library code never writes to stderr and never exits. It calls report_fail() with the
 * status it is about to return and a message naming the file, line, key or particle and
 * the cause (the system's reason for I/O: strerror(errno)); the message goes to the
 * context's sink as one line (main.c passes stderr; a test passes a memory stream, or
 * NULL to keep only the last message) and is kept in `last` for summary.json and for a
 * caller that adds its own context. Messages are printed as given: no prefix is added. */
#ifndef MPS_REPORT_H
#define MPS_REPORT_H

#include <stdio.h>
#include "base/status.h"

#define MPS_PRINTF(f, a) __attribute__((format(printf, f, a)))

struct report {
	FILE *sink;       /* each message as one line, or NULL: kept in `last` only */
	char last[1024];  /* the last message reported ("" when none) */
	unsigned count;   /* messages reported so far */
};

/* A context that prints to sink (may be NULL). */
struct report report_to(FILE *sink);

/* Report a failure and return its status, for `return report_fail(r, MPS_ERR_..., ...)`.
 * r may be NULL (the message is dropped). */
enum mps_status report_fail(struct report *r, enum mps_status status, const char *fmt, ...)
	MPS_PRINTF(3, 4);

/* Report a message that is not a failure (a warning, a note of what was done). */
void report_note(struct report *r, const char *fmt, ...) MPS_PRINTF(2, 3);

#endif
