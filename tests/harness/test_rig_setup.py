"""The rig is configurable: ``--param`` reaches whichever FMU has the parameter, a sidecar's
``rig.parameters`` and ``rig.preset`` are honoured, and a charge out of equilibrium warns.

Checked against closed forms: the natural frequency of the linearised gas spring scales as
``1 / sqrt(m)`` at a fixed load, and with an ideal gas the static rise under a lighter mass lies
between its adiabatic and isothermal values ``V0 ((p0/p)^(1/gamma) - 1) / A`` and ``V0 (p0/p - 1) / A``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from cosim.cli import main
from cosim.harness.runner import run_case
from cosim.harness.traces import TraceError, load_trace, write_trace
from strut_physics import StrutParameters

A = StrutParameters().A_piston
P0 = StrutParameters().p_static
V0 = StrutParameters().V1_static + StrutParameters().V2_static
G = 9.81


def _frequency(outcome) -> float:
    assert outcome.result.ok, outcome.result.failure
    return outcome.summary["natural_frequency_Hz"]


def test_param_m_changes_the_rigs_natural_frequency_as_one_over_root_m(fmu_dir, tmp_path):
    # The load held at the charge's p_static A (so the start is in equilibrium): only the mass changes.
    default = run_case(protocol="step-30", out=tmp_path, plot=False, progress=False, fmu_dir=fmu_dir)
    lighter = run_case(protocol="step-30", out=tmp_path, name="light", plot=False, progress=False, fmu_dir=fmu_dir,
                       parameters={"m": 2500.0, "rig.F_static": P0 * A})
    assert not lighter.result.info.warnings
    assert lighter.result.info.parameters["rig"]["m"] == 2500.0
    ratio = _frequency(lighter) / _frequency(default)
    assert ratio == pytest.approx(math.sqrt(3186.0 / 2500.0), rel=0.03)


def test_sidecar_rig_parameters_change_the_rig_like_param(fmu_dir, tmp_path):
    step = run_case(protocol="step-30", out=tmp_path, plot=False, progress=False, fmu_dir=fmu_dir,
                    parameters={"m": 2500.0, "rig.F_static": P0 * A})
    frame = step.result.frame[["time", "z_road", "v_road"]]
    path = write_trace(tmp_path / "traces" / "step.csv", frame,
                       {"provenance": {"kind": "generated"}, "rig": {"mode": "sdof", "preset": "sdof_rig",
                                                                     "parameters": {"m": 2500.0, "F_static": P0 * A}}})
    replayed = run_case(trace=path, out=tmp_path, plot=False, progress=False, fmu_dir=fmu_dir)
    assert replayed.result.info.parameters["rig"]["m"] == 2500.0
    np.testing.assert_allclose(replayed.result.frame["z_body"], step.result.frame["z_body"], atol=1e-6)


def test_a_lighter_mass_warns_and_rises_between_the_adiabatic_and_isothermal_limits(fmu_dir, tmp_path):
    t = np.arange(0.0, 20.0 + 5e-4, 1e-3)
    flat = pd.DataFrame({"time": t, "z_road": np.zeros_like(t), "v_road": np.zeros_like(t)})
    path = write_trace(tmp_path / "flat.csv", flat, {"provenance": {"kind": "generated"}, "rig": {"mode": "sdof"}})
    with pytest.warns(UserWarning, match=r"the body will rise from x = 0 by about \d+ mm at first"):
        outcome = run_case(trace=path, out=tmp_path, plot=False, progress=False, fmu_dir=fmu_dir,
                           parameters={"m": 2500.0, "gas_model": "ideal", "F_coulomb": 0.0})
    assert outcome.result.ok, outcome.result.failure
    p = 2500.0 * G / A
    adiabatic = V0 * ((P0 / p) ** (1.0 / 1.4) - 1.0) / A
    isothermal = V0 * (P0 / p - 1.0) / A
    x = outcome.result.frame["x"].to_numpy()
    settled = x[-2000:].mean()  # the last 2 s: the body oscillation has died, the gas still cooling
    assert adiabatic < settled < isothermal, (adiabatic, settled, isothermal)


def test_a_charge_out_of_equilibrium_warns_on_the_command_line_with_the_fix(fmu_dir, tmp_path, capsys):
    code = main(["run", "--protocol", "step-30", "--t-end", "0.5", "--param", "p_static=8e6", "--out", str(tmp_path),
                 "--fmu-dir", str(fmu_dir), "--no-plot", "--quiet"])
    assert code == 0
    err = capsys.readouterr().err
    assert "warning: the strut's static force p_static A = 26546.5 N is out of equilibrium" in err
    assert "the body will sag" in err and "rig.F_static=26546.5" in err and "strut.p_static=9.41886e+06" in err


def test_qualified_names_and_an_ambiguous_or_unknown_one(fmu_dir, tmp_path, capsys):
    assert main(["run", "--protocol", "step-30", "--t-end", "0.1", "--param", "strut.T_ambient=300",
                 "--param", "rig.m=3186", "--out", str(tmp_path), "--fmu-dir", str(fmu_dir), "--no-plot",
                 "--quiet"]) == 0
    side = json.loads((tmp_path / "step-30.json").read_text())
    assert side["parameters"]["T_ambient"] == 300.0 and side["rig"]["parameters"]["m"] == 3186.0
    assert main(["run", "--protocol", "step-30", "--param", "mass=1", "--out", str(tmp_path), "--fmu-dir",
                 str(fmu_dir), "--quiet"]) == 1
    assert "no FMU of this run has a parameter 'mass'" in capsys.readouterr().err


def test_a_sidecar_rig_table_with_an_unknown_key_or_preset_is_refused_by_name(tmp_path):
    frame = pd.DataFrame({"time": [0.0, 1.0], "z_road": [0.0, 0.0]})
    path = write_trace(tmp_path / "a.csv", frame, {"rig": {"mode": "sdof", "mass": 2500}})
    with pytest.raises(TraceError, match=r"unknown key\(s\) \['mass'\] in 'rig'"):
        load_trace(path)
    path = write_trace(tmp_path / "b.csv", frame, {"rig": {"preset": "quarter_car"}})
    with pytest.raises(TraceError, match=r"rig.preset 'quarter_car' is not one of \['sdof_rig', "):
        load_trace(path)


def test_a_sidecar_preset_chooses_the_strut_charge(fmu_dir, tmp_path):
    t = np.arange(0.0, 0.2 + 5e-4, 1e-3)
    frame = pd.DataFrame({"time": t, "x": np.zeros_like(t)})
    path = write_trace(tmp_path / "rig.csv", frame, {"rig": {"mode": "rig", "preset": "characterisation_rig"}})
    outcome = run_case(trace=path, out=tmp_path, plot=False, progress=False, fmu_dir=fmu_dir)
    used = outcome.result.info.parameters["strut"]
    assert used["p_static"] == 6.33e6 and used["V2_static"] == 0.70e-3 and used["damper_fitted"] is False
    assert outcome.result.frame["F"].iloc[0] == pytest.approx(6.33e6 * A, rel=1e-9)
    assert outcome.result.info.preset == "characterisation_rig"
