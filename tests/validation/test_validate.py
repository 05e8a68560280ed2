"""``strut-cosim validate``: the tube and statistics, the case discovery, the reports, and that it
tells a wrong model from a right one on a noisy trace."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim import cli
from cosim.validation import validate
from cosim.harness.traces import load_trace, write_trace

REFERENCE = Path(__file__).resolve().parents[2] / "reference_data"
STEP_CASE = REFERENCE / "cases" / "step-30_spring-off_damper-on.csv.gz"


# -- the criteria, on constructed signals ---------------------------------------------------------
def test_tube_has_a_value_floor_a_relative_width_and_a_time_tolerance():
    t = np.arange(0.0, 1.0, 0.001)
    step = np.where(t >= 0.5, 1000.0, 0.0)
    lower, upper = validate.tube_bounds(t, step, abs_tol=10.0, rel_tol=0.01, time_tol=0.0)
    assert lower[0] == -10.0 and upper[0] == 10.0          # the floor where the value is 0
    assert lower[-1] == 990.0 and upper[-1] == 1010.0      # 1 % of 1000 is more than the floor
    early = np.where(t >= 0.498, 1000.0, 0.0)              # the same edge, 2 ms early
    assert validate.check_signal("c", "F", t, step, early, {"abs": 10.0, "rel": 0.01})[0].value > 0.0
    checks = validate.check_signal("c", "F", t, step, early, {"abs": 10.0, "rel": 0.01, "time": 0.002})
    assert checks[0].passed and checks[0].value == 0.0
    late = np.where(t >= 0.504, 1000.0, 0.0)               # 4 ms late: outside a 2 ms time tolerance
    failed = validate.check_signal("c", "F", t, step, late, {"abs": 10.0, "rel": 0.01, "time": 0.002})[0]
    assert not failed.passed and failed.value == pytest.approx(100.0 * 2 / len(t)) and "t = 0.502" in failed.detail


def test_outside_max_allows_a_fraction_of_samples():
    t = np.arange(1000) * 0.01
    m = np.sin(t)
    s = m.copy()
    s[:5] += 1.0  # 0.5 % of the samples off
    assert not validate.check_signal("c", "x", t, m, s, {"abs": 0.01})[0].passed
    assert validate.check_signal("c", "x", t, m, s, {"abs": 0.01, "outside_max": 1.0})[0].passed


def test_statistics_criteria_use_the_metrics_definitions():
    t = np.arange(2000) * 0.001
    m = 3.0 + np.sin(2 * np.pi * 2 * t)
    checks = {c.metric: c for c in validate.check_signal(
        "c", "F", t, m, 1.1 * m, {"rms_ratio": [0.95, 1.05], "nrmse_max": 0.2, "correlation_min": 0.99})}
    assert checks["rms ratio"].value == pytest.approx(1.1) and not checks["rms ratio"].passed
    assert checks["nrmse"].value == pytest.approx(0.1) and checks["nrmse"].passed
    assert checks["correlation"].value == pytest.approx(1.0) and checks["correlation"].passed


@pytest.mark.parametrize("tolerances, message", [
    ({"signal": {}}, r"unknown key\(s\) \['signal'\] in 'tolerances'"),
    ({"signals": {}}, "must name at least one signal"),
    ({"signals": {"F": {"abs": 1.0, "relative": 0.1}}}, r"tolerances.signals.F: unknown key\(s\) \['relative'\]"),
    ({"signals": {"F": {"abs": -1.0}}}, r"abs = -1.0 must be a finite number >= 0"),
    ({"signals": {"F": {"time": 0.01}}}, "no criterion"),
    ({"signals": {"F": {"abs": 1.0, "window": [2.0, 1.0]}}}, "must have start < end"),
    ({"signals": {"F": {"rms_ratio": [1.1, 0.9]}}}, "must be \\[low, high\\]"),
    ({"signals": {"F": {"abs": "ten"}}}, "abs = 'ten' must be a finite number"),
])
def test_bad_tolerances_are_refused_with_file_key_and_value(tolerances, message):
    with pytest.raises(ValueError, match=message) as info:
        validate.parse_tolerances(tolerances, "case.json", ["F"])
    assert "case.json" in str(info.value)


def test_exit_code_counts_failing_cases_capped_at_100():
    bad = [validate.CaseResult(f"c{i}", "x.csv", error="E") for i in range(150)]
    good = validate.CaseResult("ok", "x.csv", checks=[validate.Check("ok", "F", "nrmse", 0.0, "<= 1", True)])
    assert validate.exit_code(bad[:3] + [good]) == 3
    assert validate.exit_code(bad) == 100
    assert not validate.CaseResult("empty", "x.csv").passed  # a case that checked nothing does not pass


# -- on the FMUs ------------------------------------------------------------------------------------
def _synthetic_measured(tmp_path: Path, name: str, force_gain: float, seed: int) -> Path:
    """A "measured" trace: the reference inputs, and outputs with sensor noise and a force gain error.
    No tolerances in the sidecar: the validator's measured-data defaults apply."""
    trace = load_trace(STEP_CASE)
    frame = trace.frame.copy()
    rng = np.random.default_rng(seed)
    n = len(frame)
    frame["F"] = frame["F"] * (1.0 + force_gain) + rng.normal(0.0, 100.0, n)       # load cell, 100 N noise
    frame["x"] = frame["x"] + rng.normal(0.0, 2e-4, n)                             # potentiometer, 0.2 mm
    frame["a_body"] = frame["a_body"] + rng.normal(0.0, 0.05, n)                   # accelerometer
    frame["p1"] = frame["p1"] + rng.normal(0.0, 2e4, n)                            # 0.2 bar
    frame = frame.drop(columns=["p2"])
    sidecar = {"provenance": {"kind": "generated", "note": f"synthetic measured trace: reference outputs with "
                              f"noise and a force gain error of {force_gain:+.0%}"},
               "rig": {"mode": "sdof", "h": 0.001, "preset": trace.sidecar["rig"]["preset"]},
               "description": "validator self-test"}
    return write_trace(tmp_path / f"{name}.csv", frame, sidecar)


def test_validator_fails_a_10_percent_force_error_and_passes_a_1_percent_one(tmp_path, fmu_dir):
    folder = tmp_path / "measured"
    _synthetic_measured(folder, "gain_plus_10_percent", 0.10, seed=1)
    _synthetic_measured(folder, "gain_plus_1_percent", 0.01, seed=2)
    out = tmp_path / "report"
    code = cli.main(["validate", str(folder), "--out", str(out), "--fmu-dir", str(fmu_dir), "--quiet"])
    assert code == 1  # one failing case
    results = {r.name: r for r in validate.validate_folder(folder, fmu_dir, tmp_path / "again")[0]}
    bad, good = results["gain_plus_10_percent"], results["gain_plus_1_percent"]
    assert good.passed, validate.format_table([good])
    assert not bad.passed
    assert {c.signal for c in bad.failed_checks} == {"F"}  # only the force is wrong
    tube = next(c for c in bad.checks if c.signal == "F" and c.metric.startswith("outside"))
    assert tube.value > 50.0  # most samples leave a 5 % tube when the gain is 10 % off
    # The failing case's results and overlay are written for a look; the passing one's are not.
    assert (out / "runs" / "gain_plus_10_percent_sim.csv").exists()
    assert (out / "runs" / "gain_plus_10_percent.png").exists()
    assert not (out / "runs" / "gain_plus_1_percent_sim.csv").exists()
    suite = ET.parse(out / "junit.xml").getroot()
    assert suite.get("tests") == "2" and suite.get("failures") == "1"
    failed = [c for c in suite.iter("testcase") if c.find("failure") is not None]
    assert [c.get("name") for c in failed] == ["gain_plus_10_percent"] and "F outside tube" in \
        failed[0].find("failure").get("message")
    text = (out / "validation.md").read_text()
    assert "2 cases, 1 pass, 1 fail" in text and "| gain_plus_10_percent | **FAIL** |" in text


def test_committed_reference_replays_within_its_tolerances_and_a_1_percent_force_change_does_not(tmp_path,
                                                                                                  fmu_dir):
    result = validate.validate_case(STEP_CASE, fmu_dir)
    assert result.passed, validate.format_table([result])
    assert {c.signal for c in result.checks} == {"x", "a_body", "F", "p1", "p2"}
    # The regression tolerances are there to catch a physics change: scale the reference force by 1 %.
    folder = tmp_path / "changed"
    folder.mkdir()
    trace = load_trace(STEP_CASE)
    frame = trace.frame.copy()
    frame["F"] *= 1.01
    sidecar = {k: v for k, v in trace.sidecar.items() if k != "format"}
    write_trace(folder / "step.csv", frame, sidecar)
    changed = validate.validate_case(folder / "step.csv", fmu_dir)
    assert not changed.passed and {c.signal for c in changed.failed_checks} == {"F"}


def test_a_bad_trace_is_a_failing_case_and_the_others_still_run(tmp_path, fmu_dir):
    folder = tmp_path / "mixed"
    folder.mkdir()
    shutil.copy(STEP_CASE, folder / "good.csv.gz")
    shutil.copy(STEP_CASE.with_name(STEP_CASE.name.replace(".csv.gz", ".json")), folder / "good.json")
    (folder / "broken.csv").write_text("time,z_road,F\n0,0,1\n0.001,nan,2\n")
    (folder / "broken.json").write_text(json.dumps({"rig": {"mode": "sdof"}}))
    (folder / "index.csv").write_text("file,what\na,b\n")  # no sidecar: not a case
    results, found = validate.validate_folder(folder, fmu_dir, tmp_path / "out")
    by_name = {r.name: r for r in results}
    assert by_name["good"].passed
    assert by_name["broken"].error is not None and "broken.csv" in by_name["broken"].error \
        and "line 3" in by_name["broken"].error
    assert found.skipped == [(folder / "index.csv", "no sidecar, not a case")]
    assert validate.exit_code(results) == 1


def test_a_run_that_stops_early_fails_its_case_and_keeps_its_results(tmp_path, fmu_dir):
    t = np.arange(0.0, 1.0, 0.001)
    z = np.where(t > 0.2, -0.5, 0.0)  # the actuator drops 0.5 m: the strut leaves its stroke
    frame = pd.DataFrame({"time": t, "z_road": z, "F": np.full_like(t, 31000.0)})
    write_trace(tmp_path / "drop.csv", frame, {"rig": {"mode": "sdof"}, "tolerances": {"signals": {"F": {"abs": 1e9}}}})
    result = validate.validate_case(tmp_path / "drop.csv", fmu_dir, out=tmp_path / "out")
    run = next(c for c in result.checks if c.signal == "run")
    assert not run.passed and 0.2 <= run.value < 1.0 and "stroke" in run.detail
    assert any(f.endswith("drop_sim.csv") for f in result.files)


def test_tolerances_naming_a_channel_the_trace_lacks_are_refused(tmp_path, fmu_dir):
    t = np.arange(0.0, 0.1, 0.001)
    write_trace(tmp_path / "t.csv", pd.DataFrame({"time": t, "z_road": 0 * t, "F": 0 * t + 3e4}),
                {"rig": {"mode": "sdof"}, "tolerances": {"signals": {"a_body": {"abs": 1.0}}}})
    result = validate.validate_case(tmp_path / "t.csv", fmu_dir)
    assert result.error is not None and "a_body" in result.error and "t.csv" in result.error


def test_no_cases_is_an_error_not_a_pass(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert cli.main(["validate", str(tmp_path / "empty"), "--quiet"]) == 1
    assert "no cases in" in capsys.readouterr().err


def test_measured_channels_without_criteria_are_listed_as_not_compared(tmp_path, fmu_dir):
    t = np.arange(0.0, 0.1, 0.001)
    write_trace(tmp_path / "t.csv", pd.DataFrame({"time": t, "z_road": 0 * t, "F": 0 * t + 31262.0, "Q1": 0 * t,
                                                  "F_actuator": 0 * t}),
                {"rig": {"mode": "sdof"}, "tolerances": {"signals": {"F": {"abs": 500.0}}}})
    result = validate.validate_case(tmp_path / "t.csv", fmu_dir)
    assert result.error is None and {c.signal for c in result.checks} == {"F"}
    assert "Q1: no criteria for it" in result.skipped and "F_actuator: not simulated in sdof mode" in result.skipped
