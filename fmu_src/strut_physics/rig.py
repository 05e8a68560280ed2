"""The seed's single-degree-of-freedom rig: a sprung mass on the strut, over an actuator.

``m dv_body/dt = F_strut - F_static - F_bearing tanh(v_body / v_bearing)`` with ``z_body``
measured from static equilibrium, so at rest ``F_strut = F_static`` (default ``m g``). The
actuator (road) displacement ``z_road`` moves the strut's lower end: strut extension
``x = z_body - z_road``. The rig's states have no direct feedthrough from the strut force, so
coupling it to the strut closes no algebraic loop.

Rig limits (seed 4.1, Appendix D.3). The actuator's bandwidth: with ``tau_actuator > 0`` the
strut's lower end follows the commanded road through a first-order lag,
``tau dz_act/dt = z_road - z_act``, integrated exactly over each step for the road linear in
time (``z_road + v_road s``); then ``x = z_body - z_act``, ``v = v_body - v_act``. The seed gives
no time constant (its actuator "could not follow" the sweep's top frequencies; the coherence of
its random runs ended near 10 Hz), so the default 0 turns the lag off. The actuator's force
limit, 160 kN (the Schenck actuator): a step whose strut force exceeds ``F_actuator_max`` is
refused with :class:`ActuatorLimitError`, as the seed's stiff-spring sweep aborted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import ActuatorLimitError, InvalidInputError, InvalidParameterError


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
    tau_actuator: float = _rig(0.0, "s", "time constant of the actuator's first-order lag of the road; 0: off "
                                         "(the seed gives no value: its actuator could not follow the sweep's top "
                                         "frequencies, Appendix D.3)")
    F_actuator_max: float = _rig(160.0e3, "N", "actuator force limit (seed 4.1: the 160 kN Schenck actuator); a step "
                                               "with a larger strut force is refused; 0: no limit")

    def __post_init__(self):
        for name in ("m", "g", "v_bearing"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise InvalidParameterError(f"{name} = {value!r} must be finite and > 0")
        if not (math.isfinite(self.F_bearing) and self.F_bearing >= 0.0):
            raise InvalidParameterError(f"F_bearing = {self.F_bearing!r} N must be finite and >= 0")
        for name in ("tau_actuator", "F_actuator_max"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise InvalidParameterError(f"{name} = {value!r} must be finite and >= 0")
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
        self.z_act: float | None = None  # the lagged actuator (None: it follows the road, before a step)

    def get_state(self) -> tuple:
        return (self.t, self.z, self.vz, self.F_prev, self.h_prev, self.F_end, self.z_act)

    def set_state(self, saved: tuple) -> None:
        self.t, self.z, self.vz, self.F_prev, self.h_prev, self.F_end, self.z_act = saved

    def actuator(self, z_road: float, v_road: float) -> tuple[float, float]:
        """Where the strut's lower end is and how fast it moves, for the road commanded now."""
        tau = self.params.tau_actuator
        if tau == 0.0:
            return z_road, v_road
        z_act = z_road if self.z_act is None else self.z_act
        return z_act, (z_road - z_act) / tau

    def step_actuator(self, h: float, z_road: float, v_road: float) -> None:
        """The lag's exact solution over [t, t + h] for the road ``z_road + v_road s``:
        ``z_act = u(s) - v_road tau + (z0 - z_road + v_road tau) exp(-s / tau)``."""
        tau = self.params.tau_actuator
        if tau == 0.0:
            return
        z0 = z_road if self.z_act is None else self.z_act
        self.z_act = z_road + v_road * h - v_road * tau + (z0 - z_road + v_road * tau) * math.exp(-h / tau)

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
        limit = self.params.F_actuator_max
        if limit > 0.0 and abs(F_strut) > limit:
            raise ActuatorLimitError(f"actuator force |F_strut| = {abs(F_strut)!r} N exceeds the actuator's limit "
                                     f"F_actuator_max = {limit!r} N: the rig stops here, as the seed's sweep aborted")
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
        z_act, v_act = self.actuator(z_road, v_road)
        return dict(z_body=self.z, v_body=self.vz, a_body=self.acceleration(F_strut, self.vz),
                    x=self.z - z_act, v=self.vz - v_act, z_actuator=z_act)
