/* Floating-piston nitrogen accumulators (mirror of strut_physics/accumulator.py):
 * thermal (fixed gas mass, thermal-time-constant energy equation) or polytropic (p V^n = const). */
#ifndef STRUT_ACCUMULATOR_H
#define STRUT_ACCUMULATOR_H

#include "gas.h"
#include "model_status.h"

/* The last two gas states a thermal accumulator evaluated (accumulator.c: memo_gas_state). */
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
/* Pressure [Pa] and dT/dt [K/s] at gas temperature T, volume V and its rate dV_dt. */
model_status accumulator_evaluate(const Accumulator *acc, double T, double V, double dV_dt,
                                  double *p, double *dT_dt, char *msg);
double accumulator_temperature(const Accumulator *acc, double T_state, double V);
/* Thermal only: temperature change [K] of a small, fast volume change dV from (T, V). */
model_status accumulator_adiabatic_temperature_change(const Accumulator *acc, double T, double V, double dV,
                                                      double *dT, char *msg);

#endif
