/* Switching valves with a variable transport delay (mirror of strut_physics/valves.py).
 * The pending switches live in a fixed ring (the Python list is unbounded); overflow is an error. */
#include "valves.h"

#include <math.h>
#include <string.h>

static double clip(double value, double low, double high)
{
    return value < low ? low : value > high ? high : value;
}

static model_status check_range(const char *name, double t_min, double t_max, char *msg)
{
    char a[32], b[32];
    if (!(isfinite(t_min) && isfinite(t_max) && 0.0 <= t_min && t_min <= t_max)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER,
                          "%s law: response-time limits t_min = %s s, t_max = %s s must be finite with "
                          "0 <= t_min <= t_max", name, model_repr(a, t_min), model_repr(b, t_max));
    }
    return MODEL_OK;
}

model_status linear_response_time_init(LinearResponseTime *law, double t_at_zero, double slope, double t_min,
                                       double t_max, char *msg)
{
    char a[32], b[32];
    model_status status = check_range("spring valve", t_min, t_max, msg);
    if (status != MODEL_OK) {
        return status;
    }
    if (!(isfinite(t_at_zero) && isfinite(slope))) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "spring valve law: t_at_zero = %s, slope = %s must be finite",
                          model_repr(a, t_at_zero), model_repr(b, slope));
    }
    law->t_at_zero = t_at_zero;
    law->slope = slope;
    law->t_min = t_min;
    law->t_max = t_max;
    return MODEL_OK;
}

/* Spring valve: t = t_at_zero - slope |dF| [s], clipped to [t_min, t_max]. */
double linear_response_time(const LinearResponseTime *law, double force_difference)
{
    return clip(law->t_at_zero - law->slope * fabs(force_difference), law->t_min, law->t_max);
}

model_status parabolic_response_time_init(ParabolicResponseTime *law, double t_fast, double curvature,
                                          double v_knee, double t_min, double t_max, char *msg)
{
    char a[32], b[32], c[32];
    model_status status = check_range("damper valve", t_min, t_max, msg);
    if (status != MODEL_OK) {
        return status;
    }
    if (!(isfinite(t_fast) && isfinite(curvature) && v_knee > 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER,
                          "damper valve law: t_fast = %s, curvature = %s, v_knee = %s (must be finite, v_knee > 0)",
                          model_repr(a, t_fast), model_repr(b, curvature), model_repr(c, v_knee));
    }
    law->t_fast = t_fast;
    law->curvature = curvature;
    law->v_knee = v_knee;
    law->t_min = t_min;
    law->t_max = t_max;
    return MODEL_OK;
}

/* Damper valve: t = t_fast + curvature (|v| - v_knee)^2 below the knee, else t_fast, clipped. */
double parabolic_response_time(const ParabolicResponseTime *law, double speed)
{
    double s = fabs(speed);
    double d = s - law->v_knee; /* squared as d * d, not pow: as valves.py */
    double t = s < law->v_knee ? law->t_fast + law->curvature * (d * d) : law->t_fast;
    return clip(t, law->t_min, law->t_max);
}

model_status delayed_valve_init(DelayedValve *valve, const char *name, int state, double delay_fraction, char *msg)
{
    char r[32];
    if (state != 0 && state != 1) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "%s_cmd_start = %d must be 0 or 1", name, state);
    }
    if (!(isfinite(delay_fraction) && 0.0 <= delay_fraction && delay_fraction <= 1.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "valve delay_fraction = %s must lie in [0, 1]",
                          model_repr(r, delay_fraction));
    }
    memset(valve, 0, sizeof *valve);
    valve->state = state;
    valve->last_command = state;
    valve->head = 0;
    valve->count = 0;
    return MODEL_OK;
}

model_status delayed_valve_command(DelayedValve *valve, const char *name, double t, int value, char *msg)
{
    if (value != valve->last_command) {
        ValveSwitch *slot;
        if (valve->count >= VALVE_QUEUE_CAPACITY) {
            char r[32];
            return model_fail(msg, MODEL_INVALID_INPUT,
                              "%s valve: command %d at t = %s s would be switch number %d pending at once, more "
                              "than the native queue holds (%d): the command changes faster than the valve "
                              "delay lets it follow", name, value, model_repr(r, t), (int)valve->count + 1,
                              VALVE_QUEUE_CAPACITY);
        }
        slot = &valve->pending[(valve->head + valve->count) % VALVE_QUEUE_CAPACITY];
        slot->t = t;
        slot->value = value;
        slot->reserved = 0;
        valve->count++;
        valve->last_command = value;
    }
    return MODEL_OK;
}

int delayed_valve_update(DelayedValve *valve, double t, double delay_open, double delay_close)
{
    double reached[2];
    int changed = 0;
    if (valve->count == 0) {
        return 0;
    }
    reached[0] = t - delay_open + VALVE_TIME_EPS;
    reached[1] = t - delay_close + VALVE_TIME_EPS;
    while (valve->count > 0 && valve->pending[valve->head].t <= reached[valve->pending[valve->head].value]) {
        valve->state = valve->pending[valve->head].value;
        valve->head = (valve->head + 1) % VALVE_QUEUE_CAPACITY;
        valve->count--;
        changed = 1;
    }
    return changed;
}

model_status delayed_valve_validate(const DelayedValve *valve, const char *name, char *msg)
{
    unsigned i;
    int previous;
    if ((valve->state != 0 && valve->state != 1) || (valve->last_command != 0 && valve->last_command != 1)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "state blob: %s valve state %d, last command %d must be 0 or 1",
                          name, valve->state, valve->last_command);
    }
    if (valve->head >= VALVE_QUEUE_CAPACITY || valve->count > VALVE_QUEUE_CAPACITY) {
        return model_fail(msg, MODEL_INVALID_INPUT, "state blob: %s valve queue head %u, count %u out of range [0, %d)",
                          name, valve->head, valve->count, VALVE_QUEUE_CAPACITY);
    }
    previous = valve->state;
    for (i = 0; i < valve->count; i++) {
        const ValveSwitch *s = &valve->pending[(valve->head + i) % VALVE_QUEUE_CAPACITY];
        if (s->value != 1 - previous || !isfinite(s->t)) {
            return model_fail(msg, MODEL_INVALID_INPUT,
                              "state blob: %s valve pending switch %u (t = %.17g s, value %d) does not follow the one "
                              "before (each switch toggles the state)", name, i, s->t, s->value);
        }
        previous = s->value;
    }
    if (previous != valve->last_command) {
        return model_fail(msg, MODEL_INVALID_INPUT,
                          "state blob: %s valve last command %d differs from the state its queue leads to (%d)",
                          name, valve->last_command, previous);
    }
    return MODEL_OK;
}
