"""The FMI 3.0 native FMUs against the FMI 2.0 ones: the same C core behind another ABI.

Co-simulation equals FMI 2.0 bit for bit at the same communication step (the strut through a valve
switch, the rig and the quarter car each coupled to the strut); Model Exchange through fmpy's
CVode agrees with FMI 2.0's within the solver's tolerance; FMU states restore and serialise;
invalid parameters are fmi3Error, a refused step fmi3Discard with the state kept; every FMU
passes fmpy validate and exports the FMI 3.0 functions and nothing else."""

from __future__ import annotations

import ctypes
import hashlib
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from drivers import input_signal, refused_command_sets
import strut_physics
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from cosim.fmu.model_description_fmi3 import extra_references
from cosim.fmu.native_build_fmi3 import FMI3_FUNCTIONS, build_native_fmi3_one
from strut_fmi import registry

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc'")

DISCARD, ERROR = 2, 3  # fmi3Discard, fmi3Error (the numbers of FMI 2.0's too)
STRUT, RIG, QUARTER_CAR = "HydroPneumaticStrut", "SprungMassRig", "QuarterCar"


class Slave:
    """One co-simulation instance of an FMI 2.0 or 3.0 FMU, by variable name; the log kept."""

    def __init__(self, path, tmp_path, version: int, name: str):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.version = version
        self.messages: list[tuple[int, str]] = []
        unzipped = extract(str(path), str(tmp_path / f"{name}{version}"))
        if version == 2:
            self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipped,
                                 modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
            self.fmu.instantiate(callbacks=None)
        else:
            self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=unzipped,
                                 modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
            self.fmu.instantiate(logMessage=lambda env, status, category, message: self.messages.append(
                (status, message.decode())))

    def initialize(self, **parameters):
        if self.version == 2:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        self.set(**parameters)
        self.fmu.exitInitializationMode()

    def set(self, **values):
        for name, value in values.items():
            kind, vr = self.type[name], [self.vr[name]]
            if kind in ("Real", "Float64"):
                (self.fmu.setReal if self.version == 2 else self.fmu.setFloat64)(vr, [value])
            elif kind in ("Integer", "Int32"):
                (self.fmu.setInteger if self.version == 2 else self.fmu.setInt32)(vr, [value])
            elif kind == "Boolean":
                self.fmu.setBoolean(vr, [value])
            else:
                self.fmu.setString(vr, [value])

    def get(self, name: str) -> float:
        getter = self.fmu.getReal if self.version == 2 else self.fmu.getFloat64
        return getter([self.vr[name]])[0]

    def step(self, t: float, h: float):
        return self.fmu.doStep(t, h)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def _strut_with_valve_switch(slaves, n=400, h=1e-3):
    """The strut alone on a 50 mm 1.5 Hz sine, the spring valve switched at 0.2 s, the damper at 0.3 s."""
    (strut,) = slaves
    out = []
    w = 2 * np.pi * 1.5
    for k in range(n):
        t = k * h
        strut.set(x=0.05 * np.sin(w * t), v=0.05 * w * np.cos(w * t), spring_cmd=int(t >= 0.2),
                  damper_cmd=int(t >= 0.3))
        strut.step(t, h)
        out.append([strut.get(name) for name in ("p1", "p2", "T1", "V1", "Q1", "F")])
    return np.array(out)


def _coupled(slaves, n=500, h=1e-3, road=0.03):
    """A body model (the rig or the quarter car) on the strut, a 30 mm road step at 0.05 s: each
    step the body takes the strut's force, the strut the body's extension and rate (Jacobi)."""
    body, strut = slaves
    out = []
    for k in range(n):
        t = k * h
        strut.set(x=body.get("x"), v=body.get("v"))
        body.set(F_strut=strut.get("F"), z_road=road if t >= 0.05 else 0.0, v_road=0.0)
        body.step(t, h)
        strut.step(t, h)
        out.append([body.get("x"), body.get("v"), body.get("a_body"), strut.get("F")])
    return np.array(out)


@pytest.mark.parametrize("models, run", [
    ((STRUT,), _strut_with_valve_switch),
    ((RIG, STRUT), _coupled),
    ((QUARTER_CAR, STRUT), _coupled),
], ids=["strut-valve-switch", "rig+strut", "quarter-car+strut"])
def test_fmi3_co_simulation_equals_fmi2_bit_for_bit(native_fmus, native_fmi3_fmus, tmp_path, models, run):
    results = {}
    for version, fmus in ((2, native_fmus), (3, native_fmi3_fmus)):
        slaves = [Slave(fmus[model], tmp_path, version, model) for model in models]
        for slave in slaves:
            slave.initialize()
        results[version] = run(slaves)
        for slave in slaves:
            slave.close()
    assert np.array_equal(results[2], results[3])
    assert np.ptp(results[3][:, -1]) > 1e3  # the strut's force moved: the runs were not trivial


def test_fmi3_model_exchange_agrees_with_fmi2_model_exchange(native_fmus, native_fmi3_fmus):
    t = np.arange(0, 0.4005, 1e-3)
    w = 2 * np.pi * 1.5
    sig = input_signal(t, x=0.05 * np.sin(w * t), v=0.05 * w * np.cos(w * t), spring_cmd=(t >= 0.2).astype(int),
                  damper_cmd=(t >= 0.3).astype(int))
    out = ["F", "spring_state", "damper_state"]
    runs = []
    for fmus, call in ((native_fmus, "fmi2SetInteger"), (native_fmi3_fmus, "fmi3SetInt32")):
        with refused_command_sets(call) as refused:  # fmpy sets a changed command in continuous-time mode first
            runs.append(simulate_fmu(fmus[STRUT], fmi_type="ModelExchange", stop_time=0.4, output_interval=1e-3,
                                     input=sig, output=out, relative_tolerance=1e-6))
        assert refused
    fmi2, fmi3 = runs
    for name in ("spring_state", "damper_state"):
        switches = [run["time"][1:][np.diff(run[name]) != 0] for run in runs]
        assert len(switches[0]) == len(switches[1]) == 1 and switches[0][0] == pytest.approx(switches[1][0], abs=1e-9)
    # at an event a result has two rows of one time (before, after): compare the rows after
    after = [np.append(np.diff(run["time"]) > 0, True) for run in runs]
    t2, F2 = fmi2["time"][after[0]], fmi2["F"][after[0]]
    deviation = np.abs(np.interp(t2, fmi3["time"][after[1]], fmi3["F"][after[1]]) - F2)
    assert deviation.max() <= 1e-6 * np.ptp(F2)  # the solver's relative tolerance


def _model(path, tmp_path, messages=None):
    md = read_model_description(str(path))
    fmu = FMU3Model(guid=md.guid, unzipDirectory=extract(str(path), str(tmp_path / "me")),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
    fmu.instantiate(logMessage=lambda env, status, category, message: (messages if messages is not None else [])
                    .append((status, message.decode())))
    return md, fmu


def test_a_model_exchange_state_restores_and_serialises_in_fmi3(native_fmi3_fmus, tmp_path):
    md, fmu = _model(native_fmi3_fmus[STRUT], tmp_path)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    n = md.numberOfContinuousStates
    assert (n, md.numberOfEventIndicators) == (5, 4)  # the end stops, each valve's pending switch
    assert (fmu.getNumberOfContinuousStates(), fmu.getNumberOfEventIndicators()) == (5, 4)
    start = (ctypes.c_double * n)()
    fmu.getContinuousStates(start, n)
    chosen = (ctypes.c_double * n)(*[value * 1.01 for value in start])
    fmu.setContinuousStates(chosen, n)
    fmu.setTime(0.25)
    saved = fmu.getFMUState()
    blob = fmu.serializeFMUState(saved)
    fmu.setTime(0.5)
    fmu.setContinuousStates(start, n)
    fmu.setFMUState(fmu.deserializeFMUState(blob))
    states = (ctypes.c_double * n)()
    fmu.getContinuousStates(states, n)
    assert list(states) == list(chosen) != list(start)
    assert fmu.getFloat64([extra_references(STRUT, registry.STRUT.variables)["time"]]) == [0.25]
    fmu.freeFMUState(saved)
    fmu.terminate()
    fmu.freeInstance()


def test_a_co_simulation_state_restores_and_serialises_in_fmi3(native_fmi3_fmus, tmp_path):
    strut = Slave(native_fmi3_fmus[STRUT], tmp_path, 3, "cs")
    strut.initialize()
    _strut_with_valve_switch([strut], n=100)
    saved = strut.fmu.getFMUState()
    blob = strut.fmu.serializeFMUState(saved)
    ahead = _strut_with_valve_switch([strut], n=100)
    strut.fmu.setFMUState(strut.fmu.deserializeFMUState(blob))
    again = _strut_with_valve_switch([strut], n=100)
    assert np.array_equal(ahead, again)
    strut.fmu.freeFMUState(saved)
    strut.close()


@pytest.mark.parametrize("model, parameters, message", [
    (STRUT, {"x_min": 0.2}, r"x_min = 0.2 m outside its range"),
    (STRUT, {"gas_model": "helium"}, r"gas_model = 'helium' must be one of"),
    (RIG, {"m": 0.0}, r"m = 0.0 must be finite and > 0"),
])
def test_an_invalid_parameter_is_fmi3_error_at_initialisation_and_refuses_steps(native_fmi3_fmus, tmp_path, model,
                                                                                parameters, message):
    slave = Slave(native_fmi3_fmus[model], tmp_path, 3, model)
    with pytest.raises(FMICallException) as failure:
        slave.initialize(**parameters)
    assert failure.value.function == "fmi3ExitInitializationMode" and failure.value.status == ERROR
    with pytest.raises(FMICallException) as refused:
        slave.step(0.0, 1e-3)
    assert refused.value.status == ERROR
    errors = [text for status, text in slave.messages if status == ERROR]
    assert any(re.search(message, text) for text in errors), errors
    assert any("refused: initialisation failed" in text for text in errors)
    slave.fmu.freeInstance()


def test_a_refused_step_is_fmi3_discard_with_the_state_kept(native_fmi3_fmus, tmp_path):
    reference = Slave(native_fmi3_fmus[STRUT], tmp_path, 3, "reference")
    reference.initialize()
    expected = _strut_with_valve_switch([reference], n=100)
    reference.close()
    strut = Slave(native_fmi3_fmus[STRUT], tmp_path, 3, "strut")
    strut.initialize()
    before = _strut_with_valve_switch([strut], n=50)
    F_before = strut.get("F")
    strut.set(x=float("nan"))
    with pytest.raises(FMICallException) as failure:
        strut.step(0.05, 1e-3)
    assert failure.value.status == DISCARD
    assert strut.get("F") == F_before  # the last valid output held, never NaN
    assert any(status == DISCARD and "input x = nan is not finite" in text and "state kept at t = 0.05 s" in text
               for status, text in strut.messages)
    out = []
    w = 2 * np.pi * 1.5
    for k in range(50, 100):  # the master retries with good inputs, from where the state was kept
        t = k * 1e-3
        strut.set(x=0.05 * np.sin(w * t), v=0.05 * w * np.cos(w * t), spring_cmd=0, damper_cmd=0)
        _, _, _, last = strut.step(t, 1e-3)
        assert last == pytest.approx(t + 1e-3, abs=0)
        out.append([strut.get(name) for name in ("p1", "p2", "T1", "V1", "Q1", "F")])
    np.testing.assert_array_equal(np.vstack([before, out]), expected)
    strut.close()


def test_the_last_successful_time_of_a_discarded_step_is_its_start(native_fmi3_fmus, tmp_path):
    strut = Slave(native_fmi3_fmus[STRUT], tmp_path, 3, "strut")
    strut.initialize()
    strut.step(0.0, 1e-3)
    strut.set(x=-0.2, v=0.0)  # past the stroke
    event, terminate, early, last = (ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double())
    status = strut.fmu.dll.fmi3DoStep(strut.fmu.component, ctypes.c_double(1e-3), ctypes.c_double(1e-3),
                                      ctypes.c_bool(True), ctypes.byref(event), ctypes.byref(terminate),
                                      ctypes.byref(early), ctypes.byref(last))
    assert (status, last.value, terminate.value, event.value, early.value) == (DISCARD, 1e-3, False, False, False)
    strut.close()


def test_the_types_and_value_references_are_fmi2s(native_fmus, native_fmi3_fmus):
    for model in (STRUT, RIG, QUARTER_CAR):
        fmi2 = read_model_description(str(native_fmus[model])).modelVariables
        fmi3 = read_model_description(str(native_fmi3_fmus[model])).modelVariables
        mapped = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
        assert [(v.name, v.valueReference, mapped[v.type], v.causality, v.unit, v.start) for v in fmi2] == \
               [(v.name, v.valueReference, v.type, v.causality, v.unit, v.start) for v in fmi3[:len(fmi2)]]
        assert [v.causality for v in fmi3[len(fmi2):]][:1] == ["independent"]


def test_the_description_states_the_token_the_internal_step_and_the_version(native_fmi3_fmus):
    md = read_model_description(str(native_fmi3_fmus[STRUT]))
    assert md.fmiVersion == "3.0" and md.guid.startswith("{")  # fmpy reads instantiationToken into guid
    max_step = next(v.start for v in registry.STRUT.variables if v.name == "max_step")
    assert float(md.coSimulation.fixedInternalStepSize) == max_step == 1e-3  # the RK4's step, from the table
    assert md.version == strut_physics.__version__
    rig = read_model_description(str(native_fmi3_fmus[RIG]))
    assert rig.coSimulation.fixedInternalStepSize is None  # one RK4 step per communication step
    quarter_car = read_model_description(str(native_fmi3_fmus[QUARTER_CAR]))
    assert [u.variable.name for u in quarter_car.eventIndicators] == ["indicator.tyre_force_unclipped"]
    assert rig.modelExchange is not None and rig.numberOfContinuousStates == 3 and rig.numberOfEventIndicators == 0


def test_every_fmi3_fmu_passes_fmpy_validate_and_exports_only_fmi3(native_fmi3_fmus, tmp_path):
    for model, path in native_fmi3_fmus.items():
        assert validate_fmu(str(path)) == [], model
        library = f"{extract(str(path), str(tmp_path / model))}/binaries/x86_64-linux/{model}.so"
        listing = subprocess.run(["nm", "-D", "--defined-only", library], capture_output=True, text=True,
                                 check=True).stdout
        assert sorted(line.split()[-1] for line in listing.splitlines()) == sorted(FMI3_FUNCTIONS), model


def test_two_fmi3_builds_of_the_same_sources_are_byte_identical(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    first = build_native_fmi3_one(registry.RIG, tmp_path / "a").fmu
    second = build_native_fmi3_one(registry.RIG, tmp_path / "b").fmu
    assert hashlib.sha256(first.read_bytes()).digest() == hashlib.sha256(second.read_bytes()).digest()
    md = read_model_description(str(first))
    assert md.version == strut_physics.__version__ and md.generationDateAndTime == "2023-11-14T22:13:20Z"


def test_the_c_host_runs_fmi3_exactly_as_fmi2(native_fmus, native_fmi3_fmus, tmp_path):
    """A second master no Python touches: tests/native/c_host.c built for FMI 3.0 (-DC_HOST_FMI3),
    on the strut and the rig, gives its FMI 2.0 build's results bit for bit."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from c_host_runner import compile_host, run_host

    from cosim.inputs.signals import actuator_step

    road = actuator_step(0.03)
    fmi2_host, fmi3_host = compile_host(tmp_path), compile_host(tmp_path, fmi=3)
    _, fmi2 = run_host(fmi2_host, native_fmus, road, 0.5, 1e-3, 1, 1, tmp_path / "fmi2")
    _, fmi3 = run_host(fmi3_host, native_fmi3_fmus, road, 0.5, 1e-3, 1, 1, tmp_path / "fmi3")
    for name, column in fmi2.items():
        assert np.array_equal(column, fmi3[name]), name
    assert np.ptp(fmi3["F"]) > 1e3


def test_the_time_and_the_event_indicators_read_and_what_is_absent_refuses_by_name(native_fmi3_fmus, tmp_path):
    refs = extra_references(STRUT, registry.STRUT.variables)
    strut = Slave(native_fmi3_fmus[STRUT], tmp_path, 3, "strut")
    strut.initialize()
    strut.set(x=0.01, v=0.0)
    strut.step(0.0, 1e-3)
    strut.step(1e-3, 1e-3)
    x_min, x_max = (next(v.start for v in registry.STRUT.variables if v.name == n) for n in ("x_min", "x_max"))
    time, above, below, spring, damper, F = strut.fmu.getFloat64(
        [refs[name] for name in ("time", "indicator.x_above_x_min", "indicator.x_below_x_max",
                                 "indicator.spring_switch_due", "indicator.damper_switch_due")] + [strut.vr["F"]])
    assert (time, above, below) == (2e-3, 0.01 - x_min, x_max - 0.01) and F == strut.get("F")
    assert (spring, damper) == (-1.0, -1.0)  # no switch pending
    strut.set(damper_cmd=1)
    strut.step(2e-3, 1e-3)  # commanded at 2 ms: due 0.5 t_response(|v| = 0) = 0.0725 s later
    damper = strut.fmu.getFloat64([refs["indicator.damper_switch_due"]])[0]
    assert damper == pytest.approx(3e-3 - 2e-3 - 0.0725, abs=1e-11)
    with pytest.raises(FMICallException):
        strut.fmu.setFloat64([refs["time"]], [1.0])
    with pytest.raises(FMICallException):
        strut.fmu.getFloat32([strut.vr["F"]])
    assert strut.fmu.getInt64([]) == []  # no value reference: nothing to refuse
    errors = [text for status, text in strut.messages if status == ERROR]
    assert any(f"value reference {refs['time']} (the time or an event indicator)" in text for text in errors)
    assert any(f"value reference {strut.vr['F']} is no Float32" in text for text in errors)
    strut.close()


@pytest.mark.parametrize("model, outputs", [(RIG, ["x", "v", "z_body"]), (QUARTER_CAR, ["x", "v", "F_tyre"])])
def test_the_bodies_fmi3_model_exchange_agrees_with_fmi2(native_fmus, native_fmi3_fmus, model, outputs):
    """A 30 mm 3 Hz road from 0.2 s (the quarter car's tyre loaded and unloaded), through CVode."""
    t = np.arange(0, 1.0005, 1e-3)
    sig = input_signal(t, z_road=0.03 * (t >= 0.2) * np.sin(2 * np.pi * 3 * (t - 0.2)))
    fmi2, fmi3 = (simulate_fmu(fmus[model], fmi_type="ModelExchange", stop_time=1.0, output_interval=1e-3,
                               input=sig, output=outputs, relative_tolerance=1e-6)
                  for fmus in (native_fmus, native_fmi3_fmus))
    assert np.array_equal(fmi2["time"], fmi3["time"])
    for name in outputs:
        assert np.abs(fmi2[name] - fmi3[name]).max() <= 1e-6 * np.ptp(fmi2[name]), name
    assert np.ptp(fmi3["x"]) > 0.05
