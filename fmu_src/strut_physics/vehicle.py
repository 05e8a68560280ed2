"""A four-corner vehicle for ride and handling: a rigid body in heave, roll, pitch, lateral and
yaw at constant forward speed, and four unsprung masses moving vertically, each on a tyre.

Axes ISO 8855, body-fixed: x forward, y left, z up. Roll ``phi`` + = right side down, pitch
``theta`` + = nose down, yaw rate ``r`` + = turning left, steer ``delta`` + = left. Corners
``fl, fr, rl, rr`` at ``(x_c, y_c) = (+a, +t/2), (+a, -t/2), (-b, +t/2), (-b, -t/2)`` with
``a = b = wheelbase / 2`` and ``t`` the track: the centre of gravity sits at mid-wheelbase and
mid-track, so the four static corner loads are equal and each strut rests at ``x = 0`` under the
static force ``F_static`` (default ``m_body g / 4``, the strut's default charge times its piston
area, as for :class:`strut_physics.quarter_car.QuarterCar`).

Small angles about the static rest, with ``dF_c = F_strut_c - F_static`` and ``W = 4 F_static``
the weight the struts carry::

    m_body  dv_z/dt = sum dF_c
    I_xx    dp/dt   = sum y_c dF_c + h m_body a_y + W h phi      (roll axis on the ground)
    I_yy    dq/dt   = -sum x_c dF_c
    m_total a_y     = cos(delta) (Fy_fl + Fy_fr) + Fy_rl + Fy_rr,   dv_y/dt = a_y - U r
    I_zz    dr/dt   = a cos(delta) (Fy_fl + Fy_fr) - b (Fy_rl + Fy_rr) + (t/2) sin(delta) (Fy_fl - Fy_fr)
    m_wheel dv_w,c/dt = (Fz_c - Fz_static) - dF_c

with ``m_total = m_body + 4 m_wheel``, ``I_xx = m_body r_roll^2``, ``I_yy = m_body r_pitch^2``,
``I_zz = m_body r_yaw^2 + m_wheel sum (x_c^2 + y_c^2)`` and ``h`` the centre-of-gravity height.
The suspension carries the lateral force into the body at ground level (roll centre on the
ground, as parallel equal-length wishbones give), so all the lateral load transfer goes through
the struts; the unsprung masses follow the body laterally, their lateral inertia at ground
level. The struts are vertical at the corners; the body's vertical motion at corner c is
``z + y_c phi - x_c theta`` and the strut's extension ``x_c = z + y_c phi - x_c theta - z_w,c``.

Vertical tyre (as the quarter car's): ``Fz_c = max(0, Fz_static + k_tyre (z_road_c - z_w,c) +
c_tyre (v_road_c - v_w,c))`` with ``Fz_static = F_static + m_wheel g``: it lifts off rather than
pull. Lateral tyre, a load-degressive tanh law::

    Fy = mu Fz_static (Fz / Fz_static)^n_load tanh(C_alpha alpha / (mu Fz_static))

so at the static load the cornering stiffness is ``C_alpha`` and the peak force ``mu Fz_static``,
and both grow as ``Fz^n_load`` (``n_load < 1``: less than linearly, the effective friction
coefficient falls as the load rises); a lifted wheel carries no lateral force. Slip angles
``alpha_f = delta - atan((v_y + a r) / U)``, ``alpha_r = -atan((v_y - b r) / U)``; no relaxation
length, no longitudinal force (a drive force holds the speed ``U``).

Integration (:meth:`Vehicle4x4.step`): classical RK4 over the communication step in whole
internal steps of at most ``max_step``, the roads linear in time, the strut forces held or
extrapolated along the line through their last two values and the steer held, as
:class:`strut_physics.quarter_car.QuarterCar` does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from .errors import InvalidInputError, InvalidParameterError

CORNERS = ("fl", "fr", "rl", "rr")
STATE_NAMES = ("z_cg", "v_z", "phi", "phi_rate", "theta", "theta_rate", "v_y", "yaw_rate",
               "z_wheel_fl", "v_wheel_fl", "z_wheel_fr", "v_wheel_fr",
               "z_wheel_rl", "v_wheel_rl", "z_wheel_rr", "v_wheel_rr")
N_STATES = len(STATE_NAMES)


def _vp(default, unit: str, low: float, high: float, description: str, low_open: bool = True):
    """A real parameter with its unit and range (low, high] (or [low, high] if not low_open)."""
    return field(default=default, metadata=dict(unit=unit, min=low, max=high, low_open=low_open,
                                                description=description))


@dataclass(frozen=True)
class VehicleParameters:
    """A 4x4 of about 12.7 t sprung mass (assumed values: docs/vehicle.md gives each one's source)."""

    m_body: float = _vp(4 * 3186.0, "kg", 0.0, 1.0e6, "sprung mass: four corners of the seed's SDOF rig (3186 kg "
                                                        "= p_static A / g each)")
    m_wheel: float = _vp(350.0, "kg", 0.0, 1.0e5, "unsprung mass per corner (assumed)")
    wheelbase: float = _vp(3.6, "m", 0.0, 20.0, "wheelbase; the centre of gravity at its middle (assumed)")
    track: float = _vp(2.0, "m", 0.0, 10.0, "track, wheels and struts (assumed)")
    h_cg: float = _vp(1.5, "m", 0.0, 10.0, "height of the sprung mass's centre of gravity above the ground "
                                            "(assumed)")
    r_roll: float = _vp(0.75, "m", 0.0, 10.0, "radius of gyration of the sprung mass in roll (assumed)")
    r_pitch: float = _vp(1.3, "m", 0.0, 10.0, "radius of gyration of the sprung mass in pitch (assumed)")
    r_yaw: float = _vp(1.4, "m", 0.0, 10.0, "radius of gyration of the sprung mass in yaw (assumed)")
    k_tyre: float = _vp(1.0e6, "N/m", 0.0, 1.0e9, "tyre vertical stiffness per wheel (assumed)")
    c_tyre: float = _vp(2000.0, "N.s/m", 0.0, 1.0e7, "tyre vertical damping per wheel (assumed)", low_open=False)
    C_alpha: float = _vp(2.0e5, "N/rad", 0.0, 1.0e8, "tyre cornering stiffness at the static wheel load "
                                                      "(assumed: about 5.8 per rad of the load)")
    mu: float = _vp(0.8, "1", 0.0, 5.0, "tyre-road friction coefficient at the static wheel load (assumed: dry)")
    n_load: float = _vp(0.8, "1", 0.0, 1.0, "load exponent of the lateral tyre force: cornering stiffness and "
                                             "peak force grow as Fz^n_load (assumed)")
    speed: float = _vp(15.0, "m/s", 0.0, 100.0, "constant forward speed")
    seat_x: float = _vp(1.0, "m", -20.0, 20.0, "driver seat ahead of the centre of gravity (assumed)",
                        low_open=False)
    seat_y: float = _vp(-0.5, "m", -10.0, 10.0, "driver seat left of the centre of gravity; - = right "
                                                "(assumed: right-hand drive)", low_open=False)
    g: float = _vp(9.81, "m/s2", 0.0, 100.0, "gravitational acceleration")
    F_static: float | None = field(default=None, metadata=dict(
        unit="N", min=None, max=None, description="strut force at each corner in equilibrium at x = 0; follows "
                                                   "m_body g / 4 unless set to another value"))
    max_step: float = _vp(1.0e-3, "s", 0.0, 1.0, "longest internal integration step (RK4)")

    def __post_init__(self):
        for f in fields(self):
            value, meta = getattr(self, f.name), f.metadata
            if f.name == "F_static":
                if value is not None and not (math.isfinite(value) and value > 0.0):
                    raise InvalidParameterError(f"F_static = {value!r} N must be finite and > 0")
                continue
            low, high = meta["min"], meta["max"]
            low_ok = value > low if meta["low_open"] else value >= low
            if not (math.isfinite(value) and low_ok and value <= high):
                bracket = "(" if meta["low_open"] else "["
                raise InvalidParameterError(f"vehicle parameter {f.name} = {value!r} {meta['unit']} is outside "
                                            f"{bracket}{low!r}, {high!r}]")

    @property
    def static_force(self) -> float:
        """Strut force at each corner at rest."""
        return self.m_body * self.g / 4.0 if self.F_static is None else self.F_static


@dataclass(frozen=True)
class VehicleConstants:
    """What the equations use, derived once from the parameters (the C twin derives the same)."""

    p: VehicleParameters
    a: float            # centre of gravity to the front axle
    b: float            # centre of gravity to the rear axle
    half_track: float
    F_body: float       # static strut force per corner
    F_tyre0: float      # static tyre force per corner
    W: float            # the weight the struts carry, 4 F_body
    m_total: float
    I_xx: float
    I_yy: float
    I_zz: float
    D0: float           # peak lateral tyre force at the static load, mu F_tyre0


def constants(p: VehicleParameters) -> VehicleConstants:
    a = 0.5 * p.wheelbase
    b = a
    half_track = 0.5 * p.track
    F_body = p.static_force
    F_tyre0 = F_body + p.m_wheel * p.g
    I_zz = p.m_body * p.r_yaw * p.r_yaw + 4.0 * p.m_wheel * (a * a + half_track * half_track)
    return VehicleConstants(p, a, b, half_track, F_body, F_tyre0, 4.0 * F_body, p.m_body + 4.0 * p.m_wheel,
                            p.m_body * p.r_roll * p.r_roll, p.m_body * p.r_pitch * p.r_pitch, I_zz,
                            p.mu * F_tyre0)


def corner_positions(c: VehicleConstants) -> tuple[tuple[float, float], ...]:
    """``(x_c, y_c)`` of the corners fl, fr, rl, rr from the centre of gravity."""
    return ((c.a, c.half_track), (c.a, -c.half_track), (-c.b, c.half_track), (-c.b, -c.half_track))


def tyre_vertical(c: VehicleConstants, z_wheel: float, v_wheel: float, z_road: float, v_road: float) -> float:
    p = c.p
    f = c.F_tyre0 + p.k_tyre * (z_road - z_wheel) + p.c_tyre * (v_road - v_wheel)
    return f if f > 0.0 else 0.0


def tyre_lateral(c: VehicleConstants, Fz: float, alpha: float) -> float:
    """Lateral tyre force [N] at load ``Fz`` and slip angle ``alpha`` (+ pushes the vehicle left)."""
    if Fz <= 0.0:
        return 0.0
    return c.D0 * math.pow(Fz / c.F_tyre0, c.p.n_load) * math.tanh(c.p.C_alpha * alpha / c.D0)


def slip_angles(c: VehicleConstants, v_y: float, r: float, steer: float) -> tuple[float, float]:
    U = c.p.speed
    return steer - math.atan((v_y + c.a * r) / U), -math.atan((v_y - c.b * r) / U)


def tyre_forces(c: VehicleConstants, state, z_road, v_road, steer: float) -> tuple[list, list]:
    """Vertical and lateral tyre forces at the four corners."""
    Fz = [tyre_vertical(c, state[8 + 2 * i], state[9 + 2 * i], z_road[i], v_road[i]) for i in range(4)]
    alpha_f, alpha_r = slip_angles(c, state[6], state[7], steer)
    Fy = [tyre_lateral(c, Fz[0], alpha_f), tyre_lateral(c, Fz[1], alpha_f),
          tyre_lateral(c, Fz[2], alpha_r), tyre_lateral(c, Fz[3], alpha_r)]
    return Fz, Fy


def body_accelerations(c: VehicleConstants, state, F_strut, Fy, steer: float) -> tuple:
    """``(dv_z, dp, dq, a_y, dr)`` of the body from the strut and lateral tyre forces."""
    cs, sn = math.cos(steer), math.sin(steer)
    Fy_front = Fy[0] + Fy[1]
    Fy_rear = Fy[2] + Fy[3]
    a_y = (cs * Fy_front + Fy_rear) / c.m_total
    Mz = c.a * cs * Fy_front - c.b * Fy_rear + sn * c.half_track * (Fy[0] - Fy[1])
    dF = [F_strut[0] - c.F_body, F_strut[1] - c.F_body, F_strut[2] - c.F_body, F_strut[3] - c.F_body]
    heave = dF[0] + dF[1] + dF[2] + dF[3]
    roll = c.half_track * (dF[0] - dF[1] + dF[2] - dF[3])
    pitch = -(c.a * (dF[0] + dF[1]) - c.b * (dF[2] + dF[3]))
    h = c.p.h_cg
    dp = (roll + h * c.p.m_body * a_y + c.W * h * state[2]) / c.I_xx
    return heave / c.p.m_body, dp, pitch / c.I_yy, a_y, Mz / c.I_zz


def derivatives(c: VehicleConstants, state, F_strut, z_road, v_road, steer: float) -> tuple:
    """The time derivative of the 16 states (:data:`STATE_NAMES`)."""
    Fz, Fy = tyre_forces(c, state, z_road, v_road, steer)
    dvz, dp, dq, a_y, dr = body_accelerations(c, state, F_strut, Fy, steer)
    d = [state[1], dvz, state[3], dp, state[5], dq, a_y - c.p.speed * state[7], dr]
    for i in range(4):
        # F_tyre - F_strut - m_wheel g, about the static forces so that rest is exactly rest
        d += [state[9 + 2 * i], ((Fz[i] - c.F_tyre0) - (F_strut[i] - c.F_body)) / c.p.m_wheel]
    return tuple(d)


def outputs(c: VehicleConstants, state, F_strut, z_road, v_road, steer: float) -> dict:
    """The FMU's outputs at this state and these inputs, by variable name."""
    Fz, Fy = tyre_forces(c, state, z_road, v_road, steer)
    dvz, dp, dq, a_y, dr = body_accelerations(c, state, F_strut, Fy, steer)
    out = {}
    for i, (name, (xc, yc)) in enumerate(zip(CORNERS, corner_positions(c))):
        out[f"x_{name}"] = state[0] + yc * state[2] - xc * state[4] - state[8 + 2 * i]
        out[f"v_{name}"] = state[1] + yc * state[3] - xc * state[5] - state[9 + 2 * i]
        out[f"a_body_{name}"] = dvz + yc * dp - xc * dq
        out[f"F_tyre_{name}"] = Fz[i]
    out["a_seat"] = dvz + c.p.seat_y * dp - c.p.seat_x * dq
    out.update(z_cg=state[0], phi=state[2], theta=state[4], phi_rate=state[3], theta_rate=state[5],
               yaw_rate=state[7], a_y=a_y)
    total = Fz[0] + Fz[1] + Fz[2] + Fz[3]
    out["ltr"] = ((Fz[0] + Fz[2]) - (Fz[1] + Fz[3])) / total if total > 0.0 else 0.0
    return out


def _check_inputs(F_strut, z_road, v_road, steer: float) -> None:
    for kind, values, unit in (("F_strut", F_strut, "N"), ("z_road", z_road, "m"), ("v_road", v_road, "m/s")):
        for corner, value in zip(CORNERS, values):
            if not math.isfinite(value):
                raise InvalidInputError(f"input {kind}_{corner} = {value!r} {unit} is not finite")
    if not math.isfinite(steer):
        raise InvalidInputError(f"input steer = {steer!r} rad is not finite")


class Vehicle4x4:
    """State :data:`STATE_NAMES` from rest; :meth:`step` integrates one communication step."""

    def __init__(self, params: VehicleParameters | None = None, extrapolate_force: bool = True):
        self.params = params or VehicleParameters()
        self.const = constants(self.params)
        self.extrapolate_force = extrapolate_force
        self.reset()

    def reset(self) -> None:
        self.t = 0.0
        self.state = (0.0,) * N_STATES
        self.F_prev: tuple | None = None  # strut forces at the last step, for the extrapolation
        self.h_prev = 0.0
        self.F_end: tuple | None = None  # the forces the last step's integration reached at its end

    def get_state(self) -> tuple:
        return (self.t, self.state, self.F_prev, self.h_prev, self.F_end)

    def set_state(self, saved: tuple) -> None:
        self.t, state, F_prev, self.h_prev, F_end = saved
        self.state = tuple(state)  # tuples again after a round trip through JSON
        self.F_prev = None if F_prev is None else tuple(F_prev)
        self.F_end = None if F_end is None else tuple(F_end)

    def step(self, t: float, h: float, F_strut, z_road, v_road, steer: float) -> None:
        """Advance from t to t + h: roads ``z_road + v_road s``, forces held or extrapolated, steer held."""
        _check_inputs(F_strut, z_road, v_road, steer)
        if not (math.isfinite(h) and h > 0.0):
            raise InvalidInputError(f"communication step h = {h!r} s must be finite and > 0")
        slope = [0.0] * 4
        if self.extrapolate_force and self.F_prev is not None:
            slope = [(F_strut[i] - self.F_prev[i]) / self.h_prev for i in range(4)]
        n = max(1, math.ceil(h / self.params.max_step - 1e-9))
        hs = h / n
        state = self.state
        for i in range(n):
            state = self._rk4(state, i * hs, hs, F_strut, slope, z_road, v_road, steer)
        self.state = state
        self.t = t + h
        self.F_prev = tuple(F_strut)
        self.h_prev = h
        self.F_end = tuple(F_strut[i] + h * slope[i] for i in range(4))

    def _rk4(self, state, s0, hs, F_strut, slope, z_road, v_road, steer):
        c = self.const
        sm = s0 + 0.5 * hs
        s1 = s0 + hs

        def at(s):
            return ([F_strut[i] + slope[i] * s for i in range(4)], [z_road[i] + v_road[i] * s for i in range(4)])

        (Fa, za), (Fm, zm), (Fb, zb) = at(s0), at(sm), at(s1)
        k1 = derivatives(c, state, Fa, za, v_road, steer)
        s = tuple(si + 0.5 * hs * ki for si, ki in zip(state, k1))
        k2 = derivatives(c, s, Fm, zm, v_road, steer)
        s = tuple(si + 0.5 * hs * ki for si, ki in zip(state, k2))
        k3 = derivatives(c, s, Fm, zm, v_road, steer)
        s = tuple(si + hs * ki for si, ki in zip(state, k3))
        k4 = derivatives(c, s, Fb, zb, v_road, steer)
        h6 = hs / 6.0
        return tuple(si + h6 * (a + 2.0 * b + 2.0 * c_ + d) for si, a, b, c_, d in zip(state, k1, k2, k3, k4))

    def outputs(self, F_strut, z_road, v_road, steer: float) -> dict:
        return outputs(self.const, self.state, F_strut, z_road, v_road, steer)
