/* Incompressible, inviscid oil flow with inertia (mirror of strut_physics/hydraulics.py). */
#ifndef STRUT_HYDRAULICS_H
#define STRUT_HYDRAULICS_H

#include <math.h>

/* k_valve: the open spring valve's quadratic drop k Q2 |Q2| in branch 2 [Pa s^2/m^6] */
typedef struct HydraulicGeometry { double A_piston, L0, L1, L2, R_flow, k_valve; } HydraulicGeometry;

void hydraulic_geometry_from_dimensions(HydraulicGeometry *g, double d_piston, double d_pipe, double l_pipe,
                                        double rho_oil, double R_flow, double k_valve);
double added_mass(const HydraulicGeometry *g, double m_piston, int valve_open);

/* ---- the hot path, inline in its callers ---------------------------------------------------- */

static inline double hydraulic_L_sum(const HydraulicGeometry *g)
{
    return g->L1 + g->L2;
}

/* dQ2/dt [m^3/s^2] with the spring valve open; dQ0_dt = -A a (the stepper passes 0). */
static inline double flow_derivative(const HydraulicGeometry *g, double p1, double p2, double Q1, double Q2,
                                     double dQ0_dt)
{
    return (p1 - p2 + g->R_flow * (Q1 - Q2) - g->k_valve * Q2 * fabs(Q2) + g->L1 * dQ0_dt) / hydraulic_L_sum(g);
}

/* Change of Q2 when Q0 jumps by dQ0 with the valve open: split in inverse proportion to inertance. */
static inline double flow_split_of_jump(const HydraulicGeometry *g, double dQ0)
{
    return g->L1 / hydraulic_L_sum(g) * dQ0;
}

/* Junction pressure [Pa], without the acceleration term. */
static inline double junction_pressure(const HydraulicGeometry *g, double p1, double p2, double Q1, double Q2,
                                       int valve_open)
{
    if (valve_open) {
        return (g->L2 * (p1 + g->R_flow * Q1) + g->L1 * (p2 + g->R_flow * Q2 + g->k_valve * Q2 * fabs(Q2))) /
               hydraulic_L_sum(g);
    }
    return p1 + g->R_flow * Q1;
}

#endif
