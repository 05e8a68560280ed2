/* Smoothed dry friction and progressive end stops (mirror of strut_physics/friction.py). */
#ifndef STRUT_FRICTION_H
#define STRUT_FRICTION_H

double friction_force(double v, double F_coulomb, double v_smooth);
double end_stop_force(double x, double x_min, double x_max, double k_stop, double progression);

#endif
