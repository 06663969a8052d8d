/* wake.c - recirculation length and face pressure from the means files (see wake.h). */
#include "analysis/wake.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double wake_recirculation_length(const double *x, const double *u, size_t n, double x_rear)
{
	size_t kmin = n;
	for (size_t k = 0; k < n; k++)
		if (x[k] > x_rear && !isnan(u[k]) && (kmin == n || u[k] < u[kmin]))
			kmin = k;
	if (kmin == n)
		return (double)NAN;
	if (u[kmin] >= 0.0)
		return 0.0;
	size_t prev = kmin;
	for (size_t k = kmin + 1; k < n; k++) {
		if (isnan(u[k]))
			continue;
		if (u[k] >= 0.0)
			return x[prev] + (x[k] - x[prev]) * (-u[prev]) / (u[k] - u[prev]) - x_rear;
		prev = k;
	}
	return (double)NAN;
}

/* Split a CSV line in place into at most max fields; returns the count. */
static size_t split(char *line, char **f, size_t max)
{
	size_t n = 0;
	for (char *s = line; n < max;) {
		f[n++] = s;
		char *c = strchr(s, ',');
		if (!c)
			break;
		*c = '\0', s = c + 1;
	}
	return n;
}

static int number(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	return end != s && (*end == '\0' || *end == '\n' || *end == '\r') && errno != ERANGE;
}

/* Read a '#'-commented CSV whose header is `header`; call row() for each data line. */
static enum mps_status read_csv(const char *path, const char *header, size_t nfields,
				int (*row)(char **f, void *ctx), void *ctx, struct report *rep)
{
	FILE *fp = fopen(path, "r");
	if (!fp)
		return report_fail(rep, MPS_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
	char *line = NULL, *f[16];
	size_t cap = 0;
	long lineno = 0;
	int seen_header = 0;
	enum mps_status rc = MPS_OK;
	ssize_t len;
	while ((len = getline(&line, &cap, fp)) >= 0) {
		lineno++;
		while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r'))
			line[--len] = '\0';
		if (line[0] == '#' || len == 0)
			continue;
		if (!seen_header) {
			if (strcmp(line, header) != 0) {
				rc = report_fail(rep, MPS_ERR_INPUT, "%s:%ld: header is not '%s'", path,
						 lineno, header);
				break;
			}
			seen_header = 1;
			continue;
		}
		if (split(line, f, 16) != nfields || !row(f, ctx)) {
			rc = report_fail(rep, MPS_ERR_INPUT, "%s:%ld: expected %zu numeric fields", path,
					 lineno, nfields);
			break;
		}
	}
	free(line);
	fclose(fp);
	return rc;
}

struct line_ctx {
	double *x, *u, *p;
	size_t n, cap;
};

static int centreline_row(char **f, void *ctx)
{
	struct line_ctx *c = ctx;
	double x, u, pr;
	if (!number(f[1], &x) || !number(f[2], &u) || !number(f[4], &pr))
		return 0;
	if (c->n == c->cap) {
		size_t cap = c->cap ? 2 * c->cap : 256;
		double *nx = realloc(c->x, cap * sizeof *nx);
		if (!nx)
			return 0;
		c->x = nx;
		double *nu = realloc(c->u, cap * sizeof *nu);
		if (!nu)
			return 0;
		c->u = nu;
		double *np = realloc(c->p, cap * sizeof *np);
		if (!np)
			return 0;
		c->p = np, c->cap = cap;
	}
	c->x[c->n] = x, c->u[c->n] = u, c->p[c->n] = pr, c->n++;
	return 1;
}

struct face_ctx {
	double sum[4];
	long count[4];
	double p_ref, q;
};

static int surface_row(char **f, void *ctx)
{
	struct face_ctx *c = ctx;
	double arc, pm, cp_out;
	if (strlen(f[3]) != 1 || f[3][0] < 'A' || f[3][0] > 'D' || !number(f[4], &arc) ||
	    !number(f[5], &pm) || !number(f[6], &cp_out)) /* strtod reads "nan" */
		return 0;
	const double cp = (pm - c->p_ref) / c->q;
	int face = f[3][0] - 'A';
	if (arc - floor(arc) < 1e-9 || isnan(cp)) /* the corner; no samples */
		return 1;
	c->sum[face] += cp, c->count[face]++;
	return 1;
}

enum mps_status wake_read(const char *dir, double x_min_over_d, double q, struct wake_stats *out,
			  struct report *rep)
{
	char path[4096];
	out->recirculation_over_d = out->p_ref = (double)NAN;
	for (int k = 0; k < 4; k++)
		out->cp_face[k] = (double)NAN;
	struct line_ctx lc = {0};
	snprintf(path, sizeof path, "%s/centreline.csv", dir);
	enum mps_status rc =
		read_csv(path, "x_m,x_over_d,u_mean_over_u,v_mean_over_u,p_mean_pa,samples", 6,
			 centreline_row, &lc, rep);
	if (rc == MPS_OK) {
		out->recirculation_over_d = wake_recirculation_length(lc.x, lc.u, lc.n, 0.5);
		double sum = 0.0;
		long m = 0;
		for (size_t k = 0; k < lc.n; k++)
			if (lc.x[k] >= x_min_over_d + 1.0 && lc.x[k] <= x_min_over_d + 2.0 &&
			    !isnan(lc.p[k]))
				sum += lc.p[k], m++;
		out->p_ref = m ? sum / (double)m : (double)NAN;
	}
	free(lc.x), free(lc.u), free(lc.p);
	if (rc != MPS_OK)
		return rc;
	struct face_ctx fc = {{0}, {0}, out->p_ref, q};
	snprintf(path, sizeof path, "%s/surface_pressure.csv", dir);
	rc = read_csv(path, "id,x_m,y_m,face,arc_over_d,p_mean_pa,cp_mean,samples", 8,
		      surface_row, &fc, rep);
	for (int k = 0; k < 4 && rc == MPS_OK; k++)
		out->cp_face[k] = fc.count[k] ? fc.sum[k] / (double)fc.count[k] : (double)NAN;
	return rc;
}
