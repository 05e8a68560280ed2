"""The seed's single-degree-of-freedom rig: a sprung mass on the strut, over an actuator.

``m dv_body/dt = F_strut - F_static - F_bearing tanh(v_body / v_bearing)`` with ``z_body``
measured from static equilibrium, so at rest ``F_strut = F_static`` (default ``m g``). The
actuator (road) displacement ``z_road`` moves the strut's lower end: strut extension
``x = z_body - z_road``. The rig's states have no direct feedthrough from the strut force, so
coupling it to the strut closes no algebraic loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import InvalidInputError, InvalidParameterError


def _rig(default, unit: str, description: str):
    return field(default=default, metadata=dict(unit=unit, description=description))


@dataclass(frozen=True)
class RigParameters:
    """Parameters of the seed's SDOF rig; each field's metadata gives its unit and meaning."""

    m: float = _rig(3186.0, "kg", "sprung mass (p_static A / g in the seed)")
    g: float = _rig(9.81, "m/s2", "gravitational acceleration")
    F_static: float | None = _rig(None, "N",
                                  "strut force in equilibrium at x = 0; follows m g unless set to another value")
    F_bearing: float = _rig(0.0, "N", "Coulomb friction of the rig's guides (the seed lumps it into the strut)")
    v_bearing: float = _rig(1.0e-3, "m/s", "speed scale of the tanh-smoothed bearing friction")

    def __post_init__(self):
        for name in ("m", "g", "v_bearing"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise InvalidParameterError(f"{name} = {value!r} must be finite and > 0")
        if not (math.isfinite(self.F_bearing) and self.F_bearing >= 0.0):
            raise InvalidParameterError(f"F_bearing = {self.F_bearing!r} N must be finite and >= 0")
        if self.F_static is not None and not math.isfinite(self.F_static):
            raise InvalidParameterError(f"F_static = {self.F_static!r} N must be finite")

    @property
    def static_force(self) -> float:
        return self.m * self.g if self.F_static is None else self.F_static


class SprungMass:
    """State ``(z_body, v_body)``; :meth:`step` integrates over one communication step.

    ``extrapolate_force=True`` (default) continues the strut force along the line through its
    last two values instead of holding it: the explicit coupling error falls from first to
    second order in the step (measured: about 10x smaller at 1 ms on the seed's 30 mm step).
    """

    def __init__(self, params: RigParameters | None = None, extrapolate_force: bool = True):
        self.params = params or RigParameters()
        self.extrapolate_force = extrapolate_force
        self.reset()

    def reset(self, z0: float = 0.0, v0: float = 0.0) -> None:
        self.t = 0.0
        self.z = float(z0)
        self.vz = float(v0)
        self.F_prev: float | None = None  # strut force at the last step, for the extrapolation
        self.h_prev = 0.0
        self.F_end: float | None = None  # the force the last step's integration reached at its end

    def get_state(self) -> tuple:
        return (self.t, self.z, self.vz, self.F_prev, self.h_prev, self.F_end)

    def set_state(self, saved: tuple) -> None:
        self.t, self.z, self.vz, self.F_prev, self.h_prev, self.F_end = saved

    def acceleration(self, F_strut: float, v_body: float) -> float:
        p = self.params
        F_b = p.F_bearing * math.tanh(v_body / p.v_bearing) if p.F_bearing else 0.0
        return (F_strut - p.static_force - F_b) / p.m

    def step(self, t: float, h: float, F_strut: float) -> None:
        """Advance from t to t + h (RK4 on the force held or extrapolated linearly)."""
        if not math.isfinite(F_strut):
            raise InvalidInputError(f"input F_strut = {F_strut!r} N is not finite")
        if not (math.isfinite(h) and h > 0.0):
            raise InvalidInputError(f"communication step h = {h!r} s must be finite and > 0")
        slope = 0.0
        if self.extrapolate_force and self.F_prev is not None:
            slope = (F_strut - self.F_prev) / self.h_prev
        z, vz = self.z, self.vz
        acc = self.acceleration
        F_mid = F_strut + 0.5 * h * slope
        a1 = acc(F_strut, vz)
        a2 = acc(F_mid, vz + 0.5 * h * a1)
        a3 = acc(F_mid, vz + 0.5 * h * a2)
        a4 = acc(F_strut + h * slope, vz + h * a3)
        self.z = z + h * vz + h * h / 6.0 * (a1 + a2 + a3)
        self.vz = vz + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        self.t = t + h
        self.F_prev = F_strut
        self.h_prev = h
        self.F_end = F_strut + h * slope

    def outputs(self, F_strut: float, z_road: float, v_road: float) -> dict:
        return dict(z_body=self.z, v_body=self.vz, a_body=self.acceleration(F_strut, self.vz),
                    x=self.z - z_road, v=self.vz - v_road)
