"""The master hosting FMI 3.0 (--fmi 3): co-simulation and Model Exchange give the same numbers as
FMI 2.0 bit for bit on a coupled protocol and a trace, validate's cases passing, a failed
fmi3DoStep named with its time, fmi3DoStep's out-arguments checked, the FMU state, and the choices
still refused."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from cosim.cli import main
from cosim.fmu import pool as instance_pool
from cosim.fmu.hosting import FmuError, FmuInstance, open_instance
from cosim.fmu.hosting_fmi3 import Fmi3Instance, step_flags
from cosim.fmu.model_exchange import Fmi3MeInstance, MeInstance, open_me_instance
from cosim.harness.case import run_setup
from cosim.harness.master import simulate
from cosim.harness.traces import load_trace
from cosim.inputs.protocols import protocol
from cosim.validation import validate

CASES = Path(__file__).resolve().parents[2] / "reference_data" / "cases"
STRUT = "HydroPneumaticStrut"


def _root(native_fmus) -> Path:
    return Path(native_fmus[STRUT]).parents[1]


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_a_coupled_protocol_through_fmi_3_gives_fmi_2s_numbers_to_the_bit(native_fmus, native_fmi3_fmus):
    setup = run_setup(protocol("step-30"), duration=1.0)
    fmi2, fmi3 = simulate(native_fmus, setup), simulate(native_fmi3_fmus, setup)
    assert fmi3.ok and fmi3.info.fmus["strut"]["fmi_version"] == "3.0" and fmi3.info.fmus["rig"]["fmi_version"] == "3.0"
    assert fmi2.info.fmus["strut"]["fmi_version"] == "2.0"
    pd.testing.assert_frame_equal(fmi3.frame, fmi2.frame, check_exact=True)


def test_a_trace_with_valve_switches_through_fmi_3_gives_fmi_2s_numbers_to_the_bit(native_fmus, native_fmi3_fmus):
    """valve-timing's first 4 s: both valves switched twice, the strut alone."""
    setup = run_setup(load_trace(CASES / "valve-timing.csv.gz"), duration=4.0)
    fmi2, fmi3 = simulate(native_fmus, setup), simulate(native_fmi3_fmus, setup)
    assert fmi3.ok
    assert fmi3.frame["spring_state"].nunique() == 2 and fmi3.frame["damper_state"].nunique() == 2
    pd.testing.assert_frame_equal(fmi3.frame, fmi2.frame, check_exact=True)


def test_the_command_line_runs_fmi_3_and_records_the_version(native_fmus, native_fmi3_fmus, tmp_path):
    code = main(["run", "--protocol", "step-30", "--t-end", "0.2", "--fmi", "3", "--out", str(tmp_path),
                 "--fmu-dir", str(_root(native_fmus)), "--no-plot", "--quiet"])
    assert code == 0
    sidecar = json.loads((tmp_path / "step-30.json").read_text())
    fmus = sidecar["run"]["fmus"]
    assert {role: fmu["fmi_version"] for role, fmu in fmus.items()} == {"strut": "3.0", "rig": "3.0"}
    assert all("native-fmi3" in fmu["file"] for fmu in fmus.values())


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
@pytest.mark.parametrize("source, mode, duration", [
    ("valve-timing", None, 2.0),  # the strut alone: a valve switch each, delayed, in event mode
    ("step-30", "sdof", 0.3),  # the strut under the SprungMassRig
    ("step-30", "quarter-car", 0.3),
])
def test_model_exchange_through_fmi_3_gives_fmi_2s_numbers_to_the_bit(native_fmus, native_fmi3_fmus, source, mode,
                                                                       duration):
    """The same loop on fmpy's CVode, the same C core behind either ABI: the same steps, events and
    numbers, not only within the solver's tolerance."""
    motion = load_trace(CASES / f"{source}.csv.gz") if mode is None else protocol(source)
    setup = run_setup(motion, duration=duration, interface="me", **({} if mode is None else {"mode": mode}))
    fmi2, fmi3 = simulate(native_fmus, setup), simulate(native_fmi3_fmus, setup.but(fmi=3))
    assert fmi3.ok and fmi3.info.interfaces["strut"] == "me"
    assert {role: fmu["fmi_version"] for role, fmu in fmi3.info.fmus.items()} == dict.fromkeys(fmi3.info.fmus, "3.0")
    assert fmi3.info.me_events == fmi2.info.me_events > 0
    assert fmi3.info.me_evaluations == fmi2.info.me_evaluations
    pd.testing.assert_frame_equal(fmi3.frame, fmi2.frame, check_exact=True)


def test_a_model_exchange_instance_opens_by_the_files_version(native_fmus, native_fmi3_fmus):
    with open_me_instance(native_fmi3_fmus[STRUT], "s3") as fmi3, open_me_instance(native_fmus[STRUT], "s2") as fmi2:
        assert type(fmi3) is Fmi3MeInstance and (fmi3.fmi, fmi3.interface) == (3, "me")
        assert type(fmi2) is MeInstance and (fmi2.fmi, fmi2.interface) == (2, "me")
    with pytest.raises(ValueError, match=r"is FMI 3\.0, not FMI 2\.0"):
        MeInstance(native_fmi3_fmus[STRUT])


def test_the_command_line_runs_model_exchange_through_fmi_3(native_fmus, native_fmi3_fmus, tmp_path, capsys):
    code = main(["run", "--protocol", "step-30", "--t-end", "0.2", "--interface", "me", "--fmi", "3",
                 "--out", str(tmp_path), "--fmu-dir", str(_root(native_fmus)), "--no-plot", "--quiet"])
    assert code == 0
    assert "strut Model Exchange (fmpy's CVode" in capsys.readouterr().out
    run = json.loads((tmp_path / "step-30.json").read_text())["run"]
    assert run["interfaces"] == {"strut": "me", "rig": "cs"}
    assert {role: (fmu["fmi_version"], fmu["interface"]) for role, fmu in run["fmus"].items()} == {
        "strut": ("3.0", "me"), "rig": ("3.0", "cs")}


def test_validate_through_fmi_3_model_exchange_meets_what_fmi_2s_meets(native_fmus, native_fmi3_fmus, tmp_path):
    folder = tmp_path / "cases"
    folder.mkdir()
    for suffix in (".csv.gz", ".json"):
        shutil.copy(CASES / f"spring-characteristic_spring-on{suffix}", folder)
    results = {fmi: validate.validate_folder(folder, _root(native_fmus), tmp_path / f"out{fmi}", interface="me",
                                             fmi=fmi)[0] for fmi in (2, 3)}
    assert [(r.name, r.passed, r.met) for r in results[3]] == [("spring-characteristic_spring-on", True, 1.0)]
    assert [(r.passed, r.met) for r in results[3]] == [(r.passed, r.met) for r in results[2]]


def test_validate_through_fmi_3_passes_the_reference_cases(native_fmus, native_fmi3_fmus, tmp_path):
    folder = tmp_path / "cases"
    folder.mkdir()
    names = ("step-30_spring-off_damper-off", "step-30_spring-on_damper-karnopp", "spring-characteristic_spring-on")
    for name in names:
        for suffix in (".csv.gz", ".json"):
            shutil.copy(CASES / f"{name}{suffix}", folder)
    results, _ = validate.validate_folder(folder, _root(native_fmus), tmp_path / "out", fmi=3)
    assert sorted(r.name for r in results) == sorted(names)
    assert all(r.passed for r in results), [(r.name, r.error) for r in results if not r.passed]
    assert validate.exit_code(results) == 0


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_an_fmi_3_step_past_the_stroke_stops_the_run_as_fmi_2s_does(native_fmus, native_fmi3_fmus):
    """The strut driven past a 1 mm stroke: fmi3DoStep returns fmi3Discard, and the run stops at the
    same step, with the same call, status and message as through FMI 2.0."""
    setup = run_setup(protocol("step-30"), duration=0.3, layers={"x_min": -0.001, "stop_max_penetration": 0.001})
    fmi2, fmi3 = simulate(native_fmus, setup), simulate(native_fmi3_fmus, setup)
    assert not fmi3.ok
    failure = fmi3.failure
    assert (failure.instance, failure.call, failure.status) == ("strut", "doStep", "discard")
    assert 0.0 < failure.time < 0.3 and "stroke" in failure.message
    assert (failure.time, failure.message) == (fmi2.failure.time, fmi2.failure.message)
    pd.testing.assert_frame_equal(fmi3.frame, fmi2.frame, check_exact=True)


def test_a_discarded_fmi_3_step_says_fmi3_discard_with_its_time(native_fmi3_fmus):
    with open_instance(native_fmi3_fmus[STRUT]) as strut:
        assert isinstance(strut, Fmi3Instance) and strut.kinds["x"] == "Real" and strut.kinds["spring_cmd"] == "Integer"
        strut.initialize(0.0)
        strut.set(x=-0.2, v=0.0)
        with pytest.raises(FmuError, match=r"doStep failed with fmi3Discard at t = 0\.02 s: .*x = -0.2 m .*stroke"):
            strut.do_step(0.02, 1e-3)


@pytest.mark.parametrize("flags, said", [
    ((True, False, False), "eventHandlingNeeded is true"),
    ((False, True, False), "terminateSimulation is true"),
    ((False, False, True), r"earlyReturn is true \(lastSuccessfulTime = 0.0305 s\)"),
])
def test_fmi3_do_step_out_arguments_that_are_true_end_the_run_by_name(native_fmi3_fmus, flags, said):
    with open_instance(native_fmi3_fmus[STRUT], "strut") as strut:
        event, terminate, early = flags
        with pytest.raises(FmuError, match=rf"^strut: doStep failed at t = 0\.03 s: fmi3DoStep: {said}"):
            step_flags(strut, 0.03, event, terminate, early, 0.0305)


def test_fmi_3_state_restores_and_serialises(native_fmi3_fmus):
    with open_instance(native_fmi3_fmus[STRUT]) as strut:
        strut.initialize(0.0, x=-0.01)
        saved = strut.get_state()
        before = [strut.get(name) for name in ("F", "p1", "T1")]
        data = strut.serialize_state(saved)
        strut.set(x=-0.05, v=-0.5)
        strut.do_step(0.0, 1e-3)
        assert strut.get("F") != before[0]
        strut.set_state(strut.deserialize_state(data))
        assert [strut.get(name) for name in ("F", "p1", "T1")] == before
        strut.free_state(saved)


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_a_pool_resets_fmi_3_instances_with_fmi3_reset(native_fmi3_fmus):
    setup = run_setup(protocol("step-30"), duration=0.2)
    fresh = simulate(native_fmi3_fmus, setup).frame
    with instance_pool.pooling() as pool:
        other = simulate(native_fmi3_fmus, run_setup(protocol("step-30"), duration=0.2, layers={"p_static": 8.0e6}))
        again = simulate(native_fmi3_fmus, setup).frame
        assert pool.created == 2 and pool.reused == 2
    assert not other.frame["F"].equals(fresh["F"])
    pd.testing.assert_frame_equal(again, fresh, check_exact=True)


def test_an_fmi_3_file_is_not_opened_as_fmi_2(native_fmi3_fmus):
    with pytest.raises(ValueError, match=r"is FMI 3\.0, not FMI 2\.0: open it with cosim.fmu.hosting.open_instance"):
        FmuInstance(native_fmi3_fmus[STRUT])


@pytest.mark.parametrize("keywords, message", [
    ({"flavour": "python", "fmi": 3}, "the python flavour is FMI 2.0 co-simulation only"),
    ({"flavour": "python", "interface": "me", "fmi": 3}, "not interface 'me' with FMI 3"),
])
def test_what_fmi_3_hosting_does_not_do_is_refused_by_value(keywords, message):
    with pytest.raises(ValueError, match=message):
        run_setup(protocol("step-30"), **keywords)


def test_the_python_flavour_with_fmi_3_is_refused_on_the_command_line(tmp_path, capsys):
    code = main(["run", "--protocol", "step-30", "--t-end", "0.01", "--flavour", "python", "--fmi", "3",
                 "--out", str(tmp_path), "--no-plot", "--quiet"])
    assert code != 0
    assert "the python flavour is FMI 2.0 co-simulation only" in capsys.readouterr().err
