/* diagnostics.c - the per-step CSV series: diagnostics.csv rows, and opening a series for
 * appending (diagnostics.csv, forces.csv). */
#include "io/diagnostics.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "io/io.h"

const char diagnostics_header[] =
	"step,time_s,n_fluid,n_ghost,n_unknowns,nd_dev_mean,nd_dev_max,low_density,"
	"div_max_per_s,cfl,u_mean_m_s,p_mean_pa,ppe_iterations,ppe_residual,ppe_converged,collisions,escapes,"
	"refills,t_neighbours_s,t_predict_s,t_collision_s,t_density_s,t_assemble_s,"
	"t_solve_s,t_correct_s,t_boundary_s\n";

enum mps_status series_open(const char *path, const char *header, long keep_until_step,
			    FILE **out, struct report *r)
{
	*out = NULL;
	if (keep_until_step >= 0) {
		FILE *in = fopen(path, "r");
		size_t cap = 1 << 20, len = 0;
		char *buf = malloc(cap), line[1024];
		if (!buf) {
			if (in)
				fclose(in);
			return report_fail(r, MPS_ERR_SYSTEM, "%s: out of memory", path);
		}
		len = (size_t)snprintf(buf, cap, "%s", header);
		while (in && fgets(line, sizeof line, in)) {
			char *end;
			long st = strtol(line, &end, 10);
			if (end == line || *end != ',' || st > keep_until_step)
				continue;
			size_t n = strlen(line);
			if (len + n + 1 > cap) {
				char *nb = realloc(buf, cap *= 2);
				if (!nb) {
					free(buf), fclose(in);
					return report_fail(r, MPS_ERR_SYSTEM, "%s: out of memory", path);
				}
				buf = nb;
			}
			memcpy(buf + len, line, n + 1);
			len += n;
		}
		if (in)
			fclose(in);
		enum mps_status rc = io_write_text_atomic(path, buf, len, r);
		free(buf);
		if (rc != MPS_OK)
			return rc;
		*out = fopen(path, "a");
	} else {
		*out = fopen(path, "w");
		if (*out && fputs(header, *out) < 0) {
			int e = errno;
			fclose(*out);
			*out = NULL;
			return report_fail(r, MPS_ERR_SYSTEM, "%s: cannot write: %s", path,
					   strerror(e));
		}
	}
	if (!*out)
		return report_fail(r, MPS_ERR_SYSTEM, "%s: cannot open: %s", path, strerror(errno));
	return MPS_OK;
}

void diagnostics_row(FILE *f, const struct sim *s)
{
	const struct sim_diag *d = &s->diag;
	fprintf(f,
		"%ld,%.10g,%zu,%zu,%zu,%.6e,%.6e,%zu,%.6e,%.6g,%.9e,%.6e,%d,%.3e,%d,%zu,%zu,%zu,"
		"%.3e,%.3e,%.3e,%.3e,%.3e,%.3e,%.3e,%.3e\n",
		s->counters.step, sim_time(s), d->n_fluid, d->n_ghost, d->n_unknowns, d->nd_dev_mean,
		d->nd_dev_max, d->low_density, d->div_max, d->cfl, d->u_mean, d->p_mean,
		d->ppe_iterations,
		d->ppe_residual, d->ppe_converged, d->collisions, d->escapes, d->refills,
		d->t_neighbours, d->t_predict, d->t_collision, d->t_density, d->t_assemble,
		d->t_solve, d->t_correct, d->t_boundary);
}

const char forces_header[] =
	"step,time_s,cd,cl,cd_pressure,cd_viscous,cl_pressure,cl_viscous,fx_n_per_m,fy_n_per_m\n";

void forces_row(FILE *f, long step, double time_s, const struct forces *fo)
{
	fprintf(f, "%ld,%.10g,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e\n", step, time_s, fo->cd,
		fo->cl, fo->cd_p, fo->cd_v, fo->cl_p, fo->cl_v, fo->fx_p + fo->fx_v, fo->fy_p + fo->fy_v);
}
