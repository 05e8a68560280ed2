/* A quarter car: body, wheel and a tyre that can lift off (mirror of strut_physics/quarter_car.py).
 * RK4 over the communication step in whole internal steps of at most max_step, the road linear in
 * time and the strut force held or extrapolated along the line through its last two values. */
#include "quarter_car.h"

#include "parameter_table.h"

#include <math.h>
#include <string.h>

void quarter_car_parameters_default(QuarterCarParameters *p)
{
    QUARTER_CAR_PARAMETER_DEFAULTS(p);  /* generated from the Python dataclass's defaults */
}

model_status quarter_car_parameters_check(const QuarterCarParameters *p, char *msg)
{
    const char *names[5] = {"m_body", "m_wheel", "k_tyre", "g", "max_step"};
    double values[5];
    char r[32];
    int i;
    values[0] = p->m_body;
    values[1] = p->m_wheel;
    values[2] = p->k_tyre;
    values[3] = p->g;
    values[4] = p->max_step;
    for (i = 0; i < 5; i++) {
        if (!(isfinite(values[i]) && values[i] > 0.0)) {
            return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s must be finite and > 0", names[i],
                              model_repr(r, values[i]));
        }
    }
    if (!(isfinite(p->c_tyre) && p->c_tyre >= 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "c_tyre = %s N.s/m must be finite and >= 0",
                          model_repr(r, p->c_tyre));
    }
    if (p->F_static_set && !isfinite(p->F_static)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "F_static = %s N must be finite", model_repr(r, p->F_static));
    }
    return MODEL_OK;
}

double quarter_car_static_force(const QuarterCarParameters *p)
{
    return p->F_static_set ? p->F_static : p->m_body * p->g;
}

model_status quarter_car_init(QuarterCar *c, const QuarterCarParameters *p, int extrapolate_force, char *msg)
{
    model_status status = quarter_car_parameters_check(p, msg);
    if (status != MODEL_OK) {
        return status;
    }
    memset(c, 0, sizeof *c);
    c->params = *p;
    c->extrapolate_force = extrapolate_force ? 1 : 0;
    c->F_body = quarter_car_static_force(p);
    c->F_tyre0 = c->F_body + p->m_wheel * p->g;
    quarter_car_reset(c);
    return MODEL_OK;
}

void quarter_car_reset(QuarterCar *c)
{
    c->t = 0.0;
    c->state[0] = c->state[1] = c->state[2] = c->state[3] = 0.0;
    c->has_F_prev = 0;
    c->F_prev = 0.0;
    c->h_prev = 0.0;
    c->has_F_end = 0;
    c->F_end = 0.0;
}

/* The tyre's force before it is clipped at 0 (the tyre never pulls): where it crosses 0 the wheel lifts off. */
static double tyre_force_unclipped(const QuarterCar *c, double z_wheel, double v_wheel, double z_road, double v_road)
{
    const QuarterCarParameters *p = &c->params;
    return c->F_tyre0 + p->k_tyre * (z_road - z_wheel) + p->c_tyre * (v_road - v_wheel);
}

double quarter_car_tyre_force(const QuarterCar *c, double z_wheel, double v_wheel, double z_road, double v_road)
{
    double f = tyre_force_unclipped(c, z_wheel, v_wheel, z_road, v_road);
    return f > 0.0 ? f : 0.0;
}

void quarter_car_derivatives(const QuarterCar *c, const double s[4], double F_strut, double z_road, double v_road,
                             double d[4])
{
    const QuarterCarParameters *p = &c->params;
    d[0] = s[1];
    d[1] = (F_strut - c->F_body) / p->m_body;
    d[2] = s[3];
    /* F_tyre - F_strut - m_wheel g, written about the static forces so that rest is exactly rest */
    d[3] = ((quarter_car_tyre_force(c, s[2], s[3], z_road, v_road) - c->F_tyre0) - (F_strut - c->F_body)) / p->m_wheel;
}

model_status quarter_car_step(QuarterCar *c, double t, double h, double F_strut, double z_road, double v_road,
                              char *msg)
{
    char r[32];
    double slope = 0.0, hs, state[4], s[4], k1[4], k2[4], k3[4], k4[4];
    long n, i;
    int j;
    if (!isfinite(F_strut)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input F_strut = %s N is not finite", model_repr(r, F_strut));
    }
    if (!isfinite(z_road)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input z_road = %s m is not finite", model_repr(r, z_road));
    }
    if (!isfinite(v_road)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input v_road = %s m/s is not finite", model_repr(r, v_road));
    }
    if (!(isfinite(h) && h > 0.0)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "communication step h = %s s must be finite and > 0",
                          model_repr(r, h));
    }
    if (c->extrapolate_force && c->has_F_prev) {
        slope = (F_strut - c->F_prev) / c->h_prev;
    }
    {
        double steps = ceil(h / c->params.max_step - 1e-9);
        if (!(steps < 2147483647.0)) {
            return model_fail(msg, MODEL_INVALID_INPUT, "communication step h = %s s needs more than 2^31 - 1 "
                              "internal steps", model_repr(r, h));
        }
        n = steps < 1.0 ? 1 : (long)steps;
    }
    hs = h / (double)n;
    memcpy(state, c->state, sizeof state);
    for (i = 0; i < n; i++) {
        double s0 = (double)i * hs, sm, s1, h6;
        sm = s0 + 0.5 * hs;
        s1 = s0 + hs;
        quarter_car_derivatives(c, state, F_strut + slope * s0, z_road + v_road * s0, v_road, k1);
        for (j = 0; j < 4; j++) {
            s[j] = state[j] + 0.5 * hs * k1[j];
        }
        quarter_car_derivatives(c, s, F_strut + slope * sm, z_road + v_road * sm, v_road, k2);
        for (j = 0; j < 4; j++) {
            s[j] = state[j] + 0.5 * hs * k2[j];
        }
        quarter_car_derivatives(c, s, F_strut + slope * sm, z_road + v_road * sm, v_road, k3);
        for (j = 0; j < 4; j++) {
            s[j] = state[j] + hs * k3[j];
        }
        quarter_car_derivatives(c, s, F_strut + slope * s1, z_road + v_road * s1, v_road, k4);
        h6 = hs / 6.0;
        for (j = 0; j < 4; j++) {
            state[j] = state[j] + h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    memcpy(c->state, state, sizeof state);
    c->t = t + h;
    c->has_F_prev = 1;
    c->F_prev = F_strut;
    c->h_prev = h;
    c->has_F_end = 1;
    c->F_end = F_strut + h * slope;
    return MODEL_OK;
}

void quarter_car_outputs(const QuarterCar *c, double F_strut, double z_road, double v_road, QuarterCarOutputs *out)
{
    out->z_body = c->state[0];
    out->v_body = c->state[1];
    out->a_body = (F_strut - c->F_body) / c->params.m_body;
    out->z_wheel = c->state[2];
    out->v_wheel = c->state[3];
    out->x = c->state[0] - c->state[2];
    out->v = c->state[1] - c->state[3];
    out->F_tyre = quarter_car_tyre_force(c, c->state[2], c->state[3], z_road, v_road);
}

/* The switching surface of the tyre's clip, at the car's state: positive while the wheel is on the road. */
double quarter_car_lift_off_indicator(const QuarterCar *c, double z_road, double v_road)
{
    return tyre_force_unclipped(c, c->state[2], c->state[3], z_road, v_road);
}
