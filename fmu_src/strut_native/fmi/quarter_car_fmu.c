/* FMU QuarterCar: body, wheel and tyre behind the generic FMI layer
 * (the native twin of strut_fmi/quarter_car_adapter.py). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_layer.h"
#include "quarter_car_fmu.h"

typedef struct QuarterCarModel {
    QuarterCar car;
    BodyRows rows;
} QuarterCarModel;

static size_t state_size(void)
{
    return sizeof(QuarterCar);
}

static model_status create(void **out, const void *values, const FmuContext *context, char *msg)
{
    const QuarterCarValues *v = values;
    BodyRows rows = body_rows(context->table);
    QuarterCarParameters p;
    QuarterCarModel *m;
    model_status status;
    *out = NULL;
    memset(&p, 0, sizeof p);  /* padding too: set_state compares the parameters byte for byte */
    quarter_car_parameters_default(&p);
    p.m_body = v->par.m_body;
    p.m_wheel = v->par.m_wheel;
    p.k_tyre = v->par.k_tyre;
    p.c_tyre = v->par.c_tyre;
    p.g = v->par.g;
    p.F_static_set = body_F_static_set(context, &rows, v->par.F_static);  /* else it follows m_body g */
    p.F_static = p.F_static_set ? v->par.F_static : 0.0;
    p.max_step = v->par.max_step;
    m = calloc(1, sizeof *m);
    if (m == NULL) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "out of memory");
    }
    status = quarter_car_init(&m->car, &p, 1, msg);
    if (status != MODEL_OK) {
        free(m);
        return status;
    }
    m->car.t = context->start_time;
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
    const QuarterCarModel *m = model;
    body_initial_inputs(&((QuarterCarValues *)values)->in, context, &m->rows, m->car.F_body);
}

static model_status outputs(const void *model, const void *values, const unsigned char *fresh, void *result,
                            char *msg)
{
    const QuarterCarModel *m = model;
    BodyInputs in = body_held_inputs(&((const QuarterCarValues *)values)->in, fresh, &m->rows, m->car.has_F_end,
                                     m->car.F_end, m->car.h_prev);
    (void)msg;
    quarter_car_outputs(&m->car, in.F_strut, in.z_road, in.v_road, &((QuarterCarValues *)result)->out);
    return MODEL_OK;
}

static model_status step(void *model, double t, double h, const void *values, char *msg)
{
    const QuarterCarValues *v = values;
    return quarter_car_step(&((QuarterCarModel *)model)->car, t, h, v->in.F_strut, v->in.z_road, v->in.v_road, msg);
}

static void get_state(const void *model, void *blob)
{
    memcpy(blob, &((const QuarterCarModel *)model)->car, sizeof(QuarterCar));
}

static model_status set_state(void *model, const void *blob, char *msg)
{
    QuarterCarModel *m = model;
    QuarterCar s;
    int j, finite = 1;
    memcpy(&s, blob, sizeof s);
    if (memcmp(&s.params, &m->car.params, sizeof s.params) != 0 || s.extrapolate_force != m->car.extrapolate_force ||
        s.F_body != m->car.F_body || s.F_tyre0 != m->car.F_tyre0) {
        return model_fail(msg, MODEL_INVALID_INPUT, "quarter car state: it was taken with other parameters");
    }
    for (j = 0; j < 4; j++) {
        finite = finite && isfinite(s.state[j]);
    }
    if (!(finite && isfinite(s.t) && isfinite(s.F_prev) && isfinite(s.h_prev) && isfinite(s.F_end)) ||
        (s.has_F_prev != 0 && s.has_F_prev != 1) || (s.has_F_end != 0 && s.has_F_end != 1)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "quarter car state: t = %.17g s, z_body = %.17g m, z_wheel = "
                          "%.17g m, F_prev = %.17g N, h_prev = %.17g s must be finite", s.t, s.state[0], s.state[2],
                          s.F_prev, s.h_prev);
    }
    m->car = s;
    return MODEL_OK;
}

/* ---- Model Exchange ---- */

static void me_get_states(const void *model, const void *values, double x[])
{
    (void)values;
    memcpy(x, ((const QuarterCarModel *)model)->car.state, QUARTER_CAR_STATE_COUNT * sizeof(double));
}

static model_status me_set_states(void *model, const void *values, const double x[], char *msg)
{
    int i;
    (void)values;
    for (i = 0; i < QUARTER_CAR_STATE_COUNT; i++) {
        if (!isfinite(x[i])) {
            return model_fail(msg, MODEL_INVALID_INPUT, "quarter car state %d = %.17g is not finite", i, x[i]);
        }
    }
    memcpy(((QuarterCarModel *)model)->car.state, x, QUARTER_CAR_STATE_COUNT * sizeof(double));
    return MODEL_OK;
}

static void me_nominals(const void *model, double nominal[])
{
    (void)model;
    nominal[0] = 0.01;  /* 10 mm, 0.1 m/s: the scale of the seed's road inputs */
    nominal[1] = 0.1;
    nominal[2] = 0.01;
    nominal[3] = 0.1;
}

static model_status me_derivatives(const void *model, const void *values, double dx[], char *msg)
{
    const QuarterCarModel *m = model;
    const QuarterCarValues *v = values;
    model_status status = body_check_inputs(&v->in, msg);
    if (status == MODEL_OK) {
        quarter_car_derivatives(&m->car, m->car.state, v->in.F_strut, v->in.z_road, v->in.v_road, dx);
    }
    return status;
}

static model_status me_event_indicators(const void *model, double t, const void *values, double z[], char *msg)
{
    const QuarterCarValues *v = values;
    (void)t;
    (void)msg;
    z[0] = quarter_car_lift_off_indicator(&((const QuarterCarModel *)model)->car, v->in.z_road, v->in.v_road);
    return MODEL_OK;
}

const FmuModel FMU_MODEL = {state_size, create, destroy, initial_inputs, outputs, step, get_state, set_state,
                            me_get_states, me_set_states, me_nominals, me_derivatives, me_event_indicators, NULL};
