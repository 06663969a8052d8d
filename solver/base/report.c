/* report.c - the reporting context (see report.h). */
#include "base/report.h"

#include <stdarg.h>
#include <string.h>

struct report report_to(FILE *sink)
{
	struct report r;
	memset(&r, 0, sizeof r);
	r.sink = sink;
	return r;
}

static void put(struct report *r, const char *fmt, va_list ap)
{
	if (!r)
		return;
	vsnprintf(r->last, sizeof r->last, fmt, ap);
	r->count++;
	if (r->sink) {
		fprintf(r->sink, "%s\n", r->last);
		fflush(r->sink);
	}
}

enum mps_status report_fail(struct report *r, enum mps_status status, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	put(r, fmt, ap);
	va_end(ap);
	return status;
}

void report_note(struct report *r, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	put(r, fmt, ap);
	va_end(ap);
}
