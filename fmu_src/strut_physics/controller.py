"""The semi-active control unit of a vehicle on four struts: the decisions, without FMI.

Per corner ``c`` it sees what a vehicle measures: the body accelerometer at the strut mount
``a_body_c`` and the strut's displacement ``x_c`` and rate ``v_c``; for the whole vehicle the
front road-wheel steer angle ``steer`` and the lateral acceleration ``a_y``. Estimates:

- body velocity by band-limited integration of the acceleration: a leaky integrator
  ``dv/dt = a - w_c v`` with ``w_c = 2 pi f_body`` (a first-order high-pass at ``f_body`` after an
  integrator), discretised exactly over a step ``h`` with the acceleration trapezoidal over the
  step (:func:`leaky_integrator_coefficients`, :func:`leaky_integrate`). It rejects accelerometer
  offset and drift; at 0.2 Hz its phase error at the 1-1.5 Hz body resonance is +8 to +11 degrees.
- the strut's relative velocity is its own ``v_c``;
- the steering rate by a filtered difference of ``steer``, a first-order low-pass at ``f_steer``
  (:func:`filtered_derivative`, the same filter the harness applies to ``x``).

Laws (the harness's, ``cosim/harness/controllers.py``, which calls the functions here): on-off
switching on the sign of a product with a dead band and a dwell (:func:`switch`). Damper hard when
``v_body v_rel > 0`` (Karnopp skyhook), ``a_body v_rel > 0`` (Hoelscher & Huang) or
``-x v_rel > 0`` (Rakheja & Sankar); spring stiff when ``x v_body > 0`` (skyhook on the spring) or
``x a_body > 0`` (acceleration feedback on the spring).

The combined strategy (the seed's recommendation, section 6: soft spring and semi-active damper
for ride, both hard for handling): ride mode runs the ride laws; handling mode (spring stiff,
damper hard at every corner) starts when the steering rate or the lateral acceleration exceeds
its ``_on`` threshold, and ends once both have stayed below their ``_off`` thresholds (the
hysteresis) for ``hold`` seconds (:func:`handling_mode`). The ride laws keep running in handling
mode, so that they take over with a current state.

Timing: :meth:`StrutController.step` at ``t`` decides from the inputs at ``t``; the commands hold
from then on (a sampled control unit: a master that reads them after the step applies them one
communication step later than the decision).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from .errors import InvalidInputError, InvalidParameterError

CORNERS = ("fl", "fr", "rl", "rr")
RIDE, HANDLING = 0, 1
DAMPER_LAWS = ("karnopp", "hoelscher-huang", "rakheja-sankar")
SPRING_LAWS = ("karnopp", "acceleration")
LAWS = ("passive", *DAMPER_LAWS, "combined")
# A dwell is over when t - t_switch reaches it to within this (t is k h, not a sum).
DWELL_SLACK = 1e-12


# -- the pieces the harness shares ------------------------------------------------------------------
def switch(state: int, t_switch: float, s: float, t: float, dead_band: float, dwell: float) -> tuple[int, float]:
    """One on-off decision on the product ``s`` at time ``t``: 1 above ``dead_band``, 0 below
    ``-dead_band``, unchanged between; a change only once ``dwell`` has passed since the last one.
    Returns the new state and the time of its last change."""
    want = 1 if s > dead_band else 0 if s < -dead_band else state
    if want != state and t - t_switch >= dwell - DWELL_SLACK:
        return want, t
    return state, t_switch


def damper_product(law: str, a_body: float, x: float, v_rel: float, v_body: float) -> float:
    """The product whose sign sets the damper: hard when > 0."""
    if law == "karnopp":
        return v_body * v_rel
    if law == "hoelscher-huang":
        return a_body * v_rel
    if law == "rakheja-sankar":
        return -x * v_rel
    raise InvalidParameterError(f"damper law = {law!r} is not one of {DAMPER_LAWS}")


def spring_product(law: str, a_body: float, x: float, v_body: float) -> float:
    """The product whose sign sets the spring: stiff when > 0."""
    if law == "karnopp":
        return x * v_body
    if law == "acceleration":
        return x * a_body
    raise InvalidParameterError(f"spring law = {law!r} is not one of {SPRING_LAWS}")


def leaky_integrator_coefficients(f_cut: float, h: float) -> tuple[float, float]:
    """Decay and gain of ``dv/dt = a - 2 pi f_cut v`` over a step h, a held constant."""
    decay = math.exp(-2.0 * math.pi * f_cut * h)
    return decay, (1.0 - decay) / (2.0 * math.pi * f_cut)


def leaky_integrate(v: float, a: float, a_prev: float | None, decay: float, gain: float) -> float:
    """The integrator one step on; the acceleration trapezoidal over the step (no half-step lag)."""
    a_mean = a if a_prev is None else 0.5 * (a + a_prev)
    return decay * v + gain * a_mean


def low_pass_decay(f_cut: float, h: float) -> float:
    return math.exp(-2.0 * math.pi * f_cut * h)


def filtered_derivative(rate: float, value: float, previous: float, h: float, decay: float) -> float:
    """The difference quotient over the last step through a first-order low-pass."""
    raw = (value - previous) / h
    return decay * rate + (1.0 - decay) * raw


def handling_mode(mode: int, t_active: float, steer_rate: float, a_y: float, t: float,
                  p: ControllerParameters) -> tuple[int, float]:
    """The combined strategy's mode at t and the last time a trigger was above its off threshold.
    A trigger whose ``_on`` threshold is 0 is not used."""
    use_steer, use_a_y = p.steer_rate_on > 0.0, p.a_y_on > 0.0
    triggered = (use_steer and abs(steer_rate) > p.steer_rate_on) or (use_a_y and abs(a_y) > p.a_y_on)
    if mode == RIDE:
        return (HANDLING, t) if triggered else (RIDE, t_active)
    calm = (not use_steer or abs(steer_rate) < p.steer_rate_off) and (not use_a_y or abs(a_y) < p.a_y_off)
    if not calm:
        return HANDLING, t
    if t - t_active >= p.hold - DWELL_SLACK:
        return RIDE, t_active
    return HANDLING, t_active


# -- parameters ---------------------------------------------------------------------------------------
def _par(default, unit: str, description: str, low=None, high=None):
    return field(default=default, metadata=dict(unit=unit, description=description, min=low, max=high))


@dataclass(frozen=True)
class ControllerParameters:
    """Settings of the control unit; thresholds are assumptions (the seed gives none)."""

    law: str = _par("combined", "", "passive (valves at spring_passive, damper_passive), karnopp, hoelscher-huang, "
                                    "rakheja-sankar (that law on each damper), combined (ride mode with ride_law, "
                                    "handling mode on steering rate or lateral acceleration)")
    ride_law: str = _par("karnopp", "", "the damper law of the combined strategy's ride mode: karnopp, "
                                        "hoelscher-huang or rakheja-sankar")
    spring_law: str = _par("passive", "", "the spring valve outside handling mode: passive (spring_passive), "
                                          "karnopp (stiff when x v_body > 0) or acceleration (x a_body > 0)")
    spring_passive: int = _par(0, "", "spring command of a passive spring: 0 soft, 1 stiff", 0, 1)
    damper_passive: int = _par(0, "", "damper command of law passive: 0 soft, 1 hard", 0, 1)
    dwell: float = _par(0.05, "s", "shortest time between two switches of one valve by a law; 0: none", 0.0)
    dead_band: float = _par(0.0, "", "dead band of the damper law's product (m2/s2 karnopp, m2/s3 hoelscher-huang, "
                                     "m2/s rakheja-sankar); 0: none", 0.0)
    spring_dead_band: float = _par(0.0, "", "dead band of the spring law's product (m2/s karnopp, m2/s2 "
                                            "acceleration); 0: none", 0.0)
    f_body: float = _par(0.2, "Hz", "cut-off of the band-limited integration of a_body into the body velocity", 0.0)
    f_steer: float = _par(10.0, "Hz", "low-pass cut-off of the steering-rate estimate", 0.0)
    steer_rate_on: float = _par(0.05, "rad/s", "handling mode above this road-wheel steering rate (assumed: 3 deg/s, "
                                               "about 60 deg/s at the hand wheel); 0: not used", 0.0)
    steer_rate_off: float = _par(0.02, "rad/s", "steering rate below which handling mode may end", 0.0)
    a_y_on: float = _par(2.0, "m/s2", "handling mode above this lateral acceleration (assumed: 0.2 g); 0: not used",
                         0.0)
    a_y_off: float = _par(1.0, "m/s2", "lateral acceleration below which handling mode may end", 0.0)
    hold: float = _par(1.0, "s", "handling mode ends once both triggers have been below their off thresholds this "
                                 "long (assumed)", 0.0)

    def __post_init__(self):
        for name, value, choices in (("law", self.law, LAWS), ("ride_law", self.ride_law, DAMPER_LAWS),
                                     ("spring_law", self.spring_law, ("passive", *SPRING_LAWS))):
            if value not in choices:
                raise InvalidParameterError(f"{name} = {value!r} is not one of {', '.join(choices)}")
        for name in ("spring_passive", "damper_passive"):
            if getattr(self, name) not in (0, 1):
                raise InvalidParameterError(f"{name} = {getattr(self, name)!r} must be 0 or 1")
        for f in fields(self)[5:]:
            value = getattr(self, f.name)
            if not (math.isfinite(value) and value >= 0.0):
                unit = f" {f.metadata['unit']}" if f.metadata["unit"] else ""
                raise InvalidParameterError(f"{f.name} = {value!r}{unit} must be finite and >= 0")
        for name in ("f_body", "f_steer"):
            if getattr(self, name) <= 0.0:
                raise InvalidParameterError(f"{name} = {getattr(self, name)!r} Hz must be > 0")
        for on, off in (("steer_rate_on", "steer_rate_off"), ("a_y_on", "a_y_off")):
            if getattr(self, on) > 0.0 and getattr(self, off) > getattr(self, on):
                raise InvalidParameterError(f"{off} = {getattr(self, off)!r} must not exceed {on} = "
                                            f"{getattr(self, on)!r} (the hysteresis runs the other way)")

    @property
    def damper_law(self) -> str | None:
        """The law on the dampers outside handling mode; None for a passive damper."""
        return self.ride_law if self.law == "combined" else None if self.law == "passive" else self.law


# -- the control unit ---------------------------------------------------------------------------------
INPUTS = tuple(f"{q}_{c}" for c in CORNERS for q in ("a_body", "x", "v")) + ("steer", "a_y")


class StrutController:
    """Four corners of switching laws and the combined strategy's mode; :meth:`step` decides."""

    def __init__(self, params: ControllerParameters | None = None):
        self.params = params or ControllerParameters()
        self.reset()

    def reset(self) -> None:
        self.v_body = [0.0] * 4
        self.a_prev: list[float | None] = [None] * 4
        self.damper = [(0, -math.inf)] * 4   # (state, time of its last switch) per corner
        self.spring = [(0, -math.inf)] * 4
        self.steer_prev: float | None = None
        self.steer_rate = 0.0
        self.mode, self.t_active = RIDE, -math.inf

    def get_state(self) -> list:
        return [list(self.v_body), list(self.a_prev), [list(s) for s in self.damper], [list(s) for s in self.spring],
                self.steer_prev, self.steer_rate, self.mode, self.t_active]

    def set_state(self, saved: list) -> None:
        v_body, a_prev, damper, spring, self.steer_prev, self.steer_rate, self.mode, self.t_active = saved
        self.v_body, self.a_prev = list(v_body), list(a_prev)
        self.damper = [(int(s), float(t)) for s, t in damper]
        self.spring = [(int(s), float(t)) for s, t in spring]

    def step(self, t: float, h: float, inputs: dict[str, float]) -> None:
        """Decide at t from the inputs at t (INPUTS); h is the step to the next decision."""
        for name in INPUTS:
            if not math.isfinite(inputs[name]):
                raise InvalidInputError(f"input {name} = {inputs[name]!r} is not finite")
        if not (math.isfinite(h) and h > 0.0):
            raise InvalidInputError(f"communication step h = {h!r} s must be finite and > 0")
        p = self.params
        decay, gain = leaky_integrator_coefficients(p.f_body, h)
        for i, c in enumerate(CORNERS):
            self._corner(i, t, inputs[f"a_body_{c}"], inputs[f"x_{c}"], inputs[f"v_{c}"], decay, gain)
        steer = inputs["steer"]
        if self.steer_prev is not None:
            self.steer_rate = filtered_derivative(self.steer_rate, steer, self.steer_prev, h,
                                                  low_pass_decay(p.f_steer, h))
        self.steer_prev = steer
        if p.law == "combined":
            self.mode, self.t_active = handling_mode(self.mode, self.t_active, self.steer_rate, inputs["a_y"], t, p)

    def _corner(self, i: int, t: float, a_body: float, x: float, v_rel: float, decay: float, gain: float) -> None:
        p = self.params
        self.v_body[i] = leaky_integrate(self.v_body[i], a_body, self.a_prev[i], decay, gain)
        self.a_prev[i] = a_body
        if p.damper_law is not None:
            s = damper_product(p.damper_law, a_body, x, v_rel, self.v_body[i])
            self.damper[i] = switch(*self.damper[i], s, t, p.dead_band, p.dwell)
        if p.spring_law != "passive":
            s = spring_product(p.spring_law, a_body, x, self.v_body[i])
            self.spring[i] = switch(*self.spring[i], s, t, p.spring_dead_band, p.dwell)

    def outputs(self) -> dict[str, int]:
        p = self.params
        out: dict[str, int] = {}
        handling = self.mode == HANDLING
        for i, c in enumerate(CORNERS):
            spring = self.spring[i][0] if p.spring_law != "passive" else p.spring_passive
            damper = self.damper[i][0] if p.damper_law is not None else p.damper_passive
            out[f"spring_cmd_{c}"] = 1 if handling else spring
            out[f"damper_cmd_{c}"] = 1 if handling else damper
        out["mode"] = self.mode
        return out
