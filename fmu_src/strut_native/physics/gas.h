/* Equations of state of nitrogen behind one interface (mirror of strut_physics/gas.py).
 * Per kilogram, SI: pressure(T, v), (dp/dT)_v, c_v, the inverse specific_volume(p, T) and
 * state(T, v) = (p, T (dp/dT)_v, c_v), the hot path. coolprop is not available natively. */
#ifndef STRUT_GAS_H
#define STRUT_GAS_H

#include "model_status.h"

#define R_N2 296.80

typedef struct BWRConstants { double a, A0, b, B0, c, C0, alpha, gamma, R; } BWRConstants;

extern const BWRConstants BWR_NITROGEN;              /* Cooper & Goldfrank (1967): the default */
extern const BWRConstants BWR_NITROGEN_SEED_PRINTED; /* as printed in the seed (corrupted) */

typedef enum { GAS_KIND_BWR = 0, GAS_KIND_IDEAL } gas_kind;

typedef struct GasModel {
    gas_kind kind;
    const char *name;      /* "bwr", "bwr_seed_cv", "ideal" (static strings) */
    double R, T_min, T_max, rho_max;
    BWRConstants k;        /* BWR only */
    int real_gas_cv;       /* BWR only */
    double c_over_gamma;   /* BWR only: k.c / k.gamma, computed once */
    double a_alpha, two_C0; /* BWR only: k.a k.alpha and 2 k.C0, computed once */
} GasModel;

double cv_ideal_nitrogen(double T, double R);

void gas_bwr_init(GasModel *g, const BWRConstants *constants, int real_gas_cv);
void gas_ideal_init(GasModel *g, double R);
/* make_gas_model: "bwr", "bwr_seed_cv", "ideal"; "coolprop" is refused (MODEL_INVALID_PARAMETER). */
model_status gas_model_make(GasModel *g, const char *name, char *msg);

model_status gas_check_temperature(const GasModel *g, double T, const char *context, char *msg);
model_status gas_check(const GasModel *g, double T, double v, char *msg);
model_status gas_state(const GasModel *g, double T, double v, double *p, double *T_dpdT, double *cv, char *msg);
model_status gas_pressure(const GasModel *g, double T, double v, double *p, char *msg);
double gas_dp_dw(const GasModel *g, double T, double w);
model_status gas_specific_volume(const GasModel *g, double p, double T, double *v, char *msg);

#endif
