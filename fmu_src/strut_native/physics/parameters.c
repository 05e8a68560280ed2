/* Typed, checked parameters of the strut (mirror of strut_physics/parameters.py).
 * Defaults: the seed's SDOF rig (SDOFsim.m). The field table carries the dataclass metadata
 * (unit, range, description) and drives strut_parameters_check, as fields() drives __post_init__;
 * its rows, the defaults and the gas models are generated from the Python (parameter_table.h). */
#include "parameters.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.141592653589793

const char *const STRUT_GAS_MODELS[] = {STRUT_GAS_MODEL_CHOICES};

const StrutParameterInfo STRUT_PARAMETER_INFO[] = {STRUT_PARAMETER_ROWS};

const size_t STRUT_PARAMETER_COUNT = sizeof STRUT_PARAMETER_INFO / sizeof STRUT_PARAMETER_INFO[0];

void strut_parameters_default(StrutParameters *p)
{
    memset(p, 0, sizeof *p);
    STRUT_PARAMETER_DEFAULTS(p);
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
                                  "%s = %s must be one of " STRUT_GAS_MODEL_CHOICES_REPR, f->name,
                                  model_repr_str(s, sizeof s, value));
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
