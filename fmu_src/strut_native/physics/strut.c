/* The strut: two accumulators, oil flow, damper, valves, friction and end stops
 * (mirror of strut_physics/strut.py).
 *
 * State (T1, T2, V2, Q2, y): gas temperatures, gas volume of accumulator 2, branch flow Q2 and the
 * anelastic series-damper displacement. V1 follows from oil conservation, V1 + V2 - A x = const.
 * Classical RK4 with n = max(1, ceil(h/max_step - 1e-9)) internal steps, the input held as
 * x(t) = x_k + v_k (t - t_k); valves updated between internal steps; a velocity jump split between
 * the branches in inverse proportion to their inertances; the adiabatic T1 correction when a new x
 * differs from where the last step left it. Every floating-point operation is written in the
 * order strut.py evaluates it, so both agree to round-off on the same libm. */
#include "strut.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accumulator.h"
#include "damper.h"
#include "friction.h"
#include "gas.h"
#include "hydraulics.h"
#include "valves.h"

#define STATE_BLOB_MAGIC 0x53545254u /* "STRT" */
#define STATE_BLOB_VERSION 1u
#define MAX_INTERNAL_STEPS 2147483647.0

enum { iT1 = 0, iT2, iV2, iQ2, iY };

typedef struct StrutState {
    double t;
    double state[5];
    double v_prev;
    int has_x_end;
    int reserved;
    double x_end;
    DelayedValve spring_valve, damper_valve;
} StrutState;

typedef struct StrutStateBlob {
    unsigned magic, version, size, reserved;
    StrutState s;
} StrutStateBlob;

struct Strut {
    StrutParameters params;
    char *gas_model_copy, *damper_table_copy;
    HydraulicGeometry geom;
    double A;
    Accumulator acc1, acc2;
    int anelastic;
    double k1, k1_over_c;
    int has_damper;
    DamperTables damper;
    double F_cavitation;
    LinearResponseTime spring_law, spring_close_law;       /* opening (measured), closing */
    ParabolicResponseTime damper_law, damper_open_law;     /* closing (measured), opening */
    double V_circuit;
    double m_added[2];
    double x_lo, x_hi;
    double steps_h;        /* the last communication step h and its count of internal steps: */
    long steps_n;          /* a host mostly keeps h, so ceil(h / max_step) is taken once */
    StrutState s;
};

typedef struct Circuit { double Q1, Q2, V1, p1, dT1, p2, dT2; } Circuit;

/* ---- equations ------------------------------------------------------------------------------- */

/* Flows, volume V1, pressures and temperature rates at one instant; Q2 = 0 behind a closed valve.
 * memo: as accumulator_evaluate's (0 for a state no evaluation has met). */
MODEL_HOT_INLINE model_status circuit(const Strut *s, double T1, double T2, double V2, double Q2, double x,
                                      double v, int spring_open, int memo, Circuit *c, char *msg)
{
    double A = s->A;
    model_status status;
    if (!spring_open) {
        Q2 = 0.0;
    }
    c->Q1 = -A * v - Q2;
    c->Q2 = Q2;
    c->V1 = s->V_circuit + A * x - V2;
    status = accumulator_evaluate(&s->acc1, T1, c->V1, -c->Q1, memo, &c->p1, &c->dT1, msg);
    if (status != MODEL_OK) {
        return status;
    }
    return accumulator_evaluate(&s->acc2, T2, V2, -Q2, memo, &c->p2, &c->dT2, msg);
}

/* d(state)/dt at inputs x, v with the strut acceleration term left out (a = 0). */
MODEL_HOT_INLINE model_status derivatives(const Strut *s, const double state[5], double x, double v,
                                          int spring_open, int memo, double d[5], char *msg)
{
    const double a = 0.0;
    Circuit c;
    model_status status = circuit(s, state[iT1], state[iT2], state[iV2], state[iQ2], x, v, spring_open, memo, &c,
                                  msg);
    if (status != MODEL_OK) {
        return status;
    }
    d[iT1] = c.dT1;
    d[iT2] = c.dT2;
    if (spring_open) {
        d[iQ2] = flow_derivative(&s->geom, c.p1, c.p2, c.Q1, c.Q2, -s->A * a);
        d[iV2] = -c.Q2;
    } else {
        d[iQ2] = 0.0;
        d[iV2] = 0.0;
    }
    d[iY] = s->k1_over_c * (x - state[iY]);
    return MODEL_OK;
}

static model_status input_problem(const Strut *s, double x, double v, const char *when, char *msg)
{
    char a[32], b[32], c[32], d[32];
    const char *names[2] = {"x", "v"};
    double values[2];
    int i;
    values[0] = x;
    values[1] = v;
    for (i = 0; i < 2; i++) {
        if (!isfinite(values[i])) {
            if (when[0] != '\0') {
                return model_fail(msg, MODEL_INVALID_INPUT, "input %s = %s is not finite %s", names[i],
                                  model_repr(a, values[i]), when);
            }
            return model_fail(msg, MODEL_INVALID_INPUT, "input %s = %s is not finite", names[i],
                              model_repr(a, values[i]));
        }
    }
    if (!(s->x_lo <= x && x <= s->x_hi)) {
        model_fail(msg, MODEL_STROKE_LIMIT,
                   "strut extension x = %s m %s is past the stroke: the end stops at [%s, %s] m allow %s m of "
                   "penetration", model_repr(a, x), when, model_repr(b, s->params.x_min),
                   model_repr(c, s->params.x_max), model_repr(d, s->params.stop_max_penetration));
        model_squeeze_double_spaces(msg);
        return MODEL_STROKE_LIMIT;
    }
    return MODEL_OK;
}

/* The inputs' test, inline on the hot path (x inside the stroke is finite); input_problem words
 * the message, in strut.py's order of the checks. */
static inline model_status check_inputs(const Strut *s, double x, double v, const char *when, char *msg)
{
    if (s->x_lo <= x && x <= s->x_hi && isfinite(v)) {
        return MODEL_OK;
    }
    return input_problem(s, x, v, when, msg);
}

/* Gas temperature of accumulator 1 once the input x has replaced the extrapolated one (x_end):
 * the difference moved the gas in accumulator 1 too, adiabatically. */
MODEL_HOT_INLINE model_status T1_at(const Strut *s, double x, double T1, double V2, double *out, char *msg)
{
    double V1, dT;
    model_status status;
    if (!s->s.has_x_end || x == s->s.x_end || !s->acc1.thermal) {
        *out = T1;
        return MODEL_OK;
    }
    V1 = s->V_circuit + s->A * s->s.x_end - V2;
    status = accumulator_adiabatic_temperature_change(&s->acc1, T1, V1, s->A * (x - s->s.x_end), &dT, msg);
    if (status != MODEL_OK) {
        return status;
    }
    *out = T1 + dT;
    return MODEL_OK;
}

/* The calibration factor on the table picked by the valve state and the direction. */
static double damper_scale(const StrutParameters *p, double v, int hard)
{
    if (hard) {
        return v > 0.0 ? p->damper_scale_hard_rebound : p->damper_scale_hard_compression;
    }
    return v > 0.0 ? p->damper_scale_soft_rebound : p->damper_scale_soft_compression;
}

/* The table's resisting force, capped in rebound where the oil would cavitate (seed 4.4.2). */
static double capped_damper_force(const Strut *s, double v, int hard)
{
    double D = damper_force(&s->damper, v, hard) * damper_scale(&s->params, v, hard);
    if (v > 0.0 && s->F_cavitation > 0.0 && D > s->F_cavitation) {
        return s->F_cavitation;
    }
    return D;
}

/* The spring valve's delays (opening, closing) at the state: from the force across it. */
static model_status spring_delays(const Strut *s, const double state[5], double x, double v, double delay[2],
                                  char *msg)
{
    int spring_open = s->s.spring_valve.state == 0;
    double pJ, dF;
    Circuit c;
    model_status status = circuit(s, state[iT1], state[iT2], state[iV2], state[iQ2], x, v, spring_open, 1, &c, msg);
    if (status != MODEL_OK) {
        return status;
    }
    pJ = junction_pressure(&s->geom, c.p1, c.p2, c.Q1, c.Q2, spring_open);
    dF = s->A * fabs(pJ - c.p2);
    delay[0] = s->params.valve_delay_fraction * linear_response_time(&s->spring_law, dF);
    delay[1] = s->params.valve_delay_fraction * linear_response_time(&s->spring_close_law, dF);
    return MODEL_OK;
}

/* The damper valve's delays (opening, closing) at the speed v. */
static void damper_delays(const Strut *s, double v, double delay[2])
{
    delay[0] = s->params.valve_delay_fraction * parabolic_response_time(&s->damper_open_law, fabs(v));
    delay[1] = s->params.valve_delay_fraction * parabolic_response_time(&s->damper_law, fabs(v));
}

/* Apply the valve switches due at t; closing the spring valve stops branch 2. */
static model_status apply_valve_switches(Strut *s, double t, double state[5], double x, double v, char *msg)
{
    DelayedValve *spring = &s->s.spring_valve;
    DelayedValve *damper = &s->s.damper_valve;
    double delay[2];
    if (spring->count > 0) {
        model_status status = spring_delays(s, state, x, v, delay, msg);
        if (status != MODEL_OK) {
            return status;
        }
        if (delayed_valve_update(spring, t, delay[0], delay[1]) && spring->state == 1) {
            state[iQ2] = 0.0;
        }
    }
    if (damper->count > 0) {
        damper_delays(s, v, delay);
        delayed_valve_update(damper, t, delay[0], delay[1]);
    }
    return MODEL_OK;
}

/* update_valves with its test inline: mostly no switch is pending, and then there is nothing to do. */
static inline model_status update_valves(Strut *s, double t, double state[5], double x, double v, char *msg)
{
    if (s->s.spring_valve.count == 0 && s->s.damper_valve.count == 0) {
        return MODEL_OK;
    }
    return apply_valve_switches(s, t, state, x, v, msg);
}

/* ---- life cycle ------------------------------------------------------------------------------ */

static char *copy_string(const char *text)
{
    size_t n = strlen(text) + 1;
    char *copy = malloc(n);
    if (copy != NULL) {
        memcpy(copy, text, n);
    }
    return copy;
}

static int is_absolute_path(const char *path)
{
    return path[0] == '/' || path[0] == '\\' ||
           (((path[0] >= 'A' && path[0] <= 'Z') || (path[0] >= 'a' && path[0] <= 'z')) && path[1] == ':');
}

static int file_exists(const char *path)
{
    FILE *file = fopen(path, "rb");
    if (file == NULL) {
        return 0;
    }
    fclose(file);
    return 1;
}

/* An absolute path as is; a relative one from the current directory if that file exists, else
 * from resource_dir if the file is there; else the name as given (its read error is reported). */
static model_status load_damper_table(DamperTables *t, const char *name, const char *resource_dir, char *msg)
{
    model_status status;
    char *joined;
    size_t n;
    if (is_absolute_path(name) || file_exists(name) || resource_dir == NULL || resource_dir[0] == '\0') {
        return damper_tables_from_csv(t, name, msg);
    }
    n = strlen(resource_dir) + strlen(name) + 2;
    joined = malloc(n);
    if (joined == NULL) {
        return model_fail(msg, MODEL_DAMPER_TABLE, "damper_table: out of memory");
    }
    snprintf(joined, n, "%s%s%s", resource_dir,
             resource_dir[strlen(resource_dir) - 1] == '/' || resource_dir[strlen(resource_dir) - 1] == '\\' ? ""
                                                                                                           : "/",
             name);
    status = damper_tables_from_csv(t, file_exists(joined) ? joined : name, msg);
    free(joined);
    return status;
}

model_status strut_create(Strut **out, const StrutParameters *p, const char *resource_dir, char *msg)
{
    Strut *s;
    model_status status;
    double floors[2];
    const char *g;
    *out = NULL;
    status = strut_parameters_check(p, msg);
    if (status != MODEL_OK) {
        return status;
    }
    s = calloc(1, sizeof *s);
    if (s == NULL) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "strut_create: out of memory");
    }
    s->params = *p;
    s->gas_model_copy = copy_string(p->gas_model);
    s->damper_table_copy = copy_string(p->damper_table);
    if (s->gas_model_copy == NULL || s->damper_table_copy == NULL) {
        strut_free(s);
        return model_fail(msg, MODEL_INVALID_PARAMETER, "strut_create: out of memory");
    }
    s->params.gas_model = s->gas_model_copy;
    s->params.damper_table = s->damper_table_copy;
    p = &s->params;
    hydraulic_geometry_from_dimensions(&s->geom, p->d_piston, p->d_pipe, p->l_pipe, p->rho_oil, p->R_flow,
                                       strut_parameters_k_spring_valve(p));
    s->F_cavitation = strut_parameters_F_cavitation(p); /* 0: no cavitation limit of the rebound damping */
    s->A = s->geom.A_piston;
    floors[0] = p->V_floor_fraction * p->V1_static;
    floors[1] = p->V_floor_fraction * p->V2_static;
    g = p->gas_model;
    if (strcmp(g, "bwr") == 0 || strcmp(g, "bwr_seed_cv") == 0 || strcmp(g, "ideal") == 0 ||
        strcmp(g, "coolprop") == 0) {
        GasModel gas;
        status = gas_model_make(&gas, g, msg);
        if (status == MODEL_OK) {
            status = thermal_accumulator_init(&s->acc1, "1", &gas, p->p_static, p->T_static, p->V1_static,
                                              p->T_ambient, p->tau_thermal, floors[0], msg);
        }
        if (status == MODEL_OK) {
            status = thermal_accumulator_init(&s->acc2, "2", &gas, p->p_static, p->T_static, p->V2_static,
                                              p->T_ambient, p->tau_thermal, floors[1], msg);
        }
    } else {
        status = polytropic_accumulator_init(&s->acc1, "1", p->p_static, p->T_static, p->V1_static, p->polytropic_n,
                                             floors[0], msg);
        if (status == MODEL_OK) {
            status = polytropic_accumulator_init(&s->acc2, "2", p->p_static, p->T_static, p->V2_static,
                                                 p->polytropic_n, floors[1], msg);
        }
    }
    if (status != MODEL_OK) {
        strut_free(s);
        return status;
    }
    s->anelastic = strcmp(g, "anelastic") == 0;
    s->k1 = s->anelastic ? p->anelastic_k1 : 0.0;
    s->k1_over_c = s->anelastic ? p->anelastic_k1 / p->anelastic_c : 0.0;
    if (p->damper_fitted) {
        status = p->damper_table[0] != '\0' ? load_damper_table(&s->damper, p->damper_table, resource_dir, msg)
                                            : damper_tables_default(&s->damper, msg);
        if (status != MODEL_OK) {
            strut_free(s);
            return status;
        }
        s->has_damper = 1;
    }
    status = linear_response_time_init(&s->spring_law, p->spring_t_response_0, p->spring_t_response_slope,
                                       p->spring_t_response_min, p->spring_t_response_max, msg);
    if (status == MODEL_OK) {
        status = parabolic_response_time_init(&s->damper_law, p->damper_t_response_fast,
                                              p->damper_t_response_curvature, p->damper_v_knee,
                                              p->damper_t_response_min, p->damper_t_response_max, msg);
    }
    if (status == MODEL_OK) {
        status = linear_response_time_init(&s->spring_close_law, p->spring_close_t_response_0,
                                           p->spring_close_t_response_slope, p->spring_close_t_response_min,
                                           p->spring_close_t_response_max, msg);
    }
    if (status == MODEL_OK) {
        status = parabolic_response_time_init(&s->damper_open_law, p->damper_open_t_response_fast,
                                              p->damper_open_t_response_curvature, p->damper_open_v_knee,
                                              p->damper_open_t_response_min, p->damper_open_t_response_max, msg);
    }
    if (status != MODEL_OK) {
        strut_free(s);
        return status;
    }
    s->V_circuit = p->V1_static + p->V2_static;
    s->m_added[0] = added_mass(&s->geom, p->m_piston, 1);
    s->m_added[1] = added_mass(&s->geom, p->m_piston, 0);
    s->x_lo = p->x_min - p->stop_max_penetration;
    s->x_hi = p->x_max + p->stop_max_penetration;
    s->steps_h = NAN; /* equals no h */
    status = strut_reset(s, 0.0, 0.0, 0.0, msg);
    if (status != MODEL_OK) {
        strut_free(s);
        return status;
    }
    *out = s;
    return MODEL_OK;
}

void strut_free(Strut *s)
{
    if (s == NULL) {
        return;
    }
    damper_tables_free(&s->damper);
    free(s->gas_model_copy);
    free(s->damper_table_copy);
    free(s);
}

/* Static charge at x = 0; a start at x0 shares the displaced oil so that both accumulators start
 * at one pressure (valve open) or moves only accumulator 1 (closed). */
model_status strut_reset(Strut *s, double t0, double x0, double v0, char *msg)
{
    const StrutParameters *p = &s->params;
    double V2;
    model_status status = check_inputs(s, x0, v0, "", msg);
    if (status != MODEL_OK) {
        return status;
    }
    status = delayed_valve_init(&s->s.spring_valve, "spring", p->spring_cmd_start, p->valve_delay_fraction, msg);
    if (status != MODEL_OK) {
        return status;
    }
    status = delayed_valve_init(&s->s.damper_valve, "damper", p->damper_cmd_start, p->valve_delay_fraction, msg);
    if (status != MODEL_OK) {
        return status;
    }
    V2 = p->V2_static;
    if (p->spring_cmd_start == 0) {
        V2 = p->V2_static * (s->V_circuit + s->A * x0) / s->V_circuit;
    }
    s->s.t = t0;
    s->s.state[iT1] = p->T_static;
    s->s.state[iT2] = p->T_static;
    s->s.state[iV2] = V2;
    s->s.state[iQ2] = 0.0;
    s->s.state[iY] = x0;
    s->s.v_prev = v0;
    s->s.has_x_end = 0;
    s->s.x_end = 0.0;
    return MODEL_OK;
}

/* ---- outputs and stepping -------------------------------------------------------------------- */

model_status strut_outputs(const Strut *s, double x, double v, StrutOutputs *out, char *msg)
{
    const StrutParameters *prm = &s->params;
    double T1, T2, V2, Q2, y, pJ, F_gas, F_damper, F_friction, F_stop;
    int spring_open, hard;
    Circuit c;
    model_status status = check_inputs(s, x, v, "", msg);
    if (status != MODEL_OK) {
        return status;
    }
    T2 = s->s.state[iT2];
    V2 = s->s.state[iV2];
    Q2 = s->s.state[iQ2];
    y = s->s.state[iY];
    status = T1_at(s, x, s->s.state[iT1], V2, &T1, msg);
    if (status != MODEL_OK) {
        return status;
    }
    spring_open = s->s.spring_valve.state == 0;
    status = circuit(s, T1, T2, V2, Q2, x, v, spring_open, 1, &c, msg);
    if (status != MODEL_OK) {
        return status;
    }
    pJ = junction_pressure(&s->geom, c.p1, c.p2, c.Q1, c.Q2, spring_open);
    F_gas = s->A * pJ - s->k1 * (x - y);
    hard = s->s.damper_valve.state == 1;
    F_damper = s->has_damper ? -capped_damper_force(s, v, hard) : 0.0;
    F_friction = friction_force(v, prm->F_coulomb, prm->v_friction);
    F_stop = end_stop_force(x, prm->x_min, prm->x_max, prm->k_stop, prm->stop_progression);
    out->F = F_gas + F_damper + F_friction + F_stop;
    out->F_gas = F_gas;
    out->F_damper = F_damper;
    out->F_friction = F_friction;
    out->F_stop = F_stop;
    out->p1 = c.p1;
    out->p2 = c.p2;
    out->p_junction = pJ;
    out->T1 = accumulator_temperature(&s->acc1, T1, c.V1);
    out->T2 = accumulator_temperature(&s->acc2, T2, V2);
    out->V1 = c.V1;
    out->V2 = V2;
    out->Q1 = c.Q1;
    out->Q2 = c.Q2;
    out->spring_state = s->s.spring_valve.state;
    out->damper_state = s->s.damper_valve.state;
    out->m_added = s->m_added[spring_open ? 0 : 1];
    return MODEL_OK;
}

/* The Runge-Kutta updates of the five states, written out (no loop to count): out = base + c k, and
 * state + h6 (k1 + 2 k2 + 2 k3 + k4), the operations of strut.py's tuples. */
static inline void rk4_stage(double out[5], const double base[5], double c, const double k[5])
{
    out[0] = base[0] + c * k[0];
    out[1] = base[1] + c * k[1];
    out[2] = base[2] + c * k[2];
    out[3] = base[3] + c * k[3];
    out[4] = base[4] + c * k[4];
}

static inline void rk4_combine(double state[5], double h6, const double k1[5], const double k2[5],
                               const double k3[5], const double k4[5])
{
    state[0] = state[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
    state[1] = state[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
    state[2] = state[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]);
    state[3] = state[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]);
    state[4] = state[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]);
}

static model_status advance(Strut *s, double t, double h, double x, double v, int spring_cmd, int damper_cmd,
                            long n, char *msg)
{
    double state[5], st[5], k1[5], k2[5], k3[5], k4[5];
    double hs, h6;
    long i;
    model_status status;
    status = delayed_valve_command(&s->s.spring_valve, "spring", t, spring_cmd, msg);
    if (status != MODEL_OK) {
        return status;
    }
    status = delayed_valve_command(&s->s.damper_valve, "damper", t, damper_cmd, msg);
    if (status != MODEL_OK) {
        return status;
    }
    memcpy(state, s->s.state, sizeof state);
    status = T1_at(s, x, state[iT1], state[iV2], &state[iT1], msg);
    if (status != MODEL_OK) {
        return status;
    }
    if (s->s.spring_valve.state == 0 && v != s->s.v_prev) {
        state[iQ2] += flow_split_of_jump(&s->geom, -s->A * (v - s->s.v_prev));
    }
    hs = h / (double)n;
    for (i = 0; i < n; i++) {
        double dt0 = (double)i * hs;
        double xa, xm, xb;
        int spring_open;
        status = update_valves(s, t + dt0, state, x + v * dt0, v, msg);
        if (status != MODEL_OK) {
            return status;
        }
        spring_open = s->s.spring_valve.state == 0;
        /* Classical RK4 on the five states, written out as in strut.py. */
        xa = x + v * dt0;
        xm = xa + v * 0.5 * hs;
        xb = xa + v * hs;
        status = derivatives(s, state, xa, v, spring_open, 1, k1, msg); /* the outputs' states: in the memo */
        if (status != MODEL_OK) {
            return status;
        }
        rk4_stage(st, state, 0.5 * hs, k1);
        status = derivatives(s, st, xm, v, spring_open, 0, k2, msg);
        if (status != MODEL_OK) {
            return status;
        }
        rk4_stage(st, state, 0.5 * hs, k2);
        status = derivatives(s, st, xm, v, spring_open, 0, k3, msg);
        if (status != MODEL_OK) {
            return status;
        }
        rk4_stage(st, state, hs, k3);
        status = derivatives(s, st, xb, v, spring_open, 0, k4, msg);
        if (status != MODEL_OK) {
            return status;
        }
        h6 = hs / 6.0;
        rk4_combine(state, h6, k1, k2, k3, k4);
    }
    status = update_valves(s, t + h, state, x + v * h, v, msg);
    if (status != MODEL_OK) {
        return status;
    }
    memcpy(s->s.state, state, sizeof state);
    s->s.t = t + h;
    s->s.v_prev = v;
    s->s.has_x_end = 1;
    s->s.x_end = x + v * h;
    return MODEL_OK;
}

/* What a failed step must put back: every scalar of the state, the valves' queue bounds and the
 * one free slot of each queue that the step's command may have filled (pops only move the head). */
typedef struct Saved {
    double t, state[5], v_prev, x_end;
    int has_x_end;
    int valve[2][2];
    unsigned queue[2][2];
    ValveSwitch free_slot[2];
} Saved;

static void save(const Strut *s, Saved *k)
{
    const DelayedValve *valves[2];
    int i;
    valves[0] = &s->s.spring_valve;
    valves[1] = &s->s.damper_valve;
    k->t = s->s.t;
    memcpy(k->state, s->s.state, sizeof k->state);
    k->v_prev = s->s.v_prev;
    k->x_end = s->s.x_end;
    k->has_x_end = s->s.has_x_end;
    for (i = 0; i < 2; i++) {
        k->valve[i][0] = valves[i]->state;
        k->valve[i][1] = valves[i]->last_command;
        k->queue[i][0] = valves[i]->head;
        k->queue[i][1] = valves[i]->count;
        k->free_slot[i] = valves[i]->pending[(valves[i]->head + valves[i]->count) % VALVE_QUEUE_CAPACITY];
    }
}

static void restore(Strut *s, const Saved *k)
{
    DelayedValve *valves[2];
    int i;
    valves[0] = &s->s.spring_valve;
    valves[1] = &s->s.damper_valve;
    s->s.t = k->t;
    memcpy(s->s.state, k->state, sizeof k->state);
    s->s.v_prev = k->v_prev;
    s->s.x_end = k->x_end;
    s->s.has_x_end = k->has_x_end;
    for (i = 0; i < 2; i++) {
        valves[i]->state = k->valve[i][0];
        valves[i]->last_command = k->valve[i][1];
        valves[i]->head = k->queue[i][0];
        valves[i]->count = k->queue[i][1];
        valves[i]->pending[(k->queue[i][0] + k->queue[i][1]) % VALVE_QUEUE_CAPACITY] = k->free_slot[i];
    }
}

model_status strut_step(Strut *s, double t, double h, double x, double v, int spring_cmd, int damper_cmd,
                        char *msg)
{
    char r[32];
    double n_real;
    Saved saved;
    model_status status;
    if (!(isfinite(h) && h > 0.0)) {
        return model_fail(msg, MODEL_INVALID_INPUT, "communication step h = %s s must be finite and > 0",
                          model_repr(r, h));
    }
    status = check_inputs(s, x, v, "", msg);
    if (status != MODEL_OK) {
        return status;
    }
    status = check_inputs(s, x + v * h, v, "at the end of the step", msg);
    if (status != MODEL_OK) {
        return status;
    }
    if (spring_cmd != 0 && spring_cmd != 1) {
        return model_fail(msg, MODEL_INVALID_INPUT, "spring_cmd = %d must be 0 or 1", spring_cmd);
    }
    if (damper_cmd != 0 && damper_cmd != 1) {
        return model_fail(msg, MODEL_INVALID_INPUT, "damper_cmd = %d must be 0 or 1", damper_cmd);
    }
    if (h != s->steps_h) {
        n_real = ceil(h / s->params.max_step - 1e-9);
        if (n_real < 1.0) {
            n_real = 1.0;
        }
        if (!(n_real <= MAX_INTERNAL_STEPS)) {
            return model_fail(msg, MODEL_INVALID_INPUT,
                              "communication step h = %s s needs more internal steps of max_step than the native "
                              "build counts (2^31 - 1)", model_repr(r, h));
        }
        s->steps_h = h;
        s->steps_n = (long)n_real;
    }
    save(s, &saved);
    status = advance(s, t, h, x, v, spring_cmd, damper_cmd, s->steps_n, msg);
    if (status != MODEL_OK) {
        restore(s, &saved);
    }
    return status;
}

/* ---- accessors and state --------------------------------------------------------------------- */

int strut_has_x_end(const Strut *s)
{
    return s->s.has_x_end;
}

double strut_x_end(const Strut *s)
{
    return s->s.x_end;
}

const StrutParameters *strut_parameters(const Strut *s)
{
    return &s->params;
}

double strut_time(const Strut *s)
{
    return s->s.t;
}

void strut_state_vector(const Strut *s, double state[5])
{
    memcpy(state, s->s.state, 5 * sizeof(double));
}

size_t strut_state_size(void)
{
    return sizeof(StrutStateBlob);
}

void strut_get_state(const Strut *s, void *blob)
{
    StrutStateBlob header; /* only its first members are used: no 33 kB copy on the stack */
    memset(&header, 0, offsetof(StrutStateBlob, s));
    header.magic = STATE_BLOB_MAGIC;
    header.version = STATE_BLOB_VERSION;
    header.size = (unsigned)sizeof(StrutStateBlob);
    memcpy(blob, &header, offsetof(StrutStateBlob, s));
    memcpy((char *)blob + offsetof(StrutStateBlob, s), &s->s, sizeof s->s);
}

static model_status check_blob(const StrutStateBlob *b, char *msg)
{
    static const char *const names[5] = {"T1", "T2", "V2", "Q2", "y"};
    model_status status;
    int i;
    if (b->magic != STATE_BLOB_MAGIC || b->version != STATE_BLOB_VERSION || b->size != (unsigned)sizeof *b) {
        return model_fail(msg, MODEL_INVALID_INPUT,
                          "state blob: magic 0x%08x, version %u, size %u is not a strut state of this build "
                          "(0x%08x, %u, %u)", b->magic, b->version, b->size, STATE_BLOB_MAGIC, STATE_BLOB_VERSION,
                          (unsigned)sizeof *b);
    }
    if (!isfinite(b->s.t) || !isfinite(b->s.v_prev) || (b->s.has_x_end != 0 && b->s.has_x_end != 1) ||
        (b->s.has_x_end && !isfinite(b->s.x_end))) {
        return model_fail(msg, MODEL_INVALID_INPUT, "state blob: t = %.17g s, v_prev = %.17g m/s, x_end = %.17g m "
                          "(set %d) must be finite", b->s.t, b->s.v_prev, b->s.x_end, b->s.has_x_end);
    }
    for (i = 0; i < 5; i++) {
        if (!isfinite(b->s.state[i])) {
            return model_fail(msg, MODEL_INVALID_INPUT, "state blob: %s = %.17g is not finite", names[i],
                              b->s.state[i]);
        }
    }
    status = delayed_valve_validate(&b->s.spring_valve, "spring", msg);
    if (status != MODEL_OK) {
        return status;
    }
    return delayed_valve_validate(&b->s.damper_valve, "damper", msg);
}

model_status strut_set_state(Strut *s, const void *blob, char *msg)
{
    StrutStateBlob *b;
    model_status status;
    if (blob == NULL) {
        return model_fail(msg, MODEL_INVALID_INPUT, "state blob: NULL");
    }
    b = malloc(sizeof *b); /* the blob may be unaligned: check an aligned copy, off the stack */
    if (b == NULL) {
        return model_fail(msg, MODEL_INVALID_INPUT, "state blob: out of memory");
    }
    memcpy(b, blob, sizeof *b);
    status = check_blob(b, msg);
    if (status == MODEL_OK) {
        s->s = b->s;
    }
    free(b);
    return status;
}

/* ---- Model Exchange -------------------------------------------------------------------------- */

/* The piston flow's share of branch 2 when the valve is open: r A v with r = L1 / (L1 + L2). */
static double branch_share(const Strut *s, double v)
{
    if (s->s.spring_valve.state != 0) {
        return 0.0;
    }
    return flow_split_of_jump(&s->geom, s->A * v);
}

void strut_me_states(const Strut *s, double v, double xhat[STRUT_STATE_COUNT])
{
    memcpy(xhat, s->s.state, 5 * sizeof(double));
    xhat[iQ2] = s->s.state[iQ2] + branch_share(s, v);
}

model_status strut_me_set_states(Strut *s, const double xhat[STRUT_STATE_COUNT], double v, char *msg)
{
    static const char *const names[5] = {"T1", "T2", "V2", "Q2", "y"};
    int i;
    for (i = 0; i < 5; i++) {
        if (!isfinite(xhat[i])) {
            return model_fail(msg, MODEL_INVALID_INPUT, "continuous state %s = %.17g is not finite", names[i],
                              xhat[i]);
        }
    }
    memcpy(s->s.state, xhat, 5 * sizeof(double));
    s->s.state[iQ2] = xhat[iQ2] - branch_share(s, v);
    s->s.has_x_end = 0;  /* the solver follows x itself: no correction for an extrapolated x */
    return MODEL_OK;
}

void strut_me_nominals(const Strut *s, double nominal[STRUT_STATE_COUNT])
{
    nominal[iT1] = s->params.T_static;
    nominal[iT2] = s->params.T_static;
    nominal[iV2] = s->params.V2_static;
    nominal[iQ2] = s->A * 0.1;  /* the flow of a 0.1 m/s stroke */
    nominal[iY] = 0.01;
}

model_status strut_me_derivatives(const Strut *s, double x, double v, double d[STRUT_STATE_COUNT], char *msg)
{
    model_status status = check_inputs(s, x, v, "", msg);
    if (status != MODEL_OK) {
        return status;
    }
    /* dQ2/dt without the acceleration term is the rate of the shifted state Q2 + r A v */
    return derivatives(s, s->s.state, x, v, s->s.spring_valve.state == 0, 1, d, msg);
}

/* How far past its delay the head of the valve's queue is at t, as delayed_valve_update compares
 * it (due where >= 0): t - delay + VALVE_TIME_EPS - t_command, the delay of the switch's direction
 * taken from the state now; -1 s while nothing is pending. */
static double switch_indicator(const DelayedValve *valve, double t, const double delay[2])
{
    const ValveSwitch *head;
    if (valve->count == 0) {
        return -1.0;
    }
    head = &valve->pending[valve->head];
    return t - delay[head->value] + VALVE_TIME_EPS - head->t;
}

model_status strut_me_event_indicators(const Strut *s, double t, double x, double v,
                                       double z[STRUT_EVENT_INDICATOR_COUNT], char *msg)
{
    double delay[2];
    model_status status = check_inputs(s, x, v, "", msg);
    if (status != MODEL_OK) {
        return status;
    }
    z[0] = x - s->params.x_min;  /* the end stops' force has a kink at the ends of the stroke */
    z[1] = s->params.x_max - x;
    z[2] = -1.0;
    if (s->s.spring_valve.count > 0) {
        status = spring_delays(s, s->s.state, x, v, delay, msg);
        if (status != MODEL_OK) {
            return status;
        }
        z[2] = switch_indicator(&s->s.spring_valve, t, delay);
    }
    damper_delays(s, v, delay);
    z[3] = switch_indicator(&s->s.damper_valve, t, delay);
    return MODEL_OK;
}

/* Event mode at t, one call per step of the event iteration. x may have jumped from x_before:
 * then this call moves the gas in accumulator 1 adiabatically, as a co-simulation strut does when
 * the new x arrives, and asks for another (*again = 1). Otherwise the commands register at t and
 * the switches due apply (the branch flow is 0 where the spring valve switched: the shifted state
 * starts from the piston flow's share when it opens). So a switch that the jump makes due applies
 * a step of super-dense time after it: outputs read between the two steps are a co-simulation
 * strut's at the point (the jump taken, the switch not yet). A pending switch becomes due where
 * its event indicator crosses zero, not at a time event: its delay follows the state. */
model_status strut_me_event(Strut *s, double t, double x_before, double x, double v, int spring_cmd, int damper_cmd,
                            int *again, char *msg)
{
    model_status status = check_inputs(s, x, v, "", msg);
    *again = 0;
    if (status == MODEL_OK && (spring_cmd < 0 || spring_cmd > 1 || damper_cmd < 0 || damper_cmd > 1)) {
        status = model_fail(msg, MODEL_INVALID_INPUT, "spring_cmd = %d, damper_cmd = %d must be 0 or 1", spring_cmd,
                            damper_cmd);
    }
    if (status == MODEL_OK && x_before != x) {
        s->s.has_x_end = 1;
        s->s.x_end = x_before;
        status = T1_at(s, x, s->s.state[iT1], s->s.state[iV2], &s->s.state[iT1], msg);
        s->s.has_x_end = 0;
        *again = status == MODEL_OK;
        s->s.t = t;
        return status;
    }
    if (status == MODEL_OK) {
        status = delayed_valve_command(&s->s.spring_valve, "spring", t, spring_cmd, msg);
    }
    if (status == MODEL_OK) {
        status = delayed_valve_command(&s->s.damper_valve, "damper", t, damper_cmd, msg);
    }
    if (status != MODEL_OK) {
        return status;
    }
    status = update_valves(s, t, s->s.state, x, v, msg);  /* the branch flow is 0 where the valve switched */
    if (status != MODEL_OK) {
        return status;
    }
    s->s.t = t;
    return MODEL_OK;
}
