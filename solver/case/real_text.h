/* real_text.h - reals as text for people and for files read back: the shortest exact form,
 * and positions rid of round-off noise.
 *
 * The resolved configuration (config.ini, `mpsflow check`) must read back as the same
 * doubles, so each real is written as the shortest %.{1..17}g text that strtod turns into
 * exactly the same double (17 significant digits always suffice for IEEE 754 binary64):
 * 0.1 stays 0.1, and 100.00000000000003, which is a different double from 100, keeps its
 * digits. A position computed on the lattice (centre + k dx) carries the round-off of that
 * sum: a piston front at 0 comes out as -1.1e-16 m. real_text_snap() removes it for
 * printing, within a tolerance the caller derives from the domain size. */
#ifndef MPS_REAL_TEXT_H
#define MPS_REAL_TEXT_H

#include <stddef.h>

/* The shortest %.{1..17}g text of v that reads back (strtod) as exactly v, sign of zero
 * included; magnitudes from 1 to 1e17 without an exponent (1000, not 1e+03), as long as
 * that text reads back too. Non-finite v as printf writes it. buf of n >= 32 bytes. */
void real_text_shortest(double v, char *buf, size_t n);

/* v for printing without round-off noise: +0 when |v| <= tol, else the value of the
 * shortest decimal of 1 to 17 significant digits within tol of v (a lattice line of a case
 * whose centre and spacing are short decimals comes back as that decimal); v itself when
 * tol <= 0 or v is not finite. */
double real_text_snap(double v, double tol);

#endif
