"""The polytropic-exponent tool (cosim.seed.polytropic; seed section 3.4, Figure 3-13, Table 3-1) against
independent references: a known polytrope, the isothermal and adiabatic limits (CoolProp's ideal-gas
c_p/c_v), the seed's range, the thermal-damping thresholds fixed in advance, the first law, and the
anelastic model against the real gas."""

import math

import numpy as np
import pytest

CP = pytest.importorskip("CoolProp.CoolProp")

from cosim.seed.polytropic import SEED_N_BAND, anelastic_comparison, cycle_metrics, exponent_table, run_sine
from cosim.seed.report import write_polytropic_report
from cosim.inputs.signals import sine

STRUT = "HydroPneumaticStrut"
# The tool settles for 4 tau_thermal = 24 s; these runs for 4 s (whole cycles), which is enough against
# the bands below: measured at 0.25 Hz, n is 0.0035-0.0039 lower and the loss factor 0.4-0.6 % (relative)
# lower than after 24 s; at 1 and 4 Hz n differs by less than 0.0003 and the loss factors by 0.05 %.
SHORT_SETTLE = 4.0


@pytest.fixture(scope="module")
def strut_fmu(built_fmus):
    return built_fmus[STRUT]


@pytest.fixture(scope="module")
def real_gas(strut_fmu):
    """The real-gas (BWR) table at the seed's 0.25, 1 and 4 Hz, 10 and 30 mm."""
    return exponent_table((0.25, 1.0, 4.0), (0.010, 0.030), settle=SHORT_SETTLE, strut_fmu=strut_fmu)


def test_sine_by_frequency_compresses_first_for_whole_cycles():
    A, f, t0 = 0.02, 2.5, 1.0
    x = sine(A, f, 3, t0)
    assert x.duration == pytest.approx(t0 + 3 / f, rel=1e-15)
    assert x(t0) == (-0.0, -2 * math.pi * f * A, 0.0)
    assert x(t0 + 0.25 / f)[0] == pytest.approx(-A, rel=1e-12)  # compression first
    assert x(t0 + 1.75 / f)[0] == pytest.approx(A, rel=1e-12)
    assert x(t0 + 0.1 / f)[2] == pytest.approx(-(2 * math.pi * f) ** 2 * x(t0 + 0.1 / f)[0], rel=1e-12)
    assert x(t0 - 1e-3) == (0.0, 0.0, 0.0) and x(x.duration) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("kwargs, message", [
    ({"amplitude": 0.0, "frequency": 1.0, "cycles": 1}, "amplitude = 0.0"),
    ({"amplitude": 0.01, "frequency": -1.0, "cycles": 1}, "frequency = -1.0"),
    ({"amplitude": 0.01, "frequency": 1.0, "cycles": 2.5}, "cycles = 2.5"),
    ({"amplitude": 0.01, "frequency": 1.0, "cycles": 1, "t0": math.inf}, "t0 = inf"),
])
def test_sine_by_frequency_refuses_bad_settings_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        sine(**kwargs)


def test_the_tool_refuses_a_step_that_does_not_divide_the_period_and_an_unknown_spring(strut_fmu):
    with pytest.raises(ValueError, match=r"h = 0.0003 s must divide the period"):
        run_sine(1.0, 0.01, h=3e-4, strut_fmu=strut_fmu)
    with pytest.raises(ValueError, match="spring = 'stiff'"):
        run_sine(1.0, 0.01, spring="stiff", strut_fmu=strut_fmu)


def test_fit_recovers_a_known_polytropic_exponent(strut_fmu):
    # gas_model "polytropic": p V^1.3 = const in each accumulator, and no series element (the strut
    # applies anelastic_k1 only with gas_model "anelastic"), so the fit must return 1.3.
    run = run_sine(1.0, 0.030, {"gas_model": "polytropic", "polytropic_n": 1.3}, settle=1.0, strut_fmu=strut_fmu)
    m = cycle_metrics(run)
    assert m["n"] == pytest.approx(1.3, rel=0.005)
    assert m["n_r2"] == pytest.approx(1.0, abs=1e-9)
    assert m["p1_max_Pa"] > 1.25 * m["p1_min_Pa"]  # the cycle did sweep the gas


def test_isothermal_limit_gives_n_one(strut_fmu):
    # tau_thermal = 1 ms against a 4 s cycle: omega tau = 0.0016, the gas stays at ambient.
    run = run_sine(0.25, 0.030, {"gas_model": "ideal", "tau_thermal": 1e-3}, settle=SHORT_SETTLE,
                   strut_fmu=strut_fmu)
    assert cycle_metrics(run)["n"] == pytest.approx(1.0, rel=0.01)
    assert np.ptp(run.cycle["T1"]) < 0.1  # K


def _ideal_gas_heat_capacity_ratio(T):
    """c_p / c_v of ideal-gas nitrogen from CoolProp's ideal-gas part (Span et al. 2000)."""
    R = CP.PropsSI("gas_constant", "Nitrogen") / CP.PropsSI("molar_mass", "Nitrogen")
    cp0 = CP.PropsSI("Cp0mass", "T", T, "P", 6.33e6, "Nitrogen")
    return cp0 / (cp0 - R)


def test_adiabatic_limit_gives_the_ideal_heat_capacity_ratio_and_no_thermal_loss(strut_fmu):
    # tau_thermal = 1e6 s: no heat transfer, the ideal gas follows p V^(c_p/c_v) = const.
    run = run_sine(1.0, 0.030, {"gas_model": "ideal", "tau_thermal": 1e6}, settle=1.0, strut_fmu=strut_fmu)
    m = cycle_metrics(run)
    gamma = _ideal_gas_heat_capacity_ratio(run.cycle["T1"].mean())  # 1.3996 at 293 K
    assert m["n"] == pytest.approx(gamma, rel=0.01)
    # No heat leaves the gas, so the only loss of the F_gas loop is the pipes' flow loss,
    # R_flow (Q1^2 + Q2^2) + k_valve |Q2|^3 integrated over the cycle (measured: the two agree to 0.01 %).
    assert abs(m["thermal_loss_J"]) < 1e-5 * m["F_a_N"] * run.amplitude_m
    c = run.cycle
    power = run.R_flow * (c["Q1"] ** 2 + c["Q2"] ** 2) + run.k_valve * np.abs(c["Q2"]) ** 3  # pipes and valve
    flow = np.trapezoid(np.append(power, power.iloc[0]), dx=run.h_s)
    assert m["loss_per_cycle_J"] == pytest.approx(flow, rel=1e-3)
    # ... and without the flow loss the loop encloses nothing: measured loss factor 3.6e-4, left
    # by the undamped 38 Hz accumulator-to-accumulator mode the start excites.
    lossless = run_sine(1.0, 0.030, {"gas_model": "ideal", "tau_thermal": 1e6, "R_flow": 0.0,
                                     "spring_valve_dp_rated": 0.0}, settle=1.0,
                        strut_fmu=strut_fmu)
    assert abs(cycle_metrics(lossless)["loss_factor"]) < 1e-3


@pytest.mark.parametrize("frequency", [0.25, 1.0])
def test_ideal_gas_with_heat_exchange_follows_the_linearised_closed_form(strut_fmu, frequency):
    # Ideal gas, dT/dt = (T_a - T)/tau - (gamma - 1) T dlnV/dt, linearised: the gas stiffness is the
    # isothermal one times (1 + i a gamma) / (1 + i a), a = omega tau. So the loss factor is
    # a (gamma - 1) / (1 + gamma a^2) and the in-phase exponent (1 + gamma a^2) / (1 + a^2).
    # Measured with the short settle: loss factor 0.8 % (0.25 Hz) and 0.2 % (1 Hz) below it, n 0.2 % and
    # 0.02 % below; settled for 24 s: loss factor 0.2 % and 0.1 % below, n within 0.01 %.
    run = run_sine(frequency, 0.010, {"gas_model": "ideal"}, settle=SHORT_SETTLE, strut_fmu=strut_fmu)
    m = cycle_metrics(run)
    gamma, a = _ideal_gas_heat_capacity_ratio(293.0), 2 * math.pi * frequency * 6.0
    assert m["thermal_loss_factor"] == pytest.approx(a * (gamma - 1) / (1 + gamma * a * a), rel=0.02)
    assert m["n"] == pytest.approx((1 + gamma * a * a) / (1 + a * a), rel=0.005)


def test_real_gas_exponents_lie_in_the_seeds_range(real_gas):
    # The seed's Figure 3-13: about 1.5-1.63 over 0.25-4 Hz and 10-30 mm (measured here 1.505-1.516).
    lo, hi = SEED_N_BAND
    assert len(real_gas) == 6
    assert real_gas["n"].between(lo, hi).all(), real_gas[["frequency_Hz", "amplitude_m", "n"]].to_string()
    assert (real_gas["n_r2"] > 0.998).all()


def test_loop_losses_are_the_gas_heat_and_the_flow_loss(real_gas):
    # First law over a closed cycle: the work into the strut's oil, -closed integral F_gas dx,
    # is the heat the gas rejects plus the pipes' dissipation (oil inertia stores and returns).
    # Measured: what is left is below 0.1 % of the loss.
    assert (real_gas["other_loss_J"].abs() < 2e-3 * real_gas["loss_per_cycle_J"]).all()
    assert (real_gas["thermal_loss_J"] > 0).all() and (real_gas["flow_loss_J"] > 0).all()


def _at(table, frequency, column):
    return table.loc[np.isclose(table["frequency_Hz"], frequency), column]


def test_the_strut_force_loop_at_1_Hz_and_above_is_the_flow_loss_not_heat(real_gas):
    # The whole x-F_gas loop is not negligible at 1-4 Hz (measured 3.4-10.5 % loss factor): F_gas =
    # A p_junction carries the pipes' linear flow loss R_flow, which grows with frequency, while the
    # heat exchange falls as 1/(omega tau). Measured: the flow loss is 74 % of the loop's loss at 1 Hz
    # and 98 % at 4 Hz. The seed's "thermal damping is negligible" is about the heat (next test).
    assert (_at(real_gas, 0.25, "loss_factor") >= 0.02).all()
    for frequency, share in ((1.0, 0.6), (4.0, 0.9)):
        assert (_at(real_gas, frequency, "flow_loss_J") > share * _at(real_gas, frequency, "loss_per_cycle_J")).all()
        assert (_at(real_gas, frequency, "loss_factor") > 0.01).all()


def test_thermal_part_of_the_loss_is_visible_at_0_25_Hz_and_negligible_from_1_Hz(real_gas):
    # The same thresholds on the gas's own loss, -closed integral (p1 dV1 + p2 dV2), over the same
    # pi F_a X. Measured: 3.5 % at 0.25 Hz, 0.89 % at 1 Hz, 0.22 % at 4 Hz.
    assert (_at(real_gas, 0.25, "thermal_loss_factor") >= 0.02).all()
    assert (_at(real_gas, 1.0, "thermal_loss_factor") <= 0.01).all()
    assert (_at(real_gas, 4.0, "thermal_loss_factor") <= 0.01).all()


def test_anelastic_loops_follow_the_real_gas_at_1_and_4_Hz(real_gas, strut_fmu):
    comparison = anelastic_comparison(real_gas, (1.0, 4.0), (0.010, 0.030), strut_fmu=strut_fmu)
    # Measured: the largest F_gas difference is 1.42-1.46 % of the real gas's peak-to-peak, nearly
    # all of it the series spring k1 = 3e3 N/m, which at 1-4 Hz (omega c / k1 = 5-21) acts as a
    # stiffness in parallel with the gas's about 1.0e5 N/m. Limit 2 %: a third above what is measured.
    assert len(comparison) == 4
    assert (comparison["max_dF_fraction"] < 0.02).all(), comparison.to_string()
    # Both models lose about the same per cycle there: the flow loss dominates both loops.
    np.testing.assert_allclose(comparison["loss_anelastic_J"], comparison["loss_real_J"], rtol=0.15)


def test_report_writes_its_table_figures_and_markdown(strut_fmu, tmp_path):
    import pandas as pd

    report, files = write_polytropic_report(tmp_path, frequencies=(0.25, 1.0), amplitudes=(0.010,),
                                            settle=SHORT_SETTLE, strut_fmu=strut_fmu)
    assert report == tmp_path / "polytropic_report.md"
    markdown = report.read_text()
    assert [p.name for p in files] == ["polytropic_exponents.csv", "polytropic_anelastic.csv",
                                       "polytropic_exponents.png", "polytropic_loops.png"]
    for path in files[2:]:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = pd.read_csv(files[0])
    assert list(table["frequency_Hz"]) == [0.25, 1.0]
    for n in table["n"]:
        assert f"| {n:.3f} |" in markdown
    assert "Every n within 1.45-1.70: **yes**" in markdown
    assert "| the gas alone (thermal damping) | yes" in markdown


def test_tabulated_isentropic_exponents_are_coolprops():
    # The report quotes nitrogen's real-gas isentropic exponent at the two rigs' charges, 293 K.
    from cosim.seed.polytropic import N2_ISENTROPIC_EXPONENT

    for p_static, value in N2_ISENTROPIC_EXPONENT.items():
        assert CP.PropsSI("isentropic_expansion_coefficient", "P", p_static, "T", 293.0, "Nitrogen") == \
            pytest.approx(value, abs=5e-4)
