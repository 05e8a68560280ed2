/* What the bindings of the bodies the strut drives (the rig, the quarter car) share: the same
 * three inputs, the rule that F_static follows the mass unless the master pins it, the strut
 * force that holds an unconnected body in equilibrium, and the inputs as the last step held them. */
#ifndef STRUT_BODY_BINDING_H
#define STRUT_BODY_BINDING_H

#include "fmu_layer.h"

typedef struct BodyInputs {
    double F_strut, z_road, v_road;
} BodyInputs;

/* The table rows the helpers read, resolved once. */
typedef struct BodyRows {
    size_t F_static, F_strut, z_road;
} BodyRows;

FMU_INTERNAL BodyRows body_rows(const FmuVariableTable *table);

/* F_static is the master's only if it set it to something other than its start value (some
 * masters set every parameter to its start value, which must not pin it). */
FMU_INTERNAL int body_F_static_set(const FmuContext *context, const BodyRows *rows, double F_static);

/* An unconnected strut force holds the body in equilibrium. */
FMU_INTERNAL void body_initial_inputs(BodyInputs *in, const FmuContext *context, const BodyRows *rows,
                                      double static_force);

/* The inputs for the outputs: after a step, those not set since then as the step held them
 * (the force where its extrapolation ended, the road moved on at its rate). */
FMU_INTERNAL BodyInputs body_held_inputs(const BodyInputs *in, const unsigned char *fresh, const BodyRows *rows,
                                         int step_taken, double F_end, double h_prev);

/* The road must be finite (named with its value otherwise). */
FMU_INTERNAL model_status body_check_road(const BodyInputs *in, char *msg);

/* Model Exchange: the road and the strut force must be finite (named with their values otherwise). */
FMU_INTERNAL model_status body_check_inputs(const BodyInputs *in, char *msg);

#endif
