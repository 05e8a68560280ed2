"""Every named protocol builds and runs through the FMUs in its mode."""

import numpy as np
import pytest

from cosim.harness.master import simulate
from cosim.harness.runner import run_case
from cosim.inputs.protocols import (DAMPER_SINE_AMPLITUDE, DAMPER_SINE_SPEEDS, PROTOCOLS, VALVE_TIMING_AMPLITUDE,
                                    VALVE_TIMING_SPEEDS, protocol)
from strut_physics import Strut, StrutParameters


@pytest.mark.parametrize("name", list(PROTOCOLS))
def test_protocol_runs_its_first_second(built_fmus, name):
    case = protocol(name)
    assert case.name == name and case.mode in ("sdof", "rig") and case.t_end > 1.0
    result = simulate(built_fmus, case.motion, 1.0, 1e-3, mode=case.mode, commands=case.commands,
                      parameters=case.parameters)
    assert result.ok, result.failure
    assert np.isfinite(result.frame.drop(columns=["time"]).to_numpy()).all()


@pytest.mark.parametrize("name, length", [("step-30", 6.1), ("belgian-25", 14.4), ("belgian-20", 18.0),
                                          ("sweep", 78.0), ("workspace-0.1", 84.0), ("workspace-0.001", 480.0)])
def test_protocol_lengths_follow_the_seed(name, length):
    assert protocol(name).t_end == pytest.approx(length, rel=1e-6)


def test_workspace_protocol_closes_the_spring_valve_while_moving():
    case = protocol("workspace-0.01")
    spring = case.commands["spring_cmd"]
    assert spring.initial == 1 and len(spring.times) == 2 * 16 - 1  # 16 ramps, each closed, 16 rests open


def test_unknown_protocol_is_named():
    with pytest.raises(ValueError, match="protocol 'step-99' is not one of"):
        protocol("step-99")


def test_rig_mode_protocols_use_the_characterisation_rig():
    for name in ("sine-0.01", "workspace-0.01"):
        assert protocol(name).parameters == {"p_static": 6.33e6, "V1_static": 0.33e-3, "V2_static": 0.70e-3,
                                             "damper_fitted": False}
    assert protocol("step-30").parameters == {}


def test_belgian_rad_protocols_read_the_coefficient_per_rad_per_m():
    # The same road with every line sqrt(2 pi) lower: C per rad/m is 2 pi less power per cycle/m.
    times = np.arange(0.0, 14.0, 0.01)
    for speed, length in ((25, 14.4), (20, 18.0)):
        cycles, rad = protocol(f"belgian-{speed}-cycles"), protocol(f"belgian-{speed}-rad")
        assert "S(n) = 2e-5 n^-2" in cycles.motion.description
        # The default reading is rad/m (the seed's RMS accelerations support it): the same road.
        default = protocol(f"belgian-{speed}").motion.on_grid(times)[0]
        np.testing.assert_array_equal(default, rad.motion.on_grid(times)[0])
        assert rad.name == f"belgian-{speed}-rad" and rad.mode == "sdof" and "rad/m" in rad.motion.description
        assert rad.t_end == pytest.approx(length, rel=1e-6)
        z_c, _ = cycles.motion.on_grid(times)
        z_r, _ = rad.motion.on_grid(times)
        np.testing.assert_allclose(np.array(z_r) * np.sqrt(2.0 * np.pi), z_c, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("flavour", ["python", "native"])
def test_valve_timing_switches_each_valve_after_the_law_of_its_direction(request, flavour):
    """Seed 4.5.2 on the strut alone: each command change, in compression and in rebound, is
    followed by the state after 0.5 x the response time of its direction at the constant speed
    (damper) or the force difference (spring), within one internal step."""
    fmus = request.getfixturevalue("built_fmus" if flavour == "python" else "native_fmus")
    case = protocol("valve-timing")
    h = 1e-3
    result = simulate(fmus, case.motion, case.t_end, h, mode=case.mode, commands=case.commands,
                      parameters=case.parameters)
    assert result.ok, result.failure
    frame = result.frame
    time = frame["time"].to_numpy()
    strut = Strut(StrutParameters())
    schedule = case.commands["damper_cmd"]
    assert len(schedule.times) == 4 * len(VALVE_TIMING_SPEEDS) and VALVE_TIMING_AMPLITUDE == 0.04
    directions = set()
    for valve in ("damper", "spring"):
        state = frame[f"{valve}_state"].to_numpy()
        switched = time[np.flatnonzero(np.diff(state)) + 1]
        assert len(switched) == len(schedule.times)
        for t_cmd, value, t_sw in zip(schedule.times, schedule.values, switched):
            k = int(round(t_cmd / h))
            v = frame["v"].to_numpy()[k + 1]
            directions.add((valve, value, v > 0))
            if valve == "damper":
                law = strut.damper_law if value == 1 else strut.damper_open_law
                expected = t_cmd + 0.5 * law(v)
                assert expected - 1e-9 <= t_sw <= expected + h + 1e-9
            else:  # the force difference changes while the switch is pending: bound it by the law's range
                law = strut.spring_close_law if value == 1 else strut.spring_law
                assert t_cmd + 0.5 * law.t_min - 1e-9 <= t_sw <= t_cmd + 0.5 * law.t_max + h + 1e-9
    assert len(directions) == 8  # both valves, both directions, in compression and in rebound


def test_damper_sine_passes_static_at_its_peak_speeds():
    case = protocol("damper-sine")
    assert case.mode == "rig" and case.parameters == {}  # the SDOF rig's charge, damper fitted
    t, period_start = 0.0, 0.0
    for speed in DAMPER_SINE_SPEEDS:
        period = 2.0 * np.pi * DAMPER_SINE_AMPLITUDE / speed
        for passage in (0.5, 1.0, 1.5):  # rebound, compression, rebound through x = 0
            t = period_start + passage * period
            x = case.motion.at(t - 1e-9)
            v = case.motion.rate(t - 1e-9, t)
            assert x == pytest.approx(0.0, abs=1e-8) and abs(v) == pytest.approx(speed, rel=1e-6)
        period_start += 2.0 * period
    assert case.t_end == pytest.approx(period_start, rel=1e-12)


def test_an_sdof_protocols_road_drives_the_quarter_car(native_fmus, tmp_path):
    outcome = run_case(protocol="step-30", mode="quarter-car", damper="on", t_end=1.5, out=tmp_path, plot=False,
                       progress=False, fmu_dir=native_fmus["QuarterCar"].parents[1])
    result = outcome.result
    assert result.ok, result.failure
    frame = result.frame
    assert result.mode == "quarter-car" and {"z_wheel", "v_wheel", "F_tyre", "a_body"} <= set(frame.columns)
    np.testing.assert_allclose(frame["x"], frame["z_body"] - frame["z_wheel"], atol=1e-12)
    assert (frame["F_tyre"] >= 0.0).all()
    # the tyre is stiffer than the strut: the wheel follows the 30 mm step more than the body does at first
    k = int(np.searchsorted(frame["time"], 0.15))
    assert frame["z_wheel"].iloc[k] > frame["z_body"].iloc[k] > 0.0
    with pytest.raises(ValueError, match="runs in rig mode, not quarter-car"):
        run_case(protocol="sine-0.01", mode="quarter-car", out=tmp_path, progress=False)
