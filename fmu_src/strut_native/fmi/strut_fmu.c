/* FMU HydroPneumaticStrut: the strut physics behind the generic FMI layer
 * (the native twin of strut_fmi/strut_adapter.py). */
#include <math.h>
#include <stdlib.h>

#include "fmu_layer.h"
#include "strut_fmu.h"

typedef struct StrutModel {
    Strut *strut;
    size_t row_x;
} StrutModel;

static model_status create(void **out, const void *values, const FmuContext *context, char *msg)
{
    const StrutValues *v = values;
    StrutModel *m;
    model_status status;
    *out = NULL;
    m = calloc(1, sizeof *m);
    if (m == NULL) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "out of memory");
    }
    m->row_x = fmu_row(context->table, "x");
    status = strut_create(&m->strut, &v->par, context->resource_dir, msg);
    if (status == MODEL_OK) {
        status = strut_reset(m->strut, context->start_time, v->in.x, v->in.v, msg);
    }
    if (status != MODEL_OK) {
        strut_free(m->strut);
        free(m);
        return status;
    }
    *out = m;
    return MODEL_OK;
}

static void destroy(void *model)
{
    StrutModel *m = model;
    strut_free(m->strut);
    free(m);
}

/* Until the master commands the valves, they stay where the parameters started them. */
static void initial_inputs(const void *model, void *values, const FmuContext *context)
{
    StrutValues *v = values;
    (void)model;
    if (!context->explicitly_set[fmu_row(context->table, "spring_cmd")]) {
        v->in.spring_cmd = v->par.spring_cmd_start;
    }
    if (!context->explicitly_set[fmu_row(context->table, "damper_cmd")]) {
        v->in.damper_cmd = v->par.damper_cmd_start;
    }
}

static model_status outputs(const void *model, const void *values, const unsigned char *fresh, void *result,
                            char *msg)
{
    const StrutModel *m = model;
    const StrutValues *v = values;
    double x = v->in.x;
    if (!fresh[m->row_x] && strut_has_x_end(m->strut)) {
        x = strut_x_end(m->strut);  /* where the step carried x at rate v */
    }
    return strut_outputs(m->strut, x, v->in.v, &((StrutValues *)result)->out, msg);
}

static model_status step(void *model, double t, double h, const void *values, char *msg)
{
    const StrutValues *v = values;
    return strut_step(((StrutModel *)model)->strut, t, h, v->in.x, v->in.v, v->in.spring_cmd, v->in.damper_cmd,
                      msg);
}

static void get_state(const void *model, void *blob)
{
    strut_get_state(((const StrutModel *)model)->strut, blob);
}

static model_status set_state(void *model, const void *blob, char *msg)
{
    return strut_set_state(((StrutModel *)model)->strut, blob, msg);
}

/* ---- Model Exchange ---- */

static void me_get_states(const void *model, const void *values, double x[])
{
    strut_me_states(((const StrutModel *)model)->strut, ((const StrutValues *)values)->in.v, x);
}

static model_status me_set_states(void *model, const void *values, const double x[], char *msg)
{
    return strut_me_set_states(((StrutModel *)model)->strut, x, ((const StrutValues *)values)->in.v, msg);
}

static void me_nominals(const void *model, double nominal[])
{
    strut_me_nominals(((const StrutModel *)model)->strut, nominal);
}

static model_status me_derivatives(const void *model, const void *values, double dx[], char *msg)
{
    const StrutValues *v = values;
    return strut_me_derivatives(((const StrutModel *)model)->strut, v->in.x, v->in.v, dx, msg);
}

static model_status me_event_indicators(const void *model, double t, const void *values, double z[], char *msg)
{
    const StrutValues *v = values;
    return strut_me_event_indicators(((const StrutModel *)model)->strut, t, v->in.x, v->in.v, z, msg);
}

static model_status me_event(void *model, double t, const void *before_values, const void *values,
                             double *next_event, int *again, char *msg)
{
    const StrutValues *v = values;
    *next_event = INFINITY;  /* a valve switch is a state event (its indicator), not a time event */
    return strut_me_event(((StrutModel *)model)->strut, t, ((const StrutValues *)before_values)->in.x, v->in.x,
                          v->in.v, v->in.spring_cmd, v->in.damper_cmd, again, msg);
}

const FmuModel FMU_MODEL = {strut_state_size, create, destroy, initial_inputs, outputs, step, get_state, set_state,
                            me_get_states, me_set_states, me_nominals, me_derivatives, me_event_indicators,
                            me_event};
