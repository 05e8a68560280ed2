"""Incompressible, inviscid oil flow with inertia (seed section 3.2.3 and Appendix C).

The strut pushes ``Q0 = -A v`` into the junction; pipe 1 leads to accumulator 1, pipe 2 through
the spring valve to accumulator 2. With the valve open

    L1 dQ1/dt = p_J - p1 - R Q1,   L2 dQ2/dt = p_J - p2 - R Q2,   Q1 + Q2 = Q0,

and eliminating the junction pressure p_J through the constraint leaves one flow state, Q2:

    (L1 + L2) dQ2/dt = p1 - p2 + R (Q1 - Q2) + L1 dQ0/dt
    p_J = [L2 (p1 + R Q1) + L1 (p2 + R Q2)] / (L1 + L2) + L1 L2 / (L1 + L2) dQ0/dt.

The open spring valve adds a quadratic drop ``k Q2 |Q2|`` to branch 2 (seed 4.5.1: a cartridge
valve rated 1000 l/min; ``k = dp_rated / Q_rated^2``), so that ``R Q2`` reads ``R Q2 + k Q2 |Q2|``
in both expressions; k = 0 leaves them as above.

With the valve closed, Q2 = 0 and p_J = p1 + R Q1 + L1 dQ0/dt. The terms in dQ0/dt = -A a are
proportional to the strut acceleration: the strut reports them as an added mass (see
:func:`added_mass`) and leaves them out of its force, so that a host can add the mass to the
body it drives instead of closing an algebraic loop through the acceleration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class HydraulicGeometry:
    """Areas [m^2] and inertances [kg/m^4] derived from the strut's dimensions."""

    A_piston: float
    L0: float
    L1: float
    L2: float
    R_flow: float
    k_valve: float = 0.0  # quadratic drop of the open spring valve [Pa s^2/m^6]

    @classmethod
    def from_dimensions(cls, d_piston: float, d_pipe: float, l_pipe: float, rho_oil: float,
                        R_flow: float, k_valve: float = 0.0) -> "HydraulicGeometry":
        A_pipe = math.pi / 4.0 * d_pipe**2
        L = rho_oil * l_pipe / A_pipe  # inertance L = rho l / A of one pipe
        return cls(A_piston=math.pi / 4.0 * d_piston**2, L0=L, L1=L, L2=L, R_flow=R_flow, k_valve=k_valve)

    @property
    def L_sum(self) -> float:
        return self.L1 + self.L2


def flow_derivative(geom: HydraulicGeometry, p1: float, p2: float, Q1: float, Q2: float,
                    dQ0_dt: float = 0.0) -> float:
    """dQ2/dt [m^3/s^2] with the spring valve open; ``dQ0_dt = -A a`` is the strut's
    acceleration term (the stepper passes 0 and applies :func:`flow_split_of_jump` instead)."""
    return (p1 - p2 + geom.R_flow * (Q1 - Q2) - geom.k_valve * Q2 * abs(Q2) + geom.L1 * dQ0_dt) / geom.L_sum


def flow_split_of_jump(geom: HydraulicGeometry, dQ0: float) -> float:
    """Change of Q2 when Q0 jumps by dQ0 with the valve open.

    An impulsive change of strut velocity divides between the branches in inverse proportion to
    their inertances: the exact integral of the ``L1 dQ0/dt`` term over the jump.
    """
    return geom.L1 / geom.L_sum * dQ0


def junction_pressure(geom: HydraulicGeometry, p1: float, p2: float, Q1: float, Q2: float,
                      valve_open: bool) -> float:
    """Junction pressure [Pa], without the acceleration term."""
    if valve_open:
        return (geom.L2 * (p1 + geom.R_flow * Q1)
                + geom.L1 * (p2 + geom.R_flow * Q2 + geom.k_valve * Q2 * abs(Q2))) / geom.L_sum
    return p1 + geom.R_flow * Q1


def added_mass(geom: HydraulicGeometry, m_piston: float, valve_open: bool) -> float:
    """Mass [kg] equivalent to the strut-acceleration terms the strut force leaves out.

    Piston plus the oil inertia seen at the piston: ``A^2 (L0 + L1 L2/(L1+L2))`` with the spring
    valve open, ``A^2 (L0 + L1)`` closed.
    """
    L_branch = geom.L1 * geom.L2 / geom.L_sum if valve_open else geom.L1
    return m_piston + geom.A_piston**2 * (geom.L0 + L_branch)
