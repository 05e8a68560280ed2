/* The strut: two accumulators, oil flow, damper, valves, friction and end stops
 * (mirror of strut_physics/strut.py). Classical RK4 with n = max(1, ceil(h/max_step - 1e-9))
 * internal steps per communication step, inputs held as x(t) = x_k + v_k (t - t_k). */
#ifndef STRUT_STRUT_H
#define STRUT_STRUT_H

#include <stddef.h>

#include "model_status.h"
#include "parameters.h"

typedef struct StrutOutputs {
    double F, F_gas, F_damper, F_friction, F_stop, p1, p2, p_junction, T1, T2, V1, V2, Q1, Q2;
    int spring_state, damper_state;
    double m_added;
} StrutOutputs;

typedef struct Strut Strut;  /* opaque; owns its damper tables and copies of its parameter strings */

/* *out = NULL on error. resource_dir (may be NULL): where a relative damper_table is looked for
 * when it is not found relative to the current directory. */
model_status strut_create(Strut **out, const StrutParameters *p, const char *resource_dir, char *msg);
void strut_free(Strut *s);
model_status strut_reset(Strut *s, double t0, double x0, double v0, char *msg);
/* On any error the state is exactly as before the call. */
model_status strut_step(Strut *s, double t, double h, double x, double v, int spring_cmd, int damper_cmd,
                        char *msg);
model_status strut_outputs(const Strut *s, double x, double v, StrutOutputs *out, char *msg);
int strut_has_x_end(const Strut *s);
double strut_x_end(const Strut *s);  /* Python's x_end (None before the first step: strut_has_x_end = 0) */
const StrutParameters *strut_parameters(const Strut *s);

/* Everything that evolves (time, 5 states, v_prev, x_end, both valves incl. pending switches)
 * as one flat POD blob of strut_state_size() bytes. */
size_t strut_state_size(void);
void strut_get_state(const Strut *s, void *blob);
model_status strut_set_state(Strut *s, const void *blob, char *msg);  /* refuses a malformed blob */

/* Extras (not in the FMI contract): the time of the state, and the state vector (T1, T2, V2, Q2, y). */
double strut_time(const Strut *s);
void strut_state_vector(const Strut *s, double state[5]);

/* Model Exchange: the same equations the RK4 integrates, for a solver of the host's.
 * The states are (T1, T2, V2, Q2 + r A v, y): the branch flow is counted from the share
 * r = L1 / (L1 + L2) of the piston flow A v that a jump of v gives branch 2 (the co-simulation
 * step splits each change of v so), which makes the rate of the shifted state the flow derivative
 * without the acceleration term, and a jump of v no event. Event indicators: x - x_min and
 * x_max - x, the ends of the stroke, where the end stops' force has a kink; then one per valve,
 * t - delay(state, x, v) - t_command of its pending switch (-1 s while none is pending), which
 * crosses zero where co-simulation's update_valves, checking the same law at each internal step,
 * finds the switch due. No time events: the delay follows the state. */
#define STRUT_STATE_COUNT 5
#define STRUT_EVENT_INDICATOR_COUNT 4
void strut_me_states(const Strut *s, double v, double xhat[STRUT_STATE_COUNT]);
model_status strut_me_set_states(Strut *s, const double xhat[STRUT_STATE_COUNT], double v, char *msg);
void strut_me_nominals(const Strut *s, double nominal[STRUT_STATE_COUNT]);
model_status strut_me_derivatives(const Strut *s, double x, double v, double d[STRUT_STATE_COUNT], char *msg);
model_status strut_me_event_indicators(const Strut *s, double t, double x, double v,
                                       double z[STRUT_EVENT_INDICATOR_COUNT], char *msg);
model_status strut_me_event(Strut *s, double t, double x_before, double x, double v, int spring_cmd, int damper_cmd,
                            int *again, char *msg);

#endif
