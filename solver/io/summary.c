/* summary.c - a minimal writer for one flat JSON object. */
#include "io/summary.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/io.h"

static void append(struct summary *j, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void append(struct summary *j, const char *fmt, ...)
{
	for (;;) {
		va_list ap;
		va_start(ap, fmt);
		int n = j->buf ? vsnprintf(j->buf + j->len, j->cap - j->len, fmt, ap) : -1;
		va_end(ap);
		if (j->buf && n >= 0 && (size_t)n < j->cap - j->len) {
			j->len += (size_t)n;
			return;
		}
		size_t cap = j->cap ? 2 * j->cap : 4096;
		char *b = realloc(j->buf, cap);
		if (!b)
			return;
		j->buf = b, j->cap = cap;
	}
}

void summary_init(struct summary *j)
{
	memset(j, 0, sizeof *j);
	append(j, "{");
}

static void key(struct summary *j, const char *k) { append(j, "%s\n  \"%s\": ", j->n++ ? "," : "", k); }

void summary_str(struct summary *j, const char *k, const char *v)
{
	key(j, k);
	append(j, "\"");
	for (const char *c = v; *c; c++) {
		if (*c == '"' || *c == '\\')
			append(j, "\\%c", *c);
		else if ((unsigned char)*c < 0x20)
			append(j, "\\u%04x", (unsigned)*c);
		else
			append(j, "%c", *c);
	}
	append(j, "\"");
}

void summary_num(struct summary *j, const char *k, double v)
{
	key(j, k);
	if (isfinite(v))
		append(j, "%.10g", v);
	else
		append(j, "null");
}

void summary_int(struct summary *j, const char *k, long long v)
{
	key(j, k);
	append(j, "%lld", v);
}

void summary_raw(struct summary *j, const char *k, const char *v)
{
	key(j, k);
	append(j, "%s", v);
}

enum mps_status summary_load(struct summary *j, const char *path, const char *const *drop)
{
	summary_init(j);
	FILE *f = fopen(path, "r");
	if (!f)
		return MPS_OK;
	char line[8192];
	while (fgets(line, sizeof line, f)) {
		char *q1 = strchr(line, '"'), *q2 = q1 ? strchr(q1 + 1, '"') : NULL;
		if (!q1 || !q2 || q2[1] != ':')
			continue;
		*q2 = 0;
		int dropped = 0;
		for (size_t d = 0; drop && drop[d]; d++)
			dropped |= !strcmp(q1 + 1, drop[d]);
		if (dropped)
			continue;
		char *v = q2 + 2;
		while (*v == ' ')
			v++;
		size_t n = strlen(v);
		while (n && (v[n - 1] == '\n' || v[n - 1] == ','))
			v[--n] = 0;
		summary_raw(j, q1 + 1, v);
	}
	fclose(f);
	return MPS_OK;
}

const char *summary_close(struct summary *j, size_t *len)
{
	append(j, "\n}\n");
	*len = j->buf ? j->len : 0;
	return j->buf;
}

void summary_free(struct summary *j)
{
	free(j->buf);
	memset(j, 0, sizeof *j);
}

enum mps_status summary_write(struct summary *j, const char *path, struct report *r)
{
	size_t len;
	const char *text = summary_close(j, &len);
	enum mps_status rc = text ? io_write_text_atomic(path, text, len, r)
				  : report_fail(r, MPS_ERR_SYSTEM, "%s: out of memory", path);
	summary_free(j);
	return rc;
}
