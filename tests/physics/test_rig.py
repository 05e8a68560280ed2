"""The sprung-mass rig on its own: equilibrium, exact integration, extrapolated coupling."""

import math

import pytest

from strut_physics import ActuatorLimitError, InvalidInputError, InvalidParameterError, RigParameters, SprungMass


def test_static_force_holds_the_mass_still():
    rig = SprungMass()
    for k in range(1000):
        rig.step(k * 1e-3, 1e-3, 3186.0 * 9.81)
    assert rig.z == 0.0 and rig.vz == 0.0


def test_constant_force_gives_the_closed_form_parabola():
    rig = SprungMass(extrapolate_force=False)
    F = 3186.0 * 9.81 + 3186.0  # 1 m/s2 net
    for k in range(500):
        rig.step(k * 2e-3, 2e-3, F)
    assert rig.z == pytest.approx(0.5 * 1.0**2, rel=1e-12)
    assert rig.vz == pytest.approx(1.0, rel=1e-12)


def test_linear_force_is_integrated_exactly_with_extrapolation():
    # F(t) = F_static + m c t: z = c t^3 / 6. Extrapolation from the last two samples is exact.
    m, c, h = 3186.0, 2.0, 1e-3
    rig = SprungMass()
    for k in range(1000):
        rig.step(k * h, h, m * 9.81 + m * c * k * h)
    t = 1.0
    # the first step has no slope yet: that costs c h^2 / 2 * t in z at most
    assert rig.z == pytest.approx(c * t**3 / 6, abs=c * h * h * t)


def test_spring_mass_oscillates_at_its_natural_frequency():
    m, k_spring, h = 3186.0, 3.6e5, 1e-3
    rig = SprungMass()
    rig.reset(z0=0.01)
    zs = []
    for n in range(3000):
        F = m * 9.81 - k_spring * rig.z
        rig.step(n * h, h, F)
        zs.append(rig.z)
    times = [(n + a / (a - b)) * h for n, (a, b) in enumerate(zip(zs, zs[1:])) if a > 0 >= b]
    period = (times[-1] - times[0]) / (len(times) - 1)
    assert 1.0 / period == pytest.approx(math.sqrt(k_spring / m) / (2 * math.pi), rel=2e-3)


def test_bad_rig_inputs_and_parameters():
    with pytest.raises(InvalidParameterError, match="m ="):
        RigParameters(m=0.0)
    with pytest.raises(InvalidInputError, match="F_strut"):
        SprungMass().step(0.0, 1e-3, math.nan)
    assert RigParameters(F_static=30000.0).static_force == 30000.0
    assert RigParameters().static_force == pytest.approx(3186.0 * 9.81)


def test_the_actuator_lag_has_the_first_order_step_and_ramp_responses():
    tau, h, step = 0.05, 1e-3, 0.01
    rig = SprungMass(RigParameters(tau_actuator=tau))
    assert rig.actuator(0.0, 0.0) == (0.0, 0.0)
    rig.step_actuator(h, 0.0, 0.0)  # at rest until t = h, then the road steps up
    for k in range(1, 300):
        rig.step_actuator(h, step, 0.0)
        t = (k + 1) * h
        assert rig.z_act == pytest.approx(step * (1.0 - math.exp(-(t - h) / tau)), rel=1e-12, abs=1e-17)
    z_act, v_act = rig.actuator(step, 0.0)
    assert v_act == pytest.approx((step - z_act) / tau, rel=1e-15)
    # ramp u = r t from rest: z = r (t - tau) + r tau exp(-t / tau), exact for any step length
    r, ramp = 0.3, SprungMass(RigParameters(tau_actuator=tau))
    for k in range(100):
        ramp.step_actuator(2.5e-3, r * k * 2.5e-3, r)
    t = 100 * 2.5e-3
    assert ramp.z_act == pytest.approx(r * (t - tau) + r * tau * math.exp(-t / tau), rel=1e-12)
    o = ramp.outputs(3186.0 * 9.81, r * t, r)
    assert o["z_actuator"] == ramp.z_act and o["x"] == ramp.z - ramp.z_act
    # off (the default): the actuator is the road
    plain = SprungMass()
    plain.step_actuator(h, 0.02, 0.1)
    assert plain.outputs(3186.0 * 9.81, 0.02, 0.1)["x"] == -0.02 and plain.z_act is None


def test_a_strut_force_above_the_actuator_limit_stops_the_rig_and_keeps_its_state():
    rig = SprungMass()
    assert rig.params.F_actuator_max == 160.0e3  # seed 4.1: the 160 kN Schenck actuator
    rig.step(0.0, 1e-3, 150.0e3)
    before = rig.get_state()
    with pytest.raises(ActuatorLimitError, match=r"\|F_strut\| = 160000.5 N exceeds the actuator's limit "
                                                  r"F_actuator_max = 160000.0 N"):
        rig.step(1e-3, 1e-3, -160000.5)
    assert rig.get_state() == before
    unlimited = SprungMass(RigParameters(F_actuator_max=0.0))
    unlimited.step(0.0, 1e-3, 1e6)
    with pytest.raises(InvalidParameterError, match="tau_actuator = -1.0"):
        RigParameters(tau_actuator=-1.0)
