"""Input signals against their definitions."""

import numpy as np
import pytest

from cosim.signals import SampledSignal, random_road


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


@pytest.mark.parametrize("name, kwargs", [("speed_kmh", {"speed_kmh": 0.0}), ("C", {"C": -1.0}),
                                          ("n_max", {"n_max": 0.001})])
def test_random_road_refuses_bad_settings_by_name(name, kwargs):
    with pytest.raises(ValueError, match=name):
        random_road(**kwargs)
