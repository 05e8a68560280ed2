"""The strut on the sprung-mass rig, two ways.

- :func:`simulate_cosim`: the strut and the rig each advance one communication step with their
  inputs held, exchanging ``x, v`` and ``F`` at the step points: what the two FMUs do in a master.
- :func:`monolithic_derivatives`: the same component equations as one ODE, with the strut
  acceleration fed back into the flow split; a reference for stiff solvers (scipy ``solve_ivp``).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .rig import SprungMass
from .strut import Strut

Road = Callable[[float], tuple[float, float, float]]  # t -> (z_road, v_road, a_road)


def simulate_cosim(strut: Strut, rig: SprungMass, road: Road, t_end: float, h: float,
                   spring_cmd: Callable[[float], int] | int = 0,
                   damper_cmd: Callable[[float], int] | int = 0) -> dict[str, np.ndarray]:
    """Run the strut-rig loop on the exact grid ``t_k = k h`` up to t_end.

    Returns arrays of time, road, body motion, strut extension and the strut outputs at each t_k.
    """
    n = int(round(t_end / h))
    rig_names = ("z_road", "z_body", "v_body", "a_body", "x", "v")
    strut_names = ("F", "F_gas", "F_damper", "F_friction", "p1", "p2", "T1", "T2", "V1", "V2", "Q2",
                   "spring_state", "damper_state")
    out = {name: np.empty(n + 1) for name in rig_names + strut_names}
    out["time"] = h * np.arange(n + 1)
    spring = spring_cmd if callable(spring_cmd) else (lambda t, c=spring_cmd: c)
    damper = damper_cmd if callable(damper_cmd) else (lambda t, c=damper_cmd: c)
    for k in range(n + 1):
        t = k * h
        z_road, v_road, _ = road(t)
        x = rig.z - z_road
        v = rig.vz - v_road
        so = strut.outputs(x, v)
        a_body = rig.acceleration(so.F, rig.vz)
        for name, value in zip(rig_names, (z_road, rig.z, rig.vz, a_body, x, v)):
            out[name][k] = value
        for name in strut_names:
            out[name][k] = getattr(so, name)
        if k == n:
            break
        rig.step(t, h, so.F)
        strut.step(t, h, x, v, spring(t), damper(t))
    return out


def monolithic_derivatives(strut: Strut, rig: SprungMass, road: Road) -> Callable:
    """``f(t, y)`` for ``y = (z_body, v_body, T1, T2, V2, Q2, y_anelastic)`` with the strut's
    current valve states held: the coupled equations without a communication step."""

    def f(t, y):
        z_road, v_road, a_road = road(t)
        x = y[0] - z_road
        v = y[1] - v_road
        F = strut.outputs(x, v, tuple(y[2:])).F
        a_body = rig.acceleration(F, y[1])
        d = strut.derivatives(tuple(y[2:]), x, v, a_body - a_road)
        return (y[1], a_body) + d

    return f
