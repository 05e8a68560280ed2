/* A quarter car: the body on the strut, the wheel on a tyre over the road (mirror of
 * strut_physics/quarter_car.py). Coordinates from static equilibrium, + up; x = z_body - z_wheel.
 *   m_body  dv_body/dt  = F_strut - F_static
 *   m_wheel dv_wheel/dt = F_tyre - F_strut - m_wheel g
 *   F_tyre = max(0, F_static + m_wheel g + k_tyre (z_road - z_wheel) + c_tyre (v_road - v_wheel)) */
#ifndef STRUT_QUARTER_CAR_H
#define STRUT_QUARTER_CAR_H

#include "model_status.h"

typedef struct QuarterCarParameters {
    double m_body, m_wheel, k_tyre, c_tyre, g, F_static;
    int F_static_set;  /* 0: the static force follows m_body g (Python F_static=None) */
    double max_step;
} QuarterCarParameters;

void quarter_car_parameters_default(QuarterCarParameters *p);
model_status quarter_car_parameters_check(const QuarterCarParameters *p, char *msg);
double quarter_car_static_force(const QuarterCarParameters *p);

/* Plain values only: a struct copy is a full state copy (Python get_state/set_state). */
typedef struct QuarterCar {
    QuarterCarParameters params;
    int extrapolate_force;
    double F_body, F_tyre0;       /* static strut force, static tyre force */
    double t, state[4];           /* z_body, v_body, z_wheel, v_wheel */
    int has_F_prev; double F_prev;
    double h_prev;
    int has_F_end; double F_end;
} QuarterCar;

typedef struct QuarterCarOutputs { double z_body, v_body, a_body, z_wheel, v_wheel, x, v, F_tyre; } QuarterCarOutputs;

model_status quarter_car_init(QuarterCar *c, const QuarterCarParameters *p, int extrapolate_force, char *msg);
void quarter_car_reset(QuarterCar *c);
double quarter_car_tyre_force(const QuarterCar *c, double z_wheel, double v_wheel, double z_road, double v_road);
model_status quarter_car_step(QuarterCar *c, double t, double h, double F_strut, double z_road, double v_road,
                              char *msg);
void quarter_car_outputs(const QuarterCar *c, double F_strut, double z_road, double v_road, QuarterCarOutputs *out);

/* Model Exchange: the states are `state` (z_body, v_body, z_wheel, v_wheel), their rates those
 * quarter_car_step integrates; one event indicator, the unclipped tyre force (lift-off at 0). */
#define QUARTER_CAR_STATE_COUNT 4
void quarter_car_derivatives(const QuarterCar *c, const double s[4], double F_strut, double z_road, double v_road,
                             double d[4]);
double quarter_car_lift_off_indicator(const QuarterCar *c, double z_road, double v_road);

#endif
