"""One path for a case: a trace or a protocol becomes the master's inputs (RunSetup) in one place."""

import json

import numpy as np
import pytest

from cosim.harness.case import RunSetup, run_setup
from cosim.harness.controllers import make_controller
from cosim.harness.master import simulate
from cosim.harness.traces import load_trace
from cosim.inputs.motion import Mode, SampledMotion
from cosim.inputs.presets import preset
from cosim.inputs.protocols import protocol


def _trace(tmp_path, text, sidecar):
    path = tmp_path / "bench.csv"
    path.write_text(text)
    path.with_suffix(".json").write_text(json.dumps(sidecar))
    return load_trace(path)


ROAD = "time,z_road,damper_cmd,a_body\n0.5,0,0,0\n1.0,0.01,1,0.1\n2.0,0.02,1,0.2\n"


def test_a_trace_gives_its_mode_step_charge_layers_span_and_valves(tmp_path):
    sidecar = {"provenance": {"kind": "measured"},
               "rig": {"preset": "characterisation_rig", "h": 0.002, "parameters": {"m": 2500.0}},
               "parameters": {"T_ambient": 300.0}}
    trace = _trace(tmp_path, ROAD, sidecar)
    setup = run_setup(trace, layers={"strut.p_static": 9e6})
    assert setup.mode is Mode.SDOF  # by the z_road column
    assert (setup.h, setup.t0, setup.t_end) == (0.002, 0.5, 2.0)
    assert setup.preset == "characterisation_rig"
    assert setup.parameters == ({f"strut.{k}": v for k, v in preset("characterisation_rig").items()},
                                {"T_ambient": 300.0}, {"rig.m": 2500.0}, {"strut.p_static": 9e6})
    assert list(setup.commands) == ["damper_cmd"]
    assert list(setup.commands["damper_cmd"].times) == [1.0]
    assert setup.description == "trace bench.csv (measured)"
    assert setup.trace is trace and setup.step_time is None


def test_a_duration_cuts_a_trace_run_but_never_past_its_record(tmp_path):
    trace = _trace(tmp_path, ROAD, {})
    assert run_setup(trace, duration=0.25).t_end == 0.75
    assert run_setup(trace, duration=10.0).t_end == 2.0
    assert run_setup(trace, h=0.01).h == 0.01  # an explicit step wins over the sidecar's (none here: 1 ms)
    assert run_setup(trace).h == 1e-3


@pytest.mark.parametrize("h, words", [(0.0, "rig.h = 0.0 s must be > 0"), ("fast", "rig: h = 'fast'")])
def test_a_bad_step_in_the_sidecar_is_refused_naming_the_file(tmp_path, h, words):
    trace = _trace(tmp_path, ROAD, {"rig": {"h": h}})
    with pytest.raises(ValueError, match=words) as info:
        run_setup(trace)
    assert "bench.csv" in str(info.value)


def test_a_protocol_gives_its_mode_motion_charge_and_step_time():
    step = run_setup(protocol("step-30"), duration=1.0)
    assert step.mode is Mode.SDOF and (step.t0, step.t_end, step.h) == (0.0, 1.0, 1e-3)
    assert step.step_time == 0.1 and step.trace is None and step.preset == "sdof_rig"
    rig = run_setup(protocol("workspace-0.1"))
    assert rig.mode is Mode.RIG and rig.t_end == protocol("workspace-0.1").t_end
    assert rig.parameters == ({f"strut.{k}": v for k, v in preset("characterisation_rig").items()},)
    assert rig.commands.keys() == protocol("workspace-0.1").commands.keys() >= {"spring_cmd"}  # it switches it
    assert run_setup(protocol("step-30"), duration=100.0).t_end == 100.0  # a signal runs as long as asked


def test_a_road_protocol_may_drive_the_quarter_car_but_not_the_rig():
    assert run_setup(protocol("belgian-25"), mode="quarter-car").mode is Mode.QUARTER_CAR
    with pytest.raises(ValueError, match="protocol 'belgian-25' runs in sdof mode, not rig"):
        run_setup(protocol("belgian-25"), mode="rig")


def test_a_setup_is_a_value_changed_by_copies():
    setup = run_setup(protocol("step-30"))
    louder = setup.layered({"rig.m": 2000.0}).but(controller=make_controller("off", "karnopp"))
    assert setup.parameters == ({},) and setup.controller is None
    assert louder.parameters == ({}, {"rig.m": 2000.0}) and louder.controller.name
    with pytest.raises(AttributeError):
        setup.h = 0.5  # frozen: a caller's change never reaches another's setup


def test_simulate_takes_the_setup_or_a_quick_runs_fields_alike(built_fmus):
    motion = SampledMotion([0.0, 0.05, 0.1], [0.0, -0.002, 0.001])
    setup = RunSetup(Mode.RIG, motion, 0.1, parameters={"strut.T_ambient": 300.0})
    by_value = simulate(built_fmus, setup)
    by_fields = simulate(built_fmus, motion, 0.1, mode="rig", parameters={"strut.T_ambient": 300.0})
    assert np.array_equal(by_value.frame.to_numpy(), by_fields.frame.to_numpy())
    assert by_value.info.parameters_set == by_fields.info.parameters_set
    with pytest.raises(TypeError, match="the setup holds"):
        simulate(built_fmus, setup, 0.2)
