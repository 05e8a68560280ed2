/* Switching valves with a variable transport delay (mirror of strut_physics/valves.py).
 *
 * state(t) = command(t - delay(t)), delay = delay_fraction * t_response(condition). Each change
 * of the command is queued with its time and applied, in order, at the first update at which
 * t - delay(t) has reached it; a queued switch is never undone. The Python queue is an unbounded
 * list; here it is a ring of VALVE_QUEUE_CAPACITY entries, and a command that would overflow it
 * is refused with MODEL_INVALID_INPUT naming the valve (never dropped silently). Each switch is
 * timed by the law of its direction: closing (to 1) or opening (to 0). */
#ifndef STRUT_VALVES_H
#define STRUT_VALVES_H

#include "model_status.h"

#define VALVE_QUEUE_CAPACITY 1024
#define VALVE_TIME_EPS 1e-12

typedef struct LinearResponseTime { double t_at_zero, slope, t_min, t_max; } LinearResponseTime;
typedef struct ParabolicResponseTime { double t_fast, curvature, v_knee, t_min, t_max; } ParabolicResponseTime;

model_status linear_response_time_init(LinearResponseTime *law, double t_at_zero, double slope, double t_min,
                                       double t_max, char *msg);
double linear_response_time(const LinearResponseTime *law, double force_difference);
model_status parabolic_response_time_init(ParabolicResponseTime *law, double t_fast, double curvature,
                                          double v_knee, double t_min, double t_max, char *msg);
double parabolic_response_time(const ParabolicResponseTime *law, double speed);

typedef struct ValveSwitch { double t; int value; int reserved; } ValveSwitch;

/* Everything of a valve that evolves (POD). pending[(head + i) % CAPACITY], i < count, in order. */
typedef struct DelayedValve {
    int state, last_command;
    unsigned head, count;
    ValveSwitch pending[VALVE_QUEUE_CAPACITY];
} DelayedValve;

model_status delayed_valve_init(DelayedValve *valve, const char *name, int state, double delay_fraction, char *msg);
/* Register the command at time t; a change is queued for its delayed switch. */
model_status delayed_valve_command(DelayedValve *valve, const char *name, double t, int value, char *msg);
/* Apply every queued switch due at t, each after the delay of its direction (delay_fraction *
 * t_response of the opening law for a switch to 0, of the closing law for a switch to 1);
 * returns 1 if the state changed. */
int delayed_valve_update(DelayedValve *valve, double t, double delay_open, double delay_close);
/* Checks a valve restored from outside (set_state): states 0/1, queue bounds, alternation, finite times. */
model_status delayed_valve_validate(const DelayedValve *valve, const char *name, char *msg);

#endif
