/* config_internal.h - what the files of case/ share behind config.h: the key table's row
 * type and the table itself (keys.c), one value's parsing, range check and text
 * (values.c), and the [catalyst.NAME] sections' entry points for the parser, the checks
 * and the writer (pipelines.c). Not for use outside case/. */
#ifndef MPS_CONFIG_INTERNAL_H
#define MPS_CONFIG_INTERNAL_H

#include <stddef.h>
#include <stdio.h>

#include "base/report.h"
#include "case/config.h"

enum key_kind { K_REAL, K_INT, K_LONG, K_ULONG, K_BOOL, K_WORD, K_STRING };

enum { B_LO = 1, B_LO_OPEN = 2, B_HI = 4, B_HI_OPEN = 8 }; /* struct key.bounds */

/* One row of the key table. */
struct key {
	const char *section, *name;
	enum key_kind kind;
	size_t offset, size;          /* of the member in struct config */
	const char *unit;             /* "-" = dimensionless */
	const char *def;              /* default as case text; NULL = derived in config_finish */
	const char *def_note;         /* shown beside def, or the rule of a derived default */
	double lo, hi;                /* bounds of numbers, used as flagged in bounds */
	unsigned bounds;
	int whole;                    /* a real that must be a whole number */
	const char *const *words;     /* K_WORD: the choices, index = enum value, NULL-terminated */
	const char *note;             /* cross-key part of the allowed range (config_finish) */
	const char *meaning;
};

/* ---- keys.c: the table ---- */

#define NKEYS ((size_t)MPS_CONFIG_NKEYS)
#define NPKEYS ((size_t)2)
extern const struct key config_keys[]; /* NKEYS rows; origin[] of struct config follows them */
/* The keys of a [catalyst.NAME] section, for the printed tables (parsed by
 * pipeline_assign): [0] script, [1] interval. */
extern const struct key config_pipeline_keys[]; /* NPKEYS rows */
extern const char *const config_kind_names[]; /* by enum key_kind */

/* Index of section.name in the table, -1 if there is none. */
int key_find(const char *section, const char *name);
/* Index of the key of the member at offset (every member of the table has one). */
int key_at(size_t offset);
/* s[0, len) names a section: one of the table's or a [catalyst.NAME]. */
int key_section_known(const char *s, size_t len);
/* "[case] [geometry] ... [catalyst.NAME]" appended to buf. */
void key_list_sections(char *buf, size_t n);

/* ---- values.c: one value ---- */

/* Append printf-style text to the string in buf (n bytes), truncating. */
void config_cat(char *buf, size_t n, const char *fmt, ...) MPS_PRINTF(3, 4);
/* A character of a name (case.name): letters, digits, _ . + - */
int config_name_char(int ch);
/* A decimal number, all of s: no hex, inf, nan or trailing text; 0 or -1 with *why. */
int config_parse_real(const char *s, double *v, const char **why);

/* v within k's bounds (else *why = "out of range"). */
int key_in_bounds(const struct key *k, double v, const char **why);
/* Parse text s as the value of key k, check its range and store it in c; 0 or -1, *why. */
int key_store(const struct key *k, const char *s, struct config *c, const char **why);
/* The value of k in c as case text (reals in their shortest exact form). */
void key_format(const struct key *k, const struct config *c, char *buf, size_t n);
/* A value already in c (set in memory, or derived) within its range. */
int key_valid(const struct key *k, const struct config *c, const char **why);
/* The allowed range of k, its cross-key note included. */
void key_range_text(const struct key *k, char *buf, size_t n);
/* The range followed by the unit, as in "(allowed: ...)". */
void key_allowed_text(const struct key *k, char *buf, size_t n);
/* The default, or its rule, as the printed tables show it. */
void key_default_text(const struct key *k, char *buf, size_t n);

/* ---- pipelines.c: [catalyst.NAME] sections ---- */

/* "catalyst.NAME" (s[0, len)) with a valid NAME. */
int pipeline_section(const char *s, size_t len);
/* --set catalyst.NAME.KEY=VALUE, which reaches the parser as section "catalyst", key
 * "NAME.KEY". */
int pipeline_is_override(const char *section, const char *name);
/* A [catalyst.NAME] header (name[0, len)) at line; on failure the message, without its
 * FILE:LINE prefix, in out. */
int pipeline_open(struct config *c, const char *name, size_t len, int line, char *out,
		  size_t n);
/* One key of a pipeline from line origin (> 0) or --set (origin < 0); as pipeline_open. */
int pipeline_assign(struct config *c, const char *section, const char *name,
		    const char *value, int origin, char *out, size_t n);
/* Pipeline intervals defaulted and scripts resolved and checked (part of config_finish;
 * file names the case in messages). */
enum mps_status pipelines_finish(struct config *c, const char *file,
				 struct report *rep) MPS_MUST_CHECK;
/* The [catalyst.NAME] sections of the resolved configuration. */
void pipelines_write(const struct config *c, FILE *f);

#endif
