/* Floating-piston nitrogen accumulators (mirror of strut_physics/accumulator.py):
 * thermal (fixed gas mass, thermal-time-constant energy equation) or polytropic (p V^n = const). */
#ifndef STRUT_ACCUMULATOR_H
#define STRUT_ACCUMULATOR_H

#include "gas.h"
#include "model_status.h"

#include <math.h>

/* The last two gas states a thermal accumulator evaluated (accumulator.h: accumulator_gas_state). */
typedef struct GasMemo { double T[2], v[2], p[2], T_dpdT[2], cv[2]; int newest; } GasMemo;

typedef struct Accumulator {
    int thermal;            /* 1: ThermalAccumulator, 0: PolytropicAccumulator */
    const char *name;       /* "1" or "2" (static strings) */
    double V_floor;
    /* thermal */
    GasModel gas;
    double mass, inv_mass, T_ambient, inv_tau;
    GasMemo memo;           /* a cache of a pure function, written through const Accumulator pointers */
    /* polytropic */
    double p_static, T_static, V_static, n;
} Accumulator;

model_status gas_mass_from_charge(const GasModel *gas, double p_static, double T_static, double V_static,
                                  double *mass, char *msg);
model_status thermal_accumulator_init(Accumulator *acc, const char *name, const GasModel *gas, double p_static,
                                      double T_static, double V_static, double T_ambient, double tau,
                                      double V_floor, char *msg);
model_status polytropic_accumulator_init(Accumulator *acc, const char *name, double p_static, double T_static,
                                         double V_static, double n, double V_floor, char *msg);
double accumulator_temperature(const Accumulator *acc, double T_state, double V);
/* The message of MODEL_BOTTOMING: gas volume V below its floor (the floating piston would bottom out). */
void accumulator_bottoming(const char *name, double V, double V_floor, char *msg);

/* ---- the hot path, inline in its callers ---------------------------------------------------- */

/* gas_state(T, v), remembering the last two states evaluated (accumulator.py: _gas_state). A host
 * reads the outputs before each step, at the state the step then starts from, so the step's
 * correction of T1 and its first Runge-Kutta stage find their gas states here: 3 of the 12
 * evaluations of a step. The memo caches a pure function, so it is written through the const
 * pointer: every Accumulator lives in a malloc'ed Strut, none is defined const. */
static inline model_status accumulator_gas_state(const Accumulator *acc, double T, double v, double *p,
                                                 double *T_dpdT, double *cv, char *msg)
{
    GasMemo *memo = (GasMemo *)&acc->memo;
    int i = T == memo->T[0] && v == memo->v[0] ? 0 : T == memo->T[1] && v == memo->v[1] ? 1 : -1;
    if (i < 0) {
        model_status status;
        i = 1 - memo->newest; /* the older entry makes way */
        status = gas_state(&acc->gas, T, v, &memo->p[i], &memo->T_dpdT[i], &memo->cv[i], msg);
        if (status != MODEL_OK) {
            memo->T[i] = NAN; /* matches nothing */
            return status;
        }
        memo->T[i] = T;
        memo->v[i] = v;
        memo->newest = i;
    }
    *p = memo->p[i];
    *T_dpdT = memo->T_dpdT[i];
    *cv = memo->cv[i];
    return MODEL_OK;
}

/* Pressure [Pa] and dT/dt [K/s] at gas temperature T, volume V and its rate dV_dt. memo = 0: a state
 * no evaluation has met (the Runge-Kutta stages 2 to 4 of a step), so the memo is neither searched
 * nor filled; the same numbers either way. */
static inline model_status accumulator_evaluate(const Accumulator *acc, double T, double V, double dV_dt, int memo,
                                                double *p_out, double *dT_dt, char *msg)
{
    if (!(V >= acc->V_floor)) {
        accumulator_bottoming(acc->name, V, acc->V_floor, msg);
        return MODEL_BOTTOMING;
    }
    if (acc->thermal) {
        double p, T_dpdT, cv;
        model_status status = memo ? accumulator_gas_state(acc, T, V * acc->inv_mass, &p, &T_dpdT, &cv, msg)
                                   : gas_state(&acc->gas, T, V * acc->inv_mass, &p, &T_dpdT, &cv, msg);
        if (status != MODEL_OK) {
            return status;
        }
        *p_out = p;
        *dT_dt = (acc->T_ambient - T) * acc->inv_tau - T_dpdT / cv * dV_dt * acc->inv_mass;
        return MODEL_OK;
    }
    *p_out = acc->p_static * model_pow(acc->V_static / V, acc->n);
    *dT_dt = 0.0;
    return MODEL_OK;
}

/* Thermal only: temperature change [K] of a small, fast volume change dV from (T, V). */
static inline model_status accumulator_adiabatic_temperature_change(const Accumulator *acc, double T, double V,
                                                                    double dV, double *dT, char *msg)
{
    double p, T_dpdT, cv;
    model_status status = accumulator_gas_state(acc, T, V * acc->inv_mass, &p, &T_dpdT, &cv, msg);
    if (status != MODEL_OK) {
        return status;
    }
    *dT = -T_dpdT / cv * dV * acc->inv_mass;
    return MODEL_OK;
}

#endif
