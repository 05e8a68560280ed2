/* Incompressible, inviscid oil flow with inertia (mirror of strut_physics/hydraulics.py). */
#ifndef STRUT_HYDRAULICS_H
#define STRUT_HYDRAULICS_H

/* k_valve: the open spring valve's quadratic drop k Q2 |Q2| in branch 2 [Pa s^2/m^6] */
typedef struct HydraulicGeometry { double A_piston, L0, L1, L2, R_flow, k_valve; } HydraulicGeometry;

void hydraulic_geometry_from_dimensions(HydraulicGeometry *g, double d_piston, double d_pipe, double l_pipe,
                                        double rho_oil, double R_flow, double k_valve);
double hydraulic_L_sum(const HydraulicGeometry *g);
double flow_derivative(const HydraulicGeometry *g, double p1, double p2, double Q1, double Q2, double dQ0_dt);
double flow_split_of_jump(const HydraulicGeometry *g, double dQ0);
double junction_pressure(const HydraulicGeometry *g, double p1, double p2, double Q1, double Q2, int valve_open);
double added_mass(const HydraulicGeometry *g, double m_piston, int valve_open);

#endif
