/* A four-corner vehicle for ride and handling (mirror of strut_physics/vehicle.py, in the same
 * order of operations). RK4 over the communication step in whole internal steps of at most
 * max_step, the roads linear in time, the strut forces held or extrapolated, the steer held. */
#include "vehicle.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

typedef struct VehicleRange {
    const char *name, *unit;
    double low, high;
    int low_open;
    size_t offset;
} VehicleRange;

#define RANGE(name, unit, low, high, open) {#name, unit, low, high, open, offsetof(VehicleParameters, name)}

/* The ranges in field order, as VehicleParameters' metadata gives them (F_static apart). */
static const VehicleRange RANGES[] = {
    RANGE(m_body, "kg", 0.0, 1.0e6, 1),      RANGE(m_wheel, "kg", 0.0, 1.0e5, 1),
    RANGE(wheelbase, "m", 0.0, 20.0, 1),     RANGE(track, "m", 0.0, 10.0, 1),
    RANGE(h_cg, "m", 0.0, 10.0, 1),          RANGE(r_roll, "m", 0.0, 10.0, 1),
    RANGE(r_pitch, "m", 0.0, 10.0, 1),       RANGE(r_yaw, "m", 0.0, 10.0, 1),
    RANGE(k_tyre, "N/m", 0.0, 1.0e9, 1),     RANGE(c_tyre, "N.s/m", 0.0, 1.0e7, 0),
    RANGE(C_alpha, "N/rad", 0.0, 1.0e8, 1),  RANGE(mu, "1", 0.0, 5.0, 1),
    RANGE(n_load, "1", 0.0, 1.0, 1),         RANGE(speed, "m/s", 0.0, 100.0, 1),
    RANGE(seat_x, "m", -20.0, 20.0, 0),      RANGE(seat_y, "m", -10.0, 10.0, 0),
    RANGE(g, "m/s2", 0.0, 100.0, 1),
};
#define N_RANGES (sizeof RANGES / sizeof RANGES[0])

void vehicle_parameters_default(VehicleParameters *p)
{
    p->m_body = 4 * 3186.0;
    p->m_wheel = 350.0;
    p->wheelbase = 3.6;
    p->track = 2.0;
    p->h_cg = 1.5;
    p->r_roll = 0.75;
    p->r_pitch = 1.3;
    p->r_yaw = 1.4;
    p->k_tyre = 1.0e6;
    p->c_tyre = 2000.0;
    p->C_alpha = 2.0e5;
    p->mu = 0.8;
    p->n_load = 0.8;
    p->speed = 15.0;
    p->seat_x = 1.0;
    p->seat_y = -0.5;
    p->g = 9.81;
    p->F_static = 0.0;
    p->F_static_set = 0;
    p->max_step = 1.0e-3;
}

static model_status check_range(const VehicleParameters *p, const VehicleRange *r, char *msg)
{
    char rv[32], rl[32], rh[32];
    double value = *(const double *)((const char *)p + r->offset);
    int low_ok = r->low_open ? value > r->low : value >= r->low;
    if (isfinite(value) && low_ok && value <= r->high) {
        return MODEL_OK;
    }
    return model_fail(msg, MODEL_INVALID_PARAMETER, "vehicle parameter %s = %s %s is outside %s%s, %s]", r->name,
                      model_repr(rv, value), r->unit, r->low_open ? "(" : "[", model_repr(rl, r->low),
                      model_repr(rh, r->high));
}

model_status vehicle_parameters_check(const VehicleParameters *p, char *msg)
{
    char r[32];
    size_t i;
    for (i = 0; i < N_RANGES; i++) {
        model_status status = check_range(p, &RANGES[i], msg);
        if (status != MODEL_OK) {
            return status;
        }
    }
    if (p->F_static_set && !(isfinite(p->F_static) && p->F_static > 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "F_static = %s N must be finite and > 0",
                          model_repr(r, p->F_static));
    }
    {
        VehicleRange max_step = RANGE(max_step, "s", 0.0, 1.0, 1);
        return check_range(p, &max_step, msg);
    }
}

double vehicle_static_force(const VehicleParameters *p)
{
    return p->F_static_set ? p->F_static : p->m_body * p->g / 4.0;
}

model_status vehicle_init(Vehicle *c, const VehicleParameters *p, int extrapolate_force, char *msg)
{
    model_status status = vehicle_parameters_check(p, msg);
    if (status != MODEL_OK) {
        return status;
    }
    memset(c, 0, sizeof *c);
    c->params = *p;
    c->extrapolate_force = extrapolate_force ? 1 : 0;
    c->a = 0.5 * p->wheelbase;
    c->b = c->a;
    c->half_track = 0.5 * p->track;
    c->F_body = vehicle_static_force(p);
    c->F_tyre0 = c->F_body + p->m_wheel * p->g;
    c->I_zz = p->m_body * p->r_yaw * p->r_yaw + 4.0 * p->m_wheel * (c->a * c->a + c->half_track * c->half_track);
    c->W = 4.0 * c->F_body;
    c->m_total = p->m_body + 4.0 * p->m_wheel;
    c->I_xx = p->m_body * p->r_roll * p->r_roll;
    c->I_yy = p->m_body * p->r_pitch * p->r_pitch;
    c->D0 = p->mu * c->F_tyre0;
    vehicle_reset(c);
    return MODEL_OK;
}

void vehicle_reset(Vehicle *c)
{
    c->t = 0.0;
    memset(c->state, 0, sizeof c->state);
    c->has_F_prev = 0;
    memset(c->F_prev, 0, sizeof c->F_prev);
    c->h_prev = 0.0;
    c->has_F_end = 0;
    memset(c->F_end, 0, sizeof c->F_end);
}

static void corner_positions(const Vehicle *c, double X[VEHICLE_CORNERS], double Y[VEHICLE_CORNERS])
{
    X[0] = c->a;
    X[1] = c->a;
    X[2] = -c->b;
    X[3] = -c->b;
    Y[0] = c->half_track;
    Y[1] = -c->half_track;
    Y[2] = c->half_track;
    Y[3] = -c->half_track;
}

static double tyre_vertical(const Vehicle *c, double z_wheel, double v_wheel, double z_road, double v_road)
{
    const VehicleParameters *p = &c->params;
    double f = c->F_tyre0 + p->k_tyre * (z_road - z_wheel) + p->c_tyre * (v_road - v_wheel);
    return f > 0.0 ? f : 0.0;
}

double vehicle_tyre_lateral(const Vehicle *c, double Fz, double alpha)
{
    if (Fz <= 0.0) {
        return 0.0;
    }
    return c->D0 * model_pow(Fz / c->F_tyre0, c->params.n_load) * tanh(c->params.C_alpha * alpha / c->D0);
}

static void tyre_forces(const Vehicle *c, const double s[VEHICLE_STATES], const VehicleInputs *in,
                        double Fz[VEHICLE_CORNERS], double Fy[VEHICLE_CORNERS])
{
    double U = c->params.speed, alpha_f, alpha_r;
    int i;
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        Fz[i] = tyre_vertical(c, s[8 + 2 * i], s[9 + 2 * i], in->z_road[i], in->v_road[i]);
    }
    alpha_f = in->steer - atan((s[6] + c->a * s[7]) / U);
    alpha_r = -atan((s[6] - c->b * s[7]) / U);
    Fy[0] = vehicle_tyre_lateral(c, Fz[0], alpha_f);
    Fy[1] = vehicle_tyre_lateral(c, Fz[1], alpha_f);
    Fy[2] = vehicle_tyre_lateral(c, Fz[2], alpha_r);
    Fy[3] = vehicle_tyre_lateral(c, Fz[3], alpha_r);
}

/* acc = dv_z, dp, dq, a_y, dr of the body from the strut and lateral tyre forces */
static void body_accelerations(const Vehicle *c, const double s[VEHICLE_STATES], const double F_strut[VEHICLE_CORNERS],
                               const double Fy[VEHICLE_CORNERS], double steer, double acc[5])
{
    double cs = cos(steer), sn = sin(steer), Fy_front, Fy_rear, a_y, Mz, dF[VEHICLE_CORNERS], heave, roll, pitch, h;
    int i;
    Fy_front = Fy[0] + Fy[1];
    Fy_rear = Fy[2] + Fy[3];
    a_y = (cs * Fy_front + Fy_rear) / c->m_total;
    Mz = c->a * cs * Fy_front - c->b * Fy_rear + sn * c->half_track * (Fy[0] - Fy[1]);
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        dF[i] = F_strut[i] - c->F_body;
    }
    heave = dF[0] + dF[1] + dF[2] + dF[3];
    roll = c->half_track * (dF[0] - dF[1] + dF[2] - dF[3]);
    pitch = -(c->a * (dF[0] + dF[1]) - c->b * (dF[2] + dF[3]));
    h = c->params.h_cg;
    acc[0] = heave / c->params.m_body;
    acc[1] = (roll + h * c->params.m_body * a_y + c->W * h * s[2]) / c->I_xx;
    acc[2] = pitch / c->I_yy;
    acc[3] = a_y;
    acc[4] = Mz / c->I_zz;
}

void vehicle_derivatives(const Vehicle *c, const double s[VEHICLE_STATES], const VehicleInputs *in,
                         double d[VEHICLE_STATES])
{
    double Fz[VEHICLE_CORNERS], Fy[VEHICLE_CORNERS], acc[5];
    int i;
    tyre_forces(c, s, in, Fz, Fy);
    body_accelerations(c, s, in->F_strut, Fy, in->steer, acc);
    d[0] = s[1];
    d[1] = acc[0];
    d[2] = s[3];
    d[3] = acc[1];
    d[4] = s[5];
    d[5] = acc[2];
    d[6] = acc[3] - c->params.speed * s[7];
    d[7] = acc[4];
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        /* F_tyre - F_strut - m_wheel g, about the static forces so that rest is exactly rest */
        d[8 + 2 * i] = s[9 + 2 * i];
        d[9 + 2 * i] = ((Fz[i] - c->F_tyre0) - (in->F_strut[i] - c->F_body)) / c->params.m_wheel;
    }
}

static model_status check_inputs(const VehicleInputs *in, char *msg)
{
    static const char *corners[VEHICLE_CORNERS] = {"fl", "fr", "rl", "rr"};
    static const char *kinds[3] = {"F_strut", "z_road", "v_road"};
    static const char *units[3] = {"N", "m", "m/s"};
    const double *values[3];
    char r[32];
    int k, i;
    values[0] = in->F_strut;
    values[1] = in->z_road;
    values[2] = in->v_road;
    for (k = 0; k < 3; k++) {
        for (i = 0; i < VEHICLE_CORNERS; i++) {
            if (!isfinite(values[k][i])) {
                return model_fail(msg, MODEL_INVALID_INPUT, "input %s_%s = %s %s is not finite", kinds[k], corners[i],
                                  model_repr(r, values[k][i]), units[k]);
            }
        }
    }
    if (!isfinite(in->steer)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input steer = %s rad is not finite", model_repr(r, in->steer));
    }
    return MODEL_OK;
}

/* The inputs at s into the step: forces along their slopes, roads along their rates. */
static void inputs_at(const VehicleInputs *in, const double slope[VEHICLE_CORNERS], double s, VehicleInputs *at)
{
    int i;
    *at = *in;
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        at->F_strut[i] = in->F_strut[i] + slope[i] * s;
        at->z_road[i] = in->z_road[i] + in->v_road[i] * s;
    }
}

static void rk4(const Vehicle *c, double state[VEHICLE_STATES], double s0, double hs, const VehicleInputs *in,
                const double slope[VEHICLE_CORNERS])
{
    double s[VEHICLE_STATES], k1[VEHICLE_STATES], k2[VEHICLE_STATES], k3[VEHICLE_STATES], k4[VEHICLE_STATES];
    double sm = s0 + 0.5 * hs, s1 = s0 + hs, h6;
    VehicleInputs a, m, b;
    int j;
    inputs_at(in, slope, s0, &a);
    inputs_at(in, slope, sm, &m);
    inputs_at(in, slope, s1, &b);
    vehicle_derivatives(c, state, &a, k1);
    for (j = 0; j < VEHICLE_STATES; j++) {
        s[j] = state[j] + 0.5 * hs * k1[j];
    }
    vehicle_derivatives(c, s, &m, k2);
    for (j = 0; j < VEHICLE_STATES; j++) {
        s[j] = state[j] + 0.5 * hs * k2[j];
    }
    vehicle_derivatives(c, s, &m, k3);
    for (j = 0; j < VEHICLE_STATES; j++) {
        s[j] = state[j] + hs * k3[j];
    }
    vehicle_derivatives(c, s, &b, k4);
    h6 = hs / 6.0;
    for (j = 0; j < VEHICLE_STATES; j++) {
        state[j] = state[j] + h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
}

model_status vehicle_step(Vehicle *c, double t, double h, const VehicleInputs *in, char *msg)
{
    char r[32];
    double slope[VEHICLE_CORNERS] = {0.0, 0.0, 0.0, 0.0}, hs, state[VEHICLE_STATES], steps;
    long n, i;
    int j;
    model_status status = check_inputs(in, msg);
    if (status != MODEL_OK) {
        return status;
    }
    if (!(isfinite(h) && h > 0.0)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "communication step h = %s s must be finite and > 0",
                          model_repr(r, h));
    }
    if (c->extrapolate_force && c->has_F_prev) {
        for (j = 0; j < VEHICLE_CORNERS; j++) {
            slope[j] = (in->F_strut[j] - c->F_prev[j]) / c->h_prev;
        }
    }
    steps = ceil(h / c->params.max_step - 1e-9);
    if (!(steps < 2147483647.0)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "communication step h = %s s needs more than 2^31 - 1 "
                          "internal steps", model_repr(r, h));
    }
    n = steps < 1.0 ? 1 : (long)steps;
    hs = h / (double)n;
    memcpy(state, c->state, sizeof state);
    for (i = 0; i < n; i++) {
        rk4(c, state, (double)i * hs, hs, in, slope);
    }
    memcpy(c->state, state, sizeof state);
    c->t = t + h;
    c->has_F_prev = 1;
    c->has_F_end = 1;
    for (j = 0; j < VEHICLE_CORNERS; j++) {
        c->F_prev[j] = in->F_strut[j];
        c->F_end[j] = in->F_strut[j] + h * slope[j];
    }
    c->h_prev = h;
    return MODEL_OK;
}

void vehicle_outputs(const Vehicle *c, const VehicleInputs *in, VehicleOutputs *out)
{
    const double *s = c->state;
    double Fz[VEHICLE_CORNERS], Fy[VEHICLE_CORNERS], acc[5], X[VEHICLE_CORNERS], Y[VEHICLE_CORNERS], x[4], v[4], a[4];
    double total;
    int i;
    tyre_forces(c, s, in, Fz, Fy);
    body_accelerations(c, s, in->F_strut, Fy, in->steer, acc);
    corner_positions(c, X, Y);
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        x[i] = s[0] + Y[i] * s[2] - X[i] * s[4] - s[8 + 2 * i];
        v[i] = s[1] + Y[i] * s[3] - X[i] * s[5] - s[9 + 2 * i];
        a[i] = acc[0] + Y[i] * acc[1] - X[i] * acc[2];
    }
    out->x_fl = x[0], out->x_fr = x[1], out->x_rl = x[2], out->x_rr = x[3];
    out->v_fl = v[0], out->v_fr = v[1], out->v_rl = v[2], out->v_rr = v[3];
    out->a_body_fl = a[0], out->a_body_fr = a[1], out->a_body_rl = a[2], out->a_body_rr = a[3];
    out->F_tyre_fl = Fz[0], out->F_tyre_fr = Fz[1], out->F_tyre_rl = Fz[2], out->F_tyre_rr = Fz[3];
    out->a_seat = acc[0] + c->params.seat_y * acc[1] - c->params.seat_x * acc[2];
    out->z_cg = s[0];
    out->phi = s[2];
    out->theta = s[4];
    out->phi_rate = s[3];
    out->theta_rate = s[5];
    out->yaw_rate = s[7];
    out->a_y = acc[3];
    total = Fz[0] + Fz[1] + Fz[2] + Fz[3];
    out->ltr = total > 0.0 ? ((Fz[0] + Fz[2]) - (Fz[1] + Fz[3])) / total : 0.0;
}
