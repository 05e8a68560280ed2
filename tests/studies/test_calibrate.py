"""strut-cosim calibrate: known parameters recovered from a synthetic noisy trace, and a parameter
the data cannot see reported as such."""

import json

import numpy as np
import pytest

from cosim.harness.master import simulate
from cosim.harness.traces import write_trace
from cosim.inputs.motion import SampledMotion
from cosim.studies.calibrate import calibrate, parse_fit

TRUE = {"tau_thermal": 3.0, "F_coulomb": 320.0, "p_static": 9.9e6}  # defaults: 6 s, 200 N, 9.42 MPa
NOISE = {"F": 100.0, "p1": 2.0e4}  # N, Pa: the rig's load cell and pressure sensor


def synthetic_trace(fmus, folder):
    """Rig mode: compress 40 mm, hold (the gas cools with tau_thermal), extend to +20 mm, hold."""
    knots_t = [0.0, 0.2, 0.7, 3.2, 3.95, 6.2]
    knots_x = [0.0, 0.0, -0.04, -0.04, 0.02, 0.02]
    t = np.arange(0.0, 6.2 + 1e-9, 0.002)
    x = np.interp(t, knots_t, knots_x)
    run = simulate(fmus, SampledMotion(t, x), 6.2, 2e-3, mode="rig", parameters=TRUE)
    assert run.ok
    rng = np.random.default_rng(11)
    frame = run.frame[["time", "x", "F", "p1"]].copy()
    for name, sigma in NOISE.items():
        frame[name] = frame[name] + rng.normal(0.0, sigma, len(frame))
    path = folder / "synthetic.csv"
    write_trace(path, frame, {"provenance": {"kind": "generated"}, "rig": {"mode": "rig", "h": 0.002},
                              "description": "synthetic: known tau_thermal, F_coulomb, p_static, with noise"})
    return path


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_calibrate_recovers_known_values_and_names_the_unidentifiable(native_fmus, fmu_root, tmp_path):
    trace = synthetic_trace(native_fmus, tmp_path)
    fits = [parse_fit("tau_thermal=0.5:20"), parse_fit("F_coulomb=0:1000"), parse_fit("p_static"),
            parse_fit("polytropic_n=1.0:2.0")]  # the BWR gas ignores the polytropic exponent
    result = calibrate([trace], fits, ["F", "p1"], tmp_path / "cal", fmu_dir=fmu_root, flavour="native")
    for name, true in TRUE.items():
        value, se = result.fitted[name], result.standard_error[name]
        assert result.identifiable[name]
        assert abs(value - true) <= 3.0 * se
        assert value == pytest.approx(true, rel=0.05)
    assert not result.identifiable["polytropic_n"]
    assert result.fitted["polytropic_n"] is None
    assert "no influence" in result.reason["polytropic_n"]
    assert result.cost_after < 0.01 * result.cost_before
    report = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    assert report["parameters"]["polytropic_n"]["fitted"] is None
    params = json.loads((tmp_path / "cal" / "calibrated_parameters.json").read_text())
    assert set(params) == set(TRUE)
    assert (tmp_path / "cal" / "synthetic_overlay.png").exists()
    assert "pass" in (tmp_path / "cal" / "validation_after.md").read_text()


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_a_fit_out_of_runs_stops_and_still_reports(native_fmus, fmu_root, tmp_path):
    trace = synthetic_trace(native_fmus, tmp_path)
    result = calibrate([trace], [parse_fit("p_static")], ["p1"], tmp_path / "cal", fmu_dir=fmu_root,
                       flavour="native", max_runs=4, plot=False)
    assert not result.success and "--max-runs" in result.message
    assert result.cost_after < result.cost_before  # the best point reached is reported
    assert (tmp_path / "cal" / "calibration.json").exists()
