"""The findings of ``demo --studies`` read from results tables: checked on small synthetic tables
whose answers are known in closed form (the studies themselves take minutes)."""

import math

import pandas as pd
import pytest

from cosim.seed import reproduce
from cosim.seed.report import render


def test_crossing_interpolates_linearly_or_in_log_x():
    assert reproduce.crossing([1.0, 3.0], [0.0, 2.0], 1.0, log_x=False) == pytest.approx(2.0)
    assert reproduce.crossing([1.0, 100.0], [0.0, 2.0], 1.0) == pytest.approx(10.0)  # geometric middle
    assert math.isnan(reproduce.crossing([1.0, 2.0], [0.0, 0.5], 1.0))


def _rows(**columns):
    frame = pd.DataFrame(columns)
    frame["status"] = "ok"
    return frame


def test_study_findings_take_the_raise_gain_and_crossing_road_by_road():
    ride = _rows(configuration=["height law"] * 2 + ["pressure law"] * 2 + ["passive soft"] * 2,
                 road_seed=[1, 2] * 3, ride_height_m=[0.030, 0.012, 0.025, 0.026, 0.002, -0.002])
    contrast = _rows(configuration=["damper hard", "Karnopp"] * 4, road_seed=[1, 1, 2, 2] * 2,
                     damper_contrast=[1.0] * 4 + [3.0] * 4, rms_a_body=[1.0, 0.9, 2.0, 1.8, 1.0, 0.5, 2.0, 1.0])
    tau = _rows(configuration=["spring stiff"] * 3 + ["spring soft"] * 3, tau_thermal=[0.1, 1.0, 10.0] * 2,
                natural_frequency_Hz=[1.4, 1.6, 2.0, 0.9, 1.0, 1.1])
    found = {f.id: f for f in reproduce.study_findings({"seed-ride-height": ride, "seed-karnopp-contrast": contrast,
                                                        "seed-step-tau": tau})}
    ride_height = found["study_ride_height"].values
    assert ride_height["raise_height_m"].median == pytest.approx(0.021)  # 28 and 14 mm above passive
    assert ride_height["share_height_reaching"] == 0.5 and ride_height["share_pressure_reaching"] == 1.0
    assert found["study_ride_height"].passed is True
    gains = found["study_karnopp_contrast"].values
    assert [g.median for g in gains["gains"]] == pytest.approx([0.1, 0.5])
    assert gains["contrast_for_seed_gain"] == pytest.approx(1.0 + 2.0 * (0.44 - 0.1) / 0.4)
    step = found["study_step_tau"].values
    assert step["tau_for_seed_fn_s"] == pytest.approx(math.sqrt(0.1 * 1.0))  # 1.5 Hz halfway, in log tau
    for finding in found.values():  # the report has words for each
        assert render(finding).title != finding.id


def test_the_quarter_car_runs_the_same_four_settings_on_the_same_road(fmu_dir):
    finding = reproduce.quarter_car_findings(fmu_dir, n=1, jobs=1)[0]
    values = finding.values
    assert finding.diagnostics["failed_runs"] == []
    for key in ("off_off", "on_off", "off_on", "off_karnopp"):
        sdof, car = values[f"rms_sdof_{key}"], values[f"rms_quarter_car_{key}"]
        assert sdof.n == car.n == 1 and math.isfinite(car.median) and car.median != sdof.median
    # The stiff spring shakes the body harder in either set-up.
    assert values["rms_quarter_car_on_off"].median > values["rms_quarter_car_off_off"].median


def test_the_soft_table_study_finds_the_contrast_the_seeds_gain_needs_or_says_none():
    rows = []
    # gain 1 - karnopp/hard: 0.1 at soft x1, 0.3 at x0.5, 0.6 at x0.25 on the diagonal; off it 0.2
    for c, r, gain in [(1.0, 1.0, 0.1), (0.5, 0.5, 0.3), (0.25, 0.25, 0.6), (1.0, 0.25, 0.2)]:
        for seed in (1, 2):
            rows += [("damper hard", seed, c, r, 1.0), ("Karnopp", seed, c, r, 1.0 - gain)]
    table = _rows(configuration=[x[0] for x in rows], road_seed=[x[1] for x in rows],
                  damper_scale_soft_compression=[x[2] for x in rows], damper_scale_soft_rebound=[x[3] for x in rows],
                  rms_a_body=[x[4] for x in rows])
    finding = reproduce.study_findings({"seed-karnopp-soft": table})[0]
    v = finding.values
    assert v["diagonal_contrasts"] == [1.0, 2.0, 4.0]
    assert v["contrast_for_seed_gain"] == pytest.approx(2.0 + 2.0 * (0.44 - 0.3) / 0.3)  # between 2 and 4
    assert v["largest_gain"] == pytest.approx(0.6) and v["largest_gain_at"] == (0.25, 0.25)
    assert "contrast of 2.93" in render(finding).ours
    weak = table.assign(rms_a_body=[1.0 if conf == "damper hard" else 0.9 for conf in table["configuration"]])
    words = render(reproduce.study_findings({"seed-karnopp-soft": weak})[0]).ours
    assert "is not reached at any contrast tried" in words
