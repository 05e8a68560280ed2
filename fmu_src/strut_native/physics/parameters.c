/* Typed, checked parameters of the strut (mirror of strut_physics/parameters.py).
 * Defaults: the seed's SDOF rig (SDOFsim.m). The field table carries the dataclass metadata
 * (unit, range, description) and drives strut_parameters_check, as fields() drives __post_init__. */
#include "parameters.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.141592653589793

const char *const STRUT_GAS_MODELS[] = {"bwr", "bwr_seed_cv", "ideal", "coolprop", "polytropic", "anelastic", NULL};

const StrutParameterInfo STRUT_PARAMETER_INFO[] = {
    {"p_static", PARAM_REAL, offsetof(StrutParameters, p_static), "Pa", 0.0, 100000000.0, 1,
     "static gas pressure (absolute)"},
    {"T_static", PARAM_REAL, offsetof(StrutParameters, T_static), "K", 0.0, 1000.0, 1,
     "gas temperature at the static charge"},
    {"T_ambient", PARAM_REAL, offsetof(StrutParameters, T_ambient), "K", 0.0, 1000.0, 1,
     "ambient temperature of the heat transfer"},
    {"V1_static", PARAM_REAL, offsetof(StrutParameters, V1_static), "m3", 0.0, 1.0, 1,
     "static gas volume, accumulator 1 (always connected)"},
    {"V2_static", PARAM_REAL, offsetof(StrutParameters, V2_static), "m3", 0.0, 1.0, 1,
     "static gas volume, accumulator 2 (behind the spring valve)"},
    {"tau_thermal", PARAM_REAL, offsetof(StrutParameters, tau_thermal), "s", 0.0, 1000000.0, 1,
     "thermal time constant of the accumulators"},
    {"gas_model", PARAM_STR, offsetof(StrutParameters, gas_model), "", 0.0, 0.0, 0,
     "gas model: bwr, bwr_seed_cv, ideal, coolprop, polytropic, anelastic"},
    {"polytropic_n", PARAM_REAL, offsetof(StrutParameters, polytropic_n), "1", 1.0, 2.0, 0,
     "polytropic exponent (gas_model polytropic/anelastic)"},
    {"anelastic_k1", PARAM_REAL, offsetof(StrutParameters, anelastic_k1), "N/m", 0.0, 1000000000.0, 1,
     "anelastic series spring, at the strut"},
    {"anelastic_c", PARAM_REAL, offsetof(StrutParameters, anelastic_c), "N.s/m", 0.0, 1000000000.0, 1,
     "anelastic series damper, at the strut"},
    {"V_floor_fraction", PARAM_REAL, offsetof(StrutParameters, V_floor_fraction), "1", 0.0, 1.0, 1,
     "gas volume floor as a fraction of the static volume (bottoming)"},
    {"d_piston", PARAM_REAL, offsetof(StrutParameters, d_piston), "m", 0.0, 1.0, 1,
     "strut piston diameter"},
    {"d_pipe", PARAM_REAL, offsetof(StrutParameters, d_pipe), "m", 0.0, 1.0, 1,
     "pipe bore (all three pipes)"},
    {"l_pipe", PARAM_REAL, offsetof(StrutParameters, l_pipe), "m", 0.0, 100.0, 1,
     "pipe length (each pipe)"},
    {"rho_oil", PARAM_REAL, offsetof(StrutParameters, rho_oil), "kg/m3", 0.0, 20000.0, 1,
     "oil density"},
    {"R_flow", PARAM_REAL, offsetof(StrutParameters, R_flow), "Pa.s/m3", 0.0, 1000000000000.0, 0,
     "linear flow loss per branch (seed SDOFsim.m: 745.3 N s/m at the piston)"},
    {"m_piston", PARAM_REAL, offsetof(StrutParameters, m_piston), "kg", 0.0, 10000.0, 0,
     "strut piston mass (reported in the added mass)"},
    {"F_coulomb", PARAM_REAL, offsetof(StrutParameters, F_coulomb), "N", 0.0, 1000000.0, 0,
     "peak dry friction, bearings and seals lumped"},
    {"v_friction", PARAM_REAL, offsetof(StrutParameters, v_friction), "m/s", 0.0, 10.0, 1,
     "speed scale of the tanh-smoothed friction"},
    {"x_min", PARAM_REAL, offsetof(StrutParameters, x_min), "m", -10.0, 0.0, 0,
     "compression end stop (extension coordinate)"},
    {"x_max", PARAM_REAL, offsetof(StrutParameters, x_max), "m", 0.0, 10.0, 0,
     "rebound end stop"},
    {"k_stop", PARAM_REAL, offsetof(StrutParameters, k_stop), "N/m", 0.0, 1000000000000.0, 1,
     "end-stop stiffness at contact"},
    {"stop_progression", PARAM_REAL, offsetof(StrutParameters, stop_progression), "m", 0.0, 10.0, 1,
     "penetration that doubles the end-stop stiffness"},
    {"stop_max_penetration", PARAM_REAL, offsetof(StrutParameters, stop_max_penetration), "m", 0.0, 10.0, 1,
     "penetration of an end stop that is refused as driven past the stroke"},
    {"damper_fitted", PARAM_BOOL, offsetof(StrutParameters, damper_fitted), "", 0.0, 0.0, 0,
     "damper pack present (False: the characterisation rig)"},
    {"damper_table", PARAM_STR, offsetof(StrutParameters, damper_table), "", 0.0, 0.0, 0,
     "CSV file of the damper tables (v, D_on, D_off); empty = built-in"},
    {"valve_delay_fraction", PARAM_REAL, offsetof(StrutParameters, valve_delay_fraction), "1", 0.0, 1.0, 0,
     "delay as a fraction of the 5-95 % response time"},
    {"spring_t_response_0", PARAM_REAL, offsetof(StrutParameters, spring_t_response_0), "s", -INFINITY, INFINITY, 0,
     "spring valve opening (stiff to soft, measured: seed 4.5.2): response time at zero force difference"},
    {"spring_t_response_slope", PARAM_REAL, offsetof(StrutParameters, spring_t_response_slope), "s/N", -INFINITY, INFINITY, 0,
     "spring valve opening: decrease of the response time per N of force difference"},
    {"spring_t_response_min", PARAM_REAL, offsetof(StrutParameters, spring_t_response_min), "s", 0.0, 10.0, 0,
     "spring valve opening: shortest response time"},
    {"spring_t_response_max", PARAM_REAL, offsetof(StrutParameters, spring_t_response_max), "s", 0.0, 10.0, 0,
     "spring valve opening: longest response time"},
    {"damper_t_response_fast", PARAM_REAL, offsetof(StrutParameters, damper_t_response_fast), "s", -INFINITY, INFINITY, 0,
     "damper valve closing (soft to hard, measured: seed 4.5.2): response time at and above the knee speed"},
    {"damper_t_response_curvature", PARAM_REAL, offsetof(StrutParameters, damper_t_response_curvature), "s.s2/m2", -INFINITY, INFINITY, 0,
     "damper valve closing: curvature of the response parabola"},
    {"damper_v_knee", PARAM_REAL, offsetof(StrutParameters, damper_v_knee), "m/s", 0.0, 100.0, 1,
     "damper valve closing: speed where the parabola ends"},
    {"damper_t_response_min", PARAM_REAL, offsetof(StrutParameters, damper_t_response_min), "s", 0.0, 10.0, 0,
     "damper valve closing: shortest response time"},
    {"damper_t_response_max", PARAM_REAL, offsetof(StrutParameters, damper_t_response_max), "s", 0.0, 10.0, 0,
     "damper valve closing: longest response time"},
    {"spring_cmd_start", PARAM_INT, offsetof(StrutParameters, spring_cmd_start), "", 0.0, 1.0, 0,
     "spring valve state at t = 0 (1 = stiff)"},
    {"damper_cmd_start", PARAM_INT, offsetof(StrutParameters, damper_cmd_start), "", 0.0, 1.0, 0,
     "damper valve state at t = 0 (1 = hard)"},
    {"max_step", PARAM_REAL, offsetof(StrutParameters, max_step), "s", 0.0, 0.01, 1,
     "longest internal integration step (RK4); the flow mode needs < 0.01 s"},
    {"spring_close_t_response_0", PARAM_REAL, offsetof(StrutParameters, spring_close_t_response_0), "s", -INFINITY, INFINITY, 0,
     "spring valve closing (soft to stiff; assumed: seed 3.2.5's 'approximately 130 ms' with the valve open): response time at zero force difference"},
    {"spring_close_t_response_slope", PARAM_REAL, offsetof(StrutParameters, spring_close_t_response_slope), "s/N", -INFINITY, INFINITY, 0,
     "spring valve closing (assumed: the opening slope): decrease of the response time per N of force difference"},
    {"spring_close_t_response_min", PARAM_REAL, offsetof(StrutParameters, spring_close_t_response_min), "s", 0.0, 10.0, 0,
     "spring valve closing (assumed: as opening): shortest response time"},
    {"spring_close_t_response_max", PARAM_REAL, offsetof(StrutParameters, spring_close_t_response_max), "s", 0.0, 10.0, 0,
     "spring valve closing (assumed: seed 3.2.5): longest response time"},
    {"damper_open_t_response_fast", PARAM_REAL, offsetof(StrutParameters, damper_open_t_response_fast), "s", -INFINITY, INFINITY, 0,
     "damper valve opening (hard to soft; assumed: as closing): response time at and above the knee speed"},
    {"damper_open_t_response_curvature", PARAM_REAL, offsetof(StrutParameters, damper_open_t_response_curvature), "s.s2/m2", -INFINITY, INFINITY, 0,
     "damper valve opening (assumed: as closing): curvature of the response parabola"},
    {"damper_open_v_knee", PARAM_REAL, offsetof(StrutParameters, damper_open_v_knee), "m/s", 0.0, 100.0, 1,
     "damper valve opening (assumed: as closing): speed where the parabola ends"},
    {"damper_open_t_response_min", PARAM_REAL, offsetof(StrutParameters, damper_open_t_response_min), "s", 0.0, 10.0, 0,
     "damper valve opening (assumed: as closing): shortest response time"},
    {"damper_open_t_response_max", PARAM_REAL, offsetof(StrutParameters, damper_open_t_response_max), "s", 0.0, 10.0, 0,
     "damper valve opening (assumed: as closing): longest response time"},
    {"spring_valve_Q_rated", PARAM_REAL, offsetof(StrutParameters, spring_valve_Q_rated), "m3/s", 0.0, 1.0, 1,
     "rated flow of the spring valve (seed 4.5.1: 1000 l/min)"},
    {"spring_valve_dp_rated", PARAM_REAL, offsetof(StrutParameters, spring_valve_dp_rated), "Pa", 0.0, 100000000.0, 0,
     "pressure drop of the open spring valve at its rated flow: dp = k Q|Q|, k = dp_rated / Q_rated^2 (assumed 5 bar; the seed gives none); 0: no drop"},
    {"damper_annulus_area", PARAM_REAL, offsetof(StrutParameters, damper_annulus_area), "m2", 0.0, 1.0, 0,
     "effective annulus area of the damper pack in rebound: rebound damping is at most (p_static - p_vapour) times it, where the oil would cavitate (seed 4.4.2; assumed: a 50 mm piston on a 25 mm rod); 0: no limit"},
    {"p_vapour", PARAM_REAL, offsetof(StrutParameters, p_vapour), "Pa", 0.0, 1000000.0, 0,
     "oil vapour (air-release) pressure, absolute, of the rebound cavitation limit"},
    {"damper_scale_hard_compression", PARAM_REAL, offsetof(StrutParameters, damper_scale_hard_compression), "1", 0.0, 100.0, 1,
     "factor on the hard (on) table's force in compression (v < 0)"},
    {"damper_scale_hard_rebound", PARAM_REAL, offsetof(StrutParameters, damper_scale_hard_rebound), "1", 0.0, 100.0, 1,
     "factor on the hard (on) table's force in rebound (v > 0)"},
    {"damper_scale_soft_compression", PARAM_REAL, offsetof(StrutParameters, damper_scale_soft_compression), "1", 0.0, 100.0, 1,
     "factor on the soft (off) table's force in compression (v < 0)"},
    {"damper_scale_soft_rebound", PARAM_REAL, offsetof(StrutParameters, damper_scale_soft_rebound), "1", 0.0, 100.0, 1,
     "factor on the soft (off) table's force in rebound (v > 0)"},
};

const size_t STRUT_PARAMETER_COUNT = sizeof STRUT_PARAMETER_INFO / sizeof STRUT_PARAMETER_INFO[0];

void strut_parameters_default(StrutParameters *p)
{
    memset(p, 0, sizeof *p);
    p->p_static = 9420000.0;
    p->T_static = 293.0;
    p->T_ambient = 293.0;
    p->V1_static = 0.00035;
    p->V2_static = 0.0006;
    p->tau_thermal = 6.0;
    p->gas_model = "bwr";
    p->polytropic_n = 1.6;
    p->anelastic_k1 = 3000.0;
    p->anelastic_c = 2500.0;
    p->V_floor_fraction = 0.1;
    p->d_piston = 0.065;
    p->d_pipe = 0.0245;
    p->l_pipe = 0.3;
    p->rho_oil = 917.0;
    p->R_flow = 67690000.0;
    p->m_piston = 10.0;
    p->F_coulomb = 200.0;
    p->v_friction = 0.001;
    p->x_min = -0.1;
    p->x_max = 0.1;
    p->k_stop = 1000000.0;
    p->stop_progression = 0.01;
    p->stop_max_penetration = 0.03;
    p->damper_fitted = 1;
    p->damper_table = "";
    p->valve_delay_fraction = 0.5;
    p->spring_t_response_0 = 0.17;
    p->spring_t_response_slope = 1e-05;
    p->spring_t_response_min = 0.07;
    p->spring_t_response_max = 0.17;
    p->damper_t_response_fast = 0.04;
    p->damper_t_response_curvature = 0.42;
    p->damper_v_knee = 0.5;
    p->damper_t_response_min = 0.04;
    p->damper_t_response_max = 0.145;
    p->spring_cmd_start = 0;
    p->damper_cmd_start = 0;
    p->max_step = 0.001;
    p->spring_close_t_response_0 = 0.13;
    p->spring_close_t_response_slope = 1e-05;
    p->spring_close_t_response_min = 0.07;
    p->spring_close_t_response_max = 0.13;
    p->damper_open_t_response_fast = 0.04;
    p->damper_open_t_response_curvature = 0.42;
    p->damper_open_v_knee = 0.5;
    p->damper_open_t_response_min = 0.04;
    p->damper_open_t_response_max = 0.145;
    p->spring_valve_Q_rated = 0.016666666666666666;
    p->spring_valve_dp_rated = 500000.0;
    p->damper_annulus_area = 0.00147;
    p->p_vapour = 1000.0;
    p->damper_scale_hard_compression = 1.0;
    p->damper_scale_hard_rebound = 1.0;
    p->damper_scale_soft_compression = 1.0;
    p->damper_scale_soft_rebound = 1.0;
}

void strut_parameters_characterisation_rig(StrutParameters *p)
{
    strut_parameters_default(p);
    p->p_static = 6.33e6;
    p->V1_static = 0.33e-3;
    p->V2_static = 0.70e-3;
    p->damper_fitted = 0;
}

const StrutParameterInfo *strut_parameter_info(const char *name)
{
    size_t i;
    for (i = 0; i < STRUT_PARAMETER_COUNT; i++) {
        if (strcmp(STRUT_PARAMETER_INFO[i].name, name) == 0) {
            return &STRUT_PARAMETER_INFO[i];
        }
    }
    return NULL;
}

static model_status out_of_range(char *msg, const StrutParameterInfo *f, const char *value)
{
    char lo[32], hi[32];
    if (f->kind == PARAM_INT) {
        sprintf(lo, "%d", (int)f->min);
        sprintf(hi, "%d", (int)f->max);
    } else {
        model_repr(lo, f->min);
        model_repr(hi, f->max);
    }
    model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s %s outside its range %s%s, %s]", f->name, value, f->unit,
               f->low_open ? "(" : "[", lo, hi);
    model_squeeze_double_spaces(msg);
    return MODEL_INVALID_PARAMETER;
}

model_status strut_parameters_check(const StrutParameters *p, char *msg)
{
    size_t i;
    char a[32], b[32], s[600];
    const char *base = (const char *)p;
    for (i = 0; i < STRUT_PARAMETER_COUNT; i++) {
        const StrutParameterInfo *f = &STRUT_PARAMETER_INFO[i];
        const void *member = base + f->offset;
        if (strcmp(f->name, "gas_model") == 0) {
            const char *value = *(const char *const *)member;
            size_t k;
            int known = 0;
            for (k = 0; value != NULL && STRUT_GAS_MODELS[k] != NULL; k++) {
                known = known || strcmp(value, STRUT_GAS_MODELS[k]) == 0;
            }
            if (!known) {
                return model_fail(msg, MODEL_INVALID_PARAMETER,
                                  "%s = %s must be one of ('bwr', 'bwr_seed_cv', 'ideal', 'coolprop', 'polytropic', "
                                  "'anelastic')", f->name, model_repr_str(s, sizeof s, value));
            }
            continue;
        }
        switch (f->kind) {
        case PARAM_BOOL: {
            int value = *(const int *)member;
            if (value != 0 && value != 1) {
                return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %d must be True or False", f->name, value);
            }
            break;
        }
        case PARAM_STR:
            if (*(const char *const *)member == NULL) {
                return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = None must be a string", f->name);
            }
            break;
        case PARAM_INT: {
            int value = *(const int *)member;
            if (!(value <= f->max && (f->low_open ? value > f->min : value >= f->min))) {
                sprintf(a, "%d", value);
                return out_of_range(msg, f, a);
            }
            break;
        }
        case PARAM_REAL: {
            double value = *(const double *)member;
            if (!(isfinite(value) && value <= f->max && (f->low_open ? value > f->min : value >= f->min))) {
                return out_of_range(msg, f, model_repr(a, value));
            }
            break;
        }
        }
    }
    if (p->x_min >= p->x_max) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "x_min = %s m must be below x_max = %s m",
                          model_repr(a, p->x_min), model_repr(b, p->x_max));
    }
    if (p->spring_t_response_min > p->spring_t_response_max) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "spring_t_response_min = %s s exceeds spring_t_response_max = %s s",
                          model_repr(a, p->spring_t_response_min), model_repr(b, p->spring_t_response_max));
    }
    if (p->p_vapour >= p->p_static) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "p_vapour = %s Pa must be below p_static = %s Pa",
                          model_repr(a, p->p_vapour), model_repr(b, p->p_static));
    }
    {
        static const char *const prefixes[] = {"damper_t_response", "spring_close_t_response",
                                               "damper_open_t_response"};
        const double limits[3][2] = {{p->damper_t_response_min, p->damper_t_response_max},
                                     {p->spring_close_t_response_min, p->spring_close_t_response_max},
                                     {p->damper_open_t_response_min, p->damper_open_t_response_max}};
        for (i = 0; i < 3; i++) {
            if (limits[i][0] > limits[i][1]) {
                return model_fail(msg, MODEL_INVALID_PARAMETER, "%s_min = %s s exceeds %s_max = %s s", prefixes[i],
                                  model_repr(a, limits[i][0]), prefixes[i], model_repr(b, limits[i][1]));
            }
        }
    }
    return MODEL_OK;
}

double strut_parameters_A_piston(const StrutParameters *p)
{
    return PI / 4.0 * model_pow(p->d_piston, 2.0);
}

double strut_parameters_F_static(const StrutParameters *p)
{
    return p->p_static * strut_parameters_A_piston(p);
}

double strut_parameters_k_spring_valve(const StrutParameters *p)
{
    return p->spring_valve_dp_rated / model_pow(p->spring_valve_Q_rated, 2.0);
}

double strut_parameters_F_cavitation(const StrutParameters *p)
{
    return (p->p_static - p->p_vapour) * p->damper_annulus_area;
}
