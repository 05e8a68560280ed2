/* Typed, checked parameters of the strut (mirror of strut_physics/parameters.py).
 * The struct, the field table's rows and the defaults are generated from the Python dataclass
 * (python -m cosim.fmu.parameter_codegen writes parameter_table.h): one member per field, same
 * names, same order; double for float fields, int for int and bool, const char * for str (not owned). */
#ifndef STRUT_PARAMETERS_H
#define STRUT_PARAMETERS_H

#include <stddef.h>

#include "model_status.h"

/* The struct StrutParameters: generated from the Python metadata into parameter_table.h. */
#include "parameter_table.h"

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
