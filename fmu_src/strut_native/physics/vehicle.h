/* A four-corner vehicle for ride and handling (mirror of strut_physics/vehicle.py, whose docstring
 * gives the equations): a rigid body in heave, roll, pitch, lateral and yaw at constant speed and
 * four unsprung masses, each on a vertical tyre that lifts off and a load-degressive tanh lateral
 * tyre. Corners fl, fr, rl, rr; states z_cg, v_z, phi, phi_rate, theta, theta_rate, v_y, yaw_rate,
 * then z_wheel, v_wheel per corner. */
#ifndef STRUT_VEHICLE_H
#define STRUT_VEHICLE_H

#include "model_status.h"

#define VEHICLE_CORNERS 4
#define VEHICLE_STATES 16

typedef struct VehicleParameters {
    double m_body, m_wheel, wheelbase, track, h_cg, r_roll, r_pitch, r_yaw, k_tyre, c_tyre, C_alpha, mu, n_load,
        speed, seat_x, seat_y, g, F_static;
    int F_static_set;  /* 0: the static force follows m_body g / 4 (Python F_static=None) */
    double max_step;
} VehicleParameters;

void vehicle_parameters_default(VehicleParameters *p);
model_status vehicle_parameters_check(const VehicleParameters *p, char *msg);
double vehicle_static_force(const VehicleParameters *p);

/* Plain values only: a struct copy is a full state copy (Python get_state/set_state). */
typedef struct Vehicle {
    VehicleParameters params;
    int extrapolate_force;
    /* derived once (Python VehicleConstants) */
    double a, b, half_track, F_body, F_tyre0, W, m_total, I_xx, I_yy, I_zz, D0;
    double t, state[VEHICLE_STATES];
    int has_F_prev; double F_prev[VEHICLE_CORNERS];
    double h_prev;
    int has_F_end; double F_end[VEHICLE_CORNERS];
} Vehicle;

/* Member names are the FMU's variable names (the binding's values struct embeds this). */
typedef struct VehicleOutputs {
    double x_fl, x_fr, x_rl, x_rr, v_fl, v_fr, v_rl, v_rr, a_body_fl, a_body_fr, a_body_rl, a_body_rr, a_seat, z_cg,
        phi, theta, phi_rate, theta_rate, yaw_rate, a_y, F_tyre_fl, F_tyre_fr, F_tyre_rl, F_tyre_rr, ltr;
} VehicleOutputs;

/* The inputs of one instant: strut forces, road heights and rates by corner, the steer angle. */
typedef struct VehicleInputs {
    double F_strut[VEHICLE_CORNERS], z_road[VEHICLE_CORNERS], v_road[VEHICLE_CORNERS], steer;
} VehicleInputs;

model_status vehicle_init(Vehicle *c, const VehicleParameters *p, int extrapolate_force, char *msg);
void vehicle_reset(Vehicle *c);
double vehicle_tyre_lateral(const Vehicle *c, double Fz, double alpha);
void vehicle_derivatives(const Vehicle *c, const double s[VEHICLE_STATES], const VehicleInputs *in,
                         double d[VEHICLE_STATES]);
model_status vehicle_step(Vehicle *c, double t, double h, const VehicleInputs *in, char *msg);
void vehicle_outputs(const Vehicle *c, const VehicleInputs *in, VehicleOutputs *out);

#endif
