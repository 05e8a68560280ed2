"""FMI 2.0 Model Exchange of the native bodies (SprungMassRig, QuarterCar) against their co-simulation.

Each body alone, its inputs prescribed: CVode (fmpy's, through tests/me_driver.py, which sets the
inputs at every call as a connecting tool does) against the co-simulation's RK4 at 1 ms and,
where the co-simulation step itself moves the result, at a finer step. Measured (docs/native.md,
"Model Exchange"): on smooth inputs the rig's states agree with co-simulation at 1 ms within
1.4e-5 of their range and the quarter car's within 7.5e-5 (its tyre force 5.1e-4), while the
co-simulation at 1 ms and at 0.1 ms differ by as much; through a lift-off, every switch is within
one 1 ms step of co-simulation and ME lies within 4.1e-4 of the wheel's travel of co-simulation
at 0.1 ms (co-simulation at 1 ms: 4.5e-3, its own step error through the kink). The bounds below
are a few times those measured.
"""

from __future__ import annotations

import ctypes
import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from me_driver import MeInstance, run_me

from cosim.fmu.hosting import QUARTER_CAR, RIG
from cosim.fmu.model_description import CONTINUOUS_STATES, EVENT_INDICATORS

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc'")

ROOT = Path(__file__).resolve().parents[2]
M_BODY, G = 3186.0, 9.81  # both bodies' default mass and gravity: the static force m g


def _table(functions: dict, stop_time: float, h: float) -> np.ndarray:
    t = np.arange(0.0, stop_time + h / 2, h)
    sig = np.zeros(len(t), dtype=[("time", float)] + [(name, float) for name in functions])
    sig["time"] = t
    for name, f in functions.items():
        sig[name] = [f(s) for s in t]
    return sig


def _cs(path, functions, stop_time, h, outputs, start_values=None):
    return simulate_fmu(str(path), stop_time=stop_time, output_interval=h, input=_table(functions, stop_time, h),
                        output=outputs, start_values=start_values or {})


def _deviation(reference, other, name) -> float:
    """The largest deviation of other from reference, on reference's grid, as a share of its range."""
    gap = np.abs(np.interp(reference["time"], other["time"], other[name]) - reference[name])
    return float(gap.max() / np.ptp(reference[name]))


def _sine_road(amplitude, frequency):
    w = 2 * np.pi * frequency
    return {"z_road": lambda t: amplitude * np.sin(w * t), "v_road": lambda t: amplitude * w * np.cos(w * t)}


@pytest.mark.parametrize("name", [RIG, QUARTER_CAR])
def test_the_bodies_offer_model_exchange_with_states_derivatives_and_indicators(native_fmus, name):
    md = read_model_description(str(native_fmus[name]))
    assert validate_fmu(str(native_fmus[name])) == []
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == name
    states = [state for state, _, _ in CONTINUOUS_STATES[name]]
    assert md.numberOfContinuousStates == len(states) and md.numberOfEventIndicators == EVENT_INDICATORS.get(name, 0)
    assert [d.variable.name for d in md.derivatives] == [f"der({state})" for state in states]
    assert [d.variable.derivative.name for d in md.derivatives] == states
    initial = {u.variable.name for u in md.initialUnknowns}
    assert set(states) | {f"der({state})" for state in states} <= initial


@pytest.mark.parametrize("start_values", [{}, {"tau_actuator": 0.005, "F_bearing": 500.0}],
                         ids=["plain", "actuator-lag-and-bearing-friction"])
def test_the_rig_in_model_exchange_follows_its_co_simulation_on_a_smooth_force_and_road(native_fmus, tmp_path,
                                                                                          start_values):
    w = 2 * np.pi * 0.7
    inputs = {"F_strut": lambda t: M_BODY * G + 3000.0 * np.sin(w * t), **_sine_road(0.03, 1.5)}
    outputs = ["z_body", "v_body", "x", "z_actuator"]
    cs = _cs(native_fmus[RIG], inputs, 2.0, 1e-3, outputs, start_values)
    me, events = run_me(native_fmus[RIG], tmp_path, inputs, outputs, 2.0, start_values=start_values)
    assert len(events) == 0
    for name in outputs:
        assert _deviation(cs, me, name) < 1e-4, name  # measured at most 2.2e-5 (z_actuator, plain)


def test_the_quarter_car_in_model_exchange_follows_its_co_simulation_on_a_smooth_force_and_road(native_fmus,
                                                                                               tmp_path):
    w = 2 * np.pi * 1.3
    inputs = {"F_strut": lambda t: M_BODY * G + 2000.0 * np.sin(w * t), **_sine_road(0.02, 2.0)}
    outputs = ["z_body", "z_wheel", "x", "F_tyre"]
    cs = _cs(native_fmus[QUARTER_CAR], inputs, 2.0, 1e-3, outputs)
    me, events = run_me(native_fmus[QUARTER_CAR], tmp_path, inputs, outputs, 2.0)
    assert len(events) == 0 and cs["F_tyre"].min() > 0.0  # the wheel stays on the road
    for name, bound in (("z_body", 1e-4), ("z_wheel", 5e-4), ("x", 5e-4), ("F_tyre", 2e-3)):
        assert _deviation(cs, me, name) < bound, name  # measured 6.3e-6, 7.5e-5, 2.2e-5, 5.1e-4


def _pothole(depth=0.05, length=0.04, start=0.1):
    """A smooth dip of the road (half a cosine down and up): the wheel cannot follow it down."""
    def z(t):
        s = min(max((t - start) / length, 0.0), 1.0)
        return -depth * 0.5 * (1.0 - np.cos(2 * np.pi * s))

    def v(t):
        s = (t - start) / length
        return -depth * np.pi / length * np.sin(2 * np.pi * s) if 0.0 < s < 1.0 else 0.0
    return {"z_road": z, "v_road": v}


def _switches(result) -> tuple[np.ndarray, np.ndarray]:
    """The first samples with the wheel off the road and back on it."""
    off = result["F_tyre"] <= 0.0
    return result["time"][1:][off[1:] & ~off[:-1]], result["time"][1:][~off[1:] & off[:-1]]


def test_the_quarter_car_in_model_exchange_lifts_off_and_lands_when_its_co_simulation_does(native_fmus,
                                                                                          tmp_path):
    inputs, outputs = _pothole(), ["z_wheel", "F_tyre"]
    cs = _cs(native_fmus[QUARTER_CAR], inputs, 0.5, 1e-3, outputs)
    fine = _cs(native_fmus[QUARTER_CAR], inputs, 0.5, 1e-4, outputs)
    me, events = run_me(native_fmus[QUARTER_CAR], tmp_path, inputs, outputs, 0.5)
    lift_off, landing = _switches(cs)
    assert len(lift_off) == len(landing) == 2  # the wheel bounces once after landing
    # ME stops at each crossing (the event indicator); co-simulation sees it at a sample
    switches = np.sort(np.concatenate([lift_off, landing]))
    assert len(events) == len(switches)
    assert np.abs(events - switches).max() < 1e-3, (events, switches)  # within one step
    assert [len(s) for s in _switches(me)] == [2, 2]
    for name, bound in (("z_wheel", 1e-2), ("F_tyre", 4e-2)):
        assert _deviation(cs, me, name) < bound, name  # measured 4.5e-3, 2.0e-2: the 1 ms step's own error
    for name, bound in (("z_wheel", 1.5e-3), ("F_tyre", 5e-3)):
        assert _deviation(me, fine, name) < bound, name  # measured 4.1e-4, 1.6e-3


def test_a_road_step_declared_as_an_input_event_agrees_through_fmpy_s_own_model_exchange(native_fmus):
    """fmpy's simulate_fmu in ME, with the step at 0.1 s given as an event (the time twice): ME
    and co-simulation agree (the quarter car's first comparison, with the step sampled, did not)."""
    sig = np.array([(0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.1, 0.01, 0.0), (1.0, 0.01, 0.0)],
                   dtype=[("time", float), ("z_road", float), ("v_road", float)])
    runs = [simulate_fmu(str(native_fmus[QUARTER_CAR]), fmi_type=kind, stop_time=1.0, output_interval=1e-3,
                         input=sig, output=["z_wheel"], relative_tolerance=1e-8, start_values={"F_strut": M_BODY * G})
            for kind in ("CoSimulation", "ModelExchange")]
    assert np.ptp(runs[0]["z_wheel"]) > 0.015  # the wheel rings up past the 10 mm step
    assert _deviation(runs[0], runs[1], "z_wheel") < 1e-4  # measured 1.0e-6


def _recorded_strut(case: str, stop_time: float) -> dict:
    """The strut force and the road of a reference case (a coupled co-simulation), linear in time."""
    path = ROOT / "reference_data" / "cases" / f"{case}.csv.gz"
    with gzip.open(path, "rt") as f:
        data = np.genfromtxt(f, delimiter=",", names=True)
    data = data[data["time"] <= stop_time + 1e-9]
    t = data["time"]
    return {name: (lambda column: (lambda s: float(np.interp(s, t, column))))(data[column_name])
            for name, column_name in (("F_strut", "F"), ("z_road", "z_road"), ("v_road", "v_road"))}


def test_the_rig_in_model_exchange_driven_by_a_recorded_strut_force_follows_its_co_simulation(native_fmus,
                                                                                             tmp_path):
    """The strut's force on Belgian paving, recorded from a coupled run, drives the rig in both
    interfaces (the coupled loop of two ME FMUs is no fmpy case)."""
    inputs = _recorded_strut("belgian-25_c04_spring-on_damper-on", 2.0)
    outputs = ["z_body", "v_body", "x"]
    cs = _cs(native_fmus[RIG], inputs, 2.0, 1e-3, outputs)
    me, _ = run_me(native_fmus[RIG], tmp_path, inputs, outputs, 2.0, max_step=2e-3)
    for name, bound in (("z_body", 2e-4), ("v_body", 2e-3), ("x", 3e-3)):
        assert _deviation(cs, me, name) < bound, name


@pytest.mark.parametrize("name, start_values, force", [
    (RIG, {}, None), (RIG, {"m": 3000.0}, 3000.0 * G), (RIG, {"F_static": 30e3}, 30e3),
    (QUARTER_CAR, {}, None), (QUARTER_CAR, {"m_body": 3000.0}, 3000.0 * G), (QUARTER_CAR, {"F_static": 30e3}, 30e3)],
    ids=["rig-unconnected", "rig-m-g", "rig-F_static", "car-unconnected", "car-m-g", "car-F_static"])
def test_a_body_at_rest_stays_exactly_at_rest_in_model_exchange(native_fmus, name, start_values, force):
    """The static force follows the mass unless F_static is set; an unconnected strut holds the body."""
    inputs = {"z_road": lambda t: 0.0, "v_road": lambda t: 0.0}
    if force is not None:
        inputs["F_strut"] = lambda t: force
    outputs = ["z_body", "v_body", "x"] + (["z_wheel", "v_wheel"] if name == QUARTER_CAR else [])
    result = simulate_fmu(str(native_fmus[name]), fmi_type="ModelExchange", stop_time=10.0, output_interval=0.01,
                          input=_table(inputs, 10.0, 1.0), output=outputs, start_values=start_values)
    for output in outputs:
        np.testing.assert_array_equal(result[output], 0.0, err_msg=output)


@pytest.mark.parametrize("name", [RIG, QUARTER_CAR])
def test_a_body_s_model_exchange_state_restores_and_serialises(native_fmus, tmp_path, name):
    """Into the instance it was taken from, and, serialised, into another one of the same parameters."""
    start_values = {"tau_actuator": 0.01} if name == RIG else {}
    instances = [MeInstance(native_fmus[name], tmp_path / str(i), start_values) for i in range(2)]
    n = instances[0].md.numberOfContinuousStates
    vector = lambda values=(): (ctypes.c_double * n)(*values)  # noqa: E731
    try:
        fmu = instances[0].fmu
        chosen = vector([0.01 * (i + 1) for i in range(n)])
        fmu.setContinuousStates(chosen, n)
        derivatives = vector()
        fmu.getDerivatives(derivatives, n)
        blob = fmu.serializeFMUstate(saved := fmu.getFMUState())
        fmu.setTime(0.5)
        fmu.setContinuousStates(vector(), n)
        fmu.setFMUState(saved)
        fmu.freeFMUState(saved)
        for inst in instances:
            if inst is not instances[0]:
                inst.fmu.setFMUState(restored := inst.fmu.deSerializeFMUstate(blob))
                inst.fmu.freeFMUState(restored)
            states, after = vector(), vector()
            inst.fmu.getContinuousStates(states, n)
            inst.fmu.getDerivatives(after, n)
            assert list(states) == list(chosen) and list(after) == list(derivatives)
            assert inst.get("z_body", "v_body") == [0.01, 0.02]
    finally:
        for inst in instances:
            inst.free()


def test_the_rig_s_actuator_limit_stops_model_exchange_as_it_refuses_a_step(native_fmus, tmp_path):
    inst = MeInstance(native_fmus[RIG], tmp_path, {"F_actuator_max": 100e3})
    try:
        n = inst.md.numberOfContinuousStates
        inst.fmu.setReal([inst.references["F_strut"]], [120e3])
        with pytest.raises(Exception):  # noqa: B017 - fmpy's FMICallException
            inst.fmu.getDerivatives((ctypes.c_double * n)(), n)
        assert "|F_strut| = 120000.0 N exceeds the actuator's limit F_actuator_max = 100000.0 N" in inst.messages[-1]
    finally:
        inst.free()


@pytest.mark.parametrize("name", [RIG, QUARTER_CAR])
def test_an_input_that_jumps_at_an_event_asks_the_solver_to_restart(native_fmus, tmp_path, name):
    """valuesOfContinuousStatesChanged where an input jumped (a master that restarts its solver on
    that flag only, as Reference-FMUs' fmusim, would integrate on across the jump), not otherwise."""
    inst = MeInstance(native_fmus[name], tmp_path)
    try:
        fmu, z_road = inst.fmu, inst.references["z_road"]
        flags = []
        for value in (0.0, 0.01, 0.01):
            fmu.enterEventMode()
            fmu.setReal([z_road], [value])
            flags.append(fmu.newDiscreteStates()[3])  # valuesOfContinuousStatesChanged
            fmu.enterContinuousTimeMode()
        assert flags == [False, True, False]
    finally:
        inst.free()
