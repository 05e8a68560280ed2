"""Valve control laws, run by the master in the loop at every communication point.

A controller sees only what the seed's rig measured (Table 4-2) or a vehicle could: body
acceleration ``a_body`` (accelerometer), strut displacement ``x`` (linear potentiometer), the
two accumulator pressures ``p1``, ``p2``, and the valve commands it gave. Velocities are not
measured; :class:`Estimator` derives them:

- body velocity by band-limited integration of ``a_body``: a leaky integrator
  ``dv/dt = a - w_c v`` (a first-order high-pass at ``f_body`` = 0.2 Hz after the integrator),
  which rejects accelerometer offset and drift. Phase error at the 1-1.5 Hz body resonance:
  about +8 to +11 degrees.
- strut rate by differentiating ``x`` with a first-order low-pass at ``f_strut`` = 20 Hz
  (about 4 degrees of lag at 1.5 Hz), which keeps the potentiometer's noise out.

Conventions (``docs/model.md``, sections 2.1 and 6): ``x = z_body - z_road`` is the extension, ``v_rel``
its rate; the body moves up with positive ``v_body``. "hard" damper = ``damper_cmd`` 1 (bypass
closed); "stiff" spring = ``spring_cmd`` 1 (accumulator 2 isolated).

Writing your own: subclass :class:`Controller`, set ``needs`` to the measured signals you use,
and return a :class:`Command` from ``update``; ``None`` in a field leaves that valve to the
trace or the passive setting. Example::

    class StiffWhenLow(Controller):
        name = "stiff when compressed"
        needs = frozenset({"x"})

        def update(self, m):
            return Command(spring_cmd=1 if m.x < -0.02 else 0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from strut_physics import controller as decisions

MEASURED = frozenset({"a_body", "x", "p1", "p2"})


@dataclass(frozen=True)
class Measurement:
    """What a controller sees at time ``t``; estimated signals end in ``_est``."""

    t: float
    a_body: float      # m/s2, body acceleration (NaN on the characterisation rig)
    x: float           # m, strut extension
    p1: float          # Pa, accumulator 1 (always connected)
    p2: float          # Pa, accumulator 2 (behind the spring valve)
    v_body_est: float  # m/s, band-limited integral of a_body
    v_rel_est: float   # m/s, filtered derivative of x
    spring_cmd: int    # the commands in force before this update
    damper_cmd: int


@dataclass(frozen=True)
class Command:
    spring_cmd: int | None = None
    damper_cmd: int | None = None


class Estimator:
    """Body and strut velocity from the measured signals, discretised exactly for a step h."""

    def __init__(self, h: float, f_body: float = 0.2, f_strut: float = 20.0):
        for name, value in (("h", h), ("f_body", f_body), ("f_strut", f_strut)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"Estimator: {name} = {value!r} must be finite and > 0")
        self.h = h
        self.f_body, self.f_strut = f_body, f_strut
        # Exact discretisation of the two first-order filters over one step (strut_physics.controller,
        # which the StrutController FMU runs too).
        self._decay_body, self._gain_body = decisions.leaky_integrator_coefficients(f_body, h)
        self._decay_strut = decisions.low_pass_decay(f_strut, h)
        self.reset()

    def reset(self) -> None:
        self.v_body = 0.0
        self.v_rel = 0.0
        self._x_prev: float | None = None
        self._a_prev: float | None = None

    def update(self, a_body: float, x: float) -> tuple[float, float]:
        if math.isfinite(a_body):
            self.v_body = decisions.leaky_integrate(self.v_body, a_body, self._a_prev, self._decay_body,
                                                    self._gain_body)
            self._a_prev = a_body
        if self._x_prev is not None:
            self.v_rel = decisions.filtered_derivative(self.v_rel, x, self._x_prev, self.h, self._decay_strut)
        self._x_prev = x
        return self.v_body, self.v_rel


class Controller:
    """Base class: a law that maps a :class:`Measurement` to a :class:`Command`."""

    name = "controller"
    needs: frozenset[str] = frozenset()
    # Valves this controller holds in one state all run: the master starts them there and takes
    # them off the trace, instead of asking the law at every step.
    fixed = Command()

    def reset(self, t0: float, h: float) -> None:
        """Called once before the run; the base has no memory."""

    def update(self, m: Measurement) -> Command:
        raise NotImplementedError

    def describe(self) -> dict:
        """Name and settings, for the results sidecar."""
        settings = {k: v for k, v in vars(self).items() if not k.startswith("_") and isinstance(v, (int, float, str))}
        return {"name": self.name, "class": type(self).__name__, **settings}


class Passive(Controller):
    """Fixed valve states: the seed's passive configurations. A valve given None is left alone
    (to a trace's recorded signal)."""

    def __init__(self, spring_cmd: int | None = 0, damper_cmd: int | None = 0):
        for label, value in (("spring_cmd", spring_cmd), ("damper_cmd", damper_cmd)):
            if value not in (None, 0, 1):
                raise ValueError(f"Passive: {label} = {value!r} must be 0, 1 or None")
        self.spring_cmd, self.damper_cmd = spring_cmd, damper_cmd
        self.fixed = Command(spring_cmd, damper_cmd)
        self.name = "passive " + ", ".join(f"{valve} {'on' if state else 'off'}" for valve, state in
                                           (("spring", spring_cmd), ("damper", damper_cmd)) if state is not None)

    def update(self, m: Measurement) -> Command:
        return self.fixed


class SwitchingLaw(Controller):
    """On-off switching on the sign of a product ``s(m)``, with a dead band and a dwell time.

    The valve goes to 1 when ``s > dead_band``, to 0 when ``s < -dead_band``, and stays put in
    between; after a switch it is held for at least ``min_dwell`` seconds. Both keep the law from
    chattering faster than the valves respond (40-170 ms, docs/model.md, section 2.5). ``valve`` is
    ``"damper"`` or ``"spring"``.
    """

    valve = "damper"

    def __init__(self, dead_band: float = 0.0, min_dwell: float = 0.05):
        for label, value in (("dead_band", dead_band), ("min_dwell", min_dwell)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{type(self).__name__}: {label} = {value!r} must be finite and >= 0")
        self.dead_band, self.min_dwell = dead_band, min_dwell
        self._state = 0
        self._t_switch = -math.inf

    def reset(self, t0: float, h: float) -> None:
        self._state = 0
        self._t_switch = -math.inf

    def product(self, m: Measurement) -> float:
        raise NotImplementedError

    def decide(self, m: Measurement) -> int:
        self._state, self._t_switch = decisions.switch(self._state, self._t_switch, self.product(m), m.t,
                                                       self.dead_band, self.min_dwell)
        return self._state

    def update(self, m: Measurement) -> Command:
        state = self.decide(m)
        return Command(damper_cmd=state) if self.valve == "damper" else Command(spring_cmd=state)


class Karnopp(SwitchingLaw):
    """On-off skyhook (Karnopp; Barak 1989): damper hard when ``v_body * v_rel > 0``.

    A hard damper pushes the body with ``-c v_rel``; that opposes the body's absolute velocity
    (what a damper to the sky would do) exactly when ``v_body`` and ``v_rel`` have the same
    sign. Uses the estimated body velocity and strut rate. Product in m2/s2.
    """

    name = "Karnopp skyhook (damper)"
    needs = frozenset({"a_body", "x"})

    def product(self, m: Measurement) -> float:
        return decisions.damper_product("karnopp", m.a_body, m.x, m.v_rel_est, m.v_body_est)


class HoelscherHuang(SwitchingLaw):
    """Acceleration feedback (Hoelscher & Huang, after Nell & Steyn 1994; the same switching as
    Savaresi's acceleration-driven damper): damper hard when ``a_body * v_rel > 0``, so that the
    damper force ``-c v_rel`` opposes the body acceleration. Product in m2/s3.
    """

    name = "Hoelscher & Huang (damper)"
    needs = frozenset({"a_body", "x"})

    def product(self, m: Measurement) -> float:
        return decisions.damper_product("hoelscher-huang", m.a_body, m.x, m.v_rel_est, m.v_body_est)


class RakhejaSankar(SwitchingLaw):
    """Rakheja & Sankar (1985): damper hard when ``x * v_rel < 0``, i.e. when the spring force
    (``-k x``) and the damper force (``-c v_rel``) oppose each other, so that the net force on
    the body falls; soft when they add. Uses only the strut displacement. Product ``-x v_rel``
    in m2/s, so that "hard" is again a positive product.
    """

    name = "Rakheja & Sankar (damper)"
    needs = frozenset({"x"})

    def product(self, m: Measurement) -> float:
        return decisions.damper_product("rakheja-sankar", m.a_body, m.x, m.v_rel_est, m.v_body_est)


class SpringSkyhook(SwitchingLaw):
    """The skyhook law applied to the spring valve: stiff when ``x * v_body > 0``.

    The stiff spring adds ``-dk x`` to the force on the body; that opposes the body velocity
    when ``x`` and ``v_body`` share a sign. The seed's configuration 9 ("spring Karnopp") read
    this way (docs/model.md, section 6). Product in m2/s.
    """

    valve = "spring"
    name = "Karnopp skyhook (spring)"
    needs = frozenset({"a_body", "x"})

    def product(self, m: Measurement) -> float:
        return decisions.spring_product("karnopp", m.a_body, m.x, m.v_body_est)


class SpringAcceleration(SwitchingLaw):
    """Acceleration feedback on the spring valve: stiff when ``x * a_body > 0``, so that the
    stiff increment ``-dk x`` opposes the body acceleration. Product in m2/s2.
    """

    valve = "spring"
    name = "acceleration feedback (spring)"
    needs = frozenset({"a_body", "x"})

    def product(self, m: Measurement) -> float:
        return decisions.spring_product("acceleration", m.a_body, m.x, m.v_body_est)


class Combined(Controller):
    """One law on the spring valve and one on the damper valve (Table 5-1, configuration 9)."""

    def __init__(self, spring: Controller, damper: Controller):
        self.spring, self.damper = spring, damper
        self.name = f"{spring.name} + {damper.name}"
        self.needs = spring.needs | damper.needs
        self.fixed = Command(spring.fixed.spring_cmd, damper.fixed.damper_cmd)

    def reset(self, t0: float, h: float) -> None:
        self.spring.reset(t0, h)
        self.damper.reset(t0, h)

    def update(self, m: Measurement) -> Command:
        return Command(self.spring.update(m).spring_cmd, self.damper.update(m).damper_cmd)

    def describe(self) -> dict:
        return {"name": self.name, "class": "Combined", "spring": self.spring.describe(),
                "damper": self.damper.describe()}


class RideHeight(Controller):
    """The seed's pump-free ride-height adjustment (section 4.6.4), on the spring valve.

    Closing the spring valve traps accumulator 2's oil. To raise the body, the valve is opened
    only while accumulator 2 is at the higher pressure, ``p2 - p1 > dead_band``, so oil flows
    from it into the strut circuit, and closed again when the difference falls to zero or
    reverses; to lower it, the valve is opened only while ``p1 - p2 > dead_band``. The dead band
    (the seed's remedy for a valve that oscillates on fast pressure changes) also sets how large
    a pressure pulse is worth a switch. The ride height is the strut displacement low-passed at
    ``f_height`` (0.1 Hz); once it is within ``tolerance`` of ``target`` the valve stays closed
    (spring stiff), which holds the height. The seed gives no values: the defaults are ours.
    """

    name = "ride height"
    needs = frozenset({"x", "p1", "p2"})

    def __init__(self, target: float = 0.025, tolerance: float = 0.002, dead_band: float = 2.0e5,
                 f_height: float = 0.1):
        for label, value in (("tolerance", tolerance), ("dead_band", dead_band), ("f_height", f_height)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"RideHeight: {label} = {value!r} must be finite and >= 0")
        if not math.isfinite(target):
            raise ValueError(f"RideHeight: target = {target!r} m must be finite")
        if f_height <= 0.0:
            raise ValueError(f"RideHeight: f_height = {f_height!r} Hz must be > 0")
        self.target, self.tolerance, self.dead_band, self.f_height = target, tolerance, dead_band, f_height
        self.reset(0.0, 1e-3)

    def reset(self, t0: float, h: float) -> None:
        self._decay = math.exp(-2.0 * math.pi * self.f_height * h)
        self.height: float | None = None
        self._open = False

    def update(self, m: Measurement) -> Command:
        self.height = m.x if self.height is None else self._decay * self.height + (1.0 - self._decay) * m.x
        error = self.target - self.height
        dp = m.p2 - m.p1  # > 0: accumulator 2 would push oil into the circuit
        if abs(error) <= self.tolerance:
            self._open = False
        elif error > 0.0:  # too low: let oil out of accumulator 2 only
            self._open = dp > self.dead_band if not self._open else dp > 0.0
        else:  # too high: let oil into accumulator 2 only
            self._open = -dp > self.dead_band if not self._open else -dp > 0.0
        return Command(spring_cmd=0 if self._open else 1)


# The pressure-law's set value: accumulator 2's charge after it has given up the oil of a
# ``target`` raise, at the charge's temperature (Boyle). With the SDOF rig's defaults (9.42 MPa,
# 0.60 l, A = 33.2 cm^2) and 25 mm: 8.28 MPa.
def pressure_after_raise(target: float, p_static: float = 9.42e6, V2_static: float = 0.60e-3,
                         A_piston: float = 3.3183072403542195e-3) -> float:
    """p2 [Pa] once accumulator 2 has pushed ``A_piston * target`` of oil into the strut and its
    gas is back at the charge temperature (isothermal ideal gas, ``p V`` constant)."""
    for label, value in (("p_static", p_static), ("V2_static", V2_static), ("A_piston", A_piston)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"pressure_after_raise: {label} = {value!r} must be finite and > 0")
    volume = V2_static + A_piston * target
    if not (math.isfinite(target) and volume > 0.0):
        raise ValueError(f"pressure_after_raise: target = {target!r} m leaves no gas in accumulator 2")
    return p_static * V2_static / volume


class RideHeightPressure(Controller):
    """The seed's ride-height law as its section 4.6.4 states it, on pressures alone.

    To raise the body the spring valve is opened only while accumulator 2 is at the higher
    pressure (``p2 - p1 > dead_band`` to open, open while ``p2 > p1``), so oil flows from it into
    the strut and never back; the road's pressure swings pump it across. Once p2 has fallen to
    ``p_set`` the valve stays closed (spring stiff), which holds the height. The seed gives no set
    value: ``p_set`` defaults to :func:`pressure_after_raise` of ``target`` at the SDOF rig's charge,
    the pressure accumulator 2 settles at once it has given up the oil of a 25 mm raise and its gas
    is back at ambient temperature (8.28 MPa). While the gas is still cold from expanding, p2 reads
    low, so the valve closes early and opens again as the gas warms. The dead band (the seed's
    remedy for a valve that chatters on fast pressure changes) is the height law's, 2 bar.
    Lowering is not implemented (the seed's mirror law: open only while ``p1 > p2``).
    """

    name = "ride height on pressure"
    needs = frozenset({"p1", "p2"})

    def __init__(self, target: float = 0.025, p_set: float | None = None, dead_band: float = 2.0e5):
        if not (math.isfinite(target) and target > 0.0):
            raise ValueError(f"RideHeightPressure: target = {target!r} m must be finite and > 0 (raising only)")
        if not (math.isfinite(dead_band) and dead_band >= 0.0):
            raise ValueError(f"RideHeightPressure: dead_band = {dead_band!r} Pa must be finite and >= 0")
        p_set = pressure_after_raise(target) if p_set is None else p_set
        if not (math.isfinite(p_set) and p_set > 0.0):
            raise ValueError(f"RideHeightPressure: p_set = {p_set!r} Pa must be finite and > 0")
        self.target, self.p_set, self.dead_band = target, p_set, dead_band
        self._open = False

    def reset(self, t0: float, h: float) -> None:
        self._open = False

    def update(self, m: Measurement) -> Command:
        dp = m.p2 - m.p1  # > 0: accumulator 2 would push oil into the strut
        if m.p2 <= self.p_set:
            self._open = False
        else:
            self._open = dp > 0.0 if self._open else dp > self.dead_band
        return Command(spring_cmd=0 if self._open else 1)


class RideHeightTrappedOil(Controller):
    """Ride height on the oil trapped in the strut, each switch commanded a valve delay ahead.

    The height and pressure laws close the spring valve when ``p2 - p1`` reverses, but the valve
    shuts only after its delay (half its response time: 35-85 ms, seed 3.2.5), while oil flows
    back into accumulator 2: the rise those laws lose. This law extrapolates ``p2 - p1`` (its rate
    low-passed at ``f_rate``) over each direction's delay: it commands the valve open when the
    difference expected at the opening is above the dead band, and closed when the difference
    expected at the closing has fallen to zero. It stops on the trapped-oil height: the oil
    accumulator 2 has given up, per piston area, from its pressure while isolated, at the charge
    temperature (Boyle, as :func:`pressure_after_raise`): ``V2_static (p_static / p2 - 1) / A``;
    once that reaches ``target`` the valve stays closed. While the valve is open p2 is the
    strut's pressure, not the trapped oil's, so the height is read only once the valve has been
    closed for ``close_delay``. Raising only; the defaults are the SDOF rig's charge and the
    longest measured (opening) and assumed (closing) delays at ``valve_delay_fraction`` 0.5.
    """

    name = "ride height on trapped oil"
    needs = frozenset({"p1", "p2"})

    def __init__(self, target: float = 0.025, dead_band: float = 2.0e5, open_delay: float = 0.085,
                 close_delay: float = 0.065, f_rate: float = 20.0, p_static: float = 9.42e6,
                 V2_static: float = 0.60e-3, A_piston: float = 3.3183072403542195e-3):
        for label, value in (("target", target), ("f_rate", f_rate), ("p_static", p_static),
                             ("V2_static", V2_static), ("A_piston", A_piston)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"RideHeightTrappedOil: {label} = {value!r} must be finite and > 0")
        for label, value in (("dead_band", dead_band), ("open_delay", open_delay), ("close_delay", close_delay)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"RideHeightTrappedOil: {label} = {value!r} must be finite and >= 0")
        self.target, self.dead_band, self.f_rate = target, dead_band, f_rate
        self.open_delay, self.close_delay = open_delay, close_delay
        self.p_static, self.V2_static, self.A_piston = p_static, V2_static, A_piston
        self.reset(0.0, 1e-3)

    def reset(self, t0: float, h: float) -> None:
        self._h, self._decay = h, math.exp(-2.0 * math.pi * self.f_rate * h)
        self._dp, self._rate, self._closed_since = None, 0.0, None
        self.trapped = 0.0  # m, the trapped-oil height last read
        self._open = False

    def update(self, m: Measurement) -> Command:
        dp = m.p2 - m.p1  # > 0: accumulator 2 would push oil into the strut
        if self._dp is not None:
            self._rate = self._decay * self._rate + (1.0 - self._decay) * (dp - self._dp) / self._h
        self._dp = dp
        if m.spring_cmd == 1:
            self._closed_since = m.t if self._closed_since is None else self._closed_since
            if m.t - self._closed_since >= self.close_delay and m.p2 > 0.0:
                self.trapped = self.V2_static * (self.p_static / m.p2 - 1.0) / self.A_piston
        else:
            self._closed_since = None
        if self.trapped >= self.target:
            self._open = False
        elif self._open:
            self._open = dp + self._rate * self.close_delay > 0.0
        else:
            self._open = dp + self._rate * self.open_delay > self.dead_band
        return Command(spring_cmd=0 if self._open else 1)


class RideHeightPressureAsWritten(RideHeightPressure):
    """The seed's pressure law exactly as section 4.6.4 writes it: open while ``p2 > p1``, no
    dead band (the seed names none), until p2 falls to the set value."""

    name = "ride height on pressure, as written"

    def __init__(self, target: float = 0.025, p_set: float | None = None, dead_band: float = 0.0):
        super().__init__(target, p_set, dead_band)


# Names for the command line and trace sidecars.
PASSIVE = {"off": 0, "on": 1}
DAMPER_LAWS = {"karnopp": Karnopp, "hoelscher-huang": HoelscherHuang, "rakheja-sankar": RakhejaSankar}
SPRING_LAWS = {"karnopp": SpringSkyhook, "acceleration": SpringAcceleration, "ride-height": RideHeight,
               "ride-height-pressure": RideHeightPressure, "ride-height-oil": RideHeightTrappedOil,
               "ride-height-pressure-as-written": RideHeightPressureAsWritten}
SPRING_SETTINGS = [*PASSIVE, *SPRING_LAWS]
DAMPER_SETTINGS = [*PASSIVE, *DAMPER_LAWS]


def make_controller(spring: str | None = "off", damper: str | None = "off", spring_settings: dict | None = None,
                    damper_settings: dict | None = None) -> Controller | None:
    """A controller from the command line's words for each valve: "off", "on", a law's name, or
    None to leave that valve alone (to a trace's recorded signal). None for both gives None.
    ``spring_settings``/``damper_settings``: keyword arguments of that valve's law (a study's
    ``spring.target``, ``damper.dead_band``)."""
    if spring is not None and spring not in SPRING_SETTINGS:
        raise ValueError(f"spring = {spring!r} is not one of {SPRING_SETTINGS}")
    if damper is not None and damper not in DAMPER_SETTINGS:
        raise ValueError(f"damper = {damper!r} is not one of {DAMPER_SETTINGS}")
    if spring is None and damper is None:
        return None
    for valve, setting, settings, laws in (("spring", spring, spring_settings, SPRING_LAWS),
                                           ("damper", damper, damper_settings, DAMPER_LAWS)):
        if settings and setting not in laws:
            raise ValueError(f"{valve} = {setting!r} is no control law: it takes no settings ({sorted(settings)})")
    if spring not in SPRING_LAWS and damper not in DAMPER_LAWS:
        return Passive(PASSIVE.get(spring), PASSIVE.get(damper))
    parts = []  # a law on at least one valve; a fixed state or nothing on the other
    if spring is not None:
        parts.append(SPRING_LAWS[spring](**(spring_settings or {})) if spring in SPRING_LAWS
                     else Passive(PASSIVE[spring], None))
    if damper is not None:
        parts.append(DAMPER_LAWS[damper](**(damper_settings or {})) if damper in DAMPER_LAWS
                     else Passive(None, PASSIVE[damper]))
    return parts[0] if len(parts) == 1 else Combined(*parts)
