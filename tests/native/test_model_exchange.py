"""FMI 2.0 Model Exchange of the native strut FMU, through fmpy's CVode, against their co-simulation.

The first test drives it through ``fmpy.simulate_fmu``, as a user might first try: fmpy sets the
inputs at its output points and in its root function only, so they reach the model late, and its
root function sets a changed valve command in continuous-time mode, which the FMU refuses
(fmpy reports the refused ``fmi2SetInteger`` from its callback; docs/native.md, "Driving an ME
FMU from fmpy"). Measured there: 1.2 % of the force range off co-simulation at 1 ms, the bound
below. The issue's 0.5 % is held through the harness's loop, which sets the inputs at every
evaluation (tests/harness/test_interfaces.py: within 0.1 %)."""

from __future__ import annotations

import ctypes
import shutil

import numpy as np
import pytest
from drivers import input_signal, refused_command_sets
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc'")


def test_the_strut_in_model_exchange_switches_its_valve_when_the_co_simulation_does(native_fmus):
    t = np.arange(0, 0.4005, 1e-3)
    w = 2 * np.pi * 1.5
    sig = input_signal(t, x=0.05 * np.sin(w * t), v=0.05 * w * np.cos(w * t), spring_cmd=(t >= 0.2).astype(int),
                  damper_cmd=(t >= 0.3).astype(int))
    out = ["F", "spring_state", "damper_state"]
    cs = simulate_fmu(native_fmus["HydroPneumaticStrut"], stop_time=0.4, output_interval=1e-3, input=sig, output=out)
    with refused_command_sets("fmi2SetInteger") as refused:
        me = simulate_fmu(native_fmus["HydroPneumaticStrut"], fmi_type="ModelExchange", stop_time=0.4,
                          output_interval=1e-3, input=sig, output=out, relative_tolerance=1e-6)
    assert refused  # fmpy's root function set the changed commands in continuous-time mode first
    for name in ("spring_state", "damper_state"):
        t_cs = cs["time"][1:][np.diff(cs[name]) != 0]
        t_me = me["time"][1:][np.diff(me[name]) != 0]
        assert len(t_cs) == len(t_me) == 1 and abs(t_cs[0] - t_me[0]) <= 1e-3 + 1e-9, (name, t_cs, t_me)
    deviation = np.abs(np.interp(cs["time"], me["time"], me["F"]) - cs["F"])
    assert deviation.max() < 0.015 * np.ptp(cs["F"])


def _valve_switches(path, interface: str, h: float, t_end: float, commands: dict[str, float]):
    """The strut on a 50 mm 1.5 Hz sine, each valve commanded shut at its time: the sample times at
    which its state changes, co-simulation (the FMU's RK4, internal step h) or Model Exchange (the
    harness's CVode loop, commands switched in event mode)."""
    from cosim.fmu.hosting import open_instance
    from cosim.fmu.model_exchange import MeInstance
    from cosim.fmu.ports import Port

    w = 2 * np.pi * 1.5
    inst = MeInstance(path, "me", hold=(("x", "v"),)) if interface == "me" else open_instance(path, "cs")
    inst.initialize(0.0, x=0.0, v=0.05 * w)
    ports = {name: Port(inst, (name,), "Integer") for name in commands}
    states = []
    n = int(round(t_end / h))
    for k in range(n + 1):
        t = k * h
        inst.set(x=0.05 * np.sin(w * t), v=0.05 * w * np.cos(w * t))
        for name, t_command in commands.items():
            if abs(t - t_command) < h / 2:
                inst.switch(ports[name], 1) if interface == "me" else ports[name].set(1)
        states.append((inst.get("spring_state"), inst.get("damper_state")))
        if k < n:
            inst.advance(t, h) if interface == "me" else inst.do_step(t, h)
    inst.free()
    states = np.array(states)
    t = np.arange(n + 1) * h
    return [t[1:][np.diff(states[:, j]) != 0] for j in range(2)]


def test_model_exchange_switches_each_valve_within_one_internal_step_of_co_simulation(native_fmus):
    """Both delay laws: the spring valve's from the force across it, the damper valve's from |v|,
    each recomputed from the state while the switch waits, in co-simulation at every internal step
    (here 0.1 ms), in ME by its event indicator. A delay fixed at the command instead (a time
    event) switches the spring 0.6 ms and the damper 31 ms late here."""
    h, commands = 1e-4, {"spring_cmd": 0.2, "damper_cmd": 0.5}
    cs = _valve_switches(native_fmus["HydroPneumaticStrut"], "cs", h, 0.62, commands)
    me = _valve_switches(native_fmus["HydroPneumaticStrut"], "me", h, 0.62, commands)
    for name, t_cs, t_me in zip(commands, cs, me):
        assert len(t_cs) == len(t_me) == 1, (name, t_cs, t_me)
        assert abs(t_me[0] - t_cs[0]) <= h + 1e-9, (name, t_cs, t_me)


def test_a_model_exchange_state_restores_and_serialises(native_fmus, tmp_path):
    path = native_fmus["HydroPneumaticStrut"]
    md = read_model_description(str(path))
    from fmpy import extract

    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(str(path), str(tmp_path / "qc")),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="qc")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    n = md.numberOfContinuousStates
    start = (ctypes.c_double * n)()
    fmu.getContinuousStates(start, n)
    chosen = (ctypes.c_double * n)(*[value * 1.01 for value in start])
    fmu.setContinuousStates(chosen, n)
    saved = fmu.getFMUState()
    blob = fmu.serializeFMUstate(saved)
    fmu.setTime(0.5)
    fmu.setContinuousStates(start, n)
    fmu.setFMUState(fmu.deSerializeFMUstate(blob))
    states = (ctypes.c_double * n)()
    fmu.getContinuousStates(states, n)
    assert list(states) == list(chosen) != list(start)
    fmu.freeFMUState(saved)
    fmu.terminate()
    fmu.freeInstance()
