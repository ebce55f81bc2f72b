/*
 * extrap.h - the Richardson extrapolation of the host's outputs from a mesh
 * and its half mesh (prefix ct_; docs/reference.md "Richardson").
 */
#ifndef CT_EXTRAP_H
#define CT_EXTRAP_H

/* The Richardson extrapolation at order 1 of an output from its value
 * q_h on a mesh and q_2h on its half mesh (nx/2 x ny/2): 2 q_h - q_2h,
 * the limit when the error halves with the mesh (the measured order of
 * the host's 24 x 16 -> 48 x 32, docs/reference.md "Richardson"). */
double ct_richardson(double q_h, double q_2h);

/* ct_richardson(q_h, q_2h) / q_h, Q_out's relative step: the mean speed
 * M(|u|) is extrapolated by it, M_h times this, since its own half-mesh
 * value is not monotone in some typical scenes while its error follows
 * Q_out's (docs/reference.md "Richardson"); 1 when q_h is 0. */
double ct_richardson_ratio(double q_h, double q_2h);

/* The extrapolated limit's distance from q_h in % of q_h, 100 (q_h -
 * q_2h) / q_h: the estimated error by which q_h lies below the limit
 * (run and steady --estimate's Q_out_err_est); 0 when q_h is 0. */
double ct_richardson_pct(double q_h, double q_2h);

#endif
