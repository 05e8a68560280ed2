"""A quarter car: the body on the strut, the wheel on a tyre over the road (seed 6.3 recommends
adding the tyre and the unsprung mass; the seed itself models neither).

Coordinates from static equilibrium, + up: ``z_body``, ``z_wheel``; the strut's extension is
``x = z_body - z_wheel``. With ``F_static`` the strut force at ``x = 0`` (default ``m_body g``)::

    m_body  dv_body/dt  = F_strut - F_static
    m_wheel dv_wheel/dt = F_tyre - F_strut - m_wheel g
    F_tyre = max(0, F_tyre_static + k_tyre (z_road - z_wheel) + c_tyre (v_road - v_wheel))

with ``F_tyre_static = F_static + m_wheel g``, so the tyre is deflected by ``F_tyre_static /
k_tyre`` at rest ((m_body + m_wheel) g / k_tyre by default). The tyre pushes only: when the wheel
lifts off, ``F_tyre`` is 0, never tensile.

Integration (:meth:`QuarterCar.step`): classical RK4 over the communication step in whole
internal steps of at most ``max_step``, the road linear in time (``z_road + v_road s``) and the
strut force held or, with ``extrapolate_force``, continued along the line through its last two
values, as :class:`strut_physics.rig.SprungMass` does. The states have no direct feedthrough
from the strut force, so coupling them to the strut closes no algebraic loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import InvalidInputError, InvalidParameterError


def _qc(default, unit: str, description: str):
    return field(default=default, metadata=dict(unit=unit, description=description))


@dataclass(frozen=True)
class QuarterCarParameters:
    """Parameters of one wheel station of the seed's vehicle class (a large off-road vehicle)."""

    m_body: float = _qc(3186.0, "kg", "sprung mass per wheel: the seed's SDOF rig (p_static A / g; the strut was "
                                      "built for a static wheel load of 3000 kg, seed 1.2)")
    m_wheel: float = _qc(350.0, "kg", "unsprung mass per wheel (assumed: the seed gives none; a wheel station of a "
                                      "12-20 t off-road vehicle: tyre, rim, hub, reduction, arm)")
    k_tyre: float = _qc(1.2e6, "N/m", "tyre vertical stiffness (assumed: a 14.00R20-class off-road tyre at road "
                                      "pressure; the seed models no tyre)")
    c_tyre: float = _qc(2000.0, "N.s/m", "tyre damping (assumed: small, as radial tyres have)")
    g: float = _qc(9.81, "m/s2", "gravitational acceleration")
    F_static: float | None = _qc(None, "N",
                                 "strut force in equilibrium at x = 0; follows m_body g unless set to another value")
    max_step: float = _qc(1.0e-3, "s", "longest internal integration step (RK4)")

    def __post_init__(self):
        for name in ("m_body", "m_wheel", "k_tyre", "g", "max_step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise InvalidParameterError(f"{name} = {value!r} must be finite and > 0")
        if not (math.isfinite(self.c_tyre) and self.c_tyre >= 0.0):
            raise InvalidParameterError(f"c_tyre = {self.c_tyre!r} N.s/m must be finite and >= 0")
        if self.F_static is not None and not math.isfinite(self.F_static):
            raise InvalidParameterError(f"F_static = {self.F_static!r} N must be finite")

    @property
    def static_force(self) -> float:
        return self.m_body * self.g if self.F_static is None else self.F_static

    @property
    def tyre_static_force(self) -> float:
        """Tyre force at rest: the strut's static force and the wheel's weight."""
        return self.static_force + self.m_wheel * self.g


class QuarterCar:
    """State ``(z_body, v_body, z_wheel, v_wheel)``; :meth:`step` integrates one communication step."""

    def __init__(self, params: QuarterCarParameters | None = None, extrapolate_force: bool = True):
        self.params = params or QuarterCarParameters()
        self.extrapolate_force = extrapolate_force
        self.F_body = self.params.static_force
        self.F_tyre0 = self.params.tyre_static_force
        self.reset()

    def reset(self) -> None:
        self.t = 0.0
        self.state = (0.0, 0.0, 0.0, 0.0)
        self.F_prev: float | None = None  # strut force at the last step, for the extrapolation
        self.h_prev = 0.0
        self.F_end: float | None = None  # the force the last step's integration reached at its end

    def get_state(self) -> tuple:
        return (self.t, self.state, self.F_prev, self.h_prev, self.F_end)

    def set_state(self, saved: tuple) -> None:
        self.t, state, self.F_prev, self.h_prev, self.F_end = saved
        self.state = tuple(state)  # a tuple again after a round trip through JSON

    def tyre_force(self, z_wheel: float, v_wheel: float, z_road: float, v_road: float) -> float:
        p = self.params
        f = self.F_tyre0 + p.k_tyre * (z_road - z_wheel) + p.c_tyre * (v_road - v_wheel)
        return f if f > 0.0 else 0.0

    def derivatives(self, state: tuple, F_strut: float, z_road: float, v_road: float) -> tuple:
        p = self.params
        z_b, v_b, z_w, v_w = state
        a_b = (F_strut - self.F_body) / p.m_body
        # F_tyre - F_strut - m_wheel g, written about the static forces so that rest is exactly rest
        a_w = ((self.tyre_force(z_w, v_w, z_road, v_road) - self.F_tyre0) - (F_strut - self.F_body)) / p.m_wheel
        return v_b, a_b, v_w, a_w

    def step(self, t: float, h: float, F_strut: float, z_road: float, v_road: float) -> None:
        """Advance from t to t + h: the road ``z_road + v_road s``, the force held or extrapolated."""
        for name, value, unit in (("F_strut", F_strut, "N"), ("z_road", z_road, "m"), ("v_road", v_road, "m/s")):
            if not math.isfinite(value):
                raise InvalidInputError(f"input {name} = {value!r} {unit} is not finite")
        if not (math.isfinite(h) and h > 0.0):
            raise InvalidInputError(f"communication step h = {h!r} s must be finite and > 0")
        slope = 0.0
        if self.extrapolate_force and self.F_prev is not None:
            slope = (F_strut - self.F_prev) / self.h_prev
        n = max(1, math.ceil(h / self.params.max_step - 1e-9))
        hs = h / n
        f = self.derivatives
        state = self.state
        for i in range(n):
            s0 = i * hs
            sm = s0 + 0.5 * hs
            s1 = s0 + hs
            Fa, Fm, Fb = F_strut + slope * s0, F_strut + slope * sm, F_strut + slope * s1
            za, zm, zb = z_road + v_road * s0, z_road + v_road * sm, z_road + v_road * s1
            k1 = f(state, Fa, za, v_road)
            s = tuple(si + 0.5 * hs * ki for si, ki in zip(state, k1))
            k2 = f(s, Fm, zm, v_road)
            s = tuple(si + 0.5 * hs * ki for si, ki in zip(state, k2))
            k3 = f(s, Fm, zm, v_road)
            s = tuple(si + hs * ki for si, ki in zip(state, k3))
            k4 = f(s, Fb, zb, v_road)
            h6 = hs / 6.0
            state = tuple(si + h6 * (a + 2.0 * b + 2.0 * c + d) for si, a, b, c, d in zip(state, k1, k2, k3, k4))
        self.state = state
        self.t = t + h
        self.F_prev = F_strut
        self.h_prev = h
        self.F_end = F_strut + h * slope

    def outputs(self, F_strut: float, z_road: float, v_road: float) -> dict:
        z_b, v_b, z_w, v_w = self.state
        return dict(z_body=z_b, v_body=v_b, a_body=(F_strut - self.F_body) / self.params.m_body,
                    z_wheel=z_w, v_wheel=v_w, x=z_b - z_w, v=v_b - v_w,
                    F_tyre=self.tyre_force(z_w, v_w, z_road, v_road))
