/* summary.h - summary.json: one flat JSON object, keys with units in their names
 * (docs/outputs.md). Later issues add keys to the same object. */
#ifndef MPS_SUMMARY_H
#define MPS_SUMMARY_H

#include <stddef.h>
#include "base/report.h"
#include "base/status.h"

struct summary {
	char *buf;
	size_t len, cap;
	int n;
};

void summary_init(struct summary *j);
void summary_str(struct summary *j, const char *key, const char *value);
void summary_num(struct summary *j, const char *key, double value);
void summary_int(struct summary *j, const char *key, long long value);
/* A value already formatted as JSON (number, string with quotes, null). */
void summary_raw(struct summary *j, const char *key, const char *json_value);
/* Start j from the object in path (written by summary_write: one key per line), leaving out
 * the keys listed in drop (NULL-terminated); a missing file starts empty. */
enum mps_status summary_load(struct summary *j, const char *path,
			     const char *const *drop) MPS_MUST_CHECK;
/* Close the object: its text and length (NULL when out of memory); summary_free frees it. */
const char *summary_close(struct summary *j, size_t *len);
void summary_free(struct summary *j);
/* Close the object and write it atomically; frees the buffer. */
enum mps_status summary_write(struct summary *j, const char *path,
			      struct report *r) MPS_MUST_CHECK;

#endif
