"""The command line as a user runs it."""

import math
import subprocess
import sys
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.inputs.signals import actuator_step

ROOT = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").is_file())  # the clone


def test_demo_reports_each_stage_and_keeps_going_past_a_broken_one(tmp_path, monkeypatch, fmu_dir, capsys):
    from cosim.seed import report, reproduce

    def broken(out, progress=False, **settings):
        raise RuntimeError("boom")

    monkeypatch.setattr(report, "STAGES", (("broken stage", broken), ("steps", reproduce.step_findings)))
    code = main(["demo", "--out", str(tmp_path), "--fmu-dir", str(fmu_dir), "--quiet"])
    assert code == 1  # a stage that did not run fails the job
    text = (tmp_path / "report.md").read_text()
    assert "- broken stage: RuntimeError: boom" in text
    assert "| step 43 mm: natural frequency, spring off, damper off | about 1 Hz" in text and "**pass**" in text
    assert "![step-43_overlay](runs/step-43_overlay.png)" in text
    assert (tmp_path / "runs" / "step-43_overlay.png").exists()
    assert "speed of the SDOF model" in text
    assert "judged results reproduce" in capsys.readouterr().out


def test_demo_exit_status_is_about_running_unless_strict():
    from cosim.seed.report import exit_status
    from cosim.seed.reproduce import Criterion, Finding

    fail = Finding("x", {"v": 2.0}, (Criterion("band", ("v",), high=1.0),))
    good = Finding("y", {"v": 0.5}, (Criterion("band", ("v",), high=1.0),))
    assert (fail.passed, good.passed) == (False, True)
    assert exit_status([good, fail], []) == 0
    assert exit_status([good, fail], [], strict=True) == 1
    assert exit_status([good], ["stage: error"]) == 1


def test_polytropic_subcommand_calls_the_study_and_prints_its_section(tmp_path, monkeypatch, capsys):
    from cosim.seed import report

    calls = []

    def study(out, progress=False, fmu_dir=None, flavour=None):
        calls.append((Path(out), fmu_dir, flavour))
        path = Path(out) / "polytropic_report.md"
        path.write_text("## Polytropic exponent\n")
        return path, [Path(out) / "polytropic_exponents.csv"]

    monkeypatch.setattr(report, "write_polytropic_report", study)
    assert main(["polytropic", "--out", str(tmp_path), "--fmu-dir", str(tmp_path / "fmu"), "--flavour", "python",
                 "--quiet"]) == 0
    assert calls == [(tmp_path, tmp_path / "fmu", "python")]
    printed = capsys.readouterr().out
    assert "## Polytropic exponent" in printed and "polytropic_report.md" in printed


def test_console_script_help_lists_only_working_subcommands():
    result = subprocess.run([sys.executable, "-m", "cosim.cli", "--help"], capture_output=True, text=True)
    assert result.returncode == 0
    assert "demo" in result.stdout and "build" in result.stdout and "run" in result.stdout
    assert "polytropic" in result.stdout


@pytest.mark.slow
def test_build_subcommand_and_build_script_write_both_fmus(tmp_path, capsys):
    from fmpy import read_model_description

    assert main(["build", "--out", str(tmp_path / "cli")]) == 0
    printed = capsys.readouterr().out
    assert "fmpy validate, fmutool -check: no problems" in printed
    assert "x86_64-linux: exports the 75 fmi3 functions and nothing else" in printed
    for name in ("HydroPneumaticStrut", "SprungMassRig", "QuarterCar"):
        assert (tmp_path / "cli" / "python" / f"{name}.fmu").stat().st_size > 100_000
        assert (tmp_path / "cli" / "native" / f"{name}.fmu").stat().st_size > 20_000
        assert read_model_description(str(tmp_path / "cli" / "native-fmi3" / f"{name}.fmu")).fmiVersion == "3.0"
    # the script hands its arguments to the same command: an unknown platform is refused by it, naming it,
    # before anything is built (a build through the script is the command's, tested above)
    script = subprocess.run([sys.executable, "build_fmu.py", "--out", str(tmp_path / "script"), "--flavour", "native",
                             "--platforms", "vax"], capture_output=True, text=True, cwd=ROOT)
    assert script.returncode == 1 and "vax" in script.stderr
    assert not (tmp_path / "script" / "native").exists()


def test_console_script_passes_on_the_exit_code_and_all_its_output(tmp_path, fmu_dir):
    # The console script leaves with os._exit after flushing (see cosim.cli.entry_point): the exit
    # code and everything printed must still arrive.
    (tmp_path / "empty").mkdir()
    failed = subprocess.run([sys.executable, "-m", "cosim.cli", "validate", str(tmp_path / "empty"), "--quiet"],
                            capture_output=True, text=True)
    assert failed.returncode == 1 and "strut-cosim validate: error: no cases in" in failed.stderr
    ran = subprocess.run([sys.executable, "-m", "cosim.cli", "run", "--protocol", "step-30", "--t-end", "0.2", "--out",
                          str(tmp_path / "run"), "--fmu-dir", str(fmu_dir), "--no-plot", "--quiet"],
                         capture_output=True, text=True)
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.rstrip().endswith(f"wrote {tmp_path / 'run' / 'step-30.csv'}")  # the last line arrived


def test_unknown_subcommand_fails():
    with pytest.raises(SystemExit) as exc:
        main(["frobnicate"])
    assert exc.value.code == 2


def test_actuator_step_overshoots_and_settles():
    road = actuator_step(0.03, t0=0.1, f_n=6.0, zeta=0.5)
    assert road(0.05) == (0.0, 0.0, 0.0)
    peak = max(road(0.1 + k * 1e-3)[0] for k in range(500))
    assert peak == pytest.approx(0.03 * (1 + math.exp(-math.pi * 0.5 / math.sqrt(0.75))), rel=1e-4)
    assert road(3.0)[0] == pytest.approx(0.03, rel=1e-9)
    # velocity is the derivative of displacement
    t, h = 0.2, 1e-6
    assert road(t)[1] == pytest.approx((road(t + h)[0] - road(t - h)[0]) / (2 * h), rel=1e-6)
    assert road(t)[2] == pytest.approx((road(t + h)[1] - road(t - h)[1]) / (2 * h), rel=1e-5)
    with pytest.raises(ValueError, match="zeta"):
        actuator_step(zeta=1.5)


# -- strut-cosim run ------------------------------------------------------------------------------
def _fmu_dir(built_fmus):
    return str(next(iter(built_fmus.values())).parent)


def test_run_rig_mode_from_a_trace_compares_with_its_measured_force(built_fmus, tmp_path, capsys):
    """A characterisation-rig trace: strut displacement and valve signals in, measured force to compare."""
    import json

    import numpy as np
    import pandas as pd

    from cosim.harness.master import simulate
    from cosim.inputs.motion import SampledMotion

    t = np.arange(0, 4.001, 0.005)
    x = -0.03 * np.sin(2 * np.pi * 0.5 * t)
    spring = (t >= 2.0).astype(int)
    reference = simulate(built_fmus, SampledMotion(t, x), 4.0, 1e-3, mode="rig")
    F = np.interp(t, reference.frame["time"], reference.frame["F"])
    trace = tmp_path / "rig_trace.csv"
    # "measured" force: the spring-off simulation with a 5 % gain, in kN as a load cell might log it
    pd.DataFrame({"time": t, "x": x * 1e3, "spring_cmd": spring, "damper_cmd": 0, "F": 1.05 * F / 1e3}).to_csv(
        trace, index=False)
    trace.with_suffix(".json").write_text(json.dumps({"provenance": {"kind": "measured"},
                                                      "units": {"x": "mm", "F": "kN"}, "rig": {"mode": "rig"}}))
    out = tmp_path / "out"
    code = main(["run", str(trace), "--out", str(out), "--fmu-dir", _fmu_dir(built_fmus), "--quiet"])
    printed = capsys.readouterr().out
    assert code == 0
    assert "rig run" in printed and "measured vs simulated" in printed
    for name in ("rig_trace_sim.csv", "rig_trace_sim.json", "rig_trace_sim.png", "rig_trace_sim_loop.png"):
        assert (out / name).stat().st_size > 200
    result = pd.read_csv(out / "rig_trace_sim.csv")
    np.testing.assert_allclose(result["x"], np.interp(result["time"], t, x), atol=1e-12)
    assert result.loc[result["time"] >= 2.5, "spring_state"].eq(1).all()  # the trace's valve signal was applied
    assert result.loc[result["time"] < 2.0, "spring_state"].eq(0).all()
    # until the valve closes the run is the reference: the 5 % gain shows as an RMS ratio of 1/1.05
    from cosim.harness.runner import compare_with
    from cosim.harness.traces import load_trace

    early = load_trace(trace).frame.query("time < 2.0")
    comparison = compare_with(early, result, "rig")["F"]
    assert comparison.rms_ratio == pytest.approx(1 / 1.05, rel=1e-4)
    side = json.loads((out / "rig_trace_sim.json").read_text())
    assert side["run"]["input_trace"]["sha256"] == load_trace(trace).sha256
    assert side["run"]["summary"]["peak_F_N"] == pytest.approx(result["F"].abs().max(), rel=1e-9)
    assert side["run"]["comparison"]["F"]["correlation"] > 0.85  # 0.899: the spring valve closes at 2.065 s
    assert "energy_per_cycle_J" in printed  # two cycles of x: the loop's area is reported
    assert comparison.correlation == pytest.approx(1.0, abs=1e-9)


def test_run_sdof_mode_from_a_trace_with_a_controller_writes_parquet(built_fmus, tmp_path, capsys):
    import json

    import pandas as pd

    from cosim.inputs.signals import to_frame

    frame = to_frame(actuator_step(0.03), duration=2.0, dt=1e-3, column="z_road")
    frame["spring_cmd"] = (frame["time"] >= 1.0).astype(int)  # recorded: stiff from 1 s
    trace = tmp_path / "step.csv"
    frame.to_csv(trace, index=False)
    out = tmp_path / "out"
    code = main(["run", str(trace), "--damper", "karnopp", "--format", "parquet", "--out", str(out),
                 "--fmu-dir", _fmu_dir(built_fmus), "--quiet"])
    assert code == 0
    assert "sdof run" in capsys.readouterr().out
    result = pd.read_parquet(out / "step_sim.parquet")
    assert len(result) == 2001 and result["damper_cmd"].diff().abs().sum() >= 2
    # the law has the damper; the spring keeps the trace's recorded signal
    assert result["spring_cmd"].tolist() == frame["spring_cmd"].tolist()
    assert result.loc[result["time"] >= 1.3, "spring_state"].eq(1).all()
    side = json.loads((out / "step_sim.json").read_text())
    assert side["run"]["controller"]["class"] == "Karnopp"
    assert side["run"]["motion"]["rate"] == "recorded"  # the trace's v_road was used


def test_run_a_protocol_by_name(built_fmus, tmp_path, capsys):
    code = main(["run", "--protocol", "step-30", "--spring", "on", "--t-end", "2", "--out", str(tmp_path),
                 "--fmu-dir", _fmu_dir(built_fmus), "--quiet", "--no-plot"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "natural_frequency_Hz" in printed
    assert not (tmp_path / "step-30.png").exists()


def test_run_past_the_stroke_exits_1_and_keeps_the_results_up_to_the_failure(built_fmus, tmp_path, capsys):
    import pandas as pd

    trace = tmp_path / "too_far.csv"
    trace.write_text("time,x\n0,0\n1,-0.3\n")
    code = main(["run", str(trace), "--out", str(tmp_path), "--fmu-dir", _fmu_dir(built_fmus), "--quiet"])
    captured = capsys.readouterr()
    assert code == 1
    assert "past the stroke" in captured.err and "results up to that time are written" in captured.err
    result = pd.read_csv(tmp_path / "too_far_sim.csv")
    assert 0.3 < result["time"].iloc[-1] < 0.6  # stopped near x = -0.13 m, not at the end of the trace


def test_run_refuses_a_malformed_trace_naming_file_column_and_line(built_fmus, tmp_path, capsys):
    trace = tmp_path / "holes.csv"
    trace.write_text("time,z_road\n0,0\n0.001,0.001\n0.002,\n")
    code = main(["run", str(trace), "--out", str(tmp_path), "--fmu-dir", _fmu_dir(built_fmus), "--quiet"])
    assert code == 1
    err = capsys.readouterr().err
    assert "holes.csv, column 'z_road', line 4: an empty cell" in err
    assert not (tmp_path / "holes_sim.csv").exists()


def test_run_several_configurations_compares_them_in_one_figure(built_fmus, tmp_path, capsys):
    import pandas as pd

    code = main(["run", "--protocol", "step-30", "--damper", "off,on", "--t-end", "2.5", "--out", str(tmp_path),
                 "--fmu-dir", _fmu_dir(built_fmus), "--quiet"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "spring off, damper off" in printed and "spring off, damper on" in printed
    for name in ("step-30_overlay.png", "step-30_summary.png"):
        assert (tmp_path / name).stat().st_size > 5000
    table = (tmp_path / "step-30_summary.md").read_text().splitlines()
    assert table[0] == "| metric | spring off, damper off | spring off, damper on |"
    assert any(line.startswith("| rms_a_body | ") for line in table)
    soft = pd.read_csv(tmp_path / "step-30_spring-off_damper-off.csv")
    hard = pd.read_csv(tmp_path / "step-30_spring-off_damper-on.csv")
    assert soft["damper_state"].eq(0).all() and hard["damper_state"].eq(1).all()
    assert hard["z_body"].max() < soft["z_body"].max()  # the hard damper checks the overshoot


def test_run_refuses_an_unknown_valve_setting(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--protocol", "step-30", "--damper", "off,skyhook"])
    assert "['skyhook'] not in" in capsys.readouterr().err


def test_param_values_are_typed():
    from cosim.cli import parse_parameter

    assert parse_parameter("T_ambient=300") == ("T_ambient", 300)
    assert parse_parameter("p_static=9.42e6") == ("p_static", 9.42e6)
    assert parse_parameter("damper_fitted=False") == ("damper_fitted", False)
    assert parse_parameter("gas_model=polytropic") == ("gas_model", "polytropic")
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match="expected NAME=VALUE"):
        parse_parameter("T_ambient")


def test_out_that_cannot_be_written_fails_at_once_naming_out(tmp_path):
    """"At once": before any work, shown by an FMU folder that is never built into (a wall-clock bound
    would depend on the machine's load)."""
    blocker = tmp_path / "afile"
    blocker.write_text("not a folder")
    fmu_dir = tmp_path / "fmus"
    run = subprocess.run([sys.executable, "-m", "cosim.cli", "run", "--protocol", "belgian-25", "--out",
                          str(blocker / "sub"), "--fmu-dir", str(fmu_dir), "--quiet"], capture_output=True, text=True)
    assert not fmu_dir.exists()
    assert run.returncode == 1
    assert f"--out {blocker / 'sub'}: cannot write there" in run.stderr


def test_validate_skips_a_runs_own_results_unless_asked(fmu_dir, tmp_path, capsys):
    import shutil

    folder = tmp_path / "traces"
    folder.mkdir()
    case = ROOT / "reference_data" / "cases" / "step-30_spring-off_damper-off"
    for suffix in (".csv.gz", ".json"):
        shutil.copy(case.with_name(case.name + suffix), folder)
    assert main(["run", "--protocol", "step-30", "--t-end", "0.5", "--out", str(folder), "--fmu-dir", str(fmu_dir),
                 "--no-plot", "--quiet"]) == 0
    capsys.readouterr()
    assert main(["validate", str(folder), "--fmu-dir", str(fmu_dir), "--out", str(tmp_path / "v"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert "1 cases: 1 pass" in captured.out and "skipped 1 trace(s) of simulated results" in captured.err
    code = main(["validate", str(folder), "--fmu-dir", str(fmu_dir), "--out", str(tmp_path / "w"), "--quiet",
                 "--include-simulated"])
    assert "2 cases" in capsys.readouterr().out and code in (0, 1)


def test_demo_studies_runs_the_seed_questions_as_a_last_stage(tmp_path, monkeypatch, fmu_dir, capsys):
    import pandas as pd

    from cosim.seed import report
    from cosim.studies import seed_questions

    called = {}

    def fake(out, jobs, fmu_dir, flavour, progress):
        called.update(out=out, jobs=jobs)
        frame = pd.DataFrame({"configuration": ["spring stiff", "spring soft"], "tau_thermal": [1.0, 1.0],
                              "natural_frequency_Hz": [2.0, 1.1], "status": ["ok", "ok"]})
        return {"seed-step-tau": frame}

    monkeypatch.setattr(report, "STAGES", ())
    monkeypatch.setattr(seed_questions, "run_seed_studies", fake)
    assert main(["demo", "--out", str(tmp_path), "--fmu-dir", str(fmu_dir), "--quiet", "--studies"]) == 0
    assert called == {"out": tmp_path, "jobs": 2}
    assert "step natural frequency against tau_thermal" in (tmp_path / "report.md").read_text()
