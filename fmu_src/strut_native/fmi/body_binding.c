/* The shared part of the rig's and the quarter car's bindings (see body_binding.h). */
#include <math.h>

#include "body_binding.h"

BodyRows body_rows(const FmuVariableTable *table)
{
    BodyRows rows;
    rows.F_static = fmu_row(table, "F_static");
    rows.F_strut = fmu_row(table, "F_strut");
    rows.z_road = fmu_row(table, "z_road");
    return rows;
}

int body_F_static_set(const FmuContext *context, const BodyRows *rows, double F_static)
{
    return context->explicitly_set[rows->F_static] &&
           F_static != context->table->variables[rows->F_static].start.real;
}

void body_initial_inputs(BodyInputs *in, const FmuContext *context, const BodyRows *rows, double static_force)
{
    if (!context->explicitly_set[rows->F_strut]) {
        in->F_strut = static_force;
    }
}

BodyInputs body_held_inputs(const BodyInputs *in, const unsigned char *fresh, const BodyRows *rows,
                            int step_taken, double F_end, double h_prev)
{
    BodyInputs held = *in;
    if (step_taken) {
        if (!fresh[rows->F_strut]) {
            held.F_strut = F_end;
        }
        if (!fresh[rows->z_road]) {
            held.z_road = in->z_road + in->v_road * h_prev;
        }
    }
    return held;
}

model_status body_check_road(const BodyInputs *in, char *msg)
{
    char r[32];
    if (!isfinite(in->z_road)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input z_road = %s m is not finite", model_repr(r, in->z_road));
    }
    if (!isfinite(in->v_road)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "input v_road = %s m/s is not finite",
                          model_repr(r, in->v_road));
    }
    return MODEL_OK;
}

model_status body_check_inputs(const BodyInputs *in, char *msg)
{
    char r[32];
    model_status status = body_check_road(in, msg);
    if (status == MODEL_OK && !isfinite(in->F_strut)) {
        status = model_fail(msg, MODEL_INVALID_INPUT, "input F_strut = %s N is not finite", model_repr(r, in->F_strut));
    }
    return status;
}
