"""The harness's master: exact grid, input interpolation, event timing, controllers, failures."""

import math

import numpy as np
import pytest
from strut_fmi.table import RIG_VARIABLES, STRUT_VARIABLES

from cosim.harness.controllers import Controller, Command, Karnopp, make_controller
from cosim.fmu.hosting import RIG, STRUT, run_sdof
from cosim.harness.case import drive_from_trace
from cosim.harness.master import simulate
from cosim.inputs.motion import CommandSchedule, SampledMotion, SignalMotion
from cosim.inputs.signals import actuator_step
from cosim.harness.traces import load_trace

STRUT_OUT = ("F", "F_gas", "F_damper", "p1", "p2", "T1", "V1", "Q1")


def test_master_reproduces_the_bare_fmpy_loop_exactly(built_fmus):
    """Plumbing check: same FMUs, same coupling; the harness must add nothing to the numbers."""
    road = actuator_step(0.03)
    bare = run_sdof(built_fmus, road, 2.0, 1e-3, 0, 1, strut_parameters={"damper_cmd_start": 1}, record=STRUT_OUT)
    result = simulate(built_fmus, SignalMotion(road), 2.0, 1e-3, mode="sdof",
                      controller=make_controller("off", "on"))
    assert result.ok
    for name in ("z_body", "a_body", "x", "v") + STRUT_OUT:
        scale = np.max(np.abs(bare[name]))  # round-off level, relative to each signal's size
        np.testing.assert_allclose(result.frame[name], bare[name], rtol=1e-10, atol=1e-10 * scale, err_msg=name)


@pytest.mark.parametrize("t0, h, t_end", [(0.0, 1e-3, 0.5), (0.3, 1e-3, 0.8), (0.0, 0.7e-3, 0.35)])
def test_time_grid_is_exact_and_results_are_stamped_with_it(built_fmus, t0, h, t_end):
    motion = SampledMotion([0.0, 10.0], [0.0, 0.0])
    result = simulate(built_fmus, motion, t_end, h, t0=t0, mode="rig")
    n = int(math.floor((t_end - t0) / h + 1e-9))
    expected = t0 + h * np.arange(n + 1)
    assert result.frame["time"].to_numpy().tolist() == expected.tolist()  # bit for bit, not t += h


def test_rig_mode_interpolates_a_coarse_trace_and_holds_the_secant_rate(built_fmus):
    time = np.array([0.0, 0.01, 0.02, 0.03, 0.2])
    x = np.array([0.0, -0.002, -0.001, -0.004, -0.004])
    result = simulate(built_fmus, SampledMotion(time, x), 0.1, 1e-3, mode="rig")
    grid = result.frame["time"].to_numpy()
    np.testing.assert_allclose(result.frame["x"], np.interp(grid, time, x), atol=1e-15)
    secant = np.diff(np.interp(grid, time, x)) / 1e-3
    np.testing.assert_allclose(result.frame["v"].to_numpy()[:-1], secant, rtol=1e-9, atol=1e-12)


def _damper_delay_at_rest():
    from strut_physics.parameters import StrutParameters

    p = StrutParameters()
    t_response = min(max(p.damper_t_response_fast + p.damper_t_response_curvature * 0.5**2, p.damper_t_response_min),
                     p.damper_t_response_max)
    return p.valve_delay_fraction * t_response


@pytest.mark.parametrize("t_switch", [0.2503, 0.2500, 0.2507])
def test_valve_commands_switch_at_their_own_time_between_grid_points(built_fmus, t_switch):
    """At rest the damper valve follows its command after a fixed delay (72.5 ms by default):
    the state must change at the first grid point after t_switch + delay, not after the next
    grid point's + delay, as a master that only switches on the grid would give."""
    motion = SampledMotion([0.0, 1.0], [0.0, 0.0])
    schedule = {"damper_cmd": CommandSchedule(0, (t_switch,), (1,))}
    result = simulate(built_fmus, motion, 0.5, 1e-3, commands=schedule, mode="rig")
    frame = result.frame
    first_hard = frame["time"][frame["damper_state"] == 1].iloc[0]
    due = t_switch + _damper_delay_at_rest()
    assert first_hard == pytest.approx(math.ceil(due / 1e-3 - 1e-6) * 1e-3, abs=1e-12)
    commanded = frame["time"][frame["damper_cmd"] == 1].iloc[0]
    assert commanded == pytest.approx(math.ceil(t_switch / 1e-3 - 1e-6) * 1e-3, abs=1e-12)
    assert result.info.split_steps == (0 if t_switch == 0.25 else 1)


def test_trace_commands_drive_the_valves_and_start_them_in_their_first_state(built_fmus, tmp_path):
    path = tmp_path / "rig.csv"
    path.write_text("time,x,spring_cmd,damper_cmd\n0,0,1,0\n0.1,-0.01,1,0\n0.2,-0.01,0,0\n0.4,-0.01,0,0\n")
    drive = drive_from_trace(load_trace(path), "rig")
    result = simulate(built_fmus, drive.motion, drive.t_end, 1e-3, commands=drive.commands, mode="rig")
    frame = result.frame.set_index("time")
    assert frame.loc[0.0, "spring_state"] == 1  # stiff from the start: no delay at t0
    assert frame["spring_cmd"].loc[0.199] == 1 and frame["spring_cmd"].loc[0.2] == 0
    assert frame.loc[0.399, "spring_state"] == 0  # opened after its delay
    assert result.info.parameters["strut"]["spring_cmd_start"] == 1


def test_rig_mode_with_actuator_displacement_compresses_the_strut(built_fmus, tmp_path):
    path = tmp_path / "actuator.csv"
    path.write_text("time,z_road\n0,0\n0.2,0.02\n")
    drive = drive_from_trace(load_trace(path), "rig")
    result = simulate(built_fmus, drive.motion, 0.2, 1e-3, mode="rig")
    assert result.frame["x"].iloc[-1] == pytest.approx(-0.02)
    assert result.frame["F"].iloc[-1] > result.frame["F"].iloc[0]  # compression raises the force


def test_a_failure_mid_run_keeps_the_rows_before_it_and_reports_the_fmus_message(built_fmus, tmp_path):
    motion = SampledMotion([0.0, 1.0], [0.0, -0.5])  # 0.5 m of compression: far past the 0.1 m stop
    result = simulate(built_fmus, motion, 1.0, 1e-3, mode="rig")
    assert not result.ok
    failure = result.failure
    assert failure.instance == "strut" and failure.call == "doStep" and failure.status == "discard"
    assert "stroke" in failure.message or "stop" in failure.message
    frame = result.frame
    assert 0.1 < frame["time"].iloc[-1] < 1.0
    assert frame["time"].iloc[-1] == pytest.approx(failure.time)
    assert np.isfinite(frame.drop(columns=["time"]).to_numpy()).all()
    written = result.write(tmp_path / "partial.csv")
    assert load_trace(written).frame["time"].iloc[-1] == pytest.approx(failure.time)


def test_invalid_parameter_fails_at_initialisation_without_a_crash(built_fmus):
    result = simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 0.1, 1e-3,
                      parameters={"p_static": -1.0}, mode="rig")
    assert not result.ok
    assert result.failure.call == "exitInitializationMode"
    assert "p_static" in result.failure.message
    assert len(result.frame) == 0


def test_karnopp_in_the_loop_switches_the_damper_and_records_its_commands(built_fmus):
    road = actuator_step(0.03)
    result = simulate(built_fmus, SignalMotion(road), 3.0, 1e-3, mode="sdof",
                      controller=make_controller("off", "karnopp"))
    frame = result.frame
    switches = int(frame["damper_cmd"].diff().abs().sum())
    assert switches >= 4
    assert frame["damper_state"].diff().abs().sum() >= switches - 1  # the valve follows, delayed
    assert result.info.controller["name"].endswith("Karnopp skyhook (damper)")


def test_a_user_controller_sees_only_measured_signals(built_fmus):
    seen = []

    class Recorder(Controller):
        name = "recorder"
        needs = frozenset({"x", "p1"})

        def update(self, m):
            seen.append(m)
            return Command(spring_cmd=1 if m.x < -0.01 else 0)

    road = actuator_step(0.03)
    result = simulate(built_fmus, SignalMotion(road), 1.0, 1e-3, mode="sdof", controller=Recorder())
    assert len(seen) == len(result.frame)
    assert [m.t for m in seen] == result.frame["time"].tolist()
    np.testing.assert_allclose([m.p1 for m in seen], result.frame["p1"])
    assert result.frame["spring_cmd"].max() == 1

    class NeedsSpeed(Controller):
        needs = frozenset({"v_body"})

    with pytest.raises(ValueError, match="which no rig measures"):
        simulate(built_fmus, SignalMotion(road), 1.0, 1e-3, mode="sdof", controller=NeedsSpeed())
    with pytest.raises(ValueError, match="not measured in this mode"):
        simulate(built_fmus, SignalMotion(road), 1.0, 1e-3, controller=Karnopp(), mode="rig")


@pytest.mark.parametrize("kwargs, words", [
    (dict(t_end=0.0), "must be after t0"),
    (dict(h=0.0), "must be > 0"),
    (dict(h=float("nan")), "h = nan"),
    (dict(t_end=1e-4), "shorter than one step"),
])
def test_bad_run_settings_are_refused(built_fmus, kwargs, words):
    settings = dict(t_end=1.0, h=1e-3) | kwargs
    with pytest.raises(ValueError, match=words):
        simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), settings["t_end"], settings["h"], mode="rig")


def test_results_sidecar_records_inputs_parameters_and_fmu_checksums(built_fmus, tmp_path):
    import json

    from cosim.common.files import sha256_of

    road = actuator_step(0.03)
    result = simulate(built_fmus, SignalMotion(road, "30 mm step"), 0.2, 1e-3, mode="sdof",
                      parameters={"T_ambient": 300.0})
    path = result.write(tmp_path / "step.parquet")
    side = json.loads(path.with_suffix(".json").read_text())
    assert side["provenance"]["kind"] == "simulated"
    run = side["run"]
    assert run["fmus"]["strut"]["sha256"] == sha256_of(built_fmus[STRUT])
    assert run["fmus"]["rig"]["guid"]
    assert {fmu["flavour"] for fmu in run["fmus"].values()} == {"python"}
    assert run["parameters_set"]["strut"]["T_ambient"] == 300.0
    # Every parameter value each FMU held, not only the one set: the sidecar alone repeats the run.
    strut_names = {v.name for v in STRUT_VARIABLES if v.causality == "parameter"}
    rig_names = {v.name for v in RIG_VARIABLES if v.causality == "parameter"}
    assert set(side["parameters"]) == strut_names and set(side["rig"]["parameters"]) == rig_names
    assert side["parameters"]["T_ambient"] == 300.0 and side["parameters"]["p_static"] == 9.42e6
    assert side["rig"]["parameters"]["m"] == 3186.0 and side["rig"]["mode"] == "sdof"
    assert run["motion"] == {"kind": "signal", "description": "30 mm step"}
    assert run["harness"]["fmpy"] != "not installed"
    assert load_trace(path).frame.shape == result.frame.shape


def test_the_user_controller_example_in_docs_harness_runs(built_fmus, tmp_path, monkeypatch):
    import re
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs" / "harness.md").read_text()
    example = next(block for block in re.findall(r"```python\n(.*?)```", page, re.S) if "class " in block)
    example = (example.replace("build/fmu/native/HydroPneumaticStrut.fmu", str(built_fmus[STRUT]))
               .replace("build/fmu/native/SprungMassRig.fmu", str(built_fmus[RIG])))
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(example, namespace)
    result = namespace["result"]
    assert result.ok and len(result.frame) == 14401
    frame = result.frame
    np.testing.assert_array_equal(frame["spring_cmd"], (frame["x"] < -0.02).astype(int))  # decided on the row's x
    assert (tmp_path / "out" / "mine.csv").exists()


def test_an_unknown_parameter_is_refused_by_name_before_the_run(built_fmus):
    with pytest.raises(ValueError, match=r"no FMU of this run has a parameter 'T_ambiant' \(strut: \[.*'T_ambient'"):
        simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 0.1, 1e-3,
                 parameters={"T_ambiant": 300.0}, mode="rig")
    with pytest.raises(ValueError, match=r"no FMU of this run has a parameter 'mass' .*rig: \[.*'m'"):
        simulate(built_fmus, SignalMotion(actuator_step()), 0.1, 1e-3, mode="sdof",
                 parameters={"mass": 3000.0})
    with pytest.raises(ValueError, match=r"the rig FMU has no parameter 'p_static'"):
        simulate(built_fmus, SignalMotion(actuator_step()), 0.1, 1e-3, mode="sdof",
                 parameters={"rig.p_static": 8e6})
    with pytest.raises(ValueError, match=r"parameters \['m'\] are for the rig FMU, which this run does not use"):
        simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 0.1, 1e-3, parameters={"rig.m": 1.0},
                 mode="rig")


def test_parameters_go_to_the_fmu_that_has_them_and_later_layers_win(built_fmus):
    result = simulate(built_fmus, SignalMotion(actuator_step()), 0.01, 1e-3, mode="sdof",
                      parameters=[{"strut.T_ambient": 280.0, "m": 3000.0}, {"T_ambient": 300.0, "rig.g": 9.80665}])
    used = result.info.parameters
    assert used["strut"]["T_ambient"] == 300.0
    assert used["rig"]["m"] == 3000.0 and used["rig"]["g"] == 9.80665
    assert result.info.parameters_set["rig"] == {"m": 3000.0, "g": 9.80665}


def test_progress_bar_is_drawn_on_request(built_fmus, capsys):
    simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 1.0, 1e-3, progress=True, description="bar", mode="rig")
    assert "bar" in capsys.readouterr().err
    simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 1.0, 1e-3, progress=False, mode="rig")
    assert capsys.readouterr().err == ""


def test_a_refused_get_mid_run_is_reported_not_raised(built_fmus, monkeypatch):
    """No FMU here refuses a get, but a host must cope if one does: rows kept, failure reported."""
    from cosim.fmu.ports import Port

    real_init = Port.__init__
    calls = {"n": 0}

    def flaky_init(self, instance, names, kind="Real"):
        real_init(self, instance, names, kind)
        real_get = self._get

        def get(*args):  # the 300th read of any group answers fmi2Error
            calls["n"] += 1
            return 3 if calls["n"] == 300 else real_get(*args)

        self._get = get

    monkeypatch.setattr(Port, "__init__", flaky_init)
    result = simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, -0.01]), 1.0, 1e-3, mode="rig")
    assert not result.ok
    assert result.failure.call.startswith("get") and result.failure.status == "error"
    assert 0 < len(result.frame) < 1001


def test_a_switch_at_or_before_the_start_sets_the_initial_state(built_fmus):
    motion = SampledMotion([0.0, 1.0], [0.0, 0.0])
    result = simulate(built_fmus, motion, 0.2, 1e-3, t0=0.1,
                      commands={"spring_cmd": CommandSchedule(0, (0.0, 0.1, 0.15), (0, 1, 0))}, mode="rig")
    cmd, state = result.frame["spring_cmd"], result.frame["spring_state"]
    assert state.iloc[0] == 1  # switched at t0: stiff from the start, no delay
    assert cmd.iloc[49] == 1 and cmd.iloc[50] == 0  # rows 49 and 50: t = 0.149 s and 0.150 s
    with pytest.raises(ValueError, match=r"commands for \['spring'\]"):
        simulate(built_fmus, motion, 0.2, 1e-3, commands={"spring": CommandSchedule(1)}, mode="rig")


def test_a_parameter_of_the_wrong_type_is_refused_by_name(built_fmus):
    with pytest.raises(ValueError, match="T_ambient = 'hot': the FMU declares it Real"):
        simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 0.1, 1e-3,
                 parameters={"T_ambient": "hot"}, mode="rig")
    with pytest.raises(ValueError, match="spring_cmd_start = 0.5: the FMU declares it Integer"):
        simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 0.1, 1e-3,
                 parameters={"spring_cmd_start": 0.5}, mode="rig")
    result = simulate(built_fmus, SampledMotion([0.0, 1.0], [0.0, 0.0]), 0.1, 1e-3,
                      parameters={"damper_fitted": False, "T_ambient": 300}, mode="rig")
    assert result.ok and (result.frame["F_damper"] == 0.0).all()


def test_a_fixed_valve_beside_a_law_starts_in_its_state(built_fmus):
    """--spring on --damper karnopp: the stiff spring is a schedule, not a law waiting for its delay."""
    road = actuator_step(0.03)
    result = simulate(built_fmus, SignalMotion(road), 0.5, 1e-3, mode="sdof",
                      controller=make_controller("on", "karnopp"))
    assert result.frame["spring_state"].eq(1).all()
    assert result.info.parameters["strut"]["spring_cmd_start"] == 1
    assert result.info.controller["class"] == "Combined"
