/* sim_sizes.h - the time step where particles of several sizes meet (resolution.levels > 0;
 * docs/method.md 10.7).
 *
 * A row (particle) is "mixed" when a partner of another size lies within the largest
 * operator's pair radius plus half its own spacing (sizes_prepare, at the step's start:
 * the step's motion). Every
 * other row takes the uniform scheme of sim.c at its own spacing: the radii re l_i / dx
 * (the arrays re_n_at, re_g_at, re_at), lambda scaled by (l_i/dx)^2, the PPE row the
 * uniform row times vol_i^3. The mixed rows take the forms exact across sizes
 * (multires.h): the number density with volume weights, the corrected divergence and
 * gradient, the least-squares Laplacian for viscosity, the consistent pressure operator
 * through ppe_correct, and no density term in the source (its lattice reference differs
 * there, 10.2). sim.c calls the uniform form with the per-particle radii, then the mixed
 * form over it at the mixed rows; refinement.h splits and merges after the step. The
 * zones keep walls, the body and the open boundaries out of the mixed rows
 * (config_finish). */
#ifndef MPS_SIM_SIZES_H
#define MPS_SIM_SIZES_H

#include "base/report.h"
#include "physics/domain.h"
#include "physics/operators.h"
#include "physics/ppe.h"
#include "physics/sim.h"

/* Each particle's neighbour-list reach (m, before the build): the largest operator's pair
 * radius k_max (l_i + l_j)/2 with the coarsest l_j it can meet (twice its own within that
 * radius of its zone's edge, else its own: zones nest one level at a time), plus half its
 * spacing for the step's motion (the step is the finest level's); and its spacing over the
 * coarsest, by which the list's inner split scales (neighbours_scale_inner: the short radii
 * re_n, re_g times it are the radii the one-size rows take, sizes_prepare). */
void sizes_reach(const struct domain *dom, const struct particles *p, double *reach,
		 double *scale);

/* The step's mixed rows and per-particle radii and volumes (after sizes_reach and the
 * neighbour build: the radii are w->scale times re_n, re_g, re_l, so that a one-size row's
 * short radius is the lists' inner radius to the bit), and w->far_pair: a particle with a
 * partner four times finer within their pair radius, which the finest strays' leaving
 * (refine.h) should have prevented; the step stops on it. */
void sizes_prepare(const struct domain *dom, const struct particles *p,
		   const struct neighbours *nb, struct workspace *w);

/* Step 1 at the mixed fluid rows: u*, v* from u^n with the least-squares Laplacian. */
void sizes_mixed_viscosity(const struct domain *dom, const struct particles *p,
			   const struct neighbours *nb, struct workspace *w);

/* Steps 3-4 at the mixed rows: number density into p->n, the divergence of (u, v). */
void sizes_mixed_density(const struct domain *dom, struct particles *p,
			 const struct neighbours *nb, const struct workspace *w, struct op_sel at);
void sizes_mixed_divergence(const struct domain *dom, const struct particles *p,
			    const struct neighbours *nb, const struct workspace *w, struct op_sel at,
			    const double *u, const double *v, double *div);

/* Steps 6-7: the source, the symmetric solve, then the consistent system by ppe_correct
 * (resolution.ppe_max_iter, resolution.ppe_tol; stats: CG iterations of both summed, the
 * consistent system's residual). */
enum mps_status sizes_pressure(const struct domain *dom, struct particles *p,
			       const struct neighbours *nb, struct ppe *ppe, struct workspace *w,
			       struct ppe_stats *st, struct report *rep) MPS_MUST_CHECK;

/* Step 9 at the mixed fluid rows: the corrected gradient into w->grad_px, grad_py. */
void sizes_mixed_gradient(const struct domain *dom, const struct particles *p,
			  const struct neighbours *nb, struct workspace *w);

/* Step 11 at the mixed fluid rows: the Fickian displacement and the velocity's Taylor step
 * into w->shift_* by the particle's own spacing (ux .. vy: scratch for grad u, grad v). */
void sizes_mixed_shift(const struct domain *dom, struct particles *p,
		       const struct neighbours *nb, struct workspace *w, double *ux, double *uy,
		       double *vx, double *vy);

#endif
