/* The semi-active control unit (mirror of strut_physics/controller.py, function for function). */
#include "controller.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define CONTROLLER_PI 3.14159265358979323846
#define DWELL_SLACK 1e-12

static const char *const LAW_NAMES[] = {"passive", "karnopp", "hoelscher-huang", "rakheja-sankar", "combined",
                                        "acceleration"};
static const char *const CORNER_NAMES[CONTROLLER_CORNERS] = {"fl", "fr", "rl", "rr"};

model_status controller_law_named(const char *what, const char *name, const controller_law *allowed, int count,
                                  controller_law *law, char *msg)
{
    char r[128], choices[256] = "";
    int i;
    for (i = 0; i < count; i++) {
        if (name != NULL && strcmp(name, LAW_NAMES[allowed[i]]) == 0) {
            *law = allowed[i];
            return MODEL_OK;
        }
        if (i > 0) {
            strcat(choices, ", ");
        }
        strcat(choices, LAW_NAMES[allowed[i]]);
    }
    return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s is not one of %s", what,
                      model_repr_str(r, sizeof r, name != NULL ? name : ""), choices);
}

static model_status check_nonnegative(const char *name, double value, const char *unit, char *msg)
{
    char r[32];
    if (!(isfinite(value) && value >= 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s%s%s must be finite and >= 0", name,
                          model_repr(r, value), unit[0] ? " " : "", unit);
    }
    return MODEL_OK;
}

model_status controller_parameters_check(const ControllerParameters *p, char *msg)
{
    const char *names[10] = {"dwell", "dead_band", "spring_dead_band", "f_body", "f_steer", "steer_rate_on",
                             "steer_rate_off", "a_y_on", "a_y_off", "hold"};
    const char *units[10] = {"s", "", "", "Hz", "Hz", "rad/s", "rad/s", "m/s2", "m/s2", "s"};
    double values[10];
    char r[32], r2[32];
    int i;
    model_status status;
    if (p->spring_passive != 0 && p->spring_passive != 1) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "spring_passive = %d must be 0 or 1", p->spring_passive);
    }
    if (p->damper_passive != 0 && p->damper_passive != 1) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "damper_passive = %d must be 0 or 1", p->damper_passive);
    }
    values[0] = p->dwell;
    values[1] = p->dead_band;
    values[2] = p->spring_dead_band;
    values[3] = p->f_body;
    values[4] = p->f_steer;
    values[5] = p->steer_rate_on;
    values[6] = p->steer_rate_off;
    values[7] = p->a_y_on;
    values[8] = p->a_y_off;
    values[9] = p->hold;
    for (i = 0; i < 10; i++) {
        status = check_nonnegative(names[i], values[i], units[i], msg);
        if (status != MODEL_OK) {
            return status;
        }
    }
    for (i = 3; i < 5; i++) {
        if (values[i] <= 0.0) {
            return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s Hz must be > 0", names[i], model_repr(r, values[i]));
        }
    }
    for (i = 5; i < 9; i += 2) {
        if (values[i] > 0.0 && values[i + 1] > values[i]) {
            return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s must not exceed %s = %s (the hysteresis runs "
                              "the other way)", names[i + 1], model_repr(r, values[i + 1]), names[i],
                              model_repr(r2, values[i]));
        }
    }
    return MODEL_OK;
}

void controller_switch(int *state, double *t_switch, double s, double t, double dead_band, double dwell)
{
    int want = s > dead_band ? 1 : s < -dead_band ? 0 : *state;
    if (want != *state && t - *t_switch >= dwell - DWELL_SLACK) {
        *state = want;
        *t_switch = t;
    }
}

double controller_damper_product(controller_law law, double a_body, double x, double v_rel, double v_body)
{
    if (law == LAW_KARNOPP) {
        return v_body * v_rel;
    }
    if (law == LAW_HOELSCHER_HUANG) {
        return a_body * v_rel;
    }
    return -x * v_rel;  /* rakheja-sankar; the laws are checked when the parameters are read */
}

double controller_spring_product(controller_law law, double a_body, double x, double v_body)
{
    return law == LAW_KARNOPP ? x * v_body : x * a_body;
}

void controller_leaky_coefficients(double f_cut, double h, double *decay, double *gain)
{
    *decay = exp(-2.0 * CONTROLLER_PI * f_cut * h);
    *gain = (1.0 - *decay) / (2.0 * CONTROLLER_PI * f_cut);
}

double controller_leaky_integrate(double v, double a, int has_a_prev, double a_prev, double decay, double gain)
{
    double a_mean = has_a_prev ? 0.5 * (a + a_prev) : a;
    return decay * v + gain * a_mean;
}

double controller_low_pass_decay(double f_cut, double h)
{
    return exp(-2.0 * CONTROLLER_PI * f_cut * h);
}

double controller_filtered_derivative(double rate, double value, double previous, double h, double decay)
{
    double raw = (value - previous) / h;
    return decay * rate + (1.0 - decay) * raw;
}

void controller_handling_mode(int *mode, double *t_active, double steer_rate, double a_y, double t,
                              const ControllerParameters *p)
{
    int use_steer = p->steer_rate_on > 0.0, use_a_y = p->a_y_on > 0.0;
    int triggered = (use_steer && fabs(steer_rate) > p->steer_rate_on) || (use_a_y && fabs(a_y) > p->a_y_on);
    int calm;
    if (*mode == CONTROLLER_RIDE) {
        if (triggered) {
            *mode = CONTROLLER_HANDLING;
            *t_active = t;
        }
        return;
    }
    calm = (!use_steer || fabs(steer_rate) < p->steer_rate_off) && (!use_a_y || fabs(a_y) < p->a_y_off);
    if (!calm) {
        *t_active = t;
    } else if (t - *t_active >= p->hold - DWELL_SLACK) {
        *mode = CONTROLLER_RIDE;
    }
}

model_status controller_init(StrutController *c, const ControllerParameters *p, char *msg)
{
    model_status status = controller_parameters_check(p, msg);
    if (status != MODEL_OK) {
        return status;
    }
    memset(c, 0, sizeof *c);
    c->params = *p;
    controller_reset(c);
    return MODEL_OK;
}

void controller_reset(StrutController *c)
{
    int i;
    for (i = 0; i < CONTROLLER_CORNERS; i++) {
        c->v_body[i] = 0.0;
        c->has_a_prev[i] = 0;
        c->a_prev[i] = 0.0;
        c->damper[i] = c->spring[i] = 0;
        c->damper_t[i] = c->spring_t[i] = -INFINITY;
    }
    c->has_steer_prev = 0;
    c->steer_prev = 0.0;
    c->steer_rate = 0.0;
    c->mode = CONTROLLER_RIDE;
    c->t_active = -INFINITY;
}

/* The damper law outside handling mode, or LAW_PASSIVE for a passive damper. */
static controller_law damper_law(const ControllerParameters *p)
{
    return p->law == LAW_COMBINED ? p->ride_law : p->law;
}

static model_status check_inputs(const ControllerInputs *in, double h, char *msg)
{
    static const char *const quantities[3] = {"a_body", "x", "v"};
    char r[32];
    int i, q;
    for (i = 0; i < CONTROLLER_CORNERS; i++) {
        const double values[3] = {in->a_body[i], in->x[i], in->v[i]};
        for (q = 0; q < 3; q++) {
            if (!isfinite(values[q])) {
                return model_fail(msg, MODEL_INVALID_INPUT, "input %s_%s = %s is not finite", quantities[q],
                                  CORNER_NAMES[i], model_repr(r, values[q]));
            }
        }
    }
    if (!isfinite(in->steer)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input steer = %s is not finite", model_repr(r, in->steer));
    }
    if (!isfinite(in->a_y)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input a_y = %s is not finite", model_repr(r, in->a_y));
    }
    if (!(isfinite(h) && h > 0.0)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "communication step h = %s s must be finite and > 0",
                          model_repr(r, h));
    }
    return MODEL_OK;
}

static void corner(StrutController *c, int i, double t, double a_body, double x, double v_rel, double decay,
                   double gain)
{
    const ControllerParameters *p = &c->params;
    controller_law law = damper_law(p);
    double s;
    c->v_body[i] = controller_leaky_integrate(c->v_body[i], a_body, c->has_a_prev[i], c->a_prev[i], decay, gain);
    c->a_prev[i] = a_body;
    c->has_a_prev[i] = 1;
    if (law != LAW_PASSIVE) {
        s = controller_damper_product(law, a_body, x, v_rel, c->v_body[i]);
        controller_switch(&c->damper[i], &c->damper_t[i], s, t, p->dead_band, p->dwell);
    }
    if (p->spring_law != LAW_PASSIVE) {
        s = controller_spring_product(p->spring_law, a_body, x, c->v_body[i]);
        controller_switch(&c->spring[i], &c->spring_t[i], s, t, p->spring_dead_band, p->dwell);
    }
}

model_status controller_step(StrutController *c, double t, double h, const ControllerInputs *in, char *msg)
{
    const ControllerParameters *p = &c->params;
    double decay, gain;
    int i;
    model_status status = check_inputs(in, h, msg);
    if (status != MODEL_OK) {
        return status;
    }
    controller_leaky_coefficients(p->f_body, h, &decay, &gain);
    for (i = 0; i < CONTROLLER_CORNERS; i++) {
        corner(c, i, t, in->a_body[i], in->x[i], in->v[i], decay, gain);
    }
    if (c->has_steer_prev) {
        c->steer_rate = controller_filtered_derivative(c->steer_rate, in->steer, c->steer_prev, h,
                                                       controller_low_pass_decay(p->f_steer, h));
    }
    c->steer_prev = in->steer;
    c->has_steer_prev = 1;
    if (p->law == LAW_COMBINED) {
        controller_handling_mode(&c->mode, &c->t_active, c->steer_rate, in->a_y, t, p);
    }
    return MODEL_OK;
}

void controller_outputs(const StrutController *c, ControllerOutputs *out)
{
    const ControllerParameters *p = &c->params;
    int handling = c->mode == CONTROLLER_HANDLING, i;
    for (i = 0; i < CONTROLLER_CORNERS; i++) {
        int spring = p->spring_law != LAW_PASSIVE ? c->spring[i] : p->spring_passive;
        int damper = damper_law(p) != LAW_PASSIVE ? c->damper[i] : p->damper_passive;
        out->spring_cmd[i] = handling ? 1 : spring;
        out->damper_cmd[i] = handling ? 1 : damper;
    }
    out->mode = c->mode;
}
