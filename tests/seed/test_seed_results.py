"""The seed's reported results, reproduced with default parameters: one test per result,
on the same runs ``strut-cosim demo`` reports. The bounds are written out here, not imported, so a
change of the report's criteria cannot make these pass. Where the model does not reproduce a
result, the test is a strict xfail whose reason says why (and the report says the same)."""

from __future__ import annotations

import math

import pytest

from cosim.seed import reproduce
from cosim.seed.realisations import Spread


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return tmp_path_factory.mktemp("seed_runs")


def _by_id(findings):
    return {f.id: f for f in findings}


@pytest.fixture(scope="module")
def steps(runs, fmu_dir):
    return _by_id(reproduce.step_findings(runs, fmu_dir=fmu_dir, fmt="parquet"))


@pytest.fixture(scope="module")
def belgian(runs, fmu_dir):
    return _by_id(reproduce.belgian_findings(runs, fmu_dir=fmu_dir, fmt="parquet"))


@pytest.fixture(scope="module")
def sweep(runs, fmu_dir):
    return _by_id(reproduce.sweep_findings(runs, fmu_dir=fmu_dir, fmt="parquet"))


@pytest.fixture(scope="module")
def polytropic(runs, fmu_dir):
    return _by_id(reproduce.polytropic_findings(runs, fmu_dir=fmu_dir))


def test_step_natural_frequency_spring_off_within_0_9_to_1_3_Hz(steps):
    assert 0.9 <= steps["step_fn_spring_off"].values["natural_frequency_Hz"] <= 1.3


def test_step_natural_frequency_spring_on_within_1_35_to_2_1_Hz_near_adiabatic(steps):
    finding = steps["step_fn_spring_on"]
    values, diagnostics = finding.values, finding.diagnostics
    assert 1.35 <= values["natural_frequency_Hz"] <= 2.1
    assert finding.passed is True
    # The explanation of the seed's 1.5 Hz, checked: the model sits at its adiabatic end, and a
    # near-isothermal gas would bring it to the isothermal end, where the seed's number lies.
    middle = 0.5 * (diagnostics["linearised_isothermal_Hz"] + diagnostics["linearised_adiabatic_Hz"])
    assert values["natural_frequency_Hz"] > middle
    near_isothermal = diagnostics["near_isothermal_natural_frequency_Hz"]
    assert near_isothermal == pytest.approx(diagnostics["linearised_isothermal_Hz"], rel=0.05)
    assert abs(near_isothermal - 1.5) < 0.15


def test_linearised_band_matches_the_coolprop_numbers_of_the_design_card():
    # docs/model.md, section 4 (CoolProp): spring on 1.55-1.94 Hz, spring off 0.94-1.18 Hz.
    assert reproduce.linearised_frequency("on", "isothermal") == pytest.approx(1.55, abs=0.01)
    assert reproduce.linearised_frequency("on", "isentropic") == pytest.approx(1.94, abs=0.01)
    assert reproduce.linearised_frequency("off", "isothermal") == pytest.approx(0.94, abs=0.01)
    assert reproduce.linearised_frequency("off", "isentropic") == pytest.approx(1.18, abs=0.01)


def test_step_damper_off_is_underdamped(steps):
    values = steps["step_damper_off_underdamped"].values
    assert values["zeta_spring_off"] < 1.0 and values["zeta_spring_on"] < 1.0
    assert values["extrema_spring_off"] >= 2 and values["extrema_spring_on"] >= 2  # it oscillates


def test_step_damper_on_settles_within_one_cycle(steps):
    values = steps["step_damper_on_one_cycle"].values
    for spring in ("off", "on"):
        assert values[f"second_overshoot_spring_{spring}_damper_on"] <= 0.05
    # ... where the undamped strut still rings after a cycle (the stiff spring by far the most).
    assert values["second_overshoot_spring_on_damper_off"] > 0.2


def test_the_seed_measurements_support_the_roughness_coefficient_per_rad_per_m(belgian):
    finding = belgian["belgian_roughness_unit"]
    values = finding.values
    # The seed's four RMS body accelerations (sections 4.6.2, 5.3.2), the 0.72 and 1.36 runs damper soft.
    seed = {"off_off": 0.72, "on_off": 1.36, "off_on": 1.48, "off_karnopp": 0.83}
    for unit in ("cycles", "rad"):
        medians = {k: values[f"rms_{unit}_{k}"].median for k in seed}
        assert values[f"log_distance_{unit}"] == pytest.approx(reproduce.log_distance(medians, seed))
        assert all(values[f"rms_{unit}_{k}"].n == 8 for k in seed)
    assert values["log_distance_rad"] < 0.3 < 0.6 < values["log_distance_cycles"]
    assert values["supported_unit"] == values["default_unit"] == "rad/m"
    # Per rad/m the road has 2 pi less power, so about sqrt(2 pi) less acceleration for a near-linear strut.
    ratio = values["rms_cycles_off_off"].median / values["rms_rad_off_off"].median
    assert 1.5 < ratio < math.sqrt(2 * math.pi) * 1.1
    assert finding.passed is True


def test_log_distance_is_the_rms_log_ratio():
    assert reproduce.log_distance({"a": 2.0, "b": 0.5}, {"a": 1.0, "b": 1.0}) == pytest.approx(math.log(2.0))
    assert reproduce.log_distance({"a": 1.0}, {"a": 1.0}) == 0.0


def test_a_spread_is_the_median_and_range_and_reads_as_its_median():
    spread = Spread.of([3.0, 1.0, 2.0, float("nan"), 10.0])
    assert (spread.median, spread.low, spread.high, spread.n) == (2.5, 1.0, 10.0, 4)
    assert float(spread) == 2.5
    assert reproduce.Criterion("band", ("s",), high=3.0).holds({"s": spread})
    assert Spread.of([]).n == 0


def test_belgian_paving_spring_soft_is_smoother_than_stiff_with_damper_soft(belgian):
    values = belgian["belgian_spring_improvement"].values
    assert values["rms_spring_off"].high < values["rms_spring_on"].low  # on every road, not just the median
    gain = values["improvement"]
    assert gain.n == 8 and gain.low <= gain.median <= gain.high
    # The seed's 47 %, as a band it is not judged by: the model gives about as much on this reading.
    assert 0.35 < gain.median < 0.6


def test_belgian_paving_karnopp_is_smoother_than_damper_hard_with_spring_soft(belgian):
    finding = belgian["belgian_karnopp_improvement"]
    values, diagnostics = finding.values, finding.diagnostics
    assert values["rms_karnopp"].high < values["rms_damper_on"].low
    # The report's reasons for 15 % rather than 44 %, checked: the valve delay costs the law, and the
    # illustrative soft damper bounds what switching to it can give.
    assert diagnostics["rms_karnopp_instant_valves"].median < values["rms_karnopp"].median
    assert diagnostics["rms_damper_off"].median < values["rms_damper_on"].median
    assert values["improvement"].median < 0.44


@pytest.mark.xfail(strict=True, reason=(
    "two of four miss by a spectral line or two (0.061 Hz apart): spring off, damper on peaks at 0.98 Hz "
    "(damping moves a base-excited system's transmissibility peak below its natural frequency, 1.09 Hz in the "
    "step) and spring on, damper on at 2.01 Hz; the default hard damper tables are illustrative (the seed's are "
    "lost). The damper-off configurations peak at 1.16 and 1.83 Hz."))
def test_sweep_every_passive_configuration_resonates_between_1_and_2_Hz(sweep):
    values = sweep["sweep_resonance_band"].values
    assert all(1.0 <= values[f"resonance_{s}_{d}_Hz"] <= 2.0 for s in ("off", "on") for d in ("off", "on"))


def test_sweep_spring_off_damper_off_isolates_best_above_resonance(sweep):
    values = sweep["sweep_best_isolation"].values
    best = values["isolation_off_off"]
    assert all(best < values[f"isolation_{s}_{d}"] for s, d in (("on", "off"), ("off", "on"), ("on", "on")))


def test_sweep_spring_on_damper_off_resonates_hardest(sweep):
    values = sweep["sweep_spring_on_damper_off_abort"].values
    assert values["resonance_magnitude"] > 3.0 and values["peak_abs_x_m"] > 0.08


@pytest.mark.xfail(strict=True, reason=(
    "about 11 mm, not 20, for both laws (the median of 8 roads x both valve start states) on the road read per "
    "rad/m: the valve's 70-170 ms delay lets oil flow back when the road has swung the pressures round, the weakness "
    "the seed itself names for rapidly fluctuating pressure (section 4.6.4); with valves that switch at once both "
    "laws raise it by 20 mm or more (tested below); on the rougher road read per cycle/m the height law reached "
    "24 mm on road 0"))
@pytest.mark.parametrize("law", ["ride_height_raise", "ride_height_raise_pressure"])
def test_ride_height_raises_the_body_by_20_mm_within_20_s(belgian, law):
    assert belgian[law].values["raise_m"].median >= 0.020


@pytest.mark.parametrize("law", ["ride_height_raise", "ride_height_raise_pressure"])
def test_ride_height_law_does_raise_the_body(belgian, law):
    # What does hold: the strut stands higher than on the passive run on every road and start state.
    finding = belgian[law]
    values = finding.values
    assert values["raise_m"].n == 16 and values["raise_m"].low > 0.0
    assert values["raise_start_0_m"].n == values["raise_start_1_m"].n == 8
    # The report's reason, checked: with valves that switch at once the same law gets there.
    assert finding.diagnostics["raise_instant_valves_m"].median >= 0.020


def test_polytropic_exponent_lies_within_1_45_to_1_70(polytropic):
    values = polytropic["polytropic_exponent_range"].values
    assert 1.45 <= values["n_min"] <= values["n_max"] <= 1.70
    assert all(1.45 <= n <= 1.70 for n in values["n_characterisation"])


def test_thermal_hysteresis_visible_at_0_25_Hz_and_negligible_from_1_Hz(polytropic):
    values = polytropic["thermal_hysteresis"].values
    assert values["thermal_loss_factor_0.25Hz_min"] >= 0.02
    assert values["thermal_loss_factor_high_max"] <= 0.01


def test_anelastic_loops_follow_the_real_gas_at_1_to_4_Hz(polytropic):
    assert polytropic["anelastic_match"].values["max_dF_fraction_fast"] < 0.02


def test_the_verdicts_are_the_criteria_applied_to_the_numbers(steps, belgian, sweep):
    # What the report prints as pass or FAIL: this model's verdicts, read from the findings.
    findings = {**steps, **belgian, **sweep}
    assert {i: f.passed for i, f in findings.items()} == {
        "step_fn_spring_off": True, "step_fn_spring_on": True, "step_damper_off_underdamped": True,
        "step_damper_on_one_cycle": True, "belgian_spring_improvement": True, "belgian_karnopp_improvement": True,
        "sweep_resonance_band": False, "sweep_best_isolation": True, "sweep_spring_on_damper_off_abort": None,
        "ride_height_raise": False, "ride_height_raise_pressure": False, "belgian_roughness_unit": True}
    for finding in findings.values():
        assert finding.passed == (all(c.holds(finding.values) for c in finding.criteria) if finding.criteria
                                  else None)


def test_a_criterion_judges_a_band_a_direction_or_the_lowest():
    values = {"a": 1.0, "b": 2.0, "c": float("nan")}
    assert reproduce.Criterion("band", ("a", "b"), 1.0, 2.0).holds(values)
    assert not reproduce.Criterion("band", ("a", "b"), high=1.5).holds(values)
    assert not reproduce.Criterion("band", ("c",), low=0.0).holds(values)  # NaN is never within a band
    assert reproduce.Criterion("direction", ("a", "b")).holds(values)
    assert not reproduce.Criterion("direction", ("b", "a")).holds(values)
    assert reproduce.Criterion("lowest", ("a", "b", "c")).holds(values)
    assert not reproduce.Criterion("lowest", ("b", "a")).holds(values)
    with pytest.raises(ValueError, match="judges = 'ratio'"):
        reproduce.Criterion("ratio", ("a",))
