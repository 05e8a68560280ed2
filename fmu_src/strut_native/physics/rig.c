/* The seed's single-degree-of-freedom rig: a sprung mass on the strut (mirror of strut_physics/rig.py).
 * m dv_body/dt = F_strut - F_static - F_bearing tanh(v_body / v_bearing), RK4 over one step on the
 * strut force held or, with extrapolate_force, continued along the line through its last two values. */
#include "rig.h"

#include "parameter_table.h"

#include <math.h>
#include <string.h>

void rig_parameters_default(RigParameters *p)
{
    RIG_PARAMETER_DEFAULTS(p);  /* generated from the Python dataclass's defaults */
}

model_status rig_parameters_check(const RigParameters *p, char *msg)
{
    const char *names[3] = {"m", "g", "v_bearing"};
    double values[3];
    char r[32];
    int i;
    values[0] = p->m;
    values[1] = p->g;
    values[2] = p->v_bearing;
    for (i = 0; i < 3; i++) {
        if (!(isfinite(values[i]) && values[i] > 0.0)) {
            return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s must be finite and > 0", names[i],
                              model_repr(r, values[i]));
        }
    }
    if (!(isfinite(p->F_bearing) && p->F_bearing >= 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "F_bearing = %s N must be finite and >= 0",
                          model_repr(r, p->F_bearing));
    }
    if (!(isfinite(p->tau_actuator) && p->tau_actuator >= 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "tau_actuator = %s must be finite and >= 0",
                          model_repr(r, p->tau_actuator));
    }
    if (!(isfinite(p->F_actuator_max) && p->F_actuator_max >= 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "F_actuator_max = %s must be finite and >= 0",
                          model_repr(r, p->F_actuator_max));
    }
    if (p->F_static_set && !isfinite(p->F_static)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "F_static = %s N must be finite", model_repr(r, p->F_static));
    }
    return MODEL_OK;
}

double rig_static_force(const RigParameters *p)
{
    return p->F_static_set ? p->F_static : p->m * p->g;
}

model_status rig_init(SprungMass *r, const RigParameters *p, int extrapolate_force, char *msg)
{
    model_status status = rig_parameters_check(p, msg);
    if (status != MODEL_OK) {
        return status;
    }
    memset(r, 0, sizeof *r);
    r->params = *p;
    r->extrapolate_force = extrapolate_force ? 1 : 0;
    rig_reset(r, 0.0, 0.0);
    return MODEL_OK;
}

void rig_reset(SprungMass *r, double z0, double v0)
{
    r->t = 0.0;
    r->z = z0;
    r->vz = v0;
    r->has_F_prev = 0;
    r->F_prev = 0.0;
    r->h_prev = 0.0;
    r->has_F_end = 0;
    r->F_end = 0.0;
    r->has_z_act = 0;
    r->z_act = 0.0;
}

double rig_acceleration(const SprungMass *r, double F_strut, double v_body)
{
    const RigParameters *p = &r->params;
    double F_b = p->F_bearing != 0.0 ? p->F_bearing * tanh(v_body / p->v_bearing) : 0.0;
    return (F_strut - rig_static_force(p) - F_b) / p->m;
}

void rig_actuator(const SprungMass *r, double z_road, double v_road, double *z_act, double *v_act)
{
    double tau = r->params.tau_actuator, z;
    if (tau == 0.0) {
        *z_act = z_road;
        *v_act = v_road;
        return;
    }
    z = r->has_z_act ? r->z_act : z_road;
    *z_act = z;
    *v_act = (z_road - z) / tau;
}

/* The lag's exact solution over [t, t + h] for the road z_road + v_road s. */
void rig_step_actuator(SprungMass *r, double h, double z_road, double v_road)
{
    double tau = r->params.tau_actuator, z0;
    if (tau == 0.0) {
        return;
    }
    z0 = r->has_z_act ? r->z_act : z_road;
    r->z_act = z_road + v_road * h - v_road * tau + (z0 - z_road + v_road * tau) * exp(-h / tau);
    r->has_z_act = 1;
}

model_status rig_actuator_limit(const SprungMass *r, double F_strut, char *msg)
{
    char s[32], l[32];
    if (r->params.F_actuator_max > 0.0 && fabs(F_strut) > r->params.F_actuator_max) {
        return model_fail(msg, MODEL_ACTUATOR_LIMIT, "actuator force |F_strut| = %s N exceeds the actuator's limit "
                          "F_actuator_max = %s N: the rig stops here, as the seed's sweep aborted",
                          model_repr(s, fabs(F_strut)), model_repr(l, r->params.F_actuator_max));
    }
    return MODEL_OK;
}

model_status rig_step(SprungMass *r, double t, double h, double F_strut, char *msg)
{
    char s[32];
    double slope = 0.0, z, vz, F_mid, a1, a2, a3, a4;
    if (!isfinite(F_strut)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input F_strut = %s N is not finite", model_repr(s, F_strut));
    }
    if (!(isfinite(h) && h > 0.0)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "communication step h = %s s must be finite and > 0",
                          model_repr(s, h));
    }
    if (rig_actuator_limit(r, F_strut, msg) != MODEL_OK) {
        return MODEL_ACTUATOR_LIMIT;
    }
    if (r->extrapolate_force && r->has_F_prev) {
        slope = (F_strut - r->F_prev) / r->h_prev;
    }
    z = r->z;
    vz = r->vz;
    F_mid = F_strut + 0.5 * h * slope;
    a1 = rig_acceleration(r, F_strut, vz);
    a2 = rig_acceleration(r, F_mid, vz + 0.5 * h * a1);
    a3 = rig_acceleration(r, F_mid, vz + 0.5 * h * a2);
    a4 = rig_acceleration(r, F_strut + h * slope, vz + h * a3);
    r->z = z + h * vz + h * h / 6.0 * (a1 + a2 + a3);
    r->vz = vz + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    r->t = t + h;
    r->has_F_prev = 1;
    r->F_prev = F_strut;
    r->h_prev = h;
    r->has_F_end = 1;
    r->F_end = F_strut + h * slope;
    return MODEL_OK;
}

void rig_outputs(const SprungMass *r, double F_strut, double z_road, double v_road, RigOutputs *out)
{
    double z_act, v_act;
    rig_actuator(r, z_road, v_road, &z_act, &v_act);
    out->z_body = r->z;
    out->v_body = r->vz;
    out->a_body = rig_acceleration(r, F_strut, r->vz);
    out->x = r->z - z_act;
    out->v = r->vz - v_act;
    out->z_actuator = z_act;
}

int rig_step_taken(const SprungMass *r)
{
    return r->has_F_end;
}

double rig_F_end(const SprungMass *r)
{
    return r->F_end;
}

double rig_h_prev(const SprungMass *r)
{
    return r->h_prev;
}

/* ---- Model Exchange: the equations rig_step integrates ---------------------------------------- */

void rig_me_states(const SprungMass *r, double z_road, double x[RIG_STATE_COUNT])
{
    x[0] = r->z;
    x[1] = r->vz;
    x[2] = r->has_z_act ? r->z_act : z_road;
}

void rig_me_set_states(SprungMass *r, const double x[RIG_STATE_COUNT])
{
    r->z = x[0];
    r->vz = x[1];
    if (r->params.tau_actuator != 0.0) {
        r->z_act = x[2];
        r->has_z_act = 1;
    }
}

void rig_me_derivatives(const SprungMass *r, double F_strut, double z_road, double d[RIG_STATE_COUNT])
{
    double z_act, v_act;
    rig_actuator(r, z_road, 0.0, &z_act, &v_act);  /* the lag's rate (v_road is read only without a lag) */
    d[0] = r->vz;
    d[1] = rig_acceleration(r, F_strut, r->vz);
    d[2] = r->params.tau_actuator == 0.0 ? 0.0 : v_act;
}
