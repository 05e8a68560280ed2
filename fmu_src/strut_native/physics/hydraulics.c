/* Incompressible, inviscid oil flow with inertia (mirror of strut_physics/hydraulics.py).
 * Valve open: (L1 + L2) dQ2/dt = p1 - p2 + R (Q1 - Q2) - k Q2 |Q2| + L1 dQ0/dt; closed: Q2 = 0. */
#include "hydraulics.h"

#include <math.h>

#include "model_status.h"

#define PI 3.141592653589793

void hydraulic_geometry_from_dimensions(HydraulicGeometry *g, double d_piston, double d_pipe, double l_pipe,
                                        double rho_oil, double R_flow, double k_valve)
{
    double A_pipe = PI / 4.0 * model_pow(d_pipe, 2.0);
    double L = rho_oil * l_pipe / A_pipe; /* inertance L = rho l / A of one pipe */
    g->A_piston = PI / 4.0 * model_pow(d_piston, 2.0);
    g->L0 = L;
    g->L1 = L;
    g->L2 = L;
    g->R_flow = R_flow;
    g->k_valve = k_valve;
}

double hydraulic_L_sum(const HydraulicGeometry *g)
{
    return g->L1 + g->L2;
}

/* dQ2/dt [m^3/s^2] with the spring valve open; dQ0_dt = -A a (the stepper passes 0). */
double flow_derivative(const HydraulicGeometry *g, double p1, double p2, double Q1, double Q2, double dQ0_dt)
{
    return (p1 - p2 + g->R_flow * (Q1 - Q2) - g->k_valve * Q2 * fabs(Q2) + g->L1 * dQ0_dt) / hydraulic_L_sum(g);
}

/* Change of Q2 when Q0 jumps by dQ0 with the valve open: split in inverse proportion to inertance. */
double flow_split_of_jump(const HydraulicGeometry *g, double dQ0)
{
    return g->L1 / hydraulic_L_sum(g) * dQ0;
}

/* Junction pressure [Pa], without the acceleration term. */
double junction_pressure(const HydraulicGeometry *g, double p1, double p2, double Q1, double Q2, int valve_open)
{
    if (valve_open) {
        return (g->L2 * (p1 + g->R_flow * Q1) + g->L1 * (p2 + g->R_flow * Q2 + g->k_valve * Q2 * fabs(Q2))) /
               hydraulic_L_sum(g);
    }
    return p1 + g->R_flow * Q1;
}

/* Piston plus the oil inertia seen at the piston: A^2 (L0 + L1 L2/(L1+L2)) open, A^2 (L0 + L1) closed. */
double added_mass(const HydraulicGeometry *g, double m_piston, int valve_open)
{
    double L_branch = valve_open ? g->L1 * g->L2 / hydraulic_L_sum(g) : g->L1;
    return m_piston + model_pow(g->A_piston, 2.0) * (g->L0 + L_branch);
}
