/* FMU SprungMassRig: where its variables live (the native twin of strut_fmi/rig_adapter.py).
 * The generated variable table addresses inputs as in.NAME, outputs as out.NAME and parameters as
 * par.NAME: every variable of strut_fmi/table.py must be a member here, or the build fails. */
#ifndef RIG_FMU_H
#define RIG_FMU_H

#include "body_binding.h"
#include "rig.h"

typedef BodyInputs RigInputs;  /* F_strut, z_road, v_road: the shared body inputs */

typedef struct RigFmuParameters {
    double m, g, F_static, F_bearing, v_bearing;
    double z_body_start, v_body_start;
    double tau_actuator, F_actuator_max;
} RigFmuParameters;

typedef struct RigValues {
    RigInputs in;
    RigOutputs out;
    RigFmuParameters par;
} RigValues;

#define FMU_VALUES RigValues

#endif
