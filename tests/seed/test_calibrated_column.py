"""The report's seed-calibrated column: each number marked fitted or prediction, from the
committed summary, and no column when there is none."""

import json

from cosim.seed import calibrated
from cosim.seed.report import write_report
from cosim.seed.reproduce import Finding

SUMMARY = {
    "success": True, "message": "ok", "fitted_on": ["belgian_rms_spring_off_damper_on", "step_fn_spring_on"],
    "targets": [{"name": "belgian_rms_spring_off_damper_on", "metric": "rms_a_body", "over": None,
                 "model_after": 0.731},
                {"name": "step_fn_spring_on", "metric": "f_n", "over": None, "model_after": 1.83}],
    "held_out": [{"name": "belgian_karnopp_improvement", "metric": "rms_a_body", "over": "belgian_soft_hard",
                  "model_calibrated": 0.62},
                 {"name": "ride_height_raise", "metric": "ride_height_rise", "over": None,
                  "model_calibrated": 0.0184}],
}


def test_cells_say_fitted_or_prediction():
    assert calibrated.cell("step_fn_spring_on", SUMMARY) == "1.83 Hz (**fitted**)"
    assert calibrated.cell("belgian_karnopp_improvement", SUMMARY) == "38 % better (**prediction**)"
    assert calibrated.cell("ride_height_raise", SUMMARY) == "18.4 mm (**prediction**)"
    assert calibrated.cell("belgian_roughness_unit", SUMMARY) == "soft/soft 0.73 m/s^2 (**fitted**)"
    assert calibrated.cell("cpu_time", SUMMARY) == ""
    assert calibrated.cell("step_fn_spring_on", None) == ""


def test_the_report_gets_the_column_beside_the_defaults(tmp_path, monkeypatch):
    path = tmp_path / "summary.json"
    path.write_text(json.dumps(SUMMARY))
    monkeypatch.setattr(calibrated, "SUMMARY", path)
    finding = Finding("cpu_time", {"speed": 2.0}, diagnostics={"seed_speed_min": 0.01, "seed_speed_max": 0.03,
                                                               "runs": 1})
    text = write_report(tmp_path / "report.md", [finding], [], 1.0).read_text()
    assert "| result | seed | this model (defaults) | seed-calibrated (fitted on: 4 Belgian RMS, 2 step f_n) |" in text
    table = text.split("## Notes and figures")[0]  # the results table, not the notes' tables
    rows = [line for line in table.splitlines() if line.startswith("| ") and not line.startswith("| result")]
    assert rows and all(row.count(" | ") == 5 for row in rows)  # six cells
    monkeypatch.setattr(calibrated, "SUMMARY", tmp_path / "none.json")
    text = write_report(tmp_path / "report.md", [finding], [], 1.0).read_text()
    assert "seed-calibrated" not in text and "| result | seed | this model | criterion | verdict |" in text


def test_the_ride_height_section_lists_the_four_laws_from_the_committed_results(tmp_path):
    from cosim.seed import trapped_oil

    rise = {"median": 0.0123, "low": 0.004, "high": 0.02, "n": 16}
    path = tmp_path / "laws.json"
    path.write_text(json.dumps({"default delays": {law: {"rise_m": rise} for law in trapped_oil.LAWS}}))
    lines = trapped_oil.report_lines(path)
    assert lines[0] == "### Ride height: four laws over the same 16 runs"
    rows = [line for line in lines if line.startswith("| ") and "law" in line and "12.3 (4.0-20.0), 16 runs" in line]
    assert len(rows) == len(trapped_oil.LAWS)
    assert trapped_oil.report_lines(tmp_path / "none.json") == []
