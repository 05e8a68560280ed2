/* FMU Vehicle4x4: where its variables live (the native twin of strut_fmi/vehicle_adapter.py).
 * The generated variable table addresses inputs as in.NAME, outputs as out.NAME and parameters as
 * par.NAME: every variable of strut_fmi/table.py must be a member here, or the build fails. */
#ifndef VEHICLE_FMU_H
#define VEHICLE_FMU_H

#include "vehicle.h"

typedef struct VehicleFmuInputs {
    double F_strut_fl, F_strut_fr, F_strut_rl, F_strut_rr;
    double z_road_fl, z_road_fr, z_road_rl, z_road_rr;
    double v_road_fl, v_road_fr, v_road_rl, v_road_rr;
    double steer;
} VehicleFmuInputs;

typedef struct VehicleFmuParameters {
    double m_body, m_wheel, wheelbase, track, h_cg, r_roll, r_pitch, r_yaw, k_tyre, c_tyre, C_alpha, mu, n_load,
        speed, seat_x, seat_y, g, F_static, max_step;
} VehicleFmuParameters;

typedef struct VehicleValues {
    VehicleFmuInputs in;
    VehicleOutputs out;
    VehicleFmuParameters par;
} VehicleValues;

#define FMU_VALUES VehicleValues

#endif
