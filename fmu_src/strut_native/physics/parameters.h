/* Typed, checked parameters of the strut (mirror of strut_physics/parameters.py).
 * One member per field of the Python StrutParameters dataclass, same names, same order:
 * double for float fields, int for int and bool fields, const char * for str fields (not owned). */
#ifndef STRUT_PARAMETERS_H
#define STRUT_PARAMETERS_H

#include <stddef.h>

#include "model_status.h"

typedef struct StrutParameters {
    /* gas charge and heat transfer */
    double p_static;
    double T_static;
    double T_ambient;
    double V1_static;
    double V2_static;
    double tau_thermal;
    const char *gas_model;
    double polytropic_n;
    double anelastic_k1;
    double anelastic_c;
    double V_floor_fraction;
    /* strut and oil */
    double d_piston;
    double d_pipe;
    double l_pipe;
    double rho_oil;
    double R_flow;
    double m_piston;
    /* friction and end stops */
    double F_coulomb;
    double v_friction;
    double x_min;
    double x_max;
    double k_stop;
    double stop_progression;
    double stop_max_penetration;
    /* damper */
    int damper_fitted;
    const char *damper_table;
    /* valves */
    double valve_delay_fraction;
    double spring_t_response_0;
    double spring_t_response_slope;
    double spring_t_response_min;
    double spring_t_response_max;
    double damper_t_response_fast;
    double damper_t_response_curvature;
    double damper_v_knee;
    double damper_t_response_min;
    double damper_t_response_max;
    int spring_cmd_start;
    int damper_cmd_start;
    /* numerics */
    double max_step;
    /* valves, the unmeasured direction of each (assumptions) */
    double spring_close_t_response_0;
    double spring_close_t_response_slope;
    double spring_close_t_response_min;
    double spring_close_t_response_max;
    double damper_open_t_response_fast;
    double damper_open_t_response_curvature;
    double damper_open_v_knee;
    double damper_open_t_response_min;
    double damper_open_t_response_max;
    /* spring valve pressure drop and rebound cavitation (assumptions) */
    double spring_valve_Q_rated;
    double spring_valve_dp_rated;
    double damper_annulus_area;
    double p_vapour;
    /* damper table scales (calibration; 1 = the tables as given) */
    double damper_scale_hard_compression;
    double damper_scale_hard_rebound;
    double damper_scale_soft_compression;
    double damper_scale_soft_rebound;
} StrutParameters;

void strut_parameters_default(StrutParameters *p);               /* the dataclass defaults (sdof_rig) */
void strut_parameters_characterisation_rig(StrutParameters *p);  /* the characterisation_rig() preset */
model_status strut_parameters_check(const StrutParameters *p, char *msg);  /* __post_init__'s checks */

/* The field table (the dataclass metadata): name, kind, offset into StrutParameters, unit, range. */
typedef enum { PARAM_REAL = 0, PARAM_INT, PARAM_BOOL, PARAM_STR } param_kind;
typedef struct StrutParameterInfo {
    const char *name;
    param_kind kind;
    size_t offset;
    const char *unit;
    double min, max;   /* PARAM_REAL and PARAM_INT */
    int low_open;      /* range (min, max] instead of [min, max] */
    const char *description;
} StrutParameterInfo;

extern const StrutParameterInfo STRUT_PARAMETER_INFO[];
extern const size_t STRUT_PARAMETER_COUNT;
extern const char *const STRUT_GAS_MODELS[];  /* "bwr", ..., "anelastic"; NULL-terminated */

const StrutParameterInfo *strut_parameter_info(const char *name);  /* NULL if unknown */
/* Piston area pi/4 d^2 and static force p_static A (the Python properties). */
double strut_parameters_A_piston(const StrutParameters *p);
double strut_parameters_F_static(const StrutParameters *p);
/* dp_rated / Q_rated^2 and (p_static - p_vapour) A_annulus (the Python properties). */
double strut_parameters_k_spring_valve(const StrutParameters *p);
double strut_parameters_F_cavitation(const StrutParameters *p);

#endif
