"""The vehicle studies: the Wk filter at the study's sample rate against ISO 2631-1, the ride metrics
against closed forms on a sine, the lane change's path and steer, the summary's logic, one short run
of each kind on the real system, and the docs' section as the committed results rendered."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from cosim.analysis.metrics import wk_analog_response, wk_weighted
from cosim.inputs.manoeuvres import (ISO3888_OFFSET, ISO3888_SECTIONS, LaneChangePath, SingleTrack,
                                     inverse_steer, iso3888_lane_widths, path_steer)
from cosim.studies import vehicle
from cosim.studies.vehicle import CaseResult, HandlingCase, RideCase

ROOT = Path(__file__).resolve().parents[2]
FS = 1000.0  # the system's step, 1 ms: the rate the ride metrics filter at
# ISO 2631-1:1997 Table 3, Wk x 1000 at 1, 4, 8 and 16 Hz
WK_ISO = {1.0: 482.0, 4.0: 967.0, 8.0: 1036.0, 16.0: 768.0}


# -- the Wk weighting and the ride metrics -----------------------------------------------------------
@pytest.mark.parametrize("f", sorted(WK_ISO))
def test_the_digital_wk_at_the_study_rate_gives_the_iso_table_gain_on_a_sine(f):
    t = np.arange(int(20 * FS)) / FS
    out = wk_weighted(np.sin(2 * np.pi * f * t), FS)[int(10 * FS):]  # past the 0.4 Hz high-pass's start
    gain = math.sqrt(2.0) * np.sqrt(np.mean(out ** 2))
    assert 1000.0 * gain == pytest.approx(WK_ISO[f], abs=1.0 + 3e-3 * WK_ISO[f])  # table resolution + 0.3 %


def _channels(t, a_seat, **extra):
    zero = np.zeros_like(t)
    channels = {"vehicle.a_seat": a_seat, "vehicle.theta_rate": zero, "vehicle.phi_rate": zero}
    channels.update({f"vehicle.{q}_{c}": zero for q in ("x", "F_tyre") for c in vehicle.CORNERS})
    channels.update({f"vehicle.F_tyre_{c}": zero + 3.0e4 for c in vehicle.CORNERS})
    channels.update(extra)
    return channels


def test_ride_metrics_of_a_sine_are_the_closed_forms():
    f, amplitude, duration = 4.0, 1.5, 30.0
    t = np.arange(int(duration * FS) + 1) / FS
    roll = 0.02 * np.cos(2 * np.pi * 1.3 * t)
    m = vehicle.ride_metrics(t, _channels(t, amplitude * np.sin(2 * np.pi * f * t), **{"vehicle.phi_rate": roll}),
                             lead_in=10.0)
    weighted = amplitude * abs(wk_analog_response(f))
    assert m["a_w"] == pytest.approx(weighted / math.sqrt(2.0), rel=3e-3)
    assert m["duration"] == pytest.approx(duration - 10.0)
    # VDV of a sine of amplitude A over T: (3/8 A^4 T)^(1/4)
    assert m["vdv"] == pytest.approx((3.0 / 8.0 * weighted ** 4 * (duration - 10.0)) ** 0.25, rel=3e-3)
    assert m["roll_rate_rms"] == pytest.approx(0.02 / math.sqrt(2.0), rel=1e-3)
    assert m["pitch_rate_rms"] == 0.0 and m["lift_off"] is False


# -- the lane change ----------------------------------------------------------------------------------
def test_the_lane_change_path_has_the_iso_3888_1_layout_and_smooth_joins():
    path = LaneChangePath()
    edges = np.cumsum((0.0, *ISO3888_SECTIONS))
    assert path.length == pytest.approx(125.0)
    # each cycloid's arc, integrated finely, against the 5 cm trapezoid the path uses
    fine = np.linspace(0.0, path.length, 2_000_001)
    ds = np.sqrt(1.0 + path.shape(fine)[1] ** 2)
    assert path.arc_length == pytest.approx(np.sum(0.5 * (ds[1:] + ds[:-1]) * np.diff(fine)), rel=1e-7)
    assert path.length < path.arc_length < path.length + 1.0
    y, slope, second = path.shape(np.array([0.0, edges[1], edges[2], 57.5, edges[3], edges[4], edges[6]]))
    np.testing.assert_allclose(y, [0.0, 0.0, ISO3888_OFFSET, ISO3888_OFFSET, ISO3888_OFFSET, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(slope, 0.0, atol=1e-12)
    np.testing.assert_allclose(second, 0.0, atol=1e-12)  # no curvature step where the lanes meet
    x = np.linspace(0.0, path.length, 250001)
    y, slope, second = path.shape(x)
    assert np.max(np.abs(np.diff(slope))) < 1e-4 and np.max(np.abs(np.diff(second))) < 1e-5  # continuous
    assert np.max(y) == pytest.approx(ISO3888_OFFSET) and np.min(y) == pytest.approx(0.0)
    # the peak second derivative of a cycloid of height A over L is 2 pi A / L^2: 30 m out, 25 m back
    for section in (1, 3):
        inside = (x > edges[section]) & (x < edges[section + 1])
        assert np.max(np.abs(second[inside])) == pytest.approx(
            2 * np.pi * ISO3888_OFFSET / ISO3888_SECTIONS[section] ** 2, rel=1e-6)
    assert iso3888_lane_widths(2.5) == pytest.approx((3.0, 3.5, 3.5))
    margin = path.gate_margin([7.0, 30.0, 57.5, 82.5, 110.0, 200.0], 2.5)
    np.testing.assert_allclose(margin, [0.25, np.inf, 0.5, np.inf, 0.5, np.inf])


def test_the_lane_change_refuses_a_wrong_layout():
    with pytest.raises(ValueError, match="six section lengths"):
        LaneChangePath(sections=(15.0, 30.0))
    with pytest.raises(ValueError, match="section 2 length"):
        LaneChangePath(sections=(15.0, -30.0, 25.0, 25.0, 15.0, 15.0))


def _forward(model: SingleTrack, speed, t, steer):
    """The linear single-track model driven by a steer: lateral acceleration, lateral velocity, yaw rate."""
    m, iz, a, b, cf, cr = model.mass, model.yaw_inertia, model.a, model.b, model.c_front, model.c_rear
    A = [[-(cf + cr) / (m * speed), -(a * cf - b * cr) / (m * speed) - speed],
         [-(a * cf - b * cr) / (iz * speed), -(a * a * cf + b * b * cr) / (iz * speed)]]
    B = [[cf / m], [a * cf / iz]]
    C = [[A[0][0], A[0][1] + speed], [1.0, 0.0], [0.0, 1.0]]
    _, out, _ = signal.lsim((A, B, C, [[cf / m], [0.0], [0.0]]), steer, t)
    return out.T


@pytest.mark.parametrize("speed_kmh", [30.0, 50.0])
def test_the_steer_takes_the_single_track_model_along_the_centre_line(speed_kmh):
    speed = speed_kmh / 3.6
    model = vehicle.single_track()
    path = LaneChangePath()
    steer = path_steer(path, model, speed, path.arc_length / speed)
    t = np.arange(len(steer.z)) * steer.dt
    a_y, v_y, r = _forward(model, speed, t, steer.z)
    _, kappa = path.at_distance(speed * t)
    assert np.max(np.abs(a_y - speed ** 2 * kappa)) < 1e-3 * np.max(speed ** 2 * kappa)
    deviation = vehicle.path_deviation(t, a_y, r, speed, path)
    assert deviation < 0.01  # metres off the line, over 125 m with a 3.5 m offset
    x, offset = vehicle.path_offsets(t, a_y, r, speed, path)
    assert x[-1] == pytest.approx(path.length, abs=0.05)
    assert np.all(np.abs(offset) <= path.gate_margin(x, vehicle.VEHICLE_WIDTH))
    # straight before the first change, to the left first, straight at the end
    assert np.max(np.abs(steer.z[t < ISO3888_SECTIONS[0] / speed - 0.2])) < 1e-9
    assert steer.z[np.argmax(np.abs(steer.z) > 0.1 * np.max(np.abs(steer.z)))] > 0.0
    assert abs(steer.z[-1]) < 5e-3 * np.max(np.abs(steer.z))  # the zero dynamics settling


def test_the_inverse_steer_of_a_neutral_vehicle_in_a_steady_turn_is_the_ackermann_angle():
    model = vehicle.single_track()  # equal axle loads and tyres: neutral steer
    speed, radius = 12.0, 80.0
    t = np.arange(20001) * 1e-3
    steer = inverse_steer(model, speed, t, np.full_like(t, speed ** 2 / radius))
    assert steer[-1] == pytest.approx((model.a + model.b) / radius, rel=1e-6)


# -- the summary's logic --------------------------------------------------------------------------------
def _handling(setting, speed, ltr, lift, error=""):
    metrics = {} if error else {"ltr_peak": ltr, "lift_off": lift}
    return CaseResult("handling", {"setting": setting, "speed_kmh": speed}, metrics, error)


def test_the_lift_off_speed_is_the_last_speed_before_the_first_lift_or_failure():
    rows = [_handling("x", v, 0.5, v >= 45.0) for v in (50.0, 30.0, 40.0, 45.0)]
    assert vehicle.lift_off_speed(rows) == (40.0, 45.0)
    assert vehicle.lift_off_speed([_handling("x", 30.0, 0.5, True)]) == (None, 30.0)
    assert vehicle.lift_off_speed([_handling("x", 30.0, 0.5, False)]) == (30.0, None)
    assert vehicle.lift_off_speed([_handling("x", 30.0, 0.5, False), _handling("x", 40.0, 0, False, "boom")]) == \
        (30.0, 40.0)


def _summary(a_w: dict, ltr: dict, lift: dict) -> dict:
    return {s: {"a_w": a_w[s], "ltr_mean": ltr[s], "lift_off_free_kmh": lift[s][0], "lift_off_kmh": lift[s][1]}
            for s in a_w}


def test_the_claims_hold_on_numbers_that_say_so_and_fail_on_numbers_that_do_not():
    settings = list(vehicle.SETTINGS)
    a_w = dict(zip(settings, [0.7, 0.9, 1.1, 1.3, 0.6, 0.62]))
    ltr = dict(zip(settings, [1.0, 0.98, 0.8, 0.7, 0.97, 0.71]))
    lift = {s: (35.0, 40.0) for s in settings} | {"stiff/hard": (45.0, 50.0), "combined": (45.0, 50.0)}
    c = vehicle.claims(_summary(a_w, ltr, lift))
    assert c["ride"]["holds"] and c["handling"]["holds"] and c["combined"]["holds"]
    assert c["ride"]["semi_active_gain"] == pytest.approx(1 - 0.6 / 0.9)
    assert c["combined"]["handling_share"] == pytest.approx(0.01 / 0.3)
    a_w["soft/soft"] = 0.5
    lift["stiff/soft"] = (50.0, 55.0)
    c = vehicle.claims(_summary(a_w, ltr, lift))
    assert c["ride"]["best"] == "soft/soft" and not c["ride"]["holds"]
    assert not c["handling"]["holds"]  # stiff/hard has the lowest |ltr| but lifts at a lower speed


def test_settings_whose_runs_failed_are_not_judged():
    ride = [CaseResult("ride", {"setting": s, "road": "C", "speed_kmh": 40.0}, error="lost: boom")
            for s in ("stiff/hard", "ride mode", "combined")]
    dlc = [_handling(s, 60.0, 0, False, "lost: boom") for s in ("stiff/hard", "ride mode", "combined")]
    c = vehicle.summarise(ride + dlc)["claims"]
    assert c["ride"]["holds"] is None and c["handling"]["holds"] is None and c["combined"]["holds"] is None


# -- short runs on the real system ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def vehicle_ssp(native_fmus, fmu_root, tmp_path_factory):
    from cosim.studies.vehicle_report import system_file

    return system_file(tmp_path_factory.mktemp("vehicle_ssp"), fmu_root, "native")


def test_a_short_ride_run_gives_finite_metrics_and_the_soft_setting_rides_better(vehicle_ssp):
    runs = {s: vehicle.run_case(RideCase(str(vehicle_ssp), "D", 40.0, s, 2.5)) for s in ("soft/soft", "stiff/hard")}
    for r in runs.values():
        assert r.error == ""
        assert all(math.isfinite(v) for v in r.metrics.values())
        assert r.metrics["a_w"] > 0.1 and r.metrics["duration"] == pytest.approx(1.5)
    assert runs["soft/soft"].metrics["a_w"] < 0.8 * runs["stiff/hard"].metrics["a_w"]


def test_a_short_lane_change_loads_the_outer_wheels_more_at_a_higher_speed(vehicle_ssp):
    # the first lane change only (sections 1 and 2), both hard
    ends = sum(ISO3888_SECTIONS[:2])
    runs = [vehicle.run_case(HandlingCase(str(vehicle_ssp), v, "stiff/hard", ends / (v / 3.6))) for v in (30.0, 40.0)]
    for r in runs:
        assert r.error == ""
        assert all(math.isfinite(v) for k, v in r.metrics.items() if k != "lift_off_time")
        assert r.metrics["lift_off_time"] is None
        assert not r.metrics["lift_off"] and not r.metrics["rollover"]
    slow, fast = (r.metrics for r in runs)
    assert fast["ltr_peak"] > slow["ltr_peak"] * 1.3 and fast["roll_peak"] > slow["roll_peak"]
    assert fast["a_y_peak"] == pytest.approx(slow["a_y_peak"] * (40.0 / 30.0) ** 2, rel=0.15)  # a_y ~ U^2 kappa


# -- the docs ------------------------------------------------------------------------------------------------
def test_the_docs_section_is_the_committed_results_rendered():
    from cosim.studies.vehicle_report import DOCS_JSON, FIGURE, docs_section

    data = json.loads((ROOT / DOCS_JSON).read_text(encoding="utf-8"))
    doc = (ROOT / "docs" / "vehicle.md").read_text(encoding="utf-8")
    assert docs_section(doc, data, f"figures/{FIGURE}") == doc
    assert (ROOT / "docs" / "figures" / FIGURE).is_file()
    assert len(data["cases"]) == len(vehicle.cases("x.ssp", vehicle.Grid(**{
        k: tuple(v) if isinstance(v, list) else v for k, v in data["grid"].items()})))


def test_demo_vehicle_writes_the_studies_after_the_stages(tmp_path, monkeypatch, native_fmus, fmu_root, capsys):
    from cosim.cli import main
    from cosim.seed import report
    from cosim.studies import vehicle_report

    original = vehicle_report.run_vehicle_studies
    grid = vehicle.Grid(ride_roads=("C",), ride_speeds_kmh=(40.0,), ride_duration=1.5, dlc_speeds_kmh=(60.0,),
                        settings=("stiff/hard", "combined"))
    # the demo's own stages stand aside (a report with no findings): this is about the vehicle stage after them
    monkeypatch.setattr(report, "run_demo", lambda out, *a, **k: (Path(out) / "report.md", [], []))
    monkeypatch.setattr(vehicle_report, "run_vehicle_studies", lambda *a, **k: original(*a, **k, grid=grid))
    argv = ["demo", "--out", str(tmp_path), "--fmu-dir", str(fmu_root), "--quiet", "--vehicle", "--jobs", "1"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "both hard best for handling: holds" in printed  # the only candidate of this grid
    assert f"Wrote {tmp_path / 'vehicle' / 'vehicle_studies.md'}" in printed
    folder = tmp_path / "vehicle"
    data = json.loads((folder / "vehicle_studies.json").read_text(encoding="utf-8"))
    assert [c["case"]["setting"] for c in data["cases"]] == ["stiff/hard", "combined"] * 2
    assert (folder / "vehicle_tradeoff.png").stat().st_size > 10_000
    assert "| stiff/hard |" in (folder / "vehicle_studies.md").read_text(encoding="utf-8")
