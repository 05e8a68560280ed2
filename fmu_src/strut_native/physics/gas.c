/* Equations of state of nitrogen behind one interface (mirror of strut_physics/gas.py).
 *
 * The BWR constants printed in the seed are corrupted (c and C0 lost their exponent signs); the
 * default set is Cooper & Goldfrank (1967) as tabulated by Moran & Shapiro, converted to Pa and
 * per-kg units. The floating-point operations follow gas.py term by term and in the same order,
 * so that both agree to the last bit on the same libm. */
#include "gas.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const BWRConstants BWR_NITROGEN = {
    0.115541, 136.043, 2.96655e-6, 1.45431e-3, 3357.51, 1.04059e6, 5.78615e-9, 6.75374e-6, R_N2
};

const BWRConstants BWR_NITROGEN_SEED_PRINTED = {
    0.15703387, 136.0474619, 2.96625e-6, 0.001454417, 7.3806143e-5, 1.0405873e-6, 5.7863972e-9, 6.7539311e-6, R_N2
};

/* Jacobsen et al. ideal-gas heat capacity of nitrogen (seed eq. 3-3). */
static const double N1 = -837.079888737, N2 = 37.9147114487, N3 = -0.601737844275;
static const double N4_MINUS_1 = 3.50418363823 - 1.0; /* N4 - 1.0, folded once, as gas.py's _N4_MINUS_1 */
static const double N5 = -8.74955653028e-6, N6 = 1.48958507239e-8;
static const double N7 = -2.56370354277e-12, N8 = 1.00773735767, N9 = 3353.4061;

/* cv_ideal_nitrogen from iT = 1/T, y = N9 iT and ey = exp(y), which the BWR state computes up front
 * (both of its exp calls first, so that fewer values live across them): N1/T^3 + N2/T^2 + N3/T in
 * Horner form on 1/T, N8 y^2 e^y / (e^y - 1)^2 as N8 r r e^y with r = y / (e^y - 1). One division
 * instead of five and no pow, the operations of gas.py's _cv_ideal. */
static inline double cv_ideal(double T, double iT, double y, double ey, double R)
{
    double r = y / (ey - 1.0);
    return R * (((N1 * iT + N2) * iT + N3) * iT + N4_MINUS_1
                + T * (N5 + T * (N6 + T * N7))
                + N8 * r * r * ey);
}

double cv_ideal_nitrogen(double T, double R)
{
    double iT = 1.0 / T;
    double y = N9 * iT;
    return cv_ideal(T, iT, y, exp(y), R);
}

void gas_bwr_init(GasModel *g, const BWRConstants *constants, int real_gas_cv)
{
    memset(g, 0, sizeof *g);
    g->kind = GAS_KIND_BWR;
    g->k = *constants;
    g->R = constants->R;
    g->real_gas_cv = real_gas_cv;
    g->c_over_gamma = constants->c / constants->gamma; /* once, not per call: the same bits */
    g->a_alpha = constants->a * constants->alpha;      /* a alpha w3 w3 and 2 C0 iT2 evaluate left to */
    g->two_C0 = 2.0 * constants->C0;                   /* right: these products first, the same bits */
    g->name = real_gas_cv ? "bwr" : "bwr_seed_cv";
    g->T_min = 150.0;
    g->T_max = 600.0;
    g->rho_max = 600.0;
}

void gas_ideal_init(GasModel *g, double R)
{
    memset(g, 0, sizeof *g);
    g->kind = GAS_KIND_IDEAL;
    g->name = "ideal";
    g->R = R;
    g->T_min = 100.0;
    g->T_max = 1500.0;
    g->rho_max = 1000.0;
}

model_status gas_model_make(GasModel *g, const char *name, char *msg)
{
    char r[600];
    if (name != NULL && strcmp(name, "bwr") == 0) {
        gas_bwr_init(g, &BWR_NITROGEN, 1);
        return MODEL_OK;
    }
    if (name != NULL && strcmp(name, "bwr_seed_cv") == 0) {
        gas_bwr_init(g, &BWR_NITROGEN, 0);
        return MODEL_OK;
    }
    if (name != NULL && strcmp(name, "ideal") == 0) {
        gas_ideal_init(g, R_N2);
        return MODEL_OK;
    }
    if (name != NULL && strcmp(name, "coolprop") == 0) {
        return model_fail(msg, MODEL_INVALID_PARAMETER,
                          "gas_model coolprop needs the Python flavour of the FMU: the native build has no "
                          "CoolProp; choose bwr, bwr_seed_cv, ideal, polytropic or anelastic");
    }
    return model_fail(msg, MODEL_INVALID_PARAMETER,
                      "gas_model = %s is not a thermal gas model; choose one of ('bwr', 'bwr_seed_cv', 'ideal', "
                      "'coolprop')", model_repr_str(r, sizeof r, name));
}

model_status gas_check_temperature(const GasModel *g, double T, const char *context, char *msg)
{
    char a[32], b[32], c[32];
    if (!(g->T_min <= T && T <= g->T_max)) {
        return model_fail(msg, MODEL_GAS_STATE, "%s: gas temperature T = %s K outside the valid range [%s, %s] K%s",
                          g->name, model_repr(a, T), model_repr(b, g->T_min), model_repr(c, g->T_max), context);
    }
    return MODEL_OK;
}

static void format_g6(char *buf, double value)
{
    if (isnan(value)) {
        strcpy(buf, "nan");
    } else if (isinf(value)) {
        strcpy(buf, value > 0 ? "inf" : "-inf");
    } else {
        sprintf(buf, "%.6g", value);
    }
}

model_status gas_check(const GasModel *g, double T, double v, char *msg)
{
    char a[32], b[32], c[32], d[32], context[64];
    if (!(g->T_min <= T && T <= g->T_max)) {
        snprintf(context, sizeof context, " (v = %s m^3/kg)", model_repr(a, v));
        return gas_check_temperature(g, T, context, msg);
    }
    if (!(v * g->rho_max >= 1.0)) {
        format_g6(b, v > 0 ? 1.0 / v : (double)NAN);
        return model_fail(msg, MODEL_GAS_STATE,
                          "%s: gas specific volume v = %s m^3/kg (density %s kg/m^3) outside the valid range "
                          "(density up to %s kg/m^3) at T = %s K",
                          g->name, model_repr(a, v), b, model_repr(c, g->rho_max), model_repr(d, T));
    }
    return MODEL_OK;
}

model_status gas_state(const GasModel *g, double T, double v, double *p_out, double *T_dpdT_out, double *cv_out,
                       char *msg)
{
    if (!(g->T_min <= T && T <= g->T_max && v * g->rho_max >= 1.0)) {
        return gas_check(g, T, v, msg); /* the test of gas_check, inline on the hot path; it words the message */
    }
    if (g->kind == GAS_KIND_BWR) {
        const BWRConstants *k = &g->k;
        double w = 1.0 / v;
        double w2 = w * w;
        double gw2 = k->gamma * w2;
        double iT = 1.0 / T;
        double y = N9 * iT;
        double e = exp(-gw2);
        double ey = exp(y);
        double w3 = w2 * w;
        double RT = k->R * T;
        double iT2 = iT * iT;
        double exp_term = k->c * w3 * (1.0 + gw2) * e * iT2;
        double p = (RT * w + (k->B0 * RT - k->A0 - k->C0 * iT2) * w2 + (k->b * RT - k->a) * w3
                    + g->a_alpha * w3 * w3 + exp_term);
        double T_dpdT = RT * w + (k->B0 * RT + g->two_C0 * iT2) * w2 + k->b * RT * w3 - 2.0 * exp_term;
        double cv = cv_ideal(T, iT, y, ey, k->R);
        if (g->real_gas_cv) {
            cv += 6.0 * iT2 * iT * (k->C0 * w - g->c_over_gamma * (1.0 - (1.0 + 0.5 * gw2) * e));
        }
        *p_out = p;
        *T_dpdT_out = T_dpdT;
        *cv_out = cv;
    } else {
        double p = g->R * T / v;
        *p_out = p;
        *T_dpdT_out = p;
        *cv_out = cv_ideal_nitrogen(T, g->R);
    }
    return MODEL_OK;
}

model_status gas_pressure(const GasModel *g, double T, double v, double *p, char *msg)
{
    double T_dpdT, cv;
    return gas_state(g, T, v, p, &T_dpdT, &cv, msg);
}

/* (dp/d rho) at constant T, rho = 1/v: used by the inversion. */
double gas_dp_dw(const GasModel *g, double T, double w)
{
    if (g->kind == GAS_KIND_BWR) {
        const BWRConstants *k = &g->k;
        double RT = k->R * T;
        double iT2 = 1.0 / (T * T);
        double w2 = w * w;
        double e = exp(-k->gamma * w2);
        return (RT + 2.0 * (k->B0 * RT - k->A0 - k->C0 * iT2) * w + 3.0 * (k->b * RT - k->a) * w2
                + 6.0 * k->a * k->alpha * w2 * w2 * w
                + k->c * iT2 * e * (3.0 * w2 + 3.0 * k->gamma * w2 * w2
                                    - 2.0 * (k->gamma * k->gamma) * (w2 * w2 * w2)));
    }
    return g->R * T;
}

/* Newton's method on density, started from the ideal gas and kept inside a bracket that shrinks
 * with every iterate (bisection whenever Newton leaves it). */
model_status gas_specific_volume(const GasModel *g, double p, double T, double *v_out, char *msg)
{
    char a[32], b[32], c[32];
    double lo, hi, w, f, slope, w_new, p_hi;
    int i;
    model_status status;
    if (!(isfinite(p) && p > 0.0)) {
        return model_fail(msg, MODEL_GAS_STATE, "%s: cannot invert for pressure p = %s Pa (must be > 0)",
                          g->name, model_repr(a, p));
    }
    status = gas_check_temperature(g, T, "", msg);
    if (status != MODEL_OK) {
        return status;
    }
    lo = 0.0;
    hi = g->rho_max;
    status = gas_pressure(g, T, 1.0 / hi, &p_hi, msg);
    if (status != MODEL_OK) {
        return status;
    }
    if (p_hi < p) {
        return model_fail(msg, MODEL_GAS_STATE,
                          "%s: pressure p = %s Pa at T = %s K needs a density above the valid limit %s kg/m^3",
                          g->name, model_repr(a, p), model_repr(b, T), model_repr(c, g->rho_max));
    }
    w = p / (g->R * T);
    if (0.5 * hi < w) {
        w = 0.5 * hi;
    }
    for (i = 0; i < 200; i++) {
        double p_w;
        status = gas_pressure(g, T, 1.0 / w, &p_w, msg);
        if (status != MODEL_OK) {
            return status;
        }
        f = p_w - p;
        if (f > 0.0) {
            hi = w;
        } else {
            lo = w;
        }
        if (fabs(f) <= 1e-13 * p) {
            *v_out = 1.0 / w;
            return MODEL_OK;
        }
        slope = gas_dp_dw(g, T, w);
        w_new = slope > 0.0 ? w - f / slope : 0.5 * (lo + hi);
        if (!(lo < w_new && w_new < hi)) {
            w_new = 0.5 * (lo + hi);
        }
        if (fabs(w_new - w) <= 1e-15 * w) {
            *v_out = 1.0 / w_new;
            return MODEL_OK;
        }
        w = w_new;
    }
    return model_fail(msg, MODEL_GAS_STATE, "%s: no convergence inverting p = %s Pa at T = %s K",
                      g->name, model_repr(a, p), model_repr(b, T));
}
