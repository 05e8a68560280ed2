"""The quarter car on its own: equilibrium, the wheel-hop frequency, lift-off, exact integration."""

import math

import numpy as np
import pytest

from strut_physics import InvalidInputError, InvalidParameterError, QuarterCar, QuarterCarParameters


def run(car: QuarterCar, n: int, h: float, strut_force, road=lambda t: (0.0, 0.0)):
    """Step the car; the strut force a function of its outputs. Returns the outputs at each t_k."""
    rows = []
    for k in range(n):
        t = k * h
        z_road, v_road = road(t)
        o = car.outputs(car.F_body, z_road, v_road)
        F = strut_force(o)
        rows.append(car.outputs(F, z_road, v_road))
        car.step(t, h, F, z_road, v_road)
    return rows


def test_at_rest_the_tyre_carries_body_and_wheel_and_nothing_moves():
    p = QuarterCarParameters()
    car = QuarterCar(p)
    deflection = (p.m_body + p.m_wheel) * p.g / p.k_tyre
    assert car.F_tyre0 / p.k_tyre == pytest.approx(deflection, rel=1e-15)  # 28.9 mm with the defaults
    rows = run(car, 1000, 1e-3, lambda o: p.m_body * p.g)
    assert car.state == (0.0, 0.0, 0.0, 0.0)
    assert rows[-1]["F_tyre"] == pytest.approx((p.m_body + p.m_wheel) * p.g, rel=1e-15)
    # the tyre lets go exactly where its static deflection is used up
    assert car.tyre_force(deflection * 1.0000001, 0.0, 0.0, 0.0) == 0.0
    assert car.tyre_force(deflection * 0.9999, 0.0, 0.0, 0.0) > 0.0


def test_wheel_hop_frequency_is_the_closed_form_with_a_linear_strut():
    # Body held by a heavy mass: the wheel rings at sqrt((k_tyre + k_strut) / m_wheel) / 2 pi.
    k_strut, h = 1.5e5, 2e-4
    p = QuarterCarParameters(m_body=1.0e9, c_tyre=0.0)
    car = QuarterCar(p)
    car.state = (0.0, 0.0, 0.005, 0.0)  # wheel 5 mm up, less than the static deflection: no lift-off
    rows = run(car, 5000, h, lambda o: p.static_force - k_strut * o["x"])
    z = np.array([r["z_wheel"] for r in rows])
    crossings = [(k + z[k] / (z[k] - z[k + 1])) * h for k in range(len(z) - 1) if z[k] > 0 >= z[k + 1]]
    period = (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    expected = math.sqrt((p.k_tyre + k_strut) / p.m_wheel) / (2.0 * math.pi)
    assert 1.0 / period == pytest.approx(expected, rel=1e-5)  # 9.9 Hz with the defaults


def test_the_tyre_never_pulls_and_the_wheel_flies_freely_when_it_lifts_off():
    p = QuarterCarParameters()
    car = QuarterCar(p, extrapolate_force=False)
    car.state = (0.0, 0.0, 0.0, 3.0)  # the wheel thrown up at 3 m/s
    h = 1e-4
    rows = run(car, 2000, h, lambda o: p.static_force)  # strut force held at its static value
    F_tyre = np.array([r["F_tyre"] for r in rows])
    assert np.all(F_tyre >= 0.0) and np.any(F_tyre == 0.0)
    flying = np.flatnonzero(F_tyre == 0.0)
    first = flying[: np.argmax(np.diff(flying) > 1)] if np.any(np.diff(flying) > 1) else flying  # the first flight
    # in the air the wheel falls under its weight and the strut's static force: a = -(m_w g + F) / m_w
    k0, k1 = first[2], first[-3]
    assert k1 - k0 > 100
    a = (rows[k1]["v_wheel"] - rows[k0]["v_wheel"]) / ((k1 - k0) * h)
    assert a == pytest.approx(-(p.m_wheel * p.g + p.static_force) / p.m_wheel, rel=1e-9)


def test_constant_force_and_road_ramp_are_integrated_exactly():
    p = QuarterCarParameters(m_wheel=1.0e9, k_tyre=1.0e15)  # the wheel pinned to the road
    car = QuarterCar(p)
    for k in range(500):
        car.step(k * 2e-3, 2e-3, p.static_force + p.m_body * 1.0, 0.0, 0.0)  # 1 m/s2 net on the body
    assert car.state[0] == pytest.approx(0.5, rel=1e-12) and car.state[1] == pytest.approx(1.0, rel=1e-12)


def test_bad_quarter_car_inputs_and_parameters():
    with pytest.raises(InvalidParameterError, match="m_wheel = 0.0"):
        QuarterCarParameters(m_wheel=0.0)
    with pytest.raises(InvalidParameterError, match="c_tyre = -1.0"):
        QuarterCarParameters(c_tyre=-1.0)
    with pytest.raises(InvalidInputError, match="z_road"):
        QuarterCar().step(0.0, 1e-3, 31000.0, math.nan, 0.0)
    assert QuarterCarParameters(F_static=30000.0).tyre_static_force == pytest.approx(30000.0 + 350.0 * 9.81)
