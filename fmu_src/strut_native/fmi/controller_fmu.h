/* FMU StrutController: where its variables live (the native twin of strut_fmi/controller_adapter.py).
 * The generated variable table addresses inputs as in.NAME, outputs as out.NAME and parameters as
 * par.NAME: every variable of strut_fmi/table.py must be a member here, or the build fails. */
#ifndef CONTROLLER_FMU_H
#define CONTROLLER_FMU_H

#include "controller.h"

typedef struct ControllerFmuInputs {
    double a_body_fl, x_fl, v_fl, a_body_fr, x_fr, v_fr, a_body_rl, x_rl, v_rl, a_body_rr, x_rr, v_rr;
    double steer, a_y;
} ControllerFmuInputs;

typedef struct ControllerFmuOutputs {
    int spring_cmd_fl, damper_cmd_fl, spring_cmd_fr, damper_cmd_fr, spring_cmd_rl, damper_cmd_rl, spring_cmd_rr,
        damper_cmd_rr, mode;
} ControllerFmuOutputs;

typedef struct ControllerFmuParameters {
    const char *law, *ride_law, *spring_law;
    int spring_passive, damper_passive;
    double dwell, dead_band, spring_dead_band, f_body, f_steer, steer_rate_on, steer_rate_off, a_y_on, a_y_off, hold;
} ControllerFmuParameters;

typedef struct ControllerValues {
    ControllerFmuInputs in;
    ControllerFmuOutputs out;
    ControllerFmuParameters par;
} ControllerValues;

#define FMU_VALUES ControllerValues

#endif
