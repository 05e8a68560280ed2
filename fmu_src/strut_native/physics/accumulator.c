/* Floating-piston nitrogen accumulators (mirror of strut_physics/accumulator.py).
 * Thermal: dT/dt = (T_ambient - T)/tau - (T/c_v) (dp/dT)_v dv/dt on a fixed gas mass.
 * Polytropic: p V^n = p_static V_static^n, no temperature state. */
#include "accumulator.h"

#include <math.h>
#include <string.h>

static model_status check_charge(double p_static, double T_static, double V_static, char *msg)
{
    const char *names[3] = {"p_static", "T_static", "V_static"};
    double values[3];
    char r[32];
    int i;
    values[0] = p_static;
    values[1] = T_static;
    values[2] = V_static;
    for (i = 0; i < 3; i++) {
        if (!(isfinite(values[i]) && values[i] > 0.0)) {
            return model_fail(msg, MODEL_INVALID_PARAMETER, "%s = %s must be finite and > 0", names[i],
                              model_repr(r, values[i]));
        }
    }
    return MODEL_OK;
}

static model_status bottoming(const char *name, double V, double V_floor, char *msg)
{
    char a[32], b[32];
    return model_fail(msg, MODEL_BOTTOMING,
                      "accumulator %s: gas volume %s m^3 below its floor %s m^3 (the floating piston would bottom out)",
                      name, model_repr(a, V), model_repr(b, V_floor));
}

model_status gas_mass_from_charge(const GasModel *gas, double p_static, double T_static, double V_static,
                                  double *mass, char *msg)
{
    double v;
    model_status status = check_charge(p_static, T_static, V_static, msg);
    if (status != MODEL_OK) {
        return status;
    }
    status = gas_specific_volume(gas, p_static, T_static, &v, msg);
    if (status != MODEL_OK) {
        return status;
    }
    *mass = V_static / v;
    return MODEL_OK;
}

model_status thermal_accumulator_init(Accumulator *acc, const char *name, const GasModel *gas, double p_static,
                                      double T_static, double V_static, double T_ambient, double tau,
                                      double V_floor, char *msg)
{
    char r[32];
    model_status status;
    if (!(isfinite(tau) && tau > 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "tau_thermal = %s s must be finite and > 0", model_repr(r, tau));
    }
    if (!(isfinite(T_ambient) && T_ambient > 0.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "T_ambient = %s K must be finite and > 0",
                          model_repr(r, T_ambient));
    }
    memset(acc, 0, sizeof *acc);
    acc->thermal = 1;
    acc->name = name;
    acc->gas = *gas;
    status = gas_mass_from_charge(gas, p_static, T_static, V_static, &acc->mass, msg);
    if (status != MODEL_OK) {
        return status;
    }
    acc->inv_mass = 1.0 / acc->mass;
    acc->T_ambient = T_ambient;
    acc->inv_tau = 1.0 / tau;
    acc->V_floor = V_floor;
    acc->memo.T[0] = acc->memo.T[1] = NAN; /* no (T, v) equals NaN: the memo matches nothing */
    acc->memo.v[0] = acc->memo.v[1] = NAN;
    return MODEL_OK;
}

model_status polytropic_accumulator_init(Accumulator *acc, const char *name, double p_static, double T_static,
                                         double V_static, double n, double V_floor, char *msg)
{
    char r[32];
    model_status status = check_charge(p_static, T_static, V_static, msg);
    if (status != MODEL_OK) {
        return status;
    }
    if (!(isfinite(n) && 1.0 <= n && n <= 2.0)) {
        return model_fail(msg, MODEL_INVALID_PARAMETER, "polytropic_n = %s must lie in [1, 2]", model_repr(r, n));
    }
    memset(acc, 0, sizeof *acc);
    acc->thermal = 0;
    acc->name = name;
    acc->p_static = p_static;
    acc->T_static = T_static;
    acc->V_static = V_static;
    acc->n = n;
    acc->V_floor = V_floor;
    return MODEL_OK;
}

/* gas_state(T, v), remembering the last two states evaluated (accumulator.py: _gas_state). A host
 * reads the outputs before each step, at the state the step then starts from, so the step's
 * correction of T1 and its first Runge-Kutta stage find their gas states here: 3 of the 12
 * evaluations of a step. The memo caches a pure function, so it is written through the const
 * pointer: every Accumulator lives in a malloc'ed Strut, none is defined const. */
static inline model_status memo_gas_state(const Accumulator *acc, double T, double v, double *p, double *T_dpdT,
                                          double *cv, char *msg)
{
    GasMemo *memo = (GasMemo *)&acc->memo;
    model_status status;
    int i = T == memo->T[0] && v == memo->v[0] ? 0 : T == memo->T[1] && v == memo->v[1] ? 1 : -1;
    if (i < 0) {
        status = gas_state(&acc->gas, T, v, p, T_dpdT, cv, msg);
        if (status != MODEL_OK) {
            return status;
        }
        i = 1 - memo->newest; /* the older entry makes way */
        memo->T[i] = T;
        memo->v[i] = v;
        memo->p[i] = *p;
        memo->T_dpdT[i] = *T_dpdT;
        memo->cv[i] = *cv;
        memo->newest = i;
        return MODEL_OK;
    }
    *p = memo->p[i];
    *T_dpdT = memo->T_dpdT[i];
    *cv = memo->cv[i];
    return MODEL_OK;
}

model_status accumulator_evaluate(const Accumulator *acc, double T, double V, double dV_dt,
                                  double *p_out, double *dT_dt, char *msg)
{
    if (!(V >= acc->V_floor)) {
        return bottoming(acc->name, V, acc->V_floor, msg);
    }
    if (acc->thermal) {
        double p, T_dpdT, cv;
        model_status status = memo_gas_state(acc, T, V * acc->inv_mass, &p, &T_dpdT, &cv, msg);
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

double accumulator_temperature(const Accumulator *acc, double T_state, double V)
{
    if (acc->thermal) {
        return T_state;
    }
    return acc->T_static * model_pow(acc->V_static / V, acc->n - 1.0);
}

model_status accumulator_adiabatic_temperature_change(const Accumulator *acc, double T, double V, double dV,
                                                      double *dT, char *msg)
{
    double p, T_dpdT, cv;
    model_status status = memo_gas_state(acc, T, V * acc->inv_mass, &p, &T_dpdT, &cv, msg);
    if (status != MODEL_OK) {
        return status;
    }
    *dT = -T_dpdT / cv * dV * acc->inv_mass;
    return MODEL_OK;
}
