"""Input signals against their definitions."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.signal import welch

from cosim.inputs.signals import (ACTUATOR_COHERENCE_N, ISO8608_GD_N0, SampledSignal, actuator_step,
                                  iso8608_coefficient, random_road, road_psd,
                                  sine_by_speed, sine_sweep, to_frame, workspace_test)


def test_random_road_has_the_psd_it_was_asked_for():
    C, w, length, speed_kmh, n_max = 2e-5, 2.0, 100.0, 25.0, 2.0
    road = random_road(speed_kmh, length, C, w, n_max, dt=1e-3, seed=7)
    assert road.duration == pytest.approx(length / (speed_kmh / 3.6))
    z = road.z[:-1]  # exactly one period of the track
    # Over one period the lines are orthogonal: the variance is the PSD integrated line by line.
    n = np.arange(1, int(n_max * length) + 1) / length
    assert np.var(z) == pytest.approx(np.sum(C * n ** (-w) / length), rel=1e-9)
    # ... and each line's power A^2 / 2 = 2 |X_k / N|^2 is S(n) times the line spacing 1 / length.
    spectrum = np.fft.rfft(z - z.mean()) / len(z)
    lines = 2.0 * np.abs(spectrum[1 : len(n) + 1]) ** 2
    np.testing.assert_allclose(lines, C * n ** (-w) / length, rtol=1e-9)
    assert np.all(np.abs(spectrum[len(n) + 1 :]) < 1e-9 * np.abs(spectrum[1]))  # nothing above n_max


def test_random_road_velocity_is_the_derivative_and_seeds_repeat():
    road = random_road(seed=3)
    assert road(5.0)[1] == road.v[5000]
    dz = np.gradient(road.z, 1e-3)
    np.testing.assert_allclose(dz[1:-1], road.v[1:-1], atol=2e-3 * np.max(np.abs(road.v)))
    np.testing.assert_array_equal(random_road(seed=3).z, road.z)
    assert not np.array_equal(random_road(seed=4).z, road.z)


def test_sampled_signal_interpolates_and_holds_its_ends():
    signal = SampledSignal(0.5, [0.0, 1.0, 3.0], [2.0, 4.0, 0.0], [0.0, 0.0, 0.0])
    assert signal(0.5) == (1.0, 4.0, 0.0)
    assert signal(0.75) == (2.0, 2.0, 0.0)
    assert signal(-1.0) == (0.0, 2.0, 0.0) and signal(9.0) == (3.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="one length"):
        SampledSignal(0.1, [0.0, 1.0], [0.0])


def test_a_sampled_signal_at_many_times_gives_the_numbers_of_a_call_at_each():
    """``at_times`` (the system master samples the drive with it) against the scalar call, bit for bit:
    on the grid, between its points (a sample of another grid), before the start and past the end."""
    from cosim.inputs.roads import delayed

    road = random_road(25.0, 10.0, seed=3)
    t = np.concatenate([np.arange(-5, 1500) * 1e-3, np.arange(1000) * 0.7e-3, [1.44, 1.4405, 1.5, 9.0]])
    for signal in (road, delayed(road, 0.5184)):
        expected = np.array([signal(x) for x in t])
        assert np.array_equal(signal.at_times(t), expected)
        assert np.ptp(expected[:, 0]) > 0.0 and len(np.unique(expected[:, 1])) > 1000  # a moving road, compared
    assert np.array_equal(delayed(road, 0.5).at_times(np.array([0.2]))[0], (road(0.0)[0], 0.0, 0.0))


@pytest.mark.parametrize("name, kwargs", [("speed_kmh", {"speed_kmh": 0.0}), ("C", {"C": -1.0}),
                                          ("n_max", {"n_max": 0.001})])
def test_random_road_refuses_bad_settings_by_name(name, kwargs):
    with pytest.raises(ValueError, match=name):
        random_road(**kwargs)


# --- the seed's test protocols -------------------------------------------------------------------


def assert_derivatives(signal, times, h=1e-6, rel=1e-5):
    """Velocity and acceleration are the central-difference derivatives of the signal."""
    for t in times:
        z, v, a = signal(t)
        assert v == pytest.approx((signal(t + h)[0] - signal(t - h)[0]) / (2 * h), rel=rel, abs=1e-9)
        assert a == pytest.approx((signal(t + h)[1] - signal(t - h)[1]) / (2 * h), rel=rel, abs=1e-6)


def test_servo_step_keeps_its_overshoot_and_settles_within_two_percent_by_its_duration():
    road = actuator_step()  # defaults: 30 mm at 0.1 s, 6 Hz, zeta 0.5
    settle = math.log(1.0 / (0.02 * math.sqrt(0.75))) / (0.5 * 2 * math.pi * 6.0)
    assert road.duration == pytest.approx(0.1 + settle, rel=1e-12)
    peak = max(road(0.1 + k * 1e-4)[0] for k in range(2000))
    assert peak / 0.03 - 1 == pytest.approx(math.exp(-math.pi * 0.5 / math.sqrt(0.75)), rel=1e-3)  # 16.3 %
    after = np.array([road(road.duration + k * 1e-3)[0] for k in range(2000)])
    assert np.max(np.abs(after / 0.03 - 1)) <= 0.02


def test_step_without_overshoot_is_a_cosine_ramp_of_its_rise_time():
    road = actuator_step(0.03, t0=0.1, overshoot=False, rise_time=0.2)
    assert road.duration == pytest.approx(0.3)
    assert road(0.05) == (0.0, 0.0, 0.0)
    z, v, _ = road(0.2)  # half way: half the step at the peak speed A pi / (2 T)
    assert z == pytest.approx(0.015, rel=1e-12) and v == pytest.approx(0.03 * math.pi / 0.4, rel=1e-12)
    assert road(road.duration) == (0.03, 0.0, 0.0) and road(5.0) == (0.03, 0.0, 0.0)
    zs = np.array([road(0.1 + k * 1e-4)[0] for k in range(2500)])
    assert np.all(np.diff(zs) >= 0.0) and zs.max() == 0.03  # monotone: no overshoot at all
    assert_derivatives(road, (0.13, 0.2, 0.27))
    # default rise time: half a period at f_n
    assert actuator_step(overshoot=False, f_n=5.0).duration == pytest.approx(0.1 + 0.1)


@pytest.mark.parametrize("kwargs, message", [
    ({"zeta": 1.5}, "zeta = 1.5"),
    ({"rise_time": 0.1}, "rise_time = 0.1"),
    ({"overshoot": False, "rise_time": 0.0}, "rise_time = 0.0"),
    ({"overshoot": False, "f_n": -2.0}, "f_n = -2.0"),
    ({"amplitude": math.nan}, "amplitude = nan"),
])
def test_actuator_step_refuses_bad_settings_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        actuator_step(**kwargs)


@pytest.mark.parametrize("speed", [0.001, 0.01, 0.1])
def test_sine_by_speed_passes_static_position_at_the_speed_compressing_first(speed):
    A, t0 = 0.1, 2.0
    x = sine_by_speed(speed, A, cycles=2, t0=t0)
    f = speed / (2 * math.pi * A)
    assert x.duration == pytest.approx(t0 + 2 / f, rel=1e-12)  # 1257 s at 0.001 m/s
    assert x(t0) == (-0.0, -speed, 0.0)
    assert x(t0 + 1 / f)[1] == pytest.approx(-speed, rel=1e-12)
    assert x(t0 + 0.25 / f)[0] == pytest.approx(-A, rel=1e-12)  # compression first
    assert x(t0 + 0.75 / f)[0] == pytest.approx(A, rel=1e-12)
    assert x(t0 - 1e-3) == (0.0, 0.0, 0.0) and x(x.duration) == (0.0, 0.0, 0.0) and x(1e5) == (0.0, 0.0, 0.0)
    assert_derivatives(x, (t0 + 0.1 / f, t0 + 0.6 / f, t0 + 1.3 / f), h=1e-5 / f)


@pytest.mark.parametrize("kwargs, message", [
    ({"speed": 0.0}, "speed = 0.0"), ({"speed": 0.01, "amplitude": -0.1}, "amplitude = -0.1"),
    ({"speed": 0.01, "cycles": 1.5}, "cycles = 1.5"), ({"speed": 0.01, "cycles": 0}, "cycles = 0"),
    ({"speed": 0.01, "t0": -1.0}, "t0 = -1.0"),
])
def test_sine_by_speed_refuses_bad_settings_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        sine_by_speed(**kwargs)


def test_sine_sweep_is_the_linear_chirp_and_holds_after_it():
    A, f0, f1, T = 0.015, 0.1, 15.0, 78.0
    road = sine_sweep()
    assert road.duration == T
    for t in (0.0, 3.3, 41.0, 77.9):
        assert road(t)[0] == pytest.approx(A * math.sin(2 * math.pi * (f0 * t + (f1 - f0) * t * t / (2 * T))),
                                           abs=1e-12)
    assert road(0.0)[1] == pytest.approx(2 * math.pi * f0 * A)
    assert_derivatives(road, (1.0, 30.0, 77.0), h=1e-7, rel=1e-4)
    assert road(T + 1e-9) == (road(T)[0], 0.0, 0.0) and road(500.0) == (road(T)[0], 0.0, 0.0)
    assert road(-1.0) == (0.0, 0.0, 0.0)


def test_sine_sweep_instantaneous_frequency_rises_linearly():
    f0, f1, T = 0.1, 15.0, 78.0
    road = sine_sweep(0.015, f0, f1, T)
    for centre in (5.0, 40.0, 75.0):
        t = centre + np.arange(-10000, 10001) * 1e-4
        z = np.array([road(tk)[0] for tk in t])
        i = np.nonzero(np.sign(z[:-1]) != np.sign(z[1:]))[0]
        crossings = t[i] - z[i] * (t[i + 1] - t[i]) / (z[i + 1] - z[i])
        # successive zero crossings are half a period apart at the frequency of their midpoint
        mid, half = 0.5 * (crossings[1:] + crossings[:-1]), np.diff(crossings)
        np.testing.assert_allclose(0.5 / half, f0 + (f1 - f0) * mid / T, rtol=1e-3)


@pytest.mark.parametrize("kwargs, message", [({"f0": 0.0}, "f0 = 0.0"), ({"f1": -1.0}, "f1 = -1.0"),
                                             ({"duration": 0.0}, "duration = 0.0")])
def test_sine_sweep_refuses_bad_settings_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        sine_sweep(**kwargs)


@pytest.mark.parametrize("speed", [0.001, 0.01, 0.1])
def test_workspace_test_follows_the_quarter_stroke_pattern(speed):
    stroke, segments, rest, dt = 0.1, 4, 5.0, 0.01
    frame = workspace_test(speed, stroke, segments, rest, dt)
    assert list(frame.columns) == ["time", "x", "v", "spring_cmd", "damper_cmd"]
    assert frame["spring_cmd"].dtype.kind == "i" and frame["damper_cmd"].dtype.kind == "i"
    duration = 4 * stroke / speed + 4 * segments * rest  # 480 s at 0.001 m/s
    assert frame.attrs["duration"] == pytest.approx(duration) and frame["time"].iloc[-1] == pytest.approx(duration)
    np.testing.assert_allclose(np.diff(frame["time"]), dt, rtol=1e-9)
    x, v, valve = frame["x"].to_numpy(), frame["v"].to_numpy(), frame["spring_cmd"].to_numpy()
    assert x.max() == stroke and x.min() == -stroke and x[0] == 0.0 and x[-1] == 0.0
    assert set(np.abs(v)) == {0.0, speed}
    np.testing.assert_array_equal(valve, (np.abs(v) > 0).astype(int))  # closed exactly while moving
    np.testing.assert_allclose(np.diff(x), v[:-1] * dt, atol=1e-12)  # v is the held slope of x
    assert (frame["damper_cmd"] == 0).all()
    # 4 segments ramps of a quarter stroke, compression first, each followed by `rest` s at rest
    edges = np.flatnonzero(np.diff(np.r_[0, valve, 0]))
    starts, ends = edges[::2], edges[1::2]
    assert len(starts) == 4 * segments and v[starts[0]] < 0.0
    np.testing.assert_allclose((ends - starts) * dt, stroke / segments / speed, rtol=1e-9)
    np.testing.assert_allclose(np.diff(starts) * dt, stroke / segments / speed + rest, rtol=1e-9)
    levels = np.r_[np.arange(-1, -5, -1), np.arange(-3, 5), np.arange(3, -1, -1)] * stroke / segments
    np.testing.assert_allclose(x[ends], levels, atol=1e-15)
    assert np.all(valve[ends] == 0)  # the valve opens on the sample where the ramp ends


@pytest.mark.parametrize("kwargs, message", [
    ({"speed": 0.0}, "speed = 0.0"), ({"speed": 0.01, "segments": 0}, "segments = 0"),
    ({"speed": 0.01, "dt": 0.003}, "dt = 0.003"), ({"speed": 0.01, "rest": 5.005}, "rest = 5.005"),
    ({"speed": 0.01, "rest": -1.0}, "rest = -1.0"), ({"speed": 0.01, "stroke": 0.0}, "stroke = 0.0"),
])
def test_workspace_test_refuses_bad_settings_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        workspace_test(**kwargs)


def test_to_frame_samples_a_signal_up_to_its_duration():
    road = actuator_step(overshoot=False, rise_time=0.2)
    frame = to_frame(road, dt=0.01)
    assert list(frame.columns) == ["time", "z_road", "v_road"]
    assert len(frame) == 31 and frame["time"].iloc[-1] == pytest.approx(0.3)
    assert tuple(frame.iloc[20][["z_road", "v_road"]]) == road(0.2)[:2]
    x = to_frame(sine_by_speed(0.1), 1.0, 0.25, column="x", acceleration=True)
    assert list(x.columns) == ["time", "x", "v", "a"] and len(x) == 5
    assert list(to_frame(road, 0.1, column="z_body").columns) == ["time", "z_body", "v_body"]
    assert isinstance(x, pd.DataFrame)
    with pytest.raises(ValueError, match="column = 'y'"):
        to_frame(road, column="y")
    with pytest.raises(ValueError, match="duration = None"):
        to_frame(lambda t: (0.0, 0.0, 0.0))


def test_iso8608_classes_and_the_seeds_paving_on_the_d_e_boundary():
    assert list(ISO8608_GD_N0) == list("ABCDEFGH")
    assert iso8608_coefficient("A") == pytest.approx(16e-6 * 0.01, rel=1e-12)
    assert iso8608_coefficient("d") == pytest.approx(1.024e-5, rel=1e-12)
    assert iso8608_coefficient("H") == pytest.approx(262144e-6 * 0.01, rel=1e-12)
    ratios = [iso8608_coefficient(b) / iso8608_coefficient(a) for a, b in zip("ABCDEFG", "BCDEFGH")]
    np.testing.assert_allclose(ratios, 4.0)
    # the Belgian paving, C = 2e-5: Gd(n0) = 2000e-6 m^3, at the top of class D, 2.3 % below the
    # D/E boundary 2048e-6 m^3 (the geometric mean of the two classes' means)
    boundary = math.sqrt(iso8608_coefficient("D") * iso8608_coefficient("E"))
    assert boundary / 0.1**2 == pytest.approx(2048e-6, rel=1e-12)
    assert 2e-5 / 0.1**2 == pytest.approx(2000e-6, rel=1e-12)
    assert iso8608_coefficient("D") < 2e-5 < boundary and 2e-5 / boundary == pytest.approx(0.977, abs=1e-3)
    with pytest.raises(ValueError, match=r"road_class = 'Z'.*A, B, C, D, E, F, G, H"):
        iso8608_coefficient("Z")


def test_random_road_by_class_is_the_road_by_its_coefficient():
    by_class = random_road(road_class="D", seed=5).z
    np.testing.assert_array_equal(by_class, random_road(C=iso8608_coefficient("D"), seed=5).z)
    np.testing.assert_allclose(by_class, random_road(C=1.024e-5, seed=5).z, rtol=0.0, atol=1e-15)
    np.testing.assert_array_equal(random_road(road_class="B").z, random_road(road_class="B").z)  # seed 0 repeats
    assert not np.array_equal(random_road(road_class="B", seed=1).z, random_road(road_class="B", seed=2).z)
    with pytest.raises(ValueError, match="not both"):
        random_road(C=2e-5, road_class="D")
    with pytest.raises(ValueError, match="road_class = 'Q'"):
        random_road(road_class="Q")


def test_random_road_welch_psd_matches_its_class_over_the_band():
    # Class C, 1000 m at 36 km/h sampled every 0.25 m; Welch in time on 256 m segments, converted
    # to space: S(n) = G(f) U at n = f / U. Octave bands from 0.05 to 0.8 cycles/m carry the
    # power of C n^-2 within 30 % (seed 11: within 7 %; over 60 seeds the worst band was 24 % off),
    # the log-log slope is -2 within 0.1, and nothing lies below n_min or above n_max.
    speed_kmh, dt, C = 36.0, 0.025, iso8608_coefficient("C")
    road = random_road(speed_kmh, 1000.0, road_class="C", n_min=0.02, n_max=1.0, dt=dt, seed=11)
    U = speed_kmh / 3.6
    f, G = welch(road.z[:-1], fs=1.0 / dt, nperseg=int(round(256.0 / (U * dt))))
    n, S = f / U, G * U
    for low in (0.05, 0.1, 0.2, 0.4):
        band = (n >= low) & (n < 2 * low)
        assert np.sum(S[band]) / np.sum(C * n[band] ** -2.0) == pytest.approx(1.0, abs=0.3)
    band = (n >= 0.04) & (n <= 0.8)
    assert np.polyfit(np.log(n[band]), np.log(S[band]), 1)[0] == pytest.approx(-2.0, abs=0.1)
    low, high = (n > 0.003) & (n < 0.012), n > 1.1
    assert np.all(S[low] < 1e-3 * C * n[low] ** -2.0) and np.all(S[high] < 1e-6 * C * n[high] ** -2.0)


def test_random_road_n_min_drops_the_long_waves_and_defaults_to_the_track():
    length = 100.0
    road = random_road(n_min=0.1, seed=2)
    spectrum = np.abs(np.fft.rfft(road.z[:-1])) / len(road.z[:-1])
    assert np.all(spectrum[1:10] < 1e-9 * spectrum[10]) and spectrum[10] > 0.0  # lines from n = 10 / length
    np.testing.assert_array_equal(random_road(n_min=1.0 / length, seed=2).z, random_road(seed=2).z)
    with pytest.raises(ValueError, match="n_min = 0.005"):
        random_road(n_min=0.005)
    with pytest.raises(ValueError, match="n_min = 3.0"):
        random_road(n_min=3.0)


def test_random_road_is_one_profile_in_space_at_any_speed():
    # 36 km/h every 25 ms and 18 km/h every 50 ms sample the road at the same 0.25 m spacing
    fast, slow = random_road(36.0, dt=0.025, seed=9), random_road(18.0, dt=0.05, seed=9)
    assert slow.duration == pytest.approx(2 * fast.duration)
    np.testing.assert_allclose(slow.z, fast.z, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(slow.v, fast.v / 2, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(slow.a, fast.a / 4, rtol=0.0, atol=1e-10)


@pytest.mark.parametrize("unit, factor", [("cycles/m", 1.0), ("rad/m", 1.0 / (2.0 * math.pi))])
def test_random_road_psd_in_either_roughness_unit_is_the_closed_form(unit, factor):
    # The same C per rad/m is S_n(n) = 2 pi S_Omega(2 pi n) = C / (2 pi n^2) per cycle/m for w = 2.
    C, length = 2e-5, 100.0
    road = random_road(25.0, length, C, 2.0, 2.0, dt=1e-3, seed=7, roughness_unit=unit)
    z = road.z[:-1]
    n = np.arange(1, 201) / length
    lines = 2.0 * np.abs(np.fft.rfft(z - z.mean())[1:201] / len(z)) ** 2
    np.testing.assert_allclose(lines, factor * C * n**-2.0 / length, rtol=1e-9)
    if unit == "cycles/m":  # the default is the road as it was: bit for bit
        np.testing.assert_array_equal(road.z, random_road(25.0, length, C, 2.0, 2.0, dt=1e-3, seed=7).z)


def test_random_road_lowpass_is_the_butterworth_magnitude_at_the_actuators_reach():
    length, nc = 100.0, ACTUATOR_COHERENCE_N
    road = random_road(seed=4, lowpass_n=nc, roughness_unit="rad/m")
    z = road.z[:-1]
    n = np.arange(1, 201) / length
    lines = 2.0 * np.abs(np.fft.rfft(z - z.mean())[1:201] / len(z)) ** 2
    expected = 2e-5 / (2.0 * math.pi * n**2) / (1.0 + (n / nc) ** 4) / length
    np.testing.assert_allclose(lines, expected, rtol=1e-9)
    np.testing.assert_allclose(road_psd(nc, 2e-5, roughness_unit="rad/m", lowpass_n=nc),
                               0.5 * 2e-5 / (2.0 * math.pi * nc**2), rtol=1e-15)  # half power at the cut-off


@pytest.mark.parametrize("kwargs, message", [({"roughness_unit": "rad/s"}, "roughness_unit = 'rad/s'"),
                                             ({"lowpass_n": 0.0}, "lowpass_n"),
                                             ({"lowpass_n": 1.0, "lowpass_order": 0}, "lowpass_order")])
def test_random_road_refuses_bad_roughness_settings_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        random_road(**kwargs)
