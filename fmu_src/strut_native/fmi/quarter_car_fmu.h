/* FMU QuarterCar: where its variables live (the native twin of strut_fmi/quarter_car_adapter.py).
 * The generated variable table addresses inputs as in.NAME, outputs as out.NAME and parameters as
 * par.NAME: every variable of strut_fmi/table.py must be a member here, or the build fails. */
#ifndef QUARTER_CAR_FMU_H
#define QUARTER_CAR_FMU_H

#include "body_binding.h"
#include "quarter_car.h"

typedef BodyInputs QuarterCarInputs;  /* F_strut, z_road, v_road: the shared body inputs */

typedef struct QuarterCarFmuParameters {
    double m_body, m_wheel, k_tyre, c_tyre, g, F_static, max_step;
} QuarterCarFmuParameters;

typedef struct QuarterCarValues {
    QuarterCarInputs in;
    QuarterCarOutputs out;
    QuarterCarFmuParameters par;
} QuarterCarValues;

#define FMU_VALUES QuarterCarValues

#endif
