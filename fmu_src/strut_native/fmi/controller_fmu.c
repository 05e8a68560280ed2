/* FMU StrutController: the control unit behind the generic FMI layer
 * (the native twin of strut_fmi/controller_adapter.py). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "controller_fmu.h"
#include "fmu_layer.h"

static const controller_law LAWS[] = {LAW_PASSIVE, LAW_KARNOPP, LAW_HOELSCHER_HUANG, LAW_RAKHEJA_SANKAR,
                                      LAW_COMBINED};
static const controller_law DAMPER_LAWS[] = {LAW_KARNOPP, LAW_HOELSCHER_HUANG, LAW_RAKHEJA_SANKAR};
static const controller_law SPRING_LAWS[] = {LAW_PASSIVE, LAW_KARNOPP, LAW_ACCELERATION};

static size_t state_size(void)
{
    return sizeof(StrutController);
}

/* The parameters from the values, in the order the Python reference checks them. */
static model_status read_parameters(const ControllerFmuParameters *v, ControllerParameters *p, char *msg)
{
    model_status status = controller_law_named("law", v->law, LAWS, 5, &p->law, msg);
    if (status == MODEL_OK) {
        status = controller_law_named("ride_law", v->ride_law, DAMPER_LAWS, 3, &p->ride_law, msg);
    }
    if (status == MODEL_OK) {
        status = controller_law_named("spring_law", v->spring_law, SPRING_LAWS, 3, &p->spring_law, msg);
    }
    p->spring_passive = v->spring_passive;
    p->damper_passive = v->damper_passive;
    p->dwell = v->dwell;
    p->dead_band = v->dead_band;
    p->spring_dead_band = v->spring_dead_band;
    p->f_body = v->f_body;
    p->f_steer = v->f_steer;
    p->steer_rate_on = v->steer_rate_on;
    p->steer_rate_off = v->steer_rate_off;
    p->a_y_on = v->a_y_on;
    p->a_y_off = v->a_y_off;
    p->hold = v->hold;
    return status;
}

static model_status create(void **out, const void *values, const FmuContext *context, char *msg)
{
    const ControllerValues *v = values;
    ControllerParameters p;
    StrutController *c;
    model_status status;
    (void)context;
    *out = NULL;
    memset(&p, 0, sizeof p);
    status = read_parameters(&v->par, &p, msg);
    if (status != MODEL_OK) {
        return status;
    }
    c = calloc(1, sizeof *c);
    if (c == NULL) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "out of memory");
    }
    status = controller_init(c, &p, msg);
    if (status != MODEL_OK) {
        free(c);
        return status;
    }
    *out = c;
    return MODEL_OK;
}

static void destroy(void *model)
{
    free(model);
}

static void initial_inputs(const void *model, void *values, const FmuContext *context)
{
    (void)model;
    (void)values;
    (void)context;
}

/* The commands are states: decided in the last step, not fed through from the inputs. */
static model_status outputs(const void *model, const void *values, const unsigned char *fresh, void *result,
                            char *msg)
{
    ControllerFmuOutputs *o = &((ControllerValues *)result)->out;
    ControllerOutputs c;
    (void)values;
    (void)fresh;
    (void)msg;
    controller_outputs(model, &c);
    o->spring_cmd_fl = c.spring_cmd[0];
    o->damper_cmd_fl = c.damper_cmd[0];
    o->spring_cmd_fr = c.spring_cmd[1];
    o->damper_cmd_fr = c.damper_cmd[1];
    o->spring_cmd_rl = c.spring_cmd[2];
    o->damper_cmd_rl = c.damper_cmd[2];
    o->spring_cmd_rr = c.spring_cmd[3];
    o->damper_cmd_rr = c.damper_cmd[3];
    o->mode = c.mode;
    return MODEL_OK;
}

static model_status step(void *model, double t, double h, const void *values, char *msg)
{
    const ControllerFmuInputs *v = &((const ControllerValues *)values)->in;
    ControllerInputs in;
    in.a_body[0] = v->a_body_fl;
    in.x[0] = v->x_fl;
    in.v[0] = v->v_fl;
    in.a_body[1] = v->a_body_fr;
    in.x[1] = v->x_fr;
    in.v[1] = v->v_fr;
    in.a_body[2] = v->a_body_rl;
    in.x[2] = v->x_rl;
    in.v[2] = v->v_rl;
    in.a_body[3] = v->a_body_rr;
    in.x[3] = v->x_rr;
    in.v[3] = v->v_rr;
    in.steer = v->steer;
    in.a_y = v->a_y;
    return controller_step(model, t, h, &in, msg);
}

static void get_state(const void *model, void *blob)
{
    memcpy(blob, model, sizeof(StrutController));
}

static int valid_switches(const int *state, const double *t_switch)
{
    int i;
    for (i = 0; i < CONTROLLER_CORNERS; i++) {
        if ((state[i] != 0 && state[i] != 1) || isnan(t_switch[i])) {
            return 0;
        }
    }
    return 1;
}

static model_status set_state(void *model, const void *blob, char *msg)
{
    StrutController *c = model, s;
    int i, finite = 1;
    memcpy(&s, blob, sizeof s);
    if (memcmp(&s.params, &c->params, sizeof s.params) != 0) {
        return model_fail(msg, MODEL_INVALID_INPUT, "controller state: it was taken with other parameters");
    }
    for (i = 0; i < CONTROLLER_CORNERS; i++) {
        finite = finite && isfinite(s.v_body[i]) && isfinite(s.a_prev[i]);
    }
    if (!(finite && isfinite(s.steer_prev) && isfinite(s.steer_rate) && !isnan(s.t_active)) ||
        !valid_switches(s.damper, s.damper_t) || !valid_switches(s.spring, s.spring_t) ||
        (s.mode != CONTROLLER_RIDE && s.mode != CONTROLLER_HANDLING)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "controller state: v_body, steer rate, valve states or mode "
                          "out of range (mode = %d)", s.mode);
    }
    *c = s;
    return MODEL_OK;
}

const FmuModel FMU_MODEL = {state_size, create, destroy, initial_inputs, outputs, step, get_state, set_state};
