/* values.c - one value of the key table: case text parsed and checked against the key's
 * type and range, the stored value written back as case text, and the texts of the
 * allowed range and the default that messages and the printed tables show. */
#include "case/config_internal.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "case/real_text.h"

/* ---- text ---- */

void config_cat(char *buf, size_t n, const char *fmt, ...)
{
	size_t len = strlen(buf);
	va_list ap;

	if (len + 1 >= n)
		return;
	va_start(ap, fmt);
	vsnprintf(buf + len, n - len, fmt, ap);
	va_end(ap);
}

int config_name_char(int ch)
{
	return ch && strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.+-",
			    ch) != NULL;
}

void key_range_text(const struct key *k, char *buf, size_t n)
{
	const char *lo_b = k->bounds & B_LO_OPEN ? "(" : "[";
	const char *hi_b = k->bounds & B_HI_OPEN ? ")" : "]";

	buf[0] = '\0';
	switch (k->kind) {
	case K_BOOL:
		config_cat(buf, n, "true | false (or yes | no, on | off, 1 | 0)");
		break;
	case K_WORD:
		for (int i = 0; k->words[i]; i++)
			config_cat(buf, n, "%s%s", i ? " | " : "", k->words[i]);
		break;
	case K_STRING:
		if (k == &config_pipeline_keys[0])
			config_cat(buf, n, "a readable file, path up to %zu characters", k->size - 1);
		else
			config_cat(buf, n, "1 to %zu of A-Z a-z 0-9 _ . + -", k->size - 1);
		break;
	default:
		if (k->whole)
			config_cat(buf, n, "whole number ");
		if ((k->bounds & B_LO) && (k->bounds & B_HI))
			config_cat(buf, n, "%s%s%.15g, %.15g%s", k->whole ? "in " : "", lo_b, k->lo,
				   k->hi, hi_b);
		else if (k->bounds & B_LO)
			config_cat(buf, n, "%s %.15g", k->bounds & B_LO_OPEN ? ">" : ">=", k->lo);
		else if (k->bounds & B_HI)
			config_cat(buf, n, "%s %.15g", k->bounds & B_HI_OPEN ? "<" : "<=", k->hi);
		else
			config_cat(buf, n, "any");
	}
	if (k->note)
		config_cat(buf, n, ", %s", k->note);
}

void key_allowed_text(const struct key *k, char *buf, size_t n)
{
	key_range_text(k, buf, n);
	if (strcmp(k->unit, "-") != 0 && k->kind != K_WORD && k->kind != K_BOOL)
		config_cat(buf, n, " %s", k->unit);
}

void key_default_text(const struct key *k, char *buf, size_t n)
{
	if (k->def && k->def_note)
		snprintf(buf, n, "%s (%s)", k->def, k->def_note);
	else
		snprintf(buf, n, "%s", k->def ? k->def : k->def_note);
}

/* ---- values ---- */

int config_parse_real(const char *s, double *v, const char **why)
{
	char *end;

	*why = "malformed number";
	if (s[strspn(s, "0123456789+-.eE")] != '\0')
		return -1;
	errno = 0;
	*v = strtod(s, &end);
	if (end == s || *end)
		return -1;
	if (errno == ERANGE) {
		*why = "number beyond the range of a double";
		return -1;
	}
	return 0;
}

/* Decimal digits after an optional sign; a number with a fraction or exponent is
 * reported as "not an integer", anything else as malformed. */
static int integer_syntax(const char *s, const char **why)
{
	const char *t = s + (*s == '+' || *s == '-');
	double v;

	if (*t && t[strspn(t, "0123456789")] == '\0')
		return 0;
	*why = config_parse_real(s, &v, why) == 0 ? "not an integer" : "malformed number";
	return -1;
}

int key_in_bounds(const struct key *k, double v, const char **why)
{
	*why = "out of range";
	if ((k->bounds & B_LO) && (v < k->lo || ((k->bounds & B_LO_OPEN) && !(v > k->lo))))
		return 0;
	return !(k->bounds & B_HI) || !(v > k->hi || ((k->bounds & B_HI_OPEN) && !(v < k->hi)));
}

int key_store(const struct key *k, const char *s, struct config *c, const char **why)
{
	static const char *const bool_words[] = { "false", "true", "no", "yes", "off", "on",
						  "0", "1", NULL };
	void *p = (char *)c + k->offset;
	double v;
	long long i;
	unsigned long long u;

	if (!*s) {
		*why = "empty value";
		return -1;
	}
	switch (k->kind) {
	case K_REAL:
		if (config_parse_real(s, &v, why) || !key_in_bounds(k, v, why))
			return -1;
		if (k->whole && fabs(v - round(v)) >= 1e-9) { /* as in config_finish */
			*why = "not a whole number";
			return -1;
		}
		*(double *)p = v;
		return 0;
	case K_INT:
	case K_LONG:
		if (integer_syntax(s, why))
			return -1;
		errno = 0;
		i = strtoll(s, NULL, 10);
		*why = "out of range";
		if (errno == ERANGE || (k->kind == K_INT && (i < INT_MIN || i > INT_MAX)) ||
		    i < LONG_MIN || i > LONG_MAX || !key_in_bounds(k, (double)i, why))
			return -1;
		if (k->kind == K_INT)
			*(int *)p = (int)i;
		else
			*(long *)p = (long)i;
		return 0;
	case K_ULONG:
		if (integer_syntax(s, why))
			return -1;
		errno = 0;
		u = strtoull(s, NULL, 10);
		*why = "out of range";
		if (*s == '-' || errno == ERANGE || u > ULONG_MAX || !key_in_bounds(k, (double)u, why))
			return -1;
		*(unsigned long *)p = (unsigned long)u;
		return 0;
	case K_BOOL:
		for (int w = 0; bool_words[w]; w++)
			if (strcmp(s, bool_words[w]) == 0) {
				*(int *)p = w % 2;
				return 0;
			}
		*why = "not a bool";
		return -1;
	case K_WORD:
		for (int w = 0; k->words[w]; w++)
			if (strcmp(s, k->words[w]) == 0) {
				*(int *)p = w;
				return 0;
			}
		*why = "unknown word";
		return -1;
	case K_STRING:
		*why = strlen(s) >= k->size ? "too long" : "bad character";
		for (size_t n = 0; s[n]; n++)
			if (n + 1 >= k->size || !config_name_char((unsigned char)s[n]))
				return -1;
		strcpy(p, s);
		return 0;
	}
	return -1;
}

void key_format(const struct key *k, const struct config *c, char *buf, size_t n)
{
	const void *p = (const char *)c + k->offset;
	int w;

	switch (k->kind) {
	case K_REAL: real_text_shortest(*(const double *)p, buf, n); break;
	case K_INT: snprintf(buf, n, "%d", *(const int *)p); break;
	case K_LONG: snprintf(buf, n, "%ld", *(const long *)p); break;
	case K_ULONG: snprintf(buf, n, "%lu", *(const unsigned long *)p); break;
	case K_BOOL: snprintf(buf, n, "%s", *(const int *)p ? "true" : "false"); break;
	case K_STRING: snprintf(buf, n, "%s", (const char *)p); break;
	case K_WORD:
		w = *(const int *)p;
		for (int i = 0; k->words[i]; i++)
			if (i == w) {
				snprintf(buf, n, "%s", k->words[i]);
				return;
			}
		snprintf(buf, n, "(invalid %d)", w);
		break;
	}
}

int key_valid(const struct key *k, const struct config *c, const char **why)
{
	const void *p = (const char *)c + k->offset;
	char text[128];

	switch (k->kind) {
	case K_REAL: return key_in_bounds(k, *(const double *)p, why);
	case K_INT: return key_in_bounds(k, *(const int *)p, why);
	case K_LONG: return key_in_bounds(k, (double)*(const long *)p, why);
	case K_ULONG: return key_in_bounds(k, (double)*(const unsigned long *)p, why);
	case K_BOOL:
		*why = "not a bool";
		return *(const int *)p == 0 || *(const int *)p == 1;
	case K_WORD:
	case K_STRING:
		key_format(k, c, text, sizeof text);
		*why = "invalid";
		return text[0] != '\0' && text[0] != '(';
	}
	return 0;
}
