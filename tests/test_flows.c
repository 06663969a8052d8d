/* test_flows.c - analytic flows through the whole time step.
 *
 * Poiseuille: periodic in x, no-slip walls at the W1 rows y = 0 and H, driven by a body
 * force g. The steady profile is u(y) = g y (H - y) / (2 nu). Run for 0.8 H^2/nu (the slowest
 * mode has decayed to exp(-0.8 pi^2) = 4e-4 of its start); the mean u of each fluid row must
 * lie within 2 % of u_max of the parabola (docs/method.md section 8, test 6).
 *
 * Taylor-Green: u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky) in a periodic box of side L,
 * k = 2 pi/L. The kinetic energy decays as exp(-4 nu k^2 t); the rate fitted by least
 * squares to ln KE over half the e-folding time of KE must be within 5 % of 4 nu k^2
 * (docs/method.md section 8, test 7). At U L/nu = 10, where the decay is viscous and the test
 * checks viscosity, projection and the periodic machinery. At U L/nu = 100 (docs/method.md
 * section 8, test 7) the fitted decay rate is 15.6-42.4 % too high at 100-25 particles across
 * L, an error of the projection falling like dx^0.75 (docs/validation.md records it). The
 * PPE remedies of docs/method.md 6.7 do not move it much; the corrected divergence with the
 * corrected gradient does: at 50 particles across L the fitted rate (every step, to t = 6 s,
 * a tenth of the KE e-folding time) must be within 5 % of exact, the aim of the stability
 * record (docs/stability.md, "Consistency remedies": +4.2 % with every snapshot's fit there;
 * today's scheme, +24.5 %, is printed beside it, not gated). None of the PPE remedies alone
 * reaches 12 % on today's scheme; the best, the higher-order source (+20.7 % in the record's
 * snapshot fit, +20.3 % in this every-step fit), is held to 21.5 % as a regression bound.
 *
 * Uniform flow on a lattice perturbed by 0.1 dx in a periodic box, for today's scheme and
 * each PPE remedy (mps.ppe_laplacian, mps.ppe_source, mps.ppe_ecs): (1) without the density
 * term (gamma = 0) every velocity stays (U, 0) to 1e-10 U over 10 steps: the source is a
 * difference of velocities and vanishes, whatever the matrix; (2) with gamma = 0.05 the
 * density term moves the particles, and the moving lattice's velocities minus U equal those
 * of the same lattice at rest to 1e-10 U (Galilean invariance: every remedy sees only
 * relative positions and velocities), while the lattice at rest moves by more than 1e-6 U
 * (the check is not empty). PPE tolerance 1e-12, so the two solves agree to far below the
 * bound (a solve at 1e-8 would leave ~1e-8 of the pressure's velocity, ~5e-12 U). */
#include <math.h>
#include <string.h>
#include <stdlib.h>

#include "physics/refine.h"
#include "physics/sim.h"
#include "test_support.h"
#include "unit.h"

/* Body-force Poiseuille flow between no-slip walls, periodic in x; with zone (NULL or
 * NULL-terminated settings) a refined island on top of the case. Returns the worst of the
 * row means of u (volume-weighted) against g y (H - y)/(2 nu), over u_max. */
static double poiseuille_run(const char *name, const char *const *zone)
{
	/* H = 0.1 m, 20 spacings; nu = 1e-4, g = 8e-5: u_max = g H^2/(8 nu) = 1e-3 m/s, Re = 1 */
	const char *sets[] = {"geometry.d=0.05", "geometry.d_over_dx=10", "geometry.length=0.08",
			      "geometry.height=0.1", "geometry.centre_x=0.04", "geometry.centre_y=0.05",
			      "geometry.x_boundary=periodic", "geometry.y_boundary=noslip_wall",
			      "flow.u=0.001", "flow.nu=1e-4", "flow.body_force_x=8e-5",
			      "flow.ramp_time=0", "time.t_end=80", NULL};
	const char *all[32];
	size_t n = 0;
	for (; sets[n]; n++)
		all[n] = sets[n];
	for (size_t k = 0; zone && zone[k] && n < 31; k++)
		all[n++] = zone[k];
	all[n] = NULL;
	struct config c;
	test_config(&c, all);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "%s sim_create: %s", name, rep.last);
	if (!s)
		return INFINITY;
	long steps = (long)ceil(c.t_end / s->dom.dt);
	enum mps_status rc = MPS_OK;
	size_t refined = 0;
	for (long k = 0; k < steps && rc == MPS_OK; k++) {
		rc = sim_step(s, &rep);
		refined += s->diag.splits + s->diag.merges;
	}
	CHECK(rc == MPS_OK, "%s step: %s", name, rep.last);
	const double H = s->dom.geo.y_wall_hi - s->dom.geo.y_wall_lo, dx = s->dom.geo.dx;
	const double umax = c.body_force_x * H * H / (8.0 * c.nu);
	size_t nrow = s->dom.geo.n_col;
	double *su = calloc(nrow, sizeof *su), *cnt = calloc(nrow, sizeof *cnt);
	for (size_t i = 0; i < s->p->count; i++) {
		if (s->p->type[i] != MPS_FLUID)
			continue;
		/* a fine particle to its parent's row (l/4 off it), weighted by its volume */
		long r = lround((s->p->y[i] - s->dom.geo.y_wall_lo) / dx) - 1;
		const double v = s->p->l[i] * s->p->l[i];
		if (r >= 0 && (size_t)r < nrow)
			su[r] += v * s->p->u[i], cnt[r] += v;
	}
	double worst = 0.0;
	for (size_t r = 0; r < nrow; r++) {
		double y = (double)(r + 1) * dx;
		double ua = c.body_force_x * y * (H - y) / (2.0 * c.nu);
		double e = cnt[r] > 0 ? fabs(su[r] / cnt[r] - ua) / umax : 1.0;
		worst = fmax(worst, e);
	}
	printf("%s: %ld steps, dt = %.4g s, max |<u>_row - u_exact| / u_max = %.3f %% (%zu "
	       "splits and merges)\n", name, steps, s->dom.dt, 100.0 * worst, refined);
	free(su), free(cnt);
	sim_destroy(&s);
	return worst;
}

static void poiseuille(void)
{
	double worst = poiseuille_run("poiseuille", NULL);
	CHECK(worst < 0.02, "poiseuille profile error %.3g %% of u_max", 100.0 * worst);
}

/* The same through a refined island (docs/method.md 10.7): D/dx = 20 in |x| < 0.35 D,
 * |y| < 0.5 D from the channel's centre (snapped: 4.5 coarse spacings from the upper wall,
 * 3.5 from the lower), the flow carrying particles through it (splits and merges). Within 2 %
 * of u_max, the acceptance (measured 0.33 %, 0.31 % before the fine search cells and the
 * stray pass; uniform at the same step 0.32 %). */
static void poiseuille_zone(void)
{
	const char *zone[] = {"resolution.levels=1", "resolution.transition_over_dx=3.1",
			      "resolution.zone1_x0_over_d=-0.35", "resolution.zone1_x1_over_d=0.35",
			      "resolution.zone1_y0_over_d=-0.5", "resolution.zone1_y1_over_d=0.5",
			      NULL};
	double worst = poiseuille_run("poiseuille through a refined island", zone);
	CHECK(worst < 0.02, "poiseuille through a refined island: %.3g %% of u_max", 100.0 * worst);
}

/* Sum of V |u|^2 / 2 over the fluid, V = l^2 each particle's volume per unit span. */
static double kinetic_energy(const struct sim *s)
{
	double ke = 0.0;
	for (size_t i = 0; i < s->p->count; i++)
		if (s->p->type[i] == MPS_FLUID)
			ke += 0.5 * s->p->l[i] * s->p->l[i] *
			      (s->p->u[i] * s->p->u[i] + s->p->v[i] * s->p->v[i]);
	return ke;
}

/* The Taylor-Green vortex of cases/taylor-green.ini with the settings sets (NULL-terminated):
 * the fitted decay rate of the kinetic energy (1/s) over the run, NAN if a step fails (its
 * message on stderr); the exact rate in *exact, the splits and merges summed in *refined. */
static double taylor_green_rate(const char *const *sets, double *exact, size_t *refined)
{
	struct config c;
	test_case_config(&c, "cases/taylor-green.ini", sets);
	const double k = 6.283185307179586 / c.length;
	*exact = 4.0 * c.nu * k * k;
	*refined = 0;
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	if (sim_create(&c, &s, &rep) != MPS_OK)
		return NAN;
	long steps = (long)ceil(c.t_end / s->dom.dt);
	double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
	enum mps_status rc = MPS_OK;
	for (long q = 0; q <= steps && rc == MPS_OK; q++) {
		double t = sim_time(s), y = log(kinetic_energy(s));
		sx += t, sy += y, sxx += t * t, sxy += t * y, n += 1;
		if (q < steps) {
			rc = sim_step(s, &rep);
			*refined += s->diag.splits + s->diag.merges;
		}
	}
	sim_destroy(&s);
	if (rc != MPS_OK)
		return NAN;
	return -(n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/* The vortex at U L/nu = 10 with a refined patch against the uniform run (docs/method.md
 * 10.7): D/dx = 20 with a zone at D/dx = 40 (|x|, |y| < 0.2 L from the centre), and
 * uniform D/dx = 20 and 40, each with time.dt = 0.05 s (64 steps to t = 3.2 s). The
 * patch's rate within 1 % of the uniform D/dx = 20 run's (measured -0.22 %). */
static void taylor_green_patch(void)
{
	const char *uniform[] = {"geometry.d_over_dx=20", "time.t_end=3.2", "time.dt=0.05",
				 "output.snapshot_interval=0", NULL};
	const char *fine[] = {"geometry.d_over_dx=40", "time.t_end=3.2", "time.dt=0.05",
			      "output.snapshot_interval=0", NULL};
	const char *patch[] = {"geometry.d_over_dx=20", "time.t_end=3.2", "time.dt=0.05",
			       "output.snapshot_interval=0", "resolution.levels=1",
			       "resolution.transition_over_dx=3.1", "resolution.zone1_x0_over_d=-0.2",
			       "resolution.zone1_x1_over_d=0.2", "resolution.zone1_y0_over_d=-0.2",
			       "resolution.zone1_y1_over_d=0.2", NULL};
	double exact, r0, r1, r2;
	size_t n0, n1, n2;
	r0 = taylor_green_rate(uniform, &exact, &n0);
	r2 = taylor_green_rate(fine, &exact, &n2);
	r1 = taylor_green_rate(patch, &exact, &n1);
	printf("taylor-green U L/nu = 10, dt = 0.05 s: decay rate uniform D/dx = 20 %.5g "
	       "(%+.2f %% of exact), uniform 40 %.5g (%+.2f %%), 20 with a D/dx = 40 patch %.5g "
	       "(%+.2f %%: %+.2f %% of uniform 20; %zu splits and merges), exact %.5g 1/s\n", r0,
	       100.0 * (r0 / exact - 1.0), r2, 100.0 * (r2 / exact - 1.0), r1,
	       100.0 * (r1 / exact - 1.0), 100.0 * (r1 / r0 - 1.0), n1, exact);
	CHECK(fabs(r1 / r0 - 1.0) < 0.01, "refined patch: decay rate %+.3g %% of the uniform run's",
	      100.0 * (r1 / r0 - 1.0));
}

/* The fitted rate error (rate / exact - 1) of the Taylor-Green vortex at U L/nu = 100:
 * cases/taylor-green.ini (50 particles across L) with nu = 1e-6, to t = 6 s, with the extra
 * settings sets (NULL-terminated) on top of the case file's. */
static double taylor_green_100(const char *const *extra)
{
	const char *base[] = {"flow.nu=1e-6", "time.t_end=6", "output.snapshot_interval=0"};
	const size_t nb = sizeof base / sizeof base[0];
	const char *sets[32];
	size_t k = 0;
	for (; k < nb; k++)
		sets[k] = base[k];
	for (size_t e = 0; extra[e] && k < 31; e++)
		sets[k++] = extra[e];
	sets[k] = NULL;
	double exact;
	size_t refined;
	return taylor_green_rate(sets, &exact, &refined) / exact - 1.0;
}

/* The best of the PPE remedies alone on the paper's operators misses 12 %: its measured
 * error (+20.3 %, docs/stability.md) as a regression bound, with a point and a bit to spare. */
#define HS_BOUND 0.215

/* The case's own scheme (the corrected divergence and gradient, its default since they cut
 * the error from +24.5 to +4.2 %: docs/stability.md) within 5 %, the aim; the paper's
 * operators (plain divergence, minimum-pressure gradient) as the record has them, above
 * 20 %, so that the gain is the operators'; the higher-order source on the paper's
 * operators at its measured value. */
static void taylor_green_consistent(void)
{
	const char *chosen[] = {NULL};
	const char *paper[] = {"mps.divergence=plain", "mps.gradient=minimum", NULL};
	const char *hs[] = {"mps.divergence=plain", "mps.gradient=minimum",
			    "mps.ppe_source=higher_order", NULL};
	double e1 = taylor_green_100(chosen), e0 = taylor_green_100(paper);
	double e2 = taylor_green_100(hs);
	printf("taylor-green U L/nu = 100, 50 across L: rate error the case's scheme (corrected "
	       "divergence and gradient) %+.2f %%, the paper's operators %+.2f %%, with the "
	       "higher-order source %+.2f %%\n", 100.0 * e1, 100.0 * e0, 100.0 * e2);
	CHECK(fabs(e1) < 0.05, "the case's scheme: Taylor-Green rate off by %.3g %%", 100.0 * e1);
	CHECK(e0 > 0.20, "the paper's operators: Taylor-Green rate off by %.3g %% (record +24.5)",
	      100.0 * e0);
	CHECK(fabs(e2) < HS_BOUND, "higher-order source: Taylor-Green rate off by %.3g %%",
	      100.0 * e2);
}

/* Max |u - U|, |v| (uniform: the lattice at rest's velocity subtracted, rest != NULL) after
 * 10 steps of a perturbed periodic box moving at U (0 for the lattice at rest). */
static double uniform_box(double U, double gamma, const char *const *remedy, const double *rest_u,
			  const double *rest_v, double *u_out, double *v_out, size_t *count)
{
	char set_u[64], set_g[64], set_dt[64];
	snprintf(set_u, sizeof set_u, "flow.u=%.17g", U);
	snprintf(set_g, sizeof set_g, "mps.gamma=%.17g", gamma);
	snprintf(set_dt, sizeof set_dt, "time.dt=%.17g", 0.1 * (0.1 / 30) / 1e-3);
	const char *base[] = {"geometry.d=0.1", "geometry.d_over_dx=30", "geometry.length=0.1",
			      "geometry.height=0.1", "geometry.centre_x=0.05", "geometry.centre_y=0.05",
			      "geometry.x_boundary=periodic", "geometry.y_boundary=periodic", set_u,
			      "flow.nu=1e-6", "flow.initial=uniform", "flow.ramp_time=0", set_dt,
			      "time.t_end=100", "debug.perturb_over_dx=0.1", set_g, "solver.ppe_tol=1e-12"};
	const size_t nb = sizeof base / sizeof base[0];
	const char *sets[32];
	size_t k = 0;
	for (; k < nb; k++)
		sets[k] = base[k];
	for (size_t e = 0; remedy[e] && k < 31; e++)
		sets[k++] = remedy[e];
	sets[k] = NULL;
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "uniform box sim_create");
	if (!s)
		return INFINITY;
	enum mps_status rc = MPS_OK;
	for (int q = 0; q < 10 && rc == MPS_OK; q++)
		rc = sim_step(s, &rep);
	CHECK(rc == MPS_OK, "uniform box step: %s", rep.last);
	/* slots by id: the cell-order reorder moves particles between slots */
	double worst = 0.0;
	*count = 0;
	for (size_t i = 0; i < s->p->count; i++) {
		if (s->p->type[i] != MPS_FLUID)
			continue;
		size_t id = (size_t)s->p->id[i];
		if (id >= 4096)
			continue; /* the box holds 900: the arrays below are 4096 long */
		double du = s->p->u[i] - U - (rest_u ? rest_u[id] : 0.0);
		double dv = s->p->v[i] - (rest_v ? rest_v[id] : 0.0);
		worst = fmax(worst, hypot(du, dv));
		if (u_out)
			u_out[id] = s->p->u[i], v_out[id] = s->p->v[i];
		(*count)++;
	}
	sim_destroy(&s);
	return worst;
}

static void uniform_flow(const char *label, const char *const *remedy)
{
	const double U = 1e-3;
	size_t n = 0;
	double e0 = uniform_box(U, 0.0, remedy, NULL, NULL, NULL, NULL, &n);
	double *ru = calloc(4096, sizeof *ru), *rv = calloc(4096, sizeof *rv);
	double moved = uniform_box(0.0, 0.05, remedy, NULL, NULL, ru, rv, &n);
	double e1 = uniform_box(U, 0.05, remedy, ru, rv, NULL, NULL, &n);
	printf("uniform flow, perturbed periodic box, %s: gamma = 0: max |u - U| = %.2e U; gamma "
	       "= 0.05: at rest max |u| = %.2e U, moving minus rest %.2e U (%zu particles)\n",
	       label, e0 / U, moved / U, e1 / U, n);
	CHECK(e0 <= 1e-10 * U, "%s: uniform flow off by %.3g U", label, e0 / U);
	CHECK(moved > 1e-6 * U, "%s: the lattice at rest did not move (%.3g U)", label, moved / U);
	CHECK(e1 <= 1e-10 * U, "%s: moving lattice differs from the one at rest by %.3g U", label,
	      e1 / U);
	free(ru), free(rv);
}

static void uniform_flows(void)
{
	const char *today[] = {NULL};
	const char *div_grad[] = {"mps.ppe_laplacian=div_grad", NULL};
	const char *hl[] = {"mps.ppe_laplacian=higher_order", NULL};
	const char *projection[] = {"mps.ppe_laplacian=projection", NULL};
	const char *projection_c[] = {"mps.ppe_laplacian=projection", "mps.divergence=corrected",
				      "mps.gradient=corrected", NULL};
	const char *hs[] = {"mps.ppe_source=higher_order", NULL};
	const char *ecs[] = {"mps.ppe_ecs=true", NULL};
	const char *all[] = {"mps.ppe_laplacian=higher_order", "mps.ppe_source=higher_order",
			     "mps.ppe_ecs=true", NULL};
	uniform_flow("today's scheme", today);
	uniform_flow("div_grad", div_grad);
	uniform_flow("higher_order Laplacian", hl);
	uniform_flow("projection", projection);
	uniform_flow("projection, corrected operators", projection_c);
	uniform_flow("higher_order source", hs);
	uniform_flow("ecs", ecs);
	uniform_flow("HL + HS + ECS", all);
}

static void taylor_green(void)
{
	/* cases/taylor-green.ini as it stands: L = 0.1 m, 50 x 50 particles, U = 1e-3 m/s,
	 * nu = 1e-5 (U L/nu = 10), to half its end */
	const char *sets[] = {"time.t_end=3.2", "output.snapshot_interval=0", NULL};
	double rate;
	size_t refined;
	const double slope = taylor_green_rate(sets, &rate, &refined);
	const double err = fabs(slope - rate) / rate;
	printf("taylor-green to t = 3.2 s (KE e-folding time %.3g s): decay rate %.5g 1/s, exact "
	       "%.5g 1/s, error %.2f %%\n", 1.0 / rate, slope, rate, 100.0 * err);
	CHECK(err < 0.05, "taylor-green decay rate off by %.3g %%", 100.0 * err);
}

/* mps.source_cfl (docs/method.md 10.7): the source's step. The PPE is linear in its source,
 * so on one step from the same state a source over 2 dt gives exactly half the pressure of
 * the source over dt when only the divergence part acts (gamma = 0), a quarter when only the
 * number-density part does (gamma = 1, over (2 dt)^2); to the solve's 1e-12. The Taylor-Green
 * field on a lattice perturbed by 0.1 dx (a periodic box at D/dx = 30, time.dt at CFL 0.1,
 * source_cfl 0.2) makes both parts non-zero. */
static double one_step_pressure(const char *gamma, const char *source_cfl, double *p_out)
{
	const char *sets[] = {"geometry.d=0.1", "geometry.d_over_dx=30", "geometry.length=0.1",
			      "geometry.height=0.1", "geometry.centre_x=0.05",
			      "geometry.centre_y=0.05", "geometry.x_boundary=periodic",
			      "geometry.y_boundary=periodic", "flow.u=1e-3", "flow.nu=1e-5",
			      "flow.initial=taylor_green", "flow.ramp_time=0", "time.dt=0.3333333333333333",
			      "time.t_end=100", "debug.perturb_over_dx=0.1", "solver.ppe_tol=1e-12",
			      gamma, source_cfl, NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "source step sim_create: %s", rep.last);
	if (!s)
		return 0.0;
	CHECK(sim_step(s, &rep) == MPS_OK, "source step: %s", rep.last);
	double pmax = 0.0;
	for (size_t i = 0; i < s->p->count; i++) {
		if (s->p->type[i] != MPS_FLUID || (size_t)s->p->id[i] >= 4096)
			continue;
		p_out[s->p->id[i]] = s->p->p[i];
		pmax = fmax(pmax, fabs(s->p->p[i]));
	}
	sim_destroy(&s);
	return pmax;
}

static void source_step(void)
{
	static const char *const gammas[] = {"mps.gamma=0", "mps.gamma=1"};
	static const double ratio[] = {0.5, 0.25};
	for (int g = 0; g < 2; g++) {
		double *a = calloc(4096, sizeof *a), *b = calloc(4096, sizeof *b);
		const double pa = one_step_pressure(gammas[g], "mps.source_cfl=0", a);
		one_step_pressure(gammas[g], "mps.source_cfl=0.2", b);
		double worst = 0.0;
		for (size_t k = 0; k < 4096; k++)
			worst = fmax(worst, fabs(b[k] - ratio[g] * a[k]));
		printf("source over 2 dt (mps.source_cfl = 0.2 at CFL 0.1), %s: max |P - %.2f P(dt)| "
		       "= %.2e of max |P(dt)| = %.3g Pa\n", gammas[g], ratio[g], worst / pa, pa);
		CHECK(pa > 0.0, "%s: no pressure to compare", gammas[g]);
		CHECK(worst <= 1e-9 * pa, "%s: source over 2 dt off the scaled pressure by %.3g",
		      gammas[g], worst / pa);
		free(a), free(b);
	}
}

/* The periodic box of the zone tests: 1 D square at D/dx = 20, uniform flow U = 1e-3 m/s. */
#define ZONE_BOX_AT(d_over_dx)                                                              \
	"geometry.d=0.1", "geometry.d_over_dx=" d_over_dx, "geometry.length=0.1",              \
		"geometry.height=0.1", "geometry.centre_x=0.05", "geometry.centre_y=0.05",    \
		"geometry.x_boundary=periodic", "geometry.y_boundary=periodic", "flow.u=1e-3",   \
		"flow.nu=1e-5", "flow.initial=uniform", "flow.ramp_time=0"
#define ZONE_BOX ZONE_BOX_AT("20")

/* A lattice in uniform motion through a refined zone (docs/method.md 10.7): the periodic
 * box at D/dx = 20 with a zone at D/dx = 40, U = 1e-3 m/s, carried 0.6 of the box in 240
 * steps (time.dt = dx0 / 8U). Every coarse particle entering the zone splits onto the
 * finer lattice and every 2 x 2 block leaving it merges onto the coarser one, so the
 * particles stay a perfect moving lattice: velocity U to 1e-9 U (round-off of the
 * pressure solve), each particle on its level's lattice carried by U t to 1e-9 of a
 * spacing, the fluid's volume sum l^2 to 1e-12, splits and merges both many. */
static void uniform_through_zone(void)
{
	const char *sets[] = {ZONE_BOX,
			      "time.dt=0.625", "time.t_end=1000", "mps.divergence=corrected",
			      "mps.gradient=corrected", "solver.ppe_tol=1e-12",
			      "resolution.levels=1", "resolution.transition_over_dx=3.1",
			      "resolution.zone1_x0_over_d=-0.2", "resolution.zone1_x1_over_d=0.2",
			      "resolution.zone1_y0_over_d=-0.2", "resolution.zone1_y1_over_d=0.2", NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "zone box sim_create: %s", rep.last);
	if (!s)
		return;
	const struct particles *p = s->p;
	const size_t level0 = s->dom.geo.n_level[0], level1 = s->dom.geo.n_level[1];
	double vol0 = 0.0;
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] == MPS_FLUID)
			vol0 += p->l[i] * p->l[i];
	enum mps_status rc = MPS_OK;
	size_t splits = 0, merges = 0;
	double worst = 0.0;
	for (int q = 0; q < 240 && rc == MPS_OK; q++) {
		rc = sim_step(s, &rep);
		splits += s->diag.splits, merges += s->diag.merges;
		for (size_t i = 0; i < p->count; i++)
			if (p->type[i] == MPS_FLUID)
				worst = fmax(worst, fmax(fabs(p->u[i] - c.u), fabs(p->v[i])));
	}
	CHECK(rc == MPS_OK, "zone box step: %s", rep.last);
	/* every particle on its level's lattice carried by U t: the coarse nodes at
	 * x_c + (m + o) dx0, the fine at x_c + (m + 2 o - 1/2) dx0/2 (lattice.h) */
	const double dx0 = s->dom.geo.dx, o0 = s->dom.geo.offset, shift = c.u * sim_time(s);
	double vol = 0.0, off = 0.0;
	size_t n[2] = {0, 0};
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		const int fine = p->l[i] < 0.75 * dx0;
		const double h = fine ? 0.5 * dx0 : dx0, o = fine ? 2.0 * o0 - 0.5 : o0;
		const double qx = (p->x[i] - shift - c.centre_x) / h - o;
		const double qy = (p->y[i] - c.centre_y) / h - o;
		off = fmax(off, fmax(fabs(qx - nearbyint(qx)), fabs(qy - nearbyint(qy))));
		vol += p->l[i] * p->l[i];
		n[fine]++;
	}
	printf("uniform motion through a zone: %zu splits, %zu merges, |u - U| up to %.2e U, "
	       "off the carried lattices by %.1e of a spacing, volume %+.1e, levels %zu / %zu "
	       "(initially %zu / %zu: the blocks leaving merge a coarse cell downstream)\n", splits,
	       merges, worst / c.u, off, vol / vol0 - 1.0, n[0], n[1], level0, level1);
	CHECK(worst <= 1e-9 * c.u, "zone box: velocity off U by %.2e U", worst / c.u);
	CHECK(off <= 1e-9, "zone box: particles off their carried lattice by %.2e", off);
	CHECK(fabs(vol / vol0 - 1.0) <= 1e-12, "zone box: volume %+.2e", vol / vol0 - 1.0);
	CHECK(splits >= 40 && merges >= 40, "zone box: %zu splits, %zu merges", splits, merges);
	sim_destroy(&s);
}

/* Strays (refine.h): the fine half of the zone box's lattice turned by 30 degrees and
 * carried out of the zone (the far side of the periodic box), with a varying velocity; one
 * refine_update. Oracles: the fluid's volume sum l^2 and momentum sum l^2 u to 1e-12 of
 * theirs before (mr_merge at the volume-weighted centre); and the rule itself, checked over
 * all pairs: every fine particle left farther than 2 l_0 outside has fewer than three other
 * fine particles left within 1.5 l_0 (else the stray pass would have merged it). A turned
 * lattice puts three or five in many cells, so the cells alone leave strays. */
static void strays_merge(void)
{
	const char *sets[] = {ZONE_BOX,
			      "time.dt=0.625", "time.t_end=1000", "resolution.levels=1",
			      "resolution.transition_over_dx=3.1",
			      "resolution.zone1_x0_over_d=-0.2", "resolution.zone1_x1_over_d=0.2",
			      "resolution.zone1_y0_over_d=-0.2", "resolution.zone1_y1_over_d=0.2", NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "strays sim_create: %s", rep.last);
	if (!s)
		return;
	struct particles *p = s->p;
	const struct geometry *g = &s->dom.geo;
	const double h = g->dx, ct = sqrt(3.0) / 2.0, st = 0.5, L = c.length;
	double v0 = 0.0, mx0 = 0.0, my0 = 0.0;
	size_t fine0 = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		if (refine_level(p->l[i], h) == 1) { /* turned about the centre, moved L/2 */
			const double x = p->x[i] - c.centre_x, y = p->y[i] - c.centre_y;
			p->x[i] = c.centre_x + ct * x - st * y + 0.5 * L;
			p->y[i] = c.centre_y + st * x + ct * y;
			p->x[i] -= L * floor((p->x[i] - s->nb->box.x0) / L);
			fine0++;
		}
		p->u[i] = c.u * (1.0 + 0.3 * sin(40.0 * p->x[i])), p->v[i] = 0.2 * c.u * cos(30.0 * p->y[i]);
		const double a = p->l[i] * p->l[i];
		v0 += a, mx0 += a * p->u[i], my0 += a * p->v[i];
	}
	struct refine_counts rc;
	CHECK(refine_update(g, c.centre_x, c.centre_y, s->nb, s->dom.re_max / g->dx, p,
			    &s->counters.next_id, NULL, &rc) ==
	      MPS_OK, "strays: refine_update");
	double v1 = 0.0, mx1 = 0.0, my1 = 0.0;
	size_t left = 0, far = 0, wrong = 0;
	const double *z = g->zone[0];
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		const double a = p->l[i] * p->l[i];
		v1 += a, mx1 += a * p->u[i], my1 += a * p->v[i];
		if (refine_level(p->l[i], h) != 1)
			continue;
		left++;
		const double out = fmax(fmax(z[0] - p->x[i], p->x[i] - z[1]),
					fmax(z[2] - p->y[i], p->y[i] - z[3]));
		if (out <= 2.0 * h)
			continue;
		far++;
		size_t near = 0;
		for (size_t j = 0; j < p->count; j++) {
			if (j == i || p->type[j] != MPS_FLUID || refine_level(p->l[j], h) != 1)
				continue;
			double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i];
			dx -= L * nearbyint(dx / L), dy -= L * nearbyint(dy / L);
			near += dx * dx + dy * dy <= 2.25 * h * h;
		}
		wrong += near >= 3;
	}
	printf("strays: %zu fine particles turned 30 degrees out of the zone, %zu merges, %zu left "
	       "(%zu farther than 2 l_0 out, %zu of them with three partners within 1.5 l_0); volume "
	       "%+.1e, momentum %+.1e / %+.1e\n", fine0, rc.merges, left, far, wrong, v1 / v0 - 1.0,
	       mx1 / mx0 - 1.0, (my1 - my0) / fabs(my0));
	CHECK(fabs(v1 / v0 - 1.0) <= 1e-12, "strays: volume %+.2e", v1 / v0 - 1.0);
	CHECK(fabs(mx1 / mx0 - 1.0) <= 1e-12 && fabs(my1 - my0) <= 1e-12 * fabs(mx0),
	      "strays: momentum %+.2e, %+.2e", mx1 / mx0 - 1.0, (my1 - my0) / fabs(mx0));
	CHECK(wrong == 0, "strays: %zu left with three partners within 1.5 l_0", wrong);
	CHECK(rc.merges > 0 && 4 * rc.merges + left == fine0, "strays: %zu merges, %zu left of %zu",
	      rc.merges, left, fine0);
	sim_destroy(&s);
}

/* Strays two levels finer (refine.h, sim_sizes.h far_pair): a box with two zones (D/dx 40
 * / 80 / 160; zone 2 within zone 1 by the strays' margin `mpsflow check` asks, 0.148 D),
 * one particle of the finest level moved outside zone 1, half-way between coarse nodes.
 * (a) Stepped as it is, the step stops at once with MPS_ERR_NUMERICAL naming the
 * refinement and the moved particle, four times finer than its neighbour. (b) After one
 * refine_update it has left the fluid: a ghost, one stray left, no split and no merge, the
 * fluid's volume less its l^2 and its momentum less its l^2 u (to 1e-12 of the whole), no
 * particle of level 2 within the pair radius k_max (l_2 + l_0)/2 + l_0/2 of level 0 (all
 * pairs), and the next step runs. */
static void stray_leaves(void)
{
	const char *sets[] = {ZONE_BOX_AT("40"),
			      "time.dt=0.078125", "time.t_end=1000", "resolution.levels=2",
			      "resolution.transition_over_dx=3.1",
			      "resolution.zone1_x0_over_d=-0.39", "resolution.zone1_x1_over_d=0.39",
			      "resolution.zone1_y0_over_d=-0.39", "resolution.zone1_y1_over_d=0.39",
			      "resolution.zone2_x0_over_d=-0.2", "resolution.zone2_x1_over_d=0.2",
			      "resolution.zone2_y0_over_d=-0.2", "resolution.zone2_y1_over_d=0.2", NULL};
	struct config c;
	test_config(&c, sets);
	for (int refined = 0; refined < 2; refined++) {
		struct sim *s = NULL;
		struct report rep = report_to(NULL);
		CHECK(sim_create(&c, &s, &rep) == MPS_OK, "stray sim_create: %s", rep.last);
		if (!s)
			return;
		struct particles *p = s->p;
		const struct geometry *g = &s->dom.geo;
		const double kmax = s->dom.re_max / g->dx, L = c.length;
		int64_t id = -1;
		size_t slot = 0;
		for (size_t i = 0; i < p->count && id < 0; i++) {
			if (p->type[i] != MPS_FLUID || refine_level(p->l[i], g->dx) != 2)
				continue;
			p->x[i] = c.centre_x + 0.45 * c.d + g->dx * g->offset, id = p->id[i];
			p->y[i] = c.centre_y + 0.45 * c.d + g->dx * g->offset, slot = i;
		}
		if (!refined) {
			enum mps_status rc = sim_step(s, &rep);
			char want[64];
			snprintf(want, sizeof want, "meets id %lld of D/dx 160", (long long)id);
			printf("stray stepped as it is: %s\n", rep.last);
			CHECK(rc == MPS_ERR_NUMERICAL && strstr(rep.last, "refinement") &&
			      strstr(rep.last, want), "stray: status %d, '%s'", (int)rc, rep.last);
			sim_destroy(&s);
			continue;
		}
		double v0 = 0.0, m0 = 0.0, v1 = 0.0, m1 = 0.0;
		for (size_t i = 0; i < p->count; i++) {
			p->u[i] *= 1.0 + 0.2 * (double)(i % 7); /* a varied momentum */
			if (p->type[i] == MPS_FLUID)
				v0 += p->l[i] * p->l[i], m0 += p->l[i] * p->l[i] * p->u[i];
		}
		const double vs = p->l[slot] * p->l[slot], ms = vs * p->u[slot];
		struct refine_counts rc;
		CHECK(refine_update(g, c.centre_x, c.centre_y, s->nb, kmax, p, &s->counters.next_id,
				    NULL, &rc) == MPS_OK, "stray: refine_update");
		size_t close = 0;
		for (size_t i = 0; i < p->count; i++) {
			if (p->type[i] != MPS_FLUID)
				continue;
			v1 += p->l[i] * p->l[i], m1 += p->l[i] * p->l[i] * p->u[i];
			if (refine_level(p->l[i], g->dx) != 2)
				continue;
			for (size_t j = 0; j < p->count; j++) {
				if (p->type[j] != MPS_FLUID || refine_level(p->l[j], g->dx) != 0)
					continue;
				double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i];
				dx -= L * nearbyint(dx / L), dy -= L * nearbyint(dy / L);
				const double r = kmax * 0.5 * (p->l[i] + p->l[j]) + 0.5 * p->l[j];
				close += dx * dx + dy * dy < r * r;
			}
		}
		const int ghost = p->type[slot] == MPS_GHOST; /* before a split may take the slot */
		enum mps_status st = sim_step(s, &rep);
		printf("stray two levels finer: %zu left (a %s), %zu splits, %zu merges, %zu "
		       "level-0 particles within a pair radius of level 2, volume %+.1e and "
		       "momentum %+.1e of the whole less the stray's; the next step: %s\n", rc.left,
		       ghost ? "ghost" : "particle still", rc.splits, rc.merges,
		       close, (v1 - (v0 - vs)) / v0, (m1 - (m0 - ms)) / m0,
		       st == MPS_OK ? "ran" : rep.last);
		CHECK(rc.left == 1 && ghost && rc.splits == 0 && rc.merges == 0 && close == 0,
		      "stray: %zu left, ghost %d, %zu splits, %zu merges, %zu close", rc.left, ghost,
		      rc.splits, rc.merges, close);
		CHECK(fabs((v1 - (v0 - vs)) / v0) <= 1e-12 && fabs((m1 - (m0 - ms)) / m0) <= 1e-12,
		      "stray: volume %+.2e, momentum %+.2e", (v1 - (v0 - vs)) / v0,
		      (m1 - (m0 - ms)) / m0);
		CHECK(st == MPS_OK, "stray: the next step: %s", rep.last);
		sim_destroy(&s);
	}
}

int main(int argc, char **argv)
{
	if (argc > 1 && !strcmp(argv[1], "patch")) { /* the multi-size flows alone */
		uniform_through_zone();
		strays_merge();
		stray_leaves();
		taylor_green_patch();
		poiseuille_zone();
		return unit_report();
	}
	uniform_through_zone();
	strays_merge();
	stray_leaves();
	taylor_green_patch();
	poiseuille();
	poiseuille_zone();
	taylor_green();
	taylor_green_consistent();
	uniform_flows();
	source_step();
	return unit_report();
}
