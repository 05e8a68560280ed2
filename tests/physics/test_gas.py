"""Gas properties against CoolProp's reference equation of state for nitrogen (Span et al. 2000)."""

import math

import numpy as np
import pytest

CP = pytest.importorskip("CoolProp.CoolProp")

from strut_physics.errors import GasStateError
from strut_physics.gas import (BWR_NITROGEN_SEED_PRINTED, BWRGas, CoolPropGas, IdealGas,
                               cv_ideal_nitrogen, make_gas_model)

TEMPERATURES = np.linspace(250.0, 400.0, 7)


def coolprop_density(T, p):
    return CP.PropsSI("D", "T", T, "P", p, "Nitrogen")


def worst_pressure_error(gas, pressures):
    """Largest |p_model / p_CoolProp - 1| over the grid, at CoolProp's density for (T, p)."""
    worst = 0.0
    for T in TEMPERATURES:
        for p in pressures:
            v = 1.0 / coolprop_density(T, p)
            worst = max(worst, abs(gas.pressure(T, v) / p - 1.0))
    return worst


def test_bwr_pressure_matches_coolprop_to_20_mpa():
    assert worst_pressure_error(BWRGas(), np.linspace(1e6, 20e6, 12)) <= 0.010


def test_bwr_pressure_matches_coolprop_20_to_40_mpa():
    assert worst_pressure_error(BWRGas(), np.linspace(20e6, 40e6, 9)) <= 0.025


def test_seed_printed_constants_fail_the_same_check():
    # The seed's c and C0 lost their exponent signs: the printed set misses by several per cent.
    seed = BWRGas(BWR_NITROGEN_SEED_PRINTED)
    assert worst_pressure_error(seed, np.linspace(20e6, 40e6, 9)) > 0.025
    assert worst_pressure_error(seed, np.linspace(20e6, 40e6, 9)) > 2 * worst_pressure_error(
        BWRGas(), np.linspace(20e6, 40e6, 9))


def test_ideal_cv_matches_coolprop_ideal_gas_part():
    state = CP.AbstractState("HEOS", "Nitrogen")
    R = state.gas_constant() / state.molar_mass()
    for T in TEMPERATURES:
        state.update(CP.PT_INPUTS, 1e5, T)
        cv0 = state.cp0mass() - R
        assert cv_ideal_nitrogen(T) == pytest.approx(cv0, rel=5e-4)


def test_seed_reference_values_of_cv_at_the_static_charge():
    # docs/model.md, section 3.3: 742.8 J/(kg K) ideal, 764.8 real at 9.42 MPa, 293 K (CoolProp).
    v = 1.0 / coolprop_density(293.0, 9.42e6)
    assert BWRGas(real_gas_cv=False).cv(293.0, v) == pytest.approx(742.8, abs=0.2)
    assert BWRGas().cv(293.0, v) == pytest.approx(CP.PropsSI("CVMASS", "T", 293.0, "P", 9.42e6, "Nitrogen"),
                                                  rel=2e-3)


@pytest.mark.parametrize("T_range, p_max", [((250.0, 280.0), 30e6), ((250.0, 320.0), 25e6)])
def test_real_gas_cv_within_1p5_percent_of_coolprop(T_range, p_max):
    gas = BWRGas()
    for T in np.linspace(*T_range, 5):
        for p in np.linspace(5e6, p_max, 6):
            v = 1.0 / coolprop_density(T, p)
            cv_ref = CP.PropsSI("CVMASS", "T", T, "P", p, "Nitrogen")
            assert gas.cv(T, v) == pytest.approx(cv_ref, rel=0.015), (T, p)


def test_real_gas_cv_beats_the_seeds_ideal_cv_over_5_to_30_mpa():
    # Over the whole 250-400 K box the BWR departure reaches 2.3 % at 30 MPa (the equation of
    # state's own limit, checked by integrating its d2p/dT2 numerically), but it is always
    # closer to CoolProp than the seed's ideal c_v, which errs by up to 7 %.
    real, seed = BWRGas(), BWRGas(real_gas_cv=False)
    for T in TEMPERATURES:
        for p in np.linspace(5e6, 30e6, 6):
            v = 1.0 / coolprop_density(T, p)
            cv_ref = CP.PropsSI("CVMASS", "T", T, "P", p, "Nitrogen")
            err_real = abs(real.cv(T, v) / cv_ref - 1.0)
            assert err_real <= 0.025
            assert err_real < abs(seed.cv(T, v) / cv_ref - 1.0)


def test_bwr_dp_dT_matches_coolprop_to_20_mpa():
    gas, ref = BWRGas(), CoolPropGas()
    for T in TEMPERATURES:
        for p in np.linspace(1e6, 20e6, 5):
            v = 1.0 / coolprop_density(T, p)
            assert gas.dp_dT(T, v) == pytest.approx(ref.dp_dT(T, v), rel=0.012)


@pytest.mark.parametrize("name", ["bwr", "bwr_seed_cv", "ideal", "coolprop"])
def test_analytic_dp_dT_is_the_derivative_of_the_pressure(name):
    gas = make_gas_model(name)
    T, v = 310.0, 1.0 / 150.0
    h = 1e-3
    numeric = (gas.pressure(T + h, v) - gas.pressure(T - h, v)) / (2 * h)
    assert gas.dp_dT(T, v) == pytest.approx(numeric, rel=1e-7)


@pytest.mark.parametrize("name", ["bwr", "ideal", "coolprop"])
@pytest.mark.parametrize("p", [1e6, 9.42e6, 38e6])
def test_specific_volume_inverts_the_pressure(name, p):
    gas = make_gas_model(name)
    for T in (250.0, 293.0, 400.0):
        v = gas.specific_volume(p, T)
        assert gas.pressure(T, v) == pytest.approx(p, rel=1e-11)


def test_ideal_gas_is_ideal():
    gas = IdealGas()
    assert gas.pressure(300.0, 0.01) == pytest.approx(296.80 * 300.0 / 0.01)
    assert gas.specific_volume(1e6, 300.0) == pytest.approx(296.80 * 300.0 / 1e6)


@pytest.mark.parametrize("name", ["bwr", "ideal", "coolprop"])
@pytest.mark.parametrize("T, v, word", [
    (40.0, 0.01, "temperature"), (float("nan"), 0.01, "temperature"), (293.0, -0.01, "specific volume"),
    (293.0, float("nan"), "specific volume"), (293.0, 1e-4, "specific volume"),
])
def test_states_outside_the_valid_range_are_refused_by_name(name, T, v, word):
    with pytest.raises(GasStateError, match=word):
        make_gas_model(name).state(T, v)


def test_inversion_refuses_bad_pressures():
    gas = BWRGas()
    for p in (0.0, -1e6, math.nan, math.inf):
        with pytest.raises(GasStateError, match="pressure"):
            gas.specific_volume(p, 293.0)
    with pytest.raises(GasStateError, match="density"):
        gas.specific_volume(5e9, 293.0)


def test_unknown_gas_model_name_is_refused():
    with pytest.raises(ValueError, match="vdw"):
        make_gas_model("vdw")
