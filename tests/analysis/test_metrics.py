"""Ride and validation metrics against closed forms and the ISO 2631-1 table."""

import math
from decimal import ROUND_HALF_UP, Decimal

import numpy as np
import pytest

from cosim.analysis.metrics import (
    compare,
    energy_per_cycle,
    peak,
    rms,
    step_response_frequency,
    transmissibility,
    vdv,
    weighted_rms,
    wk_analog_response,
    wk_filter,
    wk_weighted,
)

# ISO 2631-1:1997 Table 3, Wk x 1000 at the nominal one-third-octave band frequencies [Hz].
WK_TABLE = [
    (0.1, 31.2), (0.125, 48.6), (0.16, 79.0), (0.2, 121), (0.25, 182), (0.315, 263), (0.4, 352), (0.5, 418),
    (0.63, 459), (0.8, 477), (1.0, 482), (1.25, 484), (1.6, 494), (2.0, 531), (2.5, 631), (3.15, 804),
    (4.0, 967), (5.0, 1039), (6.3, 1054), (8.0, 1036), (10.0, 988), (12.5, 902), (16.0, 768), (20.0, 636),
    (25.0, 513), (31.5, 405), (40.0, 314), (50.0, 246), (63.0, 186), (80.0, 132), (100.0, 88.7), (125.0, 54.0),
    (160.0, 28.5), (200.0, 15.2), (250.0, 7.90), (315.0, 3.98), (400.0, 1.95),
]
# The formula gives 484.55 at 1.25 Hz and 768.70 at 16 Hz: the table is one unit low in its last
# digit there (0.11 % and 0.09 %); every other entry is the formula rounded to three figures.
WK_TABLE_LAST_DIGIT_OFF = {1.25, 16.0}


def _table_unit(value_x1000):
    """Resolution of a Table 3 entry (x 1000): whole numbers from 100 up, three figures below."""
    return 1.0 if value_x1000 >= 100.0 else 10.0 ** (math.floor(math.log10(value_x1000)) - 2)


def _round_like_table(value_x1000):
    unit = Decimal(1) if value_x1000 >= 100.0 else Decimal(10) ** (math.floor(math.log10(value_x1000)) - 2)
    return float(Decimal(repr(float(value_x1000))).quantize(unit, rounding=ROUND_HALF_UP))


# ------------------------------------------------------------------------------------------ rms, peak

def test_rms_and_peak_of_known_signals():
    assert rms([3.0, -4.0]) == pytest.approx(math.sqrt(12.5), rel=1e-15)
    assert peak([1.0, -7.5, 2.0]) == 7.5
    t = np.arange(1000) / 1000.0
    assert rms(2.0 * np.sin(2 * np.pi * 5 * t)) == pytest.approx(2.0 / math.sqrt(2.0), rel=1e-12)


@pytest.mark.parametrize("func", [rms, peak])
def test_rms_and_peak_refuse_empty_and_non_finite_input(func):
    with pytest.raises(ValueError, match="x has 0 samples"):
        func([])
    with pytest.raises(ValueError, match=r"x holds 1 non-finite values \(first at flat index 1: nan\)"):
        func([1.0, np.nan, 2.0])
    with pytest.raises(ValueError, match="non-finite"):
        func(np.array([np.inf]))


# ------------------------------------------------------------------------------------------ Wk

def test_wk_analog_matches_iso_2631_table_3_at_nominal_frequencies():
    f = np.array([row[0] for row in WK_TABLE])
    table = np.array([row[1] for row in WK_TABLE])
    wk = 1000.0 * np.abs(wk_analog_response(f))
    # within half a unit of the table's last digit (rounding), one unit at the two entries noted above
    unit = np.array([_table_unit(v) for v in table])
    allowed = np.where(np.isin(f, list(WK_TABLE_LAST_DIGIT_OFF)), 1.0, 0.5) * unit
    np.testing.assert_array_less(np.abs(wk - table), allowed)
    np.testing.assert_allclose(wk, table, rtol=3e-3)
    rounded = np.array([_round_like_table(v) for v in wk])
    assert sorted(f[~np.isclose(rounded, table, rtol=1e-9)].tolist()) == sorted(WK_TABLE_LAST_DIGIT_OFF)


def test_wk_table_is_for_nominal_not_exact_band_frequencies():
    f_nominal = np.array([row[0] for row in WK_TABLE])
    table = np.array([row[1] for row in WK_TABLE]) / 1000.0
    f_exact = 10.0 ** (np.arange(-10, len(WK_TABLE) - 10) / 10.0)
    np.testing.assert_allclose(f_exact, f_nominal, rtol=0.03)
    error_exact = np.abs(np.abs(wk_analog_response(f_exact)) / table - 1.0)
    error_nominal = np.abs(np.abs(wk_analog_response(f_nominal)) / table - 1.0)
    assert error_exact.max() > 0.02  # 160 Hz: +2.5 %
    assert error_nominal.max() < 0.003


def test_wk_analog_shape():
    assert abs(wk_analog_response(1.0)) == pytest.approx(0.482, abs=5e-4)
    assert abs(wk_analog_response(6.3)) == pytest.approx(1.054, abs=5e-4)
    # band limits: zero at DC, vanishing at high frequency; the step halves the gain below 2 Hz
    assert abs(wk_analog_response(1e-4)) < 1e-6
    assert abs(wk_analog_response(1e4)) < 1e-4
    assert abs(wk_analog_response(-6.3)) == pytest.approx(abs(wk_analog_response(6.3)))
    assert np.shape(wk_analog_response([1.0, 2.0])) == (2,)


def test_wk_filter_refuses_a_sample_rate_below_250_hz():
    assert wk_filter(250.0).shape == (4, 6)
    with pytest.raises(ValueError, match=r"wk_filter: fs = 200\.0 Hz.*fs >= 250 Hz"):
        wk_filter(200.0)
    with pytest.raises(ValueError, match="fs = nan"):
        wk_filter(float("nan"))
    with pytest.raises(ValueError, match="fs = 100.0 Hz"):
        weighted_rms(np.zeros(100), 100.0)


def test_wk_digital_filter_gain_on_sines_at_1000_hz():
    """Steady-state gain of sosfilt on sines: within 0.3 % of the analog |Wk| to 31.5 Hz, 1.5 % to 80 Hz."""
    from scipy import signal

    fs = 1000.0
    freqs = np.array([row[0] for row in WK_TABLE if 0.5 <= row[0] <= 80.0])
    t = np.arange(int(30 * fs)) / fs
    x = np.sin(2 * np.pi * freqs[:, None] * t)
    y = signal.sosfilt(wk_filter(fs), x, axis=-1)
    # least-squares sine fit over the last 10 s, past the start-up transient
    last = t >= 20.0
    gain, phase = np.empty(len(freqs)), np.empty(len(freqs))
    for i, f in enumerate(freqs):
        wt = 2 * np.pi * f * t[last]
        (s, c), *_ = np.linalg.lstsq(np.column_stack([np.sin(wt), np.cos(wt)]), y[i, last], rcond=None)
        gain[i], phase[i] = math.hypot(c, s), math.atan2(c, s)
    analog = wk_analog_response(freqs)
    tolerance = np.where(freqs <= 31.5, 3e-3, 1.5e-2)
    np.testing.assert_array_less(np.abs(gain / np.abs(analog) - 1.0), tolerance)
    # the digital error is the bilinear compression, always a loss, largest at 80 Hz
    assert gain[-1] / abs(analog[-1]) == pytest.approx(1.0 - 0.014, abs=2e-3)
    low = freqs <= 31.5
    # phase: the digital filter leads the analog one slightly (5 mrad at 10 Hz, 14 mrad at 31.5 Hz)
    np.testing.assert_allclose(np.angle(np.exp(1j * (phase[low] - np.angle(analog[low])))), 0.0, atol=0.015)


@pytest.mark.parametrize("f", [1.0, 4.0, 8.0, 16.0])
def test_weighted_rms_of_a_sine_is_amplitude_over_root_2_times_wk(f):
    fs, amplitude = 1000.0, 0.8
    t = np.arange(int(60 * fs)) / fs
    a = amplitude * np.sin(2 * np.pi * f * t)
    expected = amplitude / math.sqrt(2.0) * abs(wk_analog_response(f))
    assert weighted_rms(a, fs) == pytest.approx(expected, rel=3e-3)
    assert weighted_rms(a, fs, weighting=False) == pytest.approx(amplitude / math.sqrt(2.0), rel=1e-12)
    assert rms(wk_weighted(a, fs)) == weighted_rms(a, fs)


def test_vdv_of_a_sine_unweighted_and_weighted():
    fs, amplitude, duration, f = 500.0, 1.5, 20.0, 3.0
    t = np.arange(int(duration * fs)) / fs  # whole periods, no repeated end sample
    a = amplitude * np.sin(2 * np.pi * f * t)
    assert vdv(a, fs, weighting=False) == pytest.approx((3.0 / 8.0 * amplitude ** 4 * duration) ** 0.25, rel=1e-9)
    # weighted: the sine scaled by |Wk(3 Hz)| = 0.67, once past the start-up transient
    weighted = vdv(a, fs)
    expected = (3.0 / 8.0 * (amplitude * abs(wk_analog_response(f))) ** 4 * duration) ** 0.25
    assert weighted == pytest.approx(expected, rel=5e-3)
    assert weighted < 0.8 * vdv(a, fs, weighting=False)


def test_vdv_refuses_bad_input():
    with pytest.raises(ValueError, match="vdv: fs = 0.0"):
        vdv(np.ones(10), 0.0, weighting=False)
    with pytest.raises(ValueError, match="a holds 1 non-finite"):
        vdv(np.array([0.0, np.inf, 0.0]), 1000.0)


# ------------------------------------------------------------------------------------------ step response

def _second_order_step(t, t_step, f_n, zeta, y0, y_inf):
    wn = 2 * np.pi * f_n
    tau = np.clip(t - t_step, 0.0, None)
    if zeta == 1.0:
        unit = 1.0 - np.exp(-wn * tau) * (1.0 + wn * tau)
    elif zeta < 1.0:
        wd, s = wn * math.sqrt(1 - zeta ** 2), zeta * wn
        unit = 1.0 - np.exp(-s * tau) * (np.cos(wd * tau) + s / wd * np.sin(wd * tau))
    else:
        r1, r2 = -wn * (zeta - math.sqrt(zeta ** 2 - 1)), -wn * (zeta + math.sqrt(zeta ** 2 - 1))
        unit = 1.0 - (r2 * np.exp(r1 * tau) - r1 * np.exp(r2 * tau)) / (r2 - r1)
    return y0 + (y_inf - y0) * unit


@pytest.mark.parametrize("zeta", [0.1, 0.3])
def test_step_response_recovers_frequency_and_damping_of_a_noisy_damped_sine(zeta):
    f_n, t_step, y0, y_inf = 1.3, 0.5, 0.02, 0.05
    t = np.arange(0.0, 12.0, 1e-3)
    rng = np.random.default_rng(11)
    y = _second_order_step(t, t_step, f_n, zeta, y0, y_inf) + 0.002 * (y_inf - y0) * rng.standard_normal(len(t))
    r = step_response_frequency(t, y, t_step=t_step)
    assert r.fitted
    assert r.natural_frequency_Hz == pytest.approx(f_n, rel=0.01)
    assert r.damped_frequency_Hz == pytest.approx(f_n * math.sqrt(1 - zeta ** 2), rel=0.01)
    assert r.damping_ratio == pytest.approx(zeta, rel=0.03)
    assert r.final_value == pytest.approx(y_inf, abs=1e-3 * (y_inf - y0))
    assert r.initial_value == pytest.approx(y0, abs=1e-3 * (y_inf - y0))
    assert r.overshoot == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)), abs=0.01)
    assert r.extrema >= 4
    # 2 % band: the envelope exp(-zeta wn t) sqrt(1 + ...) reaches 0.02 after about 4 / (zeta wn)
    assert 0.5 * 4.0 / (zeta * 2 * np.pi * f_n) < r.settling_time < 1.2 * 4.0 / (zeta * 2 * np.pi * f_n)


def test_step_response_downward_step_without_noise():
    t = np.arange(0.0, 8.0, 2e-3)
    r = step_response_frequency(t, _second_order_step(t, 0.0, 2.0, 0.2, 1.0, -1.0))
    assert r.natural_frequency_Hz == pytest.approx(2.0, rel=1e-6)
    assert r.damping_ratio == pytest.approx(0.2, rel=1e-6)
    assert r.final_value == pytest.approx(-1.0, abs=1e-9)
    assert r.overshoot == pytest.approx(math.exp(-math.pi * 0.2 / math.sqrt(1 - 0.04)), rel=1e-3)


@pytest.mark.parametrize("zeta", [1.0, 2.0])
def test_step_response_overdamped_gives_nan_frequency_but_final_value_and_overshoot(zeta):
    t = np.arange(0.0, 12.0, 1e-3)
    rng = np.random.default_rng(5)
    y = _second_order_step(t, 0.5, 1.3, zeta, 0.0, 0.03) + 6e-5 * rng.standard_normal(len(t))
    r = step_response_frequency(t, y, t_step=0.5)
    assert math.isnan(r.damped_frequency_Hz) and math.isnan(r.natural_frequency_Hz)
    assert math.isnan(r.damping_ratio)
    assert not r.fitted
    assert r.extrema < 2
    assert r.final_value == pytest.approx(0.03, rel=1e-3)
    assert r.overshoot < 0.02  # noise only
    assert r.settling_time > 0.0


def test_step_response_refuses_bad_input():
    t = np.linspace(0.0, 1.0, 50)
    with pytest.raises(ValueError, match="t and y differ in length"):
        step_response_frequency(t, t[:-1])
    with pytest.raises(ValueError, match=r"t_step = 2\.0 s lies outside"):
        step_response_frequency(t, t, t_step=2.0)
    with pytest.raises(ValueError, match="no step in y"):
        step_response_frequency(t, np.ones_like(t))
    with pytest.raises(ValueError, match=r"y holds \d+ non-finite"):
        step_response_frequency(t, np.where(t > 0.5, np.nan, t))


# ------------------------------------------------------------------------------------------ transmissibility

M_BODY, F_N, ZETA = 3186.0, 1.2, 0.15
K_SPRING = M_BODY * (2 * np.pi * F_N) ** 2
C_DAMPER = 2 * ZETA * math.sqrt(K_SPRING * M_BODY)


def _sdof_transmissibility(f):
    s = 2j * np.pi * np.asarray(f)
    return (C_DAMPER * s + K_SPRING) / (M_BODY * s ** 2 + C_DAMPER * s + K_SPRING)


@pytest.fixture(scope="module")
def sdof_run():
    """600 s of a base-excited SDOF at 100 Hz driven by seeded white road displacement."""
    from scipy import signal

    fs = 100.0
    t = np.arange(int(600 * fs)) / fs
    road = 0.01 * np.random.default_rng(2024).standard_normal(len(t))
    system = signal.lti([C_DAMPER, K_SPRING], [M_BODY, C_DAMPER, K_SPRING])
    _, body, _ = signal.lsim(system, road, t)
    return fs, t, road, body


def test_transmissibility_of_a_base_excited_sdof(sdof_run):
    fs, t, road, body = sdof_run
    est = transmissibility(fs, road, body, nperseg=4096)
    band = (est.frequency_Hz >= 0.7) & (est.frequency_Hz <= 2.0)
    assert band.sum() > 50
    exact = _sdof_transmissibility(est.frequency_Hz[band])
    np.testing.assert_allclose(est.magnitude[band], np.abs(exact), rtol=0.02)
    np.testing.assert_array_less(0.95, est.coherence[band])
    # the output lags; at f_n exactly T = 1 - j / (2 zeta), a phase of -atan(1 / (2 zeta)) = -73 degrees
    np.testing.assert_allclose(est.phase[band], np.angle(exact), atol=0.02)
    assert np.angle(_sdof_transmissibility(F_N)) == pytest.approx(-math.atan(1 / (2 * ZETA)), rel=1e-12)
    phase_at_fn = np.interp(F_N, est.frequency_Hz[band], est.phase[band])
    assert phase_at_fn == pytest.approx(-math.atan(1 / (2 * ZETA)), abs=0.02)
    # a time vector gives the same estimate as the sample rate
    again = transmissibility(t, road, body, nperseg=4096)
    np.testing.assert_allclose(again.H1, est.H1, rtol=1e-9)


def test_transmissibility_coherence_drops_with_uncorrelated_output_noise(sdof_run):
    fs, _, road, body = sdof_run
    noise = np.std(body) * np.random.default_rng(99).standard_normal(len(body))
    clean = transmissibility(fs, road, body)
    noisy = transmissibility(fs, road, body + noise)
    high = (clean.frequency_Hz >= 3.0) & (clean.frequency_Hz <= 10.0)
    near = (clean.frequency_Hz >= 0.7) & (clean.frequency_Hz <= 2.0)
    assert np.median(clean.coherence[high]) > 0.95
    assert np.median(noisy.coherence[high]) < 0.5
    # near resonance, where the output is strong, it drops less, but still at every line
    assert np.median(clean.coherence[near]) > 0.999
    np.testing.assert_array_less(noisy.coherence[near], clean.coherence[near])
    assert np.median(noisy.coherence[near]) < 0.99
    # H1 is not biased by output noise: its median ratio to the exact |T| stays near 1
    ratio = noisy.magnitude[near] / np.abs(_sdof_transmissibility(noisy.frequency_Hz[near]))
    assert np.median(ratio) == pytest.approx(1.0, abs=0.05)


def test_transmissibility_refuses_bad_input():
    x = np.zeros(100)
    with pytest.raises(ValueError, match="x_in and x_out differ in length"):
        transmissibility(100.0, x, x[:-1])
    with pytest.raises(ValueError, match="t_or_fs = -1.0"):
        transmissibility(-1.0, x, x)
    with pytest.raises(ValueError, match="uniformly increasing"):
        transmissibility(np.r_[np.arange(99), 200.0], x, x)
    with pytest.raises(ValueError, match="nperseg = 1000"):
        transmissibility(100.0, x, x, nperseg=1000)


# ------------------------------------------------------------------------------------------ compare

def test_compare_scaled_copy():
    t = np.arange(2000) / 1000.0
    meas = np.sin(2 * np.pi * 3 * t) + 0.3 * np.sin(2 * np.pi * 11 * t)
    c = compare(meas, 1.1 * meas)
    assert c.rms_ratio == pytest.approx(1.1, rel=1e-12)
    assert c.nrmse == pytest.approx(0.1, rel=1e-12)
    assert c.correlation == pytest.approx(1.0, abs=1e-12)
    assert c.peak_error == pytest.approx(0.1, rel=1e-12)
    assert c.mean_error == pytest.approx(0.1 * np.mean(meas) / rms(meas), abs=1e-12)


def test_compare_quarter_period_shift_and_offset():
    t = np.arange(4000) / 1000.0  # 8 whole periods of 2 Hz
    meas = np.sin(2 * np.pi * 2 * t)
    shifted = compare(meas, np.cos(2 * np.pi * 2 * t))
    assert shifted.correlation == pytest.approx(0.0, abs=1e-9)
    assert shifted.rms_ratio == pytest.approx(1.0, rel=1e-9)
    assert shifted.nrmse == pytest.approx(math.sqrt(2.0), rel=1e-9)  # |sin - cos| has rms 1
    offset = compare(meas, meas + 0.2)
    assert offset.correlation == pytest.approx(1.0, abs=1e-12)
    assert offset.mean_error == pytest.approx(0.2 / rms(meas), rel=1e-9)
    assert offset.nrmse == pytest.approx(0.2 / rms(meas), rel=1e-9)
    assert math.isnan(compare(meas, np.full_like(meas, 0.5)).correlation)
    assert compare(meas, -meas).correlation == pytest.approx(-1.0, abs=1e-12)


def test_compare_refuses_bad_input():
    with pytest.raises(ValueError, match=r"measured and simulated differ in length \(3 and 2\)"):
        compare([1.0, 2.0, 3.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="measured has 1 samples, needs at least 2"):
        compare([1.0], [1.0])
    with pytest.raises(ValueError, match="measured has zero RMS"):
        compare([0.0, 0.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="simulated holds 1 non-finite"):
        compare([1.0, 2.0], [1.0, np.nan])


# ------------------------------------------------------------------------------------------ energy per cycle

def _three_cycles(n_per_cycle=2000, f=1.5):
    """Angular frequency and time of 3 full cycles at f [Hz], the end sample included."""
    return 2 * np.pi * f, np.arange(3 * n_per_cycle + 1) / n_per_cycle / f


@pytest.mark.parametrize("phase", [0.0, 0.7, math.pi / 2])
def test_energy_per_cycle_of_a_viscous_damper(phase):
    w, t = _three_cycles()
    X, c = 0.04, 25e3
    x = X * np.sin(w * t + phase)
    F = -c * X * w * np.cos(w * t + phase)  # F = -c v
    expected = math.pi * c * w * X ** 2
    assert energy_per_cycle(x, F) == pytest.approx(expected, rel=1e-3)
    assert energy_per_cycle(x, F, cycles=3) == pytest.approx(expected, rel=1e-3)
    assert energy_per_cycle(x, -F) == pytest.approx(-expected, rel=1e-3)  # a source, not a damper


def test_energy_per_cycle_of_springs_is_zero():
    w, t = _three_cycles()
    X, k = 0.04, 150e3
    x = X * np.sin(w * t)
    scale = k * X * X  # a typical loop work
    assert abs(energy_per_cycle(x, -k * x)) < 1e-9 * scale
    # ideal-gas polytropic spring p V^n = p0 V0^n, V = V0 - A x, F = (p - p_atm) A
    p0, V0, A, n, p_atm = 3.0e6, 1.0e-3, 2.0e-3, 1.3, 1.0e5
    p = p0 * (V0 / (V0 - A * x)) ** n
    gas = (p - p_atm) * A
    assert abs(energy_per_cycle(x, gas)) < 1e-9 * float(np.ptp(gas)) * 2 * X
    # a damper in parallel with the gas spring dissipates what the damper alone does
    c = 25e3
    damper = -c * X * w * np.cos(w * t)
    assert energy_per_cycle(x, gas + damper) == pytest.approx(math.pi * c * w * X ** 2, rel=1e-3)


def test_energy_per_cycle_refuses_bad_input():
    with pytest.raises(ValueError, match="x and F differ in length"):
        energy_per_cycle([0.0, 1.0, 0.0, 1.0], [0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="x is constant"):
        energy_per_cycle([1.0, 1.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="cycles = 0"):
        energy_per_cycle([0.0, 1.0, 0.0], [0.0, 1.0, 0.0], cycles=0)
