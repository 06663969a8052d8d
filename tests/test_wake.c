/* test_wake.c - recirculation length and face pressure from the means files (solver/wake.c).
 *
 * (a) wake_recirculation_length against analytic centreline profiles:
 *     - u = x - x0 (linear): linear interpolation finds x0 - x_rear to round-off;
 *     - u = 1 - 2 exp(-(x - x_rear)/a): the crossing is a ln 2; sampled every h the linear
 *       interpolation error is at most h^2 max|u''| / (8 |u'|) at the root = h^2 / (8 a),
 *       which is the tolerance (h = 0.05, a = 1.2: 2.6e-4);
 *     - samples at or ahead of x_rear and NaN samples are skipped; a thin layer of u > 0
 *       against the face (ahead of the minimum) is not the crossing; no reversed flow gives
 *       0; a bubble that reaches past the last sample gives NaN.
 * (b) wake_read on files written here in the solver's formats: L/D from centreline.csv, the
 *     upstream reference pressure (centreline probes 1-2 D from the grid's upstream edge),
 *     and face means of (p - p_ref)/q that leave out each face's corner (given an outlying
 *     value so that taking it would fail) and NaN samples; a wrong header is MPS_ERR_INPUT. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "unit.h"
#include "analysis/wake.h"

static void test_profiles(void)
{
	enum { N = 200 };
	double x[N], u[N];
	const double h = 0.05, x_rear = 0.5;
	for (int k = 0; k < N; k++) {
		x[k] = -2.0 + h * k;
		u[k] = x[k] - 3.123;
	}
	double L = wake_recirculation_length(x, u, N, x_rear);
	CHECK(fabs(L - (3.123 - x_rear)) < 1e-12, "linear profile: L %.15g, expected %.15g", L,
	      3.123 - x_rear);

	const double a = 1.2;
	for (int k = 0; k < N; k++)
		u[k] = x[k] > x_rear ? 1.0 - 2.0 * exp(-(x[k] - x_rear) / a) : (double)NAN;
	L = wake_recirculation_length(x, u, N, x_rear);
	const double tol = h * h / (8.0 * a);
	CHECK(fabs(L - a * log(2.0)) <= tol, "exponential profile: L %.9g, expected %.9g +/- %.2g",
	      L, a * log(2.0), tol);

	/* NaN probes inside the bubble are skipped; the answer moves by at most the gap */
	for (int k = 0; k < N; k++)
		if (x[k] > 0.9 && x[k] < 1.0)
			u[k] = (double)NAN;
	double L2 = wake_recirculation_length(x, u, N, x_rear);
	CHECK(fabs(L2 - L) < 1e-12, "NaN samples inside the bubble: %.15g vs %.15g", L2, L);

	/* a thin layer of u > 0 against the rear face (a secondary eddy) is not the bubble's end */
	for (int k = 0; k < N; k++)
		u[k] = x[k] > x_rear ? 1.0 - 2.0 * exp(-(x[k] - x_rear) / a) : (double)NAN;
	u[51] = 0.05, u[52] = 0.02; /* x = 0.55, 0.6 */
	L2 = wake_recirculation_length(x, u, N, x_rear);
	CHECK(fabs(L2 - L) < 1e-12, "secondary eddy at the face: %.15g vs %.15g", L2, L);
	L = L2;

	for (int k = 0; k < N; k++)
		u[k] = 0.3;
	L = wake_recirculation_length(x, u, N, x_rear);
	CHECK(L == 0.0, "no reversed flow: L %g, expected 0", L);

	for (int k = 0; k < N; k++)
		u[k] = x[k] > x_rear ? -0.1 : 1.0;
	L = wake_recirculation_length(x, u, N, x_rear);
	CHECK(isnan(L), "bubble past the line: L %g, expected NaN", L);
	CHECK(isnan(wake_recirculation_length(x, u, 0, x_rear)), "no samples: NaN");
}

static void write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (!f || fputs(text, f) < 0 || fclose(f) != 0) {
		perror(path);
		exit(2);
	}
}

static void test_read(void)
{
	char dir[] = "/tmp/test_wake_XXXXXX", path[256];
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		exit(2);
	}
	snprintf(path, sizeof path, "%s/centreline.csv", dir);
	write_file(path, "# comment\n"
			 "x_m,x_over_d,u_mean_over_u,v_mean_over_u,p_mean_pa,samples\n"
			 "0.0,-3.0,0.9,0,1000,9\n"
			 "0.1,-1.0,0.5,0,3.0,9\n"
			 "0.15,-0.5,0.4,0,5.0,9\n"
			 "0.2,0.4,nan,0,nan,0\n"
			 "0.3,0.6,-0.2,0,0,9\n"
			 "0.4,1.6,-0.4,0,0,9\n"
			 "0.5,2.6,0.6,0,0,9\n"
			 "0.6,3.6,1.0,0,0,9\n");
	/* faces: corner first (arc = face index), then two particles; corners are outliers.
	 * p_ref = mean p of the centreline at x/D in [-1, 0] (x_min/D = -2) = 4, q = 2, so
	 * cp = (p - 4)/2; the file's own cp_mean column (0 here) is not used */
	snprintf(path, sizeof path, "%s/surface_pressure.csv", dir);
	write_file(path, "# comment\n"
			 "id,x_m,y_m,face,arc_over_d,p_mean_pa,cp_mean,samples\n"
			 "1,0,0,A,0,1000,0,5\n"
			 "2,0,0,A,0.25,6.0,0,5\n"
			 "3,0,0,A,0.5,5.0,0,5\n"
			 "4,0,0,B,1,1000,0,5\n"
			 "5,0,0,B,1.5,1.5,0,5\n"
			 "6,0,0,B,1.75,nan,nan,0\n"
			 "7,0,0,C,2,1000,0,5\n"
			 "8,0,0,C,2.5,2.5,0,5\n"
			 "9,0,0,C,2.75,3.5,0,5\n"
			 "10,0,0,D,3,1000,0,5\n"
			 "11,0,0,D,3.5,2.0,0,5\n");
	struct wake_stats w;
	enum mps_status rc = wake_read(dir, -2.0, 2.0, &w, &(struct report){.sink = stderr});
	CHECK(rc == MPS_OK, "wake_read: status %d", rc);
	/* crossing between x/D 1.6 (-0.4) and 2.6 (0.6): 2.0, so L/D = 1.5 */
	CHECK(fabs(w.recirculation_over_d - 1.5) < 1e-12, "L/D %.15g, expected 1.5",
	      w.recirculation_over_d);
	CHECK(fabs(w.p_ref - 4.0) < 1e-12, "p_ref %.15g, expected 4", w.p_ref);
	const double want[4] = {0.75, -1.25, -0.5, -1.0};
	for (int k = 0; k < 4; k++)
		CHECK(fabs(w.cp_face[k] - want[k]) < 1e-12, "face %c: Cp %.15g, expected %.15g",
		      'A' + k, w.cp_face[k], want[k]);

	write_file(path, "id,x,y\n1,2,3\n");
	CHECK(wake_read(dir, -2.0, 2.0, &w, NULL) == MPS_ERR_INPUT, "a wrong header is an input error");
	struct report quiet = report_to(NULL);
	CHECK(wake_read(dir, -2.0, 2.0, &w, &quiet) == MPS_ERR_INPUT && quiet.count == 1 &&
		      strstr(quiet.last, "surface_pressure.csv:1: header is not 'id,"),
	      "reported once, naming file and line: %s", quiet.last);
	unlink(path);
	snprintf(path, sizeof path, "%s/centreline.csv", dir);
	unlink(path);
	rmdir(dir);
}

int main(void)
{
	test_profiles();
	test_read();
	return unit_report();
}
