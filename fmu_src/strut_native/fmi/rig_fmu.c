/* FMU SprungMassRig: the seed's single-degree-of-freedom rig behind the generic FMI layer
 * (the native twin of strut_fmi/rig_adapter.py). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_layer.h"
#include "rig_fmu.h"

typedef struct RigModel {
    SprungMass rig;
    size_t row_F_strut, row_z_road;
} RigModel;

static size_t state_size(void)
{
    return sizeof(SprungMass);
}

static model_status create(void **out, const void *values, const FmuContext *context, char *msg)
{
    const RigValues *v = values;
    const FmuVariable *F_static = fmu_variable(context->table, "F_static");
    RigParameters p;
    RigModel *m;
    model_status status;
    char r[32];
    *out = NULL;
    rig_parameters_default(&p);
    p.m = v->par.m;
    p.g = v->par.g;
    /* F_static follows m g unless the master set it to something other than its start value
     * (some masters set every parameter to its start value, which must not pin it). */
    p.F_static_set = context->explicitly_set[fmu_row(context->table, "F_static")] &&
                     v->par.F_static != F_static->start.real;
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
    m->row_F_strut = fmu_row(context->table, "F_strut");
    m->row_z_road = fmu_row(context->table, "z_road");
    *out = m;
    return MODEL_OK;
}

static void destroy(void *model)
{
    free(model);
}

/* An unconnected strut force holds the mass in equilibrium. */
static void initial_inputs(const void *model, void *values, const FmuContext *context)
{
    const RigModel *m = model;
    if (!context->explicitly_set[m->row_F_strut]) {
        ((RigValues *)values)->in.F_strut = rig_static_force(&m->rig.params);
    }
}

static model_status outputs(const void *model, const void *values, const unsigned char *fresh, void *result,
                            char *msg)
{
    const RigModel *m = model;
    const RigValues *v = values;
    double F_strut = v->in.F_strut, z_road = v->in.z_road;
    (void)msg;
    if (rig_step_taken(&m->rig)) {  /* after a step: the inputs not set since then as the step held them */
        if (!fresh[m->row_F_strut]) {
            F_strut = rig_F_end(&m->rig);
        }
        if (!fresh[m->row_z_road]) {
            z_road = z_road + v->in.v_road * rig_h_prev(&m->rig);
        }
    }
    rig_outputs(&m->rig, F_strut, z_road, v->in.v_road, &((RigValues *)result)->out);
    return MODEL_OK;
}

static model_status step(void *model, double t, double h, const void *values, char *msg)
{
    const RigValues *v = values;
    char r[32];
    if (!isfinite(v->in.z_road)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input z_road = %s m is not finite", model_repr(r, v->in.z_road));
    }
    if (!isfinite(v->in.v_road)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input v_road = %s m/s is not finite",
                          model_repr(r, v->in.v_road));
    }
    {
        RigModel *m = model;
        model_status status = rig_step(&m->rig, t, h, v->in.F_strut, msg);
        if (status == MODEL_OK) {
            rig_step_actuator(&m->rig, h, v->in.z_road, v->in.v_road);
        }
        return status;
    }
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

const FmuModel FMU_MODEL = {state_size, create, destroy, initial_inputs, outputs, step, get_state, set_state};
