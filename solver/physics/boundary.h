/* boundary.h - walls, piston inflow, outflow and the outlet pressure band (design note
 * section 4): the initial particle layout on the body-aligned lattice, the no-slip mirror
 * velocities, PPE roles, dummy pressures and the open-boundary bookkeeping of Step 12. */
#ifndef MPS_BOUNDARY_H
#define MPS_BOUNDARY_H

#include <stdio.h>
#include "physics/sim.h"

/* Snap the domain to the lattice and lay out fluid, walls, piston and the ghost pool.
 * Allocates s->p and s->geo.row_y. */
enum mps_status boundary_build(struct sim *s, FILE *err) MPS_MUST_CHECK;

/* Velocities of wall particles as the viscous sum sees them (design note 4.3), into
 * s->uw, s->vw: no-slip W1 = 0; no-slip WD = odd mirror of the fluid velocity across the
 * wall line (or 0 with noslip = zero). Slip walls and the piston are skipped by the viscous
 * sum itself. */
void boundary_wall_velocities(struct sim *s);

/* PPE role of every particle (Step 5) into s->role. */
void boundary_roles(struct sim *s);

/* Pressure of dummy particles and of side-wall W1 outside the unknown range (Step 8):
 * Shepard average over particles with a solved pressure within re_g. */
void boundary_dummy_pressure(struct sim *s);

/* Step 12: outflow to ghosts, escapes to ghosts, periodic wrap, piston step-back and
 * refill, outlet-band flags. U is the inflow velocity at the new time level. */
enum mps_status boundary_update(struct sim *s, double U) MPS_MUST_CHECK;

/* Outlet-band flags from the current positions. */
void boundary_flag_band(struct sim *s);

#endif
