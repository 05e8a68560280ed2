/* FMU Vehicle4x4: the four-corner vehicle behind the generic FMI layer
 * (the native twin of strut_fmi/vehicle_adapter.py). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_layer.h"
#include "vehicle_fmu.h"

static const char *const FORCE_NAMES[VEHICLE_CORNERS] = {"F_strut_fl", "F_strut_fr", "F_strut_rl", "F_strut_rr"};
static const char *const HEIGHT_NAMES[VEHICLE_CORNERS] = {"z_road_fl", "z_road_fr", "z_road_rl", "z_road_rr"};

typedef struct VehicleModel {
    Vehicle car;
    size_t row_force[VEHICLE_CORNERS], row_height[VEHICLE_CORNERS];
} VehicleModel;

static size_t state_size(void)
{
    return sizeof(Vehicle);
}

static void copy_parameters(const VehicleFmuParameters *v, VehicleParameters *p)
{
    p->m_body = v->m_body;
    p->m_wheel = v->m_wheel;
    p->wheelbase = v->wheelbase;
    p->track = v->track;
    p->h_cg = v->h_cg;
    p->r_roll = v->r_roll;
    p->r_pitch = v->r_pitch;
    p->r_yaw = v->r_yaw;
    p->k_tyre = v->k_tyre;
    p->c_tyre = v->c_tyre;
    p->C_alpha = v->C_alpha;
    p->mu = v->mu;
    p->n_load = v->n_load;
    p->speed = v->speed;
    p->seat_x = v->seat_x;
    p->seat_y = v->seat_y;
    p->g = v->g;
    p->max_step = v->max_step;
}

static model_status create(void **out, const void *values, const FmuContext *context, char *msg)
{
    const VehicleValues *v = values;
    const FmuVariable *F_static = fmu_variable(context->table, "F_static");
    VehicleParameters p;
    VehicleModel *m;
    model_status status;
    int i;
    *out = NULL;
    vehicle_parameters_default(&p);
    copy_parameters(&v->par, &p);
    /* F_static follows m_body g / 4 unless the master set it to something other than its start value. */
    p.F_static_set = context->explicitly_set[fmu_row(context->table, "F_static")] &&
                     v->par.F_static != F_static->start.real;
    p.F_static = p.F_static_set ? v->par.F_static : 0.0;
    m = calloc(1, sizeof *m);
    if (m == NULL) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "out of memory");
    }
    status = vehicle_init(&m->car, &p, 1, msg);
    if (status != MODEL_OK) {
        free(m);
        return status;
    }
    m->car.t = context->start_time;
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        m->row_force[i] = fmu_row(context->table, FORCE_NAMES[i]);
        m->row_height[i] = fmu_row(context->table, HEIGHT_NAMES[i]);
    }
    *out = m;
    return MODEL_OK;
}

static void destroy(void *model)
{
    free(model);
}

/* Unconnected strut forces hold the body in equilibrium. */
static void initial_inputs(const void *model, void *values, const FmuContext *context)
{
    const VehicleModel *m = model;
    double *F = &((VehicleValues *)values)->in.F_strut_fl;
    int i;
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        if (!context->explicitly_set[m->row_force[i]]) {
            F[i] = m->car.F_body;
        }
    }
}

static void gather_inputs(const VehicleFmuInputs *in, VehicleInputs *out)
{
    const double *F = &in->F_strut_fl, *z = &in->z_road_fl, *v = &in->v_road_fl;
    int i;
    for (i = 0; i < VEHICLE_CORNERS; i++) {
        out->F_strut[i] = F[i];
        out->z_road[i] = z[i];
        out->v_road[i] = v[i];
    }
    out->steer = in->steer;
}

static model_status outputs(const void *model, const void *values, const unsigned char *fresh, void *result,
                            char *msg)
{
    const VehicleModel *m = model;
    VehicleInputs in;
    int i;
    (void)msg;
    gather_inputs(&((const VehicleValues *)values)->in, &in);
    if (m->car.has_F_end) {  /* after a step: the inputs not set since then as the step held them */
        for (i = 0; i < VEHICLE_CORNERS; i++) {
            if (!fresh[m->row_force[i]]) {
                in.F_strut[i] = m->car.F_end[i];
            }
            if (!fresh[m->row_height[i]]) {
                in.z_road[i] = in.z_road[i] + in.v_road[i] * m->car.h_prev;
            }
        }
    }
    vehicle_outputs(&m->car, &in, &((VehicleValues *)result)->out);
    return MODEL_OK;
}

static model_status step(void *model, double t, double h, const void *values, char *msg)
{
    VehicleInputs in;
    gather_inputs(&((const VehicleValues *)values)->in, &in);
    return vehicle_step(&((VehicleModel *)model)->car, t, h, &in, msg);
}

static void get_state(const void *model, void *blob)
{
    memcpy(blob, &((const VehicleModel *)model)->car, sizeof(Vehicle));
}

static int all_finite(const double *values, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        if (!isfinite(values[i])) {
            return 0;
        }
    }
    return 1;
}

static model_status set_state(void *model, const void *blob, char *msg)
{
    VehicleModel *m = model;
    Vehicle s;
    memcpy(&s, blob, sizeof s);
    if (memcmp(&s.params, &m->car.params, sizeof s.params) != 0 || s.extrapolate_force != m->car.extrapolate_force ||
        s.F_body != m->car.F_body || s.F_tyre0 != m->car.F_tyre0 || s.I_zz != m->car.I_zz || s.D0 != m->car.D0) {
        return model_fail(msg, MODEL_INVALID_INPUT, "vehicle state: it was taken with other parameters");
    }
    if (!(all_finite(s.state, VEHICLE_STATES) && all_finite(s.F_prev, VEHICLE_CORNERS) &&
          all_finite(s.F_end, VEHICLE_CORNERS) && isfinite(s.t) && isfinite(s.h_prev)) ||
        (s.has_F_prev != 0 && s.has_F_prev != 1) || (s.has_F_end != 0 && s.has_F_end != 1)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "vehicle state: t = %.17g s, z_cg = %.17g m, phi = %.17g rad, "
                          "h_prev = %.17g s and every state and force must be finite", s.t, s.state[0], s.state[2],
                          s.h_prev);
    }
    m->car = s;
    return MODEL_OK;
}

const FmuModel FMU_MODEL = {state_size, create, destroy, initial_inputs, outputs, step, get_state, set_state};
