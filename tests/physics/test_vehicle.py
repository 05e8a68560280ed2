"""The four-corner vehicle (strut_physics.vehicle) against closed forms.

The struts are replaced by a linear spring-damper stand-in, ``F_c = F_static + offset_c - k x_c -
c v_c``, with ``k`` the strut's linearised stiffness (the soft spring's, isentropic gas), so that
the linear results (frequencies, roll gradient, load transfer) have closed forms to meet.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.seed.reproduce import linearised_frequency
from strut_physics import InvalidInputError, InvalidParameterError, RigParameters, StrutParameters
from strut_physics.vehicle import CORNERS, Vehicle4x4, VehicleParameters, constants, tyre_lateral

H = 2e-3  # communication and internal step of these runs (RK4; the wheel-hop mode is near 9 Hz)
ZERO = (0.0, 0.0, 0.0, 0.0)


def strut_stiffness(process: str = "isentropic", spring: str = "off") -> float:
    """The strut's linearised stiffness about its static length [N/m], from the rig's frequency."""
    m = RigParameters().m
    return m * (2.0 * math.pi * linearised_frequency(spring, process)) ** 2


def params(**changes) -> VehicleParameters:
    return VehicleParameters(max_step=H, **changes)


def run(car: Vehicle4x4, t_end: float, k: float, c: float, offsets=ZERO, steer=lambda t: 0.0,
        z_road=ZERO, names=("phi",)) -> dict:
    """The vehicle on the linear stand-in struts from rest; the outputs ``names`` at each step."""
    F_body = car.const.F_body
    F = [F_body + o for o in offsets]
    record = {name: [] for name in ("t", *names)}
    for i in range(round(t_end / H)):
        t = i * H
        out = car.outputs(F, z_road, ZERO, steer(t))
        record["t"].append(t)
        for name in names:
            record[name].append(out[name])
        F = [F_body + offsets[j] - k * out[f"x_{n}"] - c * out[f"v_{n}"] for j, n in enumerate(CORNERS)]
        car.step(t, H, F, z_road, ZERO, steer(t))
    return {name: np.asarray(values) for name, values in record.items()}


def body_mode_hz(m_equivalent: float, k: float, k_body: float, p: VehicleParameters) -> float:
    """Lower natural frequency of the two-mass chain body (per corner) - strut - wheel - tyre."""
    M = np.diag([m_equivalent, p.m_wheel])
    K = np.array([[k + k_body, -k], [-k, k + p.k_tyre]])
    omega2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return math.sqrt(min(omega2)) / (2.0 * math.pi)


def oscillation_hz(t: np.ndarray, y: np.ndarray) -> float:
    """Mean frequency between the first and last upward crossings of the mean."""
    y = y - y.mean()
    up = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    times = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    assert len(times) >= 5
    return (len(times) - 1) / (times[-1] - times[0])


# ---- rest ----------------------------------------------------------------------------------------

def test_defaults_put_each_strut_at_its_static_force():
    p = VehicleParameters()
    assert p.m_body == 4 * RigParameters().m
    assert p.static_force == pytest.approx(StrutParameters().F_static, rel=2e-4)  # m g = p_static A to 0.01 %


def test_at_rest_nothing_drifts_and_the_tyres_carry_the_weight():
    car = Vehicle4x4(VehicleParameters())
    F = [car.const.F_body] * 4
    for i in range(2000):
        car.step(i * 1e-3, 1e-3, F, ZERO, ZERO, 0.0)
    assert car.state == (0.0,) * 16
    out = car.outputs(F, ZERO, ZERO, 0.0)
    p = car.params
    total = sum(out[f"F_tyre_{n}"] for n in CORNERS)
    assert total == pytest.approx((p.m_body + 4 * p.m_wheel) * p.g, rel=1e-12)
    assert out["ltr"] == 0.0 and out["a_y"] == 0.0 and out["a_seat"] == 0.0


# ---- linearised frequencies against step responses ----------------------------------------------

MODES = {  # offsets of the strut forces that excite the mode, the coordinate, its mass per corner
    "heave": ((1000.0, 1000.0, 1000.0, 1000.0), "z_cg"),
    "pitch": ((1000.0, 1000.0, -1000.0, -1000.0), "theta"),
    "roll": ((1000.0, -1000.0, 1000.0, -1000.0), "phi"),
}


def mode_closed_form(mode: str, p: VehicleParameters, k: float) -> float:
    c = constants(p)
    if mode == "heave":
        return body_mode_hz(p.m_body / 4.0, k, 0.0, p)
    if mode == "pitch":
        return body_mode_hz(c.I_yy / (4.0 * c.a ** 2), k, 0.0, p)
    # roll: the weight on the roll arm h is a negative stiffness, W h / (4 (t/2)^2) per corner
    return body_mode_hz(c.I_xx / (4.0 * c.half_track ** 2), k, -c.W * p.h_cg / (4.0 * c.half_track ** 2), p)


@pytest.mark.parametrize("mode", sorted(MODES))
def test_body_frequencies_match_the_linearised_closed_form(mode):
    p, k = params(), strut_stiffness()
    offsets, coordinate = MODES[mode]
    r = run(Vehicle4x4(p), 6.0, k, 0.0, offsets=offsets, names=(coordinate,))
    expected = mode_closed_form(mode, p, k)
    assert oscillation_hz(r["t"], r[coordinate]) == pytest.approx(expected, rel=5e-3)


# ---- steady cornering ------------------------------------------------------------------------------

def steady_turn(steer: float, k: float, p: VehicleParameters | None = None, t_end: float = 6.0):
    car = Vehicle4x4(p or params())
    names = ("phi", "a_y", "yaw_rate", "ltr", *(f"F_tyre_{n}" for n in CORNERS))
    r = run(car, t_end, k, 0.3 * 2.0 * math.sqrt(k * car.params.m_body / 4.0), steer=lambda t: steer, names=names)
    return car, {name: values[-1] for name, values in r.items()}


def test_steady_cornering_roll_gradient_and_load_transfer_match_their_closed_forms():
    k, steer = strut_stiffness(), 0.01
    car, s = steady_turn(steer, k)
    p, c = car.params, car.const
    # neutral steer (equal axles): the kinematic yaw rate, and a_y = U r
    assert s["yaw_rate"] == pytest.approx(p.speed * steer / p.wheelbase, rel=2e-3)
    assert s["a_y"] == pytest.approx(p.speed * s["yaw_rate"], rel=1e-3)
    k_corner = k * p.k_tyre / (k + p.k_tyre)  # strut and tyre in series
    gradient = p.m_body * p.h_cg / (k_corner * p.track ** 2 - c.W * p.h_cg)
    assert s["phi"] / s["a_y"] == pytest.approx(gradient, rel=2e-3)
    ltr = -2.0 * p.h_cg / p.track * (p.m_body * s["a_y"] + c.W * s["phi"]) / (c.m_total * p.g)
    assert s["ltr"] == pytest.approx(ltr, rel=2e-3)
    assert s["F_tyre_fr"] > s["F_tyre_fl"]  # a left turn loads the right (outer) wheels


# ---- saturation and lift-off ---------------------------------------------------------------------

def test_lateral_tyre_force_saturates_and_grows_less_than_linearly_with_load():
    c = constants(VehicleParameters())
    Fz0 = c.F_tyre0
    assert tyre_lateral(c, Fz0, 1e-5) == pytest.approx(c.p.C_alpha * 1e-5, rel=1e-8)  # cornering stiffness
    assert tyre_lateral(c, Fz0, 2.0) == pytest.approx(c.p.mu * Fz0, rel=1e-6)       # peak mu Fz
    assert tyre_lateral(c, Fz0, -2.0) == pytest.approx(-c.p.mu * Fz0, rel=1e-6)
    assert tyre_lateral(c, 2.0 * Fz0, 0.05) / tyre_lateral(c, Fz0, 0.05) == pytest.approx(2.0 ** 0.8, rel=1e-12)
    assert tyre_lateral(c, 0.0, 0.1) == 0.0


def test_lateral_acceleration_saturates_below_mu_g():
    k = strut_stiffness(spring="on")
    stiff = params(mu=0.4)  # sliding before rolling over: t / (2 h) = 0.67 > 0.4
    a_y = [steady_turn(steer, k, stiff, t_end=4.0)[1]["a_y"] for steer in (0.1, 0.3)]
    assert max(a_y) < 0.4 * stiff.g
    assert a_y[1] / a_y[0] < 1.15  # three times the steer, hardly more lateral acceleration


def test_wheel_lifts_off_a_drop_in_free_flight_and_lands():
    p = params()
    car = Vehicle4x4(p)
    c = car.const
    drop = (-0.2, 0.0, 0.0, 0.0)
    F = [c.F_body] * 4  # the struts held at their static force: it pushes the wheel down too
    a_fall = c.F_tyre0 / p.m_wheel
    t_land = math.sqrt(2.0 * (0.2 - c.F_tyre0 / p.k_tyre) / a_fall)
    landed = None
    for i in range(round(0.2 / H)):
        t = i * H
        out = car.outputs(F, drop, ZERO, 0.0)
        assert out["F_tyre_fl"] >= 0.0
        if out["F_tyre_fl"] == 0.0 and landed is None:  # the first flight, before any bounce
            assert car.state[8] == pytest.approx(-0.5 * a_fall * t * t, rel=1e-9, abs=1e-15)
        elif landed is None and t > 0.0:
            landed = t
        car.step(t, H, F, drop, ZERO, 0.0)
    assert landed == pytest.approx(t_land, abs=H)


def test_inner_wheels_lift_off_near_the_quasi_static_rollover_threshold():
    k = strut_stiffness(spring="on")
    p = params(mu=1.2)  # grip enough to roll over
    car = Vehicle4x4(p)
    c = car.const
    ramp = 0.02  # rad/s of steer: slow against the roll mode
    r = run(car, 8.0, k, 0.3 * 2.0 * math.sqrt(k * p.m_body / 4.0), steer=lambda t: ramp * t,
            names=("a_y", "phi", "ltr", "F_tyre_fl", "F_tyre_rl"))
    lifted = np.nonzero((r["F_tyre_fl"] == 0.0) | (r["F_tyre_rl"] == 0.0))[0]
    assert len(lifted) > 0
    first = lifted[0]
    assert r["ltr"][first] == pytest.approx(-1.0, abs=0.05)
    k_corner = k * p.k_tyre / (k + p.k_tyre)
    gradient = p.m_body * p.h_cg / (k_corner * p.track ** 2 - c.W * p.h_cg)
    a_lift = c.m_total * p.g * p.track / (2.0 * p.h_cg) / (p.m_body + c.W * gradient)
    assert r["a_y"][first] == pytest.approx(a_lift, rel=0.05)
    assert min(r["F_tyre_fl"].min(), r["F_tyre_rl"].min()) == 0.0  # never tensile


# ---- state and errors ------------------------------------------------------------------------------

def test_state_round_trip_repeats_a_step_exactly():
    car = Vehicle4x4(params())
    F = [car.const.F_body + 500.0, car.const.F_body, car.const.F_body - 300.0, car.const.F_body]
    car.step(0.0, H, F, ZERO, ZERO, 0.01)
    saved = car.get_state()
    car.step(H, H, F, (0.01, 0.0, 0.0, 0.0), ZERO, 0.02)
    after = car.state
    car.set_state(saved)
    car.step(H, H, F, (0.01, 0.0, 0.0, 0.0), ZERO, 0.02)
    assert car.state == after


@pytest.mark.parametrize("name, value", [("speed", 0.0), ("track", -1.0), ("n_load", 1.5), ("c_tyre", -1.0),
                                         ("m_body", math.nan), ("F_static", -1.0)])
def test_parameters_outside_their_range_are_refused_by_name(name, value):
    with pytest.raises(InvalidParameterError, match=name):
        VehicleParameters(**{name: value})


def test_a_non_finite_input_is_refused_by_name_and_the_state_kept():
    car = Vehicle4x4(params())
    F = [car.const.F_body] * 4
    with pytest.raises(InvalidInputError, match="z_road_rr = nan m"):
        car.step(0.0, H, F, (0.0, 0.0, 0.0, math.nan), ZERO, 0.0)
    with pytest.raises(InvalidInputError, match="steer = inf rad"):
        car.step(0.0, H, F, ZERO, ZERO, math.inf)
    assert car.state == (0.0,) * 16 and car.F_prev is None
