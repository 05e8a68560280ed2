"""The harness's --interface and --fmi: the strut through FMI 2.0 Model Exchange on fmpy's CVode
against its co-simulation, validate's per-case tolerance met, the coupled runs, the FMI 3 files,
and the values refused."""

from __future__ import annotations

import json
import math
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.harness.case import run_setup
from cosim.harness.master import simulate
from cosim.harness.runner import run_case
from cosim.harness.traces import load_trace
from cosim.inputs.protocols import protocol
from cosim.validation import validate

CASES = Path(__file__).resolve().parents[2] / "reference_data" / "cases"


def _root(native_fmus) -> Path:
    return Path(native_fmus["HydroPneumaticStrut"]).parents[1]


def _switch_times(frame, column):
    return frame["time"].to_numpy()[1:][np.diff(frame[column].to_numpy()) != 0]


def test_a_trace_through_model_exchange_switches_and_forces_as_its_co_simulation(native_fmus):
    """valve-timing's first 4 s: both valves commanded at 1.6 s and 3.2 s (a split step each), the
    delayed switches in ME on the same grid point as in co-simulation, the force within 1 % of its
    range (ME is the limit the co-simulation step converges to, docs/native.md)."""
    trace = load_trace(CASES / "valve-timing.csv.gz")
    cs = simulate(native_fmus, run_setup(trace, duration=4.0))
    me = simulate(native_fmus, run_setup(trace, duration=4.0, interface="me", rtol=1e-6))
    assert me.ok and me.info.interfaces == {"strut": "me"} and me.info.rtol == 1e-6
    assert me.info.me_events >= 4 and me.info.fmus["strut"]["interface"] == "me"
    for valve in ("spring_state", "damper_state"):
        assert len(_switch_times(cs.frame, valve)) == 2
        np.testing.assert_allclose(_switch_times(me.frame, valve), _switch_times(cs.frame, valve), atol=1e-3 + 1e-9)
    assert len(me.frame) == len(cs.frame)
    deviation = np.abs(me.frame["F"].to_numpy() - cs.frame["F"].to_numpy())
    assert deviation.max() < 0.01 * np.ptp(cs.frame["F"])


@pytest.mark.parametrize("case, duration", [("step-30", 2.0), ("step-60", 2.0), ("belgian-25", 5.0),
                                            ("valve-timing", None)])
def test_model_exchange_forces_within_half_a_percent_of_converged_co_simulation(native_fmus, case, duration):
    """The steps and the Belgian paving on the rig, and valve-timing's 16 switches of each valve
    (the spring's delay from the force across it, the damper's from |v|): the strut in ME at the
    default rtol against co-simulation at the same 1 ms communication step with a 0.1 ms internal
    step, where it has converged. Measured: 0.003 % of the force range on the steps, 0.001 % on the
    paving, 0.037 % on valve-timing, whose co-simulation at a 1 ms internal step is itself 0.54 %
    off (a switch lands on its internal-step grid). The bound, 0.1 %, is a few times the largest of
    those and a fifth of the issue's 0.5 %; every switch lands on the row it does in co-simulation
    at 1 ms."""
    source = load_trace(CASES / f"{case}.csv.gz") if case == "valve-timing" else protocol(case)
    setup = run_setup(source, duration=duration)
    cs = simulate(native_fmus, setup)
    converged = simulate(native_fmus, setup.but(parameters=(*setup.parameters, {"max_step": 1e-4})))
    me = simulate(native_fmus, setup.but(interface="me"))
    assert me.ok and converged.ok and len(me.frame) == len(cs.frame)
    F = converged.frame["F"].to_numpy()
    assert np.abs(me.frame["F"].to_numpy() - F).max() < 0.001 * np.ptp(F)
    for valve in ("spring_state", "damper_state"):
        np.testing.assert_array_equal(_switch_times(me.frame, valve), _switch_times(cs.frame, valve))
    if case == "valve-timing":
        assert all(len(_switch_times(cs.frame, valve)) == 16 for valve in ("spring_state", "damper_state"))


def test_a_coupled_run_puts_the_strut_in_model_exchange_and_says_the_body_runs_co_simulation(native_fmus):
    setup = run_setup(protocol("step-30"), duration=1.0)
    cs = simulate(native_fmus, setup)
    me = simulate(native_fmus, setup.but(interface="me"))
    assert me.ok and me.info.interfaces == {"strut": "me", "rig": "cs"}
    z_cs, z_me = cs.frame["z_body"].to_numpy(), me.frame["z_body"].to_numpy()
    assert np.abs(z_me - z_cs).max() < 0.01 * np.ptp(z_cs)
    F_cs = cs.frame["F"].to_numpy()
    assert np.abs(me.frame["F"].to_numpy() - F_cs).max() < 0.01 * np.ptp(F_cs)


def test_the_command_line_says_which_interface_each_fmu_ran(native_fmus, tmp_path, capsys):
    code = main(["run", "--protocol", "step-30", "--t-end", "0.2", "--interface", "me", "--out", str(tmp_path),
                 "--fmu-dir", str(_root(native_fmus)), "--no-plot", "--quiet"])
    said = capsys.readouterr().out
    assert code == 0
    assert "strut Model Exchange (fmpy's CVode, rtol 1e-08" in said and "rig co-simulation" in said
    sidecar = json.loads((tmp_path / "step-30.json").read_text())
    assert sidecar["run"]["interfaces"] == {"strut": "me", "rig": "cs"}


def test_validate_through_model_exchange_reports_the_tolerance_each_case_meets(native_fmus, tmp_path):
    """spring-characteristic_spring-on meets its own tolerance in ME; valve-timing does not (T1
    and T2 about 1 K off the reference, co-simulation at 1 ms, after a switch: x20.2 at rtol 1e-8,
    where co-simulation at 0.1 ms meets x20.6; docs/validation.md) and comes back with the factor
    it meets, which the exit code counts."""
    folder = tmp_path / "cases"
    folder.mkdir()
    for name in ("spring-characteristic_spring-on", "valve-timing"):
        for suffix in (".csv.gz", ".json"):
            shutil.copy(CASES / f"{name}{suffix}", folder)
    results, _ = validate.validate_folder(folder, _root(native_fmus), tmp_path / "out", interface="me",
                                          include_simulated=True)
    by_name = {r.name: r for r in results}
    assert by_name["spring-characteristic_spring-on"].passed and by_name["spring-characteristic_spring-on"].met == 1.0
    timing = by_name["valve-timing"]
    assert timing.failed and 1.0 < timing.met < math.inf
    assert validate.exit_code(results) == 1
    report = validate.write_markdown(results, tmp_path / "validation.md", folder).read_text()
    assert "tolerance met" in report and f"x{timing.met:.3g}" in report
    assert "interface me: 1 of 2 cases meet their tolerance, 1 only widened" in validate.met_summary(results)


def test_valve_timing_fails_co_simulation_converged_in_its_step_as_it_fails_model_exchange(native_fmus, tmp_path):
    """What ME misses on valve-timing is the reference's own step: its outputs are co-simulation
    at a 1 ms internal step, and co-simulation at 0.1 ms (the converged run, which ME's force
    follows within 0.04 % of its range) misses the case's T1 tube by the same factor as ME
    (measured x20.6 and x20.2), where co-simulation at 1 ms meets it."""
    folder = tmp_path / "cases"
    folder.mkdir()
    for suffix in (".csv.gz", ".json"):
        shutil.copy(CASES / f"valve-timing{suffix}", folder)
    runs = {label: validate.validate_folder(folder, _root(native_fmus), tmp_path / label, interface=interface,
                                            parameters=[layer], include_simulated=True)[0][0]
            for label, interface, layer in (("cs-1ms", "cs", {}), ("cs-0.1ms", "cs", {"strut.max_step": 1e-4}),
                                            ("me", "me", {}))}
    assert runs["cs-1ms"].passed
    assert runs["cs-0.1ms"].failed and runs["me"].failed
    assert runs["me"].met == pytest.approx(runs["cs-0.1ms"].met, rel=0.15)


def test_the_factor_a_tube_meets_is_the_smallest_that_passes():
    t = np.linspace(0.0, 1.0, 1001)
    measured = np.sin(2 * np.pi * t)
    simulated = measured + 0.03 * np.exp(-((t - 0.5) / 0.01) ** 2)  # a 0.03 bump at 0.5 s
    criteria = {"abs": 0.01, "rel": 0.0, "time": 0.0, "outside_max": 0.0}
    factor = validate.tube_factor(t, measured, simulated, criteria)
    assert factor == pytest.approx(3.0, rel=0.011)
    wider = {**criteria, "abs": 0.01 * factor}
    narrower = {**criteria, "abs": 0.01 * factor / 1.03}
    assert validate.check_signal("c", "y", t, measured, simulated, wider)[0].passed
    assert not validate.check_signal("c", "y", t, measured, simulated, narrower)[0].passed


def _without_model_exchange(fmu: Path, out: Path) -> Path:
    """A copy of an FMU whose model description offers co-simulation only."""
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(out, "w") as copy:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                start, end = text.index("<ModelExchange"), text.index("</ModelExchange>") + len("</ModelExchange>")
                data = (text[:start] + text[end:]).encode()
            copy.writestr(item, data)
    return out


def test_a_case_whose_strut_offers_no_model_exchange_is_not_applicable_not_failed(native_fmus, tmp_path):
    fmus = tmp_path / "fmu" / "native"
    fmus.mkdir(parents=True)
    for path in native_fmus.values():
        shutil.copy(path, fmus)
    _without_model_exchange(Path(native_fmus["HydroPneumaticStrut"]), fmus / "HydroPneumaticStrut.fmu")
    result = validate.validate_case(CASES / "spring-characteristic_spring-on.csv.gz", tmp_path / "fmu", interface="me")
    assert result.not_applicable is not None and "offers no Model Exchange" in result.not_applicable
    assert not result.failed and validate.exit_code([result]) == 0
    assert validate.table_rows([result])[0][-1] == "n/a"


@pytest.mark.parametrize("keywords, message", [
    ({"interface": "fmi"}, "interface = 'fmi': choose one of cs, me"),
    ({"fmi": 4}, "fmi = 4: choose FMI version 2 or 3"),
    ({"rtol": 0.0}, "rtol = 0.0 must be a number in (0, 1)"),
    ({"flavour": "python", "interface": "me"}, "the python flavour is FMI 2.0 co-simulation only"),
])
def test_a_hosting_choice_that_cannot_run_is_refused_by_value(keywords, message):
    trace = load_trace(CASES / "valve-timing.csv.gz")
    with pytest.raises(ValueError) as refused:
        run_setup(trace, **keywords)
    assert message in str(refused.value)


def test_fmi_3_takes_its_files_from_one_folder_and_a_missing_one_says_how_to_build_it(tmp_path):
    from cosim.fmu.hosting import fmu_folder, fmu_paths

    assert fmu_folder(tmp_path, "native", 3) == tmp_path / "native-fmi3"
    strut = fmu_paths(tmp_path, "native", 3)["HydroPneumaticStrut"]
    assert strut == tmp_path / "native-fmi3" / "HydroPneumaticStrut.fmu"
    with pytest.raises(FileNotFoundError, match="native-fmi3/HydroPneumaticStrut.fmu not found: build it with"):
        run_case(protocol="step-30", t_end=0.01, out=tmp_path / "out", fmu_dir=tmp_path, fmi=3, plot=False,
                 progress=False)


def test_bad_interface_options_are_refused_on_the_command_line(capsys):
    for option in (["--interface", "xyz"], ["--fmi", "4"]):
        with pytest.raises(SystemExit) as stopped:
            main(["run", "--protocol", "step-30", *option])
        assert stopped.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_the_stiff_strut_under_a_body_keeps_its_gas_temperature_in_model_exchange(native_fmus):
    """The stiff-spring sweep's first 10 s (SDOF): the body's x leaves the held line at nearly every
    step, so each point is an event and a CVode restart, and each restart's local error is accepted
    up to rtol |T1|. At the default rtol (1e-8) T1 stays within 0.1 K of co-simulation at 1 ms and x
    within 0.05 mm (measured 0.049 K and 0.020 mm); at rtol 1e-6 they drifted 0.75 K and 0.38 mm."""
    trace = load_trace(CASES / "sweep_spring-on_damper-off.csv.gz")
    cs = simulate(native_fmus, run_setup(trace, duration=10.0)).frame
    me = simulate(native_fmus, run_setup(trace, duration=10.0, interface="me")).frame
    assert len(me) == len(cs) == 10001
    assert np.abs(me["T1"].to_numpy() - cs["T1"].to_numpy()).max() < 0.1
    assert np.abs(me["x"].to_numpy() - cs["x"].to_numpy()).max() < 5e-5


def test_a_jump_of_x_at_a_communication_point_moves_the_gas_as_in_co_simulation(native_fmus):
    """x held at 0 (v = 0), then 20 mm of compression at once at 0.5 s: the co-simulation strut
    moves the gas adiabatically as the new x arrives, the ME strut in the first step of an event
    before the row's outputs are read (docs/harness.md, "FMI interfaces and versions"); the two
    agree in the row of the jump and after it."""
    from cosim.harness.case import RunSetup
    from cosim.inputs.motion import CommandSchedule, SampledMotion

    t = np.arange(0.0, 0.6001, 1e-3)
    motion = SampledMotion(t, np.where(t >= 0.5, -0.02, 0.0), np.zeros_like(t), "a jump")
    setup = RunSetup("rig", motion, 0.6, 1e-3, 0.0, {"spring_cmd": CommandSchedule.constant(1)})
    cs, me = simulate(native_fmus, setup).frame, simulate(native_fmus, setup.but(interface="me")).frame
    jump = 500
    assert cs["T1"][jump] - cs["T1"][jump - 1] > 20.0  # the adiabatic heating of the jump, in that row
    assert me["T1"][jump] == pytest.approx(cs["T1"][jump], rel=1e-6)  # and in ME's
    for column in ("T1", "F", "p1"):
        assert me[column][jump + 1] == pytest.approx(cs[column][jump + 1], rel=1e-5)
        assert me[column].iloc[-1] == pytest.approx(cs[column].iloc[-1], rel=1e-4)
