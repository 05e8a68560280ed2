/* Smoothed dry friction (seed section 3.3) and progressive end stops (mirror of friction.py). */
#include "friction.h"

#include <math.h>

/* Strut force [N] of lumped dry friction: -F_coulomb tanh(v / v_smooth). */
double friction_force(double v, double F_coulomb, double v_smooth)
{
    return -F_coulomb * tanh(v / v_smooth);
}

/* Zero inside [x_min, x_max], beyond it k_stop d (1 + d / progression) against the penetration d. */
double end_stop_force(double x, double x_min, double x_max, double k_stop, double progression)
{
    double d;
    if (x > x_max) {
        d = x - x_max;
        return -k_stop * d * (1.0 + d / progression);
    }
    if (x < x_min) {
        d = x_min - x;
        return k_stop * d * (1.0 + d / progression);
    }
    return 0.0;
}
