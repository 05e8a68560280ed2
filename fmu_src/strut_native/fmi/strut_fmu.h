/* FMU HydroPneumaticStrut: where its variables live (the native twin of strut_fmi/strut_adapter.py).
 * The generated variable table addresses inputs as in.NAME, outputs as out.NAME and parameters as
 * par.NAME: every variable of strut_fmi/table.py must be a member here, or the build fails. */
#ifndef STRUT_FMU_H
#define STRUT_FMU_H

#include "parameters.h"
#include "strut.h"

typedef struct StrutInputs {
    double x, v;
    int spring_cmd, damper_cmd;
} StrutInputs;

typedef struct StrutValues {
    StrutInputs in;
    StrutOutputs out;
    StrutParameters par;
} StrutValues;

#define FMU_VALUES StrutValues

#endif
