/* The semi-active control unit of a vehicle on four struts (mirror of strut_physics/controller.py):
 * per corner a switching law on the damper (and the spring) valve from the body accelerometer,
 * the strut displacement and its rate; above them the combined strategy's ride/handling mode.
 * The same operations in the same order as the Python reference, so the decisions are equal bit
 * for bit. */
#ifndef STRUT_CONTROLLER_H
#define STRUT_CONTROLLER_H

#include "model_status.h"

#define CONTROLLER_CORNERS 4  /* fl, fr, rl, rr */

typedef enum { CONTROLLER_RIDE = 0, CONTROLLER_HANDLING = 1 } controller_mode;

/* Laws by name: law (passive, karnopp, hoelscher-huang, rakheja-sankar, combined), the damper
 * laws (karnopp, hoelscher-huang, rakheja-sankar) and the spring laws (passive, karnopp,
 * acceleration). */
typedef enum { LAW_PASSIVE = 0, LAW_KARNOPP, LAW_HOELSCHER_HUANG, LAW_RAKHEJA_SANKAR, LAW_COMBINED,
               LAW_ACCELERATION } controller_law;

/* The law of that name in a list of allowed ones; MODEL_INVALID_PARAMETER naming `what` if none. */
model_status controller_law_named(const char *what, const char *name, const controller_law *allowed, int count,
                                  controller_law *law, char *msg);

typedef struct ControllerParameters {
    controller_law law, ride_law, spring_law;
    int spring_passive, damper_passive;
    double dwell, dead_band, spring_dead_band, f_body, f_steer;
    double steer_rate_on, steer_rate_off, a_y_on, a_y_off, hold;
} ControllerParameters;

model_status controller_parameters_check(const ControllerParameters *p, char *msg);

/* The pieces the Python harness shares (strut_physics.controller). */
void controller_switch(int *state, double *t_switch, double s, double t, double dead_band, double dwell);
double controller_damper_product(controller_law law, double a_body, double x, double v_rel, double v_body);
double controller_spring_product(controller_law law, double a_body, double x, double v_body);
void controller_leaky_coefficients(double f_cut, double h, double *decay, double *gain);
double controller_leaky_integrate(double v, double a, int has_a_prev, double a_prev, double decay, double gain);
double controller_low_pass_decay(double f_cut, double h);
double controller_filtered_derivative(double rate, double value, double previous, double h, double decay);
void controller_handling_mode(int *mode, double *t_active, double steer_rate, double a_y, double t,
                              const ControllerParameters *p);

/* Inputs in the order of strut_physics.controller.INPUTS. */
typedef struct ControllerInputs {
    double a_body[CONTROLLER_CORNERS], x[CONTROLLER_CORNERS], v[CONTROLLER_CORNERS];
    double steer, a_y;
} ControllerInputs;

/* Plain values only: a struct copy is a full state copy. */
typedef struct StrutController {
    ControllerParameters params;
    double v_body[CONTROLLER_CORNERS];
    int has_a_prev[CONTROLLER_CORNERS]; double a_prev[CONTROLLER_CORNERS];
    int damper[CONTROLLER_CORNERS]; double damper_t[CONTROLLER_CORNERS];
    int spring[CONTROLLER_CORNERS]; double spring_t[CONTROLLER_CORNERS];
    int has_steer_prev; double steer_prev;
    double steer_rate;
    int mode; double t_active;
} StrutController;

typedef struct ControllerOutputs {
    int spring_cmd[CONTROLLER_CORNERS], damper_cmd[CONTROLLER_CORNERS], mode;
} ControllerOutputs;

model_status controller_init(StrutController *c, const ControllerParameters *p, char *msg);
void controller_reset(StrutController *c);
/* Decide at t from the inputs at t; h is the step to the next decision. On error nothing changes. */
model_status controller_step(StrutController *c, double t, double h, const ControllerInputs *in, char *msg);
void controller_outputs(const StrutController *c, ControllerOutputs *out);

#endif
