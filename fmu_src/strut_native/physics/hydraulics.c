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

/* Piston plus the oil inertia seen at the piston: A^2 (L0 + L1 L2/(L1+L2)) open, A^2 (L0 + L1) closed. */
double added_mass(const HydraulicGeometry *g, double m_piston, int valve_open)
{
    double L_branch = valve_open ? g->L1 * g->L2 / hydraulic_L_sum(g) : g->L1;
    return m_piston + model_pow(g->A_piston, 2.0) * (g->L0 + L_branch);
}
