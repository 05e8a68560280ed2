"""A Model Exchange master for the tests: fmpy's CVode, with the inputs evaluated at every call.

fmpy's own ``simulate_fmu(fmi_type="ModelExchange")`` sets continuous inputs at its output points
and in CVode's root function only, not in the right-hand side: between those calls the model sees
the input last set, while CVode steps up to (stop - start) / 50 past the output points. A
time-varying input then reaches the model late (a 10 mm road step sampled at 1 ms moved the
quarter car's wheel 11 % of its travel off co-simulation), and with event indicators CVode can stop
on "mxstep steps taken" (docs/native.md, "Model Exchange"). A tool that connects the FMU's inputs
(OpenModelica, Dymola, Simulink) evaluates them at every call; so does this driver: the inputs
are functions of time, set with every ``fmi2SetTime``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Mapping

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Model, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)
from fmpy.sundials import CVodeSolver


class _Inputs:
    """Sets the inputs at a time; CVode's root function calls ``apply`` too."""

    def __init__(self, fmu, references: dict, functions: Mapping[str, Callable[[float], float]]):
        self.fmu = fmu
        self.vrs = [references[name] for name in functions]
        self.functions = list(functions.values())

    def apply(self, t, *_, **__):
        if self.vrs:
            self.fmu.setReal(self.vrs, [float(f(t)) for f in self.functions])


def event_iteration(fmu) -> None:
    while fmu.newDiscreteStates()[0]:
        pass


class MeInstance:
    """A Model Exchange instance in continuous-time mode at t = 0, after initialisation with the
    start values and the inputs at 0; ``messages`` collects what the FMU logs."""

    def __init__(self, path: Path, unzip: Path, start_values: Mapping[str, float] | None = None,
                 inputs: Mapping[str, Callable[[float], float]] | None = None):
        self.md = read_model_description(str(path))
        self.references = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages: list[str] = []

        def log(_env, _name, _status, _category, message):
            self.messages.append(message.decode("utf-8", "replace").replace("%%", "%"))

        self._callbacks = callbacks = fmi2CallbackFunctions()  # kept as long as the instance
        callbacks.logger = fmi2CallbackLoggerTYPE(log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu = fmu = FMU2Model(guid=self.md.guid, unzipDirectory=extract(str(path), str(unzip)),
                                   modelIdentifier=self.md.modelExchange.modelIdentifier, instanceName="me")
        fmu.instantiate(callbacks=callbacks)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for name, value in (start_values or {}).items():
            fmu.setReal([self.references[name]], [value])
        self.inputs = _Inputs(fmu, self.references, inputs or {})
        self.inputs.apply(0.0)
        fmu.exitInitializationMode()
        event_iteration(fmu)
        fmu.enterContinuousTimeMode()

    def get(self, *names: str) -> list[float]:
        return self.fmu.getReal([self.references[name] for name in names])

    def set_time(self, t: float) -> None:
        self.fmu.setTime(t)
        self.inputs.apply(t)

    def free(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def run_me(path: Path, unzip: Path, inputs: Mapping[str, Callable[[float], float]], outputs: list[str],
           stop_time: float, output_interval: float = 1e-3, start_values: Mapping[str, float] | None = None,
           relative_tolerance: float = 1e-8, max_step: float | None = None):
    """The outputs at ``k output_interval`` (a structured array with ``time``) and the state
    events' times, from CVode integrating the FMU's Model Exchange interface."""
    inst = MeInstance(path, unzip, start_values, inputs)
    fmu, md = inst.fmu, inst.md
    solver = CVodeSolver(nx=md.numberOfContinuousStates, nz=md.numberOfEventIndicators,
                         get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates, get_dx=fmu.getDerivatives,
                         get_z=fmu.getEventIndicators, get_nominals=fmu.getNominalsOfContinuousStates,
                         set_time=inst.set_time, input=inst.inputs, startTime=0.0,
                         maxStep=max_step or stop_time / 50.0, relativeTolerance=relative_tolerance)
    rows, events, t, k = [(0.0, *inst.get(*outputs))], [], 0.0, 0
    while k * output_interval < stop_time - 1e-12:
        t_next = (k + 1) * output_interval
        state_event, _, t = solver.step(t, t_next)
        inst.set_time(t)
        step_event, terminate = fmu.completedIntegratorStep()
        assert not terminate
        if state_event or step_event:
            events.append(t)
            fmu.enterEventMode()
            event_iteration(fmu)
            fmu.enterContinuousTimeMode()
            solver.reset(t)
        if np.isclose(t, t_next, rtol=0.0, atol=1e-12):
            k += 1
            rows.append((t, *inst.get(*outputs)))
    inst.free()
    return np.array(rows, dtype=[("time", float)] + [(name, float) for name in outputs]), np.array(events)
