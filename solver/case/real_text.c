/* real_text.c - reals as text (see real_text.h). */
#include "case/real_text.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int reads_back(const char *s, double v)
{
	const double back = strtod(s, NULL);
	return memcmp(&back, &v, sizeof v) == 0;
}

void real_text_shortest(double v, char *buf, size_t n)
{
	for (int prec = 1; prec <= 17; prec++) {
		snprintf(buf, n, "%.*g", prec, v);
		if (reads_back(buf, v))
			break;
	}
	if (!isfinite(v) || !strchr(buf, 'e') || !(fabs(v) >= 1 && fabs(v) < 1e17))
		return;
	/* %g chose the exponent because the digits are fewer than the integer part's: print
	 * every digit of the integer part instead, if that reads back (it does unless log10
	 * rounds across a power of ten). */
	char plain[32];
	snprintf(plain, sizeof plain, "%.*g", (int)floor(log10(fabs(v))) + 1, v);
	if (!strchr(plain, 'e') && reads_back(plain, v))
		snprintf(buf, n, "%s", plain);
}

double real_text_snap(double v, double tol)
{
	char text[32];

	if (!isfinite(v) || !(tol > 0))
		return v;
	if (fabs(v) <= tol)
		return 0.0;
	for (int prec = 1; prec <= 17; prec++) {
		snprintf(text, sizeof text, "%.*g", prec, v);
		const double d = strtod(text, NULL);
		if (fabs(d - v) <= tol)
			return d;
	}
	return v;
}
