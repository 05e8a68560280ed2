"""Error semantics of the native strut's FMI 2.0 Model Exchange interface: each misuse and each bad
value is refused through the FMI status (fmi2Error) with a log message that names the quantity and
its value, the host is never crashed, and what the solver holds is not lost."""

from __future__ import annotations

import ctypes
import shutil

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc'")

ERROR = 3  # fmi2Error
_libc = ctypes.CDLL(None)
_libc.calloc.restype, _libc.calloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


class Instance:
    """An instance of the strut with its log kept (Model Exchange unless ``kind`` says otherwise)."""

    def __init__(self, path, folder, kind=FMU2Model):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages: list[str] = []
        self._callbacks = callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(lambda _e, _n, _s, _c, m: self.messages.append(m.decode()))
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_libc.free)
        identifier = (self.md.modelExchange if kind is FMU2Model else self.md.coSimulation).modelIdentifier
        self.fmu = kind(guid=self.md.guid, unzipDirectory=extract(str(path), str(folder)),
                        modelIdentifier=identifier, instanceName="strut")
        self.fmu.instantiate(loggingOn=True, callbacks=callbacks)
        self.n = self.md.numberOfContinuousStates

    def start(self, **reals):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if reals:
            self.fmu.setReal([self.vr[name] for name in reals], list(reals.values()))
        self.fmu.exitInitializationMode()
        if isinstance(self.fmu, FMU2Model):
            self.fmu.newDiscreteStates()
            self.fmu.enterContinuousTimeMode()

    def states(self):
        x = (ctypes.c_double * self.n)()
        self.fmu.getContinuousStates(x, self.n)
        return list(x)

    def refused(self, call, *args) -> str:
        """The call fails with fmi2Error; returns the log message it left."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as failure:
            getattr(self.fmu, call)(*args)
        assert failure.value.status == ERROR
        assert len(self.messages) > before, f"{call} failed without a log message"
        return " ".join(self.messages[before:])

    def free(self):
        self.fmu.freeInstance()


@pytest.fixture
def strut(native_fmus, tmp_path):
    instance = Instance(native_fmus["HydroPneumaticStrut"], tmp_path / "me")
    yield instance
    instance.free()


def test_an_invalid_parameter_fails_initialisation_naming_it(strut):
    strut.fmu.setupExperiment(startTime=0.0)
    strut.fmu.enterInitializationMode()
    strut.fmu.setReal([strut.vr["max_step"]], [-1.0])
    message = strut.refused("exitInitializationMode")
    assert "max_step" in message and "-1" in message


def test_a_non_finite_state_is_refused_and_the_solver_s_states_kept(strut):
    strut.start()
    kept = strut.states()
    bad = (ctypes.c_double * strut.n)(*kept)
    bad[2] = float("nan")
    assert "continuous state 2 = nan is not finite" in strut.refused("setContinuousStates", bad, strut.n)
    assert strut.states() == kept


def test_a_valve_command_changed_in_continuous_time_is_refused_and_the_valve_kept(strut):
    strut.start()
    message = strut.refused("setInteger", [strut.vr["spring_cmd"]], [1])
    assert "spring_cmd = 1 changes in event mode only" in message
    assert strut.fmu.getInteger([strut.vr["spring_cmd"]]) == [0]


def test_derivatives_at_a_state_outside_the_gas_law_are_an_error_naming_the_temperature(strut):
    strut.start()
    hot = (ctypes.c_double * strut.n)(*strut.states())
    hot[0] = 700.0  # state.T1, K: above the BWR fit's 600 K
    strut.fmu.setContinuousStates(hot, strut.n)
    dx = (ctypes.c_double * strut.n)()
    message = strut.refused("getDerivatives", dx, strut.n)
    assert "T = 700" in message and "600" in message


def test_an_extension_past_the_stroke_is_an_error_naming_x(strut):
    strut.start()
    strut.fmu.setReal([strut.vr["x"]], [-0.2])
    dx = (ctypes.c_double * strut.n)()
    assert "x = -0.2 m" in strut.refused("getDerivatives", dx, strut.n)


def test_a_wrong_number_of_states_is_refused_naming_both_counts(strut):
    strut.start()
    x = (ctypes.c_double * 3)()
    assert f"3 values asked for, HydroPneumaticStrut has {strut.n}" in strut.refused("getContinuousStates", x, 3)


def test_model_exchange_calls_on_a_co_simulation_instance_are_refused(native_fmus, tmp_path):
    cs = Instance(native_fmus["HydroPneumaticStrut"], tmp_path / "cs", kind=FMU2Slave)
    try:
        cs.start()
        # FMU2Slave binds no ME functions: call the export through the same library
        enter_event_mode = cs.fmu.dll.fmi2EnterEventMode
        enter_event_mode.argtypes, enter_event_mode.restype = [ctypes.c_void_p], ctypes.c_int
        status = enter_event_mode(cs.fmu.component)
        assert status == ERROR
        assert any("this instance is a co-simulation one" in m for m in cs.messages)
    finally:
        cs.free()
