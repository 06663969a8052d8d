/* config.c - a case file (INI) read into struct config: defaults, strict parsing of the
 * file and of --set overrides. Derived defaults and cross-key checks: finish.c.
 *
 * Debian's libinih splits lines into section, key and value; its handler gets no line
 * number, so read_line() below counts lines, and it rejects what inih would take
 * silently: an overlong line (inih would read its tail as a new line), an indented line
 * (inih would append it to the previous key's value) and an unknown section (inih never
 * reports a section without keys).
 *
 * Each failure gives one message and MPS_ERR_INPUT:
 *     FILE:LINE: key 'section.name' = 'VALUE': WHAT (allowed: RANGE UNIT)
 *     --set:N: key 'section.name' = 'VALUE': WHAT (allowed: RANGE UNIT) */
#include "case/config_internal.h"

#include <assert.h>
#include <errno.h>
#include <stdarg.h>
#include <string.h>

#include <ini.h>

/* Assign one key from line origin (> 0) of the case file or from --set (origin < 0);
 * on failure write the message, without its FILE:LINE prefix, to out. */
static int assign(struct config *c, const char *section, const char *name, const char *value,
		  int origin, char *out, size_t n)
{
	char list[512] = "";
	const char *why;
	int i;

	out[0] = '\0';
	if (pipeline_section(section, strlen(section)) || pipeline_is_override(section, name))
		return pipeline_assign(c, section, name, value, origin, out, n);
	if (!*section || !key_section_known(section, strlen(section))) {
		key_list_sections(list, sizeof list);
		if (*section)
			config_cat(out, n, "key '%s.%s' = '%s': unknown section '[%s]' (allowed: %s)",
				   section, name, value, section, list);
		else
			config_cat(out, n, "key '%s' = '%s': outside any section (allowed: %s)", name,
				   value, list);
		return -1;
	}
	i = key_find(section, name);
	if (i < 0) {
		for (size_t j = 0; j < NKEYS; j++)
			if (strcmp(config_keys[j].section, section) == 0)
				config_cat(list, sizeof list, "%s%s", list[0] ? ", " : "",
					   config_keys[j].name);
		config_cat(out, n, "key '%s.%s' = '%s': unknown key (allowed in [%s]: %s)", section,
			   name, value, section, list);
		return -1;
	}
	if (origin > 0 && c->origin[i] > 0) {
		config_cat(out, n, "key '%s.%s' = '%s': duplicate key (first set at line %d)",
			   section, name, value, c->origin[i]);
		return -1;
	}
	if (origin < 0 && c->origin[i] < 0) {
		config_cat(out, n, "key '%s.%s' = '%s': duplicate key (already set by --set:%d)",
			   section, name, value, -c->origin[i] - 1);
		return -1;
	}
	if (key_store(&config_keys[i], value, c, &why)) {
		key_allowed_text(&config_keys[i], list, sizeof list);
		config_cat(out, n, "key '%s.%s' = '%s': %s (allowed: %s)", section, name, value,
			   why, list);
		return -1;
	}
	c->origin[i] = origin;
	return 0;
}

void config_defaults(struct config *c)
{
	const char *why;

	memset(c, 0, sizeof *c);
	for (size_t i = 0; i < NKEYS; i++) {
		const struct key *k = &config_keys[i];
		int ok = k->def == NULL || key_store(k, k->def, c, &why) == 0;

		assert(ok && "every default lies in its range");
		(void)ok;
	}
}

/* ---- reading a case file ---- */

struct parse {
	struct config *c;
	FILE *f;
	int line;        /* lines read: the line inih is working on */
	int err_line;    /* line of the first error the reader or handler found; 0 = none */
	char msg[2048];  /* that error, without the FILE:LINE prefix */
};

__attribute__((format(printf, 2, 3))) static void fail(struct parse *p, const char *fmt, ...)
{
	va_list ap;

	if (p->err_line)
		return;
	p->err_line = p->line;
	va_start(ap, fmt);
	vsnprintf(p->msg, sizeof p->msg, fmt, ap);
	va_end(ap);
}

/* What inih would accept silently: indented lines (continuations), unknown sections
 * (reported even without keys) and text after a section header. */
static void check_line(struct parse *p, const char *s)
{
	const size_t lead = strspn(s, " \t\r\f\v");
	const char *t = s + lead, *end, *rest;
	char list[256] = "";

	if (!*t || *t == ';' || *t == '#')
		return;
	if (lead) {
		fail(p, "indented line '%s': inih would append it to the previous key's value "
			"(allowed: keys and sections at the start of the line)", t);
		return;
	}
	end = strchr(t, ']');
	if (*t != '[' || !end)
		return; /* a key, or a syntax error that inih reports */
	rest = end + 1 + strspn(end + 1, " \t\r\f\v");
	key_list_sections(list, sizeof list);
	if (!key_section_known(t + 1, (size_t)(end - t - 1)))
		fail(p, "unknown section '%.*s' (allowed: %s)", (int)(end - t + 1), t, list);
	else if (*rest && *rest != ';')
		fail(p, "text after the section header: '%s' (allowed: a ; comment)", rest);
	else if (pipeline_section(t + 1, (size_t)(end - t - 1)) &&
		 pipeline_open(p->c, t + 10, (size_t)(end - t - 10), p->line, p->msg, sizeof p->msg))
		p->err_line = p->line;
}

/* inih's fgets-like reader: one whole line per call, counted; an erroneous line is
 * handed over empty and ends the stream after it. */
static char *read_line(char *str, int num, void *stream)
{
	struct parse *p = stream;
	const int max = num - 3; /* inih: "3 more than the longest line" */
	int ch, len = 0, too_long = 0;

	if (p->err_line)
		return NULL;
	while ((ch = getc(p->f)) != EOF && ch != '\n') {
		if (len < max)
			str[len++] = (char)ch;
		else
			too_long = 1;
	}
	if (ch == EOF && len == 0)
		return NULL;
	str[len] = '\0';
	p->line++;
	if (p->line == 1 && strncmp(str, "\xEF\xBB\xBF", 3) == 0) { /* UTF-8 byte order mark */
		len -= 3;
		memmove(str, str + 3, (size_t)len + 1);
	}
	if (too_long)
		fail(p, "line longer than %d characters", max);
	else
		check_line(p, str);
	if (p->err_line)
		len = 0;
	str[len] = '\n';
	str[len + 1] = '\0';
	return str;
}

static int on_pair(void *user, const char *section, const char *name, const char *value)
{
	struct parse *p = user;

	if (p->err_line)
		return 1;
	if (assign(p->c, section, name, value, p->line, p->msg, sizeof p->msg) == 0)
		return 1;
	p->err_line = p->line;
	return 0;
}

/* Report inih's syntax error at line r, quoting that line. */
static enum mps_status report_syntax(FILE *f, const char *path, int r, struct report *rep)
{
	char text[256];
	int ch, line = 1, len = 0;

	rewind(f);
	while (line <= r && (ch = getc(f)) != EOF) {
		if (ch == '\n')
			line++;
		else if (line == r && len < (int)sizeof text - 1)
			text[len++] = (char)ch;
	}
	while (len > 0 && strchr(" \t\r", text[len - 1]))
		len--;
	text[len] = '\0';
	return report_fail(rep, MPS_ERR_INPUT,
			   "%s:%d: syntax error: '%s' (allowed: [section], key = value, ; comment)",
			   path, r, text);
}

enum mps_status config_load(struct config *c, const char *path, struct report *rep)
{
	struct parse p = { .c = c };
	enum mps_status st = MPS_OK;
	int r;

	p.f = fopen(path, "r");
	if (!p.f)
		return report_fail(rep, MPS_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
	snprintf(c->path, sizeof c->path, "%s", path);
	r = ini_parse_stream(read_line, &p, on_pair, &p);
	if (ferror(p.f))
		st = report_fail(rep, MPS_ERR_SYSTEM, "%s: cannot read: %s", path, strerror(errno));
	else if (r < 0)
		st = report_fail(rep, MPS_ERR_SYSTEM, "%s: out of memory while parsing", path);
	else if (r > 0 && (!p.err_line || r < p.err_line))
		st = report_syntax(p.f, path, r, rep);
	else if (p.err_line)
		st = report_fail(rep, MPS_ERR_INPUT, "%s:%d: %s", path, p.err_line, p.msg);
	fclose(p.f);
	return st;
}

/* Copy s[0, len) with surrounding white space removed into out (n bytes); 0 if it fits. */
static int trimmed(const char *s, size_t len, char *out, size_t n)
{
	while (len && strchr(" \t", s[0]))
		s++, len--;
	while (len && strchr(" \t", s[len - 1]))
		len--;
	if (len >= n)
		return -1;
	memcpy(out, s, len);
	out[len] = '\0';
	return 0;
}

enum mps_status config_set(struct config *c, const char *assignment, int index,
			   struct report *rep)
{
	const char *eq = strchr(assignment, '=');
	const char *dot = eq ? memchr(assignment, '.', (size_t)(eq - assignment)) : NULL;
	char section[64], name[64], value[256], msg[2048];

	if (!dot || trimmed(assignment, (size_t)(dot - assignment), section, sizeof section) ||
	    trimmed(dot + 1, (size_t)(eq - dot - 1), name, sizeof name) ||
	    trimmed(eq + 1, strlen(eq + 1), value, sizeof value) || !*section || !*name) {
		return report_fail(rep, MPS_ERR_INPUT,
				   "--set:%d: malformed override '%s' (allowed: section.key=value)",
				   index, assignment);
	}
	if (assign(c, section, name, value, -index - 1, msg, sizeof msg))
		return report_fail(rep, MPS_ERR_INPUT, "--set:%d: %s", index, msg);
	return MPS_OK;
}

