"""The gas spring in its closed-form limits, against CoolProp: isothermal, adiabatic, static,
thermal hysteresis and the linearised natural frequency of the SDOF rig."""

import math

import numpy as np
import pytest

CP = pytest.importorskip("CoolProp.CoolProp")

from drivers import drive, ramp, sine
from strut_physics import GAS_MODELS, Strut, StrutParameters, characterisation_rig

M_SDOF = 3186.0


def bare_gas_spring(**changes):
    """Strut without damper and friction, so F_gas and p1 show the gas alone."""
    return Strut(StrutParameters(damper_fitted=False, F_coulomb=0.0).with_changes(**changes))


def coolprop_isotherm_pressure(T, v):
    return CP.PropsSI("P", "T", T, "D", 1.0 / v, "Nitrogen")


def test_isothermal_limit_follows_coolprop_isotherm():
    # tau = 0.01 s against a 10 s compression of 30 mm: heat transfer keeps the gas at ambient.
    strut = bare_gas_spring(tau_thermal=0.01)
    out = drive(strut, 0.01, 1000, ramp(-0.03, 10.0))
    v1 = out["V1"] / strut.acc1.mass
    p_iso = np.array([coolprop_isotherm_pressure(293.0, v) for v in v1])
    np.testing.assert_allclose(out["p1"], p_iso, rtol=0.01)
    assert out["p1"][-1] > 1.1 * out["p1"][0]  # it did compress (about 12 %; adiabatic: 19 %)


def test_seed_speed_with_six_second_time_constant_is_not_isothermal():
    # At the seed's 0.001 m/s with tau = 6 s the gas lags the isotherm by several kelvin.
    strut = bare_gas_spring()
    out = drive(strut, 0.01, 3000, ramp(-0.03, 30.0))
    assert out["T1"].max() - 293.0 > 2.0
    v1 = out["V1"][-1] / strut.acc1.mass
    assert out["p1"][-1] / coolprop_isotherm_pressure(293.0, v1) - 1.0 > 0.005


def test_adiabatic_limit_follows_coolprop_isentrope():
    # Spring valve closed: accumulator 1 alone, 30 % of its gas volume in 50 ms from 9.42 MPa, 293 K.
    strut = bare_gas_spring(spring_cmd_start=1)
    V1 = strut.params.V1_static
    x_end = -0.3 * V1 / strut.A
    out = drive(strut, 1e-3, 50, ramp(x_end, 0.05), spring=1)
    m = strut.acc1.mass
    state = CP.AbstractState("HEOS", "Nitrogen")
    state.update(CP.DmassT_INPUTS, m / V1, 293.0)
    s0 = state.smass()
    p_isentrope = []
    for V in out["V1"]:
        state.update(CP.DmassSmass_INPUTS, m / V, s0)
        p_isentrope.append(state.p())
    assert out["V1"][-1] == pytest.approx(0.7 * V1, rel=1e-9)
    np.testing.assert_allclose(out["p1"], p_isentrope, rtol=0.015)
    assert out["p1"][-1] > 1.7 * 9.42e6


@pytest.mark.parametrize("gas_model", GAS_MODELS)
@pytest.mark.parametrize("preset", ["sdof", "characterisation"])
def test_static_equilibrium_force_is_p_static_times_area(gas_model, preset):
    base = characterisation_rig() if preset == "characterisation" else StrutParameters()
    strut = Strut(base.with_changes(gas_model=gas_model))
    p = strut.params
    expected = p.p_static * math.pi / 4 * p.d_piston**2
    assert strut.outputs(0.0, 0.0).F == pytest.approx(expected, rel=1e-3)
    # ... and it stays there: the static charge is an equilibrium of every model.
    for k in range(200):
        strut.step(k * 1e-3, 1e-3, 0.0, 0.0, p.spring_cmd_start, 0)
    assert strut.outputs(0.0, 0.0).F == pytest.approx(expected, rel=1e-3)


def thermal_loss_per_cycle(frequency, amplitude=0.01):
    """-closed integral of A p1 dx over one steady cycle, spring valve closed [J]."""
    period = 1.0 / frequency
    strut = bare_gas_spring(spring_cmd_start=1, max_step=min(0.01, period / 2000))
    per_cycle = 1000 if frequency < 1.0 else int(round(period / 1e-3))
    h = period / per_cycle
    n = int(round(max(2 * period, 30.0 + period) / h))  # past the 6 s thermal transient
    out = drive(strut, h, n, sine(-amplitude, frequency), spring=1, record=("p1",))
    last = slice(n - per_cycle, n + 1)
    return -np.trapezoid(strut.A * out["p1"][last], out["x"][last])


def test_thermal_hysteresis_peaks_between_isothermal_and_adiabatic():
    frequencies = [0.001, 0.01, 0.03, 0.1, 1.0, 4.0]
    losses = np.array([thermal_loss_per_cycle(f) for f in frequencies])
    assert np.all(losses > 0.0), losses
    peak = int(np.argmax(losses))
    assert 0 < peak < len(frequencies) - 1, losses
    assert losses[0] < 0.25 * losses[peak], losses
    assert losses[-1] < 0.25 * losses[peak], losses


def coolprop_band(volume):
    """Natural frequency [Hz] of the SDOF rig on a gas volume, isothermal and isentropic."""
    state = CP.AbstractState("HEOS", "Nitrogen")
    state.update(CP.PT_INPUTS, 9.42e6, 293.0)
    rho = state.rhomass()
    A = math.pi / 4 * 0.065**2
    freqs = []
    for fixed in (CP.iT, CP.iSmass):
        bulk = rho * state.first_partial_deriv(CP.iP, CP.iDmass, fixed)
        freqs.append(math.sqrt(A * A * bulk / volume / M_SDOF) / (2 * math.pi))
    return freqs


def small_amplitude_frequency(spring, frequency, amplitude=1e-3):
    """In-phase gas stiffness from a 1 mm sine, as a natural frequency on the 3186 kg mass."""
    strut = bare_gas_spring(spring_cmd_start=spring)
    h = 1e-3
    per_cycle = int(round(1.0 / frequency / h))
    cycles = int(math.ceil(30.0 * frequency)) + 2
    n = per_cycle * cycles
    out = drive(strut, h, n, sine(amplitude, frequency), spring=spring, record=("F_gas",))
    last = slice(n - 2 * per_cycle, n)
    t = out["time"][last]
    F = out["F_gas"][last]
    in_phase = 2.0 * np.mean((F - F.mean()) * np.sin(2 * math.pi * frequency * t))
    k = -in_phase / amplitude
    return math.sqrt(k / M_SDOF) / (2 * math.pi)


@pytest.mark.parametrize("spring, volume, band_model", [
    (1, 0.35e-3, (1.55, 1.94)),  # stiff: accumulator 1 only
    (0, 0.95e-3, (0.94, 1.18)),  # soft: both accumulators
])
def test_linearised_natural_frequency_lies_in_coolprop_band(spring, volume, band_model):
    f_iso, f_ad = coolprop_band(volume)
    assert (f_iso, f_ad) == pytest.approx(band_model, abs=0.01)  # docs/model.md, section 4
    f = small_amplitude_frequency(spring, frequency=f_ad)
    assert 0.98 * f_iso <= f <= 1.02 * f_ad
    # tau = 6 s against a period below 1 s: the gas is near its adiabatic end.
    assert f > 0.5 * (f_iso + f_ad)


@pytest.mark.parametrize("spring", [0, 1])
def test_lossless_strut_returns_the_work_done_on_it(spring):
    # No flow loss, damper, friction or heat transfer: the strut is a reversible spring, so the
    # net work over each cycle of a 20 mm, 1 Hz sine is zero (quadrature and round-off aside).
    strut = Strut(StrutParameters(R_flow=0.0, damper_fitted=False, F_coulomb=0.0, tau_thermal=1e6,
                                  spring_cmd_start=spring))
    out = drive(strut, 1e-3, 4000, sine(0.02, 1.0), spring=spring, record=("F",))
    for cycle in range(4):
        last = slice(1000 * cycle, 1000 * (cycle + 1) + 1)
        work = -np.trapezoid(out["F"][last], out["x"][last])
        stored = 0.5 * np.ptp(out["F"][last]) * 0.02
        assert abs(work) < 1e-3 * stored
    # ... while the same cycle with heat transfer at omega tau ~ 1 does lose energy.
    lossy = bare_gas_spring(R_flow=0.0, tau_thermal=0.16, spring_cmd_start=spring)
    out = drive(lossy, 1e-3, 2000, sine(0.02, 1.0), spring=spring, record=("F",))
    assert -np.trapezoid(out["F"][1000:], out["x"][1000:]) > 0.01 * stored
