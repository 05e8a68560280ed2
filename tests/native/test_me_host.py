"""The native strut's FMI 2.0 Model Exchange interface in a master of the suite's own
(tests/native/me_host.c: C, no Python in the loop, fixed-step RK4 with time, state and step events),
against the co-simulation interface and against fmpy's CVode; and the same host built on FMI 3.0's
calls (-DME_HOST_FMI3) against itself on FMI 2.0, the strut and the quarter car.

Measured (docs/native.md, "A second Model Exchange master"): with the displacement carried along
its rate over each 1 ms step, as a co-simulation step carries it, the ME host's RK4 reproduces a
co-simulation loop that sets each step's inputs before it reads the force: to round-off (2e-11 N of
30 kN) where the velocity holds, within 0.7 N where it jumps by 0.4 m/s, within 1.8e-6 of the
force range on a sine past the end stops (12 state events), and within 0.25 % of it across two
delayed valve switches, which land on the same sample. The ME host at 1 ms is within 5e-5 of the
range of CVode at 1e-6."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

sys.path.insert(0, str(Path(__file__).resolve().parent))

from c_host_runner import compile_me_host, run_me_host  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc'")

H = 1e-3
OUTPUTS = ["F", "spring_state", "damper_state"]


@pytest.fixture(scope="module")
def me_host(tmp_path_factory):
    return compile_me_host(tmp_path_factory.mktemp("me_host"))


def _inputs(t, x, v, spring=None, damper=None):
    sig = np.zeros(len(t), dtype=[("time", float), ("x", float), ("v", float), ("spring_cmd", np.int32),
                                  ("damper_cmd", np.int32)])
    sig["time"], sig["x"], sig["v"] = t, x, v
    sig["spring_cmd"] = 0 if spring is None else spring
    sig["damper_cmd"] = 0 if damper is None else damper
    return sig


def _co_simulation(fmu, sig) -> dict[str, np.ndarray]:
    """Co-simulation as the harness's master and c_host.c run it: the inputs of t_k set, the outputs
    read, then the step (fmpy's simulate_fmu reads them after the step, before the next inputs)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier=md.coSimulation.modelIdentifier)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    rows = []
    for k, t in enumerate(sig["time"]):
        slave.setReal([vr["x"], vr["v"]], [float(sig["x"][k]), float(sig["v"][k])])
        slave.setInteger([vr["spring_cmd"], vr["damper_cmd"]], [int(sig["spring_cmd"][k]), int(sig["damper_cmd"][k])])
        if k == 0:
            slave.exitInitializationMode()  # the first inputs set in initialisation, as the ME host does
        rows.append((t, slave.getReal([vr["F"]])[0], *slave.getInteger([vr["spring_state"], vr["damper_state"]])))
        if k < len(sig) - 1:
            slave.doStep(t, H)
    slave.terminate()
    slave.freeInstance()
    return dict(zip(["time", *OUTPUTS], np.array(rows).T))


def _run_both(me_host, fmu, sig, work):
    result, me = run_me_host(me_host, fmu, {"x": sig["x"], "v": sig["v"]},
                             {"spring_cmd": sig["spring_cmd"], "damper_cmd": sig["damper_cmd"]}, OUTPUTS, H, 1, work,
                             rates={"x": "v"})
    return result, me, _co_simulation(fmu, sig)


def _triangle(t_end=2.0):
    """+-0.2 m/s in quarter seconds, then at rest: the velocity jumps at 0.25, 0.5, 0.75 and 1 s only."""
    t = np.arange(0.0, t_end + H / 2, H)
    v = np.where((t // 0.25) % 2 == 0, 0.2, -0.2)
    v[t >= 1.0] = 0.0
    x = np.concatenate([[0.0], np.cumsum(v[:-1] * H)])
    return _inputs(t, x, v), t[1:][np.diff(v) != 0]


def test_model_exchange_in_the_suite_s_own_master_reproduces_co_simulation_where_the_velocity_holds(
        me_host, native_fmus, tmp_path):
    sig, jumps = _triangle()
    result, me, cs = _run_both(me_host, native_fmus["HydroPneumaticStrut"], sig, tmp_path)
    assert result["steps"] == len(sig) - 1 and result["rk4_steps"] == result["steps"]
    at_jump = np.isin(np.round(me["time"] / H).astype(int), np.round(jumps / H).astype(int))
    assert len(jumps) == 4 and at_jump.sum() == 4
    deviation = np.abs(me["F"] - cs["F"])
    assert deviation[~at_jump].max() < 1e-9 * np.abs(cs["F"]).max()  # round-off: 2e-11 N measured
    assert deviation[at_jump].max() < 2.0  # N: 0.7 N measured where v reverses by 0.4 m/s


def test_model_exchange_on_a_sine_lands_its_valve_switches_where_co_simulation_does(me_host, native_fmus, tmp_path):
    t = np.arange(0.0, 2.0 + H / 2, H)
    w = 2 * np.pi * 1.5
    sig = _inputs(t, 0.05 * np.sin(w * t), 0.05 * w * np.cos(w * t), spring=t >= 0.5, damper=t >= 1.2)
    result, me, cs = _run_both(me_host, native_fmus["HydroPneumaticStrut"], sig, tmp_path)
    for name in ("spring_state", "damper_state"):
        t_cs = cs["time"][1:][np.diff(cs[name]) != 0]
        t_me = me["time"][1:][np.diff(me[name]) != 0]
        assert len(t_cs) == 1 and t_me.tolist() == t_cs.tolist(), name
    assert result["state_events"] == 2 and result["time_events"] == 0  # each delayed switch: its indicator
    deviation = np.abs(me["F"] - cs["F"])
    assert deviation.max() < 0.005 * np.ptp(cs["F"])  # 0.25 % measured: a switch inside a step, not at its end


def test_model_exchange_at_1_ms_agrees_with_cvode(me_host, native_fmus, tmp_path):
    t = np.arange(0.0, 1.0 + H / 2, H)  # fmpy's CVode calls back into Python: one period and a half
    w = 2 * np.pi * 1.5
    sig = _inputs(t, 0.05 * np.sin(w * t), 0.05 * w * np.cos(w * t))
    fmu = native_fmus["HydroPneumaticStrut"]
    _, me = run_me_host(me_host, fmu, {"x": sig["x"], "v": sig["v"]},
                        {"spring_cmd": sig["spring_cmd"], "damper_cmd": sig["damper_cmd"]}, ["F"], H, 1, tmp_path,
                        rates={"x": "v"})
    cvode = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=1.0, output_interval=H, input=sig,
                         output=["F"], relative_tolerance=1e-6)
    deviation = np.abs(np.interp(me["time"], cvode["time"], cvode["F"]) - me["F"])
    assert deviation.max() < 2e-4 * np.ptp(me["F"])  # 5e-5 measured (fmpy interpolates x between samples)


def test_the_end_stops_are_state_events_located_in_the_step(me_host, native_fmus, tmp_path):
    """A 101 mm sine passes the 100 mm end stops twice a half period: each passage is an event."""
    t = np.arange(0.0, 2.0 + H / 2, H)
    w = 2 * np.pi * 1.5
    sig = _inputs(t, 0.101 * np.sin(w * t), 0.101 * w * np.cos(w * t))
    result, me, cs = _run_both(me_host, native_fmus["HydroPneumaticStrut"], sig, tmp_path)
    assert result["state_events"] == 12  # three periods, past each stop and back
    assert result["rk4_steps"] > result["steps"]  # the steps cut at the crossings
    assert np.abs(me["F"] - cs["F"]).max() < 1e-5 * np.ptp(cs["F"])  # 1.8e-6 measured


@pytest.fixture(scope="module")
def me_host_fmi3(tmp_path_factory):
    return compile_me_host(tmp_path_factory.mktemp("me_host_fmi3"), fmi=3)


def _quarter_car_inputs(t_end=1.0):
    """A 50 mm bump of 40 ms under a static strut force: the wheel leaves the road behind it."""
    t = np.arange(0.0, t_end + H / 2, H)
    bump = (t >= 0.2) & (t < 0.24)
    z = np.where(bump, 0.05 * np.sin(np.pi * (t - 0.2) / 0.04), 0.0)
    v = np.where(bump, 0.05 * np.pi / 0.04 * np.cos(np.pi * (t - 0.2) / 0.04), 0.0)
    return {"F_strut": np.full(len(t), 4000.0), "z_road": z, "v_road": v}


@pytest.mark.parametrize("model", ["HydroPneumaticStrut", "QuarterCar"])
def test_the_me_host_through_fmi3_gives_fmi2s_numbers_to_the_bit(me_host, me_host_fmi3, native_fmus,
                                                                  native_fmi3_fmus, model, tmp_path):
    """The same host loop on FMI 3.0's calls (me_host_fmi.h): the strut past its end stops across
    delayed valve switches (state events both; the spring valve on for 0.1 s only, or the gas
    passes 600 K), the quarter car's tyre lifting off behind a bump (state events); each the
    same steps, events and outputs as through FMI 2.0, to the bit."""
    if model == "HydroPneumaticStrut":
        t = np.arange(0.0, 1.0 + H / 2, H)
        w = 2 * np.pi * 1.5
        sig = _inputs(t, 0.101 * np.sin(w * t), 0.101 * w * np.cos(w * t), spring=(t >= 0.75) & (t < 0.85),
                      damper=t >= 0.5)
        reals = {"x": sig["x"], "v": sig["v"]}
        integers = {"spring_cmd": sig["spring_cmd"], "damper_cmd": sig["damper_cmd"]}
        outputs, rates = OUTPUTS + ["p1", "T1"], {"x": "v"}
    else:
        reals, integers, rates = _quarter_car_inputs(), {}, {"z_road": "v_road"}
        outputs = ["z_body", "z_wheel", "F_tyre"]
    runs = {fmi: run_me_host(host, fmus[model], reals, integers, outputs, H, 1, tmp_path / f"fmi{fmi}", rates=rates)
            for fmi, host, fmus in ((2, me_host, native_fmus), (3, me_host_fmi3, native_fmi3_fmus))}
    (result2, rows2), (result3, rows3) = runs[2], runs[3]
    # the strut: three valve switches and its end stops (beyond 0.1 m from 0.17 s, both ends each cycle)
    assert result3["state_events"] >= (3 + 2 if model == "HydroPneumaticStrut" else 1)
    assert result3["time_events"] == 0
    assert {k: v for k, v in result3.items() if k != "loop_seconds"} == {
        k: v for k, v in result2.items() if k != "loop_seconds"}
    assert rows3.keys() == rows2.keys()
    for name in rows2:
        np.testing.assert_array_equal(rows3[name], rows2[name], err_msg=name)
