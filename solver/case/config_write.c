/* config_write.c - the case as text: the resolved configuration as an INI file that reads
 * back to the same struct config (reals in their shortest exact form, real_text.h; the keys
 * that kept their default marked), and the key table as plain text and as the Markdown of
 * docs/case-keys.md. */
#include "case/config_internal.h"

#include <string.h>

void config_print_keys_markdown(FILE *f)
{
	char def[256], range[256];

	fprintf(f, "| section | key | type | unit | default | allowed | meaning |\n"
		   "|---|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < NKEYS + NPKEYS; i++) {
		const struct key *k = i < NKEYS ? &config_keys[i] : &config_pipeline_keys[i - NKEYS];

		key_default_text(k, def, sizeof def);
		key_range_text(k, range, sizeof range);
		fprintf(f, "| %s | `%s` | %s | %s | %s | ", k->section, k->name, config_kind_names[k->kind],
			k->unit, def);
		for (const char *c = range; *c; c++) /* a '|' would end the markdown cell */
			fputs(*c == '|' ? "\\|" : (char[2]){*c, 0}, f);
		fprintf(f, " | %s |\n", k->meaning);
	}
}

void config_print_keys(FILE *f)
{
	static const char *const head[5] = { "key", "type", "unit", "default", "allowed" };
	char col[5][256];
	int w[5];

	for (int j = 0; j < 5; j++)
		w[j] = (int)strlen(head[j]);
	for (int pass = 0; pass < 2; pass++) {
		if (pass)
			fprintf(f, "%-*s  %-*s  %-*s  %-*s  %-*s  meaning\n", w[0], head[0], w[1],
				head[1], w[2], head[2], w[3], head[3], w[4], head[4]);
		for (size_t i = 0; i < NKEYS + NPKEYS; i++) {
			const struct key *k = i < NKEYS ? &config_keys[i] : &config_pipeline_keys[i - NKEYS];

			snprintf(col[0], sizeof col[0], "%s.%s", k->section, k->name);
			snprintf(col[1], sizeof col[1], "%s", config_kind_names[k->kind]);
			snprintf(col[2], sizeof col[2], "%s", k->unit);
			key_default_text(k, col[3], sizeof col[3]);
			key_range_text(k, col[4], sizeof col[4]);
			for (int j = 0; j < 5 && !pass; j++)
				if ((int)strlen(col[j]) > w[j])
					w[j] = (int)strlen(col[j]);
			if (pass)
				fprintf(f, "%-*s  %-*s  %-*s  %-*s  %-*s  %s\n", w[0], col[0],
					w[1], col[1], w[2], col[2], w[3], col[3], w[4], col[4],
					k->meaning);
		}
	}
}

void config_write(const struct config *c, FILE *f)
{
	const char *section = "";
	char value[128];

	fprintf(f, "; mpsflow: resolved configuration of case '%s'\n", c->name);
	fprintf(f, "; \"; default\" marks the keys that kept their default value\n");
	for (size_t i = 0; i < NKEYS; i++) {
		const struct key *k = &config_keys[i];

		if (strcmp(k->section, section) != 0)
			fprintf(f, "\n[%s]\n", section = k->section);
		key_format(k, c, value, sizeof value);
		if (k->offset == offsetof(struct config, re)) { /* derived from u, which is written */
			fprintf(f, "; %s = %s (U D / nu)\n", k->name, value);
			continue;
		}
		fprintf(f, "%s = %s", k->name, value);
		if (c->origin[i] == 0 && k->def)
			fprintf(f, " ; default");
		else if (c->origin[i] == 0)
			fprintf(f, " ; default: %s", k->def_note);
		fputc('\n', f);
	}
	pipelines_write(c, f);
}
