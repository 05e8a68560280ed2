/* FMU SprungMassRig: the seed's single-degree-of-freedom rig behind the generic FMI layer
 * (the native twin of strut_fmi/rig_adapter.py). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_layer.h"
#include "rig_fmu.h"

typedef struct RigModel {
    SprungMass rig;
    BodyRows rows;
} RigModel;

static size_t state_size(void)
{
    return sizeof(SprungMass);
}

static model_status create(void **out, const void *values, const FmuContext *context, char *msg)
{
    const RigValues *v = values;
    BodyRows rows = body_rows(context->table);
    RigParameters p;
    RigModel *m;
    model_status status;
    char r[32];
    *out = NULL;
    memset(&p, 0, sizeof p);  /* padding too: set_state compares the parameters byte for byte */
    rig_parameters_default(&p);
    p.m = v->par.m;
    p.g = v->par.g;
    p.F_static_set = body_F_static_set(context, &rows, v->par.F_static);  /* else it follows m g */
    p.F_static = p.F_static_set ? v->par.F_static : 0.0;
    p.F_bearing = v->par.F_bearing;
    p.v_bearing = v->par.v_bearing;
    p.tau_actuator = v->par.tau_actuator;
    p.F_actuator_max = v->par.F_actuator_max;
    if (!isfinite(v->par.z_body_start)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "parameter z_body_start = %s is not finite",
                          model_repr(r, v->par.z_body_start));
    }
    if (!isfinite(v->par.v_body_start)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "parameter v_body_start = %s is not finite",
                          model_repr(r, v->par.v_body_start));
    }
    m = calloc(1, sizeof *m);
    if (m == NULL) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "out of memory");
    }
    status = rig_init(&m->rig, &p, 1, msg);
    if (status != MODEL_OK) {
        free(m);
        return status;
    }
    rig_reset(&m->rig, v->par.z_body_start, v->par.v_body_start);
    m->rig.t = context->start_time;
    m->rows = rows;
    *out = m;
    return MODEL_OK;
}

static void destroy(void *model)
{
    free(model);
}

static void initial_inputs(const void *model, void *values, const FmuContext *context)
{
    const RigModel *m = model;
    body_initial_inputs(&((RigValues *)values)->in, context, &m->rows, rig_static_force(&m->rig.params));
}

static model_status outputs(const void *model, const void *values, const unsigned char *fresh, void *result,
                            char *msg)
{
    const RigModel *m = model;
    BodyInputs in = body_held_inputs(&((const RigValues *)values)->in, fresh, &m->rows, rig_step_taken(&m->rig),
                                     rig_F_end(&m->rig), rig_h_prev(&m->rig));
    (void)msg;
    rig_outputs(&m->rig, in.F_strut, in.z_road, in.v_road, &((RigValues *)result)->out);
    return MODEL_OK;
}

static model_status step(void *model, double t, double h, const void *values, char *msg)
{
    const RigValues *v = values;
    RigModel *m = model;
    model_status status = body_check_road(&v->in, msg);
    if (status == MODEL_OK) {
        status = rig_step(&m->rig, t, h, v->in.F_strut, msg);
    }
    if (status == MODEL_OK) {
        rig_step_actuator(&m->rig, h, v->in.z_road, v->in.v_road);
    }
    return status;
}

static void get_state(const void *model, void *blob)
{
    memcpy(blob, &((const RigModel *)model)->rig, sizeof(SprungMass));
}

static model_status set_state(void *model, const void *blob, char *msg)
{
    RigModel *m = model;
    SprungMass s;
    memcpy(&s, blob, sizeof s);
    if (memcmp(&s.params, &m->rig.params, sizeof s.params) != 0 || s.extrapolate_force != m->rig.extrapolate_force) {
        return model_fail(msg, MODEL_INVALID_INPUT, "rig state: it was taken with other rig parameters");
    }
    if (!(isfinite(s.t) && isfinite(s.z) && isfinite(s.vz) && isfinite(s.F_prev) && isfinite(s.h_prev) &&
          isfinite(s.F_end) && isfinite(s.z_act)) || (s.has_F_prev != 0 && s.has_F_prev != 1) ||
        (s.has_F_end != 0 && s.has_F_end != 1) || (s.has_z_act != 0 && s.has_z_act != 1)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "rig state: t = %.17g s, z = %.17g m, v = %.17g m/s, F_prev = "
                          "%.17g N, h_prev = %.17g s must be finite", s.t, s.z, s.vz, s.F_prev, s.h_prev);
    }
    m->rig = s;
    return MODEL_OK;
}

/* ---- Model Exchange ---- */

static void me_get_states(const void *model, const void *values, double x[])
{
    rig_me_states(&((const RigModel *)model)->rig, ((const RigValues *)values)->in.z_road, x);
}

static model_status me_set_states(void *model, const void *values, const double x[], char *msg)
{
    int i;
    (void)values;
    for (i = 0; i < RIG_STATE_COUNT; i++) {
        if (!isfinite(x[i])) {
            return model_fail(msg, MODEL_INVALID_INPUT, "rig state %d = %.17g is not finite", i, x[i]);
        }
    }
    rig_me_set_states(&((RigModel *)model)->rig, x);
    return MODEL_OK;
}

static void me_nominals(const void *model, double nominal[])
{
    (void)model;
    nominal[0] = 0.01;  /* 10 mm, 0.1 m/s: the scale of the seed's road inputs */
    nominal[1] = 0.1;
    nominal[2] = 0.01;
}

/* The actuator limit stops the run here as it refuses the co-simulation step. */
static model_status me_derivatives(const void *model, const void *values, double dx[], char *msg)
{
    const RigModel *m = model;
    const RigValues *v = values;
    model_status status = body_check_inputs(&v->in, msg);
    if (status == MODEL_OK) {
        status = rig_actuator_limit(&m->rig, v->in.F_strut, msg);
    }
    if (status == MODEL_OK) {
        rig_me_derivatives(&m->rig, v->in.F_strut, v->in.z_road, dx);
    }
    return status;
}

const FmuModel FMU_MODEL = {state_size, create, destroy, initial_inputs, outputs, step, get_state, set_state,
                            me_get_states, me_set_states, me_nominals, me_derivatives, NULL, NULL};
