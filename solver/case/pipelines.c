/* pipelines.c - [catalyst.NAME] sections: one in-situ pipeline each.
 *
 * Keys may not repeat, so each pipeline has its own section; --catalyst SCRIPT adds one
 * named after the script, and --set catalyst.NAME.KEY=VALUE sets (or adds) one. The
 * header's line names the section in messages; config_finish resolves the script path
 * (a case file's relative to that file's folder) and checks that it can be read. */
#define _XOPEN_SOURCE 700 /* realpath() */
#include "case/config_internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "case/real_text.h"

#define PIPELINE_PREFIX "catalyst."
#define PIPELINE_PREFIX_LEN 9

static int pipeline_name_ok(const char *s, size_t len)
{
	if (len == 0 || len >= sizeof(((struct config_pipeline *)0)->name))
		return 0;
	for (size_t i = 0; i < len; i++)
		if (!strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-", s[i]) ||
		    !s[i])
			return 0;
	return 1;
}

int pipeline_section(const char *s, size_t len)
{
	return len > PIPELINE_PREFIX_LEN && strncmp(s, PIPELINE_PREFIX, PIPELINE_PREFIX_LEN) == 0 &&
	       pipeline_name_ok(s + PIPELINE_PREFIX_LEN, len - PIPELINE_PREFIX_LEN);
}

int pipeline_is_override(const char *section, const char *name)
{
	return strcmp(section, "catalyst") == 0 && strchr(name, '.') != NULL;
}

static struct config_pipeline *pipeline_find(struct config *c, const char *name, size_t len)
{
	for (int k = 0; k < c->n_pipelines; k++)
		if (strlen(c->pipelines[k].name) == len && strncmp(c->pipelines[k].name, name, len) == 0)
			return &c->pipelines[k];
	return NULL;
}

static struct config_pipeline *pipeline_new(struct config *c, const char *name, size_t len,
					    int line, char *out, size_t n)
{
	if (c->n_pipelines == MPS_CONFIG_MAX_PIPELINES) {
		config_cat(out, n, "pipeline '%.*s': too many pipelines (allowed: up to %d)", (int)len,
			   name, MPS_CONFIG_MAX_PIPELINES);
		return NULL;
	}
	struct config_pipeline *pl = &c->pipelines[c->n_pipelines++];
	memset(pl, 0, sizeof *pl);
	memcpy(pl->name, name, len);
	pl->name[len] = '\0';
	pl->line = line;
	return pl;
}

int pipeline_open(struct config *c, const char *name, size_t len, int line, char *out,
			 size_t n)
{
	const struct config_pipeline *old = pipeline_find(c, name, len);

	if (old && old->line > 0) {
		config_cat(out, n, "duplicate section '[catalyst.%.*s]' (first at line %d)", (int)len, name,
			   old->line);
		return -1;
	}
	return pipeline_new(c, name, len, line, out, n) ? 0 : -1;
}

int pipeline_assign(struct config *c, const char *section, const char *name, const char *value,
		    int origin, char *out, size_t n)
{
	const char *pname = section + PIPELINE_PREFIX_LEN, *key = name;
	size_t plen = strlen(pname);
	char allowed[256] = "";
	const char *why;

	if (pipeline_is_override(section, name)) { /* --set catalyst.NAME.KEY */
		pname = name;
		key = strchr(name, '.') + 1;
		plen = (size_t)(key - 1 - name);
	}
	if (!pipeline_name_ok(pname, plen)) {
		config_cat(out, n, "key 'catalyst.%s' = '%s': bad pipeline name '%.*s' (allowed: 1 to %zu "
				   "of A-Z a-z 0-9 _ -)", name, value, (int)plen, pname,
			   sizeof(((struct config_pipeline *)0)->name) - 1);
		return -1;
	}
	struct config_pipeline *pl = pipeline_find(c, pname, plen);
	if (!pl && !(pl = pipeline_new(c, pname, plen, origin, out, n)))
		return -1;
	int *slot = !strcmp(key, "script") ? &pl->origin_script
		  : !strcmp(key, "interval") ? &pl->origin_interval : NULL;
	if (!slot) {
		config_cat(out, n, "key 'catalyst.%s.%s' = '%s': unknown key (allowed in [catalyst.%s]: "
				   "script, interval)", pl->name, key, value, pl->name);
		return -1;
	}
	if ((origin > 0 && *slot > 0) || (origin < 0 && *slot < 0)) {
		config_cat(out, n, "key 'catalyst.%s.%s' = '%s': duplicate key (first set at %s%d)",
			   pl->name, key, value, *slot > 0 ? "line " : "--set:",
			   *slot > 0 ? *slot : -*slot - 1);
		return -1;
	}
	if (slot == &pl->origin_script) {
		int bad = !*value;
		for (const char *s = value; *s; s++)
			bad |= (unsigned char)*s < 0x20;
		if (bad || strlen(value) >= sizeof pl->script) {
			key_range_text(&config_pipeline_keys[0], allowed, sizeof allowed);
			config_cat(out, n, "key 'catalyst.%s.script' = '%s': %s (allowed: %s)", pl->name,
				   value, !*value ? "empty value" : bad ? "bad character" : "too long",
				   allowed);
			return -1;
		}
		snprintf(pl->script, sizeof pl->script, "%s", value);
		pl->script_path[0] = '\0';
	} else {
		double v = 0;
		if (config_parse_real(value, &v, &why) ||
		    !key_in_bounds(&config_pipeline_keys[1], v, &why)) {
			key_allowed_text(&config_pipeline_keys[1], allowed, sizeof allowed);
			config_cat(out, n, "key 'catalyst.%s.interval' = '%s': %s (allowed: %s)", pl->name,
				   value, why, allowed);
			return -1;
		}
		pl->interval = v;
	}
	*slot = origin;
	return 0;
}

enum mps_status config_add_pipeline(struct config *c, const char *script, int index,
				    struct report *rep)
{
	const char *slash = strrchr(script, '/'), *base = slash ? slash + 1 : script;
	size_t len = strlen(base);
	char msg[512] = "";

	if (len > 3 && strcmp(base + len - 3, ".py") == 0)
		len -= 3;
	if (!pipeline_name_ok(base, len) || strlen(script) >= sizeof c->pipelines[0].script) {
		return report_fail(rep, MPS_ERR_INPUT, "--catalyst:%d: '%s': the script's name must "
				   "be a pipeline name (allowed: NAME.py, NAME 1 to %zu of A-Z a-z "
				   "0-9 _ -, path up to %zu characters)", index, script,
				   sizeof c->pipelines[0].name - 1, sizeof c->pipelines[0].script - 1);
	}
	const struct config_pipeline *old = pipeline_find(c, base, len);
	if (old)
		return report_fail(rep, MPS_ERR_INPUT, "--catalyst:%d: '%s': pipeline '%s' is already "
				   "given (%s%d) (allowed: one pipeline per name)", index, script,
				   old->name, old->line > 0 ? "line " : "--catalyst/--set:",
				   old->line > 0 ? old->line : -old->line - 1);
	struct config_pipeline *pl = pipeline_new(c, base, len, 0, msg, sizeof msg);
	if (!pl)
		return report_fail(rep, MPS_ERR_INPUT, "--catalyst:%d: %s", index, msg);
	snprintf(pl->script, sizeof pl->script, "%s", script);
	pl->origin_script = -index - 1;
	return MPS_OK;
}

/* Where a pipeline key came from: "line 5", "--set:2" or "--catalyst 1" (in the style of
 * where() above). */
static void pipeline_origin(int origin, int line, char *buf, size_t n)
{
	if (origin > 0)
		snprintf(buf, n, "line %d", origin);
	else if (origin < 0 && line == 0)
		snprintf(buf, n, "--catalyst %d", -origin - 1);
	else
		snprintf(buf, n, "--set:%d", -origin - 1);
}

enum mps_status pipelines_finish(struct config *c, const char *file, struct report *rep)
{
	for (int k = 0; k < c->n_pipelines; k++) {
		struct config_pipeline *pl = &c->pipelines[k];
		char from[64], joined[2100];

		if (!pl->script[0]) {
			pipeline_origin(pl->line, 1, from, sizeof from);
			return report_fail(rep, MPS_ERR_INPUT, "%s: catalyst: section [catalyst.%s] (%s) "
					   "has no script (allowed: script = PATH of a Catalyst Python "
					   "script, e.g. pipelines/%s.py)", file, pl->name, from,
					   pl->name);
		}
		if (pl->origin_interval == 0)
			pl->interval = c->catalyst_interval;
		if (pl->script_path[0])
			continue; /* resolved before (config_finish may run twice) */
		const char *slash = strrchr(c->path, '/');
		if (pl->script[0] != '/' && pl->origin_script > 0 && slash)
			snprintf(joined, sizeof joined, "%.*s/%s", (int)(slash - c->path), c->path,
				 pl->script);
		else
			snprintf(joined, sizeof joined, "%s", pl->script);
		char *real = realpath(joined, NULL);
		FILE *f = real ? fopen(real, "r") : NULL;
		if (!f || strlen(real) >= sizeof pl->script_path) {
			const char *why = f ? "path too long" : strerror(errno);
			pipeline_origin(pl->origin_script, pl->line, from, sizeof from);
			char msg[2048] = "";
			if (pl->origin_script < 0 && pl->line == 0) /* --catalyst, as config_set */
				config_cat(msg, sizeof msg, "--catalyst:%d: key 'catalyst.%s.script' = "
						  "'%s': cannot read %s: %s", -pl->origin_script - 1,
						  pl->name, pl->script, joined, why);
			else
				config_cat(msg, sizeof msg, "%s: catalyst: key 'catalyst.%s.script' = "
						  "'%s' (%s): cannot read %s: %s", file, pl->name,
						  pl->script, from, joined, why);
			config_cat(msg, sizeof msg, " (allowed: a readable file, path up to %zu "
					  "characters)", sizeof pl->script_path - 1);
			report_fail(rep, MPS_ERR_INPUT, "%s", msg);
			if (f)
				fclose(f);
			free(real);
			return MPS_ERR_INPUT;
		}
		fclose(f);
		snprintf(pl->script_path, sizeof pl->script_path, "%s", real);
		free(real);
	}
	return MPS_OK;
}

void pipelines_write(const struct config *c, FILE *f)
{
	char value[64];

	for (int k = 0; k < c->n_pipelines; k++) {
		const struct config_pipeline *pl = &c->pipelines[k];

		real_text_shortest(pl->interval, value, sizeof value);
		fprintf(f, "\n[catalyst.%s]\nscript = %s\ninterval = %s%s\n", pl->name,
			pl->script_path[0] ? pl->script_path : pl->script, value,
			pl->origin_interval == 0 ? " ; default: catalyst.interval" : "");
	}
}
