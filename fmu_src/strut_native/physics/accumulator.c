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

void accumulator_bottoming(const char *name, double V, double V_floor, char *msg)
{
    char a[32], b[32];
    model_fail(msg, MODEL_BOTTOMING,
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

double accumulator_temperature(const Accumulator *acc, double T_state, double V)
{
    if (acc->thermal) {
        return T_state;
    }
    return acc->T_static * model_pow(acc->V_static / V, acc->n - 1.0);
}
