"""Input signals of the seed's test protocols (more arrive with the harness, issue 4)."""

from __future__ import annotations

import math
from typing import Callable

Signal = Callable[[float], tuple[float, float, float]]  # t -> (displacement, velocity, acceleration)


def actuator_step(amplitude: float = 0.03, t0: float = 0.1, f_n: float = 6.0, zeta: float = 0.5) -> Signal:
    """Road displacement of a servo actuator answering a step command at t0.

    A second-order response (natural frequency f_n [Hz], damping ratio zeta) that overshoots by
    ``exp(-pi zeta / sqrt(1 - zeta^2))`` (16 % by default), as the seed's rig did on its 30 mm
    step. Displacement, velocity and acceleration are analytic, so a stiff solver can follow it.
    """
    if not (0.0 < zeta < 1.0 and f_n > 0.0):
        raise ValueError(f"actuator_step: zeta = {zeta!r} must lie in (0, 1) and f_n = {f_n!r} Hz be > 0")
    w = 2.0 * math.pi * f_n
    wd = w * math.sqrt(1.0 - zeta * zeta)
    s = zeta * w

    def road(t: float) -> tuple[float, float, float]:
        if t < t0:
            return 0.0, 0.0, 0.0
        tau = t - t0
        e = math.exp(-s * tau)
        c, sn = math.cos(wd * tau), math.sin(wd * tau)
        return (amplitude * (1.0 - e * (c + s / wd * sn)),
                amplitude * e * (w * w / wd) * sn,
                amplitude * (w * w / wd) * e * (wd * c - s * sn))

    return road
