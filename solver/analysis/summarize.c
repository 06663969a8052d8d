/* summarize.c - force statistics into summary.json (see summarize.h, docs/statistics.md). */
#include "analysis/summarize.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case/config.h"
#include "io/io.h"
#include "analysis/stats.h"
#include "io/summary.h"
#include "analysis/wake.h"
#include "physics/domain.h"

static const char *const stats_keys[] = {
	"regime", "stats_flags", "stats_note", "avg_start_over_d_u", "avg_end_over_d_u",
	"n_periods", "cd_mean", "cd_first_half", "cd_second_half", "cd_pressure_mean",
	"cd_viscous_mean", "cl_rms", "cl_rms_filtered", "cl_filter_cutoff_f_d_over_u",
	"st_zero_crossing", "st_welch", "shedding_start_over_d_u", "transient_end_over_d_u",
	"transient_mser_over_d_u", "stationary_start_over_d_u", "cd_slope_per_d_u",
	"cl_rms_last_10_d_u", "cl_rms_last_10_d_u_filtered", "recirculation_length_over_d",
	"cp_mean_face_a", "cp_mean_face_b",
	"cp_mean_face_c", "cp_mean_face_d", "cp_reference_pa", "n_fluid_mean", "n_particles",
	NULL};

/* The mean of diagnostics.csv's n_fluid over the rows with t0 <= time_s <= t1 (s): refined
 * zones make the count move with the splits and merges. MPS_ERR_INPUT when the file, its
 * columns or such rows are missing. */
static enum mps_status mean_fluid(const char *dir, double t0, double t1, double *mean)
{
	char path[4096], line[4096];
	snprintf(path, sizeof path, "%s/diagnostics.csv", dir);
	FILE *f = fopen(path, "r");
	if (!f)
		return MPS_ERR_INPUT;
	int ct = -1, cn = -1;
	if (fgets(line, sizeof line, f)) {
		int k = 0;
		for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), k++) {
			if (!strcmp(tok, "time_s"))
				ct = k;
			else if (!strcmp(tok, "n_fluid"))
				cn = k;
		}
	}
	double sum = 0.0;
	long rows = 0;
	while (ct >= 0 && cn >= 0 && fgets(line, sizeof line, f)) {
		double t = NAN, n = NAN;
		int k = 0;
		for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), k++) {
			if (k == ct)
				t = strtod(tok, NULL);
			else if (k == cn)
				n = strtod(tok, NULL);
		}
		if (t >= t0 && t <= t1 && isfinite(n))
			sum += n, rows++;
	}
	fclose(f);
	if (rows == 0)
		return MPS_ERR_INPUT;
	*mean = sum / (double)rows;
	return MPS_OK;
}

static enum mps_status write_spectrum(const char *dir, const struct stats_spectrum *sp,
				      struct report *r)
{
	char path[4096];
	snprintf(path, sizeof path, "%s/lift_spectrum.csv", dir);
	size_t cap = 64 + 48 * sp->n, len = 0;
	char *buf = malloc(cap);
	if (!buf)
		return MPS_ERR_SYSTEM;
	len += (size_t)snprintf(buf, cap, "f_d_over_u,psd_cl2_per_f\n");
	for (size_t k = 0; k < sp->n; k++)
		len += (size_t)snprintf(buf + len, cap - len, "%.9e,%.9e\n", sp->frequency[k],
					sp->psd[k]);
	enum mps_status rc = io_write_text_atomic(path, buf, len, r);
	free(buf);
	return rc;
}

enum mps_status summarize_run(const char *dir, FILE *out, struct report *rep)
{
	char path[4096];
	struct config c;
	config_defaults(&c);
	snprintf(path, sizeof path, "%s/config.ini", dir);
	enum mps_status rc = config_load(&c, path, rep);
	if (rc == MPS_OK)
		rc = config_finish(&c, rep);
	if (rc != MPS_OK)
		return rc;
	struct force_series fs = {0};
	snprintf(path, sizeof path, "%s/forces.csv", dir);
	if ((rc = stats_read_forces(path, &fs, rep)) != MPS_OK)
		return rc;
	struct force_stats st;
	memset(&st, 0, sizeof st);
	rc = stats_analyse(&fs, c.d / c.u, NAN, &st);
	force_series_free(&fs);
	if (rc != MPS_OK) {
		report_fail(rep, rc, "%s: %s", path, st.note);
		force_stats_free(&st);
		return rc;
	}
	if (st.spectrum.n && (rc = write_spectrum(dir, &st.spectrum, rep)) != MPS_OK) {
		force_stats_free(&st);
		return rc;
	}
	if (!st.spectrum.n) { /* steady: a spectrum left by an earlier summary is stale */
		snprintf(path, sizeof path, "%s/lift_spectrum.csv", dir);
		if (remove(path) != 0 && errno != ENOENT)
			report_note(rep, "%s: cannot remove the stale spectrum: %s", path,
				    strerror(errno));
	}
	struct summary j;
	snprintf(path, sizeof path, "%s/summary.json", dir);
	if ((rc = summary_load(&j, path, stats_keys)) != MPS_OK) {
		force_stats_free(&st);
		return rc;
	}
	summary_str(&j, "regime", stats_regime_name(st.regime));
	summary_int(&j, "stats_flags", st.flags);
	summary_str(&j, "stats_note", st.note);
	summary_num(&j, "avg_start_over_d_u", st.avg_start_over_d_u);
	summary_num(&j, "avg_end_over_d_u", st.avg_end_over_d_u);
	summary_int(&j, "n_periods", (long long)st.n_periods);
	summary_num(&j, "cd_mean", st.cd_mean);
	summary_num(&j, "cd_first_half", st.cd_first_half);
	summary_num(&j, "cd_second_half", st.cd_second_half);
	summary_num(&j, "cd_pressure_mean", st.cd_pressure_mean);
	summary_num(&j, "cd_viscous_mean", st.cd_viscous_mean);
	summary_num(&j, "cl_rms", st.cl_rms);
	summary_num(&j, "cl_rms_filtered", st.cl_rms_filtered);
	summary_num(&j, "cl_filter_cutoff_f_d_over_u", st.filter_cutoff);
	summary_num(&j, "st_zero_crossing", st.st_zero_crossing);
	summary_num(&j, "st_welch", st.st_welch);
	summary_num(&j, "shedding_start_over_d_u", st.shedding_start_over_d_u);
	summary_num(&j, "transient_end_over_d_u", st.transient_end_over_d_u);
	summary_num(&j, "transient_mser_over_d_u", st.transient_mser_over_d_u);
	summary_num(&j, "stationary_start_over_d_u", st.stationary_start_over_d_u);
	summary_num(&j, "cd_slope_per_d_u", st.cd_slope_per_d_u);
	summary_num(&j, "cl_rms_last_10_d_u", st.cl_rms_last_10_d_u);
	summary_num(&j, "cl_rms_last_10_d_u_filtered", st.cl_rms_last_10_d_u_filtered);
	/* the particles over the averaging window: the fluid's mean (diagnostics.csv) and the
	 * walls' fixed count (the case's layout) */
	double nf = 0.0;
	const double du = c.d / c.u;
	struct domain dom;
	struct report quiet = report_to(NULL);
	if (isfinite(st.avg_start_over_d_u) &&
	    mean_fluid(dir, st.avg_start_over_d_u * du, st.avg_end_over_d_u * du, &nf) == MPS_OK &&
	    domain_init(&dom, &c, &quiet) == MPS_OK) {
		summary_num(&j, "n_fluid_mean", nf);
		summary_num(&j, "n_particles", nf + (double)(dom.geo.n_wall1 + dom.geo.n_dummy));
		domain_free(&dom);
	}
	struct wake_stats w;
	if (c.body != MPS_BODY_NONE &&
	    wake_read(dir, (c.means_x_min - c.centre_x) / c.d, 0.5 * c.rho * c.u * c.u, &w, rep) ==
		    MPS_OK) {
		summary_num(&j, "recirculation_length_over_d", w.recirculation_over_d);
		static const char *const face_keys[4] = {"cp_mean_face_a", "cp_mean_face_b",
							 "cp_mean_face_c", "cp_mean_face_d"};
		for (int k = 0; k < 4; k++)
			summary_num(&j, face_keys[k], w.cp_face[k]);
		summary_num(&j, "cp_reference_pa", w.p_ref);
		if (out)
			fprintf(out, "%s: time means: L/D %.4g; mean Cp by face A %.4g, B %.4g, C %.4g, "
				     "D %.4g\n",
				dir, w.recirculation_over_d, w.cp_face[0], w.cp_face[1], w.cp_face[2],
				w.cp_face[3]);
	}
	if (out)
		fprintf(out, "%s: %s; window %.4g-%.4g D/U (%zu periods): Cd %.5g (halves %.5g, %.5g; "
			     "pressure %.5g, viscous %.5g), Cl rms %.4g (filtered %.4g), St %.5g "
			     "(zero crossings) / %.5g (Welch)%s%s\n",
			dir, stats_regime_name(st.regime), st.avg_start_over_d_u, st.avg_end_over_d_u,
			st.n_periods, st.cd_mean, st.cd_first_half, st.cd_second_half,
			st.cd_pressure_mean, st.cd_viscous_mean, st.cl_rms, st.cl_rms_filtered,
			st.st_zero_crossing, st.st_welch, st.note[0] ? "; " : "", st.note);
	force_stats_free(&st);
	return summary_write(&j, path, rep);
}
