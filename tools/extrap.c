/* extrap.c - the order-1 Richardson extrapolation (extrap.h). */
#include "extrap.h"

double ct_richardson(double q_h, double q_2h)
{
    return 2.0 * q_h - q_2h;
}

double ct_richardson_ratio(double q_h, double q_2h)
{
    return q_h != 0.0 ? ct_richardson(q_h, q_2h) / q_h : 1.0;
}

double ct_richardson_pct(double q_h, double q_2h)
{
    return 100.0 * (ct_richardson_ratio(q_h, q_2h) - 1.0);
}
