"""The sprung-mass rig on its own: equilibrium, exact integration, extrapolated coupling."""

import math

import pytest

from strut_physics import InvalidInputError, InvalidParameterError, RigParameters, SprungMass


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
