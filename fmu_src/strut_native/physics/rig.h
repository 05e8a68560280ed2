/* The seed's single-degree-of-freedom rig: a sprung mass on the strut (mirror of strut_physics/rig.py).
 * m dv_body/dt = F_strut - F_static - F_bearing tanh(v_body / v_bearing). */
#ifndef STRUT_RIG_H
#define STRUT_RIG_H

#include "model_status.h"

typedef struct RigParameters {
    double m, g, F_static; int F_static_set; double F_bearing, v_bearing;
    double tau_actuator, F_actuator_max;  /* the rig's limits: actuator lag (0: off), force limit (0: none) */
} RigParameters;
/* F_static_set = 0: the static force follows m g (Python F_static=None) */

void rig_parameters_default(RigParameters *p);
model_status rig_parameters_check(const RigParameters *p, char *msg);
double rig_static_force(const RigParameters *p);

/* Plain values only: a struct copy is a full state copy (Python get_state/set_state). */
typedef struct SprungMass {
    RigParameters params;
    int extrapolate_force;
    double t, z, vz;
    int has_F_prev; double F_prev;  /* strut force at the last step (None before the first) */
    double h_prev;
    int has_F_end; double F_end;    /* the force the last step's integration reached at its end */
    int has_z_act; double z_act;    /* the lagged actuator (None before a step: it follows the road) */
} SprungMass;

model_status rig_init(SprungMass *r, const RigParameters *p, int extrapolate_force, char *msg);
void rig_reset(SprungMass *r, double z0, double v0);
model_status rig_step(SprungMass *r, double t, double h, double F_strut, char *msg);
/* MODEL_ACTUATOR_LIMIT (with the message) if |F_strut| exceeds F_actuator_max (0: no limit). */
model_status rig_actuator_limit(const SprungMass *r, double F_strut, char *msg);
double rig_acceleration(const SprungMass *r, double F_strut, double v_body);
/* The actuator's position and rate for the road commanded now; its exact lag over a step. */
void rig_actuator(const SprungMass *r, double z_road, double v_road, double *z_act, double *v_act);
void rig_step_actuator(SprungMass *r, double h, double z_road, double v_road);

typedef struct RigOutputs { double z_body, v_body, a_body, x, v, z_actuator; } RigOutputs;
void rig_outputs(const SprungMass *r, double F_strut, double z_road, double v_road, RigOutputs *out);

/* What strut_fmi/rig_adapter.py reads: whether a step was taken (F_end is not None), F_end, h_prev. */
int rig_step_taken(const SprungMass *r);
double rig_F_end(const SprungMass *r);
double rig_h_prev(const SprungMass *r);

/* Model Exchange: states (z_body, v_body, z_act), the last the actuator's lag (its rate is 0
 * and it is not read with tau_actuator = 0, where the actuator is the road); their rates are those
 * rig_step integrates (rig_acceleration, the lag of rig_actuator). No switching surface: the
 * bearing's friction is tanh-smoothed; the actuator limit stops the run (rig_actuator_limit). */
#define RIG_STATE_COUNT 3
void rig_me_states(const SprungMass *r, double z_road, double x[RIG_STATE_COUNT]);
void rig_me_set_states(SprungMass *r, const double x[RIG_STATE_COUNT]);
void rig_me_derivatives(const SprungMass *r, double F_strut, double z_road, double d[RIG_STATE_COUNT]);

#endif
